"""``firetwin alarm ADDRESS``: the route for one probe's alarm, from the robot's dock or a given pose."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from firetwin.cli_options import (
    add_drawing_argument,
    add_drawing_options,
    add_fail_on_option,
    add_output_options,
    add_planning_options,
    add_twin_options,
    config_from_args,
    out_dir,
    pose,
)
from firetwin.console import Progress, note, warn
from firetwin.interrupt import checkpoint

EXIT_OK, EXIT_FAILED = 0, 1

#: what ``--out`` writes (the report of ``firetwin run`` for the probe)
REPORT_FILES = ("report.html", "result.json")


def register(sub: Any) -> None:
    """Add ``alarm``."""
    p = sub.add_parser(
        "alarm", help="the route for one probe's alarm, from the dock or a given pose",
        description="Plan from the robot's pose (default: its dock, with the dock's heading; with several docks the "
                    "one that reaches the probe first) to the probe's approach point (the best free cell within "
                    "--approach-radius, then a turn to face the probe) and print the route: waypoints, length, "
                    "turns, turning angle, estimated and (unless --no-sim) simulated response time. --out writes "
                    "the report of `firetwin run` for this probe. Exit 1 when the probe is unreachable or the twin "
                    "run fails; exit 2 for an unknown address (the closest known ones are named).")
    p.add_argument("address", metavar="ADDRESS", help="the probe's address code, e.g. P-017")
    add_drawing_argument(p)
    where = p.add_argument_group("start").add_mutually_exclusive_group()
    where.add_argument("--dock", metavar="NAME", help="start from this dock (default: the dock that reaches it first)")
    where.add_argument("--from", dest="from_pose", metavar="X,Y[,HEADING]", type=pose("--from"), default=None,
                       help="start from this pose: metres, heading in degrees from +x (default: facing the route)")
    add_planning_options(p)
    add_twin_options(p)
    p.add_argument("--out", metavar="DIR", type=out_dir, default=None,
                   help="also write report.html and result.json of `firetwin run` for this probe into DIR")
    add_fail_on_option(p)
    add_drawing_options(p)
    add_output_options(p)
    p.set_defaults(handler=run, out_files=REPORT_FILES)


def response_dict(response: Any) -> dict[str, Any]:
    """The ``alarm --json`` object: the probe's ``coverage.json`` object plus the route's report fields."""
    from reports.coverage import probe_dict

    data = probe_dict(response)
    data["approach_distance_m"] = _num(response.approach_distance_m)
    data["final_turn_deg"] = _num(response.final_turn_deg, 3)
    data["planned_clearance_m"] = _num(response.planned_clearance_m)
    if response.sim is not None and data["sim"] is not None:
        data["sim"].update({"reason": response.sim.reason, "drive_time_s": _num(response.sim.drive_time_s, 3),
                            "turn_time_s": _num(response.sim.turn_time_s, 3), "failures": list(response.sim.failures)})
    return data


def _num(value: float | None, digits: int = 4) -> float | None:
    if value is None or not math.isfinite(value):
        return None
    return round(float(value), digits)


def run(args: argparse.Namespace) -> int:
    """Answer one alarm; exit 1 when the probe is unreachable or the verdict fails."""
    from firetwin.verdict import coverage_verdict
    from firetwin.dispatch import dispatch
    from firetwin.stages import grid_stage, load_stage

    config = config_from_args(args, simulate=True)
    progress = Progress(total=4 if config.simulate else 3, enabled=not (args.quiet or args.json))
    try:
        progress("import")
        layout = load_stage(config, on_warning=warn)
        progress("grid")
        grid = grid_stage(layout, config).grid
        progress("route" if not config.simulate else "route and twin")
        response = dispatch(args.address, layout=layout, grid=grid, config=config, dock=args.dock,
                            from_pose=args.from_pose)
        checkpoint()
    finally:
        progress.close()
    verdict = coverage_verdict([response], config, drive_hint="run the alarm without --no-sim")
    report_path: Path | None = None
    if args.out is not None and response.reachable:
        report_path = _write_run_report(args, config)
    if args.json:
        data = response_dict(response)
        data["verdict"] = {"passed": verdict.passed, "failures": list(verdict.failures)}
        sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")
    elif not args.quiet:
        print_route(response, report_path)
    if not verdict.passed:
        print(f"firetwin: validation failed: {'; '.join(verdict.failures)}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _write_run_report(args: argparse.Namespace, config: Any) -> Path:
    """``firetwin run`` for this probe (same start), into ``--out``."""
    import dataclasses

    from firetwin.outdir import OutDir
    from firetwin.pipeline import run_pipeline
    from reports import render

    start: dict[str, Any] = {"probe": args.address}
    if args.from_pose is not None:  # the same start as the alarm's route: the point (snapped with --snap) and
        start["start_xy"] = (args.from_pose[0], args.from_pose[1])  # the heading, its first rotation included
        start["start_heading_rad"] = args.from_pose[2]
        start["start_is_pose"] = True  # where the robot stands, as the alarm's route takes it
    elif args.dock is not None:
        start["dock"] = args.dock
    run_config = dataclasses.replace(config, **start)
    with OutDir(args.out, REPORT_FILES, written_before_ns=getattr(args, "started_ns", None)) as out:
        result = run_pipeline(run_config, on_warning=warn, on_note=note)
        path = render(result, out.path)
        args.out_written = True
    return Path(path)


def print_route(response: Any, report_path: Path | None) -> None:
    """The route on stdout."""
    if not response.reachable:
        print(f"probe {response.address} at ({response.probe_m[0]:.2f}, {response.probe_m[1]:.2f}) m: unreachable: "
              f"{response.reason}")
        return
    start = f"dock {response.dock}" if response.dock else "the given pose"
    ax, ay = response.approach_m
    print(f"probe {response.address} at ({response.probe_m[0]:.2f}, {response.probe_m[1]:.2f}) m from {start}: "
          f"approach point ({ax:.2f}, {ay:.2f}) m, {response.approach_distance_m:.2f} m from the probe")
    print("waypoints (m): " + " -> ".join(f"({x:.2f}, {y:.2f})" for x, y in response.waypoints_m))
    print(f"length {response.length_m:.2f} m, {response.inflection_points} turns, turning angle "
          f"{response.cumulative_turn_deg:.1f} deg (final turn to face the probe {response.final_turn_deg:+.1f} deg)")
    line = f"estimated response {response.estimated_response_s:.1f} s ({response.route_method} route"
    if response.paper_estimated_response_s is not None and response.route_method != "smoothed":
        line += f"; the paper's route {response.paper_estimated_response_s:.1f} s"
    if response.bound_s is not None:
        line += f"; lower bound {response.bound_s:.1f} s"
    line += ")"
    if response.sim is not None:
        sim = response.sim
        state = "reached" if sim.reached else f"NOT reached ({sim.reason})"
        line += (f"; twin: {state} in {sim.time_s:.1f} s, {sim.collisions} collision(s), body clearance "
                 f"{sim.min_clearance_m:.3f} m")
    print(line)
    if report_path is not None:
        print(f"report: {report_path}")

