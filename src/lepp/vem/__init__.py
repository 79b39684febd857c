"""The lowest-order virtual element method (k = 1) on polygon meshes: `-div(kappa grad u) = f`.

- `poisson(mesh, source, dirichlet=None, neumann=None, kappa=1.0)`: assemble
  and solve (SciPy direct / multigrid / CG, or `solver="jax"`), a `VemSolution`
  with `.u` (vertex values), `.error(exact_u, exact_grad)` (per polygon:
  `.cell_errors`), `.gradients()`.
- `assemble(mesh, ...)`: the sparse stiffness matrix and load vector (`VemSystem`).
- `topology(mesh, dirichlet_on)` and `solve(topo, points, source, kappa, ...)`:
  the jittable JAX path, differentiable with respect to the coordinates and the
  data through an implicitly differentiated CG solve.
- `conforming_cells(cells)`: merge the coincident corners of Voronoi cells.
- `element_matrices(geometry, kappa, positions, polygons)`: the dense element
  matrices of polygons with the same vertex count.

The element matrices of all polygons are computed at once from segment sums
over the CSR arrays (`lepp/vem/_elements.py`). The SciPy paths compute in
float64 on the host; the JAX path in JAX's float dtype (float32 unless
`jax_enable_x64` is on). See docs/vem.md.
"""

from ._assembly import Topology, VemSystem, assemble, topology
from ._boundary import boundary_edges, conforming_cells
from ._elements import ElementGeometry, element_matrices
from ._solve import DIRECT_LIMIT, SOLVERS, VemError, VemSolution, poisson, solve

__all__ = [
    "poisson",
    "assemble",
    "VemSolution",
    "VemError",
    "VemSystem",
    "topology",
    "Topology",
    "solve",
    "conforming_cells",
    "boundary_edges",
    "ElementGeometry",
    "element_matrices",
    "SOLVERS",
    "DIRECT_LIMIT",
]
