"""CSR polygons on the host: every polygon `i` is `vertices[offsets[i]:offsets[i + 1]]` (NumPy).

The helpers every CSR polygon list shares (meshes, polygons read from files,
Voronoi cells): the cyclic next/previous vertex of every position, ranks
inside each polygon, and shoelace areas that keep their digits far from the
origin.
"""

from __future__ import annotations

import numpy as np

from ..triangulation import scaled

__all__ = ["CSRPolygons", "polygon_rings", "ranks", "shoelace_areas"]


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

    def areas(self) -> np.ndarray:
        """Shoelace area of every polygon, `(P,)` float64 (`shoelace_areas`: relative to each
        polygon's first vertex, so it keeps its digits far from the origin)."""
        if not np.asarray(self.vertices).size:
            return np.zeros(self.num_polygons)
        return shoelace_areas(self.points, self.offsets, self.vertices)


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
    pts = np.asarray(pts).astype(np.float64, copy=False)
    k = int(np.frexp(np.abs(pts).max(initial=0.0))[1])
    pts = scaled(pts, -k)
    off = np.asarray(off, dtype=np.int64)
    which = None if which is None else np.asarray(which, dtype=np.int64)
    pos, nxt, _, first, owner = polygon_rings(off, which)
    r = pts[verts[first]]
    p = pts[verts[pos]] - r
    q = pts[verts[nxt]] - r
    Q = off.size - 1 if which is None else which.size
    return scaled(0.5 * np.bincount(owner, weights=p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1], minlength=Q), 2 * k)
