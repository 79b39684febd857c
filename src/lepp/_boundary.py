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
import functools

import jax
import jax.numpy as jnp
import numpy as np

from ._fans import fan_starts, next_half_edge
from ._pointer_jumping import max_rounds
from ._triangulation import fine_bucket_size

__all__ = ["PolygonWalk", "walk_successors", "polygon_walk", "rank_walks", "walk_polygons", "MULTIPLE_CYCLES"]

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

    **Returns:** `PolygonWalk`. Jittable. (`lepp.mesh` uses `walk_polygons`,
    a host driver of the same kernels that first compacts the frontier.)
    """
    succ, err = walk_successors(twins, frontier)
    walk = rank_walks(triangles, succ, frontier, group)
    return dataclasses.replace(walk, error=jnp.maximum(walk.error, err))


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


@jax.jit
def rank_walks(triangles: jax.Array, succ: jax.Array, frontier: jax.Array, group: jax.Array) -> PolygonWalk:
    """`polygon_walk` from precomputed walk successors (`walk_successors`). Jittable."""
    T = triangles.shape[0]
    nh = 3 * T
    h = jnp.arange(nh, dtype=jnp.int32)
    real = frontier & (jnp.repeat(group, 3, total_repeat_length=nh) < T)
    length = jax.ops.segment_sum(real.astype(jnp.int32), jnp.repeat(group, 3, total_repeat_length=nh),
                                 num_segments=T)
    ptr, dist, stop, g, length = _rank(succ, h, real, group, _rounds_needed(length, max_rounds(nh)))
    walk = _emit(triangles, h, real, g, dist, stop, length)
    err = jnp.where(jnp.all(stop[ptr]), 0, MULTIPLE_CYCLES).astype(jnp.int32)
    return dataclasses.replace(walk, error=err)


#: Doubling rounds run on the whole compacted frontier; walks longer than
#: 2**FIRST_ROUNDS + 1 finish on the host, over their few unfinished elements.
FIRST_ROUNDS = 5


@functools.partial(jax.jit, static_argnames="rounds")
def _rank_compacted(succ, idx, count, group, rounds):
    real = jnp.arange(idx.shape[0]) < count
    return _rank(succ, idx, real, group, rounds)


_emit_jit = jax.jit(_emit)


def walk_polygons(triangles: jax.Array, succ: jax.Array, frontier: np.ndarray, group: np.ndarray):
    """Host driver: CSR polygons from walk successors, ranking only frontier half-edges.

    The frontier half-edges (a bit under half of all) are compacted on the
    host into a bucketed capacity; `FIRST_ROUNDS` doubling rounds on the
    device finish every walk of up to 33 edges, and the few elements of longer
    walks finish on the host with the same doubling, restricted to them.

    **Arguments:** `triangles` `(T, 3)` int32 and `succ` `(3T,)` int32 on the
    device; NumPy `frontier` `(3T,)` bool (no padding) and `group` `(T,)` int32.

    **Returns:** `(walk, ok)`: a `PolygonWalk` (device arrays) and False if
    some group has more than one cycle. Not jittable.
    """
    idx = np.flatnonzero(frontier).astype(np.int32)
    F = idx.size
    cap = fine_bucket_size(F)
    idx_p = np.concatenate([idx, np.zeros(cap - F, np.int32)])
    ptr, dist, stop, g, length = _rank_compacted(succ, jnp.asarray(idx_p), F, jnp.asarray(group),
                                                 FIRST_ROUNDS)
    ptr_h, stop_h = np.array(ptr), np.asarray(stop)
    pending = np.flatnonzero(~stop_h[ptr_h])
    ok = True
    if pending.size:
        dist_h = np.asarray(dist).copy()
        for _ in range(max_rounds(cap)):
            x = ptr_h[pending]
            nxt, add = ptr_h[x], dist_h[x]
            ptr_h[pending] = nxt
            dist_h[pending] += add
            pending = pending[~stop_h[nxt]]
            if not pending.size:
                break
        ok = not pending.size
        dist = jnp.asarray(dist_h)
    real = jnp.arange(cap) < F
    return _emit_jit(triangles, jnp.asarray(idx_p), real, g, dist, stop, length), ok
