"""The `lepp` command: `lepp mesh` inputs, outputs, error paths, progress and the subcommand registry.

Most tests call `lepp.cli.main` in this process (no JAX start-up per test);
a few run the real command in a subprocess.
"""

import argparse
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lepp
from lepp.cli import _main as _cli  # internals: UI, the command registry (command, COMMANDS), CLIError
from lepp.cli import main
from triangulations import delaunay, random_flips

N = 200  # one size for every mesh: the kernels compile once


@pytest.fixture(scope="module")
def points():
    return np.random.default_rng(3).random((N, 2))


def run(argv, capsys):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def same_polygons(path, m):
    pts, offsets, vertices = lepp.read_off(path)
    return (np.array_equal(pts.view(np.int64), np.asarray(m.points, np.float64).view(np.int64))
            and np.array_equal(offsets, m.offsets) and np.array_equal(vertices, m.vertices))


def write_node(path, pts, first=1):
    path.write_text(f"{len(pts)} 2 0 0\n" + "".join(
        f"{i + first} {x!r} {y!r}\n" for i, (x, y) in enumerate(pts.tolist())))


def write_ele(path, tris, first=1):
    path.write_text(f"{len(tris)} 3 0\n" + "".join(
        f"{i + first} {a + first} {b + first} {c + first}\n" for i, (a, b, c) in enumerate(tris.tolist())))


# -- inputs and outputs ----------------------------------------------------------


def test_random(tmp_path, capsys):
    rc, out, err = run(["mesh", "--random", N, "--seed", 5, "-o", tmp_path / "r.off",
                        "--stats", tmp_path / "r.json"], capsys)
    assert rc == 0 and err == ""
    pts = np.random.default_rng(5).random((N, 2))
    m = lepp.mesh(pts)
    assert same_polygons(tmp_path / "r.off", m)
    stats = json.loads((tmp_path / "r.json").read_text())
    for key, value in m.counts().items():
        assert stats[key] == value
    assert {"read", "mesh", "write_off", "total"} <= set(stats["seconds"]) and set(m.timings) <= set(stats["seconds"])
    assert stats["random"] == N and stats["seed"] == 5
    assert out.count("\n") == 1 and f"{m.num_polygons} polygons" in out
    assert sorted(os.listdir(tmp_path)) == ["r.json", "r.off"]


def test_npy_text_and_node_inputs_agree(tmp_path, capsys, points):
    np.save(tmp_path / "p.npy", points)
    (tmp_path / "p.txt").write_text("# x y\n" + "".join("%r %r\n" % (x, y) for x, y in points.tolist()))
    write_node(tmp_path / "p.node", points)  # no .ele beside it: triangulated
    outputs = []
    for name in ("p.npy", "p.txt", "p.node"):
        rc, out, err = run(["mesh", tmp_path / name, "-o", tmp_path / f"{name}.off", "-q"], capsys)
        assert rc == 0 and out == "" and err == ""
        outputs.append((tmp_path / f"{name}.off").read_bytes())
    assert outputs[0] == outputs[1] == outputs[2]
    assert same_polygons(tmp_path / "p.npy.off", lepp.mesh(points))


def test_node_with_ele_is_the_triangulation(tmp_path, capsys, points):
    pts, tris = delaunay(points)
    flipped = random_flips(pts, tris, np.random.default_rng(0), 40)
    write_node(tmp_path / "t.node", pts)
    write_ele(tmp_path / "t.ele", flipped)
    rc, out, err = run(["mesh", tmp_path / "t.node", "-o", tmp_path / "t.off", "--stats", tmp_path / "t.json"],
                       capsys)
    assert rc == 0
    expected = lepp.mesh(lepp.Triangulation.from_arrays(pts, flipped))
    assert same_polygons(tmp_path / "t.off", expected)
    assert not same_polygons(tmp_path / "t.off", lepp.mesh(points))  # not re-triangulated
    assert json.loads((tmp_path / "t.json").read_text())["triangulation"] == "t.ele"


@pytest.mark.parametrize("repair", ["middle", "none"])
def test_repair_and_triangulator(tmp_path, capsys, points, repair):
    np.save(tmp_path / "p.npy", points)
    rc, _, _ = run(["mesh", tmp_path / "p.npy", "-o", tmp_path / "m.off", "--stats", tmp_path / "m.json",
                    "--repair", repair, "--triangulator", "scipy"], capsys)
    assert rc == 0
    assert same_polygons(tmp_path / "m.off", lepp.mesh(points, repair=repair, triangulator="scipy"))
    assert json.loads((tmp_path / "m.json").read_text())["repair"] == repair


def test_verbose_phase_log(tmp_path, capsys):
    rc, out, err = run(["mesh", "--random", N, "-o", tmp_path / "v.off", "-v"], capsys)
    assert rc == 0
    for phase in ("triangulating", "meshing (labels_regions)", "meshing (repair)", "meshing (boundary)", "writing v.off"):
        assert f"lepp: {phase}... " in err, phase
    assert " s\n" in err


# -- errors: one line, exit status 2, no output ----------------------------------------


def _error_inputs(tmp_path, points):
    np.save(tmp_path / "bad_shape.npy", np.zeros((5, 3)))
    (tmp_path / "malformed.txt").write_text("0 0\n1 1\n0.5 zz\n")
    (tmp_path / "columns.txt").write_text("0 0\n1 1 1\n0 1\n")
    (tmp_path / "dups.txt").write_text("0 0\n1 0\n0 1\n1 0\n")
    (tmp_path / "line.txt").write_text("0 0\n1 1\n2 2\n3 3\n")
    (tmp_path / "two.txt").write_text("0 0\n1 1\n")
    (tmp_path / "nan.txt").write_text("0 0\n1 0\nnan 1\n0 1\n")
    write_node(tmp_path / "range.node", points[:4])
    write_ele(tmp_path / "range.ele", np.array([[0, 1, 2], [1, 2, 7]]))
    (tmp_path / "cut.node").write_text("5 2 0 0\n1 0 0\n2 1 0\n")
    return {
        "missing npy": ["missing.npy"],
        "missing text": ["missing.txt"],
        "malformed number": ["malformed.txt"],
        "wrong columns": ["columns.txt"],
        "npy shape": ["bad_shape.npy"],
        "duplicate points": ["dups.txt"],
        "collinear": ["line.txt"],
        "too few points": ["two.txt"],
        "not finite": ["nan.txt"],
        "ele out of range": ["range.node"],
        "truncated node": ["cut.node"],
        "ele given": ["range.ele"],
        "INPUT and --random": ["dups.txt", "--random", "10"],
        "no input": [],
        "--random 2": ["--random", "2"],
        "--random x": ["--random", "x"],
        "--random 1e400": ["--random", "1e400"],
        "bad --repair": ["--random", "10", "--repair", "best"],
        "bad --triangulator": ["--random", "10", "--triangulator", "qhull"],
        "no output folder": ["--random", "10", "-o", "nowhere/x.off"],
        "no stats folder": ["--random", "10", "--stats", "nowhere/x.json"],
        "output is a folder": ["--random", "10", "-o", "."],
        "--random with --min-angle": ["--random", "10", "--min-angle", "30"],
        "points with --max-area": ["dups.txt", "--max-area", "0.1"],
    }


def test_error_paths(tmp_path, capsys, monkeypatch, points):
    monkeypatch.chdir(tmp_path)
    cases = _error_inputs(tmp_path, points)
    (tmp_path / "old.off").write_text("old")
    before = sorted(os.listdir(tmp_path))
    for what, args in cases.items():
        argv = ["mesh", *args]
        if "-o" not in args:
            argv += ["-o", "old.off"]
        if "--stats" not in args:
            argv += ["--stats", "new.json"]
        try:
            rc = main(argv)
        except SystemExit as e:  # argparse
            rc = e.code
        out, err = capsys.readouterr()
        assert rc == 2, what
        assert err.count("\n") == 1 and err.startswith("lepp") and ": error: " in err, (what, err)
        assert "Traceback" not in err and out == "", what
        assert sorted(os.listdir(tmp_path)) == before, what  # nothing written, no temporary file left
        assert (tmp_path / "old.off").read_text() == "old", what


def test_failure_after_staging_leaves_nothing(tmp_path, capsys, monkeypatch):
    def broken(stats):
        raise OSError(28, "No space left on device", str(tmp_path / "s.json"))

    monkeypatch.setattr(lepp.io, "stats_json", broken)
    rc, out, err = run(["mesh", "--random", N, "-o", tmp_path / "m.off", "--stats", tmp_path / "s.json"], capsys)
    assert rc == 2 and err == f"lepp: error: {tmp_path / 's.json'}: No space left on device\n"
    assert os.listdir(tmp_path) == []


# -- progress and the registry -------------------------------------------------------


class _Stream(io.StringIO):
    def __init__(self, tty):
        super().__init__()
        self.tty = tty

    def isatty(self):
        return self.tty


def test_progress_only_on_a_terminal():
    tty = _cli.UI(stream=_Stream(True), delay=0.0)
    with tty.phase("triangulating"):
        import time

        time.sleep(0.2)
    assert tty.stream.getvalue().startswith("lepp: triangulating... 0.")
    assert tty.stream.getvalue().endswith(" s\n") and tty.times["triangulating"] >= 0.2
    fast = _cli.UI(stream=_Stream(True), delay=5.0)
    with fast.phase("reading"):
        pass
    assert fast.stream.getvalue() == ""  # done before the delay: nothing shown
    pipe = _cli.UI(stream=_Stream(False), delay=0.0)
    with pipe.phase("meshing"):
        time.sleep(0.05)
    assert pipe.stream.getvalue() == ""
    verbose = _cli.UI(verbose=True, stream=_Stream(False))
    with verbose.phase("writing"):
        pass
    verbose.log("detail")
    assert verbose.stream.getvalue().startswith("lepp: writing... 0.") and "lepp: detail\n" in verbose.stream.getvalue()
    quiet = _cli.UI(verbose=True, quiet=True, stream=_Stream(True), delay=0.0)
    with quiet.phase("x"):
        time.sleep(0.05)
    quiet.log("y")
    assert quiet.stream.getvalue() == ""


def test_registry(capsys):
    seen = {}

    def arguments(p: argparse.ArgumentParser):
        p.add_argument("--fail", choices=("no", "cli", "os"), default="no")

    @_cli.command("selftest-dummy", help="dummy", arguments=arguments)
    def dummy(args, ui):
        seen["args"] = args
        if args.fail == "cli":
            raise _cli.CLIError("it went\nwrong")
        if args.fail == "os":
            raise FileNotFoundError(2, "No such file or directory", "x.dat")

    try:
        with pytest.raises(RuntimeError, match="twice"):
            _cli.command("selftest-dummy", help="again")(dummy)
        assert main(["selftest-dummy"]) == 0 and seen["args"].fail == "no"
        assert main(["selftest-dummy", "--fail", "cli"]) == 2
        assert main(["selftest-dummy", "--fail", "os"]) == 2
        err = capsys.readouterr().err
        assert err == "lepp: error: it went wrong\nlepp: error: x.dat: No such file or directory\n"
    finally:
        del _cli.COMMANDS["selftest-dummy"]


# -- the real command (few: each start imports JAX) -------------------------------------------


def _lepp_command():
    script = Path(sys.executable).with_name("lepp")
    return [str(script)] if script.exists() else [sys.executable, "-m", "lepp"]


def test_subprocess_persistent_cache(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "LEPP_NO_COMPILE_CACHE"}
    env["LEPP_CACHE_DIR"] = str(tmp_path / "cache")
    env["LEPP_BACKGROUND_READ_MIN"] = "0"  # the --random child forks too: before JAX starts, so without a warning
    for i in range(2):
        r = subprocess.run([sys.executable, "-m", "lepp", "mesh", "--random", "64", "-o", tmp_path / f"{i}.off",
                            "--stats", tmp_path / f"{i}.json"], env=env, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert r.stderr == ""  # XLA's cpu_aot_loader lines (loading cached executables) are filtered
        assert len(os.listdir(tmp_path / "cache")) > 0
    assert (tmp_path / "0.off").read_bytes() == (tmp_path / "1.off").read_bytes()
    pts = np.random.default_rng(0).random((64, 2))
    assert np.array_equal(lepp.read_off(tmp_path / "1.off")[0], pts)


def test_subprocess_error(tmp_path):
    r = subprocess.run(_lepp_command() + ["mesh", str(tmp_path / "missing.npy"), "-o", str(tmp_path / "x.off")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr == f"lepp: error: {tmp_path / 'missing.npy'}: No such file or directory\n"
    assert r.stdout == "" and os.listdir(tmp_path) == []


def test_subprocess_background_read(tmp_path, points):
    """Triangle files read by a forked child (threshold lowered to 0) give the same mesh and errors."""
    pts, tris = delaunay(points)
    flipped = random_flips(pts, tris, np.random.default_rng(1), 40)
    write_node(tmp_path / "t.node", pts)
    write_ele(tmp_path / "t.ele", flipped)
    write_node(tmp_path / "bad.node", pts)
    write_ele(tmp_path / "bad.ele", np.concatenate([flipped, flipped[:1]]))  # one triangle twice
    env = {**os.environ, "LEPP_BACKGROUND_READ_MIN": "0"}
    cmd = _lepp_command() + ["mesh", "-q"]
    r = subprocess.run(cmd + [str(tmp_path / "t.node"), "-o", str(tmp_path / "t.off")],
                       env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    expected = lepp.mesh(lepp.Triangulation.from_arrays(pts, flipped))
    assert same_polygons(tmp_path / "t.off", expected)
    # the vertex lines, formatted by the child, are byte for byte what write_off writes
    lepp.write_off(tmp_path / "here.off", expected)
    assert (tmp_path / "t.off").read_bytes() == (tmp_path / "here.off").read_bytes()
    r = subprocess.run(cmd + [str(tmp_path / "bad.node"), "-o", str(tmp_path / "bad.off")],
                       env=env, capture_output=True, text=True)
    with pytest.raises(ValueError) as e:
        lepp.Triangulation.from_arrays(pts, np.concatenate([flipped, flipped[:1]]))
    assert r.returncode == 2 and r.stdout == "" and not (tmp_path / "bad.off").exists()
    assert r.stderr == f"lepp: error: {tmp_path / 'bad.node'}: {' '.join(str(e.value).split())}\n"
    # vertex numbers out of order (the child hands them over with the points) give the same mesh
    order = np.random.default_rng(2).permutation(len(pts))
    (tmp_path / "p.node").write_text(f"{len(pts)} 2 0 0\n" + "".join(
        f"{10 + 3 * i} {float(pts[i, 0])!r} {float(pts[i, 1])!r}\n" for i in order.tolist()))
    (tmp_path / "p.ele").write_text(f"{len(flipped)} 3 0\n" + "".join(
        f"{k} {10 + 3 * a} {10 + 3 * b} {10 + 3 * c}\n" for k, (a, b, c) in enumerate(flipped.tolist())))
    r = subprocess.run(cmd + [str(tmp_path / "p.node"), "-o", str(tmp_path / "p.off")], env=env, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert same_polygons(tmp_path / "p.off", lepp.mesh(lepp.Triangulation.from_triangle_files(tmp_path / "p.node")))
    # both files bad: the .node file's error is the one reported, as when read here; and a bad .ele alone
    good_node, good_ele = (tmp_path / "t.node").read_text(), (tmp_path / "t.ele").read_text()
    (tmp_path / "bad2.node").write_text(good_node.replace(" ", " x", 1))
    (tmp_path / "bad2.ele").write_text(good_ele + "1 2\n")
    (tmp_path / "bad3.node").write_text(good_node)
    (tmp_path / "bad3.ele").write_text(good_ele + "9 9\n")
    for node, ele in ((tmp_path / "bad2.node", tmp_path / "bad2.ele"), (tmp_path / "bad3.node", tmp_path / "bad3.ele")):
        with pytest.raises(ValueError) as e:
            lepp.Triangulation.from_triangle_files(node, ele=ele)
        errs = []
        for threshold in ("0", "1e12"):  # read by the child and here: the same message
            r = subprocess.run(cmd + [str(node), "-o", str(tmp_path / "x.off")], capture_output=True, text=True,
                               env={**env, "LEPP_BACKGROUND_READ_MIN": threshold})
            assert r.returncode == 2
            errs.append(r.stderr)
        assert errs[0] == errs[1] and " ".join(str(e.value).split()) in errs[0]


def test_subprocess_background_read_neighbours_from_the_ele(tmp_path, points):
    """With one orientation throughout, the reader finds the neighbours from the `.ele` alone while the
    child parses the `.node` (`neighbors_by_sorting`): the same mesh as read here, in either orientation,
    numbered from 1 or not contiguously; a non-manifold vertex gives the same message."""
    pts, tris = delaunay(points)
    env = {**os.environ, "LEPP_BACKGROUND_READ_MIN": "0"}
    cmd = _lepp_command() + ["mesh", "-q"]
    shuffled = np.random.default_rng(4).permutation(len(pts))
    (tmp_path / "far.node").write_text(f"{len(pts)} 2 0 0\n" + "".join(
        f"{100 + 7 * i} {float(pts[i, 0])!r} {float(pts[i, 1])!r}\n" for i in shuffled.tolist()))
    (tmp_path / "far.ele").write_text(f"{len(tris)} 3 0\n" + "".join(
        f"{k} {100 + 7 * a} {100 + 7 * b} {100 + 7 * c}\n" for k, (a, b, c) in enumerate(tris[:, ::-1].tolist())))
    write_node(tmp_path / "ccw.node", pts)
    write_ele(tmp_path / "ccw.ele", tris)
    write_node(tmp_path / "cw.node", pts)
    write_ele(tmp_path / "cw.ele", tris[:, ::-1])
    for name in ("ccw", "cw", "far"):
        r = subprocess.run(cmd + [str(tmp_path / f"{name}.node"), "-o", str(tmp_path / f"{name}.off")], env=env,
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        expected = lepp.Triangulation.from_triangle_files(tmp_path / f"{name}.node")
        assert same_polygons(tmp_path / f"{name}.off", lepp.mesh(expected))
    bowtie = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [-1.0, 0.0], [-1.0, -1.0]])  # two triangles, one vertex
    write_node(tmp_path / "bowtie.node", bowtie)
    write_ele(tmp_path / "bowtie.ele", np.array([[0, 1, 2], [0, 3, 4]]))
    with pytest.raises(ValueError, match="non-manifold") as e:
        lepp.Triangulation.from_triangle_files(tmp_path / "bowtie.node")
    for threshold in ("0", "1e12"):
        r = subprocess.run(cmd + [str(tmp_path / "bowtie.node"), "-o", str(tmp_path / "x.off")], capture_output=True,
                           text=True, env={**env, "LEPP_BACKGROUND_READ_MIN": threshold})
        assert r.returncode == 2 and " ".join(str(e.value).split()) in r.stderr


def test_subprocess_random_vertex_text_beside(tmp_path):
    """`--random` and a file of points: the vertex lines formatted by a forked child (threshold 0) or here give
    the same file."""
    cmd = _lepp_command() + ["mesh", "-q", "--random", "700", "--seed", "3"]
    for name, threshold in (("child.off", "0"), ("here.off", "1e12")):
        r = subprocess.run(cmd + ["-o", str(tmp_path / name)], env={**os.environ, "LEPP_BACKGROUND_READ_MIN": threshold},
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    lepp.write_off(tmp_path / "api.off", lepp.mesh(np.random.default_rng(3).random((700, 2))))
    assert (tmp_path / "child.off").read_bytes() == (tmp_path / "here.off").read_bytes() \
        == (tmp_path / "api.off").read_bytes()
    # text points parsed by the early child, or here: the same file, the same error
    np.savetxt(tmp_path / "t.csv", np.random.default_rng(5).random((700, 2)), fmt="%.17g", delimiter=",",
               header="x,y", comments="")
    (tmp_path / "bad.txt").write_text("0 0\n1 1 1\n")
    for name in ("t.csv", "bad.txt"):
        runs = [subprocess.run(_lepp_command() + ["mesh", "-q", str(tmp_path / name), "-o", str(tmp_path / f"{t}.off")],
                               env={**os.environ, "LEPP_BACKGROUND_READ_MIN": t}, capture_output=True, text=True)
                for t in ("0", "1e12")]
        assert [r.returncode for r in runs] == ([0, 0] if name == "t.csv" else [2, 2])
        assert runs[0].stderr == runs[1].stderr and (tmp_path / "0.off").exists() == (name == "t.csv")
        if name == "t.csv":
            assert (tmp_path / "0.off").read_bytes() == (tmp_path / "1e12.off").read_bytes()
            (tmp_path / "0.off").unlink()
    # float64 points from a file: the same child; float32 ones are formatted here (as float32)
    pts = np.random.default_rng(4).random((700, 2))
    np.save(tmp_path / "p64.npy", pts)
    np.save(tmp_path / "p32.npy", pts.astype(np.float32))
    for name in ("p64", "p32"):
        for out, threshold in (("child", "0"), ("here", "1e12")):
            r = subprocess.run(_lepp_command() + ["mesh", "-q", str(tmp_path / f"{name}.npy"), "-o",
                                                  str(tmp_path / f"{name}-{out}.off")],
                               env={**os.environ, "LEPP_BACKGROUND_READ_MIN": threshold}, capture_output=True, text=True)
            assert r.returncode == 0, r.stderr
        lepp.write_off(tmp_path / f"{name}-api.off", lepp.mesh(np.load(tmp_path / f"{name}.npy")))
        assert (tmp_path / f"{name}-child.off").read_bytes() == (tmp_path / f"{name}-here.off").read_bytes() \
            == (tmp_path / f"{name}-api.off").read_bytes()



def test_vertex_text_pieces_are_given_back(monkeypatch):
    """The child's vertex text reaches the writer in pieces, each freed once the next is taken (not held whole)."""
    import mmap

    from lepp.cli import _background_read as br  # internals: the shared buffer's reader has no public name

    page = mmap.PAGESIZE
    monkeypatch.setattr(br, "_PIECE", 2 * page)
    text = bytes(np.random.default_rng(0).integers(1, 256, 5 * page + 123, dtype=np.uint8))
    shared = mmap.mmap(-1, 8 * page)
    shared[: len(text)] = text
    pieces = br._given_back(shared, len(text))
    first = next(pieces)
    assert bytes(first) == text[: 2 * page] and shared[: 2 * page] == text[: 2 * page]  # not freed while in use
    rest = [bytes(p) for p in pieces]  # taken one after the other, as the OFF writer does
    assert b"".join([text[: 2 * page]] + rest) == text
    assert [len(p) for p in rest] == [2 * page, page + 123]
    with pytest.raises(ValueError):  # a piece is released once the next is taken
        bytes(first)
    assert shared[: len(text)] == bytes(len(text))  # every page was given back (MADV_REMOVE zero-fills)
    chunks = lepp.io.off_chunks(np.zeros((2, 2)) + [[0, 0], [1, 0]], np.array([0]), np.zeros(0, np.int64),
                                iter([b"0 0 0\n", b"1 0 0\n"]))
    assert b"".join(chunks) == b"OFF\n2 0 0\n0 0 0\n1 0 0\n"

_EARLY_SCRIPT = r"""
import os, sys
import numpy as np
from lepp.cli import _background_read as br  # internals: the early reader has no public name

a, b = sys.argv[1], sys.argv[2]
early = br.start_early(["mesh", a + ".node", "-o", "x.off"])
assert early is not None and "jax" not in sys.modules  # forked before JAX
import lepp

def same(tri, base):
    ref = lepp.Triangulation.from_triangle_files(base + ".node")
    return all(np.array_equal(getattr(tri, k), getattr(ref, k)) for k in ("points", "triangles", "twins"))

tri, text = br.read_triangle_files(a + ".node", a + ".ele", vertex_text=True, fork=True, early=early)
lines = b"".join(bytes(p) for p in text.result())  # each piece is freed once the next is taken
assert same(tri, a) and early.child is None and early.table is None  # taken over, its buffers let go
assert lines == b"".join(bytes(c) for c in lepp.io.off_vertex_chunks(tri.points))
early = br.start_early(["mesh", a + ".node"])
pid = early.child.pid
tri, text = br.read_triangle_files(b + ".node", b + ".ele", fork=False, early=early)  # not the files it reads
assert same(tri, b) and text.result() is None and early.child is None
try:
    os.waitpid(pid, os.WNOHANG)
    raise AssertionError("the early child was not reaped")
except ChildProcessError:
    pass
def broken(path):
    raise MemoryError
br.ele_table = broken  # the child fails otherwise than on the input: all read here
early = br.start_early(["mesh", a + ".node"])
tri, text = br.read_triangle_files(a + ".node", a + ".ele", vertex_text=True, fork=True, early=early)
assert same(tri, a) and text.result() is None
# a file of points (text, or a .node without .ele): parsed by the child as read_points parses it
for name in ("p.txt", "p.csv", "solo.node"):
    early = br.start_early(["mesh", "-o", "x.off", os.path.join(os.path.dirname(a), name)])
    assert isinstance(early, br.EarlyPoints)
    pts = br.early_points(early, os.path.join(os.path.dirname(a), name))
    assert np.array_equal(pts, lepp.read_points(os.path.join(os.path.dirname(a), name))) and early.child is None
early = br.start_early(["mesh", os.path.join(os.path.dirname(a), "p.txt")])
assert br.early_points(early, os.path.join(os.path.dirname(a), "p.csv")) is None and early.child is None  # another file
early = br.start_early(["mesh", os.path.join(os.path.dirname(a), "bad.txt")])
assert br.early_points(early, os.path.join(os.path.dirname(a), "bad.txt")) is None  # its error: read here
print("ok")
"""


def test_early_reader(tmp_path, points):
    """`lepp.cli.main()` forks its reader before JAX is imported (`start_early`): taken over when the command
    reads those files (the same triangulation and vertex lines, or the same points from a text file), stopped
    and reaped when it does not, and the files read here when the child fails. In a fresh interpreter, as the
    program runs it."""
    pts, tris = delaunay(points)
    write_node(tmp_path / "a.node", pts)
    write_ele(tmp_path / "a.ele", tris)
    write_node(tmp_path / "b.node", pts[::-1])
    write_ele(tmp_path / "b.ele", len(pts) - 1 - tris)
    write_node(tmp_path / "solo.node", pts)
    np.savetxt(tmp_path / "p.txt", pts, fmt="%.17g")
    np.savetxt(tmp_path / "p.csv", pts, fmt="%.17g", delimiter=",", header="x,y", comments="")
    (tmp_path / "bad.txt").write_text("0 0\n1 1 1\n")
    r = subprocess.run([sys.executable, "-c", _EARLY_SCRIPT, str(tmp_path / "a"), str(tmp_path / "b")],
                       env={**os.environ, "LEPP_BACKGROUND_READ_MIN": "0"}, capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout == "ok\n", r.stderr
    r = subprocess.run([sys.executable, "-c", "import sys, lepp.cli._background_read; print('jax' in sys.modules)"],
                       capture_output=True, text=True)
    assert r.stdout == "False\n", r.stderr


def test_background_read_header_and_fallback(tmp_path, points):
    """In this process (JAX already running) the files are read here; headers parse with comments."""
    # internals: the header peek and the reader of the forked background read have no public name
    from lepp.cli._background_read import _header, read_triangle_files

    pts, tris = delaunay(points)
    write_node(tmp_path / "t.node", pts)
    write_ele(tmp_path / "t.ele", tris)
    (tmp_path / "c.node").write_text("# a comment\n  # another\n 7 2 0 1 # trailing\n1 0 0 0\n")
    assert _header(str(tmp_path / "c.node"), 4) == [7, 2, 0, 1]
    assert _header(str(tmp_path / "t.ele"), 3) == [len(tris), 3, 0]
    assert _header(str(tmp_path / "missing.ele"), 3) is None
    called = []
    tri, text = read_triangle_files(str(tmp_path / "t.node"), str(tmp_path / "t.ele"),
                                    lambda T, V: called.append(1), vertex_text=True)
    expected = lepp.Triangulation.from_triangle_files(tmp_path / "t.node")
    assert np.array_equal(tri.twins, expected.twins) and np.array_equal(tri.triangles, expected.triangles)
    assert called == [] and text.result() is None  # no child here, so no warm-up and no text either


def test_demo(tmp_path, capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("demo", Path(__file__).parents[2] / "examples" / "demo.py")
    demo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(demo)
    m = demo.main(n=N, seed=5, out=str(tmp_path / "out"))
    out = capsys.readouterr().out
    assert same_polygons(tmp_path / "out" / "mesh.off", m)
    stats = json.loads((tmp_path / "out" / "stats.json").read_text())
    assert stats["polygons"] == m.num_polygons and f"polygons               {m.num_polygons}" in out
    assert stats["seconds"]["write_off"] >= 0 and stats["seed"] == 5


def test_importing_lepp_starts_no_jax_backend():
    """The `lepp` program forks its Triangle-file reader only because nothing before it starts
    XLA: importing lepp and parsing the arguments must leave JAX's backends uninitialised (the
    oracle is JAX's own private flag, read here in a test only)."""
    code = ("import lepp, lepp.cli._main as m; m.build_parser().parse_args(['mesh', 'x.node', '-o', 'y.off']); "
            "from jax._src import xla_bridge; print(xla_bridge.backends_are_initialized())")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"


def test_help_and_parsing_import_no_jax():
    """`lepp --help`, every subcommand's `--help` and parsing a `lepp mesh` command line import no JAX (0.2 s,
    not 1 s): the parser builds only the options of the subcommand named, and the restart with malloc's huge
    pages comes before the import. The metrics and `lepp stats` options come from JAX-free modules of the lazy
    `lepp.studies`."""
    code = ("import contextlib, io, sys, lepp.cli._main as m\n"
            "argv = sys.argv[1:]\n"
            "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()) as out:\n"
            "    m.build_parser(argv).parse_args(argv)\n"
            "print('jax' in sys.modules, 'usage: lepp' in out.getvalue())\n")
    for argv, jax_imported, usage in ((["--help"], False, True), (["mesh", "--help"], False, True),
                                      (["mesh", "x.node", "-o", "y.off"], False, False),
                                      (["mesh", "--random", "1e3", "--repair", "middle", "-o", "y.off"], False, False),
                                      (["quality", "--help"], False, True), (["plot", "--help"], False, True),
                                      (["stats", "--help"], False, True), (["stats", "--sizes", "1e2"], False, False)):
        r = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert r.stdout.split() == [str(jax_imported), str(usage)], (argv, r.stdout)


def test_an_interrupt_while_jax_loads_is_reported(tmp_path, capsys, monkeypatch):
    """Ctrl-C while the command imports JAX and turns its caches on (after parsing) is `lepp: interrupted`,
    status 130 and no output, like one during the work."""
    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(_cli, "_enable_kernel_caches", interrupted)
    rc, out, err = run(["mesh", "--random", "30", "-o", str(tmp_path / "m.off")], capsys)
    assert (rc, out, err) == (130, "", "lepp: interrupted\n")
    assert not os.listdir(tmp_path)


def test_announced_points_decide_the_restart(tmp_path):
    """`--random N`, a `.node` header and a `.npy` header announce their points before reading (the restart with
    malloc's huge pages is for large ones); other inputs announce none."""
    write_node(tmp_path / "t.node", np.random.default_rng(0).random((5, 2)))
    (tmp_path / "big.node").write_text("# a comment\n6000000 2 0 0\n")
    (tmp_path / "BIG.NODE").write_text("7000000 2 0 0\n")  # the suffix in any case, as the reader takes it
    np.save(tmp_path / "p.npy", np.zeros((10, 2)))
    np.save(tmp_path / "flat.npy", np.zeros(10))
    (tmp_path / "bad.npy").write_bytes(b"not an array")
    literal = b"{'descr': '<f8', 'fortran_order': False, 'shape': (10, 2"  # unclosed: the parser raises TokenError
    (tmp_path / "cut.npy").write_bytes(b"\x93NUMPY\x01\x00" + (len(literal) + 1).to_bytes(2, "little") + literal + b"\n")
    for version, name in (((1, 0), "big.npy"), ((2, 0), "big2.npy")):  # headers alone: what is read first
        with open(tmp_path / name, "wb") as f:  # (the writers put the magic string first)
            header = {"descr": "<f8", "fortran_order": False, "shape": (6000000, 2)}
            (np.lib.format.write_array_header_1_0 if version == (1, 0) else np.lib.format.write_array_header_2_0)(f, header)
    np.savetxt(tmp_path / "p.txt", np.zeros((10, 2)))
    parser = _cli.build_parser()
    for argv, expected in ((["mesh", "--random", "1e7", "-o", "x.off"], 10**7), ([str(tmp_path / "t.node")], 5),
                           ([str(tmp_path / "big.node")], 6000000), ([str(tmp_path / "BIG.NODE")], 7000000),
                           ([str(tmp_path / "p.npy")], 10), ([str(tmp_path / "big.npy")], 6000000),
                           ([str(tmp_path / "big2.npy")], 6000000), ([str(tmp_path / "flat.npy")], 0),
                           ([str(tmp_path / "bad.npy")], 0), ([str(tmp_path / "cut.npy")], 0), ([str(tmp_path / "p.txt")], 0),
                           ([str(tmp_path / "missing.node")], 0)):
        argv = argv if argv[0] == "mesh" else ["mesh", *argv, "-o", "x.off"]
        assert _cli._announced_points(parser.parse_args(argv)) == expected


def test_only_the_lepp_program_starts_again(monkeypatch):
    """The restart with malloc's huge pages repeats the command line: only for the `lepp` script or `python -m
    lepp`, never for another program that calls `main()` (here: pytest)."""
    assert not _cli._started_as_lepp()
    import importlib.util
    import types

    as_module = types.ModuleType("__main__")
    as_module.__spec__ = importlib.util.find_spec("lepp.__main__")  # what `python -m lepp` makes `__main__`
    monkeypatch.setitem(sys.modules, "__main__", as_module)
    assert _cli._started_as_lepp()
    monkeypatch.undo()
    monkeypatch.setattr(sys, "argv", ["/somewhere/bin/lepp", "mesh"])  # the console script
    assert _cli._started_as_lepp()
    code = "import sys, lepp.cli._main as m; print(m._started_as_lepp())"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.strip() == "False", r.stderr
