"""Names of `lepp.polygons` and their modules (imported lazily: `__init__.py`)."""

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
