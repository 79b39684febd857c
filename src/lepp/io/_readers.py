"""The reader table: which file holds what, read through one entry point, `read_input`.

Every input lepp takes is chosen here, by extension, then by content:

| extension | kinds | read by |
|---|---|---|
| `.npy` | points | a `(V, 2)` array; the header is checked against the file size before loading |
| `.npz` | points | its only array, or the one named by `key=` / `file.npz:name` |
| `.csv`, `.txt`, `.xyz` | points | text, one point a line (`.csv`: commas, optional header line; `.xyz`: `x y` or `x y 0`) |
| `.node` | points, triangulation | Triangle's node file: a triangulation when its `.ele` is beside it |
| `.ele`, `.neigh` | triangulation | Triangle's files (the `.node` beside them) |
| `.off` | triangulation, polygons | a triangulation when every face is a triangle, else a polygon mesh |
| `.poly` | domain | Triangle's PSLG, triangulated (`triangulate_pslg`) |
| meshio's extensions | points, triangulation, domain, polygons | `.msh`, `.vtu`, `.vtk`, `.xdmf`, ... (`meshio.extension_to_filetypes`) |

A meshio file with triangle cells only is a triangulation; when it also
carries per-cell integer data (gmsh's physical groups, `gmsh:physical`, or
any integer cell array) or line cells, it is a *domain*: a `Domain` whose
`attributes` are that data (one value per triangle, float64) and whose
triangulation has every edge between triangles of different attributes,
and every line cell, marked `constrained`, so terminal-edge regions never
cross them. A meshio file with polygon or quad cells is a polygon mesh
(`Polygons`); one with no 2-D cells is a point set.

Every problem a file can have is a one-line `ValueError` naming the file
(and, for text, the 1-based line); a missing file raises `FileNotFoundError`
and a folder `IsADirectoryError`, as `open` does. meshio's own failures
(including its `sys.exit`) become that `ValueError`, and its messages on
stdout and stderr are dropped. Host only.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import re
import warnings
import zipfile
import zlib
from typing import Callable, Iterable

import numpy as np

from ..triangulation import Triangulation, read_node
from ._formats import Polygons, _meshio
from ._pslg import PSLG, Domain, _attribute_interfaces, triangulate_pslg
from ._text import TEXT_POINT_FORMATS, _finite_points, read_text_points, read_off

__all__ = ["KINDS", "InputFormat", "read_input", "supported_inputs", "describe_inputs", "read_points",
           "read_triangulation", "read_polygons", "load_mesh", "npy_header"]

KINDS = ("points", "triangulation", "domain", "polygons")
_NAMES = {"points": "a point set", "triangulation": "a triangulation", "domain": "a domain",
          "polygons": "a polygon mesh"}
_PLURAL = {"points": "points", "triangulation": "triangulations", "domain": "domains",
           "polygons": "polygon meshes"}
_POLYGON_CELLS = ("triangle", "quad", "polygon")
_IGNORED_CELLS = ("vertex", "line")
# the cell-data array that becomes the attribute, in this order (then the other integer arrays by name)
_ATTRIBUTE_ORDER = ("gmsh:physical", "medit:ref")
_ATTRIBUTE_LAST = ("gmsh:geometrical",)


@dataclasses.dataclass(frozen=True)
class InputFormat:
    """One row of the reader table.

    - `extension`: lower-case, with its dot (`".npy"`, `".vol.gz"`).
    - `kinds`: what a file of this extension can hold (a subset of `KINDS`).
    - `notes`: one line for messages and docs.
    - `reader`: `reader(path, want, options) -> (object, kind)`; `want` is
      the frozenset of kinds asked for, `options` the keyword arguments of
      `read_input`.
    """

    extension: str
    kinds: tuple[str, ...]
    notes: str
    reader: Callable = dataclasses.field(repr=False, compare=False)


# -- helpers ---------------------------------------------------------------------------


def _check_readable(path: str) -> None:
    """Raise what `open` raises for a missing file (`FileNotFoundError`), a folder (`IsADirectoryError`)..."""
    with open(path, "rb"):
        pass


def _either(kinds: Iterable[str]) -> str:
    names = [_NAMES[k] for k in KINDS if k in kinds]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


def _wrong_kind(path: str, kind: str, want: frozenset, detail: str = "") -> ValueError:
    return ValueError(f"{path}: holds {_NAMES[kind]}{detail}, not {_either(want)}")


def _one_line(text: str, limit: int = 200) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _array_row(i: int) -> str:
    return f"point {i} (0-based row of the array)"


def _planar(points: np.ndarray, path: str) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"{path}: points must be 2-D or 3-D, got shape {pts.shape}")
    _finite_points(pts, path, _array_row)
    if pts.shape[1] == 3:
        if np.any(pts[:, 2] != 0):
            raise ValueError(f"{path}: points have non-zero z; lepp meshes planar domains only")
        pts = pts[:, :2]
    return np.ascontiguousarray(pts)


# -- points: .npy, .npz, text ----------------------------------------------------------


def npy_header(f, where: str) -> tuple[tuple, np.dtype]:
    """`(shape, dtype)` that the `.npy` stream `f` announces (read from its start: magic string, version,
    header; `f` is left after the header). `ValueError` naming `where` if it is no `.npy` array. Host only."""
    fmt = np.lib.format
    magic = f.read(6)
    if not magic:
        raise ValueError(f"{where}: empty file, not a NumPy .npy array")
    if magic[:4] == b"PK\x03\x04":
        raise ValueError(f"{where}: a .npz (zip) archive, not a .npy array; name it .npz")
    if magic != b"\x93NUMPY":
        raise ValueError(f"{where}: not a NumPy .npy array file (it does not start with \\x93NUMPY)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (the header is a Python literal: odd ones warn as they parse)
            version = tuple(f.read(2))
            if version == (1, 0):
                shape, _, dtype = fmt.read_array_header_1_0(f)
            elif version in ((2, 0), (3, 0)):
                shape, _, dtype = fmt.read_array_header_2_0(f)
            else:
                raise ValueError(f"unknown .npy format version {version}")
    except Exception as e:  # NumPy's header parser: ValueError, SyntaxError, tokenize.TokenError, RecursionError...
        raise ValueError(f"{where}: not a NumPy .npy array file ({_one_line(e) or type(e).__name__})") from None
    return shape, dtype


def _npy_header(f, size: int, where: str) -> None:
    """Check an `.npy` stream's magic, header and announced size against `size` bytes; leaves `f` anywhere.

    Points must be a `(V, 2)` real array; the data the header announces must
    fit in the file (so an impossible shape is refused before any allocation).
    """
    shape, dtype = npy_header(f, where)
    if dtype.kind not in "iuf" or dtype.fields is not None:
        raise ValueError(f"{where}: points must be real numbers, got dtype {dtype}")
    if len(shape) != 2 or shape[1] != 2:
        raise ValueError(f"{where}: points must have shape (V, 2), got {tuple(shape)}")
    need = int(np.prod(shape, dtype=object)) * dtype.itemsize
    have = size - f.tell()
    if need > have:
        raise ValueError(f"{where}: the header announces {shape[0]} points of {dtype} ({need} bytes), "
                         f"but the file holds {max(have, 0)} bytes of data (truncated?)")


def _npy_points(f, where: str) -> np.ndarray:
    """The array of an `.npy` stream whose header `_npy_header` checked, if its coordinates are finite."""
    try:
        arr = np.lib.format.read_array(f, allow_pickle=False)
    except (ValueError, EOFError, zlib.error) as e:  # (the size was checked: corrupt data)
        raise ValueError(f"{where}: not a NumPy .npy array file ({_one_line(e)})") from None
    return _finite_points(arr, where, _array_row)


def _read_npy(path: str, want: frozenset, options: dict):
    with open(path, "rb") as f:
        _npy_header(f, os.fstat(f.fileno()).st_size, path)
        f.seek(0)
        return _npy_points(f, path), "points"


def _read_npz(path: str, want: frozenset, options: dict):
    key = options.get("key")
    try:
        with zipfile.ZipFile(path) as z:
            names = [n[: -len(".npy")] for n in z.namelist() if n.endswith(".npy")]
            if key is None:
                if len(names) != 1:
                    listed = ", ".join(names[:10]) + (", ..." if len(names) > 10 else "")
                    raise ValueError(f"{path}: holds {len(names)} arrays ({listed or 'none'}); name one as "
                                     f"{os.path.basename(path)}:NAME (key= in Python)")
                key = names[0]
            elif key not in names:
                raise ValueError(f"{path}: no array named {key!r} (it holds {', '.join(names) or 'none'})")
            where = f"{path}:{key}"
            info = z.getinfo(key + ".npy")
            with z.open(info) as f:
                _npy_header(f, info.file_size, where)
            with z.open(info) as f:
                return _npy_points(f, where), "points"
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, zlib.error, NotImplementedError, RuntimeError) as e:
        raise ValueError(f"{path}: not a NumPy .npz archive ({_one_line(e)})") from None


def _text_reader(**kw):
    def read(path: str, want: frozenset, options: dict):
        return read_text_points(path, **kw), "points"

    return read


# -- Triangle's files ------------------------------------------------------------------


def _base(path: str, ext: str) -> str:
    return path[: -len(ext)]


def _triangle_files(node: str, ele: str | None = None, neigh: str | None = None) -> Triangulation:
    for p in (node, ele, neigh):
        if p is not None:
            _check_readable(p)
    return Triangulation.from_triangle_files(node, ele, neigh)


def _read_node(path: str, want: frozenset, options: dict):
    ele = _base(path, ".node") + ".ele"
    if os.path.exists(ele) and want & {"triangulation", "domain"}:
        return _triangle_files(path), "triangulation"  # (its .neigh too, if beside it)
    return read_node(path)[0], "points"


def _read_ele(path: str, want: frozenset, options: dict):
    return _triangle_files(_base(path, ".ele") + ".node", path), "triangulation"


def _read_neigh(path: str, want: frozenset, options: dict):
    base = _base(path, ".neigh")
    return _triangle_files(base + ".node", base + ".ele", path), "triangulation"


# -- OFF, .poly ------------------------------------------------------------------------


def _read_off(path: str, want: frozenset, options: dict):
    pts, off, verts = read_off(path)
    sizes = np.diff(off)
    if not sizes.size and "polygons" not in want:  # vertices only
        return pts, "points"
    if want & {"triangulation", "domain"} and (sizes == 3).all():
        return Triangulation.from_arrays(pts, verts.reshape(-1, 3)), "triangulation"
    if "polygons" in want:
        return Polygons(pts, off, verts, {}), "polygons"
    if (sizes == 3).all():
        raise _wrong_kind(path, "triangulation", want)
    i = int(np.flatnonzero(sizes != 3)[0])
    raise _wrong_kind(path, "polygons", want, f" (face {i + 1} of {sizes.size} has {sizes[i]} vertices)")


def _read_poly(path: str, want: frozenset, options: dict):
    return triangulate_pslg(path, **options), "domain"


# -- meshio ----------------------------------------------------------------------------


def _meshio_formats(meshio, ext: str) -> list[str]:
    formats = list(meshio.extension_to_filetypes[ext])
    if "gmsh" in formats:  # .msh: gmsh far more often than ANSYS
        formats.remove("gmsh")
        formats.insert(0, "gmsh")
    return formats


def _meshio_read(path: str, ext: str):
    """`meshio.read(path)` with each format of `ext` in turn; meshio's output is dropped.

    Raises `ValueError` naming `path` and every format's failure instead of
    meshio's exceptions and `sys.exit`.
    """
    meshio = _meshio()
    failures = []
    for fmt in _meshio_formats(meshio, ext):
        out = io.StringIO()
        try:
            with warnings.catch_warnings(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
                warnings.simplefilter("ignore")
                return meshio.read(path, file_format=fmt)
        except SystemExit:  # meshio prints why (its ReadError, often empty), then "Couldn't read file ...", and exits
            said = [ln for ln in out.getvalue().splitlines() if ln.strip() and "Couldn't read file" not in ln]
            failures.append(f"as {fmt}: {_one_line(said[0]) if said else 'invalid content'}")
        except (FileNotFoundError, IsADirectoryError, PermissionError):
            raise
        except Exception as e:  # anything meshio's parsers raise, MemoryError for impossible sizes included
            failures.append(f"as {fmt}: {_one_line(f'{type(e).__name__}: {e}' if str(e) else type(e).__name__)}")
    raise ValueError(f"{path}: not a readable {ext} file (meshio {'; '.join(failures)})")


def _blocks(m, types) -> list[int]:
    return [i for i, c in enumerate(m.cells) if c.type in types or c.type.startswith("polygon") and "polygon" in types]


def _polygons_of(m, path: str) -> Polygons:
    """Polygons of the `polygon`, `triangle` and `quad` cells (other cells ignored), in the order of a `polygon` cell array if any."""
    keep = _blocks(m, _POLYGON_CELLS)
    if not keep:
        raise ValueError(f"{path}: no polygon, triangle or quad cells")
    blocks = [np.asarray(m.cells[i].data) for i in keep]
    sizes = np.concatenate([np.full(b.shape[0], b.shape[1], np.int64) for b in blocks])
    verts = np.concatenate([b.reshape(-1) for b in blocks]).astype(np.int32)
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    pts = _planar(m.points, path)
    if verts.size and (verts.min() < 0 or verts.max() >= pts.shape[0]):
        raise ValueError(f"{path}: cell vertex index out of range 0..{pts.shape[0] - 1}")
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
    return Polygons(pts, offsets, verts, data)


def _integer_cell_data(m, blocks: list[int]) -> tuple[str, list[np.ndarray]] | None:
    """The cell array that becomes the attribute (see `_ATTRIBUTE_ORDER`): `(name, per-block arrays)`, or None."""
    found = {}
    for name, per_block in m.cell_data.items():
        if len(per_block) != len(m.cells):
            continue
        arrays = [np.asarray(per_block[i]) for i in blocks]
        if all(a.dtype.kind in "iu" and a.shape[:1] == (len(m.cells[i].data),) and a.ndim == 1
               for a, i in zip(arrays, blocks)):
            found[name] = per_block
    if not found:
        return None
    rank = {n: (0, i) for i, n in enumerate(_ATTRIBUTE_ORDER)} | {n: (2, 0) for n in _ATTRIBUTE_LAST}
    name = min(found, key=lambda n: (rank.get(n, (1, 0)), n))
    return name, found[name]


def _triangle_domain(m, path: str):
    """A meshio file of triangle cells: `(Triangulation, "triangulation")` or `(Domain, "domain")` (module docstring)."""
    tri_blocks = _blocks(m, ("triangle",))
    tris = np.concatenate([np.asarray(m.cells[i].data) for i in tri_blocks]).astype(np.int64)
    pts = _planar(m.points, path)
    if tris.size and (tris.min() < 0 or tris.max() >= pts.shape[0]):
        raise ValueError(f"{path}: triangle vertex index out of range 0..{pts.shape[0] - 1}")
    tri = Triangulation.from_arrays(pts, tris)
    line_blocks = _blocks(m, ("line",))
    chosen = _integer_cell_data(m, tri_blocks)
    if chosen is None and not line_blocks:
        return tri, "triangulation"
    T = tri.num_triangles
    attr = np.zeros(T)
    segs = np.zeros((0, 2), np.int64)
    smk = np.zeros(0, np.int32)
    if chosen is not None:
        attr = np.concatenate([np.asarray(chosen[1][i]) for i in tri_blocks]).astype(np.float64)
    if line_blocks:
        segs = np.concatenate([np.asarray(m.cells[i].data) for i in line_blocks]).astype(np.int64)
        marks = [] if chosen is None else [np.asarray(chosen[1][i]).reshape(-1) for i in line_blocks]
        sized = marks and all(a.size == len(m.cells[i].data) for a, i in zip(marks, line_blocks))
        smk = np.concatenate(marks).astype(np.int32) if sized else np.zeros(len(segs), np.int32)
        try:
            tri = tri.with_constraints(segs)
        except ValueError as e:
            raise ValueError(f"{path}: line cell {e}") from None
    tri = _attribute_interfaces(tri, attr)
    pslg = PSLG.from_arrays(tri.points, segs, segment_markers=smk)
    return Domain(tri, pslg.segments, pslg.segment_markers, attr, pslg, ""), "domain"


def _read_meshio(path: str, want: frozenset, options: dict):
    m = _meshio_read(path, _extension(path))
    types = {c.type for c in m.cells} - set(_IGNORED_CELLS)
    surface = {t for t in types if t in _POLYGON_CELLS or t.startswith("polygon")}
    if types - surface and want != {"polygons"}:
        raise ValueError(f"{path}: holds {sorted(types - surface)} cells; lepp reads planar triangle, quad "
                         "and polygon cells only")
    if surface - {"triangle"} or (surface and want == {"polygons"}):
        if "polygons" not in want:
            raise _wrong_kind(path, "polygons", want, f" ({' and '.join(sorted(surface))} cells)")
        return _polygons_of(m, path), "polygons"
    if surface:
        return _triangle_domain(m, path)
    if "points" not in want:
        raise _wrong_kind(path, "points", want, " (no triangle or polygon cells)")
    return _planar(m.points, path), "points"


# -- the table -------------------------------------------------------------------------


_OWN = (
    InputFormat(".npy", ("points",), "a (V, 2) NumPy array (float32 kept, integers become float64)", _read_npy),
    InputFormat(".npz", ("points",), "NumPy archive: its only array, or FILE.npz:NAME", _read_npz),
    InputFormat(".csv", ("points",), "text 'x,y' lines, an optional header line", _text_reader(**TEXT_POINT_FORMATS[".csv"])),
    InputFormat(".txt", ("points",), "text 'x y' lines (# comments, blank lines allowed)", _text_reader(**TEXT_POINT_FORMATS[".txt"])),
    InputFormat(".xyz", ("points",), "text 'x y' or 'x y 0' lines", _text_reader(**TEXT_POINT_FORMATS[".xyz"])),
    InputFormat(".node", ("points", "triangulation"),
                "Triangle's node file: a triangulation with the .ele beside it, else points", _read_node),
    InputFormat(".ele", ("triangulation",), "Triangle's triangles (the .node beside it)", _read_ele),
    InputFormat(".neigh", ("triangulation",), "Triangle's neighbours (the .node and .ele beside it)", _read_neigh),
    InputFormat(".off", ("triangulation", "polygons"),
                "OFF: a triangulation if every face is a triangle, else a polygon mesh (no faces: points)", _read_off),
    InputFormat(".poly", ("domain",), "Triangle's PSLG (segments, holes, regions), triangulated", _read_poly),
)
_MESHIO_NOTES = ("meshio: triangle cells (with integer cell data such as gmsh physical groups: a domain), "
                 "polygon/quad cells, or points only")


def supported_inputs(expect=None) -> tuple[InputFormat, ...]:
    """The reader table: lepp's own formats, then every extension meshio reads (`meshio.extension_to_filetypes`).

    `expect`: a kind or kinds (see `read_input`) to keep only the rows that
    can give one of them. meshio's rows are left out when meshio is not installed.
    """
    want = _want(expect)
    rows = list(_OWN)
    own = {r.extension for r in rows}
    try:
        meshio = _meshio()
    except ImportError:
        meshio = None
    if meshio is not None:
        rows += [InputFormat(ext, KINDS, _MESHIO_NOTES, _read_meshio)
                 for ext in sorted(meshio.extension_to_filetypes) if ext not in own]
    return tuple(r for r in rows if want & set(r.kinds))


def describe_inputs(expect=None) -> str:
    """One line listing the inputs lepp reads (for `expect`'s kinds), for messages and help texts."""
    want = _want(expect)
    rows = supported_inputs(want)
    own = [r for r in rows if r.reader is not _read_meshio]
    parts = []
    for kind in KINDS:
        if kind in want:
            exts = [r.extension for r in own if kind in r.kinds]
            if kind == "triangulation" and ".node" in exts:
                exts[exts.index(".node")] = ".node with its .ele"
            parts.append(f"{_PLURAL[kind]} ({', '.join(exts + ['meshio files'])})")
    meshio_exts = [r.extension for r in rows if r.reader is _read_meshio]
    tail = f"; meshio files: {' '.join(meshio_exts)}" if meshio_exts else "; meshio files: pip install meshio"
    return "; ".join(parts) + tail


def _want(expect) -> frozenset:
    if expect is None:
        return frozenset(KINDS)
    want = frozenset([expect] if isinstance(expect, str) else expect)
    unknown = sorted(want - set(KINDS))
    if unknown or not want:
        raise ValueError(f"expect must be one or more of {KINDS}, got {expect!r}")
    return want


def _row(path: str) -> InputFormat | None:
    """The table's row for `path` (longest extension; meshio is imported only for an extension not lepp's own)."""
    low = os.path.basename(path).lower()
    for rows in (_OWN, None):
        rows = rows or supported_inputs()
        match = [r for r in rows if low.endswith(r.extension) and len(low) > len(r.extension)]
        if match:
            return max(match, key=lambda r: len(r.extension))
    return None


def _extension(path: str) -> str:
    """The table's extension of `path` (lower case), else its last suffix."""
    row = _row(path)
    return row.extension if row is not None else os.path.splitext(os.path.basename(path).lower())[1]


def _split_key(path: str, key):
    """`("file.npz", "name")` for `file.npz:name` when no file has the whole name."""
    m = re.fullmatch(r"(.+\.npz):([^/\\:]+)", path, re.IGNORECASE)
    if m and not os.path.exists(path):
        if key is not None and key != m.group(2):
            raise ValueError(f"{path}: names array {m.group(2)!r} and key={key!r}")
        return m.group(1), m.group(2)
    return path, key


def read_input(path, expect=None, *, key: str | None = None, **triangulate_options):
    """Read any input lepp takes: returns `(object, kind)`.

    **Arguments:**

    - `path`: the file; the reader follows the extension (`supported_inputs()`,
      module docstring), then the content (an `.off` of triangles is a
      triangulation, of larger faces a polygon mesh...). `file.npz:name`
      names one array of an `.npz`.
    - `expect`: the kind or kinds the caller can use (`"points"`,
      `"triangulation"`, `"domain"`, `"polygons"`; default all). A file
      holding another kind is a `ValueError` saying what it holds, except
      that a domain gives its triangulation where only a triangulation is
      expected, a `.node` with an `.ele` beside it gives its points where only
      points are, and triangles (`.off`, meshio) are polygons where only
      polygons are.
    - `key`: the array of an `.npz` to read (needed when it holds several).
    - `triangulate_options`: keyword arguments of `triangulate_pslg`, for `.poly`
      input only (an error with any other input).

    **Returns:** `(object, kind)`: `(V, 2)` float points (`.npy`: dtype kept;
    integers become float64 later, in `Triangulation`), a `Triangulation`, a
    `Domain` or a `Polygons`, and its kind.

    Raises `ValueError` (one line naming the file, and the 1-based line for
    text) for an unknown extension (listing what is supported), malformed
    content or the wrong kind; `FileNotFoundError`, `IsADirectoryError`... as
    `open` does. Host only.
    """
    want = _want(expect)
    path, key = _split_key(os.fspath(path), key)
    _check_readable(path)
    row = _row(path)
    ext = _extension(path)
    if row is None:
        what = f"unknown extension {ext!r}" if ext else "no extension"
        raise ValueError(f"{path}: {what}; lepp reads {describe_inputs(want)}")
    if not want & (set(row.kinds) | ({"triangulation"} if "domain" in row.kinds else set())):
        raise ValueError(f"{path}: a {ext} file holds {_either(row.kinds)}, not {_either(want)}")
    if key is not None and ext != ".npz":
        raise ValueError(f"{path}: key={key!r} applies to .npz files only")
    set_options = {k: v for k, v in triangulate_options.items() if v is not None and v is not False and v != ""}
    if set_options and ext != ".poly":
        raise ValueError(f"{path}: triangulation options {sorted(set_options)} apply to .poly input only")
    try:
        obj, kind = row.reader(path, want, {"key": key} if ext == ".npz" else triangulate_options)
    except ValueError as e:  # from the builders (Triangulation, PSLG): name the file
        if _base(path, ext) in str(e):
            raise
        raise ValueError(f"{path}: {_one_line(e, 400)}") from None
    if kind in want:
        return obj, kind
    if kind == "domain" and "triangulation" in want:
        return obj.triangulation, "triangulation"
    raise _wrong_kind(path, kind, want)


# -- the readers of lepp.io, on the table ----------------------------------------------


def read_points(path, key: str | None = None) -> np.ndarray:
    """Read a point set: `(V, 2)` array.

    By extension (`read_input` with `expect="points"`): `.npy` (any real
    dtype; float32 kept), `.npz` (`key` or `file.npz:name` for one of
    several arrays), `.csv`/`.txt`/`.xyz` text, `.node` (Triangle's node
    file), a meshio file without cells; any other extension is read as a
    text file of `x y` lines (whitespace-separated, `#` comments and blank
    lines allowed; float64). Raises `ValueError` for unreadable or malformed
    files (naming the file and 1-based line), `FileNotFoundError`... as
    `open` does. Host only, vectorised.
    """
    path, key = _split_key(os.fspath(path), key)
    if _row(path) is None:
        _check_readable(path)
        return read_text_points(path)
    return read_input(path, "points", key=key)[0]


def read_triangulation(path, ele=None, neigh=None) -> Triangulation:
    """Read a triangulation: returns a `lepp.Triangulation`.

    By extension (`read_input` with `expect="triangulation"`): `.off` (an
    OFF file whose faces are all triangles, z = 0), `.node` / `.ele` /
    `.neigh` (Triangle's files; the `.ele` and `.neigh` beside the `.node`
    are used unless `ele` / `neigh` are given), `.poly` (triangulated by
    Triangle), every meshio format with triangle cells only (a gmsh file's
    physical groups constrain the edges between them). Raises `ValueError`
    for malformed or non-triangle input (a polygon mesh: use
    `read_polygons`). Host only.
    """
    path = os.fspath(path)
    if ele is not None or neigh is not None:
        low = path.lower()
        node = _base(path, ".node") + ".node" if low.endswith(".node") else (
            _base(path, ".ele") + ".node" if low.endswith(".ele") else path)
        return _triangle_files(node, os.fspath(ele) if ele is not None else path if low.endswith(".ele") else None,
                               None if neigh is None else os.fspath(neigh))
    return read_input(path, "triangulation")[0]


def read_polygons(path) -> Polygons:
    """Read a polygon mesh: `.off` with lepp's OFF reader, any meshio file through meshio.

    meshio blocks of `polygon`, `triangle` and `quad` cells are concatenated in
    file order (other cell types, e.g. `line` or `vertex`, are ignored); when a
    `polygon` cell data array is present (files written by `write_mesh`), the
    polygons and their cell data are put back in that order. Triangles are
    read as polygons here (`load_mesh` meshes them instead). Raises
    `ValueError` for unreadable files or 3-D points. Host only.
    """
    return read_input(path, "polygons")[0]


def load_mesh(path, *, repair: str = "max-area", **triangulate_options):
    """Polygon mesh of any input file: read a mesh, or make one.

    **Arguments:**

    - `path`: any input of `read_input`. Points are Delaunay-triangulated
      and meshed; a triangulation (Triangle's files, an `.off` of triangles,
      a meshio triangle mesh) is meshed; a domain (`.poly`, triangulated with
      `triangulate_pslg(path, **triangulate_options)`, or a meshio triangle
      mesh with physical groups) is meshed with its constraints; a polygon
      mesh (`.off` with larger faces, meshio polygon cells) is read as is.
    - `repair`: the repair criterion of `lepp.mesh` when a mesh is made.

    **Returns:** `(mesh, domain)`: a `PolygonMesh` (or `Polygons` for a
    polygon mesh file, which has no triangulation) and the `Domain` for
    domain input (else None). Raises `ValueError` for unreadable input, or
    for triangulation options given with an input that is not a `.poly`.
    """
    from ..polygons import mesh as make_mesh

    obj, kind = read_input(path, None, **triangulate_options)
    if kind == "polygons":
        return obj, None
    if kind == "domain":
        return make_mesh(obj.triangulation, repair=repair), obj
    return make_mesh(obj, repair=repair), None
