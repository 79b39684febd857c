"""Per-region reductions with `jax.ops.segment_sum` (paper, Table 1 columns).

All per-region outputs have the static capacity `T` (one slot per possible
region); slots `>= num_regions` are zero. Area and perimeter are
differentiable with respect to `points` for a fixed labelling: the labels and
region ids enter only as integer indices.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from .._accel import jit
from ..errors import ErrorCode, combine, error_if
from ._fans import per_half_edge
from ._labels import half_edge_lengths2, is_frontier

#: Old name of `ErrorCode.CORRUPT_TWINS` (`region_vertex_counts`: `twins[twins[h]] != h` for some half-edge).
CORRUPT_TWINS = ErrorCode.CORRUPT_TWINS

__all__ = [
    "RegionReductions",
    "triangle_areas",
    "region_areas",
    "region_perimeters",
    "region_triangle_counts",
    "region_vertex_counts",
]


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class RegionReductions:
    """Per-region quantities, each `(T,)` (capacity; first `num_regions` used).

    - `area`: float, sum of the region's triangle areas.
    - `perimeter`: float, length of the region's frontier walk (a barrier
      edge, walked on both sides, counts twice).
    - `num_triangles`: int32.
    - `num_vertices`: int32, distinct vertices of the region.
    - `error`: int32 `ErrorCode` scalar, 0 unless a kernel reported corrupt
      input (`region_vertex_counts`: `CORRUPT_TWINS`, `DUPLICATE_SEARCH_CAP`).
    """

    area: jax.Array
    perimeter: jax.Array
    num_triangles: jax.Array
    num_vertices: jax.Array
    error: jax.Array


def triangle_areas(points: jax.Array, triangles: jax.Array) -> jax.Array:
    """Signed area of every triangle, `(T,)` float (positive for CCW). Jittable, differentiable."""
    # x and y gathered separately, as (T, 3) blocks: faster than points[triangles[:, j]] on XLA:CPU
    x = points[:, 0][triangles]
    y = points[:, 1][triangles]
    return 0.5 * ((x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (y[:, 1] - y[:, 0]) * (x[:, 2] - x[:, 0]))


@jit
def region_areas(points: jax.Array, triangles: jax.Array, region: jax.Array) -> jax.Array:
    """Area of every region, `(T,)` float. Padding triangles (region `T`) are dropped.

    Differentiable with respect to `points`. Jittable.
    """
    T = triangles.shape[0]
    return jax.ops.segment_sum(triangle_areas(points, triangles), region, num_segments=T)


@jit
def region_perimeters(points, triangles, labels, region) -> jax.Array:
    """Length of every region's frontier walk, `(T,)` float. Differentiable w.r.t. `points`.

    **Arguments:** `points` `(V, 2)` float; `triangles` `(T, 3)` int32;
    `labels` `(3T,)` int8; `region` `(T,)` int32 (padding `T`). Jittable.
    """
    T = triangles.shape[0]
    l2 = half_edge_lengths2(points, triangles)
    # padding triangles (region T) have zero-length edges: leave them out of
    # the sqrt too, or their gradients are 0 * inf = NaN
    fr = is_frontier(labels).reshape(T, 3) & (region < T)[:, None]
    length = jnp.where(fr, jnp.sqrt(jnp.where(fr, l2, 1.0)), 0.0)
    return jax.ops.segment_sum(length.sum(axis=1), region, num_segments=T)


@jit
def region_triangle_counts(region: jax.Array) -> jax.Array:
    """Number of triangles of every region, `(T,)` int32. Jittable."""
    T = region.shape[0]
    return jax.ops.segment_sum(jnp.ones(T, jnp.int32), region, num_segments=T)


def region_vertex_counts(points, triangles, twins, labels, region):
    """Distinct vertices of every region, `(T,)` int32, and an int32 error code.

    **Arguments:** `points` `(V, 2)` (only `V` is used); `triangles` `(T, 3)`
    int32; `twins` `(3T,)` int32, the real twins (`tri.twins`, constrained
    edges *not* cut); `labels` `(3T,)` int8; `region` `(T,)` int32 (padding `T`).

    **Returns:** `(counts, error)`, `counts` `(T,)` int32 (capacity, slots
    `>= num_regions` zero) and `error`, an int32 `ErrorCode` scalar: the OR
    of `ErrorCode.CORRUPT_TWINS` if `twins` is not an involution and
    `ErrorCode.DUPLICATE_SEARCH_CAP` if the duplicate search did not settle
    every pair within its rounds (a safeguard: every round settles one), else
    0. Jittable. Called outside jit it
    runs six separately jitted stages (faster on XLA:CPU than one jit, see
    docs/performance.md) and compiles the fallback for overflowing candidate
    buffers only if it is needed; traced, it picks the branch with `lax.cond`.

    Method. Around a vertex `v`, the corners (half-edges leaving `v`) form
    *runs*: maximal sequences of consecutive corners in one region (a barrier
    edge lies inside a run). Corner `g` starts a run (at its clockwise end)
    when its edge is on the boundary or has another region on its other side.
    If `v` has no run start at all, all its corners are in one region (a
    barrier-edge tip, say); then its frontier corners stand in. A region has
    `v` once per run, except where it owns several runs of `v` (it touches
    itself at `v`: a pinch). Two runs of one region are never adjacent, so
    only interior vertices with 4 or more runs and boundary vertices with 3
    or more can have such repeats (about 5 % of the vertices at 1e6 uniform
    points); among those candidates, plus the tips, repeated `(vertex,
    region)` pairs are removed exactly by a few rounds of a hash table
    (`_duplicate_pairs`).
    """
    code, corrupt = _corner_runs(triangles, twins, region)
    per_vertex = per_vertex_sums(points, triangles, code)
    candidate, counts = _run_starts(triangles, per_vertex, code, labels, region)
    listed, num = _candidate_triangles(candidate)
    g, n = _candidate_half_edges(listed, candidate)
    if isinstance(num, jax.core.Tracer):  # traced (jit, vmap): decide on the device
        counts, error = _remove_duplicates(counts, g, n, num, triangles, candidate, region)
    elif int(num) <= listed.shape[0] and int(n) <= g.shape[0]:  # the usual case
        counts, error = _remove_listed_duplicates(counts, g, n, triangles, region)
    else:  # overflow of the candidate buffers: every half-edge (slow, compiled only when needed)
        counts, error = _remove_all_duplicates(counts, triangles, candidate, region)
    return counts, combine(corrupt, error)


def run_code(twins, region):
    """`(3T,)` int8 `2 * (starts a run) + (boundary half-edge)`, 0 for padding. Jittable.

    A corner (out-half-edge) starts a run when its edge is on the boundary or
    has another region across (module docs of `region_vertex_counts`; the
    repair's pinch search uses the same runs, `lepp.polygons._tips`).
    """
    nh = twins.shape[0]
    reg_h = per_half_edge(region)
    real = reg_h < region.shape[0]  # padding triangles have region T
    boundary = twins >= nh
    run = real & (boundary | (region[jnp.where(boundary, 0, twins) // 3] != reg_h))
    return (2 * run + (boundary & real)).astype(jnp.int8)  # int8: a quarter of the bytes (docs/performance.md)


def many_runs(packed):
    """Where a region may own two runs of a vertex: interior vertices with 4 or more run starts, boundary ones with 3 or more.

    **Arguments:** `packed` `(V,)` int32, `2 * runs + (on the boundary)` per
    vertex (`vertex_runs`). **Returns:** `(V,)` bool. Jittable.
    """
    runs = packed >> 1
    return (runs >= 4) | (((packed & 1) == 1) & (runs >= 3))


@jit
def _corner_runs(triangles, twins, region):
    """`run_code`, and the error code (`ErrorCode.CORRUPT_TWINS` or 0)."""
    nh = twins.shape[0]
    # twins must be an involution; else the counts mean nothing (corrupt arrays)
    real = per_half_edge(region) < region.shape[0]
    boundary = twins >= nh
    tw = jnp.where(boundary, 0, twins)
    corrupt = jnp.any(real & ~boundary & (twins[tw] != jnp.arange(nh, dtype=jnp.int32)))
    return run_code(twins, region), error_if(corrupt, ErrorCode.CORRUPT_TWINS)


@jit
def per_vertex_sums(points, triangles, code):
    """Per vertex, `2 * runs + (1 if on the boundary)`, `(V,)` int32.

    Its own jit: fused with `_corner_runs`, the scatter is slower on XLA:CPU
    (docs/performance.md).
    """
    return jax.ops.segment_sum(code.astype(jnp.int32), triangles.reshape(code.shape[0]), num_segments=points.shape[0])


@jit
def _run_starts(triangles, per_vertex, code, labels, region):
    """The `candidate` repeats `(3T,)` bool and the per-region counts before removing them `(T,)`."""
    T = triangles.shape[0]
    packed = per_vertex[triangles.reshape(3 * T)]
    runs = packed >> 1
    real = per_half_edge(region < T)
    start = (code >= 2) | (real & is_frontier(labels) & (runs == 0))
    candidate = start & (many_runs(packed) | (runs == 0))
    counts = jax.ops.segment_sum(start.reshape(T, 3).sum(axis=1, dtype=jnp.int32), region, num_segments=T)
    return candidate, counts


@jit
def _candidate_triangles(candidate):
    """The triangles holding a candidate, `(cap,)` int32 padded with `T`, and how many there are."""
    T = candidate.shape[0] // 3
    return _compact(candidate.reshape(T, 3).any(axis=1), _candidate_capacity(T))


@jit
def _candidate_half_edges(listed, candidate):
    """The candidate half-edges of the listed triangles, `(cap,)` int32 (in range), and how many.

    Up to 3 per listed triangle, compacted once more so that the hash rounds
    run on `cap` entries, not `3 cap` (docs/performance.md).
    """
    nh = candidate.shape[0]
    cap = listed.shape[0]
    g = (3 * listed[:, None] + jnp.arange(3, dtype=jnp.int32)).reshape(3 * cap)
    at, n = _compact(candidate.at[g].get(mode="fill", fill_value=False), cap)
    return jnp.minimum(g.at[at].get(mode="fill", fill_value=0), nh - 1), n


@jit
def _remove_listed_duplicates(counts, g, n, triangles, region):
    """`counts` minus the repeated `(vertex, region)` pairs among `g[:n]`; and the error code."""
    live = jnp.arange(g.shape[0], dtype=jnp.int32) < n
    dups, error = _duplicate_pairs(g, live, triangles.reshape(-1), region)
    return counts - dups, error


@jit
def _remove_all_duplicates(counts, triangles, candidate, region):
    """`counts` minus the repeated pairs among all candidates (fallback when the buffers overflow)."""
    h = jnp.arange(candidate.shape[0], dtype=jnp.int32)
    dups, error = _duplicate_pairs(h, candidate, triangles.reshape(-1), region)
    return counts - dups, error


@jit
def _remove_duplicates(counts, g, n, num, triangles, candidate, region):
    """Either removal, chosen on the device (`lax.cond`): for traced calls."""
    ok = (num <= _candidate_capacity(triangles.shape[0])) & (n <= g.shape[0])
    return jax.lax.cond(
        ok,
        lambda: _remove_listed_duplicates(counts, g, n, triangles, region),
        lambda: _remove_all_duplicates(counts, triangles, candidate, region),
    )


def _candidate_capacity(T: int) -> int:
    """Static number of candidate triangles handled without the full fallback.

    T/4: at 1e6 uniform points 11.5 % of the triangles hold a candidate.
    """
    return min(T, max(64, T // 4))


def _compact(mask: jax.Array, size: int):
    """`(buffer, count)`: the indices of the True entries of `(n,)` `mask`, in order.

    `buffer` is `(size,)` int32, padded with `n`; entries beyond `size` are
    dropped (check `count <= size`). Jittable.
    """
    n = mask.shape[0]
    pos = jnp.cumsum(mask.astype(jnp.int32)) - 1
    i = jnp.arange(n, dtype=jnp.int32)
    buf = jnp.full(size, n, jnp.int32).at[jnp.where(mask, pos, size)].set(i, mode="drop")
    return buf, pos[-1] + 1


def _table_size(K: int) -> int:
    """Slots of the hash table for `K` keys: a power of two >= 2K."""
    return 1 << max(1, (2 * K - 1).bit_length())


def _mix(x):
    """A 32-bit integer mixer (murmur3's finaliser), uint32 -> uint32."""
    x = x ^ (x >> 16)
    x = x * jnp.uint32(0x85EBCA6B)
    x = x ^ (x >> 13)
    x = x * jnp.uint32(0xC2B2AE35)
    return x ^ (x >> 16)


def _duplicate_pairs(g, live, origin, region):
    """Per region, how many of the half-edges `g[live]` repeat an `(origin vertex, region)` pair.

    **Arguments:** `g` `(K,)` int32 half-edge ids (in range), `live` `(K,)`
    bool; `origin` `(3T,)` int32; `region` `(T,)` int32.

    **Returns:** `(counts, error)`: `(T,)` int32 per region, and an int32
    scalar, `ErrorCode.DUPLICATE_SEARCH_CAP` if pairs were still open after
    `K + 1` rounds (cannot happen: see below), else 0.

    Exact for any input: in a round, all still-open entries with one key hash
    to one slot; the smallest position in the slot wins, and if its key is
    theirs they are all settled (one of them counted, the rest duplicates),
    else all retry with a fresh hash. Every round settles the winner's key in
    each occupied slot, so the loop ends; typically after 2-3 rounds.
    """
    K = g.shape[0]
    T = region.shape[0]
    p = jnp.arange(K, dtype=jnp.int32)
    v = origin[g]
    r = region[g // 3]
    size = _table_size(K)
    key = _mix(v.astype(jnp.uint32) * jnp.uint32(0x9E3779B1) ^ r.astype(jnp.uint32))

    def cond(s):
        i, open_, _ = s
        return (i <= K) & jnp.any(open_)

    def body(s):
        i, open_, dup = s
        salt = i.astype(jnp.uint32) * jnp.uint32(0x27D4EB2F)
        slot = (_mix(key ^ salt) & jnp.uint32(size - 1)).astype(jnp.int32)
        slot = jnp.where(open_, slot, size)
        table = jnp.full(size, K, jnp.int32).at[slot].min(p, mode="drop")
        w = jnp.minimum(table[jnp.minimum(slot, size - 1)], K - 1)
        settled = open_ & (v[w] == v) & (r[w] == r)
        return i + 1, open_ & ~settled, dup | (settled & (w != p))

    _, open_, dup = jax.lax.while_loop(cond, body, (jnp.int32(0), live, jnp.zeros(K, bool)))
    counts = jax.ops.segment_sum(dup.astype(jnp.int32), jnp.where(dup, r, T), num_segments=T)
    return counts, error_if(jnp.any(open_), ErrorCode.DUPLICATE_SEARCH_CAP)
