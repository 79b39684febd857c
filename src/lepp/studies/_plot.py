"""Drawing polygon meshes with matplotlib collections.

One `PolyCollection` holds every polygon and one `LineCollection` each layer of
edges (triangulation, frontier, barrier, repair cuts), so a figure with 100,000
polygons draws as fast as one with 10. Line widths and marker sizes shrink with
the number of polygons unless given.

Everything here runs on the host (NumPy + matplotlib); nothing is jittable.
matplotlib is imported lazily: `import lepp` does not need it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_mesh", "polygon_adjacency", "neighbour_colouring"]

# Colour-blind-safe qualitative palette (Okabe-Ito, without black and yellow-ish
# duplicates) lightened for faces; "neighbours" colouring cycles through it.
_FACE_PALETTE = (
    "#9ecae1", "#fdae6b", "#a1d99b", "#fcbba1", "#bcbddc",
    "#fdd0a2", "#c7e9c0", "#d9d9d9", "#f7b6d2", "#c6dbef",
)


def _polygon_edges(offsets: np.ndarray, vertices: np.ndarray):
    """Directed polygon edges `(N,)` origins, `(N,)` targets and `(N,)` polygon ids."""
    n = vertices.size
    nxt = np.arange(n, dtype=np.int64) + 1
    if n:
        nxt[offsets[1:] - 1] = offsets[:-1]
    owner = np.repeat(np.arange(offsets.size - 1, dtype=np.int64), np.diff(offsets))
    return vertices.astype(np.int64), vertices[nxt].astype(np.int64), owner


def polygon_adjacency(offsets, vertices, num_points: int | None = None) -> np.ndarray:
    """Pairs of polygons sharing an edge, from the CSR polygons alone (host, NumPy).

    **Arguments:**

    - `offsets`: `(P + 1,)` int, `vertices`: `(N,)` int, CSR polygons.
    - `num_points`: number of vertices (default `vertices.max() + 1`).

    **Returns:** `(E, 2)` int64 polygon pairs `i < j`, each shared edge once
    (two polygons sharing several edges appear several times). Not jittable.
    """
    offsets = np.asarray(offsets, dtype=np.int64)
    vertices = np.asarray(vertices, dtype=np.int64)
    if vertices.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    V = int(vertices.max()) + 1 if num_points is None else int(num_points)
    a, b, owner = _polygon_edges(offsets, vertices)
    key = np.minimum(a, b) * V + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    k = key[order]
    same = np.flatnonzero(k[1:] == k[:-1])
    p, q = owner[order[same]], owner[order[same + 1]]
    keep = p != q
    pairs = np.stack([np.minimum(p, q)[keep], np.maximum(p, q)[keep]], axis=1)
    return pairs


def neighbour_colouring(num_polygons: int, pairs: np.ndarray, seed: int = 0) -> np.ndarray:
    """Colour ids `(P,)` int64 such that polygons in `pairs` get different colours.

    Vectorised Jones-Plassmann colouring: in each round every uncoloured polygon
    whose random priority beats all its uncoloured neighbours takes the smallest
    colour none of its coloured neighbours has (a 64-bit mask per polygon).
    Planar adjacency graphs need about five or six colours. Host, not jittable.
    """
    P = int(num_polygons)
    colour = np.full(P, -1, dtype=np.int64)
    if P == 0:
        return colour
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    u = np.concatenate([pairs[:, 0], pairs[:, 1]])
    v = np.concatenate([pairs[:, 1], pairs[:, 0]])
    prio = np.random.default_rng(seed).permutation(P)
    while (colour < 0).any():
        free = colour < 0
        # u loses if some uncoloured neighbour v has a higher priority
        lose = free[u] & free[v] & (prio[v] > prio[u])
        beaten = np.zeros(P, dtype=bool)
        beaten[u[lose]] = True
        pick = free & ~beaten
        used = np.zeros(P, dtype=np.uint64)
        done = ~free[v] & pick[u]
        np.bitwise_or.at(used, u[done], np.left_shift(np.uint64(1), np.minimum(colour[v[done]], 63).astype(np.uint64)))
        # smallest zero bit: isolate lowest set bit of ~used
        inv = ~used[pick]
        low = inv & (~inv + np.uint64(1))
        colour[pick] = np.log2(low.astype(np.float64)).astype(np.int64)
    return colour


def _mesh_arrays(mesh):
    points = np.asarray(mesh.points, dtype=np.float64)
    offsets = np.asarray(mesh.offsets, dtype=np.int64)
    vertices = np.asarray(mesh.vertices, dtype=np.int64)
    return points, offsets, vertices


def _auto_width(num_polygons: int) -> float:
    return float(np.clip(1.2 * np.sqrt(200.0 / max(num_polygons, 1)), 0.05, 1.2))


def _triangle_segments(tri, which: np.ndarray) -> np.ndarray:
    """`(K, 2, 2)` segments of the half-edges `which` of a triangulation (each edge once)."""
    pts = np.asarray(tri.points, dtype=np.float64)
    tris = np.asarray(tri.triangles)
    twins = np.asarray(tri.twins)
    nh = twins.shape[0]
    h = np.flatnonzero(which)
    tw = twins[h]
    # keep one half-edge of every interior pair
    h = h[(tw >= nh) | (h < tw) | ~which[np.minimum(tw, nh - 1)]]
    a = tris.reshape(-1)[h]
    b = tris[h // 3, (h % 3 + 1) % 3]
    return np.stack([pts[a], pts[b]], axis=1)


def plot_mesh(
    mesh,
    ax=None,
    *,
    color=None,
    cmap=None,
    vmin=None,
    vmax=None,
    colorbar: bool | str = False,
    facecolor="#dbe7f3",
    edgecolor="#1a1a1a",
    linewidth: float | None = None,
    alpha: float = 1.0,
    show_triangulation: bool = False,
    show_frontier: bool = False,
    show_tips: bool = False,
    show_repairs: bool = False,
    show_vertices: bool = False,
    tips=None,
    title: str | None = None,
    seed: int = 0,
):
    """Draw a polygon mesh on a matplotlib `Axes` and return the `Axes`.

    **Arguments:**

    - `mesh`: a `lepp.PolygonMesh`, or any object with `points` `(V, 2)`,
      `offsets` `(P + 1,)` and `vertices` `(N,)` (e.g. a mesh read from OFF).
      The triangulation layers need a `PolygonMesh` (its `triangulation`,
      `labels`, `frontier`, `region_of_triangle`).
    - `ax`: the `Axes` to draw on (default: a new figure).
    - `color`: `None` (every face `facecolor`), `"neighbours"` (a few colours,
      neighbouring polygons differ), a `(P,)` array of values mapped through
      `cmap` (`vmin`, `vmax`; NaN faces are drawn grey), or a `(P, 3|4)` RGB(A)
      array.
    - `colorbar`: add a colour bar for array colours (a string labels it).
    - `show_triangulation`: draw the triangle edges inside polygons (thin grey).
    - `show_frontier`: draw the frontier edges of the terminal-edge regions
      (before repair) in blue and the barrier edges among them in orange.
    - `show_repairs`: draw the edges the repair turned into polygon borders (red).
    - `show_tips`: mark the barrier-edge tips (`mesh.tips`, or `tips`: vertex ids).
    - `show_vertices`: mark the mesh vertices.
    - `linewidth`: polygon edge width (default shrinks with the polygon count).

    Not jittable (host drawing).
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection

    from ..kernels import is_frontier

    points, offsets, vertices = _mesh_arrays(mesh)
    P = offsets.size - 1
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 7))
    lw = _auto_width(P) if linewidth is None else float(linewidth)
    verts = np.split(points[vertices], offsets[1:-1]) if P else []

    coll = PolyCollection(verts, edgecolors=edgecolor, linewidths=lw, alpha=alpha, zorder=1)
    mappable = None
    if color is None:
        coll.set_facecolor(facecolor)
    elif isinstance(color, str):
        if color not in ("neighbours", "neighbors"):
            raise ValueError(f"color must be None, 'neighbours' or an array, got {color!r}")
        pairs = polygon_adjacency(offsets, vertices, points.shape[0])
        col = neighbour_colouring(P, pairs, seed=seed)
        pal = np.array(_FACE_PALETTE)
        coll.set_facecolor(list(pal[col % len(pal)]))
    else:
        c = np.asarray(color)
        if c.ndim == 2 and c.shape == (P, c.shape[1]) and c.shape[1] in (3, 4):
            coll.set_facecolor(c)
        elif c.shape == (P,):
            c = c.astype(np.float64)
            coll.set_array(np.ma.masked_invalid(c))
            cm = plt.get_cmap(cmap or "viridis")
            coll.set_cmap(cm.with_extremes(bad="#bdbdbd"))
            fin = c[np.isfinite(c)]
            lo = vmin if vmin is not None else (fin.min() if fin.size else 0.0)
            hi = vmax if vmax is not None else (fin.max() if fin.size else 1.0)
            coll.set_clim(lo, hi if hi > lo else lo + 1e-12)
            mappable = coll
        else:
            raise ValueError(f"color array must have shape ({P},) or ({P}, 3|4), got {c.shape}")
    ax.add_collection(coll)

    tri = getattr(mesh, "triangulation", None)
    need_tri = show_triangulation or show_frontier or show_repairs
    if need_tri and tri is None:
        raise ValueError(
            "show_triangulation/show_frontier/show_repairs need a PolygonMesh with its triangulation"
        )
    if need_tri:
        valid3 = np.repeat(np.asarray(tri.valid), 3)
        frontier_final = np.asarray(mesh.frontier) & valid3
        labels = np.asarray(mesh.labels)
        frontier0 = np.asarray(is_frontier(labels)) & valid3
        if show_triangulation:
            seg = _triangle_segments(tri, valid3 & ~frontier_final)
            ax.add_collection(LineCollection(seg, colors="#8c8c8c", linewidths=0.5 * lw, zorder=2))
        if show_frontier:
            twins = np.asarray(tri.twins)
            nh = twins.shape[0]
            reg = np.asarray(mesh.region_of_triangle)
            tw = np.minimum(twins, nh - 1)
            inner = twins < nh
            h = np.arange(nh)
            barrier = frontier0 & inner & (reg[h // 3] == reg[tw // 3])
            seg = _triangle_segments(tri, frontier0 & ~barrier)
            ax.add_collection(LineCollection(seg, colors="#2166ac", linewidths=1.3 * lw, zorder=3))
            seg = _triangle_segments(tri, barrier)
            ax.add_collection(LineCollection(seg, colors="#f08c00", linewidths=2.2 * lw, zorder=4))
        if show_repairs:
            seg = _triangle_segments(tri, frontier_final & ~frontier0)
            ax.add_collection(LineCollection(seg, colors="#d7301f", linewidths=2.0 * lw, zorder=4))
    if show_vertices:
        ax.scatter(points[:, 0], points[:, 1], s=(3 * lw) ** 2, c="k", zorder=5, linewidths=0)
    if show_tips:
        t = np.asarray(getattr(mesh, "tips", None) if tips is None else tips)
        if t is None or t.dtype == object:
            raise ValueError("show_tips needs mesh.tips or tips=")
        t = t.astype(np.int64)
        ax.scatter(points[t, 0], points[t, 1], s=max(4.0, (8 * lw) ** 2), c="#d7301f",
                   marker="o", edgecolors="white", linewidths=0.3 * lw + 0.2, zorder=6)

    if mappable is not None and colorbar:
        cb = ax.figure.colorbar(mappable, ax=ax, shrink=0.8)
        if isinstance(colorbar, str):
            cb.set_label(colorbar)
    if points.size:
        lo, hi = points.min(axis=0), points.max(axis=0)
        pad = 0.02 * float(max(hi - lo))
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    if title:
        ax.set_title(title)
    return ax
