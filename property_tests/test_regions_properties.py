"""Properties of terminal-edge regions (paper, Section 2) on Delaunay and non-Delaunay triangulations.

For every drawn triangulation (padded to power-of-two buckets):

- Lemma 2.4: every vertex of every region is an endpoint of a frontier edge
  of that region;
- the regions cover every triangle exactly once and their areas add up to
  the triangulation's area;
- every non-frontier edge joins two triangles of the same region;
- each region is edge-connected through its non-frontier edges (the regions
  are exactly the components of the non-frontier adjacency);
- labels, regions and per-region reductions equal the NumPy reference.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

import lepp
import lepp.kernels
import reference as ref
import strategies as sts
import triangulations as tg
from precision import approx, assert_close, tolerances

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def check_region_properties(tri: lepp.Triangulation) -> None:
    p = tg.padded(tri)
    res = lepp.analyze(p)
    T, V, Tp = tri.num_triangles, tri.num_points, p.num_triangles
    tris = np.asarray(tri.triangles)
    tw = np.asarray(tri.twins)
    lab = res.labels[: 3 * T]
    region = res.region[:T]
    R = res.num_regions
    fr = np.isin(lab, (lepp.kernels.EdgeLabel.FRONTIER, lepp.kernels.EdgeLabel.BOUNDARY_TERMINAL))
    origin = tris.reshape(-1)
    target = np.roll(tris, -1, axis=1).reshape(-1)
    reg_h = np.repeat(region, 3)

    # cover: every triangle in exactly one region, ids compact, padding in none
    assert (res.region[T:] == Tp).all()
    assert region.min() >= 0 and region.max() < R
    np.testing.assert_array_equal(np.bincount(region, minlength=R), res.num_triangles)
    assert res.num_triangles.min() >= 1 and res.num_triangles.sum() == T
    extent2 = float(np.ptp(np.asarray(tri.points, dtype=np.float64), axis=0).max()) ** 2
    # positive (in float32, slivers far below the points' extent may round to 0)
    assert (res.area > -tolerances(res.area, 0.0, 0.0, scale=extent2)[1]).all()
    assert res.area.sum() == approx(res.area, tri.area(), rel=1e-12, scale=extent2)

    # Lemma 2.4: (region, vertex) pairs of the corners are all (region, endpoint of a frontier edge)
    corners = np.unique(reg_h.astype(np.int64) * V + origin)
    ends = np.unique(np.concatenate([reg_h[fr].astype(np.int64) * V + origin[fr], reg_h[fr].astype(np.int64) * V + target[fr]]))
    missing = corners[~np.isin(corners, ends)]
    assert missing.size == 0, f"region {missing[0] // V} has vertex {missing[0] % V} on no frontier edge"
    # and so every input point is on some frontier edge (no point is lost)
    assert np.isin(np.arange(V), origin[fr]).all()
    np.testing.assert_array_equal(res.num_vertices, np.bincount(corners // V, minlength=R))

    # non-frontier edges are interior and join triangles of the same region
    nf = np.flatnonzero(~fr)
    assert (tw[nf] < 3 * T).all(), "a boundary edge is not frontier"
    np.testing.assert_array_equal(region[nf // 3], region[tw[nf] // 3])
    # labels are symmetric across each interior edge
    inner = np.flatnonzero(tw < 3 * T)
    np.testing.assert_array_equal(lab[inner], lab[tw[inner]])

    # each region is one component of the non-frontier adjacency
    np.testing.assert_array_equal(ref.non_frontier_components(tris, lab), ref.canonical(region))

    # equal to the reference
    np.testing.assert_array_equal(lab, ref.labels(tri.points, tris))
    by_root, roots = ref.regions_by_root(tri.points, tris)
    np.testing.assert_array_equal(region, by_root)
    np.testing.assert_array_equal(res.root, roots)
    area, perim, ntri, nver = ref.region_stats(tri.points, tris, by_root, lab)
    assert_close(res.area, area, rtol=1e-12, atol=1e-15, scale=extent2)
    assert_close(res.perimeter, perim, rtol=1e-12, atol=1e-15, scale=extent2**0.5)
    np.testing.assert_array_equal(res.num_vertices, nver)


@SETTINGS
@given(sts.delaunay_triangulations())
def test_delaunay(tri):
    check_region_properties(tri)


@SETTINGS
@given(sts.flipped_triangulations())
def test_flipped_delaunay(tri):
    check_region_properties(tri)


@SETTINGS
@given(sts.polygon_triangulations())
def test_polygon(tri):
    check_region_properties(tri)


# --- the generators do produce what the properties are meant to cover ---------


def non_delaunay_edges(tri: lepp.Triangulation) -> int:
    """Interior edges whose opposite vertex lies strictly inside the other triangle's circumcircle."""
    p = np.asarray(tri.points, dtype=np.float64)
    tris = np.asarray(tri.triangles)
    tw = np.asarray(tri.twins)
    h = np.flatnonzero(tw < tw.shape[0])
    t = h // 3
    a, b, c = (p[tris[t, k]] for k in range(3))
    g = tw[h]
    d = p[tris[g // 3, (g % 3 + 2) % 3]]  # vertex of the twin's triangle opposite the edge
    a, b, c = a - d, b - d, c - d

    def cross(u, v):
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

    def sq(u):
        return u[:, 0] ** 2 + u[:, 1] ** 2

    incircle = sq(a) * cross(b, c) - sq(b) * cross(a, c) + sq(c) * cross(a, b)
    return int((incircle > 1e-12).sum())


def test_generators_cover_non_delaunay_triangulations():
    rng = np.random.default_rng(0)
    pts, tris = tg.delaunay(tg.uniform_points(rng, 100))
    assert non_delaunay_edges(lepp.Triangulation.from_arrays(pts, tris)) == 0
    flipped = lepp.Triangulation.from_arrays(pts, tg.random_flips(pts, tris, rng, 200))
    assert non_delaunay_edges(flipped) > 10
    poly = tg.star_polygon(rng, 50)
    assert non_delaunay_edges(lepp.Triangulation.from_arrays(poly, tg.ear_clipping(poly))) > 5
    assert non_delaunay_edges(lepp.Triangulation.from_arrays(poly, tg.polygon_cdt(poly))) == 0


@pytest.mark.slow
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sts.triangulations(max_points=2000))
def test_large_mixed(tri):
    check_region_properties(tri)
