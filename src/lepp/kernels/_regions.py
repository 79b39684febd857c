"""Terminal-edge regions (paper, Definition 2.2) by pointer jumping.

Every triangle points to its neighbour across its longest edge. The two
triangles of a terminal edge point to each other; both are made to point to
the smaller id, the region's *root*. A triangle whose longest edge is on the
boundary is the root of a boundary terminal-edge region. Following the
pointers from any triangle walks its Lepp (Definition 2.1) to the root; the
strict edge order makes every chain end there without loops.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from .._accel import jit
from ._pointer_jumping import first_marked

__all__ = ["Regions", "find_regions", "region_parents"]


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Regions:
    """Terminal-edge region of every triangle; a pytree.

    - `region`: `(T,)` int32, the region id in `[0, num_regions)`, numbered in
      the order of their root triangles; padding triangles get `T`.
    - `root`: `(T,)` int32, the region's root triangle (smaller terminal triangle).
    - `parent`: `(T,)` int32, the tree links (`region_parents`).
    - `num_regions`: int32 scalar.
    - `error`: int32 `ErrorCode` scalar, `ErrorCode.POINTER_JUMPING_CAP`
      (old name `NOT_CONVERGED`) if pointer jumping hit its cap (the parents
      form a cycle: corrupt `longest` or `twins`), else 0.
    """

    region: jax.Array
    root: jax.Array
    num_regions: jax.Array
    error: jax.Array
    parent: jax.Array


def region_parents(longest: jax.Array, twins: jax.Array) -> jax.Array:
    """Parent of every triangle: the neighbour across its longest edge.

    **Arguments:** `longest` `(T,)` int32; `twins` `(3T,)` int32 (sentinel `3T`).

    **Returns:** `(T,)` int32; a root (terminal pair's smaller triangle, or a
    triangle whose longest edge is on the boundary) is its own parent.
    Jittable; called outside jit it runs two jitted stages (faster on
    XLA:CPU than one jit, where the pair test re-reads the gathered
    neighbours inside one loop; docs/performance.md).
    """
    return _resolve_terminal_pairs(_across_longest(longest, twins))


@jit
def _across_longest(longest, twins):
    """The neighbour across every triangle's longest edge, itself on the boundary."""
    T = longest.shape[0]
    t = jnp.arange(T, dtype=jnp.int32)
    tw = twins[3 * t + longest]
    return jnp.where(tw >= 3 * T, t, tw // 3).astype(jnp.int32)


@jit
def _resolve_terminal_pairs(parent):
    """Both triangles of a terminal pair (each other's parent) point to the smaller one."""
    t = jnp.arange(parent.shape[0], dtype=jnp.int32)
    return jnp.where(parent[parent] == t, jnp.minimum(t, parent), parent).astype(jnp.int32)


def find_regions(longest: jax.Array, twins: jax.Array, valid: jax.Array) -> Regions:
    """Terminal-edge region of every triangle.

    **Arguments:** `longest` `(T,)` int32 from `longest_edges`; `twins`
    `(3T,)` int32; `valid` `(T,)` bool (False for padding).

    **Returns:** `Regions`. Jittable; `num_regions` is a traced scalar, so
    per-region arrays elsewhere use the static capacity `T`. Called outside
    jit it runs three separately jitted stages (parents, pointer jumping,
    compact ids): faster on XLA:CPU than one jit (docs/performance.md).
    """
    parent = region_parents(longest, twins)
    root, error = _roots(parent)
    region, num_regions = _compact_ids(parent, root, valid)
    return Regions(region, root, num_regions, error, parent)


@jit
def _roots(parent):
    T = parent.shape[0]
    return first_marked(parent, parent == jnp.arange(T, dtype=jnp.int32))


@jit
def _compact_ids(parent, root, valid):
    """Region ids numbered in the order of their roots; padding gets `T`."""
    T = parent.shape[0]
    counted = (parent == jnp.arange(T, dtype=jnp.int32)) & valid
    index = jnp.cumsum(counted.astype(jnp.int32)) - 1
    region = jnp.where(valid, index[root], T).astype(jnp.int32)
    return region, jnp.sum(counted, dtype=jnp.int32)
