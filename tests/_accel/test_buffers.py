"""`lepp._accel`'s memory devices: huge pages, blocks."""

import numpy as np


def test_huge_pages_follow_the_environment_first(monkeypatch):
    from numpy._core.multiarray import _set_madvise_hugepage

    from lepp._accel import huge_pages

    before = _set_madvise_hugepage(True)  # returns the previous setting
    try:
        monkeypatch.setenv("NUMPY_MADVISE_HUGEPAGE", "1")
        assert not huge_pages(False) and _set_madvise_hugepage(True)  # the user's choice is kept
        monkeypatch.delenv("NUMPY_MADVISE_HUGEPAGE")
        assert huge_pages(False) and not _set_madvise_hugepage(False)
        assert huge_pages(True) and _set_madvise_hugepage(True)
    finally:
        _set_madvise_hugepage(before)


def test_blocks_cover_the_range_once():
    from lepp._accel import blocks

    for n, size, start in ((0, 4, 0), (10, 4, 0), (10, 4, 3), (10, 4, 10), (9, 3, 0)):
        parts = blocks(n, size, start=start)
        covered = np.concatenate([np.arange(s.start, s.stop) for s in parts]) if parts else np.zeros(0, int)
        np.testing.assert_array_equal(covered, np.arange(start, n))
        assert all(0 < s.stop - s.start <= size for s in parts)


_RESTART = """
import os
print(os.environ.get("GLIBC_TUNABLES"), flush=True)
from lepp._accel import restart_with_malloc_huge_pages
restart_with_malloc_huge_pages()
print("returned", flush=True)
"""


def test_restart_with_malloc_huge_pages_once_unless_the_environment_chooses():
    """The process starts again once with glibc's tunable added to the user's; a tunable or NumPy setting
    of the user's own means no restart."""
    import os
    import subprocess
    import sys

    from lepp._accel import MALLOC_HUGE_PAGES
    from lepp._accel._buffers import _glibc_at_least  # internal: whether this libc has the tunable

    def run(**env):
        base = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", "NUMPY_MADVISE_HUGEPAGE")}
        r = subprocess.run([sys.executable, "-c", _RESTART], env={**base, **env}, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r.stdout.splitlines()

    if _glibc_at_least(2, 35):
        assert run() == ["None", MALLOC_HUGE_PAGES, "returned"]
        assert run(GLIBC_TUNABLES="glibc.malloc.arena_max=2") == [
            "glibc.malloc.arena_max=2", f"glibc.malloc.arena_max=2:{MALLOC_HUGE_PAGES}", "returned"]
    else:
        assert run() == ["None", "returned"]
    assert run(GLIBC_TUNABLES="glibc.malloc.hugetlb=0") == ["glibc.malloc.hugetlb=0", "returned"]
    assert run(NUMPY_MADVISE_HUGEPAGE="0") == ["None", "returned"]
