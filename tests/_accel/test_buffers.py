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
