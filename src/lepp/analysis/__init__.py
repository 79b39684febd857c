"""Phases 2-3 on one triangulation, from the host: exact longest edges, labels, regions, reductions.

`longest_edges_exact` decides every triangle's longest edge from the exact
values of the input coordinates (a certified float32 kernel, then float64
and exact arithmetic on the host for the few uncertain triangles);
`analyze` runs the jitted stages of `lepp.kernels` after it and returns
NumPy arrays trimmed to the number of regions.
"""

from ._analysis import RegionAnalysis, RegionArrays, analyze, labels_and_regions, region_stages
from ._longest import decide_longest, filter_frame, longest_edges_exact

__all__ = [
    "longest_edges_exact",
    "decide_longest",
    "filter_frame",
    "labels_and_regions",
    "region_stages",
    "RegionArrays",
    "RegionAnalysis",
    "analyze",
]
