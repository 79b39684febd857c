"""Reading Triangle's `.node`/`.ele` files in a child process while this one gets ready.

`lepp mesh` on large Triangle files spends about as long parsing and
validating them (NumPy, one core) as it spends, in a fresh process, tracing
the JAX kernels and loading them from the persistent compilation cache (the
first `lepp.mesh` call costs 0.7-1 s more than the next one at 1e6 points).
The machine has two cores, so the two can overlap: a forked child runs
`Triangulation.from_triangle_files` and writes the arrays into shared memory
while the parent runs `work(T, V)` (the CLI warms `lepp.mesh` up for the
padded shapes). Threads do not help: NumPy's text parser holds the GIL (with
a second busy thread, `np.fromstring` of a 1e6-point `.node` took 116 s
instead of 0.55 s).

The child is used only on Linux, for inputs of at least `min_triangles`
triangles (env `LEPP_BACKGROUND_READ_MIN`, default 100000), and only while no
JAX backend is initialized in this process (forking a running XLA runtime is
unsafe). Otherwise, or if the child fails for any reason other than invalid
input, the files are read here, after `work`. Invalid input raises the same
`ValueError` as `Triangulation.from_triangle_files`.
"""

from __future__ import annotations

import mmap
import os
import re
import signal
import sys
from typing import Callable

import numpy as np

from ._triangulation import Triangulation

__all__ = ["read_triangle_files"]

_DEFAULT_MIN_TRIANGLES = 100_000
_COMMENT = re.compile(rb"#[^\n]*")


def _header(path: str, count: int) -> list[int] | None:
    """The first `count` integers of a Triangle file (its header line), or None if unclear."""
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)
    except OSError:
        return None
    head = _COMMENT.sub(b"", head[: head.rfind(b"\n") + 1] if b"\n" in head else head)
    tokens = head.split()[:count]
    try:
        return [int(t) for t in tokens] if len(tokens) == count else None
    except ValueError:
        return None


def _can_fork() -> bool:
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    try:
        from jax._src import xla_bridge

        return not xla_bridge.backends_are_initialized()
    except (ImportError, AttributeError):
        return False


def _min_triangles() -> int:
    try:
        return int(float(os.environ.get("LEPP_BACKGROUND_READ_MIN", _DEFAULT_MIN_TRIANGLES)))
    except ValueError:
        return _DEFAULT_MIN_TRIANGLES


def read_triangle_files(node: str, ele: str, work: Callable[[int, int], None] | None = None) -> Triangulation:
    """`Triangulation.from_triangle_files(node, ele=ele)`, overlapped with `work(T, V)`.

    **Arguments:** paths of the `.node` and `.ele` files; `work`: optional
    callable given the number of triangles and of points announced by the
    headers, run in this process while a forked child reads the files (its
    exceptions are ignored: it is meant for warm-ups). Not used, and the
    files are read here, when the child cannot be used (see the module docs).

    **Returns:** the validated `Triangulation` (points float64 as parsed).
    """
    hn, he = _header(node, 4), _header(ele, 3)
    if work is None or hn is None or he is None or he[0] < max(_min_triangles(), 1) or not _can_fork():
        return Triangulation.from_triangle_files(node, ele=ele)
    V, T = hn[0], he[0]
    sizes = (16 * V, 12 * T, 12 * T)  # points (V, 2) float64, triangles (T, 3) int32, twins (3T,) int32
    try:
        shared = mmap.mmap(-1, sum(sizes))  # anonymous, shared with the child
    except (OSError, OverflowError, ValueError):  # absurd header: let the plain reader explain
        return Triangulation.from_triangle_files(node, ele=ele)
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: read, validate, hand the arrays over, leave without any teardown
        status = b"fallback"
        try:
            os.close(r)
            tri = Triangulation.from_triangle_files(node, ele=ele)
            arrays = (tri.points, tri.triangles, tri.twins)
            if all(a.nbytes == n for a, n in zip(arrays, sizes)) and tri.points.dtype == np.float64:
                offset = 0
                for a, n in zip(arrays, sizes):
                    shared[offset : offset + n] = np.ascontiguousarray(a).tobytes()
                    offset += n
                status = b"ok"
        except ValueError as e:
            status = b"error:" + str(e).encode("utf-8", "replace")
        except BaseException:
            status = b"fallback"
        try:
            os.write(w, status)
        finally:
            os._exit(0)
    os.close(w)
    reaped = False
    try:
        try:
            work(T, V)
        except Exception:
            pass
        chunks = []
        while chunk := os.read(r, 1 << 16):
            chunks.append(chunk)
        os.waitpid(pid, 0)
        reaped = True
    finally:
        os.close(r)
        if not reaped:  # interrupted: do not leave the child behind
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except OSError:
                pass
    status = b"".join(chunks)
    if status.startswith(b"error:"):
        raise ValueError(status[len(b"error:") :].decode("utf-8", "replace"))
    if status != b"ok":
        return Triangulation.from_triangle_files(node, ele=ele)
    buf = memoryview(shared)
    points = np.frombuffer(buf, np.float64, 2 * V, 0).reshape(V, 2)
    triangles = np.frombuffer(buf, np.int32, 3 * T, sizes[0]).reshape(T, 3)
    twins = np.frombuffer(buf, np.int32, 3 * T, sizes[0] + sizes[1])
    # validated by the child (`from_triangle_files`): the invariants hold
    return Triangulation(points, triangles, twins, np.ones(T, dtype=bool), np.zeros(3 * T, dtype=bool))
