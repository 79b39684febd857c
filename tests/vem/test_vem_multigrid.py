"""The multigrid preconditioner of `solver="amg"` (`lepp.vem._multigrid`): its blocks, and what it buys."""

import numpy as np
import pytest

import lepp
from lepp.vem import assemble, poisson

pytest.importorskip("pyamg")

from lepp.vem._multigrid import POSITIVE_COUPLING, multigrid, positive_blocks  # noqa: E402


def brute_force_blocks(K, theta):
    """Components of two or more vertices of {a_ij > theta sqrt(a_ii a_jj)}, by depth-first search."""
    n = K.shape[0]
    d = np.diag(K)
    strong = [[j for j in range(n) if j != i and K[i, j] > theta * np.sqrt(abs(d[i] * d[j]))] for i in range(n)]
    seen, blocks = set(), []
    for i in range(n):
        if i in seen:
            continue
        stack, comp = [i], []
        seen.add(i)
        while stack:
            v = stack.pop()
            comp.append(v)
            for w in strong[v]:
                if w not in seen:
                    seen.add(w)
                    stack.append(w)
        if len(comp) > 1:
            blocks.append(sorted(comp))
    return blocks


def test_positive_blocks_are_the_components_of_the_strong_positive_couplings():
    m = lepp.mesh(np.random.default_rng(3).random((300, 2)))
    A, _, _ = assemble(m, 1.0).reduced()
    A.sort_indices()
    sub, ptr = positive_blocks(A)
    got = [sorted(sub[ptr[k]:ptr[k + 1]].tolist()) for k in range(ptr.size - 1)]
    want = brute_force_blocks(A.toarray(), POSITIVE_COUPLING)
    assert want and got == want  # the VEM matrix has such couplings; same blocks, same order


def test_amg_solves_like_the_direct_solver_in_few_iterations():
    """At 8,000 points smoothed aggregation needs 66 CG iterations and PyAMG's root-node solver 60; with the
    blocks in the smoother 25."""
    m = lepp.mesh(np.random.default_rng(0).random((8000, 2)))
    amg = poisson(m, lambda x: np.sin(3 * x[:, 0]), dirichlet=lambda x: x[:, 1], solver="amg", tol=1e-10)
    direct = poisson(m, lambda x: np.sin(3 * x[:, 0]), dirichlet=lambda x: x[:, 1], solver="direct")
    ok = np.isfinite(direct.u)
    assert np.array_equal(ok, np.isfinite(amg.u))
    assert np.abs(amg.u[ok] - direct.u[ok]).max() <= 1e-8 * np.abs(direct.u[ok]).max()
    assert amg.info["iterations"] <= 40, amg.info


def test_the_cycle_is_symmetric():
    """CG needs a symmetric preconditioner: x . M y == y . M x."""
    m = lepp.mesh(np.random.default_rng(1).random((2000, 2)))
    A, _, _ = assemble(m, 1.0).reduced()
    M = multigrid(A)
    rng = np.random.default_rng(2)
    x, y = rng.standard_normal(A.shape[0]), rng.standard_normal(A.shape[0])
    assert abs(x @ (M @ y) - y @ (M @ x)) <= 1e-10 * np.linalg.norm(x) * np.linalg.norm(M @ y)
