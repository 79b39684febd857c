"""Batched labelling (lepp.batch._batch): padded stack under vmap and disjoint union.

Every batched result is compared item by item with the single-triangulation
driver `lepp.analyze`, and one item with the plain-Python reference. All
batches share the shapes of the module fixture so the kernels compile once
per layout.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import lepp.batch
import lepp.kernels
import lepp.triangulation
import reference as ref
import triangulations as gen
from precision import assert_close

BATCH = 8  # stack batch size of every test (fillers pad the rest)
FIELDS_EXACT = ("longest", "labels", "region", "root", "num_triangles", "num_vertices")


def assert_same(got: lepp.RegionAnalysis, want: lepp.RegionAnalysis):
    for f in FIELDS_EXACT:
        np.testing.assert_array_equal(getattr(got, f), getattr(want, f), err_msg=f)
    np.testing.assert_array_equal(ref.canonical(got.region), ref.canonical(want.region))
    np.testing.assert_allclose(got.area, want.area, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got.perimeter, want.perimeter, rtol=1e-12, atol=1e-15)


@pytest.fixture(scope="module")
def items():
    """Items of very different sizes and kinds: tiny, grid with constraints, pre-padded, clustered."""
    rng = np.random.default_rng(21)
    out = [lepp.Triangulation.from_points(gen.uniform_points(rng, n)) for n in (7, 60, 300)]
    pts, tris = gen.structured_grid(6)
    grid = lepp.Triangulation.from_arrays(pts, tris)
    out.append(grid.with_constraints([[0, 1], [1, 2], [7, 14]]))
    out.append(gen.padded(lepp.Triangulation.from_points(gen.uniform_points(rng, 45))))
    out.append(lepp.Triangulation.from_points(gen.clustered_points(rng, 200)))
    return out


def trimmed(res: lepp.RegionAnalysis, T: int, T_pad: int) -> lepp.RegionAnalysis:
    """`lepp.analyze` of a padded triangulation, cut back to its first `T` slots."""
    return lepp.RegionAnalysis(
        longest=res.longest[:T], labels=res.labels[: 3 * T],
        region=np.where(res.region[:T] == T_pad, T, res.region[:T]), root=res.root, area=res.area,
        perimeter=res.perimeter, num_triangles=res.num_triangles, num_vertices=res.num_vertices)


@pytest.fixture(scope="module")
def singles(items):
    """`lepp.analyze` of every item. Items are padded to power-of-two buckets (shapes that
    other tests compile too) and cut back; `test_unpadded_single_analyze` checks the
    unpadded call once."""
    out = []
    for t in items:
        p = gen.padded(t)
        out.append(trimmed(lepp.analyze(p), t.num_triangles, p.num_triangles))
    return out


@pytest.fixture(scope="module")
def union_shape(items):
    """Padded (T, V) of the union of all items (reused to share compiled shapes)."""
    u = lepp.batch.TriangulationUnion.from_triangulations(items)
    return u.packed.stack.triangles.shape[1], u.packed.stack.points.shape[1]


def test_bucket_shapes_and_item_roundtrip(items):
    T, V = lepp.batch.bucket_shapes(items)
    assert T == lepp.triangulation.bucket_size(max(t.num_triangles for t in items)) and T >= 512
    assert V == lepp.triangulation.bucket_size(max(t.num_points for t in items))
    batch = lepp.batch.TriangulationBatch.from_triangulations(items, batch_size=BATCH)
    assert batch.stack.triangles.shape == (BATCH, T, 3) and batch.stack.points.shape == (BATCH, V, 2)
    assert batch.num_items == len(items) and batch.batch_size == BATCH
    np.testing.assert_array_equal(batch.num_triangles[len(items):], 0)
    for i, t in enumerate(items):
        back = batch.item(i)
        for f in ("points", "triangles", "twins", "valid", "constrained"):
            np.testing.assert_array_equal(getattr(back, f), getattr(t, f), err_msg=f)
    with pytest.raises(ValueError, match="filler"):
        batch.item(BATCH - 1)


@pytest.mark.parametrize("method", ["vmap", "map"])
def test_stack_equals_single_analyze(items, singles, method):
    batch = lepp.batch.TriangulationBatch.from_triangulations(items, batch_size=BATCH)
    res = lepp.batch.analyze_stack(batch, method=method)
    assert res.area.shape == batch.stack.valid.shape
    np.testing.assert_array_equal(res.error, 0)
    np.testing.assert_array_equal(res.num_regions[: len(items)], [s.num_regions for s in singles])
    np.testing.assert_array_equal(res.num_regions[len(items):], 0)  # filler items: no regions
    out = batch.split(res)
    assert len(out) == len(items)
    for got, want in zip(out, singles):
        assert_same(got, want)


def test_union_equals_single_analyze(items, singles):
    union = lepp.batch.TriangulationUnion.from_triangulations(items)
    assert union.num_shards == 1 and union.num_items == len(items)
    res = lepp.batch.analyze_union(union)
    np.testing.assert_array_equal(np.diff(res.region_offsets[0]), [s.num_regions for s in singles])
    out = union.split(res)
    for got, want in zip(out, singles):
        assert_same(got, want)


def test_union_in_several_shards(items, singles):
    # 12 items, at most 2 per shard by the triangle budget (largest item ~590), 6 shards
    # rounded up to a multiple of 8: 6 shards of 2 items and 2 empty shards, each padded
    # to the stack's shape (shards run one after another: same kernels as method="map")
    twice = items + items[::-1]
    T, V = lepp.batch.bucket_shapes(items)
    assert 2 * max(t.num_triangles for t in items) <= 1200 < 3 * max(t.num_triangles for t in items)
    union = lepp.batch.TriangulationUnion.from_triangulations(twice, shard_triangles=1200, shard_multiple=BATCH,
                                                              num_triangles=T, num_points=V)
    assert union.num_shards == BATCH and union.num_items == len(twice)
    res = lepp.batch.analyze_union(union)
    np.testing.assert_array_equal(res.region_offsets[6:], 0)
    out = union.split(res)
    assert len(out) == len(twice)
    for got, want in zip(out, singles + singles[::-1]):
        assert_same(got, want)


def test_unpadded_single_analyze(items):
    t = items[2]
    got = lepp.batch.analyze_batch(items, form="stack", batch_size=BATCH)[2]
    assert_same(got, lepp.analyze(t))


def test_one_item_matches_python_reference(items):
    t = items[2]
    got = lepp.batch.analyze_batch(items, form="union")[2]
    np.testing.assert_array_equal(got.labels, ref.labels(t.points, t.triangles))
    np.testing.assert_array_equal(ref.canonical(got.region),
                                  ref.canonical(ref.regions(t.points, t.triangles)))
    area, perim, ntri, nver = ref.region_stats(t.points, t.triangles, got.region, got.labels)
    assert_close(got.area, area, rtol=1e-12)
    assert_close(got.perimeter, perim, rtol=1e-12)
    np.testing.assert_array_equal(got.num_triangles, ntri)
    np.testing.assert_array_equal(got.num_vertices, nver)


@pytest.mark.parametrize("form", ["stack", "union"])
def test_driver_without_vertex_counts(items, singles, form):
    kw = {"batch_size": BATCH} if form == "stack" else {}
    out = lepp.batch.analyze_batch(items, form=form, vertex_counts=False, **kw)
    for got, want in zip(out, singles):
        np.testing.assert_array_equal(got.num_vertices, -1)
        np.testing.assert_array_equal(got.region, want.region)
        np.testing.assert_allclose(got.area, want.area, rtol=1e-12)


def test_user_vmap_over_the_stack_matches(items):
    """A user's own per-triangulation function vmaps over `batch.stack` as over one triangulation."""
    batch = lepp.batch.TriangulationBatch.from_triangulations(items, batch_size=BATCH)

    @jax.jit
    @jax.vmap
    def areas(tri: lepp.Triangulation):
        region, frontier = lepp.kernels.grouping_from_points(tri.points, tri.triangles,
                                                             jnp.where(tri.constrained, tri.twins.shape[0], tri.twins),
                                                             tri.valid)
        return lepp.kernels.group_geometry(tri.points, tri.triangles, region, frontier).area

    res = lepp.batch.analyze_stack(batch, vertex_counts=False)
    np.testing.assert_allclose(areas(batch.stack), res.area, rtol=1e-12, atol=1e-15)


def test_float32_batch(items):
    items32 = [lepp.Triangulation.from_arrays(t.points.astype(np.float32), t.triangles)
               for t in (items[0], items[2])]
    out = lepp.batch.analyze_batch(items32, form="union")
    for got, t in zip(out, items32):
        p = gen.padded(t)
        want = trimmed(lepp.analyze(p), t.num_triangles, p.num_triangles)
        assert got.area.dtype == np.float32
        np.testing.assert_array_equal(got.region, want.region)
        np.testing.assert_allclose(got.area, want.area, rtol=1e-6)


def _corrupt():
    """Three triangles whose longest-edge pointers form a cycle (twins not symmetric)."""
    pts = np.array([[0, 0], [3, 0], [0, 1], [5, 5], [9, 5], [5, 6], [0, 9], [4, 9], [0, 10]], float)
    tris = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]], np.int32)
    longest = np.asarray(lepp.kernels.longest_edges(pts, tris))
    twins = np.full(9, 9, np.int32)
    for t in range(3):
        nxt = (t + 1) % 3
        twins[3 * t + longest[t]] = 3 * nxt + (longest[nxt] + 1) % 3
    return lepp.Triangulation(pts, tris, twins, np.ones(3, bool), np.zeros(9, bool))


def test_kernel_error_is_reported(items, union_shape):
    T, V = lepp.batch.bucket_shapes(items)
    with pytest.raises(lepp.KernelError, match="item 1:"):
        lepp.batch.analyze_batch([items[0], _corrupt()], form="stack", num_triangles=T, num_points=V,
                                 batch_size=BATCH)
    with pytest.raises(lepp.KernelError, match=r"items 0\.\.1"):
        lepp.batch.analyze_batch([items[0], _corrupt()], form="union", num_triangles=union_shape[0],
                                 num_points=union_shape[1])


def test_bad_input():
    with pytest.raises(ValueError, match="at least one"):
        lepp.batch.analyze_batch([])
    with pytest.raises(ValueError, match="not a lepp.Triangulation"):
        lepp.batch.TriangulationBatch.from_triangulations([np.zeros((3, 2))])
    t = lepp.Triangulation.from_points(np.random.default_rng(0).random((20, 2)))
    with pytest.raises(ValueError, match="num_triangles"):
        lepp.batch.TriangulationBatch.from_triangulations([t], num_triangles=4)
    with pytest.raises(ValueError, match="batch_size"):
        lepp.batch.TriangulationBatch.from_triangulations([t, t], batch_size=1)
    with pytest.raises(ValueError, match="form"):
        lepp.batch.analyze_batch([t], form="loop")
    with pytest.raises(ValueError, match="num_shards"):
        lepp.batch.TriangulationUnion.from_triangulations([t], num_shards=0)
    with pytest.raises(ValueError, match="method"):
        lepp.batch.analyze_stack(lepp.batch.TriangulationBatch.from_triangulations([t]), method="loop")
