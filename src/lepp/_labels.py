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

__all__ = ["EdgeLabel", "longest_edges", "edge_labels", "is_frontier"]


class EdgeLabel(enum.IntEnum):
    FRONTIER = 0
    INTERNAL = 1
    TERMINAL = 2
    BOUNDARY_TERMINAL = 3


def _edge_keys(points, triangles):
    a = triangles
    b = jnp.roll(triangles, -1, axis=1)
    d = points[b] - points[a]
    length2 = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    return length2, jnp.minimum(a, b), jnp.maximum(a, b)


def _greater(key, i, k):
    """Edge i of each triangle is greater than edge k under the strict edge order."""
    l2, lo, hi = key
    return (l2[:, i] > l2[:, k]) | (
        (l2[:, i] == l2[:, k])
        & ((lo[:, i] > lo[:, k]) | ((lo[:, i] == lo[:, k]) & (hi[:, i] > hi[:, k])))
    )


@jax.jit
def longest_edges(points: jax.Array, triangles: jax.Array) -> jax.Array:
    """Local index (0, 1 or 2) of every triangle's longest edge.

    **Arguments:** `points` `(V, 2)` float; `triangles` `(T, 3)` int32.

    **Returns:** `(T,)` int32: `j` such that half-edge `3t + j` is the longest
    edge of triangle `t`. Jittable; ties broken by vertex ids (module docs).
    """
    key = _edge_keys(points, triangles)
    j01 = jnp.where(_greater(key, 1, 0), 1, 0)
    # compare the winner of (0, 1) with edge 2
    l2, lo, hi = key
    t = jnp.arange(triangles.shape[0])
    win = (l2[t, j01], lo[t, j01], hi[t, j01])
    two_wins = (l2[:, 2] > win[0]) | (
        (l2[:, 2] == win[0]) & ((lo[:, 2] > win[1]) | ((lo[:, 2] == win[1]) & (hi[:, 2] > win[2])))
    )
    return jnp.where(two_wins, 2, j01).astype(jnp.int32)


@jax.jit
def edge_labels(longest: jax.Array, twins: jax.Array) -> jax.Array:
    """Label of every half-edge (see `EdgeLabel`).

    **Arguments:** `longest` `(T,)` int32 from `longest_edges`; `twins` `(3T,)`
    int32 with sentinel `3T` on the boundary.

    **Returns:** `(3T,)` int8. Jittable.
    """
    nh = twins.shape[0]
    h = jnp.arange(nh, dtype=jnp.int32)
    own = (h % 3) == jnp.repeat(longest, 3, total_repeat_length=nh)
    boundary = twins >= nh
    tw = jnp.where(boundary, 0, twins)
    other = ((tw % 3) == longest[tw // 3]) & ~boundary
    lab = jnp.where(
        boundary,
        jnp.where(own, EdgeLabel.BOUNDARY_TERMINAL, EdgeLabel.FRONTIER),
        jnp.where(own & other, EdgeLabel.TERMINAL,
                  jnp.where(own | other, EdgeLabel.INTERNAL, EdgeLabel.FRONTIER)),
    )
    return lab.astype(jnp.int8)


def is_frontier(labels: jax.Array) -> jax.Array:
    """Mask of frontier half-edges (`FRONTIER` or `BOUNDARY_TERMINAL`). Jittable."""
    return (labels == EdgeLabel.FRONTIER) | (labels == EdgeLabel.BOUNDARY_TERMINAL)
