"""Points handed to Triangle in an order its memory accesses like.

Triangle keeps its vertices in the order they are given, then sorts them by
x (and splits them by alternating cuts). Given in random order, every step
of its divide and conquer reads vertices scattered over memory; given
roughly sorted by x, neighbouring vertices sit in neighbouring cache lines.
Triangle's output does not depend on the order of its input (it sorts the
points lexicographically and decides everything from that order; tests
compare both ways), so `Triangulation.from_points` gives it the points in
`slab_order` and maps the triangles back: the same arrays, sooner
(docs/performance.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["SLAB_ORDER_MIN_POINTS", "slab_order"]

#: From this many points `slab_order` reorders (below it Triangle's vertices fit in cache anyway).
SLAB_ORDER_MIN_POINTS = 1 << 16


def slab_order(x: np.ndarray) -> np.ndarray | None:
    """A permutation that sorts `x` into 65,536 slabs of equal width, `(V,)` int32 (host).

    Stable within a slab; a radix sort of 16-bit keys (a fraction of a float
    sort's time). None below `SLAB_ORDER_MIN_POINTS` points or for a constant
    `x`: keep the given order.
    """
    if x.shape[0] < SLAB_ORDER_MIN_POINTS:
        return None
    lo, hi = float(x.min()), float(x.max())
    if not hi > lo:
        return None
    key = np.empty(x.shape[0], np.uint16)
    np.multiply(x - lo, 65535.0 / (hi - lo), out=key, casting="unsafe")  # in [0, 65535]: truncates
    return np.argsort(key, kind="stable").astype(np.int32)
