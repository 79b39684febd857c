"""`repair="polylla"` against the C++ reference's own outputs, and as a polygon mesh on random inputs.

The reference files (tests/data/polylla-reference/, README there) are read
here with plain text parsing, not lepp's readers: Triangle's `.node/.ele`,
the reference's OFF (its polygons in emission order) and its statistics JSON.
Which reference polygons are not simple is decided here too, from a repeated
vertex in the cyclic sequence.
"""

import json
from pathlib import Path

import numpy as np
import pytest

import lepp
import lepp.polygons
import reference as ref
import triangulations as tg
from lepp.cli import main
from lepp.polygons import _polylla  # internals: reference_longest (the reference's tie rule has no public name)

DATA = Path(__file__).resolve().parent.parent / "data" / "polylla-reference"
CASES = ["uniform1000_seed0", "uniform3000_seed7"]


def reference_polygons(case: str) -> list[list[int]]:
    lines = [ln.split() for ln in (DATA / f"{case}.polylla.off").read_text().splitlines() if ln.strip()]
    assert lines[0] == ["OFF"]
    nv, npoly = int(lines[1][0]), int(lines[1][1])
    faces = [[int(x) for x in ln] for ln in lines[2 + nv : 2 + nv + npoly]]
    assert all(f[0] == len(f) - 1 for f in faces)
    return [f[1:] for f in faces]


def reference_stats(case: str) -> dict:
    return json.loads((DATA / f"{case}.polylla.json").read_text())


def triangle_files(case: str):
    """Points `(V, 2)` and triangles `(T, 3)` of Triangle's files, parsed by hand (0-based)."""
    node = np.loadtxt(DATA / f"{case}.tri.node", skiprows=1)
    ele = np.loadtxt(DATA / f"{case}.tri.ele", skiprows=1, dtype=np.int64)
    return node[:, 1:3], ele[:, 1:4]


def is_simple(cycle) -> bool:
    return len(set(cycle)) == len(cycle)


def cyclic_key(cycle) -> tuple:
    """The rotation of a cyclic sequence that starts at its smallest vertex (orientation kept)."""
    i = int(np.argmin(cycle))
    return tuple(cycle[i:] + cycle[:i])


def polygons_of(m) -> list[list[int]]:
    return [m.polygon(i).tolist() for i in range(m.num_polygons)]


@pytest.fixture(scope="module", params=CASES)
def case(request):
    name = request.param
    tri = lepp.Triangulation.from_triangle_files(DATA / f"{name}.tri.node")
    return name, tri, lepp.mesh(tri, repair="polylla")


def test_triangle_order_and_vertex_order_are_kept(case):
    name, tri, _ = case
    pts, tris = triangle_files(name)
    np.testing.assert_array_equal(np.asarray(tri.triangles), tris)
    np.testing.assert_array_equal(np.asarray(tri.points), pts)


def test_polygons_equal_the_reference_in_emission_order_except_the_fixes(case):
    name, tri, m = case
    ref_polys = reference_polygons(name)
    fixes = m.polylla_fixes
    fixed = set(fixes.polygons.tolist())
    mine = polygons_of(m)
    # the fixes are exactly the reference's non-simple polygons ...
    bad_ref = [p for p in ref_polys if not is_simple(p)]
    assert fixes.count == len(bad_ref)
    # ... each a missed tip at the end of its walk's first half-edge: a, tip, a, ...
    assert sorted(p[1] for p in bad_ref if p[0] == p[2]) == fixes.tips.tolist()
    # everything else: the same polygons, same order, same first vertex
    assert [p for i, p in enumerate(mine) if i not in fixed] == [p for p in ref_polys if is_simple(p)]
    # as sets of cyclic sequences too (start-independent)
    assert {cyclic_key(p) for i, p in enumerate(mine) if i not in fixed} == {cyclic_key(p) for p in ref_polys
                                                                            if is_simple(p)}
    # the fixes replace each non-simple polygon in its place, by simple pieces made of its edges plus one cut
    ids = fixes.polygons.tolist()
    assert all(is_simple(mine[i]) for i in ids)
    if bad_ref:
        first = next(i for i, p in enumerate(ref_polys) if not is_simple(p))
        assert ids[0] == first
        assert len(ids) == fixes.count + 1 and ids == list(range(first, first + len(ids)))  # one cut: two pieces
        edges = lambda p: {(a, b) for a, b in zip(p, p[1:] + p[:1])}  # noqa: E731
        got = set().union(*(edges(mine[i]) for i in ids))
        old = edges(bad_ref[0])
        extra = got - old
        assert old <= got and len(extra) == 2 and {(b, a) for a, b in extra} == extra


def test_counts_equal_the_reference_statistics(case):
    name, tri, m = case
    js = reference_stats(name)
    fixes = m.polylla_fixes
    assert fixes.reference == {k: js[k] for k in ("n_polygons", "n_barrier_edge_tips", "n_polygons_to_repair",
                                                  "n_polygons_added_after_repair")}
    # lepp's own counts: the fixes' extra pieces and the tips the reference misses
    assert m.num_polygons == js["n_polygons"] + fixes.polygons.size - fixes.count
    assert m.num_tips == js["n_barrier_edge_tips"] + fixes.tips.size
    assert m.triangulation.num_triangles == js["n_faces"] and m.points.shape[0] == js["n_vertices"]
    # the reference's frontier edges: region borders plus two half-edges per tip it cuts
    boundary = int((np.asarray(tri.twins) == 3 * tri.num_triangles).sum())  # the reference adds their outer twins
    region_frontier = (int(ref.is_frontier_label(m.labels).sum()) + boundary) // 2
    assert region_frontier == js["n_frontier_edges"] - js["n_barrier_edge_tips"]
    # regions: one polygon per region the reference does not repair, the pieces of those it does
    assert m.num_regions == js["n_polygons"] - js["n_polygons_added_after_repair"] + js["n_polygons_to_repair"]


def test_reference_mesh_is_a_valid_polygon_mesh():
    name = CASES[0]
    pts, tris = triangle_files(name)
    m = lepp.mesh(lepp.Triangulation.from_triangle_files(DATA / f"{name}.tri.node"), repair="polylla")
    bad = ref.polygon_mesh_violations(m, pts, tris, repaired=True)
    assert not bad, "\n".join(bad[:5])


def test_cli_writes_the_reference_off(tmp_path, capsys):
    name = CASES[0]
    for ext in ("node", "ele"):
        (tmp_path / f"in.{ext}").write_bytes((DATA / f"{name}.tri.{ext}").read_bytes())
    out, stats = tmp_path / "out.off", tmp_path / "stats.json"
    assert main(["mesh", str(tmp_path / "in.node"), "-o", str(out), "--repair", "polylla", "--stats", str(stats)]) == 0
    capsys.readouterr()
    lines = [ln.split() for ln in out.read_text().splitlines()]
    nv, npoly = int(lines[1][0]), int(lines[1][1])
    mine = [[int(x) for x in ln[1:]] for ln in lines[2 + nv : 2 + nv + npoly]]
    st = json.loads(stats.read_text())
    fixed = set(st["polylla_fixes"]["polygons"])
    ref_polys = reference_polygons(name)
    assert [p for i, p in enumerate(mine) if i not in fixed] == [p for p in ref_polys if is_simple(p)]
    js = reference_stats(name)
    assert st["repair"] == "polylla" and st["polylla_fixes"]["count"] == 1 and st["polylla_fixes"]["tips"] == [157]
    assert st["polylla_reference"]["n_polygons"] == js["n_polygons"]
    assert st["polylla_reference"]["n_barrier_edge_tips"] == js["n_barrier_edge_tips"]
    pts = np.array([[float(x) for x in ln[:2]] for ln in lines[2 : 2 + nv]])
    np.testing.assert_array_equal(pts, triangle_files(name)[0])


def test_tie_rule_is_the_first_of_j_in_the_triangles_vertex_order():
    # edges {1, 2} and {2, 0} are equally long (squared 4.25), edge {0, 1} is 1; one triangle, three vertex orders
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 2.0]])
    tris = np.array([[0, 1, 2], [1, 2, 0], [2, 0, 1]])
    # the reference: the first of j = 0, 1, 2 among the tied ({1, 2}, {2, 0}, then {2, 0} as j = 0)
    np.testing.assert_array_equal(_polylla.reference_longest(pts, tris), [1, 0, 0])
    # lepp's own rule breaks the tie by vertex ids: edge {1, 2} whatever the order
    np.testing.assert_array_equal(ref.exact_longest(pts, tris), [1, 0, 2])


def _random_triangulation(kind: str, seed: int) -> lepp.Triangulation:
    rng = np.random.default_rng(seed)
    if kind == "uniform":
        pts, tris = tg.delaunay(tg.uniform_points(rng, 400))
    elif kind == "clustered":
        pts, tris = tg.delaunay(tg.clustered_points(rng, 500))
    else:  # non-Delaunay: many tips
        pts, tris = tg.delaunay(tg.uniform_points(rng, 400))
        tris = tg.random_flips(pts, tris, rng, len(tris) // 5)
    return lepp.Triangulation.from_arrays(pts, tris)


# (kind, seed): the flipped 2 and uniform 10 cases have a missed tip, clustered 5 a barrier edge without tips
@pytest.mark.parametrize("kind,seed", [("uniform", 10), ("uniform", 1), ("clustered", 5), ("flipped", 2),
                                       ("flipped", 7)])
def test_random_inputs_give_simple_polygons_that_partition_the_triangles(kind, seed):
    tri = _random_triangulation(kind, seed)
    m = lepp.mesh(tri, repair="polylla")
    bad = ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=True)
    assert not bad, "\n".join(bad[:5])
    assert all(is_simple(p) for p in polygons_of(m))
    fixes = m.polylla_fixes
    assert fixes.polygons.size >= 2 * fixes.count and fixes.tips.size <= fixes.count
    assert np.isin(fixes.tips, m.tips).all()
    # padding changes nothing
    m2 = lepp.mesh(tri, repair="polylla", pad=False)
    for f in ("offsets", "vertices", "half_edges", "polygon_of_triangle", "frontier", "tips", "tips_per_polygon"):
        np.testing.assert_array_equal(getattr(m, f), getattr(m2, f))


def test_fix_without_a_missed_tip_is_a_separation():
    """Clustered 500 points, seed 5: the reference leaves a barrier edge with no tip (found by search)."""
    tri = _random_triangulation("clustered", 5)
    m = lepp.mesh(tri, repair="polylla")
    f = m.polylla_fixes
    assert f.count == 1 and f.tips.size == 0 and f.polygons.size == 2
    # the fixed pieces are two polygons of one region, glued along one cut edge
    region = m.polygon_data()["region"]
    assert region[f.polygons[0]] == region[f.polygons[1]]


def test_constrained_edges_are_borders():
    tri = _random_triangulation("uniform", 1)
    rng = np.random.default_rng(2)
    tri = tri.with_constraints(tg.random_edge_paths(np.asarray(tri.triangles), rng, 3, 6))
    m = lepp.mesh(tri, repair="polylla")
    bad = ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=True)
    assert not bad, "\n".join(bad[:5])
    con = np.asarray(tri.constrained)
    assert m.frontier[con].all()


def test_other_modes_have_no_fixes_and_repair_barriers_refuses_polylla():
    tri = _random_triangulation("uniform", 1)
    assert lepp.mesh(tri, repair="middle").polylla_fixes is None
    assert "polylla" in lepp.polygons.REPAIR_NAMES
    with pytest.raises(ValueError, match="polylla"):
        lepp.polygons.repair_barriers(np.asarray(tri.points), np.asarray(tri.triangles), np.asarray(tri.twins),
                                      np.zeros(3 * tri.num_triangles, bool), np.asarray(tri.valid),
                                      np.arange(tri.num_triangles), np.arange(tri.num_triangles), "polylla")
