"""Bad input is refused with a clear ValueError, never truncated or aliased (issue 11, item 4)."""

import re

import numpy as np
import pytest

import lepp

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
TRIS = np.array([[0, 1, 2], [0, 2, 3]])


# -- points and triangles arrays -----------------------------------------------------


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128])
def test_complex_points_are_refused(dtype):
    pts = SQUARE.astype(dtype)
    msg = f"points must be real numbers, got dtype {np.dtype(dtype)}"
    with pytest.raises(ValueError, match=msg):
        lepp.Triangulation.from_points(pts)
    with pytest.raises(ValueError, match=msg):
        lepp.Triangulation.from_arrays(pts, TRIS)
    # even with a zero imaginary part: the dtype is what is refused
    with pytest.raises(ValueError, match="real numbers"):
        lepp.Triangulation.from_points(SQUARE + 0j)


def test_non_numeric_dtypes_are_refused():
    # bool, object and strings were refused before; timedeltas (a NumPy integer subtype) were not
    for dtype in (bool, object, str, "m8[s]"):
        pts = SQUARE.astype(dtype)
        with pytest.raises(ValueError, match=re.escape(f"points must be numeric, got dtype {pts.dtype}")):
            lepp.Triangulation.from_arrays(pts, TRIS)
    for dtype in (bool, object, str, complex, "m8[s]"):
        tris = TRIS.astype(dtype)
        msg = f"triangles must hold integer vertex indices, got dtype {tris.dtype}"
        with pytest.raises(ValueError, match=re.escape(msg)):
            lepp.Triangulation.from_arrays(SQUARE, tris)


@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan, 2.5])
def test_non_integral_float_triangles_name_the_value(bad):
    tris = TRIS.astype(np.float64)
    ok = lepp.Triangulation.from_arrays(SQUARE, tris)  # integral floats are accepted
    np.testing.assert_array_equal(np.asarray(ok.triangles), TRIS)
    tris[1, 2] = bad
    with pytest.raises(ValueError, match=re.escape(f"integer vertex indices, got {bad!r}") + "$"):
        lepp.Triangulation.from_arrays(SQUARE, tris)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("build", ["from_arrays", "from_points"])
def test_triangulation_does_not_alias_the_callers_arrays(build, dtype):
    # (the triangles were already copied: int32 cast; the points were kept as given)
    pts = SQUARE.astype(dtype)
    tris = TRIS.copy()
    if build == "from_arrays":
        tri = lepp.Triangulation.from_arrays(pts, tris)
    else:
        tri = lepp.Triangulation.from_points(pts)
    assert np.asarray(tri.points).dtype == dtype  # float32 kept
    before = np.asarray(tri.points).copy(), np.asarray(tri.triangles).copy()
    pts[:] = 7
    tris[:] = 3
    np.testing.assert_array_equal(np.asarray(tri.points), before[0])
    np.testing.assert_array_equal(np.asarray(tri.triangles), before[1])
    assert not np.shares_memory(np.asarray(tri.points), pts)
    assert not np.shares_memory(np.asarray(tri.triangles), tris)


# -- Triangle files --------------------------------------------------------------------

NODE = "4 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n"
ELE = "2 3 0\n0 0 1 2\n1 0 2 3\n"
NEIGH = "2 3\n0 -1 1 -1\n1 -1 -1 0\n"


def _files(tmp_path, node=NODE, ele=ELE, neigh=None):
    (tmp_path / "m.node").write_text(node)
    (tmp_path / "m.ele").write_text(ele)
    if neigh is not None:
        (tmp_path / "m.neigh").write_text(neigh)
    return tmp_path / "m.node"


def test_triangle_files_take_integral_floats_not_fractions(tmp_path):
    tri = lepp.Triangulation.from_triangle_files(_files(tmp_path, neigh=NEIGH))
    assert tri.num_triangles == 2
    # integral floats and float attributes are fine
    node = "4 2 1 1\n0 0 0 0.5 1\n1 1 0 0.5 1\n2 1 1 0.5 1\n3 0 1 0.5 0\n"
    tri = lepp.Triangulation.from_triangle_files(_files(tmp_path, node=node, ele="2 3 1\n0 0 1 2 0.25\n1 0 2 3 1.5\n"))
    assert tri.num_triangles == 2
    tri = lepp.Triangulation.from_triangle_files(_files(tmp_path, ele="2.0 3 0\n0 0 1 2\n1 0 2 3.0\n"))
    assert tri.num_triangles == 2
    with pytest.raises(ValueError, match="must be integers, got 3.9"):  # was read as vertex 3
        lepp.Triangulation.from_triangle_files(_files(tmp_path, ele="2 3 0\n0 0 1 2\n1 0 2 3.9\n"))


@pytest.mark.parametrize(
    "which, text, value, line",
    [
        ("ele", "2 3 0\n0 0 1 2\n1 0 2 3.9\n", "3.9", 3),  # a vertex index
        ("ele", "2 3 0\n0 0 1 2.5\n1 0 2 3\n", "2.5", 2),
        ("ele", "2.5 3 0\n0 0 1 2\n1 0 2 3\n", "2.5", 1),  # the triangle count
        ("ele", "2 3.9 0\n0 0 1 2\n1 0 2 3\n", "3.9", 1),  # nodes per triangle
        ("ele", "2 3 0.5\n0 0 1 2\n1 0 2 3\n", "0.5", 1),  # attribute count
        ("ele", "2 3 0\n0.5 0 1 2\n1 0 2 3\n", "0.5", 2),  # a triangle number
        ("node", "4.5 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n", "4.5", 1),
        ("node", "4 2 0 0.5\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n", "0.5", 1),  # marker count
        ("node", "4 2 0 1\n0 0 0 1\n1 1 0 1\n2 1 1 2.5\n3 0 1 0\n", "2.5", 4),  # a boundary marker
        ("node", "4 2 0 0\n0 0 0\n1.5 1 0\n2 1 1\n3 0 1\n", "1.5", 3),  # a vertex number
        ("neigh", "2 3\n0 -1 1 -1\n1 -1 -1 0.5\n", "0.5", 3),
        ("neigh", "2 3.5\n0 -1 1 -1\n1 -1 -1 0\n", "3.5", 1),
    ],
)
def test_non_integer_triangle_file_values_are_refused(tmp_path, which, text, value, line):
    files = {"node": NODE, "ele": ELE, "neigh": NEIGH, which: text}
    node = _files(tmp_path, **files)
    with pytest.raises(ValueError, match=rf"m\.{which}: line {line}: .*must be integers, got {value}$") as e:
        lepp.Triangulation.from_triangle_files(node)
    assert "\n" not in str(e.value)


POLY = "4 2 0 1\n1 0 0 1\n2 2 0 1\n3 2 2 1\n4 0 2 1\n4 1\n1 1 2 1\n2 2 3 1\n3 3 4 1\n4 4 1 1\n0\n"


def test_poly_takes_integral_floats_not_fractions(tmp_path):
    for text in (POLY, POLY.replace("2 2 3 1\n", "2.0 2 3.0 1e0\n")):
        (tmp_path / "p.poly").write_text(text)
        p = lepp.read_poly(tmp_path / "p.poly")
        np.testing.assert_array_equal(p.segments, [[0, 1], [1, 2], [2, 3], [3, 0]])
    (tmp_path / "p.poly").write_text(POLY.replace("2 2 3 1\n", "2 2 3.9 1\n"))
    with pytest.raises(ValueError, match="must be integers, got 3.9"):  # was read as vertex 3
        lepp.read_poly(tmp_path / "p.poly")


@pytest.mark.parametrize(
    "old, new, value, line",
    [
        ("4 2 0 1\n", "4.5 2 0 1\n", "4.5", 1),  # vertex count
        ("4 2 0 1\n", "4 2 0 1.5\n", "1.5", 1),  # marker count
        ("4 0 2 1\n", "4 0 2 2.5\n", "2.5", 5),  # a vertex's boundary marker
        ("3 2 2 1\n", "3.9 2 2 1\n", "3.9", 4),  # a vertex number
        ("1\n4 1\n1 1 2", "1\n3.9 1\n1 1 2", "3.9", 6),  # segment count
        ("1\n4 1\n1 1 2", "1\n4 0.5\n1 1 2", "0.5", 6),  # segment marker count
        ("2 2 3 1\n", "2 2 3.9 1\n", "3.9", 8),  # a segment endpoint
        ("3 3 4 1\n", "3 3 4 2.5\n", "2.5", 9),  # a segment marker
        ("\n0\n", "\n0.5\n", "0.5", 11),  # hole count
    ],
)
def test_non_integer_poly_values_are_refused(tmp_path, old, new, value, line):
    assert POLY.count(old) == 1
    (tmp_path / "p.poly").write_text(POLY.replace(old, new))
    with pytest.raises(ValueError, match=rf"p\.poly: line {line}: .*must be integers, got {value}$") as e:
        lepp.read_poly(tmp_path / "p.poly")
    assert "\n" not in str(e.value)
