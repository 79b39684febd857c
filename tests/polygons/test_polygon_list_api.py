"""The NumPy-like API every CSR polygon list shares (`lepp.polygons.CSRPolygons`): indexing and
sub-meshes, perimeters, centroids, `to_meshio`, a short repr. Each against an independent computation:
plain loops over the CSR arrays, and for centroids the area-weighted centroids of each polygon's
triangles (a different decomposition of the same region)."""

import math

import numpy as np
import pytest

import lepp
from lepp.polygons import Polygons


@pytest.fixture(scope="module")
def m():
    return lepp.mesh(np.random.default_rng(3).random((400, 2)))


def loop_polygons(m):
    return [list(m.vertices[m.offsets[i]:m.offsets[i + 1]]) for i in range(len(m.offsets) - 1)]


def test_an_integer_gives_the_polygons_vertex_ids(m):
    polys = loop_polygons(m)
    for i in (0, 1, len(polys) - 1, -1, -len(polys)):
        assert list(m[i]) == polys[i]
    for bad in (len(polys), -len(polys) - 1):
        with pytest.raises(IndexError, match="out of range"):
            m[bad]


@pytest.mark.parametrize("how", ["mask", "ids", "slice", "reversed ids"])
def test_masks_slices_and_id_arrays_give_sub_meshes(m, how):
    P = m.num_polygons
    ids = {"mask": np.flatnonzero(m.sizes > 5), "ids": np.array([5, 0, 17, 3]), "slice": np.arange(2, P, 3),
           "reversed ids": np.arange(P)[::-1]}[how]
    key = {"mask": m.sizes > 5, "slice": slice(2, None, 3)}.get(how, ids)
    sub = m[key]
    assert isinstance(sub, Polygons) and len(sub) == ids.size
    polys = loop_polygons(m)
    assert [list(p) for p in sub] == [polys[i] for i in ids]
    np.testing.assert_array_equal(sub.cell_data["polygon"], ids)
    np.testing.assert_array_equal(sub.cell_data["tips_repaired"], m.tips_per_polygon[ids])
    region = {int(m.polygon_of_triangle[t]): int(m.region_of_triangle[t]) for t in range(len(m.polygon_of_triangle))}
    assert sub.cell_data["region"].tolist() == [region[i] for i in ids]
    np.testing.assert_array_equal(sub.areas(), m.areas()[ids])
    assert sub.points is m.points or np.array_equal(sub.points, m.points)  # vertex ids keep their meaning
    again = sub[1:3]  # a sub-mesh of a sub-mesh: ids are positions in `sub`
    np.testing.assert_array_equal(again.cell_data["polygon"], [1, 2])
    np.testing.assert_array_equal(again.cell_data["region"], sub.cell_data["region"][1:3])


def test_bad_keys_are_index_errors(m):
    with pytest.raises(IndexError):
        m[np.ones(m.num_polygons + 1, dtype=bool)]
    with pytest.raises(IndexError):
        m[np.zeros((2, 2), dtype=int)]


def test_perimeters_are_sums_of_edge_lengths(m):
    expect = [sum(math.dist(m.points[p[k]], m.points[p[(k + 1) % len(p)]]) for k in range(len(p)))
              for p in loop_polygons(m)]
    np.testing.assert_allclose(m.perimeters(), expect, rtol=1e-13)


def test_centroids_equal_the_area_weighted_centroids_of_the_triangles(m):
    tri = m.triangulation
    pts, tris = np.asarray(tri.points, dtype=np.float64), np.asarray(tri.triangles)
    c = pts[tris].mean(axis=1)
    u, v = pts[tris[:, 1]] - pts[tris[:, 0]], pts[tris[:, 2]] - pts[tris[:, 0]]
    a = 0.5 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    poly = m.polygon_of_triangle
    expect = np.stack([np.bincount(poly, weights=a * c[:, d]) for d in (0, 1)], axis=1) / np.bincount(poly, a)[:, None]
    np.testing.assert_allclose(m.centroids(), expect, rtol=0, atol=1e-13)


@pytest.mark.parametrize("scale,shift", [(1.0, 1e9), (1e-300, 0.0), (1e300, 0.0)])
def test_perimeters_and_centroids_keep_their_digits_at_any_scale_and_place(m, scale, shift):
    far = Polygons(m.points * scale + shift, m.offsets, m.vertices)
    # the same points, exactly, near the origin (x - 1e9 is exact for x in [5e8, 2e9]) and at scale 1
    near = Polygons((far.points - shift) / scale, m.offsets, m.vertices)
    np.testing.assert_allclose(far.perimeters(), near.perimeters() * scale, rtol=1e-13)
    # a centroid near 1e9 is itself rounded to the spacing of float64 there: right to that last unit
    np.testing.assert_allclose((far.centroids() - shift) / scale, near.centroids(), rtol=0,
                               atol=np.spacing(shift) if shift else 1e-12)
    assert np.isfinite(far.perimeters()).all() and np.isfinite(far.centroids()).all()


def test_to_meshio_holds_every_polygon_once_with_its_data(m):
    out = m.to_meshio()
    assert out.points.shape == (m.points.shape[0], 3) and not out.points[:, 2].any()
    got = {}
    for block, region, tips in zip(out.cells, out.cell_data["region"], out.cell_data["tips_repaired"]):
        assert block.type == "polygon"
        for row, r, t in zip(block.data.tolist(), region.tolist(), tips.tolist()):
            got[tuple(row)] = (r, t)
    data = m.polygon_data()
    want = {tuple(p): (int(data["region"][i]), int(data["tips_repaired"][i])) for i, p in enumerate(loop_polygons(m))}
    assert got == want


def test_the_repr_gives_counts_not_arrays(m):
    text = repr(m)
    assert text == (f"PolygonMesh({m.num_polygons} polygons, 400 points, triangles={m.triangulation.num_triangles}, "
                    f"regions={m.num_regions}, tips={m.num_tips}, repair='max-area')")
    assert repr(m[:3]) == "Polygons(3 polygons, 400 points, cell_data=['polygon', 'region', 'tips_repaired'])"


def test_mesh_takes_a_list_of_point_pairs():
    pts = np.random.default_rng(5).random((60, 2))
    a, b = lepp.mesh(pts.tolist()), lepp.mesh(pts)
    for name in ("offsets", "vertices", "half_edges", "polygon_of_triangle"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
