"""Triangulation builders, validation and padding (host code, no kernels except via `analyze`)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay

import lepp
import lepp.kernels
import lepp.triangulation
import reference as ref
import triangulations as tg
from precision import approx


def check_valid(tri: lepp.Triangulation, points=None):
    """Independent checks of the Triangulation invariants (CCW, twins an involution, dtypes)."""
    pts = np.asarray(tri.points)
    tris = np.asarray(tri.triangles)
    tw = np.asarray(tri.twins)
    T = tris.shape[0]
    assert tris.dtype == np.int32 and tw.dtype == np.int32
    assert tw.shape == (3 * T,) and tri.valid.shape == (T,) and tri.constrained.shape == (3 * T,)
    if points is not None:
        np.testing.assert_array_equal(pts, points)
    assert (tg.signed_areas(pts, tris) > 0).all(), "triangles must be counter-clockwise"
    origin = tris.reshape(-1)
    target = np.roll(tris, -1, axis=1).reshape(-1)
    inner = np.flatnonzero(tw < 3 * T)
    assert ((tw == 3 * T) | (tw < 3 * T)).all()
    np.testing.assert_array_equal(tw[tw[inner]], inner)
    np.testing.assert_array_equal(origin[tw[inner]], target[inner])
    np.testing.assert_array_equal(target[tw[inner]], origin[inner])
    # every undirected edge seen once (boundary) or twice (interior)
    key = np.minimum(origin, target).astype(np.int64) * len(pts) + np.maximum(origin, target)
    _, counts = np.unique(key, return_counts=True)
    assert counts.max() <= 2
    assert (counts == 1).sum() == (tw == 3 * T).sum()


def tri_set(triangles):
    """Triangles as a set of vertex frozensets (order- and orientation-free)."""
    return {frozenset(t) for t in np.asarray(triangles).tolist()}


# --- from_points ---------------------------------------------------------


@pytest.mark.parametrize("n", [3, 10, 200])
def test_from_points_triangle_and_scipy_agree(n):
    pts = np.random.default_rng(n).random((n, 2))
    a = lepp.Triangulation.from_points(pts, method="triangle")
    b = lepp.Triangulation.from_points(pts, method="scipy")
    check_valid(a, pts)
    check_valid(b, pts)
    hull = len(ConvexHull(pts).vertices)
    # Euler: a triangulation of V points with h on the hull has 2V - h - 2 triangles
    assert a.num_triangles == b.num_triangles == 2 * n - hull - 2
    # points in general position: the Delaunay triangulation is unique
    assert tri_set(a.triangles) == tri_set(b.triangles)
    assert np.isclose(a.area(), ConvexHull(pts).volume, rtol=1e-12)


def test_from_points_default_is_triangle_and_keeps_input_order():
    pts = np.random.default_rng(1).random((50, 2))
    a = lepp.Triangulation.from_points(pts)
    b = lepp.Triangulation.from_points(pts, method="triangle")
    np.testing.assert_array_equal(a.triangles, b.triangles)
    np.testing.assert_array_equal(a.points, pts)


def test_from_points_dtypes():
    pts = np.random.default_rng(2).random((30, 2))
    assert lepp.Triangulation.from_points(pts.astype(np.float32)).points.dtype == np.float32
    assert lepp.Triangulation.from_points(pts).points.dtype == np.float64
    ints = np.array([[0, 0], [4, 0], [0, 3], [5, 5]])
    tri = lepp.Triangulation.from_points(ints)
    assert tri.points.dtype == np.float64
    check_valid(tri)


def test_from_points_unknown_method():
    with pytest.raises(ValueError, match="unknown triangulation method"):
        lepp.Triangulation.from_points(np.random.default_rng(0).random((5, 2)), method="qhull")


def _point_sets():
    """Points for the from_points checks: uniform, a shuffled grid (cocircular quadruples, equal x), clusters."""
    rng = np.random.default_rng(11)
    grid = np.stack(np.meshgrid(np.arange(60.0), np.arange(50.0)), axis=-1).reshape(-1, 2)
    clusters = np.concatenate([c + 1e-3 * rng.random((400, 2)) for c in rng.random((8, 2))])
    clusters[::5, 0] = np.round(clusters[::5, 0], 3)  # many equal x
    return {"uniform": rng.random((3000, 2)), "grid": rng.permutation(grid), "clusters": clusters}


@pytest.mark.parametrize("name", ["uniform", "grid", "clusters"])
def test_from_points_slab_order_changes_nothing(monkeypatch, name):
    """Triangle given the points in `slab_order` (then mapped back) makes the very same arrays."""
    from lepp._accel import _order

    pts = _point_sets()[name]
    out = []
    for threshold in (1 << 62, 1):
        monkeypatch.setattr(_order, "SLAB_ORDER_MIN_POINTS", threshold)
        out.append(lepp.Triangulation.from_points(pts))
    check_valid(out[0], pts)
    for field in ("triangles", "twins"):
        np.testing.assert_array_equal(getattr(out[0], field), getattr(out[1], field))
    dup = pts.copy()
    dup[len(pts) // 2] = dup[7]
    messages = []
    for threshold in (1 << 62, 1):
        monkeypatch.setattr(_order, "SLAB_ORDER_MIN_POINTS", threshold)
        with pytest.raises(ValueError, match="duplicate points") as e:
            lepp.Triangulation.from_points(dup)
        messages.append(str(e.value))
    assert messages[0] == messages[1]


@pytest.mark.parametrize("name", ["uniform", "grid", "clusters"])
@pytest.mark.parametrize("threshold", [1, 1 << 62])
def test_from_points_trusts_triangle_as_from_arrays_would(monkeypatch, name, threshold):
    """from_points skips the checks Triangle's exact output passes: the checked path gives the same arrays."""
    import triangle as tr
    from lepp._accel import THREAD_MIN_WORK

    monkeypatch.setitem(THREAD_MIN_WORK, "twins from neighbours", threshold)  # two halves, or one pass
    pts = _point_sets()[name]
    got = lepp.Triangulation.from_points(pts)
    out = tr.triangulate({"vertices": pts}, "nQ")
    checked = lepp.Triangulation.from_arrays(pts, out["triangles"], out["neighbors"])
    check_valid(got, pts)
    for field in ("triangles", "twins", "valid", "constrained"):
        np.testing.assert_array_equal(getattr(got, field), getattr(checked, field))


# --- from_arrays ---------------------------------------------------------


@pytest.mark.parametrize("source", ["scipy", "triangle"])
def test_from_arrays_with_and_without_neighbors(source):
    pts = np.random.default_rng(4).random((150, 2))
    if source == "scipy":
        d = Delaunay(pts)
        tris, nb = d.simplices, d.neighbors
    else:
        import triangle as tr

        out = tr.triangulate({"vertices": pts}, "nQ")
        tris, nb = out["triangles"], out["neighbors"]
    a = lepp.Triangulation.from_arrays(pts, tris)
    b = lepp.Triangulation.from_arrays(pts, tris, nb)
    check_valid(a, pts)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    np.testing.assert_array_equal(a.twins, b.twins)
    assert a.valid.all() and not a.constrained.any()


@pytest.mark.parametrize("neighbors", [False, True])
@pytest.mark.parametrize("reorder", [False, True])
def test_from_arrays_trusted_gives_the_checked_arrays(neighbors, reorder):
    """`trusted=True` skips the orientation and embedding checks only: same arrays on valid input."""
    import triangle as tr

    pts = np.random.default_rng(12).random((2500, 2))
    out = tr.triangulate({"vertices": pts}, "nQ")
    nb = out["neighbors"] if neighbors else None
    a = lepp.Triangulation.from_arrays(pts, out["triangles"], nb, reorder=reorder)
    b = lepp.Triangulation.from_arrays(pts, out["triangles"], nb, reorder=reorder, trusted=True)
    check_valid(b, pts)
    for field in ("triangles", "twins", "valid", "constrained"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    # what it still checks: indices, repeated vertices, neighbours, edges shared by three triangles
    with pytest.raises(ValueError, match="out of range"):
        lepp.Triangulation.from_arrays(pts, out["triangles"] + 1, trusted=True)
    with pytest.raises(ValueError, match="repeat a vertex"):
        lepp.Triangulation.from_arrays(pts, [[0, 0, 1]], trusted=True)
    if neighbors:
        bad = out["neighbors"].copy()
        bad[0, bad[0] >= 0] = (bad[0, bad[0] >= 0] + 1) % len(bad)
        with pytest.raises(ValueError, match="neighbo"):
            lepp.Triangulation.from_arrays(pts, out["triangles"], bad, trusted=True)
    else:
        with pytest.raises(ValueError, match="more than two triangles"):
            lepp.Triangulation.from_arrays(pts, np.concatenate([out["triangles"], out["triangles"][:1]]), trusted=True)


@pytest.mark.parametrize("threaded", [False, True])
def test_build_twins_packed_sort_and_argsort_fallback_agree(monkeypatch, threaded):
    """Twins by the packed uint64 sort and by the argsort fallback (ids too large to pack), linked
    in one thread or in two halves in two."""
    from lepp._accel import THREAD_MIN_WORK
    from lepp.triangulation import build_twins
    from lepp.triangulation._triangulation import twins_from_neighbors  # internal: the twins from given neighbours

    import triangle as tr

    monkeypatch.setitem(THREAD_MIN_WORK, "twin links", 1 if threaded else 1 << 62)
    single = np.array([[0, 1, 2]], dtype=np.int32)
    np.testing.assert_array_equal(build_twins(single, 3), [3, 3, 3])

    pts = np.random.default_rng(5).random((400, 2))
    out = tr.triangulate({"vertices": pts}, "nQ")
    tris = lepp.Triangulation.from_arrays(pts, out["triangles"]).triangles
    flipped = np.zeros(tris.shape[0], dtype=bool)
    expected = twins_from_neighbors(tris, out["neighbors"], flipped)
    np.testing.assert_array_equal(build_twins(tris, len(pts)), expected)  # packed
    np.testing.assert_array_equal(build_twins(tris, 1 << 28), expected)  # 2 x 28 key bits: argsort
    bad = tris.copy()
    bad[0, 1], bad[0, 2] = bad[0, 2], bad[0, 1]  # one triangle turned clockwise
    for V in (len(pts), 1 << 28):
        with pytest.raises(ValueError, match="same direction"):
            build_twins(bad, V)


def test_neighbors_by_sorting_in_any_vertex_numbering():
    """Neighbours from vertex numbers alone (the command's `.ele` before its `.node`) are Triangle's,
    in any injective numbering and either orientation; None where sorting cannot tell."""
    import triangle as tr

    from lepp.triangulation import neighbors_by_sorting, neighbors_from_twins
    from lepp.triangulation._triangulation import twins_from_neighbors  # internal: the twins from given neighbours

    pts = np.random.default_rng(6).random((500, 2))
    out = tr.triangulate({"vertices": pts}, "nQ")
    tris, nb = out["triangles"], out["neighbors"]
    numbers = 7 + 5 * np.random.default_rng(7).permutation(len(pts))  # distinct, spread, shuffled
    for given in (numbers[tris], numbers[tris][:, ::-1], numbers[tris].astype(np.float64)):  # ccw, cw, floats
        got = neighbors_by_sorting(given)
        assert got.dtype == np.int32
        expected = nb[:, ::-1] if given[0, 0] == numbers[tris][0, 2] else nb  # reversing rows reverses opposites
        np.testing.assert_array_equal(got, expected)
    flipped = np.zeros(len(tris), dtype=bool)
    np.testing.assert_array_equal(neighbors_from_twins(twins_from_neighbors(tris.astype(np.int32), nb, flipped)), nb)
    mixed = tris.copy()
    mixed[0] = mixed[0, ::-1]  # one triangle clockwise: an edge shared in one direction
    three = np.concatenate([tris, tris[:1]])  # one triangle twice: its edges in three triangles (or twice one way)
    spread = tris.astype(np.int64) * (1 << 21)  # numbers spread over more than 2^29 values
    for bad in (mixed, three, spread, np.zeros((0, 3), np.int64), tris[:, :2], tris.astype(bool)):
        assert neighbors_by_sorting(bad) is None


def test_from_arrays_flips_clockwise_triangles():
    pts, tris = tg.delaunay(np.random.default_rng(5).random((80, 2)))
    rng = np.random.default_rng(6)
    flip = rng.random(len(tris)) < 0.5
    mixed = tris.copy()
    mixed[flip] = mixed[flip][:, ::-1]
    assert (tg.signed_areas(pts, mixed[flip]) < 0).all()
    tri = lepp.Triangulation.from_arrays(pts, mixed)
    check_valid(tri, pts)
    # same triangles in the same slots, CCW ones untouched
    assert [set(t) for t in tri.triangles.tolist()] == [set(t) for t in mixed.tolist()]
    np.testing.assert_array_equal(tri.triangles[~flip], mixed[~flip])
    # with (flipped-consistently) neighbours too: scipy's, reversed
    d = Delaunay(pts)
    rev = d.simplices[:, ::-1]
    a = lepp.Triangulation.from_arrays(pts, rev, d.neighbors[:, ::-1])
    b = lepp.Triangulation.from_arrays(pts, rev)
    check_valid(a, pts)
    np.testing.assert_array_equal(a.twins, b.twins)


def _from_arrays_both_ways(monkeypatch, *args, **kw):
    """`from_arrays` with its twins thread forced on and forced off: results, or error messages."""
    from lepp._accel import THREAD_MIN_WORK

    out = []
    for threshold in (1, 1 << 62):
        monkeypatch.setitem(THREAD_MIN_WORK, "twins", threshold)
        monkeypatch.setitem(THREAD_MIN_WORK, "twin links", threshold)
        try:
            out.append(lepp.Triangulation.from_arrays(*args, **kw))
        except ValueError as e:
            out.append(str(e))
    return out


@pytest.mark.parametrize("neighbors", [False, True])
def test_from_arrays_twins_thread_changes_nothing(monkeypatch, neighbors):
    """Twins built in a second thread for the triangles as given; thrown away when some are clockwise."""
    pts, tris = tg.delaunay(np.random.default_rng(7).random((1500, 2)))
    assert len(tris) > 2048
    nb = Delaunay(pts).neighbors if neighbors else None
    if neighbors:
        tris = Delaunay(pts).simplices
        ccw = tg.signed_areas(pts, tris) > 0
        tris[~ccw], nb[~ccw] = tris[~ccw][:, ::-1], nb[~ccw][:, ::-1]  # all counter-clockwise
    late = np.zeros(len(tris), dtype=bool)
    late[1500::7] = True  # clockwise only after the 1024 triangles that from_arrays samples
    mixed, mixed_nb = tris.copy(), None if nb is None else nb.copy()
    mixed[late] = mixed[late][:, ::-1]
    if nb is not None:
        mixed_nb[late] = mixed_nb[late][:, ::-1]
    for t, n in ((tris, nb), (mixed, mixed_nb)):
        threaded, serial = _from_arrays_both_ways(monkeypatch, pts, t, n)
        check_valid(threaded, pts)
        np.testing.assert_array_equal(threaded.triangles, serial.triangles)
        np.testing.assert_array_equal(threaded.twins, serial.twins)
    # errors: the same message either way, orientation problems before twin problems
    dup = np.concatenate([tris, tris[:1]])  # edges shared by three triangles
    threaded, serial = _from_arrays_both_ways(monkeypatch, pts, dup)
    assert isinstance(threaded, str) and threaded == serial and "more than two triangles" in threaded
    line = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    both = np.concatenate([tris, tris[:1], [[len(pts), len(pts) + 1, len(pts) + 2]]])
    threaded, serial = _from_arrays_both_ways(monkeypatch, np.concatenate([pts, line + 5.0]), both)
    assert isinstance(threaded, str) and threaded == serial and "zero area" in threaded


def test_from_arrays_accepts_integer_valued_float_indices_and_lists():
    pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    a = lepp.Triangulation.from_arrays(pts, [[0, 1, 2], [0, 2, 3]])
    b = lepp.Triangulation.from_arrays(np.array(pts), np.array([[0.0, 1.0, 2.0], [0.0, 2.0, 3.0]]))
    check_valid(a)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    np.testing.assert_array_equal(a.twins, b.twins)
    assert (a.twins == 6).sum() == 4  # four boundary half-edges


# --- Triangle's files ----------------------------------------------------


def write_triangle_files(tmp_path, name, pts, tris, nb=None, first=0, comments=False, attrs=False):
    c = "  # a comment" if comments else ""
    lines = []
    if comments:
        lines.append("# Triangle .node file written by the test\n")
    na = 1 if attrs else 0
    lines.append(f"{len(pts)} 2 {na} {1 if attrs else 0}{c}\n")
    for i, (x, y) in enumerate(pts):
        extra = f" {i * 0.5} {i % 2}" if attrs else ""
        lines.append(f"{i + first} {float(x)!r} {float(y)!r}{extra}{c}\n")
    (tmp_path / f"{name}.node").write_text("".join(lines))
    lines = ["# elements\n"] if comments else []
    lines.append(f"{len(tris)} 3 {na}{c}\n")
    for t, (a, b, d) in enumerate(tris):
        extra = " 7.0" if attrs else ""
        lines.append(f"{t + first} {a + first} {b + first} {d + first}{extra}{c}\n")
    if comments:
        lines.append("# Generated by test\n")
    (tmp_path / f"{name}.ele").write_text("".join(lines))
    if nb is not None:
        lines = [f"{len(tris)} 3{c}\n"]
        for t, row in enumerate(nb):
            vals = " ".join(str(-1 if x < 0 else x + first) for x in row)
            lines.append(f"{t + first} {vals}{c}\n")
        (tmp_path / f"{name}.neigh").write_text("".join(lines))
    return tmp_path / f"{name}.node"


@pytest.mark.parametrize("first", [0, 1])
@pytest.mark.parametrize("comments", [False, True])
def test_from_triangle_files(tmp_path, first, comments):
    import triangle as tr

    pts = np.random.default_rng(7).random((60, 2))
    out = tr.triangulate({"vertices": pts}, "nQ")
    tris, nb = out["triangles"], out["neighbors"]
    expected = lepp.Triangulation.from_arrays(pts, tris)
    node = write_triangle_files(tmp_path, "mesh", pts, tris, nb, first=first, comments=comments, attrs=comments)
    for tri in (
        lepp.Triangulation.from_triangle_files(node),  # .neigh found beside it
        lepp.Triangulation.from_triangle_files(tmp_path / "mesh"),  # basename
        lepp.Triangulation.from_triangle_files(node, tmp_path / "mesh.ele"),  # no .neigh
        lepp.Triangulation.from_triangle_files(str(node), str(tmp_path / "mesh.ele"), str(tmp_path / "mesh.neigh")),
    ):
        check_valid(tri, pts)
        np.testing.assert_array_equal(tri.triangles, expected.triangles)
        np.testing.assert_array_equal(tri.twins, expected.twins)


def test_from_triangle_files_without_neigh(tmp_path):
    pts, tris = tg.structured_grid(4)
    node = write_triangle_files(tmp_path, "grid", pts, tris, first=1)
    tri = lepp.Triangulation.from_triangle_files(node)
    check_valid(tri, pts)
    np.testing.assert_array_equal(tri.twins, lepp.Triangulation.from_arrays(pts, tris).twins)


def test_from_triangle_files_clockwise_with_neigh(tmp_path):
    d = Delaunay(np.random.default_rng(8).random((40, 2)))
    tris, nb = d.simplices[:, ::-1], d.neighbors[:, ::-1]
    node = write_triangle_files(tmp_path, "cw", d.points, tris, nb)
    tri = lepp.Triangulation.from_triangle_files(node)
    check_valid(tri, d.points)
    np.testing.assert_array_equal(tri.twins, lepp.Triangulation.from_arrays(d.points, tris).twins)


# --- invalid input: ValueError naming the problem ---------------------------

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
TWO = np.array([[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(bad):
    pts = np.random.default_rng(0).random((10, 2))
    pts[3, 1] = bad
    with pytest.raises(ValueError, match="non-finite"):
        lepp.Triangulation.from_points(pts)
    sq = SQUARE.copy()
    sq[2, 0] = bad
    with pytest.raises(ValueError, match="non-finite"):
        lepp.Triangulation.from_arrays(sq, TWO)


def test_fewer_than_three_points():
    for pts in (np.zeros((0, 2)), np.array([[0.0, 0.0], [1.0, 0.0]])):
        with pytest.raises(ValueError, match="at least 3 points"):
            lepp.Triangulation.from_points(pts)
        with pytest.raises(ValueError, match="at least 3 points"):
            lepp.Triangulation.from_arrays(pts, [[0, 1, 0]])


def test_bad_shapes():
    with pytest.raises(ValueError, match=r"shape \(V, 2\)"):
        lepp.Triangulation.from_points(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"shape \(T, 3\)"):
        lepp.Triangulation.from_arrays(SQUARE, [[0, 1, 2, 3]])
    with pytest.raises(ValueError, match="no triangles"):
        lepp.Triangulation.from_arrays(SQUARE, np.zeros((0, 3), int))
    with pytest.raises(ValueError, match="integer"):
        lepp.Triangulation.from_arrays(SQUARE, [[0, 1.5, 2]])
    with pytest.raises(ValueError, match="numeric"):
        lepp.Triangulation.from_points(np.array([["a", "b"]] * 3))


def test_all_collinear():
    t = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="collinear"):
        lepp.Triangulation.from_points(np.stack([t, 2 * t + 1], axis=1))
    with pytest.raises(ValueError, match="duplicate|coincide"):
        lepp.Triangulation.from_points(np.ones((5, 2)) * 0.3)
    # triangles over collinear points have zero area
    with pytest.raises(ValueError, match="zero area"):
        lepp.Triangulation.from_arrays(np.stack([t, t], axis=1)[:3], [[0, 1, 2]])


def test_duplicate_points():
    pts = np.random.default_rng(1).random((20, 2))
    pts[17] = pts[4]
    with pytest.raises(ValueError, match=r"duplicate points.*4 and 17"):
        lepp.Triangulation.from_points(pts)
    with pytest.raises(ValueError, match=r"duplicate points"):
        lepp.Triangulation.from_points(pts, method="scipy")


def test_indices_out_of_range():
    for tris in ([[0, 1, 4], [0, 2, 3]], [[0, 1, 2], [-1, 2, 3]]):
        with pytest.raises(ValueError, match="out of range"):
            lepp.Triangulation.from_arrays(SQUARE, tris)


def test_edge_shared_by_three_triangles():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, -1.0], [0.5, 2.0]])
    # edge (0, 1) in three triangles
    with pytest.raises(ValueError, match=r"edge \(\d, \d\) is shared by more than two triangles"):
        lepp.Triangulation.from_arrays(pts, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])


def test_degenerate_triangles():
    with pytest.raises(ValueError, match="repeat a vertex"):
        lepp.Triangulation.from_arrays(SQUARE, [[0, 1, 2], [0, 2, 2]])
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    with pytest.raises(ValueError, match=r"zero area.*triangle 1"):
        lepp.Triangulation.from_arrays(pts, [[0, 1, 2], [0, 1, 3]])


def test_overlapping_triangles():
    # two triangles on the same side of the shared edge (0, 1)
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.4, 0.5]])
    with pytest.raises(ValueError, match="overlap"):
        lepp.Triangulation.from_arrays(pts, [[0, 1, 2], [0, 1, 3]])
    # the square's two triangulations on top of each other
    with pytest.raises(ValueError, match="overlap|more than two"):
        lepp.Triangulation.from_arrays(SQUARE, [[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]])


def _double_wound_fan(k=7):
    ang = np.arange(k) * 4 * np.pi / k  # 7 CCW triangles of ~103 degrees each around vertex 0
    pts = np.concatenate([[[0.0, 0.0]], np.stack([np.cos(ang), np.sin(ang)], axis=1)])
    return pts, [[0, 1 + i, 1 + (i + 1) % k] for i in range(k)]


@pytest.mark.parametrize(
    "case",
    [
        (np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [1.0, 1.0], [2.0, 1.0], [1.0, 2.0]]), [[0, 1, 2], [3, 4, 5]]),
        _double_wound_fan(),
    ],
    ids=["nested-piece", "fan-winding-twice"],
)
def test_overlap_without_shared_edge(case):
    with pytest.raises(ValueError, match="overlap"):
        lepp.Triangulation.from_arrays(*case)


def test_non_manifold_vertex():
    # two triangles touching at vertex 0 only
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [-1.0, 0.0], [-1.0, -1.0]])
    with pytest.raises(ValueError, match="non-manifold"):
        lepp.Triangulation.from_arrays(pts, [[0, 1, 2], [0, 3, 4]])


def test_inconsistent_neighbors():
    pts, tris = tg.delaunay(np.random.default_rng(9).random((30, 2)), method="scipy")
    d = Delaunay(pts)
    tris, nb = d.simplices, d.neighbors
    with pytest.raises(ValueError, match="shape"):
        lepp.Triangulation.from_arrays(pts, tris, nb[:-1])
    bad = nb.copy()
    bad[0, 0] = len(tris)
    with pytest.raises(ValueError, match="out of range"):
        lepp.Triangulation.from_arrays(pts, tris, bad)
    # a neighbour that does not hold the edge
    t = int(np.flatnonzero((nb >= 0).all(axis=1))[0])
    bad = nb.copy()
    bad[t] = np.roll(bad[t], 1)
    with pytest.raises(ValueError, match="inconsistent"):
        lepp.Triangulation.from_arrays(pts, tris, bad)
    # a boundary edge claimed by one side only (not symmetric)
    bad = nb.copy()
    t, j = (int(x) for x in np.argwhere(nb == -1)[0])
    inner = [k for k in range(3) if nb[t, k] >= 0]
    bad[t, inner[0]] = -1
    with pytest.raises(ValueError, match="symmetric|inconsistent"):
        lepp.Triangulation.from_arrays(pts, tris, bad)


# --- malformed Triangle files ----------------------------------------------


def test_malformed_files(tmp_path):
    pts, tris = tg.structured_grid(3)
    node = write_triangle_files(tmp_path, "ok", pts, tris)
    ele = tmp_path / "ok.ele"

    def bad(name, text):
        p = tmp_path / name
        p.write_text(text)
        return p

    cases = [
        (bad("empty.node", "# nothing here\n"), None, "missing header"),
        (bad("dim.node", "# c\n3 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n"), None, r"dim\.node: line 2: dimension must be 2"),
        (bad("short.node", "4 2 0 0\n0 0 0\n1 1 0\n2 0 1\n"), None,
         r"short\.node: line 1: header announces 4 vertices of 3 numbers each, but the file holds only 9 numbers "
         r"after the header$"),
        (bad("short2.node", "# points\n\n4 2 0 0\n0 0 0\n1 1 0\n2 0 1\n"), None, r"short2\.node: line 3: header"),
        (bad("long.node", "3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n# more\n3 1 1\n"), None,
         r"long\.node: line 6: 3 unexpected trailing numbers after 3 vertices$"),
        (bad("cols.node", "3 2 0 0\n0 0 0 7\n1 1 0 7\n2 0 1 7\n"), None,  # a column the header does not announce
         r"cols\.node: line 4: 3 unexpected trailing numbers after 3 vertices$"),
        (bad("word.node", "3 2 0 0\n# c\n0 0 0\n1 one 0\n2 0 1\n"), None, "word.node: line 4: not a number: 'one'$"),
        (node, bad("bad.ele", "1 3 0\n0 0 1 99\n"), r"bad\.ele: line 2: vertex index 99 out of range 0\.\.8$"),
        (node, bad("bad2.ele", "2 3 0\n0 0 1 2\n# c\n1 -1\n 1 2\n"),
         r"bad2\.ele: line 4: vertex index -1 out of range"),
        (node, bad("bad3.ele", "2 3 0\n0 0 1 2\n1 1\n2\n9\n"), r"bad3\.ele: line 5: vertex index 9 out of range"),
        (node, bad("quad.ele", "1 4 0\n0 0 1 2 3\n"), r"quad\.ele: line 1: nodes per triangle must be 3 or 6, got 4$"),
        (node, bad("noheader.ele", "# only a comment\n"), "missing header"),
        (node, bad("short.ele", "3 3 0\n0 0 1 2\n"), r"short\.ele: line 1: header announces 3 triangles of 4 numbers "
         r"each, but the file holds only 4 numbers after the header$"),
        (node, bad("long.ele", "1 3 0\n0 0 1 2\n1 0 2 3\n"),
         r"long\.ele: line 3: 4 unexpected trailing numbers after 1 triangles$"),
        (bad("gap.node", "3 2 0 0\n1 0 0\n2 1 0\n5 0 1\n"), bad("gap.ele", "2 3 0\n1 1 2 5\n\n2 1 5 3\n"),
         r"gap\.ele: line 4: vertex 3 is not among the vertex numbers$"),
    ]
    for node_path, ele_path, msg in cases:
        with pytest.raises(ValueError, match=msg):
            lepp.Triangulation.from_triangle_files(node_path, ele_path)
    neigh = bad("bad.neigh", "2 3\n0 1 -1 -1\n1 0 -1 -1\n")
    with pytest.raises(ValueError, match=r"bad\.neigh: line 1: expected 8 triangles with 3 neighbours, got 2 x 3$"):
        lepp.Triangulation.from_triangle_files(node, ele, neigh)
    neigh = bad("long.neigh", "8 3\n" + "".join(f"{t} -1 -1 -1\n" for t in range(9)))  # a 9th row, on line 10
    with pytest.raises(ValueError, match=r"long\.neigh: line 10: 4 unexpected trailing numbers after 8 triangles$"):
        lepp.Triangulation.from_triangle_files(node, ele, neigh)
    with pytest.raises(FileNotFoundError):  # as `open` raises it
        lepp.Triangulation.from_triangle_files(node, tmp_path / "nope.ele")
    with pytest.raises(FileNotFoundError):
        lepp.Triangulation.from_triangle_files(tmp_path / "missing.node")


def test_node_ids_need_not_be_contiguous(tmp_path):
    (tmp_path / "gap.node").write_text("4 2 0 0\n10 0 0\n20 1 0\n30 1 1\n40 0 1\n")
    (tmp_path / "gap.ele").write_text("2 3 0\n1 10 20 30\n2 10 30 40\n")
    tri = lepp.Triangulation.from_triangle_files(tmp_path / "gap.node")
    check_valid(tri, SQUARE)
    assert tri_set(tri.triangles) == tri_set(TWO)


# --- padding ---------------------------------------------------------------


def assert_same_analysis(a, b):
    T = len(a.region)
    np.testing.assert_array_equal(b.longest[:T], a.longest)
    np.testing.assert_array_equal(b.labels[: 3 * T], a.labels)
    np.testing.assert_array_equal(b.region[:T], a.region)
    np.testing.assert_array_equal(b.root, a.root)
    np.testing.assert_allclose(b.area, a.area, rtol=1e-13, atol=0)
    np.testing.assert_allclose(b.perimeter, a.perimeter, rtol=1e-13, atol=0)
    np.testing.assert_array_equal(b.num_triangles, a.num_triangles)
    np.testing.assert_array_equal(b.num_vertices, a.num_vertices)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_pad_leaves_analysis_unchanged(dtype):
    pts = np.random.default_rng(10).random((100, 2)).astype(dtype)
    tri = lepp.Triangulation.from_points(pts)
    T, V = tri.num_triangles, tri.num_points
    a = lepp.analyze(tri)
    for nt, nv in ((256, None), (lepp.triangulation.bucket_size(T), lepp.triangulation.bucket_size(V))):
        p = tri.pad(nt, nv)
        assert p.num_triangles == nt and p.num_points == (V if nv is None else nv)
        assert p.points.dtype == dtype
        assert p.valid.sum() == T and not p.valid[T:].any()
        assert (np.asarray(p.twins)[: 3 * T][np.asarray(tri.twins) == 3 * T] == 3 * nt).all()
        assert (np.asarray(p.twins)[3 * T :] == 3 * nt).all()
        assert p.area() == pytest.approx(tri.area(), rel=1e-12)
        b = lepp.analyze(p)
        assert_same_analysis(a, b)
        assert (b.region[T:] == nt).all()


def test_pad_to_smaller_size_is_an_error():
    tri = lepp.Triangulation.from_points(np.random.default_rng(11).random((20, 2)))
    with pytest.raises(ValueError, match="smaller"):
        tri.pad(tri.num_triangles - 1)
    with pytest.raises(ValueError, match="smaller"):
        tri.pad(tri.num_triangles, tri.num_points - 1)


def test_bucket_size():
    assert lepp.triangulation.bucket_size(1) == 64
    assert lepp.triangulation.bucket_size(64) == 64
    assert lepp.triangulation.bucket_size(65) == 128
    assert lepp.triangulation.bucket_size(1000) == 1024
    assert lepp.triangulation.bucket_size(5, minimum=4) == 8
    assert lepp.triangulation.bucket_size(4, minimum=1) == 4


def test_triangulation_is_a_pytree():
    import jax

    pts = np.random.default_rng(12).random((20, 2))
    tri = lepp.Triangulation.from_points(pts)
    assert len(jax.tree_util.tree_leaves(tri)) == 5
    # a map over the leaves rebuilds a Triangulation with every field in its own place
    doubled = jax.tree_util.tree_map(lambda x: x * 2 if np.asarray(x).dtype.kind == "f" else x, tri)
    assert isinstance(doubled, lepp.Triangulation)
    np.testing.assert_array_equal(doubled.points, 2 * pts)
    for name in ("triangles", "twins", "valid", "constrained"):
        np.testing.assert_array_equal(getattr(doubled, name), getattr(tri, name), err_msg=name)
    # jit takes it as an argument: the Delaunay triangles cover the convex hull (scipy's area), 4 times as
    # large once doubled
    area = jax.jit(lambda t: lepp.kernels.triangle_areas(t.points, t.triangles).sum())
    hull = ConvexHull(pts).volume
    a, a2 = area(tri), area(doubled)
    assert float(a) == approx(a, hull, rel=1e-12)
    assert float(a2) == approx(a2, 4 * hull, rel=1e-12)


def test_overlap_crossing_boundaries():
    # two triangles whose boundaries cross (no shared vertex)
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [1.0, 1.5], [3.0, 1.5], [1.0, -1.0]])
    with pytest.raises(ValueError, match="overlap"):
        lepp.Triangulation.from_arrays(pts, [[0, 1, 2], [3, 5, 4]])


def test_overlap_boundary_fan_beyond_full_turn():
    # a boundary vertex whose open fan turns 1.5 times around it
    k = 9
    ang = np.arange(k + 1) * (3 * np.pi / k)
    pts = np.vstack([[0.0, 0.0], np.c_[np.cos(ang), np.sin(ang)] * (1 + 0.1 * np.arange(k + 1))[:, None]])
    tris = [[0, 1 + i, 2 + i] for i in range(k)]
    with pytest.raises(ValueError, match="overlap"):
        lepp.Triangulation.from_arrays(pts, tris)


def boundary_loops(edges) -> list:
    """The closed vertex loops of undirected `edges` in which every vertex has degree 2."""
    nbrs = {}
    for a, b in np.asarray(edges).tolist():
        nbrs.setdefault(a, []).append(b)
        nbrs.setdefault(b, []).append(a)
    assert all(len(n) == 2 for n in nbrs.values()), "the boundary is not a set of simple loops"
    loops, seen = [], set()
    for start in nbrs:
        if start in seen:
            continue
        loop, prev, v = [start], None, start
        while True:
            seen.add(v)
            nxt = nbrs[v][0] if nbrs[v][0] != prev else nbrs[v][1]
            if nxt == start:
                break
            loop.append(nxt)
            prev, v = v, nxt
        loops.append(loop)
    return loops


def test_valid_meshes_with_holes_pass_overlap_check():
    import triangle as tr

    sq = tr.get_data("square_circle_hole") if hasattr(tr, "get_data") else None
    if sq is None:
        pytest.skip("triangle sample data unavailable")
    out = tr.triangulate(sq, "pq")
    pts = out["vertices"]
    tri = lepp.Triangulation.from_arrays(pts, out["triangles"])  # the overlap check accepts the hole
    check_valid(tri, pts)
    assert tri_set(tri.triangles) == tri_set(out["triangles"])
    # the boundary half-edges are Triangle's segments: the square and the circle around the hole
    tris, tw = np.asarray(tri.triangles), np.asarray(tri.twins)
    T = tri.num_triangles
    h = np.flatnonzero(tw == 3 * T)
    got = {frozenset((int(tris[k // 3, k % 3]), int(tris[k // 3, (k % 3 + 1) % 3]))) for k in h}
    assert got == {frozenset(e) for e in out["segments"].tolist()}
    loops = boundary_loops(out["segments"])
    assert len(loops) == 2
    # the area is the square's minus the hole's (shoelace of Triangle's boundary loops)
    hole, outer = sorted(abs(ref.shoelace(pts[loop])) for loop in loops)
    assert tri.area() == pytest.approx(outer - hole, rel=1e-12)
    assert hole > 0.05 * outer
