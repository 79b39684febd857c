"""The host repair (paper, Section 3.3) against brute force: tips, candidate fans, max-area and middle splits.

Every quantity is recomputed independently in `tests/reference.py`: tips from
the frontier edges incident to each vertex, the candidate edges by sorting the
neighbours of the tip by clockwise angle from the barrier edge, `A1`/`A2` by
flood-filling the triangles on both sides of each candidate, and the whole
repair by cutting one edge at a time and recomputing everything.
Triangulations are padded to power-of-two buckets so kernels compile rarely.
"""

import functools

import jax.numpy as jnp
import numpy as np
import pytest

import lepp
import lepp.kernels
import reference as ref
import triangulations as tg
import lepp.polygons
from lepp.polygons import _repair, _separate, _tips  # internals: candidates, runs, pinches (_tips); subtree areas,
# tip fans, choose_split (_repair); tree members (_separate)
from repair_checks import check_tip_choices, region_state_of, tip_setup


@functools.lru_cache(maxsize=None)
def case(kind: str, n: int, seed: int = 0) -> lepp.Triangulation:
    """A small test triangulation (unpadded); flipped ones have many barrier-edge tips."""
    rng = np.random.default_rng(7000 + 31 * n + seed)
    if kind == "uniform":
        pts, tris = tg.delaunay(tg.uniform_points(rng, n))
    elif kind == "clustered":
        pts, tris = tg.delaunay(tg.clustered_points(rng, n, clusters=3, spread=0.05))
    elif kind == "flipped":
        pts, tris = tg.delaunay(tg.uniform_points(rng, n))
        tris = tg.random_flips(pts, tris, rng, len(tris) // 5)  # heavy flipping leaves few tips
    elif kind == "ear":
        pts = tg.star_polygon(rng, n, irregularity=0.7)
        tris = tg.ear_clipping(pts)
    else:
        raise ValueError(kind)
    return lepp.Triangulation.from_arrays(pts, tris)


CASES = [("uniform", 300, 0), ("uniform", 300, 1), ("clustered", 300, 0), ("flipped", 300, 0), ("flipped", 300, 1), ("ear", 80, 0)]


@functools.lru_cache(maxsize=None)
def region_state(kind, n, seed):
    return region_state_of(case(kind, n, seed))


def test_cases_have_tips():
    total = 0
    for c in CASES:
        tri, p, labels, region, parent, frontier, area = region_state(*c)
        total += len(lepp.polygons.find_tips(p.points, p.triangles, p.twins, frontier)[0])
    assert total > 40  # the brute-force comparisons below are not vacuous


# --- tips -----------------------------------------------------------------


@pytest.mark.parametrize("kind,n,seed", CASES)
def test_find_tips_matches_reference(kind, n, seed):
    tri, p, labels, region, parent, frontier, area = region_state(kind, n, seed)
    T = tri.num_triangles
    tips, barrier = lepp.polygons.find_tips(p.points, p.triangles, p.twins, frontier)
    expected = ref.tips_of_frontier(tri.triangles, ref.is_frontier_label(labels[: 3 * T]), tri.num_points)
    np.testing.assert_array_equal(tips, expected)
    # the barrier half-edge leaves the tip, is an interior frontier edge, and both sides are one region
    tris = np.asarray(tri.triangles)
    tw = ref.twins(tris)
    for v, h in zip(tips.tolist(), barrier.tolist()):
        assert tris[h // 3, h % 3] == v and frontier[h]
        assert tw[h] is not None and region[h // 3] == region[tw[h] // 3]


@pytest.mark.parametrize("kind,n,seed", CASES)
def test_repair_candidates_tips_at_and_pinch_candidates(kind, n, seed):
    """Barrier half-edges, run starts and pinch candidates against plain loops; tips among the barrier half-edges."""
    tri, p, labels, region, parent, frontier, area = region_state(kind, n, seed)
    T, V = tri.num_triangles, tri.num_points
    tris = np.asarray(tri.triangles)
    tw = ref.twins(tris)
    barrier, corner_code = _tips.repair_candidates(jnp.asarray(p.triangles), jnp.asarray(p.twins), jnp.asarray(frontier),
                                             jnp.asarray(region))
    code, many = _tips.vertex_runs(p.num_points, jnp.asarray(p.triangles), corner_code)
    barrier, code, many = np.asarray(barrier), np.asarray(code), np.asarray(many)
    runs = code >> 1  # code = 2 * runs + (on the boundary), per vertex
    expect = [h for h in range(3 * T) if frontier[h] and tw[h] is not None and region[h // 3] == region[tw[h] // 3]]
    np.testing.assert_array_equal(np.flatnonzero(barrier), expect)
    assert not barrier[3 * T:].any()
    starts = np.zeros(V, int)
    for h in range(3 * T):
        if tw[h] is None or region[tw[h] // 3] != region[h // 3]:
            starts[tris[h // 3, h % 3]] += 1
    np.testing.assert_array_equal(runs[:V], starts)
    on_boundary = np.zeros(V, bool)
    on_boundary[[tris[h // 3, h % 3] for h in range(3 * T) if tw[h] is None]] = True
    np.testing.assert_array_equal(code[:V] & 1, on_boundary)
    lots = (runs[:V] >= 4) | (on_boundary & (runs[:V] >= 3))
    run_start = np.array([tw[h] is None or region[tw[h] // 3] != region[h // 3] for h in range(3 * T)])
    np.testing.assert_array_equal(many[: 3 * T], lots[tris.reshape(-1)] & run_start)
    # tips among the barrier half-edges' origins
    ptw = np.asarray(p.twins)
    tips, bh = _tips.tips_at(np.flatnonzero(barrier), np.asarray(p.triangles), ptw, frontier)
    np.testing.assert_array_equal(tips, ref.tips_of_frontier(tris, frontier[: 3 * T], V))
    assert all(tris[h // 3, h % 3] == v and barrier[h] for v, h in zip(tips.tolist(), bh.tolist()))
    # every vertex where a region has two fans (two frontier out-half-edges in it) is a pinch candidate
    fans = {}
    for h in np.flatnonzero(frontier[: 3 * T]):
        fans.setdefault(int(tris[h // 3, h % 3]), []).append(int(region[h // 3]))
    twice = sorted(v for v, r in fans.items() if len(set(r)) < len(r))
    vertices, start, boundary, needed = _tips.pinch_candidates(code, many, np.flatnonzero(barrier), np.asarray(p.triangles),
                                                         region)
    assert set(twice) <= set(vertices.tolist())
    # expected: a region with two runs (two run starts), or an end of a barrier edge
    run_regions = {}
    for h in range(3 * T):
        if tw[h] is None or region[tw[h] // 3] != region[h // 3]:
            run_regions.setdefault(int(tris[h // 3, h % 3]), []).append(int(region[h // 3]))
    expect = np.zeros(V, bool)
    expect[[v for v, r in run_regions.items() if len(set(r)) < len(r)]] = True
    expect[tris.reshape(-1)[np.flatnonzero(barrier)]] = True
    expect[[tris[h // 3, (h % 3 + 1) % 3] for h in np.flatnonzero(barrier)]] = True
    np.testing.assert_array_equal(vertices, np.flatnonzero(expect))
    np.testing.assert_array_equal(np.asarray(p.triangles).reshape(-1)[start], vertices)
    np.testing.assert_array_equal(boundary, on_boundary[vertices])
    # separators a pinch needs: none where a region owns two runs, 4 where one region surrounds the vertex, else 2
    owns_two = np.zeros(V, bool)
    owns_two[[v for v, r in run_regions.items() if len(set(r)) < len(r)]] = True
    np.testing.assert_array_equal(needed, np.where(owns_two[vertices], 0, np.where(starts[vertices] == 0, 4, 2)))


# --- subtree areas and roots --------------------------------------------------


def random_forest(rng, n, roots):
    """A random forest on `n` nodes (random labels), `roots` of them roots."""
    perm = rng.permutation(n)
    par = np.arange(n)
    for k in range(roots, n):
        par[perm[k]] = perm[rng.integers(0, k)]
    return par


@pytest.mark.parametrize("n,roots", [(1, 1), (7, 1), (200, 1), (500, 13), (300, 300)])
def test_subtree_areas_match_dfs(n, roots):
    rng = np.random.default_rng(n + roots)
    par = random_forest(rng, n, roots)
    w = rng.random(n)
    np.testing.assert_allclose(_repair.subtree_areas(par, w), ref.subtree_sums(par, w), rtol=1e-12)
    nodes = rng.integers(0, n, size=min(n, 50))
    expect = [ref.first_marked(par, par == np.arange(n))[i] for i in nodes]
    np.testing.assert_array_equal(_repair.tree_roots(par, nodes), expect)


def test_subtree_areas_of_a_path():
    par = np.concatenate([[0], np.arange(999)])  # 0 <- 1 <- 2 <- ... <- 999 (deep tree)
    w = np.ones(1000)
    np.testing.assert_allclose(_repair.subtree_areas(par, w), 1000 - np.arange(1000))


@pytest.mark.parametrize("kind,n,seed", CASES[:4])
def test_subtree_areas_of_regions(kind, n, seed):
    tri, p, labels, region, parent, frontier, area = region_state(kind, n, seed)
    T = tri.num_triangles
    sub = _repair.subtree_areas(parent, area)
    np.testing.assert_allclose(sub, ref.subtree_sums(parent, area), rtol=1e-12, atol=1e-15)
    # the root's subtree is its whole region
    roots = np.flatnonzero(parent[:T] == np.arange(T))
    np.testing.assert_allclose(sub[roots], np.bincount(region[:T], weights=area[:T])[region[roots]], rtol=1e-12)


@pytest.mark.parametrize("kind,n,seed", CASES)
def test_subtree_areas_of_trees_are_those_of_the_forest(kind, n, seed):
    """Level-by-level subtree areas of some trees == subtree_areas on the parent forest, to the last bit."""
    tri, p, labels, region, parent, frontier, area = region_state(kind, n, seed)
    T = p.num_triangles
    pts, tris, twins = np.asarray(p.points), np.asarray(p.triangles), np.asarray(p.twins).astype(np.int64)
    longest = np.asarray(lepp.kernels.longest_edges(jnp.asarray(pts), jnp.asarray(tris)))
    links = np.asarray(lepp.polygons.tree_links(jnp.asarray(tris), jnp.asarray(p.twins), jnp.asarray(longest),
                                                jnp.asarray(frontier)))
    roots = np.flatnonzero((parent == np.arange(T)) & np.asarray(p.valid))
    roots = np.random.default_rng(seed).permutation(roots)[: max(1, roots.size // 2)]
    sub = _repair.subtree_areas_of_trees(links, pts, tris, twins, longest, frontier, roots)
    inside = np.isin(_repair.tree_roots(parent, np.arange(T)), roots)
    expect = _repair.subtree_areas(parent, _repair.triangle_areas_of(pts, tris, np.arange(T)))
    np.testing.assert_array_equal(sub[inside], expect[inside])
    assert (sub[~inside] == 0).all()
    np.testing.assert_allclose(sub[inside], ref.subtree_sums(parent, area)[inside], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("kind,n,seed", CASES[:4])
def test_tree_members_are_the_trees_of_the_forest(kind, n, seed):
    """The triangles found down from a root (`separate`'s polygon) are those whose root it is, after cuts too."""
    tri, p, labels, region, parent, frontier, area = region_state(kind, n, seed)
    T = p.num_triangles
    twins = np.asarray(p.twins).astype(np.int64)
    parent = np.array(parent[:T], dtype=np.int64)
    rng = np.random.default_rng(seed)
    cut = rng.choice(T, size=T // 10, replace=False)
    parent[cut] = cut  # cut links: their children become roots
    root_of = np.array(ref.first_marked(parent, parent == np.arange(T)))
    for r in rng.permutation(np.flatnonzero(parent == np.arange(T)))[:40]:
        np.testing.assert_array_equal(_separate.tree_members(parent, twins, int(r)), np.flatnonzero(root_of == r))


# --- candidates and the split choice ------------------------------------------


@pytest.mark.parametrize("kind,n,seed", CASES)
def test_tip_fans_are_the_internal_edges_clockwise(kind, n, seed):
    state = region_state(kind, n, seed)
    tri, tips, fans, sub, root, b, fr_real = tip_setup(state)
    parent = state[4]
    tris = np.asarray(tri.triangles)
    tw = ref.twins(tris)
    for i, v in enumerate(tips.tolist()):
        _, cands = ref.clockwise_candidates(tri.points, tris, fr_real, v)
        m = int(fans.count[i])
        he = fans.half_edges[i, :m]
        assert m == len(cands) and (fans.half_edges[i, m:] == -1).all()
        assert (tris[he // 3, he % 3] == v).all()
        np.testing.assert_array_equal(tris[he // 3, (he % 3 + 1) % 3], cands)
        # child: the triangle on the far side of the tree link that the candidate edge is
        for h, c in zip(he.tolist(), fans.child[i, :m].tolist()):
            t1, t2 = h // 3, tw[h] // 3
            assert c in (t1, t2) and parent[c] == (t2 if c == t1 else t1)


@pytest.mark.parametrize("criterion", ["max-area", "middle"])
@pytest.mark.parametrize("kind,n,seed", CASES)
def test_choice_at_every_tip_matches_brute_force(kind, n, seed, criterion):
    check_tip_choices(region_state(kind, n, seed), criterion)


def test_max_area_stops_at_the_first_increase():
    """`choose_split` on hand-made candidate areas: the paper's Figure 6 rule, ties and the last candidate."""
    fans = _repair.TipFans(np.arange(5)[None].repeat(4, 0), np.arange(5)[None].repeat(4, 0), np.full(4, 5))
    A, b = 12.0, np.array([1, 1, 1, 1])  # A_opt = 6
    cases = {
        0: [1.0, 2.0, 3.0, 7.0, 9.0],  # dA = 5, 4, 3, 1, 3: stop at index 3
        1: [1.0, 1.0, 1.0, 1.0, 1.0],  # constant: the first
        2: [0.5, 1.0, 2.0, 3.0, 5.0],  # always decreasing: the last
        3: [6.0, 1.0, 1.0, 1.0, 1.0],  # dA = 0 first: the first
    }
    rows = np.arange(4)
    sub = np.zeros(20)
    for r, s in cases.items():
        fans.child[r] = np.arange(5) + 5 * r
        sub[5 * r : 5 * r + 5] = s
    np.testing.assert_array_equal(_repair.choose_split(fans, rows, sub, np.full(4, A), b, "max-area"), [3, 0, 4, 0])
    # min(A1, A2): a subtree larger than half counts by its complement (11 -> 1, dA 5)
    sub[0:5] = [11.0, 2.0, 3.0, 9.5, 9.0]  # dA = 5, 4, 3, 3.5, 3: stop at index 2
    np.testing.assert_array_equal(_repair.choose_split(fans, rows[:1], sub, np.full(1, A), b[:1], "max-area"), [2])


# --- the whole repair against a one-cut-at-a-time simulation --------------------


@pytest.mark.parametrize("criterion", ["max-area", "middle"])
@pytest.mark.parametrize("kind,n,seed", CASES)
def test_repair_matches_simulation(kind, n, seed, criterion):
    tri, p, labels, region, *_ = region_state(kind, n, seed)
    T = tri.num_triangles
    m = lepp.mesh(p, repair=criterion)
    fr_regions = ref.is_frontier_label(labels[: 3 * T])
    fr = ref.repair_reference(tri.points, tri.triangles, fr_regions, criterion)
    expected = ref.frontier_components(tri.triangles, fr)
    got = ref.canonical(m.polygon_of_triangle[:T])
    if not ref.has_pinch(tri.triangles, fr):
        np.testing.assert_array_equal(got, expected)
        np.testing.assert_array_equal(m.frontier[: 3 * T], fr)
    else:  # pinch splitting may cut more: the mesh refines the simulation
        assert np.unique(got * (T + 1) + expected).size == got.max() + 1


@pytest.mark.parametrize("kind,n,seed", CASES[:2])
def test_repair_none_cuts_nothing(kind, n, seed):
    tri, p, labels, region, parent, frontier, area = region_state(kind, n, seed)
    rr = lepp.polygons.repair_barriers(np.asarray(p.points), np.asarray(p.triangles), np.asarray(p.twins).astype(np.int64),
                                       frontier, np.asarray(p.valid), parent, region, "none")
    assert rr.cut_half_edges.size == 0
    np.testing.assert_array_equal(rr.parent, parent)
    T = tri.num_triangles
    np.testing.assert_array_equal(rr.tips, ref.tips_of_frontier(tri.triangles, frontier[: 3 * T], tri.num_points))


def test_repair_barriers_rejects_unknown_criterion():
    tri, p, labels, region, parent, frontier, area = region_state(*CASES[0])
    with pytest.raises(ValueError, match="criterion"):
        lepp.polygons.repair_barriers(np.asarray(p.points), np.asarray(p.triangles), np.asarray(p.twins),
                                      frontier, np.asarray(p.valid), parent, region, "largest")


# --- a polygon touching itself at a vertex without a barrier edge (a pinch) ---------


@functools.lru_cache(maxsize=None)
def pinch_case() -> lepp.Triangulation:
    """2000 clustered points whose barrier repair leaves a pinch (found by search; checked below)."""
    rng = np.random.default_rng(8)
    pts, tris = tg.delaunay(tg.clustered_points(rng, 2000))
    return lepp.Triangulation.from_arrays(pts, tris)


def test_pinch_left_by_the_barrier_repair_is_split():
    tri = pinch_case()
    T = tri.num_triangles
    m = lepp.mesh(tg.padded(tri), repair="max-area")
    fr = ref.repair_reference(tri.points, tri.triangles, ref.is_frontier_label(m.labels[: 3 * T]), "max-area")
    assert ref.has_pinch(tri.triangles, fr), "precondition: the tip repair alone leaves a pinch"
    assert ref.tips_of_frontier(tri.triangles, fr, tri.num_points).size == 0
    bad = ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=True)
    assert not bad, "\n".join(bad[:5])
    # the mesh refines the tip repair by exactly the extra cuts it made
    got = ref.canonical(m.polygon_of_triangle[:T])
    sim = ref.frontier_components(tri.triangles, fr)
    assert np.unique(got * (T + 1) + sim).size == got.max() + 1
    assert got.max() > sim.max()
    assert (m.frontier[: 3 * T] | ~fr).all()
