"""Independent plain NumPy/Python references for the kernels (no lepp kernel code).

Deliberately written differently from the kernels: edges are keyed with
Python tuples, neighbours are found with a dict, Lepp chains are walked one
triangle at a time.
"""

from __future__ import annotations

import numpy as np

FRONTIER, INTERNAL, TERMINAL, BOUNDARY_TERMINAL = 0, 1, 2, 3


def edge_map(triangles):
    """dict (min, max) -> list of (t, j) with half-edge j of t on that edge."""
    m = {}
    for t, tri in enumerate(np.asarray(triangles).tolist()):
        for j in range(3):
            a, b = tri[j], tri[(j + 1) % 3]
            m.setdefault((min(a, b), max(a, b)), []).append((t, j))
    return m


def longest(points, triangles):
    pts = np.asarray(points)
    out = []
    for tri in np.asarray(triangles).tolist():
        keys = []
        for j in range(3):
            a, b = tri[j], tri[(j + 1) % 3]
            d = pts[b] - pts[a]
            keys.append((d[0] * d[0] + d[1] * d[1], min(a, b), max(a, b), j))
        out.append(max(keys)[3])
    return np.array(out)


def labels(points, triangles):
    lo = longest(points, triangles)
    em = edge_map(triangles)
    lab = np.zeros(3 * len(lo), dtype=np.int8)
    for sides in em.values():
        own = [lo[t] == j for t, j in sides]
        if len(sides) == 1:
            t, j = sides[0]
            lab[3 * t + j] = BOUNDARY_TERMINAL if own[0] else FRONTIER
        else:
            n = sum(own)
            for t, j in sides:
                lab[3 * t + j] = [FRONTIER, INTERNAL, TERMINAL][n]
    return lab


def regions(points, triangles):
    """Region of each triangle as the terminal edge its Lepp ends at (walked step by step)."""
    tris = np.asarray(triangles).tolist()
    lo = longest(points, triangles)
    em = edge_map(triangles)
    term_of = []
    for t in range(len(tris)):
        cur, steps = t, 0
        while True:
            a, b = tris[cur][lo[cur]], tris[cur][(lo[cur] + 1) % 3]
            key = (min(a, b), max(a, b))
            nbrs = [s for s, _ in em[key] if s != cur]
            if not nbrs:
                break  # boundary terminal edge
            n = nbrs[0]
            if lo[n] == [j for s, j in em[key] if s == n][0]:
                break  # terminal edge
            cur = n
            steps += 1
            assert steps <= len(tris), "Lepp loops"
        term_of.append(key)
    # number regions by smallest triangle id holding that terminal edge, in order
    first = {}
    for t, k in enumerate(term_of):
        first.setdefault(k, t)
    order = sorted(first.values())
    rank = {term_of[t]: i for i, t in enumerate(order)}
    return np.array([rank[k] for k in term_of])


def region_stats(points, triangles, region, lab):
    pts = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles)
    R = int(region.max()) + 1
    area = np.zeros(R)
    perim = np.zeros(R)
    ntri = np.bincount(region, minlength=R)
    verts = [set() for _ in range(R)]
    for t, tri in enumerate(tris.tolist()):
        a, b, c = pts[tri]
        area[region[t]] += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        verts[region[t]].update(tri)
        for j in range(3):
            if lab[3 * t + j] in (FRONTIER, BOUNDARY_TERMINAL):
                perim[region[t]] += float(np.hypot(*(pts[tri[(j + 1) % 3]] - pts[tri[j]])))
    return area, perim, ntri, np.array([len(v) for v in verts])


def canonical(region):
    """Relabel a partition by order of first appearance (to compare partitions)."""
    region = np.asarray(region)
    _, first = np.unique(region, return_index=True)
    order = np.argsort(first)
    rank = np.empty(order.size, dtype=np.int64)
    rank[order] = np.arange(order.size)
    return rank[np.searchsorted(np.unique(region), region)]
