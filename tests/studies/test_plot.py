"""plot_mesh: what is drawn, checked against the mesh through matplotlib's collections.

The polygon collection must hold exactly the mesh polygons; the edge layers
(triangulation, region frontier, barrier, repair cuts) the edges counted here
from the triangles with plain Python; neighbour colours must differ across
every shared edge (adjacency found here from the vertex lists).
"""

import os

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import triangle as tr  # noqa: E402
from matplotlib.collections import LineCollection, PathCollection, PolyCollection  # noqa: E402

import lepp  # noqa: E402
import lepp.studies  # noqa: E402
import reference as ref  # noqa: E402
import triangulations as tg  # noqa: E402

DATA = os.path.join(os.path.dirname(tr.__file__), "data")


@pytest.fixture(scope="module")
def mesh():
    # enough points for barrier edges and repairs
    pts = tg.uniform_points(np.random.default_rng(11), 400)
    m = lepp.mesh(tg.padded(lepp.Triangulation.from_points(pts)))
    assert m.num_tips > 0
    return m


def collections(ax):
    polys = [c for c in ax.collections if isinstance(c, PolyCollection)]
    lines = [c for c in ax.collections if isinstance(c, LineCollection)]
    dots = [c for c in ax.collections if isinstance(c, PathCollection)]
    return polys, lines, dots


def edge_counts(m):
    """Undirected edges of the real triangles: interior non-frontier, region frontier (non-barrier), barrier, cut."""
    T = int(np.asarray(m.triangulation.valid).sum())
    tris = np.asarray(m.triangulation.triangles)[:T]
    region_fr = ref.is_frontier_label(m.labels[: 3 * T])
    final = m.frontier[: 3 * T]
    reg = m.region_of_triangle[:T]
    counts = {"triangulation": 0, "frontier": 0, "barrier": 0, "repairs": 0}
    for key, hs in ref.undirected_edges(tris).items():
        h = hs[0]
        if not final[h]:
            counts["triangulation"] += 1
        if region_fr[h]:
            barrier = len(hs) == 2 and reg[hs[0] // 3] == reg[hs[1] // 3]
            counts["barrier" if barrier else "frontier"] += 1
        elif final[h]:
            counts["repairs"] += 1
    return counts


def test_polygons_drawn_are_the_mesh(mesh):
    fig, ax = plt.subplots()
    assert lepp.plot_mesh(mesh, ax) is ax
    polys, lines, dots = collections(ax)
    assert len(polys) == 1 and not lines and not dots
    paths = polys[0].get_paths()
    assert len(paths) == mesh.num_polygons
    for p, ids in zip(paths, mesh):
        v = p.vertices
        if len(v) == len(ids) + 1:  # closed path
            v = v[:-1]
        np.testing.assert_allclose(v, mesh.points[ids])
    plt.close(fig)


def test_layers_hold_the_right_edges(mesh):
    fig, ax = plt.subplots()
    lepp.plot_mesh(mesh, ax, show_triangulation=True, show_frontier=True, show_repairs=True, show_tips=True,
                   show_vertices=True)
    polys, lines, dots = collections(ax)
    want = edge_counts(mesh)
    assert [len(c.get_segments()) for c in lines] == [want["triangulation"], want["frontier"], want["barrier"],
                                                     want["repairs"]]
    assert want["barrier"] > 0 and want["repairs"] > 0
    verts, tips = dots
    np.testing.assert_allclose(verts.get_offsets(), mesh.points)
    np.testing.assert_allclose(tips.get_offsets(), mesh.points[mesh.tips])
    plt.close(fig)


def test_neighbour_colours_differ_across_shared_edges(mesh):
    fig, ax = plt.subplots()
    lepp.plot_mesh(mesh, ax, color="neighbours")
    faces = collections(ax)[0][0].get_facecolors()
    assert len(faces) == mesh.num_polygons
    owner = {}
    for i, ids in enumerate(mesh):
        for a, b in zip(ids, np.roll(ids, -1)):
            owner.setdefault((min(a, b), max(a, b)), []).append(i)
    pairs = [v for v in owner.values() if len(v) == 2]
    assert pairs
    for i, j in pairs:
        assert not np.allclose(faces[i], faces[j]), (i, j)
    assert len({tuple(f) for f in faces}) <= 8
    plt.close(fig)


def test_colour_by_values_and_errors(mesh):
    fig, ax = plt.subplots()
    q = lepp.polygon_quality(mesh)
    vals = q.isoperimetric.copy()
    vals[0] = np.nan
    lepp.plot_mesh(mesh, ax, color=vals, colorbar="isoperimetric", cmap="magma")
    coll = collections(ax)[0][0]
    np.testing.assert_allclose(np.ma.filled(coll.get_array(), np.nan)[1:], vals[1:])
    assert np.ma.is_masked(coll.get_array()[0])
    assert coll.get_clim() == (np.nanmin(vals), np.nanmax(vals))
    assert len(fig.axes) == 2  # the colour bar
    rgb = np.tile([0.2, 0.4, 0.6], (mesh.num_polygons, 1))
    lepp.plot_mesh(mesh, ax, color=rgb)
    with pytest.raises(ValueError, match="color array"):
        lepp.plot_mesh(mesh, ax, color=np.zeros(3))
    with pytest.raises(ValueError, match="neighbours"):
        lepp.plot_mesh(mesh, ax, color="rainbow")
    plt.close(fig)


def test_polygons_from_a_file_plot_without_triangulation(mesh, tmp_path):
    lepp.write_mesh(tmp_path / "m.off", mesh)
    p = lepp.read_polygons(tmp_path / "m.off")
    fig, ax = plt.subplots()
    lepp.plot_mesh(p, ax, color="neighbours", show_vertices=True)
    with pytest.raises(ValueError, match="triangulation"):
        lepp.plot_mesh(p, ax, show_triangulation=True)
    with pytest.raises(ValueError, match="tips"):
        lepp.plot_mesh(p, ax, show_tips=True)
    lepp.plot_mesh(p, ax, show_tips=True, tips=mesh.tips)
    plt.close(fig)


def test_png_of_a_domain_is_not_blank(tmp_path):
    m, d = lepp.mesh_domain(os.path.join(DATA, "face.poly"), min_angle=25)
    fig, ax = plt.subplots(figsize=(4, 4))
    lepp.plot_mesh(m, ax, color=d.polygon_attributes(m) + np.arange(m.num_polygons), show_frontier=True)
    fig.savefig(tmp_path / "face.png", dpi=60)
    plt.close(fig)
    img = plt.imread(tmp_path / "face.png")
    assert img.shape[0] > 100 and img[..., :3].std() > 0.05


def test_adjacency_and_colouring_helpers():
    # a 3 x 3 grid of squares: 12 shared edges, two colours suffice for a bipartite grid but any proper colouring passes
    g = np.arange(16).reshape(4, 4)
    quads = [[g[i, j], g[i, j + 1], g[i + 1, j + 1], g[i + 1, j]] for i in range(3) for j in range(3)]
    off = np.arange(0, 37, 4)
    pairs = lepp.studies.polygon_adjacency(off, np.concatenate(quads))
    want = {(min(a, b), max(a, b)) for a in range(9) for b in range(9)
            if a != b and (abs(a - b) == 3 or (abs(a - b) == 1 and a // 3 == b // 3))}
    assert {tuple(p) for p in pairs.tolist()} == want and len(pairs) == 12
    col = lepp.studies.neighbour_colouring(9, pairs)
    assert all(col[a] != col[b] for a, b in want)
    assert lepp.studies.neighbour_colouring(0, pairs[:0]).shape == (0,)


@pytest.mark.slow
def test_hundred_thousand_polygons_draw(tmp_path):
    import time

    pts = tg.uniform_points(np.random.default_rng(0), 320_000)  # ~102,600 polygons
    m = lepp.mesh(lepp.Triangulation.from_points(pts))
    assert m.num_polygons > 100_000
    fig, ax = plt.subplots(figsize=(8, 8))
    t = time.perf_counter()
    lepp.plot_mesh(m, ax, color="neighbours")
    fig.savefig(tmp_path / "big.png", dpi=100)
    assert time.perf_counter() - t < 120
    plt.close(fig)


def test_lepp_plot_command(tmp_path, capsys):
    from lepp.cli import main

    poly = os.path.join(DATA, "A.poly")
    out = tmp_path / "a.png"
    assert main(["plot", poly, "--max-area", "0.0005", "-o", str(out), "--triangulation", "--frontier",
                 "--repairs", "--tips", "--color", "kernel_ratio"]) == 0
    img = plt.imread(out)
    assert img[..., :3].std() > 0.05
    m, _ = lepp.mesh_domain(poly, max_area=0.0005)
    assert capsys.readouterr().out.strip() == f"{m.num_polygons} polygons: {out}"
    lepp.write_mesh(tmp_path / "a.off", m)
    assert main(["plot", str(tmp_path / "a.off"), "-o", str(tmp_path / "b.svg"), "--color", "none", "-q"]) == 0
    assert (tmp_path / "b.svg").read_text().lstrip().startswith("<?xml")
    assert main(["plot", str(tmp_path / "a.off"), "-o", str(tmp_path / "c.png"), "--tips"]) == 2
    assert not (tmp_path / "c.png").exists()
    assert "not a polygon file" in capsys.readouterr().err
