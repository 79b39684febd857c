"""Multigrid preconditioners for the `lepp.vem` Poisson system: setup, CG solve, iterations, complexity.

Usage: `python benchmarks/bench_vem_amg.py [n] [--configs a,b,...] [--order both|local|input]
[--repeats R] [--cache DIR]` (default n = 1e5, every configuration, both orders, 2 repeats).

The system is `lepp.vem.assemble(lepp.mesh(points), 1.0).reduced()` for `n` uniform random points
(`np.random.default_rng(0).random((n, 2))`), built once per run (`--cache DIR` keeps it in DIR across
runs). For every configuration and vertex order it times, with `time.perf_counter` (and
`time.process_time`, `cpu` columns), the multigrid setup and the CG solve (`scipy.sparse.linalg.cg`,
zero initial guess, `rtol=1e-8`, `atol=0`, at most 1000 iterations) preconditioned by one cycle; the
median of the repeats; the iteration count, `ml.operator_complexity()`, `ml.grid_complexity()`, the
number of levels and the true final relative residual.

Orders: `input` is the mesh's vertex numbering (the input point order: random in space); `local` sorts
the free vertices by first appearance in the polygon list (`A[p][:, p]`; since f166b5e this is the
order `reduced()` returns itself).

Configurations (`CONFIGS`): pyamg's smoothed aggregation (`sa*`) and root-node (`rootnode*`) solvers
with their options (`-theta`, `-evolution`, `-algdist`: strength; `-energy`: energy-minimising
prolongation; `-noimp`: `improve_candidates=None`; `-gs`, `-jacobi2`: smoothers, pyamg's default being
symmetric block Gauss-Seidel; `-maxcoarse500`; `-keep`: `keep=True`, `keep=False` being the default;
`-W`, `-F`: cycles); strength or aggregates from the mesh geometry (`-C-polygon`, `-C-delaunay`: the
polygon-edge or Delaunay-edge graph as the fine level's predefined strength; `-agg-*`: standard
aggregates of that graph on every level, then of the aggregates' graph); `-lean`: one cycle as a
LinearOperator without the two residual norms `aspreconditioner` computes per call (every `+` row uses
it too); and block smoothers on every level:

- `+pos`: block Gauss-Seidel (pyamg's overlapping-Schwarz kernel) whose blocks are the connected
  components of the strong *positive* couplings `a_ij > 0.1 sqrt(a_ii a_jj)`, every other vertex alone.
  The VEM matrix has such couplings up to 0.97 sqrt(a_ii a_jj): at 1e5, 7.5 % of the rows have one
  above 0.1 (88 % of those pairs share a polygon but no edge), and those above 0.5 (702 rows) sit in
  the few very large polygons (median 138 vertices there, against 13 overall; the largest has 201,
  the 99th percentile 19). The components reach ~250 vertices at 1e5, ~1000 at 1e6. Point
  Gauss-Seidel smooths the error on them slowly (on a pair coupled by s it contracts by s^2 per
  sweep) and constant-per-aggregate interpolation does not capture it; solving each component
  exactly closes most of the gap to P1. Cutting the components into runs of 32 vertices (`-cap32`)
  loses most of the gain.
- `+hyb`: point Gauss-Seidel over all rows, then a sweep over the blocks of two or more vertices only
  (the reverse order going backward): the same effect, cheaper.
- `-split` (after a smoother): one forward sweep before the coarse correction, one backward after
  (default: forward and backward both before and after); the cycle stays symmetric.
- `-it2`: the energy-minimising prolongation with `maxiter=2` (default 4): cheaper setup.
- `+poly`: overlapping Schwarz with every polygon's vertices as a block on the fine level.

`amgcl-*` runs the amgcl library (its own CG; `spai0` its default smoother, `ilu0` ILU(0)) where
`pyamgcl` is importable: an experiment only, not a lepp dependency (pyamgcl 1.0.0.post4 of 2017
builds from source with pybind11 and Boost headers).

Measured on the shared 2-core development VM (single-threaded, `local` order, December 2026): the
fastest is `rootnode-noimp-it2+hyb-split`, i.e. `pyamg.rootnode_solver(A, symmetry='symmetric',
improve_candidates=None, smooth=('energy', {'maxiter': 2}))`, then `block_smoother(ml, lambda i, A:
positive_blocks(A, 0.1), sweeps='split', kind='hybrid')` and `lean_preconditioner(ml)`: 36 / 46 / 56
CG iterations at n = 1e5 / 3e5 / 1e6, setup 0.4 / 1.5 / 5.0 s, solve 0.6 / 3.1 / 12.7 s. pyamg's
defaults (`sa`): 177 / 610 / 738 iterations, solve 4.7 / 66 / 282 s. In the `input` order the same
solver takes 12.0 s setup and 33.9 s solve at 1e6.

BLAS threads are pinned to 1 (OPENBLAS_NUM_THREADS, OMP_NUM_THREADS) unless set, so that the
timings compare single-threaded work on a shared machine.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402


def build(n: int, cache: str | None = None) -> dict:
    """The reduced VEM system `A, b` of `lepp.mesh` on `n` uniform random points (seed 0), its free vertex
    ids, the polygon list `vertices, offsets` and the Delaunay triangles."""
    keys = ("b", "free", "vertices", "offsets", "tri")
    if cache and os.path.exists(f"{cache}/amg_A_{n}.npz"):
        x = np.load(f"{cache}/amg_aux_{n}.npz")
        return {"A": sp.csr_array(sp.load_npz(f"{cache}/amg_A_{n}.npz")), **{k: x[k] for k in keys}}
    import lepp

    m = lepp.mesh(np.random.default_rng(0).random((n, 2)))
    A, b, free = lepp.vem.assemble(m, 1.0).reduced()
    tri = m.triangulation
    d = {"A": sp.csr_array(A), "b": np.asarray(b), "free": np.asarray(free), "vertices": np.asarray(m.vertices),
         "offsets": np.asarray(m.offsets), "tri": np.asarray(tri.triangles)[np.asarray(tri.valid)]}
    if cache:
        sp.save_npz(f"{cache}/amg_A_{n}.npz", sp.csr_matrix(d["A"]))
        np.savez(f"{cache}/amg_aux_{n}.npz", **{k: d[k] for k in keys})
    return d


def locality_order(free, vertices):
    """Permutation `p` of the free vertices sorted by their first CSR position in the polygon list."""
    V = max(int(vertices.max()), int(free.max())) + 1
    first = np.full(V, vertices.size, dtype=np.int64)
    uniq, idx = np.unique(vertices, return_index=True)
    first[uniq] = idx
    return np.argsort(first[free], kind="stable")


def adjacency(pairs, index, m):
    """Symmetric 0/1 CSR graph (with the diagonal) on `m` free vertices from vertex pairs `(K, 2)`;
    `index[v]`: the free id of vertex `v`, or -1."""
    i, j = index[pairs[:, 0]], index[pairs[:, 1]]
    keep = (i >= 0) & (j >= 0) & (i != j)
    i, j = i[keep], j[keep]
    d = np.arange(m)
    C = sp.csr_array((np.ones(2 * i.size + m), (np.r_[i, j, d], np.r_[j, i, d])), shape=(m, m))
    C.sum_duplicates()
    C.data[:] = 1.0
    C.indptr = C.indptr.astype(np.int32)
    C.indices = C.indices.astype(np.int32)
    return C


def aggregate_hierarchy(C, max_coarse=500, max_levels=10):
    """Standard (distance-1 root) aggregation of the graph `C`, then of the aggregates' graph, level by level:
    the list of aggregation operators (CSR, fine x coarse) for `aggregate=[('predefined', ...), ...]`."""
    from pyamg.aggregation import standard_aggregation

    aggs = []
    while C.shape[0] > max_coarse and len(aggs) < max_levels - 1:
        Agg = sp.csr_array(standard_aggregation(sp.csr_matrix(C))[0])
        aggs.append(Agg)
        C = sp.csr_array(Agg.T @ C @ Agg)
        C.data[:] = 1.0
        C.indptr, C.indices = C.indptr.astype(np.int32), C.indices.astype(np.int32)
    return aggs


class Problem:
    """The system in one vertex order, with its geometric graphs (built lazily)."""

    def __init__(self, d: dict, renumber: bool):
        free = d["free"]
        # renumber: by first appearance in the polygon list; else the mesh's numbering (the input point order)
        p = locality_order(free, d["vertices"]) if renumber else np.argsort(free, kind="stable")
        self.A = sp.csr_array(d["A"][p][:, p])
        self.A.sort_indices()
        self.b = d["b"][p]
        self.d, self.p = d, p
        V = max(int(d["vertices"].max()), int(free.max())) + 1
        self.index = np.full(V, -1, dtype=np.int64)
        self.index[free[p]] = np.arange(free.size)
        self._graphs = {}

    def graph(self, kind: str):
        if kind not in self._graphs:
            d = self.d
            if kind == "polygon":
                v, off = d["vertices"], d["offsets"]
                nxt = np.arange(1, v.size + 1)
                nxt[off[1:] - 1] = off[:-1]
                pairs = np.stack([v, v[nxt]], axis=1)
            elif kind == "delaunay":
                T = d["tri"]
                pairs = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
            else:
                raise ValueError(kind)
            self._graphs[kind] = adjacency(pairs, self.index, self.A.shape[0])
        return self._graphs[kind]


def positive_blocks(A, theta=0.1, cap=None):
    """Blocks for a block Gauss-Seidel smoother: the connected components of the strong *positive* couplings
    `a_ij > theta sqrt(a_ii a_jj)` (every other vertex its own block; chains of up to ~1000 vertices at
    n = 1e6), cut into runs of at most `cap` vertices when `cap` is given (which loses most of the gain).
    `(subdomain, subdomain_ptr)` (each block's indices sorted, blocks in order of their first vertex) for
    pyamg's Schwarz kernel, or None when every block is a single vertex."""
    from lepp.vem._multigrid import positive_components

    lab = positive_components(sp.csr_matrix(A), theta)
    if lab is None:
        return None
    order = np.argsort(lab, kind="stable")
    counts = np.bincount(lab)
    if cap:  # cut every component into runs of at most `cap` vertices (in vertex order)
        start = np.r_[0, np.cumsum(counts)][lab[order]]
        rank = np.arange(order.size) - start
        chunk = np.r_[0, np.cumsum(np.diff(lab[order]) != 0) + np.cumsum(np.diff(rank // cap) > 0)]
        counts = np.bincount(chunk)
    ptr = np.r_[0, np.cumsum(counts)]
    return order.astype(np.int32), ptr.astype(np.int32)


def polygon_blocks(P):
    """Every polygon's free vertices as one (overlapping) Schwarz block: `(subdomain, subdomain_ptr)`."""
    v, off = P.d["vertices"], P.d["offsets"]
    fid = P.index[v]
    owner = np.repeat(np.arange(off.size - 1), np.diff(off))
    keep = fid >= 0
    o, f = owner[keep], fid[keep]
    order = np.lexsort((f, o))
    ptr = np.r_[0, np.cumsum(np.bincount(o, minlength=off.size - 1))]
    return f[order].astype(np.int32), ptr.astype(np.int32)


def block_smoother(ml, blocks, sweeps="symmetric", kind="blocks"):
    """Replace the smoothers on every level but the coarsest by Gauss-Seidel on the blocks `blocks(level, A)`
    (`(subdomain, subdomain_ptr)` or None: point Gauss-Seidel), calling pyamg's kernels directly.

    - `kind`: 'blocks': one block Gauss-Seidel sweep (pyamg's `overlapping_schwarz_csr` over all blocks, the
      single vertices included); 'hybrid': a point Gauss-Seidel sweep over all rows, then a sweep over the
      blocks of two or more vertices only (the reverse order going backward).
    - `sweeps`: 'symmetric': a forward and a backward sweep before and after the coarse correction (pyamg's
      `sweep='symmetric'`); 'split': forward before, backward after (half the smoothing; the V-cycle stays
      symmetric).
    """
    from pyamg import amg_core

    from lepp.vem._multigrid import block_inverses

    for i, lvl in enumerate(ml.levels[:-1]):
        A = sp.csr_array(lvl.A)
        A.sort_indices()
        bl = blocks(i, A)
        if bl is not None and kind == "hybrid":  # keep the blocks of two or more vertices
            sizes = np.diff(bl[1])
            keep = sizes > 1
            bl = (bl[0][np.repeat(keep, sizes)], np.r_[0, np.cumsum(sizes[keep])].astype(np.int32)) \
                if keep.any() else None
        point = bl is None or kind == "hybrid"
        blk = None if bl is None else (*bl, *block_inverses(A, *bl))

        def sweep(x, b, forward, A=A, point=point, blk=blk):
            n = A.shape[0]
            if point and forward:
                amg_core.gauss_seidel(A.indptr, A.indices, A.data, x, b, 0, n, 1)
            if blk is not None:
                sub, ptr, inv, inv_ptr = blk
                nb = ptr.size - 1
                lo, hi, step = (0, nb, 1) if forward else (nb - 1, -1, -1)
                amg_core.overlapping_schwarz_csr(A.indptr, A.indices, A.data, x, b, inv, inv_ptr, sub, ptr, nb, n,
                                                 lo, hi, step)
            if point and not forward:
                amg_core.gauss_seidel(A.indptr, A.indices, A.data, x, b, n - 1, -1, -1)

        if sweeps == "symmetric":
            def pre(_, x, b, sweep=sweep):
                sweep(x, b, True)
                sweep(x, b, False)
            post = pre
        else:
            def pre(_, x, b, sweep=sweep):
                sweep(x, b, True)

            def post(_, x, b, sweep=sweep):
                sweep(x, b, False)
        lvl.presmoother, lvl.postsmoother = pre, post
    return ml


def lean_preconditioner(ml, cycle="V"):
    """One multigrid cycle from a zero guess as a LinearOperator, without the two residual norms (two extra
    matrix-vector products) that pyamg's `aspreconditioner` (`ml.solve(b, maxiter=1)`) computes per call."""
    from scipy.sparse.linalg import LinearOperator

    levels = ml.levels
    last = len(levels) - 1

    def cyc(i, b):
        lvl = levels[i]
        if i == last:
            return ml.coarse_solver(lvl.A, b)
        x = np.zeros_like(b)
        lvl.presmoother(lvl.A, x, b)
        r = b - lvl.A @ x
        rc = lvl.R @ r
        xc = cyc(i + 1, rc)
        if cycle == "W" and i + 1 < last:
            xc += cyc(i + 1, rc - levels[i + 1].A @ xc)
        x += lvl.P @ xc
        lvl.postsmoother(lvl.A, x, b)
        return x

    return LinearOperator(levels[0].A.shape, lambda b: cyc(0, np.ravel(b)), dtype=levels[0].A.dtype)


GS = ("gauss_seidel", {"sweep": "symmetric"})


def sa(**kw):
    """`pyamg.smoothed_aggregation_solver(A, symmetry='symmetric', **kw)`."""
    def make(P):
        import pyamg

        return pyamg.smoothed_aggregation_solver(P.A, symmetry="symmetric", **kw)
    return make


def rootnode(**kw):
    """`pyamg.rootnode_solver(A, symmetry='symmetric', **kw)`."""
    def make(P):
        import pyamg

        return pyamg.rootnode_solver(P.A, symmetry="symmetric", **kw)
    return make


def geometric_strength(kind, **kw):
    """SA with the fine level's strength graph predefined from the mesh ('polygon': each vertex joined to
    the next vertex of each of its polygons; 'delaunay': the triangulation's edges); 'symmetric' below."""
    def make(P):
        return sa(strength=[("predefined", {"C": P.graph(kind)}), "symmetric"], **kw)(P)
    return make


def geometric_aggregates(kind, max_coarse=500, **kw):
    """SA with the standard aggregates of that graph on the fine level, of the aggregates' graph below."""
    def make(P):
        aggs = aggregate_hierarchy(P.graph(kind), max_coarse)
        return sa(aggregate=[("predefined", {"AggOp": a}) for a in aggs], **kw)(P)
    return make


def with_blocks(make, theta=0.1, blocks="positive", sweeps="symmetric", smoother="blocks", cap=None):
    """`make`, then `block_smoother` on every level: blocks `positive_blocks(A_level, theta, cap)`, or the
    overlapping polygon blocks (`polygon_blocks`) on the fine level with `blocks='polygon'`."""
    def make2(P):
        ml = make(P)

        def level_blocks(i, A):
            if blocks == "polygon" and i == 0:
                return polygon_blocks(P)
            return positive_blocks(A, theta, cap)
        return block_smoother(ml, level_blocks, sweeps, smoother)
    return make2


NOIMP = {"improve_candidates": None}

# name -> (factory of the multilevel solver from a Problem, cycle, lean preconditioner?); the others use
# pyamg's `ml.aspreconditioner(cycle)`.
CONFIGS = {
    # pyamg's solvers and options
    "sa": (sa(), "V", False),
    "sa-theta0.1": (sa(strength=("symmetric", {"theta": 0.1})), "V", False),
    "sa-theta0.25": (sa(strength=("symmetric", {"theta": 0.25})), "V", False),
    "sa-evolution": (sa(strength="evolution"), "V", False),
    "sa-algdist": (sa(strength="algebraic_distance"), "V", False),
    "sa-energy": (sa(smooth="energy"), "V", False),
    "sa-energy-noimp": (sa(smooth="energy", **NOIMP), "V", False),
    "rootnode": (rootnode(), "V", False),
    "sa-gs": (sa(presmoother=GS, postsmoother=GS), "V", False),
    "sa-jacobi2": (sa(presmoother=("jacobi", {"iterations": 2}), postsmoother=("jacobi", {"iterations": 2})),
                   "V", False),
    "sa-maxcoarse500": (sa(max_coarse=500), "V", False),
    "sa-keep": (sa(keep=True), "V", False),
    "sa-W": (sa(), "W", False),
    "sa-F": (sa(), "F", False),
    "sa-lean": (sa(), "V", True),
    # geometric strength / aggregates
    "sa-C-polygon": (geometric_strength("polygon"), "V", False),
    "sa-C-delaunay": (geometric_strength("delaunay"), "V", False),
    "sa-agg-polygon": (geometric_aggregates("polygon"), "V", False),
    "sa-agg-delaunay": (geometric_aggregates("delaunay"), "V", False),
    # block smoothers
    "sa+poly": (with_blocks(sa(), blocks="polygon"), "V", True),
    "sa-agg-delaunay+poly": (with_blocks(geometric_aggregates("delaunay"), blocks="polygon"), "V", True),
    "sa+pos": (with_blocks(sa()), "V", True),
    "sa-noimp+pos": (with_blocks(sa(**NOIMP)), "V", True),
    "sa-energy+pos": (with_blocks(sa(smooth="energy")), "V", True),
    "sa-energy-noimp+pos": (with_blocks(sa(smooth="energy", **NOIMP)), "V", True),
    "rootnode-noimp+pos": (with_blocks(rootnode(**NOIMP)), "V", True),
    "rootnode-noimp+pos-W": (with_blocks(rootnode(**NOIMP)), "W", True),
    "rootnode-noimp+hyb": (with_blocks(rootnode(**NOIMP), smoother="hybrid"), "V", True),
    "rootnode-noimp+hyb-split": (with_blocks(rootnode(**NOIMP), smoother="hybrid", sweeps="split"), "V", True),
    "rootnode-noimp+hyb-split-cap32": (with_blocks(rootnode(**NOIMP), smoother="hybrid", sweeps="split", cap=32),
                                       "V", True),
    "rootnode-noimp-it2+hyb-split": (with_blocks(rootnode(smooth=("energy", {"maxiter": 2}), **NOIMP),
                                                 smoother="hybrid", sweeps="split"), "V", True),
    # amgcl (optional; CG and the cycle inside amgcl)
    "amgcl-sa-spai0": ({}, "amgcl", None),
    "amgcl-sa-ilu0": ({"relax.type": "ilu0"}, "amgcl", None),
    "amgcl-aggr-ilu0": ({"coarsening.type": "aggregation", "relax.type": "ilu0"}, "amgcl", None),
    "amgcl-rs-ilu0": ({"coarsening.type": "ruge_stuben", "relax.type": "ilu0"}, "amgcl", None),
}


def run(P: Problem, make, cycle: str, lean: bool, repeats: int, rtol=1e-8, maxiter=1000) -> dict:
    """Setup and solve `repeats` times; medians, iterations, complexities, the final relative residual."""
    from scipy.sparse.linalg import cg

    if cycle == "amgcl":
        return run_amgcl(P, make, repeats, rtol, maxiter)
    setups, solves, csetups, csolves, its, ml = [], [], [], [], 0, None
    for _ in range(repeats):
        ml = None
        t0, c0 = time.perf_counter(), time.process_time()
        ml = make(P)
        setups.append(time.perf_counter() - t0)
        csetups.append(time.process_time() - c0)
        M = lean_preconditioner(ml, cycle) if lean else ml.aspreconditioner(cycle=cycle)
        count = [0]

        def cb(_):
            count[0] += 1

        t0, c0 = time.perf_counter(), time.process_time()
        x, code = cg(P.A, P.b, rtol=rtol, atol=0.0, maxiter=maxiter, M=M, callback=cb)
        solves.append(time.perf_counter() - t0)
        csolves.append(time.process_time() - c0)
        its = count[0] if code == 0 else f">{maxiter}"
    res = np.linalg.norm(P.b - P.A @ x) / np.linalg.norm(P.b)
    return {"setup": statistics.median(setups), "solve": statistics.median(solves),
            "csetup": statistics.median(csetups), "csolve": statistics.median(csolves), "its": its,
            "oc": ml.operator_complexity(), "gc": ml.grid_complexity(), "levels": len(ml.levels), "res": res}


def run_amgcl(P: Problem, prm: dict, repeats: int, rtol: float, maxiter: int) -> dict | None:
    """amgcl's AMG (`pyamgcl.amg(A, prm)`) as the preconditioner of its own CG; None without pyamgcl."""
    try:
        import pyamgcl
    except ImportError:
        return None
    import re

    A = sp.csr_matrix(P.A)
    A.indptr, A.indices = A.indptr.astype(np.int32), A.indices.astype(np.int32)
    setups, solves, csetups, csolves = [], [], [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        pre = pyamgcl.amg(A, prm)
        solver = pyamgcl.solver(pre, {"type": "cg", "tol": rtol, "maxiter": maxiter})
        setups.append(time.perf_counter() - t0)
        csetups.append(time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        x = solver(P.b)
        solves.append(time.perf_counter() - t0)
        csolves.append(time.process_time() - c0)
    text = repr(pre)

    def field(name):
        m = re.search(name + r":\s*([0-9.]+)", text)
        return float(m.group(1)) if m else float("nan")
    res = np.linalg.norm(P.b - P.A @ x) / np.linalg.norm(P.b)
    return {"setup": statistics.median(setups), "solve": statistics.median(solves),
            "csetup": statistics.median(csetups), "csolve": statistics.median(csolves),
            "its": solver.iters if solver.error <= rtol else f">{maxiter}", "oc": field("Operator complexity"),
            "gc": field("Grid complexity"), "levels": int(field("Number of levels")), "res": res}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=float, default=1e5, help="number of random points (default 1e5)")
    ap.add_argument("--configs", default=",".join(CONFIGS), help="comma-separated names from CONFIGS")
    ap.add_argument("--repeats", type=int, default=2, help="timed setups+solves per configuration (median)")
    ap.add_argument("--order", default="both", choices=("both", "local", "input"))
    ap.add_argument("--cache", default=None, help="folder to keep the assembled system in across runs")
    a = ap.parse_args()
    n = int(a.n)
    names = a.configs.split(",")
    unknown = [c for c in names if c not in CONFIGS]
    if unknown:
        ap.error(f"unknown configurations {unknown}; known: {', '.join(CONFIGS)}")
    t0 = time.perf_counter()
    d = build(n, a.cache)
    print(f"n = {n}: {d['A'].shape[0]} free vertices, {d['A'].nnz} non-zeros (system in "
          f"{time.perf_counter() - t0:.1f} s); CG to rtol 1e-8, median of {a.repeats}", flush=True)
    orders = {"both": (False, True), "local": (True,), "input": (False,)}[a.order]
    print(f"{'config':<32}{'order':<7}{'setup s':>8}{'solve s':>8}{'total s':>8}{'its':>6}{'op cx':>7}"
          f"{'grid cx':>8}{'levels':>7}{'rel res':>9}{'cpu setup':>10}{'cpu solve':>10}", flush=True)
    for renumber in orders:
        P = Problem(d, renumber)
        for name in names:
            r = run(P, *CONFIGS[name], a.repeats)
            if r is None:
                print(f"{name:<32}skipped (pyamgcl not importable)", flush=True)
                continue
            print(f"{name:<32}{'local' if renumber else 'input':<7}{r['setup']:>8.2f}{r['solve']:>8.2f}"
                  f"{r['setup'] + r['solve']:>8.2f}{r['its']:>6}{r['oc']:>7.2f}{r['gc']:>8.2f}{r['levels']:>7}"
                  f"{r['res']:>9.1e}{r['csetup']:>10.2f}{r['csolve']:>10.2f}", flush=True)


if __name__ == "__main__":
    main()
