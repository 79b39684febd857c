"""64-byte aligned host buffers, and passes in blocks.

NumPy aligns large buffers to 16 bytes only; `jnp.asarray` copies a 64-byte
aligned buffer to an XLA:CPU device array several times faster
(docs/performance.md). The triangulation's arrays are allocated here.

`blocks(n)` cuts a pass over `n` items into fixed-size slices, so that its
temporaries stay small: in cache, and in memory the allocator reuses. A
fresh large temporary has its pages faulted in on first touch, which on a
virtual machine can cost more than the arithmetic (docs/performance.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["aligned_empty", "aligned_copy", "padded", "BLOCK", "blocks"]

#: Items per block of `blocks`: temporaries of a few MB.
BLOCK = 1 << 16


def blocks(n: int, size: int = BLOCK) -> list[slice]:
    """`range(n)` as consecutive slices of `size` items (the last one shorter; none for `n = 0`)."""
    return [slice(s, min(s + size, n)) for s in range(0, n, size)]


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
