"""lepp: polygon meshes from the terminal-edge regions of a triangulation.

The pipeline, in the order the data flows: triangulation → labels → regions
(→ boundaries → repair → mesh). Kernels are jit-compiled JAX functions over
flat arrays; drivers run them and return NumPy arrays.
"""

from ._triangulation import Triangulation, bucket_size
from ._labels import EdgeLabel, edge_labels, is_frontier, longest_edges
from ._labels import half_edge_lengths2
from ._exact import longest_edges_exact, normalized_points
from ._pointer_jumping import NOT_CONVERGED, first_marked
from ._regions import Regions, find_regions, region_parents
from ._fans import fan_starts
from ._reductions import CORRUPT_TWINS
from ._reductions import (
    RegionReductions,
    region_areas,
    region_perimeters,
    region_triangle_counts,
    region_vertex_counts,
    triangle_areas,
)
from ._analysis import RegionAnalysis, analyze
from ._errors import KernelError
from ._geometry import (
    GroupGeometry,
    group_areas,
    group_boundary,
    group_centroids,
    group_geometry,
    group_perimeters,
    group_second_moments,
    grouping_from_points,
)
from ._batch import (
    RegionArrays,
    TriangulationBatch,
    TriangulationUnion,
    UnionAnalysis,
    analyze_batch,
    analyze_stack,
    analyze_union,
    batch_mesh,
    stack_longest_edges,
    bucket_shapes,
    shard_batch,
)

__version__ = "0.1.0"

__all__ = [
    "Triangulation",
    "bucket_size",
    "EdgeLabel",
    "longest_edges",
    "longest_edges_exact",
    "normalized_points",
    "edge_labels",
    "is_frontier",
    "half_edge_lengths2",
    "CORRUPT_TWINS",
    "first_marked",
    "NOT_CONVERGED",
    "Regions",
    "find_regions",
    "region_parents",
    "fan_starts",
    "RegionReductions",
    "triangle_areas",
    "region_areas",
    "region_perimeters",
    "region_triangle_counts",
    "region_vertex_counts",
    "KernelError",
    "RegionAnalysis",
    "analyze",
    "GroupGeometry",
    "group_areas",
    "group_centroids",
    "group_perimeters",
    "group_second_moments",
    "group_geometry",
    "group_boundary",
    "grouping_from_points",
    "TriangulationBatch",
    "TriangulationUnion",
    "RegionArrays",
    "UnionAnalysis",
    "bucket_shapes",
    "batch_mesh",
    "shard_batch",
    "analyze_stack",
    "analyze_union",
    "stack_longest_edges",
    "analyze_batch",
]

from ._boundary import MULTIPLE_CYCLES, PolygonWalk, polygon_walk, walk_successors
from ._repair import RepairResult, find_tips, repair_barriers
from ._errors import MeshError
from ._mesh import PolygonMesh, mesh

__all__ += [
    "MULTIPLE_CYCLES",
    "PolygonWalk",
    "polygon_walk",
    "walk_successors",
    "RepairResult",
    "find_tips",
    "repair_barriers",
    "MeshError",
    "PolygonMesh",
    "mesh",
]

from ._plot import neighbour_colouring, plot_mesh, polygon_adjacency

__all__ += ["plot_mesh", "polygon_adjacency", "neighbour_colouring"]

from ._voronoi import VoronoiCells, unit_square, voronoi_cells
from ._stats import PAPER_TABLE1, StatsTable, polygon_convexity, random_points, stats_table, table_row, table_rows

__all__ += ["VoronoiCells", "voronoi_cells", "unit_square", "PAPER_TABLE1", "StatsTable", "polygon_convexity",
            "random_points", "stats_table", "table_row", "table_rows"]

from ._pslg import PSLG, Domain, mesh_domain, read_poly, triangulate_pslg, write_poly
from ._quality import METRICS, PolygonQuality, kernel_areas, polygon_quality
from ._formats import Polygons, load_mesh, polygon_cell_data, read_polygons, read_triangulation, write_mesh

__all__ += [
    "PSLG",
    "Domain",
    "read_poly",
    "write_poly",
    "triangulate_pslg",
    "mesh_domain",
    "METRICS",
    "PolygonQuality",
    "polygon_quality",
    "kernel_areas",
    "Polygons",
    "read_polygons",
    "read_triangulation",
    "write_mesh",
    "polygon_cell_data",
    "load_mesh",
]

from ._io import mesh_stats, read_off, read_points, write_off, write_stats_json

__all__ += ["write_off", "read_off", "write_stats_json", "mesh_stats", "read_points"]
