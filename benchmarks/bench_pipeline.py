"""Whole-pipeline benchmark: triangle arrays in memory -> final polygons, per phase.

    python benchmarks/bench_pipeline.py [--sizes 1e4,1e5,1e6] [--repeats 5] [--repair max-area] [--src DIR]

For each size (uniform points in the unit square, Triangle's Delaunay):
- `twins (sort)`: `Triangulation.from_arrays(points, triangles)`, twins by
  sorting edge keys (what a user with bare triangle arrays pays);
- `twins (neigh)`: the same with Triangle's neighbour array;
- then `lepp.mesh(tri)` per phase (`labels_regions`, `repair`, `boundary`).
The first `mesh` call at each size includes compilation and is reported
apart; steady-state numbers are medians over `--repeats` calls. `--src`
imports lepp from another source folder (an older commit unpacked with `git
archive`): run both back to back, alternating, to compare on one machine
state.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
import triangle as tr

from _timing import add_src_argument, import_lepp, measure, once

lepp = None  # imported in main(), after --src is applied


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="1e4,1e5,1e6")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--repair", default="max-area")
    ap.add_argument("--seed", type=int, default=0)
    add_src_argument(ap)
    args = ap.parse_args()
    global lepp
    lepp = import_lepp(args.src)
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    print(f"lepp {lepp.__version__} from {os.path.dirname(lepp.__file__)}, repair={args.repair}, "
          f"median of {args.repeats}, load average {os.getloadavg()[0]:.2f}; times in ms")
    hdr = ("n", "triangle", "twins(sort)", "twins(neigh)", "compile+1st", "labels_regions", "repair",
           "boundary", "mesh total", "arrays->polygons")
    print(" ".join(f"{h:>14s}" for h in hdr))
    for n in sizes:
        pts = np.random.default_rng(args.seed).random((n, 2))
        t0 = time.perf_counter()
        out = tr.triangulate({"vertices": pts}, "n")
        t_tri = time.perf_counter() - t0
        tris, nb = out["triangles"], out["neighbors"]
        t_sort = measure(lambda: lepp.Triangulation.from_arrays(pts, tris), args.repeats, warm=False).median
        t_nb = measure(lambda: lepp.Triangulation.from_arrays(pts, tris, nb), args.repeats, warm=False).median
        tri = lepp.Triangulation.from_arrays(pts, tris)
        t_first = once(lambda: lepp.mesh(tri, repair=args.repair))[0]
        phases = {"labels_regions": [], "repair": [], "boundary": [], "total": []}
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            m = lepp.mesh(tri, repair=args.repair)
            phases["total"].append(time.perf_counter() - t0)
            for k in ("labels_regions", "repair", "boundary"):
                phases[k].append(m.timings[k])
        med = {k: statistics.median(v) for k, v in phases.items()}
        row = (n, t_tri, t_sort, t_nb, t_first, med["labels_regions"], med["repair"], med["boundary"],
               med["total"], t_sort + med["total"])
        print(f"{row[0]:>14d} " + " ".join(f"{1e3 * x:>14.1f}" for x in row[1:]))
        c = m.counts()
        print(f"{'':>14s} triangles {c['triangles']}, regions {c['terminal_edge_regions']}, "
              f"tips {c['barrier_edge_tips']}, polygons {c['polygons']}")


if __name__ == "__main__":
    main()
