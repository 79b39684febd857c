"""Phases 4-5 on the host: region trees, barrier-edge tips, the repair, boundary assembly, `mesh`.

`mesh` is the driver: triangulation → exact longest edges → labels →
regions (JAX) → tips and the repair (NumPy) → the boundary walk over the
region trees → a `PolygonMesh` of CSR polygons. Its phases read top to
bottom in `lepp/polygons/_mesh.py`.
"""

from ._boundary import tree_walk
from ._csr import CSRPolygons, Polygons, meshio_cell_blocks, polygon_rings, ranks, shoelace_areas
from ._mesh import PolygonMesh, mesh
from ._criteria import REPAIR_NAMES, Criterion, Repair
from ._repair import RepairResult, repair_barriers
from ._tips import find_tips
from ._trees import cut_links, subtree_sums, tree_levels, tree_links

__all__ = [
    "mesh",
    "PolygonMesh",
    "Repair",
    "REPAIR_NAMES",
    "Criterion",
    "RepairResult",
    "find_tips",
    "repair_barriers",
    "tree_links",
    "cut_links",
    "tree_levels",
    "subtree_sums",
    "tree_walk",
    "CSRPolygons",
    "Polygons",
    "meshio_cell_blocks",
    "polygon_rings",
    "ranks",
    "shoelace_areas",
]
