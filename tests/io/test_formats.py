"""File formats: VTU/VTK round trips through meshio, OFF and Triangle files in, per-polygon cell data.

Round trips are checked with meshio's own reader (not lepp's): the polygon
cells, put back in mesh order by the `polygon` cell data, must be the mesh's
polygons vertex for vertex, and the points the same float64 bits.
"""

import os

import meshio
import numpy as np
import pytest
import triangle as tr

import lepp
import lepp.io
import lepp.studies
import reference as ref
import triangulations as tg
from precision import assert_close

DATA = os.path.join(os.path.dirname(tr.__file__), "data")


@pytest.fixture(scope="module")
def la():
    d = lepp.triangulate_pslg(os.path.join(DATA, "la.poly"))
    return lepp.mesh(tg.padded(d.triangulation)), d


@pytest.fixture(scope="module")
def points_mesh():
    pts = tg.uniform_points(np.random.default_rng(5), 300)
    return lepp.mesh(tg.padded(lepp.Triangulation.from_points(pts)))


def meshio_polygons(path):
    """Polygons of a file read by meshio, in the order of its `polygon` cell data."""
    m = meshio.read(path)
    polys, ids, data = [], [], {}
    for i, c in enumerate(m.cells):
        assert c.type == "polygon"
        polys += list(c.data)
        ids += list(m.cell_data["polygon"][i])
    order = np.argsort(ids)
    for k, v in m.cell_data.items():
        data[k] = np.concatenate(v)[order]
    return m.points, [polys[i] for i in order], data


@pytest.mark.parametrize("ext", ["vtu", "vtk"])
def test_round_trip_through_meshio(la, tmp_path, ext):
    m, d = la
    path = tmp_path / f"la.{ext}"
    lepp.write_mesh(path, m, domain=d)
    pts, polys, data = meshio_polygons(path)
    assert np.array_equal(pts[:, :2], m.points) and not pts[:, 2].any()
    assert len(polys) == m.num_polygons
    for p, q in zip(polys, m):
        assert np.array_equal(p, q)
    np.testing.assert_array_equal(data["polygon"], np.arange(m.num_polygons))
    # cell data against independent values
    T = d.triangulation.num_triangles
    pot = m.polygon_of_triangle[:T]
    assert_close(data["area"], [ref.shoelace(m.points[p]) for p in m], rtol=1e-9)
    np.testing.assert_array_equal(data["num_edges"], m.sizes)
    np.testing.assert_array_equal(data["tips_repaired"], m.tips_per_polygon)
    region = np.zeros(m.num_polygons, int)
    region[pot] = m.region_of_triangle[:T]
    np.testing.assert_array_equal(data["region"], region)
    attr = np.zeros(m.num_polygons)
    attr[pot] = d.attributes
    np.testing.assert_array_equal(data["attribute"], attr)
    q = lepp.polygon_quality(m)
    for k in lepp.studies.METRICS:
        assert_close(getattr(q, k), data[k])  # (float32 with x64 off)
    # and lepp's reader gives the same, in order
    back = lepp.read_polygons(path)
    assert np.array_equal(back.offsets, m.offsets) and np.array_equal(back.vertices, m.vertices)
    assert np.array_equal(back.points, m.points)
    np.testing.assert_allclose(back.cell_data["area"], data["area"])
    np.testing.assert_allclose(back.areas(), m.areas(), rtol=1e-12)


def test_triangle_cells_and_extra_cell_data(points_mesh, tmp_path):
    m = points_mesh
    extra = {"score": np.arange(m.num_polygons) * 0.5}
    lepp.write_mesh(tmp_path / "t.vtu", m, cells="triangle", cell_data=extra)
    r = meshio.read(tmp_path / "t.vtu")
    tri = m.triangulation
    valid = np.asarray(tri.valid)
    assert [c.type for c in r.cells] == ["triangle"]
    np.testing.assert_array_equal(r.cells[0].data, np.asarray(tri.triangles)[valid])
    pot = m.polygon_of_triangle[valid]
    np.testing.assert_array_equal(r.cell_data["polygon"][0], pot)
    np.testing.assert_array_equal(r.cell_data["score"][0], extra["score"][pot])
    t = lepp.read_triangulation(tmp_path / "t.vtu")
    np.testing.assert_array_equal(t.triangles, np.asarray(tri.triangles)[valid])
    with pytest.raises(ValueError, match="rows"):
        lepp.write_mesh(tmp_path / "x.vtu", m, cell_data={"bad": np.zeros(3)})


def test_off_and_unknown_formats(points_mesh, tmp_path):
    m = points_mesh
    lepp.write_mesh(tmp_path / "m.off", m)
    back = lepp.read_polygons(tmp_path / "m.off")
    assert np.array_equal(back.vertices, m.vertices) and np.array_equal(back.offsets, m.offsets)
    assert back.cell_data == {}
    # polygons read from OFF plot and score like the mesh
    q0, q1 = lepp.polygon_quality(m), lepp.polygon_quality(back)
    np.testing.assert_allclose(q0.kernel_ratio, q1.kernel_ratio)
    with pytest.raises(ValueError, match="does not write '.unknown' meshes"):
        lepp.write_mesh(tmp_path / "m.unknown", m)
    with pytest.raises(ValueError, match="cells must be"):
        lepp.write_mesh(tmp_path / "m.vtu", m, cells="quads")
    with pytest.raises(ValueError, match="needs a PolygonMesh"):
        lepp.write_mesh(tmp_path / "m.vtu", back, cells="triangle")
    with pytest.raises(FileNotFoundError, match="missing.vtu"):
        lepp.read_polygons(tmp_path / "missing.vtu")


def test_polygons_without_triangulation_write_quality_only(points_mesh, tmp_path):
    m = points_mesh
    lepp.write_mesh(tmp_path / "m.off", m)
    back = lepp.read_polygons(tmp_path / "m.off")
    lepp.write_mesh(tmp_path / "b.vtu", back)
    _, polys, data = meshio_polygons(tmp_path / "b.vtu")
    assert "region" not in data and "area" in data
    assert all(np.array_equal(p, q) for p, q in zip(polys, m))


def write_off_triangles(path, pts, tris):
    with open(path, "w") as f:
        f.write(f"OFF\n# a comment\n{len(pts)} {len(tris)} 0\n")
        for x, y in pts:
            f.write(f"{x:.17g} {y:.17g} 0\n")
        for t in tris:
            f.write(f"3 {t[0]} {t[1]} {t[2]}\n")


def test_read_off_triangulation(tmp_path):
    pts = tg.uniform_points(np.random.default_rng(1), 50)
    p, t = tg.delaunay(pts)
    t = t[:, ::-1]  # clockwise on purpose: the reader orients them
    write_off_triangles(tmp_path / "t.off", p, t)
    tri = lepp.read_triangulation(tmp_path / "t.off")
    want = lepp.Triangulation.from_arrays(p, t)
    np.testing.assert_array_equal(tri.points, want.points)
    np.testing.assert_array_equal(tri.triangles, want.triangles)
    np.testing.assert_array_equal(tri.twins, ref_twins(want.triangles))
    with open(tmp_path / "q.off", "w") as f:
        f.write("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    with pytest.raises(ValueError, match="holds a polygon mesh"):
        lepp.read_triangulation(tmp_path / "q.off")


def ref_twins(triangles):
    tw = ref.twins(np.asarray(triangles))
    nh = 3 * len(triangles)
    return np.array([nh if g is None else g for g in tw])


def test_read_triangle_files(tmp_path):
    # Triangle's own sample output files, and files written here with 1-based ids and .neigh
    t = lepp.read_triangulation(os.path.join(DATA, "A.1.node"))
    data = tr.load(DATA, "A.1")
    np.testing.assert_array_equal(t.points, data["vertices"])
    assert t.num_triangles == len(data["triangles"])
    pts = tg.uniform_points(np.random.default_rng(2), 30)
    out = tr.triangulate({"vertices": pts}, "nQ")
    base = tmp_path / "d"
    with open(f"{base}.node", "w") as f:
        f.write(f"{len(pts)} 2 0 0\n" + "".join(f"{i + 1} {x:.17g} {y:.17g}\n" for i, (x, y) in enumerate(pts)))
    with open(f"{base}.ele", "w") as f:
        f.write(f"{len(out['triangles'])} 3 0\n" + "".join(f"{i + 1} {a + 1} {b + 1} {c + 1}\n" for i, (a, b, c) in enumerate(out["triangles"])))
    with open(f"{base}.neigh", "w") as f:
        f.write(f"{len(out['triangles'])} 3\n" + "".join(f"{i + 1} {a + 1} {b + 1} {c + 1}\n" for i, (a, b, c) in enumerate(np.where(out["neighbors"] < 0, -2, out["neighbors"]))))
    for path in (f"{base}.node", f"{base}.ele"):
        t = lepp.read_triangulation(path)
        np.testing.assert_array_equal(t.points, pts)
        np.testing.assert_array_equal(t.twins, ref_twins(t.triangles))


def test_read_triangulation_rejects_other_cells(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    meshio.write_points_cells(tmp_path / "q.vtu", pts, [("quad", np.array([[0, 1, 2, 3]]))])
    with pytest.raises(ValueError, match="quad"):
        lepp.read_triangulation(tmp_path / "q.vtu")
    pts[2, 2] = 1.0
    meshio.write_points_cells(tmp_path / "z.vtu", pts, [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))])
    with pytest.raises(ValueError, match="non-zero z"):
        lepp.read_triangulation(tmp_path / "z.vtu")
    # quads are polygons for read_polygons
    meshio.write_points_cells(tmp_path / "q2.vtu", pts * [1, 1, 0], [("quad", np.array([[0, 1, 2, 3]]))])
    p = lepp.read_polygons(tmp_path / "q2.vtu")
    np.testing.assert_array_equal(p.offsets, [0, 4])


def test_load_mesh_by_extension(points_mesh, tmp_path):
    m = points_mesh
    pts = m.points[:300]  # without the padding points
    np.save(tmp_path / "p.npy", pts)
    np.savetxt(tmp_path / "p.txt", pts, fmt="%.17g")
    for name in ("p.npy", "p.txt"):
        got, dom = lepp.io.load_mesh(tmp_path / name)
        assert dom is None and isinstance(got, lepp.PolygonMesh)
        assert np.array_equal(got.vertices, lepp.mesh(pts).vertices)
    lepp.write_mesh(tmp_path / "m.vtu", m)
    got, _ = lepp.io.load_mesh(tmp_path / "m.vtu")
    assert isinstance(got, lepp.io.Polygons) and np.array_equal(got.vertices, m.vertices)
    got, dom = lepp.io.load_mesh(os.path.join(DATA, "face.poly"), min_angle=20)
    assert isinstance(dom, lepp.io.Domain) and "q20" in dom.switches and got.num_polygons > 15
    got, _ = lepp.io.load_mesh(os.path.join(DATA, "A.1.ele"))
    assert got.triangulation.num_triangles == len(tr.load(DATA, "A.1")["triangles"])
    with pytest.raises(ValueError, match="apply to .poly input only"):
        lepp.io.load_mesh(tmp_path / "p.npy", min_angle=20)
