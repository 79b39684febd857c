"""Properties of `lepp.mesh` polygons on drawn point sets and triangulations (Delaunay and not).

For every drawn triangulation (padded to power-of-two buckets, so the
pipeline compiles once per bucket), with each repair criterion, every check
of `reference.polygon_mesh_violations` (simple, CCW, cover without gap or
overlap, triangulation edges and vertices, k - 2 triangles per k-gon, no tip
left), plus:

- `repair="none"` gives the regions, each walked as one cycle of k + 2
  half-edges equal to a geometric (angle-sorted) walk;
- the max-area choice at every tip equals the brute-force search over the
  candidate edges (flood-filled `A1`, `A2`), and the whole repair equals a
  one-cut-at-a-time simulation (or refines it where a pinch had to be split);
- structured grids: one quadrilateral per square.
"""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lepp
import reference as ref
import strategies as sts
import triangulations as tg
from repair_checks import check_tip_choices, region_state_of

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
REPAIRS = ("max-area", "middle", "none")


def check_polygons(tri: lepp.Triangulation) -> dict:
    p = tg.padded(tri)
    T = tri.num_triangles
    out = {}
    for repair in REPAIRS:
        m = lepp.mesh(p, repair=repair)
        bad = ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=repair != "none")
        assert not bad, f"{repair}: " + "\n".join(bad[:10])
        out[repair] = m
    none = out["none"]
    pot = none.polygon_of_triangle[:T]
    np.testing.assert_array_equal(ref.canonical(pot), ref.canonical(none.region_of_triangle[:T]))
    np.testing.assert_array_equal(none.sizes, np.bincount(pot, minlength=none.num_polygons) + 2)
    walks = ref.angular_walks(tri.points, tri.triangles, none.frontier[: 3 * T], pot)
    for g in range(none.num_polygons):
        assert len(walks[g]) == 1
        hs = none.half_edges[none.offsets[g] : none.offsets[g + 1]].tolist()
        k = hs.index(walks[g][0][0])
        assert hs[k:] + hs[:k] == walks[g][0]
    for repair in ("max-area", "middle"):
        m = out[repair]
        np.testing.assert_array_equal(m.tips, none.tips)
        assert m.frontier[: 3 * T][none.frontier[: 3 * T]].all()  # the repair only adds frontier edges
    return out


@SETTINGS
@given(sts.delaunay_triangulations(max_points=150))
def test_delaunay(tri):
    check_polygons(tri)


@SETTINGS
@given(sts.flipped_triangulations(max_points=150))
def test_flipped_delaunay(tri):
    check_polygons(tri)


@SETTINGS
@given(sts.polygon_triangulations())
def test_polygon(tri):
    check_polygons(tri)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sts.constrained_triangulations(max_points=150))
def test_constrained(tri):
    out = check_polygons(tri)
    con = np.asarray(tri.constrained)
    for m in out.values():
        assert m.frontier[: con.size][con].all(), "a polygon crosses a constrained edge"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(sts.lightly_flipped_triangulations(), st.sampled_from(["max-area", "middle"]))
def test_repair_against_brute_force(tri, criterion):
    p = tg.padded(tri)
    T = tri.num_triangles
    m = lepp.mesh(p, repair=criterion)
    check_tip_choices(region_state_of(tri), criterion)  # every tip's choice against the brute force
    region_fr = ref.is_frontier_label(m.labels[: 3 * T])
    # the whole repair against the one-cut-at-a-time simulation
    fr = ref.repair_reference(tri.points, tri.triangles, region_fr, criterion)
    got = ref.canonical(m.polygon_of_triangle[:T])
    sim = ref.frontier_components(tri.triangles, fr)
    if not ref.has_pinch(tri.triangles, fr):
        np.testing.assert_array_equal(got, sim)
    else:
        assert np.unique(got * (T + 1) + sim).size == got.max() + 1
    assert not ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=True)


@settings(max_examples=20, deadline=None)
@given(st.integers(2, 9), st.sampled_from(["same", "alternate", "random"]), sts.seeds, st.sampled_from(REPAIRS))
def test_structured_grid(n, diagonals, seed, repair):
    pts, tris = tg.structured_grid(n, diagonals, rng=np.random.default_rng(seed))
    tri = lepp.Triangulation.from_arrays(pts, tris)
    m = lepp.mesh(tg.padded(tri), repair=repair)
    assert m.num_polygons == (n - 1) ** 2 and m.num_tips == 0
    np.testing.assert_array_equal(m.sizes, 4)
    pot = m.polygon_of_triangle[: tri.num_triangles]
    np.testing.assert_array_equal(pot[0::2], pot[1::2])
    np.testing.assert_allclose(m.areas(), 1.0)
    assert not ref.polygon_mesh_violations(m, pts, tri.triangles, repaired=True)


@SETTINGS
@given(sts.point_sets(max_points=150))
def test_points_in_input_order(pts):
    """`lepp.mesh(points)` keeps the input points, in order, all of them polygon vertices."""
    m = lepp.mesh(tg.padded(lepp.Triangulation.from_points(pts)))
    np.testing.assert_array_equal(m.points[: len(pts)], pts)
    tri = m.triangulation
    assert not ref.polygon_mesh_violations(m, pts, np.asarray(tri.triangles)[np.asarray(tri.valid)], repaired=True)
