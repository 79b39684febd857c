"""The VEM's patch test on every mesh family, its element matrices against the textbook construction,
the boundary conditions and the one-line errors of `lepp.vem`."""

import numpy as np
import pytest
from vem_meshes import families, square_points, zigzag_strips

import lepp
from lepp.vem import assemble, boundary_edges, conforming_cells, poisson

FAMILIES = families()


def linear(x):
    return 1.0 + 2.0 * x[:, 0] - 3.0 * x[:, 1]


def linear_grad(x):
    return np.broadcast_to([2.0, -3.0], x.shape)


def used_points(m):
    used = np.zeros(len(m.points), bool)
    used[np.asarray(m.vertices)] = True
    return used


def test_the_families_hold_what_they_claim():
    q = lepp.polygon_quality(FAMILIES["uniform-max-area"])
    assert not q.convex.all()  # lepp meshes have non-convex polygons
    assert not lepp.polygon_quality(FAMILIES["zigzag"]).star_shaped.all()
    holed = FAMILIES["holes"]
    assert abs(holed.areas().sum() - (1 - 0.08125)) < 1e-12  # square minus the hole (shoelace by hand: 0.08125)
    m = FAMILIES["voronoi"]
    inner = ~boundary_edges(np.asarray(m.vertices), *_nxt(m))
    assert inner.sum() > 0.8 * inner.size  # merged corners: cells share their edges


def _nxt(m):
    from lepp.polygons import polygon_rings

    return polygon_rings(np.asarray(m.offsets))[1], len(m.points)


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_patch_test_reproduces_a_linear_solution(name):
    m = FAMILIES[name]
    s = poisson(m, 0.0, linear, kappa=2.5, solver="direct")
    used = used_points(m)
    free = ~s.topology.fixed
    assert free.sum() >= 3, "the patch test needs free vertices"
    assert np.abs(s.u[used] - linear(np.asarray(m.points)[used])).max() < 1e-10
    assert np.isnan(s.u[~used]).all()
    err = s.error(linear, linear_grad)
    assert err.l2 < 1e-10 and err.h1 < 1e-10
    assert np.allclose(s.gradients(), [2.0, -3.0], atol=1e-9)


@pytest.mark.parametrize("name", ["uniform-max-area", "zigzag", "voronoi"])
def test_patch_test_with_neumann_edges_and_vertex_data(name):
    """Dirichlet on x = 0 and x = 1, the exact flux kappa du/dn on y = 0 (n = (0, -1)) and y = 1 (n = (0, 1))."""
    m = FAMILIES[name]
    kappa = 0.7
    flux = lambda x: np.where(x[:, 1] < 0.5, 3.0 * kappa, -3.0 * kappa)  # noqa: E731
    sides = lambda x: (x[:, 0] < 1e-12) | (x[:, 0] > 1 - 1e-12)  # noqa: E731
    pts = np.asarray(m.points, dtype=np.float64)
    s = poisson(m, np.zeros(len(pts)), linear(pts), flux, np.full(len(pts), kappa), dirichlet_on=sides)
    used = used_points(m)
    assert s.topology.neumann_edges.any()
    assert np.abs(s.u[used] - linear(pts)[used]).max() < 1e-10


def reference_stiffness(xy):
    """The textbook k = 1 element matrix of one polygon `(n, 2)` (scaled monomials, G = B D, Pi* = G^-1 B,
    K = Pi*^T G~ Pi* + (I - Pi)^T (I - Pi)), with a Python loop over the vertices."""
    n = len(xy)
    area = 0.5 * sum(xy[i, 0] * xy[(i + 1) % n, 1] - xy[(i + 1) % n, 0] * xy[i, 1] for i in range(n))
    c = xy.mean(axis=0)
    h = max(np.linalg.norm(xy[i] - xy[j]) for i in range(n) for j in range(n))
    D = np.column_stack([np.ones(n), (xy[:, 0] - c[0]) / h, (xy[:, 1] - c[1]) / h])
    B = np.zeros((3, n))
    for i in range(n):
        nxt, prv = xy[(i + 1) % n], xy[i - 1]
        B[0, i] = 1 / n
        B[1, i] = (nxt[1] - prv[1]) / (2 * h)
        B[2, i] = (prv[0] - nxt[0]) / (2 * h)
    G = B @ D
    ps = np.linalg.solve(G, B)
    Gt = G.copy()
    Gt[0] = 0
    Pi = D @ ps
    return ps.T @ Gt @ ps + (np.eye(n) - Pi).T @ (np.eye(n) - Pi)


@pytest.mark.parametrize("name", ["uniform-max-area", "zigzag", "voronoi"])
def test_assembled_matrix_is_the_sum_of_textbook_element_matrices(name):
    m = FAMILIES[name]
    K = assemble(m, kappa=1.0).matrix.toarray()
    pts = np.asarray(m.points, dtype=np.float64)
    ref = np.zeros_like(K)
    for poly in m:
        ref[np.ix_(poly, poly)] += reference_stiffness(pts[poly])
    assert np.abs(K - ref).max() < 1e-10 * np.abs(ref).max()


@pytest.mark.parametrize("name", ["uniform-max-area", "voronoi"])
def test_solver_numbering_is_a_renumbering_with_the_free_vertices_first(name):
    m = FAMILIES[name]
    s = assemble(m, 1.0, dirichlet=lambda x: x[:, 0])
    t = s.topology
    assert np.array_equal(np.sort(s.order), np.arange(t.num_points))
    free = ~np.asarray(t.fixed)
    assert free[s.order[:s.num_free]].all() and not free[s.order[s.num_free:]].any()
    K = s.matrix.toarray()
    assert np.array_equal(s.local.toarray(), K[np.ix_(s.order, s.order)])
    A, b, f = s.reduced()
    known = np.where(np.asarray(t.fixed) & np.asarray(t.used), s.values, 0.0)
    assert np.array_equal(A.toarray(), K[np.ix_(f, f)])
    assert np.allclose(b, (s.load - K @ known)[f], rtol=1e-13, atol=1e-13 * np.abs(s.load).max())
    u = s.full(np.arange(f.size, dtype=float))
    assert np.array_equal(u[f], np.arange(f.size))


def test_conforming_cells_merge_corners_and_keep_the_cells():
    pts = square_points(60, seed=5)
    cells = lepp.voronoi_cells(pts)
    merged = conforming_cells(cells)
    assert merged.num_polygons == cells.num_cells
    assert np.allclose(merged.areas(), cells.areas(), rtol=1e-12, atol=1e-15)
    assert len(merged.points) < len(cells.points) / 2  # interior corners are shared by three cells


def test_errors_name_the_option_in_one_line():
    m = zigzag_strips()
    V = len(m.points)
    cases = [
        (lambda: poisson(m, lambda x: x), r"^source: the callable must map"),
        (lambda: poisson(m, 1.0, kappa=np.ones(V + 1)),
         r"^kappa: an array must hold one value per mesh point, shape \(%d,\)" % V),
        (lambda: poisson(m, 1.0, kappa=-1.0), r"^kappa: .* kappa <= 0"),
        (lambda: poisson(m, 1.0, np.where(np.arange(V) == 0, np.nan, 0.0)), r"^dirichlet: 1 of \d+ values are not finite"),
        (lambda: poisson(m, 1.0, neumann=1.0), r"^neumann: say which boundary edges are Dirichlet"),
        (lambda: poisson(m, 1.0, neumann=1.0, dirichlet_on=lambda x: np.zeros(len(x), bool)),
         r"^dirichlet_on: no Dirichlet vertex"),
        (lambda: poisson(m, 1.0, dirichlet_on=np.ones(3, bool)), r"^dirichlet_on: give a callable"),
        (lambda: poisson(m, 1.0, solver="lu"), r"^solver: expected one of"),
    ]
    for call, pattern in cases:
        with pytest.raises(ValueError, match=pattern) as info:
            call()
        assert "\n" not in str(info.value)
