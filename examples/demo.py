"""Demo (`make demo`): the polygon mesh of 1000 random points, the size of the paper's Figure 7.

Writes `demo-out/mesh.off` (the polygons), `demo-out/stats.json` (counts
and per-phase times) and `demo-out/figure7.png` (the mesh beside the Voronoi
diagram of the same points), and prints a short summary. `main` is a list of steps;
add yours after the mesh is built (it is returned).
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

import lepp

OUT = "demo-out"


def build(n: int, seed: int) -> lepp.PolygonMesh:
    """Uniform random points in the unit square, meshed with the paper's max-area repair."""
    points = np.random.default_rng(seed).random((n, 2))
    return lepp.mesh(points, repair="max-area")


def write_outputs(mesh: lepp.PolygonMesh, out: str, extra: dict) -> dict:
    os.makedirs(out, exist_ok=True)
    t0 = time.perf_counter()
    lepp.write_off(os.path.join(out, "mesh.off"), mesh)
    extra["seconds"]["write_off"] = time.perf_counter() - t0
    return lepp.write_stats_json(os.path.join(out, "stats.json"), mesh, extra)


def summary(stats: dict, out: str) -> str:
    s = stats["seconds"]
    phases = ", ".join(f"{k} {s[k] * 1e3:.0f} ms" for k in ("triangulate", "labels_regions", "repair", "boundary",
                                                            "write_off") if k in s)
    return "\n".join([
        f"{stats['vertices']} uniform random points in the unit square (seed {stats['seed']})",
        f"  triangles              {stats['triangles']}",
        f"  terminal-edge regions  {stats['terminal_edge_regions']}",
        f"  barrier-edge tips      {stats['barrier_edge_tips']}",
        f"  polygons               {stats['polygons']}  (repair: {stats['repair']})",
        f"  edges per polygon      {stats['mean_polygon_edges']:.2f} on average, {stats['max_polygon_edges']} at most",
        f"  time                   {s['mesh'] * 1e3:.0f} ms to mesh ({phases}; the first call includes "
        f"JAX compilation)",
        f"  wrote                  {os.path.join(out, 'mesh.off')}, {os.path.join(out, 'stats.json')}",
    ])


def main(n: int = 1000, seed: int = 0, out: str = OUT) -> lepp.PolygonMesh:
    t0 = time.perf_counter()
    mesh = build(n, seed)
    extra = {"seed": seed, "seconds": {"mesh": time.perf_counter() - t0}}
    stats = write_outputs(mesh, out, extra)
    print(summary(stats, out))
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from figure7 import figure7  # examples/figure7.py: the paper's Figure 7 for the same points

    fig = figure7(os.path.join(out, "figure7.png"), n, seed)
    print(f"  Figure 7               {fig['out']} (polygon mesh beside the Voronoi diagram)")
    return mesh


if __name__ == "__main__":
    main()
