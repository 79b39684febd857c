"""Differentiable per-group geometry (lepp.kernels._geometry) against NumPy shoelace references.

References here are written independently of the kernels: the polygon
(shoelace) formulas for area, centroid and second moments applied to every
triangle as a closed 3-gon and summed per group, or to the vertex loops of
the polygons of `lepp.mesh`; the kernels use the symmetric vertex formulas
instead. The structured grid is an exact oracle (every square is one region).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import lepp.kernels
import lepp.triangulation
import triangulations as gen
from precision import assert_close


def shoelace_integrals(poly):
    """`[A, ∫x, ∫y, ∫y², ∫x², ∫xy]` of a closed polygon by the shoelace (Green) formulas."""
    p = np.asarray(poly, dtype=np.float64)
    x0, y0 = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    cr = x0 * y1 - x1 * y0
    return np.array([
        cr.sum() / 2,
        ((x0 + x1) * cr).sum() / 6,
        ((y0 + y1) * cr).sum() / 6,
        ((y0 * y0 + y0 * y1 + y1 * y1) * cr).sum() / 12,
        ((x0 * x0 + x0 * x1 + x1 * x1) * cr).sum() / 12,
        ((x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * cr).sum() / 24,
    ])


def derived(I, perim):
    """Area, centroid, perimeter, moments about origin and centroid from summed integrals `(G, 6)`."""
    A = I[:, 0]
    nz = A != 0
    cx = np.where(nz, I[:, 1] / np.where(nz, A, 1), 0)
    cy = np.where(nz, I[:, 2] / np.where(nz, A, 1), 0)
    origin = I[:, 3:6]
    central = np.stack([I[:, 3] - A * cy**2, I[:, 4] - A * cx**2, I[:, 5] - A * cx * cy], axis=1)
    return A, np.stack([cx, cy], axis=1), perim, origin, central


def shoelace_reference(points, triangles, group, boundary, G):
    """Per-group values: every triangle as a closed 3-gon, integrals summed per group."""
    p = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles)
    I, perim = np.zeros((G, 6)), np.zeros(G)
    for t in np.flatnonzero((group >= 0) & (group < G)):
        I[group[t]] += shoelace_integrals(p[tris[t]])
        for j in range(3):
            if boundary[3 * t + j]:
                perim[group[t]] += np.hypot(*(p[tris[t, (j + 1) % 3]] - p[tris[t, j]]))
    return derived(I, perim)


def polygon_reference(polys):
    """Per-polygon values from the vertex loops themselves."""
    I = np.array([shoelace_integrals(q) for q in polys])
    perim = np.array([np.hypot(*(np.roll(q, -1, axis=0) - q).T).sum() for q in polys])
    return derived(I, perim)


def fd_jacobian(f, x, eps=1e-6):
    """Central finite-difference Jacobian of `f` (returns `f(x).shape + x.shape`)."""
    x = np.asarray(x, dtype=np.float64)
    cols = []
    for idx in np.ndindex(*x.shape):
        xp, xm = x.copy(), x.copy()
        xp[idx] += eps
        xm[idx] -= eps
        cols.append((np.asarray(f(xp)) - np.asarray(f(xm))) / (2 * eps))
    out = np.stack(cols, axis=-1)
    return out.reshape(out.shape[:-1] + x.shape)


@pytest.fixture(scope="module")
def delaunay_case():
    rng = np.random.default_rng(11)
    pts = gen.uniform_points(rng, 24) * np.array([2.0, 1.0]) + np.array([3.0, -1.0])  # off the origin
    tri = gen.padded(lepp.Triangulation.from_points(pts))
    res = lepp.analyze(tri)
    assert tri.num_points > 24  # padded: rows 24: are unused copies of point 0
    return tri, res


def test_grid_oracle_every_square_is_a_region():
    n, h = 5, 0.5
    pts, tris = gen.structured_grid(n)
    tri = gen.padded(lepp.Triangulation.from_arrays(pts * h, tris))
    res = lepp.analyze(tri)
    G = 64
    geo = lepp.kernels.group_geometry(tri.points, tri.triangles, jnp.asarray(res.region),
                                      lepp.kernels.is_frontier(jnp.asarray(res.labels)), num_groups=G)
    R = (n - 1) ** 2
    assert res.num_regions == R
    assert_close(geo.area[:R], h * h, rtol=1e-12)
    assert_close(geo.perimeter[:R], 4 * h, rtol=1e-12)
    assert_close(geo.central_moments[:R], np.tile([h**4 / 12, h**4 / 12, 0.0], (R, 1)), atol=1e-14,
                 scale=h**4)
    # region r is square s = i (n-1) + j with triangles 2s, 2s+1 (lower-left corner (i, j) h)
    first_tri = np.asarray(res.root)
    sq = first_tri // 2
    corner = np.stack([sq // (n - 1), sq % (n - 1)], axis=1) * h
    c = corner + h / 2
    assert_close(geo.centroid[:R], c, rtol=1e-12)
    origin = np.stack([h**4 / 12 + h**2 * c[:, 1] ** 2, h**4 / 12 + h**2 * c[:, 0] ** 2,
                       h**2 * c[:, 0] * c[:, 1]], axis=1)
    assert_close(geo.moments[:R], origin, rtol=1e-12)
    # empty capacity slots stay zero
    assert not np.any(np.asarray(geo.area[R:])) and not np.any(np.asarray(geo.centroid[R:]))


@pytest.mark.parametrize("grouping", ["regions", "random"])
def test_values_match_shoelace_reference(delaunay_case, grouping):
    tri, res = delaunay_case
    T = tri.num_triangles
    rng = np.random.default_rng(5)
    if grouping == "regions":
        group = res.region
        boundary = np.asarray(lepp.kernels.is_frontier(jnp.asarray(res.labels)))
    else:  # arbitrary grouping (as polygons will be), some ids out of range, padding dropped
        group = np.where(tri.valid, rng.integers(-1, 9, size=T), T).astype(np.int32)
        boundary = np.asarray(lepp.kernels.group_boundary(jnp.asarray(tri.twins), jnp.asarray(group)))
    G = 8
    geo = lepp.kernels.group_geometry(tri.points, tri.triangles, jnp.asarray(group), jnp.asarray(boundary),
                                      num_groups=G)
    area, cen, per, mom, cmom = shoelace_reference(tri.points, tri.triangles, group, boundary, G)
    assert_close(geo.area, area, rtol=1e-12, atol=1e-15)
    assert_close(geo.centroid, cen, rtol=1e-12, atol=1e-14)
    assert_close(geo.perimeter, per, rtol=1e-12, atol=1e-15)
    assert_close(geo.moments, mom, rtol=1e-11, atol=1e-13)
    assert_close(geo.central_moments, cmom, rtol=1e-9, atol=1e-13)
    # the individual functions agree with the bundle
    np.testing.assert_array_equal(lepp.kernels.group_areas(tri.points, tri.triangles, group, G), geo.area)
    np.testing.assert_array_equal(
        lepp.kernels.group_second_moments(tri.points, tri.triangles, group, G, about="centroid"),
        geo.central_moments)


def test_polygons_of_a_mesh_match_polygon_shoelace():
    """Grouping by `PolygonMesh.polygon_of_triangle` with its `frontier`: every polygon's
    geometry equals the shoelace formulas over its CSR vertex loop."""
    rng = np.random.default_rng(1)
    tri = gen.padded(lepp.Triangulation.from_points(gen.uniform_points(rng, 80) * 3 - 1))
    m = lepp.mesh(tri)
    P = m.num_polygons
    G = lepp.triangulation.bucket_size(P)
    geo = lepp.kernels.group_geometry(tri.points, tri.triangles, jnp.asarray(m.polygon_of_triangle),
                                      jnp.asarray(m.frontier), num_groups=G)
    area, cen, per, mom, cmom = polygon_reference(
        [m.points[m.vertices[m.offsets[i]: m.offsets[i + 1]]] for i in range(P)])
    assert_close(geo.area[:P], area, rtol=1e-12)
    assert_close(geo.centroid[:P], cen, rtol=1e-11, atol=1e-13)
    assert_close(geo.perimeter[:P], per, rtol=1e-12)
    assert_close(geo.moments[:P], mom, rtol=1e-11, atol=1e-13)
    assert_close(geo.central_moments[:P], cmom, rtol=1e-9, atol=1e-13)
    # polygons are simple: their borders between groups are exactly the frontier
    # (no barrier edge is left after repair)
    np.testing.assert_array_equal(
        np.asarray(lepp.kernels.group_boundary(jnp.asarray(tri.twins), jnp.asarray(m.polygon_of_triangle)))[
            np.repeat(tri.valid, 3)], m.frontier[np.repeat(tri.valid, 3)])


def test_group_boundary_against_python():
    rng = np.random.default_rng(2)
    tri = gen.padded(lepp.Triangulation.from_points(gen.uniform_points(rng, 30)))
    group = np.where(tri.valid, rng.integers(0, 4, tri.num_triangles), tri.num_triangles).astype(np.int32)
    got = np.asarray(lepp.kernels.group_boundary(jnp.asarray(tri.twins), jnp.asarray(group)))
    nh = 3 * tri.num_triangles
    want = [tw == nh or group[tw // 3] != group[h // 3] for h, tw in enumerate(tri.twins.tolist())]
    np.testing.assert_array_equal(got, want)


def test_bad_about_raises():
    with pytest.raises(ValueError, match="about"):
        lepp.kernels.group_second_moments(jnp.zeros((3, 2)), jnp.zeros((1, 3), jnp.int32),
                                          jnp.zeros(1, jnp.int32), 1, about="corner")


def _objective(tri, group, boundary, G, w):
    tris = jnp.asarray(tri.triangles)

    def f(points):
        geo = lepp.kernels.group_geometry(points, tris, group, boundary, num_groups=G)
        return (jnp.sum(w[0] * geo.area ** 2) + jnp.sum(w[1] * geo.centroid[:, 0] * geo.centroid[:, 1])
                + jnp.sum(w[2] * geo.perimeter) + jnp.sum(w[3] * geo.moments)
                + jnp.sum(w[4] * geo.central_moments))
    return f


@pytest.mark.x64_only  # finite differences with step 1e-6
def test_grad_matches_finite_differences(delaunay_case):
    tri, res = delaunay_case
    G = 16
    group = jnp.asarray(res.region)
    boundary = lepp.kernels.is_frontier(jnp.asarray(res.labels))
    rng = np.random.default_rng(7)
    w = [jnp.asarray(rng.standard_normal((G,) + s)) for s in [(), (), (), (3,), (3,)]]
    f = jax.jit(_objective(tri, group, boundary, G, w))
    x = np.asarray(tri.points, dtype=np.float64)
    g = np.asarray(jax.grad(f)(x))
    np.testing.assert_allclose(g, fd_jacobian(f, x), rtol=1e-6, atol=1e-7)
    # padding points (copies of point 0, unused) get zero gradient
    assert not np.any(g[24:])


@pytest.mark.x64_only  # finite differences with step 1e-6
def test_jacfwd_matches_finite_differences(delaunay_case):
    tri, res = delaunay_case
    G = 16
    tris = jnp.asarray(tri.triangles)
    group = jnp.asarray(res.region)
    boundary = lepp.kernels.is_frontier(jnp.asarray(res.labels))

    def f(points):
        geo = lepp.kernels.group_geometry(points, tris, group, boundary, num_groups=G)
        return jnp.concatenate([geo.area[:, None], geo.centroid, geo.perimeter[:, None],
                                geo.moments, geo.central_moments], axis=1)

    x = np.asarray(tri.points, dtype=np.float64)
    J = np.asarray(jax.jit(jax.jacfwd(f))(x))
    assert J.shape == (G, 10) + x.shape
    np.testing.assert_allclose(J, fd_jacobian(jax.jit(f), x), rtol=1e-6, atol=1e-7)
    # reverse mode gives the same Jacobian
    np.testing.assert_allclose(np.asarray(jax.jit(jax.jacrev(f))(x)), J, rtol=1e-12, atol=1e-12)


def test_labels_computed_inside_are_constants(delaunay_case):
    """Re-labelling inside the differentiated function gives the fixed-labelling gradient."""
    tri, res = delaunay_case
    G = 16
    tris, tw, valid = (jnp.asarray(a) for a in (tri.triangles, tri.region_twins(), tri.valid))
    w = jnp.asarray(np.random.default_rng(1).standard_normal(G))

    def inside(points):
        region, frontier = lepp.kernels.grouping_from_points(points, tris, tw, valid)
        geo = lepp.kernels.group_geometry(points, tris, region, frontier, num_groups=G)
        return jnp.sum(w * geo.area ** 2) + jnp.sum(w * geo.perimeter)

    fixed = _objective(tri, jnp.asarray(res.region), lepp.kernels.is_frontier(jnp.asarray(res.labels)), G,
                       [w, 0.0, w, 0.0, 0.0])
    x = jnp.asarray(tri.points)
    region, frontier = lepp.kernels.grouping_from_points(x, tris, tw, valid)
    np.testing.assert_array_equal(region, res.region)
    np.testing.assert_array_equal(frontier, lepp.kernels.is_frontier(jnp.asarray(res.labels)))
    np.testing.assert_allclose(jax.jit(jax.grad(inside))(x), jax.jit(jax.grad(fixed))(x), rtol=1e-12)


def test_vmap_over_a_padded_stack(delaunay_case):
    tri, res = delaunay_case
    G = 16
    rng = np.random.default_rng(4)
    pts = np.stack([tri.points, tri.points * 1.5 + rng.standard_normal(2)])
    group = jnp.asarray(np.stack([res.region, res.region]))
    boundary = jnp.stack([lepp.kernels.is_frontier(jnp.asarray(res.labels))] * 2)
    tris = jnp.stack([jnp.asarray(tri.triangles)] * 2)
    geo = jax.vmap(lambda p, t, g, b: lepp.kernels.group_geometry(p, t, g, b, num_groups=G))(pts, tris, group, boundary)
    for i in range(2):
        one = lepp.kernels.group_geometry(pts[i], tri.triangles, res.region, boundary[i], num_groups=G)
        for a, b in zip(jax.tree.leaves(geo), jax.tree.leaves(one)):
            assert_close(a[i], b, rtol=1e-12, atol=1e-14, ulps=4)
    assert_close(geo.area[1], 2.25 * geo.area[0], rtol=1e-12)


def test_example_pipeline_runs(tmp_path):
    """examples/jax_pipeline.py end to end on a small problem (objective printed, PNG written)."""
    import os
    import subprocess
    import sys

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/kernels/ -> repo
    out = tmp_path / "pipeline.png"
    proc = subprocess.run([sys.executable, os.path.join(root, "examples", "jax_pipeline.py"), "--points", "60",
                           "--outer", "2", "--inner", "4", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    first, last = (float(v) for v in proc.stdout.split("objective ")[1].split(" (")[0].split(" -> "))
    assert np.isfinite(first) and np.isfinite(last)
    assert out.stat().st_size > 10_000
