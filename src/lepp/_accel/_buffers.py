"""64-byte aligned host buffers, and passes in blocks.

NumPy aligns large buffers to 16 bytes only; `jnp.asarray` copies a 64-byte
aligned buffer to an XLA:CPU device array several times faster
(docs/performance.md). The triangulation's arrays are allocated here.

`blocks(n)` cuts a pass over `n` items into fixed-size slices, so that its
temporaries stay small: in cache, and in memory the allocator reuses. A
fresh large temporary has its pages faulted in on first touch, which on a
virtual machine can cost more than the arithmetic (docs/performance.md).

`restart_with_malloc_huge_pages()` starts the `lepp` program again, for
large inputs, with glibc's malloc asking for huge pages too (XLA's and
Triangle's buffers).

`huge_pages(False)` stops NumPy from asking for transparent huge pages for
its large arrays: where the kernel compacts memory to serve them on the
fault (`defrag` set to `madvise`, a common default), a fault can stall, and
the same `from_arrays` call then varies several-fold; with 1e7 points the
4 kB faults cost more than the stalls (docs/performance.md). The `lepp`
program turns huge pages off for its own process below
`HUGE_PAGES_MIN_POINTS`; a library user can set `NUMPY_MADVISE_HUGEPAGE=0`
instead.
"""

from __future__ import annotations

import os
import sys

import numpy as np

__all__ = ["aligned_empty", "aligned_copy", "padded", "BLOCK", "blocks", "huge_pages", "HUGE_PAGES_MIN_POINTS",
           "MALLOC_HUGE_PAGES", "restart_with_malloc_huge_pages"]

#: Items per block of `blocks`: temporaries of a few MB.
BLOCK = 1 << 16


def blocks(n: int, size: int = BLOCK, *, start: int = 0) -> list[slice]:
    """`range(start, n)` as consecutive slices of `size` items (the last one shorter; none if empty)."""
    return [slice(s, min(s + size, n)) for s in range(start, n, size)]


#: From this many points the `lepp` program lets NumPy use huge pages: there the 4 kB page faults of
#: gigabytes of arrays cost more than the stalls (docs/performance.md).
HUGE_PAGES_MIN_POINTS = 5_000_000


def huge_pages(enabled: bool) -> bool:
    """Turn NumPy's `madvise(MADV_HUGEPAGE)` of large arrays on or off for the arrays allocated from now on,
    unless the environment sets `NUMPY_MADVISE_HUGEPAGE` itself (the user's choice wins). True if set here."""
    if "NUMPY_MADVISE_HUGEPAGE" in os.environ:
        return False
    try:
        from numpy._core.multiarray import _set_madvise_hugepage
    except ImportError:  # another NumPy layout: leave it
        return False
    _set_madvise_hugepage(bool(enabled))
    return True


#: glibc's tunable that makes its malloc ask for transparent huge pages (glibc 2.35 and later).
MALLOC_HUGE_PAGES = "glibc.malloc.hugetlb=1"


def restart_with_malloc_huge_pages() -> None:
    """Start this program again with glibc's malloc asking for transparent huge pages, if it pays and can.

    `huge_pages` reaches NumPy's arrays only; XLA:CPU's buffers and
    Triangle's come from malloc, whose `GLIBC_TUNABLES` are read only when a
    process starts. So this sets `glibc.malloc.hugetlb=1` and replaces the
    process by the same command line (`os.execve` of `sys.orig_argv`: same
    pid, same open files). The caller decides that the input is large enough
    to pay for a second start (`HUGE_PAGES_MIN_POINTS`; docs/performance.md).
    Returns, doing nothing, where it is set already, where the environment
    chooses itself (`GLIBC_TUNABLES` naming `glibc.malloc.hugetlb`, or
    `NUMPY_MADVISE_HUGEPAGE`), or off Linux with glibc 2.35 or later.
    """
    tunables = os.environ.get("GLIBC_TUNABLES", "")
    if "glibc.malloc.hugetlb" in tunables or "NUMPY_MADVISE_HUGEPAGE" in os.environ or not _glibc_at_least(2, 35):
        return
    env = {**os.environ, "GLIBC_TUNABLES": f"{tunables}:{MALLOC_HUGE_PAGES}" if tunables else MALLOC_HUGE_PAGES}
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    os.execve(sys.executable, sys.orig_argv, env)


def _glibc_at_least(major: int, minor: int) -> bool:
    """Whether this is Linux with glibc `major.minor` or later."""
    try:
        name, version = os.confstr("CS_GNU_LIBC_VERSION").split()
        return sys.platform == "linux" and name == "glibc" and tuple(map(int, version.split(".")[:2])) >= (major, minor)
    except (AttributeError, ValueError, OSError):
        return False


def aligned_empty(shape, dtype, align: int = 64) -> np.ndarray:
    """An uninitialised array whose data starts on an `align`-byte boundary (host).

    NumPy aligns large buffers to 16 bytes only; `jnp.asarray` copies a
    64-byte aligned one to an XLA:CPU device array faster (docs/performance.md).
    """
    dtype = np.dtype(dtype)
    shape = (shape,) if np.isscalar(shape) else tuple(shape)
    size = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(size + align, dtype=np.uint8)
    start = -raw.ctypes.data % align
    return raw[start : start + size].view(dtype).reshape(shape)


def aligned_copy(a: np.ndarray, dtype=None) -> np.ndarray:
    """A copy of `a` (cast to `dtype`) in a 64-byte aligned buffer (see `aligned_empty`)."""
    out = aligned_empty(a.shape, a.dtype if dtype is None else dtype)
    np.copyto(out, a, casting="unsafe")
    return out


def padded(a, n: int, fill) -> np.ndarray:
    """`a` extended along axis 0 to `n` rows of `fill`, in a 64-byte aligned buffer.

    Filled in place (one write per element, where a concatenation writes
    twice), aligned for `jnp.asarray` (see `aligned_empty`).
    """
    a = np.asarray(a)
    out = aligned_empty((n,) + a.shape[1:], a.dtype)
    out[: a.shape[0]] = a
    out[a.shape[0] :] = fill
    return out
