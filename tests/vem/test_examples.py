"""The VEM examples (examples/vem_quality.py, examples/vem_inverse.py) run with `--quick` and say what they should.

Each runs in a subprocess (vem_inverse turns `jax_enable_x64` on for its own
process, whatever this test run's `--x64`) and writes its figure to a
temporary folder.
"""

import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

EXAMPLES = pathlib.Path(__file__).parents[2] / "examples"


def run_example(name, out):
    pytest.importorskip("matplotlib")
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), str(out), "--quick"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


def test_quality_example_bins_every_polygon(tmp_path):
    """Per mesh, the kernel-ratio bins (non-convex ones, then the convex polygons) hold every polygon once,
    and every local condition number is at least 1."""
    out = run_example("vem_quality.py", tmp_path)
    meshes = out.split("### ")[1:]
    assert len(meshes) == 2
    for block in meshes:
        total = int(re.search(r": (\d+) polygons", block).group(1))
        rows = [line.split("|")[1:-1] for line in block.splitlines()
                if line.startswith("| [") or line.startswith("| 1 (convex)")]
        assert len(rows) == 4
        assert sum(int(r[1]) for r in rows) == total
        assert all(float(r[5]) >= 1 for r in rows if r[5].strip())
    assert (tmp_path / "vem_quality.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_inverse_example_recovers_the_coefficient(tmp_path):
    """The recovered `(a, b, c)` of `kappa = exp(a + b x + c y)` is the truth to within the noise's effect."""
    out = run_example("vem_inverse.py", tmp_path)

    def params(which):
        return np.array([float(v) for v in re.search(which + r"\s+\(a, b, c\) = (.*)", out).group(1).split(",")])

    assert np.abs(params("recovered") - params("true")).max() < 0.05, out
    assert (tmp_path / "vem_inverse.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
