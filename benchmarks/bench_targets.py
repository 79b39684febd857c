"""The speed targets in one table: arrays → polygons, the whole command, a fast start, 1e7 points, linear growth.

Usage:

    .venv/bin/python benchmarks/bench_targets.py [--n 1e6] [--big 1e7] [--repeats 5] [--dir /tmp/lepp-bench]
                                                 [--skip-big]

Rows (each measured in this run, on this machine; medians of `--repeats`):

- `arrays -> polygons`: `Triangulation.from_arrays(points, triangles)` then
  `lepp.mesh`, warm (compiled), uniform points in the unit square, Triangle's
  triangles (the C++ reference's "half-edge build + labelling + traversal +
  repair"); the same from Triangle's neighbours with `trusted=True` (what
  the reference is given: Triangle's `.neigh`, no checks); then the same
  with NumPy's transparent huge pages off (what `NUMPY_MADVISE_HUGEPAGE=0` does);
- `lepp.mesh 1e5` and `1e6` and their ratio (linear growth), with Triangle's
  triangle order and with `reorder=True` (Morton order);
- `command .node/.ele -> OFF`: the whole `lepp mesh` process on Triangle's
  files (written once to `--dir`), warm compilation cache;
- `fast start`: `lepp mesh` of 29 points in a fresh process, warm disk
  cache, and the floor `python -c "import jax"`;
- `--random 1e7`: the whole command with `/usr/bin/time -v`: wall seconds and
  peak RSS (skipped with `--skip-big`).

Times are seconds. The machine may be shared: run twice and compare.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np
import triangle as tr

import lepp

LEPP = os.path.join(os.path.dirname(sys.executable), "lepp")


def median_of(f, repeats: int) -> float:
    f()  # warm: compile, fill caches
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run(cmd: list[str], repeats: int, env=None) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def write_triangle_files(folder: str, n: int) -> str:
    base = os.path.join(folder, f"u{n}")
    if not os.path.exists(base + ".ele"):
        pts = np.random.default_rng(0).random((n, 2))
        t = tr.triangulate({"vertices": pts}, "Q")["triangles"]
        np.savetxt(base + ".node", np.column_stack([np.arange(n), pts]), fmt=["%d", "%.17g", "%.17g"],
                   header=f"{n} 2 0 0", comments="")
        np.savetxt(base + ".ele", np.column_stack([np.arange(len(t)), t]), fmt="%d",
                   header=f"{len(t)} 3 0", comments="")
    return base + ".node"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", default="1e6")
    ap.add_argument("--big", default="1e7")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--dir", default="/tmp/lepp-bench")
    ap.add_argument("--skip-big", action="store_true")
    args = ap.parse_args()
    n, big = int(float(args.n)), int(float(args.big))
    os.makedirs(args.dir, exist_ok=True)
    rows = []

    pts = np.random.default_rng(0).random((n, 2))
    out = tr.triangulate({"vertices": pts}, "Qn")
    tris, nb = out["triangles"], out["neighbors"]
    a2p = median_of(lambda: lepp.mesh(lepp.Triangulation.from_arrays(pts, tris)), args.repeats)
    rows.append((f"arrays -> polygons, {n:.0e} points (warm)", a2p, "<= 0.45 (C++ reference 0.64)"))
    a2p = median_of(lambda: lepp.mesh(lepp.Triangulation.from_arrays(pts, tris, nb, trusted=True)), args.repeats)
    rows.append(("  the same, Triangle's neighbours, trusted=True", a2p, "(no orientation or overlap checks)"))
    from lepp._accel import huge_pages  # what NUMPY_MADVISE_HUGEPAGE=0 does, in this process

    if huge_pages(False):
        try:
            a2p = median_of(lambda: lepp.mesh(lepp.Triangulation.from_arrays(pts, tris)), args.repeats)
        finally:
            huge_pages(True)
        rows.append(("  the same, NumPy's huge pages off", a2p, "(page-fault stalls: docs/performance.md)"))

    for reorder in (False, True):
        t = {}
        for m in (n // 10, n):
            tri = lepp.Triangulation.from_points(np.random.default_rng(0).random((m, 2)), reorder=reorder)
            t[m] = median_of(lambda: lepp.mesh(tri), args.repeats)
        label = "Morton order" if reorder else "Triangle's order"
        rows.append((f"lepp.mesh {n // 10:.0e} / {n:.0e}, {label}", t[n] / t[n // 10],
                     f"<= 11 ({t[n // 10]:.3f} s, {t[n]:.3f} s)"))

    node = write_triangle_files(args.dir, n)
    out = os.path.join(args.dir, "out.off")
    run([LEPP, "mesh", node, "-o", out, "-q"], 1)  # fill the compilation cache
    rows.append((f"command .node/.ele -> OFF, {n:.0e} (warm cache)",
                 run([LEPP, "mesh", node, "-o", out, "-q"], args.repeats), "<= 3.4 (C++ reference 6.8)"))

    small = os.path.join(args.dir, "p29.txt")
    np.savetxt(small, np.random.default_rng(1).random((29, 2)))
    run([LEPP, "mesh", small, "-o", out, "-q"], 1)
    rows.append(("fast start: lepp mesh of 29 points", run([LEPP, "mesh", small, "-o", out, "-q"], args.repeats),
                 "<= 1.0"))
    rows.append(("  floor: python -c 'import jax'", run([sys.executable, "-c", "import jax"], args.repeats), ""))

    if not args.skip_big:
        cmd = ["/usr/bin/time", "-v", LEPP, "mesh", "--random", str(big), "-o", out, "-q"]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, check=True, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) / 2**20
        rows.append((f"lepp mesh --random {big:.0e}", wall, f"<= 30 s; peak RSS {rss:.2f} GB (<= 3)"))

    w = max(len(r[0]) for r in rows)
    print(f"lepp {lepp.__version__}, load average {os.getloadavg()[0]:.2f}")
    for name, value, target in rows:
        print(f"{name:<{w}}  {value:8.3f}  {target}")


if __name__ == "__main__":
    main()
