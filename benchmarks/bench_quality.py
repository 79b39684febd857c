"""Time `polygon_quality` and `plot_mesh` on a mesh of ~100,000 polygons.

Prints the first call (with JAX compilation) and the median of 5 steady-state
calls separately. Usage: `python benchmarks/bench_quality.py [num_points]`
(default 310,000 uniform points: about 100,000 polygons).
"""

import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import lepp  # noqa: E402
from _timing import measure  # noqa: E402


def timed(fn, repeats=5):
    t = measure(fn, repeats)
    return t.first, t.median


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 310_000
    pts = np.random.default_rng(0).random((n, 2))
    m = lepp.mesh(pts)
    q = lepp.polygon_quality(m)
    print(f"{n} points, {m.num_polygons} polygons, {int((~q.convex).sum())} non-convex")

    def quality():
        lepp.polygon_quality(m)

    def kernels():
        lepp.kernel_areas(m.points, m.offsets, m.vertices, np.flatnonzero(~q.convex))

    def plot():
        fig, ax = plt.subplots(figsize=(8, 8))
        lepp.plot_mesh(m, ax, color="neighbours")
        fig.savefig("/dev/null", format="png", dpi=100)
        plt.close(fig)

    for name, fn in (("polygon_quality", quality), ("kernel_areas (non-convex)", kernels), ("plot_mesh + png", plot)):
        first, steady = timed(fn)
        print(f"{name:<28} first call {first:7.2f} s   steady median of 5 {steady:7.2f} s")


if __name__ == "__main__":
    main()
