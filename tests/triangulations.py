"""Generators of test triangulations (plain NumPy/Python; reusable by every test).

Point sets (`(V, 2)` float64, pairwise distinct): `uniform_points`,
`clustered_points`, `jittered_grid_points`, `integer_points`.

Triangulations as `(points, triangles)` arrays, triangles `(T, 3)` int64 in
counter-clockwise order unless said otherwise:

- `delaunay`: Delaunay triangulation of a point set (Triangle or Qhull);
- `structured_grid`: n x n points, one diagonal per square (exact oracle);
- `hex_lattice`: equilateral-like lattice, every triangle has an exact tie
  for its longest edge (or near ties, `exact_ties=False`);
- `random_flips`: random flips of convex quadrilaterals (non-Delaunay);
- `star_polygon` + `ear_clipping` / `polygon_cdt`: triangulations of a random
  simple polygon (non-convex domain, non-Delaunay for ear clipping).

`permute` reorders triangles and rotates their vertices; `padded` pads a
`lepp.Triangulation` to power-of-two buckets so kernels recompile rarely.
"""

from __future__ import annotations

import numpy as np

import lepp
import lepp.triangulation

# --- point sets -------------------------------------------------------------


def uniform_points(rng: np.random.Generator, n: int) -> np.ndarray:
    """`n` uniform points in the unit square."""
    return rng.random((n, 2))


def clustered_points(rng: np.random.Generator, n: int, clusters: int = 4, spread: float = 0.03) -> np.ndarray:
    """`n` points in Gaussian clusters around `clusters` uniform centres (plus a few uniform points)."""
    centres = rng.random((clusters, 2))
    which = rng.integers(0, clusters, size=n)
    pts = centres[which] + spread * rng.standard_normal((n, 2))
    k = max(3, n // 10)
    pts[:k] = rng.random((k, 2))  # keep the hull from being a sliver
    return _unique(pts)


def jittered_grid_points(rng: np.random.Generator, n: int, jitter: float = 1e-3) -> np.ndarray:
    """About `n` points on a square grid, each moved by up to `jitter` grid cells.

    `jitter=0` gives an exact grid (many cocircular quadruples: the Delaunay
    triangulation is not unique).
    """
    m = max(2, int(round(np.sqrt(n))))
    i, j = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    pts = np.stack([i.ravel(), j.ravel()], axis=1).astype(np.float64)
    pts += jitter * (2 * rng.random(pts.shape) - 1)
    return pts / (m - 1)


def integer_points(rng: np.random.Generator, n: int, size: int = 12) -> np.ndarray:
    """Up to `n` distinct points with integer coordinates in `[0, size)^2`: exact ties and collinearities.

    Always holds three non-collinear points.
    """
    cells = rng.choice(size * size, size=min(n, size * size), replace=False)
    pts = np.stack([cells // size, cells % size], axis=1).astype(np.float64)
    return _unique(np.concatenate([[[0.0, 0.0], [size - 1.0, 0.0], [0.0, size - 1.0]], pts]))


def _unique(pts: np.ndarray) -> np.ndarray:
    _, idx = np.unique(pts, axis=0, return_index=True)
    return pts[np.sort(idx)]


# --- triangulations ---------------------------------------------------------


def delaunay(points: np.ndarray, method: str = "triangle") -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangulation `(points, triangles)` (independent of lepp's builders)."""
    pts = np.asarray(points, dtype=np.float64)
    if method == "triangle":
        import triangle as tr

        out = tr.triangulate({"vertices": pts}, "Q")
        assert out["vertices"].shape[0] == pts.shape[0]
        tris = out["triangles"]
    else:
        from scipy.spatial import Delaunay

        tris = Delaunay(pts).simplices
    return pts, ccw(pts, tris)


def ccw(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Triangles reordered to counter-clockwise."""
    tris = np.array(triangles, dtype=np.int64)
    cw = signed_areas(points, tris) < 0
    tris[cw] = tris[cw][:, [0, 2, 1]]
    return tris


def signed_areas(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    a, b, c = (p[np.asarray(triangles)[:, k]] for k in range(3))
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def structured_grid(n: int, diagonals: str = "same", rng: np.random.Generator | None = None):
    """`n x n` integer grid points, every unit square split by one diagonal.

    `diagonals`: `"same"` (all parallel), `"alternate"` (checkerboard) or
    `"random"` (needs `rng`). Square `(i, j)` (lower-left corner `(i, j)`)
    holds triangles `2 s` and `2 s + 1`, `s = i (n - 1) + j`.
    """
    pts = np.array([(i, j) for i in range(n) for j in range(n)], dtype=np.float64)

    def v(i, j):
        return i * n + j

    tris = []
    for i in range(n - 1):
        for j in range(n - 1):
            if diagonals == "same":
                up = True
            elif diagonals == "alternate":
                up = (i + j) % 2 == 0
            else:
                up = bool(rng.integers(2))
            a, b, c, d = v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)
            if up:  # diagonal a-c
                tris += [(a, b, c), (a, c, d)]
            else:  # diagonal b-d
                tris += [(a, b, d), (b, c, d)]
    return pts, np.array(tris, dtype=np.int64)


#: Row height of `hex_lattice(exact_ties=True)`: slightly above sqrt(3)/2 with a
#: 20-bit mantissa, so `j * H` and row differences are exact and both slanted
#: edges of every triangle have bit-identical squared length 0.25 + H^2 > 1.
H_EXACT = np.ceil(np.sqrt(0.75) * 2.0**20) / 2.0**20


def hex_lattice(n: int, m: int | None = None, exact_ties: bool = True):
    """A parallelogram of `n x m` points of a (near-)equilateral triangular lattice.

    Point `(i, j)` is at `(i + j / 2, j h)`. With `exact_ties` (default), `h =
    H_EXACT`: in every triangle the two slanted edges tie *exactly* for the
    longest edge, so the result rests on the vertex-id tie break. Otherwise `h
    = sqrt(3) / 2` rounded (near ties of all three edges).
    """
    m = n if m is None else m
    h = H_EXACT if exact_ties else np.sqrt(3.0) / 2
    pts = np.array([(i + 0.5 * j, j * h) for j in range(m) for i in range(n)], dtype=np.float64)

    def v(i, j):
        return j * n + i

    tris = []
    for j in range(m - 1):
        for i in range(n - 1):
            tris.append((v(i, j), v(i + 1, j), v(i, j + 1)))
            tris.append((v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)))
    return pts, np.array(tris, dtype=np.int64)


def random_flips(points, triangles, rng: np.random.Generator, num_flips: int, min_area: float = 1e-9):
    """Flip up to `num_flips` random interior edges whose quadrilateral is strictly convex.

    Returns new CCW triangles (same vertex set). A flip is kept only if both
    new triangles have area above `min_area` times the mean triangle area, so
    the result stays a valid triangulation far from degenerate.
    """
    pts = np.asarray(points, dtype=np.float64)
    tris = [list(t) for t in np.asarray(triangles).tolist()]
    edges: dict[tuple[int, int], list[int]] = {}
    for t, tri in enumerate(tris):
        for k in range(3):
            a, b = tri[k], tri[(k + 1) % 3]
            edges.setdefault((min(a, b), max(a, b)), []).append(t)
    thresh = min_area * float(np.abs(signed_areas(pts, np.asarray(triangles))).mean())

    def area(a, b, c):
        return 0.5 * ((pts[b, 0] - pts[a, 0]) * (pts[c, 1] - pts[a, 1]) - (pts[b, 1] - pts[a, 1]) * (pts[c, 0] - pts[a, 0]))

    interior = [e for e, ts in edges.items() if len(ts) == 2]
    for _ in range(num_flips):
        if not interior:
            break
        e = interior[int(rng.integers(len(interior)))]
        ts = edges.get(e)
        if ts is None or len(ts) != 2:
            continue
        t1, t2 = ts
        tri1 = tris[t1]
        k = next(k for k in range(3) if {tri1[k], tri1[(k + 1) % 3]} == set(e))
        a, b, c = tri1[k], tri1[(k + 1) % 3], tri1[(k + 2) % 3]  # a -> b in t1, c opposite
        d = next(x for x in tris[t2] if x not in e)
        # quad a, d, b, c (CCW); new diagonal c-d
        if area(a, d, c) <= thresh or area(d, b, c) <= thresh:
            continue
        new1, new2 = [a, d, c], [d, b, c]
        for t, old in ((t1, tri1), (t2, tris[t2])):
            for kk in range(3):
                x, y = old[kk], old[(kk + 1) % 3]
                edges[(min(x, y), max(x, y))].remove(t)
        del edges[e]
        interior = [x for x in interior if x != e]  # keep the list of candidates valid
        tris[t1], tris[t2] = new1, new2
        for t, new in ((t1, new1), (t2, new2)):
            for kk in range(3):
                x, y = new[kk], new[(kk + 1) % 3]
                edges.setdefault((min(x, y), max(x, y)), []).append(t)
        interior.append((min(c, d), max(c, d)))
    return np.array(tris, dtype=np.int64)


def star_polygon(rng: np.random.Generator, n: int, irregularity: float = 0.7) -> np.ndarray:
    """A random simple polygon with `n >= 3` vertices in CCW order (star-shaped around the origin).

    Angles are sorted random values kept at least a small gap apart; radii vary
    in `[1 - irregularity, 1]`.
    """
    while True:
        ang = np.sort(rng.random(n)) * 2 * np.pi
        gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
        if gaps.min() > 0.05 / n and gaps.max() < np.pi * 0.9:
            break
    r = 1 - irregularity * rng.random(n)
    return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)


def ear_clipping(polygon: np.ndarray) -> np.ndarray:
    """Triangles `(n - 2, 3)` of a simple CCW polygon by ear clipping (O(n^2) Python).

    Ears are taken in a deterministic order (the first valid ear after the last
    one clipped), which gives fans of long, skinny triangles: far from Delaunay.
    """
    p = np.asarray(polygon, dtype=np.float64)

    def cross(o, a, b):
        return (p[a, 0] - p[o, 0]) * (p[b, 1] - p[o, 1]) - (p[a, 1] - p[o, 1]) * (p[b, 0] - p[o, 0])

    idx = list(range(len(p)))
    tris = []
    i = 0
    while len(idx) > 3:
        k = len(idx)
        for step in range(k):
            a, b, c = idx[(i + step - 1) % k], idx[(i + step) % k], idx[(i + step + 1) % k]
            if cross(a, b, c) <= 0:
                continue  # reflex or flat
            inside = False
            for q in idx:
                if q in (a, b, c):
                    continue
                if cross(a, b, q) >= 0 and cross(b, c, q) >= 0 and cross(c, a, q) >= 0:
                    inside = True
                    break
            if not inside:
                tris.append((a, b, c))
                pos = (i + step) % k
                idx.pop(pos)
                i = pos % len(idx)
                break
        else:
            raise ValueError("no ear found: polygon not simple or not CCW")
    tris.append(tuple(idx))
    return np.array(tris, dtype=np.int64)


def polygon_cdt(polygon: np.ndarray) -> np.ndarray:
    """Constrained Delaunay triangulation of a simple polygon by Triangle ('p', no Steiner points)."""
    import triangle as tr

    p = np.asarray(polygon, dtype=np.float64)
    n = len(p)
    seg = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1)
    out = tr.triangulate({"vertices": p, "segments": seg}, "pQ")
    assert out["vertices"].shape[0] == n, "Triangle added Steiner points"
    return ccw(p, out["triangles"])


# --- transformations --------------------------------------------------------


def permute(triangles: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Shuffle the triangles and rotate the vertices inside each one.

    Returns `(new_triangles, perm)` with `new_triangles[k]` a rotation of
    `triangles[perm[k]]`; a per-triangle result `r_new` maps back as
    `r_old[perm] = r_new`.
    """
    tris = np.asarray(triangles)
    perm = rng.permutation(tris.shape[0])
    shift = rng.integers(0, 3, size=tris.shape[0])
    cols = (np.arange(3)[None, :] + shift[:, None]) % 3
    return np.take_along_axis(tris[perm], cols, axis=1), perm


def padded(tri: "lepp.Triangulation") -> "lepp.Triangulation":
    """`tri` padded to power-of-two buckets of triangles and points (`lepp.triangulation.bucket_size`)."""
    return tri.pad(lepp.triangulation.bucket_size(tri.num_triangles), lepp.triangulation.bucket_size(tri.num_points))


# --- added for the polygon tests -------------------------------------------


def random_edge_paths(triangles: np.ndarray, rng: np.random.Generator, num_paths: int, length: int) -> np.ndarray:
    """Segments `(S, 2)` of `num_paths` random self-avoiding paths of up to `length` triangulation edges.

    For `Triangulation.with_constraints`: dangling constrained polylines
    (cracks) inside the domain, whose free ends regions can wrap around.
    """
    tris = np.asarray(triangles)
    nbrs: dict[int, set[int]] = {}
    for t in tris.tolist():
        for k in range(3):
            a, b = t[k], t[(k + 1) % 3]
            nbrs.setdefault(a, set()).add(b)
            nbrs.setdefault(b, set()).add(a)
    segs = []
    for _ in range(num_paths):
        v = int(rng.choice(list(nbrs)))
        seen = {v}
        for _ in range(length):
            options = sorted(nbrs[v] - seen)
            if not options:
                break
            w = options[int(rng.integers(len(options)))]
            segs.append((v, w))
            seen.add(w)
            v = w
    return np.array(segs, dtype=np.int64).reshape(-1, 2)
