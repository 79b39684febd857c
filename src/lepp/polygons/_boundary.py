"""Boundary assembly on the host: the CSR polygons of the triangle trees (`tree_walk`).

Every polygon is a tree of triangles linked across their longest edges
(`lepp.polygons._trees`). Its border is made of frontier half-edges with the
polygon on their left, so the walk is counter-clockwise. With subtree
sizes, every frontier half-edge's place in its polygon is a sum along its
path from the root, so no list ranking is needed. `tree_walk` starts each
cycle after the longest half-edge of its root triangle. For use inside JAX,
`lepp.kernels.polygon_walk` gives the same cycles in the same CSR offsets
(starting at each cycle's smallest half-edge id), by list ranking.
"""

from __future__ import annotations

import numpy as np

from .._accel import blocks, halves, side_by_side
from ._trees import subtree_sums, tree_levels

__all__ = ["tree_walk"]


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

    **Arguments:** NumPy `links` `(T, 2)` int32 from `lepp.polygons._trees.tree_links`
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
    batches = [roots[s].astype(np.int64) for s in halves(roots.size, "tree walk")]  # a thread each (lepp._accel)
    ups = side_by_side([lambda b=b: _tree_sizes(links, b, longest, twins, frontier, T) for b in batches])
    offsets = np.zeros(roots.size + 1, np.int64)
    np.cumsum(np.concatenate([up[0] for up in ups]), out=offsets[1:])
    half_edges = np.empty(int(offsets[-1]), np.int32)
    poly_of = np.full(T, T, np.int32)
    firsts = np.cumsum([0] + [b.size for b in batches])
    side_by_side([lambda up=up, f=f: _tree_slots(up, offsets, f, half_edges, poly_of)
                  for up, f in zip(ups, firsts)])
    seen = sum(up[-2] for up in ups)
    ok = all(up[-1] for up in ups) and seen == int(np.count_nonzero(poly_of < T)) == int(np.count_nonzero(valid))
    del ups  # the levels, before the vertices are allocated
    vertices = np.zeros_like(half_edges)
    origin = triangles.reshape(-1)
    for b in blocks(half_edges.size if ok else 0):  # the origin of every half-edge (blocks: no intp copy of the ids;
        np.take(origin, half_edges[b], out=vertices[b])  # not for corrupt links: slots may be unwritten)
    return offsets, vertices, half_edges, poly_of, ok


def _tree_sizes(links, roots, longest, twins, frontier, limit):
    """Up pass of `tree_walk` for one batch of roots: `(k, L, own, paired, levels, firsts, size0, seen, ok)`,
    where `k` `(P,)` is every polygon's number of edges."""
    L = 3 * roots + longest[roots]
    own = frontier[L]
    paired = np.flatnonzero(~own)
    levels, seen, ok = tree_levels(links, np.concatenate([roots, twins[L[paired]] // 3]), limit)
    sizes, firsts = subtree_sums(levels, 1, every_level=False)
    size0 = sizes[0]
    P = roots.size
    k = size0[:P] + 2
    k[paired] += size0[P:]
    return k, L, own, paired, levels, firsts, size0, seen, ok


def _tree_slots(up, offsets, first, half_edges, poly_of) -> None:
    """Down pass of `tree_walk` for the batch `_tree_sizes` measured, its polygons numbered from
    `first`: writes their slots of `half_edges` and `poly_of`."""
    k, L, own, paired, levels, firsts, size0, _, _ = up
    P = k.size
    start = offsets[first : first + P]
    half_edges[start[own]] = L[own]
    # down: slot | polygon << 32 of every half-edge (frontier: written; link: the child's first)
    low = np.int64(0xFFFFFFFF)
    sp = np.concatenate([start + own, start[paired] + size0[:P][paired] + 1])
    sp |= (np.concatenate([np.arange(P), paired]) + first) << 32
    for (cur, x, link), s1 in zip(levels, firsts):
        poly_of[cur] = sp >> 32
        slots = np.empty((cur.size, 2), np.int64)
        slots[:, 0] = sp
        np.add(sp, s1 + 1, out=slots[:, 1])  # part(e1) has s1 + 1 half-edges
        slots = slots.ravel()
        edge = ~link
        half_edges[np.compress(edge, slots) & low] = ~np.compress(edge, x)
        sp = np.compress(link, slots)
