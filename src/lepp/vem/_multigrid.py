"""Multigrid for the VEM system: PyAMG's root-node hierarchy with a smoother made for the VEM matrix.

The dofi-dofi stabilisation makes every element matrix dense over its
polygon, and some rows have a strong *positive* coupling
`a_ij > 0.1 sqrt(a_ii a_jj)` (nearly `sqrt(a_ii a_jj)` at worst), almost
always between two vertices of one polygon that share no edge. These
couplings chain up into components of hundreds of vertices. Point
Gauss-Seidel barely smooths the error along such a chain (a pair coupled by
`s` contracts by `s^2` a sweep) and piecewise-constant aggregates do not
capture it, so smoothed aggregation needs several times the CG iterations
of the P1 matrix of the same points. Solving each component exactly in the
smoother closes that gap (`benchmarks/bench_vem_amg.py` measures every
variant; the numbers are in docs/vem.md):

- hierarchy: `pyamg.rootnode_solver` (energy-minimising prolongation, two
  iterations, no candidate improvement);
- smoother on every level but the coarsest, `_HybridSweeps`: a point
  Gauss-Seidel sweep over all rows, then a sweep that solves each positive
  component of two or more vertices exactly (block Gauss-Seidel with the
  blocks' inverses, PyAMG's Schwarz kernel); forward before the coarse
  correction, backward after, so the V-cycle stays symmetric;
- `multigrid(A)`: one V-cycle from a zero guess as a SciPy `LinearOperator`
  (the preconditioner of CG), without the two residual norms that PyAMG's
  `aspreconditioner` computes on every call.

Host only (NumPy, SciPy, PyAMG; `pip install 'lepp[vem]'`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["POSITIVE_COUPLING", "positive_components", "positive_blocks", "block_inverses", "multigrid"]

#: A coupling is strong and positive when `a_ij > POSITIVE_COUPLING * sqrt(a_ii a_jj)`.
POSITIVE_COUPLING = 0.1


def positive_components(A, theta: float = POSITIVE_COUPLING):
    """`(n,)` int labels of the connected components of the strong positive couplings of `A`
    (`a_ij > theta sqrt(a_ii a_jj)`, `i != j`; a vertex without one is a component of its own, labels in
    order of each component's smallest vertex), or None when no coupling is strong and positive.
    `A`: `(n, n)` SciPy CSR."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    dg = A.diagonal()
    r = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    c = A.indices
    strong = (r != c) & (A.data > theta * np.sqrt(np.abs(dg[r] * dg[c])))
    if not strong.any():
        return None
    graph = sp.csr_matrix((np.ones(int(strong.sum())), (r[strong], c[strong])), shape=A.shape)
    return connected_components(graph, directed=False)[1]


def positive_blocks(A, theta: float = POSITIVE_COUPLING):
    """The `positive_components` of two or more vertices, as blocks for PyAMG's Schwarz kernel.

    `A`: `(n, n)` SciPy CSR, sorted indices. Returns `(subdomain, subdomain_ptr)`, int32: block `k` is
    `subdomain[subdomain_ptr[k]:subdomain_ptr[k + 1]]` (sorted vertex ids, blocks in order of their
    smallest vertex), or None when no coupling is strong and positive.
    """
    label = positive_components(A, theta)
    if label is None:
        return None
    counts = np.bincount(label)
    order = np.argsort(label, kind="stable")
    order = order[counts[label[order]] > 1]
    sizes = counts[counts > 1]
    return order.astype(np.int32), np.concatenate([[0], np.cumsum(sizes)]).astype(np.int32)


def block_inverses(A, subdomain, ptr):
    """`(inverses, inverses_ptr)`: the inverse of every diagonal block `subdomain[ptr[k]:ptr[k + 1]]` of `A`
    (CSR, sorted indices), batched by block size (PyAMG's `schwarz_parameters` inverts them one by one)."""
    from pyamg import amg_core

    sizes = np.diff(ptr)
    inv_ptr = np.zeros(ptr.shape, dtype=A.indices.dtype)
    inv_ptr[1:] = np.cumsum(sizes * sizes)
    inv = np.zeros(int(inv_ptr[-1]), dtype=A.dtype)
    amg_core.extract_subblocks(A.indptr, A.indices, A.data, inv, inv_ptr, subdomain, ptr, int(ptr.size - 1),
                               A.shape[0])
    for k in np.unique(sizes):
        idx = inv_ptr[:-1][sizes == k][:, None] + np.arange(k * k)
        inv[idx] = np.linalg.inv(inv[idx].reshape(-1, k, k)).reshape(-1, k * k)
    return inv, inv_ptr


class _HybridSweeps:
    """Point Gauss-Seidel over all rows plus block Gauss-Seidel over the positive components of one level."""

    def __init__(self, A):
        self.A = A
        blocks = positive_blocks(A)
        self.blocks = None if blocks is None else (*blocks, *block_inverses(A, *blocks))

    def _blocks(self, x, b, forward: bool) -> None:
        from pyamg import amg_core

        if self.blocks is None:
            return
        sub, ptr, inv, inv_ptr = self.blocks
        nb = ptr.size - 1
        lo, hi, step = (0, nb, 1) if forward else (nb - 1, -1, -1)
        A = self.A
        amg_core.overlapping_schwarz_csr(A.indptr, A.indices, A.data, x, b, inv, inv_ptr, sub, ptr, nb, A.shape[0],
                                         lo, hi, step)

    def forward(self, x, b) -> None:
        from pyamg import amg_core

        A = self.A
        amg_core.gauss_seidel(A.indptr, A.indices, A.data, x, b, 0, A.shape[0], 1)
        self._blocks(x, b, True)

    def backward(self, x, b) -> None:
        from pyamg import amg_core

        A = self.A
        self._blocks(x, b, False)
        amg_core.gauss_seidel(A.indptr, A.indices, A.data, x, b, A.shape[0] - 1, -1, -1)


def multigrid(A):
    """One symmetric V-cycle for the SPD VEM matrix `A` `(n, n)` (SciPy CSR float64), as a
    `scipy.sparse.linalg.LinearOperator` (the preconditioner of CG). Sorts `A`'s indices in place."""
    import pyamg
    import scipy.sparse as sp
    from scipy.sparse.linalg import LinearOperator

    A.sort_indices()
    ml = pyamg.rootnode_solver(A, symmetry="symmetric", smooth=("energy", {"maxiter": 2}), improve_candidates=None)
    levels = ml.levels
    mats = [sp.csr_matrix(lvl.A) for lvl in levels[:-1]]  # the coarse levels may come as BSR
    for M in mats:
        M.sort_indices()
    sweeps = [_HybridSweeps(M) for M in mats]

    def cycle(i, b):
        lvl = levels[i]
        if i == len(levels) - 1:
            return ml.coarse_solver(lvl.A, b)
        x = np.zeros_like(b)
        sweeps[i].forward(x, b)
        x += lvl.P @ cycle(i + 1, lvl.R @ (b - mats[i] @ x))
        sweeps[i].backward(x, b)
        return x

    return LinearOperator(A.shape, lambda b: cycle(0, np.ravel(b)), dtype=A.dtype)
