"""The lowest-order (k = 1) virtual element on every polygon at once: projector, stiffness, load.

One set of formulas for NumPy (the host assembly, float64) and `jax.numpy`
(the jitted, differentiable path, in JAX's float dtype): every function takes
the array module `xp` and a segment sum `segsum(values, ids, count)`.

Notation for polygon `E` with `n` vertices `x_a` (counter-clockwise), of
area `|E|`, vertex mean `xbar`: the degrees of freedom are the vertex values
`u_a`; the projection onto linear polynomials is

    Pi u (x) = mean(u) + g . (x - xbar),   g = sum_a w_a u_a,
    w_a = (y_{a+1} - y_{a-1}, x_{a-1} - x_{a+1}) / (2 |E|)

(`g` is the exact mean gradient of the virtual function, `(1/|E|)` times its
boundary integral against the normal; `Pi` reproduces linear functions and
its constant part is the vertex mean). With `d_a = x_a - xbar` and
`C = sum_a d_a d_a^T`, the element stiffness of `-div(kappa grad u)` with
the dofi-dofi stabilisation `kappa_E (I - Pi)^T (I - Pi)` is, entry by entry,

    K_ab = kappa_E (|E| w_a . w_b                                  (consistency)
                    + delta_ab - 1/n - w_b . d_a - w_a . d_b + w_a^T C w_b)   (stability)

(the stability part is `(I - Pi)^T (I - Pi)` expanded with `sum_a d_a = 0`),
so every entry comes from per-vertex and per-polygon sums: the matrix-free
paths form no dense matrix, and the host assembly forms the dense element
matrices of all polygons with `k` vertices in one batched product
(`element_matrices`). On a triangle `Pi` is the identity and `K` is the P1
finite element matrix. The load is `|E| f_E / n` at every vertex.

Arrays are indexed by CSR *positions* `0..N-1` (the polygon edges): `verts`
`(N,)` vertex ids, `nxt`, `prv`, `first` `(N,)` positions of the next,
previous and first vertex of the same polygon, `owner` `(N,)` polygon id
(`lepp.polygons.polygon_rings`). Coordinates are taken relative to every
polygon's first vertex, so the element quantities keep their digits far from
the origin.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

__all__ = [
    "ElementGeometry",
    "element_geometry",
    "pair_entries",
    "apply_stiffness",
    "stiffness_diagonal",
    "element_matrices",
    "vertex_load",
    "cell_means",
    "projection",
    "numpy_segsum",
    "contiguous_segsum",
    "jax_segsum",
    "jax_geometry",
]


def numpy_segsum(values, ids, count):
    """`out[i] = sum(values[ids == i])` over the first axis (NumPy; float64 sums, any trailing shape)."""
    values = np.asarray(values)
    if values.ndim == 1:
        return np.bincount(ids, weights=values, minlength=count)
    flat = values.reshape(values.shape[0], -1)
    out = np.stack([np.bincount(ids, weights=flat[:, k], minlength=count) for k in range(flat.shape[1])], axis=1)
    return out.reshape((count,) + values.shape[1:])


def contiguous_segsum(starts):
    """A NumPy `segsum` for ids that are sorted and leave no segment empty (the `owner` of CSR
    positions): `np.add.reduceat` at `starts` `(P,)` (`offsets[:-1]`), which reads the values in
    order instead of scattering them (the same float64 sums as `numpy_segsum`)."""
    starts = np.asarray(starts)

    def segsum(values, ids, count):
        return np.add.reduceat(np.asarray(values), starts, axis=0)

    return segsum


def jax_segsum(values, ids, count):
    """`jax.ops.segment_sum` with a static count (jittable, differentiable)."""
    return jax.ops.segment_sum(values, ids, num_segments=count)


@dataclasses.dataclass(frozen=True)
class ElementGeometry:
    """Per-position and per-polygon quantities of the k = 1 element (NumPy or JAX arrays).

    - `w`, `d`: `(N, 2)`: the gradient weights `w_a` and `d_a = x_a - xbar`.
    - `area`: `(P,)` signed shoelace area (positive for counter-clockwise).
    - `count`: `(P,)` vertex count `n` (float).
    - `xbar`: `(P, 2)` vertex mean (absolute coordinates).
    - `cxx`, `cxy`, `cyy`: `(P,)` entries of `C = sum_a d_a d_a^T`.
    """

    w: object
    d: object
    area: object
    count: object
    xbar: object
    cxx: object
    cxy: object
    cyy: object


jax.tree_util.register_dataclass(ElementGeometry, data_fields=[f.name for f in dataclasses.fields(ElementGeometry)],
                                 meta_fields=[])


def element_geometry(xp, segsum, points, verts, nxt, prv, first, owner, num_polygons) -> ElementGeometry:
    """The element quantities of every polygon (see the module docstring).

    `points` `(V, 2)` float; `verts`, `nxt`, `prv`, `first`, `owner` `(N,)`
    int. Returns an `ElementGeometry` in the dtype of `points` (NumPy:
    float64 sums). Polygons of zero area give infinite `w`.
    """
    P = num_polygons
    rows = functools.partial(xp.take, axis=0)  # NumPy: several times faster than fancy indexing of (N, 2) rows
    origin = rows(points, verts[first])
    r = rows(points, verts) - origin  # relative to each polygon's first vertex
    rn, rp = rows(r, nxt), rows(r, prv)
    cross = r[:, 0] * rn[:, 1] - rn[:, 0] * r[:, 1]
    area = 0.5 * segsum(cross, owner, P)
    count = segsum(xp.ones_like(cross), owner, P)
    mean = segsum(r, owner, P) / count[:, None]
    d = r - rows(mean, owner)
    w = xp.stack([rn[:, 1] - rp[:, 1], rp[:, 0] - rn[:, 0]], axis=1) / (2 * area[owner])[:, None]
    c = segsum(xp.stack([d[:, 0] * d[:, 0], d[:, 0] * d[:, 1], d[:, 1] * d[:, 1]], axis=1), owner, P)
    xbar = mean + rows(origin, _first_positions(xp, owner, P))
    return ElementGeometry(w, d, area, count, xbar, c[:, 0], c[:, 1], c[:, 2])


def _first_positions(xp, owner, P):
    """Position of the first vertex of every polygon, `(P,)` (owner is sorted, every polygon non-empty)."""
    return xp.searchsorted(owner, xp.arange(P, dtype=owner.dtype))


def _cw(g: ElementGeometry, e, v):
    """`C_e v` for `(M,)` polygon ids `e` and `(M, 2)` vectors `v`."""
    return (g.cxx[e] * v[:, 0] + g.cxy[e] * v[:, 1], g.cxy[e] * v[:, 0] + g.cyy[e] * v[:, 1])


def pair_entries(xp, g: ElementGeometry, kappa_cells, a, b, e):
    """Stiffness entries `K_ab` `(M,)` for `(M,)` position pairs `a`, `b` of one polygon `e` each."""
    wa, wb, da, db = g.w[a], g.w[b], g.d[a], g.d[b]
    cx, cy = _cw(g, e, wb)
    consistency = g.area[e] * (wa[:, 0] * wb[:, 0] + wa[:, 1] * wb[:, 1])
    stability = ((a == b).astype(consistency.dtype) - 1 / g.count[e]
                 - (wb[:, 0] * da[:, 0] + wb[:, 1] * da[:, 1]) - (wa[:, 0] * db[:, 0] + wa[:, 1] * db[:, 1])
                 + wa[:, 0] * cx + wa[:, 1] * cy)
    return kappa_cells[e] * (consistency + stability)


def element_matrices(g: ElementGeometry, kappa_cells, positions, polygons, out=None):
    """Dense element stiffness matrices of polygons with the same vertex count (host, NumPy float64).

    `positions` `(M, k)` int: the CSR positions of each polygon's vertices in
    ring order; `polygons` `(M,)` int: their ids. Returns `out` (or a new
    array), `(M, k, k)` float64: `K[m, a, b]` is the module docstring's
    `K_ab` of polygon `polygons[m]`, as one batched product of rank 5 plus
    the diagonal: `K_ab = kappa_E (l_a . r_b + delta_ab)` with
    `l_a = (|E| w_a + C w_a - d_a, -w_a, -1/n)` and `r_b = (w_b, d_b, 1)`.
    """
    e = polygons
    M, k = positions.shape
    kap = np.asarray(kappa_cells)[e][:, None]
    W, D = np.take(g.w, positions, axis=0), np.take(g.d, positions, axis=0)  # (M, k, 2)
    cw = np.stack(_cw(g, np.repeat(e, k), W.reshape(-1, 2)), axis=1).reshape(W.shape)
    left, right = np.empty((M, k, 5)), np.empty((M, 5, k))
    left[..., :2] = kap[..., None] * (g.area[e][:, None, None] * W + cw - D)
    left[..., 2:4] = -kap[..., None] * W
    left[..., 4] = -kap / g.count[e][:, None]
    right[:, :2] = W.transpose(0, 2, 1)
    right[:, 2:4] = D.transpose(0, 2, 1)
    right[:, 4] = 1.0
    K = np.matmul(left, right, out=out)
    K[:, np.arange(k), np.arange(k)] += kap
    return K


def stiffness_diagonal(xp, segsum, g: ElementGeometry, kappa_cells, verts, owner, num_points):
    """Diagonal of the assembled stiffness matrix, `(V,)` (the Jacobi preconditioner)."""
    pos = xp.arange(verts.shape[0])
    return segsum(pair_entries(xp, g, kappa_cells, pos, pos, owner), verts, num_points)


def apply_stiffness(xp, segsum, g: ElementGeometry, kappa_cells, u, verts, owner, num_points):
    """`K u` for vertex values `u` `(V,)`: `(V,)`, matrix-free (two segment sums per polygon term)."""
    P = g.area.shape[0]
    ua = u[verts]
    gu = segsum(g.w * ua[:, None], owner, P)  # (P, 2) projected gradient
    hu = segsum(g.d * ua[:, None], owner, P)
    su = segsum(ua, owner, P)
    ge = gu[owner]
    cx, cy = _cw(g, owner, ge)
    w, d = g.w, g.d
    y = (g.area[owner] * (w[:, 0] * ge[:, 0] + w[:, 1] * ge[:, 1])
         + ua - su[owner] / g.count[owner] - (d[:, 0] * ge[:, 0] + d[:, 1] * ge[:, 1])
         - (w[:, 0] * hu[owner, 0] + w[:, 1] * hu[owner, 1]) + w[:, 0] * cx + w[:, 1] * cy)
    return segsum(kappa_cells[owner] * y, verts, num_points)


def vertex_load(xp, segsum, g: ElementGeometry, source_cells, verts, owner, num_points):
    """The load `sum_E |E| f_E / n_E` at every vertex, `(V,)`."""
    return segsum((g.area * source_cells / g.count)[owner], verts, num_points)


def cell_means(xp, segsum, values, verts, owner, count):
    """Mean of vertex values `(V,)` over every polygon's vertices, `(P,)`."""
    return segsum(values[verts], owner, count.shape[0]) / count


def projection(xp, segsum, g: ElementGeometry, u, verts, owner):
    """`(mean, grad)`: `Pi u = mean + grad . (x - xbar)` on every polygon, `(P,)` and `(P, 2)`."""
    P = g.area.shape[0]
    ua = u[verts]
    return segsum(ua, owner, P) / g.count, segsum(g.w * ua[:, None], owner, P)


@functools.partial(jax.jit, static_argnames="num_polygons")
def jax_geometry(points, verts, nxt, prv, first, owner, num_polygons):
    """`element_geometry` in JAX (jitted; the dtype of `points`)."""
    return element_geometry(jnp, jax_segsum, points, verts, nxt, prv, first, owner, num_polygons)
