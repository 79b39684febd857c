"""Tests by subject: one folder per subpackage of src/lepp (triangulation, kernels, analysis, batch,
polygons, io, studies, cli, _accel).

The shared helpers stay here at tests/ (`reference.py`, `triangulations.py`, `precision.py`,
`repair_checks.py`) and are put on `sys.path` below, so every folder (and property_tests/) imports
them by name. Test modules never import each other: what two of them share is a helper. The
folders have no `__init__.py`, so pytest imports each test module by its file name: keep those
names unique across folders.
"""

import os
import sys

import pytest

# JAX's x64 mode is set by the root conftest.py (`--x64=on|off`, default on).
sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(autouse=True)
def _no_compile_cache(monkeypatch):
    """No in-process run of the command (`lepp.cli.main`) turns on the caches of compiled kernels.

    It would write into the user's cache folder and turn them on for the rest of
    the test process; tests/_accel/test_executables.py tests them in subprocesses.
    """
    monkeypatch.setenv("LEPP_NO_COMPILE_CACHE", "1")
