"""`lepp stats`: the paper's Table 1 over random seeds, with the Voronoi comparison.

    lepp stats --sizes 1e1,1e2,1e3,1e4,1e5,1e6 --seeds 5 [--seeds-at 1e6=2]
               [--repair max-area|middle|none] [--voronoi hull|square|none]
               [--csv T.csv] [--json T.json] [--markdown T.md] [--paper] [-q]

Prints the table (mean ± sd per size) with a progress bar on stderr while it
runs (none with `-q`). The work is `lepp.stats_table` (see `lepp.studies._stats`).
"""

from __future__ import annotations

import argparse

from ._main import UI, command, stage_outputs


def _arguments(p: argparse.ArgumentParser) -> None:
    from ..studies import add_stats_arguments

    add_stats_arguments(p, quiet=False)  # -q/--quiet comes with every subcommand


@command("stats", help="the paper's Table 1 (mean ± sd over random seeds) and the Voronoi comparison",
         arguments=_arguments)
def stats(args: argparse.Namespace, ui: UI) -> int:
    from ..io import check_outputs
    from ..studies import stats_outputs, stats_report, table_from_args

    check_outputs({f"--{o}": getattr(args, o) for o in ("csv", "json", "markdown")})  # before a long run
    # ui.stream: lepp's own stderr (lepp.cli._xla_log)
    table, seconds = table_from_args(args, stream=ui.stream)
    with stage_outputs() as stage:
        for path, text in stats_outputs(table, args):
            stage(path, text.encode())
    print(stats_report(table, args, seconds), end="")
    return 0
