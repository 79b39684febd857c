"""The mesh's topology for the VEM and the assembled sparse system (host, NumPy float64 + SciPy).

`topology` reads the CSR polygons once (rings, boundary edges, Dirichlet
vertices); `assemble` computes the element quantities of every polygon at
once (`_elements`, NumPy float64) and forms the SciPy CSR matrix as one
sparse product of two `(5P + N, V)` factor matrices: no Python loop over
polygons, no `sum_E n_E^2` entries to sort.
"""

from __future__ import annotations

import dataclasses

import jax
import numpy as np

from ..polygons import polygon_rings
from ._boundary import boundary_edges, dirichlet_edges, values_at, vertex_array
from ._elements import ElementGeometry, cell_means, element_geometry, numpy_segsum, stiffness_factors, vertex_load

__all__ = ["Topology", "topology", "VemSystem", "assemble", "mesh_points"]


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
    midpoints = 0.5 * (pts[verts] + pts[verts[nxt]])
    dir_edges = dirichlet_edges(dirichlet_on, boundary, midpoints)
    used = np.zeros(V, dtype=bool)
    used[verts] = True
    fixed = ~used
    fixed[verts[dir_edges]] = True
    fixed[verts[nxt[dir_edges]]] = True
    return Topology(verts, nxt, prv, first, owner, boundary, dir_edges, boundary & ~dir_edges, fixed, used, V, P)


@dataclasses.dataclass(frozen=True)
class VemSystem:
    """The assembled VEM system of `-div(kappa grad u) = f` before the Dirichlet data is applied.

    - `matrix`: `(V, V)` `scipy.sparse.csr_matrix` float64, the stiffness
      matrix over all mesh points (zero rows for unused points).
    - `load`: `(V,)` float64, source and Neumann terms.
    - `values`: `(V,)` float64, the Dirichlet values at `topology.fixed`
      vertices (NaN at unused points), zero elsewhere.
    - `topology`: the `Topology`; `geometry`: the `ElementGeometry` (NumPy float64).
    - `kappa`: `(P,)` float64, the diffusion coefficient of every polygon.
    """

    matrix: object
    load: np.ndarray
    values: np.ndarray
    topology: Topology
    geometry: ElementGeometry
    kappa: np.ndarray

    def reduced(self):
        """`(A, b, free)`: the system on the free vertices, `A u_f = b` with
        `A = K_ff` (CSR, symmetric positive definite) and `b = F_f - K_fD u_D`;
        `free` `(n,)` int64 vertex ids."""
        fixed = np.asarray(self.topology.fixed)
        free = np.flatnonzero(~fixed)
        known = np.where(fixed & np.asarray(self.topology.used), self.values, 0.0)
        K = self.matrix
        b = (self.load - K @ known)[free]
        return K[free][:, free].tocsr(), b, free

    def full(self, u_free: np.ndarray) -> np.ndarray:
        """Vertex values `(V,)` from the free values: the Dirichlet values elsewhere, NaN at unused points."""
        u = self.values.copy()
        u[~np.asarray(self.topology.fixed)] = u_free
        return u


def geometry_of(mesh, topo: Topology) -> ElementGeometry:
    """`element_geometry` of the mesh in NumPy float64."""
    t = topo
    return element_geometry(np, numpy_segsum, mesh_points(mesh), t.verts, t.nxt, t.prv, t.first, t.owner,
                            t.num_polygons)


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


def stiffness_matrix(topo: Topology, offsets: np.ndarray, g: ElementGeometry, kappa_cells: np.ndarray):
    """The assembled stiffness matrix `(V, V)` CSR float64: `U^T Z + diag` from `stiffness_factors`.

    `U` and `Z` are CSR `(5P + N, V)`: rows `5e..5e+4` hold the factors of
    polygon `e` at its vertices, and one row per position carries the
    `kappa_E delta_ab` term; the product is SciPy's sparse matrix product.
    """
    import scipy.sparse as sp

    u, z = stiffness_factors(np, g, kappa_cells, topo.owner)
    o, V, N = topo.owner, topo.num_points, topo.owner.size
    n = np.diff(offsets)
    rows = 5 * (offsets.size - 1)
    dest = (5 * offsets[o] + np.arange(N) - offsets[o])[:, None] + np.arange(5)[None, :] * n[o][:, None]
    ud, zd = np.empty(5 * N + N), np.empty(5 * N + N)
    ud[dest], zd[dest] = u, z
    ud[5 * N:], zd[5 * N:] = 1.0, kappa_cells[o]
    idx = np.empty(6 * N, dtype=np.int32 if V < 2**31 else np.int64)
    idx[dest] = topo.verts[:, None]
    idx[5 * N:] = topo.verts
    indptr = np.concatenate([[0], np.cumsum(np.repeat(n, 5)), 5 * N + np.arange(1, N + 1)])
    U = sp.csr_matrix((ud, idx, indptr), shape=(rows + N, V))
    Z = sp.csr_matrix((zd, idx, indptr), shape=(rows + N, V))
    return (U.T.tocsr() @ Z).tocsr()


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
    import scipy.sparse as sp

    topo, pts, g, kap, f = problem_data(mesh, source, neumann, kappa, dirichlet_on)
    V = topo.num_points
    K = stiffness_matrix(topo, np.asarray(mesh.offsets, dtype=np.int64), g, kap)
    load = vertex_load(np, numpy_segsum, g, f, topo.verts, topo.owner, V) + neumann_load(neumann, pts, topo)
    values = np.zeros(V)
    d = topo.dirichlet
    if dirichlet is not None:
        values[d] = values_at(dirichlet, "dirichlet", pts[d], lambda v: vertex_array(v, "dirichlet", V)[d])
    values[~topo.used] = np.nan
    return VemSystem(K, load, values, topo, g, kap)
