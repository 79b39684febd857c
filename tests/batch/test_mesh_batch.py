"""`lepp.mesh_batch`: one `PolygonMesh` per item, every array equal (values and dtypes) to `lepp.mesh` of the
item alone, whatever the mix of inputs and however the items are grouped into unions."""

import dataclasses

import numpy as np
import pytest

import lepp
import triangulations as tg
from lepp.batch import TriangulationBatch, mesh_unions

ARRAYS = [f.name for f in dataclasses.fields(lepp.PolygonMesh)
          if f.name not in ("triangulation", "timings", "repair", "num_regions", "polylla_fixes")]


def assert_same(a: lepp.PolygonMesh, b: lepp.PolygonMesh, what: str = "") -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype, f"{what} {name}: {x.dtype} vs {y.dtype}"
            np.testing.assert_array_equal(x, y, err_msg=f"{what} {name}")
        else:
            assert x == y, f"{what} {name}"
    assert (a.repair, a.num_regions) == (b.repair, b.num_regions), what
    assert (a.polylla_fixes is None) == (b.polylla_fixes is None), what
    if a.polylla_fixes is not None:
        assert a.polylla_fixes.count == b.polylla_fixes.count, what
        np.testing.assert_array_equal(a.polylla_fixes.polygons, b.polylla_fixes.polygons, err_msg=what)
    assert a.triangulation is b.triangulation or a.triangulation.num_triangles == b.triangulation.num_triangles


def mixed_items():
    rng = np.random.default_rng(11)
    hole = lepp.triangulate_pslg(lepp.PSLG.from_arrays(
        [[0, 0], [1, 0], [1, 1], [0, 1], [0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]],
        [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]], holes=[[0.5, 0.5]]), max_area=0.002)
    pts, tris = tg.delaunay(tg.uniform_points(rng, 150))
    tris = tg.random_flips(pts, tris, rng, 60)
    return [
        tg.uniform_points(rng, 300),                              # points, triangulated by mesh_batch
        lepp.Triangulation.from_points(tg.clustered_points(rng, 500)),
        hole.triangulation,                                       # constrained edges, a hole
        lepp.Triangulation.from_arrays(pts, tris),                # not Delaunay
        tg.padded(lepp.Triangulation.from_points(tg.uniform_points(rng, 90))),  # invalid triangles inside
        tg.uniform_points(rng, 3).tolist(),                       # one triangle, as a list of pairs
        lepp.Triangulation.from_arrays(*tg.hex_lattice(6)),       # exact ties everywhere
    ]


@pytest.mark.parametrize("repair", ["max-area", "middle", "none", "polylla"])
@pytest.mark.parametrize("budget", [1 << 18, 600])  # all in one union; unions of a few items and items alone
def test_every_item_equals_its_own_mesh(repair, budget):
    items = mixed_items()
    batch = lepp.mesh_batch(items, repair=repair, max_union_triangles=budget)
    assert len(batch) == len(items)
    for i, (x, b) in enumerate(zip(items, batch)):
        assert_same(b, lepp.mesh(x, repair=repair), f"item {i}")


def test_the_budget_groups_consecutive_items():
    rng = np.random.default_rng(2)
    tris = [lepp.Triangulation.from_points(tg.uniform_points(rng, n)) for n in (100, 100, 100, 2000, 100)]
    sizes = [t.num_triangles for t in tris]
    done = []
    unions = list(mesh_unions(tris, max_union_triangles=2 * sizes[0] + 10, callback=done.append))
    assert [u.items.tolist() for u in unions] == [[0, 1], [2], [3], [4]]
    assert done == [2, 1, 1, 1]
    np.testing.assert_array_equal(unions[0].triangle_offsets, [0, sizes[0], sizes[0] + sizes[1]])


def test_a_triangulation_batch_gives_its_real_items():
    rng = np.random.default_rng(4)
    tris = [lepp.Triangulation.from_points(tg.uniform_points(rng, n)) for n in (40, 70, 55)]
    stacked = TriangulationBatch.from_triangulations(tris, batch_size=4)  # one filler item
    batch = lepp.mesh_batch(stacked)
    assert len(batch) == 3
    for t, b in zip(tris, batch):
        assert_same(b, lepp.mesh(t))


def test_bad_items_are_named():
    with pytest.raises(ValueError, match="item 1: "):
        lepp.mesh_batch([np.random.default_rng(0).random((10, 2)), [[0, 0], [1, 1], [2, 2]]])


def test_the_stats_table_uses_it():
    rng = np.random.default_rng(6)
    tris = [lepp.Triangulation.from_points(tg.uniform_points(rng, n)) for n in (60, 80)]
    rows = lepp.studies.table_rows(tris)
    assert rows == [lepp.studies.table_row(m) for m in lepp.mesh_batch(tris)]
    assert rows == [lepp.studies.table_row(lepp.mesh(t)) for t in tris]
