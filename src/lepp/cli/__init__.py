"""The `lepp` command: one module per subcommand (`lepp mesh`, `quality`, `plot`, `stats`)."""

from ._main import main

__all__ = ["main"]
