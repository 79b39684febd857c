"""Fans: the triangles around a vertex between two consecutive frontier edges.

Around a vertex `v`, the out-going half-edges in counter-clockwise order are
`h, rot(h), rot(rot(h)), ...` with `rot(h) = twin(prev(h))`. A *fan* is a
maximal run of them whose separating edges are not frontier edges; it lies in
one terminal-edge region. Each fan starts (at its clockwise end) with a
frontier half-edge, its *fan start*. Going clockwise, `rot^-1(h) =
next(twin(h))` never leaves a fan without crossing a frontier edge, so the
fan start of every half-edge is the first frontier half-edge along that chain.

The polygon walk (boundary kernel) and the distinct-vertex count of a region
both rest on fan starts.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._accel import jit
from ..errors import ErrorCode, error_if
from ..triangulation import next_half_edge, prev_half_edge
from ._pointer_jumping import first_marked

__all__ = ["per_half_edge", "fan_starts"]


def per_half_edge(x: jax.Array) -> jax.Array:
    """`(T,)` per-triangle values -> `(3T,)`, each triangle's value on its three half-edges. Jittable.

    A broadcast: `jnp.repeat` lowers to a gather, slower on XLA:CPU (docs/performance.md).
    """
    T = x.shape[0]
    return jnp.broadcast_to(x[:, None], (T, 3)).reshape(3 * T)


@jit
def fan_starts(twins: jax.Array, frontier: jax.Array):
    """Fan start of every half-edge (itself if it is a frontier half-edge).

    **Arguments:** `twins` `(3T,)` int32 (sentinel `3T`); `frontier` `(3T,)` bool.
    Boundary half-edges always end a chain (they are frontier edges; padding
    half-edges, which are boundary too, may be left out of `frontier`).

    **Returns:** `(start, error)`: `(3T,)` int32 and an int32 `ErrorCode`
    scalar: `ErrorCode.FAN_NOT_CLOSED` if pointer jumping did not reach a
    fan start from every half-edge (some vertex has no frontier edge around
    it at all, which Lemma 2.4 rules out for valid labels), else 0. Jittable.
    """
    nh = twins.shape[0]
    h = jnp.arange(nh, dtype=jnp.int32)
    boundary = twins >= nh
    succ = jnp.where(boundary, h, next_half_edge(twins))
    # boundary half-edges end every chain, also where `frontier` masks them out (padding)
    start, err = first_marked(succ.astype(jnp.int32), frontier | boundary)
    return start, error_if(err != 0, ErrorCode.FAN_NOT_CLOSED)
