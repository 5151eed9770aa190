"""``firetwin coverage``: every probe's response from the dock(s), heat map, gate -> coverage.html/.json/.csv."""
from __future__ import annotations

import argparse
import sys
from typing import Any

from firetwin.cli_options import (
    add_drawing_argument,
    add_drawing_options,
    add_fail_on_option,
    add_out_dir_option,
    add_output_options,
    add_planning_options,
    add_twin_options,
    argtype,
    config_from_args,
    jobs,
    scheduler,
    seconds,
)
from firetwin.console import Progress, warn
from firetwin.interrupt import checkpoint
from firetwin.junit_file import add_junit_option, clear_junit, write_junit
from firetwin.outdir import OutDir
from reports.coverage import COVERAGE_FILES

EXIT_OK, EXIT_FAILED = 0, 1

#: probes listed in the terminal summary (the slowest first)
SUMMARY_ROWS = 10


def register(sub: Any) -> None:
    """Add ``coverage``."""
    p = sub.add_parser(
        "coverage", help="every probe's route and response time from the dock(s); heat map and gate",
        description="Plan the response to every probe from the dock(s) with one multi-source search (the robot goes "
                    "to the best free cell within --approach-radius of the probe and turns to face it), drive the "
                    "slowest routes in the twin (--sim), and write DIR/coverage.html (heat map, probes, sortable "
                    "table), DIR/coverage.json and DIR/coverage.csv. Exit 1 when a probe is unreachable, fails in "
                    "the twin, is slower than --max-response or crosses a --fail-on condition, naming the probes.")
    add_drawing_argument(p)
    g = p.add_argument_group("coverage")
    g.add_argument("--dock", metavar="NAME|all", default="all",
                   help="serve from this dock, or from all (default: each probe from the dock that reaches it first)")
    g.add_argument("--probes", metavar="LIST", default=None,
                   help="only these probe addresses, comma-separated (default: every probe)")
    g.add_argument("--sim", metavar="none|worst:N|all", default="worst:5",
                   help="which routes the twin drives: none, the N slowest by estimate (default worst:5), or all")
    g.add_argument("--max-response", metavar="T", type=seconds("--max-response"), default=None,
                   help="the gate: exit 1 when a probe's response is slower than T seconds (e.g. 60s; simulated "
                        "where simulated, estimated otherwise) or unreachable")
    g.add_argument("--jobs", metavar="N", type=argtype(jobs, "--jobs"), default=None,
                   help="twin runs in this many local processes (default: every core)")
    g.add_argument("--scheduler", metavar="ADDRESS", type=argtype(scheduler, "--scheduler"), default=None,
                   help="run the twin on a Dask scheduler (tcp://host:8786; pip install \"firetwin[cluster]\")")
    add_planning_options(p)
    add_twin_options(p, with_no_sim=False)
    add_out_dir_option(p, default="firetwin-coverage", what="coverage.html, coverage.json and coverage.csv")
    add_fail_on_option(p)
    add_drawing_options(p)
    add_output_options(p)
    add_junit_option(p)
    p.set_defaults(handler=run, out_files=COVERAGE_FILES)


def run(args: argparse.Namespace) -> int:
    """Run the coverage and write the three files; exit 1 when the verdict fails."""
    from firetwin.coverage import coverage, parse_sim
    from firetwin.stages import grid_stage, load_stage
    from reports.coverage import coverage_json_text, render_coverage

    selection = parse_sim(args.sim)
    config = config_from_args(args, simulate=selection.mode != "none")
    docks = "all" if args.dock == "all" else [args.dock]
    clear_junit(args)
    with OutDir(args.out, COVERAGE_FILES, written_before_ns=getattr(args, "started_ns", None)) as out:
        progress = Progress(total=3, enabled=not args.quiet)
        try:
            progress("import")
            layout = load_stage(config, on_warning=warn)
            progress("grid")
            grid = grid_stage(layout, config).grid
            progress("routes")
            result = coverage(layout, config, docks=docks, probes=args.probes, sim=selection,
                              max_response_s=args.max_response, jobs=args.jobs, scheduler=args.scheduler,
                              progress=progress.count, grid=grid)
            checkpoint()
            html = render_coverage(result, out.path)
        finally:
            progress.close()
        args.out_written = True
    write_junit(args, result)
    if args.json:
        sys.stdout.write(coverage_json_text(result))
    elif not args.quiet:
        print_summary(result, html)
    if not result.verdict.passed:
        from firetwin.verdict import folded

        print(f"firetwin: validation failed: {folded(result.verdict.failures, str(html))}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def print_summary(result: Any, html: Any) -> None:
    """The slowest probes and the verdict on stdout."""
    probes = result.probes
    reachable = [p for p in probes if p.reachable]
    print(f"{len(reachable)} of {len(probes)} probes reachable from {result.params.get('docks')}; "
          f"{sum(p.sim is not None for p in probes)} driven in the twin")
    print(f"{'probe':<12} {'dock':<10} {'to probe m':>10} {'length m':>9} {'turns':>5} {'turn deg':>8} "
          f"{'est s':>7} {'twin s':>7} {'body m':>7}")
    ranked = sorted(probes, key=lambda p: (p.reachable, -(p.response_s or 0.0)))
    for p in ranked[:SUMMARY_ROWS]:
        if not p.reachable:
            print(f"{p.address:<12} unreachable: {p.reason}")
            continue
        twin = "-" if p.sim is None else f"{p.sim.time_s:.1f}" + ("" if p.sim.reached else "!")
        body = "-" if p.sim is None else f"{p.sim.min_clearance_m:.3f}"
        print(f"{p.address:<12} {p.dock or '-':<10} {p.approach_distance_m:>10.2f} {p.length_m:>9.2f} "
              f"{p.inflection_points:>5d} {p.cumulative_turn_deg:>8.1f} {p.estimated_response_s:>7.1f} {twin:>7} "
              f"{body:>7}")
    if len(probes) > SUMMARY_ROWS:
        print(f"... {len(probes) - SUMMARY_ROWS} more in the report")
    state = "PASSED" if result.verdict.passed else "FAILED"
    repairs = getattr(result, "repairs", ())
    if repairs:
        state += f" (input repaired: {'; '.join(r.removeprefix('input repaired: ') for r in repairs)})"
    print(f"{state}; report: {html}")
