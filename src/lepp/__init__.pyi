"""Names of `lepp` and their modules (imported lazily: `__init__.py`)."""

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
