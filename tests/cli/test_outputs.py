"""Outputs of `lepp mesh`, `quality`, `plot` and `stats`: checked before any work, never an input, and the
exit status and one line of every error (issue 12).

Each error case gives the exact command (run in the test's folder, as a
user types it) and the exact line it must print; reading is replaced by a
function that fails the test, so every check is shown to come before any
work. Commands run in this process (`lepp.cli.main`), except one check of
the real program's exit status.
"""

import contextlib
import hashlib
import io
import os
import re
import subprocess
import sys
import warnings

import meshio
import numpy as np
import pytest

import lepp
import lepp.cli._cmd_plot
import lepp.cli._cmd_quality
import lepp.cli._cmd_stats
from lepp.cli import _main as _cli  # internals: load_input, replaced to show the checks come first
from lepp.cli import main
from lepp.io import _pslg  # internals: _triangle_number, the --max-area text Triangle reads

N = 200  # one size for every mesh: the kernels compile once
NEVER = "lepp never overwrites its input"


@pytest.fixture(scope="module")
def points():
    return np.random.default_rng(0).random((N, 2))


@pytest.fixture(scope="module")
def small_mesh(points):
    return lepp.mesh(points)


def run(argv, capsys):
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as e:  # argparse
        rc = e.code
    out, err = capsys.readouterr()
    return rc, out, err


def snapshot(folder):
    """Every name under `folder` with a hash of its content (links as their target)."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = os.path.join(root, name)
            if os.path.islink(p):
                out[p] = "-> " + os.readlink(p)
            elif os.path.isfile(p):
                with open(p, "rb") as f:
                    out[p] = hashlib.sha256(f.read()).hexdigest()
            else:
                out[p] = "dir" if os.path.isdir(p) else "other"
    return out


@pytest.fixture
def folder(tmp_path, monkeypatch, small_mesh, points):
    """A folder with inputs of each kind, links, a folder and a FIFO named like outputs."""
    monkeypatch.chdir(tmp_path)
    lepp.write_off("p.off", small_mesh)
    lepp.write_off("m.off", small_mesh)
    np.savetxt("pts.txt", points)
    (tmp_path / "t.node").write_text("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n")
    (tmp_path / "t.ele").write_text("1 3 0\n1 1 2 3\n")
    os.symlink("p.off", "link.off")
    os.link("p.off", "hard.off")
    os.mkdir("d.off")
    os.mkdir("sub")
    os.mkfifo("pipe.off")
    return tmp_path


def _never_read(*args, **kwargs):
    raise AssertionError("an input was read before the outputs were checked")


MESH_ERRORS = [
    (["p.off", "-o", "p.off"], f"-o p.off: is the input p.off; {NEVER}"),
    (["pts.txt", "-o", "m.vtu", "--stats", "pts.txt"], f"--stats pts.txt: is the input pts.txt; {NEVER}"),
    (["pts.txt", "-o", "X.off", "--stats", "X.off"], "--stats X.off: same file as -o X.off"),
    (["pts.txt", "-o", "sub/../X.off", "--stats", "X.off"], "--stats X.off: same file as -o sub/../X.off"),
    (["p.off", "-o", "link.off"], f"-o link.off: is the input p.off; {NEVER}"),
    (["p.off", "-o", "hard.off"], f"-o hard.off: is the input p.off; {NEVER}"),
    (["t.node", "-o", "m.vtu", "--stats", "t.ele"], f"--stats t.ele: is the input t.ele; {NEVER}"),
    (["t.ele", "-o", "m.vtu", "--stats", "t.node"], f"--stats t.node: is the input t.node; {NEVER}"),
    (["pts.txt", "-o", "o.msh"], "-o o.msh: gmsh .msh files cannot hold polygons; use .vtu, or --cells triangle "
                                 "to write the triangles, each with its polygon's data"),
    (["pts.txt", "-o", "o.stl"], "-o o.stl: STL files cannot hold polygons; use .vtu, or --cells triangle to "
                                 "write the triangles, each with its polygon's data"),
    (["pts.txt", "-o", "o.xyz"], "-o o.xyz: lepp does not write '.xyz' meshes; use .vtu (ParaView), or .off .vtk "
                                 ".ply .obj; with --cells triangle also .msh .stl .mesh .inp .avs .mdpa .bdf .fem "
                                 ".nas .vol .post .dato .dat .tec .wkt"),
    (["pts.txt", "-o", "o.meshb"], "-o o.meshb: lepp does not write '.meshb' meshes; use .vtu (ParaView), or .off "
                                   ".vtk .ply .obj; with --cells triangle also .msh .stl .mesh .inp .avs .mdpa .bdf "
                                   ".fem .nas .vol .post .dato .dat .tec .wkt"),
    (["pts.txt", "-o", "out", "--cells", "triangle"],
     "-o out: lepp does not write meshes to a file without an extension; use .vtu (ParaView), or .off .vtk .ply "
     ".obj .msh .stl .mesh .inp .avs .mdpa .bdf .fem .nas .vol .post .dato .dat .tec .wkt"),
    (["pts.txt", "-o", "nowhere/x.off"], "-o nowhere/x.off: folder {folder}/nowhere does not exist"),
    (["--random", "10", "-o", "x.off", "--stats", "nowhere/s.json"],
     "--stats nowhere/s.json: folder {folder}/nowhere does not exist"),
    (["pts.txt", "-o", "d.off"], "-o d.off: is a folder"),
    (["pts.txt", "-o", "pipe.off"], "-o pipe.off: not a regular file (lepp replaces its outputs, it does not write "
                                    "into devices or pipes)"),
]


@pytest.mark.parametrize("args, line", MESH_ERRORS, ids=[" ".join(a) for a, _ in MESH_ERRORS])
def test_mesh_outputs_checked_before_any_work(folder, capsys, monkeypatch, args, line):
    monkeypatch.setattr(_cli, "load_input", _never_read)
    before = snapshot(folder)
    rc, out, err = run(["mesh", *args], capsys)
    assert (rc, out, err) == (2, "", f"lepp: error: {line.format(folder=folder)}\n")
    assert snapshot(folder) == before  # inputs unchanged, nothing written, no temporary file


OTHER_ERRORS = [
    (["quality", "m.off", "--json", "m.off"], f"--json m.off: is the input m.off; {NEVER}"),
    (["quality", "m.off", "--json", "q.png", "--plot", "q.png"], "--plot q.png: same file as --json q.png"),
    (["quality", "m.off", "--plot", "q.xyz"], "--plot q.xyz: unknown image format '.xyz'; use .png (or .eps "),
    (["plot", "m.off", "-o", "m.off"], "-o m.off: unknown image format '.off'; use .png (or .eps "),
    (["plot", "m.off", "-o", "mesh"], "-o mesh: no extension; use .png (or .eps "),
    (["plot", "p.off", "-o", "nowhere/p.png"], "-o nowhere/p.png: folder {folder}/nowhere does not exist"),
    (["stats", "--sizes", "1e2", "--csv", "t.csv", "--json", "t.csv"], "--json t.csv: same file as --csv t.csv"),
    (["stats", "--sizes", "1e2", "--markdown", "d.off"], "--markdown d.off: is a folder"),
]


@pytest.mark.parametrize("args, line", OTHER_ERRORS, ids=[" ".join(a) for a, _ in OTHER_ERRORS])
def test_quality_plot_stats_outputs_checked_first(folder, capsys, monkeypatch, args, line):
    monkeypatch.setattr(lepp.cli._cmd_quality, "load_mesh_input", _never_read)
    monkeypatch.setattr(lepp.cli._cmd_plot, "load_mesh_input", _never_read)
    monkeypatch.setattr(lepp.studies, "table_from_args", _never_read)  # (imported by `lepp stats` when it runs)
    before = snapshot(folder)
    rc, out, err = run(args, capsys)
    line = f"lepp: error: {line.format(folder=folder)}"
    assert rc == 2 and out == "" and err.count("\n") == 1 and err.endswith("\n")
    if line.endswith("(or .eps "):  # the rest lists the formats of the installed matplotlib
        assert err.startswith(line) and ".svg" in err and err.endswith(")\n")
    else:
        assert err == line + "\n"
    assert snapshot(folder) == before


def test_not_writable_folder(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root writes anywhere")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    rc, out, err = run(["mesh", "--random", "10", "-o", locked / "m.off"], capsys)
    assert (rc, err) == (2, f"lepp: error: -o {locked / 'm.off'}: folder {locked} is not writable\n")


def test_check_outputs_in_python(tmp_path, small_mesh):
    with pytest.raises(ValueError, match=r"^formats must be one of \('mesh', 'image', 'text'\), got \['csv'\]$"):
        lepp.io.check_outputs({"x": tmp_path / "a.csv"}, formats={"x": "csv"})
    with pytest.raises(ValueError, match=r"^out .*m.stl: STL files cannot hold polygons; use .vtu, or --cells triangle to"):
        lepp.io.check_outputs({"out": tmp_path / "m.stl"}, formats={"out": "mesh"})
    lepp.io.check_outputs({"out": tmp_path / "m.stl", "stats": None}, formats={"out": "mesh"}, cells="triangle")
    with pytest.raises(ValueError, match=r"m.stl: STL files cannot hold polygons; use .vtu, or cells='triangle' to"):
        lepp.write_mesh(tmp_path / "m.stl", small_mesh)  # an empty 15-byte file before
    assert os.listdir(tmp_path) == []


# -- what is written -----------------------------------------------------------------------------


def test_writing_through_a_link_replaces_its_target(tmp_path, capsys, points):
    (tmp_path / "real").mkdir()
    (tmp_path / "real" / "mesh.off").write_text("old")
    (tmp_path / "link.off").symlink_to(tmp_path / "real" / "mesh.off")
    rc, out, err = run(["mesh", "--random", N, "-o", tmp_path / "link.off", "-q"], capsys)
    assert (rc, out, err) == (0, "", "")
    assert os.readlink(tmp_path / "link.off") == str(tmp_path / "real" / "mesh.off")
    assert np.array_equal(lepp.read_off(tmp_path / "real" / "mesh.off")[0], points)
    assert sorted(os.listdir(tmp_path)) == ["link.off", "real"] and os.listdir(tmp_path / "real") == ["mesh.off"]


def _cells(path):
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():  # meshio's own chatter
        warnings.simplefilter("ignore")
        m = meshio.read(path)
    counts = {}
    for c in m.cells:
        counts[c.type] = counts.get(c.type, 0) + len(c.data)
    return counts, m


@pytest.mark.parametrize("ext", [".msh", ".stl", ".off", ".vtu"])
def test_cells_triangle(tmp_path, capsys, small_mesh, ext):
    rc, out, err = run(["mesh", "--random", N, "-o", tmp_path / f"t{ext}", "--cells", "triangle", "-q"], capsys)
    assert (rc, out, err) == (0, "", "")
    tri = small_mesh.triangulation
    valid = np.asarray(tri.valid)
    counts, m = _cells(tmp_path / f"t{ext}")
    assert counts == {"triangle": int(valid.sum())}
    if ext in (".msh", ".vtu"):  # formats with cell data: each triangle carries its polygon
        np.testing.assert_array_equal(np.concatenate(m.cell_data["polygon"]),
                                      np.asarray(small_mesh.polygon_of_triangle)[valid])
    assert os.listdir(tmp_path) == [f"t{ext}"]


def test_every_mesh_output_format_holds_what_it_promises(tmp_path, capsys, small_mesh):
    """The table of `lepp.io.mesh_format` against meshio: each polygon format reads back every polygon,
    each triangle format every triangle (a format that refuses or drops cells fails here)."""
    m = small_mesh
    T = int(np.asarray(m.triangulation.valid).sum())
    for ext in lepp.io.MESH_OUTPUTS["polygon"]:
        lepp.write_mesh(tmp_path / f"p{ext}", m)
        assert capsys.readouterr() == ("", ""), ext  # meshio's writers' notes are dropped
        if ext == ".off":
            _, offsets, vertices = lepp.read_off(tmp_path / "p.off")
            assert np.array_equal(offsets, m.offsets) and np.array_equal(vertices, m.vertices)
            continue
        counts, _ = _cells(tmp_path / f"p{ext}")
        assert set(counts) <= {"polygon", "triangle", "quad"} and sum(counts.values()) == m.num_polygons, ext
    for ext in lepp.io.MESH_OUTPUTS["triangle"]:
        lepp.write_mesh(tmp_path / f"t{ext}", m, cells="triangle")
        assert capsys.readouterr() == ("", ""), ext
        assert _cells(tmp_path / f"t{ext}")[0] == {"triangle": T}, ext
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".")]


def test_image_format_follows_the_extension(folder, capsys):
    rc, out, err = run(["quality", "m.off", "--plot", "q.svg", "--json", "q.json", "-q"], capsys)
    assert (rc, out, err) == (0, "", "")
    assert (folder / "q.svg").read_bytes().startswith(b"<?xml")  # a PNG named q.svg before
    rc, out, err = run(["plot", "m.off", "-o", "m.pdf", "-q"], capsys)
    assert (rc, out, err) == (0, "", "")
    assert (folder / "m.pdf").read_bytes().startswith(b"%PDF")


# -- exit status and one line for every error --------------------------------------------------------

REPORT = "(a bug in lepp: please report it with the command that gave it"


def test_internal_error_exits_1_with_one_line(tmp_path, capsys, monkeypatch):
    def bug(*args, **kwargs):
        raise TypeError("unsupported operand type(s) for +: 'int' and 'str'")

    monkeypatch.setattr(lepp.polygons, "mesh", bug)
    argv = ["mesh", "--random", N, "-o", tmp_path / "m.off", "--stats", tmp_path / "s.json"]
    rc, out, err = run(argv, capsys)
    line = f"lepp: internal error: TypeError: unsupported operand type(s) for +: 'int' and 'str' {REPORT}"
    assert (rc, out, err) == (1, "", f"{line}; -v shows the traceback)\n")
    rc, out, err = run(argv + ["-v"], capsys)
    assert rc == 1 and out == "" and "Traceback (most recent call last)" in err
    assert err.endswith(f"\n{line})\n") and os.listdir(tmp_path) == []


def test_dependency_exit_is_an_internal_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(lepp.polygons, "mesh", lambda *a, **k: sys.exit(1))
    rc, out, err = run(["mesh", "--random", N, "-o", tmp_path / "m.off"], capsys)
    assert (rc, err) == (1, f"lepp: internal error: a dependency called sys.exit(1) {REPORT}; -v shows the "
                            "traceback)\n")


def test_memory_error_exits_2(tmp_path, capsys, monkeypatch):
    def huge(*args, **kwargs):
        raise MemoryError("Unable to allocate 1.46 TiB for an array with shape (100000000000, 2) and data type "
                          "float64")

    monkeypatch.setattr(lepp.polygons, "mesh", huge)
    rc, out, err = run(["mesh", "--random", N, "-o", tmp_path / "m.off"], capsys)
    assert (rc, err) == (2, f"lepp: error: --random {N}: not enough memory (Unable to allocate 1.46 TiB for an "
                            "array with shape (100000000000, 2) and data type float64)\n")
    assert os.listdir(tmp_path) == []


def test_impossible_random_sizes_are_refused_by_the_option(tmp_path, capsys):
    rc, out, err = run(["mesh", "--random", "1e11", "-o", tmp_path / "m.off"], capsys)
    assert rc == 2 and out == ""
    assert re.fullmatch(r"lepp mesh: error: argument --random: 1e11 points need more than 20 TB of memory; this "
                        r"machine has [0-9.]+ [kMGT]B \(at most about [0-9.e+]+ points\) \(see lepp mesh --help\)\n",
                        err), err


def test_seed_names_the_option(tmp_path, capsys):
    rc, out, err = run(["mesh", "--random", "10", "--seed", "-1", "-o", tmp_path / "m.off"], capsys)
    assert (rc, err) == (2, "lepp mesh: error: argument --seed: must be a non-negative integer, got -1 "
                            "(see lepp mesh --help)\n")


def test_qhull_errors_are_one_line(folder, capsys, monkeypatch):
    from scipy.spatial import QhullError

    text = ("QH6154 Qhull precision error: Initial simplex is flat (facet 1 is coplanar with the interior point)\n\n"
            + "".join(f"While executing: | qhull d Qt Qbb Qz Q12 (line {i})\n" for i in range(40)))

    def flat(*args, **kwargs):
        raise QhullError(text)

    monkeypatch.setattr("scipy.spatial.Delaunay", flat)
    rc, out, err = run(["mesh", "pts.txt", "--triangulator", "scipy", "-o", "q.off"], capsys)
    assert (rc, err) == (2, "lepp: error: pts.txt: Qhull cannot triangulate the points: QH6154 Qhull precision "
                            "error: Initial simplex is flat (facet 1 is coplanar with the interior point)\n")
    assert not os.path.exists("q.off")


def test_scipy_at_1e300_meshes_or_says_why_in_one_line(tmp_path, capsys):
    np.savetxt(tmp_path / "big.txt", np.random.default_rng(5).random((50, 2)) * 1e300)
    rc, out, err = run(["mesh", tmp_path / "big.txt", "--triangulator", "scipy", "-o", tmp_path / "b.off", "-q"],
                       capsys)
    assert (rc, err) == (0, "") or (rc == 2 and err.startswith("lepp: error: ") and err.count("\n") == 1), err


def test_vertex_triangle_added_is_named_as_such(tmp_path, capsys):
    # a bow tie: segments 1-2 and 3-4 cross at (0.5, 0.5), where Triangle adds vertex 4 (0-based)
    (tmp_path / "bow.poly").write_text("4 2 0 0\n1 0 0\n2 1 1\n3 1 0\n4 0 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n")
    rc, out, err = run(["mesh", tmp_path / "bow.poly", "-o", tmp_path / "bow.off"], capsys)
    assert (rc, err) == (2, f"lepp: error: {tmp_path / 'bow.poly'}: vertex 4 (0-based), which Triangle added at "
                            "(0.5, 0.5) where segments cross (the PSLG has 4 vertices), joins 2 separate fans of "
                            "triangles (non-manifold vertex): the domain is pinched at that crossing; its parts "
                            "must meet along edges, not at one point\n")


def test_max_area_reaches_triangle_in_fixed_point():
    for area in [10.0**k for k in range(-12, 7)] + [1.5e-12, 3.3333333333333335e-07, 123456.789]:
        text = _pslg._triangle_number(area)
        assert re.fullmatch(r"[0-9]+(\.[0-9]+)?", text) and float(text) == area, (area, text)
    square = {"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]], "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}
    d = lepp.triangulate_pslg(square, max_area=5e-5)
    number = re.search(r"a([0-9.]+)", d.switches).group(1)
    ratio = float(number) / 5e-5  # the area on Triangle's scaled coordinates: 5e-5 times a power of 4
    assert np.log2(ratio) % 2 == 0
    a, b, c = np.asarray(d.triangulation.points)[np.asarray(d.triangulation.triangles)].transpose(1, 0, 2)
    areas = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) / 2
    assert d.triangulation.num_triangles >= 1 / 5e-5 and areas.max() <= 5e-5 * (1 + 1e-9)


def test_closed_stdout_stops_quietly_with_the_outputs_written(tmp_path):
    """`lepp mesh --random 50 -o m.off | true`: said 'lepp: error: [Errno 32] Broken pipe', exit 2; now no line,
    exit 141 (128 + SIGPIPE, what a shell reports), and the mesh is written (outputs are committed before the summary)."""
    p = subprocess.Popen([sys.executable, "-m", "lepp", "mesh", "--random", "50", "-o", tmp_path / "m.off"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "LEPP_NO_COMPILE_CACHE": "1"})
    p.stdout.close()  # the reader is gone before lepp prints its summary
    err = p.stderr.read()
    assert (p.wait(), err) == (141, b"")
    assert lepp.read_off(tmp_path / "m.off")[1].size == lepp.mesh(np.random.default_rng(0).random((50, 2))).num_polygons + 1
    assert os.listdir(tmp_path) == ["m.off"]


def test_program_exit_status_of_an_internal_error(tmp_path):
    """The real program (main() without argv ends the process with os._exit): status 1, one line."""
    code = ("import sys, lepp.polygons\n"
            "def bug(*a, **k):\n    raise ZeroDivisionError('division by zero')\n"
            "lepp.polygons.mesh = bug\n"
            "from lepp.cli import main\n"
            f"sys.argv = ['lepp', 'mesh', '--random', '50', '-o', {str(tmp_path / 'm.off')!r}]\n"
            "main()\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={**os.environ, "LEPP_NO_COMPILE_CACHE": "1"})
    assert (r.returncode, r.stdout) == (1, "")
    assert r.stderr == f"lepp: internal error: ZeroDivisionError: division by zero {REPORT}; -v shows the traceback)\n"
    assert os.listdir(tmp_path) == []
