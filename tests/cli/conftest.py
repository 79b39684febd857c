"""Shared by the CLI tests: no run writes JAX's persistent compilation cache (`lepp.cli.main` would enable it)."""

import pytest


@pytest.fixture(autouse=True)
def _no_persistent_cache(monkeypatch):
    monkeypatch.setenv("LEPP_NO_COMPILE_CACHE", "1")
