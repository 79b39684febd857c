"""JAX's x64 mode for the whole test run (tests/ and property_tests/).

`--x64=on` (the default) turns `jax_enable_x64` on, as the float64 NumPy
references of most tests want; `--x64=off` leaves JAX in its default mode,
the one users have (float32 JAX arrays; the library follows the input dtype
and never turns x64 on itself). `make test` runs both passes.

Tests that need float64 JAX arithmetic (gradients against finite differences
at 1e-9, float64 dtype assertions) carry `@pytest.mark.x64_only`; the `off`
pass skips them.
"""

import jax
import pytest


def pytest_addoption(parser):
    parser.addoption(
        "--x64", choices=("on", "off"), default="on",
        help="JAX's jax_enable_x64 for the run: on (default) or off (JAX's default, the users' mode)",
    )


def pytest_configure(config):
    # before collection imports any test module (and so before any JAX array exists)
    jax.config.update("jax_enable_x64", config.getoption("x64") == "on")
    config.addinivalue_line("markers", "x64_only: needs float64 JAX arithmetic; skipped with --x64=off")


def pytest_report_header(config):
    return f"jax_enable_x64: {jax.config.jax_enable_x64} (--x64={config.getoption('x64')})"


def pytest_collection_modifyitems(config, items):
    if config.getoption("x64") == "on":
        return
    skip = pytest.mark.skip(reason="needs float64 JAX arithmetic (x64_only); run with --x64=on")
    for item in items:
        if "x64_only" in item.keywords:
            item.add_marker(skip)
