"""Names of `lepp.io` and their modules (imported lazily: `__init__.py`)."""

from ._atomic import Staged, commit_file, commit_files, discard_file, stage_file
from ._outputs import MESH_OUTPUTS, check_outputs, image_format, mesh_format
from ._formats import Polygons, polygon_cell_data, write_mesh
from ._memory import too_big
from ._pslg import PSLG, Domain, mesh_domain, read_poly, triangulate_pslg, write_poly
from ._readers import (
    KINDS,
    InputFormat,
    describe_inputs,
    load_mesh,
    npy_header,
    read_input,
    read_points,
    read_polygons,
    read_triangulation,
    supported_inputs,
)
from ._text import (
    TEXT_POINT_FORMATS,
    mesh_stats,
    off_bytes,
    off_chunks,
    off_file_chunks,
    off_vertex_chunks,
    read_off,
    read_text_points,
    stats_json,
    write_off,
    write_stats_json,
)

__all__ = [
    "read_input",
    "supported_inputs",
    "describe_inputs",
    "InputFormat",
    "KINDS",
    "read_points",
    "read_triangulation",
    "read_polygons",
    "read_text_points",
    "TEXT_POINT_FORMATS",
    "Polygons",
    "load_mesh",
    "npy_header",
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
    "commit_files",
    "discard_file",
    "Staged",
    "check_outputs",
    "mesh_format",
    "image_format",
    "MESH_OUTPUTS",
    "PSLG",
    "Domain",
    "read_poly",
    "write_poly",
    "triangulate_pslg",
    "mesh_domain",
]
