"""Mesh file formats beyond OFF: triangulations in, polygon meshes out through meshio.

- Reading triangulations: `read_triangulation` takes an OFF triangle mesh,
  Triangle's `.node`/`.ele`/`.neigh` files or anything meshio reads that holds
  triangle cells.
- Reading polygon meshes: `read_polygons` takes an OFF polygon file or a
  meshio file with polygon (or triangle/quad) cells, and gives `Polygons`
  (points and CSR polygons, plus the cell data found), which `plot_mesh` and
  `polygon_quality` accept.
- Writing: `write_mesh` writes a polygon mesh as polygon cells (VTU, VTK and
  anything else meshio writes; `.off` goes to `lepp.io._text.write_off`) with
  per-polygon cell data: `polygon` (the polygon's index in the mesh),
  `region` (terminal-edge region), `tips_repaired`, `area`, the quality
  metrics of `polygon_quality` and, for a mesh of a `Domain`, `attribute`.

meshio stores cells in blocks of equal size, so the polygons are written
grouped by their number of vertices; the `polygon` cell data gives back the
mesh order (`read_polygons` restores it). Host only; meshio is imported lazily
(`pip install lepp[io]`).
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np

from ..polygons import CSRPolygons, shoelace_areas

__all__ = ["Polygons", "read_triangulation", "read_polygons", "write_mesh", "polygon_cell_data", "load_mesh"]


@dataclasses.dataclass(frozen=True)
class Polygons(CSRPolygons):
    """A polygon mesh read from a file (NumPy arrays, host).

    - `points`: `(V, 2)` float64.
    - `offsets`: `(P + 1,)` int64, `vertices`: `(N,)` int32: CSR polygons as in
      `PolygonMesh` (counter-clockwise when written by lepp).
    - `cell_data`: `{name: (P,) array}` read with the polygons (may be empty).
    """

    points: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    cell_data: dict = dataclasses.field(default_factory=dict)


def _meshio():
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a test dependency
        raise ImportError("this format needs meshio: pip install 'lepp[io]' (or pip install meshio)") from None
    return meshio


def _planar(points: np.ndarray, path: str) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"{path}: points must be 2-D or 3-D, got shape {pts.shape}")
    if pts.shape[1] == 3:
        if np.any(pts[:, 2] != 0):
            raise ValueError(f"{path}: points have non-zero z; lepp meshes planar domains only")
        pts = pts[:, :2]
    return np.ascontiguousarray(pts)


def read_triangulation(path, ele=None, neigh=None):
    """Read a triangulation: returns a `lepp.Triangulation`.

    By extension: `.off` (an OFF file whose faces are all triangles, z = 0),
    `.node` / `.ele` (Triangle's files; the `.ele` and `.neigh` beside the
    `.node` are used unless `ele` / `neigh` are given), anything else through
    meshio (its triangle cells; other cells are an error). Raises
    `ValueError` for malformed or non-triangle input. Host only.
    """
    from ..triangulation import Triangulation

    path = os.fspath(path)
    low = path.lower()
    if low.endswith(".off"):
        from ._text import read_off

        pts, off, verts = read_off(path)
        sizes = np.diff(off)
        if (sizes != 3).any():
            i = int(np.flatnonzero(sizes != 3)[0])
            raise ValueError(
                f"{path}: face {i} has {sizes[i]} vertices; an OFF triangulation needs triangles only "
                "(read polygon meshes with read_polygons)"
            )
        return Triangulation.from_arrays(pts, verts.reshape(-1, 3))
    if low.endswith(".node") or low.endswith(".ele"):
        base = path[: -len(".node")] if low.endswith(".node") else path[: -len(".ele")]
        if ele is None and low.endswith(".ele"):
            ele = path
        return Triangulation.from_triangle_files(base + ".node", ele, neigh)
    meshio = _meshio()
    try:
        m = meshio.read(path)
    except Exception as e:  # meshio raises its own ReadError and assorted others
        raise ValueError(f"cannot read {path} with meshio: {e}") from None
    other = sorted({c.type for c in m.cells if c.type not in ("triangle", "vertex", "line")})
    if other:
        raise ValueError(f"{path}: holds {other} cells; a triangulation needs triangle cells only")
    tris = [c.data for c in m.cells if c.type == "triangle"]
    if not tris:
        raise ValueError(f"{path}: no triangle cells")
    return Triangulation.from_arrays(_planar(m.points, path), np.concatenate(tris))


def read_polygons(path) -> Polygons:
    """Read a polygon mesh: `.off` with lepp's OFF reader, anything else with meshio.

    meshio blocks of `polygon`, `triangle` and `quad` cells are concatenated in
    file order (other cell types, e.g. `line` or `vertex`, are ignored); when a
    `polygon` cell data array is present (files written by `write_mesh`), the
    polygons and their cell data are put back in that order. Raises
    `ValueError` for unreadable files or 3-D points. Host only.
    """
    path = os.fspath(path)
    if path.lower().endswith(".off"):
        from ._text import read_off

        pts, off, verts = read_off(path)
        return Polygons(pts, off, verts, {})
    meshio = _meshio()
    try:
        m = meshio.read(path)
    except Exception as e:
        raise ValueError(f"cannot read {path} with meshio: {e}") from None
    keep = [i for i, c in enumerate(m.cells) if c.type in ("polygon", "triangle", "quad") or c.type.startswith("polygon")]
    if not keep:
        raise ValueError(f"{path}: no polygon, triangle or quad cells")
    blocks = [np.asarray(m.cells[i].data) for i in keep]
    sizes = np.concatenate([np.full(b.shape[0], b.shape[1], np.int64) for b in blocks])
    verts = np.concatenate([b.reshape(-1) for b in blocks]).astype(np.int32)
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    data = {}
    for name, per_block in m.cell_data.items():
        if len(per_block) == len(m.cells):
            data[name] = np.concatenate([np.asarray(per_block[i]).reshape(len(m.cells[i].data), -1)[:, 0] for i in keep])
    if "polygon" in data:
        order = np.argsort(data["polygon"], kind="stable")
        start = offsets[:-1][order]
        n = sizes[order]
        idx = np.repeat(start, n) + (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n))
        verts = verts[idx]
        offsets = np.concatenate([[0], np.cumsum(n)]).astype(np.int64)
        data = {k: v[order] for k, v in data.items()}
    return Polygons(_planar(m.points, path), offsets, verts, data)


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
    pot = getattr(mesh, "polygon_of_triangle", None)
    tri = getattr(mesh, "triangulation", None)
    if pot is not None and tri is not None:
        pot = np.asarray(pot)
        valid = np.asarray(tri.valid)
        region = np.zeros(P, dtype=np.int32)
        region[pot[valid]] = np.asarray(mesh.region_of_triangle)[valid]
        data["region"] = region
        data["tips_repaired"] = np.asarray(mesh.tips_per_polygon, dtype=np.int32)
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

    - `path`: output file; the format follows the extension (`.vtu`, `.vtk`,
      `.xdmf`, ... anything meshio writes) or `file_format` (a meshio format
      name). `.off` is written by lepp's own OFF writer (no cell data).
    - `mesh`: a `PolygonMesh` (or `Polygons`, or any object with `points`,
      `offsets`, `vertices`).
    - `quality`: a `PolygonQuality` to write (computed when None); `domain`:
      the `Domain` the mesh was made from (adds `attribute`); `cell_data`:
      more `{name: (P,) array}` entries.
    - `cells`: `"polygon"` (default: one polygon cell per polygon, grouped by
      size) or `"triangle"` (the triangulation's triangles, each with its
      polygon's data; for formats without polygon cells; needs a `PolygonMesh`).

    Points are written with z = 0. Raises `ValueError` for unknown formats or
    cell kinds. Host only.
    """
    path = os.fspath(path)
    if cells not in ("polygon", "triangle"):
        raise ValueError(f"cells must be 'polygon' or 'triangle', got {cells!r}")
    if path.lower().endswith(".off") and file_format in (None, "off") and cells == "polygon":
        from ._text import write_off

        write_off(path, mesh)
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
        off = np.asarray(mesh.offsets, dtype=np.int64)
        verts = np.asarray(mesh.vertices, dtype=np.int64)
        sizes = np.diff(off)
        blocks, cd = [], {k: [] for k in data}
        for k in np.unique(sizes).tolist():
            sel = np.flatnonzero(sizes == k)
            idx = off[sel][:, None] + np.arange(k)[None, :]
            blocks.append(meshio.CellBlock("polygon", verts[idx]))
            for name, v in data.items():
                cd[name].append(v[sel])
    out = meshio.Mesh(pts3, blocks, cell_data=cd)
    try:
        out.write(path, file_format=file_format)
    except (meshio.ReadError, meshio.WriteError, KeyError) as e:  # ReadError: unknown extension
        raise ValueError(f"meshio cannot write {path}: {e}") from None


def load_mesh(path, *, repair: str = "max-area", **triangulate_options):
    """Polygon mesh of any input file: read a mesh, or make one.

    **Arguments:**

    - `path`, by extension: `.poly` (a PSLG: triangulated with
      `triangulate_pslg(path, **triangulate_options)`, then `lepp.mesh`);
      `.ele`, or `.node` with an `.ele` beside it (a triangulation, meshed);
      `.node` alone, `.npy` and other extensions meshio does not know (a
      point set, `lepp.io._text.read_points`, Delaunay-triangulated and meshed);
      `.off` and every meshio format (a polygon mesh, `read_polygons`).
    - `repair`: the repair criterion of `lepp.mesh` when a mesh is made.

    **Returns:** `(mesh, domain)`: a `PolygonMesh` (or `Polygons` for a mesh
    file, which has no triangulation) and the `Domain` for `.poly` input
    (else None). Raises `ValueError` for unreadable input, or for
    triangulation options given with an input that is not a `.poly`.
    """
    from ..polygons import mesh as make_mesh
    from ._pslg import mesh_domain
    from ..triangulation import Triangulation

    path = os.fspath(path)
    low = path.lower()
    if low.endswith(".poly"):
        return mesh_domain(path, repair=repair, **triangulate_options)
    if any(v is not None and v is not False and v != "" for v in triangulate_options.values()):
        raise ValueError(f"{path}: triangulation options {sorted(triangulate_options)} apply to .poly input only")
    ext = os.path.splitext(low)[1]
    if ext == ".ele" or (ext == ".node" and os.path.exists(path[: -len(".node")] + ".ele")):
        return make_mesh(read_triangulation(path), repair=repair), None
    if ext == ".node" or ext == ".npy":
        from ._text import read_points

        return make_mesh(read_points(path), repair=repair), None
    meshio_ext = ext in _meshio().extension_to_filetypes if ext != ".off" else True
    if meshio_ext:
        return read_polygons(path), None
    from ._text import read_points

    return make_mesh(Triangulation.from_points(read_points(path)), repair=repair), None
