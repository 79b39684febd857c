"""Reading and writing: points, Triangle's files, `.poly` domains, OFF, meshio formats, stats JSON.

Every input goes through one reader table (`read_input`, `supported_inputs`).
"""

from .._namespace import lazy_namespace as _lazy_namespace

# The names of `__init__.pyi`, each imported from its module when first used: importing one module of
# this package imports none of the others (lepp._namespace).
__getattr__, __dir__, __all__ = _lazy_namespace(__name__, __file__)
