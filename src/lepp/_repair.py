"""Repair of non-simple polygons (paper, Section 3.3), on the host with NumPy.

A terminal-edge region is a tree of triangles: every triangle but the root
points to its parent across its longest edge (`region_parents`), and those
links are exactly the region's non-frontier edges. Turning a non-frontier
edge into a frontier edge cuts one link and splits the polygon in two; the
area of the part cut off is the child's *subtree area*.

Barrier-edge tips are vertices with exactly one incident frontier edge. At a
tip, the candidate edges are the internal edges incident to it, taken
clockwise from the barrier edge. Criteria:

- `"max-area"` (the paper, Definitions 3.1-3.2): with `A` the polygon's area
  and `b` its number of tips, `A_opt = A / (b + 1)`; walk the candidates
  computing `dA = |min(A1, A2) - A_opt|` and take the last one before `dA`
  stops decreasing.
- `"middle"` (the Polylla C++ code): the middle candidate, index `m // 2`
  of `m` candidates.

Every round takes one tip per polygon that still has tips, for all such
polygons at once, so the cost is (rounds) x (vectorised work over tips), with
rounds = the largest number of tips in one polygon.

Two other kinds of non-simple polygon remain after the tips are gone, and
`separate` splits both by cutting a tree link on the path between two
triangles that must not share a polygon:

- a region that wraps around other regions and closes on itself along a
  barrier edge with no tip (both ends on its outer walk);
- a polygon that touches itself at a single vertex (a *pinch*) without a
  barrier edge: two of its fans meet there.
"""

from __future__ import annotations

import dataclasses
from typing import Literal

import jax
import jax.numpy as jnp
import numpy as np

from ._fans import next_half_edge
from ._triangulation import _signed_double_areas


__all__ = ["RepairResult", "find_tips", "repair_barriers", "find_pinches", "find_barriers", "separate", "tree_roots", "subtree_areas"]

Criterion = Literal["max-area", "middle", "none"]


@jax.jit
def frontier_out_edges(points: jax.Array, triangles: jax.Array, frontier: jax.Array):
    """Frontier half-edges leaving every vertex: how many, and the largest id.

    **Arguments:** `points` `(V, 2)` (only its length is used), `triangles`
    `(T, 3)` int32, `frontier` `(3T,)` bool (padding half-edges False).

    **Returns:** `(count, last)`, both `(V,)` int32 (`last` is -1 where
    `count == 0`). Jittable.
    """
    V = points.shape[0]
    origin = triangles.reshape(-1)
    h = jnp.arange(origin.shape[0], dtype=jnp.int32)
    count = jax.ops.segment_sum(frontier.astype(jnp.int32), origin, num_segments=V)
    last = jax.ops.segment_max(jnp.where(frontier, h, -1), origin, num_segments=V)
    return count, jnp.maximum(last, -1)


def find_tips(points, triangles, twins, frontier) -> tuple[np.ndarray, np.ndarray]:
    """Barrier-edge tips and the barrier half-edge leaving each.

    A tip is a vertex with exactly one incident frontier edge (DESIGN.md).
    Every interior frontier edge leaves each of its endpoints once as a
    half-edge, so a tip has exactly one frontier out-half-edge, and it is not
    a boundary half-edge (a boundary vertex has at least two frontier edges;
    when only its boundary out-half-edge leaves it, it is no tip). This
    finds tips wherever a polygon's walk starts, which the C++ reference
    does not. Arrays may live on the device (JAX) or the host (NumPy).

    **Returns:** `(tips, barrier)`: `(K,)` int32 sorted vertex ids and `(K,)`
    int64 half-edges `tip -> other end`.
    """
    count, last = frontier_out_edges(jnp.asarray(points), jnp.asarray(triangles), jnp.asarray(frontier))
    count, last = np.asarray(count), np.asarray(last)
    tips = np.flatnonzero(count == 1)
    barrier = last[tips].astype(np.int64)
    tw = np.asarray(twins)
    inner = tw[barrier] < tw.shape[0]
    return tips[inner].astype(np.int32), barrier[inner]


def tree_roots(parent: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Root of each of `nodes` in the forest `parent` (a root is its own parent)."""
    r = nodes.copy()
    while True:
        p = parent[r]
        if np.array_equal(p, r):
            return r
        r = p


def _depths(parent: np.ndarray) -> np.ndarray:
    """Depth of every node (links to its root) by pointer doubling."""
    n = parent.shape[0]
    node = np.arange(n)
    anc = parent.copy()
    depth = (anc != node).astype(np.int64)
    while True:
        moving = anc[anc] != anc
        if not moving.any():
            return depth
        depth = depth + np.where(moving, depth[anc], 0)
        anc = np.where(moving, anc[anc], anc)


def subtree_areas(parent: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Sum of `weight` over each node's subtree in the forest `parent`, `(n,)` float64."""
    n = parent.shape[0]
    depth = _depths(parent)
    sub = weight.astype(np.float64).copy()
    order = np.argsort(-depth, kind="stable")
    bounds = np.flatnonzero(np.diff(depth[order])) + 1
    for chunk in np.split(order, bounds):
        if depth[chunk[0]] == 0:
            break
        sub += np.bincount(parent[chunk], weights=sub[chunk], minlength=n)
    return sub


def triangle_areas_of(points, triangles, idx) -> np.ndarray:
    """Area of the triangles `idx` only, `(len(idx),)` float64 (host)."""
    return _signed_double_areas(points, triangles[idx]) / 2


def _subtree_areas_of_regions(parent, points, triangles, region, seeds) -> np.ndarray:
    """Subtree areas (`subtree_areas`) in the regions of the `seeds` triangles; 0 elsewhere.

    Triangle areas are computed for those regions only.
    """
    T = parent.shape[0]
    wanted = np.zeros(T + 1, dtype=bool)
    wanted[region[seeds]] = True
    sel = np.flatnonzero(wanted[np.minimum(region, T)])
    local = np.full(T, -1, dtype=np.int64)
    local[sel] = np.arange(sel.size)
    sub = np.zeros(T, dtype=np.float64)
    sub[sel] = subtree_areas(local[parent[sel]], triangle_areas_of(points, triangles, sel))
    return sub


@dataclasses.dataclass(frozen=True)
class TipFans:
    """Candidate split edges around each tip, clockwise from its barrier edge.

    - `half_edges`: `(K, D)` int64 out-half-edges of the tip (`-1` padding).
    - `child`: `(K, D)` int64, the triangle on the far side of the tree link
      that each candidate edge is (its subtree is what the cut removes).
    - `count`: `(K,)` int64 number of candidates `m` per tip.
    """

    half_edges: np.ndarray
    child: np.ndarray
    count: np.ndarray


def tip_fans(twins: np.ndarray, parent: np.ndarray, barrier: np.ndarray) -> TipFans:
    """Clockwise candidate edges around every tip (`rot^-1(x) = next(twin(x))`)."""
    K = barrier.shape[0]
    cols = []
    x = barrier.copy()
    active = np.ones(K, dtype=bool)
    while True:
        x = np.where(active, next_half_edge(twins[np.where(active, x, 0)]), -1)
        active &= x != barrier
        if not active.any():
            break
        cols.append(np.where(active, x, -1))
    he = np.stack(cols, axis=1) if cols else np.full((K, 1), -1)
    ok = he >= 0
    t_here = np.where(ok, he // 3, 0)
    t_next = np.where(ok, twins[np.where(ok, he, 0)] // 3, 0)
    child = np.where(parent[t_here] == t_next, t_here, t_next)
    child = np.where(ok, child, -1)
    return TipFans(he, child, ok.sum(axis=1))


def choose_split(fans: TipFans, rows: np.ndarray, sub: np.ndarray, area: np.ndarray,
                 tips_in_polygon: np.ndarray, criterion: Criterion) -> np.ndarray:
    """Column of the chosen candidate for each tip in `rows`.

    `area` and `tips_in_polygon` are the current polygon area `A` and tip
    count `b` of each row's polygon.
    """
    m = fans.count[rows]
    if criterion == "middle":
        return m // 2
    child = fans.child[rows]
    ok = child >= 0
    s = np.where(ok, sub[np.where(ok, child, 0)], 0.0)
    a = area[:, None]
    opt = a / (tips_in_polygon[:, None] + 1.0)
    delta = np.abs(np.minimum(s, a - s) - opt)
    # first i where delta stops decreasing: delta[i + 1] >= delta[i]
    stops = np.zeros_like(ok)
    stops[:, :-1] = (delta[:, 1:] >= delta[:, :-1]) & ok[:, 1:]
    stops |= ~np.concatenate([ok[:, 1:], np.zeros((ok.shape[0], 1), bool)], axis=1)  # last candidate
    return np.argmax(stops, axis=1)


def delta_areas(fans: TipFans, row: int, sub: np.ndarray, area: float, b: int) -> np.ndarray:
    """`dA` of every candidate of one tip (for inspection and tests)."""
    m = int(fans.count[row])
    s = sub[fans.child[row, :m]]
    return np.abs(np.minimum(s, area - s) - area / (b + 1))


@dataclasses.dataclass(frozen=True)
class RepairResult:
    """What the barrier repair did.

    - `parent`: `(T,)` int64 tree links after the cuts (a cut child is its own root).
    - `cut_half_edges`: `(C,)` int64, one half-edge of every edge turned frontier.
    - `tips`: `(K,)` int32 barrier-edge tips found before repair.
    - `barrier`: `(K,)` int64 barrier half-edge leaving each tip.
    """

    parent: np.ndarray
    cut_half_edges: np.ndarray
    tips: np.ndarray
    barrier: np.ndarray


def repair_barriers(points, triangles, twins, frontier, valid, parent, region,
                    criterion: Criterion = "max-area") -> RepairResult:
    """Split every polygon with barrier-edge tips until none remains.

    **Arguments:** NumPy arrays: `points` `(V, 2)`, `triangles` `(T, 3)`, `twins` `(3T,)` (real
    twins), `frontier` `(3T,)` bool, `valid` `(T,)` bool, `parent` `(T,)` tree
    links from `region_parents`, `region` `(T,)` region ids; `criterion` as
    in the module docs (`"none"` finds tips and cuts nothing). Triangle and
    subtree areas are computed only for the regions that hold tips.
    """
    if criterion not in ("max-area", "middle", "none"):
        raise ValueError(f"unknown repair criterion {criterion!r}; use 'max-area', 'middle' or 'none'")
    parent = np.asarray(parent).astype(np.int64).copy()
    tips, barrier = find_tips(points, triangles, twins, frontier & np.repeat(valid, 3))
    if criterion == "none" or tips.size == 0:
        return RepairResult(parent, np.zeros(0, np.int64), tips, barrier)
    fans = tip_fans(twins, parent, barrier)
    sub = _subtree_areas_of_regions(parent, points, triangles, region, barrier // 3)
    origin = triangles.reshape(-1)
    tip_tri = barrier // 3
    cuts = []
    open_ = np.ones(tips.size, dtype=bool)
    while open_.any():
        rows = np.flatnonzero(open_)
        root = tree_roots(parent, tip_tri[rows])
        uroot, first, b = np.unique(root, return_index=True, return_counts=True)
        rows = rows[first]  # one tip per polygon this round
        col = choose_split(fans, rows, sub, sub[uroot], b, criterion)
        he = fans.half_edges[rows, col]
        child = fans.child[rows, col]
        s = sub[child]
        # cut: the child's subtree becomes its own polygon
        up = parent[child]
        parent[child] = child
        cur, val = up, s
        while cur.size:
            np.subtract.at(sub, cur, val)
            nxt = parent[cur]
            keep = nxt != cur
            cur, val = nxt[keep], val[keep]
        cuts.append(he)
        # a cut edge resolves its tip, and the tip at its far end if any
        resolved = np.zeros(len(points), dtype=bool)
        resolved[origin[he]] = True
        resolved[origin[next_half_edge(he)]] = True
        open_ &= ~resolved[tips]
    return RepairResult(parent, np.concatenate(cuts), tips, barrier)


def find_pinches(triangles, twins, frontier, group, succ, num_points: int, among=None) -> list[tuple[int, int]]:
    """Pairs of fans of one polygon that meet at a vertex (pinches), after barrier repair.

    The fans around a vertex form a cycle of frontier out-half-edges (their
    starts): clockwise from fan start `g`, the next fan's start is
    `succ[twin[g]]`, or, on the boundary, `succ[b]` for the boundary
    half-edge `b` ending at the vertex. Without barrier edges, neighbouring
    fans belong to different polygons, so only vertices with at least three
    fans can be pinches; their cycles are scanned lane by lane.

    **Arguments:** NumPy `triangles` `(T, 3)`, `twins` `(3T,)`, `frontier`
    `(3T,)` bool (no padding), `group` `(T,)` polygon ids, `succ` `(3T,)` walk
    successors (`walk_successors`), `num_points`; `among`: optional `(3T,)`
    bool mask restricting the search to the vertices of these half-edges.

    **Returns:** list of `(h_first, h_again)` frontier half-edges leaving the
    same vertex in the same polygon, `h_first < h_again`.
    """
    nh = twins.shape[0]
    origin = triangles.reshape(-1)
    fr = np.flatnonzero(frontier)
    fans = np.bincount(origin[fr], minlength=num_points)
    bnd = fr[twins[fr] >= nh]
    b_in = np.full(num_points, -1, dtype=np.int64)
    b_in[origin[next_half_edge(bnd)]] = bnd
    on_boundary = b_in >= 0

    def clockwise(g):
        tw = twins[g]
        return succ[np.where(tw < nh, tw, b_in[origin[g]])]

    v = origin[fr]
    keep = fans[v] >= np.where(on_boundary[v], 3, 4)
    if among is not None:
        near = np.zeros(num_points, dtype=bool)
        near[origin[among]] = True
        keep &= near[v]
    start = fr[keep]
    cur = clockwise(start)
    pairs = []
    for _ in range(int(fans.max(initial=0))):
        if not start.size:
            break
        same = (group[cur // 3] == group[start // 3]) & (cur < start)
        if same.any():
            pairs.extend(zip(cur[same].tolist(), start[same].tolist()))
        going = cur != start
        start, cur = start[going], clockwise(cur[going])
    return pairs


def find_barriers(twins, frontier, group, among=None) -> np.ndarray:
    """Frontier half-edges with the same polygon on both sides (barrier edges), one per edge.

    After tips are repaired some remain: a region can wrap around other
    regions and close on itself along a barrier edge whose two ends both lie
    on its outer walk (no tip). `among`: optional `(3T,)` bool mask to search
    within. `(B,)` int64.
    """
    nh = twins.shape[0]
    fr = np.flatnonzero(frontier if among is None else frontier & among)
    tw = twins[fr]
    inner = tw < nh
    fr, tw = fr[inner], tw[inner]
    same = (group[fr // 3] == group[tw // 3]) & ((fr < tw) | (among is not None))
    fr, tw = fr[same], tw[same]
    return np.unique(np.minimum(fr, tw)) if among is not None else fr


def separate(pairs, points, triangles, twins, parent, group) -> np.ndarray:
    """Cut tree links so that the two triangles of every pair end in different polygons.

    **Arguments:** `pairs`: list of `(x, y, avoid)`: triangles `x`, `y` of one
    polygon and a set of vertex ids whose incident edges must not be cut (a
    cut at the pinch vertex, or at an end of a barrier edge, would leave the
    polygon touching itself there). `parent` (the forest) is modified in
    place; `group` is the polygon id of every triangle before these cuts.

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
        members = np.flatnonzero(group == group[x])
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
