"""Timing helpers shared by the benchmark scripts (run them as `python benchmarks/NAME.py`).

Every call blocks on JAX outputs (`jax.block_until_ready`), so device work is
included; the first call of a new shape includes compilation and is kept
apart from the steady-state median.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from typing import NamedTuple

import jax


class Timing(NamedTuple):
    first: float  # seconds of the first call (compilation included)
    median: float  # median wall seconds of the repeats
    cpu: float  # median process CPU seconds of the repeats (all threads)
    min: float  # fastest repeat

    @property
    def compile(self) -> float:
        return max(self.first - self.median, 0.0)


def once(f):
    """`(wall, cpu, output)` of one call."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = jax.block_until_ready(f())
    return time.perf_counter() - t0, time.process_time() - c0, out


def measure(f, repeats: int, *, warm: bool = True) -> Timing:
    """Time `f()`: one first call (unless `warm=False`), then `repeats` timed calls."""
    first = once(f)[0] if warm else float("nan")
    runs = [once(f)[:2] for _ in range(repeats)]
    walls = [w for w, _ in runs]
    return Timing(first, statistics.median(walls), statistics.median(c for _, c in runs), min(walls))


def add_src_argument(ap) -> None:
    """`--src DIR`: time the lepp of another source folder, to compare two versions on one machine state."""
    ap.add_argument("--src", help="import lepp from this source folder instead (e.g. an older commit unpacked "
                    "with `git archive`), to compare on the same machine state")


def import_lepp(src: str | None = None):
    """The `lepp` module: from the source folder `src` if given (before the installed one), else the installed one."""
    if src:
        sys.path.insert(0, os.path.abspath(src))
    import lepp

    return lepp
