"""The triangulation: points, counter-clockwise triangles, half-edge twins (host, NumPy).

Everything the later stages rest on: the `Triangulation` type and its
validating builders (arrays, Delaunay through Triangle or Qhull, Triangle's
files), the half-edge conventions, shape buckets for padding, and the exact
geometry helpers (power-of-two normalisation, exact orientations). No JAX
kernel is imported here.
"""

from .._namespace import lazy_namespace as _lazy_namespace

# The names of `__init__.pyi`, each imported from its module when first used: importing one module of
# this package imports none of the others (lepp._namespace).
__getattr__, __dir__, __all__ = _lazy_namespace(__name__, __file__)
