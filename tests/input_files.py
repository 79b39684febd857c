"""Input files for the reader tests (tests/io/test_readers.py, tests/cli/test_inputs.py), written without lepp.

`two_groups`: a Delaunay triangulation (Triangle's, directly) whose
triangles are in group 1 or 2 by the x of their centroid; the border
between the groups is a zigzag of edges, which the terminal-edge regions of
the plain triangulation cross. `write_gmsh` writes such a mesh with meshio
as a gmsh file (physical groups), `groups_of_polygons` finds, for polygons
given by their vertex coordinates, the groups of the triangles whose
centroids lie inside each one.
"""

import meshio
import numpy as np
import triangle as tr

import reference as ref


def two_groups(n: int = 120, seed: int = 0):
    """`(points (V, 2), triangles (T, 3), group (T,) in {1, 2})`: Triangle's Delaunay triangulation of random points."""
    pts = np.random.default_rng(seed).random((n, 2))
    tris = tr.triangulate({"vertices": pts}, "Q")["triangles"]
    group = np.where(pts[tris].mean(axis=1)[:, 0] < 0.5, 1, 2)
    return pts, tris, group


def group_of(points, triangles):
    """The group of every triangle, `(T,)`, by the rule of `two_groups` (centroid x < 0.5: group 1)."""
    return np.where(np.asarray(points)[np.asarray(triangles)].mean(axis=1)[:, 0] < 0.5, 1, 2)


def border_edges(triangles, group):
    """`(E, 2)` vertex pairs of the edges between triangles of different groups."""
    return np.array([e for e, uses in ref.edge_map(triangles).items()
                     if len(uses) == 2 and group[uses[0][0]] != group[uses[1][0]]])


def write_gmsh(path, points, triangles, group, fmt: str = "gmsh22", lines=None, line_group: int = 7) -> None:
    """A gmsh file (meshio's `fmt`: `"gmsh22"` or `"gmsh"` for 4.1) with one physical group per value of `group`.

    `lines`: `(S, 2)` line cells added in physical group `line_group`.
    """
    pts3 = np.column_stack([points, np.zeros(len(points))])
    cells, phys = [], []
    for g in np.unique(group).tolist():
        cells.append(("triangle", triangles[group == g]))
        phys.append(np.full(int((group == g).sum()), g))
    if lines is not None:
        cells.append(("line", np.asarray(lines)))
        phys.append(np.full(len(lines), line_group))
    tag = np.ones(len(points), int)
    tag[triangles.reshape(-1)] = np.repeat(group, 3)  # gmsh 4.1 wants an entity per node
    meshio.Mesh(pts3, cells, point_data={"gmsh:dim_tags": np.column_stack([np.full(len(points), 2), tag])},
                cell_data={"gmsh:physical": phys, "gmsh:geometrical": phys}).write(
        str(path), file_format=fmt, binary=False)


def groups_of_polygons(polygons_xy, points, triangles, group) -> list[set]:
    """For every polygon (an `(k, 2)` array of its vertices), the set of groups of the triangles inside it."""
    centroids = np.asarray(points)[np.asarray(triangles)].mean(axis=1)
    return [set(group[ref.points_in_polygon(centroids, xy)].tolist()) for xy in polygons_xy]
