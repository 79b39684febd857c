"""Host work on two cores: NumPy's sorts, gathers, scatters and ufunc loops
release the GIL, so two of them in two threads run side by side.

Plain threads per call, not a pool: the CLI forks (`lepp._background_read`),
and a pool's idle worker would not exist in the child.
"""

from __future__ import annotations

import threading

__all__ = ["Beside", "side_by_side"]


class Beside:
    """`fn()` in a second thread while the caller goes on; `result()` joins it.

    With `threaded=False` (small inputs: a thread costs more than it saves)
    `fn` runs at `result()` instead. Either way its exception surfaces there.
    """

    def __init__(self, fn, threaded: bool):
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


def side_by_side(fns, threaded: bool) -> list:
    """`[f() for f in fns]`, the first in the caller and the others in threads when `threaded`."""
    others = [Beside(f, threaded) for f in fns[1:]]
    try:
        first = fns[0]()
    finally:
        for o in others:
            o.wait()
    return [first] + [o.result() for o in others]
