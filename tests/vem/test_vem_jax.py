"""The JAX path of `lepp.vem`: the same solution as the host solvers, inside `jax.jit`, and gradients with
respect to the source, kappa and the vertex positions against central finite differences."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from vem_meshes import square_points, zigzag_strips

import lepp
from lepp.vem import poisson, solve, topology


def exact(x):
    return np.sin(2 * x[:, 0]) + x[:, 1] ** 2


@pytest.fixture(scope="module")
def mesh():
    return lepp.mesh(square_points(80, seed=11))


def bottom(x):
    return x[:, 1] > 1e-12  # every boundary edge but y = 0 is a Dirichlet edge


@pytest.mark.parametrize("which", ["lepp", "zigzag"])
def test_jax_solver_matches_the_direct_solver(mesh, which):
    m = mesh if which == "lepp" else zigzag_strips()
    pts = np.asarray(m.points, dtype=np.float64)
    kw = dict(source=lambda x: 1 + x[:, 0], dirichlet=exact, neumann=lambda x: 0.5 + x[:, 0],
              kappa=1 + pts[:, 1] ** 2, dirichlet_on=bottom)
    ref = poisson(m, solver="direct", **kw)
    got = poisson(m, solver="jax", **kw)
    tol = 1e-9 if jax.config.jax_enable_x64 else 1e-4
    assert np.abs(got.u - ref.u).max() < tol * np.abs(ref.u).max()
    assert got.u.dtype == (np.float64 if jax.config.jax_enable_x64 else np.float32)


def test_solve_is_jittable_and_takes_vertex_data(mesh):
    pts = np.asarray(mesh.points, dtype=np.float64)
    f, kappa = 1 + pts[:, 0] ** 2, 2 + np.cos(pts[:, 1])
    topo = topology(mesh)
    u = jax.jit(lambda p, f, k, d: solve(topo, p, f, k, d))(pts, f, kappa, exact(pts))
    ref = poisson(mesh, f, exact(pts), kappa=kappa, solver="direct").u
    tol = 1e-9 if jax.config.jax_enable_x64 else 1e-4
    assert np.abs(np.asarray(u) - ref).max() < tol * np.abs(ref).max()


@pytest.mark.x64_only
def test_gradients_match_central_differences(mesh):
    pts0 = jnp.asarray(mesh.points, dtype=jnp.float64)
    V = pts0.shape[0]
    topo = topology(mesh, dirichlet_on=bottom)
    rng = np.random.default_rng(0)
    weights = jnp.asarray(rng.random(V))
    f0 = jnp.asarray(1 + rng.random(V))
    k0 = jnp.asarray(1 + rng.random(V))
    dirichlet = jnp.asarray(exact(np.asarray(pts0)))

    @jax.jit
    def J(pts, f, k):  # a weighted sum of the solution, with a Neumann edge set
        return jnp.sum(weights * solve(topo, pts, f, k, dirichlet, 0.3, tol=1e-14))

    grads = jax.jit(jax.grad(J, argnums=(0, 1, 2)))(pts0, f0, k0)
    free = ~np.asarray(topo.fixed)
    move = np.zeros((V, 2))
    move[free] = rng.standard_normal((free.sum(), 2))
    directions = [(jnp.asarray(move), jnp.zeros(V), jnp.zeros(V)),
                  (jnp.zeros((V, 2)), jnp.asarray(rng.standard_normal(V)), jnp.zeros(V)),
                  (jnp.zeros((V, 2)), jnp.zeros(V), jnp.asarray(rng.standard_normal(V)))]
    eps = 1e-6
    for dp, df, dk in directions:
        fd = (J(pts0 + eps * dp, f0 + eps * df, k0 + eps * dk) - J(pts0 - eps * dp, f0 - eps * df, k0 - eps * dk)) / (2 * eps)
        ad = sum(jnp.vdot(g, d) for g, d in zip(grads, (dp, df, dk)))
        assert abs(fd) > 1e-3 and abs(ad - fd) < 1e-6 * abs(fd), (float(ad), float(fd))
