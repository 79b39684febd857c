"""Mesh files: OFF polygons, JSON statistics, and the text parsing the readers share (`lepp.io._readers`).

Everything runs on the host and is vectorised NumPy, with no Python loop over
lines:

- **Writing.** Numbers are formatted into uint8 matrices, one row per
  number, with NUL (0) in unused positions (`_int_chars`, `_float_chars`);
  a file is the rows of such fields and literals laid side by side, with the
  NULs dropped by one boolean mask (`_join`), in chunks of `_CHUNK` rows;
  a large OFF file's vertex and polygon lines in two threads (place
  `"OFF lines"`).
  Floats are written as Python's `"%.17g"` writes them (17 significant
  digits, so reading them back gives the same float64 bits): the 17 digits
  come from a double-double product with a correctly rounded table of powers
  of ten (error below 1e-14 units in the last digit), and the layouts
  (`0.00123...`, `12.3...`, `1.23...e-05`) are patterns of slots filled
  column by column.
- **Reading.** A file is parsed whole by `np.fromstring` (in C); line
  structure (how many numbers each line holds, needed for OFF polygons) comes
  from per-line token counts computed on the bytes.

Writers replace their output atomically (`lepp.io._atomic`): a failed or
killed write leaves the old file (see that module for the one instant a
SIGKILL can leave a hidden name).
"""

from __future__ import annotations

import functools
import itertools
import json
import os
import re
from fractions import Fraction
from typing import Callable

import numpy as np

from .._accel import halves, side_by_side
from ..triangulation import COMMENT, first_bad_token, parse_numbers, read_bytes
from ._atomic import _atomic_write

__all__ = ["write_off", "read_off", "off_bytes", "off_chunks", "mesh_stats", "write_stats_json", "read_text_points",
           "TEXT_POINT_FORMATS"]

_INTEGER = re.compile(rb"[+-]?[0-9]+")  # what NumPy's int64 text parser reads


# -- formatting -------------------------------------------------------------
#
# A formatted number is a row of a uint8 matrix in which unused positions
# hold NUL (0): rows of fields and literals are laid side by side and the
# NULs removed by one `bytes.replace` (C speed).


def _int_chars(values) -> np.ndarray:
    """Decimal text of integers: `(n, W)` uint8, right-aligned, NUL-padded."""
    v = np.asarray(values).astype(np.int64, copy=False).ravel()
    neg = v < 0
    a = np.abs(v)
    top = int(a.max()) if v.size else 0
    nd = len(str(top))
    W = nd + int(neg.any())
    chars = np.zeros((v.size, W), np.uint8)
    q = a.astype(np.uint32) if top < 2**32 else a
    for j in range(nd):
        q, r = np.divmod(q, 10)
        chars[:, W - 1 - j] = r + 48 if j == 0 else np.where(a >= 10**j, r + 48, 0)
    if neg.any():
        rows = np.flatnonzero(neg)
        width = 1 + sum((a[rows] >= 10**j).astype(np.int64) for j in range(1, nd))
        chars[rows, W - 1 - width] = ord("-")
    return chars


_KMIN, _KMAX = -260, 290  # 10**k needed: k = 16 - E, |E| <= 271
_FAST_MIN, _FAST_MAX = 1e-270, 1e270  # |x| range of the vectorised path
_SPLIT = 134217729.0  # 2**27 + 1, Veltkamp's splitter


@functools.cache
def _pow10() -> tuple[np.ndarray, np.ndarray]:
    """`10**k = hi + lo` (double-double, correctly rounded parts) for k in [_KMIN, _KMAX]."""
    hi = np.empty(_KMAX - _KMIN + 1)
    lo = np.empty_like(hi)
    for i, k in enumerate(range(_KMIN, _KMAX + 1)):
        exact = Fraction(10) ** k
        hi[i] = float(exact)
        lo[i] = float(exact - Fraction(hi[i]))
    return hi, lo


def _two_product(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`a * b = p + e` exactly (Dekker), for products far from overflow and underflow."""
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, e


def _digits17(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`a ≈ D * 10**(E - 16)` with `10**16 <= D < 10**17` (int64) for `_FAST_MIN <= a < _FAST_MAX`.

    `D` is `a * 10**(16 - E)` rounded to the nearest integer, computed with an
    error below 1e-14, so only exact near-ties can round the other way (both
    candidates then still read back as `a`). `ok` is False where the
    exponent did not settle (never seen; those are formatted by Python).
    """
    hi, lo = _pow10()
    E = np.floor(np.log10(a)).astype(np.int64)
    D = np.empty(a.shape, np.int64)
    todo = np.arange(a.size)
    for _ in range(8):
        if not todo.size:
            break
        x = a[todo]
        k = 16 - E[todo] - _KMIN
        p, e = _two_product(x, hi[k])
        s = e + x * lo[k]
        whole = np.trunc(p)
        frac = (p - whole) + s
        d = whole.astype(np.int64) + np.rint(frac).astype(np.int64)
        # whole + frac against 10**16 and 10**17, with a margin far above the
        # error: a value within it of a bound rounds to that bound either way.
        up = frac >= (1e17 - whole) - 1e-3
        down = frac < (1e16 - whole) - 1e-3
        rounded_up = (d == 10**17) & ~up  # 99999999999999999.5 -> 1.0000000000000000e(E+1)
        d[rounded_up] = 10**16
        E[todo[rounded_up]] += 1
        D[todo] = d
        E[todo[up]] += 1
        E[todo[down]] -= 1
        todo = todo[up | down]
    ok = np.ones(a.shape, bool)
    ok[todo] = False
    return D, E, ok


@functools.cache
def _digit_table() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For 0..9999: 4 ASCII digits as one uint32, the same with trailing zeros NUL, trailing zeros."""
    text = [f"{i:04d}" for i in range(10000)]
    full = np.frombuffer("".join(text).encode(), np.uint32)
    cut = np.frombuffer("".join(t.rstrip("0").ljust(4, "\0") for t in text).encode(), np.uint32)
    zeros = np.array([4] + [len(t) - len(t.rstrip("0")) for t in text[1:]], np.int64)
    return full, cut, zeros


def _digit_chars(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Digits of `10**16 <= D < 10**17`: `(n, 17)` uint8 ASCII with trailing zeros NUL, and `nsig` `(n,)`."""
    full, cut, tz = _digit_table()
    hi, lo = np.divmod(D, 10**8)
    hi = hi.astype(np.uint32)
    lo = lo.astype(np.uint32)
    g = np.empty((D.size, 5), np.uint32)  # "000d" then four groups of 4 digits
    g[:, 0], mid = np.divmod(hi, np.uint32(10**8))
    g[:, 1], g[:, 2] = np.divmod(mid, np.uint32(10**4))
    g[:, 3], g[:, 4] = np.divmod(lo, np.uint32(10**4))
    zeros = tz[g[:, 4]]
    for j in (3, 2, 1):
        zeros = zeros + np.where(zeros == 4 * (4 - j), tz[g[:, j]], 0)
    nsig = 17 - zeros
    last = (nsig + 2) // 4  # group holding the last significant digit (byte nsig + 2)
    quad = full[g]
    rows = np.arange(D.size)
    quad[rows, last] = cut[g[rows, last]]
    quad[np.arange(5) > last[:, None]] = 0
    return quad.view(np.uint8)[:, 3:], nsig


def _small_layout(dig, nsig, E) -> np.ndarray:
    """`0.000ddd` (fixed notation, -4 <= E < 0): `0.`, 3 zero slots, 17 digit slots."""
    m = np.empty((dig.shape[0], 22), np.uint8)
    m[:, 0] = ord("0")
    m[:, 1] = ord(".")
    m[:, 2:5] = np.where(np.arange(1, 4) <= -E[:, None] - 1, ord("0"), 0)
    m[:, 5:] = dig
    return m


def _large_layout(dig, nsig, E) -> np.ndarray:
    """`ddd.ddd` (fixed notation, 0 <= E < 17): 17 digit slots with a `.` slot after the first 16."""
    m = np.empty((dig.shape[0], 33), np.uint8)
    j = np.arange(17)
    m[:, 0::2] = np.where(j <= E[:, None], np.maximum(dig, ord("0")), dig)  # the integer part keeps its zeros
    m[:, 1::2] = np.where((j[:16] == E[:, None]) & (nsig[:, None] > j[:16] + 1), ord("."), 0)
    return m


def _sci_layout(dig, nsig, E) -> np.ndarray:
    """`d.ddde-XX` (scientific notation, E < -4 or E >= 17)."""
    m = np.empty((dig.shape[0], 23), np.uint8)
    ae = np.abs(E)
    m[:, 0] = dig[:, 0]
    m[:, 1] = np.where(nsig > 1, ord("."), 0)
    m[:, 2:18] = dig[:, 1:]
    m[:, 18] = ord("e")
    m[:, 19] = np.where(E < 0, ord("-"), ord("+"))
    m[:, 20] = np.where(ae >= 100, ae // 100 % 10 + 48, 0)
    m[:, 21] = ae // 10 % 10 + 48
    m[:, 22] = ae % 10 + 48
    return m


_LAYOUTS = (_small_layout, _large_layout, _sci_layout)


def _float_chars(values) -> np.ndarray:
    """`"%.17g"` text of floats: `(n, W)` uint8, NUL-padded.

    The 17 digits come from `_digits17` and `_digit_chars` (trailing zeros
    NUL); each of `%.17g`'s three layouts (`_small_layout`, `_large_layout`,
    `_sci_layout`) is a pattern of slots, NUL where a value leaves one empty,
    filled column by column for all the values that use it. A sign column
    comes first if any value is negative. Values outside `[1e-270, 1e270)`
    other than 0 (subnormals, huge values, inf, nan) are formatted by Python.
    """
    x = np.asarray(values, dtype=np.float64).ravel()
    n = x.size
    a = np.abs(x)
    neg = np.signbit(x) & ~np.isnan(x)
    fast = (a >= _FAST_MIN) & (a < _FAST_MAX)
    D, E, ok = _digits17(np.where(fast, a, 1.0))
    fast &= ok
    dig, nsig = _digit_chars(D)
    kind = np.where(~fast, 3, np.where((E < -4) | (E >= 17), 2, np.where(E < 0, 0, 1)))
    counts = np.bincount(kind, minlength=4)
    if counts[kind[0]] == n and kind[0] < 3:  # one layout for all (the usual case)
        out = _LAYOUTS[kind[0]](dig, nsig, E)
    else:
        width = max([24 if counts[3] else 0] + [(22, 33, 23)[k] for k in range(3) if counts[k]])
        out = np.zeros((n, width), np.uint8)
        for k in range(3):
            if counts[k]:
                rows = np.flatnonzero(kind == k)
                m = _LAYOUTS[k](dig[rows], nsig[rows], E[rows])
                out[rows, : m.shape[1]] = m
        for i in np.flatnonzero(kind == 3).tolist():  # 0, subnormals, huge, inf, nan
            t = ("%.17g" % abs(x[i]) if neg[i] else "%.17g" % x[i]).encode()
            out[i, : len(t)] = np.frombuffer(t, np.uint8)
    if neg.any():
        out = np.concatenate([np.where(neg, ord("-"), 0).astype(np.uint8)[:, None], out], axis=1)
    return out


def _join(parts: list) -> bytes:
    """Lay out rows side by side and drop the NULs.

    `parts`: NUL-padded `(n, W)` uint8 fields, `(n,)` uint8 characters and
    `bytes` literals (the same on every row).
    """
    n = next(p.shape[0] for p in parts if isinstance(p, np.ndarray))
    cols = []
    for p in parts:
        if isinstance(p, bytes):
            cols.append(np.broadcast_to(np.frombuffer(p, np.uint8), (n, len(p))))
        else:
            cols.append(p.reshape(n, -1))
    m = np.concatenate(cols, axis=1).ravel()
    return m[m != 0].tobytes()


def _polygon_lines(offsets: np.ndarray, vertices: np.ndarray) -> bytes:
    """`k v0 ... v(k-1)` lines of CSR polygons."""
    P = offsets.size - 1
    if P == 0:
        return b""
    sizes = np.diff(offsets)
    starts = offsets[:-1] + np.arange(P)  # token index of every polygon's count
    tokens = np.empty(P + vertices.size, np.int64)
    is_count = np.zeros(tokens.size, bool)
    is_count[starts] = True
    tokens[starts] = sizes
    tokens[~is_count] = vertices
    seps = np.full(tokens.size, 32, np.uint8)
    seps[starts[1:] - 1] = 10
    seps[-1] = 10
    return _join([_int_chars(tokens), seps])


def _vertex_lines(pts: np.ndarray) -> bytes:
    """`x y 0` (or `x y z`) lines of `(V, 2|3)` points."""
    V, d = pts.shape
    chars = _float_chars(pts)
    chars = chars.reshape(V, d, chars.shape[1])
    fields = []
    for j in range(d):
        fields += [chars[:, j], b" " if j < d - 1 else b"\n"]
    if d == 2:
        fields[-1] = b" 0\n"
    return _join(fields)


_CHUNK = 1 << 14  # rows per formatting pass: temporaries stay in cache
_WINDOW = 1 << 18  # rows (vertices, polygons) per window of `off_chunks`: the text held at once stays small


def _polygon_chunks(offsets: np.ndarray, vertices: np.ndarray, lo: int, hi: int) -> bytes:
    """The polygon lines of polygons `lo..hi-1` of CSR `offsets`, `vertices`, in passes of `_CHUNK` polygons."""
    out = []
    for j in range(lo, hi, _CHUNK):
        o = offsets[j : min(j + _CHUNK, hi) + 1]
        out.append(_polygon_lines(o - o[0], vertices[o[0] : o[-1]]))
    return b"".join(out)


def _as_off_points(points) -> np.ndarray:
    pts = np.asarray(points)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (V, 2) or (V, 3), got {pts.shape}")
    return pts


def off_vertex_chunks(points):
    """The vertex lines of an OFF file over `points` `(V, 2|3)`, as an iterator of `bytes`."""
    pts = _as_off_points(points)
    for i in range(0, pts.shape[0], _CHUNK):
        yield _vertex_lines(pts[i : i + _CHUNK])


def off_chunks(points, offsets, vertices, vertex_text=None):
    """The OFF text of CSR polygons over `points`, as an iterator of `bytes` (see `write_off`).

    `vertex_text`: the vertex lines, if already formatted (`off_vertex_chunks`
    joined, e.g. by another process while this one meshed): `bytes`-like, or
    an iterable of `bytes`-like pieces in order (each yielded as it comes).
    """
    pts = _as_off_points(points)
    offsets = np.asarray(offsets, dtype=np.int64)
    vertices = np.asarray(vertices)
    V, P = pts.shape[0], offsets.size - 1
    if P < 0 or offsets[0] != 0 or offsets[-1] != vertices.size or (np.diff(offsets) < 1).any():
        raise ValueError("offsets must start at 0, increase strictly and end at len(vertices)")
    if vertices.size and (vertices.min() < 0 or vertices.max() >= V):
        raise ValueError("polygon vertex index out of range")
    yield f"OFF\n{V} {P} 0\n".encode()
    if vertex_text is None:
        yield from _in_windows(V, lambda lo, hi: b"".join(off_vertex_chunks(pts[lo:hi])))
    elif isinstance(vertex_text, (bytes, bytearray, memoryview)):
        yield vertex_text
    else:
        yield from vertex_text
    yield from _in_windows(P, lambda lo, hi: _polygon_chunks(offsets, vertices, lo, hi))


def _in_windows(n: int, text_of):
    """`text_of(lo, hi)` over windows of `_WINDOW` of `n` rows, each in two halves side by side where that pays
    (place `"OFF lines"`, `lepp._accel`), as an iterator of `bytes` in row order."""
    for j in range(0, n, _WINDOW):
        m = min(_WINDOW, n - j)
        yield from side_by_side([lambda s=s: text_of(j + s.start, j + s.stop) for s in halves(m, "OFF lines", n)])


def off_file_chunks(mesh, vertex_text=None):
    """`off_chunks` of a `PolygonMesh`, with the arrays validated before the first chunk is taken."""
    chunks = off_chunks(mesh.points, mesh.offsets, mesh.vertices, vertex_text)
    return itertools.chain([next(chunks)], chunks)


def off_bytes(points, offsets, vertices) -> bytes:
    """The OFF text of CSR polygons over `points` (see `write_off`)."""
    return b"".join(off_chunks(points, offsets, vertices))


def write_off(path, mesh) -> None:
    """Write a `PolygonMesh` as an OFF file.

    The vertices are the input points in input order (`x y 0` lines, floats
    as `"%.17g"`: reading them back gives the same float64 bits); then one
    `k v0 ... v(k-1)` line per polygon, counter-clockwise, 0-based indices.
    `mesh` may also be any object with `points` `(V, 2)`, `offsets` `(P + 1,)`
    and `vertices` `(N,)`. The file is replaced atomically. Host only.
    """
    _atomic_write(path, off_file_chunks(mesh))


# -- reading ----------------------------------------------------------------


def _read_bytes(path) -> bytes:
    path = os.fspath(path)
    raw = read_bytes(path)
    if b"#" in raw:
        raw = COMMENT.sub(b"", raw)
    return raw


_LINE_BLOCK = 1 << 24  # bytes of text looked at together by `_tokens_per_line` (its temporaries are ~10x that)


def _tokens_per_line(raw: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Token start positions `(M,)` int64 and tokens on every line `(L,)` int64.

    In blocks of whole lines of about `_LINE_BLOCK` bytes, so that the
    temporaries (bytes, masks, the int64 counting) stay a few times a
    block, not a few times the file (4.5 GB for 400 MB of text before).
    """
    a = np.frombuffer(raw, np.uint8)
    starts, counts = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    lo = 0
    while lo < a.size:
        hi = raw.find(b"\n", lo + _LINE_BLOCK - 1) + 1 or a.size  # after a newline (a longer line: its end)
        s, c = _block_tokens_per_line(a[lo:hi])
        starts.append(s + lo)
        counts.append(c)
        lo = hi
    return np.concatenate(starts), np.concatenate(counts)


def _block_tokens_per_line(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`_tokens_per_line` of bytes `a` that start a line (`(n,)` uint8, `n > 0`)."""
    space = (a == 32) | (a - np.uint8(9) <= np.uint8(4))  # 9-13 (\t \n \v \f \r); below 9 wraps past 4
    start = ~space
    start[1:] &= space[:-1]
    line_starts = np.concatenate([[0], np.flatnonzero(a == 10) + 1])
    line_starts = line_starts[line_starts < a.size]
    return np.flatnonzero(start), np.add.reduceat(start.view(np.uint8), line_starts, dtype=np.int64)


def _token(raw: bytes, pos) -> bytes:
    return raw[int(pos) : int(pos) + 64].split()[0]


def _counts_line(raw: bytes, path: str, tokpos: np.ndarray) -> str:
    """`path: line N` for an OFF file's counts line (the line of its second token), for messages."""
    line = raw.count(b"\n", 0, int(tokpos[1])) + 1
    return f"{path}: line {line}"


def _parse(raw: bytes, path: str, count: int, integer: bool, what: str, first_line: int = 1) -> np.ndarray:
    """The `count` numbers of `raw` (`first_line`: the file's 1-based line of `raw`'s first byte, for messages)."""
    vals = parse_numbers(raw, path, integer=integer, first_line=first_line)
    if integer and vals.dtype != np.int64:  # a token NumPy's int64 parser refused: find it (error path only)
        bad = first_bad_token(raw, _INTEGER.fullmatch, first_line)  # (`raw` holds no comments)
        if bad is not None:
            raise ValueError(f"{path}: line {bad[0]}: {what} must be integers, got {bad[1]!r}")
        raise ValueError(f"{path}: {what} must be integers")
    if vals.size != count:
        raise ValueError(f"{path}: expected {count} numbers in the {what}, parsed {vals.size}")
    return vals


def read_off(path, dim: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read an OFF file of polygons.

    **Returns:** `(points, offsets, vertices)`: `points` `(V, dim)` float64
    (`dim=2` drops the third coordinate and requires it to be 0; `dim=3`
    keeps it), `offsets` `(P + 1,)` int64 and `vertices` `(N,)` int32 (CSR
    polygons as in `PolygonMesh`). Vertex lines must hold 3 numbers and every
    polygon line `k v0 ... v(k-1)` exactly `k + 1`; `#` comments are allowed;
    coordinates must be finite. Raises `ValueError` naming the first problem
    (and its 1-based line). Host only, vectorised.
    """
    path = os.fspath(path)
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim}")
    raw = _read_bytes(path)
    tokpos, counts = _tokens_per_line(raw)
    if tokpos.size == 0 or _token(raw, tokpos[0]) != b"OFF":
        raise ValueError(f"{path}: not an OFF file (first word must be 'OFF')")
    if tokpos.size < 4:
        raise ValueError(f"{path}: missing the '<#vertices> <#faces> <#edges>' line")
    try:
        V, F, _ = (int(_token(raw, p)) for p in tokpos[1:4])
    except ValueError:
        got = " ".join(raw[tokpos[1] : tokpos[3] + 20].decode("ascii", "replace").split()[:3])
        raise ValueError(f"{_counts_line(raw, path, tokpos)}: bad header counts {got!r}") from None
    if V < 0 or F < 0:
        raise ValueError(f"{_counts_line(raw, path, tokpos)}: negative counts in the header")
    line_of = np.repeat(np.arange(counts.size), counts)
    body = np.flatnonzero(counts[line_of[3] + 1 :] > 0) + line_of[3] + 1  # non-empty lines after the header
    if body.size != V + F:
        raise ValueError(f"{_counts_line(raw, path, tokpos)}: header announces {V} vertices and {F} polygons, "
                         f"but {body.size} non-empty lines follow")
    per_vertex = counts[body[:V]]
    if (per_vertex != 3).any():
        i = int(np.flatnonzero(per_vertex != 3)[0])
        raise ValueError(f"{path}: line {body[i] + 1}: a vertex needs 3 coordinates, got {per_vertex[i]}")
    first_face = 4 + 3 * V
    end_v = tokpos[first_face] if F else len(raw)
    pts = _parse(raw[tokpos[4] : end_v] if V else b"", path, 3 * V, False, "vertex coordinates",
                 body[0] + 1 if V else 1).reshape(V, 3)
    if not np.isfinite(pts).all():
        i = int(np.flatnonzero(~np.isfinite(pts).all(axis=1))[0])
        raise ValueError(f"{path}: line {body[i] + 1}: non-finite vertex coordinate (NaN or inf)")
    if dim == 2:
        if (pts[:, 2] != 0).any():
            i = int(np.flatnonzero(pts[:, 2] != 0)[0])
            raise ValueError(f"{path}: line {body[i] + 1}: z = {float(pts[i, 2])!r}; lepp reads planar meshes only "
                             "(read_off(path, dim=3) keeps z)")
        pts = np.ascontiguousarray(pts[:, :2])
    if F == 0:
        return pts, np.zeros(1, np.int64), np.zeros(0, np.int32)
    per_face = counts[body[V:]]
    vals = _parse(raw[end_v:], path, int(per_face.sum()), True, "polygon lines", body[V] + 1)
    first = np.cumsum(per_face) - per_face
    k = vals[first]
    wrong = (k != per_face - 1) | (k < 3)
    if wrong.any():
        i = int(np.flatnonzero(wrong)[0])
        raise ValueError(f"{path}: line {body[V + i] + 1}: polygon of {k[i]} vertices "
                         f"lists {per_face[i] - 1} (need k >= 3 and exactly k indices)")
    is_vertex = np.ones(vals.size, bool)
    is_vertex[first] = False
    verts = vals[is_vertex]
    if verts.size and (verts.min() < 0 or verts.max() >= V):
        i = int(np.searchsorted(np.cumsum(k), np.flatnonzero((verts < 0) | (verts >= V))[0], side="right"))
        raise ValueError(f"{path}: line {body[V + i] + 1}: polygon vertex index out of range 0..{V - 1}")
    offsets = np.concatenate([[0], np.cumsum(k)]).astype(np.int64)
    return pts, offsets, verts.astype(np.int32)


# -- statistics -------------------------------------------------------------


def mesh_stats(mesh, extra: dict | None = None) -> dict:
    """Statistics of a `PolygonMesh` as a JSON-ready dict.

    Keys: `vertices`, `triangles`, `terminal_edge_regions`,
    `barrier_edge_tips`, `polygons`, `repair` (`PolygonMesh.counts()`), then
    `mean_polygon_edges`, `max_polygon_edges` and `seconds` (per-phase times
    in seconds, from `mesh.timings`). With `repair="polylla"` also
    `polylla_fixes` (`{count, tips, polygons}`: the reference polygons lepp
    fixed, their missed tips and the ids of the polygons that replace them)
    and `polylla_reference` (the counts the C++ reference reports:
    `n_polygons`, `n_barrier_edge_tips`, `n_polygons_to_repair`,
    `n_polygons_added_after_repair`). `extra` entries are added at the top
    level, except `extra["seconds"]`, which is merged into `seconds`.
    """
    d = {k: (v if isinstance(v, str) else int(v)) for k, v in mesh.counts().items()}
    sizes = np.diff(np.asarray(mesh.offsets))
    d["mean_polygon_edges"] = float(sizes.mean()) if sizes.size else 0.0
    d["max_polygon_edges"] = int(sizes.max()) if sizes.size else 0
    d["seconds"] = {k: float(v) for k, v in mesh.timings.items()}
    fixes = getattr(mesh, "polylla_fixes", None)
    if fixes is not None:
        d["polylla_fixes"] = {"count": fixes.count, "tips": fixes.tips.tolist(), "polygons": fixes.polygons.tolist()}
        d["polylla_reference"] = dict(fixes.reference)
    for k, v in (extra or {}).items():
        if k == "seconds":
            d["seconds"].update({kk: float(vv) for kk, vv in v.items()})
        else:
            d[k] = v
    return d


def stats_json(stats: dict) -> bytes:
    """`stats` (e.g. `mesh_stats(mesh)`) as indented UTF-8 JSON with a final newline: what `--stats` writes."""
    return (json.dumps(stats, indent=2) + "\n").encode()


def write_stats_json(path, mesh, extra: dict | None = None) -> dict:
    """Write `mesh_stats(mesh, extra)` as JSON (replaced atomically); returns the dict."""
    d = mesh_stats(mesh, extra)
    _atomic_write(path, stats_json(d))
    return d


# -- points as text (no JAX here: the `lepp` program's early reader, lepp.cli._background_read) --


#: The text formats of points, by extension: `read_text_points`'s options (`lepp.io._readers`' table, the
#: `lepp` program's early reader).
TEXT_POINT_FORMATS = {".csv": {"commas": True, "header": True}, ".txt": {}, ".xyz": {"z": True}}


def _finite_points(pts: np.ndarray, path: str, where: Callable[[int], str]) -> np.ndarray:
    """`pts` unchanged if finite; else `ValueError` naming `path` and `where(first bad row)`."""
    if pts.dtype.kind == "f" and not np.isfinite(pts).all():
        bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
        raise ValueError(f"{path}: {where(int(bad[0]))}: non-finite coordinate (NaN or inf)"
                         + (f"; {bad.size} such points" if bad.size > 1 else ""))
    return pts


def _drop_header(raw: bytes) -> bytes:
    """`raw` with its first non-empty line blanked if no token of it is a number (a CSV header)."""
    m = re.search(rb"[^\s]", raw)
    if m is None:
        return raw
    start = raw.rfind(b"\n", 0, m.start()) + 1
    end = raw.find(b"\n", m.start())
    end = len(raw) if end < 0 else end
    for token in raw[start:end].split():
        try:
            float(token)
            return raw
        except ValueError:
            pass
    return raw[:start] + b" " * (end - start) + raw[end:]


def read_text_points(path: str, *, commas: bool = False, header: bool = False, z: bool = False) -> np.ndarray:
    """`x y` lines (or `x y 0` with `z`) of a text file as `(V, 2)` float64; `#` comments, blank lines allowed.

    `commas`: `x,y` lines; `header`: a first line without numbers is skipped.
    What `read_points` does for `.txt`, `.csv` and `.xyz` files
    (`TEXT_POINT_FORMATS`); `ValueError` naming the file and line. Host, no
    JAX.
    """
    raw = _read_bytes(path)
    if commas:
        raw = raw.replace(b",", b" ")  # (same length: line numbers are kept)
    if header:
        raw = _drop_header(raw)
    _, counts = _tokens_per_line(raw)
    ok = (counts == 0) | (counts == 2) | ((counts == 3) if z else False)
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        want = "2 or 3 numbers 'x y [z]'" if z else "2 numbers 'x y'"
        raise ValueError(f"{path}: line {i + 1}: expected {want}, got {counts[i]}")
    lines = np.flatnonzero(counts)
    cols = set(counts[lines].tolist())
    if len(cols) > 1:
        i = int(lines[np.flatnonzero(counts[lines] != counts[lines[0]])[0]])
        raise ValueError(f"{path}: line {i + 1}: {counts[i]} numbers, but line {lines[0] + 1} has {counts[lines[0]]}")
    d = cols.pop() if cols else 2
    pts = _parse(raw, path, int(counts.sum()), False, "points").reshape(-1, d)
    _finite_points(pts, path, lambda i: f"line {lines[i] + 1}")
    if d == 3:
        if (pts[:, 2] != 0).any():
            i = int(np.flatnonzero(pts[:, 2] != 0)[0])
            raise ValueError(f"{path}: line {lines[i] + 1}: z = {float(pts[i, 2])!r}; lepp meshes planar point sets only")
        pts = np.ascontiguousarray(pts[:, :2])
    return pts
