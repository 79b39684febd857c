"""Polygon meshes of many triangulations: small items meshed together as disjoint unions.

`mesh_unions` groups consecutive items into unions of at most
`max_union_triangles` triangles, padded to power-of-two buckets (so a run of
items of many sizes compiles `lepp.mesh`'s kernels for a handful of shapes),
and meshes each union with one `lepp.mesh` call; an item larger than the
budget is meshed alone. `mesh_batch` cuts every union's mesh back into one
`PolygonMesh` per item, equal array for array to `lepp.mesh` of that item:
items share no vertex, so every polygon, region and tip of a union belongs
to one item, and items laid end to end keep their numbering order
(polygons and regions are numbered in increasing root-triangle id, tips in
increasing vertex id).
"""

from __future__ import annotations

import dataclasses
from typing import Callable, Iterator, NamedTuple, Sequence

import jax
import numpy as np

from ..polygons import PolygonMesh, Repair, mesh
from ..triangulation import Triangulation, bucket_size, fine_bucket_size
from ._batch import TriangulationBatch, TriangulationUnion

__all__ = ["MAX_UNION_TRIANGLES", "UnionMesh", "mesh_unions", "mesh_batch"]

#: Default triangle budget of one union: 2^18 keeps a union in cache (faster than 2^20, docs/performance.md).
MAX_UNION_TRIANGLES = 1 << 18


class UnionMesh(NamedTuple):
    """The mesh of consecutive items meshed as one disjoint union.

    - `items`: `(K,)` int64, the items' positions in the input sequence.
    - `mesh`: the `PolygonMesh` of their union (padded: its triangulation has
      invalid triangles and copies of a point after the items).
    - `point_offsets`, `triangle_offsets`: `(K + 1,)` int64; item `items[k]`
      owns points `[point_offsets[k], point_offsets[k + 1])` and triangles
      `[triangle_offsets[k], triangle_offsets[k + 1])` of the union.
    """

    items: np.ndarray
    mesh: PolygonMesh
    point_offsets: np.ndarray
    triangle_offsets: np.ndarray


def _triangulations(items, triangulator: str) -> list[Triangulation]:
    if isinstance(items, TriangulationBatch):
        return [items.item(i) for i in range(items.batch_size) if int(np.asarray(items.num_triangles)[i])]
    out = []
    for i, x in enumerate(items):
        if isinstance(x, Triangulation):
            out.append(x)
        else:
            try:
                out.append(Triangulation.from_points(x, method=triangulator))
            except ValueError as e:
                raise ValueError(f"item {i}: {e}") from None
    return out


def _groups(tris: Sequence[Triangulation], budget: int) -> list[list[int]]:
    """Consecutive items grouped so that each group holds at most `budget` triangles (or one item)."""
    groups, cur, size = [], [], 0
    for i, t in enumerate(tris):
        if cur and size + t.num_triangles > budget:
            groups.append(cur)
            cur, size = [], 0
        cur.append(i)
        size += t.num_triangles
    if cur:
        groups.append(cur)
    return groups


def mesh_unions(tris: Sequence[Triangulation], repair: str = "max-area", *,
                max_union_triangles: int = MAX_UNION_TRIANGLES,
                callback: Callable[[int], None] | None = None) -> Iterator[UnionMesh]:
    """The meshes of `tris`, consecutive small items meshed together (host; not jittable).

    **Arguments:** `tris`: `Triangulation`s of any sizes; `repair`: the
    criterion of `lepp.mesh`; `max_union_triangles`: the triangle budget of
    one union (an item above it is meshed alone, padded to its power-of-two
    bucket); `callback(n)` after each union, with its number of items.

    **Yields:** `UnionMesh`es, covering the items in order.
    """
    tris = list(tris)
    for group in _groups(tris, int(max_union_triangles)):
        if len(group) == 1:
            t = tris[group[0]]
            m = mesh(t.pad(bucket_size(t.num_triangles), bucket_size(t.num_points)), repair)
            poff, toff = np.array([0, t.num_points]), np.array([0, t.num_triangles])
        else:
            union = TriangulationUnion.from_triangulations([tris[i] for i in group], num_shards=1)
            m = mesh(jax.tree.map(lambda x: np.asarray(x)[0], union.packed.stack), repair)
            poff, toff = np.asarray(union.point_offsets)[0], np.asarray(union.triangle_offsets)[0]
        yield UnionMesh(np.asarray(group, np.int64), m, poff.astype(np.int64), toff.astype(np.int64))
        if callback is not None:
            callback(len(group))


def _item_mesh(u: UnionMesh, k: int, tri: Triangulation) -> PolygonMesh:
    """Item `k` of a union's mesh, renumbered as `lepp.mesh(tri)` numbers it."""
    m = u.mesh
    p0, t0, t1 = int(u.point_offsets[k]), int(u.triangle_offsets[k]), int(u.triangle_offsets[k + 1])
    T = t1 - t0
    T_union = m.triangulation.num_triangles
    valid = np.asarray(tri.valid)
    poly = m.polygon_of_triangle[t0:t1].astype(np.int64)
    region = m.region_of_triangle[t0:t1].astype(np.int64)
    inside = poly < T_union  # invalid triangles of a padded item are in no polygon
    P0 = int(poly[inside].min()) if inside.any() else 0
    P1 = int(poly[inside].max()) + 1 if inside.any() else 0
    R0 = int(region[valid].min()) if valid.any() else 0
    R1 = int(region[valid].max()) + 1 if valid.any() else 0
    sentinel = fine_bucket_size(T)  # what lepp.mesh(tri) marks invalid triangles with (it pads to this)
    o0, o1 = int(m.offsets[P0]), int(m.offsets[P1])
    tips = m.tips[(m.tips >= p0) & (m.tips < p0 + tri.num_points)]
    return dataclasses.replace(
        m,
        points=np.asarray(tri.points),
        offsets=m.offsets[P0: P1 + 1] - o0,
        vertices=(m.vertices[o0:o1] - p0).astype(m.vertices.dtype),
        half_edges=(m.half_edges[o0:o1] - 3 * t0).astype(m.half_edges.dtype),
        polygon_of_triangle=np.where(inside, poly - P0, sentinel).astype(m.polygon_of_triangle.dtype),
        region_of_triangle=np.where(valid, region - R0, sentinel).astype(m.region_of_triangle.dtype),
        labels=m.labels[3 * t0: 3 * t1],
        frontier=m.frontier[3 * t0: 3 * t1],
        tips=(tips - p0).astype(m.tips.dtype),
        tips_per_polygon=m.tips_per_polygon[P0:P1],
        num_regions=R1 - R0,
        triangulation=tri,
        timings=dict(m.timings),
    )


def mesh_batch(items, repair: str = "max-area", *, triangulator: str = "triangle",
               max_union_triangles: int = MAX_UNION_TRIANGLES,
               callback: Callable[[int], None] | None = None) -> list[PolygonMesh]:
    """`[lepp.mesh(item, repair) for item in items]`, with small items meshed together.

    **Arguments:**

    - `items`: point sets (`(V, 2)` array-likes, Delaunay-triangulated with
      `triangulator`), `Triangulation`s (mixed freely), or a
      `TriangulationBatch` (its real items).
    - `repair`: the criterion of `lepp.mesh`.
    - `max_union_triangles`: consecutive items are meshed as one disjoint
      union of at most this many triangles, padded to a power-of-two bucket
      (few compiled shapes whatever the item sizes); a larger item is meshed
      alone.
    - `callback(n)`: called after each union with its number of items (for
      progress bars).

    **Returns:** one `PolygonMesh` per item, in order, equal (every array,
    bit for bit) to `lepp.mesh(item, repair)`; `timings` are those of the
    union the item was meshed in. With `repair="polylla"` every item is
    meshed alone (its `polylla_fixes` count the reference's work on that
    input). Host driver; not jittable.
    """
    tris = _triangulations(items, triangulator)
    if Repair.parse(repair) == Repair.POLYLLA:
        max_union_triangles = 0  # its statistics (`polylla_fixes`) are of the whole input: one item at a time
    out: list[PolygonMesh | None] = [None] * len(tris)
    for u in mesh_unions(tris, repair, max_union_triangles=max_union_triangles, callback=callback):
        for k, i in enumerate(u.items.tolist()):
            out[i] = _item_mesh(u, k, tris[i])
    return out
