"""Differentiable per-group geometry: area, centroid, perimeter, second moments.

A *grouping* is any `(T,)` int32 map from triangles to groups: the
terminal-edge regions (`find_regions(...).region`), or the polygons of a
repaired mesh (`PolygonMesh.polygon_of_triangle`). Every quantity here is a
`jax.ops.segment_sum` over triangles with a static `num_groups`; ids outside
`[0, num_groups)` (padding triangles carry `T`) are dropped.

**What is differentiable.** Every float output is differentiable (`jax.grad`,
`jax.jacfwd`, `jax.jvp`, `jax.vjp`) with respect to `points`, *for a fixed
grouping*: `triangles`, `group` and the boundary mask enter only as integer
indices or booleans, so they carry no tangent. The grouping itself is a
piecewise-constant function of the points (it changes only when the order of
two edge lengths flips), so its derivative is zero almost everywhere and
undefined at the switches; if you compute the labels from the same points
inside a differentiated function, wrap those points in `jax.lax.stop_gradient`
(`grouping_from_points` does) to say so explicitly.

Second moments follow the engineering convention (moments of area *about the
axes*): `Ixx = ∫ y² dA`, `Iyy = ∫ x² dA`, `Ixy = ∫ x y dA` (product of area,
no minus sign). Signs follow the triangles' orientation: counter-clockwise
triangles (as `Triangulation` stores them) give positive areas.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp

from .._accel import jit
from ._labels import EdgeLabel, edge_labels, is_frontier, longest_edges
from ._reductions import region_perimeters, triangle_areas
from ._regions import find_regions

__all__ = [
    "GroupGeometry",
    "group_areas",
    "group_centroids",
    "group_perimeters",
    "group_second_moments",
    "group_geometry",
    "group_boundary",
    "grouping_from_points",
]


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class GroupGeometry:
    """Per-group geometry; a pytree. `G` is the static `num_groups`.

    - `area`: `(G,)` float, signed area (sum of triangle areas).
    - `centroid`: `(G, 2)` float, area centroid; `0` for an empty group.
    - `perimeter`: `(G,)` float, total length of the group's marked boundary
      half-edges (a barrier edge marked on both sides counts twice).
    - `moments`: `(G, 3)` float, `(Ixx, Iyy, Ixy)` about the origin.
    - `central_moments`: `(G, 3)` float, `(Ixx, Iyy, Ixy)` about the centroid.
    """

    area: jax.Array
    centroid: jax.Array
    perimeter: jax.Array
    moments: jax.Array
    central_moments: jax.Array


def _num_groups(group, num_groups):
    return group.shape[0] if num_groups is None else int(num_groups)


def _corners(points, triangles):
    return points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]


def _safe_divide(num, den):
    """`num / den` where `den != 0`, else 0; NaN-free gradients (double `where`)."""
    nz = den != 0
    den = jnp.where(nz, den, 1)
    if num.ndim > den.ndim:
        nz, den = nz[..., None], den[..., None]
    return jnp.where(nz, num / den, 0)


def _triangle_moments(a, b, c, area):
    """`(T, 3)` exact `(∫y², ∫x², ∫xy)` over each triangle (vertex form)."""
    x = jnp.stack([a[:, 0], b[:, 0], c[:, 0]], axis=1)
    y = jnp.stack([a[:, 1], b[:, 1], c[:, 1]], axis=1)

    def sym2(u, v):  # sum_i u_i v_i + (sum u)(sum v), the quadratic form of ∫ u v
        return (u * v).sum(1) + u.sum(1) * v.sum(1)

    return jnp.stack([sym2(y, y), sym2(x, x), sym2(x, y)], axis=1) * (area / 12)[:, None]


@functools.partial(jax.jit, static_argnames=("num_groups",))
def group_areas(points, triangles, group, num_groups: int | None = None) -> jax.Array:
    """Signed area of every group.

    **Arguments:** `points` `(V, 2)` float; `triangles` `(T, 3)` int32;
    `group` `(T,)` int32 (ids outside `[0, G)` dropped); `num_groups` static
    `G` (default `T`).

    **Returns:** `(G,)` float. Jittable, differentiable w.r.t. `points`.
    """
    G = _num_groups(group, num_groups)
    return jax.ops.segment_sum(triangle_areas(points, triangles), group, num_segments=G)


@functools.partial(jax.jit, static_argnames=("num_groups",))
def group_centroids(points, triangles, group, num_groups: int | None = None) -> jax.Array:
    """Area centroid of every group, `(G, 2)` float (`0` for empty groups).

    Arguments as `group_areas`. Jittable, differentiable w.r.t. `points`.
    """
    G = _num_groups(group, num_groups)
    a, b, c = _corners(points, triangles)
    area = triangle_areas(points, triangles)
    first = jax.ops.segment_sum(area[:, None] * (a + b + c) / 3, group, num_segments=G)
    return _safe_divide(first, jax.ops.segment_sum(area, group, num_segments=G))


@functools.partial(jax.jit, static_argnames=("num_groups",))
def group_perimeters(points, triangles, boundary, group, num_groups: int | None = None) -> jax.Array:
    """Length of every group's boundary.

    **Arguments:** as `group_areas`, plus `boundary` `(3T,)` bool marking the
    half-edges to count (half-edge `3t + j` counts for `group[t]`). For
    terminal-edge regions pass `is_frontier(labels)`; for any grouping,
    `group_boundary(twins, group)`.

    **Returns:** `(G,)` float. Jittable, differentiable w.r.t. `points`
    (zero-length unmarked edges give no NaN gradients).
    """
    G = _num_groups(group, num_groups)
    T = triangles.shape[0]
    # only half-edges of kept groups count: this leaves out the padding triangles
    # (degenerate, zero-length edges: no sqrt(0) in the gradient)
    kept = (group >= 0) & (group < G)
    boundary = boundary & jnp.repeat(kept, 3, total_repeat_length=3 * T)
    # region_perimeters counts the frontier half-edges: mark exactly `boundary`.
    labels = jnp.where(boundary, EdgeLabel.FRONTIER, EdgeLabel.INTERNAL).astype(jnp.int8)
    # with every triangle its own segment it gives per-triangle boundary lengths
    per_triangle = region_perimeters(points, triangles, labels, jnp.arange(T, dtype=jnp.int32))
    return jax.ops.segment_sum(per_triangle, group, num_segments=G)


@functools.partial(jax.jit, static_argnames=("num_groups", "about"))
def group_second_moments(points, triangles, group, num_groups: int | None = None, about: str = "origin"):
    """Second moments of area `(Ixx, Iyy, Ixy)` of every group (module docs).

    **Arguments:** as `group_areas`, plus static `about`: `"origin"` or
    `"centroid"`. About the centroid, every triangle is shifted by its group's
    centroid before integrating (no cancellation from the parallel-axis
    theorem far from the origin).

    **Returns:** `(G, 3)` float. Jittable, differentiable w.r.t. `points`.
    """
    if about not in ("origin", "centroid"):
        raise ValueError(f"about must be 'origin' or 'centroid', got {about!r}")
    G = _num_groups(group, num_groups)
    a, b, c = _corners(points, triangles)
    area = triangle_areas(points, triangles)
    if about == "centroid":
        shift = jnp.take(group_centroids(points, triangles, group, G), group, axis=0,
                         mode="fill", fill_value=0)
        a, b, c = a - shift, b - shift, c - shift
    return jax.ops.segment_sum(_triangle_moments(a, b, c, area), group, num_segments=G)


@functools.partial(jax.jit, static_argnames=("num_groups",))
def group_geometry(points, triangles, group, boundary, num_groups: int | None = None) -> GroupGeometry:
    """All of the above at once, as a `GroupGeometry`.

    **Arguments** as `group_perimeters`: `points` `(V, 2)` float,
    `triangles` `(T, 3)` int32, `group` `(T,)` int32, `boundary` `(3T,)`
    bool, `num_groups` static (default `T`). **Returns:** `GroupGeometry`
    with `(G,)` / `(G, 2)` / `(G, 3)` float arrays.

    Jittable, differentiable w.r.t. `points`; `vmap` it over a padded stack.
    """
    G = _num_groups(group, num_groups)
    return GroupGeometry(
        area=group_areas(points, triangles, group, G),
        centroid=group_centroids(points, triangles, group, G),
        perimeter=group_perimeters(points, triangles, boundary, group, G),
        moments=group_second_moments(points, triangles, group, G, "origin"),
        central_moments=group_second_moments(points, triangles, group, G, "centroid"),
    )


@jit
def group_boundary(twins: jax.Array, group: jax.Array) -> jax.Array:
    """Half-edges on the border between groups (or on the mesh boundary).

    **Arguments:** `twins` `(3T,)` int32 (sentinel `3T`); `group` `(T,)` int32.

    **Returns:** `(3T,)` bool: `twin[h]` is the boundary sentinel or lies in
    another group. Unlike `is_frontier(labels)` for regions, this leaves out
    barrier edges (frontier edges inside one region). Jittable.
    """
    nh = twins.shape[0]
    mine = jnp.repeat(group, 3, total_repeat_length=nh)
    other = jnp.take(group, twins // 3, mode="fill", fill_value=-1)
    return (twins >= nh) | (other != mine)


@jit
def grouping_from_points(points, triangles, twins, valid):
    """Terminal-edge regions and frontier mask, with `points` held constant.

    **Arguments:** `points` `(V, 2)` float; `triangles` `(T, 3)` int32;
    `twins` `(3T,)` int32 (pass `Triangulation.region_twins()` when there are
    constraints); `valid` `(T,)` bool.

    **Returns:** `(region, frontier)`: `(T,)` int32 region ids (padding `T`)
    and `(3T,)` bool frontier half-edges, ready for `group_geometry`. The
    points go through `jax.lax.stop_gradient`, so calling this inside a
    differentiated function states that the labelling is a constant.
    Jittable; ignores the pointer-jumping error code (see `find_regions`).
    """
    points = jax.lax.stop_gradient(points)
    longest = longest_edges(points, triangles)
    labels = edge_labels(longest, twins)
    return find_regions(longest, twins, valid).region, is_frontier(labels)
