"""Kernel error codes (lepp.errors): one bit per failure, merged by OR, decoded per bit.

Every kernel code is provoked for real on corrupted arrays, and the host
drivers' messages name each failure (and, in a batch, the item).
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import lepp.batch
import lepp.kernels
import lepp.polygons
import triangulations as gen
from lepp.errors import ErrorCode, combine, describe, raise_on_error

MSG = {
    ErrorCode.POINTER_JUMPING_CAP: "pointer jumping hit its round cap",
    ErrorCode.FAN_NOT_CLOSED: "a fan did not close",
    ErrorCode.CORRUPT_TWINS: "corrupt twins",
    ErrorCode.DUPLICATE_SEARCH_CAP: "duplicate (vertex, region) search hit its cap",
    ErrorCode.MULTIPLE_CYCLES: "boundary walk has several cycles",
    ErrorCode.BROKEN_TREES: "triangle trees do not cover every valid triangle",
}


def _code(err):
    """A kernel's error: an int32 scalar, returned as a Python int."""
    err = jnp.asarray(err)
    assert err.dtype == jnp.int32 and err.shape == (), (err.dtype, err.shape)
    return int(err)


def _only(err, bit):
    """`err` is exactly `bit`, and decodes to that bit's message alone."""
    assert _code(err) == bit
    (msg,) = describe(err)
    assert MSG[bit] in msg


# --- the flags ------------------------------------------------------------------


def test_one_distinct_bit_per_failure_and_old_names_are_aliases():
    bits = [int(b) for b in ErrorCode]
    assert len(bits) == len(MSG) and all(b > 0 and b & (b - 1) == 0 for b in bits)
    assert len(set(bits)) == len(bits)
    # the old module-level names, where they are exported, are the new flags (no longer colliding)
    assert lepp.NOT_CONVERGED is lepp.kernels.NOT_CONVERGED is ErrorCode.POINTER_JUMPING_CAP
    assert lepp.CORRUPT_TWINS is lepp.kernels.CORRUPT_TWINS is ErrorCode.CORRUPT_TWINS
    assert lepp.MULTIPLE_CYCLES is lepp.kernels.MULTIPLE_CYCLES is ErrorCode.MULTIPLE_CYCLES
    old = (lepp.kernels.NOT_CONVERGED, lepp.kernels.CORRUPT_TWINS, lepp.kernels.MULTIPLE_CYCLES)
    assert len({int(c) for c in old}) == 3


def test_combine_is_a_jittable_or():
    a, b = ErrorCode.POINTER_JUMPING_CAP, ErrorCode.CORRUPT_TWINS
    assert _code(combine(a, b)) == int(a | b) == 5  # jnp.maximum gave 4: the first failure was lost
    assert _code(jax.jit(combine)(jnp.int32(a), jnp.int32(b))) == 5
    assert _code(combine(combine(a, b), b)) == 5 and _code(combine(0, 0)) == 0
    per_item = jax.vmap(combine)(jnp.array([0, 1, 16], jnp.int32), jnp.array([2, 1, 4], jnp.int32))
    np.testing.assert_array_equal(per_item, [2, 1, 20])


def test_decoding_gives_one_message_per_bit():
    assert describe(0) == []
    for bit, text in MSG.items():
        (msg,) = describe(bit)
        assert text in msg
    code = combine(ErrorCode.MULTIPLE_CYCLES, combine(ErrorCode.POINTER_JUMPING_CAP, ErrorCode.CORRUPT_TWINS))
    msgs = describe(code)  # a 0-d JAX array is fine, and the messages come in bit order
    assert len(msgs) == 3 and [MSG[b] in m for b, m in zip(
        (ErrorCode.POINTER_JUMPING_CAP, ErrorCode.CORRUPT_TWINS, ErrorCode.MULTIPLE_CYCLES), msgs)] == [True] * 3
    assert describe(np.int32(ErrorCode.FAN_NOT_CLOSED | 128))[-1] == "unknown error bits 0x80"
    raise_on_error(jnp.int32(0), "anything")  # 0: no error
    with pytest.raises(lepp.MeshError) as e:
        raise_on_error(code, "region pointer jumping", lepp.MeshError)
    text = str(e.value)
    assert text.startswith("region pointer jumping: " + msgs[0] + "; " + msgs[1] + "; " + msgs[2])
    assert text.count(";") == 2


# --- every kernel's code, provoked on corrupted arrays ---------------------------------


def _square():
    """Four triangles around the interior vertex 4."""
    return lepp.Triangulation.from_arrays(
        [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])


def test_find_regions_cycle_sets_pointer_jumping_cap():
    # three triangles whose longest-edge neighbours form a cycle (twins not an involution)
    longest = jnp.zeros(3, jnp.int32)
    twins = np.full(9, 9, np.int32)
    twins[[0, 3, 6]] = [3, 6, 0]
    reg = jax.jit(lepp.kernels.find_regions)(longest, jnp.asarray(twins), jnp.ones(3, bool))
    _only(reg.error, ErrorCode.POINTER_JUMPING_CAP)
    _, err = lepp.kernels.first_marked(jnp.array([1, 2, 0], jnp.int32), jnp.zeros(3, bool))
    _only(err, ErrorCode.POINTER_JUMPING_CAP)


def test_fan_starts_without_frontier_around_a_vertex_sets_fan_not_closed():
    tw = jnp.asarray(_square().twins)
    _, err = lepp.kernels.fan_starts(tw, tw >= tw.shape[0])  # only the boundary edges are frontier
    _only(err, ErrorCode.FAN_NOT_CLOSED)  # its own bit, not the pointer-jumping one it used to share
    _, err = lepp.kernels.walk_successors(tw, tw >= tw.shape[0])
    _only(err, ErrorCode.FAN_NOT_CLOSED)
    _, err = lepp.kernels.fan_starts(tw, jnp.ones(tw.shape[0], bool))
    assert _code(err) == 0


def test_region_vertex_counts_non_involution_sets_corrupt_twins():
    sq = _square()
    pts, tris = jnp.asarray(sq.points), jnp.asarray(sq.triangles)
    tw = np.asarray(sq.twins).copy()
    longest = jnp.asarray(lepp.longest_edges_exact(sq.points, sq.triangles))
    labels = lepp.kernels.edge_labels(longest, jnp.asarray(tw))
    region = lepp.kernels.find_regions(longest, jnp.asarray(tw), jnp.ones(4, bool)).region
    _, err = lepp.kernels.region_vertex_counts(pts, tris, jnp.asarray(tw), labels, region)
    assert _code(err) == 0
    h = int(np.flatnonzero(tw < tw.shape[0])[0])
    tw[h] = (tw[h] + 1) % 3 + 3 * (tw[h] // 3)  # points into the right triangle, at the wrong half-edge
    _, err = lepp.kernels.region_vertex_counts(pts, tris, jnp.asarray(tw), labels, region)
    _only(err, ErrorCode.CORRUPT_TWINS)
    _, err = jax.jit(lepp.kernels.region_vertex_counts)(pts, tris, jnp.asarray(tw), labels, region)  # traced branch
    _only(err, ErrorCode.CORRUPT_TWINS)


def _two_squares():
    """Two disjoint copies of `_square` (8 triangles, 10 points)."""
    sq = _square()
    pts = np.concatenate([sq.points, sq.points + [3.0, 0.0]])
    tris = np.concatenate([sq.triangles, sq.triangles + 5])
    return lepp.Triangulation.from_arrays(pts, tris)


def test_polygon_walk_of_a_group_with_two_cycles_sets_multiple_cycles():
    two = _two_squares()
    tris, tw = jnp.asarray(two.triangles), jnp.asarray(two.twins)
    boundary = tw >= tw.shape[0]
    one_group = jnp.zeros(8, jnp.int32)  # both squares in group 0: its border is two cycles
    walk = lepp.kernels.polygon_walk(tris, tw, jnp.ones(24, bool), jnp.arange(8, dtype=jnp.int32))
    assert _code(walk.error) == 0  # every triangle its own group
    # every edge frontier (so every fan closes), all eight triangles one group: eight cycles
    walk = lepp.kernels.polygon_walk(tris, tw, jnp.ones(24, bool), one_group)
    _only(walk.error, ErrorCode.MULTIPLE_CYCLES)
    # boundary-only frontier: the fans around the two centres never close too; the OR keeps both
    walk = lepp.kernels.polygon_walk(tris, tw, boundary, one_group)
    assert _code(walk.error) == ErrorCode.MULTIPLE_CYCLES | ErrorCode.FAN_NOT_CLOSED
    with pytest.raises(lepp.KernelError, match="boundary walk has several cycles") as e:
        raise_on_error(walk.error, "polygon walk")
    assert MSG[ErrorCode.FAN_NOT_CLOSED] in str(e.value)


def test_mesh_with_broken_trees_names_the_boundary_walk():
    """A frontier half-edge whose twin points at another triangle's longest edge (test_polygons)."""
    tri = gen.padded(lepp.Triangulation.from_points(gen.uniform_points(np.random.default_rng(3), 400)))
    T = int(np.asarray(tri.valid).sum())
    longest = np.asarray(lepp.longest_edges_exact(tri.points, tri.triangles))
    labels = np.asarray(lepp.kernels.edge_labels(jnp.asarray(longest), jnp.asarray(tri.twins)))
    parent = np.asarray(lepp.kernels.region_parents(jnp.asarray(longest), jnp.asarray(tri.twins)))
    t = next(t for t in range(T) if labels[3 * t + (longest[t] + 1) % 3] == 0)
    c = next(c for c in range(T) if parent[c] != c and c != t and parent[c] != t)
    tw = np.asarray(tri.twins).copy()
    tw[3 * t + (longest[t] + 1) % 3] = 3 * c + longest[c]
    with pytest.raises(lepp.MeshError, match=r"^boundary walk: the triangle trees do not cover every valid "
                                             r"triangle exactly once \(corrupt"):
        lepp.mesh(dataclasses.replace(tri, twins=tw))


# --- drivers ------------------------------------------------------------------------


def _corrupt():
    """Three triangles whose longest-edge pointers form a cycle (twins not symmetric): two failures."""
    pts = np.array([[0, 0], [3, 0], [0, 1], [5, 5], [9, 5], [5, 6], [0, 9], [4, 9], [0, 10]], float)
    tris = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]], np.int32)
    longest = lepp.longest_edges_exact(pts, tris)
    twins = np.full(9, 9, np.int32)
    for t in range(3):
        nxt = (t + 1) % 3
        twins[3 * t + longest[t]] = 3 * nxt + (longest[nxt] + 1) % 3
    return lepp.Triangulation(pts, tris, twins, np.ones(3, bool), np.zeros(9, bool))


@pytest.fixture(scope="module")
def good():
    rng = np.random.default_rng(8)
    return [lepp.Triangulation.from_points(gen.uniform_points(rng, n)) for n in (20, 40)]


def test_batch_names_the_corrupt_item_and_each_failure(good):
    items = [good[0], _corrupt(), good[1]]
    with pytest.raises(lepp.KernelError) as e:
        lepp.batch.analyze_batch(items, form="stack")
    msg = str(e.value)
    assert msg.startswith("item 1: ") and "item 0" not in msg and "item 2" not in msg
    assert MSG[ErrorCode.POINTER_JUMPING_CAP] in msg and MSG[ErrorCode.CORRUPT_TWINS] in msg
    assert "did not converge" not in msg and "more with errors" not in msg
    # two corrupt items: the first is named, the other counted
    with pytest.raises(lepp.KernelError, match=r"^item 0: .*\(1 more with errors\)$"):
        lepp.batch.analyze_batch([_corrupt(), good[0], _corrupt()], form="stack")
    # a union reports per shard: the shard's items, and the same two failures
    with pytest.raises(lepp.KernelError, match=r"^items 0\.\.2 \(one union shard\): pointer jumping hit") as e:
        lepp.batch.analyze_batch(items, form="union")
    assert MSG[ErrorCode.CORRUPT_TWINS] in str(e.value)


def test_analyze_names_the_stage_and_every_failure():
    # the stages' codes are ORed (lepp.analysis.region_stages): every failure of the input is named
    with pytest.raises(lepp.KernelError, match="^region analysis: pointer jumping hit its round cap") as e:
        lepp.analyze(_corrupt())
    assert MSG[ErrorCode.CORRUPT_TWINS] in str(e.value)
