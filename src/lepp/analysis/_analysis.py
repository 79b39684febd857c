"""Host driver for phases 2-3: labels, regions and per-region reductions.

Runs the separately jitted stages one after another (one fused jit was
slower on XLA:CPU, see docs/performance.md), checks their error codes and
returns NumPy arrays trimmed to the number of regions.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import raise_on_error
from ._longest import decide_longest
from ..kernels import edge_labels
from ..kernels import (
    region_areas,
    region_perimeters,
    region_triangle_counts,
    region_vertex_counts,
)
from ..kernels import find_regions
from ..triangulation import Triangulation

__all__ = ["RegionAnalysis", "analyze"]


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
    labels = edge_labels(longest, cut)
    reg = find_regions(longest, cut, valid_j)
    # every stage is dispatched before the host first waits on an error code
    area = region_areas(pts, tris, reg.region)
    perim = region_perimeters(pts, tris, labels, reg.region)
    ntri = region_triangle_counts(reg.region)
    raise_on_error(reg.error, "region pointer jumping")
    if vertex_counts:
        nver, err = region_vertex_counts(pts, tris, twins, labels, reg.region)
        raise_on_error(err, "vertex counting")
    R = int(reg.num_regions)
    valid = np.asarray(tri.valid)
    region = np.asarray(reg.region)
    root = np.flatnonzero((np.asarray(reg.root) == np.arange(tri.num_triangles)) & valid).astype(np.int32)
    return RegionAnalysis(
        longest=np.asarray(longest),
        labels=np.asarray(labels),
        region=region,
        root=root,
        area=np.asarray(area)[:R],
        perimeter=np.asarray(perim)[:R],
        num_triangles=np.asarray(ntri)[:R],
        num_vertices=np.asarray(nver)[:R] if vertex_counts else np.full(R, -1, np.int32),
    )
