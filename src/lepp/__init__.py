"""lepp: polygon meshes from the terminal-edge regions of a triangulation.

The names most users need are here; the expert API lives in subpackages,
one per layer, in the order the data flows:

- `lepp.triangulation`: the `Triangulation` type, validation, twins,
  Delaunay builders, exact geometry helpers (host, NumPy);
- `lepp.kernels`: jittable JAX kernels (longest edges, labels, regions,
  fans, reductions, differentiable geometry);
- `lepp.analysis`: exact longest edges and `analyze` (phases 2-3 on one
  triangulation);
- `lepp.polygons`: region trees, tips, the repair, boundary assembly, `mesh`;
- `lepp.batch`: many triangulations at once (stacks, unions, sharding,
  `mesh_batch`);
- `lepp.io`: every reader and writer;
- `lepp.studies`: Table 1 statistics, Voronoi meshes, quality, plots;
- `lepp.vem`: the lowest-order virtual element method on the meshes (`lepp.vem.poisson`);
- `lepp.errors`: the error types and kernel error codes.

Names that used to live here and moved to a subpackage still resolve
(`lepp.find_regions` is `lepp.kernels.find_regions`) for one release; they
are listed in docs/changelog.md.
"""

import importlib as _importlib

from ._namespace import lazy_namespace as _lazy_namespace
from ._version import __version__

# The names of `__init__.pyi` (`__all__`) and the subpackages, each imported when first used: `import lepp`
# imports no subpackage, and `import lepp.cli` does not import JAX before the `lepp` program has forked its
# file reader (lepp._namespace).
_lazy_getattr, _lazy_dir, __all__ = _lazy_namespace(__name__, __file__)

# old top-level names -> their subpackage (kept for one release; docs/changelog.md)
_MOVED = {
    "triangulation": ["bucket_size", "normalized_points"],
    "kernels": [
        "EdgeLabel", "longest_edges", "edge_labels", "is_frontier", "half_edge_lengths2", "CORRUPT_TWINS",
        "first_marked", "NOT_CONVERGED", "Regions", "find_regions", "region_parents", "fan_starts",
        "RegionReductions", "triangle_areas", "region_areas", "region_perimeters", "region_triangle_counts",
        "region_vertex_counts", "GroupGeometry", "group_areas", "group_centroids", "group_perimeters",
        "group_second_moments", "group_geometry", "group_boundary", "grouping_from_points", "MULTIPLE_CYCLES",
        "PolygonWalk", "polygon_walk", "walk_successors",
    ],
    "batch": [
        "RegionArrays", "TriangulationBatch", "TriangulationUnion", "UnionAnalysis", "analyze_batch",
        "analyze_stack", "analyze_union", "batch_mesh", "bucket_shapes", "shard_batch", "stack_longest_edges",
    ],
    "polygons": ["RepairResult", "find_tips", "repair_barriers"],
    "studies": ["neighbour_colouring", "polygon_adjacency", "VoronoiCells", "unit_square", "PAPER_TABLE1",
                "StatsTable", "polygon_convexity", "random_points", "table_row", "table_rows", "METRICS",
                "PolygonQuality", "kernel_areas"],
    "io": ["Domain", "write_poly", "Polygons", "polygon_cell_data", "load_mesh", "mesh_stats"],
}
_HOME = {name: pkg for pkg, names in _MOVED.items() for name in names}


def __getattr__(name):
    if name in _HOME:
        return getattr(_importlib.import_module(f".{_HOME[name]}", __name__), name)
    return _lazy_getattr(name)


def __dir__():
    return sorted(set(_lazy_dir()) | set(_HOME))
