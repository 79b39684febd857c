"""Names of `lepp.studies` and their modules (imported lazily: `__init__.py`)."""

from ._metrics import METRICS
from ._options import add_stats_arguments
from ._plot import neighbour_colouring, plot_mesh, polygon_adjacency
from ._quality import PolygonQuality, kernel_areas, polygon_quality
from ._stats import (
    COLUMNS,
    PAPER_TABLE1,
    StatsTable,
    polygon_convexity,
    random_points,
    stats_outputs,
    stats_report,
    stats_table,
    table_from_args,
    table_row,
    table_rows,
)
from ._voronoi import VoronoiCells, unit_square, voronoi_cells

__all__ = [
    "polygon_quality",
    "PolygonQuality",
    "METRICS",
    "kernel_areas",
    "stats_table",
    "StatsTable",
    "table_row",
    "table_rows",
    "COLUMNS",
    "PAPER_TABLE1",
    "polygon_convexity",
    "random_points",
    "add_stats_arguments",
    "table_from_args",
    "stats_outputs",
    "stats_report",
    "voronoi_cells",
    "VoronoiCells",
    "unit_square",
    "plot_mesh",
    "polygon_adjacency",
    "neighbour_colouring",
]
