"""Quality metrics of the polygons of a mesh, one value per polygon.

Per-vertex quantities (edge vectors, turns, interior angles) are computed for
all polygon vertices at once and reduced per polygon with JAX segment ops
(`_vertex_metrics`, jitted, shapes padded to power-of-two buckets). The kernel
(the set of points that see the whole polygon) is the intersection of the
inner half-planes of the polygon's edges; it is computed for the non-convex
polygons only (a convex polygon is its own kernel) from the interval that the
other half-planes leave on every edge line, vectorised over polygons of
similar size with NumPy in float64 (`kernel_areas`). Everything is computed
relative to each polygon's first vertex (`lepp.polygons.polygon_rings` gives it, with the next and
previous vertex of every vertex), so that far from the origin only the small
local differences are rounded (to float32 on JAX when x64 is off).

The metrics' names and meanings are in `lepp.studies._metrics`.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

from ..polygons import polygon_rings, shoelace_areas
from ..triangulation import bucket_size
from ._metrics import METRICS

__all__ = ["PolygonQuality", "polygon_quality", "kernel_areas"]

KERNEL_TOLERANCE = 1e-12  # relative to the polygon's size: a point this close to a half-plane is in it


@dataclasses.dataclass(frozen=True)
class PolygonQuality:
    """Per-polygon quality metrics (NumPy arrays, all of shape `(P,)`).

    `area`, `perimeter`, `min_angle`, `max_angle`, `edge_ratio` and
    `isoperimetric` have JAX's float dtype for the input points (float32
    unless `jax_enable_x64` is on); coordinates are taken relative to the
    first vertex of each polygon, in float64 on the host, before they go to
    JAX, so float32 keeps about 7 digits even far from the origin.
    `kernel_ratio` is float64 (host); counts are int32, `convex` and
    `star_shaped` bool. See the module docstring for the meaning of each
    metric.
    """

    area: np.ndarray
    perimeter: np.ndarray
    num_edges: np.ndarray
    min_angle: np.ndarray
    max_angle: np.ndarray
    num_reflex: np.ndarray
    convex: np.ndarray
    edge_ratio: np.ndarray
    isoperimetric: np.ndarray
    kernel_ratio: np.ndarray
    star_shaped: np.ndarray

    def __len__(self) -> int:
        return int(self.area.shape[0])

    def as_dict(self) -> dict:
        """`{metric name: (P,) array}` in `METRICS` order."""
        return {k: getattr(self, k) for k in METRICS}

    def summary(self) -> dict:
        """`{metric: {"min", "mean", "max"}}` as floats (bools averaged as fractions)."""
        out = {}
        for k, v in self.as_dict().items():
            x = np.asarray(v, dtype=np.float64)
            if x.size == 0:
                out[k] = {"min": float("nan"), "mean": float("nan"), "max": float("nan")}
            else:
                out[k] = {"min": float(x.min()), "mean": float(x.mean()), "max": float(x.max())}
        return out


    def report(self, hist: bool = False, bins: int = 10, width: int = 40) -> str:
        """A text table of min / mean / max per metric; with `hist`, a text histogram of each.

        Histograms have `bins` equal bins between the metric's min and max
        (booleans and counts with few values: one bar per value), bars up to
        `width` characters.
        """
        if bins < 1 or width < 1:
            raise ValueError("bins and width must be positive")
        lines = [f"{len(self)} polygons", f"{'metric':<14}{'min':>13}{'mean':>13}{'max':>13}"]
        for k, st in self.summary().items():
            lines.append(f"{k:<14}{st['min']:>13.6g}{st['mean']:>13.6g}{st['max']:>13.6g}")
        if hist and len(self):
            for k, v in self.as_dict().items():
                x = np.asarray(v, dtype=np.float64)
                x = x[np.isfinite(x)]
                values = np.unique(x)
                if values.size <= bins and np.all(values == np.round(values)):
                    labels = [f"{u:g}" for u in values]
                    counts = np.array([(x == u).sum() for u in values])
                else:
                    counts, edges = np.histogram(x, bins=bins)
                    labels = [f"[{lo:.4g}, {hi:.4g}{']' if i == bins - 1 else ')'}"
                              for i, (lo, hi) in enumerate(zip(edges[:-1], edges[1:]))]
                lines.append("")
                lines.append(k)
                top = max(int(counts.max()), 1)
                lw = max(len(t) for t in labels)
                for t, c in zip(labels, counts.tolist()):
                    lines.append(f"  {t:>{lw}} {'#' * int(round(width * c / top)):<{width}} {c}")
        return "\n".join(lines)


@functools.partial(jax.jit, static_argnames=("num_polygons",))
def _vertex_metrics(cur, nxt, prv, owner, valid, num_polygons: int):
    """Per-polygon reductions of per-vertex quantities. Jittable.

    - `cur`, `nxt`, `prv`: `(N, 2)` float, every polygon vertex, the next and
      the previous one, relative to a point of the polygon (for precision).
    - `owner`: `(N,)` int32 polygon of every vertex (`num_polygons` on padding).
    - `valid`: `(N,)` bool, False on padding.

    Returns `(area, perimeter, min_angle, max_angle, num_reflex, min_edge,
    max_edge)`, each `(num_polygons,)`; angles in degrees.
    """
    e = nxt - cur
    ep = cur - prv
    cross2 = cur[:, 0] * nxt[:, 1] - nxt[:, 0] * cur[:, 1]
    length = jnp.sqrt(e[:, 0] ** 2 + e[:, 1] ** 2)
    turn_sin = ep[:, 0] * e[:, 1] - ep[:, 1] * e[:, 0]
    turn_cos = ep[:, 0] * e[:, 0] + ep[:, 1] * e[:, 1]
    angle = 180.0 - jnp.degrees(jnp.arctan2(turn_sin, turn_cos))
    lp = jnp.sqrt(ep[:, 0] ** 2 + ep[:, 1] ** 2)
    tol = 16 * jnp.finfo(cur.dtype).eps * lp * length
    reflex = (turn_sin < -tol) & valid
    # a straight vertex is 180 degrees exactly, whatever the rounding
    angle = jnp.where(jnp.abs(turn_sin) <= tol, jnp.where(turn_cos > 0, 180.0, 0.0), angle)
    zero = jnp.zeros((), cur.dtype)
    inf = jnp.asarray(jnp.inf, cur.dtype)
    seg = functools.partial(jax.ops.segment_sum, segment_ids=owner, num_segments=num_polygons)
    area = 0.5 * seg(jnp.where(valid, cross2, zero))
    perimeter = seg(jnp.where(valid, length, zero))
    smin = functools.partial(jax.ops.segment_min, segment_ids=owner, num_segments=num_polygons)
    smax = functools.partial(jax.ops.segment_max, segment_ids=owner, num_segments=num_polygons)
    min_angle = smin(jnp.where(valid, angle, inf))
    max_angle = smax(jnp.where(valid, angle, -inf))
    min_edge = smin(jnp.where(valid, length, inf))
    max_edge = smax(jnp.where(valid, length, -inf))
    num_reflex = seg(reflex.astype(jnp.int32))
    return area, perimeter, min_angle, max_angle, num_reflex, min_edge, max_edge


def _kernel_bucket(vx, vy, k, tol):
    """Kernels of `Q` polygons of at most `K` vertices (padded `(Q, K)` coordinates, `k` `(Q,)` sizes).

    The kernel is the intersection of the half-planes left of the edges
    `a_j -> b_j`. Its boundary lies on the edge lines: on line `j`, the points
    `a_j + t d_j` inside every other half-plane form an interval
    `[lo_j, hi_j]` (one division per pair of lines, no clipping loop). The
    kernel is non-empty iff some interval is, and by Green's theorem its area
    is the sum over the lines of `cross(p(lo_j), p(hi_j)) / 2`, a line that
    repeats an earlier one in the same direction counted once. A point within
    `tol` `(Q,)` of a half-plane counts as inside it.
    Returns `(area (Q,), nonempty (Q,) bool)`.
    """
    Q, K = vx.shape
    j = np.arange(K)
    live = j[None, :] < k[:, None]
    nidx = np.where(j[None, :] + 1 < k[:, None], j[None, :] + 1, 0)
    dx = np.take_along_axis(vx, nidx, axis=1) - vx
    dy = np.take_along_axis(vy, nidx, axis=1) - vy
    dlen = np.hypot(dx, dy)
    slack = (tol[:, None] * dlen)[:, :, None]
    # [q, i, j]: the half-plane of edge i along the line of edge j:
    # alpha t + beta >= 0 with alpha = cross(d_i, d_j), beta = cross(d_i, a_j - a_i) + slack
    alpha = dx[:, :, None] * dy[:, None, :] - dy[:, :, None] * dx[:, None, :]
    rx = vx[:, None, :] - vx[:, :, None]
    ry = vy[:, None, :] - vy[:, :, None]
    beta = dx[:, :, None] * ry - dy[:, :, None] * rx + slack
    both = live[:, :, None] & live[:, None, :] & ~np.eye(K, dtype=bool)[None]
    parallel = np.abs(alpha) <= 1e-13 * dlen[:, :, None] * dlen[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -beta / alpha
    lo = np.where(both & ~parallel & (alpha > 0), bound, -np.inf).max(axis=1)
    hi = np.where(both & ~parallel & (alpha < 0), bound, np.inf).min(axis=1)
    blocked = (both & parallel & (beta < 0)).any(axis=1)
    nonempty = live & ~blocked & (lo <= hi) & np.isfinite(lo) & np.isfinite(hi)
    same_dir = (dx[:, :, None] * dx[:, None, :] + dy[:, :, None] * dy[:, None, :]) > 0
    earlier = (j[:, None] < j[None, :])[None]
    repeat = (both & parallel & same_dir & earlier & (np.abs(beta - slack) <= slack)).any(axis=1)
    use = nonempty & ~repeat
    lo = np.where(use, lo, 0.0)
    hi = np.where(use, hi, 0.0)
    x0, y0 = vx + lo * dx, vy + lo * dy
    x1, y1 = vx + hi * dx, vy + hi * dy
    area = 0.5 * np.where(use, x0 * y1 - x1 * y0, 0.0).sum(axis=1)
    return np.maximum(area, 0.0), nonempty.any(axis=1)


_KERNEL_CHUNK = 1 << 21  # elements of the (Q, K, K) pair arrays at a time


def kernel_areas(points, offsets, vertices, which=None) -> tuple[np.ndarray, np.ndarray]:
    """Area of the kernel of polygons (intersection of the inner half-planes of their edges).

    **Arguments:**

    - `points`: `(V, 2)` float; `offsets`: `(P + 1,)` int; `vertices`: `(N,)`
      int: CSR polygons, counter-clockwise, simple.
    - `which`: optional `(Q,)` int polygon ids (default: all).

    **Returns:** `(area, nonempty)`: `(Q,)` float64 kernel areas and `(Q,)`
    bool, whether the (closed) kernel is non-empty, i.e. the polygon is
    star-shaped; a kernel may be a segment or a point (non-empty, area 0).
    Points within `KERNEL_TOLERANCE` times the polygon's bounding-box size of
    a half-plane count as inside it. Host NumPy in float64, O(k^2) per
    polygon of k edges, vectorised over polygons padded to power-of-two
    sizes; not jittable.
    """
    pts = np.asarray(points, dtype=np.float64)
    off = np.asarray(offsets, dtype=np.int64)
    verts = np.asarray(vertices, dtype=np.int64)
    which = np.arange(off.size - 1) if which is None else np.asarray(which, dtype=np.int64)
    out = np.zeros(which.size)
    nonempty = np.zeros(which.size, dtype=bool)
    if which.size == 0:
        return out, nonempty
    sizes = off[which + 1] - off[which]
    K_of = np.maximum(4, 2 ** np.ceil(np.log2(np.maximum(sizes, 1))).astype(np.int64))
    for K in np.unique(K_of).tolist():
        sel = np.flatnonzero(K_of == K)
        p = which[sel]
        k = sizes[sel]
        j = np.arange(K)
        idx = verts[off[p][:, None] + np.minimum(j[None, :], k[:, None] - 1)]
        # relative to the polygon's first vertex, for precision
        vx = pts[idx, 0] - pts[idx[:, :1], 0]
        vy = pts[idx, 1] - pts[idx[:, :1], 1]
        live = j[None, :] < k[:, None]
        size = np.maximum(
            np.where(live, vx, -np.inf).max(axis=1) - np.where(live, vx, np.inf).min(axis=1),
            np.where(live, vy, -np.inf).max(axis=1) - np.where(live, vy, np.inf).min(axis=1),
        )
        tol = KERNEL_TOLERANCE * size
        step = max(1, _KERNEL_CHUNK // (K * K))
        for c in range(0, sel.size, step):
            sl = slice(c, c + step)
            out[sel[sl]], nonempty[sel[sl]] = _kernel_bucket(vx[sl], vy[sl], k[sl], tol[sl])
    return out, nonempty


def _csr(mesh_or_points, offsets, vertices):
    if offsets is None:
        m = mesh_or_points
        return np.asarray(m.points), np.asarray(m.offsets, dtype=np.int64), np.asarray(m.vertices)
    return np.asarray(mesh_or_points), np.asarray(offsets, dtype=np.int64), np.asarray(vertices)


def polygon_quality(mesh, offsets=None, vertices=None) -> PolygonQuality:
    """Quality metrics of every polygon.

    **Arguments:** a `PolygonMesh` (or any object with `points`, `offsets`,
    `vertices`), or `(points (V, 2), offsets (P + 1,), vertices (N,))` CSR
    polygons, counter-clockwise and simple (as `lepp.mesh` makes them; for a
    polygon that is not, the kernel and angles are meaningless).

    **Returns:** a `PolygonQuality` of `(P,)` NumPy arrays. Runs the jitted
    `_vertex_metrics` (shapes padded to powers of two) and the host
    `kernel_areas` for non-convex polygons; not jittable itself. Raises
    `ValueError` for malformed CSR arrays.
    """
    pts, off, verts = _csr(mesh, offsets, vertices)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must have shape (V, 2), got {pts.shape}")
    P = off.size - 1
    if P < 0 or off[0] != 0 or off[-1] != verts.size or (np.diff(off) < 3).any():
        raise ValueError("offsets must start at 0, grow by at least 3 and end at len(vertices)")
    if verts.size and (verts.min() < 0 or verts.max() >= pts.shape[0]):
        raise ValueError("polygon vertex index out of range")
    N = verts.size
    sizes = np.diff(off)
    _, nxt, prv, first, owner = polygon_rings(off)
    dtype = jnp.asarray(pts[:1]).dtype  # JAX's float dtype for the input's
    # local coordinates, in float64 on the host (float32 input widened exactly): only these small
    # differences go to JAX, maybe in float32
    pts = pts.astype(np.float64, copy=False)
    ref = pts[verts[first]]
    Nb, Pb = bucket_size(N), bucket_size(P)
    pad = Nb - N

    def padded(a):
        return jnp.asarray(np.concatenate([a, np.zeros((pad, 2), a.dtype)]).astype(dtype))

    cur = pts[verts] - ref
    res = _vertex_metrics(
        padded(cur),
        padded(pts[verts[nxt]] - ref),
        padded(pts[verts[prv]] - ref),
        jnp.asarray(np.concatenate([owner, np.full(pad, Pb, np.int64)]).astype(np.int32)),
        jnp.asarray(np.arange(Nb) < N),
        num_polygons=Pb,
    )
    area, perim, amin, amax, nref, emin, emax = (np.asarray(r)[:P] for r in res)
    convex = nref == 0
    kr = np.ones(P)
    star = np.ones(P, dtype=bool)
    nc = np.flatnonzero(~convex)
    if nc.size:
        exact_area = shoelace_areas(pts, off, verts, nc)
        ka, star[nc] = kernel_areas(pts, off, verts, nc)
        kr[nc] = ka / np.where(exact_area > 0, exact_area, 1.0)
    # the tolerance widens a degenerate kernel (segment, point) to a ~1e-12 strip
    kr = np.where(kr < 1e3 * KERNEL_TOLERANCE, 0.0, np.clip(kr, 0.0, 1.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        iso = 4 * np.pi * area / perim**2
        ratio = emin / emax
    return PolygonQuality(
        area=area,
        perimeter=perim,
        num_edges=sizes.astype(np.int32),
        min_angle=amin,
        max_angle=amax,
        num_reflex=nref.astype(np.int32),
        convex=convex,
        edge_ratio=ratio,
        isoperimetric=iso,
        kernel_ratio=kr,
        star_shaped=star,
    )


