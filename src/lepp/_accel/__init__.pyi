"""Names of `lepp._accel` and their modules (imported lazily: `__init__.py`)."""

from ._buffers import (BLOCK, HUGE_PAGES_MIN_POINTS, MALLOC_HUGE_PAGES, aligned_copy, aligned_empty, blocks, huge_pages,
                       padded, restart_with_malloc_huge_pages)
from ._executables import executable_cache, jit
from ._order import SLAB_ORDER_MIN_POINTS, slab_order
from ._parse import ARROW_PARSE_MIN_BYTES, fast_floats
from ._threads import THREAD_MIN_WORK, Beside, halves, side_by_side, threads_allowed, threads_pay_off

__all__ = ["THREAD_MIN_WORK", "threads_pay_off", "threads_allowed", "halves", "Beside", "side_by_side",
           "aligned_empty", "aligned_copy", "padded", "BLOCK", "blocks", "huge_pages", "HUGE_PAGES_MIN_POINTS",
           "MALLOC_HUGE_PAGES", "restart_with_malloc_huge_pages",
           "slab_order", "SLAB_ORDER_MIN_POINTS", "jit", "executable_cache", "fast_floats", "ARROW_PARSE_MIN_BYTES"]
