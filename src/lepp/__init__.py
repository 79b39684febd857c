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

from . import analysis, batch, errors, io, kernels, polygons, studies, triangulation, vem  # the subpackages
from .analysis import RegionAnalysis, analyze, longest_edges_exact
from .batch import mesh_batch
from .errors import KernelError, MeshError
from .io import (
    PSLG,
    mesh_domain,
    read_off,
    read_points,
    read_poly,
    read_polygons,
    read_triangulation,
    triangulate_pslg,
    write_mesh,
    write_off,
    write_stats_json,
)
from .polygons import PolygonMesh, mesh
from .studies import plot_mesh, polygon_quality, stats_table, voronoi_cells
from .triangulation import Triangulation

from ._version import __version__

__all__ = [
    "mesh",
    "mesh_batch",
    "PolygonMesh",
    "Triangulation",
    "analyze",
    "RegionAnalysis",
    "longest_edges_exact",
    "read_points",
    "read_triangulation",
    "read_polygons",
    "read_off",
    "write_off",
    "write_mesh",
    "write_stats_json",
    "PSLG",
    "read_poly",
    "triangulate_pslg",
    "mesh_domain",
    "polygon_quality",
    "plot_mesh",
    "stats_table",
    "voronoi_cells",
    "KernelError",
    "MeshError",
]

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
    raise AttributeError(f"module 'lepp' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_HOME))
