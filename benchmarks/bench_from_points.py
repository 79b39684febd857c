"""`Triangulation.from_points` (Triangle) with each of its speed devices turned off in turn, same run, alternating.

Usage:

    .venv/bin/python benchmarks/bench_from_points.py [--sizes 1e6,1e7] [--repeats 3]

Variants, each a full `from_points` of the same uniform points (rng 0):

- `now`: as shipped;
- `no slab order`: Triangle gets the points in the caller's order
  (`lepp._accel.SLAB_ORDER_MIN_POINTS` raised out of reach);
- `twins in one pass`: twins from Triangle's neighbours in one thread
  (`THREAD_MIN_WORK["twins from neighbours"]` out of reach);
- `checked`: Triangle's output through `from_arrays`' checks (orientation
  corner scan beside the twins, manifold vertices), as before it was trusted.

Every variant must give the same arrays (checked once). Prints wall seconds:
median [min-max] of `--repeats` rounds, and the ratio to `now`. There is no
compilation here (host code only).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

import lepp
from lepp._accel import THREAD_MIN_WORK, _order
from lepp.triangulation import _triangulation as _tri


def checked(points):
    """`from_points` as it was before it trusted Triangle: its output through `from_arrays`' checks."""
    pts = _tri.as_points(points)
    geo = _tri._geometry(pts)
    _tri._check_point_set(geo)
    tris, nb = _tri._delaunay(geo, "triangle")
    return lepp.Triangulation._from_checked_points(pts, geo, tris, nb, False, False)


def variant(name: str):
    """`(setup, undo, build)` of one variant."""
    slab, split = _order.SLAB_ORDER_MIN_POINTS, THREAD_MIN_WORK["twins from neighbours"]

    def setup():
        if name == "no slab order":
            _order.SLAB_ORDER_MIN_POINTS = 1 << 62
        if name == "twins in one pass":
            THREAD_MIN_WORK["twins from neighbours"] = 1 << 62

    def undo():
        _order.SLAB_ORDER_MIN_POINTS, THREAD_MIN_WORK["twins from neighbours"] = slab, split

    return setup, undo, (checked if name == "checked" else lepp.Triangulation.from_points)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1e6,1e7")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    names = ["now", "no slab order", "twins in one pass", "checked"]
    print(f"lepp {lepp.__version__}, load average {os.getloadavg()[0]:.2f}; wall seconds, median [min-max]")
    for n in (int(float(s)) for s in args.sizes.split(",")):
        pts = np.random.default_rng(0).random((n, 2))
        times = {k: [] for k in names}
        ref = None
        for r in range(args.repeats):
            for k in names:
                setup, undo, build = variant(k)
                setup()
                try:
                    t0 = time.perf_counter()
                    tri = build(pts)
                    times[k].append(time.perf_counter() - t0)
                finally:
                    undo()
                if r == 0:
                    if ref is None:
                        ref = tri
                    elif not all(np.array_equal(getattr(ref, f), getattr(tri, f)) for f in ("triangles", "twins")):
                        sys.exit(f"{k}: different arrays")
                del tri
        base = statistics.median(times["now"])
        for k in names:
            med = statistics.median(times[k])
            print(f"{n:>10.0e}  {k:<18} {med:7.3f} [{min(times[k]):.3f}-{max(times[k]):.3f}]  x{med / base:.2f}",
                  flush=True)


if __name__ == "__main__":
    main()
