"""Clipped Voronoi cells (`lepp.voronoi_cells`): hand-countable cells, and on random points the
cover of the domain, convexity, and every query point lying in the cell of its nearest site
(brute force)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import lepp
import lepp.studies
import reference as ref


def test_grid_sites_give_square_cells():
    """3 x 3 cell centres of the unit square: nine squares of side 1/3 (cocircular sites)."""
    g = (np.array([(i, j) for i in range(3) for j in range(3)], dtype=np.float64) + 0.5) / 3
    c = lepp.voronoi_cells(g, "square")
    assert c.num_cells == 9 and c.sizes.tolist() == [4] * 9
    np.testing.assert_allclose(c.areas(), 1 / 9)
    for i in range(9):
        lo, hi = c.cell(i).min(axis=0), c.cell(i).max(axis=0)
        np.testing.assert_allclose(lo, g[i] - 1 / 6, atol=1e-12)
        np.testing.assert_allclose(hi, g[i] + 1 / 6, atol=1e-12)


def test_three_sites_in_the_square():
    """Sites A (0.25, 0.25), B (0.75, 0.25), C (0.5, 0.75) in the unit square.

    Bisector AB: x = 0.5; bisector AC: 0.25 (x - 0.375) + 0.5 (y - 0.5) = 0, which
    meets x = 0.5 at y = 0.4375 and x = 0 at y = 0.6875. A's cell is the quadrilateral
    (0, 0) (0.5, 0) (0.5, 0.4375) (0, 0.6875), B's its mirror image, C's the pentagon above.
    """
    s = np.array([[0.25, 0.25], [0.75, 0.25], [0.5, 0.75]])
    c = lepp.voronoi_cells(s, "square")
    assert c.sizes.tolist() == [4, 4, 5]
    want_a = np.array([[0, 0], [0.5, 0], [0.5, 0.4375], [0, 0.6875]])
    k = int(np.argmin(np.abs(c.cell(0) - want_a[0]).sum(axis=1)))
    np.testing.assert_allclose(np.roll(c.cell(0), -k, axis=0), want_a, atol=1e-12)
    area_a = ref.shoelace(want_a)
    np.testing.assert_allclose(c.areas(), [area_a, area_a, 1 - 2 * area_a])


def test_hull_domain_of_a_triangle_plus_centre():
    """The hull is the right triangle of the three corners; the four cells tile it."""
    s = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.25, 0.25]])
    c = lepp.voronoi_cells(s, "hull")
    np.testing.assert_allclose(c.areas().sum(), 0.5)
    assert c.domain.shape == (3, 2)
    assert c.num_cells == 4


@pytest.mark.parametrize("domain", ["square", "hull"])
@pytest.mark.parametrize("n, seed", [(5, 0), (60, 1), (400, 2)])
def test_random_cells_cover_domain_and_hold_their_nearest_points(domain, n, seed):
    rng = np.random.default_rng(seed)
    sites = rng.random((n, 2))
    c = lepp.voronoi_cells(sites, domain)
    area = 1.0 if domain == "square" else ConvexHull(sites).volume
    a = c.areas()
    assert (a > 0).all(), "counter-clockwise, non-empty"
    np.testing.assert_allclose(a.sum(), area, rtol=1e-12)
    assert lepp.studies.polygon_convexity(c.points, c.offsets, c.vertices).all()
    assert (c.sizes >= 3).all()
    # every corner lies in the domain
    dom = c.domain
    for k in range(len(dom)):
        assert (ref.orient(dom[k], dom[(k + 1) % len(dom)], c.points) >= -1e-12).all()
    # query points: the cell of the nearest site holds them (brute force nearest site)
    q = rng.random((3000, 2))
    if domain == "hull":
        q = q[ref.points_in_polygon(q, dom)]
    nearest = np.argmin(((q[:, None, :] - sites[None, :, :]) ** 2).sum(-1), axis=1)
    for i in np.unique(nearest):
        inside = ref.points_in_polygon(q[nearest == i], c.cell(i))
        assert inside.all(), f"cell {i} misses {int((~inside).sum())} of its nearest query points"
    # and every site off the domain border is inside its own cell
    on_hull = set(ConvexHull(sites).vertices.tolist()) if domain == "hull" else set()
    assert all(ref.points_in_polygon(sites[i : i + 1], c.cell(i))[0] for i in range(n) if i not in on_hull)


def test_mean_edges_per_cell_is_near_six():
    """Euler: interior Voronoi cells of a large point set average 6 edges; clipping lowers it a little."""
    c = lepp.voronoi_cells(np.random.default_rng(3).random((5000, 2)), "square")
    assert 5.9 < c.sizes.mean() < 6.0
    assert 0 < c.num_clipped < 5000 // 10


def test_explicit_convex_domain_clockwise_is_reoriented():
    sites = np.random.default_rng(4).random((50, 2)) * 0.8 + 0.1
    cw = lepp.studies.unit_square()[::-1]
    c = lepp.voronoi_cells(sites, cw)
    np.testing.assert_allclose(c.areas().sum(), 1.0)
    assert ref.shoelace(c.domain) > 0


@pytest.mark.parametrize("points, domain, match", [
    (np.array([[0.5, 0.5], [2.0, 0.5], [0.5, 0.7]]), "square", "inside the domain"),
    (np.random.default_rng(0).random((10, 2)), "disk", "unknown domain"),
    (np.random.default_rng(0).random((10, 2)), np.array([[0, 0], [1, 0], [0.2, 0.2], [0, 1.0]]), "convex"),
    (np.random.default_rng(0).random((10, 3)), "square", "shape"),
    (np.random.default_rng(0).random((2, 2)), "square", "at least 3"),
    (np.array([[0.1, 0.1], [np.nan, 0.5], [0.5, 0.7]]), "square", "non-finite"),
])
def test_bad_input(points, domain, match):
    with pytest.raises(ValueError, match=match):
        lepp.voronoi_cells(points, domain)
