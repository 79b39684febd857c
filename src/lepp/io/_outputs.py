"""Output files checked before any work: formats, folders, and never an input or another output.

`check_outputs` is what every `lepp` subcommand that writes calls first; a
failed check is one line naming the option and the file. `mesh_format` and
`image_format` give the format a mesh or image output is written in.

Polygon meshes are written by lepp's OFF writer or by meshio. Which meshio
formats hold lepp's polygons was found by writing and reading back a mesh
of every format meshio 5.3 writes (`tests/cli/test_outputs.py` checks the
table against meshio): some refuse polygon cells (`.msh`: "Illegal ANSYS cell
type"), some drop them silently (`.stl`: an empty file; `.mesh`, `.wkt`),
some write files meshio cannot read back (`.meshb`, `.su2`, `.ugrid`,
`.vol.gz`), some need packages lepp does not install (`.xdmf`, `.med`,
`.e`: h5py, netCDF4). The formats of `_TRIANGLES` hold the triangles of the
triangulation (`write_mesh(cells="triangle")`, `lepp mesh --cells triangle`),
each with its polygon's data where the format keeps cell data.
"""

from __future__ import annotations

import os
from typing import Iterable, Mapping

__all__ = ["check_outputs", "mesh_format", "image_format", "MESH_OUTPUTS"]

# extension -> meshio format, for the formats that hold polygon cells and read back whole
_POLYGONS = {".off": "off", ".vtu": "vtu", ".vtk": "vtk", ".ply": "ply", ".obj": "obj"}
# ... and those that hold triangles only (polygons: refused or dropped by meshio)
_TRIANGLES = {".msh": "gmsh", ".stl": "stl", ".mesh": "medit", ".inp": "abaqus", ".avs": "avsucd",
              ".mdpa": "mdpa", ".bdf": "nastran", ".fem": "nastran", ".nas": "nastran", ".vol": "netgen",
              ".post": "permas", ".dato": "permas", ".dat": "tecplot", ".tec": "tecplot", ".wkt": "wkt"}
_NAMES = {"gmsh": "gmsh .msh", "stl": "STL", "medit": "Medit .mesh", "abaqus": "Abaqus .inp",
          "avsucd": "AVS-UCD", "mdpa": "Kratos .mdpa", "nastran": "Nastran", "netgen": "Netgen .vol",
          "permas": "PERMAS", "tecplot": "Tecplot", "wkt": "WKT"}
MESH_OUTPUTS = {"polygon": tuple(_POLYGONS), "triangle": tuple(_POLYGONS) + tuple(_TRIANGLES)}
"""The mesh output extensions for each kind of cells (`mesh_format`)."""

_KINDS = ("mesh", "image", "text")


def _extension(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[1].lower()


def _where(option: str | None, path: str) -> str:
    return f"{option} {path}" if option else path


def mesh_format(path, cells: str = "polygon", option: str | None = None) -> str:
    """The meshio format name a mesh output `path` is written in (`"off"` for `.off`).

    `cells`: `"polygon"` (one cell per polygon) or `"triangle"` (the
    triangles of the triangulation, `write_mesh(cells="triangle")`). An
    `.off` of polygons is written by lepp's own writer, every other file by
    meshio with this format (`MESH_OUTPUTS` lists the extensions).

    Raises `ValueError` (one line starting with `option path`) for an
    extension lepp does not write, or a format that cannot hold `cells`.
    """
    path = os.fspath(path)
    if cells not in MESH_OUTPUTS:
        raise ValueError(f"cells must be 'polygon' or 'triangle', got {cells!r}")
    ext = _extension(path)
    fmt = _POLYGONS.get(ext) or _TRIANGLES.get(ext)
    if fmt is None:
        what = f"'{ext}' meshes" if ext else "meshes to a file without an extension"
        switch = "--cells triangle" if option else "cells='triangle'"
        also = f"; with {switch} also {' '.join(_TRIANGLES)}" if cells == "polygon" else f" {' '.join(_TRIANGLES)}"
        raise ValueError(f"{_where(option, path)}: lepp does not write {what}; use .vtu (ParaView), or "
                         f"{' '.join(e for e in _POLYGONS if e != '.vtu')}{also}")
    if cells == "polygon" and ext in _TRIANGLES:
        switch = "--cells triangle" if option else "cells='triangle'"
        raise ValueError(f"{_where(option, path)}: {_NAMES[fmt]} files cannot hold polygons; use .vtu, or "
                         f"{switch} to write the triangles, each with its polygon's data")
    return fmt


def image_format(path, option: str | None = None) -> str:
    """The matplotlib format of an image output `path` (`"png"`, `"pdf"`, `"svg"`...), from its extension.

    Raises `ValueError` (one line) for an extension matplotlib does not write,
    or `ImportError`'s message as a `ValueError` when matplotlib is missing.
    """
    path = os.fspath(path)
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        raise ValueError(f"{_where(option, path)}: drawing needs matplotlib: pip install 'lepp[plot]'") from None
    formats = FigureCanvasBase.get_supported_filetypes()
    ext = _extension(path)
    if ext[1:] not in formats:
        what = f"unknown image format '{ext}'" if ext else "no extension"
        raise ValueError(f"{_where(option, path)}: {what}; use .png (or {' '.join('.' + f for f in formats if f != 'png')})")
    return ext[1:]


def _same_file(a: str, b: str) -> bool:
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)  # hard links
    except OSError:
        return False


def check_outputs(outputs: Mapping[str, object], inputs: Iterable = (), *,
                  formats: Mapping[str, str] | None = None, cells: str = "polygon") -> None:
    """Check output files before any work; raise a one-line `ValueError` for the first problem.

    **Arguments:**

    - `outputs`: `{option: path}` in the order they are written (`{"-o":
      "mesh.vtu", "--stats": "s.json"}`); `None` paths are skipped.
    - `inputs`: the files the command reads (all of them: a `.node` with its
      `.ele`...).
    - `formats`: `{option: "mesh" | "image" | "text"}` (default `"text"`:
      any name): a mesh must have an extension `mesh_format` accepts with
      `cells`, an image one `image_format` accepts.
    - `cells`: `"polygon"` or `"triangle"`, for the mesh outputs.

    Every output must: have a known format; not be a folder, nor exist as
    anything but a regular file (a device, a FIFO); have an existing,
    writable folder (that of the file a symbolic link points to); and be
    neither an input nor another output (paths compared with symbolic links
    resolved, and `os.path.samefile` where both exist, so hard links count).
    Host only; nothing is written.
    """
    formats = dict(formats or {})
    unknown = sorted(set(formats.values()) - set(_KINDS))
    if unknown:
        raise ValueError(f"formats must be one of {_KINDS}, got {unknown}")
    todo = [(opt, os.fspath(p)) for opt, p in outputs.items() if p is not None]
    inputs = [os.fspath(p) for p in inputs if p is not None]
    for i, (opt, path) in enumerate(todo):
        kind = formats.get(opt, "text")
        if kind == "mesh":
            mesh_format(path, cells, opt)
        elif kind == "image":
            image_format(path, opt)
        target = os.path.realpath(path)
        if os.path.isdir(target):
            raise ValueError(f"{opt} {path}: is a folder")
        if os.path.exists(target) and not os.path.isfile(target):
            raise ValueError(f"{opt} {path}: not a regular file (lepp replaces its outputs, it does not write "
                             "into devices or pipes)")
        folder = os.path.dirname(target)
        if not os.path.isdir(folder):
            raise ValueError(f"{opt} {path}: folder {folder} does not exist")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise ValueError(f"{opt} {path}: folder {folder} is not writable")
        for inp in inputs:
            if _same_file(path, inp):
                raise ValueError(f"{opt} {path}: is the input {inp}; lepp never overwrites its input")
        for other_opt, other in todo[:i]:
            if _same_file(path, other):
                raise ValueError(f"{opt} {path}: same file as {other_opt} {other}")
