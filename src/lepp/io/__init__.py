"""Reading and writing: points, Triangle's files, `.poly` domains, OFF, meshio formats, stats JSON."""

from ._formats import Polygons, load_mesh, polygon_cell_data, read_polygons, read_triangulation, write_mesh
from ._pslg import PSLG, Domain, mesh_domain, read_poly, triangulate_pslg, write_poly
from ._text import (
    commit_file,
    discard_file,
    mesh_stats,
    off_bytes,
    off_chunks,
    off_file_chunks,
    off_vertex_chunks,
    read_off,
    read_points,
    stage_file,
    stats_json,
    write_off,
    write_stats_json,
)

__all__ = [
    "read_points",
    "read_triangulation",
    "read_polygons",
    "Polygons",
    "load_mesh",
    "read_off",
    "write_off",
    "off_bytes",
    "off_chunks",
    "off_vertex_chunks",
    "off_file_chunks",
    "write_mesh",
    "polygon_cell_data",
    "mesh_stats",
    "stats_json",
    "write_stats_json",
    "stage_file",
    "commit_file",
    "discard_file",
    "PSLG",
    "Domain",
    "read_poly",
    "write_poly",
    "triangulate_pslg",
    "mesh_domain",
]
