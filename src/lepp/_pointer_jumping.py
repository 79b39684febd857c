"""Pointer jumping: the first marked element along every linked chain.

Shared by the region kernel (chains of longest-edge neighbours ending at a
region's root) and the fan kernel (rotations around a vertex ending at a
frontier half-edge).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

__all__ = ["first_marked", "NOT_CONVERGED"]

#: Error code: the chains did not all reach a marked element within the round cap.
NOT_CONVERGED = 1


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

    **Returns:** `(first, error)`: `(n,)` int32, and an int32 scalar that is
    `NOT_CONVERGED` if some chain did not reach a marked element (a cycle of
    unmarked elements, i.e. corrupt input), else 0. Jittable.

    Invariant: no element strictly between `i` and `ptr[i]` is marked, so
    `ptr[i] := ptr[ptr[i]]` is safe whenever `ptr[i]` is unmarked; each round
    doubles the distance covered.
    """
    n = succ.shape[0]
    cap = max_rounds(n) if rounds is None else rounds
    ptr = jnp.where(marked, jnp.arange(n, dtype=succ.dtype), succ)

    def pending(p):
        return ~marked[p]

    def cond(state):
        r, p = state
        return (r < cap) & jnp.any(pending(p))

    def body(state):
        r, p = state
        return r + 1, jnp.where(pending(p), p[p], p)

    _, ptr = jax.lax.while_loop(cond, body, (jnp.int32(0), ptr))
    error = jnp.where(jnp.any(pending(ptr)), NOT_CONVERGED, 0).astype(jnp.int32)
    return ptr, error
