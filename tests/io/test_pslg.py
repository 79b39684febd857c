"""PSLG domains: `.poly` reading, Triangle switches, constrained segments, polygon meshes of domains.

Every mesh is checked against references that do not use lepp's reader or
switches: the domain's area and its point membership come from a plain
Triangle `p` triangulation of `triangle.get_data(name)` (the loader of the
`triangle` package), the segments from the PSLG itself (every output vertex
lying on an input segment is found geometrically), and the polygons through
`reference.polygon_mesh_violations` (simplicity, orientation, exact cover by
ray-crossing point-in-polygon tests, k - 2 triangles per k-gon, no tip left).
Triangulations are padded to power-of-two buckets so the pipeline compiles
once per bucket.
"""

import functools
import os

import numpy as np
import pytest
import triangle as tr

import lepp
import lepp.io
import reference as ref
import triangulations as tg

DATA = os.path.join(os.path.dirname(tr.__file__), "data")
SAMPLES = ["A", "box", "double_hex", "double_hex2", "double_hex3", "face", "la", "square_circle_hole"]
HULL = {"box"}  # box.poly segments only part of its outer boundary: triangulate its convex hull
OPTIONS = {
    "cdt": {},
    "quality": {"min_angle": 30},
    "conforming": {"conforming": True, "min_angle": 25},
}


def mesh_of(domain: lepp.io.Domain, repair="max-area") -> lepp.PolygonMesh:
    return lepp.mesh(tg.padded(domain.triangulation), repair=repair)


@functools.lru_cache(maxsize=None)
def sample(name: str, option: str):
    d = lepp.triangulate_pslg(os.path.join(DATA, name + ".poly"), convex_hull=name in HULL, **OPTIONS[option])
    return d, mesh_of(d)


def reference_domain(name: str):
    """Plain Triangle triangulation of the sample (the package's own loader): `(points, triangles, attributes)`."""
    data = tr.get_data(name)
    if "regions" in data:  # the package loader reads `x y a` region lines as area a, Triangle's C as attribute a
        reg = data["regions"].copy()
        reg[:, 2] = reg[:, 3]
        data = dict(data, regions=reg)
    out = tr.triangulate(data, "pA" + ("c" if name in HULL else ""))
    attr = out.get("triangle_attributes", np.zeros((len(out["triangles"]), 1)))[:, 0]
    return out["vertices"], out["triangles"], attr


def locate(points, triangles, query):
    """Triangle of `(points, triangles)` containing each query point, -1 outside (matplotlib's trapezoid map)."""
    import matplotlib.tri as mtri

    t = mtri.Triangulation(points[:, 0], points[:, 1], triangles)
    return np.asarray(t.get_trifinder()(query[:, 0], query[:, 1]))


def polygon_edge_set(m) -> set:
    v = m.vertices
    nxt = np.arange(v.size) + 1
    nxt[m.offsets[1:] - 1] = m.offsets[:-1]
    return {(min(a, b), max(a, b)) for a, b in zip(v.tolist(), v[nxt].tolist())}


def segment_violations(pslg: lepp.PSLG, points: np.ndarray, edges: set) -> list:
    """Input segments that are not unions of polygon edges (geometric search for the vertices on them)."""
    bad = []
    pts = np.asarray(points, dtype=np.float64)
    scale = float(np.abs(pts).max()) or 1.0
    for s, (i, j) in enumerate(pslg.segments.tolist()):
        a, b = pts[i], pts[j]
        d = b - a
        t = ((pts - a) @ d) / (d @ d)
        dist = np.abs(ref.orient(a, b, pts)) / np.hypot(*d)
        on = np.flatnonzero((dist <= 1e-9 * scale) & (t >= -1e-12) & (t <= 1 + 1e-12))
        chain = on[np.argsort(t[on])]
        if chain[0] != i or chain[-1] != j:
            bad.append(f"segment {s}: ends not found on it")
            continue
        missing = [(int(x), int(y)) for x, y in zip(chain[:-1], chain[1:]) if (min(x, y), max(x, y)) not in edges]
        if missing:
            bad.append(f"segment {s} = {(i, j)}: pieces {missing[:3]} are not polygon edges")
    return bad


def check_domain_mesh(d: lepp.io.Domain, m: lepp.PolygonMesh, area: float, inside=None):
    """The invariants of a domain's polygon mesh; `area`: the domain's area from an independent source."""
    tri = d.triangulation
    pts = np.asarray(tri.points, dtype=np.float64)
    tris = np.asarray(tri.triangles)
    assert ref.polygon_mesh_violations(m, pts, tris, repaired=True) == []
    areas = np.array([ref.shoelace(pts[p]) for p in m])
    assert (areas > 0).all()
    assert np.isclose(areas.sum(), area, rtol=1e-10), (areas.sum(), area)
    assert segment_violations(d.pslg, pts, polygon_edge_set(m)) == []
    # Triangle's own output segments too (after Steiner points), as polygon edges
    edges = polygon_edge_set(m)
    assert all((min(a, b), max(a, b)) in edges for a, b in d.segments.tolist())
    # polygons never mix attributes
    pot = m.polygon_of_triangle[: tri.num_triangles]
    per_poly = np.unique(np.stack([pot, d.attributes]), axis=1)
    assert per_poly.shape[1] == m.num_polygons
    if inside is not None:
        cent = pts[tris].mean(axis=1)
        assert inside(cent).all()


@pytest.mark.parametrize("option", list(OPTIONS))
@pytest.mark.parametrize("name", SAMPLES)
def test_sample_domains(name, option):
    d, m = sample(name, option)
    rp, rt, rattr = reference_domain(name)
    x = rp[rt]
    ref_area = 0.5 * np.abs(ref.orient(x[:, 0], x[:, 1], x[:, 2])).sum()
    check_domain_mesh(d, m, ref_area, inside=lambda q: locate(rp, rt, q) >= 0)
    # every triangle's attribute is the one of the reference region it lies in
    pts = np.asarray(d.triangulation.points)
    cent = pts[np.asarray(d.triangulation.triangles)].mean(axis=1)
    np.testing.assert_array_equal(d.attributes, rattr[locate(rp, rt, cent)])


def test_sample_attributes_give_separate_polygons():
    d, m = sample("la", "cdt")
    assert np.unique(d.attributes).size == 6  # 0 (no region point), 0.05, 0.2, 0.4, 0.8, 3
    attr = d.polygon_attributes(m)
    assert set(np.unique(attr).tolist()) == set(np.unique(d.attributes).tolist())
    # interfaces between attributes are constrained half-edges
    tri = d.triangulation
    tw = np.asarray(tri.twins)
    h = np.flatnonzero(tw < tw.size)
    diff = h[d.attributes[h // 3] != d.attributes[tw[h] // 3]]
    assert diff.size and np.asarray(tri.constrained)[diff].all()


@pytest.mark.parametrize("name", SAMPLES)
def test_read_poly_matches_the_triangle_loader(name, tmp_path):
    p = lepp.read_poly(os.path.join(DATA, name + ".poly"))
    data = tr.get_data(name)
    np.testing.assert_array_equal(p.vertices, data["vertices"])
    np.testing.assert_array_equal(p.segments, data["segments"])
    np.testing.assert_array_equal(p.holes, data.get("holes", np.zeros((0, 2))))
    if "segment_markers" in data:
        np.testing.assert_array_equal(p.segment_markers, data["segment_markers"][:, 0])
    if "regions" in data:
        np.testing.assert_array_equal(p.regions[:, [0, 1, 3]], data["regions"][:, [0, 1, 3]])
        np.testing.assert_array_equal(p.regions[:, 2], p.regions[:, 3])  # Triangle: attribute and area
    else:
        assert p.regions.shape == (0, 4)
    lepp.io.write_poly(tmp_path / "x.poly", p)
    q = lepp.read_poly(tmp_path / "x.poly")
    for f in ("vertices", "segments", "holes", "regions", "vertex_markers", "segment_markers"):
        np.testing.assert_array_equal(getattr(q, f), getattr(p, f))


def test_read_poly_formats(tmp_path):
    # 1-based numbering, comments, no markers, vertices from the .node beside it, 5-field regions
    (tmp_path / "sq.node").write_text("4 2 0 0\n1 0 0\n2 2 0\n3 2 2\n4 0 2\n")
    (tmp_path / "sq.poly").write_text(
        "# square, vertices in sq.node\n0 2 0 0\n4 0\n1 1 2\n2 2 3 # right\n3 3 4\n4 4 1\n\n0\n1\n1 1 1 7 0.25\n"
    )
    p = lepp.read_poly(tmp_path / "sq.poly")
    np.testing.assert_array_equal(p.segments, [[0, 1], [1, 2], [2, 3], [3, 0]])
    np.testing.assert_array_equal(p.regions, [[1, 1, 7, 0.25]])
    d = lepp.triangulate_pslg(p)
    assert (d.attributes == 7).all()
    assert np.asarray(d.triangulation.triangles).shape[0] >= 16  # regional area 0.25 on an area-4 square
    for bad, msg in [
        ("4 3 0 0\n", "dimension"),
        ("3 2 0 0\n1 0 0\n2 1 0\n", "bad.poly: after line 3: expected 3 vertices, found 2 lines$"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 9\n0\n", r"bad.poly: line 6: vertex index 9 out of range 1\.\.3$"),
        ("3 2 0 0\n1 0 0\n2 1 0\n5 0 1\n2 0\n1 1 2\n# c\n2 2 3\n0\n",  # (numbers 1, 2, 5: not contiguous)
         r"bad.poly: line 8: vertex 3 is not among the vertex numbers$"),
        ("3 2 0 0\n1 0 0\n2 1 0\n# c\n\n3 0 x\n0 0\n", "bad.poly: line 6: not a number: 'x'$"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\nfour 0\n", "bad.poly: line 5: not a number: 'four'$"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0\n", "bad.poly: line 4: 2 fields, but vertices need at least 3$"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n0\n5 5\n", "bad.poly: line 8: 1 unexpected trailing lines$"),
    ]:
        (tmp_path / "bad.poly").write_text(bad)
        with pytest.raises(ValueError, match=msg):
            lepp.read_poly(tmp_path / "bad.poly")
    with pytest.raises(FileNotFoundError):  # as `open` raises it
        lepp.read_poly(tmp_path / "missing.poly")
    with pytest.raises(IsADirectoryError):
        lepp.triangulate_pslg(tmp_path)
    (tmp_path / "empty.poly").write_text("0 2 0 0\n0 0\n")
    with pytest.raises(ValueError, match="no .* vertices|lists no vertices"):
        lepp.read_poly(tmp_path / "empty.poly")


# -- generated domains --------------------------------------------------------------


def loop(points: np.ndarray, start: int) -> np.ndarray:
    n = len(points)
    i = np.arange(n)
    return np.stack([start + i, start + (i + 1) % n], axis=1)


def square(c, h):
    return np.array([[c[0] - h, c[1] - h], [c[0] + h, c[1] - h], [c[0] + h, c[1] + h], [c[0] - h, c[1] + h]])


def polygon_with_holes(rng, n_outer=24, n_holes=3):
    """A random star-shaped polygon with small square holes: `(pslg dict, exact area)`."""
    outer = tg.star_polygon(rng, n_outer, irregularity=0.3)  # radii in [0.7, 1]: holes near 0 fit
    verts, segs, holes = [outer], [loop(outer, 0)], []
    area = ref.shoelace(outer)
    centres = [(-0.3, 0.0), (0.3, 0.05), (0.0, -0.3)][:n_holes]
    for c in centres:
        h = 0.05 + 0.05 * rng.random()
        sq = square(c, h)
        segs.append(loop(sq, sum(len(v) for v in verts)))
        verts.append(sq)
        holes.append(c)
        area -= 4 * h * h
    return {"vertices": np.concatenate(verts), "segments": np.concatenate(segs), "holes": np.array(holes)}, area


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("option", ["cdt", "quality", "conforming"])
def test_generated_polygons_with_holes(seed, option):
    dom, area = polygon_with_holes(np.random.default_rng(seed))
    opts = dict(OPTIONS[option])
    if option == "quality":
        opts["max_area"] = 0.01
    d = lepp.triangulate_pslg(dom, **opts)
    m = mesh_of(d)
    outer = dom["vertices"][:24]
    holes = [dom["vertices"][24 + 4 * k : 28 + 4 * k] for k in range(3)]

    def inside(q):
        ok = ref.points_in_polygon(q, outer)
        for h in holes:
            ok &= ~ref.points_in_polygon(q, h)
        return ok

    check_domain_mesh(d, m, area, inside)
    if option == "quality":
        x = np.asarray(d.triangulation.points)[np.asarray(d.triangulation.triangles)]
        tri_area = 0.5 * ref.orient(x[:, 0], x[:, 1], x[:, 2])
        assert tri_area.max() <= 0.01 * (1 + 1e-9)


def test_interface_regions_never_merge():
    # unit square split by a zig-zag interface loop (an inner region with attribute 2)
    outer = square((0.5, 0.5), 0.5)
    ang = np.linspace(0, 2 * np.pi, 13)[:-1]
    r = 0.25 + 0.08 * (np.arange(12) % 2)
    inner = np.stack([0.5 + r * np.cos(ang), 0.5 + r * np.sin(ang)], axis=1)
    dom = {
        "vertices": np.concatenate([outer, inner]),
        "segments": np.concatenate([loop(outer, 0), loop(inner, 4)]),
        "regions": np.array([[0.5, 0.5, 2.0, 0.0], [0.05, 0.05, 1.0, 0.0]]),
    }
    for opts in ({}, {"min_angle": 28, "max_area": 0.002}):
        d = lepp.triangulate_pslg(dom, **opts)
        m = mesh_of(d)

        def inside(q):
            return np.all((q > 0) & (q < 1), axis=1)

        check_domain_mesh(d, m, 1.0, inside)
        cent = np.asarray(d.triangulation.points)[np.asarray(d.triangulation.triangles)].mean(axis=1)
        np.testing.assert_array_equal(d.attributes, np.where(ref.points_in_polygon(cent, inner), 2.0, 1.0))
        attr = d.polygon_attributes(m)
        inner_area = m.areas()[attr == 2].sum()
        assert np.isclose(inner_area, ref.shoelace(inner), rtol=1e-10)


def test_interface_without_attributes_is_still_respected():
    # the same loop without regions: still a constrained segment loop, polygons do not cross it
    outer = square((0.5, 0.5), 0.5)
    ang = np.linspace(0, 2 * np.pi, 9)[:-1]
    inner = np.stack([0.5 + 0.3 * np.cos(ang), 0.5 + 0.3 * np.sin(ang)], axis=1)
    dom = {"vertices": np.concatenate([outer, inner]), "segments": np.concatenate([loop(outer, 0), loop(inner, 4)])}
    d = lepp.triangulate_pslg(dom, max_area=0.003)
    m = mesh_of(d)
    check_domain_mesh(d, m, 1.0)
    inside_area = sum(a for a, p in zip(m.areas(), m) if ref.points_in_polygon(d.triangulation.points[p].mean(axis=0)[None], inner)[0])
    assert np.isclose(inside_area, ref.shoelace(inner), rtol=1e-10)


def test_slit_segment_inside_the_domain():
    # a dangling segment (a crack) with a free end inside the square: a barrier for the regions
    outer = square((0.5, 0.5), 0.5)
    slit = np.array([[0.0, 0.5], [0.3, 0.5], [0.6, 0.5]])
    verts = np.concatenate([outer, slit[1:]])
    segs = np.concatenate([loop(outer, 0), [[4, 5]]])
    verts = np.concatenate([verts, [[0.0, 0.5]]])
    # split the left side at (0, 0.5) so the slit starts on the boundary
    segs = np.array([[0, 1], [1, 2], [2, 3], [3, 6], [6, 0], [6, 4], [4, 5]])
    for opts in ({}, {"min_angle": 25, "max_area": 0.005}):
        d = lepp.triangulate_pslg({"vertices": verts, "segments": segs}, **opts)
        m = mesh_of(d)
        check_domain_mesh(d, m, 1.0)


def test_triangulate_input_checks(tmp_path):
    sq = square((0, 0), 1)
    seg = loop(sq, 0)
    d1 = lepp.triangulate_pslg({"vertices": sq, "segments": seg})
    d2 = lepp.triangulate_pslg(lepp.PSLG.from_arrays(sq, seg))
    np.testing.assert_array_equal(d1.triangulation.triangles, d2.triangulation.triangles)
    assert np.isclose(d1.area(), 4.0)
    assert d1.triangulation.constrained.sum() == 4  # the 4 boundary half-edges
    bad = [
        (dict(vertices=sq[:2]), "at least 3"),
        (dict(vertices=np.c_[sq, sq[:, 0]]), r"shape \(V, 2\)"),
        (dict(vertices=np.where(sq == 1, np.nan, sq)), "non-finite"),
        (dict(vertices=sq, segments=[[0, 4]]), "out of range"),
        (dict(vertices=sq, segments=[[1, 1]]), "zero length"),
        (dict(vertices=sq, segments=[[0.5, 1]]), "integer"),
        (dict(vertices=sq, segments=seg, holes=[[0, 0, 0]]), "holes"),
        (dict(vertices=sq, segments=seg, regions=[[0, 0]]), "regions"),
    ]
    for kwargs, msg in bad:
        with pytest.raises(ValueError, match=msg):
            lepp.PSLG.from_arrays(**kwargs)
    with pytest.raises(ValueError, match="unknown PSLG keys"):
        lepp.triangulate_pslg({"vertices": sq, "segment": seg})
    with pytest.raises(ValueError, match="min_angle"):
        lepp.triangulate_pslg({"vertices": sq, "segments": seg}, min_angle=40)
    with pytest.raises(ValueError, match="max_area"):
        lepp.triangulate_pslg({"vertices": sq, "segments": seg}, max_area=-1)
    with pytest.raises(ValueError, match="set by lepp"):
        lepp.triangulate_pslg({"vertices": sq, "segments": seg}, switches="Q")
    with pytest.raises(ValueError, match="convex_hull=True"):
        lepp.triangulate_pslg(os.path.join(DATA, "box.poly"))
    # a hole around everything: nothing left
    with pytest.raises(ValueError, match="no triangles"):
        lepp.triangulate_pslg({"vertices": sq, "segments": seg, "holes": [[0, 0]]})


def test_points_only_pslg_is_the_convex_hull_delaunay():
    pts = tg.uniform_points(np.random.default_rng(3), 40)
    d = lepp.triangulate_pslg({"vertices": pts}, convex_hull=True)
    from scipy.spatial import ConvexHull

    assert np.isclose(d.area(), ConvexHull(pts).volume, rtol=1e-12)
    m = mesh_of(d)
    assert ref.polygon_mesh_violations(m, d.triangulation.points, d.triangulation.triangles, repaired=True) == []


def test_mesh_domain_returns_mesh_and_domain():
    m, d = lepp.mesh_domain(os.path.join(DATA, "face.poly"), min_angle=20)
    assert isinstance(d, lepp.io.Domain) and "q20" in d.switches
    assert np.isclose(m.areas().sum(), d.area(), rtol=1e-12)
    m2, d2 = lepp.mesh_domain(d)
    assert d2 is d and np.array_equal(m2.vertices, m.vertices)


def test_lepp_mesh_command_on_poly_files(tmp_path, capsys):
    import meshio

    from lepp.cli import main

    poly = os.path.join(DATA, "la.poly")
    assert main(["mesh", poly, "-o", str(tmp_path / "la.off"), "-q"]) == 0
    p = lepp.read_polygons(tmp_path / "la.off")
    d, m = sample("la", "cdt")
    assert p.num_polygons == m.num_polygons
    np.testing.assert_allclose(p.areas().sum(), d.area(), rtol=1e-12)
    assert main(["mesh", poly, "-o", str(tmp_path / "la.vtu"), "--min-angle", "30", "-q"]) == 0
    r = meshio.read(tmp_path / "la.vtu")
    d30, m30 = sample("la", "quality")
    assert sum(len(c.data) for c in r.cells) == m30.num_polygons
    np.testing.assert_array_equal(np.unique(np.concatenate(r.cell_data["attribute"])), np.unique(d30.attributes))
    # box.poly needs --convex-hull; options without a .poly input are an error
    assert main(["mesh", os.path.join(DATA, "box.poly"), "-o", str(tmp_path / "box.off")]) == 2
    assert main(["mesh", os.path.join(DATA, "box.poly"), "-o", str(tmp_path / "box.off"), "--convex-hull", "-q"]) == 0
    np.savetxt(tmp_path / "p.txt", np.random.default_rng(0).random((20, 2)))
    assert main(["mesh", str(tmp_path / "p.txt"), "-o", str(tmp_path / "p.off"), "--max-area", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "--convex-hull" in err and "apply to .poly input only" in err


def test_area_constraints_this_machine_cannot_hold_are_refused_before_triangle_runs():
    """A far vertex or a tiny area would have Triangle refine until the memory runs out (the command's fuzz
    test once drew a vertex at 1e11 beside a region of maximum area 0.05)."""
    square = {"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]], "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}
    far = dict(square, vertices=[[0, 0], [99999999999, 0], [1, 1], [0, 1]], regions=[[0.2, 0.2, 3, 0.05]])
    for domain, options in ((square, {"max_area": 1e-14}), (dict(square, regions=[[0.5, 0.5, 1, 1e-14]]), {}),
                            (far, {})):
        with pytest.raises(ValueError, match=r"^area constraints: \S+ points need more than .* of memory"):
            lepp.io.triangulate_pslg(domain, **options)
    # a region's own constraint applies only there: a tiny region with a tiny area is fine
    hole_sized = dict(square, vertices=square["vertices"] + [[0.5, 0.5], [0.5 + 1e-5, 0.5], [0.5, 0.5 + 1e-5]],
                      segments=square["segments"] + [[4, 5], [5, 6], [6, 4]],
                      regions=[[0.5 + 2e-6, 0.5 + 2e-6, 1, 1e-14], [0.9, 0.9, 2, 0]])
    d = lepp.io.triangulate_pslg(hole_sized, max_area=0.01)
    assert d.triangulation.num_triangles > 100
