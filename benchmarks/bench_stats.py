"""Table 1 statistics for many small meshes: batched (one disjoint union) vs one `lepp.mesh` per item.

    python benchmarks/bench_stats.py [--n 1000] [--items 100] [--repeats 5] [--budgets 131072,262144,1048576]

Prints, separately, the first call (compilation + run) and the steady state
(median of `--repeats` runs) of

- `lepp.table_rows(tris)`: the items laid end to end in disjoint unions of at
  most 2^18 triangles (larger items alone), padded to a power-of-two bucket,
  `lepp.mesh` once per union, counts split per item;
- a Python loop of `lepp.table_row(lepp.mesh(tri.pad(bucket)))`, every item
  padded to one common bucket so it also compiles once;
- with `--budgets`, the batched path with other union sizes (`max_union_triangles`);
- the clipped Voronoi diagrams of the same points (`lepp.voronoi_cells`).

Triangulating the points (Triangle) is timed on its own. Everything ends in
NumPy arrays on the host, so the times include the device-to-host transfers.
"""

from __future__ import annotations

import argparse

import lepp
from _timing import measure


def timed(f, repeats: int) -> tuple[float, float]:
    t = measure(f, repeats)
    return t.first, t.median


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="points per item")
    ap.add_argument("--items", type=int, default=100, help="number of items (seeds)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--budgets", default="", help="comma-separated max_union_triangles to compare")
    args = ap.parse_args(argv)

    pts = [lepp.random_points(args.n, s) for s in range(args.items)]
    first, steady = timed(lambda: [lepp.Triangulation.from_points(p) for p in pts], args.repeats)
    print(f"{args.items} x {args.n} points; triangulate (Triangle): median {steady:.3f} s")
    tris = [lepp.Triangulation.from_points(p) for p in pts]
    T = lepp.bucket_size(max(t.num_triangles for t in tris))
    V = lepp.bucket_size(max(t.num_points for t in tris))

    def loop():
        return [lepp.table_row(lepp.mesh(t.pad(T, V))) for t in tris]

    rows = {}
    for name, f in [("batched (unions)", lambda: lepp.table_rows(tris)), ("loop of lepp.mesh", loop)]:
        first, steady = timed(f, args.repeats)
        rows[name] = f()
        print(f"  {name:22s} first call (compile + run) {first:7.3f} s   steady median {steady:7.3f} s "
              f"({1e3 * steady / args.items:.2f} ms per item)")
    assert rows["batched (unions)"] == rows["loop of lepp.mesh"], "batched rows differ from the loop"
    for b in [int(x) for x in args.budgets.split(",") if x]:
        first, steady = timed(lambda: lepp.table_rows(tris, max_union_triangles=b), args.repeats)
        print(f"  {'batched, unions <= ' + str(b):22s} first call (compile + run) {first:7.3f} s   "
              f"steady median {steady:7.3f} s")
    first, steady = timed(lambda: [lepp.voronoi_cells(p, "hull") for p in pts], args.repeats)
    print(f"  {'Voronoi (hull)':22s} first call {first:7.3f} s   steady median {steady:7.3f} s "
          f"({1e3 * steady / args.items:.2f} ms per item)")


if __name__ == "__main__":
    main()
