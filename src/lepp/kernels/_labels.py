"""Edge labels from the triangles' longest edges (paper, Section 3.1).

Every half-edge gets one of:

- `FRONTIER` (0): the longest edge of neither triangle; every boundary edge
  that is not its triangle's longest edge;
- `INTERNAL` (1): the longest edge of exactly one of its two triangles;
- `TERMINAL` (2): the longest edge of both triangles;
- `BOUNDARY_TERMINAL` (3): a boundary edge that is its triangle's longest
  edge. It is a frontier edge *and* terminates a boundary terminal-edge region.

The longest edge is chosen with a strict total order on edges, the key
`(squared length, smaller vertex id, larger vertex id)`: it belongs to the
edge, so both triangles agree on every shared edge and the result depends
neither on the order of the triangles nor on the rotation of their vertices.
"""

from __future__ import annotations

import enum

import jax
import jax.numpy as jnp

from .._accel import jit

__all__ = [
    "EdgeLabel",
    "longest_edges",
    "half_edge_lengths2",
    "longest_from_lengths2",
    "edge_labels",
    "is_frontier",
]


class EdgeLabel(enum.IntEnum):
    FRONTIER = 0
    INTERNAL = 1
    TERMINAL = 2
    BOUNDARY_TERMINAL = 3


def _greater(l2a, loa, hia, l2b, lob, hib):
    """Edge a is greater than edge b under the strict edge order (elementwise)."""
    return (l2a > l2b) | ((l2a == l2b) & ((loa > lob) | ((loa == lob) & (hia > hib))))


@jit
def half_edge_lengths2(points: jax.Array, triangles: jax.Array) -> jax.Array:
    """Squared length of every half-edge, `(T, 3)` float: column `j` is edge `j -> j+1`.

    Gathers x and y separately (a `(T, 3, 2)` gather of `points` is slower
    on XLA:CPU); XLA fuses the gathers into this one loop. Jittable,
    differentiable.
    """
    x = points[:, 0][triangles]
    y = points[:, 1][triangles]
    dx = jnp.roll(x, -1, axis=1) - x
    dy = jnp.roll(y, -1, axis=1) - y
    return dx * dx + dy * dy


def longest_edges(points: jax.Array, triangles: jax.Array) -> jax.Array:
    """Local index (0, 1 or 2) of every triangle's longest edge.

    **Arguments:** `points` `(V, 2)` float; `triangles` `(T, 3)` int32.

    **Returns:** `(T,)` int32: `j` such that half-edge `3t + j` is the longest
    edge of triangle `t`. Ties broken by vertex ids (module docs). Jittable;
    called outside jit it runs two jitted stages, the squared lengths and
    the comparison: faster on XLA:CPU than one jit, which materialises
    the gathered coordinates and their rotations as five `(T, 3)` arrays
    (docs/performance.md).
    """
    return longest_from_lengths2(half_edge_lengths2(points, triangles), triangles)


def edge_order_argmax(lengths2, triangles, xp=jnp):
    """Winner of every row's three edges under the strict edge order (module docs).

    **Arguments:** `lengths2` `(T, 3)` squared half-edge lengths (float, or
    Python integers in an object array when `xp` is NumPy); `triangles`
    `(T, 3)` int; `xp`: `jax.numpy` (jittable) or `numpy` (host).

    **Returns:** `(T,)` int32 local index of the greatest edge.
    """
    b = xp.roll(triangles, -1, axis=1)
    lo = xp.minimum(triangles, b)
    hi = xp.maximum(triangles, b)
    l2 = lengths2

    def gt(i, k):
        return xp.asarray(_greater(l2[:, i], lo[:, i], hi[:, i], l2[:, k], lo[:, k], hi[:, k]), dtype=bool)

    # three pairwise comparisons, no gather of the winner's key
    return xp.where(gt(1, 0), xp.where(gt(2, 1), 2, 1), xp.where(gt(2, 0), 2, 0)).astype(xp.int32)


@jit
def longest_from_lengths2(lengths2: jax.Array, triangles: jax.Array) -> jax.Array:
    """`longest_edges` from squared half-edge lengths.

    **Arguments:** `lengths2` `(T, 3)` float (`half_edge_lengths2`),
    `triangles` `(T, 3)` int32 (ties go to the edge of smaller vertex ids).
    **Returns:** `(T,)` int32 local index 0..2. Jittable.
    """
    return edge_order_argmax(lengths2, triangles)


def longest_mask(longest: jax.Array) -> jax.Array:
    """`(3T,)` bool: half-edge `h` is its triangle's longest edge. Jittable.

    A broadcast compare: `jnp.repeat` with `total_repeat_length` lowers to a
    gather, slower on XLA:CPU (docs/performance.md).
    """
    T = longest.shape[0]
    return (jnp.arange(3, dtype=jnp.int32)[None, :] == longest[:, None]).reshape(3 * T)


@jit
def edge_labels(longest: jax.Array, twins: jax.Array) -> jax.Array:
    """Label of every half-edge (see `EdgeLabel`).

    **Arguments:** `longest` `(T,)` int32 from `longest_edges`; `twins` `(3T,)`
    int32 with sentinel `3T` on the boundary.

    **Returns:** `(3T,)` int8. Jittable.
    """
    nh = twins.shape[0]
    own = longest_mask(longest)
    boundary = twins >= nh
    other = own.at[twins].get(mode="fill", fill_value=False)  # the sentinel reads False
    # FRONTIER 0, INTERNAL 1, TERMINAL 2: the number of triangles whose longest edge it is;
    # on the boundary, BOUNDARY_TERMINAL 3 if it is the longest edge, else FRONTIER
    n = own.astype(jnp.int8) + other.astype(jnp.int8)
    return jnp.where(boundary, 3 * own.astype(jnp.int8), n).astype(jnp.int8)


def is_frontier(labels: jax.Array) -> jax.Array:
    """Mask of frontier half-edges: `labels` `(3T,)` int8 `EdgeLabel` -> `(3T,)` bool (`FRONTIER` or `BOUNDARY_TERMINAL`). Jittable."""
    return (labels == EdgeLabel.FRONTIER) | (labels == EdgeLabel.BOUNDARY_TERMINAL)
