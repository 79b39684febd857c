"""Shared Hypothesis strategies: point sets and valid triangulations (Delaunay and not).

Every strategy draws a seed and a few parameters and calls the plain NumPy
generators of `tests/triangulations.py`, so examples are cheap and replayable.
Triangulations come back *unpadded* as `lepp.Triangulation`; pad them with
`triangulations.padded` (power-of-two buckets) before calling kernels, so a
Hypothesis run compiles each kernel only a few times.

- `point_sets()`: `(V, 2)` float64, distinct, not all collinear. Kinds:
  uniform, clustered, near-grid with jitter (jitter 0 = exact grid, full of
  cocircular points), integer coordinates (exact ties and collinear runs),
  and small sets of 3-10 points drawn directly by Hypothesis.
- `delaunay_triangulations()`, `flipped_triangulations()` (random flips of
  convex quadrilaterals: valid, not Delaunay), `polygon_triangulations()`
  (ear clipping or Triangle's constrained Delaunay of a random simple
  polygon, optionally flipped too: non-convex domains), and
  `triangulations()`, a mix of all of them.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

import lepp
import triangulations as tg

POINT_KINDS = ("uniform", "clustered", "grid", "integer", "small")
seeds = st.integers(0, 2**32 - 1)


@st.composite
def small_point_sets(draw, min_points: int = 3, max_points: int = 10) -> np.ndarray:
    """3-10 distinct points on a 1/1024 grid (exact float arithmetic), not all collinear."""
    ij = draw(
        st.lists(
            st.tuples(st.integers(0, 1023), st.integers(0, 1023)),
            min_size=min_points,
            max_size=max_points,
            unique=True,
        )
    )
    p = np.array(ij, dtype=np.int64)
    d = p - p[0]
    assume((d[:, 0][:, None] * d[:, 1][None, :] - d[:, 1][:, None] * d[:, 0][None, :]).any())
    return p.astype(np.float64) / 1024.0


@st.composite
def point_sets(draw, kinds=POINT_KINDS, max_points: int = 200) -> np.ndarray:
    """A point set of one of `kinds` with at most about `max_points` points."""
    kind = draw(st.sampled_from(kinds))
    if kind == "small":
        return draw(small_point_sets())
    rng = np.random.default_rng(draw(seeds))
    n = draw(st.integers(4, max_points))
    if kind == "uniform":
        return tg.uniform_points(rng, n)
    if kind == "clustered":
        return tg.clustered_points(rng, n, clusters=draw(st.integers(1, 6)), spread=draw(st.sampled_from([0.005, 0.03, 0.1])))
    if kind == "grid":
        jitter = draw(st.sampled_from([0.0, 1e-9, 1e-3, 0.2]))
        return tg.jittered_grid_points(rng, n, jitter=jitter)
    return tg.integer_points(rng, n, size=draw(st.integers(4, 16)))


@st.composite
def delaunay_triangulations(draw, kinds=POINT_KINDS, max_points: int = 200) -> lepp.Triangulation:
    """Delaunay triangulation (Triangle) of a drawn point set."""
    pts, tris = tg.delaunay(draw(point_sets(kinds, max_points)))
    return lepp.Triangulation.from_arrays(pts, tris)


@st.composite
def flipped_triangulations(draw, kinds=POINT_KINDS, max_points: int = 200) -> lepp.Triangulation:
    """A Delaunay triangulation after random flips of convex quadrilaterals (up to 2T flips)."""
    pts, tris = tg.delaunay(draw(point_sets(kinds, max_points)))
    rng = np.random.default_rng(draw(seeds))
    flips = int(draw(st.floats(0.2, 2.0)) * len(tris))
    return lepp.Triangulation.from_arrays(pts, tg.random_flips(pts, tris, rng, flips))


@st.composite
def polygon_triangulations(draw, max_vertices: int = 60, flip: bool | None = None) -> lepp.Triangulation:
    """Triangulation of a random simple (star-shaped) polygon: ear clipping or constrained Delaunay.

    `flip=None` lets Hypothesis decide whether to apply random flips afterwards.
    """
    rng = np.random.default_rng(draw(seeds))
    n = draw(st.integers(3, max_vertices))
    poly = tg.star_polygon(rng, n, irregularity=draw(st.sampled_from([0.0, 0.3, 0.7, 0.95])))
    method = draw(st.sampled_from(["ear", "cdt"]))
    tris = tg.ear_clipping(poly) if method == "ear" else tg.polygon_cdt(poly)
    if flip if flip is not None else draw(st.booleans()):
        tris = tg.random_flips(poly, tris, rng, 2 * len(tris))
    return lepp.Triangulation.from_arrays(poly, tris)


def triangulations(max_points: int = 200) -> st.SearchStrategy[lepp.Triangulation]:
    """Any of the above: Delaunay, flipped Delaunay, polygon triangulations."""
    return st.one_of(
        delaunay_triangulations(max_points=max_points),
        flipped_triangulations(max_points=max_points),
        polygon_triangulations(),
    )


# --- added for the polygon properties ------------------------------------------


@st.composite
def lightly_flipped_triangulations(draw, kinds=("uniform", "clustered"), min_points: int = 60, max_points: int = 250) -> lepp.Triangulation:
    """Delaunay after a few random flips (at most T/4): still many barrier-edge tips (heavy flipping leaves few)."""
    pts = draw(point_sets(kinds, max_points))
    assume(len(pts) >= min_points)
    pts, tris = tg.delaunay(pts)
    rng = np.random.default_rng(draw(seeds))
    flips = int(draw(st.floats(0.0, 0.25)) * len(tris))
    return lepp.Triangulation.from_arrays(pts, tg.random_flips(pts, tris, rng, flips))


@st.composite
def constrained_triangulations(draw, max_points: int = 200) -> lepp.Triangulation:
    """A Delaunay triangulation with random dangling polylines of its edges marked constrained (cracks)."""
    pts, tris = tg.delaunay(draw(point_sets(("uniform", "clustered", "integer"), max_points)))
    rng = np.random.default_rng(draw(seeds))
    segs = tg.random_edge_paths(tris, rng, draw(st.integers(1, 6)), draw(st.integers(1, 10)))
    return lepp.Triangulation.from_arrays(pts, tris).with_constraints(segs)
