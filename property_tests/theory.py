"""The paper's statements as checks that stand alone: no lepp code, no `tests/reference.py`.

Salinas, Hitschfeld-Kahler and Si, *Studying the properties of polygon
meshes built from Delaunay triangulations* (EuroCG 2021; the text is in
/work/shared/paper/). Every quantity here is recomputed from the input
points and triangles with NumPy, SciPy's connected components and Python
integers; lepp's outputs are only *read* (`PolygonMesh` and
`RegionAnalysis` fields) and compared with them:

- `longest_edges`: each triangle's longest edge under the strict order
  (exact squared length, smaller vertex id, larger vertex id), decided
  exactly: float64 where it is certain, Python integers otherwise.
- `Topology`: half-edge twins by sorting edge keys; PSLG segments
  (`constrained`) and the boundary end every Lepp (paper, Section 2:
  "domain boundary edges are frontier edges").
- `check_regions`: Definitions 2.1-2.2 by walking every Lepp one step at a
  time (the regions are the classes of "same terminal edge"), the labels
  of Section 2, Lemma 2.4, exact cover (areas add up), the regions as the
  components across non-frontier edges, each a tree (`k` triangles, `k - 1`
  links, `k + 2` border half-edges).
- `check_polygons`: each polygon a closed walk of triangulation half-edges,
  simple (no repeated vertex: edges of a triangulation cross nowhere else),
  counter-clockwise with the area of its triangles, `k` edges for `k - 2`
  triangles; every frontier half-edge walked once; the polygons are the
  components across the final non-frontier edges and refine the regions.
- `check_repair`: no tip and no barrier edge left; Section 3.3 replayed
  (`replay_tip_repair`): at every tip, in lepp's order, the cut is the
  paper's choice (Definitions 3.1-3.2, `A1`/`A2` by flood fill, summed
  exactly as integers: `ExactAreas`) or the middle candidate; every other cut lies in a polygon the tip cuts left
  non-simple (a barrier edge without tip, a pinch), and where that polygon
  has a single defect and a single such cut, it is the balanced cut of
  `separate` (brute force over the tree path).
- `check_vertex_counts`: distinct vertices per region, counted plainly.
- `lepp_tips` and `paper_tips`: the two readings of Definition 2.3.

Every `check_*` returns a list of violations (empty: all good; `check_repair`
also what it met), each a sentence naming the triangle, vertex or polygon,
so a failing test says what broke. Inputs are the real (unpadded) triangles; a padded mesh is read
through its first `T` entries.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

# lepp's EdgeLabel values (the public enum `lepp.kernels.EdgeLabel`, read, not computed)
FRONTIER, INTERNAL, TERMINAL, BOUNDARY_TERMINAL = 0, 1, 2, 3
EPS = np.finfo(np.float64).eps


# --- topology -----------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Topology:
    """Half-edges of a triangulation: `h = 3t + j` runs from corner `j` of `t` to corner `j + 1`.

    - `points` `(V, 2)` float64, `tris` `(T, 3)` int64 counter-clockwise;
    - `origin`, `target` `(3T,)` int64;
    - `twin` `(3T,)` int64, `-1` on the boundary;
    - `cut` `(3T,)` bool: boundary or constrained (a PSLG segment), where a Lepp stops.
    """

    points: np.ndarray
    tris: np.ndarray
    origin: np.ndarray
    target: np.ndarray
    twin: np.ndarray
    cut: np.ndarray
    _keys: np.ndarray
    _order: np.ndarray

    @classmethod
    def of(cls, points, triangles, constrained=None) -> "Topology":
        pts = np.asarray(points, dtype=np.float64)
        tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        V = pts.shape[0]
        origin = tris.reshape(-1)
        target = np.roll(tris, -1, axis=1).reshape(-1)
        keys = origin * V + target
        order = np.argsort(keys, kind="stable")
        sk = keys[order]
        if (sk[1:] == sk[:-1]).any():
            raise ValueError("a directed edge appears twice: not a triangulation")
        twin = cls._lookup(sk, order, target * V + origin)
        con = np.zeros(origin.size, bool) if constrained is None else np.asarray(constrained, bool)[: origin.size]
        return cls(pts, tris, origin, target, twin, (twin < 0) | con, sk, order)

    @staticmethod
    def _lookup(sorted_keys, order, queries) -> np.ndarray:
        if not sorted_keys.size:
            return np.full(np.shape(queries), -1, np.int64)
        pos = np.minimum(np.searchsorted(sorted_keys, queries), sorted_keys.size - 1)
        return np.where(sorted_keys[pos] == queries, order[pos], -1)

    @property
    def num_triangles(self) -> int:
        return self.tris.shape[0]

    @property
    def num_points(self) -> int:
        return self.points.shape[0]

    def half_edge(self, a, b) -> np.ndarray:
        """The half-edge `a -> b` (arrays broadcast), `-1` where it is no edge."""
        a, b = np.asarray(a, np.int64), np.asarray(b, np.int64)
        return self._lookup(self._keys, self._order, a * self.num_points + b)

    def edge_keys(self, h) -> np.ndarray:
        """Undirected key `min * V + max` of half-edges `h`."""
        a, b = self.origin[h], self.target[h]
        return np.minimum(a, b) * self.num_points + np.maximum(a, b)

    def areas(self) -> np.ndarray:
        """`(T,)` float64 triangle areas (positive: counter-clockwise), relative to each first corner."""
        p = self.points[self.tris]
        d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def components(num: int, a, b) -> np.ndarray:
    """Connected components of the graph on `num` nodes with edges `a[i] - b[i]`: `(num,)` int64 ids."""
    a, b = np.asarray(a, np.int64), np.asarray(b, np.int64)
    g = coo_matrix((np.ones(a.size, np.int8), (a, b)), shape=(num, num))
    return connected_components(g, directed=False)[1].astype(np.int64)


def unique(x) -> np.ndarray:
    """Sorted distinct values of an integer array (sorting: faster here than NumPy's hashing `np.unique`)."""
    u = np.sort(np.asarray(x).reshape(-1), kind="stable")
    return u[np.concatenate([[True], u[1:] != u[:-1]])] if u.size else u


def _pair_keys(x, y) -> np.ndarray:
    x, y = np.asarray(x, np.int64), np.asarray(y, np.int64)
    y0 = y.min(initial=0)
    return (x - x.min(initial=0)) * (y.max(initial=0) - y0 + 1) + (y - y0)


def same_partition(x, y) -> bool:
    """Whether labellings `x` and `y` of the same items define the same partition."""
    x, y = np.asarray(x, np.int64), np.asarray(y, np.int64)
    if x.shape != y.shape:
        return False
    return unique(_pair_keys(x, y)).size == unique(x).size == unique(y).size


def refines(fine, coarse) -> bool:
    """Whether every class of `fine` lies inside one class of `coarse`."""
    return unique(_pair_keys(fine, coarse)).size == unique(fine).size


# --- longest edges, exactly -------------------------------------------------------


def _exact_squared_lengths(pts: np.ndarray, tri) -> list[int]:
    """Squared lengths of the 3 edges of one triangle, exactly, as integers on a common power-of-two scale."""
    ratios = [float(v).as_integer_ratio() for v in pts[list(tri)].reshape(-1)]
    den = max(d for _, d in ratios)
    x = [n * (den // d) for n, d in ratios]  # exact: denominators are powers of two
    out = []
    for j in range(3):
        k = (j + 1) % 3
        dx, dy = x[2 * k] - x[2 * j], x[2 * k + 1] - x[2 * j + 1]
        out.append(dx * dx + dy * dy)
    return out


def longest_edges(points, triangles) -> tuple[np.ndarray, np.ndarray]:
    """Local index `(T,)` of every triangle's longest edge, and `(T,)` bool: an exact tie for it.

    The order is (exact squared length, smaller vertex id, larger vertex id)
    of the float64 coordinates. float64 decides where the top two squared
    lengths differ by more than their rounding (a relative `8 eps` bound on
    `dx^2 + dy^2`); elsewhere (ties, near ties, under- or overflow) Python
    integers decide.
    """
    pts = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    T = tris.shape[0]
    a, b = tris, np.roll(tris, -1, axis=1)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        d = pts[b] - pts[a]
        l2 = d[..., 0] ** 2 + d[..., 1] ** 2
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    first = np.argmax(l2, axis=1) if T else np.zeros(0, np.int64)
    srt = np.sort(l2, axis=1)
    top, second = srt[:, 2], srt[:, 1]
    certain = np.isfinite(top) & (top > 1e-280) & (top - second > 8 * EPS * top)
    longest = first.copy()
    tie = np.zeros(T, dtype=bool)
    for t in np.flatnonzero(~certain).tolist():
        ex = _exact_squared_lengths(pts, tris[t])
        keys = [(ex[j], int(lo[t, j]), int(hi[t, j]), j) for j in range(3)]
        longest[t] = max(keys)[3]
        s = sorted(ex)
        tie[t] = s[1] == s[2]
    return longest.astype(np.int64), tie


# --- Section 2: labels, Lepp, terminal-edge regions ------------------------------


@dataclasses.dataclass(frozen=True)
class Regions:
    """Definitions 2.1-2.2 computed from scratch on a `Topology`.

    - `longest` `(T,)` local index, `tie` `(T,)` bool (exact tie for it);
    - `is_longest` `(3T,)` bool: the half-edge is its triangle's longest edge;
    - `frontier` `(3T,)` bool: on the boundary or a segment, or the longest
      edge of neither triangle; `terminal` `(3T,)`: interior, the longest of both;
    - `terminal_edge` `(T,)` int64: the edge each triangle's Lepp ends at (the
      smaller half-edge id of a terminal edge, or the boundary/segment half-edge);
    - `region` `(T,)` int64: `0..R-1`, the classes of `terminal_edge`;
    - `lepp_length` `(T,)` int64: triangles on each Lepp.
    """

    longest: np.ndarray
    tie: np.ndarray
    is_longest: np.ndarray
    frontier: np.ndarray
    terminal: np.ndarray
    terminal_edge: np.ndarray
    region: np.ndarray
    lepp_length: np.ndarray

    @property
    def num_regions(self) -> int:
        return int(self.region.max()) + 1 if self.region.size else 0


def regions_of(top: Topology) -> Regions:
    """Labels and terminal-edge regions, walking every Lepp (Definition 2.1) one step at a time."""
    T = top.num_triangles
    longest, tie = longest_edges(top.points, top.tris)
    is_longest = np.zeros(3 * T, dtype=bool)
    is_longest[3 * np.arange(T) + longest] = True
    tw = np.where(top.cut, 0, top.twin)
    across = np.where(top.cut, False, is_longest[tw])
    frontier = top.cut | (~is_longest & ~across)
    terminal = ~top.cut & is_longest & across
    # Definition 2.1: t_i is the neighbour of t_{i-1} across t_{i-1}'s longest edge, until it is terminal
    cur = np.arange(T)
    end = np.full(T, -1, dtype=np.int64)
    length = np.ones(T, dtype=np.int64)
    live = np.arange(T)
    for _ in range(T + 1):
        if not live.size:
            break
        h = 3 * cur[live] + longest[cur[live]]
        stop_boundary = top.cut[h]
        stop_terminal = ~stop_boundary & terminal[h]
        end[live[stop_boundary]] = h[stop_boundary]
        end[live[stop_terminal]] = np.minimum(h, top.twin[h])[stop_terminal]
        go = ~stop_boundary & ~stop_terminal
        cur[live[go]] = top.twin[h[go]] // 3
        live = live[go]
        length[live] += 1
    if live.size:
        raise AssertionError(f"the Lepp of triangle {int(live[0])} does not end (a loop in the longest-edge order)")
    region = np.unique(end, return_inverse=True)[1].reshape(-1).astype(np.int64)
    return Regions(longest, tie, is_longest, frontier, terminal, end, region, length)


def lepp_tips(top: Topology, frontier) -> np.ndarray:
    """lepp's reading of Definition 2.3: vertices with exactly one incident frontier edge (sorted ids)."""
    fr = np.asarray(frontier, bool)
    h = np.flatnonzero(fr)
    keys = unique(top.edge_keys(h))
    V = top.num_points
    deg = np.bincount(np.concatenate([keys // V, keys % V]), minlength=V)
    return np.flatnonzero(deg == 1)


def barrier_edges(top: Topology, frontier, group) -> np.ndarray:
    """Half-edges `h < twin(h)` of interior frontier edges with the same `group` on both sides.

    A segment (constrained edge) inside a group counts: the group wraps around it.
    """
    fr = np.asarray(frontier, bool)
    h = np.flatnonzero(fr & (top.twin > np.arange(fr.size)))
    g = np.asarray(group)
    return h[g[h // 3] == g[top.twin[h] // 3]]


def paper_tips(top: Topology, frontier, group) -> np.ndarray:
    """The paper's literal Definition 2.3: barrier-edge endpoints shared by no other barrier edge (sorted ids).

    `group` is the region (or polygon) of every triangle: a barrier edge is a
    frontier edge with the same group on both sides.
    """
    h = barrier_edges(top, frontier, group)
    deg = np.bincount(np.concatenate([top.origin[h], top.target[h]]), minlength=top.num_points)
    return np.flatnonzero(deg == 1)


def frontier_degree(top: Topology, frontier) -> np.ndarray:
    """`(V,)` number of distinct frontier edges at every vertex."""
    keys = unique(top.edge_keys(np.flatnonzero(np.asarray(frontier, bool))))
    V = top.num_points
    return np.bincount(np.concatenate([keys // V, keys % V]), minlength=V)


def _pairs(group, vertex, V) -> np.ndarray:
    return unique(np.asarray(group, np.int64) * V + np.asarray(vertex, np.int64))


def check_regions(top: Topology, reg: Regions, labels, region, num_regions: int,
                  area=None, num_triangles=None) -> list[str]:
    """lepp's labels and regions against Section 2 (`labels` `(3T,)`, `region` `(T,)` int, lepp's).

    `area`, `num_triangles`: lepp's per-region reductions, if there are any to check
    (same region ids as `region`), compared with sums of `Topology.areas`.
    """
    bad = []
    T, V = top.num_triangles, top.num_points
    lab = np.asarray(labels)[: 3 * T]
    region = np.asarray(region)[:T].astype(np.int64)
    lepp_fr = np.isin(lab, (FRONTIER, BOUNDARY_TERMINAL))
    if not np.array_equal(lepp_fr, reg.frontier):
        h = int(np.flatnonzero(lepp_fr != reg.frontier)[0])
        bad.append(f"half-edge {h} ({top.origin[h]}->{top.target[h]}): lepp says frontier={bool(lepp_fr[h])}, "
                   f"Section 2 says {bool(reg.frontier[h])}")
    if not np.array_equal(lab == TERMINAL, reg.terminal):
        bad.append(f"terminal edges differ at half-edges {np.flatnonzero((lab == TERMINAL) != reg.terminal)[:5].tolist()}")
    internal = ~reg.frontier & ~reg.terminal
    if not np.array_equal(lab == INTERNAL, internal):
        bad.append(f"internal edges differ at half-edges {np.flatnonzero((lab == INTERNAL) != internal)[:5].tolist()}")
    # exact cover: every triangle in exactly one region, ids compact
    if T and (region.min() < 0 or region.max() >= num_regions or unique(region).size != num_regions):
        bad.append(f"region ids are not 0..{num_regions - 1}, each used")
    # Definition 2.2: a region is the set of triangles whose Lepp ends at one terminal edge
    if not same_partition(region, reg.region):
        t = _first_disagreement(region, reg.region)
        bad.append(f"regions are not the classes of the terminal edge their Lepp reaches "
                   f"(triangle {t}: Lepp ends at half-edge {reg.terminal_edge[t]})")
    if num_regions != reg.num_regions:
        bad.append(f"{num_regions} regions, but {reg.num_regions} terminal edges are reached")
    # the regions are the components across non-frontier edges
    h = np.flatnonzero(~reg.frontier)
    comp = components(T, h // 3, top.twin[h] // 3)
    if not same_partition(comp, reg.region):
        bad.append("the terminal-edge regions are not the components across non-frontier edges")
    # each region is a tree: k triangles, k - 1 links, k + 2 border half-edges
    k = np.bincount(reg.region, minlength=reg.num_regions)
    links = np.bincount(reg.region[h // 3], minlength=reg.num_regions) // 2
    border = np.bincount(reg.region[np.flatnonzero(reg.frontier) // 3], minlength=reg.num_regions)
    if not (np.array_equal(links, k - 1) and np.array_equal(border, k + 2)):
        r = int(np.flatnonzero((links != k - 1) | (border != k + 2))[0])
        bad.append(f"region {r}: {k[r]} triangles, {links[r]} links, {border[r]} border half-edges (a tree has k-1, k+2)")
    # Lemma 2.4: every vertex of a region is an endpoint of one of its frontier edges
    reg_h = np.repeat(reg.region, 3)
    corners = _pairs(reg_h, top.origin, V)
    f = np.flatnonzero(reg.frontier)
    ends = np.union1d(_pairs(reg_h[f], top.origin[f], V), _pairs(reg_h[f], top.target[f], V))
    missing = np.setdiff1d(corners, ends)
    if missing.size:
        bad.append(f"Lemma 2.4 fails: vertex {missing[0] % V} of region {missing[0] // V} is on none of its frontier edges")
    # areas add up
    tri_area = top.areas()
    if area is not None:
        got = np.asarray(area, dtype=np.float64)[:num_regions]
        want = np.bincount(region, weights=tri_area, minlength=num_regions)
        scale = np.bincount(region, weights=np.abs(tri_area), minlength=num_regions)
        tol = 1e-5 if np.asarray(area).dtype == np.float32 else 1e-11
        if not np.all(np.abs(got - want) <= tol * np.maximum(scale, np.abs(tri_area).max(initial=0.0))):
            r = int(np.argmax(np.abs(got - want) - tol * scale))
            bad.append(f"region {r}: area {got[r]!r}, its triangles add up to {want[r]!r}")
        if abs(got.sum() - tri_area.sum()) > 10 * tol * np.abs(tri_area).sum():
            bad.append(f"region areas add up to {got.sum()!r}, the triangles to {tri_area.sum()!r}")
    if num_triangles is not None:
        if not np.array_equal(np.asarray(num_triangles)[:num_regions], np.bincount(region, minlength=num_regions)):
            bad.append("per-region triangle counts differ from a plain count")
    return bad


def _first_disagreement(x, y) -> int:
    """A triangle whose class in `x` and class in `y` differ as sets."""
    x, y = np.asarray(x, np.int64), np.asarray(y, np.int64)
    for t in range(x.size):
        a, b = x == x[t], y == y[t]
        if not np.array_equal(a, b):
            return int(np.flatnonzero(a != b)[0])
    return -1


def check_vertex_counts(top: Topology, region, num_vertices, num_regions: int) -> list[str]:
    """lepp's `num_vertices` `(R,)` against a plain count of distinct vertices per region."""
    T, V = top.num_triangles, top.num_points
    region = np.asarray(region)[:T].astype(np.int64)
    pairs = _pairs(np.repeat(region, 3), top.origin, V)
    want = np.bincount(pairs // V, minlength=num_regions)
    got = np.asarray(num_vertices)[:num_regions]
    if np.array_equal(got, want):
        return []
    r = int(np.flatnonzero(got != want)[0])
    return [f"region {r} has {want[r]} distinct vertices, lepp counts {got[r]} "
            f"({int((got != want).sum())} regions wrong)"]


# --- polygons --------------------------------------------------------------------


def check_polygons(top: Topology, m, repaired: bool) -> list[str]:
    """A `PolygonMesh` `m` (maybe of a padded triangulation) against the polygon facts (module docs)."""
    bad = []
    T, V = top.num_triangles, top.num_points
    off = np.asarray(m.offsets, np.int64)
    verts = np.asarray(m.vertices, np.int64)
    hes = np.asarray(m.half_edges, np.int64)
    P = off.size - 1
    poly = np.asarray(m.polygon_of_triangle)[:T].astype(np.int64)
    fr = np.asarray(m.frontier)[: 3 * T].astype(bool)
    sizes = np.diff(off)
    if off[0] != 0 or off[-1] != verts.size or hes.size != verts.size or (sizes < 3).any():
        return [f"bad CSR: offsets {off[:3].tolist()}..{off[-1]}, {verts.size} vertices, {hes.size} half-edges"]
    if T and (poly.min() < 0 or poly.max() >= P or unique(poly).size != P):
        return [f"polygon_of_triangle is not onto 0..{P - 1}"]
    owner = np.repeat(np.arange(P), sizes)
    nxt = np.arange(verts.size) + 1
    nxt[off[1:] - 1] = off[:-1]  # the next vertex, cyclically inside each polygon
    # made of triangulation half-edges, each a frontier half-edge of a triangle of its polygon
    he = top.half_edge(verts, verts[nxt])
    if not np.array_equal(he, hes):
        i = int(np.flatnonzero(he != hes)[0])
        return [f"polygon {owner[i]}: edge {verts[i]}->{verts[nxt[i]]} is not half-edge {hes[i]} of the triangulation"]
    if not fr[hes].all() or not np.array_equal(poly[hes // 3], owner):
        i = int(np.flatnonzero(~fr[hes] | (poly[hes // 3] != owner))[0])
        bad.append(f"polygon {owner[i]}: half-edge {hes[i]} is not a frontier half-edge of one of its triangles")
    walked = np.bincount(hes, minlength=3 * T)
    if (walked[fr] != 1).any() or (walked[~fr] != 0).any():
        bad.append(f"{int((walked[fr] != 1).sum())} frontier half-edges not walked exactly once")
    # k edges <=> k - 2 triangles
    ntri = np.bincount(poly, minlength=P)
    if not np.array_equal(sizes, ntri + 2):
        p = int(np.flatnonzero(sizes != ntri + 2)[0])
        bad.append(f"polygon {p} has {sizes[p]} edges but {ntri[p]} triangles")
    # counter-clockwise, with the area of its triangles (shoelace relative to the first vertex)
    xy = top.points[verts] - np.repeat(top.points[verts[off[:-1]]], sizes, axis=0)
    cross = xy[:, 0] * xy[nxt, 1] - xy[nxt, 0] * xy[:, 1]
    shoelace = 0.5 * np.bincount(owner, weights=cross, minlength=P)
    tri_area = np.bincount(poly, weights=top.areas(), minlength=P)
    # rounding of both sums (products, and the differences to the first vertex), with room to spare
    mag = np.abs(xy[:, 0] * xy[nxt, 1]) + np.abs(xy[nxt, 0] * xy[:, 1])
    mag += np.abs(top.points[verts]).max(axis=1) * np.abs(xy).sum(axis=1)
    tol = 64 * EPS * np.bincount(owner, weights=mag, minlength=P)
    if not (shoelace > -tol).all():
        bad.append(f"polygons {np.flatnonzero(shoelace <= -tol)[:5].tolist()} are not counter-clockwise")
    if not np.all(np.abs(shoelace - tri_area) <= tol):
        p = int(np.argmax(np.abs(shoelace - tri_area) - tol))
        bad.append(f"polygon {p}: shoelace area {shoelace[p]!r}, its triangles {tri_area[p]!r}")
    # the polygons are the components across the final non-frontier edges; frontier is symmetric
    inner = np.flatnonzero(top.twin >= 0)
    if not np.array_equal(fr[inner], fr[top.twin[inner]]):
        bad.append("a frontier half-edge has a non-frontier twin")
    if not fr[top.cut].all():
        bad.append("a boundary or segment half-edge is not frontier")
    h = np.flatnonzero(~fr)
    if not same_partition(components(T, h // 3, top.twin[h] // 3), poly):
        bad.append("polygons are not the components of the triangles across non-frontier edges")
    region = np.asarray(m.region_of_triangle)[:T]
    if not refines(poly, region):
        bad.append("a polygon spans two terminal-edge regions")
    if not np.array_equal(unique(verts), unique(top.tris)):
        bad.append("the polygon vertices are not the points of the triangles (Lemma 2.4: every point is one)")
    if repaired:
        # simple: no vertex twice (two edges of a triangulation meet only at common endpoints)
        key = owner * V + verts
        if unique(key).size != key.size:
            s, c = np.unique(key, return_counts=True)
            k = int(s[np.argmax(c > 1)])
            bad.append(f"polygon {k // V} visits vertex {k % V} twice: not simple")
        left = lepp_tips(top, fr)
        if left.size:
            bad.append(f"barrier-edge tips remain after the repair: {left[:5].tolist()}")
        bar = barrier_edges(top, fr, poly)
        if bar.size:
            bad.append(f"barrier edge {top.origin[bar[0]]}-{top.target[bar[0]]} (polygon {poly[bar[0] // 3]} on both "
                       "sides) remains after the repair")
    return bad


# --- Section 3.3 replayed ----------------------------------------------------------


class ExactAreas:
    """Doubled triangle areas as exact integers on one power-of-two scale (host, computed when first asked).

    A float64 `x` is `m 2^e` with an integer `m` of 53 bits (`np.frexp`);
    with `e0` the smallest `e` of all coordinates every coordinate is the
    integer `m 2^(e - e0)` times `2^e0`, and a doubled area an integer times
    `2^(2 e0)`: sums and comparisons of areas are exact.
    """

    def __init__(self, top: Topology):
        self.top = top
        f, e = np.frexp(top.points.reshape(-1))
        self._m = (f * 2.0**53).astype(np.int64).tolist()
        e = e.astype(np.int64) - 53
        self._shift = (e - (e[f != 0].min(initial=0))).tolist()
        self._xy: dict = {}
        self._cache: dict = {}

    def _coordinate(self, i: int) -> int:
        v = self._xy.get(i)
        if v is None:
            v = self._xy[i] = self._m[i] << self._shift[i] if self._m[i] else 0
        return v

    def __getitem__(self, t: int) -> int:
        v = self._cache.get(t)
        if v is None:
            a, b, c = (int(i) for i in self.top.tris[t])
            q = self._coordinate
            ax, ay = q(2 * a), q(2 * a + 1)
            v = (q(2 * b) - ax) * (q(2 * c + 1) - ay) - (q(2 * b + 1) - ay) * (q(2 * c) - ax)
            self._cache[t] = v
        return v

    def total(self, triangles) -> int:
        return sum(self[t] for t in triangles)


class _Forest:
    """The polygons of a frontier set as trees of triangles; cuts remove links (host, small)."""

    def __init__(self, top: Topology, frontier: np.ndarray, area: ExactAreas):
        self.top, self.area = top, area
        self.fr = frontier.copy()
        link = ~self.fr & (top.twin >= 0)
        self.nb = np.where(link, top.twin // 3, -1).tolist()  # nb[3t + j]: the triangle across link j of t
        self._by_origin = np.argsort(top.origin, kind="stable")  # out-half-edges of every vertex
        self._first = np.concatenate([[0], np.cumsum(np.bincount(top.origin, minlength=top.num_points))])
        self._cuts: list[int] = []

    def out_half_edges(self, v: int) -> np.ndarray:
        return self._by_origin[self._first[v] : self._first[v + 1]]

    def cut(self, h: int) -> None:
        g = int(self.top.twin[h])
        self.fr[h] = self.fr[g] = True
        self.nb[h] = self.nb[g] = -1
        self._cuts.append(h)

    def undo(self, count: int) -> None:
        """Take back the last cuts until `count` remain."""
        while len(self._cuts) > count:
            h = self._cuts.pop()
            g = int(self.top.twin[h])
            self.fr[h] = self.fr[g] = False
            self.nb[h], self.nb[g] = g // 3, h // 3

    def flood(self, start: int, without: int = -1) -> list[int]:
        """Triangles reached from `start` across links, not across half-edge `without` (or its twin)."""
        nb = self.nb
        skip = (without, int(self.top.twin[without])) if without >= 0 else ()
        seen, stack = {start}, [start]
        while stack:
            t = stack.pop()
            for h in (3 * t, 3 * t + 1, 3 * t + 2):
                s = nb[h]
                if s >= 0 and s not in seen and h not in skip:
                    seen.add(s)
                    stack.append(s)
        return sorted(seen)

    def clockwise_candidates(self, tip: int) -> tuple[int, list[int]]:
        """At a tip: its barrier half-edge and the half-edges `tip -> w` of the other edges, clockwise from it.

        Clockwise around `tip`: after `tip -> u` comes `next(twin(tip -> u))`,
        the edge of the triangle on its clockwise side (by triangles, not angles).
        """
        top = self.top
        out = self.out_half_edges(tip)
        out = out[self.fr[out]]
        assert out.size == 1, f"vertex {tip} is not a tip"
        start = int(out[0])
        cands, h = [], start
        while True:
            g = int(top.twin[h])  # interior: a tip has no boundary edge
            h = 3 * (g // 3) + (g % 3 + 1) % 3  # next(twin(h)) leaves tip, clockwise
            if h == start:
                return start, cands
            cands.append(h)


def replay_tip_repair(top: Topology, region_frontier, cuts: set, criterion: str, tol: float = 1e-9):
    """Section 3.3 step by step, checked against lepp's cut edges (`cuts`: undirected edge keys).

    lepp's order: while some polygon has tips, each polygon takes its
    smallest open tip (a tip is open while no cut touches it; polygons are
    independent, so one global smallest-first order gives the same result).
    At tip `v` of polygon `P` (area `A`, `b` open tips), the candidates are
    the internal edges at `v` clockwise from its barrier edge; cutting one
    splits `P` in two, `A1` and `A2` by flood fill, in exact arithmetic
    (`ExactAreas`). `"max-area"` (Definitions 3.1-3.2): `dA = |min(A1, A2) -
    A / (b + 1)|`, the chosen edge is the first whose successor's `dA` is not
    smaller (the last if `dA` keeps falling); lepp sums areas in floating
    point, so a choice that another reading of a near-tie (within `tol * A`)
    gives is accepted too. `"middle"`: candidate `m // 2` of `m`.

    Where more than one acceptable candidate is among lepp's cuts (the other
    made later, from another tip), each is tried in turn (backtracking).

    **Returns:** `(violations, forest, tip_cuts, steps)`: the forest after
    the replayed tip cuts, the set of their edge keys, and the number of tips
    replayed.
    """
    area = ExactAreas(top)
    forest = _Forest(top, np.asarray(region_frontier, bool), area)
    open0 = set(lepp_tips(top, forest.fr).tolist())
    state = {"steps": 0, "first_bad": None}

    def options(v, open_):
        start, cands = forest.clockwise_candidates(v)
        poly = forest.flood(int(start // 3))
        # an open tip's triangles all lie in one polygon: the tips of P are the open tips among its vertices
        b = len(open_ & set(top.tris[poly].reshape(-1).tolist()))
        keys = [int(top.edge_keys(h)) for h in cands]
        if criterion == "middle":
            ok, why = [len(cands) // 2], f"middle candidate {len(cands) // 2} of {len(cands)}"
        else:
            A = area.total(poly)
            # (b + 1) dA, exactly: |(b + 1) min(A1, A2) - A|
            delta = []
            for h in cands:
                a1 = area.total(forest.flood(int(h // 3), without=int(h)))
                delta.append(abs((b + 1) * min(a1, A - a1) - A))
            ok = _stopping_choices(delta, tol * abs(A) * (b + 1))
            why = f"(b + 1) dA / A = {[round(x / A, 9) for x in delta]}, b = {b}"
        return cands, keys, ok, why

    def step(open_, done) -> bool:
        """Replay from this state to the end; False (and `first_bad`) at the first tip lepp did not cut."""
        while open_:
            v = min(open_)
            cands, keys, ok, why = options(v, open_)
            chosen = [i for i in ok if keys[i] in cuts]
            if not chosen:
                if state["first_bad"] is None:
                    lepp_at_v = [i for i, k in enumerate(keys) if k in cuts]
                    state["first_bad"] = (f"tip {v}: Section 3.3 cuts candidate {ok[0]} of {len(cands)} ({why}); "
                                          f"lepp's cuts at this tip are candidates {lepp_at_v}")
                return False
            mark, dmark = len(forest._cuts), len(done)
            for i in chosen[:-1]:  # ambiguous: try each but the last in a branch of its own
                forest.cut(int(cands[i]))
                done.append(keys[i])
                if step(open_ - {v, int(top.target[cands[i]])}, done):
                    return True
                forest.undo(mark)
                del done[dmark:]
            i = chosen[-1]
            forest.cut(int(cands[i]))
            done.append(keys[i])
            open_ = open_ - {v, int(top.target[cands[i]])}
        return True

    done: list[int] = []
    ok = step(frozenset(open0), done)
    bad = [] if ok else [state["first_bad"]]
    return bad, forest, set(done), len(done)


def _stopping_choices(delta, tol: float) -> list[int]:
    """Indices the paper's stopping rule may choose, `dA` compared within `tol`.

    Exactly: the first `i` with `delta[i + 1] >= delta[i]` (else the last).
    Comparisons within `tol` may go either way, so every index reachable by
    some reading of the near-ties is returned, the exact one first.
    """
    n = len(delta)
    exact = next((i for i in range(n - 1) if delta[i + 1] >= delta[i]), n - 1)
    out = [exact]
    for i in range(n):
        falls = all(delta[j + 1] < delta[j] + tol for j in range(i))
        stops = i == n - 1 or delta[i + 1] >= delta[i] - tol
        if falls and stops and i not in out:
            out.append(i)
    return out


def polygon_defects(top: Topology, frontier, group) -> dict:
    """Why each group (polygon) of `frontier` is not simple: `{group: {"barriers": [...], "pinches": [...]}}`.

    A barrier: a frontier half-edge `h < twin(h)` with the group on both
    sides. A pinch: a vertex that the group's border leaves twice or more,
    not an endpoint of one of its barriers.
    """
    fr = np.asarray(frontier, bool)
    group = np.asarray(group, np.int64)
    V = top.num_points
    out: dict = {}
    for h in barrier_edges(top, fr, group).tolist():
        out.setdefault(int(group[h // 3]), {"barriers": [], "pinches": []})["barriers"].append(h)
    f = np.flatnonzero(fr)
    key = group[f // 3] * V + top.origin[f]
    s, c = np.unique(key, return_counts=True)
    for k in s[c > 1].tolist():
        g, v = divmod(k, V)
        d = out.setdefault(g, {"barriers": [], "pinches": []})
        if not any(v in (top.origin[h], top.target[h]) for h in d["barriers"]):
            d["pinches"].append(v)
    return out


def _tree_path(forest: _Forest, x: int, y: int) -> list[int]:
    """Half-edges of the links on the tree path from triangle `x` to `y` (breadth-first; a polygon is a tree)."""
    prev = {x: None}
    queue = [x]
    for t in queue:
        if t == y:
            break
        for h in (3 * t, 3 * t + 1, 3 * t + 2):
            s = forest.nb[h]
            if s >= 0 and s not in prev:
                prev[s] = h
                queue.append(s)
    path, t = [], y
    while prev[t] is not None:
        path.append(prev[t])
        t = prev[t] // 3
    return path[::-1]


def balanced_cuts(forest: _Forest, x: int, y: int, avoid: set, tol: float) -> tuple[list[int], float]:
    """Brute force of the balanced cut between triangles `x` and `y` of one polygon.

    Every link on the tree path from `x` to `y` whose edge touches no vertex of
    `avoid` is cut in turn, `A1` and `A2` by flood fill (exact areas); the best
    minimise `|min(A1, A2) - A / 2|`. **Returns:** (edge keys within `tol * A`
    of the best, the best score relative to `A`); no allowed link: `([], inf)`.
    """
    top = forest.top
    A = forest.area.total(forest.flood(x))
    scored = []
    for h in _tree_path(forest, x, y):
        if {int(top.origin[h]), int(top.target[h])} & avoid:
            continue
        a1 = forest.area.total(forest.flood(h // 3, without=h))
        scored.append((abs(2 * min(a1, A - a1) - A), int(top.edge_keys(h))))  # 2 |min(A1, A2) - A/2|
    if not scored:
        return [], np.inf
    best = min(sc for sc, _ in scored)
    return [k for sc, k in scored if sc <= best + 2 * tol * abs(A)], best / (2 * A)


def check_repair(top: Topology, m, criterion: str, tol: float = 1e-9) -> tuple[list[str], dict]:
    """The repair of `m` against Section 3.3 (module docs); and what it met, for statistics.

    **Returns:** `(violations, info)`, `info` with the counts `tips`, `cuts`,
    `tip_cuts`, `other_cuts`, `tipless_barriers` and `pinches` (defects left by
    the tip cuts), `boundary_pinches` and `balanced_checked` (separations
    checked against the brute-force balanced cut).
    """
    T = top.num_triangles
    lab = np.asarray(m.labels)[: 3 * T]
    region_fr = np.isin(lab, (FRONTIER, BOUNDARY_TERMINAL))
    fr = np.asarray(m.frontier)[: 3 * T].astype(bool)
    poly = np.asarray(m.polygon_of_triangle)[:T]
    region = np.asarray(m.region_of_triangle)[:T]
    bad = []
    if (region_fr & ~fr).any():
        bad.append("the repair removed a frontier edge")
    new = np.flatnonzero(fr & ~region_fr)
    if (top.twin[new] < 0).any():
        bad.append("a cut is a boundary edge")
    new = new[top.twin[new] > new]
    cut_keys = set(top.edge_keys(new).tolist())
    P, R = np.asarray(m.offsets).size - 1, int(m.num_regions)
    if P != R + len(cut_keys):
        bad.append(f"{P} polygons from {R} regions and {len(cut_keys)} cuts: each cut must split one polygon in two")
    tips = lepp_tips(top, region_fr)
    if not np.array_equal(np.sort(np.asarray(m.tips)), tips):
        bad.append(f"lepp's tips {np.asarray(m.tips)[:8].tolist()} are not the vertices with one frontier edge "
                   f"{tips[:8].tolist()}")
    info = dict(tips=int(tips.size), cuts=len(cut_keys), tip_cuts=0, other_cuts=0, tipless_barriers=0,
                pinches=0, boundary_pinches=0, balanced_checked=0,
                defect_vertices={"tipless_barrier": [], "pinch": [], "boundary_pinch": []})
    if criterion == "none":
        if cut_keys:
            bad.append("repair='none' cut edges")
        return bad, info
    replay_bad, forest, tip_cuts, _ = replay_tip_repair(top, region_fr, cut_keys, criterion, tol)
    bad += replay_bad
    if replay_bad:
        return bad, info
    left = lepp_tips(top, forest.fr)
    if left.size:
        bad.append(f"tips {left[:5].tolist()} remain after the replayed tip cuts")
    other = cut_keys - tip_cuts
    info.update(tip_cuts=len(tip_cuts), other_cuts=len(other))
    # the remaining cuts separate what the tip cuts left non-simple, and only that
    h1 = np.flatnonzero(~forest.fr)
    group1 = components(T, h1 // 3, top.twin[h1] // 3)
    defects = polygon_defects(top, forest.fr, group1)
    on_boundary = np.zeros(top.num_points, bool)
    on_boundary[top.origin[top.twin < 0]] = True
    dv = info["defect_vertices"]
    for d in defects.values():
        info["tipless_barriers"] += len(d["barriers"])
        info["pinches"] += len(d["pinches"])
        dv["tipless_barrier"] += [int(top.origin[h]) for h in d["barriers"]]
        dv["pinch"] += d["pinches"]
        dv["boundary_pinch"] += [v for v in d["pinches"] if on_boundary[v]]
    info["boundary_pinches"] = len(dv["boundary_pinch"])
    h_other = new[np.isin(top.edge_keys(new), list(other))]
    per_group: dict = {}
    for h in h_other.tolist():
        g = int(group1[h // 3])
        if g not in defects:
            bad.append(f"cut {top.origin[h]}-{top.target[h]} is in a polygon that the tip cuts left simple")
        per_group.setdefault(g, []).append(h)
    for g, d in defects.items():
        hs = per_group.get(g, [])
        if not hs:
            bad.append(f"a polygon left non-simple by the tip cuts (barriers {d['barriers']}, pinches "
                       f"{d['pinches']}) got no cut")
            continue
        if len(d["barriers"]) + len(d["pinches"]) != 1 or len(hs) != 1:
            continue  # several defects: separated in lepp's own order, checked only by the results above
        if d["barriers"]:
            hb = d["barriers"][0]
            x, y = hb // 3, int(top.twin[hb]) // 3
            avoid = {int(top.origin[hb]), int(top.target[hb])}
        else:
            v = d["pinches"][0]
            f = np.flatnonzero(forest.fr & (top.origin == v) & (group1[np.arange(3 * T) // 3] == g))
            if f.size != 2:
                continue  # three or more visits: several pairs, processed in lepp's own order
            x, y, avoid = int(f[0] // 3), int(f[1] // 3), {v}
        best, score = balanced_cuts(forest, x, y, avoid, tol)
        key = int(top.edge_keys(hs[0]))
        info["balanced_checked"] += 1
        if best and key not in best:
            bad.append(f"separation cut {top.origin[hs[0]]}-{top.target[hs[0]]} is not the balanced cut "
                       f"(best |min(A1, A2) - A/2| = {score!r} at edges {best})")
    return bad, info


# --- invariance -----------------------------------------------------------------


def polygon_cycles(m) -> list:
    """Polygons as vertex cycles, each rotated to its smallest rotation, sorted (independent of numbering)."""
    off = np.asarray(m.offsets)
    verts = np.asarray(m.vertices).tolist()
    out = []
    for i in range(off.size - 1):
        c = tuple(verts[off[i] : off[i + 1]])
        k = c.index(min(c))
        out.append(c[k:] + c[:k])
    return sorted(out)


def exact_rational_points(points) -> list:
    """The points as pairs of `Fraction`s (exact), for checking that a transformation was exact."""
    return [(Fraction(float(x)), Fraction(float(y))) for x, y in np.asarray(points).tolist()]
