"""Polygon quality metrics: hand-computed values and independent references.

Hand values on a square, a triangle, an L-shape, a pentagram star (kernel:
the inner pentagon), a comb (not star-shaped), a Z (kernel a segment) and a
square with a straight vertex. On polygon meshes every metric is checked
against a plain Python loop over each polygon (tests/reference.py geometry),
the kernel against brute force (every pairwise intersection of edge lines
kept if inside all half-planes, then scipy's convex hull) and star-shapedness
against a linear program (scipy.optimize.linprog, Chebyshev centre of the
kernel).
"""

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

import lepp
import lepp.studies
import reference as ref
import triangulations as tg
from precision import assert_close, isclose

PENTAGRAM_R = np.cos(2 * np.pi / 5) / np.cos(np.pi / 5)  # inner radius: edge lines pass through inner vertices


def star(n=5, inner=PENTAGRAM_R, outer=1.0):
    ang = np.pi / 2 + np.arange(2 * n) * np.pi / n
    r = np.where(np.arange(2 * n) % 2 == 0, outer, inner)
    return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)


SHAPES = {
    "square": np.array([[10, 20], [12, 20], [12, 22], [10, 22]], float),
    "triangle": np.array([[0, 0], [2, 0], [0, 1]], float),
    "L": np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float),
    "star": star(),
    "comb": np.array([[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float),
    "Z": np.array([[0, 0], [2, 0], [2, 1], [3, 1], [3, 2], [1, 2], [1, 1], [0, 1]], float),
    "straight": np.array([[0, 0], [1, 0], [2, 0], [2, 2], [0, 2]], float),
}


def csr(polys):
    pts = np.concatenate(polys)
    off = np.concatenate([[0], np.cumsum([len(p) for p in polys])])
    return pts, off, np.arange(len(pts))


def hand_values():
    s = SHAPES
    r = PENTAGRAM_R
    star_edge = np.sqrt(1 + r * r - 2 * r * np.cos(np.pi / 5))
    star_area = 10 * 0.5 * r * np.sin(np.pi / 5)
    pentagon = 2.5 * r * r * np.sin(2 * np.pi / 5)
    return {
        "square": dict(area=4, perimeter=8, num_edges=4, min_angle=90, max_angle=90, num_reflex=0, convex=True,
                       edge_ratio=1, isoperimetric=np.pi / 4, kernel_ratio=1, star_shaped=True),
        "triangle": dict(area=1, perimeter=3 + np.sqrt(5), num_edges=3, min_angle=np.degrees(np.arctan(0.5)),
                         max_angle=90, num_reflex=0, convex=True, edge_ratio=1 / np.sqrt(5),
                         isoperimetric=4 * np.pi / (3 + np.sqrt(5)) ** 2, kernel_ratio=1, star_shaped=True),
        "L": dict(area=3, perimeter=8, num_edges=6, min_angle=90, max_angle=270, num_reflex=1, convex=False,
                  edge_ratio=0.5, isoperimetric=3 * np.pi / 16, kernel_ratio=1 / 3, star_shaped=True),
        "star": dict(area=star_area, perimeter=10 * star_edge, num_edges=10, min_angle=36, max_angle=252,
                     num_reflex=5, convex=False, edge_ratio=1, isoperimetric=4 * np.pi * star_area / (10 * star_edge) ** 2,
                     kernel_ratio=pentagon / star_area, star_shaped=True),
        "comb": dict(area=11, perimeter=24, num_edges=12, min_angle=90, max_angle=270, num_reflex=4, convex=False,
                     edge_ratio=0.2, isoperimetric=4 * np.pi * 11 / 24**2, kernel_ratio=0, star_shaped=False),
        "Z": dict(area=4, perimeter=10, num_edges=8, min_angle=90, max_angle=270, num_reflex=2, convex=False,
                  edge_ratio=0.5, isoperimetric=4 * np.pi * 4 / 100, kernel_ratio=0, star_shaped=True),
        "straight": dict(area=4, perimeter=8, num_edges=5, min_angle=90, max_angle=180, num_reflex=0, convex=True,
                         edge_ratio=0.5, isoperimetric=np.pi / 4, kernel_ratio=1, star_shaped=True),
    }


def test_hand_computed_shapes():
    names = list(SHAPES)
    q = lepp.polygon_quality(*csr([SHAPES[n] for n in names]))
    assert len(q) == len(names)
    for i, n in enumerate(names):
        for metric, want in hand_values()[n].items():
            got = getattr(q, metric)[i]
            if isinstance(want, bool):
                assert bool(got) == want, (n, metric)
            else:
                assert isclose(got, want, rtol=1e-9, atol=1e-12), (n, metric, got, want)


@pytest.mark.parametrize("name", ["L", "star", "comb", "Z"])
def test_rotation_translation_scaling(name):
    p = SHAPES[name]
    th = 0.7
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    q0 = lepp.polygon_quality(*csr([p]))
    q1 = lepp.polygon_quality(*csr([(p @ rot.T) * 3.0 + np.array([1e3, -2e3])]))
    for k in lepp.studies.METRICS:
        a, b = getattr(q0, k)[0], getattr(q1, k)[0]
        scale = {"area": 9.0, "perimeter": 3.0}.get(k, 1.0)
        assert isclose(b, a * scale, rtol=1e-8, atol=1e-9), (k, a, b)
    # a vertex list starting elsewhere: the same polygon
    q2 = lepp.polygon_quality(*csr([np.roll(p, 3, axis=0)]))
    for k in lepp.studies.METRICS:
        assert isclose(getattr(q2, k)[0], getattr(q0, k)[0], rtol=1e-10, atol=1e-12)


def reference_metrics(points, ids):
    xy = np.asarray(points, dtype=np.float64)[ids]
    k = len(ids)
    e = np.roll(xy, -1, axis=0) - xy
    length = np.hypot(e[:, 0], e[:, 1])
    angles = []
    for i in range(k):
        a, b, c = xy[i - 1], xy[i], xy[(i + 1) % k]
        u, v = a - b, c - b  # CCW polygon: the interior angle turns counter-clockwise from b->c to b->a
        ang = np.degrees(np.arctan2(v[0] * u[1] - v[1] * u[0], u @ v)) % 360
        angles.append(ang)
    area = ref.shoelace(xy)
    P = length.sum()
    return dict(area=area, perimeter=P, num_edges=k, min_angle=min(angles), max_angle=max(angles),
                num_reflex=sum(a > 180 + 1e-9 for a in angles), edge_ratio=length.min() / length.max(),
                isoperimetric=4 * np.pi * area / P**2)


def brute_force_kernel(xy):
    """Kernel area by brute force: pairwise line intersections inside every half-plane, then their hull."""
    xy = np.asarray(xy, dtype=np.float64)
    a, b = xy, np.roll(xy, -1, axis=0)
    d = b - a
    size = np.ptp(xy, axis=0).max()
    cand = list(xy)
    for i in range(len(xy)):
        for j in range(i + 1, len(xy)):
            den = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
            if abs(den) < 1e-14 * np.hypot(*d[i]) * np.hypot(*d[j]):
                continue
            t = ((a[j, 0] - a[i, 0]) * d[j, 1] - (a[j, 1] - a[i, 1]) * d[j, 0]) / den
            cand.append(a[i] + t * d[i])
    cand = np.array(cand)
    s = d[None, :, 0] * (cand[:, None, 1] - a[None, :, 1]) - d[None, :, 1] * (cand[:, None, 0] - a[None, :, 0])
    ok = (s >= -1e-10 * size * np.hypot(d[:, 0], d[:, 1])[None]).all(axis=1)
    pts = cand[ok]
    if len(pts) < 3:
        return 0.0
    try:
        return ConvexHull(pts).volume
    except QhullError:
        return 0.0


def chebyshev_radius(xy):
    """Largest disc inside every edge half-plane (linprog); None if the kernel is empty."""
    xy = np.asarray(xy, dtype=np.float64)
    a = xy
    d = np.roll(xy, -1, axis=0) - xy
    n = np.stack([-d[:, 1], d[:, 0]], axis=1)  # inner normals of a CCW polygon
    nn = np.hypot(n[:, 0], n[:, 1])
    # n . x - r |n| >= n . a   <=>   -n . x + r |n| <= -n . a
    A = np.column_stack([-n, nn])
    res = linprog([0, 0, -1], A_ub=A, b_ub=-(n * a).sum(axis=1), bounds=[(None, None), (None, None), (0, None)])
    return res.x[2] if res.status == 0 else None


@pytest.fixture(scope="module")
def meshes():
    rng = np.random.default_rng(7)
    out = []
    for pts in (tg.uniform_points(rng, 400), tg.clustered_points(rng, 300)):
        out.append(lepp.mesh(tg.padded(lepp.Triangulation.from_points(pts))))
    poly = tg.star_polygon(rng, 60)
    out.append(lepp.mesh(tg.padded(lepp.Triangulation.from_arrays(poly, tg.ear_clipping(poly)))))
    return out


def test_metrics_on_meshes_against_references(meshes):
    for m in meshes:
        q = lepp.polygon_quality(m)
        assert len(q) == m.num_polygons
        assert_close(q.area, m.areas(), rtol=1e-9, atol=1e-15)
        for i, ids in enumerate(m):
            want = reference_metrics(m.points, ids)
            xy = m.points[ids]
            # float32 results: angles and edge ratios lose digits as diameter / shortest edge grows
            cond = np.ptp(xy, axis=0).max() / np.hypot(*(np.roll(xy, -1, axis=0) - xy).T).min()
            for k, v in want.items():
                got = getattr(q, k)[i]
                assert isclose(got, v, rtol=1e-8, atol=1e-9, ulps=4 * max(cond, 1.0)), (i, k, got, v)
            assert bool(q.convex[i]) == (want["num_reflex"] == 0)
        assert (q.num_reflex > 0).any() and q.convex.any()


def test_kernel_against_brute_force_and_linear_programming(meshes):
    checked_not_star = 0
    for m in meshes:
        q = lepp.polygon_quality(m)
        for i in np.flatnonzero(~q.convex):
            xy = m.points[m.polygon(i)]
            area = ref.shoelace(xy)
            assert np.isclose(q.kernel_ratio[i] * area, brute_force_kernel(xy), rtol=1e-7, atol=1e-12 * area)
            r = chebyshev_radius(xy)
            assert bool(q.star_shaped[i]) == (r is not None), i
            assert (q.kernel_ratio[i] > 0) == (r is not None and r > 1e-9 * np.sqrt(area))
            checked_not_star += r is None
    assert checked_not_star > 0  # the meshes do hold non-star-shaped polygons


def test_kernel_of_special_shapes_against_linear_programming():
    for name in ("L", "star", "comb", "straight"):
        xy = SHAPES[name]
        r = chebyshev_radius(xy)
        q = lepp.polygon_quality(*csr([xy]))
        assert bool(q.star_shaped[0]) == (r is not None)
        assert np.isclose(q.kernel_ratio[0] * ref.shoelace(xy), brute_force_kernel(xy), rtol=1e-9, atol=1e-12)
    # collinear edges (a straight vertex on a kernel edge) are one kernel edge, counted once
    L2 = np.array([[0, 0], [0.5, 0], [1, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2], [0, 1]], float)
    q = lepp.polygon_quality(*csr([L2]))
    assert np.isclose(q.kernel_ratio[0], 1 / 3, rtol=1e-9) and q.num_reflex[0] == 1 and q.max_angle[0] == 270
    # Z: kernel is the segment y = 1, 1 <= x <= 2 (LP radius 0)
    assert np.isclose(chebyshev_radius(SHAPES["Z"]), 0, atol=1e-9)


def test_kernel_areas_directly():
    pts, off, verts = csr([SHAPES["L"], SHAPES["comb"], SHAPES["square"]])
    area, nonempty = lepp.studies.kernel_areas(pts, off, verts)
    np.testing.assert_allclose(area, [1.0, 0.0, 4.0], atol=1e-9)
    np.testing.assert_array_equal(nonempty, [True, False, True])
    area, nonempty = lepp.studies.kernel_areas(pts, off, verts, which=np.array([2]))
    np.testing.assert_allclose(area, [4.0])
    assert lepp.studies.kernel_areas(pts, off, verts, which=np.zeros(0, int))[0].shape == (0,)


def test_large_polygons_and_summary():
    # a 200-gon (one bucket of size 256) and many small ones
    big = star(100, inner=0.9)
    rng = np.random.default_rng(0)
    small = [SHAPES["L"] + rng.random(2) * 10 for _ in range(50)]
    q = lepp.polygon_quality(*csr([big] + small))
    pentagon_like = brute_force_kernel(big) / ref.shoelace(big)
    assert np.isclose(q.kernel_ratio[0], pentagon_like, rtol=1e-7)
    np.testing.assert_allclose(q.kernel_ratio[1:], 1 / 3, rtol=1e-9)
    s = q.summary()
    assert list(s) == list(lepp.studies.METRICS)
    assert s["num_edges"] == {"min": 6.0, "mean": (200 + 50 * 6) / 51, "max": 200.0}
    assert np.isclose(s["star_shaped"]["mean"], 1.0)


def test_quality_input_checks():
    pts, off, verts = csr([SHAPES["L"]])
    with pytest.raises(ValueError, match="shape"):
        lepp.polygon_quality(pts[:, :1], off, verts)
    with pytest.raises(ValueError, match="offsets"):
        lepp.polygon_quality(pts, np.array([0, 2]), verts[:2])
    with pytest.raises(ValueError, match="out of range"):
        lepp.polygon_quality(pts, off, verts + 1)
    q = lepp.polygon_quality(pts, np.zeros(1, int), np.zeros(0, int))
    assert len(q) == 0 and np.isnan(q.summary()["area"]["mean"])


def test_text_report_and_histograms():
    names = list(SHAPES)
    q = lepp.polygon_quality(*csr([SHAPES[n] for n in names]))
    text = q.report()
    assert text.splitlines()[0] == f"{len(names)} polygons"
    row = next(line for line in text.splitlines() if line.startswith("num_edges"))
    np.testing.assert_allclose([float(x) for x in row.split()[1:]], [3, np.mean([len(SHAPES[n]) for n in names]), 12],
                               rtol=1e-5)
    hist = q.report(hist=True, bins=4, width=10).split("\n\n")
    assert len(hist) == 1 + len(lepp.studies.METRICS)
    for block in hist[1:]:
        lines = block.splitlines()
        assert sum(int(line.split()[-1]) for line in lines[1:]) == len(names), lines[0]
    convex = hist[1 + list(lepp.studies.METRICS).index("convex")].splitlines()
    assert [line.split()[0] for line in convex[1:]] == ["0", "1"] and int(convex[2].split()[-1]) == 3  # square, triangle, straight
    with pytest.raises(ValueError):
        q.report(hist=True, bins=0)


def test_lepp_quality_command(tmp_path, capsys):
    import json
    import os

    import matplotlib.pyplot as plt
    import triangle as tr

    from lepp.cli import main

    poly = os.path.join(os.path.dirname(tr.__file__), "data", "face.poly")
    png, js = tmp_path / "q.png", tmp_path / "q.json"
    assert main(["quality", poly, "--min-angle", "25", "--hist", "--bins", "5", "--plot", str(png),
                 "--metric", "isoperimetric", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    m, _ = lepp.mesh_domain(poly, min_angle=25)
    q = lepp.polygon_quality(m)
    assert out.splitlines()[0] == f"{m.num_polygons} polygons"
    assert "isoperimetric" in out and out.count("\n\n") == len(lepp.studies.METRICS)
    summary = json.loads(js.read_text())
    assert summary["polygons"] == m.num_polygons
    assert np.isclose(summary["kernel_ratio"]["mean"], q.kernel_ratio.mean())
    assert plt.imread(png)[..., :3].std() > 0.05
    # a polygon file: metrics from the file's polygons alone
    lepp.write_mesh(tmp_path / "m.off", m)
    assert main(["quality", str(tmp_path / "m.off"), "--json", str(js), "-q"]) == 0
    assert json.loads(js.read_text())["area"] == summary["area"]
    # bad input: one-line errors, exit status 2, no output file
    assert main(["quality", str(tmp_path / "m.off"), "--min-angle", "20"]) == 2
    assert main(["quality", str(tmp_path / "missing.off")]) == 2
    assert main(["quality", poly, "--bins", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("lepp: error:") == 3 and "apply to .poly input only" in err
