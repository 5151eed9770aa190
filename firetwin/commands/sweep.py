"""``firetwin sweep``: every combination of cell size, safety distance, method and goal -> sweep.csv + sweep.html."""
from __future__ import annotations

import argparse
import sys
from typing import Any

from basis.errors import ConfigError
from basis.units import parse_length
from firetwin.cli_options import (
    DEFAULTS,
    add_approach_radius_option,
    add_block_option,
    add_drawing_argument,
    add_drawing_options,
    add_out_dir_option,
    add_output_options,
    add_twin_options,
    argtype,
    check_length_range,
    config_from_args,
    jobs,
    robot,
    scheduler,
)
from firetwin.console import Progress, note, warn
from firetwin.interrupt import checkpoint
from firetwin.junit_file import add_junit_option, clear_junit, write_junit
from firetwin.outdir import OutDir
from planner.methods import METHOD_KEYS

EXIT_OK = 0

#: the files ``sweep`` writes into ``--out``
SWEEP_FILES = ("sweep.csv", "sweep.html")

DEFAULT_CELLS = "60cm,30cm,20cm,10cm,5cm"
DEFAULT_SAFETIES = "0,10cm,15cm"


def length_list(flag: str, *, allow_zero: bool) -> Any:
    """Comma-separated lengths with optional units (``60cm,30cm``; a bare number is metres)."""

    def parse(text: str) -> tuple[float, ...]:
        items = [part.strip() for part in text.split(",") if part.strip()]
        if not items:
            raise ConfigError(f"{flag}: give one or more lengths, comma-separated (e.g. 30cm,10cm)")
        return tuple(check_length_range(flag, parse_length(item, name=flag, allow_zero=allow_zero), item) for item in items)

    return argtype(parse, flag)


def register(sub: Any) -> None:
    """Add ``sweep``."""
    p = sub.add_parser(
        "sweep", help="plan every combination of cell size, safety distance, method and probe; CSV + HTML",
        description="Plan every combination of --cell, --safety, --methods and goal (the default probe, --probes "
                    "LIST or all) from the dock, one row each in DIR/sweep.csv, with tables and charts in "
                    "DIR/sweep.html (planning time against cell count, route measures against safety distance). "
                    "A combination without a path says so, with the largest safety distance that would connect. "
                    "--sim also drives the improved and smoothed routes in the twin (response times).")
    add_drawing_argument(p)
    g = p.add_argument_group("sweep")
    g.add_argument("--cell", metavar="LIST", type=length_list("--cell", allow_zero=False), default=None,
                   help=f"cell sizes (default {DEFAULT_CELLS})")
    g.add_argument("--safety", metavar="LIST", type=length_list("--safety", allow_zero=True), default=None,
                   help=f"safety distances from the robot's footprint to the obstacles (default {DEFAULT_SAFETIES})")
    g.add_argument("--methods", metavar="LIST", default=",".join(METHOD_KEYS),
                   help=f"route methods, comma-separated, or all: the paper's rows (default {','.join(METHOD_KEYS)}); "
                        "timed adds the dispatched route (the smoothed one driven for time)")
    g.add_argument("--probes", metavar="LIST", default=None,
                   help="goal probes: addresses, comma-separated, or all (default: the probe farthest from the dock)")
    g.add_argument("--dock", metavar="NAME", help="start at this dock (default: the first dock by name)")
    g.add_argument("--robot", metavar="LxW", type=argtype(robot, "--robot"),
                   default=(DEFAULTS.robot_length_m, DEFAULTS.robot_width_m),
                   help="robot footprint length x width (default 70x60cm)")
    g.add_argument("--rasterisation", choices=("conservative", "centre"), default="conservative",
                   help="conservative (default) or centre (the paper's cell-centre test)")
    add_approach_radius_option(g)
    add_block_option(g)
    g.add_argument("--sim", action="store_true", help="drive the driven routes in the twin (response time)")
    g.add_argument("--jobs", metavar="N", type=argtype(jobs, "--jobs"), default=None, help="local worker processes (default: every core)")
    g.add_argument("--scheduler", metavar="ADDRESS", type=argtype(scheduler, "--scheduler"), default=None,
                   help="run the grids on a Dask scheduler (tcp://host:8786) instead of local processes")
    add_twin_options(p, with_no_sim=False)  # --dt, --max-time: the twin of --sim, as run drives it
    add_out_dir_option(p, default="firetwin-sweep", what="sweep.csv and sweep.html")
    add_drawing_options(p)
    add_output_options(p)
    add_junit_option(p)
    p.set_defaults(handler=run, out_files=SWEEP_FILES)


def run(args: argparse.Namespace) -> int:
    """Run the sweep and write the two files; print where they are."""
    from firetwin.sweep import sweep
    from reports.sweep import render_sweep

    cell_parse = length_list("--cell", allow_zero=False)
    safety_parse = length_list("--safety", allow_zero=True)
    cells = args.cell if args.cell is not None else cell_parse(DEFAULT_CELLS)
    safeties = args.safety if args.safety is not None else safety_parse(DEFAULT_SAFETIES)
    lists = {"cell": args.cell, "safety": args.safety}
    args.cell, args.safety = cells[0], safeties[0]  # the base config holds one of each; the sweep varies them
    try:
        base = config_from_args(args, simulate=bool(args.sim))
    finally:
        args.cell, args.safety = lists["cell"], lists["safety"]
    clear_junit(args)
    with OutDir(args.out, SWEEP_FILES, written_before_ns=getattr(args, "started_ns", None)) as out:
        progress = Progress(total=len(cells) * len(safeties), enabled=not args.quiet)
        try:
            from firetwin.stages import load_stage

            layout = load_stage(base, on_warning=warn, on_note=note)
            result = sweep(cells_m=cells, safeties_m=safeties, methods=args.methods, probes=args.probes, base=base,
                           simulate=bool(args.sim), jobs=args.jobs, scheduler=args.scheduler,
                           progress=progress.count, layout=layout)
            checkpoint()
            html = render_sweep(result, out.path)
        finally:
            progress.close()
        args.out_written = True
    write_junit(args, result)
    if args.json:
        import dataclasses
        import json

        rows = [dataclasses.asdict(row) for row in result.rows]
        sys.stdout.write(json.dumps({"drawing": result.drawing, "settings": dict(result.settings), "rows": rows,
                                     "wall_time_s": result.wall_time_s}, indent=2, allow_nan=False) + "\n")
    elif not args.quiet:
        missing = sum(1 for r in result.rows if r.status != "ok")
        print(f"{len(result.rows)} combinations ({missing} without a path) in {result.wall_time_s:.1f} s "
              f"({result.jobs}); {out.path / 'sweep.csv'}; report: {html}")
    return EXIT_OK
