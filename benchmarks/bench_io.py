"""Timings of the file readers and writers (host, NumPy) on a mesh of N uniform random points.

Usage:

    .venv/bin/python benchmarks/bench_io.py [--n 1e6] [--repeats 5] [--dir /tmp/lepp-bench]

Prints the median of `--repeats` runs (wall and CPU seconds) of:

- `write_off` (lepp's vectorised writer) and, for comparison, the same text
  built by Python's `%` formatting (`"%.17g %.17g 0\\n" * V % tuple(...)`, the
  fastest plain-Python way, then one `str.join` per polygon line);
- `read_off` on the file just written, and `lepp.read_points` of the points as a `.txt`;
- parsing Triangle's `.node` and `.ele` (`lepp.triangulation._triangle_files`) and building the
  `Triangulation` from them (`from_triangle_files`, validation included), if
  `benchmarks/bench_cli.py` left `u<N>.node/.ele` in `--dir`.

Every reader of float text runs twice: with Arrow's parser where pyarrow is installed
(`lepp._accel.fast_floats`) and with NumPy's alone (`LEPP_ARROW_PARSE_MIN` huge), one row
after the other. No JAX compilation is involved. The machine may be shared: compare wall with CPU.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import lepp
from _timing import measure
from lepp.io import _text as _io
from lepp.triangulation import _triangle_files as _triangle_io


def timed(f, repeats):
    t = measure(f, repeats, warm=False)
    return t.median, t.cpu


def numpy_only(f):
    """`f` with Arrow's parser turned off (`LEPP_ARROW_PARSE_MIN`), for a same-run comparison."""

    def run():
        before = os.environ.get("LEPP_ARROW_PARSE_MIN")
        os.environ["LEPP_ARROW_PARSE_MIN"] = "1e18"
        try:
            return f()
        finally:
            if before is None:
                del os.environ["LEPP_ARROW_PARSE_MIN"]
            else:
                os.environ["LEPP_ARROW_PARSE_MIN"] = before

    return run


def python_off(points, offsets, vertices) -> bytes:
    head = f"OFF\n{len(points)} {len(offsets) - 1} 0\n"
    xy = ("%.17g %.17g 0\n" * len(points)) % tuple(np.asarray(points, np.float64).ravel().tolist())
    v = vertices.tolist()
    o = offsets.tolist()
    faces = "".join(f"{o[i + 1] - o[i]} " + " ".join(map(str, v[o[i]:o[i + 1]])) + "\n" for i in range(len(o) - 1))
    return (head + xy + faces).encode()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=float, default=1e6)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--dir", default="/tmp/lepp-bench")
    args = ap.parse_args()
    n = int(args.n)
    os.makedirs(args.dir, exist_ok=True)
    pts = np.random.default_rng(1).random((n, 2))
    m = lepp.mesh(pts)
    path = os.path.join(args.dir, "bench_io.off")
    print(f"{n} points, {m.num_polygons} polygons, {m.vertices.size} polygon vertices; "
          f"median of {args.repeats} (wall s, cpu s)")
    txt = os.path.join(args.dir, "bench_io.txt")
    np.savetxt(txt, pts, fmt="%.17g")
    rows = [
        ("write_off", lambda: lepp.write_off(path, m)),
        ("python % formatting", lambda: python_off(m.points, m.offsets, m.vertices)),
        ("read_off", lambda: lepp.read_off(path)),
        ("read_off, NumPy only", numpy_only(lambda: lepp.read_off(path))),
        ("read_points .txt", lambda: lepp.read_points(txt)),
        ("read_points, NumPy only", numpy_only(lambda: lepp.read_points(txt))),
    ]
    assert python_off(m.points, m.offsets, m.vertices) == _io.off_bytes(m.points, m.offsets, m.vertices)
    base = os.path.join(args.dir, f"u{n}")
    if os.path.exists(base + ".node") and os.path.exists(base + ".ele"):
        rows += [
            ("parse .node", lambda: _triangle_io.read_numbers(base + ".node")),
            ("parse .node, NumPy only", numpy_only(lambda: _triangle_io.read_numbers(base + ".node"))),
            ("parse .ele", lambda: _triangle_io.read_numbers(base + ".ele", integer=True)),
            ("from_triangle_files", lambda: lepp.Triangulation.from_triangle_files(base + ".node", ele=base + ".ele")),
        ]
    for name, f in rows:
        w, c = timed(f, args.repeats)
        print(f"  {name:<24} {w:6.3f}  {c:6.3f}", flush=True)
    print(f"  OFF size: {os.path.getsize(path) / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
