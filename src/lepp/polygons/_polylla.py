"""`repair="polylla"`: the C++ reference (Polylla-DCEL) polygon for polygon, the polygons it leaves non-simple fixed.

The reference's conventions (docs/algorithm.md, section 6):

- half-edge `3t + j` runs from `triangles[t, j]` to `triangles[t, (j + 1) % 3]`;
- the longest edge of a triangle is decided on plain float64 squared
  lengths, an exact tie going to the first of `j = 0, 1, 2`
  (`reference_longest`; lepp's own rule, exact with vertex-id ties, is
  left to the other modes);
- frontier: a boundary (or constrained) edge, or the longest edge of
  neither triangle. Seeds: the terminal half-edges `e < twin(e)` and the
  boundary half-edges that are their triangle's longest edge, one per
  terminal-edge region, walked in ascending order;
- a polygon's walk starts at the first frontier half-edge met rotating
  clockwise (`rot^-1(h) = next(twin(h))`) around the seed's origin, from
  the seed itself, and after each frontier half-edge takes the first
  frontier half-edge clockwise around its end (the boundary walk of
  `lepp.kernels.polygon_walk` and `tree_walk`: only the start differs);
- a barrier-edge tip shows in a walk as a half-edge followed by its own
  twin. The reference looks for that from the walk's second half-edge on,
  so a tip at the end of the first half-edge is missed. A polygon where it
  finds tips is repaired: **all** its tips are cut in one pass, in walk
  order, each at its middle edge (`_Walker.middle_edges`), and the pieces
  are walked from the cut half-edges popped off a stack (`t1, twin(t1)`
  pushed per cut, so the last cut's twin comes first), skipping those that
  lie on a piece already walked, each piece starting at the half-edge it
  was found from;
- the polygons are emitted region by region in seed order (a repaired one
  as its pieces, in the order they were walked): `PolygonMesh` keeps that
  order, so an OFF file lists them as the reference does.

Where the reference leaves a polygon non-simple, lepp cuts it into simple
pieces and puts them where that polygon was: at a missed tip the same way
(middle edge, pieces off a stack); where no tip is left (a barrier edge
without tips, or a pinch) as its other modes do (`separate`, pieces in walk
order). `PolyllaFixes` reports them, with the counts the reference itself
prints.

Regions are independent (every tip's fan lies in one region), so every
step is vectorised over all polygons at once; the only loops are over the
tips of one polygon (rounds: the `r`-th tip of every polygon together,
because a cut at one tip can be the frontier edge the next one starts
from), over rotation steps around a vertex and over the rare polygons that
`separate` cuts.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from ..analysis import labels_and_regions
from ..errors import ErrorCode, MeshError, raise_on_error
from ..kernels import EdgeLabel, is_frontier
from ..triangulation import Triangulation, next_half_edge, normalization_exponent, scaled
from ._boundary import tree_walk
from ._csr import polygon_rings, ranks
from ._repair import mark_cuts
from ._separate import separate
from ._trees import cut_links, tree_links

__all__ = ["PolyllaFixes", "polylla_fields", "reference_longest"]


@dataclasses.dataclass(frozen=True)
class PolyllaFixes:
    """What lepp changed of the reference's output, and the reference's own counts.

    - `count`: the number of reference polygons lepp fixed (the reference
      leaves them non-simple).
    - `polygons`: `(F,)` int32 ascending ids of the output polygons that
      replace them (each fixed polygon is cut into two or more, in its place).
    - `tips`: `(n,)` int32 sorted, the tips the reference misses (at the end
      of a walk's first half-edge, which it does not look at): cut as it cuts
      the others. The rarer fixed polygons without a missed tip (a barrier
      edge without tips, or a vertex touched twice) are cut as lepp's other
      modes cut them (`lepp.polygons.separate`).
    - `reference`: the counts of the reference's statistics JSON for this
      triangulation, as it computes them (Python ints): `n_polygons`,
      `n_barrier_edge_tips` (the tips it finds), `n_polygons_to_repair`,
      `n_polygons_added_after_repair`.
    """

    count: int
    polygons: np.ndarray
    tips: np.ndarray
    reference: dict


def reference_longest(points, triangles) -> np.ndarray:
    """The reference's longest edge of every triangle, `(T,)` int32 local index.

    Squared lengths `dx * dx + dy * dy` in float64 (float32 points widen
    exactly), compared as they are: an exact tie goes to the first of
    `j = 0, 1, 2`, so ties depend on the triangles' vertex order (NumPy's
    `argmax`). **Arguments:** `points` `(V, 2)`, `triangles` `(T, 3)` int. Host.
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles)
    x, y = p[:, 0][t], p[:, 1][t]
    dx = x - np.roll(x, -1, axis=1)
    dy = y - np.roll(y, -1, axis=1)
    return np.argmax(dx * dx + dy * dy, axis=1).astype(np.int32)


def polylla_fields(tri: Triangulation, num_triangles: int, timed) -> dict:
    """The reference's polygon mesh of `tri`, as the `PolygonMesh` fields it fills.

    **Arguments:** `tri` a `Triangulation` (padded or not: padding triangles
    are in no polygon); `num_triangles` the unpadded `T` (the per-triangle
    and per-half-edge fields are trimmed to it); `timed(phase)` a context
    manager that times a phase (`lepp.mesh` passes its own; the phases are
    `labels_regions`, `repair`, the reference's walks and cuts, and `fixes`).

    **Returns:** a dict with `offsets` `(P + 1,)` int64, `vertices` `(N,)`
    int32, `half_edges` `(N,)` int32 (the triangulation half-edge of every
    polygon edge), `polygon_of_triangle` `(T,)` int32, `region_of_triangle`
    `(T,)` int32, `labels` `(3T,)` int8 (from the reference's longest
    edges), `frontier` `(3T,)` bool (after the cuts), `tips` `(K,)` int32
    sorted (every tip of the regions: those the reference cuts and those
    lepp fixes), `tips_per_polygon` `(P,)` int32, `num_regions` and
    `polylla_fixes` (a `PolyllaFixes`). The polygons are in the reference's
    emission order, each starting at the vertex the reference's OFF starts
    it with. Host driver over jitted label and region stages; not jittable.
    """
    with timed("labels_regions"):
        st = _Walker.of(tri)
    with timed("repair"):  # the reference: walks, tips from each walk's second half-edge on, all cut at once
        walk = st.walk(np.zeros(0, np.int64))
        polys = walk.emit(_cw_to_frontier(st.seeds, st.twins, st.frontier))
        found = _tips_in_walks(*polys[:3], st.twins, skip_first=True)
        cuts = st.middle_edges(found, walk.frontier)
        walk, polys, _, added = st.restart(polys, *_popped(found, cuts, st.twins), cuts)
        repaired = int(np.unique(found.owner).size)
        reference = {"n_polygons": int(polys[0].size - 1), "n_barrier_edge_tips": int(found.tips.size),
                     "n_polygons_to_repair": repaired, "n_polygons_added_after_repair": int(added.sum())}
    with timed("fixes"):  # lepp's fixes of the polygons the reference leaves non-simple, walked again
        ref_id = np.arange(polys[0].size - 1)
        fixed = np.zeros(ref_id.size, bool)
        missed = _tips_in_walks(*polys[:3], st.twins, skip_first=False)
        if missed.tips.size:  # cut the same way: middle edges, pieces off a stack, in the polygon's place
            more = st.middle_edges(missed, walk.frontier)
            cuts = np.concatenate([cuts, more])
            walk, polys, came, pieces = st.restart(polys, *_popped(missed, more, st.twins), cuts)
            ref_id, fixed = ref_id[came], fixed[came] | pieces
        for _ in range(_MAX_SEPARATIONS):  # no tip left: a barrier edge without tips, or a pinch
            bad = _non_simple(polys[0], polys[1])
            if not bad.size:
                break
            more = separate(st.separation_pairs(polys, bad), st.area_points, st.tris, st.twins, walk.parent.copy())
            cuts = np.concatenate([cuts, more])
            pos, _, _, _, owner = polygon_rings(polys[0], bad)  # pieces in walk order, each from its first half-edge
            walk, polys, came, pieces = st.restart(polys, bad[owner], polys[2][pos], cuts)
            ref_id, fixed = ref_id[came], fixed[came] | pieces
        else:
            raise_on_error(ErrorCode.BROKEN_TREES, "polylla separation", MeshError)  # cannot happen: cuts separate
    off, verts, hes, poly = polys
    barrier = np.concatenate([found.barrier, missed.barrier])
    T = num_triangles
    fixes = PolyllaFixes(int(np.unique(ref_id[fixed]).size), np.flatnonzero(fixed).astype(np.int32),
                         np.sort(missed.tips).astype(np.int32), reference)
    return dict(
        offsets=off, vertices=verts.astype(np.int32), half_edges=hes.astype(np.int32),
        polygon_of_triangle=poly[:T], region_of_triangle=st.region[:T], labels=st.labels[: 3 * T],
        frontier=walk.frontier[: 3 * T], tips=np.sort(np.concatenate([found.tips, missed.tips])).astype(np.int32),
        tips_per_polygon=np.bincount(poly[barrier // 3], minlength=off.size - 1).astype(np.int32),
        num_regions=st.num_regions, polylla_fixes=fixes,
    )


_MAX_SEPARATIONS = 16  # rounds of `separate` (one is the rule: barrier edges, then pinches)


@dataclasses.dataclass(frozen=True)
class _Tips:
    """Tips found in CSR walks, in walk order: `tips` `(K,)` int64 vertex ids, `barrier` `(K,)`
    the half-edge out of each tip (the twin of the one into it), `owner` `(K,)` its polygon,
    `rank` `(K,)` its place among its polygon's tips."""

    tips: np.ndarray
    barrier: np.ndarray
    owner: np.ndarray
    rank: np.ndarray


def _tips_in_walks(off, verts, hes, twins, skip_first: bool) -> _Tips:
    """The barrier-edge tips of CSR walks: where a half-edge is followed by its own twin.

    `skip_first`: as the reference, do not look at the end of each walk's
    first half-edge.
    """
    pos, nxt, _, first, owner = polygon_rings(off)
    turn = hes[nxt] == twins[hes]
    q = np.flatnonzero(turn & (pos != first) if skip_first else turn)
    o = owner[q]
    return _Tips(verts[nxt[q]].astype(np.int64), hes[nxt[q]].astype(np.int64), o,
                 np.arange(q.size) - np.searchsorted(o, o, side="left"))


def _popped(found: _Tips, cuts, twins):
    """`(owner, half_edges)`: the reference's stack of each cut polygon in pop order.

    Per cut (in walk order) `t1 = cut` and `t2 = twin(t1)` are pushed; the
    last pushed is popped first.
    """
    pushed = np.column_stack([cuts, twins[cuts]]).reshape(-1)
    owner = np.repeat(found.owner, 2)
    depth = np.column_stack([2 * found.rank, 2 * found.rank + 1]).reshape(-1)
    order = np.lexsort((-depth, owner))
    return owner[order], pushed[order]


def _non_simple(off, verts) -> np.ndarray:
    """Ids of the CSR polygons with a repeated vertex, `(Q,)` int64 ascending."""
    owner = np.repeat(np.arange(off.size - 1), np.diff(off))
    key = owner * (int(verts.max(initial=0)) + 1) + verts
    key.sort()
    return np.unique(key[1:][key[1:] == key[:-1]] // (int(verts.max(initial=0)) + 1))


def _cw_to_frontier(h, twins, frontier) -> np.ndarray:
    """The first frontier half-edge rotating clockwise (`next(twin(x))`) around the origin of each `h`,
    from `h` itself (the reference's `search_frontier_edge`). `(n,)` int64. Host."""
    x = np.array(h, dtype=np.int64)
    idx = np.flatnonzero(~frontier[x])
    while idx.size:
        y = next_half_edge(twins[x[idx]])
        x[idx] = y
        idx = idx[~frontier[y]]
    return x


@dataclasses.dataclass(frozen=True)
class _Walk:
    """One state of the cuts: its frontier `(3T,)` bool, its tree forest `parent` `(T,)` int64
    and the tree walk of its polygons (CSR; `poly` `(T,)` int32 the walk polygon of every
    triangle, `T` for padding)."""

    frontier: np.ndarray
    parent: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    half_edges: np.ndarray
    poly: np.ndarray

    def emit(self, starts):
        """The polygons in the order of `starts` `(P,)` (one half-edge of every polygon, each
        polygon once), each rotated to start there: `(offsets, vertices, half_edges, poly)`."""
        off = self.offsets
        P = off.size - 1
        at = np.full(self.frontier.shape[0], -1, np.int64)
        at[self.half_edges] = np.arange(self.half_edges.size)
        s = at[np.asarray(starts, dtype=np.int64)]
        p = np.searchsorted(off, s, side="right") - 1
        seen = np.zeros(P, bool)
        seen[p] = True
        if s.size != P or (s < 0).any() or not seen.all():
            raise_on_error(ErrorCode.BROKEN_TREES, "polylla walk starts", MeshError)  # cannot happen
        sizes = off[p + 1] - off[p]
        owner = np.repeat(np.arange(P), sizes)
        src = off[p][owner] + ((s - off[p])[owner] + ranks(sizes)) % sizes[owner]
        new_id = np.empty(P, np.int64)
        new_id[p] = np.arange(P)
        T = self.poly.shape[0]
        poly = np.where(self.poly < T, new_id[np.minimum(self.poly, P - 1)], T).astype(np.int32)
        return np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64), self.vertices[src], self.half_edges[src], poly


@dataclasses.dataclass(frozen=True)
class _Walker:
    """The triangulation with the reference's labels and region trees (host arrays)."""

    tris: np.ndarray  # (T, 3) int32
    twins: np.ndarray  # (3T,) int64, real twins
    valid: np.ndarray  # (T,) bool
    longest: np.ndarray  # (T,) int32, `reference_longest`
    labels: np.ndarray  # (3T,) int8
    region: np.ndarray  # (T,) int32
    parent: np.ndarray  # (T,) int64 region trees
    num_regions: int
    frontier: np.ndarray  # (3T,) bool, region borders
    links: np.ndarray  # (T, 2) int32 `tree_links` before any cut
    seeds: np.ndarray  # (R,) int64 ascending seed half-edges, one per region
    area_points: np.ndarray  # (V, 2) float64, the points scaled by a power of two for areas

    @classmethod
    def of(cls, tri: Triangulation) -> "_Walker":
        """Reference longest edges (host), then lepp's jitted labels, regions and tree links."""
        tris_j, twins_j, cut_j, valid_j = tri.device_arrays(points=False)  # the points stay on the host
        valid = np.asarray(tri.valid)
        longest = reference_longest(tri.points, tri.triangles)
        longest_j = jnp.asarray(longest)
        labels_j, reg = labels_and_regions(longest_j, cut_j, valid_j)
        labels = np.asarray(labels_j)
        valid3 = np.repeat(valid, 3)
        frontier = is_frontier(labels) & valid3
        links = np.array(tree_links(tris_j, twins_j, longest_j, jnp.asarray(frontier)))
        raise_on_error(reg.error, "region pointer jumping", MeshError)
        cut = np.asarray(cut_j)
        h = np.arange(cut.shape[0])
        seed = ((labels == EdgeLabel.TERMINAL) & (h < cut)) | (labels == EdgeLabel.BOUNDARY_TERMINAL)
        return cls(np.asarray(tri.triangles), np.asarray(tri.twins).astype(np.int64), valid, longest, labels,
                   np.asarray(reg.region), np.asarray(reg.parent).astype(np.int64), int(reg.num_regions),
                   frontier, links, np.flatnonzero(seed & valid3),
                   scaled(tri.points, -normalization_exponent(tri.points)))

    def walk(self, cuts) -> _Walk:
        """The polygons after cutting the half-edges `cuts` `(C,)` (and their twins): a tree walk."""
        frontier = self.frontier.copy()
        mark_cuts(frontier, self.twins, cuts)
        cuts = np.unique(cuts[~self.frontier[cuts]])  # a middle edge can be frontier already (an earlier cut)
        links = self.links.copy()
        cut_links(links, self.twins, self.longest, cuts)
        parent = self.parent.copy()
        a, b = cuts // 3, self.twins[cuts] // 3
        child = np.where(parent[a] == b, a, b)  # the cut link's child becomes a root
        parent[child] = child
        roots = np.flatnonzero(self.valid & (parent == np.arange(parent.size)))
        off, verts, hes, poly, ok = tree_walk(links, self.tris, self.longest, self.twins, frontier, roots, self.valid)
        raise_on_error(0 if ok else ErrorCode.BROKEN_TREES, "boundary walk", MeshError)
        return _Walk(frontier, parent, off, verts, hes.astype(np.int64), poly)

    def middle_edges(self, found: _Tips, frontier) -> np.ndarray:
        """The middle edge of every tip of `found`, cut in walk order: `(K,)` int64 half-edges leaving the tips.

        As the reference: from the half-edge leaving tip `v` in the
        highest-index triangle that holds `v`, rotate clockwise to the first
        frontier half-edge (cuts made at earlier tips count), then with
        `i = degree(v) - 1` internal edges `i // 2` more steps clockwise if
        `i` is odd, `i // 2 - 1` if even, after a first one. The `r`-th tips
        of all polygons are cut together (round `r`): tips of different
        polygons never share an edge. `frontier` is not modified.
        """
        frontier = frontier.copy()
        uv, inv = np.unique(found.tips, return_inverse=True)
        origin = self.tris.reshape(-1)
        at = np.flatnonzero(np.isin(origin, uv) & np.repeat(self.valid, 3))
        k = np.searchsorted(uv, origin[at])
        last = np.full(uv.size, -1, np.int64)
        np.maximum.at(last, k, at)  # the reference's edge_of_vertex: the last half-edge out of v
        steps = np.bincount(k, minlength=uv.size) - 1  # internal edges (tips are interior vertices)
        steps = np.where(steps % 2 == 0, steps // 2 - 1, steps // 2) + 1
        cuts = np.empty(found.tips.size, np.int64)
        for r in range(int(found.rank.max(initial=-1)) + 1):
            rows = np.flatnonzero(found.rank == r)
            x = _cw_to_frontier(last[inv[rows]], self.twins, frontier)
            n = steps[inv[rows]]
            for s in range(int(n.max())):
                go = np.flatnonzero(n > s)
                x[go] = next_half_edge(self.twins[x[go]])
            mark_cuts(frontier, self.twins, x)
            cuts[rows] = x
        return cuts

    def separation_pairs(self, polys, bad) -> list:
        """`separate`'s pairs for the non-simple polygons `bad` (no tip left in them).

        A polygon with barrier edges (both sides in it) gets one pair per
        such edge, its ends kept uncut; one without gets a pair per vertex it
        touches twice (the triangles of its first two half-edges out of it).
        """
        off, verts, hes, poly = polys
        pairs = []
        for p in bad.tolist():
            h, v = hes[off[p]: off[p + 1]], verts[off[p]: off[p + 1]]
            tw = self.twins[h]
            inner = tw < self.twins.shape[0]
            bar = h[inner & (poly[np.where(inner, tw, 0) // 3] == p) & (h < tw)]
            if bar.size:
                pairs += [(int(g // 3), int(self.twins[g] // 3),
                           {int(self.tris.reshape(-1)[g]), int(self.tris.reshape(-1)[next_half_edge(g)])})
                          for g in bar]
                continue
            u, first, count = np.unique(v, return_index=True, return_counts=True)
            for w, i in zip(u[count > 1].tolist(), first[count > 1].tolist()):
                j = i + 1 + int(np.flatnonzero(v[i + 1:] == w)[0])
                pairs.append((int(h[i] // 3), int(h[j] // 3), {w}))
        return pairs

    def restart(self, polys, owner, candidates, cuts):
        """Walk again after `cuts` (all cuts so far), the polygons `owner` of the CSR `polys` cut.

        An uncut polygon keeps its place and start; a cut one gives way to
        its pieces, in the order its `candidates` meet them (`owner` `(M,)`
        and `candidates` `(M,)` half-edges, grouped by owner, in the order
        they are tried), each piece starting at the first candidate on it.

        **Returns:** `(walk, polys, came, pieces)`: the `_Walk`, its polygons
        emitted in that order, `(P,)` int64 the polygon of `polys` each
        comes from and `(P,)` bool whether it is a piece of a cut one.
        """
        walk = self.walk(cuts)
        off, hes = polys[0], polys[2]
        _, first = np.unique(walk.poly[candidates // 3], return_index=True)
        first.sort()
        cut = np.zeros(off.size - 1, bool)
        cut[owner] = True
        kept = np.flatnonzero(~cut)
        came = np.concatenate([kept, owner[first]])
        sub = np.concatenate([np.zeros(kept.size, np.int64), first])
        order = np.lexsort((sub, came))
        starts = np.concatenate([hes[off[kept]], candidates[first]])[order]
        pieces = np.concatenate([np.zeros(kept.size, bool), np.ones(first.size, bool)])[order]
        return walk, walk.emit(starts), came[order], pieces
