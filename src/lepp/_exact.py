"""Topology decisions from the input's float64 coordinates, exactly.

The mesh's topology rests on one geometric decision per triangle: which of
its three edges is the longest under the strict edge order
`(squared length, smaller vertex id, larger vertex id)`. lepp takes it from
the exact values of the user's coordinates (float32 input widens to float64
exactly), whatever JAX's x64 mode; float32 arithmetic only serves as a
certified filter that says where it is sure:

1. **Normalise by a power of two.** `normalized_points` scales the points by
   `2^-k` so the largest `|coordinate|` lies in `[0.5, 1)`. That is exact and
   changes no decision (every predicate is homogeneous), and it keeps squared
   lengths and Triangle's predicates clear of overflow and underflow at any
   scale. Point sets whose nonzero coordinates span more than `2^MAX_RANGE_BITS`
   in magnitude are refused: below that, no difference of two coordinates,
   nor a product of four of them, leaves float64's normal range.
2. **Filter in float32, certified.** The points are centred on their
   bounding box, scaled by a power of two to `[-1, 1]` and rounded to
   float32; a jitted kernel takes the longest edge from those squared lengths
   together with a rigorous error bound (`filter_bound`): the rounding of
   every coordinate (at most `delta`), of the difference, the square and the
   sum. Where the longest edge's lower bound beats both other edges' upper
   bounds the answer is certain: the exact squared lengths order the same
   way. This is the same computation in both JAX modes.
3. **float64, then exact.** The few uncertain triangles come back to the
   host: float64 decides those whose longest length beats the others by
   more than `2^-48` relative (float64 lengths carry at most `4u` relative
   error, `u = 2^-53`, with no underflow after normalisation). The rest,
   ties and near-ties, are decided exactly: in float64 where every
   difference, square and sum is error-free (checked with the two-sum and
   two-product error terms, which covers integer and dyadic lattices),
   otherwise with Python integers. True ties are broken by the vertex ids.

`longest_edges_exact` is the host entry point; `certified_longest` is the
jittable kernel. `fix_orientations` does the same for the orientation test
of `Triangulation.from_arrays` (float64 with Shewchuk's error bound, exact
where that is not enough).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ._labels import edge_order_argmax, half_edge_lengths2, longest_from_lengths2

__all__ = [
    "MAX_RANGE_BITS",
    "column_bounds",
    "normalization_exponent",
    "scaled",
    "normalized_points",
    "filter_frame",
    "filter_bound",
    "certified_longest",
    "longest_edges_exact",
    "decide_longest",
    "fix_orientations",
]

#: Nonzero coordinate magnitudes may span at most `2^MAX_RANGE_BITS`.
MAX_RANGE_BITS = 120

# in float64, a triangle is certain when its longest squared length beats the others by this relative margin
_FILTER64 = 2.0**-48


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


def normalized_points(points) -> np.ndarray:
    """The points scaled by `2^-normalization_exponent(points)`: largest `|coordinate|` in `[0.5, 1)`.

    **Arguments:** `points` `(V, 2)` float32 or float64, finite.

    **Returns:** a new `(V, 2)` float64 C-contiguous array (host). The scaling
    is exact. Raises `ValueError` as `normalization_exponent`.
    """
    return np.array(scaled(points, -normalization_exponent(points)), order="C", copy=True)


def filter_frame(points, k: int | None = None) -> tuple[np.ndarray, float]:
    """The float32 coordinates the filter kernel reads, and their error bound (host).

    **Arguments:** `points` `(V, 2)` float32 or float64; `k` its
    `normalization_exponent` if already known.

    **Returns:** `(frame, delta)`: `frame` `(V, 2)` float32, the points scaled
    by a power of two to `[-1, 1]`, first centred on their bounding box when
    it lies away from the origin (the centring runs in float64); `delta`, a
    bound on `|frame - exact|` for every coordinate, where `exact` is the same
    centring and scaling in exact arithmetic (a power-of-two multiple of the
    input, translated: every comparison of squared lengths is the same).
    Works column by column (NumPy reduces and broadcasts slowly over a
    length-2 axis).
    """
    p = np.asarray(points)
    lo, hi = column_bounds(p)
    k = normalization_exponent(p, (lo, hi)) if k is None else k
    mids = (lo + hi) / 2
    halves = (hi - lo) / 2
    if (np.abs(mids) <= 2 * halves).all():  # the box is near the origin: centring would gain at most 3x
        frame = (scaled(p, -k) if k else p).astype(np.float32)
        top = 1.0
    else:
        half = float(halves.max())
        s = 2.0 ** -int(np.frexp(half)[1]) if half > 0 else 1.0
        frame = np.empty(p.shape, np.float32)
        for d in range(2):
            frame[:, d] = (p[:, d].astype(np.float64) - mids[d]) * s
        top = half * s * (1 + 2.0**-40)
    # float64 centring (u64 |q|) and float32 rounding (u32 |q|), or 2^-150 absolute if subnormal
    return frame, 1.01 * 2.0**-24 * top + 2.0**-140


def filter_bound(lengths2: jax.Array, delta) -> jax.Array:
    """Bound on `|lengths2 - exact squared length|` for lengths computed from the filter frame.

    **Arguments:** `lengths2` float32 squared lengths from `half_edge_lengths2`
    of the frame (any shape); `delta` the frame's coordinate error
    (`filter_frame`).

    **Returns:** float32, the shape of `lengths2`. With `E = 2 delta` the error
    of each coordinate difference before rounding, the squares of the
    differences move by at most `E (2 |d| + E)` each, `|dx| + |dy| <=
    sqrt(2 l)`, and the float32 difference, square and sum add `4 u l` (`u =
    2^-24`). The bound doubles the rounding term and rounds the constants up,
    which also covers the rounding of the bound and of the comparison
    themselves. Jittable.
    """
    u = 2.0**-24
    e = 2 * delta
    return 8 * u * lengths2 + 3 * e * jnp.sqrt(lengths2) + 2 * e * e + 2.0**-120


def certified_longest(frame: jax.Array, triangles: jax.Array, delta) -> tuple[jax.Array, jax.Array]:
    """Longest edge of every triangle from float32 squared lengths, and where that is not certain.

    **Arguments:** `frame` `(V, 2)` float32 and `delta` from `filter_frame`;
    `triangles` `(T, 3)` int32.

    **Returns:** `(longest, uncertain)`: `(T,)` int32, the local index of the
    greatest edge under the edge order of the float32 lengths, and `(T,)`
    bool, True where the longest and the second longest length are within
    twice the longest one's `filter_bound` (the bound grows with the length,
    so this covers both errors): only there can the exact order differ.
    Triangles with three equal vertex ids (padding) are never uncertain.
    Jittable; outside jit it runs two jitted stages (the squared lengths,
    then the decision), like `lepp.longest_edges`.
    """
    return _decide(half_edge_lengths2(frame, triangles), triangles, delta)


@jax.jit
def _decide(l2, triangles, delta):
    a, b, c = l2[:, 0], l2[:, 1], l2[:, 2]
    top = jnp.maximum(jnp.maximum(a, b), c)
    second = jnp.maximum(jnp.minimum(a, b), jnp.minimum(jnp.maximum(a, b), c))  # the median, exactly
    close = top - second <= 2 * filter_bound(top, delta)
    padding = (triangles[:, 0] == triangles[:, 1]) & (triangles[:, 1] == triangles[:, 2])
    return longest_from_lengths2(l2, triangles), close & ~padding


def longest_edges_exact(points, triangles) -> np.ndarray:
    """Local index (0, 1 or 2) of every triangle's longest edge, decided exactly (host).

    **Arguments:** `points` `(V, 2)` float32 or float64 (the user's
    coordinates; float32 is widened exactly); `triangles` `(T, 3)` int.

    **Returns:** `(T,)` int32 `j` such that half-edge `3t + j` is the longest
    edge of triangle `t` under the order `(squared length, smaller vertex id,
    larger vertex id)` of the exact squared lengths of the given coordinates.
    The same in every JAX mode, invariant under power-of-two scaling, under
    exact translations, and under permutations of the triangles and of the
    vertices inside a triangle. Padding triangles `(v, v, v)` get 0. Not
    jittable (it finishes uncertain triangles on the host); for a jittable
    decision in the points' own dtype use `lepp.longest_edges`. Raises
    `ValueError` as `normalization_exponent`.
    """
    tris = np.ascontiguousarray(triangles, dtype=np.int32)
    return decide_longest(points, tris, jnp.asarray(tris))[0]


def decide_longest(points, triangles: np.ndarray, device_triangles: jax.Array,
                   k: int | None = None) -> tuple[np.ndarray, jax.Array]:
    """`longest_edges_exact` for drivers that hold the triangles on both sides.

    **Arguments:** `points` `(V, 2)` float; `triangles` `(T, 3)` int32 on the
    host and `device_triangles`, the same on the device; `k` the points'
    `normalization_exponent` if already known.

    **Returns:** `(longest, device_longest)`: `(T,)` int32 on the host and on
    the device (uploaded again only when some triangle was finished on the
    host).
    """
    k = normalization_exponent(points) if k is None else k
    frame, delta = filter_frame(points, k)
    longest_j, uncertain = certified_longest(jnp.asarray(frame), device_triangles, np.float32(delta))
    longest = np.array(longest_j)
    idx = np.flatnonzero(np.asarray(uncertain))
    if not idx.size:
        return longest, longest_j
    t = triangles[idx]
    p = np.asarray(points, dtype=np.float64)
    longest[idx] = _exact_longest(scaled(p[:, 0][t], -k), scaled(p[:, 1][t], -k), t)
    return longest, jnp.asarray(longest)


def _two_sum_error(a, b, s):
    """The rounding error of `s = fl(a + b)`: `a + b = s + error` exactly (Knuth's two-sum)."""
    bb = s - a
    return (a - (s - bb)) + (b - bb)


def _square_error(a, sq):
    """The rounding error of `sq = fl(a * a)` (Dekker's product with Veltkamp's split)."""
    c = 134217729.0 * a  # 2^27 + 1
    hi = c - (c - a)
    lo = a - hi
    return ((hi * hi - sq) + 2 * hi * lo) + lo * lo


def _exact_longest(x: np.ndarray, y: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """`longest_edges_exact` of a few triangles (module docs, step 3).

    `x`, `y` `(n, 3)` float64: the corners of `tris` `(n, 3)`, normalised
    (`normalized_points`), so that float64 neither overflows nor underflows.
    """
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    dx, dy = xn - x, yn - y
    sx, sy = dx * dx, dy * dy
    l2 = sx + sy
    out = edge_order_argmax(l2, tris, np)
    close = (l2 >= l2.max(axis=1, keepdims=True) * (1 - _FILTER64)).sum(axis=1) >= 2
    error_free = ((_two_sum_error(xn, -x, dx) == 0) & (_two_sum_error(yn, -y, dy) == 0)
                  & (_square_error(dx, sx) == 0) & (_square_error(dy, sy) == 0)
                  & (_two_sum_error(sx, sy, l2) == 0)).all(axis=1)
    rest = np.flatnonzero(close & ~error_free)
    if rest.size:
        out[rest] = edge_order_argmax(_integer_lengths2(x[rest], y[rest]), tris[rest], np)
    return out


def _integer_corners(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def _integer_lengths2(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Exact squared edge lengths, `(n, 3)` object (Python integers; comparable within a row)."""
    xi, yi = _integer_corners(x, y)
    dx = np.roll(xi, -1, axis=1) - xi
    dy = np.roll(yi, -1, axis=1) - yi
    return dx * dx + dy * dy


def fix_orientations(p: np.ndarray, triangles: np.ndarray, area2: np.ndarray) -> None:
    """Replace the uncertain float64 doubled areas by their exact sign, in place (host).

    **Arguments:** `p` `(V, 2)` float64 from `normalized_points`;
    `triangles` `(T, 3)` int; `area2` `(T,)` float64, the doubled signed areas
    `(b - a) x (c - a)` computed in float64 from `p`.

    Where `|area2|` is within Shewchuk's error bound for this formula
    (`(3 + 16 u) u (|left| + |right|)`, `u = 2^-53`) the float sign may be
    wrong; there `area2` becomes the exact sign (-1.0, 0.0 or 1.0), computed
    with Python integers. With normalised points `|left| + |right| <= 8`, so
    only triangles with `|area2| <= 2^-49` are looked at.
    """
    cand = np.flatnonzero(np.abs(area2) <= 2.0**-49)
    if not cand.size:
        return
    t = triangles[cand]
    x, y = p[:, 0][t], p[:, 1][t]
    left = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0])
    right = (y[:, 1] - y[:, 0]) * (x[:, 2] - x[:, 0])
    unsure = np.abs(area2[cand]) <= (3 + 16 * 2.0**-53) * 2.0**-53 * (np.abs(left) + np.abs(right))
    if unsure.any():
        xi, yi = _integer_corners(x[unsure], y[unsure])
        det = (xi[:, 1] - xi[:, 0]) * (yi[:, 2] - yi[:, 0]) - (yi[:, 1] - yi[:, 0]) * (xi[:, 2] - xi[:, 0])
        area2[cand[unsure]] = (det > 0).astype(np.float64) - (det < 0).astype(np.float64)
