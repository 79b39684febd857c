"""Lazy package namespaces: a package's names are imported from their modules when first used.

A package's `__init__.pyi` lists its public names, one `from .module import
name` line per module (`from . import sub` for a subpackage), and its
`__all__`: what readers and type checkers see. Its `__init__.py` runs
`__getattr__, __dir__, __all__ = lazy_namespace(__name__, __file__)`
(PEP 562), so importing the package, or one module of it, imports none of
the others. `lepp`, `lepp.triangulation`, `lepp._accel`, `lepp.io`,
`lepp.polygons` and `lepp.studies` are built this way, so that the `lepp`
program can fork its Triangle-file reader before JAX is imported
(`lepp.cli._background_read.start_early`) and parse its command line without
it.
"""

from __future__ import annotations

import ast
import importlib
import os
import sys
from typing import Callable

__all__ = ["lazy_namespace"]


def lazy_namespace(package: str, init_file: str) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """`(__getattr__, __dir__, __all__)` of the package `package` from the stub beside `init_file`.

    **Arguments:** `package` the package's `__name__`; `init_file` its
    `__init__.py` (`__file__`), with `__init__.pyi` beside it.

    **Returns:** `__getattr__(name)`, which imports the module that the
    stub names for `name` (the subpackage itself for `from . import name`),
    keeps the value in the package's namespace (later lookups are plain) and
    returns it, `AttributeError` for a name the stub does not list;
    `__dir__()`; and the stub's `__all__` (a new list). `ValueError` if the
    stub has no `__all__` or a name in it that it does not import.
    """
    stub = os.path.splitext(init_file)[0] + ".pyi"
    with open(stub, encoding="utf-8") as f:
        tree = ast.parse(f.read(), stub)
    home: dict[str, str | None] = {}  # name -> its module (None: a subpackage of that name)
    names = None
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            for alias in node.names:
                home[alias.asname or alias.name] = node.module
        elif isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            names = list(ast.literal_eval(node.value))
    if names is None or not set(names) <= set(home):
        raise ValueError(f"{stub}: needs an __all__ of names it imports")

    def __getattr__(name: str):
        if name not in home:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = home[name]
        if module is None:
            value = importlib.import_module(f"{package}.{name}")
        else:
            value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(home))

    return __getattr__, __dir__, names
