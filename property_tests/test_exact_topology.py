"""Properties of exact topology: longest edges, labels and regions are decided exactly (issue 11).

The topology rests on one decision per triangle, its longest edge under the
strict order (squared length, smaller vertex id, larger vertex id). It must
be taken from the input's coordinates widened to float64, *exactly* (true
ties broken by the vertex ids), whatever JAX's x64 mode. The reference is
`reference.exact_longest` / `exact_labels` / `exact_regions` (Fractions of
the float64 coordinates; no lepp code). For drawn inputs:

1. far from the origin (`unit * w + offset`, `w` in `[1e-3, 1e3]`, offsets up
   to `1e7`) and at scales `2^-60 .. 2^60`: `from_points` then `analyze` gives
   the exact reference's longest edges, labels and regions;
2. exact transformations change nothing: power-of-two scaling (same
   triangles; and `lepp.mesh` of the scaled points, end to end: same
   polygons), integer translation of integer and dyadic lattices (up to
   `2^30`, only where the translation is exact), renumbering the triangles
   (`permute_triangles`) and rotating the vertices inside each triangle
   (`from_arrays` with rolled rows) give the same partition;
3. float32 input is its exact float64 widening: same result as the widened
   float64 points, equal to the exact reference on them;
4. lattices where *every* triangle has an exact tie for its longest edge
   (dyadic and integer hex lattices, vertices renumbered at random, scaled
   and translated exactly) give exactly the reference's regions.

Inputs with near ties (near-equilateral lattices with a tiny jitter or with
only float64 rounding, points far from the origin) are drawn on purpose:
there a float32 decision differs from the exact one
(`test_generators_reach_float32_disagreements`), and on `hex-rounded` sets
even rounded float64 lengths do. Everything holds in either x64 mode
(`pytest --x64=on|off`); nothing here reads the mode.
"""

from fractions import Fraction

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import lepp
import reference as ref
import strategies as sts
import triangulations as tg

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
MESH_FIELDS = ("offsets", "vertices", "half_edges", "polygon_of_triangle", "region_of_triangle", "labels", "frontier",
               "tips", "tips_per_polygon")

# --- inputs -----------------------------------------------------------------

UNIT_KINDS = ("uniform", "clustered", "grid", "hex", "hex-rounded")


def distinct_not_collinear(pts: np.ndarray) -> np.ndarray:
    """`pts` without repeated rows (first kept, order kept); Hypothesis rejects fewer than 3 or collinear sets."""
    _, idx = np.unique(pts, axis=0, return_index=True)
    pts = pts[np.sort(idx)]
    assume(len(pts) >= 3)
    p = [(Fraction(float(x)), Fraction(float(y))) for x, y in pts.tolist()]
    (x0, y0), (x1, y1) = p[0], p[1]
    assume(any((x1 - x0) * (y - y0) != (y1 - y0) * (x - x0) for x, y in p[2:]))  # exact, not a tolerance
    return pts


@st.composite
def unit_point_sets(draw, kinds=UNIT_KINDS, min_points: int = 10, max_points: int = 150) -> np.ndarray:
    """Points in about the unit square.

    `hex` (near-equilateral, tiny jitter) is full of near ties, `hex-rounded`
    of ties within float64 rounding (where rounded float64 lengths decide
    wrongly), `grid` of cocircular points.
    """
    kind = draw(st.sampled_from(kinds))
    rng = np.random.default_rng(draw(sts.seeds))
    n = draw(st.integers(min_points, max_points))
    if kind == "uniform":
        return tg.uniform_points(rng, n)
    if kind == "clustered":
        return tg.clustered_points(rng, n, clusters=draw(st.integers(1, 5)), spread=draw(st.sampled_from([0.01, 0.05])))
    if kind == "grid":
        return tg.jittered_grid_points(rng, n, jitter=draw(st.sampled_from([0.0, 1e-9, 1e-3])))
    if kind == "hex-rounded":  # ties of the float64 lattice perturbed by the rounding of `/ m` only: 1e-16 near ties
        return near_hex_points(rng, n, False, 0.0)
    return near_hex_points(rng, n, draw(st.booleans()), draw(st.sampled_from([0.0, 1e-13, 1e-10, 1e-8, 1e-6])))


def near_hex_points(rng: np.random.Generator, n: int, exact_ties: bool, jitter: float) -> np.ndarray:
    """About `n` points of a (near-)equilateral lattice, jittered, divided by its width (rounds): near ties."""
    m = max(3, int(round(np.sqrt(n))))
    pts, _ = tg.hex_lattice(m, exact_ties=exact_ties)
    return (pts + jitter * (2 * rng.random(pts.shape) - 1)) / m


def offsets(bound: float = 1e7):
    """0 or `1e-6 <= |offset| <= bound` (a tinier offset of a zero coordinate spans more than lepp's 2^120 range)."""
    return st.one_of(st.sampled_from([0.0, bound, -bound]),
                     st.builds(lambda sign, x: sign * x, st.sampled_from([-1.0, 1.0]), st.floats(1e-6, bound)))


@st.composite
def offset_point_sets(draw) -> np.ndarray:
    """`unit * w + offset`: `w` in `[1e-3, 1e3]`, each coordinate offset by up to `1e7`."""
    w = 10.0 ** draw(st.floats(-3, 3))
    off = np.array([draw(st.one_of(offsets(), st.just(2.0**23 + 0.5))) for _ in range(2)])
    return distinct_not_collinear(draw(unit_point_sets()) * w + off)


@st.composite
def scaled_point_sets(draw) -> np.ndarray:
    """`unit * 2^k`, `k` in `[-60, 60]` (exact)."""
    return distinct_not_collinear(draw(unit_point_sets()) * 2.0 ** draw(st.integers(-60, 60)))


int_hex_lattice = sts.int_hex_lattice  # `(2i + j, 2j)` integer hex lattice: squared lengths 4, 5, 5
relabel = sts.relabel  # vertices renumbered at random


@st.composite
def tie_lattices(draw):
    """`(points, triangles)`: a lattice where every triangle's two longest edges tie exactly; vertices renumbered."""
    n, m = draw(st.integers(3, 12)), draw(st.integers(2, 12))
    pts, tris = (tg.hex_lattice(n, m, exact_ties=True) if draw(st.booleans()) else int_hex_lattice(n, m))
    return relabel(pts, tris, np.random.default_rng(draw(sts.seeds)))


@st.composite
def integer_lattices(draw):
    """`(points, triangles)` with integer or dyadic coordinates: grids, hex lattices, Delaunay of integer points."""
    kind = draw(st.sampled_from(["grid", "ties", "integer"]))
    rng = np.random.default_rng(draw(sts.seeds))
    if kind == "grid":
        diagonals = draw(st.sampled_from(["same", "alternate", "random"]))
        pts, tris = tg.structured_grid(draw(st.integers(2, 12)), diagonals, rng)
    elif kind == "integer":
        pts, tris = tg.delaunay(tg.integer_points(rng, draw(st.integers(4, 150)), size=draw(st.integers(4, 16))))
    else:
        return draw(tie_lattices())
    return relabel(pts, tris, rng)


translations = st.one_of(st.integers(-10**7, 10**7), st.integers(-2**30, 2**30))


def translate_exactly(draw, pts: np.ndarray) -> np.ndarray:
    """`pts` moved by a drawn integer vector; Hypothesis rejects a move that would round a coordinate."""
    t = (draw(translations), draw(translations))
    out = pts + np.array(t, dtype=np.float64)
    # exact: every sum representable (checked with Fractions; `(p + t) - t == p` can hold after a rounding)
    assume(all(Fraction(float(a)) == Fraction(float(b)) + s for row, moved in zip(pts.tolist(), out.tolist())
               for a, b, s in zip(moved, row, t)))
    return out


# --- checks -------------------------------------------------------------------


def analyze(tri: lepp.Triangulation) -> lepp.RegionAnalysis:
    """`lepp.analyze` of `tri` padded to power-of-two buckets (few recompilations)."""
    return lepp.analyze(tg.padded(tri))


def assert_exact(tri: lepp.Triangulation, res) -> None:
    """`res` (analysis of `tri`, maybe padded) has the exact reference's longest edges, labels and regions."""
    T = tri.num_triangles
    pts, tris = np.asarray(tri.points), np.asarray(tri.triangles)
    want = ref.exact_longest(pts, tris)
    bad = np.flatnonzero(np.asarray(res.longest)[:T] != want)
    assert bad.size == 0, (f"{bad.size} of {T} triangles have another longest edge than the exact one "
                           f"(first: triangle {bad[0]}, vertices {tris[bad[0]].tolist()})")
    np.testing.assert_array_equal(np.asarray(res.labels)[: 3 * T], ref.exact_labels(pts, tris))
    want_regions = ref.exact_regions(pts, tris)
    np.testing.assert_array_equal(ref.canonical(np.asarray(res.region)[:T]), want_regions)
    assert res.num_regions == int(want_regions.max()) + 1


def assert_same_analysis(a, b) -> None:
    """Two analyses of triangulations with the same triangles in the same order: identical topology."""
    for f in ("longest", "labels", "region", "root", "num_triangles", "num_vertices"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)


def assert_same_mesh(a: lepp.PolygonMesh, b: lepp.PolygonMesh) -> None:
    """Identical polygons (ids, half-edges, owners, tips) and regions."""
    np.testing.assert_array_equal(a.triangulation.triangles, b.triangulation.triangles, err_msg="triangles")
    for f in MESH_FIELDS:
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
    assert a.num_regions == b.num_regions


def longest_edge_keys(triangles: np.ndarray, longest: np.ndarray) -> np.ndarray:
    """`(T, 2)` sorted vertex pair of every triangle's longest edge (independent of the rotation)."""
    tris = np.asarray(triangles)
    t = np.arange(len(tris))
    a, b = tris[t, longest], tris[t, (longest + 1) % 3]
    return np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1)


def polygon_cycles(m: lepp.PolygonMesh) -> list:
    """Polygons as vertex cycles, each rotated to its smallest rotation, sorted (independent of numbering)."""
    out = []
    for poly in m:
        c = tuple(poly.tolist())
        out.append(min(c[i:] + c[:i] for i in range(len(c))))
    return sorted(out)


# --- 1. far from the origin, extreme scales -----------------------------------


@SETTINGS
@given(offset_point_sets())
def test_offset_points_match_exact_reference(pts):
    tri = lepp.Triangulation.from_points(pts)
    assert_exact(tri, analyze(tri))


@SETTINGS
@given(scaled_point_sets())
def test_scaled_points_match_exact_reference(pts):
    tri = lepp.Triangulation.from_points(pts)
    assert_exact(tri, analyze(tri))


# --- 2. exact transformations --------------------------------------------------


# the ends often: at 2^-60 float32 squared lengths are subnormal
exponents = st.one_of(st.integers(-60, 60), st.sampled_from([-60, -59, 59, 60]))


@settings(SETTINGS, max_examples=30)
@given(unit_point_sets(max_points=120), exponents)
def test_power_of_two_scaling_changes_nothing(unit, k):
    pts = distinct_not_collinear(unit)
    scaled = pts * 2.0**k
    _, tris = tg.delaunay(pts)
    base = analyze(lepp.Triangulation.from_arrays(pts, tris))
    assert_same_analysis(analyze(lepp.Triangulation.from_arrays(scaled, tris)), base)
    # end to end from the points: Triangle, labels, regions and the repair's choices
    assert_same_mesh(lepp.mesh(scaled), lepp.mesh(pts))


@SETTINGS
@given(st.data())
def test_integer_translation_changes_nothing(data):
    pts, tris = data.draw(integer_lattices())
    moved = translate_exactly(data.draw, pts)
    tri, tri_moved = lepp.Triangulation.from_arrays(pts, tris), lepp.Triangulation.from_arrays(moved, tris)
    res = analyze(tri_moved)
    assert_same_analysis(res, analyze(tri))
    assert_exact(tri_moved, res)
    assert_same_mesh(lepp.mesh(tri_moved), lepp.mesh(tri))


def mixed_triangulations():
    """Delaunay, flipped and polygon triangulations, and exact-tie lattices (ties rest on the vertex ids)."""
    lattices = tie_lattices().map(lambda pt: lepp.Triangulation.from_arrays(*pt))
    return st.one_of(sts.triangulations(max_points=150), lattices)


@SETTINGS
@given(mixed_triangulations(), sts.seeds)
def test_triangle_order_and_rotation_change_nothing(tri, seed):
    rng = np.random.default_rng(seed)
    T = tri.num_triangles
    pts, tris = np.asarray(tri.points), np.asarray(tri.triangles)
    res = analyze(tri)
    region = ref.canonical(res.region[:T])
    keys = longest_edge_keys(tris, res.longest[:T])

    # renumbered triangles: new triangle i is old triangle perm[i]
    perm = rng.permutation(T)
    got = analyze(tri.permute_triangles(perm))
    back = np.empty(T, np.int64)
    back[perm] = got.region[:T]
    np.testing.assert_array_equal(ref.canonical(back), region)
    np.testing.assert_array_equal(longest_edge_keys(tris[perm], got.longest[:T]), keys[perm])

    # vertices rotated inside each triangle (same order): half-edge 3t + j is old half-edge 3t + (j + s_t) % 3
    shift = rng.integers(0, 3, size=T)
    cols = (np.arange(3)[None, :] + shift[:, None]) % 3
    rolled = sts.rebuilt(tri, pts, np.take_along_axis(tris, cols, axis=1))  # segments kept
    got = analyze(rolled)
    np.testing.assert_array_equal(ref.canonical(got.region[:T]), region)
    np.testing.assert_array_equal(longest_edge_keys(rolled.triangles, got.longest[:T]), keys)
    old_half_edge = (3 * np.arange(T)[:, None] + cols).reshape(-1)
    np.testing.assert_array_equal(got.labels[: 3 * T], res.labels[old_half_edge])

    # both at once: the regions drawn as polygons are the same cycles of vertices
    shuffled, perm = tg.permute(tris, rng)
    both = sts.rebuilt(tri, pts, shuffled)
    got = analyze(both)
    back = np.empty(T, np.int64)
    back[perm] = got.region[:T]
    np.testing.assert_array_equal(ref.canonical(back), region)
    assert polygon_cycles(lepp.mesh(both, repair="none")) == polygon_cycles(lepp.mesh(tri, repair="none"))


# --- 3. float32 input -----------------------------------------------------------


@st.composite
def float32_point_sets(draw) -> np.ndarray:
    """float32 points: near-tie sets moved by up to `1e4` or scaled by `2^k` before rounding to float32."""
    pts = draw(unit_point_sets())
    if draw(st.booleans()):
        pts = pts * 10.0 ** draw(st.floats(-2, 2)) + np.array([draw(offsets(1e4)), draw(offsets(1e4))])
    else:
        pts = pts * 2.0 ** draw(st.integers(-60, 60))
    return distinct_not_collinear(pts.astype(np.float32))


@SETTINGS
@given(float32_point_sets())
def test_float32_input_is_its_float64_widening(pts32):
    wide = pts32.astype(np.float64)  # exact
    _, tris = tg.delaunay(wide)
    tri32, tri64 = lepp.Triangulation.from_arrays(pts32, tris), lepp.Triangulation.from_arrays(wide, tris)
    res32, res64 = analyze(tri32), analyze(tri64)
    assert_exact(tri64, res64)
    assert_exact(tri64, res32)
    assert_same_analysis(res32, res64)
    m32, m64 = lepp.mesh(tri32, repair="none"), lepp.mesh(tri64, repair="none")
    assert_same_mesh(m32, m64)


# --- 4. exact ties everywhere ----------------------------------------------------


def tie_count(pts: np.ndarray, tris: np.ndarray) -> int:
    """Triangles whose two longest edges have exactly equal squared lengths (Fractions)."""
    p = [(Fraction(float(x)), Fraction(float(y))) for x, y in np.asarray(pts).tolist()]
    n = 0
    for tri in np.asarray(tris).tolist():
        l2 = sorted((p[b][0] - p[a][0]) ** 2 + (p[b][1] - p[a][1]) ** 2 for a, b in zip(tri, tri[1:] + tri[:1]))
        n += l2[1] == l2[2]
    return n


@SETTINGS
@given(st.data())
def test_exact_tie_lattices_match_reference(data):
    pts, tris = data.draw(tie_lattices())
    assert tie_count(pts, tris) == len(tris)  # the generator does tie every triangle
    pts = translate_exactly(data.draw, pts) * 2.0 ** data.draw(st.integers(-60, 60))
    assert tie_count(pts, tris) == len(tris)
    shuffled, _ = tg.permute(tris, np.random.default_rng(data.draw(sts.seeds)))
    tri = lepp.Triangulation.from_arrays(pts, shuffled)
    assert_exact(tri, analyze(tri))
    m = lepp.mesh(tri, repair="none")
    T = tri.num_triangles
    np.testing.assert_array_equal(ref.canonical(m.region_of_triangle[:T]), ref.exact_regions(tri.points, tri.triangles))
    np.testing.assert_array_equal(m.labels[: 3 * T], ref.exact_labels(tri.points, tri.triangles))


# --- the generators do reach the cases the properties are about --------------------


def test_generators_reach_float32_disagreements():
    """On these inputs a float32 longest edge differs from the exact one: the properties above can fail."""
    rng = np.random.default_rng(0)
    far = tg.uniform_points(rng, 100) * 1e-3 + 1e7
    for pts in (near_hex_points(rng, 100, True, 1e-10), near_hex_points(rng, 100, False, 0.0), far):
        _, tris = tg.delaunay(pts)
        assert (ref.longest(pts.astype(np.float32), tris) != ref.exact_longest(pts, tris)).any()
    pts, tris = tg.hex_lattice(8, exact_ties=True)
    assert tie_count(pts, tris) == len(tris)
    pts, tris = int_hex_lattice(6, 5)
    assert tie_count(pts, tris) == len(tris)
