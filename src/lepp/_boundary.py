"""Boundary extraction: the polygon of every group of triangles as CSR arrays.

A group is a terminal-edge region (before repair) or a polygon (after). Its
border is made of frontier half-edges, with the group on their left, so the
walk is counter-clockwise. After frontier half-edge `h = (u -> v)`, the walk
continues with the first frontier half-edge met rotating clockwise around `v`
from `next(h)`: the fan start of `next(h)` (see `lepp._fans`). Rotating only
across non-frontier edges keeps the walk inside the group.

Every group is a disk glued along a tree of triangles, so it has exactly one
boundary cycle; the kernel reports an error code if some input breaks that.
Each cycle is cut at its smallest half-edge id (the leader) and ranked by
pointer jumping (Wyllie's list ranking), then scattered into CSR order.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from ._fans import fan_starts, next_half_edge
from ._pointer_jumping import max_rounds

__all__ = ["PolygonWalk", "walk_successors", "polygon_walk", "rank_walks", "MULTIPLE_CYCLES"]

#: Error code: some group's frontier half-edges form more than one cycle.
MULTIPLE_CYCLES = 2


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class PolygonWalk:
    """Boundary walks of all groups, CSR with static capacity.

    - `offsets`: `(T + 1,)` int32; polygon `g` is `vertices[offsets[g]:offsets[g + 1]]`.
    - `vertices`: `(3T,)` int32 vertex ids, counter-clockwise; first `size` used.
    - `half_edges`: `(3T,)` int32, the half-edge walked at each position
      (from `vertices[i]` to the next vertex); first `size` used.
    - `size`: int32 scalar, total walk length.
    - `error`: int32 scalar: fan-kernel error, or `MULTIPLE_CYCLES`.
    """

    offsets: jax.Array
    vertices: jax.Array
    half_edges: jax.Array
    size: jax.Array
    error: jax.Array


@jax.jit
def walk_successors(twins: jax.Array, frontier: jax.Array):
    """Next frontier half-edge of the walk after every frontier half-edge.

    **Arguments:** `twins` `(3T,)` int32 (real twins, sentinel `3T`);
    `frontier` `(3T,)` bool. **Returns:** `(succ, error)`: `(3T,)` int32 (a
    non-frontier half-edge is its own successor) and an int32 code. Jittable.
    """
    nh = twins.shape[0]
    h = jnp.arange(nh, dtype=jnp.int32)
    start, err = fan_starts(twins, frontier)
    return jnp.where(frontier, start[next_half_edge(h)], h), err


@jax.jit
def polygon_walk(triangles: jax.Array, twins: jax.Array, frontier: jax.Array, group: jax.Array) -> PolygonWalk:
    """Counter-clockwise boundary walk of every group, as CSR.

    **Arguments:**

    - `triangles`: `(T, 3)` int32; `twins`: `(3T,)` int32 (real twins).
    - `frontier`: `(3T,)` bool, the half-edges on group borders (must include
      every half-edge whose two triangles are in different groups, and no
      padding half-edge).
    - `group`: `(T,)` int32 group id in `[0, T)`, or `T` for padding triangles.

    **Returns:** `PolygonWalk`. Jittable.
    """
    succ, err = walk_successors(twins, frontier)
    walk = rank_walks(triangles, succ, frontier, group)
    return dataclasses.replace(walk, error=jnp.maximum(walk.error, err))


@jax.jit
def rank_walks(triangles: jax.Array, succ: jax.Array, frontier: jax.Array, group: jax.Array) -> PolygonWalk:
    """`polygon_walk` from precomputed walk successors (`walk_successors`). Jittable."""
    T = triangles.shape[0]
    nh = 3 * T
    h = jnp.arange(nh, dtype=jnp.int32)
    grp = jnp.repeat(group, 3, total_repeat_length=nh)
    fr = frontier & (grp < T)
    err = jnp.int32(0)
    length = jax.ops.segment_sum(fr.astype(jnp.int32), grp, num_segments=T)
    leader = jax.ops.segment_min(jnp.where(fr, h, nh), grp, num_segments=T)
    is_leader = fr & (leader[jnp.where(fr, grp, 0)] == h)
    stop = is_leader | ~fr
    ptr = jnp.where(stop, h, succ)
    dist = jnp.where(stop, 0, 1).astype(jnp.int32)
    # ceil(log2(longest walk)) doubling rounds reach every leader
    longest = jnp.max(length)
    cap = jnp.minimum(32 - jax.lax.clz(jnp.maximum(longest - 1, 1)), max_rounds(nh))

    def cond(s):
        r, p, d = s
        return r < cap

    def body(s):
        r, p, d = s
        return r + 1, p[p], d + d[p]

    _, ptr, dist = jax.lax.while_loop(cond, body, (jnp.int32(0), ptr, dist))
    err = jnp.maximum(err, jnp.where(jnp.all(stop[ptr]), 0, MULTIPLE_CYCLES)).astype(jnp.int32)
    offsets = jnp.concatenate([jnp.zeros(1, jnp.int32), jnp.cumsum(length, dtype=jnp.int32)])
    pos = jnp.where(is_leader, 0, length[jnp.where(fr, grp, 0)] - dist)
    slot = jnp.where(fr, offsets[jnp.where(fr, grp, 0)] + pos, nh)
    origin = triangles.reshape(-1)
    vertices = jnp.zeros(nh, jnp.int32).at[slot].set(origin, mode="drop")
    half_edges = jnp.full(nh, nh, jnp.int32).at[slot].set(h, mode="drop")
    return PolygonWalk(offsets, vertices, half_edges, offsets[-1], err)
