"""CSR polygons on the host: every polygon `i` is `vertices[offsets[i]:offsets[i + 1]]` (NumPy).

One polygon type for every polygon list: `CSRPolygons` holds what they all
offer (indexing like a NumPy array, sizes, areas, perimeters, centroids,
`to_meshio`); `PolygonMesh`, `Polygons` (read from a file, or a sub-mesh)
and `lepp.studies.VoronoiCells` are dataclasses over it. The helpers: the
cyclic next/previous vertex of every position, ranks inside each polygon,
and shoelace areas that keep their digits far from the origin.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..triangulation import scaled

__all__ = ["CSRPolygons", "Polygons", "polygon_rings", "ranks", "shoelace_areas", "meshio_cell_blocks"]


class CSRPolygons:
    """What every CSR polygon list offers: `PolygonMesh`, polygons read from a file, Voronoi cells.

    A mixin over three attributes: `points` `(V, 2)` float, `offsets`
    `(P + 1,)` int64 and `vertices` `(N,)` int; polygon `i` is
    `vertices[offsets[i]:offsets[i + 1]]`, counter-clockwise.
    """

    points: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray

    @property
    def num_polygons(self) -> int:
        return int(self.offsets.shape[0] - 1)

    @property
    def sizes(self) -> np.ndarray:
        """Number of vertices (= edges) of every polygon, `(P,)` int64."""
        return np.diff(self.offsets)

    def polygon(self, i: int) -> np.ndarray:
        """Vertex ids of polygon `i`, counter-clockwise."""
        return self.vertices[self.offsets[i] : self.offsets[i + 1]]

    def __iter__(self):
        for i in range(self.num_polygons):
            yield self.polygon(i)

    def __len__(self) -> int:
        return self.num_polygons

    def __getitem__(self, key):
        """`m[i]`: polygon `i`'s vertex ids `(k,)` (negative `i` counts from the end);
        `m[slice]`, `m[mask]` (`(P,)` bool) or `m[ids]` (int array): a sub-mesh.

        A sub-mesh is a `Polygons` over the same `points` (vertex ids keep
        their meaning), with the chosen polygons in the order asked for and
        a `polygon` cell data array of their ids here (and the per-polygon
        `cell_data` of this object, chosen alike).
        """
        P = self.num_polygons
        if isinstance(key, (int, np.integer)):
            i = int(key)
            if not -P <= i < P:
                raise IndexError(f"polygon index {i} is out of range for {P} polygons")
            return self.polygon(i % P)
        ids = np.arange(P)[key]  # NumPy's own rules and errors for slices, masks and index arrays
        if ids.ndim != 1:
            raise IndexError(f"index a polygon list with an integer, a slice, a (P,) mask or a 1-D id array, got {key!r}")
        off = np.asarray(self.offsets, dtype=np.int64)
        sizes = off[ids + 1] - off[ids]
        pos = np.repeat(off[ids], sizes) + ranks(sizes)
        data = {k: np.asarray(v)[ids] for k, v in self.polygon_data().items()}
        data["polygon"] = ids
        return Polygons(np.asarray(self.points), np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
                        np.asarray(self.vertices)[pos], data)

    def polygon_data(self) -> dict:
        """Per-polygon arrays, `{name: (P,) array}`: what sub-meshes, `to_meshio` and
        `lepp.write_mesh` carry along (a `PolygonMesh`: `region`, `tips_repaired`;
        a `Polygons`: its `cell_data`)."""
        return dict(getattr(self, "cell_data", None) or {})

    def __repr__(self) -> str:
        extra = "".join(f", {k}={v!r}" for k, v in self._repr_fields().items())
        return f"{type(self).__name__}({self.num_polygons} polygons, {np.asarray(self.points).shape[0]} points{extra})"

    def _repr_fields(self) -> dict:
        return {}

    def areas(self) -> np.ndarray:
        """Shoelace area of every polygon, `(P,)` float64 (`shoelace_areas`: relative to each
        polygon's first vertex, so it keeps its digits far from the origin)."""
        if not np.asarray(self.vertices).size:
            return np.zeros(self.num_polygons)
        return shoelace_areas(self.points, self.offsets, self.vertices)

    def perimeters(self) -> np.ndarray:
        """Sum of the edge lengths of every polygon, `(P,)` float64 (points scaled by a power
        of two for the arithmetic, so extreme scales neither overflow nor underflow)."""
        pts, k = _unit_scaled(self.points)
        off = np.asarray(self.offsets, dtype=np.int64)
        verts = np.asarray(self.vertices)
        pos, nxt, _, _, owner = polygon_rings(off)
        d = pts[verts[nxt]] - pts[verts[pos]]
        return scaled(np.bincount(owner, weights=np.hypot(d[:, 0], d[:, 1]), minlength=off.size - 1), k)

    def centroids(self) -> np.ndarray:
        """Area centroid of every polygon, `(P, 2)` float64 (NaN for a polygon of zero area).

        Computed relative to each polygon's first vertex, as `areas`, so it
        keeps its digits far from the origin.
        """
        pts, k = _unit_scaled(self.points)
        off = np.asarray(self.offsets, dtype=np.int64)
        verts = np.asarray(self.vertices)
        P = off.size - 1
        pos, nxt, _, first, owner = polygon_rings(off)
        r = pts[verts[first]]
        p = pts[verts[pos]] - r
        q = pts[verts[nxt]] - r
        cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
        a6 = 3 * np.bincount(owner, weights=cross, minlength=P)  # 6 x the area
        cx = np.bincount(owner, weights=(p[:, 0] + q[:, 0]) * cross, minlength=P)
        cy = np.bincount(owner, weights=(p[:, 1] + q[:, 1]) * cross, minlength=P)
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.column_stack([cx, cy]) / a6[:, None]
        return scaled(c + (r[off[:-1]] if P and verts.size else np.zeros((P, 2))), k)

    def to_meshio(self, cell_data: dict | None = None):
        """A `meshio.Mesh` of polygon cells (grouped by size, in blocks), points with z = 0.

        `cell_data`: `{name: (P,) array}` to attach (default: this object's
        per-polygon data, if any); each is split into the blocks. Write it
        with `mesh.write("out.vtu")`, or use `lepp.write_mesh`, which also
        writes the quality metrics.
        """
        import meshio

        data = self.polygon_data() if cell_data is None else dict(cell_data)
        blocks, parts = meshio_cell_blocks(self.offsets, self.vertices)
        pts = np.asarray(self.points, dtype=np.float64)
        return meshio.Mesh(np.column_stack([pts, np.zeros(pts.shape[0])]),
                           [meshio.CellBlock("polygon", b) for b in blocks],
                           cell_data={k: [np.asarray(v)[sel] for sel in parts] for k, v in data.items()})


@dataclasses.dataclass(frozen=True, repr=False)
class Polygons(CSRPolygons):
    """A polygon list of NumPy arrays: read from a file, or a sub-mesh of another (`m[mask]`).

    - `points`: `(V, 2)` float64.
    - `offsets`: `(P + 1,)` int64, `vertices`: `(N,)` int32 or int64: CSR
      polygons as in `PolygonMesh` (counter-clockwise when made by lepp).
    - `cell_data`: `{name: (P,) array}` per polygon (may be empty).
    """

    points: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    cell_data: dict = dataclasses.field(default_factory=dict)

    def _repr_fields(self) -> dict:
        return {"cell_data": sorted(self.cell_data)} if self.cell_data else {}


def _unit_scaled(points) -> tuple[np.ndarray, int]:
    """`points` as float64 scaled by `2^-k` to `|coordinate| < 1` (exact), and `k`.

    The `k` of `lepp.triangulation.normalization_exponent`, without its range
    check: reported geometry is computed for any polygons, also ones no
    triangulation made.
    """
    pts = np.asarray(points).astype(np.float64, copy=False)
    k = int(np.frexp(np.abs(pts).max(initial=0.0))[1])
    return scaled(pts, -k), k


def meshio_cell_blocks(offsets, vertices) -> tuple[list, list]:
    """CSR polygons as meshio's equal-size blocks: `(blocks, parts)`, where `blocks[b]` is a
    `(n_b, k_b)` int64 array of vertex ids and `parts[b]` the `(n_b,)` polygon ids it holds
    (increasing sizes `k_b`; polygon order kept within a block)."""
    off = np.asarray(offsets, dtype=np.int64)
    verts = np.asarray(vertices, dtype=np.int64)
    sizes = np.diff(off)
    blocks, parts = [], []
    for k in np.unique(sizes).tolist():
        sel = np.flatnonzero(sizes == k)
        blocks.append(verts[off[sel][:, None] + np.arange(k)[None, :]])
        parts.append(sel)
    return blocks, parts


def polygon_rings(offsets: np.ndarray, which: np.ndarray | None = None):
    """Vertex positions of CSR polygons with their cyclic neighbours (host, NumPy).

    **Arguments:** `offsets` `(P + 1,)` int64; `which` optional `(Q,)` int64
    polygon ids (default: all, in order).

    **Returns:** `(pos, nxt, prv, first, owner)`, each `(M,)` int64 over the
    `M` vertices of the polygons `which`, polygon after polygon: `pos`,
    `nxt`, `prv` and `first` are positions into the CSR `vertices` array
    (the vertex itself, the next and previous one of its polygon,
    cyclically, and its polygon's first vertex); `owner` is the index of its
    polygon in `which` (`0..Q-1`). Without `which`, `pos` is `arange(N)`.
    """
    if which is None:
        starts = offsets[:-1]
        sizes = np.diff(offsets)
        pos = np.arange(offsets[-1], dtype=np.int64)
    else:
        starts = offsets[which]
        sizes = offsets[which + 1] - starts
        pos = np.repeat(starts, sizes) + ranks(sizes)
    first = np.repeat(starts, sizes)
    last = first + np.repeat(sizes, sizes) - 1
    nxt = np.where(pos == last, first, pos + 1)
    prv = np.where(pos == first, last, pos - 1)
    owner = np.repeat(np.arange(sizes.size, dtype=np.int64), sizes)
    return pos, nxt, prv, first, owner


def ranks(sizes: np.ndarray) -> np.ndarray:
    """`[0, 1, .., sizes[0]-1, 0, 1, .., sizes[1]-1, ...]`, int64."""
    return np.arange(int(sizes.sum()), dtype=np.int64) - np.repeat(np.cumsum(sizes) - sizes, sizes)


def shoelace_areas(pts, off, verts, which=None) -> np.ndarray:
    """Signed shoelace areas of CSR polygons in float64, relative to each polygon's first vertex (host).

    **Arguments:** `pts` `(V, 2)` float (float32 is widened exactly);
    `off` `(P + 1,)` int64; `verts` `(N,)` int; `which` optional `(Q,)`
    int64 polygon ids (default: all).

    **Returns:** `(Q,)` float64 (`(P,)` without `which`), positive for
    counter-clockwise polygons. Every cross product is taken of the
    differences `p_i - p_0`, `p_{i+1} - p_0`, which are exact for vertices
    within a factor of 2 of each other (Sterbenz), so the area keeps its
    digits far from the origin. The products are taken of the points scaled
    by a power of two to `|coordinate| < 1` and scaled back (exact): at
    extreme scales an area beyond float64's range is `inf` or 0, never NaN.
    """
    pts, k = _unit_scaled(pts)
    off = np.asarray(off, dtype=np.int64)
    which = None if which is None else np.asarray(which, dtype=np.int64)
    pos, nxt, _, first, owner = polygon_rings(off, which)
    r = pts[verts[first]]
    p = pts[verts[pos]] - r
    q = pts[verts[nxt]] - r
    Q = off.size - 1 if which is None else which.size
    return scaled(0.5 * np.bincount(owner, weights=p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1], minlength=Q), 2 * k)
