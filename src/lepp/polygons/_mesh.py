"""The polygon mesh: phases 2-5 end to end, and the `PolygonMesh` result.

triangulation → labels → regions → repair (host) → boundary walk → polygons.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import time

import numpy as np

from .._accel import jit
from ..analysis import decide_longest, labels_and_regions
from ..errors import ErrorCode, MeshError, raise_on_error
from ..kernels import is_frontier, per_half_edge
from ..triangulation import Triangulation, fine_bucket_size, normalization_exponent, scaled, used_points
from ._boundary import tree_walk
from ._csr import CSRPolygons
from ._polylla import PolyllaFixes, polylla_fields
from ._criteria import Criterion, Repair
from ._repair import mark_cuts, repair_barriers
from ._separate import separate_remaining
from ._tips import pinch_candidates, repair_candidates, tips_at, vertex_runs
from ._trees import cut_links, tree_links

__all__ = ["PolygonMesh", "mesh"]


@dataclasses.dataclass(frozen=True, repr=False)
class PolygonMesh(CSRPolygons):
    """A polygon mesh made of terminal-edge regions (NumPy arrays).

    - `points`: `(V, 2)` float, the triangulation's vertices (input order).
    - `offsets`: `(P + 1,)` int64 and `vertices`: `(N,)` int32: polygon `i`
      is `vertices[offsets[i]:offsets[i + 1]]`, counter-clockwise. Every
      polygon is a tree of triangles linked across their longest edges, and
      polygon `i` is the tree of the `i`-th root triangle `r` (roots in
      increasing id; of a terminal pair, the smaller). Its walk starts with
      `r`'s longest half-edge `L` when that is a polygon edge, else with the
      polygon edge the walk would take after `L` (the first frontier
      half-edge clockwise around the end of `L` from `next(L)`).
    - `half_edges`: `(N,)` int32, the triangulation half-edge that each
      polygon edge is (from `vertices[k]` to the next vertex).
    - `polygon_of_triangle`: `(T,)` int32, polygon of every triangle.
    - `region_of_triangle`: `(T,)` int32, terminal-edge region (before repair).
    - `labels`: `(3T,)` int8 `EdgeLabel` of every half-edge (before repair).
    - `frontier`: `(3T,)` bool, polygon borders after repair.
    - `tips`: `(K,)` int32 barrier-edge tips found in the regions.
    - `tips_per_polygon`: `(P,)` int32, tips repaired inside each polygon.
    - `repair`: the criterion used; `num_regions`: terminal-edge regions.
    - `timings`: seconds per phase.
    - `polylla_fixes`: with `repair="polylla"`, a `PolyllaFixes` (the
      polygons lepp fixed where the C++ reference leaves them non-simple,
      and the reference's own counts); None otherwise.

    With `repair="none"` the polygons are the regions and may be non-simple;
    otherwise every polygon is simple. With `repair="polylla"` the polygons
    are those of the C++ reference and in its order, each starting where its
    OFF output starts it (`lepp.polygons._polylla`; labels and regions from
    its longest-edge rule), apart from the `polylla_fixes`.
    """

    points: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    half_edges: np.ndarray
    polygon_of_triangle: np.ndarray
    region_of_triangle: np.ndarray
    labels: np.ndarray
    frontier: np.ndarray
    tips: np.ndarray
    tips_per_polygon: np.ndarray
    repair: str
    num_regions: int
    triangulation: Triangulation
    timings: dict = dataclasses.field(default_factory=dict, compare=False)
    polylla_fixes: PolyllaFixes | None = None

    @property
    def num_tips(self) -> int:
        return int(self.tips.shape[0])

    def polygon_data(self) -> dict:
        """`{"region": (P,) int32 terminal-edge region of every polygon, "tips_repaired": (P,) int32}`."""
        valid = np.asarray(self.triangulation.valid)
        region = np.zeros(self.num_polygons, dtype=np.int32)
        region[self.polygon_of_triangle[valid]] = self.region_of_triangle[valid]
        return {"region": region, "tips_repaired": np.asarray(self.tips_per_polygon, dtype=np.int32)}

    def _repr_fields(self) -> dict:
        return {"triangles": self.triangulation.num_triangles, "regions": self.num_regions,
                "tips": self.num_tips, "repair": self.repair}

    def counts(self) -> dict:
        """The mesh's headline numbers (the paper's Table 1 columns)."""
        tri = self.triangulation
        valid = np.asarray(tri.valid)
        return {
            "vertices": int(used_points(np.asarray(tri.triangles), tri.num_points, valid).sum()),  # padding points are not counted
            "triangles": int(valid.sum()),
            "terminal_edge_regions": self.num_regions,
            "barrier_edge_tips": self.num_tips,
            "polygons": self.num_polygons,
            "repair": self.repair,
        }


@jit
def _frontier(labels, valid):
    """Frontier half-edges of the valid triangles, `(3T,)` bool."""
    return is_frontier(labels) & per_half_edge(valid)


def mesh(data, repair: Criterion = "max-area", *, triangulator: str = "triangle", pad: bool = True,
         progress=None) -> PolygonMesh:
    """Polygon mesh of terminal-edge regions, repaired into simple polygons.

    **Arguments:**

    - `data`: a `Triangulation`, or `(V, 2)` points (array-like) to Delaunay-triangulate.
    - `repair`: `"max-area"` (the paper's criterion, default), `"middle"`
      (the Polylla C++ criterion), `"none"` (keep non-simple regions) or
      `"polylla"` (the Polylla C++ code's own polygons, in its order, with
      its non-simple ones fixed; see `PolygonMesh`).
    - `triangulator`: `"triangle"` or `"scipy"`, for point input.
    - `pad`: run the kernels on arrays padded to `fine_bucket_size` (at most
      25 % larger), so that inputs of similar sizes share compiled kernels
      (each new shape costs seconds of compilation). The result is trimmed
      back: it does not depend on `pad`.
    - `progress`: None, or a callable that takes a phase name and returns a
      context manager, entered around that phase (to show progress or time
      it): `"triangulate"` (point input only), `"labels_regions"`,
      `"repair"`, `"boundary"` (other names for `"polylla"`). The phases'
      seconds are in `PolygonMesh.timings` either way.

    Points are best given as points: `mesh` then keeps a single (padded)
    copy of the triangulation it makes.

    **Returns:** a `PolygonMesh`. Not jittable (it runs jitted stages and a
    host repair step).
    """
    repair = Repair.parse(repair)
    times = {}
    timed = functools.partial(_timed, times, progress)
    if isinstance(data, Triangulation):
        user_tri, times["triangulate"] = data, 0.0
    else:
        with timed("triangulate"):  # phase 1
            user_tri = Triangulation.from_points(data, method=triangulator)
    tri = _padded(user_tri) if pad else user_tri
    T, V = user_tri.num_triangles, user_tri.num_points
    if user_tri is not data:  # our own: keep the padded copy only, the result's triangulation is a view of it
        user_tri = None
    if repair == Repair.POLYLLA:  # the reference's own algorithm (lepp/polygons/_polylla.py)
        fields = polylla_fields(tri, T, timed)
        user_tri = tri.trimmed(T, V) if user_tri is None else user_tri
        return PolygonMesh(points=np.asarray(user_tri.points), repair=repair.value, triangulation=user_tri,
                           timings=times, **fields)
    with timed("labels_regions"):  # phases 2-3, JAX kernels
        st = _label_and_group(tri)
    with timed("repair"):  # phase 5, host: cut the regions at their barrier-edge tips
        tips, barrier, final, links, roots = _repair(st, repair)
    with timed("boundary"):  # phase 4, host: walk every polygon's tree of triangles
        offsets, vertices, half_edges, poly = _walk(st, final, links, roots)

    user_tri = tri.trimmed(T, V) if user_tri is None else user_tri
    P = offsets.size - 1
    tip_poly = poly[barrier // 3] if tips.size else np.zeros(0, np.int64)
    return PolygonMesh(
        points=np.asarray(user_tri.points),
        offsets=offsets,
        vertices=vertices,
        half_edges=half_edges,
        polygon_of_triangle=poly[:T],
        region_of_triangle=st.region[:T],
        labels=st.labels[: 3 * T],
        frontier=final[: 3 * T],
        tips=tips,
        tips_per_polygon=np.bincount(tip_poly, minlength=P).astype(np.int32),
        repair=repair.value,
        num_regions=st.num_regions,
        triangulation=user_tri,
        timings=times,
    )


@contextlib.contextmanager
def _timed(times: dict, progress, phase: str):
    with contextlib.nullcontext() if progress is None else progress(phase):
        t0 = time.perf_counter()
        yield
        times[phase] = time.perf_counter() - t0


def _padded(tri: Triangulation) -> Triangulation:
    """`tri` padded to `fine_bucket_size` triangles and points (itself when already that size)."""
    T_pad, V_pad = fine_bucket_size(tri.num_triangles), fine_bucket_size(tri.num_points)
    return tri if (T_pad, V_pad) == (tri.num_triangles, tri.num_points) else tri.pad(T_pad, V_pad)


@dataclasses.dataclass
class _Stage:
    """The triangulation and what phases 2-3 found, host (NumPy) and device (JAX) copies side by side."""

    tri: Triangulation
    k: int  # the points' power-of-two scale (`normalization_exponent`)
    tris: np.ndarray  # (T, 3) int32
    twins: np.ndarray  # (3T,) int32, real twins
    valid: np.ndarray  # (T,) bool
    longest: np.ndarray  # (T,) int32, decided exactly (lepp.analysis.longest_edges_exact)
    labels: np.ndarray  # (3T,) int8
    region: np.ndarray  # (T,) int32
    parent: np.ndarray | None  # (T,) int32, region trees (`region_parents`); None after the repair
    num_regions: int
    frontier: np.ndarray | None  # (3T,) bool, region borders; None after the repair
    barriers: np.ndarray  # (B,) int64, barrier half-edges (`repair_candidates`)
    device: dict  # the same as JAX arrays: tris, twins, longest, frontier, code


def _label_and_group(tri: Triangulation) -> _Stage:
    """Longest edges (exactly), edge labels, regions and the repair's candidate half-edges."""
    tris, twins, cut, valid = tri.device_arrays(points=False)  # the geometry is decided from the host's float64
    k = normalization_exponent(tri.points)
    longest_np, longest = decide_longest(tri.points, tri.triangles, tris, k)
    labels, reg = labels_and_regions(longest, cut, valid)
    frontier = _frontier(labels, valid)
    barrier, code = repair_candidates(tris, twins, frontier, reg.region)
    raise_on_error(reg.error, "region pointer jumping", MeshError)
    return _Stage(
        tri=tri, k=k, tris=np.asarray(tri.triangles), twins=np.asarray(tri.twins), valid=np.asarray(tri.valid),
        longest=longest_np, labels=np.asarray(labels), region=np.asarray(reg.region),
        parent=np.asarray(reg.parent), num_regions=int(reg.num_regions), frontier=np.asarray(frontier),
        barriers=np.flatnonzero(np.asarray(barrier)),
        device=dict(tris=tris, twins=twins, longest=longest, frontier=frontier, code=code),
    )


def _repair(st: _Stage, repair: Repair):
    """Cut every region at its tips (`repair_barriers`), then the barrier edges without tips and the pinches.

    **Returns:** `(tips, barrier, final, links, roots)`: the tips and their
    barrier half-edges (`RepairResult`), the `(3T,)` bool polygon borders
    after the cuts, the `(T, 2)` tree links with the cuts applied and the
    `(P,)` sorted roots of the trees that are the polygons.
    """
    d = st.device
    # issued once the regions are on the host: run concurrently with the region kernels, they slowed them
    links_j = tree_links(d["tris"], d["twins"], d["longest"], d["frontier"])
    runs_j = vertex_runs(st.tri.num_points, d["tris"], d["code"])
    points = scaled(st.tri.points, -st.k)  # the repair's areas, clear of overflow (exact scaling)
    found = tips_at(st.barriers, st.tris, st.twins, st.frontier)
    links = np.array(links_j)  # cut_links writes to it
    del links_j  # the device copy, before the repair's own arrays are made
    rr = repair_barriers(points, st.tris, st.twins, st.frontier, st.valid, st.parent, st.region, repair,
                         found=found, links=links, longest=st.longest)
    final = st.frontier.copy()
    mark_cuts(final, st.twins, rr.cut_half_edges)
    if repair != "none":
        pinches = pinch_candidates(*runs_j, st.barriers, st.tris, st.region)
        del runs_j
        rr = separate_remaining(rr, st.barriers, pinches, points, st.tris, st.twins, final, st.region)
    st.device.clear()  # the walk reads the host arrays only: free the device copies before it
    st.parent = st.frontier = None  # and what only the repair reads (`final` is the walk's frontier)
    cut_links(links, st.twins, st.longest, rr.cut_half_edges)
    roots = np.flatnonzero(st.valid & (rr.parent == np.arange(rr.parent.shape[0])))
    return rr.tips, rr.barrier, final, links, roots  # not rr.parent: the walk needs the roots only


def _walk(st: _Stage, final: np.ndarray, links: np.ndarray, roots: np.ndarray):
    """CSR polygons of the trees left by the cuts: `(offsets, vertices, half_edges, polygon_of_triangle)`."""
    offsets, vertices, half_edges, poly, ok = tree_walk(links, st.tris, st.longest, st.twins, final, roots, st.valid)
    raise_on_error(0 if ok else ErrorCode.BROKEN_TREES, "boundary walk", MeshError)
    return offsets, vertices, half_edges, poly
