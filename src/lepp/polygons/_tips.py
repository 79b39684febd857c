"""Where the repair has work: barrier half-edges, barrier-edge tips and pinch candidates (host and jitted).

Found once, from the region-level frontier (before any cut):

- a *barrier half-edge* is an interior frontier half-edge with the same
  region on both sides (`repair_candidates`, a jitted kernel);
- a *barrier-edge tip* is a vertex with exactly one incident frontier edge,
  the origin of one barrier half-edge (`tips_at`, `find_tips`);
- a *pinch candidate* is a vertex where a polygon may touch itself after
  the cuts (`vertex_runs`, `pinch_candidates`): the separation step
  (`lepp.polygons._separate`) looks there only.
"""

from __future__ import annotations

import functools

import jax.numpy as jnp
import numpy as np

from .._accel import jit
from ..kernels import many_runs, per_half_edge, per_vertex_sums, run_code
from ..triangulation import next_half_edge

__all__ = ["find_tips", "repair_candidates", "vertex_runs", "tips_at", "pinch_candidates"]


def find_tips(points, triangles, twins, frontier) -> tuple[np.ndarray, np.ndarray]:
    """Barrier-edge tips and the barrier half-edge leaving each.

    A tip is a vertex with exactly one incident frontier edge (docs/algorithm.md).
    Every interior frontier edge leaves each of its endpoints once as a
    half-edge, so a tip has exactly one frontier out-half-edge, and it is not
    a boundary half-edge (a boundary vertex has at least two frontier edges;
    when only its boundary out-half-edge leaves it, it is no tip). This
    finds tips wherever a polygon's walk starts, which the C++ reference
    does not. `tips_at` over every interior frontier half-edge.

    **Arguments:** `points` `(V, 2)` (unused: the tips are topological),
    `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 real twins (boundary:
    `3T`), `frontier` `(3T,)` bool; NumPy or JAX arrays.

    **Returns:** `(tips, barrier)`: `(K,)` int32 sorted vertex ids and `(K,)`
    int64 half-edges `tip -> other end`. Host (NumPy), not jittable.
    """
    tw, fr = np.asarray(twins), np.asarray(frontier, dtype=bool)
    return tips_at(np.flatnonzero(fr & (tw < tw.shape[0])), np.asarray(triangles), tw, fr)


@jit
def repair_candidates(triangles, twins, frontier, region):
    """Where the repair can have work, from the region-level frontier (before any cut).

    - A *barrier half-edge* is an interior frontier half-edge (real twins:
      a constrained edge counts) with the same region on both sides. Every
      barrier edge of a polygon after cuts is one of them, and every tip is
      the origin of one (`tips_at`).
    - A *run start* is a corner (out-half-edge) whose edge is on the
      boundary or has another region across (`lepp.kernels._reductions.run_code`, as
      in `region_vertex_counts`). A region owns two runs of a vertex only
      where it has 4 or more run starts (3 on the boundary), and a polygon
      touches itself at a vertex (after cuts) only where its region has two
      fans there: such a vertex or an end of a barrier edge (two parts of one
      region fan are separated by the cuts on the tree path between them).
      See `pinch_candidates`.

    **Arguments:** `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 real
    twins, `frontier` `(3T,)` bool (no padding), `region` `(T,)` int32
    (padding `T`).

    **Returns:** `(barrier, code)`: `(3T,)` bool and the `(3T,)` int8
    `run_code` (`2 * run start + boundary`). Jittable.
    """
    nh = twins.shape[0]
    boundary = twins >= nh
    same = region[jnp.where(boundary, 0, twins) // 3] == per_half_edge(region)
    return frontier & ~boundary & same, run_code(twins, region)


@functools.partial(jit, static_argnums=0)
def vertex_runs(num_points: int, triangles, code):
    """Per vertex `2 * (run starts) + (on the boundary)`, and the run starts at the vertices with many runs.

    **Arguments:** `num_points` `V` (static), `triangles` `(T, 3)` int32,
    `code` `(3T,)` int8 from `repair_candidates`. **Returns:** `(packed,
    many)`: `(V,)` int32 (`lepp.kernels.per_vertex_sums`) and `(3T,)`
    bool, the run starts (corners) of the vertices where `many_runs` holds.
    One scatter-add (a scatter for a start corner per vertex cost as much
    again; `pinch_candidates` picks corners from `many`). Jittable.
    """
    packed = per_vertex_sums(jnp.zeros((num_points, 0), jnp.int8), triangles, code)  # only its length is used
    return packed, many_runs(packed)[triangles.reshape(-1)] & (code >= 2)


def tips_at(candidates, triangles, twins, frontier) -> tuple[np.ndarray, np.ndarray]:
    """The tips among the origins of the half-edges `candidates` (`repair_candidates`' barrier half-edges).

    Rotating clockwise around the origin from its barrier half-edge, a tip
    meets no other frontier half-edge and no boundary before coming back.

    **Arguments:** NumPy `candidates` `(B,)` int interior frontier
    half-edges, `triangles` `(T, 3)` int32, `twins` `(3T,)` int32 real
    twins, `frontier` `(3T,)` bool. **Returns:** `(tips, barrier)` as
    `find_tips`. Host, not jittable.
    """
    nh = twins.shape[0]
    g = np.asarray(candidates, dtype=np.int64)
    tip = np.zeros(g.size, dtype=bool)
    idx, x = np.arange(g.size), g
    while idx.size:
        tw = twins[x]
        inner = tw < nh
        y = next_half_edge(np.where(inner, tw, 0))
        back = inner & (y == g[idx])
        tip[idx[back]] = True
        go = inner & ~back & ~frontier[y]
        idx, x = idx[go], y[go]
    g = g[tip]
    v = triangles.reshape(-1)[g]
    order = np.argsort(v, kind="stable")
    return v[order].astype(np.int32), g[order]


def pinch_candidates(packed, many, candidates, triangles, region) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices where a polygon may touch itself after cuts, one out-half-edge of each, and where they lie.

    A polygon touches itself at a vertex only where two of its fans meet, and
    fans of one polygon are fans of one region. Cuts do not make such a pair:
    the triangles of one run of a region around a vertex are a path of tree
    links, so the fans that cuts make of one run end in different polygons.
    So the candidates are the vertices where a region owns two runs (two of
    the run starts `many` from `vertex_runs` in one region, found by sorting
    `(vertex, region)` keys) and both ends of every barrier half-edge in
    `candidates` (a barrier edge splits a run into fans of one region without
    starting a run; see `repair_candidates`). The out-half-edge is the
    barrier half-edge itself at its origin, else the vertex's largest run
    start (`vertex_fans` may start anywhere).

    Inside one run, the fans are parted by *separators*, the barrier edges
    and the cuts at the vertex, and neighbouring fans are different
    polygons (a cut parts two trees; a barrier edge left with one polygon on
    both sides is separated first). So two fans of one run can be one polygon
    only if the run has three fans, two separators; where one region
    surrounds the vertex (no run starts: the fans make a cycle, each a
    neighbour of the two beside it), four. `needed` says how many
    separators a pinch at each vertex needs: 0 where a region owns two runs,
    4 where one region surrounds it (a tip: its barrier edge and 3 cuts),
    else 2.

    **Arguments:** NumPy or JAX `packed` `(V,)` and `many` `(3T,)` bool from
    `vertex_runs`, `candidates` `(B,)` int, `triangles` `(T, 3)` int32,
    `region` `(T,)` int32. **Returns:** `(vertices, start, boundary,
    needed)`, `(n,)` each. Host, not jittable.
    """
    packed = np.asarray(packed)
    origin = triangles.reshape(-1)
    h = np.flatnonzero(np.asarray(many))
    v = origin.take(h)
    key = v.astype(np.int64) << 32 | np.asarray(region).take(h // 3)
    key.sort()
    twice = np.zeros(packed.shape[0], dtype=bool)
    twice[(key[1:][key[1:] == key[:-1]] >> 32)] = True  # a region with two runs there
    keep = twice[v]
    start = np.full(packed.shape[0], -1, dtype=np.int64)
    start[v[keep]] = h[keep]  # increasing h: the last (largest) stays
    g = np.asarray(candidates, dtype=np.int64)
    start[origin[g]] = g
    vertices = np.flatnonzero(start >= 0)
    needed = np.where(twice[vertices], 0, np.where(packed[vertices] >> 1 == 0, 4, 2))
    return vertices, start[vertices], (packed[vertices] & 1) > 0, needed
