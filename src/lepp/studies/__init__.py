"""Studies of the meshes: the paper's Table 1 statistics, Voronoi comparisons, polygon quality, plots.

The names the command line reads first (`METRICS`, `add_stats_arguments`)
import no JAX (`lepp.studies._metrics`, `lepp.studies._options`).
"""

from .._namespace import lazy_namespace as _lazy_namespace

# The names of `__init__.pyi`, each imported from its module when first used: importing one module of
# this package imports none of the others (lepp._namespace).
__getattr__, __dir__, __all__ = _lazy_namespace(__name__, __file__)
