"""Mesh file formats beyond OFF: polygon meshes out through meshio, and the `Polygons` read back.

- Reading (`lepp.io._readers`: `read_triangulation`, `read_polygons`,
  `load_mesh`, all through the one reader table of `read_input`) gives
  polygon meshes as `Polygons` (points and CSR polygons, plus the cell data
  found), which `plot_mesh` and `polygon_quality` accept.
- Writing: `write_mesh` writes a polygon mesh as polygon cells (VTU, VTK,
  PLY, OBJ through meshio; `.off` by lepp's own OFF writer), or as the
  triangles of its triangulation (also gmsh `.msh`, STL...: the formats of
  `lepp.io.mesh_format`), with per-polygon cell data: `polygon` (the polygon's index in the mesh),
  `region` (terminal-edge region), `tips_repaired`, `area`, the quality
  metrics of `polygon_quality` and, for a mesh of a `Domain`, `attribute`.

meshio stores cells in blocks of equal size, so the polygons are written
grouped by their number of vertices; the `polygon` cell data gives back the
mesh order (`read_polygons` restores it). Host only; meshio is imported lazily
(`pip install lepp[io]`).
"""

from __future__ import annotations

import contextlib
import io
import os

import numpy as np

from ..polygons import PolygonMesh, Polygons, meshio_cell_blocks, shoelace_areas  # Polygons: the one CSR polygon type
from ._atomic import _atomic_write
from ._outputs import mesh_format

__all__ = ["Polygons", "write_mesh", "polygon_cell_data"]


def _meshio():
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a test dependency
        raise ImportError("this format needs meshio: pip install 'lepp[io]' (or pip install meshio)") from None
    return meshio


def polygon_cell_data(mesh, quality=None, domain=None) -> dict:
    """Per-polygon data written with a mesh: `{name: (P,) array}`.

    `polygon` (int32 index), for a `PolygonMesh` also `region` (int32
    terminal-edge region) and `tips_repaired` (int32), then `area` (float64
    shoelace area relative to each polygon's first vertex, as
    `PolygonMesh.areas()`, whatever JAX's x64 mode) and every other metric
    of `quality` (a `PolygonQuality`; computed when None; booleans as int8),
    and `attribute` (float64) when `domain` (the `Domain` the mesh was made
    from) is given.
    """
    from ..studies import METRICS, polygon_quality

    P = int(np.asarray(mesh.offsets).shape[0] - 1)
    data = {"polygon": np.arange(P, dtype=np.int32)}
    if isinstance(mesh, PolygonMesh):
        data.update(mesh.polygon_data())  # region, tips_repaired
    if domain is not None:
        data["attribute"] = domain.polygon_attributes(mesh)
    q = polygon_quality(mesh) if quality is None else quality
    for k in METRICS:
        v = np.asarray(getattr(q, k))
        data[k] = v.astype(np.int8) if v.dtype == bool else v
    data["area"] = shoelace_areas(mesh.points, mesh.offsets, mesh.vertices)
    return data


def write_mesh(path, mesh, *, quality=None, domain=None, cell_data=None, cells: str = "polygon",
               file_format: str | None = None) -> None:
    """Write a polygon mesh with per-polygon cell data.

    **Arguments:**

    - `path`: output file. Without `file_format` the format follows the
      extension (`lepp.io.mesh_format`: `.off`, `.vtu`, `.vtk`, `.ply`,
      `.obj`; with `cells="triangle"` also `.msh` (gmsh), `.stl`...; others are
      a `ValueError`) and the file is replaced atomically (`stage_file`).
      With `file_format` (a meshio format name, or `"off"`) the file is
      written straight to `path`, for callers that stage it themselves. An
      `.off` of polygons is written by lepp's own OFF writer (no cell data).
    - `mesh`: a `PolygonMesh` (or `Polygons`, or any object with `points`,
      `offsets`, `vertices`).
    - `quality`: a `PolygonQuality` to write (computed when None); `domain`:
      the `Domain` the mesh was made from (adds `attribute`); `cell_data`:
      more `{name: (P,) array}` entries.
    - `cells`: `"polygon"` (default: one polygon cell per polygon, grouped by
      size) or `"triangle"` (the triangulation's triangles, each with its
      polygon's data; for formats without polygon cells; needs a `PolygonMesh`).

    Points are written with z = 0; meshio's messages are dropped. Raises
    `ValueError` for unknown formats or cell kinds. Host only.
    """
    path = os.fspath(path)
    if cells not in ("polygon", "triangle"):
        raise ValueError(f"cells must be 'polygon' or 'triangle', got {cells!r}")
    fmt = file_format or mesh_format(path, cells)
    if fmt == "off" and cells == "polygon":
        from ._text import off_file_chunks

        if file_format is None:
            _atomic_write(path, off_file_chunks(mesh))
        else:
            _write_now(path, off_file_chunks(mesh))
        return
    meshio = _meshio()
    data = polygon_cell_data(mesh, quality, domain)
    P = int(np.asarray(mesh.offsets).shape[0] - 1)
    for k, v in (cell_data or {}).items():
        v = np.asarray(v)
        if v.shape[:1] != (P,):
            raise ValueError(f"cell_data[{k!r}] must have {P} rows, got shape {v.shape}")
        data[k] = v
    pts = np.asarray(mesh.points, dtype=np.float64)
    pts3 = np.column_stack([pts, np.zeros(pts.shape[0])])
    if cells == "triangle":
        tri = getattr(mesh, "triangulation", None)
        if tri is None:
            raise ValueError("cells='triangle' needs a PolygonMesh (with its triangulation)")
        valid = np.asarray(tri.valid)
        pot = np.asarray(mesh.polygon_of_triangle)[valid]
        blocks = [meshio.CellBlock("triangle", np.asarray(tri.triangles)[valid].astype(np.int64))]
        cd = {k: [v[pot]] for k, v in data.items()}
        cd["polygon"] = [pot.astype(np.int32)]
        pts3 = np.column_stack([np.asarray(tri.points, dtype=np.float64), np.zeros(tri.num_points)])
    else:
        cells, parts = meshio_cell_blocks(mesh.offsets, mesh.vertices)
        blocks = [meshio.CellBlock("polygon", c) for c in cells]
        cd = {name: [v[sel] for sel in parts] for name, v in data.items()}
    out = meshio.Mesh(pts3, blocks, cell_data=cd)

    def write(p):  # meshio's notes (a format keeping one cell data array, PLY's 32-bit indices) are dropped
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            out.write(p, file_format=fmt)

    try:
        if file_format is None:  # the staged file's path has no extension: the format is given
            _atomic_write(path, write)
        else:
            write(path)
    except (meshio.ReadError, meshio.WriteError, KeyError) as e:  # ReadError: unknown format name
        raise ValueError(f"meshio cannot write {path}: {e}") from None


def _write_now(path: str, chunks) -> None:
    with open(path, "wb") as f:
        f.writelines(chunks)
