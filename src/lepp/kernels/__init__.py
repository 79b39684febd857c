"""Jittable JAX kernels over flat triangulation arrays (the expert API).

In the order the data flows: squared lengths and the longest edge of every
triangle (`longest_edges`, and the certified filter `certified_longest`),
edge labels, terminal-edge regions by pointer jumping, fans around vertices,
per-region reductions, differentiable per-group geometry and the boundary
walk (`polygon_walk`). Every function
here is jittable; shapes are static, padding and "no neighbour" are
positive out-of-range indices, and failures are reported as int32 error
codes, ORs of `lepp.errors.ErrorCode` bits, never raised from traced code.
"""

from ._fans import fan_starts, per_half_edge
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
from ._labels import (
    EdgeLabel,
    edge_labels,
    edge_order_argmax,
    half_edge_lengths2,
    is_frontier,
    longest_edges,
    longest_from_lengths2,
)
from ._longest import certified_longest, filter_bound
from ._pointer_jumping import NOT_CONVERGED, first_marked, max_rounds
from ._reductions import (
    CORRUPT_TWINS,
    RegionReductions,
    many_runs,
    per_vertex_sums,
    region_areas,
    region_perimeters,
    region_triangle_counts,
    region_vertex_counts,
    run_code,
    triangle_areas,
)
from ._regions import Regions, find_regions, region_parents
from ._walk import MULTIPLE_CYCLES, PolygonWalk, polygon_walk, rank_walks, walk_successors

__all__ = [
    "half_edge_lengths2",
    "longest_from_lengths2",
    "edge_order_argmax",
    "longest_edges",
    "filter_bound",
    "certified_longest",
    "EdgeLabel",
    "edge_labels",
    "is_frontier",
    "first_marked",
    "max_rounds",
    "NOT_CONVERGED",
    "Regions",
    "find_regions",
    "region_parents",
    "fan_starts",
    "per_half_edge",
    "CORRUPT_TWINS",
    "RegionReductions",
    "triangle_areas",
    "region_areas",
    "region_perimeters",
    "region_triangle_counts",
    "region_vertex_counts",
    "per_vertex_sums",
    "run_code",
    "many_runs",
    "GroupGeometry",
    "group_areas",
    "group_centroids",
    "group_perimeters",
    "group_second_moments",
    "group_geometry",
    "group_boundary",
    "grouping_from_points",
    "PolygonWalk",
    "walk_successors",
    "rank_walks",
    "polygon_walk",
    "MULTIPLE_CYCLES",
]
