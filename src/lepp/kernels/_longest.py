"""The certified float32 filter for the longest edge of every triangle (jittable).

`lepp.analysis.longest_edges_exact` decides every triangle's longest edge
exactly; this kernel does the bulk of it. From float32 coordinates with a
known rounding error `delta` (`lepp.analysis.filter_frame`) it takes the
longest edge of every triangle with a rigorous error bound per squared
length, and marks the triangles whose answer the bound cannot certify.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._accel import jit
from ._labels import half_edge_lengths2, longest_from_lengths2

__all__ = ["filter_bound", "certified_longest"]


def filter_bound(lengths2: jax.Array, delta) -> jax.Array:
    """Bound on `|lengths2 - exact squared length|` for lengths computed from the filter frame.

    **Arguments:** `lengths2` float32 squared lengths from `half_edge_lengths2`
    of the frame (any shape); `delta` the frame's coordinate error
    (`filter_frame`).

    **Returns:** float32, the shape of `lengths2`. With `E = 2 delta` the error
    of each coordinate difference before rounding, the squares of the
    differences move by at most `E (2 |d| + E)` each, `|dx| + |dy| <=
    sqrt(2 l)`, and the float32 difference, square and sum add `4 u l` (`u =
    2^-24`). The bound doubles the rounding term and rounds the constants up,
    which also covers the rounding of the bound and of the comparison
    themselves. Jittable.
    """
    u = 2.0**-24
    e = 2 * delta
    return 8 * u * lengths2 + 3 * e * jnp.sqrt(lengths2) + 2 * e * e + 2.0**-120


def certified_longest(frame: jax.Array, triangles: jax.Array, delta) -> tuple[jax.Array, jax.Array]:
    """Longest edge of every triangle from float32 squared lengths, and where that is not certain.

    **Arguments:** `frame` `(V, 2)` float32 and `delta` from `filter_frame`;
    `triangles` `(T, 3)` int32.

    **Returns:** `(longest, uncertain)`: `(T,)` int32, the local index of the
    greatest edge under the edge order of the float32 lengths, and `(T,)`
    bool, True where the longest and the second longest length are within
    twice the longest one's `filter_bound` (the bound grows with the length,
    so this covers both errors): only there can the exact order differ.
    Triangles with three equal vertex ids (padding) are never uncertain.
    Jittable; outside jit it runs two jitted stages (the squared lengths,
    then the decision), like `lepp.longest_edges`.
    """
    return _decide(half_edge_lengths2(frame, triangles), triangles, delta)


@jit
def _decide(l2, triangles, delta):
    a, b, c = l2[:, 0], l2[:, 1], l2[:, 2]
    top = jnp.maximum(jnp.maximum(a, b), c)
    second = jnp.maximum(jnp.minimum(a, b), jnp.minimum(jnp.maximum(a, b), c))  # the median, exactly
    close = top - second <= 2 * filter_bound(top, delta)
    padding = (triangles[:, 0] == triangles[:, 1]) & (triangles[:, 1] == triangles[:, 2])
    return longest_from_lengths2(l2, triangles), close & ~padding


