"""Phases 4-5 on the host: region trees, barrier-edge tips, the repair, boundary assembly, `mesh`.

`mesh` is the driver: triangulation → exact longest edges → labels →
regions (JAX) → tips and the repair (NumPy) → the boundary walk over the
region trees → a `PolygonMesh` of CSR polygons. Its phases read top to
bottom in `lepp/polygons/_mesh.py`. The repair criteria
(`Repair`, `REPAIR_NAMES`) import no JAX: the command line reads them first.
"""

from .._namespace import lazy_namespace as _lazy_namespace

# The names of `__init__.pyi`, each imported from its module when first used: importing one module of
# this package imports none of the others (lepp._namespace).
__getattr__, __dir__, __all__ = _lazy_namespace(__name__, __file__)
