"""The VEM study (docs/vem.md): error against degrees of freedom and elements, Polylla vs Voronoi vs triangles.

    python examples/vem_lshape.py [OUT_DIR] [--quick]

Two problems, solved with `lepp.vem.poisson` (direct solver):

- the unit square, `u = sin(pi x) cos(pi y / 2)` (smooth), on lepp meshes
  (max-area and middle repair) of random points, the Voronoi cells of the
  same points (`conforming_cells(voronoi_cells(points))`) and their Delaunay
  triangulation;
- the L-shaped domain `(-1, 1)^2` minus the quadrant `x > 0, y < 0`, with
  the singular `u = r^(2/3) sin(2 theta / 3)`, on lepp meshes and the
  triangulations of Triangle's quality meshes (no Voronoi: `voronoi_cells`
  clips to convex domains only).

Writes `vem_square.png`, `vem_lshape.png` (log-log error against free
vertices and against elements) and prints the markdown tables of docs/vem.md,
with each mesh's mean kernel ratio, share of non-convex polygons and the
condition number of its reduced matrix (smallest sizes only).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import lepp
from lepp.polygons import Polygons
from lepp.vem import conforming_cells, poisson

L_SHAPE = {"vertices": [[-1, -1], [0, -1], [0, 0], [1, 0], [1, 1], [-1, 1]],
           "segments": [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0]]}


def smooth(x):
    return np.sin(np.pi * x[:, 0]) * np.cos(0.5 * np.pi * x[:, 1])


def smooth_grad(x):
    c = np.cos(np.pi * x[:, 0]) * np.cos(0.5 * np.pi * x[:, 1])
    s = np.sin(np.pi * x[:, 0]) * np.sin(0.5 * np.pi * x[:, 1])
    return np.pi * np.column_stack([c, -0.5 * s])


def smooth_source(x):
    return 1.25 * np.pi**2 * smooth(x)


def theta(x):
    return np.mod(np.arctan2(x[:, 1], x[:, 0]), 2 * np.pi)


def singular(x):
    return np.hypot(x[:, 0], x[:, 1]) ** (2 / 3) * np.sin(2 * theta(x) / 3)


def singular_grad(x):
    r, t = np.hypot(x[:, 0], x[:, 1]), theta(x)
    return (2 / 3) * r[:, None] ** (-1 / 3) * np.column_stack([-np.sin(t / 3), np.cos(t / 3)])


def square_points(n: int, seed: int) -> np.ndarray:
    """`n` uniform points in the unit square and `4 sqrt(n)` on its sides (corners included)."""
    k = max(2, int(np.sqrt(n)))
    t = np.linspace(0, 1, k + 1)[:-1]
    z, o = np.zeros_like(t), np.ones_like(t)
    sides = np.concatenate([np.c_[t, z], np.c_[o, t], np.c_[1 - t, o], np.c_[z, 1 - t]])
    return np.concatenate([sides, np.random.default_rng(seed).uniform(0.01, 0.99, (n, 2))])


def triangles_of(m) -> Polygons:
    tri = m.triangulation
    t = np.asarray(tri.triangles)[np.asarray(tri.valid)]
    return Polygons(np.asarray(tri.points, dtype=np.float64), np.arange(0, 3 * len(t) + 1, 3), t.reshape(-1))


def condition_number(system) -> float:
    """`lambda_max / lambda_min` of the reduced matrix (ARPACK; shift-invert for the smallest)."""
    from scipy.sparse.linalg import eigsh

    A, _, _ = system.reduced()
    hi = eigsh(A, k=1, which="LA", return_eigenvectors=False)[0]
    lo = eigsh(A.tocsc(), k=1, sigma=0, which="LM", return_eigenvectors=False)[0]
    return float(hi / lo)


def row(family, m, u, grad, f, with_cond):
    s = poisson(m, f, u, solver="direct")
    e = s.error(u, grad)
    q = lepp.polygon_quality(m)
    cond = condition_number(lepp.vem.assemble(m, f, u)) if with_cond else float("nan")
    return {"family": family, "elements": m.num_polygons, "dofs": int((~s.topology.fixed).sum()),
            "l2": e.l2, "h1": e.h1, "kernel_ratio": float(np.mean(q.kernel_ratio)),
            "non_convex": float(np.mean(~q.convex)), "cond": cond}


def square_study(sizes):
    rows = []
    for i, n in enumerate(sizes):
        pts = square_points(n, seed=i)
        meshes = {"polylla max-area": lepp.mesh(pts), "polylla middle": lepp.mesh(pts, repair="middle"),
                  "voronoi": conforming_cells(lepp.voronoi_cells(pts)), "triangles": triangles_of(lepp.mesh(pts))}
        for name, m in meshes.items():
            rows.append(row(name, m, smooth, smooth_grad, smooth_source, i == 0))
    return rows


def lshape_study(areas):
    rows = []
    for i, a in enumerate(areas):
        domain = lepp.triangulate_pslg(L_SHAPE, min_angle=25, max_area=a)
        meshes = {"polylla max-area": lepp.mesh(domain.triangulation),
                  "polylla middle": lepp.mesh(domain.triangulation, repair="middle")}
        meshes["triangles"] = triangles_of(meshes["polylla max-area"])
        for name, m in meshes.items():
            rows.append(row(name, m, singular, singular_grad, 0.0, i == 0))
    return rows


def rates(rows, family):
    r = [x for x in rows if x["family"] == family]
    logh = -0.5 * np.log([x["dofs"] for x in r])
    return (np.polyfit(logh, np.log([x["l2"] for x in r]), 1)[0], np.polyfit(logh, np.log([x["h1"] for x in r]), 1)[0])


def table(rows) -> str:
    head = "| mesh | elements | free vertices | L2 error | H1 error | mean kernel ratio | non-convex | cond |"
    lines = [head, "|---|---|---|---|---|---|---|---|"]
    for x in rows:
        cond = f"{x['cond']:.3g}" if np.isfinite(x["cond"]) else ""
        lines.append(f"| {x['family']} | {x['elements']} | {x['dofs']} | {x['l2']:.3e} | {x['h1']:.3e} | "
                     f"{x['kernel_ratio']:.3f} | {100 * x['non_convex']:.0f} % | {cond} |")
    return "\n".join(lines)


def plot(rows, title, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for family in dict.fromkeys(x["family"] for x in rows):
        r = [x for x in rows if x["family"] == family]
        for ax, key in zip(axes, ("dofs", "elements")):
            ax.loglog([x[key] for x in r], [x["l2"] for x in r], "o-", label=f"{family} L2")
            ax.loglog([x[key] for x in r], [x["h1"] for x in r], "s--", label=f"{family} H1")
    for ax, key in zip(axes, ("free vertices (degrees of freedom)", "elements")):
        ax.set_xlabel(key)
        ax.set_ylabel("error")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    save(fig, path, dpi=110)


def save(fig, path, dpi):
    """Lay out, write and close a matplotlib figure."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def arguments(doc: str, quick: str) -> argparse.Namespace:
    """The command line of the VEM examples, `[OUT_DIR] [--quick]` (`quick`: its help), with OUT_DIR
    (default `docs`) created; `doc`: the example's docstring (its first line describes the command)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("out", nargs="?", default="docs")
    ap.add_argument("--quick", action="store_true", help=quick)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    return args


def main():
    args = arguments(__doc__, "two small sizes only")
    sq = square_study([500, 2000] if args.quick else [500, 2000, 8000, 32000])
    ls = lshape_study([0.02, 0.005] if args.quick else [0.02, 0.005, 0.00125, 0.0003])
    plot(sq, "unit square, smooth u", os.path.join(args.out, "vem_square.png"))
    plot(ls, "L-shape, u = r^(2/3) sin(2 theta / 3)", os.path.join(args.out, "vem_lshape.png"))
    for name, rows in (("unit square, smooth", sq), ("L-shape, singular", ls)):
        print(f"\n### {name}\n\n{table(rows)}\n")
        for family in dict.fromkeys(x["family"] for x in rows):
            l2, h1 = rates(rows, family)
            print(f"- {family}: L2 rate {l2:.2f}, H1 rate {h1:.2f}")


if __name__ == "__main__":
    main()
