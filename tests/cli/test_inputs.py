"""Every input of `lepp mesh`, `lepp quality` and `lepp plot` through the reader table, run in this process.

Each case gives the exact command and the one line it must print; the
fuzz at the end feeds random bytes, truncations and token edits of valid
files of every kind (`.off`, `.node`/`.ele`, `.poly`, `.npy`, `.npz`, `.csv`,
`.vtu`, `.msh`) to `lepp mesh` and checks: exit 0 with a readable mesh,
or exit 2 with one stderr line and no traceback; the input unchanged; no
file left behind.
"""

import hashlib
import os
import re
import tempfile

import meshio
import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import lepp
from input_files import group_of, groups_of_polygons, two_groups, write_gmsh
from lepp.cli import main


def run(argv, capsys):
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as e:  # argparse (--help, usage errors)
        rc = e.code
    out, err = capsys.readouterr()
    return rc, out, err


def same_polygons(path, m) -> bool:
    pts, offsets, vertices = lepp.read_off(path)
    return (np.array_equal(pts, np.asarray(m.points, np.float64)) and np.array_equal(offsets, m.offsets)
            and np.array_equal(vertices, m.vertices))


# -- meshes in -------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["gmsh22", "gmsh"])
def test_gmsh_groups_mesh_in_one_command_and_show_in_the_vtu(tmp_path, capsys, fmt):
    pts, tris, group = two_groups()
    write_gmsh(tmp_path / "holes.msh", pts, tris, group, fmt)
    rc, out, err = run(["mesh", tmp_path / "holes.msh", "-o", tmp_path / "out.vtu", "--stats", tmp_path / "s.json"],
                       capsys)
    assert rc == 0 and err == "" and out.endswith(f": {tmp_path / 'out.vtu'}\n")
    vtu = meshio.read(tmp_path / "out.vtu")
    polygons = [c for block in vtu.cells for c in block.data]
    attribute = np.concatenate(vtu.cell_data["attribute"])
    inside = groups_of_polygons([vtu.points[p, :2] for p in polygons], pts, tris, group)
    assert all(len(g) == 1 for g in inside)  # no polygon holds triangles of two groups
    np.testing.assert_array_equal(attribute, [g.pop() for g in inside])  # and its attribute is their group
    assert '"triangulation": "holes.msh"' in (tmp_path / "s.json").read_text()


def test_points_of_every_kind_mesh_alike(tmp_path, capsys):
    pts = np.random.default_rng(4).random((60, 2))
    np.save(tmp_path / "p.npy", pts)
    np.savez(tmp_path / "p.npz", xy=pts, ids=np.arange(60))
    (tmp_path / "p.csv").write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in pts.tolist()))
    (tmp_path / "p.xyz").write_text("".join(f"{x!r} {y!r} 0\n" for x, y in pts.tolist()))
    expected = lepp.mesh(pts)
    for name in ("p.npy", f"{tmp_path / 'p.npz'}:xy", "p.csv", "p.xyz"):
        rc, out, err = run(["mesh", tmp_path / name, "-o", tmp_path / "o.off", "-q"], capsys)
        assert rc == 0 and out == err == "", name
        assert same_polygons(tmp_path / "o.off", expected), name
    rc, out, err = run(["mesh", tmp_path / "p.npz", "-o", tmp_path / "o.off"], capsys)
    assert (rc, err) == (2, f"lepp: error: {tmp_path / 'p.npz'}: holds 2 arrays (xy, ids); name one as "
                            "p.npz:NAME (key= in Python)\n")


def test_triangle_meshes_are_triangulations(tmp_path, capsys):
    pts, tris, _ = two_groups(80, seed=2)
    expected = lepp.mesh(lepp.Triangulation.from_arrays(pts, tris))
    (tmp_path / "t.off").write_text("OFF\n%d %d 0\n" % (len(pts), len(tris)) + "".join(
        f"{x!r} {y!r} 0\n" for x, y in pts.tolist()) + "".join(f"3 {a} {b} {c}\n" for a, b, c in tris.tolist()))
    meshio.write_points_cells(tmp_path / "t.vtk", np.column_stack([pts, np.zeros(len(pts))]), [("triangle", tris)])
    (tmp_path / "t.node").write_text(f"{len(pts)} 2 0 0\n" + "".join(
        f"{i} {x!r} {y!r}\n" for i, (x, y) in enumerate(pts.tolist())))
    (tmp_path / "t.ele").write_text(f"{len(tris)} 3 0\n" + "".join(
        f"{i} {a} {b} {c}\n" for i, (a, b, c) in enumerate(tris.tolist())))
    for name in ("t.off", "t.vtk", "t.ele"):
        rc, out, err = run(["mesh", tmp_path / name, "-o", tmp_path / "o.off", "-q"], capsys)
        assert rc == 0 and err == "", name
        assert same_polygons(tmp_path / "o.off", expected), name
    # quality and plot mesh a triangle mesh first instead of scoring its triangles as polygons
    assert expected.num_polygons < len(tris)
    rc, out, err = run(["quality", tmp_path / "t.vtk"], capsys)
    assert rc == 0 and out.startswith(f"{expected.num_polygons} polygons\n"), out
    rc, out, err = run(["plot", tmp_path / "t.off", "-o", tmp_path / "t.png", "--frontier", "--tips"], capsys)
    assert rc == 0 and out == f"{expected.num_polygons} polygons: {tmp_path / 't.png'}\n"
    # a polygon mesh is read as it is
    lepp.write_mesh(tmp_path / "m.vtu", expected)
    rc, out, err = run(["quality", tmp_path / "m.vtu"], capsys)
    assert rc == 0 and out.startswith(f"{expected.num_polygons} polygons\n")


def test_help_lists_the_formats(capsys):
    for command in ("mesh", "quality", "plot"):
        rc, out, err = run([command, "--help"], capsys)
        text = " ".join(out.split())
        assert rc == 0 and all(ext in text for ext in (".npy", ".npz", ".csv", ".node", ".off", ".msh", ".vtu", ".poly"))


# -- errors: the exact command and its one line ------------------------------------------------


def _error_cases(d):
    """`{what: (argv, expected stderr line)}` for files made in folder `d`."""
    open(d / "empty.npy", "wb").close()
    np.savez(d / "z.npz", a=np.zeros((3, 2)))
    os.replace(d / "z.npz", d / "zip.npy")
    with open(d / "huge.npy", "wb") as f:
        np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False, "shape": (10**11, 2)})
    (d / "garbage.vtu").write_text("<?xml version='1.0'?><VTKFile type='UnstructuredGrid'><Piece")
    (d / "garbage.vtk").write_text("not a vtk file\n")
    (d / "nan.txt").write_text("0 0\n1 0\n# a comment\n\n0.5 nan\n0 1\n")
    (d / "nan.node").write_text("4 2 0 0\n1 0 0\n2 1 0\n3 NaN 1\n4 0 1\n")
    (d / "holes.foo").write_text("0 0\n")
    (d / "word.txt").write_text("0 0\n1 0\n# a comment\n\n0 abc\n")
    (d / "word.csv").write_text("x,y\n0,0\n1,0\n0,1e\n")
    (d / "word.node").write_text("3 2 0 0\n1 0 0\n2 1 0\n3 0 zz\n")
    (d / "word.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 y\n")
    (d / "z.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0.5\n0 1 0\n3 0 1 2\n")
    (d / "word.poly").write_text("4 2 0 0\n1 0 0\n2 1 0\n3 1 q\n4 0 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n")
    (d / "frac.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n")
    (d / "count.off").write_text("# a square\nOFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n")
    (d / "range.node").write_text("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n")
    (d / "range.ele").write_text("2 3 0\n1 1 2 3\n# the second\n2 1 3 9\n")
    (d / "short.node").write_text("# points\n4 2 0 0\n1 0 0\n2 1 0\n3 0 1\n")
    (d / "long.node").write_text("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n\n4 1 1\n")
    (d / "folder.npy").mkdir()
    m = lepp.mesh(np.random.default_rng(0).random((40, 2)))
    lepp.write_off(d / "poly.off", m)
    sizes = np.diff(m.offsets)
    k = int(np.flatnonzero(sizes != 3)[0])
    lepp.write_mesh(d / "poly.vtu", m)
    return {
        "zero-byte .npy": (["mesh", "empty.npy"], "empty.npy: empty file, not a NumPy .npy array"),
        ".npz named .npy": (["mesh", "zip.npy"], "zip.npy: a .npz (zip) archive, not a .npy array; name it .npz"),
        "1e11 points announced": (["mesh", "huge.npy"], "huge.npy: the header announces 100000000000 points of "
                                  "float64 (1600000000000 bytes), but the file holds 0 bytes of data (truncated?)"),
        "garbage .vtu": (["mesh", "garbage.vtu"], "garbage.vtu: not a readable .vtu file (meshio as vtu: invalid content)"),
        "garbage .vtk": (["mesh", "garbage.vtk"], "garbage.vtk: not a readable .vtk file (meshio as vtk: Illegal VTK header)"),
        "NaN in text": (["mesh", "nan.txt"], "nan.txt: line 5: non-finite coordinate (NaN or inf)"),
        "NaN in .node": (["mesh", "nan.node"], "nan.node: line 4: vertex 3 has a non-finite coordinate (NaN or inf)"),
        "word in text": (["mesh", "word.txt"], "word.txt: line 5: not a number: 'abc'"),
        "word in .csv": (["mesh", "word.csv"], "word.csv: line 4: not a number: '1e'"),
        "word in .node": (["mesh", "word.node"], "word.node: line 4: not a number: 'zz'"),
        "word in .off faces": (["mesh", "word.off"], "word.off: line 6: not a number: 'y'"),
        "z in .off": (["mesh", "z.off"], "z.off: line 4: z = 0.5; lepp reads planar meshes only "
                      "(read_off(path, dim=3) keeps z)"),
        "word in .poly": (["mesh", "word.poly"], "word.poly: line 4: not a number: 'q'"),
        "fraction in .off faces": (["mesh", "frac.off"], "frac.off: line 6: polygon lines must be integers, got '1.5'"),
        ".off counts": (["mesh", "count.off"], "count.off: line 3: header announces 4 vertices and 2 polygons, "
                        "but 5 non-empty lines follow"),
        ".ele index out of range": (["mesh", "range.ele"], "range.ele: line 4: vertex index 9 out of range 1..3"),
        ".node rows missing": (["mesh", "short.node"], "short.node: line 2: header announces 4 vertices of 3 numbers "
                               "each, but the file holds only 9 numbers after the header"),
        ".node rows extra": (["mesh", "long.node"], "long.node: line 6: 3 unexpected trailing numbers after "
                             "3 vertices"),
        "missing .poly": (["mesh", "missing.poly"], "missing.poly: No such file or directory"),
        "missing file": (["mesh", "missing.npy"], "missing.npy: No such file or directory"),
        "folder": (["mesh", "folder.npy"], "folder.npy: Is a directory"),
        "polygon .off to mesh": (["mesh", "poly.off"], f"poly.off: holds a polygon mesh (face {k + 1} of {len(sizes)} "
                                 f"has {sizes[k]} vertices), not a point set, a triangulation or a domain"),
        "polygon .vtu to mesh": (["mesh", "poly.vtu"], "poly.vtu: holds a polygon mesh (polygon cells), not a point "
                                 "set, a triangulation or a domain"),
        "garbage .vtu to quality": (["quality", "garbage.vtu"], "garbage.vtu: not a readable .vtu file (meshio as vtu: "
                                    "invalid content)"),
        "missing to plot": (["plot", "missing.off", "-o", "x.png"], "missing.off: No such file or directory"),
    }


def test_input_errors_are_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cases = _error_cases(tmp_path)
    before = sorted(os.listdir(tmp_path))
    for what, (argv, line) in cases.items():
        if argv[0] == "mesh":
            argv = argv + ["-o", "out.off"]
        rc, out, err = run(argv, capsys)
        assert (rc, out, err) == (2, "", f"lepp: error: {line}\n"), what
        assert sorted(os.listdir(tmp_path)) == before, what


def test_unknown_extension_lists_what_lepp_reads(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "holes.foo").write_text("0 0\n")
    rc, out, err = run(["mesh", "holes.foo", "-o", "out.off"], capsys)
    assert rc == 2 and err.count("\n") == 1
    assert err.startswith("lepp: error: holes.foo: unknown extension '.foo'; lepp reads points (.npy, .npz, .csv, "
                          ".txt, .xyz, .node, meshio files); triangulations (.node with its .ele, .ele, .neigh, .off, "
                          "meshio files); domains (.poly, meshio files); meshio files: ")
    assert re.search(r" \.msh .* \.vtk \.vtu ", err)


# -- the fuzz -------------------------------------------------------------------------------------


def _seed_files() -> dict:
    """`{kind: {name: bytes}}`: small valid files of every format the fuzz edits (the first name is the input)."""
    pts, tris, group = two_groups(24, seed=3)
    files = {}
    off = "OFF\n%d %d 0\n" % (len(pts), len(tris)) + "".join(f"{x:.6g} {y:.6g} 0\n" for x, y in pts.tolist()) + "".join(
        f"3 {a} {b} {c}\n" for a, b, c in tris.tolist())
    files["off"] = {"t.off": off.encode()}
    node = f"{len(pts)} 2 0 0\n" + "".join(f"{i + 1} {x:.6g} {y:.6g}\n" for i, (x, y) in enumerate(pts.tolist()))
    ele = f"{len(tris)} 3 0\n" + "".join(f"{i + 1} {a + 1} {b + 1} {c + 1}\n" for i, (a, b, c) in enumerate(tris.tolist()))
    files["node"] = {"t.node": node.encode(), "t.ele": ele.encode()}
    files["csv"] = {"p.csv": ("x,y\n" + "".join(f"{x:.6g},{y:.6g}\n" for x, y in pts.tolist())).encode()}
    files["poly"] = {"d.poly": b"8 2 0 1\n1 0 0 1\n2 1 0 1\n3 1 1 1\n4 0 1 1\n5 0.4 0.4 2\n6 0.6 0.4 2\n"
                              b"7 0.6 0.6 2\n8 0.4 0.6 2\n8 1\n1 1 2 1\n2 2 3 1\n3 3 4 1\n4 4 1 1\n5 5 6 2\n"
                              b"6 6 7 2\n7 7 8 2\n8 8 5 2\n1\n1 0.5 0.5\n1\n1 0.2 0.2 3 0.05\n"}
    with tempfile.TemporaryDirectory() as d:
        np.save(os.path.join(d, "p.npy"), pts)
        np.savez(os.path.join(d, "p.npz"), pts)
        meshio.write_points_cells(os.path.join(d, "t.vtu"), np.column_stack([pts, np.zeros(len(pts))]),
                                  [("triangle", tris)], binary=False)
        write_gmsh(os.path.join(d, "g.msh"), pts, tris, group, "gmsh22")
        for kind, name in (("npy", "p.npy"), ("npz", "p.npz"), ("vtu", "t.vtu"), ("msh", "g.msh")):
            with open(os.path.join(d, name), "rb") as f:
                files[kind] = {name: f.read()}
    return files


SEEDS = _seed_files()
TOKENS = [b"0", b"1", b"-1", b"3", b"2.5", b"1e300", b"-1e-300", b"nan", b"inf", b"99999999999", b"x", b"", b"#",
          b"\n", b"\x00", b"\xff", b"PK\x03\x04", b"<", b"$EndNodes"]


@st.composite
def damaged(draw):
    """`(kind, {name: bytes})`: a seed file set with one file damaged by random bytes, a truncation or token edits."""
    kind = draw(st.sampled_from(sorted(SEEDS)))
    files = dict(SEEDS[kind])
    name = draw(st.sampled_from(sorted(files)))
    data = files[name]
    how = draw(st.sampled_from(["bytes", "truncate", "tokens", "tokens"]))
    if how == "bytes":
        data = draw(st.binary(max_size=300))
    elif how == "truncate":
        data = data[: draw(st.integers(0, len(data)))]
    else:
        parts = re.split(rb"(\s+)", data)
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.integers(0, len(parts) - 1))
            parts[i] = draw(st.sampled_from(TOKENS + [parts[draw(st.integers(0, len(parts) - 1))]]))
        data = b"".join(parts)
    files[name] = data
    return kind, files


def _digest(folder) -> dict:
    return {n: hashlib.sha256(open(os.path.join(folder, n), "rb").read()).hexdigest() for n in os.listdir(folder)}


FUZZ_EXAMPLES = int(os.environ.get("LEPP_FUZZ_EXAMPLES", "1500"))  # ~10 s; more for a long local run


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=damaged())
def test_fuzz_the_readers(capsys, monkeypatch, case):
    monkeypatch.setenv("LEPP_NO_COMPILE_CACHE", "1")
    kind, files = case
    with tempfile.TemporaryDirectory() as d:
        for name, data in files.items():
            with open(os.path.join(d, name), "wb") as f:
                f.write(data)
        before = _digest(d)
        target = os.path.join(d, next(iter(files)))
        out_path = os.path.join(d, "out.off")
        rc = main(["mesh", target, "-o", out_path, "-q"])
        out, err = capsys.readouterr()
        event(f"{kind}: exit {rc}")
        assert rc in (0, 2), (rc, err)
        assert "Traceback" not in err and out == ""
        if rc == 2:
            assert err.count("\n") == 1 and err.startswith("lepp: error: ") and err.endswith("\n"), err
            assert _digest(d) == before  # input unchanged, nothing left behind
        else:
            assert err == ""
            pts, offsets, vertices = lepp.read_off(out_path)  # a valid mesh
            assert offsets[-1] == vertices.size and (np.diff(offsets) >= 3).all() and vertices.max() < len(pts)
            after = _digest(d)
            after.pop("out.off")
            assert after == before
