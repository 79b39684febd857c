"""Many generated triangulations checked at once: the CI run (`test_scale.py`) and `make soak`.

`run(count, seed)` draws `count` samples of the mixed families
(`strategies.mixed`, one seeded generator), meshes them as disjoint unions
(`lepp.batch.mesh_unions`, unions padded to power-of-two buckets, so the
kernels compile for a few shapes only) with both repair criteria, analyses
each union (`lepp.analyze`: labels, regions, areas, vertex counts) and runs
every standalone check of `theory.py` on every union: a disjoint union of
triangulations is a triangulation, and every property is local to a
region, so checking the union checks each item. It returns the violations
and the generator statistics (`Stats`).

As a script (`make soak`, or `python property_tests/scale.py --count N --seed S`)
it prints the statistics table, the time and the rate, and exits non-zero
on a violation.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
for _p in (HERE, os.path.join(HERE, "..", "tests")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import lepp  # noqa: E402
import strategies as sts  # noqa: E402
import theory as th  # noqa: E402

#: Triangle budget of one union (2^15: a few hundred items per `lepp.mesh` call).
UNION_TRIANGLES = 1 << 15
CRITERIA = ("max-area", "middle")


@dataclasses.dataclass
class Stats:
    """Per-sample facts, one list entry per sample (in draw order), and counters of what the checks met."""

    family: list = dataclasses.field(default_factory=list)
    triangles: list = dataclasses.field(default_factory=list)
    tie: list = dataclasses.field(default_factory=list)  # an exact tie for some longest edge
    tips: list = dataclasses.field(default_factory=list)  # lepp's reading of Definition 2.3
    paper_only_tips: list = dataclasses.field(default_factory=list)  # literal reading, not lepp's
    holes: list = dataclasses.field(default_factory=list)
    nonconvex: list = dataclasses.field(default_factory=list)
    constrained: list = dataclasses.field(default_factory=list)
    flipped: list = dataclasses.field(default_factory=list)
    tipless_barrier: list = dataclasses.field(default_factory=list)  # left by the tip cuts (max-area)
    pinch: list = dataclasses.field(default_factory=list)
    boundary_pinch: list = dataclasses.field(default_factory=list)
    counters: collections.Counter = dataclasses.field(default_factory=collections.Counter)

    def extend(self, other: "Stats") -> None:
        for f in dataclasses.fields(self):
            if f.name == "counters":
                self.counters.update(other.counters)
            else:
                getattr(self, f.name).extend(getattr(other, f.name))

    def table(self) -> str:
        """The statistics as a Markdown table: one row per family and one for all."""
        fam = np.array(self.family)
        rows = ["| family | samples | median T | max T | exact tie | tips | paper-only tips | holes | non-convex "
                "| constrained | flipped | tipless barrier | pinch |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for name in list(dict.fromkeys(self.family)) + ["all"]:
            sel = np.ones(fam.size, bool) if name == "all" else fam == name
            n = int(sel.sum())

            def pct(xs):
                return f"{100.0 * np.mean(np.asarray(xs)[sel] > 0):.0f} %"

            T = np.asarray(self.triangles)[sel]
            rows.append(f"| {name} | {n} | {np.median(T):.0f} | {T.max()} | {pct(self.tie)} | {pct(self.tips)} | "
                        f"{pct(self.paper_only_tips)} | {pct(self.holes)} | {pct(self.nonconvex)} | "
                        f"{pct(self.constrained)} | {pct(self.flipped)} | "
                        f"{np.sum(np.asarray(self.tipless_barrier)[sel] > 0)} | {np.sum(np.asarray(self.pinch)[sel] > 0)} |")
        return "\n".join(rows)


def summary(stats: "Stats") -> str:
    """Totals over all samples: triangles, tips under both readings, the cuts the checks replayed."""
    c = stats.counters
    tips, extra = int(np.sum(stats.tips)), int(np.sum(stats.paper_only_tips))
    return (f"{len(stats.family)} triangulations, {int(np.sum(stats.triangles))} triangles; {tips} barrier-edge tips "
            f"(lepp's reading), {tips + extra} under Definition 2.3 read literally; max-area: {c['tip_cuts']} tip cuts "
            f"replayed, {c['other_cuts']} separations ({c['tipless_barriers']} tipless barriers, {c['pinches']} pinches, "
            f"{c['boundary_pinches']} on the boundary; {c['balanced_checked']} checked against the brute-force balanced "
            f"cut); middle: {c['middle tip_cuts']} tip cuts, {c['middle other_cuts']} separations")


def _item_of(offsets: np.ndarray, ids) -> np.ndarray:
    return np.searchsorted(offsets, np.asarray(ids, np.int64), side="right") - 1


def check_union(u, criterion: str, stats: Stats | None, first: bool) -> list[str]:
    """Every check of `theory.py` on one union's mesh `u` (a `lepp.batch.UnionMesh`)."""
    m = u.mesh
    tri = m.triangulation
    T, V = int(u.triangle_offsets[-1]), int(u.point_offsets[-1])
    if not np.asarray(tri.valid)[:T].all() or np.asarray(tri.valid)[T:].any():
        return ["the union's real triangles are not its first ones"]
    top = th.Topology.of(np.asarray(tri.points)[:V], np.asarray(tri.triangles)[:T], np.asarray(tri.constrained)[: 3 * T])
    bad = []
    if first:
        reg = th.regions_of(top)
        res = lepp.analyze(tri)
        bad += th.check_regions(top, reg, m.labels, m.region_of_triangle, m.num_regions)
        bad += th.check_regions(top, reg, res.labels, res.region, res.num_regions, res.area, res.num_triangles)
        bad += th.check_vertex_counts(top, res.region, res.num_vertices, res.num_regions)
    bad += th.check_polygons(top, m, repaired=True)
    rbad, info = th.check_repair(top, m, criterion)
    bad += rbad
    if stats is not None and first:
        K = u.items.size
        toff, poff = u.triangle_offsets, u.point_offsets
        region_fr = np.isin(np.asarray(m.labels)[: 3 * T], (th.FRONTIER, th.BOUNDARY_TERMINAL))
        lt = th.lepp_tips(top, region_fr)
        pt = th.paper_tips(top, region_fr, np.asarray(m.region_of_triangle)[:T])
        con = np.asarray(tri.constrained)[: 3 * T]
        stats.triangles += np.diff(toff).tolist()
        stats.tie += np.add.reduceat(reg.tie.astype(np.int64), toff[:-1]).tolist() if T else [0] * K
        stats.tips += np.bincount(_item_of(poff, lt), minlength=K).tolist()
        stats.paper_only_tips += np.bincount(_item_of(poff, np.setdiff1d(pt, lt)), minlength=K).tolist()
        stats.constrained += np.add.reduceat(con.reshape(-1, 3).any(1).astype(np.int64), toff[:-1]).tolist()
        for key in ("tipless_barrier", "pinch", "boundary_pinch"):
            getattr(stats, key).extend(np.bincount(_item_of(poff, info["defect_vertices"][key]), minlength=K).tolist())
        stats.counters.update({k: v for k, v in info.items() if isinstance(v, int)})
    elif stats is not None:
        stats.counters.update({f"{criterion} {k}": v for k, v in info.items() if isinstance(v, int)})
    return [f"{criterion}, union of items {u.items[0]}..{u.items[-1]}: {b}" for b in bad]


def run(count: int, seed: int, *, chunk: int = 2000, union_triangles: int = UNION_TRIANGLES,
        progress=None) -> tuple[list[str], Stats, dict]:
    """Check `count` mixed samples drawn from `np.random.default_rng(seed)`, `chunk` at a time.

    **Returns:** `(violations, stats, seconds)`, `seconds` split into
    `generate`, `mesh` (lepp, both criteria) and `check`.
    """
    rng = np.random.default_rng(seed)
    stats = Stats()
    bad: list[str] = []
    seconds = collections.Counter()
    done = 0
    while done < count:
        k = min(chunk, count - done)
        t0 = time.perf_counter()
        samples = [sts.mixed(rng) for _ in range(k)]
        seconds["generate"] += time.perf_counter() - t0
        part = Stats()
        for s in samples:
            part.family.append(s.family)
            part.holes.append(s.holes)
            part.nonconvex.append(int(s.nonconvex))
            part.flipped.append(int(s.flips > 0 or s.kind == "ear"))
        tris = [s.tri for s in samples]
        for i, criterion in enumerate(CRITERIA):
            t0 = time.perf_counter()
            unions = list(lepp.batch.mesh_unions(tris, criterion, max_union_triangles=union_triangles))
            seconds["mesh"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            for u in unions:
                found = check_union(u, criterion, part, first=i == 0)
                bad += [f"samples {done}..{done + k - 1} of seed {seed}: {b}" for b in found]
            seconds["check"] += time.perf_counter() - t0
        stats.extend(part)
        done += k
        if progress is not None:
            progress(done, seconds)
    return bad, stats, dict(seconds)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Check many generated triangulations against the paper's properties.")
    ap.add_argument("--count", type=int, default=10**6)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--chunk", type=int, default=2000)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()

    def progress(done, seconds):
        el = time.perf_counter() - t0
        print(f"{done} / {args.count} triangulations, {el:.0f} s ({done / el:.0f} per second; "
              + ", ".join(f"{k} {v:.0f} s" for k, v in seconds.items()) + ")", flush=True)

    bad, stats, seconds = run(args.count, args.seed, chunk=args.chunk, progress=progress)
    el = time.perf_counter() - t0
    print(stats.table())
    print(summary(stats))
    print(f"{args.count} triangulations (seed {args.seed}) in {el:.1f} s: {args.count / el:.0f} per second "
          f"({', '.join(f'{k} {v:.1f} s' for k, v in seconds.items())}); {len(bad)} violations")
    for b in bad[:20]:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
