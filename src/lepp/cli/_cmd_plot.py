"""`lepp plot`: draw a polygon mesh to a PNG (or any format matplotlib writes).

    lepp plot MESH -o mesh.png [--color none|neighbours|METRIC] [--triangulation]
              [--frontier] [--repairs] [--tips] [--vertices] [--dpi D] [--size INCHES]
              [--repair ...] [--min-angle DEG --max-area A ... for .poly input]

`MESH` is a polygon mesh file, drawn as it is, or any input lepp meshes
first (a triangle mesh: `.off` of triangles, gmsh `.msh`, meshio triangle
cells, Triangle files; a `.poly` domain; points). The triangulation layers
(`--triangulation`, `--frontier`, `--repairs`, `--tips`) need such an input:
a polygon file does not store them.
"""

from __future__ import annotations

import argparse
import os

from ._cmd_quality import figure_png
from ._domain import add_mesh_input_arguments, load_mesh_input
from ._main import UI, CLIError, command, input_files, stage_outputs


def _arguments(p: argparse.ArgumentParser) -> None:
    from ..studies import METRICS

    add_mesh_input_arguments(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT.png", help="image file (png, pdf, svg...)")
    p.add_argument("--color", choices=("none", "neighbours") + METRICS, default="neighbours",
                   help="face colours: none, neighbours (default: neighbouring polygons differ) or a quality metric")
    p.add_argument("--triangulation", action="store_true", help="draw the triangle edges inside the polygons")
    p.add_argument("--frontier", action="store_true", help="draw region frontier edges (barrier edges highlighted)")
    p.add_argument("--repairs", action="store_true", help="draw the edges the repair cut")
    p.add_argument("--tips", action="store_true", help="mark the barrier-edge tips")
    p.add_argument("--vertices", action="store_true", help="mark the vertices")
    p.add_argument("--dpi", type=int, default=150, help="resolution (default 150)")
    p.add_argument("--size", type=float, default=8.0, metavar="INCHES", help="figure size (default 8)")
    p.add_argument("--title", help="figure title (default: file name and counts)")


@command("plot", help="draw a polygon mesh (optionally its triangulation, frontier edges, repairs, tips)",
         arguments=_arguments)
def plot(args: argparse.Namespace, ui: UI) -> int:
    from ..io import check_outputs, image_format

    check_outputs({"-o": args.output}, input_files(args.mesh), formats={"-o": "image"})
    layers = args.triangulation or args.frontier or args.repairs or args.tips
    from ..studies import METRICS, plot_mesh

    with ui.phase(f"reading {os.path.basename(args.mesh)}"):
        m, _ = load_mesh_input(args)
    if layers and getattr(m, "triangulation", None) is None:
        raise CLIError(f"{args.mesh}: --triangulation, --frontier, --repairs and --tips need an input lepp "
                       "meshes itself (a triangle mesh, .poly, points), not a polygon file")
    color = None if args.color == "none" else args.color
    colorbar = False
    if color in METRICS:
        from ..studies import polygon_quality

        with ui.phase("quality"):
            color = getattr(polygon_quality(m), args.color).astype(float)
        colorbar = args.color
    title = args.title
    if title is None:
        title = f"{os.path.basename(args.mesh)}: {m.num_polygons} polygons"
        if getattr(m, "tips", None) is not None:
            title += f", {m.num_tips} barrier-edge tips"
    fmt = image_format(args.output)
    with ui.phase("plotting"), stage_outputs() as stage:
        stage(args.output, figure_png(lambda ax: plot_mesh(
            m, ax, color=color, colorbar=colorbar, show_triangulation=args.triangulation,
            show_frontier=args.frontier, show_repairs=args.repairs, show_tips=args.tips,
            show_vertices=args.vertices, title=title), args.dpi, args.size, fmt, points=m.points))
    if not ui.quiet:
        print(f"{m.num_polygons} polygons: {args.output}")
    return 0
