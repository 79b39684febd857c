"""The `lepp` command: one module per subcommand (`lepp mesh`, `quality`, `plot`, `stats`)."""

import sys

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Run `lepp` with `argv` (`lepp.cli._main.main`); returns the exit status.

    Without `argv` (the program itself) a forked child may first start
    reading a large Triangle input, before the meshing code and JAX are
    imported (`lepp.cli._background_read.start_early`). `lepp --help` and
    the parsing of a `lepp mesh` command line import no JAX.
    """
    early = None
    if argv is None:
        from ._background_read import start_early

        early = start_early(sys.argv[1:])
    try:
        from ._main import main as run  # (no JAX yet: the command imports it once its arguments are parsed)
    except BaseException:  # (interrupted) do not leave the child behind
        if early is not None:
            early.close()
        raise
    return run(argv, early=early)
