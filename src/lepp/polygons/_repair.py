"""Repair of non-simple polygons (paper, Section 3.3), on the host with NumPy.

A terminal-edge region is a tree of triangles: every triangle but the root
points to its parent across its longest edge (`region_parents`), and those
links are exactly the region's non-frontier edges. Turning a non-frontier
edge into a frontier edge cuts one link and splits the polygon in two; the
area of the part cut off is the child's *subtree area*.

Barrier-edge tips are vertices with exactly one incident frontier edge. At a
tip, the candidate edges are the internal edges incident to it, taken
clockwise from the barrier edge, and the criterion (`lepp.polygons._criteria`)
picks one.

Every round takes one tip per polygon that still has tips, for all such
polygons at once, so the cost is (rounds) x (vectorised work over tips), with
rounds = the largest number of tips in one polygon. What is left after the
tips (barrier edges without tips, pinches) is separated by
`lepp.polygons._separate`.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from ..analysis import longest_edges_exact
from ..triangulation import double_areas, next_half_edge
from ._criteria import Criterion, Repair
from ._tips import find_tips
from ._trees import subtree_sums, tree_levels, tree_links

__all__ = ["RepairResult", "repair_barriers", "mark_cuts", "tree_roots", "subtree_areas", "subtree_areas_of_trees",
           "triangle_areas_of", "TipFans", "tip_fans", "choose_split", "delta_areas"]


def tree_roots(parent: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Root of each of `nodes` in the forest `parent` (a root is its own parent), `parent`'s dtype.

    Each step follows the links of the nodes not at their root yet only.
    """
    r = parent[np.asarray(nodes)]
    idx = np.flatnonzero(parent[r] != r)
    while idx.size:
        up = parent[r[idx]]
        r[idx] = up
        idx = idx[parent[up] != up]
    return r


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
    """Area of the triangles `idx` only, `(len(idx),)` float64 (host).

    Their corners are gathered as rows of `points` (`3 len(idx)` points, not
    the x and y columns of all `V`), then `double_areas` does the arithmetic
    of `_signed_double_areas`, bit for bit.
    """
    rows = np.asarray(triangles).take(idx, axis=0)  # `take`, not fancy indexing of rows (docs/performance.md)
    c = np.asarray(points).take(rows.reshape(-1), axis=0)
    return double_areas(*(np.ascontiguousarray(c[j::3, d], dtype=np.float64) for d in (0, 1) for j in range(3))) / 2


def subtree_areas_of_trees(links, points, triangles, twins, longest, frontier, roots) -> np.ndarray:
    """Subtree areas in the trees of the region `roots` only, 0 elsewhere, `(T,)` float64.

    The trees are listed level by level from the links (`lepp.polygons._trees`), and
    triangle areas are computed for their triangles only. Every sum is the
    one `subtree_areas` makes on the forest `region_parents` to the last bit:
    a node's weight plus its children's subtrees, added in child-id order
    (a paired root's children are its `e1`, `e2` children and its partner).

    **Arguments:** NumPy `links` `(T, 2)` int32 (`tree_links` on the
    region-level `frontier`, no cuts), `points`, `triangles`, real `twins`,
    `longest` `(T,)`, `frontier` `(3T,)` bool, `roots` `(R,)` distinct region
    roots.
    """
    T = links.shape[0]
    roots = np.asarray(roots, dtype=np.int64)
    L = 3 * roots + longest[roots]
    paired = np.flatnonzero(~frontier[L])
    levels, _, _ = tree_levels(links, np.concatenate([roots, twins[L[paired]] // 3]), T)
    nodes = np.concatenate([lv[0] for lv in levels]) if levels else np.zeros(0, np.int32)
    w = triangle_areas_of(points, triangles, nodes)
    bounds = np.cumsum([lv[0].size for lv in levels])
    weights = np.split(w, bounds[:-1])
    totals, _ = subtree_sums(levels, weights)
    sub = np.zeros(T, dtype=np.float64)
    if not levels:
        return sub
    sub[nodes] = np.concatenate(totals)
    # a paired root: w + ((c1 + c2) + partner), its children in id order (0 for a frontier e1 / e2)
    child = levels[0][1].reshape(-1, 2)[paired]
    ids = np.sort(np.column_stack([np.maximum(child, -1), twins[L[paired]] // 3]), axis=1)
    vals = np.where(ids >= 0, sub[np.maximum(ids, 0)], 0.0)
    sub[roots[paired]] = weights[0][paired] + ((vals[:, 0] + vals[:, 1]) + vals[:, 2])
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
    """Clockwise candidate edges around every tip (`rot^-1(x) = next(twin(x))`).

    Each step rotates only the tips whose fan has not come back to their barrier half-edge yet.
    """
    K = barrier.shape[0]
    steps = []  # (tips, candidate x, twin(x)) of every step: the next step needs twin(x) anyway
    rows = np.arange(K)
    g = twins[barrier]
    while True:
        x = next_half_edge(g)
        go = x != barrier[rows]
        rows, x = rows[go], x[go]
        if not rows.size:
            break
        g = twins[x]
        steps.append((rows, x, g))
    D = max(len(steps), 1)
    he = np.full((K, D), -1, dtype=np.int64)
    child = np.full((K, D), -1, dtype=np.int64)
    count = np.zeros(K, dtype=np.int64)
    for d, (r, x, g) in enumerate(steps):
        t_here, t_next = x // 3, g // 3
        he[r, d] = x
        child[r, d] = np.where(parent[t_here] == t_next, t_here, t_next)
        count[r] = d + 1
    return TipFans(he, child, count)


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
    # first i where delta stops decreasing: delta[i + 1] >= delta[i]; differences below the rounding of
    # the subtree sums (2^-40 A) are ties, so that an exact tie (a mirror-symmetric polygon) does not
    # depend on the order of the sums, i.e. on the triangle numbering
    stops = np.zeros_like(ok)
    stops[:, :-1] = (delta[:, 1:] >= delta[:, :-1] - a * 2.0**-40) & ok[:, 1:]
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
                    criterion: Criterion = "max-area", *, found=None, links=None, longest=None) -> RepairResult:
    """Split every polygon with barrier-edge tips until none remains.

    **Arguments:** NumPy arrays: `points` `(V, 2)`, `triangles` `(T, 3)`, `twins` `(3T,)` (real
    twins), `frontier` `(3T,)` bool, `valid` `(T,)` bool, `parent` `(T,)` tree
    links from `region_parents`, `region` `(T,)` region ids; `criterion` as
    in the module docs (`"none"` finds tips and cuts nothing). Triangle and
    subtree areas are computed only for the regions that hold tips.
    `found`: `(tips, barrier)` if already known (`find_tips`, `tips_at`);
    `links` `(T, 2)` and `longest` `(T,)` (`lepp.polygons._trees.tree_links` on this
    `frontier`, `longest_edges`) if already known.
    """
    criterion = Repair.parse(criterion)
    if criterion == "polylla":
        raise ValueError("repair 'polylla' is a whole-mesh mode (its own labels and walk order): use lepp.mesh")
    parent = np.array(parent, dtype=np.int64)  # a copy: the cuts write to it
    tips, barrier = found if found is not None else find_tips(points, triangles, twins,
                                                               frontier & np.repeat(valid, 3))
    if criterion == "none" or tips.size == 0:
        return RepairResult(parent, np.zeros(0, np.int64), tips, barrier)
    if links is None:
        longest = longest_edges_exact(points, triangles)
        links = np.asarray(tree_links(jnp.asarray(triangles), jnp.asarray(twins, dtype=jnp.int32), jnp.asarray(longest),
                                      jnp.asarray(frontier)))
    tip_tri = barrier // 3
    polygons = np.unique(tree_roots(parent, tip_tri), return_index=True, return_counts=True)  # the first round's
    sub = subtree_areas_of_trees(links, points, triangles, twins, longest, frontier, polygons[0])
    fans = tip_fans(twins, parent, barrier)  # the candidate cut edges of every tip
    origin = triangles.reshape(-1)
    cuts = []
    open_ = np.ones(tips.size, dtype=bool)
    while open_.any():
        rows = np.flatnonzero(open_)
        if polygons is None:  # the cuts of the round before moved the roots
            polygons = np.unique(tree_roots(parent, tip_tri[rows]), return_index=True, return_counts=True)
        uroot, first, b = polygons
        polygons = None
        rows = rows[first]  # one tip per polygon this round
        col = choose_split(fans, rows, sub, sub[uroot], b, criterion)
        he = fans.half_edges[rows, col]
        child = fans.child[rows, col]
        s = sub[child]
        # cut: the child's subtree becomes its own polygon
        up = parent[child]
        parent[child] = child
        cur, val = up, s
        while cur.size:  # one cut per polygon: the paths up are disjoint, no repeated index
            sub[cur] -= val
            nxt = parent[cur]
            keep = nxt != cur
            cur, val = nxt[keep], val[keep]
        cuts.append(he)
        # a cut edge resolves its tip, and the tip at its far end if any (tips are sorted)
        ends = np.concatenate([origin[he], origin[next_half_edge(he)]])
        at = np.minimum(np.searchsorted(tips, ends), tips.size - 1)
        open_[at[tips[at] == ends]] = False
    return RepairResult(parent, np.concatenate(cuts), tips, barrier)


def mark_cuts(frontier: np.ndarray, twins: np.ndarray, cuts: np.ndarray) -> None:
    """Make the cut half-edges and their twins frontier, in place (NumPy)."""
    frontier[cuts] = True
    tw = twins[cuts]
    frontier[tw[tw < twins.shape[0]]] = True
