"""`lepp._accel`'s memory devices: huge pages."""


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
