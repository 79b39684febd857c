"""Phases 2-3: labels, regions and per-region reductions, the one sequence of stages.

`labels_and_regions` and `region_stages` run the separately jitted stages
of `lepp.kernels` one after another (one fused jit was slower on XLA:CPU,
docs/performance.md), through a `run(f, *args)` hook: plain calls for one
triangulation (`analyze`, `mesh`), jitted `vmap`/`lax.map`/`shard_map`
wrappers over a batch axis (`lepp.batch`). `analyze` checks the error code
and returns NumPy arrays trimmed to the number of regions.
"""

from __future__ import annotations

import dataclasses

import numpy as np

import jax

from ..errors import combine, raise_on_error
from ..kernels import (
    edge_labels,
    find_regions,
    region_areas,
    region_perimeters,
    region_triangle_counts,
    region_vertex_counts,
)
from ..triangulation import Triangulation
from ._longest import decide_longest

__all__ = ["RegionArrays", "labels_and_regions", "region_stages", "RegionAnalysis", "analyze"]


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class RegionArrays:
    """Kernel outputs for triangulations of `T` slots; JAX arrays with leading batch axes `...`.

    - `longest`: `(..., T)` int32, local index of every triangle's longest edge.
    - `labels`: `(..., 3T)` int8, `EdgeLabel` of every half-edge.
    - `region`: `(..., T)` int32 region ids (padding triangles: `T`).
    - `root`: `(..., T)` int32, root triangle of every triangle's region.
    - `num_regions`: `(...)` int32.
    - `area`, `perimeter`: `(..., T)` float, per region (capacity `T`).
    - `num_triangles`: `(..., T)` int32 per region.
    - `num_vertices`: `(..., T)` int32 per region, or `None` if not asked for.
    - `error`: `(...)` int32 `lepp.errors.ErrorCode` per item (per shard for
      a union): the OR of the bits its kernels set (`find_regions`:
      `POINTER_JUMPING_CAP`; `region_vertex_counts`: `CORRUPT_TWINS`,
      `DUPLICATE_SEARCH_CAP`); non-zero means corrupt input.
    """

    longest: jax.Array
    labels: jax.Array
    region: jax.Array
    root: jax.Array
    num_regions: jax.Array
    area: jax.Array
    perimeter: jax.Array
    num_triangles: jax.Array
    num_vertices: jax.Array | None
    error: jax.Array


def _call(f, *args):
    return f(*args)


def labels_and_regions(longest, cut, valid, run=_call):
    """Edge labels and terminal-edge regions from the longest edges.

    **Arguments:** `longest` `(..., T)` int32 (`longest_edges_exact`); `cut`
    `(..., 3T)` int32 region twins (`Triangulation.region_twins`); `valid`
    `(..., T)` bool; `run(f, *args)` calls each stage (default: directly).

    **Returns:** `(labels, regions)`: `(..., 3T)` int8 and a `Regions`.
    """
    return run(edge_labels, longest, cut), run(find_regions, longest, cut, valid)


def region_stages(points, triangles, twins, cut, valid, longest, *, vertex_counts: bool = True,
                  run=_call) -> RegionArrays:
    """Labels, regions and per-region reductions: every stage of phases 2-3, in order.

    **Arguments:** `points` `(..., V, 2)` float; `triangles` `(..., T, 3)`
    int32; `twins`, `cut` `(..., 3T)` int32 (real and region twins); `valid`
    `(..., T)` bool; `longest` `(..., T)` int32; `vertex_counts`: also count
    distinct vertices per region; `run` as `labels_and_regions`.

    **Returns:** a `RegionArrays` (device arrays, not trimmed) whose `error`
    ORs the codes of every stage. Jittable with `run` left as is.
    """
    labels, reg = labels_and_regions(longest, cut, valid, run)
    area = run(region_areas, points, triangles, reg.region)
    perim = run(region_perimeters, points, triangles, labels, reg.region)
    ntri = run(region_triangle_counts, reg.region)
    nver, error = None, reg.error
    if vertex_counts:
        nver, err = run(region_vertex_counts, points, triangles, twins, labels, reg.region)
        error = run(combine, error, err)
    return RegionArrays(longest, labels, reg.region, reg.root, reg.num_regions, area, perim, ntri, nver, error)




@dataclasses.dataclass(frozen=True)
class RegionAnalysis:
    """Labels and terminal-edge regions of one triangulation (NumPy arrays).

    - `longest`: `(T,)` int32, local index of each triangle's longest edge.
    - `labels`: `(3T,)` int8, an `EdgeLabel` per half-edge.
    - `region`: `(T,)` int32, region id of each triangle in `[0, R)`.
    - `root`: `(R,)` int32, root triangle of each region.
    - `area`, `perimeter`: `(R,)` float; `num_triangles`, `num_vertices`: `(R,)` int32.
    """

    longest: np.ndarray
    labels: np.ndarray
    region: np.ndarray
    root: np.ndarray
    area: np.ndarray
    perimeter: np.ndarray
    num_triangles: np.ndarray
    num_vertices: np.ndarray

    @property
    def num_regions(self) -> int:
        return int(self.root.shape[0])


def analyze(tri: Triangulation, *, vertex_counts: bool = True) -> RegionAnalysis:
    """Label the edges of `tri`, find its terminal-edge regions and reduce per region.

    **Arguments:**

    - `tri`: a `Triangulation` (may be padded; padding is ignored).
    - `vertex_counts`: also count distinct vertices per region (one more stage).

    **Returns:** a `RegionAnalysis`. Not jittable (it trims to the dynamic
    number of regions); the stages it calls are. Raises `KernelError` with
    one message per bit of a stage's `lepp.errors.ErrorCode` (corrupt arrays).
    """
    pts, tris, twins, cut, valid_j = tri.device_arrays()
    longest = decide_longest(tri.points, tri.triangles, tris)[1]  # exactly, from float64 (lepp.analysis.longest_edges_exact)
    res = region_stages(pts, tris, twins, cut, valid_j, longest, vertex_counts=vertex_counts)
    raise_on_error(res.error, "region analysis")
    R = int(res.num_regions)
    valid = np.asarray(tri.valid)
    root = np.flatnonzero((np.asarray(res.root) == np.arange(tri.num_triangles)) & valid).astype(np.int32)
    return RegionAnalysis(
        longest=np.asarray(longest),
        labels=np.asarray(res.labels),
        region=np.asarray(res.region),
        root=root,
        area=np.asarray(res.area)[:R],
        perimeter=np.asarray(res.perimeter)[:R],
        num_triangles=np.asarray(res.num_triangles)[:R],
        num_vertices=np.asarray(res.num_vertices)[:R] if vertex_counts else np.full(R, -1, np.int32),
    )
