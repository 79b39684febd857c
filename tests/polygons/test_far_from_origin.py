"""Reported geometry far from the origin (UTM-like coordinates).

Points of a small patch at a large offset (`4e6 + rng.random(...)`: a 1 m
patch at 4000 km) carry few significant digits in their *differences*, so
any area, length or angle computed from raw coordinates loses them. Every
quantity lepp reports (`PolygonMesh.areas`, the read-back `Polygons.areas`,
`polygon_quality`, the `area` cell data of VTU files, Voronoi cell areas)
must be computed relative to a local origin, and so equal the same quantity
of the mesh translated to the origin.

The translated mesh keeps the offset mesh's polygons (same CSR arrays, points
minus the offset, an exact subtraction for points this close to the
offset), so the comparison does not depend on the labelling being the same
for both point sets, nor on `jax_enable_x64`: the tests hold with x64 on or
off. Tolerances follow the dtype of each reported array (float32 when JAX's
x64 is off).
"""

import dataclasses

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import lepp
import lepp.studies

# (offset, patch size): a 1 m patch at 4e6 (UTM northing), 1 km at 5e5 (UTM easting) and at 4e6
CASES = [(4e6, 1.0), (5e5, 1000.0), (4e6, 1000.0)]
IDS = ["4e6+1m", "5e5+1km", "4e6+1km"]


def _points(offset, size, n=2000, seed=0):
    rng = np.random.default_rng(seed)
    return offset + size * rng.random((n, 2))


@pytest.fixture(scope="module", params=CASES, ids=IDS)
def far(request):
    """`(offset, mesh of the far points, the same polygons over the points translated to the origin)`."""
    offset, size = request.param
    pts = _points(offset, size)
    m = lepp.mesh(pts)
    local = pts - offset
    assert np.array_equal(local + offset, pts)  # the translation is exact
    return offset, m, dataclasses.replace(m, points=local)


def _reference_areas(points, offsets, vertices):
    """float64 shoelace areas over small (near-origin) coordinates, written out plainly."""
    out = []
    for i in range(offsets.size - 1):
        p = points[vertices[offsets[i] : offsets[i + 1]]]
        q = np.roll(p, -1, axis=0)
        out.append(0.5 * np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))
    return np.array(out)


def _rtol(a) -> float:
    """Tolerance for comparing a reported float array: 1e-6 in float32 (JAX with x64 off), 1e-12 in float64."""
    return 1e-6 if np.asarray(a).dtype == np.float32 else 1e-12


def test_polygon_areas_positive_and_sum_to_the_triangulation(far):
    offset, m, _ = far
    a = m.areas()
    assert a.dtype == np.float64
    assert (a > 0).all(), f"{int((a <= 0).sum())} polygons with area <= 0"
    total = m.triangulation.area()
    assert abs(a.sum() - total) <= 1e-12 * total


def test_polygon_areas_equal_those_at_the_origin(far):
    offset, m, m0 = far
    ref = _reference_areas(m0.points, m0.offsets, m0.vertices)
    np.testing.assert_allclose(m0.areas(), ref, rtol=1e-9)
    np.testing.assert_allclose(m.areas(), ref, rtol=1e-9)


def test_float32_points_are_widened_exactly():
    # float32 points at 5e5 (ulp 1/32): differences are exact, the areas are those of the widened points
    pts = _points(5e5, 1000.0).astype(np.float32)
    m = lepp.mesh(pts)
    m0 = dataclasses.replace(m, points=pts.astype(np.float64) - 5e5)
    ref = _reference_areas(m0.points, m0.offsets, m0.vertices)
    a = m.areas()
    assert a.dtype == np.float64 and (a > 0).all()
    np.testing.assert_allclose(a, ref, rtol=1e-9)
    # quality in JAX's dtype for float32 points, against float32 points at the origin (exact: 1/32 steps below 1000)
    local32 = m0.points.astype(np.float32)
    assert np.array_equal(local32, m0.points)
    q, q0 = lepp.polygon_quality(m), lepp.polygon_quality(dataclasses.replace(m0, points=local32))
    for k in ("area", "perimeter", "min_angle", "max_angle", "kernel_ratio"):
        np.testing.assert_allclose(getattr(q, k), getattr(q0, k), rtol=_rtol(getattr(q, k)), atol=1e-12, err_msg=k)


def test_quality_equals_that_at_the_origin(far):
    offset, m, m0 = far
    q, q0 = lepp.polygon_quality(m), lepp.polygon_quality(m0)
    ref = _reference_areas(m0.points, m0.offsets, m0.vertices)
    assert (q.area > 0).all()
    np.testing.assert_allclose(q.area, ref, rtol=_rtol(q.area))
    for k in lepp.studies.METRICS:
        x, y = getattr(q, k), getattr(q0, k)
        assert x.dtype == y.dtype, k
        if x.dtype.kind == "f":
            np.testing.assert_allclose(x, y, rtol=_rtol(x), atol=1e-9 if k == "kernel_ratio" else 0.0, err_msg=k)
        else:
            np.testing.assert_array_equal(x, y, err_msg=k)
    assert q.isoperimetric.max() <= 1 + _rtol(q.isoperimetric)


def test_off_round_trip_areas(far, tmp_path):
    offset, m, m0 = far
    path = tmp_path / "far.off"
    lepp.write_off(path, m)
    back = lepp.read_polygons(path)
    assert np.array_equal(back.points, m.points)  # OFF writes round-trip floats
    a = back.areas()
    assert (a > 0).all()
    np.testing.assert_allclose(a, _reference_areas(m0.points, m0.offsets, m0.vertices), rtol=1e-9)
    qb, q0 = lepp.polygon_quality(back), lepp.polygon_quality(m0)
    for k in ("area", "perimeter", "min_angle", "max_angle", "edge_ratio"):
        np.testing.assert_allclose(getattr(qb, k), getattr(q0, k), rtol=_rtol(getattr(qb, k)), err_msg=k)


def test_vtu_area_cell_data(far, tmp_path):
    pytest.importorskip("meshio")
    offset, m, m0 = far
    path = tmp_path / "far.vtu"
    lepp.write_mesh(path, m)
    back = lepp.read_polygons(path)
    area = back.cell_data["area"]
    assert area.dtype == np.float64 and (area > 0).all()
    ref = _reference_areas(m0.points, m0.offsets, m0.vertices)
    np.testing.assert_allclose(area, ref, rtol=1e-9)
    np.testing.assert_allclose(back.areas(), ref, rtol=1e-9)
    for k in ("perimeter", "min_angle", "max_angle", "isoperimetric"):
        np.testing.assert_allclose(back.cell_data[k], getattr(lepp.polygon_quality(m0), k),
                                   rtol=_rtol(back.cell_data[k]), err_msg=k)


@pytest.mark.parametrize(("offset", "size"), CASES, ids=IDS)
def test_voronoi_cells_far_from_origin(offset, size):
    pts = _points(offset, size)
    v, v0 = lepp.voronoi_cells(pts), lepp.voronoi_cells(pts - offset)
    assert np.array_equal(v.sites, pts) and v.num_clipped == v0.num_clipped
    a, a0 = v.areas(), v0.areas()
    assert (a > 0).all()
    hull = ConvexHull(pts - offset).volume
    assert abs(a.sum() - hull) <= 1e-9 * hull
    # the cell corners are stored at the offset: each carries its rounding (ulp(offset) / 2)
    ulp = float(np.spacing(offset + size))
    nxt = np.arange(v0.vertices.size) + 1
    nxt[v0.offsets[1:] - 1] = v0.offsets[:-1]
    edge = np.hypot(*(v0.points[v0.vertices[nxt]] - v0.points[v0.vertices]).T)
    perimeter = np.bincount(np.repeat(np.arange(v0.num_cells), v0.sizes), weights=edge, minlength=v0.num_cells)
    assert (np.abs(a - a0) <= 2 * ulp * perimeter + 1e-9 * a0).all()


@pytest.mark.parametrize("scale", [1e300, 1e-300])
def test_extreme_scales_mesh_without_a_warning(scale):
    """No float32 copy of the points overflows (or underflows) on the way: no warning, the same polygons."""
    import warnings

    pts = np.random.default_rng(8).random((300, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        far = lepp.mesh(pts * scale)
    near = lepp.mesh(pts)
    np.testing.assert_array_equal(far.vertices, near.vertices)
    np.testing.assert_array_equal(far.offsets, near.offsets)
