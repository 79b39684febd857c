"""Vectorised readers for Triangle's `.node`, `.ele` and `.neigh` files.

Files are read whole and parsed by NumPy in C (no Python loop over lines).
Comments (`#` to the end of a line) are allowed anywhere; indices may start at
0 or 1, as Triangle allows.
"""

from __future__ import annotations

import dataclasses
import re
import warnings

import numpy as np

COMMENT = re.compile(rb"#[^\n]*")


def read_numbers(path: str, integer: bool = False) -> np.ndarray:
    """All whitespace-separated numbers of a text file, comments removed.

    Parsed in C by `np.fromstring`. Returns float64, or int64 when `integer`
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
    for dtype in (np.int64, np.float64) if integer else (np.float64,):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                return np.fromstring(raw, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning):
            pass
    for token in re.finditer(rb"\S+", raw):  # (comments removed above keep their newlines: lines still count)
        if not _is_number(token.group()):
            line = first_line + raw.count(b"\n", 0, token.start())
            bad = token.group().decode("ascii", errors="replace")
            raise ValueError(f"{path}: line {line}: not a number: {bad!r}")
    return np.array(raw.split(), dtype=np.float64)  # np.fromstring refuses something float() accepts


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


def as_integers(path: str, vals: np.ndarray, what: str) -> np.ndarray:
    """`vals` as int64; `ValueError` naming `path` and the first non-integer value.

    Integral floats (`3.0`, `1e3`) are accepted; `3.9`, NaN and inf are not.
    """
    if vals.dtype.kind in "iu":
        return vals.astype(np.int64, copy=False)
    with np.errstate(invalid="ignore"):
        bad = (np.fmod(vals, 1) != 0) | (np.abs(vals) >= 2.0**63)
    if bad.any():
        v = float(vals.reshape(-1)[np.flatnonzero(bad.reshape(-1))[0]])
        raise ValueError(f"{path}: {what} must be integers, got {v!r}")
    return vals.astype(np.int64)


def _table(path: str, nums: np.ndarray, count: int, cols: int, what: str) -> np.ndarray:
    if count < 0 or cols <= 0 or nums.size < count * cols:
        raise ValueError(
            f"{path}: header announces {count} {what} of {cols} numbers each, "
            f"but the file holds only {nums.size} numbers after the header"
        )
    if nums.size > count * cols:
        raise ValueError(
            f"{path}: {nums.size - count * cols} unexpected trailing numbers after {count} {what}"
        )
    return nums[: count * cols].reshape(count, cols)


@dataclasses.dataclass(frozen=True)
class NodeIds:
    """How the `.node` file numbers its vertices."""

    first: int
    ids: np.ndarray  # (V,) int64, as written in the file
    contiguous: bool
    first_triangle: int = 0

    def to_index(self, raw: np.ndarray, path: str) -> np.ndarray:
        raw = raw.astype(np.int64)
        if self.contiguous:
            idx = raw - self.first
            if idx.size and (idx.min() < 0 or idx.max() >= self.ids.size):
                raise ValueError(f"{path}: vertex index out of range of the .node file")
            return idx
        order = np.argsort(self.ids)
        pos = np.searchsorted(self.ids, raw, sorter=order)
        pos = np.clip(pos, 0, self.ids.size - 1)
        idx = order[pos]
        if not (self.ids[idx] == raw).all():
            raise ValueError(f"{path}: refers to vertices not in the .node file")
        return idx


def read_node(path: str) -> tuple[np.ndarray, NodeIds]:
    """Read a `.node` file: returns `(points (V, 2) float64, ids)`."""
    nums = read_numbers(path)
    if nums.size < 4:
        raise ValueError(f"{path}: missing header line '<#vertices> <dim> <#attributes> <#markers>'")
    n, dim, nattr, nmark = as_integers(path, nums[:4], "header values").tolist()
    if dim != 2:
        raise ValueError(f"{path}: dimension must be 2, got {dim}")
    if n == 0:
        raise ValueError(f"{path}: no vertices (points listed in a .poly file are not supported here)")
    cols = 3 + nattr + (1 if nmark else 0)
    tab = _table(path, nums[4:], n, cols, "vertices")
    ids = as_integers(path, tab[:, 0], "vertex numbers")
    if nmark:
        as_integers(path, tab[:, 3 + nattr], "boundary markers")
    if not np.isfinite(tab[:, 1:3]).all():
        i = int(np.flatnonzero(~np.isfinite(tab[:, 1:3]).all(axis=1))[0])
        raise ValueError(f"{path}: line {line_of_number(path, 4 + i * cols + 1)}: vertex {int(ids[i])} "
                         "has a non-finite coordinate (NaN or inf)")
    first = int(ids[0])
    contiguous = bool((ids == first + np.arange(n)).all())
    return np.ascontiguousarray(tab[:, 1:3]), NodeIds(first, ids, contiguous, first)


def read_ele(path: str, ids: NodeIds) -> np.ndarray:
    """Read a `.ele` file of triangles: returns `(T, 3)` int64 vertex indices (0-based)."""
    nums = read_numbers(path, integer=True)
    if nums.size < 3:
        raise ValueError(f"{path}: missing header line '<#triangles> <nodes per triangle> <#attributes>'")
    n, per, nattr = as_integers(path, nums[:3], "header values").tolist()
    if per not in (3, 6):
        raise ValueError(f"{path}: nodes per triangle must be 3 or 6, got {per}")
    tab = _table(path, nums[3:], n, 1 + per + nattr, "triangles")
    as_integers(path, tab[:, : 1 + per], "triangle numbers and vertex indices")  # (attributes are floats)
    return ids.to_index(tab[:, 1:4], path)


def read_neigh(path: str, num_triangles: int, first: int) -> np.ndarray:
    """Read a `.neigh` file: `(T, 3)` int64 neighbours (0-based, -1 on the boundary)."""
    nums = read_numbers(path, integer=True)
    if nums.size < 2:
        raise ValueError(f"{path}: missing header line '<#triangles> <#neighbors>'")
    n, per = as_integers(path, nums[:2], "header values").tolist()
    if n != num_triangles or per != 3:
        raise ValueError(f"{path}: expected {num_triangles} triangles with 3 neighbours, got {n} x {per}")
    tab = as_integers(path, _table(path, nums[2:], n, 4, "triangles"), "triangle and neighbour numbers")
    nb = tab[:, 1:]
    return np.where(nb < 0, -1, nb - first)
