"""The one error type of the command line."""

__all__ = ["CLIError"]


class CLIError(Exception):
    """An error to report to the user as `lepp: error: <message>` (exit status 2)."""
