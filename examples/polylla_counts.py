"""lepp's `middle` repair and `repair="polylla"` (the C++ reference's algorithm) side by side.

    python examples/polylla_counts.py [--sizes 1e3,1e4,1e5,1e6] [--seed 0]

For `n` uniform points `numpy.random.default_rng(seed).random((n, 2))`
(Delaunay by Triangle) it meshes the same triangulation both ways and prints
the Markdown tables of docs/results.md ("The Polylla-compatible mode"):
the counts of both modes, the counts the reference itself would report
(`PolygonMesh.polylla_fixes.reference`), what lepp fixed, how often the two
middle-edge rules pick a different edge (by the parity of the number `i` of
internal edges at the tip), and the seconds of a second (warm) `lepp.mesh`
call per mode.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import lepp


def cut_keys(m, V: int) -> np.ndarray:
    """`origin * V + target` of every half-edge the repair made frontier, sorted."""
    tris = np.asarray(m.triangulation.triangles)
    h = np.flatnonzero(m.frontier & ~lepp.kernels.is_frontier(m.labels))
    return np.sort(tris.reshape(-1)[h].astype(np.int64) * V + np.roll(tris, -1, axis=1).reshape(-1)[h])


def warm_mesh(tri, repair: str):
    lepp.mesh(tri, repair=repair)  # compiles this shape's kernels
    t0 = time.perf_counter()
    m = lepp.mesh(tri, repair=repair)
    return m, time.perf_counter() - t0


def row(n: int, seed: int) -> tuple[dict, dict]:
    tri = lepp.Triangulation.from_points(np.random.default_rng(seed).random((n, 2)))
    mid, t_mid = warm_mesh(tri, "middle")
    pol, t_pol = warm_mesh(tri, "polylla")
    fixes = pol.polylla_fixes
    V = tri.num_points
    a, b = cut_keys(mid, V), cut_keys(pol, V)
    tips = np.asarray(pol.tips, dtype=np.int64)
    differ = np.isin(tips, np.setxor1d(a, b) // V)
    odd = (np.bincount(np.asarray(tri.triangles).reshape(-1), minlength=V)[tips] - 1) % 2 == 1
    counts = {
        "points": n, "triangles": tri.num_triangles, "regions": pol.num_regions, "tips": pol.num_tips,
        "same labels": bool(np.array_equal(mid.labels, pol.labels)),
        "middle polygons": mid.num_polygons, "reference polygons": fixes.reference["n_polygons"],
        "reference tips": fixes.reference["n_barrier_edge_tips"],
        "reference repaired": fixes.reference["n_polygons_to_repair"],
        "polylla polygons": pol.num_polygons, "fixed": f"{fixes.count} ({fixes.tips.size} missed tips)",
    }
    choices = {
        "points": n, "even i: differ": f"{int(differ[~odd].sum()):,} of {int((~odd).sum()):,}",
        "odd i: differ": f"{int(differ[odd].sum()):,} of {int(odd.sum()):,}",
        "cut edges middle": a.size // 2, "cut edges polylla": b.size // 2,
        "seconds middle": f"{t_mid:.2f}", "seconds polylla": f"{t_pol:.2f}",
    }
    return counts, choices


def markdown(rows: list[dict]) -> str:
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(f"{r[k]:,}" if isinstance(r[k], int) and not isinstance(r[k], bool) else str(r[k])
                                 for k in keys) + " |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", default="1e3,1e4,1e5,1e6", help="comma-separated point counts")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    rows = [row(int(float(s)), args.seed) for s in args.sizes.split(",")]
    print(markdown([r[0] for r in rows]))
    print()
    print(markdown([r[1] for r in rows]))


if __name__ == "__main__":
    main()
