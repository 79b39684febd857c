"""Recover a diffusion coefficient from noisy vertex data through the differentiable VEM solve (docs/vem.md).

    python examples/vem_inverse.py [OUT_DIR] [--quick]

The forward problem is `-div(kappa grad u) = 1` on the unit square, `u = 0`
on its boundary, on a lepp mesh of random points, with

    kappa(x, y) = exp(a + b x + c y)

given at the vertices (`lepp.vem.solve` averages it over every polygon).
The data are the solution for the true `(a, b, c)` at the interior vertices
plus Gaussian noise of 1 % of its largest value. The parameters are
recovered from `(0, 0, 0)` by minimising the least-squares misfit with
`scipy.optimize.minimize` (BFGS), its gradient from `jax.grad` through
`lepp.vem.solve` (an implicitly differentiated CG solve: one adjoint solve per
gradient, no differentiation through the iterations).

Prints the recovered parameters, the relative error of the recovered
`kappa` at the vertices and the final misfit against what the noise alone
gives; writes `vem_inverse.png` (true and recovered `kappa`, misfit history).
"""

from __future__ import annotations

import jax

jax.config.update("jax_enable_x64", True)  # float64 solves and gradients

import os  # noqa: E402

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402
from vem_lshape import arguments, save, square_points  # noqa: E402

import lepp  # noqa: E402

TRUTH = np.array([0.3, 0.8, -0.6])  # (a, b, c)
NOISE = 0.01  # noise standard deviation, relative to max |u|


def kappa_at(params, pts):
    """`exp(a + b x + c y)` at the points `(V, 2)`."""
    return jnp.exp(params[0] + params[1] * pts[:, 0] + params[2] * pts[:, 1])


def recover(n: int, seed: int = 0):
    """Mesh `n` random points, make noisy data with `TRUTH`, fit `(a, b, c)`; a dict of what came out."""
    m = lepp.mesh(square_points(n, seed=seed))
    topo = lepp.vem.topology(m)
    pts = jnp.asarray(m.points, dtype=jnp.float64)
    observed = jnp.asarray(~topo.fixed)  # the interior vertices

    def forward(params):
        return lepp.vem.solve(topo, pts, 1.0, kappa_at(params, pts))

    clean = forward(jnp.asarray(TRUTH))
    sigma = NOISE * float(jnp.max(jnp.abs(jnp.where(observed, clean, 0.0))))
    data = clean + sigma * np.random.default_rng(seed + 1).standard_normal(clean.shape)

    def misfit(params):  # 1/2 sum of squared residuals in units of the noise
        r = jnp.where(observed, forward(params) - data, 0.0) / sigma
        return 0.5 * jnp.sum(r * r)

    value_and_grad = jax.jit(jax.value_and_grad(misfit))

    def fun(p):
        v, g = value_and_grad(jnp.asarray(p))
        return float(v), np.asarray(g)

    history = [fun(np.zeros(3))[0]]
    res = minimize(fun, np.zeros(3), jac=True, method="BFGS", options={"gtol": 1e-6},
                   callback=lambda p: history.append(fun(p)[0]))
    true_k, got_k = np.asarray(kappa_at(TRUTH, pts)), np.asarray(kappa_at(res.x, pts))
    return {"mesh": m, "params": res.x, "history": history, "true_kappa": true_k, "kappa": got_k,
            "kappa_error": float(np.linalg.norm(got_k - true_k) / np.linalg.norm(true_k)),
            "noise_misfit": float(misfit(jnp.asarray(TRUTH))), "observations": int(observed.sum()),
            "data": np.asarray(data), "observed": np.asarray(observed),
            "iterations": int(res.nit)}


def plot(r, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = r["mesh"]
    off, verts = np.asarray(m.offsets), np.asarray(m.vertices)

    def per_polygon(values):  # the mean over every polygon's vertices, as lepp.vem.solve takes kappa
        return np.add.reduceat(values[verts], off[:-1]) / np.diff(off)

    true_k, got_k = per_polygon(r["true_kappa"]), per_polygon(r["kappa"])
    lo, hi = min(true_k.min(), got_k.min()), max(true_k.max(), got_k.max())
    fig, axes = plt.subplots(2, 2, figsize=(11, 9.5))
    pts, data = np.asarray(m.points), np.asarray(r["data"])
    sc = axes[0, 0].scatter(pts[:, 0], pts[:, 1], c=np.where(r["observed"], data, np.nan), s=8, cmap="magma")
    fig.colorbar(sc, ax=axes[0, 0], shrink=0.85)
    axes[0, 0].set_aspect("equal")
    axes[0, 0].set_title(f"noisy data: u at {r['observations']} interior vertices ({100 * NOISE:g} % noise)")
    a, b, c = TRUTH
    lepp.plot_mesh(m, axes[0, 1], color=true_k, vmin=lo, vmax=hi, colorbar="kappa",
                   title=f"true kappa = exp({a:.3f} {b:+.3f} x {c:+.3f} y)")
    a, b, c = r["params"]
    lepp.plot_mesh(m, axes[1, 0], color=got_k, vmin=lo, vmax=hi, colorbar="kappa",
                   title=f"recovered kappa = exp({a:.3f} {b:+.3f} x {c:+.3f} y)")
    ax = axes[1, 1]
    ax.semilogy(r["history"], "o-", label="misfit")
    ax.axhline(r["noise_misfit"], color="k", ls="--", label="misfit of the truth (noise alone)")
    ax.set_xlabel("BFGS iteration")
    ax.set_ylabel("1/2 sum ((u - data) / sigma)^2")
    ax.set_title(f"relative error of the recovered kappa: {r['kappa_error']:.2e}")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("a diffusion coefficient from noisy vertex data, gradients through lepp.vem.solve")
    save(fig, path, dpi=80)


def main():
    args = arguments(__doc__, "a small mesh")
    r = recover(200 if args.quick else 1500)
    print(f"{r['mesh'].num_polygons} polygons, {r['observations']} observations, {r['iterations']} BFGS iterations")
    print("true      (a, b, c) = " + ", ".join(f"{v:.4f}" for v in TRUTH))
    print("recovered (a, b, c) = " + ", ".join(f"{v:.4f}" for v in r["params"]))
    print(f"relative error of kappa at the vertices: {r['kappa_error']:.3e}")
    print(f"misfit {r['history'][0]:.4g} -> {r['history'][-1]:.4g} (the truth's, noise alone: {r['noise_misfit']:.4g})")
    plot(r, os.path.join(args.out, "vem_inverse.png"))


if __name__ == "__main__":
    main()
