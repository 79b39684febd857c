"""Whole-pipeline benchmark: triangle arrays in memory -> final polygons, per phase.

    python benchmarks/bench_pipeline.py [--sizes 1e4,1e5,1e6] [--repeats 5] [--repair max-area] [--src DIR]

For each size (uniform points in the unit square, Triangle's Delaunay):
- `twins (sort)`: `Triangulation.from_arrays(points, triangles)`, twins by
  sorting edge keys (what a user with bare triangle arrays pays);
- `twins (neigh)`: the same with Triangle's neighbour array;
- then `lepp.mesh(tri)` per phase (`labels_regions`, `repair`, `boundary`);
- `longest`: the topology decision alone, the plain jittable kernel
  `lepp.longest_edges` on the points as JAX holds them (float32 unless x64
  is on: what `mesh` used before issue 11) against `lepp.longest_edges_exact`
  (certified float32 filter, float64 and exact decisions on the host), with
  the number of triangles the filter left uncertain;
- `hash`: of the mesh's offsets, vertices, half-edges and polygon_of_triangle,
  to check that two versions give the same mesh.
The first `mesh` call at each size includes compilation and is reported
apart; steady-state numbers are medians over `--repeats` calls. `--src`
imports lepp from another source folder (an older commit unpacked with `git
archive`): run both back to back, alternating, to compare on one machine
state.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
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
    ap.add_argument("--threads-off", default="", help="comma-separated places of lepp._accel.THREAD_MIN_WORK "
                    "that run without their second thread (a same-run A/B of one device)")
    add_src_argument(ap)
    args = ap.parse_args()
    global lepp
    lepp = import_lepp(args.src)
    for place in filter(None, args.threads_off.split(",")):
        from lepp._accel import THREAD_MIN_WORK

        THREAD_MIN_WORK[place.strip()] = float("inf")
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    print(f"lepp {lepp.__version__} from {os.path.dirname(lepp.__file__)}, repair={args.repair}, "
          f"median of {args.repeats}, load average {os.getloadavg()[0]:.2f}; times in ms"
          + (f"; threads off: {args.threads_off}" if args.threads_off else ""))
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
        cpu = {k: [] for k in phases}
        for _ in range(args.repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            m = lepp.mesh(tri, repair=args.repair, progress=lambda phase: cpu_timed(cpu.setdefault(phase, [])))
            phases["total"].append(time.perf_counter() - t0)
            cpu["total"].append(time.process_time() - c0)
            for k in ("labels_regions", "repair", "boundary"):
                phases[k].append(m.timings[k])
        med = {k: statistics.median(v) for k, v in phases.items()}
        med_cpu = {k: 1e3 * statistics.median(cpu[k]) for k in phases}
        row = (n, t_tri, t_sort, t_nb, t_first, med["labels_regions"], med["repair"], med["boundary"],
               med["total"], t_sort + med["total"])
        print(f"{row[0]:>14d} " + " ".join(f"{1e3 * x:>14.1f}" for x in row[1:]))
        c = m.counts()
        print(f"{'':>14s} triangles {c['triangles']}, regions {c['terminal_edge_regions']}, "
              f"tips {c['barrier_edge_tips']}, polygons {c['polygons']}, hash {mesh_hash(m)}")
        print(f"{'':>14s} longest: {longest_row(tri, args.repeats)}")
        print(f"{'':>14s} CPU time of the process (both cores), ms: "
              + ", ".join(f"{k} {v:.1f}" for k, v in med_cpu.items()))


@contextlib.contextmanager
def cpu_timed(into: list):
    """Append the process's CPU seconds spent in the block (all threads) to `into`."""
    c0 = time.process_time()
    yield
    into.append(time.process_time() - c0)


def mesh_hash(m) -> str:
    """First 12 hex digits of a SHA-1 over the mesh's offsets, vertices, half-edges and polygon_of_triangle."""
    h = hashlib.sha1()
    for a in (m.offsets, m.vertices, m.half_edges, m.polygon_of_triangle):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:12]


def longest_row(tri, repeats: int) -> str:
    """Steady-state ms of the plain float kernel and of the exact decision (where this lepp has it)."""
    import jax.numpy as jnp

    pts, tris = np.asarray(tri.points), np.asarray(tri.triangles)
    plain = measure(lambda: lepp.longest_edges(jnp.asarray(pts), jnp.asarray(tris)), repeats)
    out = f"plain kernel ({jnp.asarray(pts).dtype}) {1e3 * plain.median:.1f} ms"
    if hasattr(lepp, "longest_edges_exact"):
        from lepp.analysis import filter_frame
        from lepp.kernels import certified_longest

        exact = measure(lambda: lepp.longest_edges_exact(pts, tris), repeats)
        frame, delta = filter_frame(pts)
        unsure = int(np.asarray(certified_longest(jnp.asarray(frame), jnp.asarray(tris), np.float32(delta))[1]).sum())
        out += f", exact decision {1e3 * exact.median:.1f} ms ({unsure} triangles past the float32 filter)"
    return out


if __name__ == "__main__":
    main()
