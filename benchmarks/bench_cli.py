"""Whole-process timings of `lepp mesh` on Triangle `.node`/`.ele` files.

Usage:

    .venv/bin/python benchmarks/bench_cli.py [--n 1e6] [--dir /tmp/lepp-bench] [--repeats 5] [--seed 1] [--src DIR]

Writes `N` uniform random points in the unit square and their Delaunay
triangulation (Shewchuk's Triangle) as `u<N>.node`/`u<N>.ele` in `--dir` once
(not in the repository), then runs the installed `lepp mesh u<N>.node -o
out.off --stats stats.json` as a separate process:

- `cold`: first run with empty caches of compiled kernels (`LEPP_CACHE_DIR` is a
  fresh folder), so it includes XLA compilation;
- `warm`: `--repeats` further runs with that cache filled.

For every run it prints the wall time of the whole process (Python start-up,
imports, reading, meshing, writing the OFF), its CPU time (user + sys of the
child) and the per-phase seconds from the stats JSON; then the median of the
warm runs. The machine may be shared: compare wall with CPU time.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

from _timing import add_src_argument

PHASES = ("startup", "read", "labels_regions", "repair", "boundary", "mesh", "write_off", "total")


def write_triangle_files(base: str, n: int, seed: int) -> None:
    import triangle

    from lepp.io._text import _float_chars, _int_chars, _join

    pts = np.random.default_rng(seed).random((n, 2))
    tris = triangle.triangulate({"vertices": pts}, "zQ")["triangles"]
    idx = _int_chars(np.arange(n))
    xy = _float_chars(pts).reshape(n, 2, -1)
    with open(base + ".node", "wb") as f:
        f.write(f"{n} 2 0 0\n".encode())
        f.write(_join([idx, b" ", xy[:, 0], b" ", xy[:, 1], b"\n"]))
    T = tris.shape[0]
    cols = [_int_chars(np.arange(T))] + [_int_chars(tris[:, j]) for j in range(3)]
    with open(base + ".ele", "wb") as f:
        f.write(f"{T} 3 0\n".encode())
        f.write(_join([cols[0], b" ", cols[1], b" ", cols[2], b" ", cols[3], b"\n"]))


def run_once(cmd: list[str], env: dict, stats_path: str) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"lepp mesh failed ({r.returncode}): {r.stderr.strip()}")
    with open(stats_path) as f:
        stats = json.load(f)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, **stats["seconds"], "_counts": stats}


def show(label: str, row: dict) -> None:
    phases = "  ".join(f"{k} {row.get(k, float('nan')):.2f}" for k in PHASES)
    print(f"{label:>7}  wall {row['wall']:6.2f} s  cpu {row['cpu']:6.2f} s  |  {phases}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=float, default=1e6)
    ap.add_argument("--dir", default="/tmp/lepp-bench")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    add_src_argument(ap)  # run as `python -m lepp` with that folder first on PYTHONPATH
    args = ap.parse_args()
    n = int(args.n)
    os.makedirs(args.dir, exist_ok=True)
    base = os.path.join(args.dir, f"u{n}")
    if not (os.path.exists(base + ".node") and os.path.exists(base + ".ele")):
        t0 = time.perf_counter()
        write_triangle_files(base, n, args.seed)
        print(f"wrote {base}.node/.ele in {time.perf_counter() - t0:.1f} s")
    lepp = None if args.src else shutil.which("lepp", path=os.path.dirname(sys.executable)) or shutil.which("lepp")
    cmd = [lepp] if lepp else [sys.executable, "-m", "lepp"]
    out, stats = os.path.join(args.dir, "out.off"), os.path.join(args.dir, "stats.json")
    cmd += ["mesh", base + ".node", "-o", out, "--stats", stats, "-q"]
    cache = os.path.join(args.dir, "jax-cache")
    shutil.rmtree(cache, ignore_errors=True)
    env = {k: v for k, v in os.environ.items() if k != "LEPP_NO_COMPILE_CACHE"}
    env["LEPP_CACHE_DIR"] = cache
    if args.src:
        env["PYTHONPATH"] = os.path.abspath(args.src) + os.pathsep + env.get("PYTHONPATH", "")
    print(f"{' '.join(cmd)}  (LEPP_CACHE_DIR={cache}{', PYTHONPATH=' + env['PYTHONPATH'] if args.src else ''})")
    cold = run_once(cmd, env, stats)
    c = cold.pop("_counts")
    print(f"{c['vertices']} points, {c['triangles']} triangles, {c['terminal_edge_regions']} regions, "
          f"{c['barrier_edge_tips']} tips, {c['polygons']} polygons; OFF {os.path.getsize(out) / 1e6:.1f} MB")
    show("cold", cold)
    warm = []
    for i in range(args.repeats):
        row = run_once(cmd, env, stats)
        row.pop("_counts")
        warm.append(row)
        show(f"warm {i + 1}", row)
    med = {k: statistics.median(r[k] for r in warm) for k in warm[0]}
    show("median", med)


if __name__ == "__main__":
    main()
