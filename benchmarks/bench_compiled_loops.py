"""Compiled host loops (Numba) against lepp's NumPy passes, for the two largest host phases at 1e6 points.

Usage (Numba is not a lepp dependency):

    .venv/bin/pip install numba
    .venv/bin/python benchmarks/bench_compiled_loops.py [--n 1e6] [--repeats 5]

- twins: `lepp.triangulation.build_twins` (one packed uint64 sort) against a
  plain loop over a vertex-to-out-half-edge table (counting sort by origin,
  then each half-edge looks for its reverse among its end's out-half-edges);
- boundary walk: `lepp.polygons.tree_walk` (level by level, NumPy; one thread
  and two) against one depth-first walk per polygon tree.

Both loops are checked to give the same arrays first. Prints the first call
(compilation, with Numba's on-disk cache off) and steady medians, same run,
alternating.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numba
import numpy as np

import lepp
from lepp.polygons import tree_walk
from lepp.polygons._mesh import _label_and_group, _repair  # the mesh's own state before the walk
from lepp.polygons._repair import Repair
from lepp.triangulation import Triangulation, build_twins


@numba.njit(cache=False)
def twins_by_vertex(tris, V):
    T = tris.shape[0]
    nh = 3 * T
    # out-half-edges grouped by origin (counting sort)
    count = np.zeros(V + 1, np.int64)
    for t in range(T):
        for j in range(3):
            count[tris[t, j] + 1] += 1
    for v in range(V):
        count[v + 1] += count[v]
    start = count.copy()
    out = np.empty(nh, np.int32)
    for h in range(nh):
        a = tris[h // 3, h % 3]
        out[start[a]] = h
        start[a] += 1
    twins = np.full(nh, nh, np.int32)
    bad = -1
    for h in range(nh):
        t = h // 3; j = h % 3
        a = tris[t, j]; b = tris[t, (j + 1) % 3]
        found = -1
        for k in range(count[b], count[b + 1]):
            g = out[k]
            if tris[g // 3, (g % 3 + 1) % 3] == a:
                if found >= 0:
                    bad = h
                found = g
        if found >= 0:
            twins[h] = found
    return twins, bad

@numba.njit(cache=False)
def walk_nb(links, triangles, longest, twins, frontier, roots, T, nfront):
    P = roots.size
    offsets = np.zeros(P + 1, np.int64)
    verts = np.empty(nfront, np.int32)
    hes = np.empty(nfront, np.int32)
    poly = np.full(T, T, np.int32)
    stack = np.empty(256, np.int64)
    n = 0
    for i in range(P):
        r = roots[i]
        L = 3 * r + longest[r]
        tops = 1
        second = -1
        if frontier[L]:
            hes[n] = L; verts[n] = triangles[r, longest[r]]; n += 1
        else:
            second = twins[L] // 3
        for k in range(2):
            top = r if k == 0 else second
            if top < 0:
                break
            sp = 0
            stack[0] = top
            sp = 1
            # each stack entry: triangle (>=0) -> expand to its two slots; slots pushed in reverse
            while sp:
                sp -= 1
                x = stack[sp]
                if x >= 0:  # a triangle: its e1 then e2
                    t = x
                    poly[t] = i
                    x2 = links[t, 1]
                    x1 = links[t, 0]
                    if sp + 2 > stack.size:
                        ns = np.empty(stack.size * 2, np.int64); ns[:sp] = stack[:sp]; stack = ns
                    # encode a frontier slot h as a negative: -(1 + h)
                    stack[sp] = x2 if x2 >= 0 else -(1 + ~x2); sp += 1
                    stack[sp] = x1 if x1 >= 0 else -(1 + ~x1); sp += 1
                else:
                    y = -(x + 1)
                    hes[n] = y; verts[n] = triangles[y // 3, y % 3]; n += 1
        offsets[i + 1] = n
    return offsets, verts, hes, poly

def alternate(fns: dict, repeats: int) -> dict:
    out = {k: [] for k in fns}
    for _ in range(repeats):
        for k, f in fns.items():
            t0 = time.perf_counter()
            f()
            out[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in out.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", default="1e6")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    n = int(float(args.n))
    tri = Triangulation.from_points(np.random.default_rng(0).random((n, 2)))
    t, V = np.asarray(tri.triangles), tri.num_points
    t0 = time.perf_counter()
    tw, _ = twins_by_vertex(t, V)
    first = time.perf_counter() - t0
    assert np.array_equal(tw, build_twins(t, V))
    med = alternate({"numpy": lambda: build_twins(t, V), "numba": lambda: twins_by_vertex(t, V)}, args.repeats)
    print(f"twins, {n:.0e} points: packed sort {med['numpy']:.3f} s, numba loop {med['numba']:.3f} s "
          f"(first call {first:.2f} s)")

    st = _label_and_group(tri)
    _, _, final, links, roots = _repair(st, Repair.parse("max-area"))  # the cuts applied to the links
    T, nf = st.tris.shape[0], int(final.sum())
    args_nb = (links, st.tris, st.longest, st.twins, final, roots.astype(np.int64), T, nf)
    t0 = time.perf_counter()
    got = walk_nb(*args_nb)
    first = time.perf_counter() - t0
    ref = tree_walk(links, st.tris, st.longest, st.twins, final, roots, st.valid)
    assert all(np.array_equal(a, b) for a, b in zip(got, ref[:4]))

    def numpy_walk(threads: bool):
        os.environ["LEPP_NO_THREADS"] = "0" if threads else "1"
        tree_walk(links, st.tris, st.longest, st.twins, final, roots, st.valid)

    med = alternate({"one thread": lambda: numpy_walk(False), "two threads": lambda: numpy_walk(True),
                     "numba": lambda: walk_nb(*args_nb)}, args.repeats)
    os.environ.pop("LEPP_NO_THREADS")
    print(f"boundary walk, {n:.0e} points: tree_walk {med['one thread']:.3f} s (one thread), "
          f"{med['two threads']:.3f} s (two), numba DFS {med['numba']:.3f} s (first call {first:.2f} s); "
          f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
