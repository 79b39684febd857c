"""Per-region reductions with `jax.ops.segment_sum` (paper, Table 1 columns).

All per-region outputs have the static capacity `T` (one slot per possible
region); slots `>= num_regions` are zero. Area and perimeter are
differentiable with respect to `points` for a fixed labelling: the labels and
region ids enter only as integer indices.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from ._fans import fan_starts, next_half_edge
from ._labels import is_frontier

__all__ = [
    "RegionReductions",
    "triangle_areas",
    "region_areas",
    "region_perimeters",
    "region_triangle_counts",
    "region_vertex_counts",
]


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class RegionReductions:
    """Per-region quantities, each `(T,)` (capacity; first `num_regions` used).

    - `area`: float, sum of the region's triangle areas.
    - `perimeter`: float, length of the region's frontier walk (a barrier
      edge, walked on both sides, counts twice).
    - `num_triangles`: int32.
    - `num_vertices`: int32, distinct vertices of the region.
    - `error`: int32 scalar, non-zero if a fan kernel hit its cap.
    """

    area: jax.Array
    perimeter: jax.Array
    num_triangles: jax.Array
    num_vertices: jax.Array
    error: jax.Array


def triangle_areas(points: jax.Array, triangles: jax.Array) -> jax.Array:
    """Signed area of every triangle, `(T,)` float (positive for CCW). Jittable, differentiable."""
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


@jax.jit
def region_areas(points: jax.Array, triangles: jax.Array, region: jax.Array) -> jax.Array:
    """Area of every region, `(T,)` float. Padding triangles (region `T`) are dropped.

    Differentiable with respect to `points`. Jittable.
    """
    T = triangles.shape[0]
    return jax.ops.segment_sum(triangle_areas(points, triangles), region, num_segments=T)


@jax.jit
def region_perimeters(points, triangles, labels, region) -> jax.Array:
    """Length of every region's frontier walk, `(T,)` float. Differentiable w.r.t. `points`."""
    T = triangles.shape[0]
    d = points[jnp.roll(triangles, -1, axis=1)] - points[triangles]
    l2 = (d * d).sum(-1).reshape(-1)
    # safe sqrt: zero-length edges (padding triangles, whose boundary edges are
    # frontier) would give 0 * inf = NaN gradients; real edges have l2 > 0
    fr = is_frontier(labels) & (l2 > 0)
    length = jnp.where(fr, jnp.sqrt(jnp.where(fr, l2, 1.0)), 0.0)
    per_tri = length.reshape(T, 3).sum(axis=1)
    return jax.ops.segment_sum(per_tri, region, num_segments=T)


@jax.jit
def region_triangle_counts(region: jax.Array) -> jax.Array:
    """Number of triangles of every region, `(T,)` int32. Jittable."""
    T = region.shape[0]
    return jax.ops.segment_sum(jnp.ones(T, jnp.int32), region, num_segments=T)


@jax.jit
def region_vertex_counts(points, triangles, twins, labels, region):
    """Distinct vertices of every region, `(T,)` int32, and an int32 error code.

    A vertex `v` belongs to region `r` once per fan of `r` at `v`. The fans
    around `v` form a cycle: from a fan's start (a frontier half-edge `g`),
    the clockwise neighbour fan contains `next(twin(g))`; at a boundary vertex
    the cycle wraps from the boundary out-edge to the counter-clockwise-most
    fan, which contains `next(b)` for the boundary half-edge `b` ending at `v`.
    A fan start counts `v` for `r` only if no other fan of `r` in the cycle has
    a smaller half-edge id. The loop runs as many rounds as the largest number
    of fans at one vertex. `points` only provides `V`. Jittable.
    """
    V = points.shape[0]
    T = triangles.shape[0]
    nh = 3 * T
    h = jnp.arange(nh, dtype=jnp.int32)
    fr = is_frontier(labels)
    start, err = fan_starts(twins, fr)
    origin = triangles.reshape(-1)
    target = origin[next_half_edge(h)]
    reg = jnp.repeat(region, 3, total_repeat_length=nh)
    real = fr & (reg < T)  # padding triangles have region T
    boundary = twins >= nh
    b_in = jnp.zeros(V, jnp.int32).at[jnp.where(boundary & real, target, V)].set(h, mode="drop")
    across = jnp.where(boundary, b_in[origin], twins)
    prev_fan = start[next_half_edge(across)]

    def cond(s):
        i, cur, closed, dup = s
        return (i < nh) & ~jnp.all(closed)

    def body(s):
        i, cur, closed, dup = s
        cur = jnp.where(closed, cur, prev_fan[cur])
        back = cur == h
        dup = dup | (~closed & ~back & (reg[cur] == reg) & (cur < h))
        return i + 1, cur, closed | back, dup

    init = (jnp.int32(0), h, ~real, jnp.zeros(nh, bool))
    _, _, closed, dup = jax.lax.while_loop(cond, body, init)
    counts = jax.ops.segment_sum((real & ~dup).astype(jnp.int32), reg, num_segments=T)
    error = jnp.maximum(err, jnp.where(jnp.all(closed), 0, 1)).astype(jnp.int32)
    return counts, error
