"""Convergence of the VEM with manufactured solutions: rate ~2 in L2 and ~1 in H1 for smooth solutions on
every family (unit square, L-shaped domain), the reduced rates ~4/3 and ~2/3 of r^(2/3) sin(2 theta / 3).

Rates are least-squares slopes of log(error) against log(h), h = (free vertices)^(-1/2), over three
meshes whose sizes grow fourfold (small: seconds in all)."""

import numpy as np
import pytest
from vem_meshes import L_SHAPE, square_points, triangles_of, voronoi

import lepp
from lepp.vem import poisson


def smooth(x):
    return np.sin(np.pi * x[:, 0]) * np.cos(0.5 * np.pi * x[:, 1])


def smooth_grad(x):
    c = np.cos(np.pi * x[:, 0]) * np.cos(0.5 * np.pi * x[:, 1])
    s = np.sin(np.pi * x[:, 0]) * np.sin(0.5 * np.pi * x[:, 1])
    return np.pi * np.column_stack([c, -0.5 * s])


def smooth_source(x):  # -laplace(smooth)
    return 1.25 * np.pi**2 * smooth(x)


def theta(x):
    return np.mod(np.arctan2(x[:, 1], x[:, 0]), 2 * np.pi)  # in [0, 3 pi / 2] on the L-shape


def singular(x):
    return np.hypot(x[:, 0], x[:, 1]) ** (2 / 3) * np.sin(2 * theta(x) / 3)


def singular_grad(x):  # (2/3) r^(-1/3) (-sin(theta/3), cos(theta/3))
    r, t = np.hypot(x[:, 0], x[:, 1]), theta(x)
    return (2 / 3) * r[:, None] ** (-1 / 3) * np.column_stack([-np.sin(t / 3), np.cos(t / 3)])


def rates(meshes, u, grad, f):
    """`(L2 rate, H1 rate)` over the meshes."""
    dofs, errors = [], []
    for m in meshes:
        s = poisson(m, f, u, solver="direct")
        dofs.append(int((~s.topology.fixed).sum()))
        errors.append(s.error(u, grad))
    logh = -0.5 * np.log(dofs)
    e = np.log(np.array(errors))
    return np.polyfit(logh, e[:, 0], 1)[0], np.polyfit(logh, e[:, 1], 1)[0]


SQUARE = [square_points(n, seed=i) for i, n in enumerate([250, 1000, 4000])]
BUILDERS = {
    "max-area": lepp.mesh,
    "middle": lambda p: lepp.mesh(p, repair="middle"),
    "voronoi": voronoi,
    "triangles": lambda p: triangles_of(lepp.mesh(p)),
}


@pytest.mark.parametrize("family", sorted(BUILDERS))
def test_smooth_solution_on_the_unit_square(family):
    l2, h1 = rates([BUILDERS[family](p) for p in SQUARE], smooth, smooth_grad, smooth_source)
    assert 1.7 < l2 < 2.3 and 0.85 < h1 < 1.15, (l2, h1)


@pytest.fixture(scope="module")
def lshape_meshes():
    return [lepp.mesh_domain(L_SHAPE, min_angle=25, max_area=a)[0] for a in (0.02, 0.005, 0.00125)]


def test_smooth_solution_on_the_l_shape(lshape_meshes):
    l2, h1 = rates(lshape_meshes, smooth, smooth_grad, smooth_source)
    assert 1.7 < l2 < 2.3 and 0.85 < h1 < 1.15, (l2, h1)


def test_singular_solution_on_the_l_shape_converges_at_the_reduced_rate(lshape_meshes):
    l2, h1 = rates(lshape_meshes, singular, singular_grad, 0.0)
    assert 1.1 < l2 < 1.6 and 0.5 < h1 < 0.8, (l2, h1)  # theory: 4/3 and 2/3 on quasi-uniform meshes


@pytest.mark.parametrize("family", ["max-area", "voronoi"])
def test_cell_errors_are_the_polygons_parts_of_the_error(family):
    """Against `u = x` with `u_h = 0`: `int_E |grad u|^2` is every polygon's area, the L2 parts sum to
    `int x^2 = 1/3` over the unit square, and `error` is the root of their sums."""
    import dataclasses

    m = BUILDERS[family](SQUARE[0])
    s = poisson(m, smooth_source, smooth, solver="direct")
    zero = dataclasses.replace(s, u=np.zeros_like(s.u))
    l2, h1 = zero.cell_errors(lambda x: x[:, 0], lambda x: np.column_stack([np.ones(len(x)), np.zeros(len(x))]))
    assert h1 == pytest.approx(np.asarray(s.geometry.area), rel=1e-12)
    assert l2.sum() == pytest.approx(1 / 3, rel=1e-12) and (l2 > 0).all()
    l2, h1 = s.cell_errors(smooth, smooth_grad)
    assert s.error(smooth, smooth_grad) == pytest.approx((np.sqrt(l2.sum()), np.sqrt(h1.sum())), rel=1e-12)
