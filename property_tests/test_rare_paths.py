"""Rare paths of lepp reached on purpose, each with a check that the path was taken (issue 14, item 4).

Seeded samples of `strategies.py` (`(family, seed, size)`, found by
search: these are the cases that killed the mutants of `mutants.py`):

- a region that wraps around others and closes on itself along a barrier
  edge with no tip, which `separate` must cut (and with the balanced cut,
  checked against the brute force of `theory.balanced_cuts`);
- a pinch at a boundary vertex with three fans, two of them one polygon;
- a pinch at an interior vertex one region surrounds, with four fans;
- an overflow of the buffers of the distinct-vertex count (the slow
  fallback) on a triangulation where a region owns two runs of corners at a
  vertex, so duplicates must be removed there too;
- `lepp.mesh(..., pad=False)` equal to the padded mesh, array for array;
- examples/jax_pipeline.py: with the labelling held fixed, every gradient
  step lowers the objective.

The preconditions are checked with `theory.py` (what the tip cuts leave,
counted from outside) and, for the buffer overflow, with the kernel's own
private stages (`lepp.kernels._reductions`: there is no other way to see
which branch ran).
"""

import importlib.util
import os

import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import strategies as sts
import theory as th
import triangulations as tg
from lepp.kernels import _reductions  # internals: the candidate buffers of region_vertex_counts

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: (family, seed, points) of samples whose tip cuts leave a barrier edge with no tip: a wrap-around.
TIPLESS_BARRIERS = [("cracks", 165, 195), ("cracks", 189, 219), ("flipped", 51, 81), ("flipped", 290, 100)]
#: ... a pinch (a polygon touching itself at a vertex without a barrier edge).
PINCHES = [("cracks", 145, 175), ("cracks", 147, 177), ("flipped", 189, 219), ("flipped", 303, 113)]
#: ... a pinch at a boundary vertex with three fans.
BOUNDARY_PINCHES = [("pslg", 284, 94)]
#: ... a pinch at an interior vertex that one region surrounds, with four fans (the fewest there).
SURROUNDED_PINCHES = [("clustered", 2000, 104)]
#: ... overflowing candidate buffers in region_vertex_counts with a region owning two runs at a vertex.
OVERFLOWS = [("flipped", 303, 113)]


def mesh_and_check(case, criterion="max-area"):
    s = sts.sample(*case)
    tri = s.tri
    top = th.Topology.of(tri.points, tri.triangles, tri.constrained)
    m = lepp.mesh(sts.padded(tri), repair=criterion)
    bad = th.check_polygons(top, m, repaired=True)
    rbad, info = th.check_repair(top, m, criterion)
    assert not bad + rbad, f"{case}: " + "\n".join((bad + rbad)[:5])
    return top, m, info


@pytest.mark.parametrize("case", TIPLESS_BARRIERS)
def test_tipless_barrier_is_separated_by_the_balanced_cut(case):
    top, m, info = mesh_and_check(case)
    assert info["tipless_barriers"] >= 1, "precondition: the tip cuts leave a barrier edge without tip"
    assert info["other_cuts"] >= 1


def test_some_tipless_barrier_is_checked_against_the_brute_force():
    assert sum(mesh_and_check(c)[2]["balanced_checked"] for c in TIPLESS_BARRIERS + PINCHES) >= 3


def frontier_degree_after_tip_cuts(top, m) -> np.ndarray:
    """`(V,)` frontier edges at every vertex once the tip cuts of the max-area mesh `m` are replayed (`theory.py`)."""
    T = top.num_triangles
    region_fr = np.isin(m.labels[: 3 * T], (th.FRONTIER, th.BOUNDARY_TERMINAL))
    cuts = set(top.edge_keys(np.flatnonzero(m.frontier[: 3 * T] & ~region_fr)).tolist())
    _, forest, _, _ = th.replay_tip_repair(top, region_fr, cuts, "max-area")
    return th.frontier_degree(top, forest.fr)


@pytest.mark.parametrize("case", PINCHES + BOUNDARY_PINCHES)
def test_pinch_is_separated(case):
    top, m, info = mesh_and_check(case)
    assert info["pinches"] >= 1, "precondition: the tip cuts leave a pinch"


@pytest.mark.parametrize("case", BOUNDARY_PINCHES)
def test_boundary_pinch_with_three_fans(case):
    top, m, info = mesh_and_check(case)
    (v, *_) = info["defect_vertices"]["boundary_pinch"]
    # a boundary vertex with 4 frontier edges after the tip cuts has 3 fans
    assert frontier_degree_after_tip_cuts(top, m)[v] == 4, "precondition: three fans at the boundary pinch"
    assert (top.origin[top.twin < 0] == v).any(), "precondition: the pinch is on the boundary"


@pytest.mark.parametrize("case", SURROUNDED_PINCHES)
def test_pinch_at_a_vertex_one_region_surrounds(case):
    """Where one region surrounds a vertex its fans make a cycle: a pinch needs four of them, parted by four
    separators (barrier edges and cuts), the fewest `lepp.polygons._tips.pinch_candidates` searches there."""
    top, m, info = mesh_and_check(case)
    degree = frontier_degree_after_tip_cuts(top, m)
    interior = np.ones(top.num_points, bool)
    interior[top.origin[top.twin < 0]] = False
    surrounded = [v for v in info["defect_vertices"]["pinch"] if interior[v] and degree[v] == 4
                  and np.unique(m.region_of_triangle[np.flatnonzero(top.origin == v) // 3]).size == 1]
    assert surrounded, "precondition: a pinch at an interior vertex of one region, four frontier edges after the tip cuts"


def candidate_buffers_overflow(tri: lepp.Triangulation) -> bool:
    """Whether `region_vertex_counts` takes its fallback on `tri` (its own stages, run one by one)."""
    res = lepp.analyze(tri, vertex_counts=False)
    pts, tris, twins, cut, valid = tri.device_arrays()
    region = jnp.asarray(res.region)
    code, _ = _reductions._corner_runs(tris, twins, region)
    candidate, _ = _reductions._run_starts(tris, _reductions.per_vertex_sums(pts, tris, code), code,
                                           jnp.asarray(res.labels), region)
    listed, num = _reductions._candidate_triangles(candidate)
    g, n = _reductions._candidate_half_edges(listed, candidate)
    return int(num) > listed.shape[0] or int(n) > g.shape[0]


def repeated_runs(top: th.Topology, region) -> int:
    """`(region, vertex)` pairs with two or more runs of corners (the duplicates the count must remove)."""
    T = top.num_triangles
    h = np.arange(3 * T)
    region = np.asarray(region)[:T].astype(np.int64)
    start = (top.twin < 0) | (region[np.maximum(top.twin, 0) // 3] != region[h // 3])
    key = (region[h // 3] * top.num_points + top.origin)[start]
    _, count = np.unique(key, return_counts=True)
    return int((count > 1).sum())


@pytest.mark.parametrize("case", OVERFLOWS)
def test_vertex_count_overflow_with_repeated_runs(case):
    tri = sts.sample(*case).tri
    p = sts.padded(tri)
    top = th.Topology.of(tri.points, tri.triangles, tri.constrained)
    res = lepp.analyze(p)
    assert candidate_buffers_overflow(p), "precondition: the fallback runs"
    assert repeated_runs(top, res.region) >= 1, "precondition: some region owns two runs at a vertex"
    assert not th.check_vertex_counts(top, res.region, res.num_vertices, res.num_regions)


def test_lattices_overflow_the_vertex_count_buffers():
    """Exact lattices (many small regions) take the fallback too, and count right."""
    for seed in (45, 51):
        tri = sts.sample("lattice", seed, 30 + seed % 220).tri
        p = sts.padded(tri)
        assert candidate_buffers_overflow(p)
        res = lepp.analyze(p)
        top = th.Topology.of(tri.points, tri.triangles)
        assert not th.check_vertex_counts(top, res.region, res.num_vertices, res.num_regions)


@pytest.mark.parametrize("case", [TIPLESS_BARRIERS[0], ("pslg", 7, 60)])
def test_unpadded_mesh_equals_padded(case):
    """`pad=False` (kernels on the exact shapes: compiles for them) gives the padded mesh, array for array."""
    tri = sts.sample(*case).tri
    a, b = lepp.mesh(tri, pad=False), lepp.mesh(tri)
    for f in ("points", "offsets", "vertices", "half_edges", "polygon_of_triangle", "region_of_triangle", "labels",
              "frontier", "tips", "tips_per_polygon"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
    assert (a.num_regions, a.repair) == (b.num_regions, b.repair)
    assert a.triangulation.num_triangles == tri.num_triangles  # really unpadded


def test_pipeline_objective_falls_with_the_labelling_fixed():
    spec = importlib.util.spec_from_file_location("jax_pipeline", os.path.join(ROOT, "examples", "jax_pipeline.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    points, movable = mod.square_points(np.random.default_rng(0), 60, 10)
    history, restarts, *_ = mod.optimise(points, movable, outer=2, inner=4, lr=2e-3)
    bounds = restarts + [len(history) - 1]
    for a, b in zip(bounds, bounds[1:]):
        seg = np.asarray(history[a:b])
        assert seg.size >= 2 and (np.diff(seg) < 0).all(), f"steps {a}..{b - 1}: {seg.tolist()}"
    assert history[-1] < history[0]


def test_from_arrays_accepts_slivers_on_the_boundary():
    """A valid triangulation whose boundary loop starts at a sliver (area 1e-18) is not an overlap.

    Triangle's Delaunay triangulation of a near-collinear run (exact
    predicates: every triangle is counter-clockwise); `from_arrays` took the
    centroid of the loop's first boundary triangle, which rounds onto its
    boundary edge, and reported the triangulation covered 0 times.
    """
    rng = np.random.default_rng(2029)
    pts, tris = tg.delaunay(sts.clustered_with_runs(rng, int(rng.integers(4, 200))))
    top = th.Topology.of(pts, tris)
    boundary_tris = top.twin.reshape(-1, 3).min(axis=1) < 0
    assert (top.areas()[boundary_tris] < 1e-17).any(), "precondition: slivers on the boundary"
    assert (top.areas() > 0).all()
    tri = lepp.Triangulation.from_arrays(pts, tris)  # check_overlap=True
    assert tri.num_triangles == len(tris)


def test_exact_area_ties_do_not_depend_on_the_triangle_numbering():
    """A mirror-symmetric polygon whose two middle candidates tie exactly for dA (Definition 3.2).

    lepp sums subtree areas in floating point in an order that follows the
    triangle ids, so an exact tie used to come out as a 1-ulp decrease or
    not, and renumbering the triangles changed the chosen cut.
    """
    tri = sts.sample("mirrored", 51, 42).tri
    top = th.Topology.of(tri.points, tri.triangles)
    base = lepp.mesh(sts.padded(tri))
    _, info = th.check_repair(top, base, "max-area")
    assert info["tip_cuts"] >= 3
    cycles = th.polygon_cycles(base)
    pts, tris = np.asarray(tri.points), np.asarray(tri.triangles)
    for seed in range(4):
        rng = np.random.default_rng(seed)
        perm = rng.permutation(tri.num_triangles)
        moved = lepp.Triangulation.from_arrays(pts, np.roll(tris[perm], int(rng.integers(3)), axis=1))
        assert th.polygon_cycles(lepp.mesh(sts.padded(moved))) == cycles, f"numbering {seed}"
