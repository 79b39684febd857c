"""`lepp quality`: per-polygon quality of a mesh, summarised.

    lepp quality MESH [--hist] [--bins N] [--json SUMMARY.json]
                      [--plot OUT.png --metric NAME] [--dpi D]
                      [--repair ...] [--min-angle DEG --max-area A ... for .poly input]

`MESH` is a polygon mesh file, or any input lepp meshes first (a triangle
mesh, a `.poly` domain, points: `lepp.io.load_mesh`); a triangle mesh is
meshed into terminal-edge polygons, not scored triangle by triangle.
Prints min / mean / max of every metric of `lepp.polygon_quality` (with
`--hist`, a text histogram of each); `--plot` writes a PNG of the mesh
coloured by `--metric` (default `kernel_ratio`).
"""

from __future__ import annotations

import argparse
import io
import json
import os

from ._domain import add_mesh_input_arguments, load_mesh_input
from ._main import UI, CLIError, command, input_files, stage_outputs


def _arguments(p: argparse.ArgumentParser) -> None:
    from ..studies import METRICS

    add_mesh_input_arguments(p)
    p.add_argument("--hist", action="store_true", help="also print a text histogram of every metric")
    p.add_argument("--bins", type=int, default=10, metavar="N", help="histogram bins (default 10)")
    p.add_argument("--json", metavar="SUMMARY.json", help="write the min / mean / max summary as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="write a PNG of the mesh coloured by --metric")
    p.add_argument("--metric", choices=METRICS, default="kernel_ratio", help="metric for --plot (default kernel_ratio)")
    p.add_argument("--dpi", type=int, default=150, help="resolution of --plot (default 150)")


def figure_png(draw, dpi: int, size: float = 8.0, fmt: str = "png", points=None) -> bytes:
    """Image bytes (`fmt`: png, pdf, svg...) of a figure drawn by `draw(ax)`; no display needed.

    The longer side is `size` inches; with `points` `(V, 2)` the figure takes
    the aspect ratio of their bounding box (a little wider for a colour bar).
    """
    import numpy as np
    from matplotlib.figure import Figure

    w = h = size
    if points is not None and len(points):
        ext = np.ptp(np.asarray(points, dtype=float), axis=0)
        aspect = float(np.clip(ext[1] / ext[0], 0.25, 4.0)) if ext[0] > 0 else 1.0
        w, h = (size, max(size * aspect, 3.0)) if aspect <= 1 else (max(size / aspect, 3.0), size)
        w *= 1.15
    fig = Figure(figsize=(w, h))
    ax = fig.add_subplot()
    draw(ax)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    return buf.getvalue()


@command("quality", help="per-polygon quality metrics of a mesh: summary, histograms, coloured plot",
         arguments=_arguments)
def quality(args: argparse.Namespace, ui: UI) -> int:
    if args.bins < 1:
        raise CLIError(f"--bins must be positive, got {args.bins}")
    from ..io import check_outputs, image_format

    check_outputs({"--json": args.json, "--plot": args.plot}, input_files(args.mesh), formats={"--plot": "image"})
    from ..studies import plot_mesh
    from ..studies import polygon_quality

    with ui.phase(f"reading {os.path.basename(args.mesh)}"):
        m, _ = load_mesh_input(args)
    with ui.phase("quality"):
        q = polygon_quality(m)
    with stage_outputs() as stage:
        if args.json:
            stage(args.json, (json.dumps({"polygons": len(q), **q.summary()}, indent=2) + "\n").encode())
        if args.plot:
            with ui.phase("plotting"):
                values = getattr(q, args.metric).astype(float)
                stage(args.plot, figure_png(lambda ax: plot_mesh(
                    m, ax, color=values, colorbar=args.metric,
                    title=f"{os.path.basename(args.mesh)}: {len(q)} polygons, {args.metric}"), args.dpi,
                    fmt=image_format(args.plot), points=m.points))
    if not ui.quiet:
        print(q.report(hist=args.hist, bins=args.bins))
    return 0
