"""``firetwin run`` and ``firetwin plan``: drawing -> verdict, report.html and result.json."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from firetwin.cli_options import add_plan_options, config_from_args
from firetwin.console import Progress, note, warn
from firetwin.interrupt import checkpoint
from firetwin.junit_file import add_junit_option, clear_junit, write_junit
from firetwin.outdir import OutDir

EXIT_OK, EXIT_FAILED = 0, 1

#: the files ``run`` and ``plan`` write into ``--out``
REPORT_FILES = ("report.html", "result.json")


def register(sub: Any) -> None:
    """Add ``run`` and ``plan``."""
    p = sub.add_parser("run", help="import, plan with four methods, drive in the twin, write the report",
                       description="Import the drawing, plan with 4-way, 8-way and improved 8-way A* and the smoothed "
                                   "path, drive the improved and smoothed paths in the PyBullet twin, and write "
                                   "DIR/report.html and DIR/result.json.")
    add_plan_options(p, with_sim=True)
    add_obstacle_at_option(p)
    add_junit_option(p)
    p.set_defaults(handler=lambda args: run_command(args, simulate=True),
                   out_files=(*REPORT_FILES, "replanning.html", "replanning.json"))
    p = sub.add_parser("plan", help="like run, without the physics twin",
                       description="Plan with the four methods and write the report, without the physics twin.")
    add_plan_options(p, with_sim=False)
    add_junit_option(p)
    p.set_defaults(handler=lambda args: run_command(args, simulate=False), out_files=REPORT_FILES)


def run_command(args: argparse.Namespace, *, simulate: bool) -> int:
    """Run the pipeline and write the report; exit 1 when the verdict fails."""
    from firetwin.pipeline import run_pipeline
    from planner import NoPathError
    from reports import render, result_json_text, write_failure

    config = config_from_args(args, simulate=simulate)
    check_replanning(args, config)
    clear_junit(args)
    with OutDir(args.out, getattr(args, "out_files", REPORT_FILES),
                written_before_ns=getattr(args, "started_ns", None)) as out:
        progress = Progress(total=7 if config.simulate else 5, enabled=not args.quiet)
        try:
            run = run_pipeline(config, progress=progress, on_warning=warn, on_note=note)
            replanned = replanning(args, config, out.path)  # --obstacle-at (issue 20): in the report too
            if replanned is not None:
                run = with_replanning(run, replanned, config)
            progress("report")
            report = render(run, out.path)
        except NoPathError as exc:
            from firetwin.cli import cli_wording

            checkpoint()
            failed = getattr(exc, "result", None)
            if not all(out.may_replace(name) for name in REPORT_FILES):  # the user's own report.html/result.json
                warn(f"the failure report was not written: {out.path} holds a report.html or result.json that "
                     f"Firetwin did not write")
                raise
            if failed is not None:  # got as far as a grid: the report shows where and why
                render(failed, out.path)
                write_junit(args, failed)
                failure = out.path / "result.json"
            else:
                failure = write_failure(out.path, cli_wording(str(exc)), drawing=str(config.drawing_path))
            args.out_written = True
            if args.json:
                sys.stdout.write(failure.read_text(encoding="utf-8"))
            exc.report_path = out.path / "report.html" if failed is not None else failure  # type: ignore[attr-defined]
            raise
        finally:
            progress.close()
        checkpoint()
        args.out_written = True
    write_junit(args, run)
    if args.json:
        sys.stdout.write(result_json_text(run))
    elif not args.quiet:
        print_summary(run, report)
    if not run.verdict.passed:
        print(f"firetwin: validation failed: {'; '.join(run.verdict.failures)} (report: {report})", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def with_replanning(run: Any, replanned: Any, config: Any) -> Any:
    """The run's result with the re-planning run in it: its data and map for ``result.json`` and the report, and
    its failures in the verdict (a run that re-planned into a wall does not pass)."""
    import dataclasses

    from firetwin.replanning import replan_dict
    from reports.model import Verdict
    from reports.replanning import replan_map_svg

    data = replan_dict(replanned)
    svg = replan_map_svg(run.map.bounds_m, run.map.obstacles, data)
    failures = tuple(run.verdict.failures) + tuple(f"with the obstacles appearing: {f}" for f in replanned.failures)
    return dataclasses.replace(run, replanning=data, replanning_svg=svg,
                               verdict=Verdict(passed=not failures, failures=failures))


# ----------------------------------------------------------------------------------------------- --obstacle-at
def add_obstacle_at_option(p: argparse.ArgumentParser) -> None:
    """``--obstacle-at T:X1,Y1,X2,Y2`` (repeatable): a box appears in the twin at T; the robot re-plans."""
    from firetwin.cli_options import argtype

    p.add_argument("--obstacle-at", metavar="T:X1,Y1,X2,Y2", action="append", default=[],
                   type=argtype(_parse_obstacle_at, "--obstacle-at"),
                   help="a box dropped into the twin at T seconds (rectangle in metres; repeatable): the robot's "
                        "range sensor (5 m, 180 deg, 10 Hz) sees it, the robot stops and re-plans from its pose; "
                        "needs --probe; every re-plan in DIR/replanning.json and DIR/replanning.html")


def _parse_obstacle_at(text: str) -> Any:
    """:func:`twin.replan.parse_obstacle_at`, imported when the flag is given: building the parser of every command
    loads no simulator (twin.replan pulls in PyBullet and trimesh: 0.8 s of every invocation's start)."""
    from twin.replan import parse_obstacle_at

    return parse_obstacle_at(text)


def check_replanning(args: argparse.Namespace, config: Any) -> None:
    """``--obstacle-at`` needs ``--probe`` and the twin (before any work)."""
    from basis.errors import ConfigError

    if getattr(args, "obstacle_at", None):
        if config.probe is None:
            raise ConfigError("--obstacle-at needs --probe ADDRESS (the alarm whose route meets the obstacle)")
        if not config.simulate:
            raise ConfigError("--obstacle-at drives the twin: drop --no-sim")


def replanning(args: argparse.Namespace, config: Any, out_dir: Path) -> Any:
    """Drive the alarm again with the ``--obstacle-at`` boxes appearing (None without them); print one line."""
    obstacles = getattr(args, "obstacle_at", None)
    if not obstacles:
        return None
    from firetwin.replanning import write_replanning

    report = write_replanning(config, obstacles, out_dir, on_warning=None)
    if not args.quiet and not args.json:
        lost = "-" if report.time_lost_s is None else f"{report.time_lost_s:.1f} s"
        print(f"with obstacles on the {report.route_method} route: {len(report.run.replans)} re-plan(s), arrival "
              f"{report.run.time_s:.1f} s "
              f"(without {report.baseline_time_s:.1f} s, lost {lost}), body clearance "
              f"{report.run.min_clearance_m:.3f} m; {'PASSED' if report.passed else 'FAILED'}")
    return report


def print_summary(run: Any, report: Path) -> None:
    """The methods table and the verdict on stdout."""
    print(f"{run.start_label} -> {run.goal_label}: grid {run.params['grid_cols']} x {run.params['grid_rows']} "
          f"cells of {run.params['cell_m'] * 100:g} cm, clearance {run.params['clearance_m']:.2f} m")
    header = (f"{'method':<44} {'length m':>9} {'turns':>5} {'turn deg':>8} {'expanded':>8} {'plan ms':>8} "
              f"{'clear m':>7} {'body m':>7} {'twin s':>7}")
    print(header)
    for path in run.paths.values():
        twin = "-" if path.sim is None else (f"{path.sim.time_s:.1f}" + ("" if path.sim.reached else "!"))
        body = "-" if path.sim is None else f"{path.sim.min_clearance_m:.3f}"
        print(f"{path.label:<44} {path.length_m:>9.2f} {path.inflection_points:>5d} {path.cumulative_turn_deg:>8.1f} "
              f"{path.expanded_cells:>8d} {path.plan_time_s * 1000:>8.2f} {path.min_clearance_m:>7.3f} {body:>7} {twin:>7}")
    for note in run.notes:
        if note.startswith("comparison only: "):
            print(f"note: {note.removeprefix('comparison only: ')}")
    repairs = getattr(run.input, "repairs", ())
    state = "PASSED" if run.verdict.passed else "FAILED"
    if repairs:
        state += f" (input repaired: {'; '.join(r.removeprefix('input repaired: ') for r in repairs)})"
    print(f"{state}; report: {report}")
