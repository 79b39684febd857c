"""Every kernel against the plain NumPy/Python reference (tests/reference.py), plus exact oracles.

Triangulations are padded to power-of-two buckets (`triangulations.padded`), so
each kernel compiles once per bucket; results on real triangles must not
depend on the padding.
"""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import lepp.kernels
import reference as ref
import triangulations as tg
from precision import approx, assert_close

SIZES = [12, 100, 400]


@functools.lru_cache(maxsize=None)
def case(kind: str, n: int, dtype=np.float64):
    """(unpadded Triangulation, padded Triangulation) for a named test triangulation."""
    rng = np.random.default_rng(1000 + n)
    pts, tris = tg.delaunay(tg.uniform_points(rng, n))
    if kind == "flipped":
        tris = tg.random_flips(pts, tris, rng, num_flips=2 * len(tris))
    elif kind != "delaunay":
        raise ValueError(kind)
    tri = lepp.Triangulation.from_arrays(pts.astype(dtype), tris)
    return tri, tg.padded(tri)


CASES = [("delaunay", n) for n in SIZES] + [("flipped", 100)]


def run_kernels(p: lepp.Triangulation):
    """All kernels on a (padded) triangulation, as NumPy arrays."""
    pts, tris = jnp.asarray(p.points), jnp.asarray(p.triangles)
    twins = jnp.asarray(p.twins)
    # the pipeline's decision (exact, host); the jittable kernel decides in the points' dtype
    longest = jnp.asarray(lepp.longest_edges_exact(p.points, p.triangles))
    plain = lepp.kernels.longest_edges(pts, tris)
    labels = lepp.kernels.edge_labels(longest, twins)
    reg = lepp.kernels.find_regions(longest, twins, jnp.asarray(p.valid))
    counts, verr = lepp.kernels.region_vertex_counts(pts, tris, twins, labels, reg.region)
    start, ferr = lepp.kernels.fan_starts(twins, lepp.kernels.is_frontier(labels))
    out = dict(
        longest=longest,
        plain_longest=plain,
        labels=labels,
        parent=reg.parent,  # the same links as lepp.kernels.region_parents (compared with the reference below)
        region=reg.region,
        root=reg.root,
        num_regions=reg.num_regions,
        region_error=reg.error,
        area=lepp.kernels.region_areas(pts, tris, reg.region),
        perimeter=lepp.kernels.region_perimeters(pts, tris, labels, reg.region),
        num_triangles=lepp.kernels.region_triangle_counts(reg.region),
        num_vertices=counts,
        vertex_error=verr,
        fan_start=start,
        fan_error=ferr,
    )
    return {k: np.asarray(v) for k, v in out.items()}


@pytest.mark.parametrize("kind,n", CASES)
def test_labels_and_regions_match_reference(kind, n):
    tri, p = case(kind, n)
    T, Tp = tri.num_triangles, p.num_triangles
    assert Tp > T or n == 12  # the padding is exercised
    k = run_kernels(p)
    pts, tris = tri.points, tri.triangles

    assert k["longest"].dtype == np.int32 and k["longest"].shape == (Tp,)
    np.testing.assert_array_equal(k["longest"][:T], ref.longest(pts, tris))
    # generic points have no near-ties: the plain kernel agrees in either dtype
    assert k["plain_longest"].dtype == np.int32
    np.testing.assert_array_equal(k["plain_longest"][:T], ref.longest(pts, tris))

    assert k["labels"].dtype == np.int8 and k["labels"].shape == (3 * Tp,)
    lab = ref.labels(pts, tris)
    np.testing.assert_array_equal(k["labels"][: 3 * T], lab)

    np.testing.assert_array_equal(k["parent"][:T], ref.parents(pts, tris))

    assert k["region_error"] == 0
    assert k["region"].dtype == np.int32 and k["root"].dtype == np.int32
    np.testing.assert_array_equal(ref.canonical(k["region"][:T]), ref.canonical(ref.regions(pts, tris)))
    # exact numbering: regions in increasing order of their root triangle
    by_root, roots = ref.regions_by_root(pts, tris)
    np.testing.assert_array_equal(k["region"][:T], by_root)
    np.testing.assert_array_equal(k["root"][:T], ref.roots(pts, tris))
    assert int(k["num_regions"]) == len(roots)
    assert (k["region"][T:] == Tp).all()  # padding triangles are in no region


@pytest.mark.parametrize("kind,n", CASES)
def test_reductions_match_reference(kind, n):
    tri, p = case(kind, n)
    T, Tp = tri.num_triangles, p.num_triangles
    k = run_kernels(p)
    region = k["region"][:T]
    R = int(k["num_regions"])
    area, perim, ntri, nver = ref.region_stats(tri.points, tri.triangles, region, ref.labels(tri.points, tri.triangles))
    for name in ("area", "perimeter", "num_triangles", "num_vertices"):
        assert k[name].shape == (Tp,)
        assert (k[name][R:] == 0).all(), f"{name}: slots past num_regions must be zero"
    want = jax.dtypes.canonicalize_dtype(np.float64)  # float64 points: float32 results with x64 off
    assert k["area"].dtype == want and k["perimeter"].dtype == want
    assert k["num_triangles"].dtype == np.int32 and k["num_vertices"].dtype == np.int32
    assert_close(k["area"][:R], area, rtol=1e-12, atol=1e-15)
    assert_close(k["perimeter"][:R], perim, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(k["num_triangles"][:R], ntri)
    np.testing.assert_array_equal(k["num_vertices"][:R], nver)
    assert k["vertex_error"] == 0
    assert k["area"].sum() == approx(k["area"], tri.area(), rel=1e-12)


@pytest.mark.parametrize("kind,n", CASES)
def test_fan_starts_match_reference(kind, n):
    tri, p = case(kind, n)
    T = tri.num_triangles
    k = run_kernels(p)
    assert k["fan_error"] == 0
    assert k["fan_start"].dtype == np.int32
    np.testing.assert_array_equal(k["fan_start"][: 3 * T], ref.fan_starts(tri.triangles, k["labels"][: 3 * T]))


@pytest.mark.parametrize("n", SIZES)
def test_analyze_matches_reference(n):
    tri, p = case("delaunay", n)
    T = tri.num_triangles
    res = lepp.analyze(p)
    lab = ref.labels(tri.points, tri.triangles)
    by_root, roots = ref.regions_by_root(tri.points, tri.triangles)
    np.testing.assert_array_equal(res.labels[: 3 * T], lab)
    np.testing.assert_array_equal(res.region[:T], by_root)
    np.testing.assert_array_equal(res.root, roots)
    area, perim, ntri, nver = ref.region_stats(tri.points, tri.triangles, by_root, lab)
    assert_close(res.area, area, rtol=1e-12, atol=1e-15)
    assert_close(res.perimeter, perim, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(res.num_triangles, ntri)
    np.testing.assert_array_equal(res.num_vertices, nver)


def test_float32_in_float32_out():
    tri, p = case("delaunay", 100, np.float32)
    T = tri.num_triangles
    assert p.points.dtype == np.float32
    k = run_kernels(p)
    assert k["area"].dtype == np.float32 and k["perimeter"].dtype == np.float32
    for name in ("longest", "region", "root", "num_triangles", "num_vertices", "fan_start"):
        assert k[name].dtype == np.int32, name
    # the reference computes in float32 too on float32 points, so the labels agree exactly
    lab = ref.labels(tri.points, tri.triangles)
    np.testing.assert_array_equal(k["labels"][: 3 * T], lab)
    by_root, _ = ref.regions_by_root(tri.points, tri.triangles)
    np.testing.assert_array_equal(k["region"][:T], by_root)
    R = int(k["num_regions"])
    area, perim, ntri, nver = ref.region_stats(tri.points, tri.triangles, by_root, lab)
    np.testing.assert_allclose(k["area"][:R], area, rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(k["perimeter"][:R], perim, rtol=1e-5)
    np.testing.assert_array_equal(k["num_vertices"][:R], nver)
    res = lepp.analyze(p)
    assert res.area.dtype == np.float32 and res.perimeter.dtype == np.float32


# --- exact oracles ---------------------------------------------------------


@pytest.mark.parametrize("diagonals", ["same", "alternate", "random"])
@pytest.mark.parametrize("n", [5, 12])
def test_structured_grid_one_region_per_square(n, diagonals):
    pts, tris = tg.structured_grid(n, diagonals, rng=np.random.default_rng(n))
    tri = lepp.Triangulation.from_arrays(pts, tris)
    p = tg.padded(tri)
    T = tri.num_triangles
    k = run_kernels(p)
    res = lepp.analyze(p)
    squares = (n - 1) ** 2
    assert int(k["num_regions"]) == res.num_regions == squares
    region = k["region"][:T]
    # square s holds triangles 2s, 2s+1: one region per square, all distinct
    np.testing.assert_array_equal(region[0::2], region[1::2])
    assert len(np.unique(region[0::2])) == squares
    np.testing.assert_array_equal(res.num_triangles, 2)
    np.testing.assert_array_equal(res.num_vertices, 4)
    np.testing.assert_allclose(res.area, 1.0, rtol=1e-15)
    np.testing.assert_allclose(res.perimeter, 4.0, rtol=1e-15)
    # labels: the diagonals are terminal, every other edge frontier, no boundary terminal
    lab = k["labels"][: 3 * T]
    assert (lab == lepp.kernels.EdgeLabel.TERMINAL).sum() == 2 * squares
    assert (lab == lepp.kernels.EdgeLabel.INTERNAL).sum() == 0
    assert (lab == lepp.kernels.EdgeLabel.BOUNDARY_TERMINAL).sum() == 0
    # no barrier edges: no frontier edge has both sides in the same region
    tw = np.asarray(tri.twins)
    fr = np.flatnonzero(np.isin(lab, (lepp.kernels.EdgeLabel.FRONTIER, lepp.kernels.EdgeLabel.BOUNDARY_TERMINAL)) & (tw < 3 * T))
    assert fr.size == 4 * (n - 1) * (n - 2)  # interior grid edges, both sides
    assert (region[fr // 3] != region[tw[fr] // 3]).all()


def directed_labels(triangles, labels):
    """dict (origin, target) -> label: independent of triangle order and vertex rotation."""
    tris = np.asarray(triangles)
    o, t = tris.reshape(-1), np.roll(tris, -1, axis=1).reshape(-1)
    return dict(zip(zip(o.tolist(), t.tolist()), np.asarray(labels).tolist()))


@pytest.mark.parametrize("exact_ties", [True, False])
def test_hex_lattice_independent_of_triangle_order_and_rotation(exact_ties):
    pts, tris = tg.hex_lattice(12, 10, exact_ties=exact_ties)
    if exact_ties:  # the lattice is full of exact ties: two slanted edges per triangle
        d = pts[np.roll(tris, -1, axis=1)] - pts[tris]
        l2 = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
        assert ((l2 == l2.max(axis=1, keepdims=True)).sum(axis=1) == 2).all()
    base = lepp.Triangulation.from_arrays(pts, tris)
    T = base.num_triangles
    kb = run_kernels(tg.padded(base))
    region0 = kb["region"][:T]
    np.testing.assert_array_equal(ref.canonical(region0), ref.canonical(ref.regions(pts, tris)))
    labels0 = directed_labels(tris, kb["labels"][: 3 * T])
    area0 = kb["area"][region0]
    rng = np.random.default_rng(0)
    for _ in range(4):
        new, perm = tg.permute(tris, rng)
        tri = lepp.Triangulation.from_arrays(pts, new)
        k = run_kernels(tg.padded(tri))
        back = np.empty(T, dtype=np.int64)
        back[perm] = k["region"][:T]
        np.testing.assert_array_equal(ref.canonical(back), ref.canonical(region0))
        assert directed_labels(new, k["labels"][: 3 * T]) == labels0
        assert int(k["num_regions"]) == int(kb["num_regions"])
        # per-triangle region area, mapped back
        a = np.empty(T, k["area"].dtype)
        a[perm] = k["area"][k["region"][:T]]
        assert_close(a, area0, rtol=1e-12, ulps=64)  # float32: sums of ~50 triangles in another order


# --- gradients -------------------------------------------------------------


def central_differences(f, x, eps):
    g = np.zeros_like(x)
    for idx in np.ndindex(*x.shape):
        xp, xm = x.copy(), x.copy()
        xp[idx] += eps
        xm[idx] -= eps
        g[idx] = (f(xp) - f(xm)) / (2 * eps)
    return g


@pytest.mark.x64_only  # float64 gradients, finite differences with step 1e-6
@pytest.mark.parametrize("quantity", ["area", "perimeter"])
def test_grad_matches_finite_differences(quantity):
    tri, p = case("delaunay", 12)
    res = lepp.analyze(p)
    tris = jnp.asarray(p.triangles)
    region = jnp.asarray(res.region)
    labels = jnp.asarray(res.labels)
    w = jnp.asarray(np.random.default_rng(3).standard_normal(p.num_triangles))

    if quantity == "area":
        def f(points):
            return jnp.sum(w * lepp.kernels.region_areas(points, tris, region) ** 2)
    else:
        def f(points):
            return jnp.sum(w * lepp.kernels.region_perimeters(points, tris, labels, region))

    x = np.asarray(p.points, dtype=np.float64)
    g = np.asarray(jax.grad(f)(jnp.asarray(x)))
    assert g.dtype == np.float64 and np.isfinite(g).all()
    fd = central_differences(lambda y: float(jax.jit(f)(jnp.asarray(y))), x, 1e-6)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-8)
    V = tri.num_points
    # padding points (copies of point 0) are only used by padding triangles: zero gradient
    np.testing.assert_array_equal(g[V:], 0.0)
    assert np.abs(g[:V]).max() > 0


# --- pointer jumping and error codes ---------------------------------------

first_marked = jax.jit(lepp.kernels.first_marked, static_argnames="rounds")


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 64, 65, 1000])
def test_first_marked_long_chain_default_cap(n):
    succ = jnp.asarray(np.minimum(np.arange(n) + 1, n - 1), dtype=jnp.int32)
    marked = jnp.asarray(np.arange(n) == n - 1)
    first, err = first_marked(succ, marked)
    assert int(err) == 0
    np.testing.assert_array_equal(first, n - 1)


def test_first_marked_round_cap_too_small_sets_error():
    n = 100
    succ = jnp.asarray(np.minimum(np.arange(n) + 1, n - 1), dtype=jnp.int32)
    marked = jnp.asarray(np.arange(n) == n - 1)
    first, err = first_marked(succ, marked, rounds=1)  # inside jit: no exception
    assert int(err) == lepp.kernels.NOT_CONVERGED
    first, err = first_marked(succ, marked, rounds=7)  # 2^7 >= 99 steps
    assert int(err) == 0
    first, err = first_marked(succ, marked, rounds=6)
    assert int(err) == lepp.kernels.NOT_CONVERGED


def test_first_marked_cycle_sets_error():
    n = 50
    succ = jnp.asarray((np.arange(n) + 1) % n, dtype=jnp.int32)
    _, err = first_marked(succ, jnp.zeros(n, bool))
    assert int(err) == lepp.kernels.NOT_CONVERGED
    # a cycle with one marked element converges
    first, err = first_marked(succ, jnp.asarray(np.arange(n) == 7))
    assert int(err) == 0
    np.testing.assert_array_equal(first, 7)


def test_first_marked_random_forest_matches_reference():
    rng = np.random.default_rng(5)
    n = 500
    # random forest: succ[i] > i except for marked roots and a few self-loops
    succ = np.array([rng.integers(i + 1, n) if i < n - 1 else i for i in range(n)])
    marked = rng.random(n) < 0.1
    marked[-1] = True
    first, err = first_marked(jnp.asarray(succ, jnp.int32), jnp.asarray(marked))
    assert int(err) == 0
    np.testing.assert_array_equal(first, ref.first_marked(succ, marked))
    # an unmarked self-loop is a cycle: error, and the others still right
    marked[-1] = False
    expected = ref.first_marked(succ, marked)
    first, err = first_marked(jnp.asarray(succ, jnp.int32), jnp.asarray(marked))
    assert int(err) == lepp.kernels.NOT_CONVERGED
    ok = [i for i, e in enumerate(expected) if e is not None]
    np.testing.assert_array_equal(np.asarray(first)[ok], np.asarray(expected)[ok])


def test_corrupt_twins_give_error_codes_not_hangs():
    # three triangles whose longest-edge neighbours form a cycle (impossible in a real
    # triangulation: the strict edge order forbids it)
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    tris = np.array([[0, 1, 2]] * 3, dtype=np.int32)
    longest = jnp.zeros(3, jnp.int32)
    twins = np.full(9, 9, dtype=np.int32)
    twins[[0, 3, 6]] = [3, 6, 0]
    reg = jax.jit(lepp.kernels.find_regions)(longest, jnp.asarray(twins), jnp.ones(3, bool))
    assert int(reg.error) == lepp.kernels.NOT_CONVERGED
    bad = lepp.Triangulation(pts, tris, twins, np.ones(3, bool), np.zeros(9, bool))
    with pytest.raises(lepp.KernelError, match="region analysis: corrupt twins"):  # exact longest edges: no cycle
        lepp.analyze(bad)
    # fans around an interior vertex with no frontier edge at all
    square = lepp.Triangulation.from_arrays(
        [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    )
    tw = jnp.asarray(square.twins)
    _, err = lepp.kernels.fan_starts(tw, tw >= tw.shape[0])  # only boundary edges frontier
    assert int(err) == lepp.errors.ErrorCode.FAN_NOT_CLOSED
