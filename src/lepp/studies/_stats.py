"""The paper's Table 1 for sets of meshes, with error bars over random seeds.

Columns (paper, Table 1, plus what it lacks):

| key | meaning |
|---|---|
| `sites` | input points (vertices used by the triangulation) |
| `triangles` | triangles of the Delaunay triangulation |
| `polygons` | polygons of the repaired mesh |
| `regions` | terminal-edge regions (polygons before repair) |
| `sites_per_polygon`, `triangles_per_polygon`, `edges_per_polygon` | means over the polygons |
| `tips` | barrier-edge tips (total) |
| `max_tips` | most tips in one terminal-edge region (one non-simple polygon) |
| `max_tips_interior` | the same over regions with no edge on the domain boundary |
| `convex_fraction`, `nonconvex_fraction` | share of polygons that are (non-)convex |
| `triangles_per_site`, `regions_per_triangle`, `tips_per_site` | ratios compared with the paper (docs/results.md) |
| `voronoi_cells`, `voronoi_edges_per_cell`, `cells_per_polygon` | the clipped Voronoi diagram of the same points (`lepp.voronoi_cells`) |

Many small meshes go through the batched path: consecutive items are laid
end to end in disjoint unions of at most 2^18 triangles
(`lepp.TriangulationUnion`, as the batched kernels do), padded to a
power-of-two bucket, and `lepp.mesh` runs once per union. No edge joins two items, so labels, regions, the repair and the
boundary walk act on every item exactly as they would alone (the tests check
this item by item); one compiled shape serves every union of a bucket, and
the host repair is vectorised over all the items' tips at once. A hundred
meshes of 1000 points take well under a second once compiled
(`benchmarks/bench_stats.py`). Larger items are meshed one by one, padded.

Everything here runs on the host around jitted stages; nothing is jittable.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from typing import Callable, Iterable, Sequence

import numpy as np

from ..batch import MAX_UNION_TRIANGLES, mesh_unions
from ..polygons import PolygonMesh, polygon_rings
from ..triangulation import Triangulation
from ._options import add_stats_arguments, parse_seeds_at, parse_sizes
from ._voronoi import voronoi_cells

__all__ = [
    "COLUMNS",
    "PAPER_TABLE1",
    "StatsTable",
    "polygon_convexity",
    "random_points",
    "stats_table",
    "table_row",
    "table_rows",
]

#: `(key, Markdown header, format)` of every column, in table order.
COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("sites", "Sites", ".1f"),
    ("triangles", "Triangles", ".1f"),
    ("polygons", "Polygons", ".1f"),
    ("regions", "Terminal-edge regions", ".1f"),
    ("sites_per_polygon", "Sites / polygon", ".3f"),
    ("triangles_per_polygon", "Triangles / polygon", ".3f"),
    ("edges_per_polygon", "Edges / polygon", ".3f"),
    ("tips", "Total tips", ".1f"),
    ("max_tips", "Max tips in a polygon", ".2f"),
    ("max_tips_interior", "Max tips, interior polygon", ".2f"),
    ("convex_fraction", "Convex", ".3f"),
    ("nonconvex_fraction", "Non-convex", ".3f"),
    ("triangles_per_site", "Triangles / site", ".4f"),
    ("regions_per_triangle", "Regions / triangle", ".4f"),
    ("tips_per_site", "Tips / site", ".4f"),
    ("voronoi_cells", "Voronoi cells", ".1f"),
    ("voronoi_edges_per_cell", "Voronoi edges / cell", ".3f"),
    ("cells_per_polygon", "Voronoi cells / polygon", ".3f"),
)

_MESH_KEYS = tuple(k for k, _, _ in COLUMNS if not k.startswith(("voronoi", "cells")))
_VORONOI_KEYS = ("voronoi_cells", "voronoi_edges_per_cell", "cells_per_polygon")

#: The paper's Table 1 (Salinas, Hitschfeld-Kahler, Si, EuroCG 2021), one seed per size.
PAPER_TABLE1: tuple[dict, ...] = tuple(
    dict(zip(("sites", "triangles", "polygons", "regions", "sites_per_polygon", "triangles_per_polygon",
              "edges_per_polygon", "tips", "max_tips"), row))
    for row in (
        (10, 14, 4, 4, 2.50, 3.50, 5.50, 0, 0),
        (100, 189, 30, 29, 3.33, 6.30, 8.30, 1, 1),
        (1000, 1869, 307, 290, 3.26, 6.09, 8.09, 17, 2),
        (10000, 18835, 2886, 2724, 3.47, 6.53, 8.53, 164, 3),
        (100000, 188876, 28698, 27045, 3.48, 6.58, 8.58, 1716, 4),
        (1000000, 1888472, 286479, 269253, 3.49, 6.59, 8.59, 17877, 5),
    )
)


# --- one mesh ----------------------------------------------------------------


def polygon_convexity(points, offsets, vertices, rtol: float = 1e-12) -> np.ndarray:
    """Which polygons are convex, `(P,)` bool (host, NumPy; not jittable).

    **Arguments:** `points` `(V, 2)` float, `offsets` `(P + 1,)` int and
    `vertices` `(N,)` int: counter-clockwise CSR polygons (a
    `lepp.PolygonMesh` or `lepp.VoronoiCells` layout).

    A polygon is convex when it turns left (or goes straight) at every
    vertex: the cross product of its incoming and outgoing edges is `>=
    -rtol |e_in| |e_out|` (a straight angle does not break convexity).
    `lepp.polygon_quality(...).convex` answers the same question (the tests
    check that they agree) but also computes the kernel of every non-convex
    polygon (most of them), which costs far more; this float64 NumPy pass is what
    the table needs.
    """
    offsets = np.asarray(offsets, dtype=np.int64)
    vertices = np.asarray(vertices, dtype=np.int64)
    P = offsets.size - 1
    if vertices.size == 0:
        return np.ones(P, dtype=bool)
    xy = np.asarray(points, dtype=np.float64)[vertices]
    _, nxt, prv, _, owner = polygon_rings(offsets)
    # edge vectors: differences of nearby points, exact far from the origin too
    e_in = xy - xy[prv]
    e_out = xy[nxt] - xy
    cross = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
    ok = cross >= -rtol * np.hypot(*e_in.T) * np.hypot(*e_out.T)
    bad = np.bincount(owner, weights=~ok, minlength=P)
    return bad == 0


def _item_counts(m: PolygonMesh, point_offsets, triangle_offsets) -> dict[str, np.ndarray]:
    """Raw per-item counts `(K,)` of a mesh whose items own consecutive point/triangle ranges."""
    poff = np.asarray(point_offsets, dtype=np.int64)
    toff = np.asarray(triangle_offsets, dtype=np.int64)
    K = poff.size - 1
    Tr = int(toff[-1])
    tri = m.triangulation
    tris = np.asarray(tri.triangles)[:Tr].astype(np.int64)
    valid = np.asarray(tri.valid)[:Tr]
    item_t = np.repeat(np.arange(K), np.diff(toff))[valid]
    tris = tris[valid]
    poly_t = np.asarray(m.polygon_of_triangle)[:Tr][valid].astype(np.int64)
    reg_t = np.asarray(m.region_of_triangle)[:Tr][valid].astype(np.int64)
    P, R = m.num_polygons, m.num_regions

    poly_item = np.zeros(P, dtype=np.int64)
    poly_item[poly_t] = item_t
    reg_item = np.zeros(R, dtype=np.int64)
    reg_item[reg_t] = item_t
    V = int(np.asarray(tri.points).shape[0])
    used = np.zeros(V, dtype=bool)
    used[tris.ravel()] = True
    vert_item = np.searchsorted(poff, np.arange(V), side="right") - 1

    # a tip has one frontier edge, so every triangle around it is in its region
    tips = np.asarray(m.tips, dtype=np.int64)
    tri_of_vertex = np.zeros(V, dtype=np.int64)
    tri_of_vertex[tris.ravel()] = np.repeat(np.arange(tris.shape[0]), 3)
    tips_per_region = np.bincount(reg_t[tri_of_vertex[tips]], minlength=R)
    max_tips = np.zeros(K, dtype=np.int64)
    np.maximum.at(max_tips, reg_item, tips_per_region)
    all_twins = np.asarray(tri.twins)
    boundary_tri = (all_twins[: 3 * Tr].reshape(-1, 3) >= all_twins.shape[0]).any(axis=1)[valid]
    on_boundary = np.zeros(R, dtype=bool)
    on_boundary[reg_t[boundary_tri]] = True
    max_interior = np.zeros(K, dtype=np.int64)
    np.maximum.at(max_interior, reg_item, np.where(on_boundary, 0, tips_per_region))

    convex = polygon_convexity(m.points, m.offsets, m.vertices)
    return {
        "sites": np.bincount(vert_item[used], minlength=K),
        "triangles": np.bincount(item_t, minlength=K),
        "polygons": np.bincount(poly_item, minlength=K),
        "regions": np.bincount(reg_item, minlength=K),
        "edges": np.bincount(poly_item, weights=m.sizes, minlength=K).astype(np.int64),
        "tips": np.bincount(vert_item[tips], minlength=K),
        "max_tips": max_tips,
        "max_tips_interior": max_interior,
        "convex": np.bincount(poly_item, weights=convex, minlength=K).astype(np.int64),
    }


def _rows(c: dict[str, np.ndarray]) -> list[dict]:
    out = []
    for i in range(c["sites"].size):
        s, t, p, r = (int(c[k][i]) for k in ("sites", "triangles", "polygons", "regions"))
        cv, tips = int(c["convex"][i]), int(c["tips"][i])
        out.append({
            "sites": s,
            "triangles": t,
            "polygons": p,
            "regions": r,
            "sites_per_polygon": s / p,
            "triangles_per_polygon": t / p,
            "edges_per_polygon": int(c["edges"][i]) / p,
            "tips": tips,
            "max_tips": int(c["max_tips"][i]),
            "max_tips_interior": int(c["max_tips_interior"][i]),
            "convex_fraction": cv / p,
            "nonconvex_fraction": (p - cv) / p,
            "triangles_per_site": t / s,
            "regions_per_triangle": r / t,
            "tips_per_site": tips / s,
        })
    return out


def table_row(m: PolygonMesh) -> dict:
    """The Table 1 columns of one `lepp.PolygonMesh` (host; not jittable).

    **Returns:** a dict with the mesh keys of `COLUMNS` (`sites` ...
    `tips_per_site`; no Voronoi keys): counts as `int`, ratios as `float`.
    `max_tips` counts tips per terminal-edge region (the non-simple polygon
    the repair splits). Works on padded triangulations.
    """
    tri = m.triangulation
    return _rows(_item_counts(m, [0, tri.num_points], [0, tri.num_triangles]))[0]


def table_rows(tris: Sequence[Triangulation], repair: str = "max-area", *,
               max_union_triangles: int = MAX_UNION_TRIANGLES,
               callback: Callable[[int], None] | None = None) -> list[dict]:
    """`table_row` of the mesh of every triangulation, batched (host; not jittable).

    **Arguments:**

    - `tris`: the triangulations (any sizes, unpadded).
    - `repair`: the criterion passed to `lepp.mesh`.
    - `max_union_triangles`: as in `lepp.batch.mesh_unions`, which meshes
      consecutive items together (`benchmarks/bench_stats.py` for the
      batched-vs-loop comparison).
    - `callback`: called with the number of items done after every union.

    **Returns:** one dict per item, in order, equal to
    `table_row(lepp.mesh(tri, repair))`.
    """
    tris = list(tris)
    for i, t in enumerate(tris):
        if not isinstance(t, Triangulation):
            raise ValueError(f"item {i} is a {type(t).__name__}, not a lepp.Triangulation")
    out: list[dict] = []
    for u in mesh_unions(tris, repair, max_union_triangles=max_union_triangles, callback=callback):
        out.extend(_rows(_item_counts(u.mesh, u.point_offsets, u.triangle_offsets)))
    return out


# --- random point sets and the table ----------------------------------------


def random_points(n: int, seed: int) -> np.ndarray:
    """`n` uniform random points in the unit square, `(n, 2)` float64, from `numpy.random.default_rng(seed)`."""
    return np.random.default_rng(seed).random((int(n), 2))


def _voronoi_row(points: np.ndarray, polygons: int, domain) -> dict:
    cells = voronoi_cells(points, domain)
    return {
        "voronoi_cells": cells.num_cells,
        "voronoi_edges_per_cell": float(cells.sizes.mean()),
        "cells_per_polygon": cells.num_cells / polygons,
    }


def _mean_sd(values) -> tuple[float, float]:
    x = np.asarray(values, dtype=np.float64)
    return float(x.mean()), (float(x.std(ddof=1)) if x.size > 1 else math.nan)


@dataclasses.dataclass(frozen=True)
class StatsTable:
    """Table 1 over random seeds: per size, one row per seed, and mean / sd.

    - `sizes`: `(S,)` point counts; `seeds`: the seeds used at each size.
    - `runs`: per size, the list of per-seed rows (`table_rows` dicts, with
      the Voronoi keys when computed).
    - `seconds`: wall time spent on each size.
    - `repair`, `voronoi` (domain name or `None`), `triangulator`.
    """

    sizes: tuple[int, ...]
    seeds: tuple[tuple[int, ...], ...]
    runs: tuple[tuple[dict, ...], ...]
    seconds: tuple[float, ...]
    repair: str
    voronoi: str | None
    triangulator: str

    @property
    def keys(self) -> list[str]:
        have = set(self.runs[0][0]) if self.runs and self.runs[0] else set()
        return [k for k, _, _ in COLUMNS if k in have]

    def summary(self) -> list[dict]:
        """Per size: `{"n", "seeds", "seconds", key: {"mean", "sd"}}` (sd uses `ddof=1`; NaN for one seed)."""
        out = []
        for n, seeds, runs, sec in zip(self.sizes, self.seeds, self.runs, self.seconds):
            d = {"n": n, "seeds": len(seeds), "seconds": sec}
            for k in self.keys:
                mu, sd = _mean_sd([r[k] for r in runs])
                d[k] = {"mean": mu, "sd": sd}
            out.append(d)
        return out

    def to_json(self) -> str:
        """The summary, every per-seed row and the settings, as JSON (NaN written as `null`)."""
        def clean(x):
            if isinstance(x, float) and not math.isfinite(x):
                return None
            if isinstance(x, dict):
                return {k: clean(v) for k, v in x.items()}
            if isinstance(x, (list, tuple)):
                return [clean(v) for v in x]
            return x

        doc = {
            "settings": {"repair": self.repair, "voronoi": self.voronoi, "triangulator": self.triangulator,
                         "points": "uniform in the unit square, numpy.random.default_rng(seed).random((n, 2))"},
            "summary": self.summary(),
            "runs": [{"n": n, "seed": s, **r} for n, seeds, runs in zip(self.sizes, self.seeds, self.runs)
                     for s, r in zip(seeds, runs)],
        }
        return json.dumps(clean(doc), indent=2) + "\n"

    def to_csv(self) -> str:
        """One line per size: `n, seeds, seconds, <key>_mean, <key>_sd, ...`."""
        head = ["n", "seeds", "seconds"] + [f"{k}_{s}" for k in self.keys for s in ("mean", "sd")]
        lines = [",".join(head)]
        for d in self.summary():
            vals = [str(d["n"]), str(d["seeds"]), f"{d['seconds']:.3f}"]
            for k in self.keys:
                vals += ["" if math.isnan(d[k][s]) else repr(d[k][s]) for s in ("mean", "sd")]
            lines.append(",".join(vals))
        return "\n".join(lines) + "\n"

    def to_markdown(self, keys: Iterable[str] | None = None) -> str:
        """A Markdown table, `mean ± sd` per cell (columns `keys`, default all)."""
        fmt = {k: (h, f) for k, h, f in COLUMNS}
        keys = [k for k in (self.keys if keys is None else keys) if k in self.keys]
        head = ["n", "seeds"] + [fmt[k][0] for k in keys]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for d in self.summary():
            cells = [_exp(d["n"]), str(d["seeds"])]
            for k in keys:
                f = fmt[k][1]
                mu, sd = d[k]["mean"], d[k]["sd"]
                cells.append(f"{mu:{f}}" + ("" if math.isnan(sd) else f" ± {sd:{f}}"))
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"

    def write(self, csv: str | None = None, json_path: str | None = None, markdown: str | None = None) -> None:
        """Write the CSV, JSON and/or Markdown forms (UTF-8 text files)."""
        for path, text in ((csv, self.to_csv), (json_path, self.to_json), (markdown, self.to_markdown)):
            if path:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(text())


def _exp(n: int) -> str:
    e = round(math.log10(n)) if n > 0 else 0
    return f"1e{e}" if 10**e == n else str(n)


class _Progress:
    """A minimal progress bar on stderr: `\\r`-redrawn on a terminal; elsewhere (a log file) a
    line at the end of every size and whenever another `step` of the work is done."""

    def __init__(self, total: float, stream=None, width: int = 30, step: float = 0.1):
        self.total, self.done, self.width = max(float(total), 1.0), 0.0, width
        self.stream = sys.stderr if stream is None else stream
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.t0 = time.perf_counter()
        self.step, self.next = step, step

    def update(self, amount: float, label: str, final: bool = False) -> None:
        self.done += amount
        frac = self.done / self.total
        if not self.tty:
            if not final and frac < self.next:
                return
            while self.next <= frac:
                self.next += self.step
        frac = min(self.done / self.total, 1.0)
        fill = int(round(frac * self.width))
        bar = "#" * fill + "." * (self.width - fill)
        text = f"[{bar}] {100 * frac:5.1f}%  {label}  {time.perf_counter() - self.t0:7.1f}s"
        if self.tty:
            self.stream.write("\r" + text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def stats_table(sizes: Sequence[int], seeds: int | Sequence[int] = 5, *, repair: str = "max-area",
                voronoi: str | None = "hull", triangulator: str = "triangle",
                seeds_per_size: dict | None = None, max_union_triangles: int = 1 << 18,
                progress: bool = False, stream=None) -> StatsTable:
    """Table 1 of the paper for uniform random points, over several seeds per size.

    **Arguments:**

    - `sizes`: point counts, e.g. `[10, 100, 1000]`.
    - `seeds`: how many seeds (`0 .. seeds-1`) or which seeds, at every size.
    - `repair`: criterion for `lepp.mesh`.
    - `voronoi`: clip the Voronoi diagram of the same points to `"hull"` or
      `"square"` and add its columns; `None` to skip it.
    - `triangulator`: `"triangle"` or `"scipy"`.
    - `seeds_per_size`: `{n: seeds}` overrides `seeds` at some sizes (e.g.
      fewer seeds at `1e6`).
    - `max_union_triangles`: batch size of the meshing (`table_rows`).
    - `progress`: draw a progress bar on `stream` (default stderr).

    **Returns:** a `StatsTable`. Not jittable.
    """
    sizes = [int(n) for n in sizes]
    if not sizes or min(sizes) < 3:
        raise ValueError(f"sizes must be point counts >= 3, got {sizes}")
    if voronoi not in (None, "hull", "square"):
        raise ValueError(f"voronoi must be 'hull', 'square' or None, got {voronoi!r}")

    def seed_list(s):
        s = list(range(int(s))) if isinstance(s, (int, np.integer)) else [int(x) for x in s]
        if not s:
            raise ValueError("need at least one seed")
        return s

    per = {n: seed_list((seeds_per_size or {}).get(n, seeds)) for n in sizes}
    # work units: n per mesh and n per Voronoi diagram (both roughly linear in n)
    parts = 2 if voronoi else 1
    bar = _Progress(parts * sum(n * len(per[n]) for n in sizes), stream) if progress else None
    runs, secs = [], []
    for n in sizes:
        t0 = time.perf_counter()
        pts = [random_points(n, s) for s in per[n]]
        tris = [Triangulation.from_points(p, method=triangulator) for p in pts]
        done = [0]

        def tick(k, n=n):
            done[0] += k
            if bar is not None:
                bar.update(n * k, f"n={_exp(n)} meshes {done[0]}/{len(per[n])}",
                           final=not voronoi and done[0] == len(per[n]))

        rows = table_rows(tris, repair, max_union_triangles=max_union_triangles, callback=tick)
        if voronoi:
            for i, (p, r) in enumerate(zip(pts, rows)):
                r.update(_voronoi_row(p, r["polygons"], voronoi))
                if bar is not None:
                    bar.update(n, f"n={_exp(n)} voronoi {i + 1}/{len(pts)}", final=i + 1 == len(pts))
        runs.append(tuple(rows))
        secs.append(time.perf_counter() - t0)
    if bar is not None:
        bar.close()
    return StatsTable(tuple(sizes), tuple(tuple(per[n]) for n in sizes), tuple(runs), tuple(secs),
                      repair, voronoi, triangulator)


# --- command line: `lepp stats` ------------------------------------------------


def paper_markdown() -> str:
    """The paper's Table 1 (`PAPER_TABLE1`) as a Markdown table, in our column names."""
    keys = list(PAPER_TABLE1[0])
    fmt = {k: (h, f) for k, h, f in COLUMNS}
    lines = ["| n | " + " | ".join(fmt[k][0] for k in keys) + " |", "|" + "---|" * (len(keys) + 1)]
    for r in PAPER_TABLE1:
        cells = [f"{r[k]:.2f}" if isinstance(r[k], float) else str(r[k]) for k in keys]
        lines.append(f"| {_exp(r['sites'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def table_from_args(args, stream=None) -> tuple[StatsTable, float]:
    """The `StatsTable` that parsed `lepp stats` options ask for, and the seconds it took.

    The progress bar goes to `stream` (default stderr) unless `args.quiet`.
    """
    sizes = parse_sizes(args.sizes)
    if args.seeds < 1:
        raise ValueError("--seeds must be >= 1")
    t0 = time.perf_counter()
    table = stats_table(sizes, args.seeds, repair=args.repair,
                        voronoi=None if args.voronoi == "none" else args.voronoi,
                        triangulator=args.triangulator, seeds_per_size=parse_seeds_at(args.seeds_at),
                        progress=not args.quiet, stream=stream)
    return table, time.perf_counter() - t0


def stats_outputs(table: StatsTable, args) -> list[tuple[str, str]]:
    """`(path, text)` of every output file the options ask for."""
    return [(path, text()) for path, text in ((args.csv, table.to_csv), (args.json, table.to_json),
                                              (args.markdown, table.to_markdown)) if path]


def stats_report(table: StatsTable, args, seconds: float) -> str:
    """What `lepp stats` prints: the Markdown table, the paper's if asked, and the times."""
    out = table.to_markdown()
    if args.paper:
        out += "\nThe paper's Table 1 (one point set per size):\n\n" + paper_markdown()
    per = ", ".join(f"{_exp(n)}: {s:.1f} s" for n, s in zip(table.sizes, table.seconds))
    return out + (f"\n{seconds:.1f} s in all ({per}); repair {table.repair}, "
                  f"Voronoi {table.voronoi or 'skipped'}, triangulator {table.triangulator}\n")


def run_stats(args) -> int:
    """Run `lepp stats` from parsed `args` (standalone form): print the report, write the files."""
    table, seconds = table_from_args(args)
    for path, text in stats_outputs(table, args):
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    print(stats_report(table, args, seconds), end="")
    return 0


def main(argv=None) -> int:
    """`python -m lepp.studies._stats ...`: the `lepp stats` command without the `lepp` entry point."""
    import argparse

    parser = argparse.ArgumentParser(prog="lepp stats", description="The paper's Table 1 over random seeds, "
                                     "with mean and standard deviation per size.")
    add_stats_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run_stats(args)
    except ValueError as e:
        parser.error(str(e))


if __name__ == "__main__":
    raise SystemExit(main())
