"""Host work on two cores: NumPy's sorts, gathers, scatters and ufunc loops
release the GIL, so two of them in two threads run side by side.

Plain threads per call, not a pool: the CLI forks (`lepp.cli._background_read`),
and a pool's idle worker would not exist in the child.

No second thread is started when this process may run on one CPU only
(`os.sched_getaffinity`), or when the environment sets `LEPP_NO_THREADS=1`
(e.g. for many single-core worker processes side by side).
"""

from __future__ import annotations

import os
import threading

__all__ = ["THREAD_MIN_WORK", "threads_pay_off", "halves", "Beside", "side_by_side", "threads_allowed"]

#: The one threading policy: from how many items of work each place's second
#: thread pays for itself (measured in docs/performance.md, "Threads"). Keys
#: name the places: `Triangulation.from_arrays` building twins beside its
#: corner scan (triangles), linking the twin pairs in two halves
#: (triangles), twins from neighbours in two halves on the trusted path
#: (`from_points`, `trusted=True`; triangles), the boundary tree walk in
#: two halves (polygons), and the vertex and polygon lines of an OFF file in
#: two halves of each window (rows). Each is kept by a same-run A/B of its phase
#: (docs/performance.md, "Threads"); the repair's two threads saved too little and were removed.
THREAD_MIN_WORK = {
    "twins": 1 << 15,
    "twin links": 1 << 15,
    "twins from neighbours": 1 << 15,
    "tree walk": 1 << 13,
    "OFF lines": 1 << 16,
}


def threads_allowed() -> bool:
    """Whether a second host thread may help: two or more usable CPUs, and no `LEPP_NO_THREADS=1`."""
    if os.environ.get("LEPP_NO_THREADS", "") not in ("", "0"):
        return False
    try:
        return len(os.sched_getaffinity(0)) > 1
    except AttributeError:  # not on Linux
        return (os.cpu_count() or 1) > 1


def threads_pay_off(work: int, place: str) -> bool:
    """Whether `place` (a key of `THREAD_MIN_WORK`) should use a second thread for `work` items."""
    return work >= THREAD_MIN_WORK[place] and threads_allowed()


def halves(n: int, place: str, work: int | None = None) -> list[slice]:
    """`n` items as one slice, or as two halves for two threads when `place` pays off for `work` (default `n`) items."""
    if not threads_pay_off(n if work is None else work, place):
        return [slice(0, n)]
    return [slice(0, n // 2), slice(n // 2, n)]


class Beside:
    """`fn()` in a second thread while the caller goes on, when `place` pays off for `work` items; `result()` joins it.

    Otherwise (small inputs: a thread costs more than it saves) `fn` runs at
    `result()` instead. Either way its exception surfaces there.
    """

    def __init__(self, fn, place: str, work: int):
        self._start(fn, threads_pay_off(work, place))

    def _start(self, fn, threaded: bool) -> None:
        self._fn, self._out, self._thread = fn, None, None
        if threaded:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()

    def _run(self):
        try:
            self._out = (True, self._fn())
        except BaseException as e:  # handed to result()
            self._out = (False, e)

    def result(self):
        if self._thread is None:
            return self._fn()
        self._thread.join()
        ok, value = self._out
        if not ok:
            raise value
        return value

    def wait(self) -> None:
        """Let a thread whose result is no longer needed finish (it would compete for the cores)."""
        if self._thread is not None:
            self._thread.join()


def side_by_side(fns) -> list:
    """`[f() for f in fns]`: the first in the caller, each other one in a thread of its own.

    Callers pass one function per slice of `halves`, so there are several only
    when the place's threads pay off.
    """
    others = [_Started(f) for f in fns[1:]]
    try:
        first = fns[0]()
    finally:
        for o in others:
            o.wait()
    return [first] + [o.result() for o in others]


class _Started(Beside):
    """`Beside` with the thread always started (the caller decided)."""

    def __init__(self, fn):
        self._start(fn, True)
