"""Time `lepp.vem`: meshing, assembly and the multigrid solve of the Poisson problem on one mesh.

Usage: `python benchmarks/bench_vem.py [num_points] [repeats]` (default 1,000,000 uniform points, 3
repeats). Prints the warm median of each step (the first call, with JAX compilation, apart):

- `mesh`: `lepp.mesh(points)` (max-area repair);
- `assemble`: `lepp.vem.assemble(mesh, source=1)`: topology, element quantities, the CSR matrix and load;
- `reduce`: the system on the free vertices (Dirichlet data applied);
- `multigrid setup` / `CG solve`: `lepp.vem`'s multigrid (`solver="amg"`: PyAMG's root-node hierarchy,
  the VEM smoother), then CG preconditioned by its V-cycle to 1e-8;
- `poisson`: `lepp.vem.poisson(mesh, 1, solver="amg", tol=1e-8)` end to end (one run).
"""

import sys
import time

import numpy as np

import lepp
from _timing import measure


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    pts = np.random.default_rng(0).random((n, 2))
    t_mesh = measure(lambda: lepp.mesh(pts), repeats)
    m = lepp.mesh(pts)
    sizes = np.diff(m.offsets)
    print(f"{n} points, {m.num_polygons} polygons, {sizes.mean():.2f} vertices per polygon")
    t_asm = measure(lambda: lepp.vem.assemble(m, 1.0), repeats)
    system = lepp.vem.assemble(m, 1.0)
    t_red = measure(lambda: system.reduced(), repeats)
    A, b, free = system.reduced()
    print(f"matrix: {A.shape[0]} free vertices, {A.nnz} non-zeros")
    rows = [("mesh", t_mesh), ("assemble", t_asm), ("reduce", t_red)]
    for name, t in rows:
        print(f"{name}: first {t.first:.2f} s, warm median {t.median:.2f} s", flush=True)
    try:
        from lepp.vem._multigrid import multigrid
    except ImportError:
        multigrid = None
    if multigrid is not None:
        from scipy.sparse.linalg import cg

        t_setup = measure(lambda: multigrid(A), 1, warm=False)
        M = multigrid(A)
        its = []

        def amg_solve():
            its.clear()
            x, code = cg(A, b, rtol=1e-8, atol=0.0, maxiter=500, M=M, callback=lambda _: its.append(1))
            if code != 0:
                print(f"multigrid-preconditioned CG did not reach 1e-8 in {len(its)} iterations")
            return x

        t_solve = measure(amg_solve, 1, warm=False)
        rows += [("multigrid setup", t_setup), (f"CG solve ({len(its)} iterations)", t_solve)]
        t0 = time.perf_counter()
        lepp.vem.poisson(m, 1.0, solver="amg", tol=1e-8)
        print(f"poisson end to end (amg): {time.perf_counter() - t0:.2f} s")
    print(f"{'step':<32}{'first s':>10}{'warm median s':>16}")
    for name, t in rows:
        print(f"{name:<32}{t.first:>10.2f}{t.median:>16.2f}")


if __name__ == "__main__":
    main()
