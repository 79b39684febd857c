"""A workaround, in one place: hide XLA's spurious `cpu_aot_loader` lines from the command's stderr.

Every executable loaded from JAX's persistent compilation cache on CPU logs
an E-level "Target machine feature +prefer-no-gather is not supported on the
host machine" block (openxla/xla#44565, jax-ml/jax#38445: LLVM tuning flags
taken for CPU features); the executable still loads and runs (a warm `lepp
mesh` of 1,000 points: 0.9 s with the cache, 1.7 s without). The log
threshold is read when jaxlib loads, before `main` runs, so while
`xla_log_filtered()` runs fd 2 goes to a temporary file, and everything else
written to it is passed on when the block ends. lepp's own messages (progress,
errors) go to `live_stderr()`, a stream of their own on the real stderr.
Only `lepp.cli.main` uses this, and only with the cache on.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
from typing import Iterator

__all__ = ["xla_log_filtered", "live_stderr"]


def live_stderr():
    """A line-buffered text stream on a duplicate of fd 2 (`sys.stderr` itself where fd 2 cannot be duplicated)."""
    try:
        return os.fdopen(os.dup(sys.stderr.fileno()), "w", buffering=1)
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return sys.stderr


@contextlib.contextmanager
def xla_log_filtered() -> Iterator[None]:
    """Drop XLA's spurious `cpu_aot_loader` lines from stderr (fd 2) while the block runs (see the module docstring)."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):
        yield
        return
    sink = tempfile.TemporaryFile()
    os.dup2(sink.fileno(), 2)
    try:
        yield
    finally:
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        os.dup2(saved, 2)
        os.close(saved)
        sink.seek(0)
        kept = [line for line in sink.read().splitlines(keepends=True)
                if not (b"cpu_aot_loader" in line and b"Target machine feature +prefer-no-" in line)]
        sink.close()
        if kept:
            os.write(2, b"".join(kept))
