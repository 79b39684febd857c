"""The `Triangulation` type: points, counter-clockwise triangles and half-edge twins.

Half-edge `h = 3 t + j` runs from `triangles[t, j]` to `triangles[t, (j + 1) % 3]`.
`twins[h]` is the opposite half-edge, or the sentinel `3 T` on the boundary (a
positive out-of-range index, so gathers with `mode="fill"` and scatters drop it).

Everything in this module runs on the host with NumPy: validation, orientation,
twin construction (by sorting edge keys) and the Delaunay builders. On large
inputs `from_arrays` builds the twins in a second thread beside its other
checks (`lepp._accel._threads`).
"""

from __future__ import annotations

import dataclasses
import os
import sys
from typing import Literal

import jax
import numpy as np

from .._accel import Beside, aligned_copy, aligned_empty, blocks, halves, padded, side_by_side, slab_order
from ._exact import fix_orientations, normalization_exponent, normalized_points, scaled
from ._half_edges import next_half_edge, prev_half_edge

__all__ = ["Triangulation"]


def as_points(points) -> np.ndarray:
    """Validated `(V, 2)` float32/float64 copy of `points` (never a view of the caller's array)."""
    pts = np.asarray(points)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must have shape (V, 2), got {pts.shape}")
    kind = pts.dtype.kind
    if kind == "c":
        raise ValueError(f"points must be real numbers, got dtype {pts.dtype}")
    if kind not in "iuf":  # bool, object, strings, dates, timedeltas
        raise ValueError(f"points must be numeric, got dtype {pts.dtype}")
    if pts.shape[0] < 3:
        raise ValueError(f"need at least 3 points, got {pts.shape[0]}")
    if not np.isfinite(pts).all():  # (all(axis=1) is much slower: only to explain)
        bad = ~np.isfinite(pts).all(axis=1)
        idx = np.flatnonzero(bad)
        raise ValueError(
            f"points contain non-finite coordinates (NaN or inf) at {idx.size} index(es), "
            f"first: {idx[:5].tolist()}"
        )
    # one copy, cast on the way (float32 kept, other types become float64)
    return aligned_copy(pts, pts.dtype if pts.dtype in (np.float32, np.float64) else np.float64)


def _geometry(pts: np.ndarray) -> np.ndarray:
    """The float64 points topology is decided from: `pts` exactly scaled by a power of two
    (`normalized_points`: no overflow or underflow in the predicates, `lepp.analysis.longest_edges_exact`);
    `pts` itself when that scaling is the identity. Read-only."""
    return normalized_points(pts, copy=False)


def _check_not_collinear(pts: np.ndarray) -> None:
    """Raise `ValueError` if the points coincide or lie on one line (to `1e-14` of their extent squared).

    The line runs from the first point to the one farthest from it; passes
    in blocks (`lepp._accel.blocks`), and the second stops at the first block
    with a point off the line (the usual case: the first one).
    """
    x0, y0 = float(pts[0, 0]), float(pts[0, 1])

    def offsets(s):
        return pts[s, 0].astype(np.float64) - x0, pts[s, 1].astype(np.float64) - y0

    far, far_d2, scale = 0, -1.0, 0.0
    for s in blocks(pts.shape[0]):
        dx, dy = offsets(s)
        d2 = dx * dx + dy * dy
        i = int(np.argmax(d2))
        if d2[i] > far_d2:
            far, far_d2 = s.start + i, float(d2[i])
        scale = max(scale, float(np.abs(dx).max()), float(np.abs(dy).max()))
    fx, fy = float(pts[far, 0]) - x0, float(pts[far, 1]) - y0
    if fx == 0 and fy == 0:
        raise ValueError("all points coincide: cannot triangulate")
    for s in blocks(pts.shape[0]):
        dx, dy = offsets(s)
        if np.abs(dx * fy - dy * fx).max() > 1e-14 * scale**2:
            return
    raise ValueError("all points are collinear: cannot triangulate")


def _check_unique(pts: np.ndarray) -> None:
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    s = pts[order]
    same = (s[1:] == s[:-1]).all(axis=1)
    if same.any():
        k = int(np.flatnonzero(same)[0])
        i, j = sorted((int(order[k]), int(order[k + 1])))
        raise ValueError(
            f"duplicate points: {int(same.sum())} repeated, first at indices {i} and {j} "
            f"({s[k].tolist()})"
        )


def _check_point_set(pts: np.ndarray) -> None:
    """The check `from_points` runs before triangulating (host).

    Duplicates are found after triangulating (`_check_all_used`): both
    triangulators leave a repeated point out, and a bincount is much cheaper
    than sorting the points.
    """
    _check_not_collinear(pts)


def used_points(triangles: np.ndarray, num_points: int, valid: np.ndarray | None = None) -> np.ndarray:
    """`(V,)` bool: True for the points that are a corner of some (valid) triangle (host).

    `triangles` `(T, 3)` indices in `[0, num_points)`; `valid` `(T,)` bool or
    None (all). Marked in blocks (`lepp._accel.blocks`), without the `(3T,)`
    copies a mask and a bincount would make.
    """
    used = np.zeros(num_points, dtype=bool)
    for s in blocks(triangles.shape[0]):
        t = triangles[s] if valid is None else triangles[s][valid[s]]
        used[t.reshape(-1)] = True
    return used


def _check_all_used(pts: np.ndarray, tris: np.ndarray, neighbors: np.ndarray, method: str) -> None:
    """Raise `ValueError` if some point is not a vertex of the Delaunay triangulation.

    A triangulated disk with `V` vertices, `h` of them (and `h` edges) on its
    boundary, has `T = 2V - h - 2` triangles (Euler): when the counts of the
    triangulator's output add up for all the points, every point is used,
    and only otherwise are they counted one by one.
    """
    V = pts.shape[0]
    if tris.shape[0] + np.count_nonzero(np.asarray(neighbors) < 0) + 2 == 2 * V:
        return
    used = used_points(np.asarray(tris), V)
    if used.all():
        return
    _check_unique(pts)  # names the duplicates, the usual cause
    name = "Triangle" if method == "triangle" else "Qhull"
    raise ValueError(
        f"{name} left {int((~used).sum())} point(s) out of the triangulation "
        "(nearly coincident points?)"
    )


def _renumbered(order: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """`order.take(tris)` as a 64-byte aligned `(T, 3)` int32 array, in blocks: their `intp` copies
    of the indices stay small (one of all `3T` would be faulted in first)."""
    out = aligned_empty(tris.shape, np.int32)
    for s in blocks(tris.shape[0]):
        np.take(order, tris[s], out=out[s])
    return out


def _delaunay(pts: np.ndarray, method: str) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangles and neighbours (`-1` on the boundary) of a checked point set.

    `pts` `(V, 2)` float64, normalised (`lepp.triangulation.normalized_points`):
    Triangle's exact predicates then neither overflow nor underflow.
    Triangle's triangles come as a 64-byte aligned `(T, 3)` int32 array of
    our own (mapped back from `slab_order` in blocks).
    """
    p64 = np.ascontiguousarray(pts, dtype=np.float64)
    if method == "triangle":
        import triangle as tr

        order = slab_order(p64[:, 0])  # the same triangles, sooner (lepp._accel._order)
        # n: neighbours; N, B: no copy of the vertices and their markers back (a duplicate point stays in
        # Triangle's numbering, unused by any triangle: `_check_all_used` names it)
        out = tr.triangulate({"vertices": p64 if order is None else p64.take(order, axis=0)}, "nQNB")
        tris = aligned_copy(out["triangles"], np.int32) if order is None else _renumbered(order, out["triangles"])
        del order
        _check_all_used(pts, tris, out["neighbors"], method)
        return tris, out["neighbors"]
    if method == "scipy":
        from scipy.spatial import Delaunay

        d = Delaunay(p64)
        _check_all_used(pts, d.simplices, d.neighbors, method)
        return d.simplices, d.neighbors
    raise ValueError(f"unknown triangulation method {method!r}; use 'triangle' or 'scipy'")


def _columns(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The points' x and y as two contiguous `(V,)` float64 arrays, for `_corner_coordinates`."""
    return np.ascontiguousarray(pts[:, 0], dtype=np.float64), np.ascontiguousarray(pts[:, 1], dtype=np.float64)


def _corner_coordinates(columns: tuple[np.ndarray, np.ndarray], tris: np.ndarray) -> tuple[np.ndarray, ...]:
    """`(xa, xb, xc, ya, yb, yc)`: the corners' coordinates, six `(T,)` float64 arrays (host).

    x and y are gathered apart with `take` from `columns` (`_columns`: made
    once, not per block) (faster than `pts[tris]`, docs/performance.md),
    without bounds checks (`mode="clip"`: the indices were checked).
    """
    x, y = columns
    cols = [tris[:, c].astype(np.intp) for c in range(3)]
    return tuple(x.take(c, mode="clip") for c in cols) + tuple(y.take(c, mode="clip") for c in cols)


def double_areas(xa, xb, xc, ya, yb, yc) -> np.ndarray:
    """Twice the signed area from `_corner_coordinates`; overwrites `xb, xc, yb, yc` (in place:
    half the time of the expression with temporaries)."""
    xb -= xa
    xc -= xa
    yb -= ya
    yc -= ya
    xb *= yc
    yb *= xc
    xb -= yb
    return xb


def _signed_double_areas(pts: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Twice the signed area of every triangle, float64 (host)."""
    return double_areas(*_corner_coordinates(_columns(pts), tris))


def _ray_hits(tris: np.ndarray, ys) -> np.ndarray:
    """The vertices whose corner wedge the ray `+x` from the vertex crosses, one entry per crossing.

    `ys`: the corners' y, as `_corner_coordinates` gives them. Corner `j`'s
    wedge runs counter-clockwise from the next vertex `u` to the previous
    vertex `w`; it crosses the ray iff `u_y <= y < w_y`. Counted per vertex
    (`np.bincount`), around an interior vertex of an embedded triangulation
    this is its winding number, 1.
    """
    return np.concatenate([tris[:, j][(ys[(j + 1) % 3] <= ys[j]) & (ys[(j + 2) % 3] > ys[j])] for j in range(3)])


def _corner_scan(geo: np.ndarray, columns, tris: np.ndarray, crossings: bool,
                 areas: bool = True) -> tuple[np.ndarray | None, np.ndarray | None]:
    """`(area2, crossings)`, in blocks, each if asked (else None): doubled signed areas `(T,)` float64
    (exact signs where float64 is unsure, `fix_orientations`) and the ray crossings per vertex `(V,)`
    (`_ray_hits`). `columns`: `_columns(geo)`."""
    area2 = np.empty(tris.shape[0]) if areas else None
    hits = []
    for s in blocks(tris.shape[0]):
        corners = _corner_coordinates(columns, tris[s])
        if crossings:
            hits.append(_ray_hits(tris[s], corners[3:]))
        if areas:
            area2[s] = double_areas(*corners)
    if areas:
        fix_orientations(geo, tris, area2)
    return area2, (np.bincount(np.concatenate(hits), minlength=geo.shape[0]) if crossings else None)


def _as_triangles(triangles, num_points: int) -> np.ndarray:
    """Validated `(T, 3)` int32 copy of `triangles` (never a view of the caller's array)."""
    tris = np.asarray(triangles)
    if tris.ndim != 2 or tris.shape[1] != 3:
        raise ValueError(f"triangles must have shape (T, 3), got {tris.shape}")
    if tris.shape[0] == 0:
        raise ValueError("triangulation has no triangles")
    kind = tris.dtype.kind
    if kind == "f":  # integral floats are accepted (range-checked below, cast in the one copy)
        with np.errstate(invalid="ignore"):
            frac = np.fmod(tris, 1)  # NaN for NaN and inf
        if not (frac == 0).all():
            v = tris.reshape(-1)[np.flatnonzero(frac.reshape(-1) != 0)[0]]
            raise ValueError(f"triangles must hold integer vertex indices, got {float(v)!r}")
    elif kind not in "iu":  # bool, complex, object, strings, timedeltas
        raise ValueError(f"triangles must hold integer vertex indices, got dtype {tris.dtype}")
    lo, hi = int(tris.min()), int(tris.max())
    if lo < 0 or hi >= num_points:
        raise ValueError(
            f"triangle vertex indices out of range: found [{lo}, {hi}], valid [0, {num_points - 1}]"
        )
    if num_points > np.iinfo(np.int32).max // 4:
        raise ValueError("too many points for int32 indices")
    tris = aligned_copy(tris, np.int32)
    rep = (tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])
    if rep.any():
        t = int(np.flatnonzero(rep)[0])
        raise ValueError(
            f"degenerate triangles: {int(rep.sum())} repeat a vertex, first: triangle {t} = "
            f"{tris[t].tolist()}"
        )
    return tris


def _orient_ccw(tris: np.ndarray, area2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flip clockwise triangles; reject zero-area ones. Returns (triangles, flipped mask)."""
    zero = area2 == 0
    if zero.any():
        t = int(np.flatnonzero(zero)[0])
        raise ValueError(
            f"degenerate triangles: {int(zero.sum())} have zero area (collinear vertices), "
            f"first: triangle {t} = {tris[t].tolist()}"
        )
    cw = area2 < 0
    if cw.any():
        tris = aligned_copy(tris)
        tris[cw, 1], tris[cw, 2] = tris[cw, 2].copy(), tris[cw, 1].copy()
    return tris, cw


def _half_edge_endpoints(tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Origins and targets of all half-edges, shape (3T,), in half-edge order."""
    a = tris.reshape(-1)
    b = np.empty_like(a)  # 1-D copies, faster than a (T, 3) block assignment (docs/performance.md)
    b[:-1] = a[1:]
    b[2::3] = a[0::3]
    return a, b


def _sorted_edge_pairs(a: np.ndarray, b: np.ndarray, num_points: int):
    """Sort half-edges `a -> b` by undirected edge key `min * V + max`; compare neighbours.

    **Returns:** `(order, same, clash)`: `order` `(3T,)` the half-edge at
    each sorted position; `same` `(3T - 1,)` bool, positions `i` and `i + 1`
    hold one edge; `clash` `(3T - 1,)` bool, they hold one edge in the same
    direction (overlapping or inconsistently oriented triangles).

    When key, direction bit and half-edge id fit together in 64 bits (V up to
    about 1.4e6 at T = 2V), they are packed into one uint64 and sorted with
    `np.sort`, which NumPy vectorises (AVX-512/AVX2 where present): much faster
    than `argsort`. Neighbours are then compared by one XOR of the packed
    words: below `2^hb` the key and direction agree, below `2^(hb+1)` the key.
    """
    nh = a.shape[0]
    hb = max(int(nh - 1).bit_length(), 1)
    if (num_points * num_points - 1).bit_length() + 1 + hb > 64:  # argsort fallback
        key = np.minimum(a, b).astype(np.int64) * num_points + np.maximum(a, b)
        order = np.argsort(key)  # unstable (introsort) is faster than stable; adjacency is all we need
        key, forward = key[order], (a < b)[order]
        same = key[1:] == key[:-1]
        return order, same, same & (forward[1:] == forward[:-1])
    au, bu = a.view(np.uint32), b.view(np.uint32)  # vertex ids are >= 0
    key = np.empty(nh, np.uint64)  # ufuncs writing into it cast as they go: no 64-bit temporaries
    np.minimum(au, bu, out=key, casting="unsafe")
    key *= np.uint64(num_points)
    np.add(key, np.maximum(au, bu), out=key, casting="unsafe")
    key <<= np.uint64(hb + 1)
    low = np.arange(nh, dtype=np.uint32)  # the half-edge id, under the direction bit
    low |= np.less(au, bu).view(np.uint8).astype(np.uint32) << np.uint32(hb)
    np.bitwise_or(key, low, out=key, casting="unsafe")
    del low
    key.sort()
    x = key[1:] ^ key[:-1]
    order = key.view(np.uint32)[:: 2] if sys.byteorder == "little" else key.astype(np.uint32)  # the low halves
    order = (order & np.uint32((1 << hb) - 1)).view(np.int32)
    return order, x < np.uint64(1 << (hb + 1)), x < np.uint64(1 << hb)


def build_twins(tris: np.ndarray, num_points: int) -> np.ndarray:
    """Twin of every half-edge by sorting undirected edge keys (host, NumPy).

    Returns `(3T,)` int32 with the sentinel `3T` on boundary half-edges. Raises
    `ValueError` for an edge shared by more than two triangles, or shared by two
    triangles in the same direction (overlapping or inconsistently oriented).
    """
    nh = 3 * tris.shape[0]
    a, b = _half_edge_endpoints(tris)
    order, same, clash = _sorted_edge_pairs(a, b, num_points)
    if (same[1:] & same[:-1]).any():
        i = int(np.flatnonzero(same[1:] & same[:-1])[0])
        h = int(order[i])
        raise ValueError(
            f"edge ({a[h]}, {b[h]}) is shared by more than two triangles "
            f"(triangles {sorted(int(order[i + d]) // 3 for d in range(3))})"
        )
    if clash.any():
        j = int(np.flatnonzero(clash)[0])
        h1, h2 = int(order[j]), int(order[j + 1])
        raise ValueError(
            f"triangles {h1 // 3} and {h2 // 3} share edge "
            f"({a[h1]}, {b[h1]}) in the same direction: they overlap"
        )
    twins = aligned_empty(nh, np.int32)
    twins.fill(nh)

    def link(lo, hi):  # the pairs starting at sorted positions lo..hi-1 (disjoint: threads write apart)
        for b in blocks(hi, start=lo):  # blocks: the scatters' intp copies of the ids stay small
            s = same[b]
            h1, h2 = order[b][s], order[b.start + 1 : b.stop + 1][s]
            twins[h1] = h2
            twins[h2] = h1

    side_by_side([lambda s=s: link(s.start, s.stop) for s in halves(same.size, "twin links", nh // 3)])
    return twins


#: The column of `neighbors` across half-edge `j` (from vertex `j` to `j + 1`): the one opposite vertex `(j + 2) % 3`.
_OPPOSITE = [2, 0, 1]


def twins_from_neighbors(tris: np.ndarray, neighbors, flipped: np.ndarray, *, split: bool = False) -> np.ndarray:
    """Twins from Triangle/Qhull-style neighbours (`neighbors[t, j]` is opposite vertex j).

    `neighbors` refers to the triangles *before* orientation was fixed; `flipped`
    marks the triangles whose vertices 1 and 2 were swapped. Raises `ValueError`
    if the neighbours are inconsistent with the triangles. Returns `(3T,)`
    int32 with the sentinel `3T` on boundary half-edges. `split`: in two
    threads, each over half of the triangles (`lepp._accel.halves`, place
    `"twins from neighbours"`), for a caller that runs nothing beside it.
    """
    T = tris.shape[0]
    nb = np.asarray(neighbors)
    if nb.shape != (T, 3):
        raise ValueError(f"neighbors must have shape {(T, 3)}, got {nb.shape}")
    if nb.size and (nb.max() >= T or nb.min() < -1):
        raise ValueError("neighbor indices out of range")
    swap = bool(flipped.any())
    nb = nb.astype(np.int32, copy=swap)  # T < 2**31 / 4 (checked with the triangles); copied only to be written
    if swap:
        nb[flipped, 1], nb[flipped, 2] = nb[flipped, 2].copy(), nb[flipped, 1].copy()
    nh = 3 * T
    corners = [np.ascontiguousarray(tris[:, c]) for c in range(3)]
    tw = aligned_empty(nh, np.int32)

    def twins_of_rows(part: slice) -> bool:  # writes tw for triangles `part`; False if inconsistent
        consistent = True
        for s in blocks(part.stop, start=part.start):
            for j in range(3):  # one column at a time: 1-D passes, faster than (m, 3) blocks (docs/performance.md)
                # half-edge j (from vertex j to j+1) is opposite vertex (j + 2) % 3; its
                # twin starts at the end b in the neighbour n: find b among n's vertices.
                # With the involution check below this also proves that the twin ends
                # at the start of h (its own twin is h), so no further check is needed.
                n = nb[s, _OPPOSITE[j]].astype(np.intp)  # -1 (no neighbour) reads the last row: masked below
                b = corners[(j + 1) % 3][s]
                e1 = corners[1].take(n) == b
                e2 = corners[2].take(n) == b
                inner = n >= 0
                consistent &= bool(((corners[0].take(n) == b) | e1 | e2 | ~inner).all())
                n *= 3
                n += e1
                n += 2 * e2
                tw[3 * s.start + j:3 * s.stop:3] = np.where(inner, n, nh)
        return consistent

    def involution(part: slice) -> bool:  # the twin of every inner half-edge in `part` has it as its twin
        consistent = True
        for s in blocks(part.stop, start=part.start):
            t = tw[s]
            h = np.arange(s.start, s.stop)
            inner = t < nh
            consistent &= bool((tw.take(t[inner].astype(np.intp)) == h[inner]).all())
        return consistent

    parts = halves(T, "twins from neighbours") if split else [slice(0, T)]
    consistent = all(side_by_side([lambda p=p: twins_of_rows(p) for p in parts]))
    consistent &= all(side_by_side([lambda p=p: involution(slice(3 * p.start, 3 * p.stop)) for p in parts]))
    if not consistent:
        _explain_bad_neighbors(tris, nb)
    return tw


def neighbors_from_twins(twins: np.ndarray) -> np.ndarray:
    """The neighbours `(T, 3)` int32 of `twins` `(3T,)` (`neighbors[t, j]` opposite vertex `j`, `-1` on
    the boundary): what `twins_from_neighbors` turns back into these twins."""
    nh = twins.shape[0]
    nb = np.empty((nh // 3, 3), np.int32)
    for j in range(3):
        t = twins[j::3]
        nb[:, _OPPOSITE[j]] = np.where(t < nh, t // 3, -1)
    return nb


def neighbors_by_sorting(vertex_numbers) -> np.ndarray | None:
    """Neighbours `(T, 3)` int32 of triangles given by vertex *numbers*, found by sorting edge keys.

    `vertex_numbers` `(T, 3)`: integers that name each vertex once, in any
    numbering (a `.ele` file's, before its `.node` file's numbering turns them
    into indices); neighbours depend on which triangles share two numbers
    only, so they hold for the indices as well. Same convention as
    `from_arrays`' `neighbors`. Returns None where sorting cannot tell (no
    triangles, numbers spread over more than `2^29` values, an edge of three
    triangles or one shared in one direction): `from_arrays` without
    neighbours then finds and explains the problem itself.
    """
    raw = np.asarray(vertex_numbers)
    if raw.ndim != 2 or raw.shape[1] != 3 or raw.shape[0] == 0 or raw.dtype.kind not in "iuf":
        return None
    lo, hi = raw.min(), raw.max()
    if not hi - lo < 2**29:  # (False for NaN too)
        return None
    try:
        return neighbors_from_twins(build_twins((raw - lo).astype(np.int32), int(hi - lo) + 1))
    except ValueError:
        return None


def _explain_bad_neighbors(tris, nb) -> None:
    """Raise the `ValueError` for neighbours that failed the checks (slow path)."""
    nbh = nb[:, _OPPOSITE].reshape(-1)
    inner = nbh >= 0
    a = tris.reshape(-1)
    b = np.roll(tris, -1, axis=1).reshape(-1)
    rows = tris[np.where(inner, nbh, 0)]
    holds = (rows == a[:, None]).any(axis=1) & (rows == b[:, None]).any(axis=1)
    bad = inner & ~holds
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"neighbors are inconsistent with triangles: triangle {i // 3} claims neighbour "
            f"{int(nbh[i])} across edge ({a[i]}, {b[i]}), which does not contain it"
        )
    raise ValueError("neighbors are not symmetric")


def _check_manifold_vertices(tris: np.ndarray, twins: np.ndarray, num_points: int) -> None:
    nh = twins.shape[0]
    origins = tris.reshape(-1)
    count = np.bincount(origins[twins == nh], minlength=num_points)
    if count.max(initial=0) > 1:
        v = int(np.argmax(count))
        raise ValueError(
            f"vertex {v} joins {int(count[v])} separate fans of triangles (non-manifold vertex); "
            "split it into distinct vertices"
        )


def _check_embedded(pts: np.ndarray, tris: np.ndarray, twins: np.ndarray, crossings: np.ndarray) -> None:
    """Reject triangulations that overlap without sharing an edge (host, NumPy).

    1. Around every interior vertex the triangles must wind exactly once: the
       number of corner wedges (each under pi, counter-clockwise) that the ray
       `+x` from the vertex crosses is its winding number. Around a boundary
       vertex the corner angles must add up to less than 2 pi.
    2. No two boundary edges may cross or touch except at a shared endpoint.
    3. Each boundary loop's triangles are covered once: the winding number
       of all boundary edges around one triangle centroid per loop is 1 (a
       separate piece lying wholly inside another one gets 2).
    """
    nh = twins.shape[0]
    V = pts.shape[0]
    p = np.asarray(pts, dtype=np.float64)
    v = tris.reshape(-1)
    boundary_he = np.flatnonzero(twins >= nh)
    on_boundary = np.zeros(V, dtype=bool)
    on_boundary[v[boundary_he]] = True
    bad = np.flatnonzero(used_points(tris, V) & ~on_boundary & (crossings != 1))
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"triangles overlap: the triangles around vertex {k} wind {int(crossings[k])} times around it "
            f"({bad.size} such vertices)"
        )
    # the corners at boundary vertices, in blocks (the 3T indices would be copied as intp at once)
    corners = np.concatenate([np.flatnonzero(on_boundary.take(v[b])) + b.start for b in blocks(v.size)])
    if corners.size:
        c, u, w = v[corners], v[next_half_edge(corners)], v[prev_half_edge(corners)]
        ux, uy2 = p[u, 0] - p[c, 0], p[u, 1] - p[c, 1]
        wx, wy2 = p[w, 0] - p[c, 0], p[w, 1] - p[c, 1]
        ang = np.arctan2(ux * wy2 - uy2 * wx, ux * wx + uy2 * wy2)
        total = np.bincount(c, weights=ang, minlength=V)
        over = np.flatnonzero(total > 2 * np.pi * (1 + 1e-9))
        if over.size:
            k = int(over[0])
            raise ValueError(
                f"triangles overlap: their corner angles at boundary vertex {k} add up to "
                f"{total[k] / np.pi:.3f} pi (> 2 pi)"
            )
    b_end = v[next_half_edge(boundary_he)]
    _check_boundary_edges_disjoint(p, v[boundary_he], b_end)
    _check_single_cover(p, tris, v[boundary_he], b_end, boundary_he)


def _check_single_cover(p, tris, a, b, he) -> None:
    """Winding number of the boundary around one centroid per boundary loop must be 1."""
    if not a.size:
        return
    V = p.shape[0]
    out = np.full(V, -1, dtype=np.int64)
    out[a] = np.arange(a.size)
    succ = out[b]  # next boundary edge of the loop
    leader = np.arange(a.size)
    ptr = succ.copy()
    for _ in range(int(np.ceil(np.log2(max(a.size, 2)))) + 1):
        leader = np.minimum(leader, leader[ptr])
        ptr = ptr[ptr]
    # per loop the centroid of its fattest boundary triangle: a sliver's centroid can round onto its edge
    c = p[tris[he // 3]]
    d1, d2 = c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]
    fat = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / ((d1 * d1).sum(1) + (d2 * d2).sum(1) + 1e-300)
    order = np.lexsort((-fat, leader))
    firsts = order[np.concatenate([[True], leader[order][1:] != leader[order][:-1]])]
    q = p[tris[he[firsts] // 3]].mean(axis=1)  # (L, 2) points inside the domain
    ay, by = p[a, 1][None, :], p[b, 1][None, :]
    ax, bx = p[a, 0][None, :], p[b, 0][None, :]
    step = max(1, (1 << 24) // a.size)
    wn = np.empty(q.shape[0], dtype=np.int64)
    for i in range(0, q.shape[0], step):
        qx, qy = q[i : i + step, 0:1], q[i : i + step, 1:2]
        side = (bx - ax) * (qy - ay) - (by - ay) * (qx - ax)
        up = (ay <= qy) & (qy < by) & (side > 0)
        down = (by <= qy) & (qy < ay) & (side < 0)
        wn[i : i + step] = up.sum(axis=1) - down.sum(axis=1)
    bad = np.flatnonzero(wn != 1)
    if bad.size:
        t = int(he[firsts[bad[0]]] // 3)
        raise ValueError(f"triangles overlap: triangle {t} is covered {int(wn[bad[0]])} times by the triangulation")


def _check_boundary_edges_disjoint(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    """Raise `ValueError` if two boundary edges `a[i] -> b[i]` cross or touch (sweep over x)."""
    if a.size < 3:
        return
    x0 = np.minimum(p[a, 0], p[b, 0])
    x1 = np.maximum(p[a, 0], p[b, 0])
    order = np.argsort(x0, kind="stable")
    a, b, x0, x1 = a[order], b[order], x0[order], x1[order]
    # candidates: j > i with x0[j] <= x1[i]
    stop = np.searchsorted(x0, x1, side="right")
    counts = stop - np.arange(a.size) - 1

    chunk = 1 << 22
    starts = np.concatenate([[0], np.cumsum(counts)])
    rows = np.arange(a.size)
    lo = 0
    while lo < a.size:
        hi = int(np.searchsorted(starts, starts[lo] + chunk, side="right"))
        hi = max(hi, lo + 1)
        r = rows[lo:hi]
        i = np.repeat(r, counts[r])
        if i.size:
            j = i + 1 + (np.arange(i.size) - np.repeat(starts[r] - starts[lo], counts[r]))
            _segments_cross(p, a[i], b[i], a[j], b[j])
        lo = hi



def _segments_cross(p, a, b, c, d) -> None:
    share = (a == c) | (a == d) | (b == c) | (b == d)
    a, b, c, d = a[~share], b[~share], c[~share], d[~share]
    if not a.size:
        return

    def orient(u, v, w):
        return (p[v, 0] - p[u, 0]) * (p[w, 1] - p[u, 1]) - (p[v, 1] - p[u, 1]) * (p[w, 0] - p[u, 0])

    def within(u, v, w):  # w inside the bounding box of segment u v
        return ((np.minimum(p[u, 0], p[v, 0]) <= p[w, 0]) & (p[w, 0] <= np.maximum(p[u, 0], p[v, 0]))
                & (np.minimum(p[u, 1], p[v, 1]) <= p[w, 1]) & (p[w, 1] <= np.maximum(p[u, 1], p[v, 1])))

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    hit = ((o1 * o2 < 0) & (o3 * o4 < 0)) | ((o1 == 0) & within(a, b, c)) | ((o2 == 0) & within(a, b, d)) \
        | ((o3 == 0) & within(c, d, a)) | ((o4 == 0) & within(c, d, b))
    if hit.any():
        k = int(np.flatnonzero(hit)[0])
        raise ValueError(
            f"triangles overlap: boundary edges ({a[k]}, {b[k]}) and ({c[k]}, {d[k]}) cross"
        )


def _reordered(tri: "Triangulation", reorder: bool) -> "Triangulation":
    """`tri` with its triangles in Morton order (`reorder`), or itself."""
    return tri.permute_triangles(tri.morton_permutation()) if reorder else tri


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Triangulation:
    """A 2-D triangulation as flat arrays; a JAX pytree (all fields are leaves).

    Fields:

    - `points`: `(V, 2)` float32 or float64, the vertex coordinates.
    - `triangles`: `(T, 3)` int32, counter-clockwise vertex indices.
    - `twins`: `(3T,)` int32, the opposite of half-edge `h = 3t + j`, or the
      sentinel `3T` for a boundary half-edge.
    - `valid`: `(T,)` bool, False for padding triangles (see `pad`).
    - `constrained`: `(3T,)` bool, True for half-edges on a PSLG segment (a
      domain boundary or interface that polygons must not cross). Labels and
      regions treat them like boundary edges (see `region_twins`); the walk
      around vertices still crosses them.

    Build one with `from_points`, `from_arrays` or `from_triangle_files`; the
    constructors validate the input and raise `ValueError` naming the problem.
    Construct the dataclass directly only with arrays that already satisfy the
    invariants above (e.g. inside `jax.jit`, where it is an ordinary pytree).
    """

    points: np.ndarray
    triangles: np.ndarray
    twins: np.ndarray
    valid: np.ndarray
    constrained: np.ndarray

    # -- shape facts -------------------------------------------------------
    @property
    def num_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def num_triangles(self) -> int:
        """Number of triangle slots (including padding)."""
        return int(self.triangles.shape[0])

    # -- builders ----------------------------------------------------------
    @classmethod
    def from_arrays(
        cls, points, triangles, neighbors=None, *, check_overlap: bool = True, reorder: bool = False,
        trusted: bool = False,
    ) -> "Triangulation":
        """Build from arrays the user already has.

        **Arguments:**

        - `points`: `(V, 2)` array-like of floats (float32 kept, other types become float64).
        - `triangles`: `(T, 3)` array-like of vertex indices, any orientation
          (clockwise triangles are flipped).
        - `neighbors`: optional `(T, 3)` neighbour triangles, `neighbors[t, j]`
          opposite vertex `j`, `-1` on the boundary (Triangle's `.neigh` and
          `scipy.spatial.Delaunay.neighbors` use this convention). Without it
          twins are found by sorting edge keys.
        - `check_overlap`: also reject triangles that overlap without sharing
          an edge (winding fans, crossing boundaries); costs one pass over the
          corners. `from_points` turns it off: Delaunay output is embedded.
        - `reorder`: renumber the triangles along a Z-order curve
          (`morton_permutation`), which speeds the kernels up on triangles
          given in random order (docs/performance.md). Points keep their order.
        - `trusted`: the caller vouches that the triangles turn
          counter-clockwise and form an embedded, manifold triangulation (as
          Triangle's output and lepp's own do): the orientation scan and the
          overlap and manifold checks are skipped (`check_overlap` is then
          ignored). Coordinates, indices and neighbours are still checked, and
          twins by sorting still reject an edge shared by three triangles or
          twice in one direction; a false claim gives a wrong mesh or a
          `MeshError` later, not a `ValueError` here.

        Raises `ValueError` for non-finite coordinates, fewer than 3 points,
        indices out of range, repeated or collinear triangle vertices, an edge
        shared by more than two triangles, overlapping triangles, inconsistent
        neighbours and non-manifold vertices.
        """
        pts = as_points(points)
        if trusted:
            return cls._trusted(pts, _as_triangles(triangles, pts.shape[0]), neighbors, reorder)
        return cls._from_checked_points(pts, _geometry(pts), triangles, neighbors, check_overlap, reorder)

    @classmethod
    def _trusted(cls, pts, tris: np.ndarray, neighbors, reorder: bool) -> "Triangulation":
        """A triangulation of counter-clockwise, embedded, manifold `(T, 3)` int32 `tris`: only the twins are made."""
        T = tris.shape[0]
        if neighbors is None:
            twins = build_twins(tris, pts.shape[0])
        else:
            twins = twins_from_neighbors(tris, neighbors, np.zeros(T, dtype=bool), split=True)
        tri = cls(pts, tris, twins, np.ones(T, dtype=bool), np.zeros(3 * T, dtype=bool))
        return _reordered(tri, reorder)

    @classmethod
    def _from_checked_points(cls, pts, geo, triangles, neighbors, check_overlap: bool, reorder: bool):
        """`from_arrays` for points already checked (`as_points`, our own copy) and their `_geometry`."""
        V = pts.shape[0]
        tris = _as_triangles(triangles, V)
        T = tris.shape[0]

        def twins_of(t, flipped):
            return build_twins(t, V) if neighbors is None else twins_from_neighbors(t, neighbors, flipped)

        # twins in a second thread beside the corner scan, for the triangles as
        # given: right unless some are clockwise (none in Triangle's output, a
        # sample tells Qhull's apart)
        columns = _columns(geo)  # once, for the sample and the scans
        ccw_guess = bool((double_areas(*_corner_coordinates(columns, tris[:1024])) > 0).all())
        guess = Beside(lambda: twins_of(tris, np.zeros(T, dtype=bool)), "twins", T if ccw_guess else 0)
        try:
            area2, crossings = _corner_scan(geo, columns, tris, check_overlap)
            tris, flipped = _orient_ccw(tris, area2)
        finally:
            guess.wait()
        if flipped.any():
            twins = twins_of(tris, flipped)
            if check_overlap:  # the wedges of the flipped triangles turn the other way
                crossings = _corner_scan(geo, columns, tris, True, areas=False)[1]
        else:
            twins = guess.result()
        _check_manifold_vertices(tris, twins, V)
        if check_overlap:
            _check_embedded(geo, tris, twins, crossings)
        tri = cls(pts, tris, twins, np.ones(T, dtype=bool), np.zeros(3 * T, dtype=bool))
        return _reordered(tri, reorder)

    @classmethod
    def from_points(
        cls, points, method: Literal["triangle", "scipy"] = "triangle", *, reorder: bool = False
    ) -> "Triangulation":
        """Delaunay triangulation of a point set.

        **Arguments:**

        - `points`: `(V, 2)` array-like, finite, pairwise distinct, not all collinear.
        - `method`: `"triangle"` (Shewchuk's Triangle; fast; free for
          non-commercial use only) or `"scipy"` (`scipy.spatial.Delaunay`,
          Qhull; slower, BSD licensed).
        - `reorder`: renumber the triangles along a Z-order curve (see
          `from_arrays`). Off by default: Triangle's own order is already
          about as local (docs/performance.md); Qhull's is not.

        The output vertices are the input points in input order.
        """
        pts = as_points(points)
        geo = _geometry(pts)
        _check_point_set(geo)
        tris, nb = _delaunay(geo, method)
        if method != "triangle":  # Qhull's simplices may turn either way: orient and check them
            return cls._from_checked_points(pts, geo, tris, nb, False, reorder)
        # Triangle decides with exact predicates: its triangles turn counter-clockwise and make a disk,
        # which the checks of `from_arrays` would only confirm (its neighbours are still checked)
        return cls._trusted(pts, tris, nb, reorder)

    @classmethod
    def from_triangle_files(cls, node, ele=None, neigh=None) -> "Triangulation":
        """Read Triangle's `.node` and `.ele` files (and `.neigh` if given).

        `node` may be the path of the `.node` file or its basename; when `ele`
        is None, the `.ele` beside it is used (and `.neigh` too, if present).
        """
        from ._triangle_files import read_ele, read_neigh, read_node

        node = os.fspath(node)
        base = node[: -len(".node")] if node.endswith(".node") else node
        node_path = base + ".node"
        if ele is None:
            ele = base + ".ele"
            if neigh is None and os.path.exists(base + ".neigh"):
                neigh = base + ".neigh"
        pts, ids = read_node(node_path)
        tris = read_ele(os.fspath(ele), ids)
        nb = None if neigh is None else read_neigh(os.fspath(neigh), tris.shape[0], ids.first_triangle)
        return cls.from_arrays(pts, tris, nb)

    # -- padding -----------------------------------------------------------
    def pad(self, num_triangles: int, num_points: int | None = None) -> "Triangulation":
        """Pad to `num_triangles` slots (and `num_points` points) for shape bucketing.

        Padding triangles are `(0, 0, 0)` with boundary twins and `valid=False`;
        every kernel ignores them. Padding points are copies of point 0.
        Half-edge ids of real triangles are unchanged, but the boundary sentinel
        becomes `3 * num_triangles`.
        """
        T = self.num_triangles
        V = self.num_points
        nV = V if num_points is None else int(num_points)
        if num_triangles < T or nV < V:
            raise ValueError("cannot pad to a smaller size")
        nh_new = 3 * num_triangles
        tw = padded(self.twins, nh_new, nh_new)
        head = tw[: 3 * T]
        np.putmask(head, head == 3 * T, nh_new)  # the boundary sentinel moves to 3 * num_triangles
        points = np.asarray(self.points)
        return Triangulation(
            padded(points, nV, points[0]),
            padded(self.triangles, num_triangles, 0),
            tw,
            padded(self.valid, num_triangles, False),
            padded(self.constrained, nh_new, False),
        )

    def trimmed(self, num_triangles: int, num_points: int) -> "Triangulation":
        """The first `num_triangles` triangles and `num_points` points of a padded triangulation: undoes `pad`.

        Shares the arrays (views), except `twins`, whose boundary sentinel
        moves back to `3 * num_triangles` (a new `(3 num_triangles,)` array).
        """
        nh, nh_pad = 3 * num_triangles, 3 * self.num_triangles
        if (num_triangles, num_points) == (self.num_triangles, self.num_points):
            return self
        tw = np.array(self.twins[:nh], dtype=np.int32)
        np.putmask(tw, tw == nh_pad, nh)
        return Triangulation(np.asarray(self.points)[:num_points], np.asarray(self.triangles)[:num_triangles],
                             tw, np.asarray(self.valid)[:num_triangles],
                             np.asarray(self.constrained)[:nh])

    def with_constraints(self, segments) -> "Triangulation":
        """Mark the edges listed in `segments` (`(S, 2)` vertex pairs) as constrained.

        Raises `ValueError` if a segment is not an edge of the triangulation.
        """
        seg = np.asarray(segments, dtype=np.int64).reshape(-1, 2)
        V = self.num_points
        a, b = _half_edge_endpoints(np.asarray(self.triangles))
        key = np.minimum(a, b).astype(np.int64) * V + np.maximum(a, b)
        skey = np.minimum(seg[:, 0], seg[:, 1]) * V + np.maximum(seg[:, 0], seg[:, 1])
        missing = ~np.isin(skey, key)
        if missing.any():
            i = int(np.flatnonzero(missing)[0])
            raise ValueError(f"segment {seg[i].tolist()} is not an edge of the triangulation")
        con = np.asarray(self.constrained) | np.isin(key, skey)
        return dataclasses.replace(self, constrained=con)

    def device_arrays(self, points: bool = True):
        """`(points, triangles, twins, region_twins, valid)` as JAX arrays, for the kernels.

        When nothing is constrained, `region_twins` is the twins array itself
        and crosses to the device once instead of twice (docs/performance.md).
        With `points=False` the points stay on the host (in JAX's default
        float32 they could overflow) and the tuple starts at `triangles`.
        The index arrays go through `jax.device_put`, which on the CPU backend
        shares the memory of the (64-byte aligned) host arrays instead of
        copying them: the triangulation's arrays are never written to.
        """
        import jax.numpy as jnp

        tw, cut = np.asarray(self.twins), self.region_twins()
        twins = jax.device_put(tw)
        rest = (jax.device_put(np.asarray(self.triangles)), twins, twins if cut is tw else jax.device_put(cut),
                jax.device_put(np.asarray(self.valid)))
        return ((jnp.asarray(self.points),) if points else ()) + rest

    def region_twins(self) -> np.ndarray:
        """Twins with constrained half-edges cut (set to the boundary sentinel).

        Pass these to `edge_labels` and `find_regions` so that regions never
        cross a constrained edge; use `twins` for walks around vertices.
        """
        tw = np.asarray(self.twins)
        if not np.asarray(self.constrained).any():
            return tw
        return np.where(self.constrained, tw.shape[0], tw).astype(np.int32)

    def morton_permutation(self) -> np.ndarray:
        """Order of the triangles along a Z-order (Morton) curve of their centroids (host).

        **Returns:** `(T,)` int32 `perm`: new triangle `i` is old triangle
        `perm[i]`. Padding triangles (`valid` False) keep their order, last.
        Two stable 16-bit radix passes on a 32-bit code (its cost:
        docs/performance.md).
        """
        tris = np.asarray(self.triangles)
        valid = np.asarray(self.valid)
        real = np.flatnonzero(valid).astype(np.int32)
        xa, xb, xc, ya, yb, yc = _corner_coordinates(_columns(np.asarray(self.points)), tris[real])
        cx, cy = xa + xb + xc, ya + yb + yc  # 3 x centroid
        if real.size:
            x0, y0 = cx.min(), cy.min()
            span = max(cx.max() - x0, cy.max() - y0)
            scale = 65535.0 / span if span > 0 else 0.0
            code = _spread_bits16(((cx - x0) * scale).astype(np.uint32)) | (
                _spread_bits16(((cy - y0) * scale).astype(np.uint32)) << 1
            )
            # LSD radix sort: numpy sorts 16-bit keys with a stable radix sort
            order = np.argsort((code & 0xFFFF).astype(np.uint16), kind="stable")
            order = order[np.argsort((code[order] >> 16).astype(np.uint16), kind="stable")]
            real = real[order]
        return np.concatenate([real, np.flatnonzero(~valid).astype(np.int32)])

    def permute_triangles(self, perm) -> "Triangulation":
        """Renumber the triangles: new triangle `i` is old triangle `perm[i]` (host).

        Vertex rotation inside each triangle, the points and their order are
        kept; twins, `valid` and `constrained` follow the triangles. Use with
        `morton_permutation` to speed the kernels up on triangulations in
        random order (Triangle's own order is already local, see
        docs/performance.md).
        """
        perm = np.asarray(perm)
        T = self.num_triangles
        if perm.shape != (T,) or not np.array_equal(np.bincount(perm, minlength=T), np.ones(T)):
            raise ValueError(f"perm must be a permutation of range({T})")
        perm = perm.astype(np.int32)
        inv = np.empty(T, np.int32)
        inv[perm] = np.arange(T, dtype=np.int32)
        nh = 3 * T
        tw = np.asarray(self.twins).reshape(T, 3).take(perm, axis=0).reshape(nh)
        inner = tw < nh
        g = np.where(inner, tw, 0)
        twins = np.where(inner, 3 * inv.take(g // 3) + g % 3, nh).astype(np.int32)
        con = np.asarray(self.constrained).reshape(T, 3).take(perm, axis=0).reshape(nh)
        return Triangulation(
            self.points,
            np.asarray(self.triangles).take(perm, axis=0),
            twins,
            np.asarray(self.valid).take(perm),
            con,
        )

    def area(self) -> float:
        """Total area of the valid triangles (host, float64; summed in normalised units, exactly scaled back)."""
        tris = np.asarray(self.triangles)[np.asarray(self.valid)]
        k = normalization_exponent(self.points)
        return float(scaled(_signed_double_areas(scaled(self.points, -k), tris).sum() / 2, 2 * k))


def _spread_bits16(v: np.ndarray) -> np.ndarray:
    """Interleave zeros into the low 16 bits of `v` (uint32): bit k goes to bit 2k."""
    v = v & 0xFFFF
    v = (v | (v << 8)) & 0x00FF00FF
    v = (v | (v << 4)) & 0x0F0F0F0F
    v = (v | (v << 2)) & 0x33333333
    return (v | (v << 1)) & 0x55555555


def bucket_size(n: int, minimum: int = 64) -> int:
    """Smallest power of two >= max(n, minimum): pad to this to avoid recompiling."""
    return max(minimum, 1 << max(0, int(n - 1).bit_length()))


def fine_bucket_size(n: int, minimum: int = 1024) -> int:
    """Smallest of `2^k x {1, 1.25, 1.5, 1.75}` >= max(n, minimum): at most 25 % padding."""
    n = max(int(n), minimum)
    base = 1 << (n.bit_length() - 1)
    return next(int(base * f) for f in (1, 1.25, 1.5, 1.75, 2) if base * f >= n)
