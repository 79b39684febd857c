"""`lepp._accel`'s memory devices: huge pages, free heap pages handed back."""

import platform
import sys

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


def test_release_free_memory_only_for_large_inputs(monkeypatch):
    from lepp._accel import _buffers

    assert not _buffers.release_free_memory(_buffers.RELEASE_MIN_TRIANGLES - 1)
    glibc = _buffers._malloc_trim() is not None
    assert _buffers.release_free_memory(_buffers.RELEASE_MIN_TRIANGLES) == glibc
    if sys.platform.startswith("linux") and platform.libc_ver()[0] == "glibc":
        assert glibc


def test_meshes_do_not_change_when_memory_is_released_between_phases(monkeypatch):
    import lepp
    from lepp._accel import _buffers

    pts = np.random.default_rng(3).random((3000, 2))
    before = lepp.mesh(pts)
    calls = []
    real = _buffers.release_free_memory
    monkeypatch.setattr(_buffers, "RELEASE_MIN_TRIANGLES", 0)
    monkeypatch.setattr("lepp.polygons._mesh.release_free_memory", lambda n: calls.append(n) or real(n))
    after = lepp.mesh(pts)
    assert len(calls) == 4 and calls[1:] == [before.triangulation.num_triangles] * 3
    for name in ("offsets", "vertices", "half_edges", "polygon_of_triangle"):
        np.testing.assert_array_equal(getattr(after, name), getattr(before, name))
