"""The repair criteria: how a polygon with barrier-edge tips is split (paper, Section 3.3).

At a tip, the candidate edges are the internal edges incident to it, taken
clockwise from the barrier edge (`lepp.polygons._repair`). Criteria:

- `"max-area"` (the paper, Definitions 3.1-3.2): with `A` the polygon's area
  and `b` its number of tips, `A_opt = A / (b + 1)`; walk the candidates
  computing `dA = |min(A1, A2) - A_opt|` and take the last one before `dA`
  stops decreasing (differences below `2^-40 A` are ties).
- `"middle"` (the Polylla C++ code): the middle candidate, index `m // 2`
  of `m` candidates.
- `"none"`: find the tips, cut nothing; `"polylla"`: the C++ reference's
  whole algorithm (`lepp.polygons._polylla`).

No JAX here: the command line reads `REPAIR_NAMES` before JAX is imported.
"""

from __future__ import annotations

import enum
from typing import Literal

__all__ = ["Repair", "REPAIR_NAMES", "Criterion"]


class Repair(str, enum.Enum):
    """The repair criterion (module docs); compares equal to its string value.

    - `MAX_AREA` (`"max-area"`): the paper's maximum-area criterion, the default;
    - `MIDDLE` (`"middle"`): the middle internal edge at each tip (Polylla's C++);
    - `NONE` (`"none"`): find the tips, cut nothing (polygons may be non-simple);
    - `POLYLLA` (`"polylla"`): the C++ reference's whole algorithm, polygon for
      polygon and in its order, its missed tips fixed (`lepp.polygons._polylla`;
      only `lepp.mesh` runs it, `repair_barriers` does not).
    """

    MAX_AREA = "max-area"
    MIDDLE = "middle"
    NONE = "none"
    POLYLLA = "polylla"

    @classmethod
    def parse(cls, value) -> "Repair":
        """`value` (a `Repair` or its string) as a `Repair`; `ValueError` naming the choices otherwise."""
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f"unknown repair criterion {value!r}; use {', '.join(repr(r.value) for r in cls)}") from None


#: The names the command line and the functions accept.
REPAIR_NAMES = tuple(r.value for r in Repair)

Criterion = Repair | Literal["max-area", "middle", "none", "polylla"]
