"""Separation of what stays non-simple after the tip repair, on the host with NumPy.

Two kinds of non-simple polygon remain after the tips are gone
(`lepp.polygons._repair`), and `separate` splits both by cutting a tree
link on the path between two triangles that must not share a polygon:

- a region that wraps around other regions and closes on itself along a
  barrier edge with no tip (both ends on its outer walk): `find_barriers`;
- a polygon that touches itself at a single vertex (a *pinch*) without a
  barrier edge: two of its fans meet there (`find_pinches`, at the
  candidates of `lepp.polygons._tips.pinch_candidates`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..triangulation import next_half_edge
from ._repair import RepairResult, mark_cuts, subtree_areas, tree_roots, triangle_areas_of

__all__ = ["separate_remaining", "vertex_fans", "find_pinches", "find_barriers", "separate", "tree_members"]


def separate_remaining(rr: RepairResult, candidates, pinch_sites, points, triangles, twins, frontier,
                       region) -> RepairResult:
    """After `repair_barriers`: cut the barrier edges left without tips, then the pinches, until none is left.

    Barrier edges first: pinches can be found once no barrier edge is left
    (`find_pinches`). Every round cuts with `separate`, marks the cuts in
    `frontier` (in place) and looks again (for barrier edges, among those
    found the round before only).

    **Arguments:** `rr` from `repair_barriers`; `candidates` `(B,)` sorted
    barrier half-edges of the regions (`repair_candidates`); `pinch_sites`
    `(vertices, start, on_boundary, needed)` from `pinch_candidates` (only the
    vertices with the `needed` separators, barrier edges and cuts, are
    searched for pinches); NumPy
    `points`, `triangles`, real `twins`, `frontier` `(3T,)` bool with the cuts
    of `rr` marked, `region` `(T,)`. **Returns:** `rr` with the new cuts added
    to `cut_half_edges` and its `parent` forest cut further (in place).
    """
    origin = triangles.reshape(-1)
    verts, start, on_boundary, needed = pinch_sites
    barriers = candidates[candidates < twins[candidates]]  # one half-edge per edge
    left = barriers  # those that may still have one polygon on both sides: cuts only split polygons
    parent = rr.parent
    while True:
        bar = left = find_barriers(left, twins, parent)
        if bar.size:
            pairs = [(int(g // 3), int(twins[g] // 3), {int(origin[g]), int(origin[next_half_edge(g)])})
                     for g in bar]
        else:
            c = np.concatenate([barriers, rr.cut_half_edges])  # the separators: barrier edges and cuts
            separators = np.bincount(np.concatenate([origin[c], origin[next_half_edge(c)]]), minlength=points.shape[0])
            maybe = separators[verts] >= needed
            pinches = find_pinches(start[maybe], on_boundary[maybe], twins, frontier, region, parent)
            pairs = [(h1 // 3, h2 // 3, {int(origin[h1])}) for h1, h2 in pinches]
            if not pairs:
                return rr
        cuts = separate(pairs, points, triangles, twins, parent)
        mark_cuts(frontier, twins, cuts)
        rr = dataclasses.replace(rr, cut_half_edges=np.concatenate([rr.cut_half_edges, cuts]))


def vertex_fans(start, on_boundary, twins, frontier) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fan starts around vertices in clockwise cyclic order.

    **Arguments:** `start` `(n,)` one out-half-edge of each vertex,
    `on_boundary` `(n,)` bool (only these rotate to the end of their fan
    cycle first), NumPy `twins` `(3T,)` (real twins) and `frontier` `(3T,)`
    bool.

    **Returns:** `(fans, count, boundary)`: `(n, D)` int64 frontier
    out-half-edges of every vertex (`-1` padding), clockwise
    (`rot^-1(h) = next(twin(h))`); on the boundary they run from the
    counter-clockwise end to the boundary half-edge, and the cycle closes
    across the boundary. `(n,)` their number, `(n,)` bool whether the vertex
    is on the boundary.
    """
    nh = twins.shape[0]
    n = start.size
    start = np.asarray(start, dtype=np.int64)
    # counter-clockwise (rot(h) = twin(prev(h))) to the end of the fan cycle, or once around
    first = start.copy()
    idx = np.flatnonzero(on_boundary)
    while idx.size:
        tw = twins[next_half_edge(next_half_edge(first[idx]))]
        go = (tw < nh) & (tw != start[idx])
        idx = idx[go]
        first[idx] = tw[go]
    W = 4
    fans = np.full(n * W, -1, dtype=np.int64)  # (n, W) row-major, flat indices
    count = np.zeros(n, dtype=np.int64)
    boundary = np.zeros(n, dtype=bool)
    idx, x = np.arange(n), first
    while idx.size:
        f = frontier[x]
        rows = idx[f]
        c = count[rows]
        if c.size and c.max() >= W:
            fans = np.concatenate([fans.reshape(n, W), np.full((n, W), -1, np.int64)], axis=1).reshape(-1)
            W *= 2
        fans[rows * W + c] = x[f]
        count[rows] = c + 1
        tw = twins[x]
        end = tw >= nh
        if end.any():
            boundary[idx[end]] = True
            go = ~end
            tw, idx = tw[go], idx[go]
        y = next_half_edge(tw)
        go = y != first[idx]
        idx, x = idx[go], y[go]
    return fans.reshape(n, W)[:, : max(int(count.max(initial=1)), 1)], count, boundary


def find_pinches(start, on_boundary, twins, frontier, region, parent) -> list[tuple[int, int]]:
    """Pairs of fans of one polygon that meet at a vertex (pinches), once no barrier edge is left.

    Without barrier edges, neighbouring fans around a vertex belong to
    different polygons, so only interior vertices with at least four fans
    and boundary vertices with at least three can be pinches. The fans of
    the candidate `vertices` (`repair_candidates`) are listed clockwise by
    `vertex_fans`; two fans can share a polygon only if they share a region,
    and only then are their polygons (tree roots in `parent`) compared.

    **Arguments:** `start` `(n,)` one out-half-edge of each candidate vertex
    and `on_boundary` `(n,)` (`pinch_candidates`); NumPy `twins` `(3T,)`, `frontier` `(3T,)` bool (no padding),
    `region` `(T,)`, `parent` `(T,)` the forest after the cuts so far.

    **Returns:** list of `(h_first, h_again)` frontier half-edges leaving the
    same vertex in the same polygon, `h_first < h_again`, ordered by their
    clockwise distance around the vertex, then by `h_again`.
    """
    if not len(start):
        return []
    fans, c, boundary = vertex_fans(start, on_boundary, twins, frontier)
    keep = c >= np.where(boundary, 3, 4)
    fans, c = fans[keep], c[keep]
    D = fans.shape[1]
    ok = fans >= 0
    reg = np.sort(np.where(ok, region[np.where(ok, fans, 0) // 3], -1 - np.arange(D)), axis=1)  # padding: distinct
    dup = (reg[:, 1:] == reg[:, :-1]).any(axis=1)
    fans, c = fans[dup], c[dup]
    if not fans.size:
        return []
    ok = fans >= 0
    root = np.full(fans.shape, -1, dtype=np.int64)
    root[ok] = tree_roots(parent, fans[ok] // 3)
    found = []  # (lane, h_again, h_first)
    a = np.arange(D)
    for lane in range(1, D):
        other = (a[None, :] + lane) % np.maximum(c, 1)[:, None]
        cur = np.take_along_axis(fans, other, axis=1)
        same = ok & (lane < c[:, None]) & (np.take_along_axis(root, other, axis=1) == root) & (cur < fans)
        found += [(lane, int(h2), int(h1)) for h1, h2 in zip(cur[same], fans[same])]
    return [(h1, h2) for _, h2, h1 in sorted(found)]


def find_barriers(candidates, twins, parent) -> np.ndarray:
    """Barrier edges left after cuts: candidates with the same polygon on both sides.

    After tips are repaired some remain: a region can wrap around other
    regions and close on itself along a barrier edge whose two ends both lie
    on its outer walk (no tip). `candidates`: `(B,)` sorted barrier
    half-edges of the regions (`repair_candidates`), one per edge; the
    polygons are the trees of the forest `parent`. `(B',)` int64.
    """
    candidates = np.asarray(candidates, dtype=np.int64)
    if not candidates.size:
        return candidates
    same = tree_roots(parent, candidates // 3) == tree_roots(parent, twins[candidates] // 3)
    return candidates[same]


def separate(pairs, points, triangles, twins, parent) -> np.ndarray:
    """Cut tree links so that the two triangles of every pair end in different polygons.

    **Arguments:** `pairs`: list of `(x, y, avoid)`: triangles `x`, `y` of one
    polygon and a set of vertex ids whose incident edges must not be cut (a
    cut at the pinch vertex, or at an end of a barrier edge, would leave the
    polygon touching itself there). `twins` `(3T,)` (real twins); `parent`
    (the forest) is modified in place.

    On the tree path from `x` to `y`, the cut is the allowed link that best
    balances the two parts, in the spirit of the max-area criterion:
    smallest `|min(A1, A2) - A / 2|`.

    **Returns:** `(C,)` int64, one half-edge of every cut edge.
    """
    cuts = []
    for x, y, avoid in pairs:
        path1, path2 = _ancestors(parent, x), _ancestors(parent, y)
        if path1[-1] != path2[-1]:
            continue  # an earlier cut already separated them
        common = set(path2)
        lca_i = next(i for i, t in enumerate(path1) if t in common)
        lca = path1[lca_i]
        path = path1[: lca_i + 1] + path2[: path2.index(lca)][::-1]
        members = tree_members(parent, twins, path1[-1])
        local = {int(t): i for i, t in enumerate(members)}
        sub = subtree_areas(np.array([local[int(parent[t])] for t in members]),
                            triangle_areas_of(points, triangles, members))
        A = sub[local[path1[-1]]]
        best, best_score = None, np.inf
        for a, b in zip(path, path[1:]):
            child = a if parent[a] == b else b
            he = _shared_half_edge(triangles, child, int(parent[child]))
            ends = {int(triangles[he // 3, he % 3]), int(triangles[he // 3, (he % 3 + 1) % 3])}
            if ends & avoid:
                continue
            S = sub[local[child]]
            score = abs(min(S, A - S) - A / 2)
            if score < best_score:
                best, best_score = (child, he), score
        if best is None:  # every link touches an avoided vertex: cut the middle one
            a, b = path[len(path) // 2 - 1], path[len(path) // 2]
            child = a if parent[a] == b else b
            best = (child, _shared_half_edge(triangles, child, int(parent[child])))
        parent[best[0]] = best[0]
        cuts.append(best[1])
    return np.array(cuts, dtype=np.int64)


def tree_members(parent: np.ndarray, twins: np.ndarray, root: int) -> np.ndarray:
    """The triangles of the tree of `root` in the forest `parent`, sorted, `(n,)` int64.

    Found level by level down from the root: a tree link joins neighbours, so
    the children of `t` are the neighbours whose parent is `t`.
    """
    nh = twins.shape[0]
    level, found = np.array([root], dtype=np.int64), []
    while level.size:
        found.append(level)
        t = np.repeat(level, 3)
        n = twins[3 * t + np.tile(np.arange(3), level.size)]
        inner = n < nh
        n, t = n[inner] // 3, t[inner]
        level = n[parent[n] == t].astype(np.int64)
    return np.sort(np.concatenate(found))


def _ancestors(parent, t):
    out = [t]
    while parent[t] != t:
        t = int(parent[t])
        out.append(t)
    return out


def _shared_half_edge(triangles, t, s) -> int:
    a = set(triangles[s].tolist())
    for j in range(3):
        if triangles[t, j] in a and triangles[t, (j + 1) % 3] in a:
            return 3 * t + j
    raise AssertionError("triangles are not adjacent")
