"""Table 1 statistics (`lepp.studies._stats`): hand-countable meshes, a plain-loop reference, the batched
(disjoint-union) path item by item, the table's outputs, and a statistical band at 1e4 points.

Meshes are padded to power-of-two buckets so the pipeline compiles once per bucket.
"""

import csv
import io
import json
import math

import numpy as np
import pytest

import lepp
import lepp.studies
import reference as ref
import triangulations as tg


def row_of(points, triangles, repair="max-area"):
    tri = lepp.Triangulation.from_arrays(np.asarray(points, dtype=np.float64), np.asarray(triangles))
    return lepp.studies.table_row(lepp.mesh(tri.pad(64, 64), repair=repair))


# --- hand-countable meshes ------------------------------------------------------


@pytest.mark.parametrize("n", [2, 3, 5, 6])
@pytest.mark.parametrize("diagonals", ["same", "alternate"])
def test_grid_oracle(n, diagonals):
    """n x n grid, one diagonal per square: every square is one quadrilateral, no tip."""
    pts, tris = tg.structured_grid(n, diagonals)
    r = row_of(pts, tris)
    q = (n - 1) ** 2
    assert (r["sites"], r["triangles"], r["polygons"], r["regions"]) == (n * n, 2 * q, q, q)
    assert (r["tips"], r["max_tips"], r["max_tips_interior"]) == (0, 0, 0)
    assert r["edges_per_polygon"] == 4.0
    assert r["triangles_per_polygon"] == 2.0
    assert r["sites_per_polygon"] == n * n / q
    assert (r["convex_fraction"], r["nonconvex_fraction"]) == (1.0, 0.0)
    assert r["regions_per_triangle"] == 0.5


def test_single_triangle():
    r = row_of([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]])
    assert (r["sites"], r["triangles"], r["polygons"], r["regions"], r["tips"]) == (3, 1, 1, 1, 0)
    assert r["edges_per_polygon"] == 3.0 and r["convex_fraction"] == 1.0


# P=(0,0) Q=(2,0) S=(1,-1.5): PQ is the longest edge of PSQ; the second triangle QRP has
# PQ as longest edge too (R above, convex union) or its boundary edge QR (R up-left,
# 135 degrees at P: the union is a non-convex quadrilateral, one boundary region).
@pytest.mark.parametrize("r_point, convex", [((1.0, 1.2), True), ((-1.0, 1.0), False)])
def test_two_triangle_quadrilateral(r_point, convex):
    pts = [[0, 0], [2, 0], [1, -1.5], r_point]
    r = row_of(pts, [[0, 2, 1], [1, 3, 0]])
    assert (r["sites"], r["triangles"], r["polygons"], r["regions"], r["tips"]) == (4, 2, 1, 1, 0)
    assert r["edges_per_polygon"] == 4.0
    assert r["convex_fraction"] == (1.0 if convex else 0.0)
    assert r["nonconvex_fraction"] == (0.0 if convex else 1.0)


def fan_with_barrier():
    """Six triangles around an interior vertex 0 whose spokes grow counter-clockwise.

    Triangle i = (0, i+1, i+2) has the spoke to i+2 as its longest edge (52 degree
    sectors, growing radii), the last one (100 degrees) its outer boundary edge: all six
    form one boundary terminal-edge region, and the first spoke (0-1) is the longest
    edge of neither neighbour: a barrier edge whose tip is vertex 0.
    """
    ang = np.radians(np.cumsum([0, 52, 52, 52, 52, 52]))
    rad = np.array([1.0, 1.1, 1.2, 1.3, 1.4, 1.5])
    pts = np.vstack([[0.0, 0.0], np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)])
    tris = [[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)]
    return pts, tris


def test_fan_with_one_barrier_edge():
    pts, tris = fan_with_barrier()
    assert ref.tips_of_frontier(np.asarray(tris), ref.is_frontier_label(ref.labels(pts, np.asarray(tris))),
                                7).tolist() == [0]
    r = row_of(pts, tris)
    # one region with one tip, split once: 2 polygons with 6 + 2 * 2 = 10 edges in all
    assert (r["sites"], r["triangles"], r["regions"], r["tips"], r["max_tips"]) == (7, 6, 1, 1, 1)
    assert r["max_tips_interior"] == 0  # the region has boundary edges
    assert r["polygons"] == 2
    assert r["edges_per_polygon"] == 5.0 and r["triangles_per_polygon"] == 3.0
    # without repair the walk goes around the tip: 6 boundary edges + the barrier twice
    r0 = row_of(pts, tris, repair="none")
    assert (r0["polygons"], r0["regions"], r0["tips"]) == (1, 1, 1)
    assert r0["edges_per_polygon"] == 8.0


# --- convexity ------------------------------------------------------------------


def test_polygon_convexity_hand_cases():
    pts = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1], [1, 0], [1, 3], [0.5, 0.5]], dtype=np.float64)
    polys = [[0, 1, 2, 3], [0, 1, 4, 3], [0, 5, 1, 2, 3], [0, 1, 2, 6, 3], [0, 1, 2, 7, 3]]
    # square; triangle 0-1-3 with a straight vertex (1, 1) on its long side; square with
    # a straight vertex (1, 0); a convex pentagon; a square dented at (0.5, 0.5) (reflex)
    offsets = np.cumsum([0] + [len(p) for p in polys])
    got = lepp.studies.polygon_convexity(pts, offsets, np.concatenate(polys))
    np.testing.assert_array_equal(got, [True, True, True, True, False])


def convex_reference(points, offsets, vertices):
    """Per polygon, a loop over its vertices: convex iff no right turn (`reference.orient`)."""
    out = []
    for i in range(len(offsets) - 1):
        ids = vertices[offsets[i] : offsets[i + 1]]
        xy = points[ids]
        turns = ref.orient(np.roll(xy, 1, axis=0), xy, np.roll(xy, -1, axis=0))
        out.append(bool((turns >= -1e-12).all()))
    return np.array(out)


# --- the batched path against a plain-loop reference ---------------------------


def reference_row(tri, m):
    """Table 1 columns of `m = lepp.mesh(tri)` recomputed with plain loops and `tests/reference`."""
    pts = np.asarray(tri.points, dtype=np.float64)
    tris = np.asarray(tri.triangles)
    V = tri.num_points
    frontier0 = ref.is_frontier_label(ref.labels(pts, tris))
    tips = ref.tips_of_frontier(tris, frontier0, V)
    region = np.asarray(m.region_of_triangle)[: len(tris)]
    counts = {}
    for v in tips.tolist():
        regs = {int(region[t]) for t in range(len(tris)) if v in tris[t]}
        assert len(regs) == 1, "a tip's triangles all lie in one region"
        r = regs.pop()
        counts[r] = counts.get(r, 0) + 1
    tw = ref.twins(tris)
    boundary_regions = {int(region[h // 3]) for h in range(3 * len(tris)) if tw[h] is None}
    P = len(m.offsets) - 1
    sizes = [int(m.offsets[i + 1] - m.offsets[i]) for i in range(P)]
    convex = convex_reference(np.asarray(m.points, np.float64), m.offsets, m.vertices)
    R = len(set(region.tolist()))
    return {
        "sites": len(np.unique(tris)), "triangles": len(tris), "polygons": P, "regions": R,
        "tips": len(tips), "max_tips": max(counts.values(), default=0),
        "max_tips_interior": max((c for r, c in counts.items() if r not in boundary_regions), default=0),
        "edges_per_polygon": sum(sizes) / P, "convex_fraction": convex.mean(),
    }


@pytest.fixture(scope="module")
def random_items():
    return [lepp.Triangulation.from_points(lepp.studies.random_points(n, seed))
            for n, seed in [(50, 1), (100, 2), (200, 3), (300, 4)]]


def test_table_rows_match_plain_loops(random_items):
    rows = lepp.studies.table_rows(random_items)
    assert sum(r["tips"] for r in rows) > 0, "precondition: some barrier-edge tips"
    for tri, r in zip(random_items, rows):
        m = lepp.mesh(tri.pad(2048, 1024))  # the union's bucket: one compiled shape
        want = reference_row(tri, m)
        for k, v in want.items():
            assert r[k] == pytest.approx(v, abs=1e-12), k
        assert r["sites_per_polygon"] == r["sites"] / r["polygons"]
        assert r["nonconvex_fraction"] == pytest.approx(1 - r["convex_fraction"])
        # the library's quality metrics agree on convexity
        assert lepp.polygon_quality(m).convex.mean() == pytest.approx(r["convex_fraction"])


def test_union_equals_one_mesh_per_item(random_items):
    """The batched path (one disjoint union) gives, item by item, `table_row(lepp.mesh(item))`."""
    rows = lepp.studies.table_rows(random_items)
    split = lepp.studies.table_rows(random_items, max_union_triangles=1200)  # several unions
    for tri, r, s in zip(random_items, rows, split):
        assert r == lepp.studies.table_row(lepp.mesh(tri.pad(2048, 1024)))
        assert s == r


def test_table_rows_rejects_non_triangulations():
    with pytest.raises(ValueError, match="not a lepp.Triangulation"):
        lepp.studies.table_rows([np.zeros((3, 2))])


# --- the table and its outputs ----------------------------------------------------


@pytest.fixture(scope="module")
def small_table():
    return lepp.stats_table([10, 12], 3, voronoi="square")


def test_table_mean_and_sd(small_table):
    t = small_table
    assert t.sizes == (10, 12) and t.seeds == ((0, 1, 2), (0, 1, 2))
    for n, runs, s in zip(t.sizes, t.runs, t.summary()):
        assert [r["sites"] for r in runs] == [n] * 3
        assert s["voronoi_cells"]["mean"] == n
        for k in ("triangles", "polygons", "edges_per_polygon", "cells_per_polygon"):
            x = [r[k] for r in runs]
            assert s[k]["mean"] == pytest.approx(sum(x) / 3)
            mu = sum(x) / 3
            assert s[k]["sd"] == pytest.approx(math.sqrt(sum((v - mu) ** 2 for v in x) / 2))
        for seed, r in zip(t.seeds[0], runs):  # the points of each seed, triangulated again
            assert r["triangles"] == lepp.Triangulation.from_points(lepp.studies.random_points(n, seed)).num_triangles
            assert r["cells_per_polygon"] == pytest.approx(n / r["polygons"])


def test_outputs_round_trip(small_table, tmp_path):
    t = small_table
    t.write(csv=str(tmp_path / "t.csv"), json_path=str(tmp_path / "t.json"), markdown=str(tmp_path / "t.md"))
    rows = list(csv.DictReader(io.StringIO((tmp_path / "t.csv").read_text())))
    summ = t.summary()
    assert [int(r["n"]) for r in rows] == [10, 12]
    for r, s in zip(rows, summ):
        assert float(r["polygons_mean"]) == s["polygons"]["mean"]
        assert float(r["tips_per_site_sd"]) == pytest.approx(s["tips_per_site"]["sd"])
    doc = json.loads((tmp_path / "t.json").read_text())
    assert doc["settings"]["repair"] == "max-area" and len(doc["runs"]) == 6
    assert doc["summary"][1]["polygons"]["mean"] == summ[1]["polygons"]["mean"]
    md = (tmp_path / "t.md").read_text().splitlines()
    assert len(md) == 4 and md[0].startswith("| n | seeds | Sites |") and "±" in md[2]


def test_one_seed_has_no_sd():
    t = lepp.stats_table([10], [7], voronoi=None)
    s = t.summary()[0]
    assert math.isnan(s["polygons"]["sd"])
    assert "voronoi_cells" not in s
    assert ",," in t.to_csv().splitlines()[1] or t.to_csv().splitlines()[1].endswith(",")
    assert json.loads(t.to_json())["summary"][0]["polygons"]["sd"] is None


def test_progress_bar_writes_to_the_stream():
    buf = io.StringIO()
    lepp.stats_table([10, 12], 2, voronoi=None, progress=True, stream=buf)
    lines = buf.getvalue().splitlines()
    assert len(lines) == 2 and lines[-1].startswith("[" + "#" * 30 + "] 100.0%")


@pytest.mark.parametrize("kwargs, match", [
    (dict(sizes=[2]), "sizes"), (dict(sizes=[]), "sizes"), (dict(sizes=[10], voronoi="disk"), "voronoi"),
    (dict(sizes=[10], seeds=[]), "seed"),
])
def test_stats_table_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        lepp.stats_table(**kwargs)


def test_paper_table_columns():
    """The transcribed paper rows are self-consistent: ratios = counts / polygons, edges = triangles + 2."""
    for r in lepp.studies.PAPER_TABLE1:
        assert r["sites_per_polygon"] == pytest.approx(r["sites"] / r["polygons"], abs=0.006)
        assert r["triangles_per_polygon"] == pytest.approx(r["triangles"] / r["polygons"], abs=0.006)
        assert r["edges_per_polygon"] == pytest.approx(r["triangles_per_polygon"] + 2, abs=1e-9)


# --- statistics at 1e4 points -----------------------------------------------------

#: Our larger runs: mean and per-seed sd over seeds 0-4 of uniform points
#: (`lepp.stats_table([100000, 1000000], 5, voronoi=None)`, max-area repair,
#: Triangle), measured once for this band and not from the numbers under test.
LARGE_RUNS = {
    #                        n = 1e5 mean, sd          n = 1e6 mean, sd
    "triangles_per_site": ((1.999678, 3.6e-05), (1.999961, 2.0e-06)),
    "regions_per_triangle": ((0.150105, 7.72e-04), (0.150996, 1.35e-04)),
    "tips_per_site": ((0.021498, 3.19e-04), (0.020248, 1.18e-04)),
    "sites_per_polygon": ((3.118589, 1.2609e-02), (3.110780, 2.661e-03)),
    "edges_per_polygon": ((8.236174, 2.5131e-02), (8.221438, 5.320e-03)),
    "convex_fraction": ((0.388518, 3.096e-03), (0.387578, 6.10e-04)),
}


def band(key: str, n: int = 10_000, seeds: int = 4) -> tuple[float, float]:
    """Tolerance band for the mean over `seeds` seeds at `n` points, from `LARGE_RUNS` only.

    - Finite-size bias: a ratio's excess over its large-`n` value decays like
      `n**-a` with `0 < a <= 1` (boundary layer: `a = 1/2`; hull-vertex counts
      such as `triangles_per_site = 2 - (h + 2)/n`: `a` about 1). Extrapolating the
      1e5-to-1e6 change `d` back to `n`: the bias at `n` relative to 1e6 is
      `d * ((1e6/n)**a - 1) / (10**a - 1)`, which grows with `a`; `a = 1` gives
      the far edge (`11 d` at 1e4), `a -> 0` the near edge (0, the 1e6 value).
    - Sampling noise: a ratio's per-seed sd scales like `n**-1/2`; the larger of
      `10 sd(1e6)` and `sqrt(10) sd(1e5)` estimates it at 1e4, divided by
      `sqrt(seeds)` for the mean; the band is widened by 5 of those on each side.
    """
    (m5, s5), (m6, s6) = LARGE_RUNS[key]
    far = m6 + (m5 - m6) * ((1e6 / n) - 1) / (10 - 1)
    sigma = max(s6 * math.sqrt(1e6 / n), s5 * math.sqrt(1e5 / n)) / math.sqrt(seeds)
    return min(m6, far) - 5 * sigma, max(m6, far) + 5 * sigma


def test_ratios_at_1e4_inside_band_from_larger_runs():
    seeds = [101, 102, 103, 104]  # not the seeds the band came from
    rows = lepp.studies.table_rows([lepp.Triangulation.from_points(lepp.studies.random_points(10_000, s)) for s in seeds])
    for key in LARGE_RUNS:
        mean = float(np.mean([r[key] for r in rows]))
        lo, hi = band(key, 10_000, len(seeds))
        assert lo <= mean <= hi, f"{key}: mean {mean:.5f} outside [{lo:.5f}, {hi:.5f}]"
    # exact identities hold seed by seed
    for r in rows:
        assert r["polygons"] >= r["regions"] and r["max_tips"] >= r["max_tips_interior"]
        assert r["edges_per_polygon"] == pytest.approx(r["triangles_per_polygon"] + 2)


def test_figure7_example_writes_a_png(tmp_path):
    """examples/figure7.py runs and writes a PNG (smoke test; the picture itself is checked by eye)."""
    import importlib.util
    import os

    pytest.importorskip("matplotlib")
    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "figure7.py")
    spec = importlib.util.spec_from_file_location("figure7", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "f7.png"
    info = mod.figure7(str(out), n=300, seed=1)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert info["voronoi_cells"] == 300 and info["polygons"] < 300


def test_lepp_stats_command(tmp_path, monkeypatch, capsys):
    """`lepp stats` through the command registry: table on stdout, files written, bad input -> status 2."""
    cli = pytest.importorskip("lepp.cli")
    monkeypatch.setenv("LEPP_NO_COMPILE_CACHE", "1")
    out = tmp_path / "t.csv"
    md = tmp_path / "t.md"
    rc = cli.main(["stats", "--sizes", "10,12", "--seeds", "2", "--voronoi", "none", "-q",
                   "--csv", str(out), "--markdown", str(md)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert printed.startswith("| n | seeds | Sites |") and "| 12 | 2 |" in printed
    assert [line.split(",")[0] for line in out.read_text().splitlines()] == ["n", "10", "12"]
    assert md.read_text() == printed[: len(md.read_text())]
    assert cli.main(["stats", "--sizes", "1e1,abc", "-q"]) == 2
    assert cli.main(["stats", "--sizes", "1e1", "--seeds", "0", "-q"]) == 2
    assert cli.main(["stats", "--csv", str(tmp_path / "missing" / "t.csv"), "-q"]) == 2
