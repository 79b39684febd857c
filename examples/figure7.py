"""The paper's Figure 7: the polygon mesh of 1000 random points beside their Voronoi diagram.

    python examples/figure7.py [OUT.png] [--n 1000] [--seed 0]

Panel (a): the polygon mesh, neighbouring polygons in different colours, with
the barrier edges (orange), the edges the repair turned into borders (red)
and the barrier-edge tips (red dots). Panel (b): the Voronoi diagram of the
same points clipped to their convex hull (the domain of the mesh). Panel (c):
a close-up of the polygon with the most tips, triangulation edges drawn thin.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import lepp

#: Light, clearly distinct face colours (ColorBrewer "Paired", light members, and two more);
#: neighbour colourings of planar meshes use about six of them.
PALETTE = ("#a6cee3", "#b2df8a", "#fb9a99", "#fdbf6f", "#cab2d6", "#ffff99", "#d9d9d9", "#8dd3c7")


def face_colours(num_polygons: int, pairs, seed: int = 0) -> np.ndarray:
    """`(P, 3)` RGB face colours, different across every pair in `pairs` (`lepp.studies.neighbour_colouring`)."""
    import matplotlib.colors

    pal = np.array([matplotlib.colors.to_rgb(c) for c in PALETTE])
    col = lepp.studies.neighbour_colouring(num_polygons, pairs, seed=seed)
    if col.max(initial=0) >= len(pal):  # never seen on Delaunay meshes; stay correct anyway
        extra = matplotlib.colormaps["tab20"](np.linspace(0, 1, int(col.max()) + 1 - len(pal)))[:, :3]
        pal = np.concatenate([pal, extra])
    return pal[col]


def _zoom_window(mesh, points, size: float = 0.22):
    """Square window `(x0, x1, y0, y1)` around the interior terminal-edge region with the most tips."""
    tri = mesh.triangulation
    tris = np.asarray(tri.triangles)
    twins = np.asarray(tri.twins)
    region = np.asarray(mesh.region_of_triangle)
    on_boundary = np.zeros(mesh.num_regions, dtype=bool)
    on_boundary[region[(twins.reshape(-1, 3) >= twins.size).any(axis=1)]] = True
    tri_of_vertex = np.zeros(points.shape[0], dtype=np.int64)
    tri_of_vertex[tris.ravel()] = np.repeat(np.arange(tris.shape[0]), 3)
    tips = np.asarray(mesh.tips, dtype=np.int64)
    count = np.bincount(region[tri_of_vertex[tips]], minlength=mesh.num_regions)
    count[on_boundary] = 0
    if count.max(initial=0) == 0:
        c = points.mean(axis=0)
    else:
        xy = points[tris[region == count.argmax()].ravel()]
        c = 0.5 * (xy.min(axis=0) + xy.max(axis=0))
        size = max(size, 1.3 * float(np.ptp(xy, axis=0).max()))
    lo = np.clip(c - size / 2, points.min(axis=0), points.max(axis=0) - size)
    return lo[0], lo[0] + size, lo[1], lo[1] + size


def _save_png(fig, out: str, dpi: int) -> None:
    """Save with an adaptive 256-colour palette (flat colours: about 4x smaller files)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - matplotlib depends on Pillow
        with open(out, "wb") as f:
            f.write(buf.getvalue())
        return
    buf.seek(0)
    Image.open(buf).convert("RGB").quantize(colors=256).save(out, optimize=True)


def figure7(out: str = "figure7.png", n: int = 1000, seed: int = 0, repair: str = "max-area",
            domain: str = "hull", dpi: int = 100) -> dict:
    """Draw Figure 7 to `out` (PNG) and return the counts shown in the titles."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    points = lepp.studies.random_points(n, seed)
    mesh = lepp.mesh(points, repair=repair)
    cells = lepp.voronoi_cells(points, domain)
    mesh_rgb = face_colours(mesh.num_polygons, lepp.studies.polygon_adjacency(mesh.offsets, mesh.vertices), seed)
    cell_rgb = face_colours(cells.num_cells, cells.ridges, seed)
    convex = lepp.studies.polygon_convexity(mesh.points, mesh.offsets, mesh.vertices)

    fig, axes = plt.subplots(1, 3, figsize=(19.5, 7.4), layout="constrained")
    a, b, c = axes
    lepp.plot_mesh(mesh, a, color=mesh_rgb, show_frontier=True, show_repairs=True, show_tips=True)
    a.set_title(f"(a) polygon mesh of {n} random points: {mesh.num_polygons} polygons\n"
                f"{mesh.num_regions} terminal-edge regions, {mesh.num_tips} barrier-edge tips repaired, "
                f"{int(convex.sum())} convex", fontsize=11)
    lepp.plot_mesh(cells, b, color=cell_rgb)
    b.scatter(points[:, 0], points[:, 1], s=3.0, c="k", linewidths=0, zorder=5)
    b.set_title(f"(b) Voronoi diagram of the same points, clipped to their hull\n"
                f"{cells.num_cells} cells, {cells.sizes.mean():.2f} edges per cell "
                f"({cells.num_cells / mesh.num_polygons:.2f} cells per polygon)", fontsize=11)
    lepp.plot_mesh(mesh, c, color=mesh_rgb, show_triangulation=True, show_frontier=True,
                   show_repairs=True, show_tips=True, linewidth=1.0)
    x0, x1, y0, y1 = _zoom_window(mesh, points)
    c.set_xlim(x0, x1)
    c.set_ylim(y0, y1)
    c.set_title("(c) close-up (dashed box in (a)): the interior region with the most tips,\n"
                "split along the red edges; triangle edges grey", fontsize=11)
    a.add_patch(matplotlib.patches.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="k", lw=1.2,
                                             ls="--", zorder=7))
    legend = [
        Line2D([], [], color="#2166ac", lw=1.6, label="frontier edge (region border)"),
        Line2D([], [], color="#f08c00", lw=2.4, label="barrier edge"),
        Line2D([], [], color="#d7301f", lw=2.2, label="edge added by the repair"),
        Line2D([], [], color="#d7301f", marker="o", ls="", mec="white", label="barrier-edge tip"),
        Line2D([], [], color="#8c8c8c", lw=0.8, label="other triangle edge (c)"),
    ]
    fig.legend(handles=legend, loc="outside lower center", ncol=5, frameon=False, fontsize=10.5)
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    _save_png(fig, out, dpi)
    plt.close(fig)
    return {"points": n, "polygons": mesh.num_polygons, "regions": mesh.num_regions, "tips": mesh.num_tips,
            "voronoi_cells": cells.num_cells, "out": out}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="figure7.png", help="PNG to write (default figure7.png)")
    ap.add_argument("--n", type=int, default=1000, help="number of random points (default 1000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repair", default="max-area", choices=["max-area", "middle"])
    args = ap.parse_args(argv)
    info = figure7(args.out, args.n, args.seed, args.repair)
    print(f"Figure 7: {info['polygons']} polygons vs {info['voronoi_cells']} Voronoi cells -> {info['out']}")


if __name__ == "__main__":
    main()
