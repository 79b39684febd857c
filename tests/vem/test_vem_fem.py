"""On a triangle mesh the k = 1 VEM is the linear finite element method: scikit-fem's P1 solution."""

import numpy as np
import pytest
from vem_meshes import square_points, triangles_of

import lepp
from lepp.vem import assemble, poisson

skfem = pytest.importorskip("skfem")


def exact(x):
    return np.sin(3 * x[:, 0]) * np.exp(x[:, 1])


def source(x):
    return 1.0 + x[:, 0] ** 2 - x[:, 1]


@pytest.fixture(scope="module")
def triangles():
    return triangles_of(lepp.mesh(square_points(200, seed=7)))


def p1(m, kappa):
    """scikit-fem's P1 system on the same triangles: stiffness kappa (grad u, grad v), load (f_T, v) with f_T
    the source at every triangle's centroid, Dirichlet data from `exact` on the boundary."""
    from skfem import Basis, ElementTriP1, LinearForm, MeshTri, asm, condense, solve
    from skfem.models.poisson import laplace

    pts = np.asarray(m.points)
    t = np.asarray(m.vertices).reshape(-1, 3)
    mesh = MeshTri(pts.T.copy(), t.T.copy())
    basis = Basis(mesh, ElementTriP1())
    f_t = source(pts[t].mean(axis=1))

    @LinearForm
    def load(v, w):
        return w["f"] * v

    A = kappa * asm(laplace, basis)
    b = asm(load, basis, f=np.repeat(f_t[:, None], basis.X.shape[1], axis=1))
    x = np.zeros(len(pts))
    D = mesh.boundary_nodes()
    x[D] = exact(pts[D])
    return A, b, solve(*condense(A, b, x=x, D=D))


def test_stiffness_and_solution_equal_p1(triangles):
    kappa = 1.7
    A, b, u_fem = p1(triangles, kappa)
    system = assemble(triangles, source, exact, kappa=kappa)
    assert abs(system.matrix - A).max() < 1e-12 * abs(A).max()
    assert np.abs(system.load - b).max() < 1e-14
    s = poisson(triangles, source, exact, kappa=kappa, solver="direct")
    assert np.abs(s.u - u_fem).max() < 1e-10
    assert np.abs(u_fem - exact(np.asarray(triangles.points))).max() > 1e-4  # a real discretisation error
