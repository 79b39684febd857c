"""The triangulation: points, counter-clockwise triangles, half-edge twins (host, NumPy).

Everything the later stages rest on: the `Triangulation` type and its
validating builders (arrays, Delaunay through Triangle or Qhull, Triangle's
files), the half-edge conventions, shape buckets for padding, and the exact
geometry helpers (power-of-two normalisation, exact orientations). No JAX
kernel is imported here.
"""

from ._exact import (
    MAX_RANGE_BITS,
    column_bounds,
    fix_orientations,
    integer_corners,
    normalization_exponent,
    normalized_points,
    scaled,
)
from ._half_edges import next_half_edge, prev_half_edge
from ._triangle_files import (
    COMMENT,
    NodeIds,
    as_integers,
    ele_indices,
    ele_table,
    first_bad_token,
    line_of_number,
    parse_numbers,
    read_bytes,
    read_ele,
    read_neigh,
    read_node,
    read_numbers,
)
from ._triangulation import (
    Triangulation,
    as_points,
    bucket_size,
    build_twins,
    double_areas,
    fine_bucket_size,
    neighbors_by_sorting,
    neighbors_from_twins,
    used_points,
)

__all__ = [
    "Triangulation",
    "as_points",
    "double_areas",
    "used_points",
    "COMMENT",
    "build_twins",
    "neighbors_by_sorting",
    "neighbors_from_twins",
    "bucket_size",
    "fine_bucket_size",
    "next_half_edge",
    "prev_half_edge",
    "MAX_RANGE_BITS",
    "column_bounds",
    "normalization_exponent",
    "scaled",
    "normalized_points",
    "integer_corners",
    "fix_orientations",
    "NodeIds",
    "as_integers",
    "parse_numbers",
    "read_numbers",
    "read_bytes",
    "line_of_number",
    "first_bad_token",
    "read_node",
    "read_ele",
    "ele_table",
    "ele_indices",
    "read_neigh",
]
