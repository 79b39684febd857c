"""Planar straight-line graphs (PSLGs): Triangle's `.poly` files, arrays, and their triangulation.

A PSLG is a domain: vertices, segments (boundaries and interfaces that the
mesh must respect), hole points (the segment-bounded area around each is
removed) and regional attributes / area constraints (a point, an attribute and
a maximum triangle area for the segment-bounded area around it).

`triangulate_pslg` runs Shewchuk's Triangle with `p` (constrained Delaunay) or
`pD` (conforming Delaunay), passing quality switches through (`q` minimum
angle, `a` maximum area, regional areas), and returns a `Domain` whose
triangulation has every output segment and every edge between triangles of
different attributes marked `constrained`: the terminal-edge regions, hence the
polygons of `lepp.mesh`, never cross them.

Everything here runs on the host (NumPy, Triangle); nothing is jittable.
"""

from __future__ import annotations

import dataclasses
import os
import re

import numpy as np

from ..triangulation import (NodeIds, Triangulation, as_integers, as_points, double_areas, normalization_exponent,
                             read_node, scaled)
from ._memory import too_big

__all__ = ["PSLG", "Domain", "read_poly", "write_poly", "triangulate_pslg", "mesh_domain"]

COMMENT = re.compile(r"#[^\n]*")


@dataclasses.dataclass(frozen=True)
class PSLG:
    """A planar straight-line graph (NumPy arrays, host).

    - `vertices`: `(V, 2)` float64.
    - `segments`: `(S, 2)` int32 vertex indices (0-based).
    - `holes`: `(H, 2)` float64, one point inside every hole.
    - `regions`: `(R, 4)` float64 rows `x, y, attribute, max_area`; a
      `max_area <= 0` means no area constraint for that region.
    - `vertex_markers`: `(V,)` int32 and `segment_markers`: `(S,)` int32
      boundary markers (zeros when the input has none).

    Build one with `PSLG.from_arrays` (validates) or `read_poly`.
    """

    vertices: np.ndarray
    segments: np.ndarray
    holes: np.ndarray
    regions: np.ndarray
    vertex_markers: np.ndarray
    segment_markers: np.ndarray

    @classmethod
    def from_arrays(
        cls, vertices, segments=None, holes=None, regions=None, vertex_markers=None, segment_markers=None
    ) -> "PSLG":
        """Validate and store a PSLG given as arrays.

        **Arguments:**

        - `vertices`: `(V, 2)` finite coordinates, `V >= 3`.
        - `segments`: `(S, 2)` integer vertex indices in `[0, V)`, two distinct
          vertices each (default: none, i.e. the convex hull of the vertices).
        - `holes`: `(H, 2)` points inside holes (default none).
        - `regions`: `(R, 3)` rows `x, y, attribute` or `(R, 4)` rows
          `x, y, attribute, max_area` (default none).
        - `vertex_markers` `(V,)`, `segment_markers` `(S,)`: optional integers.

        Raises `ValueError` naming the problem.
        """
        v = as_points(vertices).astype(np.float64)
        V = v.shape[0]
        seg = np.zeros((0, 2), dtype=np.int64) if segments is None else np.asarray(segments)
        if seg.size == 0:
            seg = np.zeros((0, 2), dtype=np.int64)
        if seg.ndim != 2 or seg.shape[1] != 2:
            raise ValueError(f"segments must have shape (S, 2), got {seg.shape}")
        if not np.issubdtype(seg.dtype, np.integer):
            if np.issubdtype(seg.dtype, np.floating) and np.all(seg == np.round(seg)):
                seg = seg.astype(np.int64)
            else:
                raise ValueError(f"segments must hold integer vertex indices, got dtype {seg.dtype}")
        if seg.size and (seg.min() < 0 or seg.max() >= V):
            raise ValueError(
                f"segment vertex indices out of range: found [{int(seg.min())}, {int(seg.max())}], "
                f"valid [0, {V - 1}]"
            )
        if seg.size:
            zero = (seg[:, 0] == seg[:, 1]) | (v[seg[:, 0]] == v[seg[:, 1]]).all(axis=1)
            if zero.any():
                i = int(np.flatnonzero(zero)[0])
                raise ValueError(f"segment {i} = {seg[i].tolist()} has zero length")
        h = np.zeros((0, 2)) if holes is None else np.asarray(holes, dtype=np.float64)
        if h.size == 0:
            h = np.zeros((0, 2))
        if h.ndim != 2 or h.shape[1] != 2 or not np.isfinite(h).all():
            raise ValueError(f"holes must be finite points of shape (H, 2), got {h.shape}")
        r = np.zeros((0, 4)) if regions is None else np.asarray(regions, dtype=np.float64)
        if r.size == 0:
            r = np.zeros((0, 4))
        if r.ndim != 2 or r.shape[1] not in (3, 4):
            raise ValueError(f"regions must have shape (R, 3) or (R, 4), got {r.shape}")
        if r.shape[1] == 3:
            r = np.concatenate([r, np.full((r.shape[0], 1), -1.0)], axis=1)
        if not np.isfinite(r).all():
            raise ValueError("regions contain non-finite values")

        def markers(m, n, what):
            if m is None:
                return np.zeros(n, dtype=np.int32)
            m = np.asarray(m).reshape(-1)
            if m.shape != (n,):
                raise ValueError(f"{what} must have shape ({n},), got {np.shape(m)}")
            return m.astype(np.int32)

        return cls(
            np.ascontiguousarray(v),
            seg.astype(np.int32),
            np.ascontiguousarray(h),
            np.ascontiguousarray(r),
            markers(vertex_markers, V, "vertex_markers"),
            markers(segment_markers, seg.shape[0], "segment_markers"),
        )

    @property
    def num_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def num_segments(self) -> int:
        return int(self.segments.shape[0])

    def scaled(self, k: int) -> "PSLG":
        """This PSLG with coordinates scaled by `2^k` and region areas by `2^2k` (exact)."""
        regions = self.regions.copy()
        regions[:, :2] = scaled(regions[:, :2], k)
        regions[:, 3] = np.where(regions[:, 3] > 0, scaled(regions[:, 3], 2 * k), regions[:, 3])
        return dataclasses.replace(self, vertices=scaled(self.vertices, k), holes=scaled(self.holes, k),
                                   regions=regions)

    def as_triangle_input(self) -> dict:
        """The dict `triangle.triangulate` takes (empty arrays left out)."""
        d = {"vertices": self.vertices, "vertex_markers": self.vertex_markers.reshape(-1, 1)}
        if self.num_segments:
            d["segments"] = self.segments
            d["segment_markers"] = self.segment_markers.reshape(-1, 1)
        if self.holes.shape[0]:
            d["holes"] = self.holes
        if self.regions.shape[0]:
            d["regions"] = self.regions
        return d


# -- .poly files -------------------------------------------------------------------


class _Line(list):
    """The fields of one non-empty line of a `.poly` file, with its 1-based line number `no`."""

    __slots__ = ("no",)


def _lines(path: str) -> list[_Line]:
    with open(path, encoding="ascii", errors="replace") as f:  # FileNotFoundError... as `open` raises them
        text = f.read()
    lines = []
    for no, ln in enumerate(COMMENT.sub("", text).splitlines(), start=1):
        if ln.strip():
            lines.append(_Line(ln.split()))
            lines[-1].no = no
    return lines


def _where(path, lines, i) -> str:
    """`path: line N` for `lines[i]`, or `path: after line N` (the last line) when the file ends before it."""
    return f"{path}: line {lines[i].no}" if i < len(lines) else f"{path}: after line {lines[-1].no if lines else 0}"


def _not_a_number(path, row: _Line, cols: int) -> ValueError:
    """The error for the first of `row`'s `cols` fields that `float` refuses (one of them does)."""
    for token in row[:cols]:
        try:
            float(token)
        except ValueError:
            return ValueError(f"{path}: line {row.no}: not a number: {token!r}")
    return ValueError(f"{path}: line {row.no}: not a number")


def _rows(path, lines, start, count, min_cols, cols, what) -> np.ndarray:
    """`count` lines from `start` as a float table of `cols` columns (missing trailing fields: 0)."""
    rows = lines[start : start + count]
    if len(rows) < count:
        raise ValueError(f"{_where(path, lines, len(lines))}: expected {count} {what}, found {len(rows)} lines")
    lens = np.fromiter((len(r) for r in rows), dtype=np.int64, count=count)
    if count and lens.min() < min_cols:
        i = int(np.argmin(lens))
        raise ValueError(f"{path}: line {rows[i].no}: {lens[i]} fields, but {what} need at least {min_cols}")
    try:
        if count and (lens == cols).all():
            return np.array([t for r in rows for t in r], dtype=np.float64).reshape(count, cols)
    except ValueError:
        pass  # find the field below
    out = np.zeros((count, cols))
    for i, r in enumerate(rows):
        try:
            vals = [float(t) for t in r[:cols]]
        except ValueError:
            raise _not_a_number(path, r, cols) from None
        out[i, : len(vals)] = vals
    return out


def _header(path, lines, i, n, what) -> list[int]:
    if i >= len(lines) or len(lines[i]) < n:
        raise ValueError(f"{_where(path, lines, i)}: missing {what} header line")
    try:
        vals = [float(t) for t in lines[i][:n]]
    except ValueError:
        raise _not_a_number(path, lines[i], n) from None
    bad = next((v for v in vals if not v.is_integer()), None)
    if bad is not None:
        raise ValueError(f"{path}: line {lines[i].no}: {what} header values must be integers, got {bad!r}")
    return [int(v) for v in vals]


def read_poly(path) -> PSLG:
    """Read a Triangle `.poly` file (vertices, segments, holes, regional attributes).

    Follows Triangle's format: vertex numbering may start at 0 or 1; with zero
    vertices in the `.poly` file they are read from the `.node` file beside it;
    a region line `<#> <x> <y> <attribute>` without a maximum area uses the
    attribute as the area, as Triangle does. Comments (`#`) are allowed.
    Raises `ValueError` for malformed files. Host, not jittable.
    """
    path = os.fspath(path)
    lines = _lines(path)
    nv, dim, nattr, nmark = _header(path, lines, 0, 4, "vertex")
    if dim != 2:
        raise ValueError(f"{path}: dimension must be 2, got {dim}")
    i = 1
    if nv > 0:
        tab = _rows(path, lines, i, nv, 3, 3 + nattr + (1 if nmark else 0), "vertices")
        i += nv
        raw_ids = as_integers(path, tab[:, 0], "vertex numbers", lambda r: lines[1 + r].no)
        verts = tab[:, 1:3]
        vmark = (as_integers(path, tab[:, 3 + nattr], "boundary markers", lambda r: lines[1 + r].no).astype(np.int32)
                 if nmark else None)
        first = int(raw_ids[0])
        ids = NodeIds(first, raw_ids, bool((raw_ids == first + np.arange(nv)).all()), first)
    else:
        base = path[: -len(".poly")] if path.endswith(".poly") else path
        if not os.path.exists(base + ".node"):
            raise ValueError(f"{path}: lists no vertices and there is no {base}.node to read them from")
        verts, ids = read_node(base + ".node")
        vmark = None
    ns = _header(path, lines, i, 1, "segment")[0]
    smark = _header(path, lines, i, 2, "segment")[1] if len(lines[i]) > 1 else 0
    i += 1
    seg0, scols = i, 3 + (1 if smark else 0)
    seg_tab = as_integers(path, _rows(path, lines, i, ns, 3, scols, "segments"),
                          "segment numbers, endpoints and markers", lambda f: lines[seg0 + f // scols].no)
    i += ns
    segs = (ids.to_index(seg_tab[:, 1:3], path, lambda f: lines[seg0 + f // 2].no) if ns
            else np.zeros((0, 2), dtype=np.int64))
    smk = seg_tab[:, 3].astype(np.int32) if smark and ns else None
    holes = np.zeros((0, 2))
    regions = np.zeros((0, 4))
    if i < len(lines):
        (nh,) = _header(path, lines, i, 1, "hole")
        i += 1
        holes = _rows(path, lines, i, nh, 3, 3, "holes")[:, 1:3]
        i += nh
    if i < len(lines):
        (nr,) = _header(path, lines, i, 1, "region")
        i += 1
        tab = _rows(path, lines, i, nr, 4, 5, "regions")
        i += nr
        short = np.fromiter((len(r) < 5 for r in lines[i - nr : i]), dtype=bool, count=nr)
        tab[short, 4] = tab[short, 3]
        regions = tab[:, 1:5]
    if i < len(lines):
        raise ValueError(f"{path}: line {lines[i].no}: {len(lines) - i} unexpected trailing lines")
    return PSLG.from_arrays(verts, segs, holes, regions, vmark, smk)


def write_poly(path, pslg: PSLG) -> None:
    """Write a PSLG as a Triangle `.poly` file (0-based numbering, markers, regions)."""
    p = pslg
    with open(os.fspath(path), "w") as f:
        f.write(f"{p.num_vertices} 2 0 1\n")
        idx = np.arange(p.num_vertices)
        np.savetxt(f, np.column_stack([idx, p.vertices, p.vertex_markers]), fmt=["%d", "%.17g", "%.17g", "%d"])
        f.write(f"{p.num_segments} 1\n")
        np.savetxt(f, np.column_stack([np.arange(p.num_segments), p.segments, p.segment_markers]), fmt="%d")
        f.write(f"{p.holes.shape[0]}\n")
        np.savetxt(f, np.column_stack([np.arange(p.holes.shape[0]), p.holes]), fmt=["%d", "%.17g", "%.17g"])
        f.write(f"{p.regions.shape[0]}\n")
        np.savetxt(f, np.column_stack([np.arange(p.regions.shape[0]), p.regions]), fmt=["%d"] + ["%.17g"] * 4)


# -- triangulation -----------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Domain:
    """A triangulated PSLG (host arrays).

    - `triangulation`: the `Triangulation`; its `constrained` half-edges are
      the output segments and the edges between different attributes.
    - `segments`: `(S', 2)` int32 output segments (input segments split at
      Steiner points), `segment_markers`: `(S',)` int32.
    - `attributes`: `(T,)` float64 regional attribute of every triangle (0
      outside every attributed region, and when the PSLG has no regions).
    - `pslg`: the input; `switches`: the Triangle switches used.
    """

    triangulation: Triangulation
    segments: np.ndarray
    segment_markers: np.ndarray
    attributes: np.ndarray
    pslg: PSLG
    switches: str

    def area(self) -> float:
        """Area of the triangulated domain (float64)."""
        return self.triangulation.area()

    def polygon_attributes(self, mesh) -> np.ndarray:
        """Attribute of every polygon of `mesh`, `(P,)` float64.

        `mesh` must be made from this domain's triangulation, possibly padded
        (`Triangulation.pad` keeps the real triangles first).
        """
        T = self.triangulation.num_triangles
        pot = np.asarray(mesh.polygon_of_triangle)[:T]
        valid = np.asarray(self.triangulation.valid)
        out = np.zeros(mesh.num_polygons)
        out[pot[valid]] = self.attributes[valid]
        return out


def _positive(x, what: str) -> float:
    m = float(x)
    if not (m > 0 and np.isfinite(m)):
        raise ValueError(f"{what} must be a positive number, got {x}")
    return m


def _triangle_number(x: float) -> str:
    """`x` as Triangle's switch parser reads numbers: digits and one point, no exponent."""
    return np.format_float_positional(x, unique=True, trim="-")


def _switches(conforming, convex_hull, min_angle, max_area, regional_areas, has_regions, extra) -> str:
    s = "pD" if conforming else "p"
    if convex_hull:
        s += "c"
    if min_angle is not None:
        a = float(min_angle)
        if not 0 < a <= 34:
            raise ValueError(f"min_angle must be in (0, 34] degrees (Triangle may not terminate above), got {a}")
        s += f"q{a:.17g}"
    if max_area is not None:
        s += f"a{_triangle_number(_positive(max_area, 'max_area'))}"
    if has_regions:
        s += "A"
        if regional_areas:
            s += "a"
    if extra:
        if re.search(r"[zQVnvrIENOPoeXgGi]", extra):
            raise ValueError(f"switches {extra!r}: z, Q, V, n, v, r, I, E, N, O, P, o, e, X, g, G, i are set by lepp")
        s += extra
    return s + "nzQ"


def _expected_points(p: PSLG, max_area: float | None, regional_areas: bool, convex_hull: bool) -> float | None:
    """About how many points Triangle's area constraints ask for: the domain's area over the maximum
    triangle area that holds there (a region's own, else `max_area`), halved (`T ~ 2V`); a lower bound,
    the refinement makes smaller triangles. None without any area constraint.

    Found from one plain triangulation of the PSLG (`p`, its vertices only) whose regions carry
    their row number as attribute: every triangle then says whose constraint applies to it.
    """
    import triangle as tr

    limits = p.regions[:, 3] if regional_areas and p.regions.shape[0] else np.zeros(0)
    if max_area is None and not (limits > 0).any():
        return None
    regions = p.regions.copy()
    regions[:, 2] = np.arange(1, regions.shape[0] + 1)
    out = tr.triangulate(dataclasses.replace(p, regions=regions).as_triangle_input(),
                         "p" + ("c" if convex_hull else "") + ("A" if regions.shape[0] else "") + "zQ")
    tris = out.get("triangles")
    if tris is None or len(tris) == 0:
        return None  # the run itself says why
    x, y = (out["vertices"][:, c][tris] for c in (0, 1))
    area = 0.5 * np.abs(double_areas(*x.T, *y.T))  # (x, y are gathered copies: double_areas may overwrite them)
    row = (np.asarray(out["triangle_attributes"])[:, 0].astype(np.int64) - 1 if "triangle_attributes" in out
           else np.full(len(tris), -1))
    own = np.where(row >= 0, limits[np.maximum(row, 0)] if limits.size else 0.0, 0.0)
    limit = np.where(own > 0, own, np.inf if max_area is None else max_area)
    return 0.5 * float(np.sum(area / limit))


def triangulate_pslg(
    domain,
    *,
    conforming: bool = False,
    min_angle: float | None = None,
    max_area: float | None = None,
    regional_areas: bool = True,
    convex_hull: bool = False,
    switches: str = "",
) -> Domain:
    """Triangulate a PSLG with Triangle and mark its segments as constrained.

    **Arguments:**

    - `domain`: a `PSLG`, a path to a `.poly` file, or a dict with the keys of
      `PSLG.from_arrays` (`vertices`, `segments`, `holes`, `regions`...).
    - `conforming`: constrained Delaunay (`p`, default) or conforming Delaunay
      (`pD`: Steiner points split the segments until every triangle is Delaunay).
    - `min_angle`: minimum angle in degrees (Triangle's `q`; adds Steiner points).
    - `max_area`: maximum triangle area (Triangle's `a`): sets the point density.
    - `regional_areas`: apply the regions' own maximum areas (`a` without a number).
    - `convex_hull`: triangulate the convex hull too (`c`), for PSLGs whose
      outer boundary is not fully segmented.
    - `switches`: more Triangle switches, e.g. `"Y"` (no Steiner points on
      segments) or `"S100"` (at most 100 Steiner points).

    **Returns:** a `Domain`. Raises `ValueError` for bad input or an empty
    triangulation. Host, not jittable.
    """
    import triangle as tr

    if isinstance(domain, PSLG):
        p = domain
    elif isinstance(domain, dict):
        keys = {"vertices", "segments", "holes", "regions", "vertex_markers", "segment_markers"}
        unknown = set(domain) - keys - {"triangles", "vertex_attributes"}
        if unknown:
            raise ValueError(f"unknown PSLG keys {sorted(unknown)}; use {sorted(keys)}")
        p = PSLG.from_arrays(**{k: domain[k] for k in keys if k in domain})
    else:
        p = read_poly(domain)
    # Triangle runs on coordinates scaled by 2^-k (exact; areas by 2^-2k): its
    # predicates then neither overflow nor underflow, and its output scales back exactly
    k = normalization_exponent(np.concatenate([p.vertices, p.holes, p.regions[:, :2]]))
    if max_area is not None:
        max_area = _positive(max_area, "max_area") * 2.0 ** (-2 * k)
    sw = _switches(
        conforming, convex_hull, min_angle, max_area, regional_areas, p.regions.shape[0] > 0, switches
    )
    ps = p.scaled(-k)
    why = too_big(_expected_points(ps, max_area, regional_areas, convex_hull) or 0)
    if why:
        raise ValueError(f"area constraints: {why} (the domain's area over its maximum triangle areas)")
    out = tr.triangulate(ps.as_triangle_input(), sw)
    out["vertices"] = scaled(out["vertices"], k)
    tris = out.get("triangles")
    if tris is None or len(tris) == 0:
        hint = "" if convex_hull else " (is the outer boundary segmented? try convex_hull=True, lepp --convex-hull)"
        raise ValueError(f"Triangle produced no triangles with switches {sw!r}{hint}")
    try:
        tri = Triangulation.from_arrays(out["vertices"], tris, out["neighbors"])
    except ValueError as e:
        raise ValueError(_added_vertex_named(str(e), p.vertices.shape[0], out["vertices"])) from None
    segs = np.asarray(out.get("segments", np.zeros((0, 2))), dtype=np.int32).reshape(-1, 2)
    smk = np.asarray(out.get("segment_markers", np.zeros(len(segs))), dtype=np.int32).reshape(-1)
    T = tri.num_triangles
    if "triangle_attributes" in out and p.regions.shape[0]:
        attr = np.asarray(out["triangle_attributes"], dtype=np.float64)[:, 0]
    else:
        attr = np.zeros(T)
    if segs.size:
        tri = tri.with_constraints(segs)
    # edges between different attributes (normally segments already; Triangle
    # spreads attributes across unsegmented edges, so this only adds safety)
    return Domain(_attribute_interfaces(tri, attr), segs, smk, attr, p, sw)


def _added_vertex_named(message: str, num_input: int, vertices: np.ndarray) -> str:
    """`message` of a check of Triangle's output, saying so when the vertex it names is one Triangle added.

    Vertex indices `>= num_input` (the PSLG's vertex count) are Triangle's:
    where segments cross, or Steiner points.
    """
    m = re.match(r"vertex (\d+) ", message)
    if m is None or int(m.group(1)) < num_input:
        return message
    v = int(m.group(1))
    x, y = (float(c) for c in vertices[v])
    rest = message[m.end():].split(";")[0]
    return (f"vertex {v} (0-based), which Triangle added at ({x:.17g}, {y:.17g}) where segments cross (the PSLG "
            f"has {num_input} vertices), {rest}: the domain is pinched at that crossing; its parts must meet "
            "along edges, not at one point")


def _attribute_interfaces(tri: Triangulation, attributes: np.ndarray) -> Triangulation:
    """`tri` with every edge between two triangles of different `attributes` (`(T,)`) marked `constrained`."""
    twins = np.asarray(tri.twins)
    h = np.flatnonzero(twins < twins.shape[0])
    diff = h[attributes[h // 3] != attributes[twins[h] // 3]]
    if not diff.size:
        return tri
    con = np.asarray(tri.constrained).copy()
    con[diff] = True
    return dataclasses.replace(tri, constrained=con)


def mesh_domain(domain, repair: str = "max-area", **triangulate_options):
    """Polygon mesh of a PSLG: `triangulate_pslg` then `lepp.mesh`.

    `domain` is a `Domain` (used as is), a `PSLG`, a `.poly` path or a dict;
    `triangulate_options` go to `triangulate_pslg`. Returns `(mesh, domain)`.
    """
    from ..polygons import mesh

    d = domain if isinstance(domain, Domain) else triangulate_pslg(domain, **triangulate_options)
    return mesh(d.triangulation, repair=repair), d
