"""Timings of the triangulation, the host preparation and every kernel stage.

Usage:

    .venv/bin/python benchmarks/bench_kernels.py [--sizes 1e4 1e5 1e6] [--repeats 7]
                                                 [--dtype float32|float64] [--seed 0]
                                                 [--order triangle|morton|random] [--src DIR]

For each size `n` (uniform points in the unit square) it prints:

- `triangle`: Shewchuk's Triangle alone (`triangle.triangulate(..., "n")`);
- `host prep`: everything else `Triangulation.from_points` does on the host
  (input checks, orientation, twins from Triangle's neighbours, triangle
  renumbering), and `from_points` as a whole;
- per kernel stage, the first call (trace + compile + one run; `compile` is
  first call minus the steady-state median) and the steady-state median of
  `--repeats` calls (each timed with `block_until_ready`; the minimum in
  brackets), then the sum of the stages that make up labels + regions +
  reductions;
- `analyze` (the host driver, end to end, including transfers), and
  `fan_starts` on its own for information (it is part of `vertex_counts`).

`--order` renumbers the triangles before the kernels run: `triangle` keeps
Triangle's order, `morton` sorts them along a Z-order curve
(`Triangulation.morton_permutation`, its host time is printed), `random`
shuffles them (a stand-in for triangulations from elsewhere).

Host timings are medians of 3 runs. The machine may be shared: run it twice
and compare before trusting a difference.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np

from _timing import add_src_argument, import_lepp

lepp = None  # imported in main(), after --src is applied


def _times(f, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(f())
        ts.append(time.perf_counter() - t0)
    return ts


def _stage(name, f, repeats, rows):
    t0 = time.perf_counter()
    out = jax.block_until_ready(f())
    first = time.perf_counter() - t0
    ts = _times(f, repeats)
    med, best = statistics.median(ts), min(ts)
    rows.append((name, first, med, best))
    print(f"  {name:<24s} compile {max(first - med, 0.0) * 1e3:8.1f} ms   steady {med * 1e3:8.2f} ms"
          f"   (min {best * 1e3:7.2f})", flush=True)
    return out


def bench(n: int, repeats: int, dtype, seed: int, order: str = "triangle") -> None:
    import triangle as tr

    rng = np.random.default_rng(seed)
    pts = rng.random((n, 2)).astype(dtype)
    p64 = pts.astype(np.float64)
    host_rep = 3
    t_tri = statistics.median(
        [_timed(lambda: tr.triangulate({"vertices": p64}, "n")) for _ in range(host_rep)]
    )
    out = tr.triangulate({"vertices": p64}, "n")
    Triangulation = lepp.Triangulation
    _tri = sys.modules[Triangulation.__module__]  # wherever this source tree (--src) keeps it
    as_points = getattr(_tri, "as_points", None) or getattr(_tri, "_as_points")

    def prep():
        q = as_points(pts)
        _tri._check_point_set(q)
        return Triangulation.from_arrays(q, out["triangles"], out["neighbors"], check_overlap=False)

    t_all = statistics.median([_timed(lambda: Triangulation.from_points(pts)) for _ in range(host_rep)])
    if hasattr(_tri, "_check_point_set"):
        t_prep = statistics.median([_timed(prep) for _ in range(host_rep)])
    else:  # an older source tree (--src): everything from_points does besides Triangle
        t_prep = t_all - t_tri
    tri = Triangulation.from_points(pts)
    T = tri.num_triangles
    print(f"n = {n:d} points, T = {T:d} triangles, dtype {np.dtype(dtype).name}, order {order}")
    print(f"  {'triangle':<24s} {t_tri * 1e3:10.1f} ms")
    print(f"  {'host prep':<24s} {t_prep * 1e3:10.1f} ms   (from_points total {t_all * 1e3:.1f} ms)")
    if order == "morton":
        t_m = statistics.median([_timed(lambda: tri.permute_triangles(tri.morton_permutation()))
                                 for _ in range(host_rep)])
        print(f"  {'morton renumbering':<24s} {t_m * 1e3:10.1f} ms")
        tri = tri.permute_triangles(tri.morton_permutation())
    elif order == "random":
        tri = tri.permute_triangles(np.random.default_rng(seed).permutation(T))

    P = jnp.asarray(tri.points)
    X = jnp.asarray(tri.triangles)
    W = jnp.asarray(tri.twins)
    C = jnp.asarray(tri.region_twins())
    M = jnp.asarray(tri.valid)
    jax.block_until_ready((P, X, W, C, M))
    rows = []
    longest = _stage("longest_edges", lambda: lepp.longest_edges(P, X), repeats, rows)
    labels = _stage("edge_labels", lambda: lepp.edge_labels(longest, C), repeats, rows)
    reg = _stage("find_regions", lambda: lepp.find_regions(longest, C, M), repeats, rows)
    region = reg.region
    _stage("region_areas", lambda: lepp.region_areas(P, X, region), repeats, rows)
    _stage("region_perimeters", lambda: lepp.region_perimeters(P, X, labels, region), repeats, rows)
    _stage("region_triangle_counts", lambda: lepp.region_triangle_counts(region), repeats, rows)
    _stage("region_vertex_counts", lambda: lepp.region_vertex_counts(P, X, W, labels, region), repeats, rows)
    total_first = sum(r[1] for r in rows)
    total = sum(r[2] for r in rows)
    best = sum(r[3] for r in rows)
    print(f"  {'sum of stages':<24s} compile {(total_first - total) * 1e3:8.1f} ms   steady {total * 1e3:8.2f} ms"
          f"   (min {best * 1e3:7.2f})")
    info = []
    fr = lepp.is_frontier(labels)
    _stage("(fan_starts alone)", lambda: lepp.fan_starts(W, fr), repeats, info)
    _stage("(analyze, end to end)", lambda: lepp.analyze(tri).area, repeats, info)
    print(f"  regions {int(reg.num_regions)} ({int(reg.num_regions) / T:.3f} x triangles)", flush=True)


def _timed(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="*", type=float, default=[1e4, 1e5, 1e6])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--dtype", choices=["float32", "float64"], default="float32")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--order", choices=["triangle", "morton", "random"], default="triangle")
    add_src_argument(ap)
    args = ap.parse_args()
    global lepp
    lepp = import_lepp(args.src)
    if args.dtype == "float64":
        jax.config.update("jax_enable_x64", True)
    print(f"lepp from {os.path.dirname(lepp.__file__)}")
    print(f"jax {jax.__version__}, backend {jax.default_backend()}, {jax.device_count()} device(s), "
          f"{os.cpu_count()} cpus, x64 {'on' if args.dtype == 'float64' else 'off'}, repeats {args.repeats}, "
          f"load average {os.getloadavg()[0]:.2f}")
    for n in args.sizes:
        bench(int(n), max(args.repeats, 5), getattr(np, args.dtype), args.seed, args.order)


if __name__ == "__main__":
    main()
