"""Error codes of the kernels, and the errors raised on the host when one is non-zero.

Kernels never assert on traced values: they return an int32 scalar error
code (as jax-md's partition kernels and diffrax's `RESULTS` do), 0 when all
is well. Each failure has its own bit of `ErrorCode`, so codes from several
kernels merge with `combine` (a bitwise OR, jittable) without losing any of
them, and `describe` / `raise_on_error` decode a code into one message per
set bit. The host drivers (`lepp.analyze`, `lepp.mesh`, the batch drivers)
turn a non-zero code into one of the exceptions below.

| bit | `ErrorCode` | set by |
|---|---|---|
| 1 | `POINTER_JUMPING_CAP` (old name `NOT_CONVERGED`) | `first_marked`, `find_regions` |
| 2 | `FAN_NOT_CLOSED` | `fan_starts`, `walk_successors`, `polygon_walk` |
| 4 | `CORRUPT_TWINS` | `region_vertex_counts` |
| 8 | `DUPLICATE_SEARCH_CAP` | `region_vertex_counts` |
| 16 | `MULTIPLE_CYCLES` | `rank_walks`, `polygon_walk` |
| 32 | `BROKEN_TREES` | `lepp.mesh` (host check of `tree_walk`) |

All of them mean corrupt triangulation arrays (or, for a kernel called
directly, inconsistent arguments): none can be set by a valid input.
"""

from __future__ import annotations

import enum

import jax.numpy as jnp

__all__ = ["ErrorCode", "combine", "error_if", "describe", "KernelError", "MeshError", "raise_on_error"]


class ErrorCode(enum.IntFlag):
    """One bit per kernel failure; a kernel's error code is an int32 OR of these (0: no error).

    - `POINTER_JUMPING_CAP`: `first_marked` hit its cap on doubling rounds
      (`ceil(log2 n) + 1` by default, enough for any chain that ends): some
      chain never reaches a marked element, i.e. the links have a cycle of
      unmarked elements. From `find_regions`: the longest-edge parents form
      a cycle (a Lepp that loops), which the strict edge order rules out.
    - `FAN_NOT_CLOSED`: `fan_starts` found a vertex around which rotating
      across non-frontier edges never meets a frontier half-edge, so the
      fan never ends (Lemma 2.4 rules this out for valid labels).
    - `CORRUPT_TWINS`: `region_vertex_counts` found `twins[twins[h]] != h`
      for some half-edge (twins not an involution).
    - `DUPLICATE_SEARCH_CAP`: the hash rounds of `region_vertex_counts`'
      duplicate `(vertex, region)` search hit their cap with pairs still
      open (every round settles at least one pair, so this is a safeguard).
    - `MULTIPLE_CYCLES`: `rank_walks` / `polygon_walk` found a group whose
      frontier half-edges form more than one cycle (some cycle never meets
      the group's leader).
    - `BROKEN_TREES`: `lepp.mesh`'s host walk (`tree_walk`) found that the
      triangle trees do not cover every valid triangle exactly once.
    """

    POINTER_JUMPING_CAP = 1
    FAN_NOT_CLOSED = 2
    CORRUPT_TWINS = 4
    DUPLICATE_SEARCH_CAP = 8
    MULTIPLE_CYCLES = 16
    BROKEN_TREES = 32


#: One line per bit, in bit order (`describe`).
MESSAGES = {
    ErrorCode.POINTER_JUMPING_CAP: "pointer jumping hit its round cap (ceil(log2 n) + 1 by default): "
                                   "some chain never reaches a marked element (the links form a cycle)",
    ErrorCode.FAN_NOT_CLOSED: "a fan did not close: rotating around some vertex never meets a frontier half-edge",
    ErrorCode.CORRUPT_TWINS: "corrupt twins: twins[twins[h]] != h for some half-edge (not an involution)",
    ErrorCode.DUPLICATE_SEARCH_CAP: "the duplicate (vertex, region) search hit its cap of hash rounds "
                                    "with pairs still open",
    ErrorCode.MULTIPLE_CYCLES: "a boundary walk has several cycles: some group's frontier half-edges "
                               "do not form one cycle",
    ErrorCode.BROKEN_TREES: "the triangle trees do not cover every valid triangle exactly once",
}

_ALL = 0
for _bit in MESSAGES:
    _ALL |= int(_bit)


def combine(a, b):
    """Merge two error codes: their bitwise OR, an int32 scalar (or array, elementwise). Jittable.

    Unlike `jnp.maximum`, no failure hides another: every bit set in `a` or
    `b` is set in the result.
    """
    return jnp.bitwise_or(jnp.asarray(a, jnp.int32), jnp.asarray(b, jnp.int32))


def error_if(cond, code: ErrorCode):
    """`code` where the traced bool `cond` holds, else 0, as an int32 scalar (array). Jittable."""
    return jnp.where(cond, jnp.int32(int(code)), jnp.int32(0))


def describe(code) -> list[str]:
    """One message per bit set in `code` (int, NumPy or 0-d JAX array), in bit order; `[]` for 0.

    Bits that are no `ErrorCode` get one message naming them.
    """
    c = int(code)
    out = [msg for bit, msg in MESSAGES.items() if c & int(bit)]
    if c & ~_ALL:
        out.append(f"unknown error bits {c & ~_ALL:#x}")
    return out


class KernelError(RuntimeError):
    """A kernel reported a non-zero error code (corrupt triangulation arrays)."""


class MeshError(KernelError):
    """A stage of `lepp.mesh` reported an error (corrupt triangulation arrays)."""


def raise_on_error(code, where: str, exc: type[KernelError] = KernelError) -> None:
    """Raise `exc` if the error `code` (int or 0-d array) is non-zero, with one message per set bit.

    The message reads `"<where>: <message>; <message> (corrupt triangulation
    arrays?)"`, the messages those of `describe(code)`.
    """
    msgs = describe(code)
    if msgs:
        raise exc(f"{where}: {'; '.join(msgs)} (corrupt triangulation arrays?)")
