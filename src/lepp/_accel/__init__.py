"""Every speed device of lepp in one place (private): host threads with one policy, aligned buffers,
passes in blocks, huge pages (off for the `lepp` program's small inputs; for large ones, malloc's too), Triangle's input order, compiled
kernels kept on disk (`jit`, `executable_cache`).

The algorithm modules call these and read as the method does; nothing else
in the package starts a thread or aligns a buffer. `THREAD_MIN_WORK` is the
one threading policy; `LEPP_NO_THREADS=1` (or a one-CPU affinity) turns
every thread off.
"""

from ._buffers import (BLOCK, HUGE_PAGES_MIN_POINTS, MALLOC_HUGE_PAGES, aligned_copy, aligned_empty, blocks, huge_pages,
                       padded, restart_with_malloc_huge_pages)
from ._executables import executable_cache, jit
from ._order import SLAB_ORDER_MIN_POINTS, slab_order
from ._threads import THREAD_MIN_WORK, Beside, halves, side_by_side, threads_allowed, threads_pay_off

__all__ = ["THREAD_MIN_WORK", "threads_pay_off", "threads_allowed", "halves", "Beside", "side_by_side",
           "aligned_empty", "aligned_copy", "padded", "BLOCK", "blocks", "huge_pages", "HUGE_PAGES_MIN_POINTS",
           "MALLOC_HUGE_PAGES", "restart_with_malloc_huge_pages",
           "slab_order", "SLAB_ORDER_MIN_POINTS", "jit", "executable_cache"]
