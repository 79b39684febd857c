"""Mesh families for the VEM tests (a helper module of tests/vem: pytest puts this folder on sys.path).

Every builder returns a conforming CSR polygon mesh whose polygons are
counter-clockwise and share their vertices with their neighbours.
"""

from __future__ import annotations

import numpy as np

import lepp
from lepp.polygons import Polygons
from lepp.vem import conforming_cells


def square_points(n: int, seed: int, cluster: bool = False) -> np.ndarray:
    """`n` random points in the unit square plus `4 k` points on its sides (`k ~ sqrt(n)`), corners included;
    `cluster`: interior points pulled towards the corner (0, 0) (x -> x^2)."""
    rng = np.random.default_rng(seed)
    k = max(2, int(np.sqrt(n)))
    t = np.linspace(0, 1, k + 1)[:-1]
    z, o = np.zeros_like(t), np.ones_like(t)
    sides = np.concatenate([np.c_[t, z], np.c_[o, t], np.c_[1 - t, o], np.c_[z, 1 - t]])
    inner = rng.uniform(0.02, 0.98, (n, 2))
    if cluster:
        inner = inner**2 + 0.01
    return np.concatenate([sides, inner])


def triangles_of(m) -> Polygons:
    """The triangulation of a `PolygonMesh` as a polygon mesh of its (valid) triangles."""
    tri = m.triangulation
    t = np.asarray(tri.triangles)[np.asarray(tri.valid)]
    return Polygons(np.asarray(tri.points, dtype=np.float64), np.arange(0, 3 * len(t) + 1, 3, dtype=np.int64),
                    t.reshape(-1).astype(np.int64))


def voronoi(points) -> Polygons:
    """Voronoi cells of `points` clipped to their convex hull (the unit square for `square_points`), corners merged."""
    return conforming_cells(lepp.voronoi_cells(points))


def zigzag_strips(rows: int = 4, cols: int = 6, seed: int = 0) -> Polygons:
    """The unit square cut into `rows` horizontal strips by zigzag lines: non-convex, most not star-shaped.

    Line `j` has `cols + 1` points at `x = i / cols`, `y = j / rows` plus an
    alternating offset (none on the bottom and top lines); strip `j` is line
    `j` left to right, then line `j + 1` right to left.
    """
    rng = np.random.default_rng(seed)
    xs = np.linspace(0, 1, cols + 1)
    lines = []
    for j in range(rows + 1):
        y = np.full(cols + 1, j / rows)
        if 0 < j < rows:
            y += (0.35 / rows) * (-1.0) ** np.arange(cols + 1) * rng.uniform(0.6, 1.0, cols + 1)
        lines.append(np.c_[xs, y])
    pts = np.concatenate(lines)
    ids = np.arange(pts.shape[0]).reshape(rows + 1, cols + 1)
    polys = [np.concatenate([ids[j], ids[j + 1][::-1]]) for j in range(rows)]
    sizes = [len(p) for p in polys]
    return Polygons(pts, np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64), np.concatenate(polys))


HOLED_SQUARE = {
    "vertices": [[0, 0], [1, 0], [1, 1], [0, 1], [0.3, 0.3], [0.6, 0.35], [0.55, 0.7], [0.35, 0.6]],
    "segments": [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]],
    "holes": [[0.45, 0.5]],
}

L_SHAPE = {  # (-1, 1)^2 without the quadrant x > 0, y < 0; the re-entrant corner at the origin
    "vertices": [[-1, -1], [0, -1], [0, 0], [1, 0], [1, 1], [-1, 1]],
    "segments": [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0]],
}


def families():
    """`{name: mesh}`: the patch-test families, small."""
    pts = square_points(150, seed=3)
    holed, _ = lepp.mesh_domain(HOLED_SQUARE, min_angle=25, max_area=0.004)
    lshape, _ = lepp.mesh_domain(L_SHAPE, repair="middle", min_angle=25, max_area=0.01)
    return {
        "uniform-max-area": lepp.mesh(pts),
        "uniform-middle": lepp.mesh(pts, repair="middle"),
        "clustered": lepp.mesh(square_points(150, seed=4, cluster=True)),
        "holes": holed,
        "l-shape": lshape,
        "voronoi": voronoi(pts),
        "zigzag": zigzag_strips(),
        "triangles": triangles_of(lepp.mesh(pts)),
    }
