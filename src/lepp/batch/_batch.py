"""Many triangulations at once: a padded stack under `vmap`, or a disjoint union.

Two layouts (docs/jax.md, "Batches"):

- `TriangulationBatch`, the **padded stack**: every item padded to common
  bucket sizes `(T, V)` and stacked along a leading batch axis `B`, with the
  `valid` mask marking real triangles. `analyze_stack` runs the kernels under
  `jax.vmap`; a user's own per-triangulation function vmaps the same way.
- `TriangulationUnion`, the **disjoint union** (as jraph batches graphs):
  items laid end to end in one triangulation, vertex and half-edge indices
  shifted by offsets. No twin joins two items, so the single-triangulation
  kernels run once over the union unchanged; regions of an item are a
  contiguous range of region ids (they are numbered in triangle order), and
  `region_offsets` tells where each item's range starts.

Both shard their leading axis over a 1-D device mesh (`batch_mesh`,
`shard_batch`): every device runs the kernels on its own block with
`jax.shard_map`, with no communication. A union is built as several packed
unions (shards) of moderate size, a multiple of the number of devices; each
device runs its shards one after another (`lax.map`).

`analyze_batch` is the host driver (stack or union, every device, error
checks, split into one `RegionAnalysis` per item). `analyze_stack` and
`analyze_union` are its jittable parts for use inside JAX programs.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Literal, Sequence

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from ..analysis import RegionAnalysis, RegionArrays, longest_edges_exact, region_stages
from ..errors import KernelError, describe
from ..kernels import longest_edges
from ..triangulation import Triangulation, bucket_size

__all__ = [
    "TriangulationBatch",
    "TriangulationUnion",
    "RegionArrays",
    "UnionAnalysis",
    "bucket_shapes",
    "batch_mesh",
    "shard_batch",
    "analyze_stack",
    "analyze_union",
    "analyze_batch",
    "stack_longest_edges",
]

#: Name of the mesh axis the batch is sharded over.
BATCH_AXIS = "batch"

#: Default triangles per union shard: measured best on XLA:CPU (docs/jax.md).
SHARD_TRIANGLES = 1 << 18


# --- layouts ---------------------------------------------------------------


def _as_list(tris) -> list[Triangulation]:
    tris = list(tris)
    if not tris:
        raise ValueError("need at least one triangulation")
    for i, t in enumerate(tris):
        if not isinstance(t, Triangulation):
            raise ValueError(f"item {i} is a {type(t).__name__}, not a lepp.Triangulation")
    return tris


def _float_dtype(tris) -> np.dtype:
    return np.result_type(*[np.asarray(t.points).dtype for t in tris])


def _shape(t_max: int, v_max: int, num_triangles, num_points, what: str) -> tuple[int, int]:
    T = bucket_size(t_max) if num_triangles is None else int(num_triangles)
    V = bucket_size(v_max) if num_points is None else int(num_points)
    if T < t_max:
        raise ValueError(f"num_triangles={T} is smaller than the largest {what} ({t_max} triangles)")
    if V < v_max:
        raise ValueError(f"num_points={V} is smaller than the largest {what} ({v_max} points)")
    if 3 * T > np.iinfo(np.int32).max:
        raise ValueError(f"{T} triangle slots overflow int32 half-edge ids: use more shards")
    return T, V


def bucket_shapes(tris: Sequence[Triangulation], num_triangles: int | None = None,
                  num_points: int | None = None) -> tuple[int, int]:
    """Common padded shape `(T, V)` for a list of triangulations.

    Defaults: the power-of-two buckets (`bucket_size`) of the largest item, so
    batches of similar items share one compiled shape. Raises `ValueError` if
    a given size is smaller than an item.
    """
    tris = _as_list(tris)
    return _shape(max(t.num_triangles for t in tris), max(t.num_points for t in tris),
                  num_triangles, num_points, "item")


def _offsets(groups: list[list[Triangulation]]) -> tuple[np.ndarray, np.ndarray]:
    """`(S, K + 1)` point and triangle offsets of the items of every group (int64)."""
    K = max(1, max(len(g) for g in groups))
    p_off = np.zeros((len(groups), K + 1), np.int64)
    t_off = np.zeros((len(groups), K + 1), np.int64)
    for s, g in enumerate(groups):
        p_off[s, 1:] = np.cumsum([t.num_points for t in g] + [0] * (K - len(g)))
        t_off[s, 1:] = np.cumsum([t.num_triangles for t in g] + [0] * (K - len(g)))
    return p_off, t_off


def _pack(groups, p_off, t_off, T: int, V: int, dtype) -> Triangulation:
    """Group `s` laid end to end in slot `s` of a `(S, T)` / `(S, V)` stack (host, NumPy).

    Vertex and half-edge ids are shifted by the offsets, boundary twins become
    the sentinel `3T`; the slots left over are padded as `Triangulation.pad`
    pads (triangles `(0, 0, 0)` with boundary twins, `valid=False`; points
    copies of the group's point 0). An empty group is a filler item. Every
    field is concatenated once over all items and copied in one slice per group.
    """
    S = len(groups)
    points = np.zeros((S, V, 2), dtype)
    triangles = np.zeros((S, T, 3), np.int32)
    twins = np.full((S, 3 * T), 3 * T, np.int32)
    valid = np.zeros((S, T), bool)
    constrained = np.zeros((S, 3 * T), bool)
    items = [t for g in groups for t in g]
    if not items:
        return Triangulation(points, triangles, twins, valid, constrained)
    n = np.array([len(g) for g in groups])
    ss = np.repeat(np.arange(S), n)
    kk = np.arange(ss.size) - np.repeat(np.cumsum(n) - n, n)
    v0, t0 = p_off[ss, kk], t_off[ss, kk]
    nt = t_off[ss, kk + 1] - t0

    def cat(field, dt=None):
        return np.concatenate([np.asarray(getattr(t, field), dt) for t in items])

    all_points = cat("points", dtype)
    # int32 arithmetic: `_shape` checked that 3T and the vertex offsets fit
    all_tris = cat("triangles") + np.repeat(v0.astype(np.int32), nt)[:, None]
    tw = cat("twins")
    all_twins = np.where(tw >= np.repeat((3 * nt).astype(np.int32), 3 * nt), np.int32(3 * T),
                         tw + np.repeat((3 * t0).astype(np.int32), 3 * nt))
    all_valid, all_con = cat("valid"), cat("constrained")
    pv = np.concatenate([[0], np.cumsum(p_off[np.arange(S), n])])  # group starts in the concatenation
    pt = np.concatenate([[0], np.cumsum(t_off[np.arange(S), n])])
    for s in np.flatnonzero(n).tolist():
        nvs, nts = pv[s + 1] - pv[s], pt[s + 1] - pt[s]
        points[s, :nvs] = all_points[pv[s]: pv[s + 1]]
        points[s, nvs:] = points[s, 0]
        triangles[s, :nts] = all_tris[pt[s]: pt[s + 1]]
        twins[s, : 3 * nts] = all_twins[3 * pt[s]: 3 * pt[s + 1]]
        valid[s, :nts] = all_valid[pt[s]: pt[s + 1]]
        constrained[s, : 3 * nts] = all_con[3 * pt[s]: 3 * pt[s + 1]]
    return Triangulation(points, triangles, twins, valid, constrained)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class TriangulationBatch:
    """`B` triangulations padded to `(T, V)` and stacked; a pytree.

    - `stack`: a `Triangulation` whose leaves carry a leading batch axis:
      `points` `(B, V, 2)` float, `triangles` `(B, T, 3)` int32, `twins`
      `(B, 3T)` int32 (sentinel `3T`), `valid` `(B, T)` bool, `constrained`
      `(B, 3T)` bool. `jax.vmap` a function of one `Triangulation` over it.
    - `num_points`, `num_triangles`: `(B,)` int32, each item's size before
      padding; `0` for filler items that only pad the batch axis.

    Build with `from_triangulations`; padding as `Triangulation.pad` pads.
    """

    stack: Triangulation
    num_points: np.ndarray
    num_triangles: np.ndarray

    @classmethod
    def from_triangulations(cls, tris: Sequence[Triangulation], *, num_triangles: int | None = None,
                            num_points: int | None = None, batch_size: int | None = None,
                            ) -> "TriangulationBatch":
        """Pad every item to `(num_triangles, num_points)` and stack them (host, NumPy).

        **Arguments:**

        - `tris`: the triangulations (any sizes; points are cast to a common float dtype).
        - `num_triangles`, `num_points`: padded shape, default `bucket_shapes(tris)`.
        - `batch_size`: pad the batch axis with filler items to this many
          (default `len(tris)`); e.g. `bucket_size(len(tris), 1)` to recompile
          rarely when the number of items varies.
        """
        tris = _as_list(tris)
        T, V = bucket_shapes(tris, num_triangles, num_points)
        B = len(tris) if batch_size is None else int(batch_size)
        if B < len(tris):
            raise ValueError(f"batch_size={B} is smaller than the number of items ({len(tris)})")
        groups = [[t] for t in tris] + [[]] * (B - len(tris))
        p_off, t_off = _offsets(groups)
        stack = _pack(groups, p_off, t_off, T, V, _float_dtype(tris))
        return cls(stack, p_off[:, 1].astype(np.int32), t_off[:, 1].astype(np.int32))

    @property
    def batch_size(self) -> int:
        """Number of stacked items `B`, fillers included."""
        return int(self.stack.triangles.shape[0])

    @property
    def num_items(self) -> int:
        """Number of real (non-filler) items."""
        return int(np.count_nonzero(np.asarray(self.num_triangles)))

    def pad_batch(self, batch_size: int) -> "TriangulationBatch":
        """Append filler items up to `batch_size` (host)."""
        B = self.batch_size
        if batch_size < B:
            raise ValueError(f"batch_size={batch_size} is smaller than the batch ({B})")
        if batch_size == B:
            return self
        T, V = self.stack.triangles.shape[1], self.stack.points.shape[1]
        extra = [[]] * (batch_size - B)
        fill = _pack(extra, *_offsets(extra), T, V, np.asarray(self.stack.points).dtype)
        stack = jax.tree.map(lambda x, f: np.concatenate([np.asarray(x), f]), self.stack, fill)
        zeros = np.zeros(batch_size - B, np.int32)
        return TriangulationBatch(stack, np.concatenate([np.asarray(self.num_points), zeros]),
                                  np.concatenate([np.asarray(self.num_triangles), zeros]))

    def item(self, i: int) -> Triangulation:
        """Item `i` as a `Triangulation` of its original size (host)."""
        T = int(np.asarray(self.num_triangles)[i])
        V = int(np.asarray(self.num_points)[i])
        if T == 0:
            raise ValueError(f"item {i} is a filler item")
        s = jax.tree.map(lambda x: np.asarray(x[i]), self.stack)
        Tp = s.triangles.shape[0]
        tw = np.where(s.twins[: 3 * T] >= 3 * Tp, 3 * T, s.twins[: 3 * T]).astype(np.int32)
        return Triangulation(s.points[:V], s.triangles[:T], tw, s.valid[:T], s.constrained[: 3 * T])

    def split(self, res: "RegionArrays") -> list[RegionAnalysis]:
        """One `RegionAnalysis` per real item from `analyze_stack(self)` (host).

        Equal, item by item, to `lepp.analyze(self.item(i))`.
        """
        h = _host(res)  # with several processes: this process's rows only
        nt = np.asarray(self.num_triangles).astype(np.int64)
        rows = np.flatnonzero(nt)
        zeros = np.zeros(rows.size, np.int64)
        return _split(h, rows, zeros, nt[rows], zeros)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class TriangulationUnion:
    """Items laid end to end in `S` packed triangulations (one per shard); a pytree.

    - `packed`: a `TriangulationBatch` of the `S` packed unions (`S = 1`: one
      triangulation), each padded to the same bucket sizes.
    - `point_offsets`: `(S, K + 1)` int32; item `k` of shard `s` owns points
      `[point_offsets[s, k], point_offsets[s, k + 1])` of `packed.stack.points[s]`.
    - `triangle_offsets`: `(S, K + 1)` int32, the same for triangles (its
      half-edges are `3 *` those). Items `i` are in shard `i // K`, position
      `i % K`; zero-size items at the end are fillers.
    """

    packed: TriangulationBatch
    point_offsets: np.ndarray
    triangle_offsets: np.ndarray

    @classmethod
    def from_triangulations(cls, tris: Sequence[Triangulation], *, num_shards: int | None = None,
                            shard_triangles: int = SHARD_TRIANGLES, shard_multiple: int = 1,
                            num_triangles: int | None = None, num_points: int | None = None,
                            ) -> "TriangulationUnion":
        """Pack the items into disjoint unions, `num_shards` of them (host, NumPy).

        **Arguments:**

        - `tris`: the triangulations (any sizes).
        - `num_shards`: number of unions. Default: as many as it takes to keep
          each near `shard_triangles` triangles (at least one item each),
          rounded up to a multiple of `shard_multiple` (the number of devices).
        - `num_triangles`, `num_points`: padded size of every union (default:
          the power-of-two bucket of the largest).

        Consecutive items go to the same shard, `ceil(len / num_shards)` per
        shard. Shards on one device run one after another (`lax.map`), each
        a single call of the kernels: moderate unions stay in cache and beat
        one giant union on CPU (see docs/jax.md); on a GPU raise
        `shard_triangles`.
        """
        tris = _as_list(tris)
        if num_shards is None:
            per = max(1, int(shard_triangles) // max(t.num_triangles for t in tris))
            m = max(1, int(shard_multiple))
            num_shards = -(-(-(-len(tris) // per)) // m) * m
        if num_shards < 1:
            raise ValueError(f"num_shards must be >= 1, got {num_shards}")
        K = -(-len(tris) // num_shards)
        groups = [tris[s * K: (s + 1) * K] for s in range(num_shards)]
        p_off, t_off = _offsets(groups)
        T, V = _shape(int(t_off[:, -1].max()), int(p_off[:, -1].max()), num_triangles, num_points, "union")
        if p_off[:, -1].max() > np.iinfo(np.int32).max:
            raise ValueError("union too large for int32 vertex ids: use more shards")
        stack = _pack(groups, p_off, t_off, T, V, _float_dtype(tris))
        packed = TriangulationBatch(stack, p_off[:, -1].astype(np.int32), t_off[:, -1].astype(np.int32))
        return cls(packed, p_off.astype(np.int32), t_off.astype(np.int32))

    @property
    def num_shards(self) -> int:
        return self.packed.batch_size

    @property
    def num_items(self) -> int:
        """Number of real (non-empty) items."""
        return int(np.count_nonzero(np.diff(np.asarray(self.triangle_offsets), axis=1)))

    def split(self, res: "UnionAnalysis") -> list[RegionAnalysis]:
        """One `RegionAnalysis` per real item from `analyze_union(self)` (host).

        Equal, item by item, to `lepp.analyze` of the original triangulations.
        """
        h = _host(res.arrays)
        roff = _local_rows(res.region_offsets).astype(np.int64)
        toff = np.asarray(self.triangle_offsets).astype(np.int64)
        rows, k = np.nonzero(toff[:, 1:] > toff[:, :-1])  # real items, in item order
        return _split(h, rows, toff[rows, k], toff[rows, k + 1], roff[rows, k])


# --- results ---------------------------------------------------------------


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class UnionAnalysis:
    """`analyze_union` output: `arrays` (a `RegionArrays` with leading axis `S`)
    and `region_offsets` `(S, K + 1)` int32: item `k` of shard `s` owns regions
    `[region_offsets[s, k], region_offsets[s, k + 1])`."""

    arrays: RegionArrays
    region_offsets: jax.Array


def _local_rows(x) -> np.ndarray:
    """The rows of a batch-sharded array this process holds, in order (all of them on one host)."""
    if getattr(x, "is_fully_addressable", True):
        return np.asarray(x)
    shards = sorted(x.addressable_shards, key=lambda s: s.index[0].start or 0)
    rows, seen = [], set()
    for s in shards:  # replicated copies of a block appear once
        if (s.index[0].start, s.index[0].stop) not in seen:
            seen.add((s.index[0].start, s.index[0].stop))
            rows.append(np.asarray(s.data))
    return np.concatenate(rows)


def _host(tree):
    return jax.tree.map(_local_rows, tree)


def _split(h: RegionArrays, rows, t0, t1, r0) -> list[RegionAnalysis]:
    """Item `i`: triangle slots `[t0[i], t1[i])` of row `rows[i]`, regions from `r0[i]` (host).

    The item's regions are the roots in its slot range (valid triangles that
    are their own root), in order; padding triangles (region id = capacity)
    get the item's own slot count, as `lepp.analyze` gives them.
    """
    cap = h.region.shape[-1]
    roots = np.flatnonzero((h.root == np.arange(cap)) & (h.region < cap))  # flat over rows
    base = rows * cap + t0
    lo, hi = np.searchsorted(roots, base), np.searchsorted(roots, rows * cap + t1)
    out = []
    for r, a, b, q, i0, i1, o in zip(*(x.tolist() for x in (rows, t0, t1, r0, lo, hi, base))):
        R = i1 - i0
        region = h.region[r, a:b]
        out.append(RegionAnalysis(
            longest=h.longest[r, a:b],
            labels=h.labels[r, 3 * a: 3 * b],
            region=np.where(region < cap, region - q, b - a).astype(np.int32),
            root=(roots[i0:i1] - o).astype(np.int32),
            area=h.area[r, q: q + R],
            perimeter=h.perimeter[r, q: q + R],
            num_triangles=h.num_triangles[r, q: q + R],
            num_vertices=(h.num_vertices[r, q: q + R] if h.num_vertices is not None
                          else np.full(R, -1, np.int32)),
        ))
    return out


# --- devices ---------------------------------------------------------------


def batch_mesh(devices=None) -> Mesh:
    """A 1-D `Mesh` over `devices` (default `jax.devices()`: every device of every process)."""
    devs = jax.devices() if devices is None else list(devices)
    if not devs:
        raise ValueError("need at least one device")
    return Mesh(np.asarray(devs), (BATCH_AXIS,))


def _local_multiple(mesh: Mesh) -> int:
    """Items per process must be a multiple of its devices in the mesh."""
    me = jax.process_index()
    return sum(1 for d in mesh.devices.flat if d.process_index == me)


def shard_batch(batch, mesh: Mesh):
    """Place a `TriangulationBatch` or `TriangulationUnion` on `mesh`, split along its batch axis.

    A batch is first padded with filler items to a multiple of the mesh size
    (a union must already have a multiple of the mesh's devices as shards:
    build it with `shard_multiple=mesh.size`). With several processes (`jax.distributed`),
    each passes *its own* items (same padded shapes everywhere) and gets a
    global array (`jax.make_array_from_process_local_data`). Host-side sizes
    and offsets stay NumPy.
    """
    n = _local_multiple(mesh)
    if n == 0:
        raise ValueError("the mesh has no device of this process")
    if isinstance(batch, TriangulationUnion):
        if batch.num_shards % n:
            raise ValueError(f"union has {batch.num_shards} shards; need a multiple of {n} "
                             f"(build it with shard_multiple={n})")
        return dataclasses.replace(batch, packed=shard_batch(batch.packed, mesh))
    if not isinstance(batch, TriangulationBatch):
        raise ValueError(f"expected a TriangulationBatch or TriangulationUnion, got {type(batch).__name__}")
    B = batch.batch_size
    batch = batch.pad_batch(-(-B // n) * n)
    return dataclasses.replace(batch, stack=jax.tree.map(functools.partial(_put, mesh=mesh), batch.stack))


def _put(x, mesh: Mesh):
    """`x` split along its first axis over `mesh` (this process's rows when there are several)."""
    sharding = NamedSharding(mesh, PartitionSpec(BATCH_AXIS))
    if jax.process_count() == 1:
        return jax.device_put(x, sharding)
    return jax.make_array_from_process_local_data(sharding, np.asarray(x))


def _check_mesh(n: int, mesh: Mesh | None, what: str) -> None:
    if mesh is not None and n % mesh.size:
        raise ValueError(f"{what} ({n}) is not a multiple of the mesh's devices "
                         f"({mesh.size}): place it with lepp.shard_batch first")


# --- kernels over the batch axis ---------------------------------------------


def _per_item(f, method: str):
    """`f` over a leading axis: plain `f` when it has length 1, else `vmap(f)` (all items at
    once) or `lax.map(f)` (one after another inside the same program)."""

    def g(*args):
        if args[0].shape[0] == 1:
            return jax.tree.map(lambda x: x[None], f(*(a[0] for a in args)))
        if method == "vmap":
            return jax.vmap(f)(*args)
        return jax.lax.map(lambda a: f(*a), args)

    return g


@functools.lru_cache(maxsize=None)
def _batched(f, mesh: Mesh | None, method: str):
    """Jitted `f` over the batch axis, on every device of `mesh` in parallel (cached)."""
    g = _per_item(f, method)
    if mesh is not None:
        spec = PartitionSpec(BATCH_AXIS)
        g = jax.shard_map(g, mesh=mesh, in_specs=spec, out_specs=spec, check_vma=False)
    return jax.jit(g)


def stack_longest_edges(stack: Triangulation) -> np.ndarray:
    """`lepp.longest_edges_exact` of every item of a stacked triangulation (host).

    **Arguments:** `stack` with `points` `(B, V, 2)` and `triangles`
    `(B, T, 3)` (a `TriangulationBatch.stack` or `TriangulationUnion.packed.stack`,
    before `shard_batch`).

    **Returns:** `(B, T)` int32, decided exactly from the float64 widening of
    the points (`lepp.analysis.longest_edges_exact`).
    """
    points, triangles = np.asarray(stack.points), np.asarray(stack.triangles)
    return np.stack([longest_edges_exact(p, t) for p, t in zip(points, triangles)])


def _cut(twins, constrained):
    """`Triangulation.region_twins` inside jit: constrained half-edges become boundary."""
    return jnp.where(constrained, twins.shape[0], twins).astype(twins.dtype)


def _region_offsets(root, valid, triangle_offsets):
    """Regions are numbered by root triangle: the first region id of every item."""
    T = root.shape[0]
    is_root = (root == jnp.arange(T, dtype=root.dtype)) & valid
    before = jnp.concatenate([jnp.zeros(1, jnp.int32), jnp.cumsum(is_root, dtype=jnp.int32)])
    return before[triangle_offsets]


def _analyze(stack: Triangulation, mesh: Mesh | None, vertex_counts: bool, method: str,
             longest=None) -> RegionArrays:
    """The stages of `lepp.analyze`, each jitted over the batch axis (staged: faster on XLA:CPU).

    `longest` `(B, T)` int32 from `stack_longest_edges`, or None to decide the
    longest edges inside, in the points' dtype.
    """
    if method not in ("vmap", "map"):
        raise ValueError(f"unknown method {method!r}; use 'vmap' or 'map'")

    def run(f, *args):
        return _batched(f, mesh, method)(*args)

    cut = run(_cut, stack.twins, stack.constrained)
    if longest is None:
        longest = run(longest_edges, stack.points, stack.triangles)
    return region_stages(stack.points, stack.triangles, stack.twins, cut, stack.valid, longest,
                         vertex_counts=vertex_counts, run=run)


def analyze_stack(batch: TriangulationBatch, *, vertex_counts: bool = True,
                  mesh: Mesh | None = None, method: Literal["vmap", "map"] = "vmap",
                  longest=None) -> RegionArrays:
    """Labels, regions and per-region reductions of every item of a padded stack.

    **Arguments:**

    - `batch`: a `TriangulationBatch` (on one device, or placed with `shard_batch`).
    - `vertex_counts`: also count distinct vertices per region.
    - `mesh`: run each device's block of the batch on that device
      (`jax.shard_map`); the batch size must be a multiple of `mesh.size`.
    - `method`: `"vmap"` runs the kernels under `jax.vmap` (all items of a
      device at once: best for many small items); `"map"` under `lax.map`
      (one item after another in one program: large items).
    - `longest`: `(B, T)` int32, every triangle's longest edge decided
      exactly on the host (`stack_longest_edges` of the stack, placed like
      the batch), as `analyze_batch` passes it. None decides them inside the
      kernels from the points in their own dtype: float32 unless JAX's x64
      mode is on, so near-ties may go the other way (docs/jax.md).

    **Returns:** a `RegionArrays` with leading axis `B`; item `i` equals the
    single-triangulation kernels on `batch.item(i)` padded to `(T, V)`.
    Jittable (per-stage jits nest). Check `error` (or use `analyze_batch`,
    which does).
    """
    _check_mesh(batch.stack.triangles.shape[0], mesh, "batch size")
    return _analyze(batch.stack, mesh, vertex_counts, method, longest)


def analyze_union(union: TriangulationUnion, *, vertex_counts: bool = True,
                  mesh: Mesh | None = None, longest=None) -> UnionAnalysis:
    """Labels, regions and per-region reductions of a disjoint union, one kernel call per shard.

    **Arguments:** as `analyze_stack` (`longest` is `(S, T)`, one row per
    shard); the number of shards must be a multiple of `mesh.size`.

    **Returns:** a `UnionAnalysis`: per-shard `RegionArrays` over the union's
    slots (global triangle and region ids) and each item's first region id.
    The shards of one device run one after another (`lax.map`). Jittable.
    `union.split` turns it into per-item results.
    """
    _check_mesh(union.packed.stack.triangles.shape[0], mesh, "number of shards")
    arrays = _analyze(union.packed.stack, mesh, vertex_counts, "map", longest)
    offsets = union.triangle_offsets
    offsets = jnp.asarray(offsets) if mesh is None else _put(offsets, mesh)
    region_offsets = _batched(_region_offsets, mesh, "map")(arrays.root, union.packed.stack.valid, offsets)
    return UnionAnalysis(arrays, region_offsets)


def analyze_batch(tris: Sequence[Triangulation], *, form: Literal["union", "stack"] = "union",
                  vertex_counts: bool = True, devices=None, num_triangles: int | None = None,
                  num_points: int | None = None, batch_size: int | None = None,
                  shard_triangles: int = SHARD_TRIANGLES) -> list[RegionAnalysis]:
    """`lepp.analyze` of many triangulations at once, on every device (host driver).

    **Arguments:**

    - `tris`: the triangulations (any sizes).
    - `form`: `"union"` (disjoint unions of about `shard_triangles`
      triangles, spread over the devices; fastest on CPU) or `"stack"`
      (padded stack under `vmap`).
    - `vertex_counts`: also count distinct vertices per region.
    - `devices`: the devices to shard the batch over (default `jax.devices()`).
    - `num_triangles`, `num_points`: padded shapes (default: power-of-two
      buckets of the largest item, or union, for `"union"`).
    - `batch_size`: `"stack"` only, pad the batch axis to this many items
      (then to a multiple of the number of devices).
    - `shard_triangles`: `"union"` only, about how many triangles go into one
      union (`TriangulationUnion.from_triangulations`).

    **Returns:** one `RegionAnalysis` per item, in order, equal to
    `lepp.analyze(tri)`. Raises `KernelError` naming the first item (for
    `"union"`: the items of the first shard) whose kernels reported an
    error, with one message per failure (`lepp.errors.describe`). Single
    process only (see docs/jax.md for several hosts).
    """
    tris = _as_list(tris)
    mesh = batch_mesh(devices)
    if jax.process_count() > 1:
        raise ValueError("analyze_batch runs in one process; with jax.distributed use shard_batch + "
                         "analyze_stack / analyze_union on each process's items (docs/jax.md)")
    run_on = mesh if mesh.size > 1 else None  # one device: no shard_map (same programs as without)
    if form == "stack":
        batch = TriangulationBatch.from_triangulations(
            tris, num_triangles=num_triangles, num_points=num_points, batch_size=batch_size)
        batch = batch.pad_batch(-(-batch.batch_size // mesh.size) * mesh.size)  # as shard_batch would
        longest = _put(stack_longest_edges(batch.stack), mesh)
        batch = shard_batch(batch, mesh)
        res = analyze_stack(batch, vertex_counts=vertex_counts, mesh=run_on, longest=longest)
        err = np.asarray(res.error)
        where = [f"item {i}" for i in range(err.size)]
        out = batch.split(res)
    elif form == "union":
        if batch_size is not None:
            raise ValueError("batch_size applies to form='stack' only")
        union = TriangulationUnion.from_triangulations(
            tris, shard_triangles=shard_triangles, shard_multiple=mesh.size,
            num_triangles=num_triangles, num_points=num_points)
        longest = _put(stack_longest_edges(union.packed.stack), mesh)
        union = shard_batch(union, mesh)
        res = analyze_union(union, vertex_counts=vertex_counts, mesh=run_on, longest=longest)
        err = np.asarray(res.arrays.error)
        K = union.triangle_offsets.shape[1] - 1
        where = [f"items {s * K}..{min(len(tris), (s + 1) * K) - 1} (one union shard)" for s in range(err.size)]
        out = union.split(res)
    else:
        raise ValueError(f"unknown form {form!r}; use 'union' or 'stack'")
    bad = np.flatnonzero(err)
    if bad.size:
        b = int(bad[0])
        more = f" ({bad.size - 1} more with errors)" if bad.size > 1 else ""
        raise KernelError(f"{where[b]}: {'; '.join(describe(err[b]))} (corrupt triangulation arrays?){more}")
    return out
