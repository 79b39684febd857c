"""Independent plain NumPy/Python references for the kernels (no lepp kernel code).

Deliberately written differently from the kernels: edges are keyed with
Python tuples, neighbours are found with a dict, Lepp chains are walked one
triangle at a time.

Every function that depends on the longest edges takes `exact=False`: by
default squared lengths are computed in the points' own dtype (NumPy
scalars, rounded); with `exact=True` they are `fractions.Fraction`s of the
coordinates widened to float64 (`Fraction(float(x))` is exact, float32
widens exactly), so ties are true ties and only the vertex ids break them.
`exact_longest`, `exact_labels` and `exact_regions` are shorthands.
"""

from __future__ import annotations

from fractions import Fraction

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


def longest(points, triangles, exact=False):
    """Local index of every triangle's longest edge: key (squared length, smaller id, larger id).

    `exact`: squared lengths as Fractions of the float64-widened coordinates (module docs).
    """
    pts = np.asarray(points)
    if exact:
        pts = [(Fraction(float(x)), Fraction(float(y))) for x, y in pts.tolist()]
    out = []
    for tri in np.asarray(triangles).tolist():
        keys = []
        for j in range(3):
            a, b = tri[j], tri[(j + 1) % 3]
            dx, dy = pts[b][0] - pts[a][0], pts[b][1] - pts[a][1]
            keys.append((dx * dx + dy * dy, min(a, b), max(a, b), j))
        out.append(max(keys)[3])
    return np.array(out)


def exact_longest(points, triangles):
    """`longest` with exact squared lengths of the float64-widened coordinates."""
    return longest(points, triangles, exact=True)


def labels(points, triangles, exact=False):
    lo = longest(points, triangles, exact)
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


def exact_labels(points, triangles):
    """`labels` from `exact_longest`."""
    return labels(points, triangles, exact=True)


def regions(points, triangles, exact=False):
    """Region of each triangle as the terminal edge its Lepp ends at (walked step by step)."""
    tris = np.asarray(triangles).tolist()
    lo = longest(points, triangles, exact)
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


def exact_regions(points, triangles):
    """`regions` from `exact_longest` (canonical numbering: first appearance)."""
    return regions(points, triangles, exact=True)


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


# --- added for the polygon tests (plain geometry and flood fills; no lepp) ---


def orient(a, b, c):
    """Twice the signed area of triangles `(a, b, c)`; arrays `(..., 2)` broadcast."""
    a, b, c = (np.asarray(x, dtype=np.float64) for x in (a, b, c))
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])


def shoelace(xy) -> float:
    """Signed area of the closed polygon with vertices `xy` `(k, 2)` (positive if counter-clockwise)."""
    xy = np.asarray(xy, dtype=np.float64)
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def segments_intersect(p1, p2, q1, q2):
    """Whether closed segments `p1 p2` and `q1 q2` share a point (touching and collinear overlap count).

    Arrays `(..., 2)` broadcast; returns a bool array.
    """
    p1, p2, q1, q2 = (np.asarray(x, dtype=np.float64) for x in (p1, p2, q1, q2))
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    proper = (np.sign(d1) * np.sign(d2) < 0) & (np.sign(d3) * np.sign(d4) < 0)

    def on_segment(a, b, c, d):  # c collinear with a b (d == 0) and inside its bounding box
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        return (d == 0) & np.all((c >= lo) & (c <= hi), axis=-1)

    return proper | on_segment(q1, q2, p1, d1) | on_segment(q1, q2, p2, d2) | on_segment(p1, p2, q1, d3) | on_segment(p1, p2, q2, d4)


def polygon_defects(ids, points) -> list[str]:
    """Why the closed polygon with vertex ids `ids` is not simple (empty list: it is simple).

    O(k^2): a repeated vertex, two non-adjacent edges sharing a point, or two
    consecutive edges folding back onto each other.
    """
    ids = np.asarray(ids)
    k = ids.size
    out = []
    if k < 3:
        return [f"only {k} vertices"]
    _, cnt = np.unique(ids, return_counts=True)
    if (cnt > 1).any():
        out.append(f"repeated vertices {np.unique(ids)[cnt > 1].tolist()}")
    xy = np.asarray(points, dtype=np.float64)[ids]
    a, b = xy, np.roll(xy, -1, axis=0)
    i, j = np.triu_indices(k, 2)
    keep = ~((i == 0) & (j == k - 1))  # edges 0 and k-1 are adjacent
    i, j = i[keep], j[keep]
    hit = segments_intersect(a[i], b[i], a[j], b[j])
    if hit.any():
        out.append(f"non-adjacent edges intersect: {list(zip(i[hit].tolist(), j[hit].tolist()))[:5]}")
    c = np.roll(xy, -2, axis=0)  # edge (a, b) then (b, c): folding back if collinear and c on the a side
    fold = (orient(a, b, c) == 0) & (np.sum((a - b) * (c - b), axis=1) > 0)
    if fold.any():
        out.append(f"edges fold back at positions {np.flatnonzero(fold)[:5].tolist()}")
    return out


def points_in_polygon(query, xy) -> np.ndarray:
    """Even-odd (ray crossing) test of `query` `(n, 2)` against the polygon `xy` `(k, 2)`.

    Points on the boundary may go either way; call it with points strictly inside or outside.
    """
    q = np.asarray(query, dtype=np.float64)
    a = np.asarray(xy, dtype=np.float64)
    b = np.roll(a, -1, axis=0)
    qx, qy = q[:, None, 0], q[:, None, 1]
    straddle = (a[None, :, 1] > qy) != (b[None, :, 1] > qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[None, :, 0] + (qy - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (b[None, :, 1] - a[None, :, 1])
    return (np.sum(straddle & (x_cross > qx), axis=1) % 2) == 1


def undirected_edges(triangles, mask=None) -> dict:
    """dict `(min, max)` -> list of half-edge ids on that edge (of the half-edges where `mask`, if given)."""
    m = {}
    for t, tri in enumerate(np.asarray(triangles).tolist()):
        for j in range(3):
            h = 3 * t + j
            if mask is not None and not mask[h]:
                continue
            a, b = tri[j], tri[(j + 1) % 3]
            m.setdefault((min(a, b), max(a, b)), []).append(h)
    return m


def tips_of_frontier(triangles, frontier, num_points: int) -> np.ndarray:
    """Barrier-edge tips: vertices with exactly one incident (undirected) frontier edge, sorted.

    `frontier` `(3T,)` bool over the triangles given (no padding).
    """
    deg = np.zeros(num_points, dtype=np.int64)
    for a, b in undirected_edges(triangles, np.asarray(frontier, dtype=bool)):
        deg[a] += 1
        deg[b] += 1
    return np.flatnonzero(deg == 1)


def frontier_components(triangles, frontier) -> np.ndarray:
    """Canonical component ids of triangles joined across non-frontier edges (`frontier` `(3T,)` bool)."""
    lab = np.where(np.asarray(frontier, dtype=bool), FRONTIER, INTERNAL)
    return non_frontier_components(triangles, lab)


def _topology(triangles):
    """(triangle lists, twins, undirected edge map) of `triangles`, cached by content (repeated flood fills)."""
    tris = np.ascontiguousarray(np.asarray(triangles, dtype=np.int64))
    key = (tris.shape, tris.tobytes())
    if _TOPOLOGY.get("key") != key:
        _TOPOLOGY.update(key=key, value=(tris.tolist(), twins(tris), undirected_edges(tris)))
    return _TOPOLOGY["value"]


_TOPOLOGY: dict = {}


def flood(triangles, frontier, start: int, blocked=frozenset()) -> set:
    """Triangles reached from `start` across edges that are not frontier and not in `blocked` (edge keys)."""
    tris, tw, _ = _topology(triangles)
    seen, stack = {start}, [start]
    while stack:
        t = stack.pop()
        for j in range(3):
            h = 3 * t + j
            g = tw[h]
            a, b = tris[t][j], tris[t][(j + 1) % 3]
            if g is None or frontier[h] or (min(a, b), max(a, b)) in blocked:
                continue
            if g // 3 not in seen:
                seen.add(g // 3)
                stack.append(g // 3)
    return seen


def angular_walks(points, triangles, frontier, group) -> dict:
    """Boundary cycles of every group, found geometrically (no half-edge arithmetic).

    The frontier half-edges of group `g` are those of its triangles; after
    `u -> v` the walk takes, among them, the one leaving `v` that comes first
    turning clockwise from the direction `v -> u` (itself last: a tip turns
    back). Returns dict `g -> list of cycles`, each a list of half-edge ids
    starting at the smallest id of the cycle.
    """
    pts = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles).tolist()
    group = np.asarray(group)
    out_edges = {}
    for t, tri in enumerate(tris):
        for j in range(3):
            if frontier[3 * t + j]:
                out_edges.setdefault((int(group[t]), tri[j]), []).append(3 * t + j)

    def ends(h):
        t, j = divmod(h, 3)
        return tris[t][j], tris[t][(j + 1) % 3]

    def successor(h):
        u, v = ends(h)
        back = np.arctan2(*(pts[u] - pts[v])[::-1])
        best, best_turn = None, None
        for g in out_edges[(int(group[h // 3]), v)]:
            w = ends(g)[1]
            turn = (back - np.arctan2(*(pts[w] - pts[v])[::-1])) % (2 * np.pi)
            turn = 2 * np.pi if turn == 0 else turn  # going back along u comes last
            if best_turn is None or turn < best_turn:
                best, best_turn = g, turn
        return best

    cycles = {}
    left = {h for hs in out_edges.values() for h in hs}
    while left:
        h0 = min(left)
        cyc, h = [], h0
        while True:
            cyc.append(h)
            left.discard(h)
            h = successor(h)
            if h == h0:
                break
            assert h in left, "walk entered another cycle"
        cycles.setdefault(int(group[h0 // 3]), []).append(cyc)
    return cycles


def clockwise_candidates(points, triangles, frontier, tip: int) -> tuple[int, list[int]]:
    """At a barrier-edge tip: the barrier's other end and the other neighbours of `tip`, clockwise from it.

    Ordered by the clockwise angle from the direction `tip -> barrier end`.
    """
    pts = np.asarray(points, dtype=np.float64)
    nbrs, barrier = set(), []
    for (a, b), hs in _topology(triangles)[2].items():
        if tip in (a, b):
            w = b if a == tip else a
            nbrs.add(w)
            if any(frontier[h] for h in hs):
                barrier.append(w)
    assert len(barrier) == 1, f"vertex {tip} is not a tip"
    (u,) = barrier

    def angle(w):
        d = pts[w] - pts[tip]
        return np.arctan2(d[1], d[0])

    others = sorted(nbrs - {u}, key=lambda w: (angle(u) - angle(w)) % (2 * np.pi))
    return u, others


def triangle_area_list(points, triangles) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles)
    return 0.5 * orient(pts[t[:, 0]], pts[t[:, 1]], pts[t[:, 2]])


def max_area_split(points, triangles, frontier, tip: int, num_tips: int):
    """Brute force of the paper's maximum-area split (Definitions 3.1-3.2) at one tip.

    The polygon is the flood fill of the triangles around `tip`; `num_tips` is
    its `b`. Each candidate (an internal edge at the tip, clockwise from the
    barrier edge) is cut in turn and the two sides flood-filled for `A1` and
    `A2`. Returns `(candidates, delta, choice)`: the far vertices of the
    candidate edges, `dA = |min(A1, A2) - A / (b + 1)|` for each, and the index
    of the first candidate after which `dA` no longer decreases (the last one if
    it always decreases).
    """
    tris = np.asarray(triangles)
    area = triangle_area_list(points, tris)
    _, cands = clockwise_candidates(points, tris, frontier, tip)
    t0 = int(np.flatnonzero((tris == tip).any(axis=1))[0])
    poly = flood(tris, frontier, t0)
    A = float(area[sorted(poly)].sum())
    und = _topology(tris)[2]
    delta = []
    for w in cands:
        key = (min(tip, w), max(tip, w))
        t1, t2 = (h // 3 for h in und[key])
        s1 = flood(tris, frontier, t1, blocked={key})
        s2 = flood(tris, frontier, t2, blocked={key})
        assert not (s1 & s2) and (s1 | s2) == poly, "an internal edge at a tip does not split the polygon"
        a1, a2 = float(area[sorted(s1)].sum()), float(area[sorted(s2)].sum())
        delta.append(abs(min(a1, a2) - A / (num_tips + 1)))
    choice = len(cands) - 1
    for i in range(len(cands) - 1):
        if delta[i + 1] >= delta[i]:
            choice = i
            break
    return cands, np.array(delta), choice


def subtree_sums(parent, weight) -> np.ndarray:
    """Sum of `weight` over every node's subtree in the forest `parent` (roots are their own parent), by DFS."""
    parent = np.asarray(parent).tolist()
    children = [[] for _ in parent]
    for v, p in enumerate(parent):
        if p != v:
            children[p].append(v)
    out = np.zeros(len(parent))
    for r in (v for v, p in enumerate(parent) if p == v):
        order, stack = [], [r]
        while stack:
            v = stack.pop()
            order.append(v)
            stack.extend(children[v])
        for v in reversed(order):
            out[v] = weight[v] + sum(out[c] for c in children[v])
    return out


def repair_reference(points, triangles, frontier, criterion: str = "max-area") -> np.ndarray:
    """Barrier repair simulated one cut at a time with the brute-force helpers; returns the final frontier.

    Every polygon is repaired independently; inside one polygon its open tips
    are taken in increasing vertex id (the order `lepp.mesh` uses), the
    polygon's `A` and `b` recomputed by flood fill before each cut. `criterion`:
    `"max-area"` (`max_area_split`) or `"middle"` (candidate `m // 2` of `m`).
    Pinches are not split here.
    """
    tris = np.asarray(triangles)
    V = len(points)
    fr = np.array(frontier, dtype=bool)
    d = directed_half_edges(tris)
    while True:
        tips = tips_of_frontier(tris, fr, V)
        if tips.size == 0:
            return fr
        tip = int(tips[0])
        poly = flood(tris, fr, int(np.flatnonzero((tris == tip).any(axis=1))[0]))
        in_poly = np.zeros(V, dtype=bool)
        in_poly[tris[sorted(poly)].ravel()] = True
        b = int(in_poly[tips].sum())  # a tip's triangles all lie in its polygon
        if criterion == "max-area":
            cands, _, choice = max_area_split(points, tris, fr, tip, b)
        else:
            _, cands = clockwise_candidates(points, tris, fr, tip)
            choice = len(cands) // 2
        w = cands[choice]
        fr[d[(tip, w)]] = True
        fr[d[(w, tip)]] = True


def polygon_mesh_violations(mesh, points, triangles, repaired: bool) -> list[str]:
    """Everything wrong with a polygon mesh, checked with the plain helpers above (empty list: all good).

    `mesh` is read only through its arrays (`offsets`, `vertices`,
    `half_edges`, `polygon_of_triangle`, `region_of_triangle`, `labels`,
    `frontier`, `tips`, `tips_per_polygon`), which may come from a padded
    triangulation; `points` `(V, 2)` and `triangles` `(T, 3)` are the real
    (unpadded) ones. Checks: CSR layout; every polygon edge is a
    triangulation edge and its half-edge is a frontier half-edge on the
    polygon's side; every frontier half-edge is walked exactly once; a polygon
    with k edges holds k - 2 triangles; the polygons are the components of the
    triangles across non-frontier edges and refine the regions; every point is
    a polygon vertex; polygons are counter-clockwise, their shoelace areas are
    their triangles' areas and add up to the domain's; every triangle's
    centroid is inside exactly one polygon, its own; the tips are the
    vertices with exactly one region frontier edge; and if `repaired`, every
    polygon is simple, no frontier edge has the same polygon on both sides and
    no tip remains.
    """
    bad = []
    pts = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles)
    V, T = pts.shape[0], tris.shape[0]
    off = np.asarray(mesh.offsets)
    verts = np.asarray(mesh.vertices)
    hes = np.asarray(mesh.half_edges)
    pot_all = np.asarray(mesh.polygon_of_triangle)
    pot = pot_all[:T]
    fr = np.asarray(mesh.frontier)[: 3 * T].astype(bool)
    P = off.size - 1
    if off[0] != 0 or off[-1] != verts.size or hes.size != verts.size or (np.diff(off) < 3).any():
        return [f"bad CSR: offsets {off[:3]}..{off[-1]}, {verts.size} vertices, {hes.size} half-edges"]
    if pot.min(initial=0) < 0 or pot.max(initial=0) >= P or (pot_all[T:] < P).any():
        return ["polygon_of_triangle out of range (or padding in a polygon)"]
    ntri = np.bincount(pot, minlength=P)
    sizes = np.diff(off)
    if not np.array_equal(sizes - 2, ntri):
        p = int(np.flatnonzero(sizes - 2 != ntri)[0])
        bad.append(f"polygon {p} has {sizes[p]} edges but {ntri[p]} triangles")
    if not ((verts >= 0) & (verts < V)).all() or not np.isin(np.arange(V), verts).all():
        bad.append("some point is no polygon vertex (or a vertex id is out of range)")
    d = directed_half_edges(tris)
    tw = twins(tris)
    tri_area = triangle_area_list(pts, tris)
    total = float(tri_area.sum())
    grp_area = np.bincount(pot, weights=tri_area, minlength=P)
    walked = np.zeros(3 * T, dtype=np.int64)
    centroids = pts[tris].mean(axis=1)
    inside_count = np.zeros(T, dtype=np.int64)
    inside_own = np.zeros(T, dtype=bool)
    areas = np.zeros(P)
    for p in range(P):
        ids = verts[off[p] : off[p + 1]]
        hs = hes[off[p] : off[p + 1]]
        nxt = np.roll(ids, -1)
        for a, b, h in zip(ids.tolist(), nxt.tolist(), hs.tolist()):
            if d.get((a, b)) != h:
                bad.append(f"polygon {p}: edge {a}->{b} is not half-edge {h} of the triangulation")
                break
            if not fr[h] or pot[h // 3] != p:
                bad.append(f"polygon {p}: half-edge {h} is not a frontier half-edge of this polygon")
                break
            walked[h] += 1
        xy = pts[ids]
        areas[p] = shoelace(xy)
        if repaired:
            why = polygon_defects(ids, pts)
            if why:
                bad.append(f"polygon {p} ({ids.tolist()}) is not simple: {why}")
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        cand = np.flatnonzero(np.all((centroids >= lo) & (centroids <= hi), axis=1))
        inside = cand[points_in_polygon(centroids[cand], xy)]
        inside_count[inside] += 1
        inside_own[inside[pot[inside] == p]] = True
    if (walked[fr] != 1).any() or (walked[~fr] != 0).any():
        bad.append(f"{int((walked[fr] != 1).sum())} frontier half-edges not walked exactly once")
    if not (areas > 0).all():
        bad.append(f"polygons {np.flatnonzero(areas <= 0)[:5].tolist()} are not counter-clockwise")
    if not np.allclose(areas, grp_area, rtol=1e-9, atol=1e-12 * max(total, 1.0)):
        bad.append("polygon shoelace areas differ from their triangles' areas")
    if not np.isclose(areas.sum(), total, rtol=1e-9):
        bad.append(f"polygon areas sum to {areas.sum()}, the triangulation's area is {total}")
    if not ((inside_count == 1) & inside_own).all():
        t = int(np.flatnonzero(~((inside_count == 1) & inside_own))[0])
        bad.append(f"centroid of triangle {t} is in {inside_count[t]} polygons (own polygon {pot[t]}: {inside_own[t]})")
    if not np.array_equal(frontier_components(tris, fr), canonical(pot)):
        bad.append("polygons are not the components of the triangles across non-frontier edges")
    region = np.asarray(mesh.region_of_triangle)[:T]
    if np.unique(pot.astype(np.int64) * (T + 1) + region).size != P:
        bad.append("some polygon spans two regions")
    # border half-edges of real triangles must all be frontier; interior ones separate polygons
    for h in range(3 * T):
        g = tw[h]
        if g is None:
            if not fr[h]:
                bad.append(f"boundary half-edge {h} is not frontier")
                break
            continue
        if fr[h] != fr[g]:
            bad.append(f"half-edge {h} and its twin disagree on being frontier")
            break
        if not fr[h] and pot[h // 3] != pot[g // 3]:
            bad.append(f"non-frontier half-edge {h} joins polygons {pot[h // 3]} and {pot[g // 3]}")
            break
        if repaired and fr[h] and pot[h // 3] == pot[g // 3]:
            bad.append(f"barrier edge {h} (polygon {pot[h // 3]} on both sides) remains after repair")
            break
    region_fr = is_frontier_label(np.asarray(mesh.labels)[: 3 * T])
    if not np.array_equal(frontier_components(tris, region_fr), canonical(region)):
        bad.append("region_of_triangle is not the components across region frontier edges")
    if not np.array_equal(np.sort(np.asarray(mesh.tips)), tips_of_frontier(tris, region_fr, V)):
        bad.append("tips differ from the vertices with exactly one region frontier edge")
    tpp = np.asarray(mesh.tips_per_polygon)
    if tpp.shape != (P,) or int(tpp.sum()) != len(mesh.tips):
        bad.append("tips_per_polygon has the wrong shape or sum")
    if repaired:
        left = tips_of_frontier(tris, fr, V)
        if left.size:
            bad.append(f"tips remain after repair: {left[:5].tolist()}")
    return bad


def has_pinch(triangles, frontier) -> bool:
    """Whether some group of triangles (joined across non-frontier edges) has two frontier edges leaving one vertex.

    Without barrier edges that is a polygon touching itself at a vertex.
    """
    comp = frontier_components(triangles, frontier)
    tris = np.asarray(triangles)
    h = np.flatnonzero(frontier)
    key = comp[h // 3].astype(np.int64) * (int(tris.max()) + 1) + tris[h // 3, h % 3]
    return np.unique(key).size < key.size
