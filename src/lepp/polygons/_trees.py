"""The triangle trees of regions and polygons, walked level by level on the host.

A terminal-edge region is a tree of triangles (`lepp.region_parents`):
every triangle links to its parent across its longest half-edge `L`, and
its other two half-edges, `e1 = next(L)` then `e2 = next(e1)`, are each a
frontier half-edge or the link to a child. A terminal pair is a root `r`
and its partner `s` across the terminal edge; a root whose `L` is frontier
(boundary, constrained, or cut by the repair) has no partner. Cutting a link
makes the child a root.

`tree_links` (a JAX kernel) gives every triangle's two child slots in one
row; `tree_levels` lists the trees level by level from their tops (the depth
is the longest Lepp, about 20 at 1e6 points), and `subtree_sums` adds a
weight bottom-up over the levels: subtree areas for the repair, subtree sizes
for the boundary walk (`lepp.polygons._boundary.tree_walk`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .._accel import jit

__all__ = ["tree_links", "cut_links", "tree_levels", "subtree_sums"]

@jit
def tree_links(triangles: jax.Array, twins: jax.Array, longest: jax.Array, frontier: jax.Array) -> jax.Array:
    """Every triangle's two child slots, in one row.

    **Arguments:** `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 (real
    twins), `longest` `(T,)` int32 local index, `frontier` `(3T,)` bool
    (region-level: `e` is not frontier exactly when its twin is the far
    triangle's longest half-edge, see `edge_labels`, so the walk enters
    every child through its `L`).

    **Returns:** `(T, 2)` int32 rows `[x1, x2]` for `e1` and `e2`, where `x`
    is the child triangle across `e` if `e` is not frontier, else `~e`
    (negative: the frontier half-edge id); read as int64, a row is one
    `x1 | x2 << 32`. Jittable.
    """
    T = triangles.shape[0]
    t = jnp.arange(T, dtype=jnp.int32)
    tw3, fr3 = twins.reshape(T, 3), frontier.reshape(T, 3)
    cols = []
    for k in (1, 2):
        j = (longest + k) % 3

        def pick(m):  # column j of every row (selects: cheaper than a gather on XLA:CPU)
            return jnp.where(j == 0, m[:, 0], jnp.where(j == 1, m[:, 1], m[:, 2]))

        cols.append(jnp.where(pick(fr3), ~(3 * t + j), pick(tw3) // 3))
    return jnp.stack(cols, axis=1).astype(jnp.int32)


def cut_links(links: np.ndarray, twins: np.ndarray, longest: np.ndarray, cuts: np.ndarray) -> None:
    """Turn the links of the `cuts` (half-edges, either side) into frontier slots, in place.

    On the parent's side a cut link is its `e1` or `e2`; on the child's it
    is `L` (which then makes the child a root), and a cut terminal edge is
    `L` on both sides.
    """
    cuts = np.asarray(cuts, dtype=np.int64)
    tw = twins[cuts]
    g = np.concatenate([cuts, tw[tw < twins.shape[0]]])
    t = g // 3
    j = (g - 3 * t - longest[t]) % 3
    side = j > 0
    links[t[side], j[side] - 1] = ~g[side]


def tree_levels(links: np.ndarray, top: np.ndarray, limit: int):
    """Down pass: the trees below the `top` triangles, level by level.

    **Arguments:** `links` `(T, 2)` int32 from `tree_links` (C-contiguous);
    `top` `(n,)` int64 triangles; `limit`: stop after this many nodes (a
    cycle of links in corrupt arrays).

    **Returns:** `(levels, seen, ok)`: a list of `(nodes, x, link)` per
    level: `nodes` `(n_d,)` int32 triangles, `x` `(2 n_d,)` int32 their
    `e1`, `e2` slots (`tree_links`), `link` `(2 n_d,)` bool where `x` is a
    child; the next level is the children in this order. `seen` nodes in
    all; `ok` False if `limit` was hit.
    """
    rows = np.ascontiguousarray(links, dtype=np.int32).view(np.int64).reshape(-1)  # a row as one int64
    levels = []
    cur = np.asarray(top).astype(np.int32)
    seen = 0
    while cur.size and seen <= limit:
        seen += cur.size
        x = rows.take(cur).view(np.int32)  # e1, e2 of every node in turn
        link = x >= 0
        levels.append((cur, x, link))
        cur = np.compress(link, x)
    return levels, seen, not cur.size


def subtree_sums(levels, weights, *, every_level: bool = True):
    """Up pass: the sum of a weight over every subtree below the top nodes.

    **Arguments:** `levels` from `tree_levels`; `weights` a list of `(n_d,)`
    arrays, or a scalar for all nodes; `every_level=False` keeps the totals
    of the top level only (the others are None: freed as the pass goes up).

    **Returns:** `(totals, firsts)`: lists of `(n_d,)` arrays per level,
    the sum over each node's subtree, and over the subtree behind its `e1`
    (0 where `e1` is frontier).
    """
    totals, firsts = [None] * len(levels), [None] * len(levels)
    below = None
    for d in range(len(levels) - 1, -1, -1):
        link = levels[d][2]
        w = weights if np.isscalar(weights) else weights[d]
        kids = np.zeros(link.size, np.int32 if np.isscalar(w) and isinstance(w, int) else np.result_type(w, np.int64))
        if below is not None:
            np.place(kids, link, below)
        kids = kids.reshape(-1, 2)
        firsts[d] = kids[:, 0].copy()  # not a view: frees the pairs once summed
        below = w + (kids[:, 0] + kids[:, 1])  # the children first, as a bincount adds them
        if every_level or d == 0:
            totals[d] = below
    return totals, firsts
