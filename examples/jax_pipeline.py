"""Gradient descent on the points to even out the areas of terminal-edge regions.

A JAX pipeline around lepp, run as

    .venv/bin/python examples/jax_pipeline.py [--out examples/out/jax_pipeline.png]

Outer steps: triangulate the points (Delaunay), label the edges and find the
terminal-edge regions. Inner steps: with that labelling held fixed, move the
interior points down the gradient of the squared coefficient of variation of
the region areas, `var(area) / mean(area)^2`, computed by
`lepp.kernels.group_areas` (differentiable with respect to the points; the region
ids are constants). Then re-triangulate and re-label, and repeat. Points on
the boundary of the unit square stay put, so the domain does not change.

Uses optax's Adam if optax is installed, otherwise plain (normalised)
gradient steps. A step that would flip a triangle, or make one very thin, is
halved until it does not; when that stalls, the inner loop ends early and
the points are re-triangulated. Saves a figure
with the objective and the meshes (regions coloured) before and after.
"""

from __future__ import annotations

import argparse
import os
import time

import jax
import jax.numpy as jnp
import numpy as np

import lepp


def square_points(rng: np.random.Generator, n_interior: int, per_side: int) -> tuple[np.ndarray, np.ndarray]:
    """Random interior points plus fixed points on the boundary of the unit square."""
    s = np.linspace(0.0, 1.0, per_side, endpoint=False)
    boundary = np.concatenate([np.stack([s, 0 * s], 1), np.stack([1 + 0 * s, s], 1),
                               np.stack([1 - s, 1 + 0 * s], 1), np.stack([0 * s, 1 - s], 1)])
    interior = 0.02 + 0.96 * rng.random((n_interior, 2))
    pts = np.concatenate([boundary, interior])
    movable = np.zeros(len(pts), bool)
    movable[len(boundary):] = True
    return pts, movable


def labelled(points: np.ndarray):
    """Delaunay triangulation padded to power-of-two buckets, and its regions (host)."""
    tri = lepp.Triangulation.from_points(points)
    tri = tri.pad(lepp.triangulation.bucket_size(tri.num_triangles), lepp.triangulation.bucket_size(tri.num_points))
    return tri, lepp.analyze(tri, vertex_counts=False)


def make_objective(num_groups: int):
    @jax.jit
    def objective(points, triangles, region, num_regions):
        area = lepp.kernels.group_areas(points, triangles, region, num_groups=num_groups)
        used = jnp.arange(num_groups) < num_regions
        mean = jnp.sum(area) / num_regions
        var = jnp.sum(jnp.where(used, (area - mean) ** 2, 0.0)) / num_regions
        return var / mean**2

    return objective


@jax.jit
def safe_update(x, upd, triangles, valid, floor):
    """Zero the update of every vertex of a triangle the step would flip or squash below
    `floor` (unless it was already thinner and does not get thinner); repeat a few times.
    Returns the update and the number of points still moving."""
    before = lepp.kernels.triangle_areas(x, triangles)

    def hold(_, u):
        after = lepp.kernels.triangle_areas(x + u, triangles)
        bad = valid & ((after <= 0) | ((after < floor) & (after < before)))
        held = jnp.zeros(x.shape[0], bool).at[triangles.reshape(-1)].max(jnp.repeat(bad, 3))
        return jnp.where(held[:, None], 0.0, u)

    upd = jax.lax.fori_loop(0, 8, hold, upd)
    ok = jnp.all(~valid | (lepp.kernels.triangle_areas(x + upd, triangles) > 0))
    upd = jnp.where(ok, upd, 0.0)
    return upd, jnp.sum(jnp.any(upd != 0, axis=1))


def optimise(points, movable, outer: int, inner: int, lr: float):
    """Returns the history of the objective and the labelled meshes before and after."""
    try:
        import optax

        opt = optax.adam(lr)
        name = "optax.adam"
    except ImportError:
        opt, name = None, "gradient descent"
    history, restarts = [], []
    first = labelled(points)
    tri, res = first
    objective = make_objective(tri.num_triangles)
    grad = jax.jit(jax.value_and_grad(objective))
    x = jnp.asarray(tri.points)
    V = points.shape[0]
    # padding points (copies of point 0, a boundary point) never move either
    mask = jnp.asarray(np.pad(movable, (0, x.shape[0] - V)))[:, None]
    for k in range(outer):
        tris, valid = jnp.asarray(tri.triangles), jnp.asarray(tri.valid)
        region, R = jnp.asarray(res.region), res.num_regions
        restarts.append(len(history))
        floor = 1e-3 * tri.area() / int(np.count_nonzero(tri.valid))
        state = opt.init(x) if opt is not None else None
        for _ in range(inner):
            f, g = grad(x, tris, region, R)
            history.append(float(f))
            g = jnp.where(mask, g, 0.0)
            if opt is not None:
                upd, state = opt.update(g, state, x)
            else:  # normalised step: the fastest point moves by lr
                upd = -lr * g / (jnp.max(jnp.abs(g)) + 1e-30)
            # keep every triangle counter-clockwise and not too thin: hold back the
            # points of triangles the step would squash; when most are held, re-triangulate
            upd, moving = safe_update(x, upd, tris, valid, floor)
            if float(moving) < 0.5 * float(jnp.sum(mask)):
                break
            x = x + upd
        # re-triangulate and re-label the moved points (boundary points never moved)
        tri, res = labelled(np.asarray(x[:V], dtype=np.float64))
        x = jnp.asarray(tri.points)
    history.append(float(objective(x, jnp.asarray(tri.triangles), jnp.asarray(res.region), res.num_regions)))
    return history, restarts, first, (tri, res), name


def draw_mesh(ax, tri, res, title):
    import matplotlib.collections as mc
    import matplotlib.pyplot as plt

    valid = np.asarray(tri.valid)
    tris = np.asarray(tri.triangles)[valid]
    pts = np.asarray(tri.points)
    region = np.asarray(res.region)[valid]
    colours = plt.get_cmap("tab20")(np.random.default_rng(1).permutation(res.num_regions) % 20)
    ax.add_collection(mc.PolyCollection(pts[tris], facecolors=colours[region], edgecolors="none"))
    lab = np.asarray(res.labels).reshape(-1, 3)[valid]
    fr = np.asarray(lepp.kernels.is_frontier(jnp.asarray(lab)))
    a, b = tris, np.roll(tris, -1, axis=1)
    ax.add_collection(mc.LineCollection(np.stack([pts[a[~fr]], pts[b[~fr]]], 1), colors="white",
                                        linewidths=0.3, alpha=0.6))
    ax.add_collection(mc.LineCollection(np.stack([pts[a[fr]], pts[b[fr]]], 1), colors="black",
                                        linewidths=0.7))
    area = np.asarray(res.area)
    ax.set_title(f"{title}\n{res.num_regions} regions, area CV = {area.std() / area.mean():.3f}",
                 fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(-0.01, 1.01)
    ax.set_ylim(-0.01, 1.01)
    ax.set_xticks([])
    ax.set_yticks([])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join("examples", "out", "jax_pipeline.png"))
    ap.add_argument("--points", type=int, default=300, help="interior points")
    ap.add_argument("--outer", type=int, default=20, help="re-labelling rounds")
    ap.add_argument("--inner", type=int, default=20, help="gradient steps per labelling (at most)")
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = time.perf_counter()
    points, movable = square_points(np.random.default_rng(args.seed), args.points, 10)
    history, restarts, before, after, name = optimise(points, movable, args.outer, args.inner, args.lr)

    fig = plt.figure(figsize=(13, 4.6), layout="constrained")
    ax0, ax1, ax2 = fig.subplots(1, 3, width_ratios=[1.25, 1, 1])
    steps = np.arange(len(history))
    ax0.plot(steps, history, color="tab:blue", lw=1.5)
    ax0.plot(restarts, [history[i] for i in restarts], "o", color="tab:red", ms=4,
             label="after re-triangulating + re-labelling")
    ax0.set_yscale("log")
    ax0.set_xlabel(f"gradient step ({name})")
    ax0.set_ylabel("var(region area) / mean(region area)$^2$")
    ax0.set_title("objective (fixed labelling between red dots)", fontsize=10)
    ax0.legend(fontsize=8)
    ax0.grid(alpha=0.3, which="both")
    draw_mesh(ax1, *before, "before")
    draw_mesh(ax2, *after, "after")
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"objective {history[0]:.4f} -> {history[-1]:.4f} "
          f"(regions {before[1].num_regions} -> {after[1].num_regions}); "
          f"{len(history) - 1} steps in {time.perf_counter() - t0:.1f} s; wrote {args.out}")


if __name__ == "__main__":
    main()
