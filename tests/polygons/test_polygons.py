"""`lepp.mesh` end to end: the polygons checked with independent geometry (tests/reference.py).

On uniform, clustered, grid, integer, hexagonal-lattice, non-Delaunay (random
flips), random-polygon and constrained triangulations, small and medium, all
padded to power-of-two buckets (`triangulations.padded`) so the pipeline
compiles once per bucket: `reference.polygon_mesh_violations` checks every
polygon for simplicity (O(k^2) segment tests), orientation (shoelace), cover
without overlap or gap (areas, and every triangle centroid inside exactly its
own polygon by a ray-crossing test), edges and vertices of the triangulation,
k - 2 triangles per k-gon and no tip left. Then: `repair="none"` gives exactly
the regions and their walks; walks equal a geometric (angle-sorted) walk; the
structured-grid oracle; a barrier-edge tip at the very start of a walk.
"""

import contextlib
import dataclasses
import functools
import zlib

import numpy as np
import pytest

import lepp
import lepp.kernels
import lepp.polygons
import reference as ref
import triangulations as tg

REPAIRS = ["max-area", "middle", "none"]


@functools.lru_cache(maxsize=None)
def case(kind: str, n: int) -> lepp.Triangulation:
    """A named test triangulation with about `n` points (unpadded)."""
    rng = np.random.default_rng(zlib.crc32(f"{kind}-{n}".encode()))
    if kind in ("uniform", "uniform-f32"):
        pts, tris = tg.delaunay(tg.uniform_points(rng, n))
        if kind == "uniform-f32":  # float32 points stay float32 through the pipeline
            return lepp.Triangulation.from_arrays(pts.astype(np.float32), tris)
    elif kind == "clustered":
        pts, tris = tg.delaunay(tg.clustered_points(rng, n, clusters=5, spread=0.02))
    elif kind == "grid-jitter":
        pts, tris = tg.delaunay(tg.jittered_grid_points(rng, n, jitter=0.1))
    elif kind == "grid-exact":  # every square cocircular: Triangle picks the diagonals
        pts, tris = tg.delaunay(tg.jittered_grid_points(rng, n, jitter=0.0))
    elif kind == "integer":
        pts, tris = tg.delaunay(tg.integer_points(rng, n, size=14))
    elif kind == "hex":
        pts, tris = tg.hex_lattice(int(np.sqrt(n)))
    elif kind == "hex-near":
        pts, tris = tg.hex_lattice(int(np.sqrt(n)), exact_ties=False)
    elif kind == "flipped":
        pts, tris = tg.delaunay(tg.uniform_points(rng, n))
        tris = tg.random_flips(pts, tris, rng, 2 * len(tris))
    elif kind == "flipped-light":
        pts, tris = tg.delaunay(tg.uniform_points(rng, n))
        tris = tg.random_flips(pts, tris, rng, len(tris) // 5)
    elif kind in ("ear", "cdt", "ear-flipped"):
        pts = tg.star_polygon(rng, n, irregularity=0.8)
        tris = tg.polygon_cdt(pts) if kind == "cdt" else tg.ear_clipping(pts)
        if kind == "ear-flipped":
            tris = tg.random_flips(pts, tris, rng, 2 * len(tris))
    elif kind == "constrained":
        pts, tris = tg.delaunay(tg.uniform_points(rng, n))
        segs = tg.random_edge_paths(tris, rng, num_paths=6, length=8)
        return lepp.Triangulation.from_arrays(pts, tris).with_constraints(segs)
    else:
        raise ValueError(kind)
    return lepp.Triangulation.from_arrays(pts, tris)


SMALL = [("uniform", 40), ("uniform", 400), ("clustered", 400), ("grid-jitter", 400), ("grid-exact", 400),
         ("integer", 150), ("hex", 225), ("hex-near", 225), ("flipped", 400), ("flipped-light", 400),
         ("ear", 100), ("cdt", 100), ("ear-flipped", 100), ("constrained", 400), ("uniform-f32", 400)]
MEDIUM = [("uniform", 3000), ("clustered", 3000), ("flipped-light", 2000)]


@functools.lru_cache(maxsize=None)
def polygons(kind: str, n: int, repair: str) -> lepp.PolygonMesh:
    return lepp.mesh(tg.padded(case(kind, n)), repair=repair)


@pytest.mark.parametrize("repair", REPAIRS)
@pytest.mark.parametrize("kind,n", SMALL + MEDIUM)
def test_mesh_invariants(kind, n, repair):
    tri = case(kind, n)
    m = polygons(kind, n, repair)
    bad = ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=repair != "none")
    assert not bad, "\n".join(bad[:10])
    assert m.repair == repair and m.vertices.dtype == np.int32 and m.offsets.dtype == np.int64
    assert m.polygon_of_triangle.dtype == np.int32 and m.tips.dtype == np.int32
    assert m.points.dtype == tri.points.dtype
    # areas() and sizes agree with the plain shoelace and the CSR lengths
    shoe = [ref.shoelace(tri.points[m.polygon(i)]) for i in range(len(m))]
    np.testing.assert_allclose(m.areas(), shoe, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(m.sizes, [len(q) for q in m])


def test_cases_cover_what_they_should():
    """The cases hold tips (and the repaired meshes really differ from the regions)."""
    tips = {c: polygons(*c, "none").num_tips for c in SMALL + MEDIUM}
    assert sum(tips.values()) > 100, tips
    assert all(polygons(*c, "max-area").num_polygons > polygons(*c, "none").num_polygons for c in MEDIUM)
    assert polygons("constrained", 400, "none").triangulation.constrained.any()


@pytest.mark.parametrize("kind,n", SMALL)
def test_none_gives_the_regions_and_their_walks(kind, n):
    tri = case(kind, n)
    T = tri.num_triangles
    m = polygons(kind, n, "none")
    pot = m.polygon_of_triangle[:T]
    np.testing.assert_array_equal(ref.canonical(pot), ref.canonical(m.region_of_triangle[:T]))
    assert m.num_polygons == m.num_regions
    if kind != "constrained":  # the reference labels know no constraints
        np.testing.assert_array_equal(m.labels[: 3 * T], ref.labels(tri.points, tri.triangles))
        by_root, _ = ref.regions_by_root(tri.points, tri.triangles)
        np.testing.assert_array_equal(m.region_of_triangle[:T], by_root)
    np.testing.assert_array_equal(m.frontier[: 3 * T], ref.is_frontier_label(m.labels[: 3 * T]))
    # the walk of a region of k triangles has k + 2 half-edges (a barrier edge counts twice)
    np.testing.assert_array_equal(m.sizes, np.bincount(pot, minlength=m.num_polygons) + 2)
    check_walks(m, tri, pot)


def check_walks(m, tri, pot):
    """Each polygon's half-edges are the one geometric boundary cycle of its triangles, in order."""
    T = tri.num_triangles
    walks = ref.angular_walks(tri.points, tri.triangles, m.frontier[: 3 * T], pot)
    assert sorted(walks) == list(range(m.num_polygons))
    for p in range(m.num_polygons):
        assert len(walks[p]) == 1, f"polygon {p} has {len(walks[p])} boundary cycles"
        (cyc,) = walks[p]
        hs = m.half_edges[m.offsets[p] : m.offsets[p + 1]].tolist()
        k = hs.index(cyc[0]) if cyc[0] in hs else -1
        assert k >= 0 and hs[k:] + hs[:k] == cyc, f"polygon {p}: walk {hs} is not the cycle {cyc}"


@pytest.mark.parametrize("repair", ["max-area", "middle"])
@pytest.mark.parametrize("kind,n", [("uniform", 400), ("clustered", 400), ("flipped-light", 400), ("hex", 225), ("constrained", 400)])
def test_repaired_walks_and_cuts(kind, n, repair):
    tri = case(kind, n)
    T = tri.num_triangles
    m = polygons(kind, n, repair)
    pot = m.polygon_of_triangle[:T]
    check_walks(m, tri, pot)
    # the repair only turns interior non-frontier edges into frontier edges, each splitting one polygon in two
    before = ref.is_frontier_label(m.labels[: 3 * T])
    after = m.frontier[: 3 * T]
    assert (after[before]).all(), "the repair removed a frontier edge"
    new = np.flatnonzero(after & ~before)
    tw = ref.twins(tri.triangles)
    assert all(tw[h] is not None for h in new)
    assert m.num_polygons == m.num_regions + new.size // 2
    np.testing.assert_array_equal(m.tips, polygons(kind, n, "none").tips)
    if tri.constrained.any():
        assert after[np.asarray(tri.constrained)[: 3 * T]].all(), "a constrained edge is inside a polygon"


# --- exact oracles -------------------------------------------------------------


@pytest.mark.parametrize("repair", REPAIRS)
@pytest.mark.parametrize("diagonals", ["same", "alternate", "random"])
@pytest.mark.parametrize("n", [4, 11])
def test_structured_grid_every_square_is_a_quadrilateral(n, diagonals, repair):
    pts, tris = tg.structured_grid(n, diagonals, rng=np.random.default_rng(n))
    tri = lepp.Triangulation.from_arrays(pts, tris)
    m = lepp.mesh(tg.padded(tri), repair=repair)
    T = tri.num_triangles
    squares = (n - 1) ** 2
    assert m.num_polygons == m.num_regions == squares
    assert m.num_tips == 0 and m.tips.size == 0
    np.testing.assert_array_equal(m.sizes, 4)
    pot = m.polygon_of_triangle[:T]
    np.testing.assert_array_equal(pot[0::2], pot[1::2])  # square s holds triangles 2s, 2s + 1
    assert np.unique(pot[0::2]).size == squares
    for s in range(squares):
        i, j = divmod(s, n - 1)
        corners = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1}
        assert set(m.polygon(pot[2 * s]).tolist()) == corners
    np.testing.assert_allclose(m.areas(), 1.0, rtol=1e-15)
    assert not ref.polygon_mesh_violations(m, pts, tri.triangles, repaired=True)


# --- a barrier-edge tip where a walk starts ----------------------------------------


def renumber_to_start(tri: lepp.Triangulation, h: int) -> lepp.Triangulation:
    """The same triangulation with half-edge `h` renumbered to half-edge 0 (where a walk that scans half-edges in id order starts)."""
    tris = np.asarray(tri.triangles)
    t, j = divmod(int(h), 3)
    order = np.concatenate([[t], np.delete(np.arange(tris.shape[0]), t)])
    new = tris[order].copy()
    new[0] = np.roll(tris[t], -j)
    return lepp.Triangulation.from_arrays(tri.points, new)


@pytest.mark.parametrize("kind,n", [("uniform", 400), ("clustered", 400)])
def test_tip_at_the_start_of_a_walk_is_found_and_repaired(kind, n):
    tri = case(kind, n)
    T = tri.num_triangles
    region_fr = ref.is_frontier_label(ref.labels(tri.points, tri.triangles))
    tips = ref.tips_of_frontier(tri.triangles, region_fr, tri.num_points)
    assert tips.size >= 3
    d = ref.directed_half_edges(tri.triangles)
    for v in tips[:6].tolist():
        u, _ = ref.clockwise_candidates(tri.points, tri.triangles, region_fr, v)
        moved = renumber_to_start(tri, d[(v, u)])
        none = lepp.mesh(tg.padded(moved), repair="none")
        p = none.polygon_of_triangle[0]
        # precondition: the region's walk holds the barrier half-edge 0, leaving the tip
        hs = none.half_edges[none.offsets[p] : none.offsets[p + 1]]
        assert (hs == 0).sum() == 1 and none.polygon(p)[np.flatnonzero(hs == 0)[0]] == v
        assert v in none.tips.tolist()
        np.testing.assert_array_equal(np.sort(none.tips), tips)
        for repair in ("max-area", "middle"):
            m = lepp.mesh(tg.padded(moved), repair=repair)
            bad = ref.polygon_mesh_violations(m, moved.points, moved.triangles, repaired=True)
            assert not bad, f"tip {v}: " + "\n".join(bad[:5])
            assert m.tips_per_polygon.sum() == tips.size


# --- the checker itself can fail ----------------------------------------------------


def test_checker_detects_broken_meshes():
    import dataclasses

    tri = case("uniform", 400)
    none = polygons("uniform", 400, "none")
    assert none.num_tips > 0
    assert any("not simple" in b for b in ref.polygon_mesh_violations(none, tri.points, tri.triangles, repaired=True))
    m = polygons("uniform", 400, "max-area")
    pts, tris = tri.points, tri.triangles
    assert not ref.polygon_mesh_violations(m, pts, tris, repaired=True)
    # a polygon reversed (clockwise)
    v = m.vertices.copy()
    a, b = m.offsets[3], m.offsets[4]
    v[a:b] = v[a:b][::-1]
    assert ref.polygon_mesh_violations(dataclasses.replace(m, vertices=v), pts, tris, repaired=True)
    # two triangles of different polygons swapped
    pot = m.polygon_of_triangle.copy()
    t1 = 0
    t2 = int(np.flatnonzero(pot[: tri.num_triangles] != pot[0])[0])
    pot[[t1, t2]] = pot[[t2, t1]]
    assert ref.polygon_mesh_violations(dataclasses.replace(m, polygon_of_triangle=pot), pts, tris, repaired=True)
    # one polygon dropped
    off = np.concatenate([m.offsets[:1], m.offsets[2:] - (m.offsets[1] - m.offsets[0])])
    cut = dataclasses.replace(m, offsets=off, vertices=m.vertices[m.offsets[1]:], half_edges=m.half_edges[m.offsets[1]:])
    assert ref.polygon_mesh_violations(cut, pts, tris, repaired=True)
    # a tip left unrepaired: frontier of the regions instead
    left = dataclasses.replace(m, frontier=none.frontier)
    assert ref.polygon_mesh_violations(left, pts, tris, repaired=True)
    # the geometry helpers themselves
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert ref.shoelace(sq) == 1.0 and ref.shoelace(sq[::-1]) == -1.0
    assert ref.polygon_defects([0, 1, 2, 3], sq) == []
    assert ref.polygon_defects([0, 2, 1, 3], sq)  # bow tie
    assert ref.polygon_defects([0, 1, 2, 1], sq)  # spike a -> b -> a
    np.testing.assert_array_equal(ref.points_in_polygon([[0.5, 0.5], [1.5, 0.5], [0.2, 0.9]], sq), [True, False, True])
    assert ref.segments_intersect([0, 0], [1, 1], [0, 1], [1, 0]) and not ref.segments_intersect([0, 0], [1, 0], [0, 1], [1, 1])
    assert ref.segments_intersect([0, 0], [2, 0], [1, 0], [3, 0])  # collinear overlap
    assert ref.segments_intersect([0, 0], [1, 0], [1, 0], [1, 1])  # touching at an end


# --- the entry point -----------------------------------------------------------


def test_permuted_triangles_give_the_same_polygons():
    """Polygons do not depend on triangle order or vertex rotation (tips are taken by vertex id)."""
    tri = case("clustered", 400)
    rng = np.random.default_rng(5)
    perm_tris, _ = tg.permute(tri.triangles, rng)
    other = lepp.Triangulation.from_arrays(tri.points, perm_tris)

    def cycles(m):
        out = set()
        for q in m:
            k = int(np.argmin(q))
            out.add(tuple(np.roll(q, -k).tolist()))
        return out

    for repair in REPAIRS:
        a = polygons("clustered", 400, repair)
        b = lepp.mesh(tg.padded(other), repair=repair)
        assert cycles(a) == cycles(b), repair
        np.testing.assert_array_equal(np.sort(a.tips), np.sort(b.tips))


def test_mesh_from_points_and_padding():
    tri = case("uniform", 40)
    m = lepp.mesh(tri.points)  # Delaunay by Triangle, unpadded
    assert not ref.polygon_mesh_violations(m, m.triangulation.points, m.triangulation.triangles, repaired=True)
    np.testing.assert_array_equal(m.points, tri.points)
    u = lepp.mesh(tri)  # unpadded = padded on the real triangles
    p = polygons("uniform", 40, "max-area")
    np.testing.assert_array_equal(u.offsets, p.offsets)
    np.testing.assert_array_equal(u.vertices, p.vertices)
    np.testing.assert_array_equal(u.polygon_of_triangle, p.polygon_of_triangle[: tri.num_triangles])
    c = u.counts()
    assert c["vertices"] == tri.num_points and c["triangles"] == tri.num_triangles
    assert c["polygons"] == u.num_polygons == p.num_polygons
    assert c["terminal_edge_regions"] == len(ref.regions_by_root(tri.points, tri.triangles)[1])
    assert c["barrier_edge_tips"] == u.num_tips == p.num_tips and c["repair"] == "max-area"
    assert p.counts()["triangles"] == tri.num_triangles  # padding triangles are not counted


def test_unknown_repair_is_a_value_error():
    with pytest.raises(ValueError, match="repair"):
        lepp.mesh(case("uniform", 40), repair="biggest")


@pytest.mark.parametrize("repair", REPAIRS)
def test_single_triangle(repair):
    tri = lepp.Triangulation.from_arrays(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), [[0, 1, 2]])
    m = lepp.mesh(tg.padded(tri), repair=repair)
    assert m.num_polygons == 1 and m.num_tips == 0
    assert not ref.polygon_mesh_violations(m, tri.points, tri.triangles, repaired=True)


# --- the host tree walk against the jittable list-ranking kernel, and corrupt input ----------


@pytest.mark.parametrize("repair", REPAIRS)
@pytest.mark.parametrize("kind,n", [("uniform", 400), ("clustered", 400), ("flipped", 400), ("hex", 225),
                                    ("ear", 100), ("constrained", 400), ("uniform", 3000)])
def test_tree_walk_equals_the_jittable_polygon_walk(kind, n, repair):
    """`mesh` walks the triangle trees; `polygon_walk` ranks walk successors: the same CSR arrays."""
    import jax.numpy as jnp

    m = polygons(kind, n, repair)
    p = m.triangulation  # padded to a power of two, as `mesh` ran it
    T = p.num_triangles
    w = lepp.kernels.polygon_walk(jnp.asarray(p.triangles), jnp.asarray(p.twins), jnp.asarray(m.frontier),
                                   jnp.asarray(np.where(np.asarray(p.valid), m.polygon_of_triangle, T).astype(np.int32)))
    assert int(w.error) == 0
    N = int(w.size)
    np.testing.assert_array_equal(np.asarray(w.offsets)[: m.num_polygons + 1], m.offsets)
    # the same cycles: `polygon_walk` starts each at its smallest half-edge id, `mesh` after its root's L
    at = [m.offsets[i] + int(np.argmin(m.half_edges[m.offsets[i]: m.offsets[i + 1]])) for i in range(m.num_polygons)]
    idx = np.concatenate([np.roll(np.arange(m.offsets[i], m.offsets[i + 1]), m.offsets[i] - at[i])
                          for i in range(m.num_polygons)])
    np.testing.assert_array_equal(np.asarray(w.half_edges)[:N], m.half_edges[idx])
    np.testing.assert_array_equal(np.asarray(w.vertices)[:N], m.vertices[idx])


@pytest.mark.parametrize("repair", REPAIRS)
@pytest.mark.parametrize("kind,n", [("uniform", 400), ("clustered", 400), ("ear", 100), ("constrained", 400)])
def test_walks_start_after_the_longest_edge_of_their_root(kind, n, repair):
    """Polygon i is the tree of the i-th root (increasing id); its walk starts with the root's L, or after it."""
    import jax.numpy as jnp

    m = polygons(kind, n, repair)
    p = m.triangulation
    T = p.num_triangles
    tris = np.asarray(p.triangles)
    tw = ref.twins(tris)
    fr = m.frontier
    longest = np.asarray(lepp.kernels.longest_edges(jnp.asarray(p.points), jnp.asarray(tris)))
    L = 3 * np.arange(T) + longest
    # a root: its L is a polygon edge, or the smaller triangle of a terminal pair (L across is the partner's L)
    roots = [t for t in range(T) if fr[L[t]] or (tw[L[t]] == L[tw[L[t]] // 3] and t < tw[L[t]] // 3)]
    assert len(roots) == m.num_polygons
    assert [int(m.polygon_of_triangle[r]) for r in roots] == list(range(m.num_polygons))
    for i, r in enumerate(roots):
        h = int(L[r])
        if not fr[h]:  # the half-edge the walk would take after L: rotate clockwise about its end from next(L)
            h = h - h % 3 + (h + 1) % 3
            while not fr[h]:
                g = tw[h]
                h = g - g % 3 + (g + 1) % 3
        assert m.half_edges[m.offsets[i]] == h, f"polygon {i}"


def _threads(monkeypatch, on: bool) -> None:
    """Force the host's second threads (`lepp._accel._threads`) on for every input size, or off."""
    from lepp._accel import THREAD_MIN_WORK

    for kind in ("tree walk",):
        monkeypatch.setitem(THREAD_MIN_WORK, kind, 1 if on else 1 << 62)


@pytest.mark.parametrize("repair", REPAIRS)
@pytest.mark.parametrize("kind,n", [("uniform", 3000), ("ear", 100), ("constrained", 400)])
def test_threads_change_nothing(monkeypatch, kind, n, repair):
    """Large inputs walk two halves of the polygons in two threads: the same mesh as one thread."""
    out = []
    for on in (True, False):
        _threads(monkeypatch, on)
        out.append(lepp.mesh(case(kind, n), repair=repair))
    assert out[0].num_tips > 0 or kind != "uniform"
    for f in dataclasses.fields(lepp.PolygonMesh):
        if isinstance(getattr(out[0], f.name), np.ndarray):
            np.testing.assert_array_equal(getattr(out[0], f.name), getattr(out[1], f.name), err_msg=f.name)


@pytest.mark.parametrize("threaded", [False, True])
def test_corrupt_twins_raise_mesh_error(monkeypatch, threaded):
    """A frontier half-edge whose twin points at another triangle's longest edge: that triangle gets two parents."""
    _threads(monkeypatch, threaded)

    import jax.numpy as jnp

    tri = tg.padded(case("uniform", 400))
    T = int(np.asarray(tri.valid).sum())
    longest = np.asarray(lepp.kernels.longest_edges(jnp.asarray(tri.points), jnp.asarray(tri.triangles)))
    labels = np.asarray(lepp.kernels.edge_labels(jnp.asarray(longest), jnp.asarray(tri.twins)))
    tw = np.asarray(tri.twins).copy()
    parent = np.asarray(lepp.kernels.region_parents(jnp.asarray(longest), jnp.asarray(tri.twins)))
    t = next(t for t in range(T) if labels[3 * t + (longest[t] + 1) % 3] == 0)
    c = next(c for c in range(T) if parent[c] != c and c != t and parent[c] != t)
    tw[3 * t + (longest[t] + 1) % 3] = 3 * c + longest[c]
    with pytest.raises(lepp.MeshError):
        lepp.mesh(dataclasses.replace(tri, twins=tw))


@pytest.mark.slow  # ~10 s: run with -m slow
def test_every_polygon_simple_at_1e6_seed_1():
    """A pinch the first-session repair missed (it narrowed the pinch search to the regions
    just cut once a barrier had been found): 1e6 uniform points, seed 1, left one polygon
    touching itself. Every polygon must be simple (no repeated vertex)."""
    pts = np.random.default_rng(1).random((10**6, 2))
    m = lepp.mesh(pts)
    poly = np.repeat(np.arange(m.num_polygons), np.diff(m.offsets)).astype(np.int64)
    _, counts = np.unique(poly * len(pts) + m.vertices, return_counts=True)
    assert counts.max() == 1


@pytest.mark.parametrize("repair", ["max-area", "polylla"])
def test_mesh_of_points_returns_the_unpadded_triangulation(repair):
    """`mesh(points)` keeps only its padded copy and hands back a trimmed view: the same
    triangulation, twins with the unpadded boundary sentinel, as `from_points` gives."""
    pts = np.random.default_rng(5).random((333, 2))
    tri = lepp.Triangulation.from_points(pts)
    assert lepp.triangulation.fine_bucket_size(tri.num_triangles) > tri.num_triangles  # padding happens
    m, alone = lepp.mesh(pts, repair=repair), lepp.mesh(tri, repair=repair)
    assert m.triangulation.num_triangles == tri.num_triangles and m.triangulation.num_points == tri.num_points
    for f in dataclasses.fields(tri):
        np.testing.assert_array_equal(getattr(m.triangulation, f.name), getattr(tri, f.name), err_msg=f.name)
    assert (np.asarray(m.triangulation.twins) == 3 * tri.num_triangles).any()
    for name in ("offsets", "vertices", "half_edges", "polygon_of_triangle", "labels", "frontier"):
        np.testing.assert_array_equal(getattr(m, name), getattr(alone, name), err_msg=name)
    assert alone.triangulation is tri


def test_progress_hook_wraps_every_phase_in_order():
    seen = []

    @contextlib.contextmanager
    def progress(phase):
        seen.append(("enter", phase))
        yield
        seen.append(("exit", phase))

    pts = np.random.default_rng(6).random((200, 2))
    m = lepp.mesh(pts, progress=progress)
    phases = ["triangulate", "labels_regions", "repair", "boundary"]
    assert seen == [(e, p) for p in phases for e in ("enter", "exit")]
    assert list(m.timings) == phases and all(v >= 0 for v in m.timings.values())
    seen.clear()
    lepp.mesh(m.triangulation, progress=progress)  # a triangulation is not triangulated again
    assert [p for e, p in seen if e == "enter"] == phases[1:]


@pytest.mark.parametrize("threaded", [False, True])
def test_tree_walk_reports_a_cycle_of_links_without_raising(monkeypatch, threaded):
    """Links that close a cycle (corrupt arrays): the walk stops at its node limit and says so (`ok` False)
    instead of reading unwritten slots."""
    _threads(monkeypatch, threaded)

    import jax.numpy as jnp

    tri = case("uniform", 400)
    tris, twins = np.asarray(tri.triangles), np.asarray(tri.twins)
    longest = lepp.analysis.longest_edges_exact(tri.points, tris)
    labels = np.asarray(lepp.kernels.edge_labels(jnp.asarray(longest), jnp.asarray(twins)))
    frontier = np.asarray(lepp.kernels.is_frontier(jnp.asarray(labels)))
    links = np.array(lepp.polygons.tree_links(jnp.asarray(tris), jnp.asarray(twins), jnp.asarray(longest),
                                              jnp.asarray(frontier)))
    parent = np.asarray(lepp.kernels.region_parents(jnp.asarray(longest), jnp.asarray(twins)))
    T = tris.shape[0]
    roots = np.flatnonzero(parent == np.arange(T))
    ok_walk = lepp.polygons.tree_walk(links, tris, longest, twins, frontier, roots, np.ones(T, bool))
    assert ok_walk[-1]
    r = next(int(r) for r in roots if links[r, 0] >= 0)
    links[links[r, 0]] = [r, r]  # the child links back to its root: a cycle
    *_, ok = lepp.polygons.tree_walk(links, tris, longest, twins, frontier, roots, np.ones(T, bool))
    assert not ok
