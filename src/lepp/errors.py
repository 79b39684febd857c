"""Errors raised on the host when a kernel reports a non-zero error code.

Kernels never assert on traced values: they return int32 error codes (as
jax-md does), and the host drivers (`lepp.analyze`, `lepp.mesh`, the batch
drivers) turn a non-zero code into one of these exceptions.
"""

from __future__ import annotations

__all__ = ["KernelError", "MeshError", "raise_on_error"]


class KernelError(RuntimeError):
    """A kernel reported a non-zero error code (corrupt triangulation arrays)."""


class MeshError(KernelError):
    """A stage of `lepp.mesh` reported an error (corrupt triangulation arrays)."""


def raise_on_error(code, what: str, error: type[KernelError] = KernelError) -> None:
    """Raise `error` naming `what` if the scalar error `code` (int or 0-d array) is non-zero."""
    if int(code) != 0:
        raise error(f"{what} failed with error code {int(code)}: corrupt triangulation arrays?")
