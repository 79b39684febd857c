"""Half-edge arithmetic of the data layout: half-edge `h = 3t + j` runs from
`triangles[t, j]` to `triangles[t, (j + 1) % 3]`.

Plain integer arithmetic: works on NumPy and JAX arrays alike (jittable).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import jax

__all__ = ["next_half_edge", "prev_half_edge"]


def next_half_edge(h: jax.Array) -> jax.Array:
    """`3t + (j + 1) % 3` for `h = 3t + j`. Jittable; any integer shape."""
    return h - h % 3 + (h + 1) % 3


def prev_half_edge(h: jax.Array) -> jax.Array:
    """`3t + (j + 2) % 3` for `h = 3t + j`. Jittable; any integer shape."""
    return h - h % 3 + (h + 2) % 3


