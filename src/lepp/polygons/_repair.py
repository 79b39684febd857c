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
  stops decreasing (differences below `2^-40 A` are ties).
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
import enum
import functools
from typing import Literal

import jax
import jax.numpy as jnp
import numpy as np

from .._accel import jit
from ..analysis import longest_edges_exact
from ..kernels import many_runs, per_half_edge, per_vertex_sums, run_code
from ..triangulation import double_areas, next_half_edge
from ._trees import subtree_sums, tree_levels, tree_links


__all__ = ["Repair", "REPAIR_NAMES", "Criterion", "RepairResult", "find_tips", "repair_barriers", "separate_remaining", "mark_cuts", "find_pinches",
           "find_barriers", "separate", "tree_members", "tree_roots", "subtree_areas", "subtree_areas_of_trees",
           "repair_candidates", "vertex_runs", "tips_at", "pinch_candidates"]

class Repair(str, enum.Enum):
    """The repair criterion (module docs); compares equal to its string value.

    - `MAX_AREA` (`"max-area"`): the paper's maximum-area criterion, the default;
    - `MIDDLE` (`"middle"`): the middle internal edge at each tip (Polylla's C++);
    - `NONE` (`"none"`): find the tips, cut nothing (polygons may be non-simple);
    - `POLYLLA` (`"polylla"`): the C++ reference's whole algorithm, polygon for
      polygon and in its order, its missed tips fixed (`lepp.polygons._polylla`;
      only `lepp.mesh` runs it, `repair_barriers` does not).
    """

    MAX_AREA = "max-area"
    MIDDLE = "middle"
    NONE = "none"
    POLYLLA = "polylla"

    @classmethod
    def parse(cls, value) -> "Repair":
        """`value` (a `Repair` or its string) as a `Repair`; `ValueError` naming the choices otherwise."""
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f"unknown repair criterion {value!r}; use {', '.join(repr(r.value) for r in cls)}") from None


#: The names the command line and the functions accept.
REPAIR_NAMES = tuple(r.value for r in Repair)

Criterion = Repair | Literal["max-area", "middle", "none", "polylla"]


def find_tips(points, triangles, twins, frontier) -> tuple[np.ndarray, np.ndarray]:
    """Barrier-edge tips and the barrier half-edge leaving each.

    A tip is a vertex with exactly one incident frontier edge (docs/algorithm.md).
    Every interior frontier edge leaves each of its endpoints once as a
    half-edge, so a tip has exactly one frontier out-half-edge, and it is not
    a boundary half-edge (a boundary vertex has at least two frontier edges;
    when only its boundary out-half-edge leaves it, it is no tip). This
    finds tips wherever a polygon's walk starts, which the C++ reference
    does not. `tips_at` over every interior frontier half-edge.

    **Arguments:** `points` `(V, 2)` (unused: the tips are topological),
    `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 real twins (boundary:
    `3T`), `frontier` `(3T,)` bool; NumPy or JAX arrays.

    **Returns:** `(tips, barrier)`: `(K,)` int32 sorted vertex ids and `(K,)`
    int64 half-edges `tip -> other end`. Host (NumPy), not jittable.
    """
    tw, fr = np.asarray(twins), np.asarray(frontier, dtype=bool)
    return tips_at(np.flatnonzero(fr & (tw < tw.shape[0])), np.asarray(triangles), tw, fr)


@jit
def repair_candidates(triangles, twins, frontier, region):
    """Where the repair can have work, from the region-level frontier (before any cut).

    - A *barrier half-edge* is an interior frontier half-edge (real twins:
      a constrained edge counts) with the same region on both sides. Every
      barrier edge of a polygon after cuts is one of them, and every tip is
      the origin of one (`tips_at`).
    - A *run start* is a corner (out-half-edge) whose edge is on the
      boundary or has another region across (`lepp.kernels._reductions.run_code`, as
      in `region_vertex_counts`). A region owns two runs of a vertex only
      where it has 4 or more run starts (3 on the boundary), and a polygon
      touches itself at a vertex (after cuts) only where its region has two
      fans there: such a vertex or an end of a barrier edge (two parts of one
      region fan are separated by the cuts on the tree path between them).
      See `pinch_candidates`.

    **Arguments:** `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 real
    twins, `frontier` `(3T,)` bool (no padding), `region` `(T,)` int32
    (padding `T`).

    **Returns:** `(barrier, code)`: `(3T,)` bool and the `(3T,)` int8
    `run_code` (`2 * run start + boundary`). Jittable.
    """
    nh = twins.shape[0]
    boundary = twins >= nh
    same = region[jnp.where(boundary, 0, twins) // 3] == per_half_edge(region)
    return frontier & ~boundary & same, run_code(twins, region)


@functools.partial(jit, static_argnums=0)
def vertex_runs(num_points: int, triangles, code):
    """Per vertex `2 * (run starts) + (on the boundary)`, and the run starts at the vertices with many runs.

    **Arguments:** `num_points` `V` (static), `triangles` `(T, 3)` int32,
    `code` `(3T,)` int8 from `repair_candidates`. **Returns:** `(packed,
    many)`: `(V,)` int32 (`lepp.kernels.per_vertex_sums`) and `(3T,)`
    bool, the run starts (corners) of the vertices where `many_runs` holds.
    One scatter-add (a scatter for a start corner per vertex cost as much
    again; `pinch_candidates` picks corners from `many`). Jittable.
    """
    packed = per_vertex_sums(jnp.zeros((num_points, 0), jnp.int8), triangles, code)  # only its length is used
    return packed, many_runs(packed)[triangles.reshape(-1)] & (code >= 2)


def tips_at(candidates, triangles, twins, frontier) -> tuple[np.ndarray, np.ndarray]:
    """The tips among the origins of the half-edges `candidates` (`repair_candidates`' barrier half-edges).

    Rotating clockwise around the origin from its barrier half-edge, a tip
    meets no other frontier half-edge and no boundary before coming back.

    **Arguments:** NumPy `candidates` `(B,)` int interior frontier
    half-edges, `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 real
    twins, `frontier` `(3T,)` bool. **Returns:** `(tips, barrier)` as
    `find_tips`. Host, not jittable.
    """
    nh = twins.shape[0]
    g = np.asarray(candidates, dtype=np.int64)
    tip = np.zeros(g.size, dtype=bool)
    idx, x = np.arange(g.size), g
    while idx.size:
        tw = twins[x]
        inner = tw < nh
        y = next_half_edge(np.where(inner, tw, 0))
        back = inner & (y == g[idx])
        tip[idx[back]] = True
        go = inner & ~back & ~frontier[y]
        idx, x = idx[go], y[go]
    g = g[tip]
    v = triangles.reshape(-1)[g]
    order = np.argsort(v, kind="stable")
    return v[order].astype(np.int32), g[order]


def pinch_candidates(packed, many, candidates, triangles, region) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices where a polygon may touch itself after cuts, one out-half-edge of each, and where they lie.

    A polygon touches itself at a vertex only where two of its fans meet, and
    fans of one polygon are fans of one region. Cuts do not make such a pair:
    the triangles of one run of a region around a vertex are a path of tree
    links, so the fans that cuts make of one run end in different polygons.
    So the candidates are the vertices where a region owns two runs (two of
    the run starts `many` from `vertex_runs` in one region, found by sorting
    `(vertex, region)` keys) and both ends of every barrier half-edge in
    `candidates` (a barrier edge splits a run into fans of one region without
    starting a run; see `repair_candidates`). The out-half-edge is the
    barrier half-edge itself at its origin, else the vertex's largest run
    start (`vertex_fans` may start anywhere).

    **Arguments:** NumPy or JAX `packed` `(V,)` and `many` `(3T,)` bool from
    `vertex_runs`, `candidates` `(B,)` int, `triangles` `(T, 3)` int32,
    `region` `(T,)` int32. **Returns:** `(vertices, start, boundary)`, `(n,)`
    each. Host, not jittable.
    """
    packed = np.asarray(packed)
    origin = triangles.reshape(-1)
    h = np.flatnonzero(np.asarray(many))
    v = origin.take(h)
    key = v.astype(np.int64) << 32 | np.asarray(region).take(h // 3)
    key.sort()
    twice = np.zeros(packed.shape[0], dtype=bool)
    twice[(key[1:][key[1:] == key[:-1]] >> 32)] = True  # a region with two runs there
    keep = twice[v]
    start = np.full(packed.shape[0], -1, dtype=np.int64)
    start[v[keep]] = h[keep]  # increasing h: the last (largest) stays
    g = np.asarray(candidates, dtype=np.int64)
    start[origin[g]] = g
    vertices = np.flatnonzero(start >= 0)
    return vertices, start[vertices], (packed[vertices] & 1) > 0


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
    """Clockwise candidate edges around every tip (`rot^-1(x) = next(twin(x))`)."""
    K = barrier.shape[0]
    cols, across = [], []  # candidate x per step, and twin(x) (the next step needs it anyway)
    x = barrier.copy()
    g = twins[x]
    active = np.ones(K, dtype=bool)
    while True:
        x = np.where(active, next_half_edge(g), -1)
        active &= x != barrier
        if not active.any():
            break
        x = np.where(active, x, -1)
        g = twins[np.where(active, x, 0)]
        cols.append(x)
        across.append(g)
    if not cols:
        return TipFans(np.full((K, 1), -1), np.full((K, 1), -1), np.zeros(K, np.int64))
    he = np.stack(cols, axis=1)
    ok = he >= 0
    t_here = he[ok] // 3
    t_next = np.stack(across, axis=1)[ok] // 3
    child = np.full(he.shape, -1, dtype=np.int64)
    child[ok] = np.where(parent[t_here] == t_next, t_here, t_next)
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
    sub = subtree_areas_of_trees(links, points, triangles, twins, longest, frontier,
                                 np.unique(tree_roots(parent, barrier // 3)))
    fans = tip_fans(twins, parent, barrier)  # the candidate cut edges of every tip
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


def separate_remaining(rr: RepairResult, candidates, pinch_sites, points, triangles, twins, frontier,
                       region) -> RepairResult:
    """After `repair_barriers`: cut the barrier edges left without tips, then the pinches, until none is left.

    Barrier edges first: pinches can be found once no barrier edge is left
    (`find_pinches`). Every round cuts with `separate`, marks the cuts in
    `frontier` (in place) and looks again.

    **Arguments:** `rr` from `repair_barriers`; `candidates` `(B,)` sorted
    barrier half-edges of the regions (`repair_candidates`); `pinch_sites`
    `(vertices, start, on_boundary)` from `pinch_candidates`; NumPy
    `points`, `triangles`, real `twins`, `frontier` `(3T,)` bool with the cuts
    of `rr` marked, `region` `(T,)`. **Returns:** `rr` with the new cuts added
    to `cut_half_edges` and its `parent` forest cut further (in place).
    """
    origin = triangles.reshape(-1)
    verts, start, on_boundary = pinch_sites
    # a tip has one region-level frontier edge (and is interior): a pinch there needs 3 cuts at it
    at_tip = np.zeros(points.shape[0], dtype=bool)
    at_tip[rr.tips] = True
    at_tip = at_tip[verts]
    candidates = candidates[candidates < twins[candidates]]  # one half-edge per edge
    parent = rr.parent
    while True:
        bar = find_barriers(candidates, twins, parent)
        if bar.size:
            pairs = [(int(g // 3), int(twins[g] // 3), {int(origin[g]), int(origin[next_half_edge(g)])})
                     for g in bar]
        else:
            c = rr.cut_half_edges
            ends = np.bincount(np.concatenate([origin[c], origin[next_half_edge(c)]]), minlength=points.shape[0])
            maybe = ~at_tip | (ends[verts] >= 3)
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
