"""Voronoi cells clipped to a convex domain, for comparison with the polygon mesh.

The paper (Section 4) compares its meshes with Voronoi meshes of the same
points: "the Voronoi meshes contain 3 times more polygons". Here the diagram
comes from `scipy.spatial.Voronoi` (Qhull) and every cell is clipped to a
convex domain: the convex hull of the points (the domain the polygon mesh
covers) or the unit square (where random points are drawn).

Cells that lie inside the domain are taken from Qhull as they are. The others
(unbounded, or with a corner outside the domain) are rebuilt exactly as the
domain polygon clipped by the bisector half-planes of the site's Voronoi
neighbours (`ridge_points`); that is only the cells along the domain border,
about `O(sqrt(n))` of them, so a Python loop over them is cheap.

Qhull and the clipping work on coordinates about the domain's bounding-box
centre (the corners are shifted back at the end), so cells far from the origin
(UTM-like coordinates) keep their digits. Everything here runs on the host
(NumPy + SciPy); nothing is jittable.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..polygons import CSRPolygons, ranks, shoelace_areas

__all__ = ["VoronoiCells", "voronoi_cells", "unit_square"]


def unit_square() -> np.ndarray:
    """The unit square `[0, 1]^2` as a counter-clockwise `(4, 2)` float64 polygon."""
    return np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


@dataclasses.dataclass(frozen=True, repr=False)
class VoronoiCells(CSRPolygons):
    """Voronoi cells of `n` sites clipped to a convex domain (NumPy arrays).

    Laid out like a polygon mesh, so `lepp.plot_mesh` and the polygon
    statistics take it as it is:

    - `sites`: `(n, 2)` float64, the input points; cell `i` belongs to site `i`.
    - `points`: `(N, 2)` float64, the cell corners, cell by cell (corners are
      not shared between cells: a corner made by clipping is computed once per
      cell).
    - `offsets`: `(n + 1,)` int64 and `vertices`: `(N,)` int64 (`arange(N)`):
      cell `i` is `points[vertices[offsets[i]:offsets[i + 1]]]`,
      counter-clockwise, convex.
    - `ridges`: `(R, 2)` int64, pairs of sites whose unclipped cells share an
      edge (Qhull's `ridge_points`; the Delaunay edges). Cells that share an
      edge inside the domain are among these pairs.
    - `domain`: `(D, 2)` float64, the clipping polygon, counter-clockwise.
    - `num_clipped`: how many cells were rebuilt by clipping.
    """

    sites: np.ndarray
    points: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    ridges: np.ndarray
    domain: np.ndarray
    num_clipped: int

    @property
    def num_cells(self) -> int:
        return self.num_polygons

    def cell(self, i: int) -> np.ndarray:
        """Corner coordinates `(k, 2)` of cell `i`, counter-clockwise."""
        return self.points[self.polygon(i)]


def _shoelace(xy: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Signed area of CSR polygons given by corner coordinates `xy` `(N, 2)` (every polygon non-empty)."""
    P = offsets.shape[0] - 1
    if P == 0 or xy.shape[0] == 0:
        return np.zeros(P)
    return shoelace_areas(xy, np.asarray(offsets, dtype=np.int64), np.arange(xy.shape[0]), np.arange(P))


def _as_domain(domain, sites: np.ndarray) -> np.ndarray:
    """The clipping polygon as a CCW `(D, 2)` float64 array; `ValueError` if not convex."""
    from scipy.spatial import ConvexHull

    if isinstance(domain, str):
        if domain == "hull":  # counter-clockwise in 2-D; Qhull sees coordinates about the sites' bbox centre
            return sites[ConvexHull(sites - _bbox_centre(sites)).vertices]
        if domain in ("square", "unit-square"):
            return unit_square()
        raise ValueError(f"unknown domain {domain!r}; use 'hull', 'square' or a (D, 2) convex polygon")
    poly = np.asarray(domain, dtype=np.float64)
    if poly.ndim != 2 or poly.shape[1] != 2 or poly.shape[0] < 3:
        raise ValueError(f"domain must be a (D, 2) polygon with D >= 3, got shape {poly.shape}")
    if not np.isfinite(poly).all():
        raise ValueError("domain has non-finite coordinates")
    area = _shoelace(poly, np.array([0, poly.shape[0]]))[0]
    if area == 0:
        raise ValueError("domain polygon has zero area")
    if area < 0:
        poly = poly[::-1].copy()
    e = np.roll(poly, -1, axis=0) - poly
    turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    if (turn < -1e-12 * np.abs(e).max() ** 2).any():
        raise ValueError("domain polygon must be convex")
    return poly


def _inside(xy: np.ndarray, poly: np.ndarray, tol: float) -> np.ndarray:
    """`(N,)` bool: points of `xy` inside (or on) the convex CCW polygon `poly`."""
    ok = np.ones(xy.shape[0], dtype=bool)
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        e = b - a
        ok &= e[0] * (xy[:, 1] - a[1]) - e[1] * (xy[:, 0] - a[0]) >= -tol * np.hypot(*e)
    return ok


def _clip(poly: list, nx: float, ny: float, c: float) -> list:
    """Sutherland-Hodgman: the part of convex `poly` (list of `(x, y)`) with `nx x + ny y <= c`."""
    d = [nx * x + ny * y - c for x, y in poly]
    if all(v <= 0 for v in d):
        return poly
    out = []
    k = len(poly)
    for i in range(k):
        j = (i + 1) % k
        if d[i] <= 0:
            out.append(poly[i])
        if (d[i] <= 0) != (d[j] <= 0):
            t = d[i] / (d[i] - d[j])
            (x0, y0), (x1, y1) = poly[i], poly[j]
            out.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0)))
    return out


def _dedupe(poly: list, tol: float) -> list:
    """Drop corners closer than `tol` to the previous one (cyclically)."""
    out = []
    for p in poly:
        if not out or abs(p[0] - out[-1][0]) > tol or abs(p[1] - out[-1][1]) > tol:
            out.append(p)
    while len(out) > 1 and abs(out[0][0] - out[-1][0]) <= tol and abs(out[0][1] - out[-1][1]) <= tol:
        out.pop()
    return out


def voronoi_cells(points, domain="hull") -> VoronoiCells:
    """Voronoi cells of `points` clipped to a convex domain.

    **Arguments:**

    - `points`: `(n, 2)` float, distinct sites (`n >= 3`, not all collinear).
    - `domain`: `"hull"` (the convex hull of the points, the domain of their
      Delaunay triangulation and polygon mesh), `"square"` (the unit square;
      every point must lie in it) or a `(D, 2)` convex polygon containing
      every point.

    **Returns:** a `VoronoiCells`. Not jittable (SciPy/Qhull and a host loop
    over the cells on the domain border).
    """
    from scipy.spatial import Voronoi

    sites = np.asarray(points, dtype=np.float64)
    if sites.ndim != 2 or sites.shape[1] != 2:
        raise ValueError(f"points must have shape (n, 2), got {sites.shape}")
    if sites.shape[0] < 3:
        raise ValueError(f"need at least 3 points, got {sites.shape[0]}")
    if not np.isfinite(sites).all():
        raise ValueError("points contain non-finite coordinates")
    poly = _as_domain(domain, sites)
    scale = float(max(np.ptp(poly, axis=0).max(), np.ptp(sites, axis=0).max()))
    tol = 1e-12 * scale
    if not _inside(sites, poly, tol).all():
        raise ValueError("every point must lie inside the domain")
    # everything below works about the domain's bbox centre (exact differences for nearby points),
    # so that Qhull and the clipping keep their digits far from the origin; corners are shifted back last
    origin = _bbox_centre(poly)
    local, local_poly = sites - origin, poly - origin
    vor = Voronoi(local)
    n = sites.shape[0]

    # Qhull's regions as CSR over its vertex array (-1 = the vertex at infinity)
    regions = vor.regions
    reg_len = np.fromiter((len(r) for r in regions), dtype=np.int64, count=len(regions))
    reg_flat = np.fromiter((v for r in regions for v in r), dtype=np.int64, count=int(reg_len.sum()))
    reg_off = np.concatenate([[0], np.cumsum(reg_len)])
    which = np.asarray(vor.point_region, dtype=np.int64)
    size = reg_len[which]
    ids = reg_flat[np.repeat(reg_off[which], size) + ranks(size)]

    # finite cells (no vertex at infinity) as counter-clockwise corner lists
    owner = np.repeat(np.arange(n), size)
    finite = (size >= 3) & (np.bincount(owner, weights=ids < 0, minlength=n) == 0)
    fin_xy = vor.vertices[ids[np.repeat(finite, size)]]
    fin_off = np.concatenate([[0], np.cumsum(size[finite])])
    if fin_xy.shape[0]:
        cw = _shoelace(fin_xy, fin_off) < 0
        idx = np.arange(fin_xy.shape[0])
        seg = np.repeat(np.arange(fin_off.size - 1), np.diff(fin_off))
        idx = np.where(np.repeat(cw, np.diff(fin_off)), fin_off[seg] + fin_off[seg + 1] - 1 - idx, idx)
        fin_xy = fin_xy[idx]
    # domain edges each finite cell crosses (a corner on their outer side)
    fin_owner = np.repeat(np.arange(fin_off.size - 1), np.diff(fin_off))
    crossed = np.zeros((fin_off.size - 1, poly.shape[0]), dtype=bool)
    for e, (p0, p1) in enumerate(zip(local_poly, np.roll(local_poly, -1, axis=0))):
        d = p1 - p0
        out = d[0] * (fin_xy[:, 1] - p0[1]) - d[1] * (fin_xy[:, 0] - p0[0]) < -tol * np.hypot(*d)
        crossed[:, e] = np.bincount(fin_owner, weights=out, minlength=fin_off.size - 1) > 0
    fin_ids = np.flatnonzero(finite)
    good = np.zeros(n, dtype=bool)
    good[fin_ids[~crossed.any(axis=1)]] = True

    # neighbours of every site (CSR) from the ridges
    ridges = np.asarray(vor.ridge_points, dtype=np.int64)
    a = np.concatenate([ridges[:, 0], ridges[:, 1]])
    b = np.concatenate([ridges[:, 1], ridges[:, 0]])
    order = np.argsort(a, kind="stable")
    nb = b[order]
    nb_off = np.concatenate([[0], np.cumsum(np.bincount(a, minlength=n))])

    counts = np.zeros(n, dtype=np.int64)
    counts[good] = size[good]
    keep = good[fin_ids]
    keep_xy = fin_xy[np.repeat(keep, np.diff(fin_off))]
    clipped = np.flatnonzero(~good)
    slot = np.full(n, -1, dtype=np.int64)
    slot[fin_ids] = np.arange(fin_ids.size)
    dom = [tuple(p) for p in local_poly.tolist()]
    edges = [(float(q[1] - p[1]), float(p[0] - q[0]), float((q[1] - p[1]) * p[0] - (q[0] - p[0]) * p[1]))
             for p, q in zip(local_poly, np.roll(local_poly, -1, axis=0))]
    extra = {}
    for i in clipped.tolist():
        k = slot[i]
        if k >= 0:  # a bounded cell: clip it by the domain edges it crosses
            cell = [tuple(c) for c in fin_xy[fin_off[k] : fin_off[k + 1]].tolist()]
            for e in np.flatnonzero(crossed[k]).tolist():
                cell = _clip(cell, *edges[e])
                if not cell:
                    break
        else:  # unbounded: the domain clipped by the bisectors with every Voronoi neighbour
            px, py = local[i]
            cell = dom
            for j in nb[nb_off[i] : nb_off[i + 1]].tolist():
                qx, qy = local[j]
                cell = _clip(cell, qx - px, qy - py, 0.5 * (qx * qx + qy * qy - px * px - py * py))
                if not cell:
                    break
        cell = _dedupe(cell, tol)
        extra[i] = cell
        counts[i] = len(cell)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    xy = np.empty((int(offsets[-1]), 2), dtype=np.float64)
    if keep_xy.shape[0]:
        dst = np.repeat(offsets[:-1][good], size[good]) + ranks(size[good])
        xy[dst] = keep_xy
    for i, cell in extra.items():
        if cell:
            xy[offsets[i] : offsets[i + 1]] = cell
    xy += origin
    return VoronoiCells(
        sites=sites,
        points=xy,
        offsets=offsets,
        vertices=np.arange(xy.shape[0], dtype=np.int64),
        ridges=ridges,
        domain=poly,
        num_clipped=int(clipped.size),
    )


def _bbox_centre(xy: np.ndarray) -> np.ndarray:
    """Centre of the bounding box of `(N, 2)` float64 points, `(2,)` float64: the local origin."""
    return 0.5 * (xy.min(axis=0) + xy.max(axis=0))
