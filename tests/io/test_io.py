"""OFF, JSON and point-file I/O (lepp.io._text) against plain-Python references."""

import json
import os
import re
import types

import numpy as np
import pytest

import lepp
import lepp.io
from lepp.io import _text as _io  # internals: the byte formatters (_join, _float_chars, _int_chars) and _CHUNK

N_POINTS = 200  # one size for every mesh here: the kernels compile once


@pytest.fixture(scope="module")
def small_mesh():
    pts = np.random.default_rng(7).random((N_POINTS, 2))
    return lepp.mesh(pts)


def _python_off(points, offsets, vertices) -> str:
    """Reference OFF text, one Python format call per line."""
    lines = ["OFF", f"{len(points)} {len(offsets) - 1} 0"]
    lines += ["%.17g %.17g 0" % (x, y) for x, y in np.asarray(points, np.float64).tolist()]
    for i in range(len(offsets) - 1):
        poly = vertices[offsets[i] : offsets[i + 1]].tolist()
        lines.append(" ".join(map(str, [len(poly)] + poly)))
    return "\n".join(lines) + "\n"


def _format_floats(x) -> list[str]:
    return _io._join([_io._float_chars(x), b"\n"]).decode().split("\n")[:-1]


# -- number formatting ---------------------------------------------------------


def test_floats_match_python_percent_17g():
    rng = np.random.default_rng(0)
    tens = 10.0 ** np.arange(-300, 301)
    x = np.concatenate([
        rng.random(20000),
        rng.standard_normal(20000) * 10.0 ** rng.integers(-40, 40, 20000),
        rng.standard_normal(5000) * 10.0 ** rng.integers(-300, 300, 5000),
        tens, np.nextafter(tens, 0), np.nextafter(tens, np.inf), -tens[::7],
        rng.integers(-10**6, 10**6, 2000).astype(float),
        [0.0, -0.0, 0.5, 1.0, -1.5, 1e16, 1e17, 99999999999999999.0, 9.999999999999999e16, 1e-4, 1e-5,
         0.00012345, 123456789012345678.0, 2.0**-1022, 5e-324, -5e-324, 1.7976931348623157e308,
         1e270, 1e-270, np.inf, -np.inf, np.nan],
    ])
    assert _format_floats(x) == ["%.17g" % v for v in x.tolist()]


@pytest.mark.parametrize("values", [
    np.random.default_rng(1).random(3000),            # one layout: 0.ddd
    np.random.default_rng(2).random(3000) * 1000,     # ddd.ddd
    -np.random.default_rng(3).random(3000) * 1e-9,    # scientific, negative
])
def test_floats_single_layout(values):
    got = _format_floats(values)
    assert got == ["%.17g" % v for v in values.tolist()]
    assert np.array_equal(np.array(got, dtype=np.float64).view(np.int64), values.view(np.int64))


def test_ints_match_str():
    v = np.concatenate([np.random.default_rng(4).integers(-10**12, 10**12, 5000),
                        [0, 1, -1, 9, 10, -10, 99, 100, 2**31 - 1, -(2**31)]])
    assert _io._join([_io._int_chars(v), b"\n"]).decode().split("\n")[:-1] == [str(i) for i in v.tolist()]
    u = np.random.default_rng(5).integers(0, 10**6, 5000).astype(np.int32)
    assert _io._join([_io._int_chars(u), b" "]).decode().split() == [str(i) for i in u.tolist()]


# -- OFF -----------------------------------------------------------------------


def test_off_text_and_round_trip(small_mesh, tmp_path):
    m = small_mesh
    path = tmp_path / "m.off"
    lepp.write_off(path, m)
    text = path.read_text()
    assert text == _python_off(m.points, m.offsets, m.vertices)
    pts, offsets, vertices = lepp.read_off(path)
    assert pts.dtype == np.float64 and offsets.dtype == np.int64 and vertices.dtype == np.int32
    assert np.array_equal(pts.view(np.int64), np.asarray(m.points, np.float64).view(np.int64))
    assert np.array_equal(offsets, m.offsets) and np.array_equal(vertices, m.vertices)
    assert os.listdir(tmp_path) == ["m.off"]  # no temporary file left


def test_off_chunked_equals_whole(monkeypatch):
    rng = np.random.default_rng(6)
    pts = rng.random((1000, 2)) * np.array([1.0, 1e6])
    sizes = rng.integers(3, 12, 300)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    vertices = rng.integers(0, 1000, offsets[-1]).astype(np.int32)
    whole = lepp.io.off_bytes(pts, offsets, vertices)
    monkeypatch.setattr(_io, "_CHUNK", 37)
    assert lepp.io.off_bytes(pts, offsets, vertices) == whole == _python_off(pts, offsets, vertices).encode()
    from lepp._accel import THREAD_MIN_WORK

    monkeypatch.setattr(_io, "_WINDOW", 101)  # windows of polygon lines, each in two halves in two threads
    for threshold in (1, 1 << 62):
        monkeypatch.setitem(THREAD_MIN_WORK, "OFF lines", threshold)
        assert lepp.io.off_bytes(pts, offsets, vertices) == whole


def test_off_float32_points(tmp_path):
    pts = np.random.default_rng(8).random((50, 2)).astype(np.float32)
    m = types.SimpleNamespace(points=pts, offsets=np.array([0, 3, 7]), vertices=np.array([0, 1, 2, 3, 4, 5, 6]))
    lepp.write_off(tmp_path / "f.off", m)
    back, offsets, vertices = lepp.read_off(tmp_path / "f.off")
    assert np.array_equal(back.astype(np.float32), pts) and np.array_equal(back, pts.astype(np.float64))
    assert offsets.tolist() == [0, 3, 7] and vertices.tolist() == list(range(7))


def test_read_off_variants(tmp_path):
    p = tmp_path / "v.off"
    p.write_text("# comment\nOFF 4 2 0\n\n0 0 0\n1 0 0  # x axis\r\n1 1 0\n0 1 0\n3 0 1 2\n\n3 0 2 3\n")
    pts, offsets, vertices = lepp.read_off(p)
    assert pts.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert offsets.tolist() == [0, 3, 6] and vertices.tolist() == [0, 1, 2, 0, 2, 3]
    q = tmp_path / "z.off"
    q.write_text("OFF\n3 1 0\n0 0 1\n1 0 2\n0 1 3\n3 0 1 2\n")
    assert lepp.read_off(q, dim=3)[0][:, 2].tolist() == [1, 2, 3]
    with pytest.raises(ValueError, match=r"z.off: line 3: z = 1.0; lepp reads planar meshes only \(read_off\(path, "
                                         r"dim=3\) keeps z\)$"):
        lepp.read_off(q)
    e = tmp_path / "e.off"
    e.write_text("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")
    assert lepp.read_off(e)[1].tolist() == [0]


@pytest.mark.parametrize("text, match", [
    ("", "not an OFF file"),
    ("COFF\n3 1 0\n", "not an OFF file"),
    ("OFF\n3 1\n", "missing the"),
    ("OFF\nthree 1 0\n", r"bad.off: line 2: bad header counts 'three 1 0'$"),
    ("OFF\n\n3 -1 0\n", r"bad.off: line 3: negative counts in the header$"),
    ("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "vertex needs 3 coordinates"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n", "bad.off: line 2: header announces 3 vertices and 1 polygons, "
                                             "but 3 non-empty lines follow$"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", "non-empty lines follow"),
    ("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", "bad.off: line 4: not a number: 'x'$"),
    ("# c\nOFF 3 1 0\n\n0 0 0 # a\n1 0 0\n\n0 1 0\n3 0 1 2\n3 a 1 2\n", "bad.off: line 2: header announces 3 "
                                                                       "vertices and 1 polygons, but 5 non-empty"),
    ("# c\nOFF 3 2 0\n\n0 0 0 # a\n1 0 0\n\n0 1 0\n3 0 1 2\n# d\n3 a 1 2\n", "bad.off: line 10: not a number: 'a'$"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "line 6: polygon of 4 vertices lists 3"),
    ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n", r"bad.off: line 7: polygon vertex index out of range 0..2$"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n", r"bad.off: line 6: polygon lines must be integers, got '1\.5'$"),
    ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n# c\n\n3 0 1 2\n3.0 0 1 2\n",  # (NumPy reads no '3.0' as an int)
     r"bad.off: line 9: polygon lines must be integers, got '3\.0'$"),
])
def test_read_off_errors(tmp_path, text, match):
    p = tmp_path / "bad.off"
    p.write_text(text)
    with pytest.raises(ValueError, match=match):
        lepp.read_off(p)


def test_read_off_missing(tmp_path):
    with pytest.raises(FileNotFoundError):  # as `open` raises it
        lepp.read_off(tmp_path / "nope.off")
    with pytest.raises(IsADirectoryError):
        lepp.read_off(tmp_path)


def test_write_off_invalid_leaves_nothing(tmp_path):
    target = tmp_path / "keep.off"
    target.write_text("old")
    bad = types.SimpleNamespace(points=np.zeros((3, 2)), offsets=np.array([0, 3]), vertices=np.array([0, 1, 5]))
    with pytest.raises(ValueError, match="out of range"):
        lepp.write_off(target, bad)
    bad2 = types.SimpleNamespace(points=np.zeros((3, 2)), offsets=np.array([0, 4]), vertices=np.array([0, 1, 2]))
    with pytest.raises(ValueError, match="offsets"):
        lepp.write_off(target, bad2)
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["keep.off"]
    with pytest.raises(OSError):
        lepp.write_off(tmp_path / "no" / "dir.off", types.SimpleNamespace(
            points=np.zeros((3, 2)), offsets=np.array([0, 3]), vertices=np.array([0, 1, 2])))


# -- statistics ------------------------------------------------------------------


def test_stats_json(small_mesh, tmp_path):
    m = small_mesh
    d = lepp.write_stats_json(tmp_path / "s.json", m, {"seconds": {"read": 0.25}, "input": "x.npy"})
    loaded = json.loads((tmp_path / "s.json").read_text())
    assert loaded == d
    for key in ("vertices", "triangles", "terminal_edge_regions", "barrier_edge_tips", "polygons", "repair"):
        assert loaded[key] == m.counts()[key]
    assert loaded["vertices"] == N_POINTS and loaded["polygons"] == len(m.offsets) - 1
    assert loaded["barrier_edge_tips"] == len(m.tips) and loaded["repair"] == "max-area"
    sizes = np.diff(m.offsets)
    assert loaded["mean_polygon_edges"] == pytest.approx(sizes.mean())
    assert loaded["max_polygon_edges"] == sizes.max()
    assert set(m.timings) <= set(loaded["seconds"]) and loaded["seconds"]["read"] == 0.25
    assert all(isinstance(v, float) and v >= 0 for v in loaded["seconds"].values())
    assert loaded["input"] == "x.npy"


# -- point readers -------------------------------------------------------------------


def test_read_points_npy(tmp_path):
    rng = np.random.default_rng(9)
    for arr in (rng.random((20, 2)), rng.random((20, 2)).astype(np.float32), rng.integers(0, 9, (20, 2))):
        np.save(tmp_path / "p.npy", arr)
        got = lepp.read_points(tmp_path / "p.npy")
        assert got.dtype == arr.dtype and np.array_equal(got, arr)
    np.save(tmp_path / "bad.npy", rng.random((20, 3)))
    with pytest.raises(ValueError, match=r"shape \(V, 2\)"):
        lepp.read_points(tmp_path / "bad.npy")
    (tmp_path / "junk.npy").write_bytes(b"not numpy")
    with pytest.raises(ValueError, match="not a NumPy"):
        lepp.read_points(tmp_path / "junk.npy")


def test_read_points_text(tmp_path):
    pts = np.random.default_rng(10).random((30, 2))
    lines = ["# x y"] + ["%r\t%r" % (x, y) for x, y in pts.tolist()]
    lines.insert(5, "")
    (tmp_path / "p.txt").write_text("\r\n".join(lines) + "  # end\n")
    got = lepp.read_points(tmp_path / "p.txt")
    assert got.dtype == np.float64 and np.array_equal(got, pts)


@pytest.mark.parametrize("text, match", [
    ("0 0\n1 2 3\n", "line 2: expected 2 numbers"),
    ("0 0\n1\n", "line 2: expected 2 numbers"),
    ("0 0\n1 abc\n", "not a number: 'abc'"),
    ("0,0\n1,1\n", "line 1: expected 2 numbers"),
])
def test_read_points_text_errors(tmp_path, text, match):
    (tmp_path / "p.txt").write_text(text)
    with pytest.raises(ValueError, match=match):
        lepp.read_points(tmp_path / "p.txt")


def test_read_points_node_and_missing(tmp_path):
    pts = np.random.default_rng(11).random((12, 2))
    (tmp_path / "p.node").write_text(
        "12 2 0 1\n" + "".join(f"{i + 1} {x!r} {y!r} 0\n" for i, (x, y) in enumerate(pts.tolist())))
    assert np.array_equal(lepp.read_points(tmp_path / "p.node"), pts)
    with pytest.raises(FileNotFoundError, match="missing.txt"):
        lepp.read_points(tmp_path / "missing.txt")


def test_tokens_are_split_at_ascii_whitespace_only():
    """The line-structure check of the text readers (`_tokens_per_line`) counts tokens as `bytes.split` does: at
    the six ASCII whitespace bytes, and at no other of the 256 (a plain-Python reference, line by line)."""
    for v in range(256):
        raw = b"1" + bytes([v]) + b"2\n3"
        starts, counts = _io._tokens_per_line(raw)
        assert len(starts) == len(raw.split()), v
        assert counts.tolist() == [len(line.split()) for line in raw.split(b"\n")], v


@pytest.mark.parametrize("block", [1, 3, 7, 64, 1 << 24])
def test_tokens_per_line_in_blocks_of_lines(monkeypatch, block):
    """Counted in blocks of whole lines (`_LINE_BLOCK` bytes, lines longer than a block kept whole), the token
    starts and the tokens per line are those of a plain-Python count over the whole text."""
    monkeypatch.setattr(_io, "_LINE_BLOCK", block)
    rng = np.random.default_rng(block)
    for _ in range(30):
        words = rng.choice([b"1", b"23", b"4.5e6", b" ", b"  ", b"\t", b"\n", b"\n\n", b"\r\n"], size=rng.integers(0, 60))
        raw = b"".join(words)
        starts, counts = _io._tokens_per_line(raw)
        lines = raw.split(b"\n")
        lines = lines[:-1] if raw.endswith(b"\n") else lines  # a final newline starts no line
        assert counts.tolist() == [len(line.split()) for line in lines] if raw else counts.size == 0, raw
        assert starts.tolist() == [m.start() for m in re.finditer(rb"\S+", raw)], raw
