"""Boundary edges, boundary conditions and data given as constants, callables or vertex arrays (host, NumPy).

A polygon edge is a CSR position `k`: from `verts[k]` to `verts[nxt[k]]`.
An edge that no other polygon has (in either direction) is a boundary
edge: the outer boundary and the boundary of every hole. This needs a
conforming mesh (neighbouring polygons share their vertices); Voronoi cells
are made conforming by `conforming_cells`.
"""

from __future__ import annotations

import numpy as np

from ..polygons import Polygons, polygon_rings

__all__ = ["boundary_edges", "dirichlet_edges", "values_at", "conforming_cells"]


def boundary_edges(verts: np.ndarray, nxt: np.ndarray, num_points: int) -> np.ndarray:
    """`(N,)` bool: polygon edges that no other polygon shares (edge keys sorted once).

    Raises `ValueError` when an edge is used more than twice, or twice in
    the same direction (overlapping or wrongly oriented polygons).
    """
    a = verts.astype(np.int64)
    b = verts[nxt].astype(np.int64)
    key = np.minimum(a, b) * num_points + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    k = key[order]
    new = np.r_[True, k[1:] != k[:-1]]
    group = np.cumsum(new) - 1
    counts = np.bincount(group)
    if counts.size and counts.max() > 2:
        raise ValueError("mesh: an edge is shared by more than two polygons (overlapping polygons)")
    twice = np.flatnonzero(counts[group] == 2)
    pairs = order[twice].reshape(-1, 2)
    if pairs.size and np.any(a[pairs[:, 0]] == a[pairs[:, 1]]):
        raise ValueError("mesh: two polygons run along a shared edge in the same direction (orientation)")
    out = np.zeros(verts.shape[0], dtype=bool)
    out[order[counts[group] == 1]] = True
    return out


def dirichlet_edges(dirichlet_on, boundary: np.ndarray, midpoints) -> np.ndarray:
    """`(N,)` bool Dirichlet edges: `None` -> every boundary edge; a callable of `(M, 2)` boundary-edge
    midpoints -> `(M,)` bool; an `(N,)` bool mask over the polygon edges (CSR positions), used as given
    (it may name interior edges, e.g. constrained segments). `midpoints(ids)`: the `(M, 2)` midpoints
    of the edges `ids` `(M,)` (asked for the boundary edges only, and only for a callable)."""
    if dirichlet_on is None:
        return boundary.copy()
    if callable(dirichlet_on):
        ids = np.flatnonzero(boundary)
        sel = np.asarray(dirichlet_on(midpoints(ids)))
        if sel.shape != ids.shape:
            raise ValueError(f"dirichlet_on: the callable must map (M, 2) edge midpoints to (M,) bool; "
                             f"got shape {sel.shape} for M = {ids.size}")
        out = np.zeros_like(boundary)
        out[ids[sel.astype(bool)]] = True
        return out
    mask = np.asarray(dirichlet_on)
    if mask.shape != boundary.shape or mask.dtype != bool:
        raise ValueError(f"dirichlet_on: give a callable of edge midpoints or an ({boundary.size},) bool mask "
                         f"over the polygon edges; got {mask.dtype} of shape {mask.shape}")
    return mask.copy()


def values_at(data, name: str, at: np.ndarray, from_vertices) -> np.ndarray:
    """Data given as a constant, a callable of points or vertex values, evaluated at `at` `(M, 2)`: `(M,)` float64.

    A callable is called on `at` and must return `(M,)` values; an array
    holds one value per mesh point and goes through `from_vertices(values)`
    (the mean over a polygon or an edge, or the identity). Raises a one-line
    `ValueError` naming the option `name` for a wrong shape or non-finite values.
    """
    M = at.shape[0]
    if callable(data):
        out = np.asarray(data(at), dtype=np.float64)
        if out.shape != (M,):
            raise ValueError(f"{name}: the callable must map (M, 2) points to (M,) values; "
                             f"got shape {out.shape} for M = {M}")
    else:
        arr = np.asarray(data, dtype=np.float64)
        if arr.ndim == 0:
            out = np.full(M, float(arr))
        else:
            out = from_vertices(arr)
    bad = ~np.isfinite(out)
    if bad.any():
        raise ValueError(f"{name}: {int(bad.sum())} of {M} values are not finite")
    return out


def vertex_array(data, name: str, num_points: int) -> np.ndarray:
    """Check that an array holds one float per mesh point, `(V,)` float64."""
    arr = np.asarray(data, dtype=np.float64)
    if arr.shape != (num_points,):
        raise ValueError(f"{name}: an array must hold one value per mesh point, shape ({num_points},); "
                         f"got {arr.shape}")
    return arr


def conforming_cells(cells, tol: float = 1e-9) -> Polygons:
    """Polygons with coincident corners merged into one vertex (e.g. `lepp.voronoi_cells`, whose
    cells each have their own corners), so that neighbouring cells share vertices.

    Corners closer than `tol` times the extent of the points are one vertex
    (pairs found with a k-d tree, merged transitively); a polygon's repeated
    consecutive vertices are dropped. Returns a `Polygons` over the merged
    points (`(V', 2)` float64), the same polygons in the same order.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pts = np.asarray(cells.points, dtype=np.float64)
    off = np.asarray(cells.offsets, dtype=np.int64)
    verts = np.asarray(cells.vertices, dtype=np.int64)
    extent = float(np.ptp(pts, axis=0).max()) if pts.size else 0.0
    pairs = cKDTree(pts).query_pairs(tol * max(extent, np.finfo(float).tiny), output_type="ndarray")
    V = pts.shape[0]
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(V, V))
    _, label = connected_components(graph, directed=False)
    label = label.astype(np.int64)
    merged = np.zeros((label.max() + 1 if V else 0, 2))
    merged[label] = pts  # one representative per group
    new = label[verts]
    _, nxt, _, _, owner = polygon_rings(off)
    keep = new != new[nxt]
    sizes = np.bincount(owner[keep], minlength=off.size - 1)
    return Polygons(merged, np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64), new[keep])
