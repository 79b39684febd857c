"""Dtype-aware tolerances for comparing lepp's results with float64 NumPy references.

With JAX's x64 on (`--x64=on`, the default) the kernels compute in float64
and every tolerance below is the float64 one the test asks for, unchanged.
With x64 off (`--x64=off`, JAX's default and the users' mode) they return
float32 and the tolerance widens to `ulps` float32 epsilons, relative to the
value and to `scale` (the size of the quantity's unit, e.g. the squared
extent of the points for areas; default: the largest reference value), and
never below the float64 one.
"""

import numpy as np
import pytest


def _eps(result) -> float:
    dt = np.asarray(result).dtype
    return float(np.finfo(dt).eps) if np.issubdtype(dt, np.floating) else 0.0


def tolerances(result, rtol: float, atol: float = 0.0, *, desired=None, scale=None, ulps: float = 16):
    """`(rtol, atol)` for comparing `result`: as given for float64 results, wider for float32 ones."""
    eps = _eps(result)
    if eps <= np.finfo(np.float64).eps:
        return rtol, atol
    if scale is None:
        ref = np.abs(np.asarray(result if desired is None else desired, dtype=np.float64))
        scale = float(ref.max()) if ref.size else 1.0
    return max(rtol, ulps * eps), max(atol, ulps * eps * scale)


def assert_close(actual, desired, rtol: float = 1e-7, atol: float = 0.0, *, scale=None, ulps: float = 16,
                 **kw):
    """`np.testing.assert_allclose` with `tolerances(actual, ...)`."""
    r, a = tolerances(actual, rtol, atol, desired=desired, scale=scale, ulps=ulps)
    np.testing.assert_allclose(actual, desired, rtol=r, atol=a, **kw)


def approx(result, expected, rel: float, *, scale=None, ulps: float = 16):
    """`pytest.approx(expected, rel=...)` with `tolerances(result, rel)` (its default `abs` for float64)."""
    if _eps(result) <= np.finfo(np.float64).eps:
        return pytest.approx(expected, rel=rel)
    r, a = tolerances(result, rel, 0.0, desired=expected, scale=scale, ulps=ulps)
    return pytest.approx(expected, rel=r, abs=a)


def isclose(result, expected, rtol: float, atol: float = 0.0, *, scale=None, ulps: float = 16) -> bool:
    """`np.isclose` of scalars with `tolerances(result, ...)`."""
    r, a = tolerances(result, rtol, atol, desired=expected, scale=scale, ulps=ulps)
    return bool(np.isclose(result, expected, rtol=r, atol=a))
