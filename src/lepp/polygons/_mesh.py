"""The polygon mesh: phases 2-5 end to end, and the `PolygonMesh` result.

triangulation → labels → regions → repair (host) → boundary walk → polygons.
"""

from __future__ import annotations

import dataclasses
import time

import jax
import numpy as np

from .._accel import Beside, threads_pay_off
from ..analysis import decide_longest, labels_and_regions
from ..errors import ErrorCode, MeshError, raise_on_error
from ..kernels import is_frontier, per_half_edge
from ..triangulation import Triangulation, fine_bucket_size, normalization_exponent, scaled
from ._boundary import tree_walk
from ._csr import CSRPolygons
from ._repair import (
    Criterion,
    Repair,
    mark_cuts,
    pinch_candidates,
    repair_barriers,
    repair_candidates,
    separate_remaining,
    tips_at,
    vertex_runs,
)
from ._trees import cut_links, tree_links

__all__ = ["PolygonMesh", "mesh"]


@dataclasses.dataclass(frozen=True)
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

    With `repair="none"` the polygons are the regions and may be non-simple;
    otherwise every polygon is simple.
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

    @property
    def num_tips(self) -> int:
        return int(self.tips.shape[0])

    def counts(self) -> dict:
        """The mesh's headline numbers (the paper's Table 1 columns)."""
        tri = self.triangulation
        valid = np.asarray(tri.valid)
        used = np.bincount(np.asarray(tri.triangles)[valid].reshape(-1), minlength=tri.num_points) > 0
        return {
            "vertices": int(used.sum()),  # padding points are not counted
            "triangles": int(valid.sum()),
            "terminal_edge_regions": self.num_regions,
            "barrier_edge_tips": self.num_tips,
            "polygons": self.num_polygons,
            "repair": self.repair,
        }




@jax.jit
def _frontier(labels, valid):
    """Frontier half-edges of the valid triangles, `(3T,)` bool."""
    return is_frontier(labels) & per_half_edge(valid)


def mesh(data, repair: Criterion = "max-area", *, triangulator: str = "triangle", pad: bool = True) -> PolygonMesh:
    """Polygon mesh of terminal-edge regions, repaired into simple polygons.

    **Arguments:**

    - `data`: a `Triangulation`, or `(V, 2)` points to Delaunay-triangulate.
    - `repair`: `"max-area"` (the paper's criterion, default), `"middle"`
      (the Polylla C++ criterion) or `"none"` (keep non-simple regions).
    - `triangulator`: `"triangle"` or `"scipy"`, for point input.
    - `pad`: run the kernels on arrays padded to `fine_bucket_size` (at most
      25 % larger), so that inputs of similar sizes share compiled kernels
      (each new shape costs seconds of compilation). The result is trimmed
      back: it does not depend on `pad`.

    **Returns:** a `PolygonMesh`. Not jittable (it runs jitted stages and a
    host repair step).
    """
    repair = Repair.parse(repair)
    times = {}
    t0 = time.perf_counter()
    tri = data if isinstance(data, Triangulation) else Triangulation.from_points(data, method=triangulator)
    times["triangulate"] = time.perf_counter() - t0
    user_tri, T_user = tri, tri.num_triangles
    if pad:
        T_pad, V_pad = fine_bucket_size(tri.num_triangles), fine_bucket_size(tri.num_points)
        if (T_pad, V_pad) != (tri.num_triangles, tri.num_points):
            tri = tri.pad(T_pad, V_pad)

    t0 = time.perf_counter()
    pts, tris, twins, cut, valid = tri.device_arrays()
    twins_np, valid_np = np.asarray(tri.twins), np.asarray(tri.valid)
    k = normalization_exponent(tri.points)  # the points' power-of-two scale (lepp.analysis.longest_edges_exact)
    longest_np, longest = decide_longest(tri.points, tri.triangles, tris, k)  # exactly, from float64
    labels, reg = labels_and_regions(longest, cut, valid)
    frontier_j = _frontier(labels, valid)
    barrier_j, code_j = repair_candidates(tris, twins, frontier_j, reg.region)
    raise_on_error(reg.error, "region pointer jumping", MeshError)
    labels_np = np.asarray(labels)
    region_np = np.asarray(reg.region)
    parent_np = np.asarray(reg.parent)
    times["labels_regions"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    points_np = scaled(tri.points, -k)  # the repair's areas, clear of overflow (exact scaling)
    tris_np = np.asarray(tri.triangles)
    frontier = np.asarray(frontier_j)
    bars = np.flatnonzero(np.asarray(barrier_j))
    # dispatched only now: run beside the region kernels, they slowed them (XLA:CPU runs them concurrently)
    links_j = tree_links(tris, twins, longest, frontier_j)
    runs_j = vertex_runs(pts, tris, code_j)  # on the device while the host repairs tips
    found = tips_at(bars, tris_np, twins_np, frontier)
    links = np.array(links_j)  # cut_links writes to it
    # where pinches may be, beside the tip repair (a second thread, lepp._accel._threads)
    pinch = Beside(lambda b=bars: pinch_candidates(*runs_j, b, tris_np),
                   threads_pay_off(found[0].size if repair != "none" else 0, "pinch candidates"))
    rr = repair_barriers(points_np, tris_np, twins_np, frontier, valid_np, parent_np, region_np, repair, found=found,
                         links=links, longest=longest_np)
    final = frontier.copy()
    mark_cuts(final, twins_np, rr.cut_half_edges)
    if repair != "none":  # barrier edges without tips, then pinches
        rr = separate_remaining(rr, bars, pinch.result(), points_np, tris_np, twins_np, final, region_np)
    parent_np = rr.parent
    times["repair"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    cut_links(links, twins_np, longest_np, rr.cut_half_edges)
    roots = np.flatnonzero(valid_np & (parent_np == np.arange(parent_np.shape[0])))
    offsets, wv, wh, poly, ok = tree_walk(links, tris_np, longest_np, twins_np, final, roots, valid_np)
    raise_on_error(0 if ok else ErrorCode.BROKEN_TREES, "boundary walk", MeshError)
    P = roots.size
    times["boundary"] = time.perf_counter() - t0

    tip_poly = poly[rr.barrier // 3] if rr.tips.size else np.zeros(0, np.int64)
    return PolygonMesh(
        points=np.asarray(user_tri.points),
        offsets=offsets,
        vertices=wv,
        half_edges=wh,
        polygon_of_triangle=poly[:T_user],
        region_of_triangle=region_np[:T_user],
        labels=labels_np[: 3 * T_user],
        frontier=final[: 3 * T_user],
        tips=rr.tips,
        tips_per_polygon=np.bincount(tip_poly, minlength=P).astype(np.int32),
        repair=repair.value,
        num_regions=int(reg.num_regions),
        triangulation=user_tri,
        timings=times,
    )
