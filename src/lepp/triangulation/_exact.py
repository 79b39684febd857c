"""Exact geometry on the host: power-of-two normalisation and exact orientations (NumPy).

Every predicate lepp uses is homogeneous, so scaling the points by a power
of two changes no decision; `normalized_points` scales them so the largest
`|coordinate|` lies in `[0.5, 1)`. That is exact, and keeps squared lengths,
orientations and Triangle's predicates clear of overflow and underflow at
any scale. Point sets whose nonzero coordinates span more than
`2^MAX_RANGE_BITS` in magnitude are refused: below that, no difference of
two coordinates, nor a product of four of them, leaves float64's normal
range. `fix_orientations` makes the orientation test of
`Triangulation.from_arrays` exact (float64 with Shewchuk's error bound,
Python integers where that is not enough); `integer_corners` is the exact
integer form both it and the exact longest-edge decision
(`lepp.analysis`) use.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_RANGE_BITS", "column_bounds", "normalization_exponent", "scaled", "normalized_points",
           "integer_corners", "fix_orientations"]

#: Nonzero coordinate magnitudes may span at most `2^MAX_RANGE_BITS`.
MAX_RANGE_BITS = 120

def column_bounds(points) -> tuple[np.ndarray, np.ndarray]:
    """`(lo, hi)`, each `(2,)` float64: the smallest and largest x and y of `points` `(V, 2)` (host).

    Reduces blocks of 512 rows at once (a reduction over rows of a `(V, 2)`
    array, or of a strided column, is several times slower in NumPy).
    """
    p = np.asarray(points)
    if not p.shape[0]:
        return np.zeros(2), np.zeros(2)
    w = 512
    n = p.shape[0] - p.shape[0] % w
    blocks = p[:n].reshape(-1, 2 * w)
    lo = np.minimum(blocks.min(axis=0, initial=np.inf).reshape(w, 2).min(axis=0), p[n:].min(axis=0, initial=np.inf))
    hi = np.maximum(blocks.max(axis=0, initial=-np.inf).reshape(w, 2).max(axis=0), p[n:].max(axis=0, initial=-np.inf))
    return lo.astype(np.float64), hi.astype(np.float64)


def normalization_exponent(points, bounds=None) -> int:
    """The `k` with the largest `|coordinate|` of `points` in `[2^(k-1), 2^k)` (0 for all zeros).

    **Arguments:** `points` `(V, 2)` float32 or float64, finite; `bounds`
    their `column_bounds` if already known.

    Raises `ValueError` when the nonzero `|coordinates|` span more than
    `2^MAX_RANGE_BITS` (module docs), naming the two extremes: then `2^-k`
    scaling would not be exact, nor Triangle's predicates reliable.
    """
    lo, hi = column_bounds(points) if bounds is None else bounds
    top = float(max(np.abs(lo).max(), np.abs(hi).max()))
    if top == 0.0:
        return 0
    if lo.min() > 0 or hi.max() < 0:  # one sign: the smallest magnitude is a bound
        low = float(lo.min() if lo.min() > 0 else -hi.max())
    else:
        a = np.abs(np.asarray(points, dtype=np.float64))
        low = float(a[a > 0].min())
    k = int(np.frexp(top)[1])  # top = f 2^k, f in [0.5, 1)
    if np.frexp(low)[1] <= k - MAX_RANGE_BITS:
        raise ValueError(
            f"coordinates span too many orders of magnitude: smallest nonzero |coordinate| {low:.3g}, "
            f"largest {top:.3g}; lepp decides topology exactly only within a ratio of 2^{MAX_RANGE_BITS} "
            f"(about {2.0**MAX_RANGE_BITS:.1e}): round the tiny ones to 0 or translate the points"
        )
    return k


def scaled(x, k: int) -> np.ndarray:
    """`x * 2^k` as float64, exact while the result stays in float64's normal range (`x` itself for
    float64 `x` and `k = 0`: treat it as read-only)."""
    x = np.asarray(x, dtype=np.float64)
    if k == 0:
        return x
    return x * 2.0**k if abs(k) < 1000 else np.ldexp(x, k)


def normalized_points(points, copy: bool = True) -> np.ndarray:
    """The points scaled by `2^-normalization_exponent(points)`: largest `|coordinate|` in `[0.5, 1)`.

    **Arguments:** `points` `(V, 2)` float32 or float64, finite; `copy`:
    False allows returning `points` itself when it already is C-contiguous
    float64 needing no scaling (then treat the result as read-only).

    **Returns:** a `(V, 2)` float64 C-contiguous array (host), new unless
    `copy=False` allowed otherwise. The scaling is exact. Raises
    `ValueError` as `normalization_exponent`.
    """
    return np.array(scaled(points, -normalization_exponent(points)), order="C", copy=True if copy else None)


def integer_corners(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Corners `(n, 3)` float64 as Python integers (object arrays) over one power of two per row.

    Each triangle's six coordinates become integers over a common
    power-of-two denominator (the smallest exponent among them): exact, and
    the same positive factor for the whole row, so differences, squared
    lengths and orientations compare exactly within a row.
    """
    c = np.concatenate([x, y], axis=1)  # (n, 6)
    m, e = np.frexp(c)
    mant = np.ldexp(m, 53).astype(np.int64)  # c = mant 2^(e - 53) exactly
    e = np.where(mant != 0, e, np.iinfo(np.int32).max)
    shift = e - e.min(axis=1, keepdims=True)
    shift[mant == 0] = 0
    ints = mant.astype(object) << shift.astype(object)
    return ints[:, :3], ints[:, 3:]


def fix_orientations(p: np.ndarray, triangles: np.ndarray, area2: np.ndarray) -> None:
    """Replace the uncertain float64 doubled areas by their exact sign, in place (host).

    **Arguments:** `p` `(V, 2)` float64 from `normalized_points`;
    `triangles` `(T, 3)` int; `area2` `(T,)` float64, the doubled signed areas
    `(b - a) x (c - a)` computed in float64 from `p`.

    Where `|area2|` is within Shewchuk's error bound for this formula
    (`(3 + 16 u) u (|left| + |right|)`, `u = 2^-53`) the float sign may be
    wrong; there `area2` becomes the exact sign (-1.0, 0.0 or 1.0), computed
    with Python integers. With normalised points `|left| + |right| <= 8`, so
    the bound is at most `24 u (1 + 16 u) < 2^-48`: only triangles with
    `|area2| <= 2^-48` are looked at.
    """
    cand = np.flatnonzero(np.abs(area2) <= 2.0**-48)
    if not cand.size:
        return
    t = triangles[cand]
    x, y = p[:, 0][t], p[:, 1][t]
    left = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0])
    right = (y[:, 1] - y[:, 0]) * (x[:, 2] - x[:, 0])
    unsure = np.abs(area2[cand]) <= (3 + 16 * 2.0**-53) * 2.0**-53 * (np.abs(left) + np.abs(right))
    if unsure.any():
        xi, yi = integer_corners(x[unsure], y[unsure])
        det = (xi[:, 1] - xi[:, 0]) * (yi[:, 2] - yi[:, 0]) - (yi[:, 1] - yi[:, 0]) * (xi[:, 2] - xi[:, 0])
        area2[cand[unsure]] = (det > 0).astype(np.float64) - (det < 0).astype(np.float64)
