"""The mesh's topology for the VEM and the assembled sparse system (host, NumPy float64 + SciPy).

`topology` reads the CSR polygons once (rings, boundary edges, Dirichlet
vertices); `assemble` computes the element quantities of every polygon at
once (`_elements`, NumPy float64), forms the element matrices one vertex
count at a time and sums them into a SciPy CSR matrix with one sparse
product (`stiffness_matrix`), in a numbering that keeps neighbours near
(`solver_order`): no Python loop over polygons, no entries to sort.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import numpy as np

from ..polygons import polygon_rings
from ._boundary import boundary_edges, dirichlet_edges, values_at, vertex_array
from ._elements import (ElementGeometry, cell_means, contiguous_segsum, element_geometry, element_matrices, numpy_segsum,
                        vertex_load)

__all__ = ["Topology", "topology", "VemSystem", "assemble", "mesh_points", "solver_order"]


@dataclasses.dataclass(frozen=True)
class Topology:
    """What the solver needs of a mesh besides its coordinates (NumPy arrays; a JAX pytree).

    - `verts`, `nxt`, `prv`, `first`, `owner`: `(N,)` int64 over the CSR
      positions (polygon edges): vertex id, positions of the next, previous
      and first vertex of the same polygon, and the polygon id.
    - `boundary`: `(N,)` bool, edges no other polygon shares.
    - `dirichlet_edges`: `(N,)` bool; `neumann_edges`: `(N,)` bool, the
      boundary edges that are not Dirichlet edges.
    - `fixed`: `(V,)` bool, vertices whose value is given: the ends of the
      Dirichlet edges, and the points no polygon uses (their value is NaN in
      a solution).
    - `used`: `(V,)` bool, points that are a vertex of some polygon.
    - `num_points` `V` and `num_polygons` `P` (static under `jax.jit`).
    """

    verts: np.ndarray
    nxt: np.ndarray
    prv: np.ndarray
    first: np.ndarray
    owner: np.ndarray
    boundary: np.ndarray
    dirichlet_edges: np.ndarray
    neumann_edges: np.ndarray
    fixed: np.ndarray
    used: np.ndarray
    num_points: int
    num_polygons: int

    @property
    def dirichlet(self) -> np.ndarray:
        """`(V,)` bool, the used vertices whose value is given by the Dirichlet data."""
        return np.asarray(self.fixed) & np.asarray(self.used)


jax.tree_util.register_dataclass(
    Topology, data_fields=[f.name for f in dataclasses.fields(Topology)][:10], meta_fields=["num_points", "num_polygons"])


def mesh_points(mesh) -> np.ndarray:
    """The mesh's points as `(V, 2)` float64 (float32 widened exactly)."""
    return np.asarray(mesh.points).astype(np.float64, copy=False)


def topology(mesh, dirichlet_on=None) -> Topology:
    """The `Topology` of a conforming CSR polygon mesh (`PolygonMesh`, `Polygons`, merged Voronoi cells).

    `dirichlet_on`: which edges carry Dirichlet data: `None` (every boundary
    edge), a callable of `(M, 2)` boundary-edge midpoints returning `(M,)`
    bool, or an `(N,)` bool mask over the polygon edges (for a `PolygonMesh`,
    `m.triangulation.constrained[m.half_edges]` names the PSLG segments).
    """
    off = np.asarray(mesh.offsets, dtype=np.int64)
    verts = np.asarray(mesh.vertices, dtype=np.int64)
    pts = mesh_points(mesh)
    V, P = pts.shape[0], off.size - 1
    if verts.size == 0 or np.any(np.diff(off) < 3):
        raise ValueError("mesh: every polygon needs at least 3 vertices")
    pos, nxt, prv, first, owner = polygon_rings(off)
    tri, half_edges = getattr(mesh, "triangulation", None), getattr(mesh, "half_edges", None)
    if tri is not None and half_edges is not None:  # a PolygonMesh: its edges are half-edges, twins say which
        twins = np.asarray(tri.twins)
        boundary = twins[np.asarray(half_edges)] >= twins.shape[0]
    else:
        boundary = boundary_edges(verts, nxt, V)
    dir_edges = dirichlet_edges(dirichlet_on, boundary, lambda ids: 0.5 * (pts[verts[ids]] + pts[verts[nxt[ids]]]))
    used = np.zeros(V, dtype=bool)
    used[verts] = True
    fixed = ~used
    fixed[verts[dir_edges]] = True
    fixed[verts[nxt[dir_edges]]] = True
    return Topology(verts, nxt, prv, first, owner, boundary, dir_edges, boundary & ~dir_edges, fixed, used, V, P)


@dataclasses.dataclass(frozen=True)
class VemSystem:
    """The assembled VEM system of `-div(kappa grad u) = f` before the Dirichlet data is applied.

    - `local`: `(V, V)` `scipy.sparse.csr_matrix` float64, the stiffness
      matrix in the solver numbering `order` (row `r` is vertex `order[r]`);
      `matrix`: the same in the mesh's numbering (formed on first use).
    - `order`: `(V,)` int64 vertex ids, new -> old (`solver_order`): the
      `num_free` free vertices first, in a cache-friendly order.
    - `load`: `(V,)` float64, source and Neumann terms (mesh numbering).
    - `values`: `(V,)` float64, the Dirichlet values at `topology.fixed`
      vertices (NaN at unused points), zero elsewhere.
    - `topology`: the `Topology`; `geometry`: the `ElementGeometry` (NumPy float64).
    - `kappa`: `(P,)` float64, the diffusion coefficient of every polygon.
    """

    local: object
    order: np.ndarray
    num_free: int
    load: np.ndarray
    values: np.ndarray
    topology: Topology
    geometry: ElementGeometry
    kappa: np.ndarray

    @functools.cached_property
    def matrix(self):
        """`(V, V)` CSR float64: the stiffness matrix over all mesh points in the mesh's numbering
        (zero rows for unused points)."""
        new = _inverse(self.order)
        return self.local[new][:, new].tocsr()

    def reduced(self):
        """`(A, b, free)`: the system on the free vertices, `A u_f = b` with
        `A = K_ff` (CSR, symmetric positive definite) and `b = F_f - K_fD u_D`;
        `free` `(n,)` int64 vertex ids in the solver numbering's order (`A`'s
        row `r` is vertex `free[r]`)."""
        nf, order = self.num_free, self.order
        fixed = np.asarray(self.topology.fixed)
        known = np.where(fixed & np.asarray(self.topology.used), self.values, 0.0)[order]
        b = (self.load[order] - self.local @ known)[:nf]
        return self.local[:nf, :nf].tocsr(), b, order[:nf]

    def full(self, u_free: np.ndarray) -> np.ndarray:
        """Vertex values `(V,)` from the free values (in `reduced()`'s order): the Dirichlet values
        elsewhere, NaN at unused points."""
        u = self.values.copy()
        u[self.order[:self.num_free]] = u_free
        return u


def geometry_of(mesh, topo: Topology) -> ElementGeometry:
    """`element_geometry` of the mesh in NumPy float64."""
    t = topo
    segsum = contiguous_segsum(np.asarray(mesh.offsets, dtype=np.int64)[:-1])
    return element_geometry(np, segsum, mesh_points(mesh), t.verts, t.nxt, t.prv, t.first, t.owner, t.num_polygons)


def cell_values(data, name: str, mesh, topo: Topology, g: ElementGeometry) -> np.ndarray:
    """Per-polygon values `(P,)` float64: a constant, a callable at the polygons' area centroids, or
    vertex values `(V,)` averaged over every polygon's vertices."""
    if callable(data):
        at = np.asarray(mesh.centroids(), dtype=np.float64)
    else:
        at = np.zeros((topo.num_polygons, 2))
    return values_at(data, name, at, lambda v: cell_means(
        np, numpy_segsum, vertex_array(v, name, topo.num_points), topo.verts, topo.owner, g.count))


def edge_values(data, name: str, pts: np.ndarray, topo: Topology, edges: np.ndarray) -> np.ndarray:
    """Values on the polygon edges `edges` `(K,)`: a constant, a callable at their midpoints, or the
    mean of the vertex values `(V,)` at their ends."""
    a, b = topo.verts[edges], topo.verts[topo.nxt[edges]]
    return values_at(data, name, 0.5 * (pts[a] + pts[b]), lambda v: 0.5 * (
        vertex_array(v, name, topo.num_points)[a] + vertex_array(v, name, topo.num_points)[b]))


def neumann_load(neumann, pts: np.ndarray, topo: Topology) -> np.ndarray:
    """`(V,)`: `|e| g_e / 2` at both ends of every Neumann edge `e` (`g` the outward flux `kappa du/dn`)."""
    edges = np.flatnonzero(topo.neumann_edges)
    out = np.zeros(topo.num_points)
    if neumann is None or edges.size == 0:
        return out
    gN = edge_values(neumann, "neumann", pts, topo, edges)
    a, b = topo.verts[edges], topo.verts[topo.nxt[edges]]
    half = 0.5 * np.hypot(*(pts[b] - pts[a]).T) * gN
    return out + np.bincount(a, half, topo.num_points) + np.bincount(b, half, topo.num_points)


def check_problem(topo: Topology, neumann, dirichlet_on) -> None:
    """The boundary conditions determine a solution: one-line `ValueError`s naming the option."""
    if neumann is not None and dirichlet_on is None:
        raise ValueError("neumann: say which boundary edges are Dirichlet edges with dirichlet_on= "
                         "(the other boundary edges get the Neumann data)")
    if not topo.dirichlet.any():
        raise ValueError("dirichlet_on: no Dirichlet vertex (pure Neumann problems are not supported)")


def solver_order(topo: Topology) -> tuple[np.ndarray, int]:
    """`(order, nf)`: the numbering the host assembly and the solvers work in.

    `order` `(V,)` int64 lists the vertex ids new -> old: first the `nf` free
    vertices, then the fixed ones, then the points no polygon uses, each in
    order of first appearance in the CSR polygon list. Polygons come in a
    spatially coherent order, so neighbouring vertices get near numbers and
    the sparse matrix and its multigrid hierarchy stay in cache; in the
    input's numbering (random points: random order) the same products are
    cache-miss bound.
    """
    verts, V = topo.verts, topo.num_points
    N = verts.size
    first = np.full(V, N, dtype=np.int64)
    np.minimum.at(first, verts, np.arange(N, dtype=np.int64))
    seen = verts[first[verts] == np.arange(N)]  # used vertices by first appearance
    fixed = np.asarray(topo.fixed)[seen]
    order = np.concatenate([seen[~fixed], seen[fixed], np.flatnonzero(~np.asarray(topo.used))])
    return order, int(np.count_nonzero(~fixed))


def _inverse(order: np.ndarray) -> np.ndarray:
    """The inverse permutation of `order` `(V,)` (old -> new where `order` is new -> old)."""
    out = np.empty_like(order)
    out[order] = np.arange(order.size, dtype=order.dtype)
    return out


def stiffness_matrix(topo: Topology, offsets: np.ndarray, g: ElementGeometry, kappa_cells: np.ndarray,
                     local: np.ndarray):
    """The assembled stiffness matrix `(V, V)` CSR float64 in the numbering `local` `(V,)` (old -> new).

    The dense element matrices (`element_matrices`, polygons of one vertex
    count at a time) are the rows of a CSR matrix `Q` `(N, V)`: row `a`
    holds `K_E[a, :]` at the columns of `E`'s vertices. The assembled
    matrix is `S Q`, with `S` `(V, N)` the vertex-position incidence
    (`S[v, a] = 1` where position `a` is vertex `v`): SciPy's sparse product
    sums the entries of the polygons that share a vertex pair (`sum n_E^2`
    products, no sorting). Column indices come out unsorted within rows.
    """
    import scipy.sparse as sp

    V, N = topo.num_points, topo.owner.size
    itype = np.int32 if max(V, N) < 2**31 else np.int64
    vloc = local[topo.verts].astype(itype)
    sizes = np.diff(offsets)
    by_size = np.argsort(sizes, kind="stable")
    counts = np.bincount(sizes)
    vals = np.empty(int(np.sum(sizes.astype(np.int64) ** 2)))
    cols = np.empty(vals.size, dtype=itype)
    qrow = np.empty(N, dtype=np.int64)  # the row of Q that holds each position
    row_len = np.empty(N, dtype=np.int64)
    e0 = r0 = v0 = 0
    for k in np.flatnonzero(counts):
        E = by_size[e0:e0 + counts[k]]
        p = offsets[E][:, None] + np.arange(k)  # (Pk, k) positions
        element_matrices(g, kappa_cells, p, E, out=vals[v0:v0 + p.size * k].reshape(-1, k, k))
        cols[v0:v0 + p.size * k].reshape(-1, k, k)[:] = vloc[p][:, None, :]
        qrow[p.ravel()] = np.arange(r0, r0 + p.size)
        row_len[r0:r0 + p.size] = k
        e0, r0, v0 = e0 + E.size, r0 + p.size, v0 + p.size * k
    Q = sp.csr_matrix((vals, cols, np.concatenate([[0], np.cumsum(row_len)])), shape=(N, V))
    S = sp.csr_matrix((np.ones(N), (vloc, qrow)), shape=(V, N))
    return S @ Q


def problem_data(mesh, source, neumann, kappa, dirichlet_on):
    """What every solver path needs, checked: `(topology, points (V, 2) float64, ElementGeometry,
    kappa (P,) float64 > 0, source (P,) float64)`. Raises `ValueError` (one line naming the option)."""
    topo = topology(mesh, dirichlet_on)
    check_problem(topo, neumann, dirichlet_on)
    pts = mesh_points(mesh)
    g = geometry_of(mesh, topo)
    kap = cell_values(kappa, "kappa", mesh, topo, g)
    if np.any(kap <= 0):
        raise ValueError(f"kappa: {int((kap <= 0).sum())} polygons have kappa <= 0 (it must be positive)")
    return topo, pts, g, kap, cell_values(source, "source", mesh, topo, g)


def assemble(mesh, source=0.0, dirichlet=None, neumann=None, kappa=1.0, *, dirichlet_on=None) -> VemSystem:
    """The VEM stiffness matrix and load vector of `-div(kappa grad u) = f` on a polygon mesh.

    **Arguments** (each datum a constant, a callable of `(M, 2)` points
    returning `(M,)` values, or an array of `(V,)` vertex values):

    - `mesh`: a conforming CSR polygon mesh (`lepp.PolygonMesh`, `Polygons`,
      `conforming_cells(lepp.voronoi_cells(...))`), counter-clockwise polygons.
    - `source` `f` and `kappa`: per polygon, a callable is evaluated at the
      area centroid, vertex values are averaged over the polygon's vertices.
    - `dirichlet`: values at the Dirichlet vertices (`None`: 0); a callable
      is evaluated at the vertices.
    - `neumann`: outward flux `kappa du/dn` on the boundary edges that are
      not Dirichlet edges (`None`: 0); a callable at the edge midpoints,
      vertex values averaged over the two ends.
    - `dirichlet_on`: see `topology` (default: the whole boundary; required
      with `neumann`).

    **Returns:** a `VemSystem` (float64, host). Raises `ValueError` (one line
    naming the option) for bad data, non-positive `kappa` or a problem without
    Dirichlet vertices.
    """
    topo, pts, g, kap, f = problem_data(mesh, source, neumann, kappa, dirichlet_on)
    V = topo.num_points
    order, nf = solver_order(topo)
    K = stiffness_matrix(topo, np.asarray(mesh.offsets, dtype=np.int64), g, kap, _inverse(order))
    load = vertex_load(np, numpy_segsum, g, f, topo.verts, topo.owner, V) + neumann_load(neumann, pts, topo)
    values = np.zeros(V)
    d = topo.dirichlet
    if dirichlet is not None:
        values[d] = values_at(dirichlet, "dirichlet", pts[d], lambda v: vertex_array(v, "dirichlet", V)[d])
    values[~topo.used] = np.nan
    return VemSystem(K, order, nf, load, values, topo, g, kap)
