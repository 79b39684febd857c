"""Shared pieces of `lepp quality` and `lepp plot`, and the domain options and meshio outputs of `lepp mesh`.

- `add_mesh_input_arguments`: `MESH` (a polygon file, or an input lepp meshes:
  `.poly`, points, Triangle files), `--repair` and the domain options
  `--min-angle`, `--max-area`, `--conforming`, `--convex-hull`, `--switches`
  (Triangle switches for `.poly` input).
- `load_mesh_input`: the mesh and its `Domain` (or None), via `lepp.io.load_mesh`
  (a triangle mesh is meshed first, a polygon mesh read as is).
- `add_domain_arguments`, `input_domain_options`: the domain options of
  `lepp mesh` (`lepp.cli._main.load_input`) and of `MESH`, refused unless the
  input is a `.poly`.
"""

from __future__ import annotations

import argparse

from ..polygons import REPAIR_NAMES
from ._errors import CLIError


def add_domain_arguments(p: argparse.ArgumentParser) -> None:
    """Triangle options for `.poly` input (`lepp.triangulate_pslg`)."""
    g = p.add_argument_group("domains (.poly input, triangulated by Triangle)")
    g.add_argument("--min-angle", type=float, metavar="DEG", help="minimum angle in degrees (Triangle's q)")
    g.add_argument("--max-area", type=float, metavar="A", help="maximum triangle area (Triangle's a)")
    g.add_argument("--conforming", action="store_true", help="conforming Delaunay (Triangle's pD) instead of constrained")
    g.add_argument("--convex-hull", action="store_true", help="triangulate the convex hull too (Triangle's c)")
    g.add_argument("--switches", default="", metavar="S", help="more Triangle switches, e.g. Y or S100")


def domain_options(args: argparse.Namespace) -> dict:
    """The `triangulate_pslg` keyword arguments given on the command line (only those set)."""
    opts = {
        "min_angle": args.min_angle,
        "max_area": args.max_area,
        "conforming": args.conforming or None,
        "convex_hull": args.convex_hull or None,
        "switches": args.switches or None,
    }
    return {k: v for k, v in opts.items() if v is not None}


def add_mesh_input_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mesh", metavar="MESH",
                   help="a polygon mesh (.off, .vtu, .vtk, any meshio format with polygon cells) or an input "
                        "meshed here first: a triangle mesh (.off of triangles, gmsh .msh, meshio triangle cells, "
                        "Triangle .node/.ele), a .poly domain or points (.npy, .npz, .csv/.txt/.xyz, .node)")
    p.add_argument("--repair", choices=REPAIR_NAMES, default="max-area",
                   help="barrier-edge repair when MESH is meshed here (default max-area)")
    add_domain_arguments(p)


def input_domain_options(args: argparse.Namespace, path: str | None) -> dict:
    """The domain options set on the command line (`domain_options`); `CLIError` if any is set but `path` is no `.poly`."""
    opts = domain_options(args) if hasattr(args, "min_angle") else {}
    if opts and not (path or "").lower().endswith(".poly"):
        raise CLIError(f"{path or '--random'}: --min-angle, --max-area, --conforming, --convex-hull and "
                       "--switches apply to .poly input only")
    return opts


def load_mesh_input(args: argparse.Namespace):
    """`(mesh, domain)` for `MESH`, via `lepp.io.load_mesh`: a `Polygons` read from a polygon file, else
    a `PolygonMesh` made here (a triangle mesh, a `.poly` domain or points are meshed first, with `--repair`),
    and a `Domain` or None."""
    from ..io import load_mesh

    return load_mesh(args.mesh, repair=args.repair, **input_domain_options(args, args.mesh))
