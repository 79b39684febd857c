"""Batched labelling: padded stack (vmap) and disjoint union against Python loops; batched meshes.

Usage:

    .venv/bin/python benchmarks/bench_batch.py [--cases 256x500 64x10000] [--repeats 7]
                                               [--dtype float32|float64] [--no-vertex-counts]
    .venv/bin/python benchmarks/bench_batch.py --meshes [--cases 256x500 1000x100 16x10000] [--repeats 5]

`--meshes` times polygon meshes instead: `lepp.mesh_batch(triangulations)`
against a loop of `lepp.mesh(triangulation)`, same run, alternating; the
items' triangulations are built beforehand (not timed), and the two results
are checked equal array for array. `compile` is the first call minus the
steady median (warm caches: one call of each first), `steady` the median of
`--repeats` calls, `cpu` their median process CPU time. First, each in a
fresh process (`--cold SIZES`), one cold `mesh_batch` of 20 distinct sizes
(1,000..1,019 points, and 500..20,000 geometric): its XLA compilations
(`jax.monitoring` backend-compile events) and kernel shapes, against one
`lepp.mesh` of a new shape and the shapes a loop of `lepp.mesh` would run.

    # several CPU devices (the batch is sharded over them):
    XLA_FLAGS=--xla_force_host_platform_device_count=2 .venv/bin/python benchmarks/bench_batch.py

A case `BxN` is `B` triangulations of `N` uniform random points each (their
triangle counts differ a little). All items are padded to the same bucket
shape `(T, V)` (`lepp.bucket_shapes`), so no loop recompiles. Methods, all
computing what `lepp.analyze` computes (labels, regions, area, perimeter,
triangle and vertex counts):

- `loop analyze`: `lepp.analyze(item)` per item, the host driver (transfers
  and error checks included);
- `loop jit stages`: per item, the same separately jitted kernels as
  `analyze` (identical padded shapes: one compilation), dispatched
  asynchronously and synchronised once at the end;
- `loop jit fused`: per item one jitted function of all stages (the
  strongest loop: one dispatch per item);
- `vmap stack`: `lepp.analyze_stack` (stages jitted under `vmap`);
- `map stack`: `lepp.analyze_stack(method="map")` (items one after another
  under `lax.map`, inside one program per stage);
- `union (S x T)`: `lepp.analyze_union` with the default packing, `S`
  unions of `T` triangle slots (about `2^18` triangles each), run one after
  another; `union (1 x T)`: everything in one union, for comparison;
- `... mesh`: the same sharded over every device (`lepp.batch_mesh()`);
  only printed when there is more than one device.

`compile` is the first call (trace + compile + one run) minus the
steady-state median; `steady` is the median wall-clock time of `--repeats`
calls, each ended by `jax.block_until_ready`, `min` their minimum; `cpu`
the median process CPU time of the same calls (all threads: above `steady`
when dispatch and compute overlap or several devices use several cores; a
steadier figure than wall-clock time when the machine is shared). Inputs are on the device before timing; host
preparation (padding, stacking, building the union) and splitting the
results into per-item NumPy arrays are timed separately (`host build`,
`host split`), and `analyze_batch` gives the end-to-end driver time. The
machine may be shared with other work: run twice before trusting a
difference.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np

import lepp
from _timing import measure, once
from lepp.kernels._labels import edge_labels, longest_edges
from lepp.kernels._reductions import region_areas, region_perimeters, region_triangle_counts, region_vertex_counts
from lepp.kernels._regions import find_regions


def _timed(f):
    return once(f)[0]


def _measure(f, repeats):
    """(compile, steady wall median, steady CPU median, steady wall min) in seconds."""
    t = measure(f, repeats)
    return t.compile, t.median, t.cpu, t.min


def _stages(tri_arrays, vertex_counts):
    """The stages of `lepp.analyze` on one padded item (device arrays)."""
    pts, tris, twins, cut, valid = tri_arrays
    longest = longest_edges(pts, tris)
    labels = edge_labels(longest, cut)
    reg = find_regions(longest, cut, valid)
    out = [longest, labels, reg, region_areas(pts, tris, reg.region),
           region_perimeters(pts, tris, labels, reg.region), region_triangle_counts(reg.region)]
    if vertex_counts:
        out.append(region_vertex_counts(pts, tris, twins, labels, reg.region))
    return out


def bench_case(B: int, n: int, repeats: int, dtype, vertex_counts: bool, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    tris = [lepp.Triangulation.from_points(rng.random((n, 2)).astype(dtype)) for _ in range(B)]
    T, V = lepp.bucket_shapes(tris)
    mesh = lepp.batch_mesh()
    ndev = mesh.size
    print(f"\n{B} x {n} points ({np.dtype(dtype).name}): triangles per item "
          f"{min(t.num_triangles for t in tris)}..{max(t.num_triangles for t in tris)}, padded to "
          f"T = {T}, V = {V}; vertex counts {'on' if vertex_counts else 'off'}; "
          f"{ndev} device(s): {jax.devices()[0].platform}", flush=True)
    rows = {}

    def row(name, compile_s, steady_s, cpu_s, min_s):
        rows[name] = (compile_s, steady_s, cpu_s, min_s)
        print(f"  {name:<24s} compile {compile_s * 1e3:7.0f} ms  steady {steady_s * 1e3:8.2f} ms"
              f" ({steady_s / B * 1e6:6.0f} us/item)  min {min_s * 1e3:8.2f}  cpu {cpu_s * 1e3:8.2f} ms",
              flush=True)

    # --- host preparation --------------------------------------------------
    t_pad = statistics.median(_timed(lambda: [t.pad(T, V) for t in tris]) for _ in range(3))
    t_stack = statistics.median(_timed(lambda: lepp.TriangulationBatch.from_triangulations(
        tris, num_triangles=T, num_points=V)) for _ in range(3))
    t_union = statistics.median(_timed(lambda: lepp.TriangulationUnion.from_triangulations(tris))
                                for _ in range(3))
    print(f"  host build: pad items {t_pad * 1e3:.1f} ms, stack {t_stack * 1e3:.1f} ms, "
          f"union {t_union * 1e3:.1f} ms")

    # --- loops over single items --------------------------------------------
    padded = [t.pad(T, V) for t in tris]
    row("loop analyze", *_measure(lambda: [lepp.analyze(p, vertex_counts=vertex_counts) for p in padded],
                                  max(3, repeats // 2)))
    dev_items = [tuple(jnp.asarray(a) for a in (p.points, p.triangles, p.twins, p.region_twins(), p.valid))
                 for p in padded]
    row("loop jit stages", *_measure(lambda: [_stages(d, vertex_counts) for d in dev_items], repeats))
    fused = jax.jit(lambda *a: _stages(a, vertex_counts))
    row("loop jit fused", *_measure(lambda: [fused(*d) for d in dev_items], repeats))

    # --- batched --------------------------------------------------------------
    batch = lepp.TriangulationBatch.from_triangulations(tris, num_triangles=T, num_points=V)
    on_dev = jax.tree.map(jnp.asarray, batch.stack)
    dev_batch = lepp.TriangulationBatch(on_dev, batch.num_points, batch.num_triangles)
    row("vmap stack", *_measure(lambda: lepp.analyze_stack(dev_batch, vertex_counts=vertex_counts),
                                repeats))
    row("map stack", *_measure(lambda: lepp.analyze_stack(dev_batch, vertex_counts=vertex_counts,
                                                          method="map"), repeats))

    def on_device(u):
        return lepp.TriangulationUnion(
            lepp.TriangulationBatch(jax.tree.map(jnp.asarray, u.packed.stack), u.packed.num_points,
                                    u.packed.num_triangles), u.point_offsets, u.triangle_offsets)

    union = lepp.TriangulationUnion.from_triangulations(tris)
    dev_union = on_device(union)
    S, Tu = union.packed.stack.triangles.shape[:2]
    row(f"union ({S} x {Tu})", *_measure(
        lambda: lepp.analyze_union(dev_union, vertex_counts=vertex_counts), repeats))
    if S > 1:
        one = on_device(lepp.TriangulationUnion.from_triangulations(tris, num_shards=1))
        row(f"union (1 x {one.packed.stack.triangles.shape[1]})", *_measure(
            lambda: lepp.analyze_union(one, vertex_counts=vertex_counts), repeats))
    if ndev > 1:
        sb = lepp.shard_batch(batch, mesh)
        row("vmap stack mesh", *_measure(
            lambda: lepp.analyze_stack(sb, vertex_counts=vertex_counts, mesh=mesh), repeats))
        su = lepp.shard_batch(lepp.TriangulationUnion.from_triangulations(tris, shard_multiple=ndev), mesh)
        S2, T2 = su.packed.stack.triangles.shape[:2]
        row(f"union mesh ({S2} x {T2})", *_measure(
            lambda: lepp.analyze_union(su, vertex_counts=vertex_counts, mesh=mesh), repeats))

    # --- host split and end to end -----------------------------------------
    res = jax.block_until_ready(lepp.analyze_union(dev_union, vertex_counts=vertex_counts))
    assert int(np.max(np.asarray(res.arrays.error))) == 0
    t_split = statistics.median(_timed(lambda: union.split(res)) for _ in range(3))
    print(f"  host split (union -> {B} RegionAnalysis): {t_split * 1e3:.1f} ms")
    for form in ("stack", "union"):
        kw = {"num_triangles": T, "num_points": V} if form == "stack" else {}
        row(f"analyze_batch {form}", *_measure(
            lambda: lepp.analyze_batch(tris, form=form, vertex_counts=vertex_counts, **kw),
            max(3, repeats // 2)))

    loops = ("loop jit stages", "loop jit fused", "loop analyze")
    print("  speed-up, steady wall-clock median [cpu], over: " + " / ".join(loops))
    for name in rows:
        if not name.startswith("loop"):
            w, c = rows[name][1], rows[name][2]
            print(f"    {name:<24s} " + " / ".join(f"{rows[k][1] / w:5.2f}x [{rows[k][2] / c:5.2f}x]"
                                                    for k in loops))
    return rows


def _same_meshes(a: list, b: list) -> bool:
    """Every `PolygonMesh` of `a` equal to its twin in `b`: every array (values and dtype) and scalar."""
    import dataclasses

    skip = ("triangulation", "timings", "polylla_fixes")
    for x, y in zip(a, b, strict=True):
        for f in dataclasses.fields(x):
            u, v = getattr(x, f.name), getattr(y, f.name)
            if f.name in skip:
                continue
            if isinstance(u, np.ndarray):
                if u.dtype != v.dtype or not np.array_equal(u, v):
                    return False
            elif u != v:
                return False
    return True


def bench_meshes(B: int, n: int, repeats: int, seed: int) -> dict:
    """`mesh_batch` and a loop of `lepp.mesh` over the same B triangulations: compile, steady median, min, CPU."""
    rng = np.random.default_rng(seed)
    tris = [lepp.Triangulation.from_points(rng.random((n, 2))) for _ in range(B)]
    fs = {"mesh_batch": lambda: lepp.mesh_batch(tris), "loop of mesh": lambda: [lepp.mesh(t) for t in tris]}
    first, out = {}, {}
    for name, f in fs.items():
        first[name], _, out[name] = once(f)
    if not _same_meshes(out["mesh_batch"], out["loop of mesh"]):
        raise SystemExit(f"{B} x {n}: mesh_batch differs from the loop of lepp.mesh")
    runs = {name: [] for name in fs}
    for _ in range(repeats):  # alternating, so both see the same machine state
        for name, f in fs.items():
            runs[name].append(once(f)[:2])
    print(f"{B} x {n} points (meshes equal array for array):")
    rows = {}
    for name, r in runs.items():
        wall = statistics.median(w for w, _ in r)
        rows[name] = wall
        print(f"  {name:<13s} compile {max(first[name] - wall, 0.0):6.3f} s  steady {wall:6.3f} s "
              f"({1e3 * wall / B:6.2f} ms/item)  min {min(w for w, _ in r):6.3f} s  "
              f"cpu {statistics.median(c for _, c in r):6.3f} s")
    print(f"  loop / mesh_batch = {rows['loop of mesh'] / rows['mesh_batch']:.1f}x", flush=True)
    return rows


COLD = {"1000..1019": lambda: range(1000, 1020),
        "500..20000": lambda: np.unique(np.geomspace(500, 20000, 20).astype(int))}  # 20 sizes, geometric


def compile_count(sequence: str, seed: int) -> None:
    """XLA compilations of one `mesh_batch` of the sizes `COLD[sequence]`, run first in a fresh process.

    Also the kernel shapes it ran (its unions' padded shapes), the shapes a
    loop of `lepp.mesh` would run (the items' own padded shapes), and the
    compilations of one `lepp.mesh` of a shape new to the process.
    """
    from lepp.batch import mesh_unions
    from lepp.triangulation import fine_bucket_size

    events = []
    jax.monitoring.register_event_duration_secs_listener(
        lambda name, *a, **k: events.append(name) if name == "/jax/core/compile/backend_compile_duration" else None)
    rng = np.random.default_rng(seed)
    sizes = COLD[sequence]()
    tris = [lepp.Triangulation.from_points(rng.random((int(n), 2))) for n in sizes]
    n0 = len(events)
    wall = once(lambda: lepp.mesh_batch(tris))[0]
    batched = len(events) - n0

    def shape(t):
        return fine_bucket_size(t.num_triangles), fine_bucket_size(t.num_points)

    ran = {shape(u.mesh.triangulation) for u in mesh_unions(tris)}
    singles = {shape(t) for t in tris}
    new = lepp.Triangulation.from_points(rng.random((3001, 2)))
    assert shape(new) not in ran
    n0 = len(events)
    lepp.mesh(new)
    per_shape = len(events) - n0
    print(f"cold mesh_batch of {len(tris)} sizes ({sequence} points): {batched} XLA compilations in {wall:.2f} s, "
          f"{len(ran)} kernel shape(s) {sorted(ran)}; a loop of lepp.mesh would run {len(singles)} shape(s); "
          f"one lepp.mesh of a new shape: {per_shape} compilations ({batched / max(per_shape, 1):.1f} shapes' worth)",
          flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--meshes", action="store_true", help="time lepp.mesh_batch against a loop of lepp.mesh")
    ap.add_argument("--cases", nargs="+", default=None)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--dtype", default="float32", choices=["float32", "float64"])
    ap.add_argument("--no-vertex-counts", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cold", choices=sorted(COLD), help="only count the compilations of one cold mesh_batch "
                    "of these sizes (what --meshes runs first, each in a fresh process)")
    args = ap.parse_args()
    if args.repeats < 5:
        ap.error("--repeats must be >= 5")
    if args.dtype == "float64":
        jax.config.update("jax_enable_x64", True)
    if args.cold:
        compile_count(args.cold, args.seed)
        return
    print(f"jax {jax.__version__}, devices {jax.devices()}")
    if args.meshes:
        for sequence in COLD:  # each in a fresh process: nothing compiled before it
            subprocess.run([sys.executable, __file__, "--cold", sequence, "--seed", str(args.seed)], check=True)
        for case in args.cases or ["256x500", "1000x100", "16x10000"]:
            B, n = (int(float(x)) for x in case.lower().split("x"))
            bench_meshes(B, n, args.repeats, args.seed)
        return
    for case in args.cases or ["256x500", "64x10000"]:
        B, n = (int(float(x)) for x in case.lower().split("x"))
        bench_case(B, n, args.repeats, np.dtype(args.dtype), not args.no_vertex_counts, args.seed)


if __name__ == "__main__":
    main()
