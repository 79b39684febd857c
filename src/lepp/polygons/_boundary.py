"""Boundary extraction: the polygon of every group of triangles as CSR arrays.

A group is a terminal-edge region (before repair) or a polygon (after). Its
border is made of frontier half-edges, with the group on their left, so the
walk is counter-clockwise. After frontier half-edge `h = (u -> v)`, the walk
continues with the first frontier half-edge met rotating clockwise around `v`
from `next(h)`: the fan start of `next(h)` (see `lepp.kernels._fans`). Rotating only
across non-frontier edges keeps the walk inside the group.

Every group is a disk glued along a tree of triangles, so it has exactly one
boundary cycle; the kernel reports an error code (`ErrorCode.MULTIPLE_CYCLES`)
if some input breaks that.
Each cycle is cut at its smallest half-edge id (the leader) and ranked by
pointer jumping (Wyllie's list ranking), then scattered into CSR order:
`polygon_walk`, jittable.

`lepp.mesh` instead walks the trees themselves on the host (`tree_walk`):
with subtree sizes, every frontier half-edge's place in its polygon is a sum
along its path from the root, so no list ranking is needed. Both give the
same cycles, in the same CSR offsets; `tree_walk` starts each one after the
longest half-edge of its root triangle rather than at its smallest id.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from .._accel import halves, side_by_side
from ..errors import ErrorCode, combine, error_if
from ..kernels import fan_starts, max_rounds
from ..triangulation import next_half_edge
from ._trees import subtree_sums, tree_levels

__all__ = ["PolygonWalk", "walk_successors", "polygon_walk", "rank_walks", "tree_walk", "MULTIPLE_CYCLES"]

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


@jax.jit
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


@jax.jit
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


@jax.jit
def rank_walks(triangles: jax.Array, succ: jax.Array, frontier: jax.Array, group: jax.Array) -> PolygonWalk:
    """`polygon_walk` from precomputed walk successors (`walk_successors`). Jittable.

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


def tree_walk(links: np.ndarray, triangles: np.ndarray, longest: np.ndarray, twins: np.ndarray,
              frontier: np.ndarray, roots: np.ndarray, valid: np.ndarray):
    """Host driver: CSR polygons from the triangle trees, without list ranking.

    Every polygon is a tree of triangles. A triangle's half-edges after its
    parent link, `e1` then `e2`, are each a frontier half-edge or the link to
    a child, so the polygon's boundary below triangle `t` is
    `seq(t) = part(e1) ++ part(e2)` with `part(e) = [e]` for a frontier `e`,
    else `seq(child)`: a subtree of `n` triangles holds `n + 1` frontier
    half-edges. A root whose longest half-edge `L` is frontier (boundary,
    constrained or cut) gives `[L] ++ seq(root)`; a terminal pair, root `r`
    and partner `s`, gives `seq(r) ++ seq(s)`. The trees are walked level by
    level from the roots (the depth is the longest Lepp, ~20 at 1e6 points):
    down to list the levels, up for subtree sizes, down again for every
    frontier half-edge's slot. With many polygons, each half of them is
    walked by its own thread (`lepp._accel._threads`): the up passes side by side,
    one prefix sum of the polygon sizes, then the down passes side by side.

    So every cycle starts right after its root's `L`: with `L` itself when
    it is frontier, else (a terminal pair) with the first half-edge of
    `seq(r)`, which is the fan start of `next(L)`, the half-edge the walk
    would take after `L`. (`polygon_walk` starts every cycle at its smallest
    half-edge id instead; rotating to it is an extra pass, docs/performance.md.)

    **Arguments:** NumPy `links` `(T, 4)` int32 from `lepp.polygons._trees.tree_links`
    (cuts applied with `cut_links`), `triangles` `(T, 3)`, `longest` `(T,)`,
    `twins` `(3T,)` (real twins), `frontier` `(3T,)` bool, `roots` `(P,)`
    sorted root triangles (polygon `i` is the tree of `roots[i]`), `valid`
    `(T,)` bool (padding triangles are in no tree).

    **Returns:** `(offsets, vertices, half_edges, polygon_of_triangle, ok)`:
    `(P + 1,)` int64, `(N,)` int32, `(N,)` int32, `(T,)` int32 (`T` outside
    every tree) and False if the links do not form trees that cover each
    valid triangle once (corrupt arrays). Not jittable.
    """
    T = links.shape[0]
    pairs = np.ascontiguousarray(links).view(np.int64)  # (T, 2): x | v << 32 for e1, e2
    batches = [roots[s].astype(np.int64) for s in halves(roots.size, "tree walk")]  # a thread each (lepp._accel)
    ups = side_by_side([lambda b=b: _tree_sizes(pairs, b, longest, twins, frontier, T) for b in batches])
    offsets = np.zeros(roots.size + 1, np.int64)
    np.cumsum(np.concatenate([up[0] for up in ups]), out=offsets[1:])
    out = np.empty(int(offsets[-1]), np.int64)  # half-edge | vertex << 32
    poly_of = np.full(T, T, np.int32)
    firsts = np.cumsum([0] + [b.size for b in batches])
    side_by_side([lambda up=up, f=f: _tree_slots(up, offsets, f, triangles, out, poly_of)
                  for up, f in zip(ups, firsts)])
    seen = sum(up[-2] for up in ups)
    ok = all(up[-1] for up in ups) and seen == int(np.count_nonzero(poly_of < T)) == int(np.count_nonzero(valid))
    both = out.view(np.int32).reshape(-1, 2)
    return offsets, np.ascontiguousarray(both[:, 1]), np.ascontiguousarray(both[:, 0]), poly_of, ok



def _tree_sizes(pairs, roots, longest, twins, frontier, limit):
    """Up pass of `tree_walk` for one batch of roots: `(k, L, own, paired, levels, firsts, size0, seen, ok)`,
    where `k` `(P,)` is every polygon's number of edges."""
    L = 3 * roots + longest[roots]
    own = frontier[L]
    paired = np.flatnonzero(~own)
    levels, seen, ok = tree_levels(pairs, np.concatenate([roots, twins[L[paired]] // 3]), limit)
    sizes, firsts = subtree_sums(levels, 1)
    size0 = sizes[0]
    P = roots.size
    k = size0[:P] + 2
    k[paired] += size0[P:]
    return k, L, own, paired, levels, firsts, size0, seen, ok


def _tree_slots(up, offsets, first, triangles, out, poly_of) -> None:
    """Down pass of `tree_walk` for the batch `_tree_sizes` measured, its polygons numbered from
    `first`: writes their slots of `out` and `poly_of`."""
    k, L, own, paired, levels, firsts, size0, _, _ = up
    P = k.size
    start = offsets[first : first + P]
    out[start[own]] = L[own] | (triangles.reshape(-1)[L[own]].astype(np.int64) << 32)
    # down: slot | polygon << 32 of every half-edge (frontier: written; link: the child's first)
    low = np.int64(0xFFFFFFFF)  # also flips ~x in the low half back to the frontier half-edge id
    sp = np.concatenate([start + own, start[paired] + size0[:P][paired] + 1])
    sp |= (np.concatenate([np.arange(P), paired]) + first) << 32
    for (cur, x, link), s1 in zip(levels, firsts):
        poly_of[cur] = sp >> 32
        slots = np.empty((cur.size, 2), np.int64)
        slots[:, 0] = sp
        np.add(sp, s1 + 1, out=slots[:, 1])  # part(e1) has s1 + 1 half-edges
        slots = slots.ravel()
        edge = ~link
        out[np.compress(edge, slots) & low] = np.compress(edge, x) ^ low
        sp = np.compress(link, slots)
