"""Every speed device of lepp in one place (private): host threads with one policy, aligned buffers,
passes in blocks, huge pages (off for the `lepp` program's small inputs; for large ones, malloc's too), Triangle's input order, compiled
kernels kept on disk (`jit`, `executable_cache`), large float text parsed by Arrow where pyarrow is installed
(`fast_floats`).

The algorithm modules call these and read as the method does; nothing else
in the package starts a thread or aligns a buffer. `THREAD_MIN_WORK` is the
one threading policy; `LEPP_NO_THREADS=1` (or a one-CPU affinity) turns
every thread off.
"""

from .._namespace import lazy_namespace as _lazy_namespace

# The names of `__init__.pyi`, each imported from its module when first used: importing one module of
# this package imports none of the others (lepp._namespace).
__getattr__, __dir__, __all__ = _lazy_namespace(__name__, __file__)
