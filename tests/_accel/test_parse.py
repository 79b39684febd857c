"""`lepp._accel.fast_floats`: Arrow's float parser gives NumPy's values bit for bit, or hands the text back."""

import sys

import numpy as np
import pytest

from lepp._accel import fast_floats

pytest.importorskip("pyarrow")


def _values(rng):
    """float64 values across the range, subnormals and exact integers included."""
    return np.concatenate([rng.random(3000), -rng.random(1000) * 1e-300, rng.standard_normal(1000) * 1e300,
                           np.ldexp(rng.random(2000), rng.integers(-1074, 1020, 2000)),
                           rng.integers(-10**15, 10**15, 1000).astype(float), [0.0, -0.0, 5e-324, 1.7976931348623157e308]])


@pytest.mark.parametrize("fmt", ["%.17g", "%.3e", "%.25e", "%.40f", "%d", "%+.17g", "%.0f."])
def test_the_same_bits_as_numpy(monkeypatch, fmt):
    """Every format NumPy reads: the same float64 bits, or None (then NumPy parses, as before); the plain
    formats are Arrow's (`fast_floats` is not None for them), with tabs, runs of spaces and blank lines."""
    monkeypatch.setenv("LEPP_ARROW_PARSE_MIN", "0")
    x = _values(np.random.default_rng(1))
    if fmt in ("%d", "%.0f."):
        x = np.trunc(x[np.abs(x) < 1e15])
    sep = [" ", "\t", "   ", "\n", "\n\n", " \r\n"]
    text = "".join((fmt % v if fmt != "%d" else "%d" % v) + sep[i % len(sep)] for i, v in enumerate(x)).encode()
    got = fast_floats(text)
    expect = np.fromstring(text, sep=" ")
    assert expect.size == x.size
    if fmt in ("%.17g", "%.3e", "%.25e", "%.40f", "%d"):
        assert got is not None
    if got is not None:
        np.testing.assert_array_equal(got.view(np.int64), expect.view(np.int64))


@pytest.mark.parametrize("text", [b"1 2 inf", b"1 nan 2", b"0x1p3 1", b"1,5 2", b"1 2 e", b"1 2 1e", b"1 --2",
                                  b"1 . 2", b"1 2 1.2.3", b"\x001 2"])
def test_what_arrow_does_not_surely_read_is_handed_back(monkeypatch, text):
    """Spellings other than plain decimals, and tokens Arrow refuses: None (NumPy then decides and reports)."""
    monkeypatch.setenv("LEPP_ARROW_PARSE_MIN", "0")
    assert fast_floats(text) is None


def test_small_texts_and_no_pyarrow_are_left_to_numpy(monkeypatch):
    monkeypatch.delenv("LEPP_ARROW_PARSE_MIN", raising=False)  # (`make test` sets it for its second run)
    text = b"0.5 0.25\n" * 10
    assert fast_floats(text) is None  # below ARROW_PARSE_MIN_BYTES: importing pyarrow would cost more
    monkeypatch.setenv("LEPP_ARROW_PARSE_MIN", "0")
    assert fast_floats(text) is not None
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # what an environment without pyarrow gives: ImportError
    monkeypatch.setitem(sys.modules, "pyarrow.csv", None)
    assert fast_floats(text) is None


def test_the_readers_use_it_with_the_same_results_and_errors(tmp_path, monkeypatch):
    """`read_points` (a `.txt`) and `read_node` (through `parse_numbers`) give the same arrays and the same
    errors with Arrow's parser and without it."""
    import lepp
    from lepp.triangulation import _triangle_files, read_node

    pts = np.random.default_rng(2).random((2000, 2))
    np.savetxt(tmp_path / "p.txt", pts, fmt="%.17g")
    lines = "".join(f"{i}    {x!r}  {y!r}\n" for i, (x, y) in enumerate(pts.tolist()))  # Triangle's own layout
    (tmp_path / "t.node").write_text(f"# a comment\n{len(pts)} 2 0 0\n" + lines)
    (tmp_path / "bad.txt").write_text("0.5 0.5\n0.25 zero\n")
    calls = []
    real = _triangle_files.fast_floats
    monkeypatch.setattr(_triangle_files, "fast_floats", lambda raw: calls.append(real(raw) is not None) or real(raw))
    results = {}
    for arrow in ("0", "1e18"):
        monkeypatch.setenv("LEPP_ARROW_PARSE_MIN", arrow)
        got = lepp.read_points(tmp_path / "p.txt"), read_node(str(tmp_path / "t.node"))[0]
        with pytest.raises(ValueError) as e:
            lepp.read_points(tmp_path / "bad.txt")
        results[arrow] = (got, str(e.value))
    assert True in calls and False in calls  # Arrow parsed some (the 0 limit), NumPy the others
    for arrow in ("0", "1e18"):
        for got in results[arrow][0]:
            np.testing.assert_array_equal(got.view(np.int64), pts.view(np.int64))
    assert results["0"][1] == results["1e18"][1] and "line 2" in results["0"][1]


def test_token_soup_arrow_accepts_is_what_numpy_reads(monkeypatch):
    """Random tokens of digits, signs, points and exponents (malformed ones included): whatever Arrow accepts,
    NumPy reads too, to the same values (a brute-force check against the parser the readers used before)."""
    import random
    import warnings

    monkeypatch.setenv("LEPP_ARROW_PARSE_MIN", "0")
    rng = random.Random(0)
    accepted = 0
    for _ in range(3000):
        text = " ".join("".join(rng.choice("0123456789+-.eE") for _ in range(rng.randint(1, 6)))
                        for _ in range(rng.randint(1, 4))).encode()
        got = fast_floats(text)
        if got is None:
            continue
        accepted += 1
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a partial parse warns: it would be an error for the readers
            expect = np.fromstring(text, sep=" ")
        np.testing.assert_array_equal(got.view(np.int64), expect.view(np.int64), err_msg=repr(text))
    assert accepted > 300  # the check has teeth: Arrow parses a good share of them
