"""The reader table (`lepp.io.read_input`): every input kind by extension and content, and every input error.

Expected values never come from the reader under test: points are the
arrays written, triangles and groups come from Triangle and meshio directly,
and the groups of a gmsh file are checked geometrically (the two groups lie
on either side of the line x = 0.5).
"""

import os

import meshio
import numpy as np
import pytest
import triangle as tr

import lepp
import lepp.io
from input_files import border_edges, group_of, two_groups, write_gmsh
from lepp.io import read_input, supported_inputs


def one_line(e) -> str:
    text = str(e.value)
    assert "\n" not in text
    return text


# -- the table -------------------------------------------------------------------------


def test_the_table_holds_every_meshio_extension_and_lepps_own():
    exts = {r.extension: r for r in supported_inputs()}
    assert {".npy", ".npz", ".csv", ".txt", ".xyz", ".node", ".ele", ".off", ".poly"} <= set(exts)
    assert set(meshio.extension_to_filetypes) <= set(exts)
    assert exts[".poly"].kinds == ("domain",) and "polygons" in exts[".vtu"].kinds
    assert all(set(r.kinds) <= set(lepp.io.KINDS) and r.notes for r in exts.values())
    # lepp reads .node/.ele/.off itself, not with meshio's tetgen/off readers
    assert "meshio" not in exts[".node"].notes and "meshio" not in exts[".off"].notes
    assert {r.extension for r in supported_inputs("polygons")} == {".off"} | set(meshio.extension_to_filetypes) - {
        ".node", ".ele"}
    text = lepp.io.describe_inputs()
    assert "\n" not in text and ".npz" in text and ".msh" in text and ".vol.gz" in text
    with pytest.raises(ValueError, match="expect must be"):
        read_input("x.npy", "mesh")


def test_unknown_extension_lists_what_is_supported(tmp_path):
    (tmp_path / "p.foo").write_text("0 0\n1 0\n0 1\n")
    with pytest.raises(ValueError) as e:
        read_input(tmp_path / "p.foo")
    msg = one_line(e)
    assert msg.startswith(f"{tmp_path / 'p.foo'}: unknown extension '.foo'; lepp reads points (.npy, .npz,")
    assert ".vtu" in msg and ".poly" in msg
    # read_points keeps reading other extensions as 'x y' text
    assert lepp.read_points(tmp_path / "p.foo").tolist() == [[0, 0], [1, 0], [0, 1]]


def test_missing_files_and_folders_raise_like_open(tmp_path):
    for reader in (read_input, lepp.read_points, lepp.read_triangulation, lepp.read_polygons):
        with pytest.raises(FileNotFoundError) as e:
            reader(tmp_path / "missing.npy")
        assert e.value.filename == str(tmp_path / "missing.npy")
    (tmp_path / "d.vtu").mkdir()
    with pytest.raises(IsADirectoryError):
        read_input(tmp_path / "d.vtu")
    (tmp_path / "t.ele").write_text("1 3 0\n1 1 2 3\n")  # no t.node beside it
    with pytest.raises(FileNotFoundError) as e:
        lepp.read_triangulation(tmp_path / "t.ele")
    assert e.value.filename == str(tmp_path / "t.node")


# -- points ----------------------------------------------------------------------------


def test_points_of_every_extension(tmp_path):
    pts = np.random.default_rng(0).random((12, 2))
    np.save(tmp_path / "p.npy", pts.astype(np.float32))
    np.savez(tmp_path / "one.npz", pts)
    np.savez(tmp_path / "two.npz", xy=pts, other=np.zeros(3))
    (tmp_path / "p.csv").write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in pts.tolist()))
    (tmp_path / "h.csv").write_text("".join(f"{x!r}, {y!r}\n" for x, y in pts.tolist()))
    (tmp_path / "p.txt").write_text("# x y\n" + "".join(f"{x!r} {y!r}\n" for x, y in pts.tolist()))
    (tmp_path / "p.xyz").write_text("".join(f"{x!r} {y!r} 0\n" for x, y in pts.tolist()))
    (tmp_path / "p.node").write_text(f"12 2 0 0\n" + "".join(f"{i} {x!r} {y!r}\n" for i, (x, y) in enumerate(pts.tolist())))
    got = read_input(tmp_path / "p.npy")
    assert got[1] == "points" and got[0].dtype == np.float32 and np.array_equal(got[0], pts.astype(np.float32))
    for name in ("one.npz", "two.npz:xy", "p.csv", "h.csv", "p.txt", "p.xyz", "p.node"):
        obj, kind = read_input(tmp_path / name)
        assert kind == "points" and obj.dtype == np.float64 and np.array_equal(obj, pts), name
    assert np.array_equal(read_input(tmp_path / "two.npz", key="xy")[0], pts)
    assert np.array_equal(lepp.read_points(tmp_path / "two.npz", key="xy"), pts)
    assert np.array_equal(lepp.read_points(f"{tmp_path / 'two.npz'}:xy"), pts)


@pytest.mark.parametrize("name, text, message", [
    ("p.xyz", "0 0 0\n1 0 2\n0 1 0\n", "line 2: z = 2.0; lepp meshes planar point sets only"),
    ("p.xyz", "0 0 0\n1 0\n0 1 0\n", "line 2: 2 numbers, but line 1 has 3"),
    ("p.txt", "0 0\n1 0 0\n", "line 2: expected 2 numbers 'x y', got 3"),
    ("p.csv", "x,y\n0,0\n1;0\n", "line 3: expected 2 numbers 'x y', got 1"),
    ("p.txt", "0 0\n1 0\n\n# note\nnan 1\n", "line 5: non-finite coordinate (NaN or inf)"),
    ("p.csv", "x,y\n0,0\n1,inf\n0,1\n1,-inf\n", "line 3: non-finite coordinate (NaN or inf); 2 such points"),
    ("p.node", "3 2 0 0\n1 0 0\n# a comment\n2 1 nan\n3 0 1\n", "line 4: vertex 2 has a non-finite coordinate (NaN or inf)"),
    ("p.off", "OFF\n3 1 0\n0 0 0\n1 0 0\ninf 1 0\n3 0 1 2\n", "line 5: non-finite vertex coordinate (NaN or inf)"),
])
def test_text_errors_name_the_file_and_1_based_line(tmp_path, name, text, message):
    (tmp_path / name).write_text(text)
    with pytest.raises(ValueError) as e:
        read_input(tmp_path / name)
    assert one_line(e) == f"{tmp_path / name}: {message}"


def _npy_with_header(path, shape, descr="<f8", data=b""):
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(f, {"descr": descr, "fortran_order": False, "shape": shape})
        f.write(data)


def test_npy_errors_are_one_line_before_any_allocation(tmp_path):
    p = str(tmp_path / "p.npy")
    cases = []
    open(p, "wb").close()
    cases.append(f"{p}: empty file, not a NumPy .npy array")
    for make, message in [
        (lambda: np.savez(tmp_path / "z.npz", a=np.zeros((3, 2))) or os.replace(tmp_path / "z.npz", p),
         f"{p}: a .npz (zip) archive, not a .npy array; name it .npz"),
        (lambda: _npy_with_header(p, (10**11, 2), data=b"\0" * 64),
         f"{p}: the header announces 100000000000 points of float64 (1600000000000 bytes), but the file holds "
         "64 bytes of data (truncated?)"),
        (lambda: _npy_with_header(p, (5, 2), data=b"\0" * 40),
         f"{p}: the header announces 5 points of float64 (80 bytes), but the file holds 40 bytes of data (truncated?)"),
        (lambda: np.save(p, np.zeros((5, 3))), f"{p}: points must have shape (V, 2), got (5, 3)"),
        (lambda: _npy_with_header(p, (10**11, 3)), f"{p}: points must have shape (V, 2), got (100000000000, 3)"),
        (lambda: np.save(p, np.zeros((5, 2), complex)), f"{p}: points must be real numbers, got dtype complex128"),
        (lambda: np.save(p, np.array([[0, 0], [1, "a"]], dtype=object), allow_pickle=True),
         f"{p}: points must be real numbers, got dtype object"),
        (lambda: open(p, "wb").write(b"not numpy at all"),
         f"{p}: not a NumPy .npy array file (it does not start with \\x93NUMPY)"),
        (lambda: np.save(p, np.array([[0, 0], [1, 0], [np.nan, 1]])),
         f"{p}: point 2 (0-based row of the array): non-finite coordinate (NaN or inf)"),
    ]:
        make()
        with pytest.raises(ValueError) as e:
            read_input(p)
        assert one_line(e) == message


def test_npz_errors(tmp_path):
    p = str(tmp_path / "p.npz")
    np.savez(p, a=np.zeros((3, 2)), b=np.ones((3, 2)))
    with pytest.raises(ValueError) as e:
        read_input(p)
    assert one_line(e) == f"{p}: holds 2 arrays (a, b); name one as p.npz:NAME (key= in Python)"
    with pytest.raises(ValueError) as e:
        read_input(p, key="c")
    assert one_line(e) == f"{p}: no array named 'c' (it holds a, b)"
    np.savez(p, pts=np.zeros((4, 3)))
    with pytest.raises(ValueError) as e:
        read_input(p)
    assert one_line(e) == f"{p}:pts: points must have shape (V, 2), got (4, 3)"
    open(p, "wb").write(b"PK\x03\x04 broken")
    with pytest.raises(ValueError, match=r"p\.npz: not a NumPy \.npz archive"):
        read_input(p)
    np.save(tmp_path / "q.npy", np.zeros((3, 2)))
    with pytest.raises(ValueError, match="key='x' applies to .npz files only"):
        read_input(tmp_path / "q.npy", key="x")


# -- triangulations, domains and polygon meshes ------------------------------------------


@pytest.mark.parametrize("fmt", ["gmsh22", "gmsh"])
def test_gmsh_physical_groups_are_region_borders(tmp_path, fmt):
    pts, tris, group = two_groups()
    path = tmp_path / "groups.msh"
    write_gmsh(path, pts, tris, group, fmt)
    d, kind = read_input(path)
    assert kind == "domain" and isinstance(d, lepp.io.Domain)
    t = d.triangulation
    assert sorted(map(tuple, np.sort(t.points[t.triangles], axis=1).reshape(-1, 6).tolist())) == sorted(
        map(tuple, np.sort(pts[tris], axis=1).reshape(-1, 6).tolist()))  # the same triangles (meshio reorders)
    np.testing.assert_array_equal(d.attributes, group_of(t.points, t.triangles))
    m, d2 = lepp.io.load_mesh(path)
    tri_group = group_of(t.points, t.triangles)
    for k in range(m.num_polygons):  # no polygon has triangles of two groups
        assert len(set(tri_group[m.polygon_of_triangle == k].tolist())) == 1, k
    np.testing.assert_array_equal(d2.polygon_attributes(m),
                                  [tri_group[m.polygon_of_triangle == k][0] for k in range(m.num_polygons)])
    # the same triangles without the groups: some polygon has both (so the check above can fail)
    meshio.write_points_cells(tmp_path / "plain.vtu", np.column_stack([pts, np.zeros(len(pts))]), [("triangle", tris)])
    plain, kind = read_input(tmp_path / "plain.vtu")
    assert kind == "triangulation"
    mp = lepp.mesh(plain)
    both = [len(set(group[mp.polygon_of_triangle == k].tolist())) for k in range(mp.num_polygons)]
    assert max(both) == 2
    # read_triangulation keeps the borders as constrained edges
    border = {tuple(e) for e in np.sort(border_edges(tris, group), axis=1).tolist()}
    tri = lepp.read_triangulation(path)
    a, b = np.asarray(tri.triangles), np.roll(np.asarray(tri.triangles), -1, axis=1)
    con = np.asarray(tri.constrained).reshape(-1, 3)
    found = {tuple(sorted(e)) for e in np.stack([a[con], b[con]], axis=1).tolist()}
    points_of = {tuple(e) for e in np.sort(np.stack([tri.points[a[con]], tri.points[b[con]]], axis=1), axis=1)
                 .reshape(-1, 4).tolist()}
    assert len(found) == len(border) and points_of == {tuple(np.sort(pts[list(e)], axis=0).reshape(-1).tolist())
                                                      for e in border}


def test_line_cells_are_borders_too(tmp_path):
    pts, tris, group = two_groups(seed=1)
    lines = border_edges(tris, group)
    path = tmp_path / "lines.msh"
    write_gmsh(path, pts, tris, np.ones_like(group), "gmsh22", lines=lines)  # one group, the border as lines
    d, kind = read_input(path)
    assert kind == "domain" and (d.attributes == 1).all() and d.segments.shape == lines.shape
    assert (d.segment_markers == 7).all()
    m = lepp.mesh(d.triangulation)
    tri_group = group_of(d.triangulation.points, d.triangulation.triangles)
    for k in range(m.num_polygons):
        assert len(set(tri_group[m.polygon_of_triangle == k].tolist())) == 1, k


def split_square():
    """Triangle's quality triangulation of the unit square (points, triangles), written without lepp."""
    out = tr.triangulate({"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]}, "q30a0.004Q")
    return out["vertices"], out["triangles"], None


def test_off_triangles_or_polygons(tmp_path):
    pts, tris, _ = split_square()
    off = "OFF\n%d %d 0\n" % (len(pts), len(tris)) + "".join(f"{x!r} {y!r} 0\n" for x, y in pts.tolist()) + "".join(
        f"3 {a} {b} {c}\n" for a, b, c in tris.tolist())
    (tmp_path / "t.off").write_text(off)
    tri, kind = read_input(tmp_path / "t.off")
    assert kind == "triangulation" and np.array_equal(np.sort(tri.triangles, axis=1), np.sort(tris, axis=1))
    p, kind = read_input(tmp_path / "t.off", "polygons")  # read_polygons: triangles as they are
    assert kind == "polygons" and p.num_polygons == len(tris)
    m, dom = lepp.io.load_mesh(tmp_path / "t.off")  # meshed, not triangles called polygons
    assert dom is None and isinstance(m, lepp.PolygonMesh)
    expected = lepp.mesh(lepp.Triangulation.from_arrays(pts, tris))
    assert np.array_equal(m.offsets, expected.offsets) and np.array_equal(m.vertices, expected.vertices)
    lepp.write_off(tmp_path / "m.off", expected)
    poly, kind = read_input(tmp_path / "m.off")
    assert kind == "polygons" and np.array_equal(poly.vertices, expected.vertices)
    with pytest.raises(ValueError) as e:
        lepp.read_triangulation(tmp_path / "m.off")
    sizes = np.diff(expected.offsets)
    first = int(np.flatnonzero(sizes != 3)[0])
    assert one_line(e) == (f"{tmp_path / 'm.off'}: holds a polygon mesh (face {first + 1} of {len(sizes)} has "
                           f"{sizes[first]} vertices), not a triangulation")


def test_triangle_files_and_poly(tmp_path):
    pts, tris, _ = split_square()
    (tmp_path / "t.node").write_text(f"{len(pts)} 2 0 0\n" + "".join(
        f"{i + 1} {x!r} {y!r}\n" for i, (x, y) in enumerate(pts.tolist())))
    (tmp_path / "t.ele").write_text(f"{len(tris)} 3 0\n" + "".join(
        f"{i + 1} {a + 1} {b + 1} {c + 1}\n" for i, (a, b, c) in enumerate(tris.tolist())))
    for name in ("t.node", "t.ele"):
        tri, kind = read_input(tmp_path / name)
        assert kind == "triangulation" and np.array_equal(np.sort(tri.triangles, axis=1), np.sort(tris, axis=1))
    pts_only, kind = read_input(tmp_path / "t.node", "points")
    assert kind == "points" and np.array_equal(pts_only, pts)
    (tmp_path / "d.poly").write_text("4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n")
    d, kind = read_input(tmp_path / "d.poly", min_angle=25)
    assert kind == "domain" and "q25" in d.switches and abs(d.area() - 1) < 1e-12
    tri, kind = read_input(tmp_path / "d.poly", "triangulation")
    assert kind == "triangulation" and tri.constrained.any()
    with pytest.raises(ValueError, match=r"apply to \.poly input only"):
        read_input(tmp_path / "t.node", min_angle=25)


def test_wrong_kinds_say_what_the_file_holds(tmp_path):
    pts, tris, _ = split_square()
    np.save(tmp_path / "p.npy", pts)
    meshio.write_points_cells(tmp_path / "t.vtu", np.column_stack([pts, np.zeros(len(pts))]), [("triangle", tris)])
    meshio.write_points_cells(tmp_path / "q.vtk", [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
                              [("quad", np.array([[0, 1, 2, 3]]))])
    meshio.write_points_cells(tmp_path / "tet.vtu", [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                              [("tetra", np.array([[0, 1, 2, 3]]))])
    cases = [
        (lambda: lepp.read_triangulation(tmp_path / "p.npy"), "p.npy: a .npy file holds a point set, not a triangulation"),
        (lambda: lepp.read_points(tmp_path / "t.vtu"), "t.vtu: holds a triangulation, not a point set"),
        (lambda: read_input(tmp_path / "q.vtk", ("points", "triangulation", "domain")),
         "q.vtk: holds a polygon mesh (quad cells), not a point set, a triangulation or a domain"),
        (lambda: read_input(tmp_path / "tet.vtu"),
         "tet.vtu: holds ['tetra'] cells; lepp reads planar triangle, quad and polygon cells only"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert one_line(e) == f"{tmp_path}/{message}"
    assert read_input(tmp_path / "q.vtk")[1] == "polygons"


@pytest.mark.parametrize("name, content", [
    ("bad.vtu", "<?xml version='1.0'?><VTKFile type='UnstructuredGrid'><garbage"),
    ("bad.vtk", "# vtk DataFile Version 4.2\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1e11 float\n"),
    ("bad.vtk", "garbage"),
    ("bad.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n100000000000\n"),
    ("bad.xdmf", "<Xdmf><Domain>"),
    ("bad.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n"),
])
def test_garbage_meshio_files_are_one_valueerror_and_silent(tmp_path, capfd, name, content):
    (tmp_path / name).write_text(content)
    with pytest.raises(ValueError) as e:
        read_input(tmp_path / name)
    assert one_line(e).startswith(f"{tmp_path / name}: not a readable .{name.split('.')[1]} file (meshio as ")
    assert capfd.readouterr() == ("", "")  # meshio's own messages are dropped


def test_the_docs_table_lists_every_extension_lepp_reads_itself():
    import pathlib

    page = (pathlib.Path(__file__).parents[2] / "docs" / "cli.md").read_text()
    table = page[page.index("### Supported formats"):page.index("`lepp quality` and `lepp plot` read every kind")]
    own = [r.extension for r in supported_inputs() if not r.notes.startswith("meshio")]
    assert len(own) == 10 and all(f"`{ext}`" in table for ext in own + [".msh", ".vtu", ".vtk", ".xdmf"])
