"""Exact topology decisions (lepp.analysis.longest_edges_exact): against a `fractions.Fraction` reference, at every scale.

The reference (`reference.exact_longest`) decides every triangle's longest
edge from the exact rational values of the float64 coordinates; lepp must agree on every triangle, in
both JAX modes (the conftest's `--x64` pass, and the other mode locally).
"""

from fractions import Fraction

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import lepp.triangulation
from lepp.analysis import filter_frame
from lepp.kernels import certified_longest
from reference import exact_longest
from triangulations import hex_lattice, uniform_points


def _rotated(points, angle):
    c, s = np.cos(angle), np.sin(angle)
    return points @ np.array([[c, -s], [s, c]])


def _near_tie_triangles(rng, n=300):
    """Isosceles triangles whose two long sides differ by 0, 1 or 2 ulps of a coordinate."""
    pts, tris = [], []
    for i in range(n):
        o = rng.random(2) * 10.0 ** rng.integers(-3, 7)
        w = 10.0 ** rng.integers(-3, 3)
        apex = o + [0.5 * w, 3 * w]
        a, b = o.copy(), o + [w, 0]
        b[0] = np.nextafter(b[0], np.inf) if i % 3 == 1 else b[0]
        b[1] = np.nextafter(np.nextafter(b[1], -np.inf), -np.inf) if i % 3 == 2 else b[1]
        pts += [a, b, apex]
        tris.append([3 * i, 3 * i + 1, 3 * i + 2])
    return np.array(pts), np.array(tris)


CASES = {
    "uniform": lambda rng: uniform_points(rng, 600),
    "offset 4e6, 1 m": lambda rng: 4e6 + uniform_points(rng, 600),
    "utm 1 km": lambda rng: np.array([5e5, 4e6]) + 1000 * uniform_points(rng, 600),
    "hex lattice": lambda rng: hex_lattice(20)[0],
    "rotated hex lattice": lambda rng: _rotated(hex_lattice(20)[0], 0.3),
    "integer lattice + 1e7": lambda rng: 1e7 + np.stack(np.meshgrid(np.arange(25), np.arange(25)), -1).reshape(-1, 2),
    "scale 1e-300": lambda rng: 1e-300 * uniform_points(rng, 300),
    "scale 1e156": lambda rng: 1e156 * uniform_points(rng, 300),
    "scale 1.7e308": lambda rng: 1.7e308 * uniform_points(rng, 300),
}


@pytest.mark.parametrize("name", list(CASES))
def test_longest_edges_equal_the_exact_reference(name):
    rng = np.random.default_rng(11)
    pts = CASES[name](rng)
    tri = lepp.Triangulation.from_points(pts)
    got = lepp.longest_edges_exact(tri.points, tri.triangles)
    np.testing.assert_array_equal(got, exact_longest(tri.points, tri.triangles))
    # and the mesh uses exactly these
    m = lepp.analyze(tri)
    np.testing.assert_array_equal(m.longest, got)


def test_near_ties_of_one_ulp_are_decided_exactly():
    pts, tris = _near_tie_triangles(np.random.default_rng(5))
    got = lepp.longest_edges_exact(pts, tris)
    ref = exact_longest(pts, tris)
    np.testing.assert_array_equal(got, ref)
    assert len(set(ref.tolist())) > 1  # ties and both sides of them occur


def test_the_float32_filter_flags_every_triangle_it_could_get_wrong():
    """Where the certified float32 answer is not flagged uncertain it equals the exact one."""
    rng = np.random.default_rng(2)
    for pts in (CASES["offset 4e6, 1 m"](rng), CASES["hex lattice"](rng), _near_tie_triangles(rng)[0]):
        tris = (lepp.Triangulation.from_points(pts).triangles if pts.shape[0] != 900
                else np.arange(900).reshape(-1, 3))
        frame, delta = filter_frame(pts)
        longest, uncertain = certified_longest(jnp.asarray(frame), jnp.asarray(tris), np.float32(delta))
        certain = ~np.asarray(uncertain)
        ref = exact_longest(pts, tris)
        np.testing.assert_array_equal(np.asarray(longest)[certain], ref[certain])
        # and the filter is not vacuous: most triangles of generic input are certain
        if pts.shape[0] == 600:
            assert certain.mean() > 0.5


def test_the_same_decisions_in_both_jax_modes():
    rng = np.random.default_rng(4)
    pts = 4e6 + uniform_points(rng, 500)
    tri = lepp.Triangulation.from_points(pts)
    out = []
    for mode in (False, True):
        with jax.enable_x64(mode):
            out.append(lepp.mesh(tri))
    for f in ("offsets", "vertices", "half_edges", "polygon_of_triangle", "region_of_triangle"):
        np.testing.assert_array_equal(getattr(out[0], f), getattr(out[1], f))


@pytest.mark.parametrize("k", [-1000, -60, -1, 3, 60, 1000])
def test_power_of_two_scaling_changes_nothing(k):
    pts = uniform_points(np.random.default_rng(9), 400)
    a, b = lepp.mesh(pts), lepp.mesh(np.ldexp(pts, k))
    np.testing.assert_array_equal(a.triangulation.triangles, b.triangulation.triangles)
    for f in ("offsets", "vertices", "half_edges", "polygon_of_triangle", "tips"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


@pytest.mark.parametrize("exponent", [-300, -200, -100, -20, 0, 20, 100, 200, 300, 308])
def test_scale_sweep_meshes_correctly(exponent):
    """Points x 10^e (not a power of two): no crash, and the exact regions of those coordinates."""
    pts = uniform_points(np.random.default_rng(3), 300) * 10.0**exponent
    m = lepp.mesh(pts)
    tri = m.triangulation
    np.testing.assert_array_equal(lepp.longest_edges_exact(tri.points, tri.triangles),
                                  exact_longest(tri.points, tri.triangles))
    assert m.polygon_of_triangle.min() >= 0 and np.bincount(m.polygon_of_triangle).min() >= 1
    # every polygon is simple and the areas tile the domain, in normalised units
    unit = lepp.triangulation.normalized_points(tri.points)
    scaled = lepp.mesh(lepp.Triangulation.from_arrays(unit, tri.triangles))
    np.testing.assert_array_equal(scaled.offsets, m.offsets)
    np.testing.assert_array_equal(scaled.vertices, m.vertices)
    assert (scaled.areas() > 0).all()


def test_a_dynamic_range_beyond_the_limit_is_refused_in_one_line():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1e-200, 0.5]])
    with pytest.raises(ValueError, match=r"orders of magnitude.*2\^120"):
        lepp.mesh(pts)
    # within the limit (and with exact zeros) it meshes
    lepp.mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1e-30, 0.5]]))


def test_nearly_collinear_triangles_of_a_rotated_lattice_keep_their_exact_orientation():
    pts = _rotated(hex_lattice(12)[0], 0.3)
    tri = lepp.Triangulation.from_points(pts)  # float64 gives some of these triangles zero area
    x, y = np.asarray(tri.points)[:, 0][tri.triangles], np.asarray(tri.points)[:, 1][tri.triangles]
    f = [[Fraction(float(v)) for v in row] for row in np.concatenate([x, y], 1)]
    det = [(r[1] - r[0]) * (r[5] - r[3]) - (r[4] - r[3]) * (r[2] - r[0]) for r in f]
    assert all(d > 0 for d in det)


def test_pslg_domains_at_extreme_scales_scale_exactly():
    """Triangle runs on normalised coordinates: a power-of-two copy of a domain gives the same mesh."""
    from lepp.io import triangulate_pslg

    sq = {"vertices": np.array([[0, 0], [3, 0], [3, 3], [0, 3], [1, 1], [2, 1], [2, 2], [1, 2.0]]),
          "segments": np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]]),
          "holes": np.array([[1.5, 1.5]])}
    base = triangulate_pslg(sq, max_area=0.05, min_angle=25).triangulation
    for k in (-900, 500, 1000):  # 2^500 ~ 3e150: Triangle itself crashed near 1e156
        d = dict(sq, vertices=np.ldexp(sq["vertices"], k), holes=np.ldexp(sq["holes"], k))
        t = triangulate_pslg(d, max_area=np.ldexp(0.05, 2 * k) if abs(k) < 500 else None,
                             min_angle=25).triangulation
        if abs(k) < 500:
            np.testing.assert_array_equal(np.asarray(t.points), np.ldexp(np.asarray(base.points), k))
            np.testing.assert_array_equal(t.triangles, base.triangles)
        assert t.num_triangles > 8


def test_max_area_with_an_exponent_reaches_triangle():
    """`max_area=1e-5` was written as `a1.0000000000000001e-05`, which Triangle reads as 1."""
    from lepp.io import triangulate_pslg

    sq = {"vertices": np.array([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]]),
          "segments": np.array([[0, 1], [1, 2], [2, 3], [3, 0]])}
    t = triangulate_pslg(sq, max_area=1e-5).triangulation
    assert t.num_triangles >= 0.01 / 1e-5
