"""How much memory a run needs at least, against what this machine has: refuse up front what cannot run.

`lepp mesh` peaks at about 600 bytes a point at 1e6 points; the points,
the triangulation and the labels alone take over `MIN_BYTES_PER_POINT`,
so inputs that need more than the machine's physical memory at that rate
cannot finish, and are refused with one line instead of being killed (or
taking the machine down) hours later.
"""

from __future__ import annotations

import os

__all__ = ["MIN_BYTES_PER_POINT", "physical_memory", "bytes_text", "too_big"]

MIN_BYTES_PER_POINT = 200


def physical_memory() -> int | None:
    """Physical memory of this machine in bytes (None where unknown)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return None


def bytes_text(n: float) -> str:
    """`n` bytes for people: `"24.6 GB"`."""
    for unit in ("bytes", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.3g} {unit}"
        n /= 1000


def too_big(points: float, count: str | None = None) -> str | None:
    """Why `points` points (an estimate is fine; `count`: how to write that number, default `%.3g`)
    cannot be meshed on this machine, or None if they may be."""
    memory = physical_memory()
    if not memory or points * MIN_BYTES_PER_POINT <= memory:
        return None
    return (f"{count or f'{points:.3g}'} points need more than {bytes_text(points * MIN_BYTES_PER_POINT)} of memory; this machine "
            f"has {bytes_text(memory)} (at most about {memory // MIN_BYTES_PER_POINT:.2g} points)")
