"""Pointer jumping: the first marked element along every linked chain.

Shared by the region kernel (chains of longest-edge neighbours ending at a
region's root) and the fan kernel (rotations around a vertex ending at a
frontier half-edge).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from ..errors import ErrorCode, error_if

__all__ = ["first_marked", "NOT_CONVERGED"]

#: Old name of `ErrorCode.POINTER_JUMPING_CAP` (chains did not all reach a marked element within the cap).
NOT_CONVERGED = ErrorCode.POINTER_JUMPING_CAP


def max_rounds(n: int) -> int:
    """Rounds that always suffice for chains over `n` elements: ceil(log2 n) + 1."""
    return int(math.ceil(math.log2(max(n, 2)))) + 1


def first_marked(succ: jax.Array, marked: jax.Array, rounds: int | None = None):
    """For every `i`, the first `j` in `i, succ[i], succ[succ[i]], ...` with `marked[j]`.

    **Arguments:**

    - `succ`: `(n,)` int32 successor of every element (in range `[0, n)`).
    - `marked`: `(n,)` bool.
    - `rounds`: static cap on doubling rounds; default `max_rounds(n)`, which
      suffices for any chain that reaches a marked element.

    **Returns:** `(first, error)`: `(n,)` int32, and an int32 `ErrorCode`
    scalar: `ErrorCode.POINTER_JUMPING_CAP` (old name `NOT_CONVERGED`) if
    some chain did not reach a marked element within `rounds` (with the
    default cap: a cycle of unmarked elements, i.e. corrupt input), else 0.
    Jittable.

    Invariant: no element strictly between `i` and `ptr[i]` is marked, so
    `ptr[i] := ptr[ptr[i]]` is safe whenever `ptr[i]` is unmarked; each round
    doubles the distance covered. Needs `n < 2**30` (the pointer and a flag
    share one int32).
    """
    n = succ.shape[0]
    cap = max_rounds(n) if rounds is None else rounds
    i = jnp.arange(n, dtype=jnp.int32)
    ptr = jnp.where(marked, i, succ.astype(jnp.int32))
    # Pack the pointer and "its target is marked" into one int32, 2 * ptr + flag:
    # one gather per round then moves the pointer *and* its flag (a marked
    # element points to itself with flag 1, so jumping from it changes
    # nothing and no select is needed), and the stop test reads the fresh
    # flags instead of gathering `marked` again (3 gathers a round -> 1).
    state = 2 * ptr + marked[ptr].astype(jnp.int32)

    def cond(s):
        r, _, pending = s
        return (r < cap) & pending

    def body(s):
        r, e, _ = s
        e = e[e >> 1]
        return r + 1, e, jnp.any((e & 1) == 0)

    _, state, pending = jax.lax.while_loop(
        cond, body, (jnp.int32(0), state, jnp.any((state & 1) == 0))
    )
    return state >> 1, error_if(pending, ErrorCode.POINTER_JUMPING_CAP)
