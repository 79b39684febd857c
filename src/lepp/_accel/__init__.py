"""Every speed device of lepp in one place (private): host threads with one policy.

The algorithm modules call these and read as the method does; nothing else
in the package starts a thread. `LEPP_NO_THREADS=1` (or a one-CPU affinity)
turns every thread off.
"""

from ._threads import Beside, side_by_side, threads_allowed

__all__ = ["Beside", "side_by_side", "threads_allowed"]
