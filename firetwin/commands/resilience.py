"""``firetwin resilience``: block each passage in turn (N-1) -> resilience.html/.json/.csv and a verdict."""
from __future__ import annotations

import argparse
import sys
from typing import Any

from firetwin.cli_options import (
    add_drawing_argument,
    add_drawing_options,
    add_out_dir_option,
    add_output_options,
    add_planning_options,
    argtype,
    config_from_args,
    jobs,
    seconds,
)
from firetwin.console import Progress, warn
from firetwin.interrupt import checkpoint
from firetwin.outdir import OutDir
from reports.resilience import RESILIENCE_FILES

EXIT_OK, EXIT_FAILED = 0, 1

#: passages listed in the terminal summary (the most harmful first)
SUMMARY_ROWS = 10


def register(sub: Any) -> None:
    """Add ``resilience``."""
    from firetwin.config import RESILIENCE_FAIL_CHOICES as FAIL_CHOICES

    p = sub.add_parser(
        "resilience", help="block each passage in turn: which probes lose their robot (single points of failure)",
        description="Split the free floor into passages (aisles, doors, cross aisles, narrow places), block each in "
                    "turn and recompute every probe's response (one cost field per blockage; only the routes the "
                    "blockage touches are planned again). Write DIR/resilience.html (the map with each passage "
                    "coloured by the probes it cuts off or pushes over --max-response), DIR/resilience.json and "
                    "DIR/resilience.csv. With --fail-on single-point, exit 1 when a probe depends on one passage.")
    add_drawing_argument(p)
    g = p.add_argument_group("resilience")
    g.add_argument("--dock", metavar="NAME|all", default="all",
                   help="serve from this dock, or from all (default: each probe from the dock that reaches it first)")
    g.add_argument("--probes", metavar="LIST", default=None,
                   help="only these probe addresses, comma-separated (default: every probe)")
    g.add_argument("--max-response", metavar="T", type=seconds("--max-response"), default=None,
                   help="the limit: a probe within T seconds that a blockage pushes over T is counted (e.g. 60s)")
    g.add_argument("--fail-on", metavar="WHAT", action="append", default=[], choices=FAIL_CHOICES, dest="gate",
                   help="exit 1 when a probe is lost (single-point) or pushed over --max-response (over-limit) by "
                        "the blockage of a single passage (repeatable)")
    g.add_argument("--jobs", metavar="N", type=argtype(jobs, "--jobs"), default=None,
                   help="blockages in this many local processes (default: every core)")
    g.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="compute the blockages on a Dask scheduler (tcp://host:8786)")
    add_planning_options(p)
    add_out_dir_option(p, default="firetwin-resilience", what="resilience.html, resilience.json and resilience.csv")
    add_drawing_options(p)
    add_output_options(p)
    p.set_defaults(handler=run, out_files=RESILIENCE_FILES)


def run(args: argparse.Namespace) -> int:
    """Block every passage in turn and write the three files; exit 1 when the verdict fails."""
    from firetwin.resilience import resilience
    from firetwin.stages import grid_stage, load_stage
    from reports.resilience import render_resilience, resilience_json_text

    config = config_from_args(args, simulate=False)
    docks = "all" if args.dock == "all" else [args.dock]
    with OutDir(args.out, RESILIENCE_FILES, written_before_ns=getattr(args, "started_ns", None)) as out:
        progress = Progress(total=3, enabled=not args.quiet)
        try:
            progress("import")
            layout = load_stage(config, on_warning=warn)
            progress("grid")
            grid = grid_stage(layout, config).grid
            progress("blockages")
            result = resilience(layout, config, docks=docks, probes=args.probes, max_response_s=args.max_response,
                                fail_on=tuple(args.gate), jobs=args.jobs, scheduler=args.scheduler,
                                progress=progress.count, grid=grid)
            checkpoint()
            html = render_resilience(result, out.path)
        finally:
            progress.close()
        args.out_written = True
    if args.json:
        sys.stdout.write(resilience_json_text(result))
    elif not args.quiet:
        print_summary(result, html)
    if not result.verdict.passed:
        from firetwin.verdict import folded

        print(f"firetwin: validation failed: {folded(result.verdict.failures, str(html))}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def print_summary(result: Any, html: Any) -> None:
    """The most harmful passages and the verdict on stdout."""
    single = result.single_points
    print(f"{len(result.passages)} passages blocked in turn; {len(single)} of {len(result.baseline)} probes are "
          f"lost when a single passage is blocked")
    print(f"{'passage':<8} {'width m':>7} {'lost':>4} {'over':>4} {'added s':>7}  name")
    ranked = sorted(result.passages, key=lambda i: (-i.affected, -(i.worst_added_s or 0.0), i.passage.id))
    for item in ranked[:SUMMARY_ROWS]:
        added = "-" if item.worst_added_s is None else f"{item.worst_added_s:.1f}"
        print(f"{item.passage.id:<8} {item.passage.width_m:>7.2f} {len(item.lost):>4d} {len(item.over_limit):>4d} "
              f"{added:>7}  {item.passage.name}")
    if len(result.passages) > SUMMARY_ROWS:
        print(f"... {len(result.passages) - SUMMARY_ROWS} more in the report")
    print(f"{'PASSED' if result.verdict.passed else 'FAILED'}; report: {html}")
