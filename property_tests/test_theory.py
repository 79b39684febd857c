"""The paper's theory on every generator family, checked by `theory.py` alone (no `tests/reference.py`).

For each drawn sample (`strategies.samples`: all eight families, sizes up
to about 500 triangles; `hypothesis.target` steers the search towards more
barrier-edge tips), padded to power-of-two buckets:

- Section 2 (`theory.check_regions`): lepp's labels are the paper's, its
  regions are the classes of "same terminal edge" found by walking every
  Lepp (Definitions 2.1-2.2), Lemma 2.4, exact cover with the areas adding
  up, the regions are the components across non-frontier edges and trees;
  `lepp.analyze`'s areas, triangle and distinct-vertex counts per region
  equal plain sums and counts;
- polygons and repair (`theory.check_polygons`, `theory.check_repair`) for
  `max-area`, `middle` and `none` (and the polygons of `polylla`): simple CCW polygons of triangulation
  edges, `k` edges for `k - 2` triangles, no tip and no barrier edge left,
  every tip cut replayed from Section 3.3 (Definitions 3.1-3.2 with `A1`,
  `A2` by flood fill; the middle candidate), every other cut inside a
  polygon the tip cuts left non-simple;
- both readings of Definition 2.3 (`theory.lepp_tips`, `theory.paper_tips`)
  and their relation (docs/algorithm.md, "Tip readings");
- invariance of the whole mesh (polygons as vertex cycles) under renumbering
  the triangles, rotating the vertices inside each triangle, turning the
  points by 90 degrees, scaling them by a power of two and (where no
  coordinate rounds) moving them by an integer vector: exact
  transformations of the input.
"""

import numpy as np
from hypothesis import HealthCheck, example, given, settings, target
from hypothesis import strategies as st

import lepp
import strategies as sts
import theory as th

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def topology(tri: lepp.Triangulation) -> th.Topology:
    return th.Topology.of(tri.points, tri.triangles, tri.constrained)


@SETTINGS
@given(sts.samples())
def test_regions_follow_section_2(s):
    tri = s.tri
    top = topology(tri)
    reg = th.regions_of(top)
    res = lepp.analyze(sts.padded(tri))
    target(float(th.lepp_tips(top, reg.frontier).size), label="tips")
    bad = th.check_regions(top, reg, res.labels, res.region, res.num_regions, res.area, res.num_triangles)
    bad += th.check_vertex_counts(top, res.region, res.num_vertices, res.num_regions)
    assert not bad, f"{s.family}/{s.kind}: " + "\n".join(bad[:5])


@settings(SETTINGS, max_examples=200)
@given(sts.samples(), st.sampled_from(["max-area", "middle", "none", "polylla"]))
@example(sts.sample("cracks", 165, 195), "max-area")  # a tipless barrier left by the tip cuts
@example(sts.sample("pslg", 284, 94), "max-area")  # a boundary pinch with three fans
@example(sts.sample("flipped", 303, 113), "middle")  # a pinch
def test_polygons_and_repair_follow_section_3(s, criterion):
    tri = s.tri
    top = topology(tri)
    m = lepp.mesh(sts.padded(tri), repair=criterion)
    target(float(m.num_tips), label="tips")
    bad = th.check_polygons(top, m, repaired=criterion != "none")
    if criterion == "polylla":  # the C++ code's own cuts (docs/algorithm.md, section 6): simple polygons only
        assert not bad, f"{s.family}/{s.kind} (polylla): " + "\n".join(bad[:5])
        return
    rbad, info = th.check_repair(top, m, criterion)
    bad += rbad
    target(float(info["other_cuts"]), label="separations")
    assert not bad, f"{s.family}/{s.kind} ({criterion}): " + "\n".join(bad[:5])
    if criterion == "none":  # the regions themselves: Section 2 on the mesh's own arrays
        bad = th.check_regions(top, th.regions_of(top), m.labels, m.region_of_triangle, m.num_regions)
        assert not bad, "\n".join(bad[:5])


@SETTINGS
@given(sts.samples())
def test_tip_readings(s):
    """lepp's tips are the paper's literal tips that carry no other frontier edge (docs/algorithm.md)."""
    tri = s.tri
    top = topology(tri)
    m = lepp.mesh(sts.padded(tri))
    T = tri.num_triangles
    region_fr = np.isin(m.labels[: 3 * T], (th.FRONTIER, th.BOUNDARY_TERMINAL))
    region = m.region_of_triangle[:T]
    ours, paper = th.lepp_tips(top, region_fr), th.paper_tips(top, region_fr, region)
    target(float(np.setdiff1d(paper, ours).size), label="paper-only tips")
    np.testing.assert_array_equal(np.sort(m.tips), ours)
    assert np.isin(ours, paper).all(), "a lepp tip is not a tip of Definition 2.3"
    deg = th.frontier_degree(top, region_fr)
    bar = th.barrier_edges(top, region_fr, region)
    bdeg = np.bincount(np.concatenate([top.origin[bar], top.target[bar]]), minlength=top.num_points)
    only = np.setdiff1d(paper, ours)
    # where the readings differ, the barrier edge ends at a vertex with other, non-barrier frontier edges
    assert (deg[only] >= 2).all() and (bdeg[only] == 1).all()
    # and a lepp tip's one frontier edge is a barrier edge (both sides in its region)
    assert (bdeg[ours] == 1).all()
    # after the repair neither reading finds a tip: no barrier edge is left at all
    fr = m.frontier[: 3 * T]
    poly = m.polygon_of_triangle[:T]
    assert th.barrier_edges(top, fr, poly).size == 0
    assert th.paper_tips(top, fr, poly).size == 0 and th.lepp_tips(top, fr).size == 0


@settings(SETTINGS, max_examples=60)
@given(sts.samples(), sts.seeds, st.integers(-60, 60))
@example(sts.sample("mirrored", 51, 42), 0, 0)  # exact dA ties (test_rare_paths.py)
def test_exact_transformations_change_no_polygon(s, seed, k):
    """Renumbered triangles, rotated corners, a quarter turn, `2^k` scaling and (where it is exact) an integer
    translation: the same polygons."""
    tri = s.tri
    rng = np.random.default_rng(seed)
    base = th.polygon_cycles(lepp.mesh(sts.padded(tri)))
    T = tri.num_triangles
    pts, tris = np.asarray(tri.points), np.asarray(tri.triangles)
    perm = rng.permutation(T)
    shift = rng.integers(0, 3, size=T)
    rolled = np.take_along_axis(tris[perm], (np.arange(3)[None, :] + shift[:, None]) % 3, axis=1)
    variants = {
        "renumbered and rotated triangles": (pts, rolled),
        "quarter turn": (np.stack([-pts[:, 1], pts[:, 0]], axis=1), tris),
        f"scaled by 2^{k}": (pts * 2.0**k, tris),
    }
    shift = rng.integers(-10**6, 10**6, size=2).astype(np.float64)
    if th.exact_rational_points(pts + shift) == [(x + int(shift[0]), y + int(shift[1]))
                                                for x, y in th.exact_rational_points(pts)]:
        variants[f"moved by {shift.tolist()} (exactly)"] = (pts + shift, tris)  # lattices, dyadic points
    for name, (p, t) in variants.items():
        moved = sts.rebuilt(tri, p, t)
        assert th.polygon_cycles(lepp.mesh(sts.padded(moved))) == base, f"{s.family}/{s.kind}: {name}"


def test_mirror_changes_no_region():
    """A mirror image keeps every squared length, so every region (the repair's clockwise order turns)."""
    rng = np.random.default_rng(5)
    for fam in ("uniform", "lattice", "pslg"):
        tri = sts.FAMILIES[fam](rng, 120).tri
        pts, tris = np.asarray(tri.points), np.asarray(tri.triangles)
        mirrored = sts.rebuilt(tri, pts * [-1.0, 1.0], tris[:, ::-1])
        a, b = lepp.analyze(sts.padded(tri)), lepp.analyze(sts.padded(mirrored))
        T = tri.num_triangles
        assert th.same_partition(a.region[:T], b.region[:T])
        assert a.num_regions == b.num_regions


def test_label_values_are_lepps():
    """`theory.py` compares lepp's labels by value: the values of `lepp.kernels.EdgeLabel`."""
    L = lepp.kernels.EdgeLabel
    assert (th.FRONTIER, th.INTERNAL, th.TERMINAL, th.BOUNDARY_TERMINAL) == (L.FRONTIER, L.INTERNAL, L.TERMINAL,
                                                                              L.BOUNDARY_TERMINAL)
