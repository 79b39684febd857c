"""Boundary walks as one jittable kernel: the polygon of every group of triangles as CSR arrays.

A group is a terminal-edge region (before repair) or a polygon (after). Its
border is made of frontier half-edges, with the group on their left, so the
walk is counter-clockwise. After frontier half-edge `h = (u -> v)`, the walk
continues with the first frontier half-edge met rotating clockwise around `v`
from `next(h)`: the fan start of `next(h)` (see `lepp.kernels._fans`). Rotating only
across non-frontier edges keeps the walk inside the group.

Every group is a disk glued along a tree of triangles, so it has exactly one
boundary cycle; the kernel reports an error code (`ErrorCode.MULTIPLE_CYCLES`)
if some input breaks that. Each cycle is cut at its smallest half-edge id
(the leader) and ranked by pointer jumping (Wyllie's list ranking), then
scattered into CSR order. `lepp.mesh` walks the triangle trees on the host
instead (`lepp.polygons.tree_walk`), which needs no list ranking.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from .._accel import jit
from ..errors import ErrorCode, combine, error_if
from ..triangulation import next_half_edge
from ._fans import fan_starts
from ._pointer_jumping import max_rounds

__all__ = ["PolygonWalk", "walk_successors", "polygon_walk", "rank_walks", "MULTIPLE_CYCLES"]

#: Old name of `ErrorCode.MULTIPLE_CYCLES`: some group's frontier half-edges form more than one cycle.
MULTIPLE_CYCLES = ErrorCode.MULTIPLE_CYCLES


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class PolygonWalk:
    """Boundary walks of all groups, CSR with static capacity.

    - `offsets`: `(T + 1,)` int32; polygon `g` is `vertices[offsets[g]:offsets[g + 1]]`.
    - `vertices`: `(3T,)` int32 vertex ids, counter-clockwise; first `size` used.
    - `half_edges`: `(3T,)` int32, the half-edge walked at each position
      (from `vertices[i]` to the next vertex); first `size` used.
    - `size`: int32 scalar, total walk length.
    - `error`: int32 `ErrorCode` scalar, the OR of `FAN_NOT_CLOSED` (from
      `walk_successors`) and `MULTIPLE_CYCLES` (from `rank_walks`); 0 if fine.
    """

    offsets: jax.Array
    vertices: jax.Array
    half_edges: jax.Array
    size: jax.Array
    error: jax.Array


@jit
def walk_successors(twins: jax.Array, frontier: jax.Array):
    """Next frontier half-edge of the walk after every frontier half-edge.

    **Arguments:** `twins` `(3T,)` int32 (real twins, sentinel `3T`);
    `frontier` `(3T,)` bool. **Returns:** `(succ, error)`: `(3T,)` int32 (a
    non-frontier half-edge is its own successor) and the int32 `ErrorCode`
    of `fan_starts` (`FAN_NOT_CLOSED` or 0). Jittable.
    """
    nh = twins.shape[0]
    h = jnp.arange(nh, dtype=jnp.int32)
    start, err = fan_starts(twins, frontier)
    return jnp.where(frontier, start[next_half_edge(h)], h), err


@jit
def polygon_walk(triangles: jax.Array, twins: jax.Array, frontier: jax.Array, group: jax.Array) -> PolygonWalk:
    """Counter-clockwise boundary walk of every group, as CSR.

    **Arguments:**

    - `triangles`: `(T, 3)` int32; `twins`: `(3T,)` int32 (real twins).
    - `frontier`: `(3T,)` bool, the half-edges on group borders (must include
      every half-edge whose two triangles are in different groups, and no
      padding half-edge).
    - `group`: `(T,)` int32 group id in `[0, T)`, or `T` for padding triangles.

    **Returns:** `PolygonWalk`. Jittable. (`lepp.mesh` uses `tree_walk`, a
    host walk of the triangle trees that needs no list ranking.)
    """
    succ, err = walk_successors(twins, frontier)
    walk = rank_walks(triangles, succ, frontier, group)
    return dataclasses.replace(walk, error=combine(walk.error, err))


def _rank(succ, idx, real, group, rounds):
    """Wyllie's list ranking of the walk cycles restricted to the elements `idx`.

    `idx` `(C,)` int32 half-edges (`real` marks the used ones; they must
    include every frontier half-edge of the groups they touch), `succ` the
    full `(3T,)` successors. Returns `(ptr, dist, stop, g, length)`: after
    `rounds` doubling rounds, `dist[c]` counts the steps from element `c` to
    `ptr[c]`; `stop[ptr] ` tells whether the leader was reached.
    """
    T = group.shape[0]
    nh = succ.shape[0]
    C = idx.shape[0]
    c = jnp.arange(C, dtype=jnp.int32)
    pos = jnp.full(nh, C, jnp.int32).at[jnp.where(real, idx, nh)].set(c, mode="drop")
    s = jnp.where(real, pos[succ[jnp.where(real, idx, 0)]], c)
    g = jnp.where(real, group[jnp.where(real, idx, 0) // 3], T)
    length = jax.ops.segment_sum(real.astype(jnp.int32), g, num_segments=T)
    leader = jax.ops.segment_min(jnp.where(real, c, C), g, num_segments=T)
    stop = ~real | (leader[jnp.where(real, g, 0)] == c)
    ptr = jnp.where(stop, c, s)
    dist = jnp.where(stop, 0, 1).astype(jnp.int32)

    def body(state):
        r, p, d = state
        return r + 1, p[p], d + d[p]

    _, ptr, dist = jax.lax.while_loop(lambda st: st[0] < rounds, body, (jnp.int32(0), ptr, dist))
    return ptr, dist, stop, g, length


def _rounds_needed(length, cap):
    """ceil(log2(longest walk)) doubling rounds reach every leader (traced int32)."""
    longest = jnp.max(length)
    return jnp.minimum(32 - jax.lax.clz(jnp.maximum(longest - 1, 1)), cap)


def _emit(triangles, idx, real, g, dist, stop, length) -> PolygonWalk:
    """Scatter ranked walk elements into CSR order (see `PolygonWalk`)."""
    T = triangles.shape[0]
    nh = 3 * T
    offsets = jnp.concatenate([jnp.zeros(1, jnp.int32), jnp.cumsum(length, dtype=jnp.int32)])
    gg = jnp.where(real, g, 0)
    pos = jnp.where(stop, 0, length[gg] - dist)
    slot = jnp.where(real, offsets[gg] + pos, nh)
    origin = triangles.reshape(-1)
    he = jnp.where(real, idx, 0)
    vertices = jnp.zeros(nh, jnp.int32).at[slot].set(origin[he], mode="drop")
    half_edges = jnp.full(nh, nh, jnp.int32).at[slot].set(he, mode="drop")
    return PolygonWalk(offsets, vertices, half_edges, offsets[-1], jnp.int32(0))


@jit
def rank_walks(triangles: jax.Array, succ: jax.Array, frontier: jax.Array, group: jax.Array) -> PolygonWalk:
    """`polygon_walk` from precomputed walk successors. Jittable.

    **Arguments:** `triangles` `(T, 3)` int32, `succ` `(3T,)` int32
    (`walk_successors`), `frontier` `(3T,)` bool, `group` `(T,)` int32
    (padding `T`). **Returns:** `PolygonWalk`.

    Its `error` is `ErrorCode.MULTIPLE_CYCLES` if some group's frontier
    half-edges do not form one cycle, else 0.
    """
    T = triangles.shape[0]
    nh = 3 * T
    h = jnp.arange(nh, dtype=jnp.int32)
    real = frontier & (jnp.repeat(group, 3, total_repeat_length=nh) < T)
    length = jax.ops.segment_sum(real.astype(jnp.int32), jnp.repeat(group, 3, total_repeat_length=nh),
                                 num_segments=T)
    ptr, dist, stop, g, length = _rank(succ, h, real, group, _rounds_needed(length, max_rounds(nh)))
    walk = _emit(triangles, h, real, g, dist, stop, length)
    return dataclasses.replace(walk, error=error_if(~jnp.all(stop[ptr]), ErrorCode.MULTIPLE_CYCLES))
