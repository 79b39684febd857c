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

`longest_edges_exact` is the host entry point; the filter kernel is
`lepp.kernels.certified_longest`, the normalisation and the exact integer
form live in `lepp.triangulation` (`normalization_exponent`, `scaled`,
`integer_corners`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..kernels import certified_longest, edge_order_argmax
from ..triangulation import column_bounds, integer_corners, normalization_exponent, scaled

__all__ = ["filter_frame", "longest_edges_exact", "decide_longest"]

# in float64, a triangle is certain when its longest squared length beats the others by this relative margin
_FILTER64 = 2.0**-48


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
    longest_j, uncertain = certified_longest(jax.device_put(frame), device_triangles, np.float32(delta))
    longest = np.array(longest_j)
    idx = np.flatnonzero(np.asarray(uncertain))
    if not idx.size:
        return longest, longest_j
    t = triangles[idx]
    p = np.asarray(points)  # the uncertain corners only are widened (scaled gives float64)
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


def _integer_lengths2(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Exact squared edge lengths, `(n, 3)` object (Python integers; comparable within a row)."""
    xi, yi = integer_corners(x, y)
    dx = np.roll(xi, -1, axis=1) - xi
    dy = np.roll(yi, -1, axis=1) - yi
    return dx * dx + dy * dy


