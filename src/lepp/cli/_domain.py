"""Shared pieces of `lepp quality` and `lepp plot`, and the `.poly` input and meshio outputs of `lepp mesh`.

- `add_mesh_input_arguments`: `MESH` (a polygon file, or an input lepp meshes:
  `.poly`, points, Triangle files), `--repair` and the domain options
  `--min-angle`, `--max-area`, `--conforming`, `--convex-hull`, `--switches`
  (Triangle switches for `.poly` input).
- `load_mesh_input`: the mesh and its `Domain` (or None), via `lepp.load_mesh`.
- `mesh_file_bytes`: a mesh file written by `lepp.write_mesh` (any meshio
  format, by extension) as bytes, for `stage_outputs`.
- `wants_domain`, `load_domain`: the hooks `lepp mesh` (`lepp.cli._main`) calls
  for `.poly` input; `add_domain_arguments` adds its options.
"""

from __future__ import annotations

import argparse
import os
import tempfile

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
                   help="a polygon mesh (.off, .vtu, .vtk, any meshio format) or an input to mesh: "
                        ".poly domain, points (.npy, text 'x y' lines, .node) or Triangle .node/.ele files")
    p.add_argument("--repair", choices=REPAIR_NAMES, default="max-area",
                   help="barrier-edge repair when MESH is meshed here (default max-area)")
    add_domain_arguments(p)


def load_mesh_input(args: argparse.Namespace):
    """`(mesh, domain)` for `MESH`: a `PolygonMesh` (meshed here) or `Polygons` (read), and a `Domain` or None."""
    from ..io import load_mesh

    opts = domain_options(args)
    if opts and not args.mesh.lower().endswith(".poly"):
        raise CLIError(f"{args.mesh}: --min-angle, --max-area, --conforming, --convex-hull and --switches "
                       "apply to .poly input only")
    if not os.path.exists(args.mesh):
        raise CLIError(f"cannot read {args.mesh}: No such file or directory")
    return load_mesh(args.mesh, repair=args.repair, **opts)


def mesh_file_bytes(path: str, mesh, **write_options) -> bytes:
    """The bytes `lepp.write_mesh(path, mesh, **write_options)` writes (format from `path`'s extension)."""
    from ..io import write_mesh

    with tempfile.TemporaryDirectory() as folder:
        tmp = os.path.join(folder, os.path.basename(path))
        write_mesh(tmp, mesh, **write_options)
        with open(tmp, "rb") as f:
            return f.read()


def wants_domain(args: argparse.Namespace) -> bool:
    """Whether `lepp mesh` must go through `load_domain`: a `.poly` INPUT or a domain option given."""
    if not hasattr(args, "min_angle"):
        return False
    path = getattr(args, "input", None) or ""
    return path.lower().endswith(".poly") or bool(domain_options(args))


def load_domain(args: argparse.Namespace):
    """`lepp mesh` input from a `.poly` file: `(Triangulation, source dict)`; the `Domain` is kept in `args.domain`.

    The triangulation has the PSLG's segments (and attribute interfaces)
    constrained, so no polygon crosses them.
    """
    from ..io import triangulate_pslg

    path = args.input
    if not (path or "").lower().endswith(".poly"):
        raise CLIError(f"{path or '--random'}: --min-angle, --max-area, --conforming, --convex-hull and "
                       "--switches apply to .poly input only")
    if not os.path.exists(path):
        raise CLIError(f"cannot read {path}: No such file or directory")
    d = triangulate_pslg(path, **domain_options(args))
    args.domain = d
    return d.triangulation, {"input": path, "triangulation": f"Triangle -{d.switches}"}
