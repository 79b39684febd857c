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


# --- added for the kernel tests (independent of lepp; do not import lepp here) ---


def directed_half_edges(triangles):
    """dict (origin, target) -> half-edge id 3t + j."""
    d = {}
    for t, tri in enumerate(np.asarray(triangles).tolist()):
        for j in range(3):
            d[(tri[j], tri[(j + 1) % 3])] = 3 * t + j
    return d


def twins(triangles):
    """Twin of every half-edge (None on the boundary), from a dict of directed edges."""
    tris = np.asarray(triangles).tolist()
    d = directed_half_edges(triangles)
    return [d.get((tri[(j + 1) % 3], tri[j])) for tri in tris for j in range(3)]


def parents(points, triangles):
    """Parent of each triangle: neighbour across its longest edge; terminal pair -> smaller id; boundary -> itself."""
    lo = longest(points, triangles)
    tw = twins(triangles)
    par = []
    for t in range(len(lo)):
        h = tw[3 * t + lo[t]]
        par.append(t if h is None else h // 3)
    out = []
    for t, p in enumerate(par):
        out.append(min(t, p) if par[p] == t else p)
    return np.array(out)


def roots(points, triangles):
    """Root of each triangle's region, walking the Lepp one step at a time.

    The root is the smaller of the two triangles of the terminal edge, or the
    triangle whose longest edge is on the boundary.
    """
    lo = longest(points, triangles)
    tw = twins(triangles)
    out = []
    for t in range(len(lo)):
        cur, steps = t, 0
        while True:
            h = tw[3 * cur + lo[cur]]
            if h is None:
                break
            n = h // 3
            if h % 3 == lo[n]:
                cur = min(cur, n)
                break
            cur = n
            steps += 1
            assert steps <= len(lo), "Lepp loops"
        out.append(cur)
    return np.array(out)


def regions_by_root(points, triangles):
    """Region ids numbered in increasing order of the root triangle (the kernels' numbering)."""
    r = roots(points, triangles)
    order = sorted(set(r.tolist()))
    rank = {x: i for i, x in enumerate(order)}
    return np.array([rank[x] for x in r.tolist()]), np.array(order)


def is_frontier_label(lab):
    return np.isin(np.asarray(lab), (FRONTIER, BOUNDARY_TERMINAL))


def fan_starts(triangles, lab):
    """Fan start of every half-edge: rotate clockwise (h -> next(twin(h))) until a frontier half-edge."""
    tw = twins(triangles)
    fr = is_frontier_label(lab)
    out = []
    for h0 in range(len(tw)):
        h, steps = h0, 0
        while not fr[h]:
            g = tw[h]
            assert g is not None, "boundary half-edge not frontier"
            h = g - g % 3 + (g + 1) % 3
            steps += 1
            assert steps <= len(tw), "no frontier edge around the vertex"
        out.append(h)
    return np.array(out)


def first_marked(succ, marked):
    """First marked element on every chain, or None if a chain cycles without one."""
    succ = list(np.asarray(succ).tolist())
    marked = list(np.asarray(marked).tolist())
    out = []
    for i in range(len(succ)):
        j, steps = i, 0
        while not marked[j] and steps <= len(succ):
            j = succ[j]
            steps += 1
        out.append(j if marked[j] else None)
    return out


def non_frontier_components(triangles, lab):
    """Components of triangles joined across non-frontier edges (union-find): (T,) component ids, canonical."""
    tw = twins(triangles)
    fr = is_frontier_label(lab)
    T = len(tw) // 3
    parent = list(range(T))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for h, g in enumerate(tw):
        if g is not None and not fr[h]:
            a, b = find(h // 3), find(g // 3)
            if a != b:
                parent[max(a, b)] = min(a, b)
    return canonical([find(t) for t in range(T)])
