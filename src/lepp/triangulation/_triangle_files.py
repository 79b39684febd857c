"""Vectorised readers for Triangle's `.node`, `.ele` and `.neigh` files.

Files are read whole and parsed by NumPy in C (no Python loop over lines).
Comments (`#` to the end of a line) are allowed anywhere; indices may start at
0 or 1, as Triangle allows.
"""

from __future__ import annotations

import dataclasses
import functools
import re
import warnings

import numpy as np

from .._accel import fast_floats

COMMENT = re.compile(rb"#[^\n]*")


def read_numbers(path: str, integer: bool = False) -> np.ndarray:
    """All whitespace-separated numbers of a text file, comments removed.

    Parsed in C by `np.fromstring` (large float input by Arrow where pyarrow is
    installed: `lepp._accel.fast_floats`, the same values). Returns float64, or int64 when `integer`
    is set and every token is an integer (otherwise float64 as well).
    """
    return parse_numbers(read_bytes(path), path, integer)


def read_bytes(path) -> bytes:
    """The whole file, raw; where `open` or `read` fails, what they raise (`FileNotFoundError`,
    `IsADirectoryError`, `PermissionError`...)."""
    with open(path, "rb") as f:
        return f.read()


def parse_numbers(raw: bytes, path: str, integer: bool = False, first_line: int = 1) -> np.ndarray:
    """Parse the whitespace-separated numbers of `raw` (bytes; `#` comments allowed).

    A token that is not a number is a `ValueError` naming `path` and its
    1-based line, counted from `first_line` (the file's line of `raw`'s
    first byte, for a slice of a file).
    """
    if b"#" in raw:
        raw = COMMENT.sub(b"", raw)
    if not raw or raw.isspace():  # (isspace stops at the first other byte; strip would copy)
        return np.zeros(0, np.int64 if integer else np.float64)
    fast = None if integer else fast_floats(raw)  # Arrow's parser for large float input, if installed (lepp._accel)
    if fast is not None:
        return fast
    for dtype in (np.int64, np.float64) if integer else (np.float64,):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                return np.fromstring(raw, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning):
            pass
    bad = first_bad_token(raw, _is_number, first_line)  # (comments removed above keep their newlines)
    if bad is not None:
        raise ValueError(f"{path}: line {bad[0]}: not a number: {bad[1]!r}")
    return np.array(raw.split(), dtype=np.float64)  # np.fromstring refuses something float() accepts


def first_bad_token(raw: bytes, accept, first_line: int = 1) -> tuple[int, str] | None:
    """`(line, token)` of the first whitespace-separated token of `raw` that `accept(bytes)` refuses, or None.

    `line` is 1-based, counted from `first_line` (the file's line of `raw`'s
    first byte). For error messages: a scan in Python, token by token.
    """
    for token in re.finditer(rb"\S+", raw):
        if not accept(token.group()):
            return first_line + raw.count(b"\n", 0, token.start()), token.group().decode("ascii", errors="replace")
    return None


def line_of_number(path: str, k: int) -> int:
    """The 1-based line of a text file holding its `k`-th number (0-based; `#` comments skipped), for messages."""
    with open(path, "rb") as f:
        raw = COMMENT.sub(b"", f.read())
    a = np.frombuffer(raw, np.uint8)
    space = np.isin(a, (9, 10, 11, 12, 13, 32))
    start = ~space
    start[1:] &= space[:-1]
    pos = np.flatnonzero(start)[k]
    return int(np.count_nonzero(a[:pos] == 10)) + 1


def _is_number(tok: bytes) -> bool:
    try:
        float(tok)
        return True
    except ValueError:
        return False


def _at(path: str, line: int | None) -> str:
    """`path: line N`, or `path` where the line is not known (None)."""
    return path if line is None else f"{path}: line {line}"


def as_integers(path: str, vals: np.ndarray, what: str, line=None) -> np.ndarray:
    """`vals` as int64; `ValueError` naming `path` and the first non-integer value.

    Integral floats (`3.0`, `1e3`) are accepted; `3.9`, NaN and inf are not.
    `line` (optional): a callable from the flat index of a value in `vals`
    to its 1-based line in the file, called only for the message.
    """
    if vals.dtype.kind in "iu":
        return vals.astype(np.int64, copy=False)
    with np.errstate(invalid="ignore"):
        bad = (np.fmod(vals, 1) != 0) | (np.abs(vals) >= 2.0**63)
    if bad.any():
        f = int(np.flatnonzero(bad.reshape(-1))[0])
        v = float(vals.reshape(-1)[f])
        raise ValueError(f"{_at(path, line and line(f))}: {what} must be integers, got {v!r}")
    return vals.astype(np.int64)


def _table(path: str, nums: np.ndarray, skip: int, count: int, cols: int, what: str) -> np.ndarray:
    """The `count` rows of `cols` numbers after the `skip` header numbers of `nums` (all of `path`'s numbers)."""
    size = nums.size - skip
    if count < 0 or cols <= 0 or size < count * cols:
        raise ValueError(
            f"{path}: line {line_of_number(path, 0)}: header announces {count} {what} of {cols} numbers each, "
            f"but the file holds only {size} numbers after the header"
        )
    if size > count * cols:
        raise ValueError(
            f"{path}: line {line_of_number(path, skip + count * cols)}: "
            f"{size - count * cols} unexpected trailing numbers after {count} {what}"
        )
    return nums[skip : skip + count * cols].reshape(count, cols)


@dataclasses.dataclass(frozen=True)
class NodeIds:
    """How the `.node` file numbers its vertices."""

    first: int
    ids: np.ndarray  # (V,) int64, as written in the file
    contiguous: bool
    first_triangle: int = 0

    def to_index(self, raw: np.ndarray, path: str, line=None) -> np.ndarray:
        """The 0-based indices of the vertex numbers `raw`; `ValueError` for one the file does not hold
        (`line`: flat index in `raw` -> its 1-based line in `path`, called only for the message)."""
        raw = raw.astype(np.int64)
        if self.contiguous:
            idx = raw - self.first
            if idx.size and (idx.min() < 0 or idx.max() >= self.ids.size):
                f = int(np.flatnonzero((idx < 0) | (idx >= self.ids.size))[0])
                raise ValueError(f"{_at(path, line and line(f))}: vertex index {int(raw.flat[f])} out of range "
                                 f"{self.first}..{self.first + self.ids.size - 1}")
            return idx
        order = np.argsort(self.ids)
        pos = np.searchsorted(self.ids, raw, sorter=order)
        pos = np.clip(pos, 0, self.ids.size - 1)
        idx = order[pos]
        if not (self.ids[idx] == raw).all():
            f = int(np.flatnonzero(self.ids[idx] != raw)[0])
            raise ValueError(f"{_at(path, line and line(f))}: vertex {int(raw.flat[f])} is not among "
                             "the vertex numbers")
        return idx


def read_node(path: str) -> tuple[np.ndarray, NodeIds]:
    """Read a `.node` file: returns `(points (V, 2) float64, ids)`."""
    nums = read_numbers(path)
    if nums.size < 4:
        raise ValueError(f"{path}: missing header line '<#vertices> <dim> <#attributes> <#markers>'")
    line = functools.partial(line_of_number, path)  # (the k-th number's line, for messages only)
    n, dim, nattr, nmark = as_integers(path, nums[:4], "header values", line).tolist()
    if dim != 2:
        raise ValueError(f"{path}: line {line(0)}: dimension must be 2, got {dim}")
    if n == 0:
        raise ValueError(f"{path}: line {line(0)}: no vertices (points listed in a .poly file are not supported here)")
    cols = 3 + nattr + (1 if nmark else 0)
    tab = _table(path, nums, 4, n, cols, "vertices")
    ids = as_integers(path, tab[:, 0], "vertex numbers", lambda r: line(4 + r * cols))
    if nmark:
        as_integers(path, tab[:, 3 + nattr], "boundary markers", lambda r: line(4 + r * cols + 3 + nattr))
    if not np.isfinite(tab[:, 1:3]).all():
        i = int(np.flatnonzero(~np.isfinite(tab[:, 1:3]).all(axis=1))[0])
        raise ValueError(f"{path}: line {line(4 + i * cols + 1)}: vertex {int(ids[i])} "
                         "has a non-finite coordinate (NaN or inf)")
    first = int(ids[0])
    contiguous = bool((ids == first + np.arange(n)).all())
    return np.ascontiguousarray(tab[:, 1:3]), NodeIds(first, ids, contiguous, first)


def read_ele(path: str, ids: NodeIds) -> np.ndarray:
    """Read a `.ele` file of triangles: returns `(T, 3)` int64 vertex indices (0-based)."""
    return ele_indices(ele_table(path), path, ids)


def ele_table(path: str) -> tuple[np.ndarray, int]:
    """The rows of a `.ele` file, checked: `(table (T, cols), cols)`, triangle numbers and vertex
    numbers integers (the parse: what `read_ele` does before it needs the `.node` file's `NodeIds`)."""
    nums = read_numbers(path, integer=True)
    if nums.size < 3:
        raise ValueError(f"{path}: missing header line '<#triangles> <nodes per triangle> <#attributes>'")
    line = functools.partial(line_of_number, path)
    n, per, nattr = as_integers(path, nums[:3], "header values", line).tolist()
    if per not in (3, 6):
        raise ValueError(f"{path}: line {line(0)}: nodes per triangle must be 3 or 6, got {per}")
    cols = 1 + per + nattr
    tab = _table(path, nums, 3, n, cols, "triangles")
    as_integers(path, tab[:, : 1 + per], "triangle numbers and vertex indices",  # (attributes are floats)
                lambda f: line(3 + f // (1 + per) * cols + f % (1 + per)))
    return tab, cols


def ele_indices(table: tuple[np.ndarray, int], path: str, ids: NodeIds) -> np.ndarray:
    """`read_ele`'s `(T, 3)` int64 0-based vertex indices from `ele_table(path)` and the `.node` file's `ids`."""
    tab, cols = table
    line = functools.partial(line_of_number, path)
    return ids.to_index(tab[:, 1:4], path, lambda f: line(3 + f // 3 * cols + 1 + f % 3))


def read_neigh(path: str, num_triangles: int, first: int) -> np.ndarray:
    """Read a `.neigh` file: `(T, 3)` int64 neighbours (0-based, -1 on the boundary)."""
    nums = read_numbers(path, integer=True)
    if nums.size < 2:
        raise ValueError(f"{path}: missing header line '<#triangles> <#neighbors>'")
    line = functools.partial(line_of_number, path)
    n, per = as_integers(path, nums[:2], "header values", line).tolist()
    if n != num_triangles or per != 3:
        raise ValueError(f"{path}: line {line(0)}: expected {num_triangles} triangles with 3 neighbours, "
                         f"got {n} x {per}")
    tab = as_integers(path, _table(path, nums, 2, n, 4, "triangles"), "triangle and neighbour numbers",
                      lambda f: line(2 + f))
    nb = tab[:, 1:]
    return np.where(nb < 0, -1, nb - first)
