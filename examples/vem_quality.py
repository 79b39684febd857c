"""The VEM study, per polygon (docs/vem.md): does polygon quality drive the local error and conditioning?

    python examples/vem_quality.py [OUT_DIR] [--quick]

The two problems of examples/vem_lshape.py on one mesh each, solved with
`lepp.vem.poisson` (direct solver):

- a lepp mesh of 32,000 random points in the unit square,
  `u = sin(pi x) cos(pi y / 2)`;
- the lepp mesh of the L-shape's Triangle quality mesh (`min_angle=25`,
  `max_area=0.0003`), `u = r^(2/3) sin(2 theta / 3)`.

For every polygon `E`:

- its kernel ratio and convexity, from `lepp.polygon_quality` (what
  `lepp quality` reports);
- its normalised H1 error `|grad u - grad Pi u_h|_E / (|E|^(1/2) h_E)`
  (`VemSolution.cell_errors`; `h_E` the diameter): for a smooth `u` the local
  error is `O(|E|^(1/2) h_E)`, so polygons of any size compare. The same for
  the projection of the exact vertex values (the interpolant: no error
  carried in from the rest of the mesh);
- the condition number of its element stiffness matrix on the complement
  of the constants: `lambda_max / lambda_2` of the dense `n x n` matrix
  (the constants are its kernel), from `lepp.vem.element_matrices` (the
  matrices the assembly sums) for all polygons of the same vertex count at once, with
  `np.linalg.eigvalsh`.

Prints, per mesh, a markdown table binned by kernel ratio (count, median
vertex count, median and 90th percentile of the normalised error and of the
local condition number) and the Spearman correlations of the metrics with
both; with `corner`, also that of the error with the distance to the
singular corner. Writes `vem_quality.png` (scatter plots, coloured by vertex
count).
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
from scipy.stats import spearmanr
from vem_lshape import (L_SHAPE, arguments, save, singular, singular_grad, smooth, smooth_grad, smooth_source,
                        square_points)

import lepp
from lepp.vem import element_matrices, poisson

#: kernel-ratio bins of the non-convex polygons, then the convex ones (kernel ratio 1)
BINS = ((0.0, 0.5), (0.5, 0.8), (0.8, 1.0))
#: vertex-count classes smaller than this are left out of the correlations at fixed vertex count
MIN_CLASS = 30


def by_vertex_count(mesh):
    """`(n, ids, pos)` for every vertex count `n`: the polygons `(Q,)` with `n` vertices and their CSR
    positions `(Q, n)`."""
    off = np.asarray(mesh.offsets, dtype=np.int64)
    count = np.diff(off)
    for n in np.unique(count):
        ids = np.flatnonzero(count == n)
        yield n, ids, off[ids][:, None] + np.arange(n)[None, :]


def local_conditioning(solution) -> tuple[np.ndarray, np.ndarray]:
    """`(cond, diameter)`, both `(P,)`: `lambda_max / lambda_2` of every element stiffness matrix (its
    smallest eigenvalue, the constants', is dropped) and the polygon's diameter `h_E`."""
    g, t = solution.geometry, solution.topology
    pts = np.asarray(solution.mesh.points, dtype=np.float64)
    cond, diameter = np.empty(t.num_polygons), np.empty(t.num_polygons)
    for n, ids, pos in by_vertex_count(solution.mesh):
        K = element_matrices(g, solution.kappa, pos, ids)  # (Q, n, n), the matrices the assembly sums
        lam = np.linalg.eigvalsh(K)
        assert np.all(np.abs(lam[:, 0]) <= 1e-8 * lam[:, -1]), "the constants span the kernel"
        cond[ids] = lam[:, -1] / lam[:, 1]
        x = pts[t.verts[pos]]
        diameter[ids] = np.sqrt(((x[:, :, None] - x[:, None, :]) ** 2).sum(-1)).max(axis=(1, 2))
    return cond, diameter


def per_polygon(mesh, u, grad, f):
    """Every polygon's quality metrics, normalised H1 errors (solution, interpolant) and local condition number."""
    s = poisson(mesh, f, u, solver="direct")
    q = lepp.polygon_quality(mesh)
    cond, h = local_conditioning(s)
    scale = np.sqrt(np.asarray(s.geometry.area)) * h
    interpolant = dataclasses.replace(s, u=u(np.asarray(mesh.points, dtype=np.float64)))
    return {"kernel_ratio": np.asarray(q.kernel_ratio, dtype=np.float64), "convex": np.asarray(q.convex),
            "vertices": np.asarray(q.num_edges), "edge ratio": np.asarray(q.edge_ratio, dtype=np.float64),
            "error": np.sqrt(s.cell_errors(u, grad)[1]) / scale,
            "interpolant error": np.sqrt(interpolant.cell_errors(u, grad)[1]) / scale, "cond": cond,
            "centroid": np.asarray(mesh.centroids(), dtype=np.float64)}


def bins(r):
    """`[(label, (P,) bool)]`: the non-convex polygons in `BINS` by kernel ratio, then the convex ones."""
    k, nc = r["kernel_ratio"], ~r["convex"]
    out = [(f"[{lo:g}, {hi:g}) non-convex", nc & (k >= lo) & ((k < hi) if hi < 1 else True)) for lo, hi in BINS]
    return out + [("1 (convex)", r["convex"])]


def spearman_at_fixed_count(x, y, count):
    """Spearman's rho of `x` and `y` within every vertex-count class of at least `MIN_CLASS` polygons where
    `x` varies, averaged with the classes' sizes as weights (NaN if there is none)."""
    rho, weight = [], []
    for n in np.unique(count):
        sel = count == n
        if sel.sum() >= MIN_CLASS and np.ptp(x[sel]) > 0:
            rho.append(spearmanr(x[sel], y[sel])[0])
            weight.append(sel.sum())
    return float(np.average(rho, weights=weight)) if rho else float("nan")


def report(title, r, corner=None) -> str:
    """The markdown tables of one mesh."""
    P = r["kernel_ratio"].size
    lines = [f"### {title}: {P} polygons, {100 * np.mean(~r['convex']):.0f} % non-convex", "",
             "| kernel ratio | polygons | median vertices | error median | error p90 | cond median | cond p90 "
             "| cond max |",
             "|---|---|---|---|---|---|---|---|"]
    for label, sel in bins(r):
        e, c = r["error"][sel], r["cond"][sel]
        stats = (f"{np.median(r['vertices'][sel]):.0f} | {np.median(e):.3f} | {np.percentile(e, 90):.3f} | "
                 f"{np.median(c):.2f} | {np.percentile(c, 90):.2f} | {c.max():.1f}") if sel.any() else " | | | | |"
        lines.append(f"| {label} | {int(sel.sum())} | {stats} |")
    lines += ["", "| Spearman rho with | error | interpolant error | cond |", "|---|---|---|---|"]
    k, nc, n = r["kernel_ratio"], ~r["convex"], r["vertices"]
    ys = ("error", "interpolant error", "cond")
    rows = {"kernel ratio": [spearmanr(k, r[y])[0] for y in ys],
            "kernel ratio, non-convex only": [spearmanr(k[nc], r[y][nc])[0] for y in ys],
            "kernel ratio at fixed vertex count": [spearman_at_fixed_count(k, r[y], n) for y in ys],
            "vertices": [spearmanr(n, r[y])[0] for y in ys],
            "edge ratio": [spearmanr(r["edge ratio"], r[y])[0] for y in ys],
            "edge ratio at fixed vertex count": [spearman_at_fixed_count(r["edge ratio"], r[y], n) for y in ys]}
    if corner is not None:
        dist = np.hypot(*(r["centroid"] - np.asarray(corner)).T)
        rows["distance to the corner"] = [spearmanr(dist, r[y])[0] for y in ys]
    lines += [f"| {name} | " + " | ".join(f"{v:.3f}" for v in vals) + " |" for name, vals in rows.items()]
    i = int(np.argmax(r["cond"]))
    zero = r["kernel_ratio"] == 0
    lines += ["", f"- kernel ratio 0 (star-shaped from no disc): {int(zero.sum())} polygons"
              + (f", error median {np.median(r['error'][zero]):.3f}, cond median {np.median(r['cond'][zero]):.2f}"
                 if zero.any() else ""),
              f"- largest local condition number: {r['cond'][i]:.1f} (kernel ratio {k[i]:.3f}, "
              f"{n[i]} vertices, edge ratio {r['edge ratio'][i]:.3f})"]
    if corner is not None:
        lines.append(f"- Spearman rho of the kernel ratio with the distance to the corner: {spearmanr(k, dist)[0]:.3f}")
    return "\n".join(lines)


def plot(results, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 2, figsize=(11, 4.2 * len(results)), squeeze=False)
    for row, (title, r) in zip(axes, results.items()):
        for ax, key, label in zip(row, ("error", "cond"), ("|grad(u - Pi u_h)|_E / (|E|^1/2 h_E)",
                                                           "local condition number")):
            sc = ax.scatter(r["kernel_ratio"], r[key], c=r["vertices"], s=3, alpha=0.5, cmap="viridis",
                            vmax=np.percentile(r["vertices"], 99))
            for (lo, hi), (_, sel) in zip(BINS + ((1.0, 1.0),), bins(r)):
                if sel.any():
                    ax.plot([lo, hi if hi > lo else lo + 0.02], [np.median(r[key][sel])] * 2, "r-", lw=2.5)
            ax.set_yscale("log")
            ax.set_xlabel("kernel ratio (1: convex)")
            ax.set_ylabel(label)
            ax.set_title(title, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
        fig.colorbar(sc, ax=row[1], label="vertices")
    fig.suptitle("per polygon: normalised H1 error and element condition number (red: bin medians)")
    save(fig, path, dpi=80)


def main():
    args = arguments(__doc__, "small meshes only")
    n, area = (1000, 0.005) if args.quick else (32000, 0.0003)
    square = lepp.mesh(square_points(n, seed=0))
    lshape = lepp.mesh(lepp.triangulate_pslg(L_SHAPE, min_angle=25, max_area=area).triangulation)
    cases = {f"unit square, smooth u, {n} random points": (square, smooth, smooth_grad, smooth_source, None),
             f"L-shape, singular u, max_area {area}": (lshape, singular, singular_grad, 0.0, (0.0, 0.0))}
    results = {}
    for title, (m, u, grad, f, corner) in cases.items():
        results[title] = per_polygon(m, u, grad, f)
        print(f"\n{report(title, results[title], corner)}\n")
    plot(results, os.path.join(args.out, "vem_quality.png"))


if __name__ == "__main__":
    main()
