"""The `lepp stats` command-line options (`argparse`) and the parsing of their values. No JAX.

The `lepp` program builds its parser from these before it imports JAX
(`lepp.cli._main.build_parser`); `lepp.studies.table_from_args` runs what
they ask for.
"""

from __future__ import annotations

from ..polygons import REPAIR_NAMES

__all__ = ["add_stats_arguments", "parse_sizes", "parse_seeds_at"]


def parse_sizes(text: str) -> list[int]:
    """`--sizes`: comma-separated point counts (`1e3` allowed), each an integer >= 3; `ValueError` otherwise."""
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            v = float(part)
        except ValueError:
            raise ValueError(f"--sizes: {part!r} is not a number") from None
        if v != int(v) or v < 3:
            raise ValueError(f"--sizes: {part!r} is not a point count >= 3")
        out.append(int(v))
    if not out:
        raise ValueError("--sizes: give at least one size, e.g. 1e3,1e4")
    return out


def parse_seeds_at(items) -> dict:
    """`--seeds-at SIZE=SEEDS` items (None: none) as `{size: seeds}`; `ValueError` for a malformed one."""
    out = {}
    for item in items or []:
        n, sep, k = item.partition("=")
        if not sep:
            raise ValueError(f"--seeds-at: expected SIZE=SEEDS, got {item!r}")
        out[parse_sizes(n)[0]] = int(k)
    return out


def add_stats_arguments(parser, quiet: bool = True) -> None:
    """Add the `lepp stats` options to an `argparse` parser (`quiet`: also `--quiet`)."""
    parser.add_argument("--sizes", default="1e1,1e2,1e3,1e4",
                        help="comma-separated point counts, e.g. 1e1,1e2,1e3,1e4,1e5,1e6 (default 1e1..1e4)")
    parser.add_argument("--seeds", type=int, default=5, help="random seeds 0..SEEDS-1 per size (default 5)")
    parser.add_argument("--seeds-at", action="append", metavar="SIZE=SEEDS",
                        help="fewer or more seeds at one size, e.g. --seeds-at 1e6=2 (repeatable)")
    parser.add_argument("--repair", default="max-area", choices=REPAIR_NAMES,
                        help="repair criterion (default max-area, the paper's)")
    parser.add_argument("--voronoi", default="hull", choices=["hull", "square", "none"],
                        help="clip the Voronoi diagram of the same points to the hull or the unit square, "
                             "or skip it (default hull)")
    parser.add_argument("--triangulator", default="triangle", choices=["triangle", "scipy"])
    parser.add_argument("--csv", metavar="PATH", help="write the table as CSV (mean and sd columns)")
    parser.add_argument("--json", metavar="PATH", help="write summary, per-seed rows and settings as JSON")
    parser.add_argument("--markdown", metavar="PATH", help="write the table as Markdown (mean ± sd)")
    parser.add_argument("--paper", action="store_true", help="also print the paper's Table 1")
    if quiet:
        parser.add_argument("--quiet", action="store_true", help="no progress bar")
