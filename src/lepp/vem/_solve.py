"""Solving the VEM system: SciPy (direct, multigrid, CG) on the host, and a jittable, differentiable JAX path.

`poisson` is the front end; `solve` is the JAX path, a function of the
coordinates and the data for a fixed `Topology`: matrix-free conjugate
gradients (`jax.scipy.sparse.linalg.cg`, Jacobi-preconditioned) whose
`lax.custom_linear_solve` differentiates the solve implicitly (the adjoint
is one more solve), so `jax.grad` reaches the source, `kappa`, the boundary
data and the vertex positions.
"""

from __future__ import annotations

import dataclasses
import functools
import typing

import jax
import jax.numpy as jnp
import numpy as np

from ._assembly import (
    Topology,
    assemble,
    edge_values,
    mesh_points,
    problem_data,
)
from ._boundary import values_at, vertex_array
from ._elements import (
    ElementGeometry,
    apply_stiffness,
    cell_means,
    element_geometry,
    jax_segsum,
    numpy_segsum,
    projection,
    stiffness_diagonal,
    vertex_load,
)
from ._multigrid import multigrid

__all__ = ["VemSolution", "VemError", "poisson", "solve", "SOLVERS", "DIRECT_LIMIT"]

SOLVERS = ("auto", "direct", "amg", "cg", "jax")
#: `solver="auto"` solves directly (SuperLU) up to this many free vertices, with multigrid above.
DIRECT_LIMIT = 200_000

# Dunavant's degree-4 rule on a triangle: barycentric points and weights (sum 1)
_QUAD_BARY = np.array([[0.108103018168070, 0.445948490915965, 0.445948490915965],
                       [0.445948490915965, 0.108103018168070, 0.445948490915965],
                       [0.445948490915965, 0.445948490915965, 0.108103018168070],
                       [0.816847572980459, 0.091576213509771, 0.091576213509771],
                       [0.091576213509771, 0.816847572980459, 0.091576213509771],
                       [0.091576213509771, 0.091576213509771, 0.816847572980459]])
_QUAD_WEIGHTS = np.array([0.223381589678011] * 3 + [0.109951743655322] * 3)


class VemError(typing.NamedTuple):
    """`l2`: `||u - Pi u_h||` over the domain; `h1`: `||grad u - grad Pi u_h||` (the H1 seminorm)."""

    l2: float
    h1: float


@dataclasses.dataclass(frozen=True)
class VemSolution:
    """A VEM solution on a mesh.

    - `u`: `(V,)` vertex values, one per mesh point (float64 from the SciPy
      solvers; JAX's float dtype from `solver="jax"`); NaN at points no
      polygon uses.
    - `mesh`, `topology`, `geometry` (NumPy float64 `ElementGeometry`),
      `kappa` `(P,)`; `solver`: the one that ran; `info`: `{"iterations",
      "residual"}` where the solver reports them.
    """

    u: np.ndarray
    mesh: object
    topology: Topology
    geometry: ElementGeometry
    kappa: np.ndarray
    solver: str
    info: dict = dataclasses.field(default_factory=dict)

    def projection(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`(mean, grad, xbar)`: `Pi u_h = mean + grad . (x - xbar)` on every polygon, `(P,)`, `(P, 2)`, `(P, 2)`."""
        t = self.topology
        u = np.nan_to_num(np.asarray(self.u, dtype=np.float64))
        mean, grad = projection(np, numpy_segsum, self.geometry, u, t.verts, t.owner)
        return mean, grad, np.asarray(self.geometry.xbar)

    def gradients(self) -> np.ndarray:
        """`(P, 2)` float64, the projected gradient `grad Pi u_h` of every polygon."""
        return self.projection()[1]

    def error(self, exact_u, exact_grad) -> VemError:
        """L2 and H1-seminorm errors of the projected solution against an exact one.

        `exact_u`: `(M, 2)` points -> `(M,)`; `exact_grad`: `(M, 2)` -> `(M, 2)`.
        Integrates with a degree-4 rule on the mesh's triangles (a
        `PolygonMesh`), or on fans from every polygon's area centroid
        (other meshes: exact cover for polygons star-shaped from it, e.g.
        convex cells). The square roots of the sums of `cell_errors`.
        """
        l2, h1 = self.cell_errors(exact_u, exact_grad)
        return VemError(float(np.sqrt(np.sum(l2))), float(np.sqrt(np.sum(h1))))

    def cell_errors(self, exact_u, exact_grad) -> tuple[np.ndarray, np.ndarray]:
        """`(l2, h1)`, both `(P,)` float64: the squared errors of the projection on every polygon,
        `int_E (u - Pi u_h)^2` and `int_E |grad u - grad Pi u_h|^2` (the same quadrature as `error`)."""
        mean, grad, xbar = self.projection()
        tri_pts, tri_owner = _quadrature_triangles(self.mesh, self.topology)
        e = np.repeat(tri_owner, len(_QUAD_WEIGHTS))
        x = np.einsum("qk,tkd->tqd", _QUAD_BARY, tri_pts).reshape(-1, 2)
        p, q, r = tri_pts[:, 0], tri_pts[:, 1], tri_pts[:, 2]
        area = 0.5 * ((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (r[:, 0] - p[:, 0]) * (q[:, 1] - p[:, 1]))
        wq = (area[:, None] * _QUAD_WEIGHTS[None, :]).reshape(-1)
        uh = mean[e] + np.einsum("md,md->m", grad[e], x - xbar[e])
        du = np.asarray(exact_u(x), dtype=np.float64) - uh
        dg = np.asarray(exact_grad(x), dtype=np.float64).reshape(-1, 2) - grad[e]
        P = self.topology.num_polygons
        return (np.bincount(e, weights=wq * du * du, minlength=P),
                np.bincount(e, weights=wq * np.sum(dg * dg, axis=1), minlength=P))

    def energy(self) -> float:
        """`a_h(u_h, u_h) / 2`, the discrete energy (host, float64, matrix-free)."""
        t = self.topology
        u = np.nan_to_num(np.asarray(self.u, dtype=np.float64))
        Ku = apply_stiffness(np, numpy_segsum, self.geometry, self.kappa, u, t.verts, t.owner, t.num_points)
        return float(0.5 * u @ Ku)


def _quadrature_triangles(mesh, topo: Topology):
    """`(T, 3, 2)` float64 triangles covering every polygon, and `(T,)` their polygon ids."""
    tri = getattr(mesh, "triangulation", None)
    poly = getattr(mesh, "polygon_of_triangle", None)
    pts = mesh_points(mesh)
    if tri is not None and poly is not None:
        valid = np.asarray(tri.valid)
        t = np.asarray(tri.triangles)[valid]
        return np.asarray(tri.points, dtype=np.float64)[t], np.asarray(poly)[valid].astype(np.int64)
    c = np.asarray(mesh.centroids(), dtype=np.float64)
    a, b = pts[topo.verts], pts[topo.verts[topo.nxt]]
    return np.stack([c[topo.owner], a, b], axis=1), topo.owner


def poisson(mesh, source, dirichlet=None, neumann=None, kappa=1.0, *, dirichlet_on=None, solver: str = "auto",
            tol: float | None = None) -> VemSolution:
    """Solve `-div(kappa grad u) = f` with the lowest-order virtual element method.

    **Arguments:** `mesh`, `source`, `dirichlet`, `neumann`, `kappa` and
    `dirichlet_on` as in `assemble` (each datum a constant, a callable of
    `(M, 2)` points returning `(M,)`, or `(V,)` vertex values); with
    `neumann=None` and `dirichlet_on=None` the Dirichlet data applies on the
    whole boundary.

    - `solver`: `"direct"` (SciPy's SuperLU), `"amg"` (CG preconditioned by
      a V-cycle of PyAMG's root-node multigrid with a smoother for the VEM's
      positive couplings, `lepp.vem._multigrid`; the `vem` extra), `"cg"` (SciPy CG,
      Jacobi-preconditioned), `"auto"` (direct up to `DIRECT_LIMIT` free
      vertices, then amg if PyAMG is installed, else cg), or `"jax"`
      (`solve`: matrix-free CG in JAX's float dtype).
    - `tol`: relative residual of the iterative solvers (default 1e-10;
      `"jax"`: 1e-10 in float64, 1e-5 in float32).

    **Returns:** a `VemSolution`. Host front end (not jittable); use `solve`
    inside `jax.jit` / `jax.grad`.
    """
    if solver not in SOLVERS:
        raise ValueError(f"solver: expected one of {', '.join(SOLVERS)}; got {solver!r}")
    if solver == "jax":
        return _poisson_jax(mesh, source, dirichlet, neumann, kappa, dirichlet_on, tol)
    system = assemble(mesh, source, dirichlet, neumann, kappa, dirichlet_on=dirichlet_on)
    A, b, free = system.reduced()
    if solver == "auto":
        solver = "direct" if free.size <= DIRECT_LIMIT else ("amg" if _has_pyamg() else "cg")
    u_free, info = _SCIPY[solver](A, b, 1e-10 if tol is None else tol)
    return VemSolution(system.full(u_free), mesh, system.topology, system.geometry, system.kappa, solver, info)


def _has_pyamg() -> bool:
    import importlib.util

    return importlib.util.find_spec("pyamg") is not None


def _direct(A, b, tol):
    from scipy.sparse.linalg import spsolve

    if b.size == 0:
        return b, {}
    x = spsolve(A.tocsc(), b)
    return x, {"residual": _relative_residual(A, x, b)}


def _relative_residual(A, x, b) -> float:
    nb = np.linalg.norm(b)
    return float(np.linalg.norm(A @ x - b) / nb) if nb else float(np.linalg.norm(A @ x))


def _krylov(A, b, tol, M):
    from scipy.sparse.linalg import cg

    if b.size == 0:
        return b, {}
    its = [0]

    def count(_):
        its[0] += 1

    x, code = cg(A, b, rtol=tol, atol=0.0, maxiter=10 * b.size + 100, M=M, callback=count)
    if code != 0:
        raise RuntimeError(f"vem: CG did not reach the tolerance {tol} in {its[0]} iterations")
    return x, {"iterations": its[0], "residual": _relative_residual(A, x, b)}


def _cg(A, b, tol):
    from scipy.sparse import diags

    return _krylov(A, b, tol, diags(1.0 / A.diagonal()))


def _amg(A, b, tol):
    if not _has_pyamg():
        raise ValueError("solver: 'amg' needs PyAMG (pip install 'lepp[vem]')")
    if b.size == 0:
        return b, {}
    return _krylov(A, b, tol, multigrid(A))


_SCIPY = {"direct": _direct, "cg": _cg, "amg": _amg}


# -- the JAX path ------------------------------------------------------------------------------------


def _poisson_jax(mesh, source, dirichlet, neumann, kappa, dirichlet_on, tol) -> VemSolution:
    topo, pts, g, kap, f = problem_data(mesh, source, neumann, kappa, dirichlet_on)
    V = topo.num_points
    d = topo.dirichlet
    uD = np.zeros(V)
    if dirichlet is not None:
        uD[d] = values_at(dirichlet, "dirichlet", pts[d], lambda v: vertex_array(v, "dirichlet", V)[d])
    edges = np.flatnonzero(topo.neumann_edges)
    gN = np.zeros(topo.verts.shape[0])
    if neumann is not None and edges.size:
        gN[edges] = edge_values(neumann, "neumann", pts, topo, edges)
    dtype = jnp.asarray(1.0).dtype
    u = _solve_cells(topo, jnp.asarray(pts, dtype), jnp.asarray(f, dtype), jnp.asarray(kap, dtype),
                     jnp.asarray(uD, dtype), jnp.asarray(gN, dtype), _jax_tol(tol, dtype), None)
    return VemSolution(np.asarray(u), mesh, topo, g, kap, "jax")


def _jax_tol(tol, dtype) -> float:
    if tol is not None:
        return float(tol)
    return 1e-10 if dtype == jnp.float64 else 1e-5


def solve(topo: Topology, points, source=0.0, kappa=1.0, dirichlet=0.0, neumann=0.0, *, tol: float | None = None,
          maxiter: int | None = None) -> jax.Array:
    """The VEM solution as a JAX function of the coordinates and the data (jittable, differentiable).

    **Arguments:**

    - `topo`: `topology(mesh, dirichlet_on)` (fixed: the polygons and which
      edges are Dirichlet / Neumann edges).
    - `points`: `(V, 2)` float, the vertex coordinates (differentiable).
    - `source`, `kappa`: scalars or `(V,)` vertex values (each polygon takes
      their mean over its vertices).
    - `dirichlet`: scalar or `(V,)` values, used at the Dirichlet vertices.
    - `neumann`: scalar or `(V,)` values of the outward flux (an edge takes
      the mean of its two ends), on the Neumann edges.
    - `tol`: CG's relative residual (default 1e-10 in float64, 1e-5 in
      float32); `maxiter`: default `10 V`.

    **Returns:** `(V,)` vertex values in JAX's float dtype (NaN at unused
    points). Gradients come from `lax.custom_linear_solve` (implicit: one
    adjoint CG solve), valid for a fixed topology.
    """
    points = jnp.asarray(points)
    dtype = points.dtype
    V = topo.num_points
    t = jax.tree_util.tree_map(jnp.asarray, topo)
    count = jax_segsum(jnp.ones(t.verts.shape[0], dtype), t.owner, topo.num_polygons)

    def per_vertex(x):
        return jnp.broadcast_to(jnp.asarray(x, dtype), (V,))

    f = cell_means(jnp, jax_segsum, per_vertex(source), t.verts, t.owner, count)
    kap = cell_means(jnp, jax_segsum, per_vertex(kappa), t.verts, t.owner, count)
    gn = per_vertex(neumann)
    gN = 0.5 * (gn[t.verts] + gn[t.verts[t.nxt]])
    return _solve_cells(topo, points, f, kap, per_vertex(dirichlet), gN, _jax_tol(tol, dtype), maxiter)


@functools.partial(jax.jit, static_argnames=("tol", "maxiter"))
def _solve_cells(topo, points, f_cells, kappa_cells, u_dirichlet, g_edges, tol, maxiter):
    """`solve` with per-polygon source and kappa `(P,)`, Dirichlet values `(V,)` and Neumann values per
    polygon edge `(N,)` (used on `topo.neumann_edges`)."""
    V, P = topo.num_points, topo.num_polygons
    g = element_geometry(jnp, jax_segsum, points, topo.verts, topo.nxt, topo.prv, topo.first, topo.owner, P)
    dtype = points.dtype
    free = (~topo.fixed).astype(dtype)
    known = jnp.where(topo.fixed & topo.used, u_dirichlet, 0.0)
    a, b = topo.verts, topo.verts[topo.nxt]
    half = jnp.where(topo.neumann_edges, 0.5 * jnp.linalg.norm(points[b] - points[a], axis=1) * g_edges, 0.0)
    load = (vertex_load(jnp, jax_segsum, g, f_cells, topo.verts, topo.owner, V)
            + jax_segsum(half, a, V) + jax_segsum(half, b, V))

    def K(u):
        return apply_stiffness(jnp, jax_segsum, g, kappa_cells, u, topo.verts, topo.owner, V)

    def A(v):  # K on the free vertices, the identity on the fixed ones: symmetric positive definite
        return free * K(free * v) + (1 - free) * v

    rhs = free * (load - K(known))
    diag = free * stiffness_diagonal(jnp, jax_segsum, g, kappa_cells, topo.verts, topo.owner, V) + (1 - free)
    x, _ = jax.scipy.sparse.linalg.cg(A, rhs, tol=tol, atol=0.0, maxiter=10 * V if maxiter is None else maxiter,
                                      M=lambda r: r / diag)
    u = free * x + known
    return jnp.where(topo.used, u, jnp.nan)
