"""The polygon quality metrics: their names (`METRICS`, the command line's choices) and meanings. No JAX.

`lepp.studies.polygon_quality` computes them (`lepp.studies._quality`).

| metric | meaning |
|---|---|
| `area`, `perimeter` | shoelace area, sum of edge lengths |
| `num_edges` | number of polygon edges (= vertices, collinear ones included) |
| `min_angle`, `max_angle` | smallest / largest interior angle, degrees (180 at a straight vertex, > 180 at a reflex one) |
| `num_reflex` | vertices with an interior angle > 180 degrees |
| `convex` | no reflex vertex |
| `edge_ratio` | shortest / longest edge, in (0, 1] |
| `isoperimetric` | 4 pi area / perimeter^2, in (0, 1], 1 for a disc |
| `kernel_ratio` | kernel area / polygon area, in [0, 1], 1 for a convex polygon |
| `star_shaped` | the kernel is not empty (it may be a segment or a point: then `kernel_ratio` is 0; VEM's star-shapedness with respect to a ball is `kernel_ratio > 0`) |
"""

__all__ = ["METRICS"]

METRICS = (
    "area",
    "perimeter",
    "num_edges",
    "min_angle",
    "max_angle",
    "num_reflex",
    "convex",
    "edge_ratio",
    "isoperimetric",
    "kernel_ratio",
    "star_shaped",
)
