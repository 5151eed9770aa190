"""The twin's tracking loss: the planned body clearance of a route minus the body clearance the twin measures on it.

For every probe of every case, the route ``coverage`` dispatches (:func:`firetwin.route.make_route`: the timed route
where there is one) is driven in the twin as ``coverage --sim all`` drives it (:func:`firetwin.route.drive_dispatch`)
and, where it has a timed route, also as the paper's route (:func:`firetwin.route.drive_route`, ``run``'s smoothed
row). Its *loss* is the plan's body clearance (:func:`firetwin.route.dispatch_clearance`,
:func:`firetwin.route.paper_clearance`: the footprint swept along the planned pieces, rotations in place included)
minus the twin's least body clearance (the final turn to face the probe included). A route the twin does not drive
passes the gate only when its plan keeps the safety distance plus :func:`firetwin.verdict.tracking_allowance_m`; this
is the measurement the allowance was fitted to, and the check that it bounds every loss measured.

Cases (``--grid quick``: a small subset):

* the reference warehouse (42 probes) for the robots 0.5x0.45, 0.7x0.6 (default), 0.9x0.5, 1.0x0.4, 1.2x1.0 and
  1.0x0.3 m at safety 0, 5 and 15 cm with 10 and 20 cm cells, and at 5 and 30 cm for safety 15 cm (default ``--dt``);
  at ``--dt`` 0.02 and 0.05 s with 10 cm cells for safety 5 and 15 cm;
* the review's drawings (helper-28, ``gen_dxf.py``), built here in code: rows of racks with aisles, a corridor of
  baffles (a zigzag of S-turns) and two rooms joined by a door, each as wide as the robot's travel clearance
  (width + 2 (safety + 4 cm)) plus 5, 20, 40 or 60 cm (cells 5, 10, 20, 30 cm in turn), for every robot and safety
  distance, at each ``--dt``.

Printed: per step, the losses (number, median, worst) of each class of route the allowance tells apart (the timed
route within the yaw-rate swing its speed profile is made for, above it, above the largest swing measured; the
paper's route by its corners on the move; routes of no length) and the worst loss less its allowance (must be <= 0);
per robot at the default step; the losses by the timed route's yaw-rate swing; how many probes of the reference
warehouse the allowance leaves undecided at the defaults; and the twin's time over the estimate. Exit code 1 when a
measured loss exceeds its allowance, or a route whose plan the gate passes without the twin did not arrive or took a
time outside the estimate's band (:func:`firetwin.verdict.estimate_band`).

Usage::

    python benchmarks/bench_tracking.py [--grid full|quick] [--jobs 2] [--out tracking.jsonl]
    python benchmarks/bench_tracking.py --from tracking.jsonl        # the figures of a recorded run again
    python benchmarks/bench_tracking.py --default-dt --dispatched-only  # the dispatched routes at the default step

``--grid full`` drives 4410 dispatched and 4128 paper's routes in 666 cases (54 more have no reachable probe): 40 min at
``--jobs 2`` on two shared cores.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import multiprocessing
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's firetwin, in the workers too (they import this module again)

from warehouse_cad.small import build_drawing  # noqa: E402 (after the path)

ROBOTS = ((0.5, 0.45), (0.7, 0.6), (0.9, 0.5), (1.0, 0.4), (1.2, 1.0), (1.0, 0.3))
SAFETIES = (0.0, 0.05, 0.15)
DEFAULT_DT = 1.0 / 240.0
COARSE_DTS = (0.02, 0.05)
SLACKS = (0.05, 0.2, 0.4, 0.6)
CELLS = (0.05, 0.1, 0.2, 0.3)
KINDS = ("aisles", "zigzag", "door")
#: the tracking margin the travel clearance keeps (firetwin.robot.body_for)
MARGIN_M = 0.04


# ----------------------------------------------------------------------------------------------- cases
def cases(grid: str) -> list[dict[str, Any]]:
    """The cases of ``--grid`` (each a dict: drawing kind, robot, safety, cell, dt, the small drawing's slack)."""
    out: list[dict[str, Any]] = []

    def add(kind: str, robot: tuple[float, float], safety: float, cell: float, dt: float, slack: float = 0.0) -> None:
        out.append(dict(kind=kind, L=robot[0], W=robot[1], safety=safety, cell=cell, dt=dt, slack=slack))

    quick = grid == "quick"
    robots = ((0.7, 0.6), (1.0, 0.4)) if quick else ROBOTS
    for robot, safety in itertools.product(robots, (0.05, 0.15) if quick else SAFETIES):
        for cell in ((0.1,) if quick else (0.1, 0.2)):
            add("warehouse", robot, safety, cell, DEFAULT_DT)
    if not quick:
        for robot, cell in itertools.product(ROBOTS, (0.05, 0.3)):
            add("warehouse", robot, 0.15, cell, DEFAULT_DT)
    for robot, safety, dt in itertools.product(robots, (0.05, 0.15), () if quick else COARSE_DTS):
        add("warehouse", robot, safety, 0.1, dt)
    turn = itertools.cycle(CELLS)
    for dt in (DEFAULT_DT,) + (() if quick else COARSE_DTS):
        for robot, safety, kind, slack in itertools.product(robots, (0.05,) if quick else SAFETIES, KINDS,
                                                            (0.2, 0.4) if quick else SLACKS):
            add(kind, robot, safety, next(turn), dt, slack)
    # the default step first, the small drawings before the warehouse within a step (the quick figures come first)
    return sorted(out, key=lambda c: (c["dt"] != DEFAULT_DT, c["kind"] == "warehouse"))


def measure(case: dict[str, Any], paper: bool = True) -> list[dict[str, Any]]:
    """Every probe's dispatched route of one case driven in the twin: one row per reachable probe (the plan's and the
    twin's body clearance, the loss, the route's yaw-rate swing and largest corner on the move, the allowance); with
    ``paper``, a route that has a timed route is driven as the paper's route too (``run``'s smoothed row, which
    ``plan`` judges beside the timed one)."""
    import firetwin
    import planner
    from basis.errors import ConfigError
    from firetwin.route import (
        dispatch_clearance,
        dispatch_yaw_rate_swing,
        drive_dispatch,
        drive_route,
        paper_clearance,
        paper_corner_rad,
    )
    from firetwin.verdict import tracking_allowance_m

    length, width, safety = case["L"], case["W"], case["safety"]
    options = dict(robot_length_m=length, robot_width_m=width, safety_m=safety, cell_m=case["cell"], dt=case["dt"])
    with tempfile.TemporaryDirectory() as folder:
        drawing = None
        if case["kind"] != "warehouse":
            travel = width + 2 * (safety + MARGIN_M)
            drawing = build_drawing(case["kind"], round(travel + case["slack"], 3), length, Path(folder) / "case.dxf")
        try:
            planner_ = firetwin.RoutePlanner(drawing, **options)
        except (ConfigError, planner.PlanningError) as error:
            return [dict(case, error=str(error))]
        layout, config = planner_.layout, planner_.config
        rows = []
        for address in sorted(layout.probes):
            try:
                route = planner_.route(address)
            except (planner.PlanningError, ConfigError):
                continue  # unreachable: nothing to drive
            sim = drive_dispatch(layout, route, config)
            planned = dispatch_clearance(layout, route, config)
            swing, corner = dispatch_yaw_rate_swing(route), paper_corner_rad(route, config)
            method = route.dispatch_method
            row = dict(case, probe=address, method=method, moving=route.moving, planned=planned,
                       twin=float(sim.min_clearance_m), loss=planned - float(sim.min_clearance_m), swing=swing,
                       corner_deg=math.degrees(corner),
                       allowance=tracking_allowance_m(config, swing, route_method=method, corner_rad=corner),
                       reached=bool(sim.reached), collisions=len(sim.collisions), twin_s=float(sim.time_s),
                       estimate_s=float(route.dispatch_estimate_s))
            if paper and route.timed is not None:  # the same route driven as the paper's (run's smoothed row)
                given = drive_route(layout, route, config)
                on_paper = paper_clearance(layout, route, config)
                row.update(paper_planned=on_paper, paper_twin=float(given.min_clearance_m),
                           paper_loss=on_paper - float(given.min_clearance_m), paper_reached=bool(given.reached),
                           paper_collisions=len(given.collisions),
                           paper_allowance=tracking_allowance_m(config, route_method="smoothed", corner_rad=corner))
            rows.append(row)
        return rows


# ----------------------------------------------------------------------------------------------- figures
def _figures(losses: list[float]) -> str:
    if not losses:
        return f"{0:>5} {'-':>8} {'-':>8}"
    return f"{len(losses):>5} {statistics.median(losses):>8.4f} {max(losses):>8.4f}"


def _classes(rows: list[dict[str, Any]]) -> list[tuple[str, list[float], list[float]]]:
    """``(class, losses, losses minus the allowance the code gives now)`` of the routes' classes."""
    from firetwin.config import RunConfig
    from firetwin.verdict import TRACKING_MAX_SWING_RPS, TRACKING_SWING_RPS, tracking_allowance_m

    def over(r: dict[str, Any], loss: float, method: str) -> float:
        config = RunConfig(robot_length_m=r["L"], robot_width_m=r["W"], safety_m=r["safety"], cell_m=r["cell"],
                           dt=r["dt"])
        return loss - tracking_allowance_m(config, r["swing"] if method == "timed" else 0.0, route_method=method,
                                           corner_rad=math.radians(r["corner_deg"]))

    timed = [r for r in rows if r["method"] == "timed"]
    groups = [
        (f"timed, swing <= {TRACKING_SWING_RPS:g} rad/s", [r for r in timed if r["swing"] <= TRACKING_SWING_RPS]),
        (f"timed, swing <= {TRACKING_MAX_SWING_RPS:g} rad/s",
         [r for r in timed if TRACKING_SWING_RPS < r["swing"] <= TRACKING_MAX_SWING_RPS]),
        ("timed, swing above", [r for r in timed if r["swing"] > TRACKING_MAX_SWING_RPS]),
        ("paper's, dispatched", [r for r in rows if r["method"] != "timed" and r["moving"]]),
        ("no length (turns only)", [r for r in rows if not r["moving"]]),
    ]
    out = [(name, [r["loss"] for r in g], [over(r, r["loss"], r["method"]) for r in g]) for name, g in groups]
    paper = [r for r in rows if "paper_loss" in r]
    for name, g in (("paper's, corners <= 30 deg", [r for r in paper if r["corner_deg"] <= 30 + 1e-6]),
                    ("paper's, corners > 30 deg", [r for r in paper if r["corner_deg"] > 30 + 1e-6])):
        out.append((name, [r["paper_loss"] for r in g], [over(r, r["paper_loss"], "smoothed") for r in g]))
    return out


def summary(rows: list[dict[str, Any]]) -> int:
    """Print the figures; 1 when a loss exceeds its allowance."""
    from firetwin.config import RunConfig
    from firetwin.verdict import TRACKING_SWING_RPS, tracking_allowance_m

    driven = [r for r in rows if "loss" in r and math.isfinite(r["loss"])]
    keys = ("kind", "L", "W", "safety", "cell", "dt", "slack")
    cases_run = {tuple(r[k] for k in keys) for r in rows}
    print(f"{len(driven)} dispatched routes and {sum('paper_loss' in r for r in driven)} paper's routes driven, "
          f"{len(cases_run)} cases with a reachable probe")
    bad = 0
    for dt in sorted({r["dt"] for r in driven}):
        group = [r for r in driven if r["dt"] == dt]
        touched = sum(1 for r in group if r["collisions"] or not r["reached"])
        print(f"\n--dt {dt:.4g} s: loss (m) = planned body clearance - the twin's; over = the worst loss less its "
              f"allowance (inf allowance: only the twin decides); {touched} dispatched runs touched an obstacle or "
              f"did not arrive")
        print(f"  {'routes':<34}{'n':>5} {'median':>8} {'worst':>8} {'over':>8}")
        for name, losses, over in _classes(group):
            worst_over = max(over) if over else -math.inf
            bad += sum(1 for o in over if o > 1e-12)
            print(f"  {name:<34}{_figures(losses)} {worst_over:>8.4f}" if losses else f"  {name:<34}{_figures([])}")
    default = [r for r in driven if r["dt"] == DEFAULT_DT]
    if default:
        print(f"\nper robot, --dt {DEFAULT_DT:.4g} s: timed within / above the design swing, paper's (n median worst)")
        for robot in sorted({(r["L"], r["W"]) for r in default}):
            mine = [r for r in default if (r["L"], r["W"]) == robot]
            inside = [r["loss"] for r in mine if r["method"] == "timed" and r["swing"] <= TRACKING_SWING_RPS]
            outside = [r["loss"] for r in mine if r["method"] == "timed" and r["swing"] > TRACKING_SWING_RPS]
            paper = [r["paper_loss"] for r in mine if "paper_loss" in r]
            print(f"  {f'{robot[0]:g}x{robot[1]:g} m':<12}{_figures(inside)} | {_figures(outside)} | {_figures(paper)}")
        print(f"\nloss by the timed route's yaw-rate swing, --dt {DEFAULT_DT:.4g} s (n median worst)")
        edges = (-math.inf, 0.5, 1.0, TRACKING_SWING_RPS, 1.5, 2.0, 2.5, 3.0, math.inf)
        for lo, hi in zip(edges[:-1], edges[1:]):
            band = [r["loss"] for r in default if r["method"] == "timed" and lo < r["swing"] <= hi]
            if band:
                print(f"  ({lo:g}, {hi:g}] rad/s {_figures(band)}")
        at = [r for r in default if r["kind"] == "warehouse" and (r["L"], r["W"], r["safety"], r["cell"]) ==
              (0.7, 0.6, 0.15, 0.1)]
        if at:
            config = RunConfig()
            undecided = sorted(r["probe"] for r in at if r["planned"] < config.safety_m + tracking_allowance_m(
                config, r["swing"], route_method=r["method"], corner_rad=math.radians(r["corner_deg"])))
            paper_undecided = sorted(r["probe"] for r in at if "paper_loss" in r and r["paper_planned"] <
                                     config.safety_m + r["paper_allowance"])
            print(f"\nreference warehouse at the defaults: {len(undecided)} of {len(at)} probes undecided on clearance "
                  f"without the twin{' (' + ', '.join(undecided) + ')' if undecided else ''}, "
                  f"{len(paper_undecided)} paper's routes; least planned clearance over the safety distance "
                  f"{min(r['planned'] for r in at) - config.safety_m:.4f} m, worst loss {max(r['loss'] for r in at):.4f} m")
    bad += _time_figures(driven)
    if bad:
        print(f"\n{bad} losses over their allowance or times outside the estimate's band", file=sys.stderr)
        return 1
    return 0


def _time_figures(rows: list[dict[str, Any]]) -> int:
    """Print the twin's time over the dispatched route's estimate at the default step, for the routes whose plan the
    gate passes without the twin (planned body clearance at least the safety distance plus the allowance) and for the
    others; the number of the first whose time is outside :func:`firetwin.verdict.estimate_band` or that did not
    arrive (the gate would pass them on their estimate)."""
    from firetwin.verdict import estimate_band

    timed = [r for r in rows if "twin_s" in r and r["dt"] == DEFAULT_DT and r["moving"] and r["estimate_s"] > 0]
    if not timed:
        return 0
    print(f"\ntwin time / estimate of the dispatched route, --dt {DEFAULT_DT:.4g} s (n min median max)")
    outside = 0
    for name, group in (("plan decides the clearance", [r for r in timed if r["planned"] >= r["safety"] + r["allowance"]]),
                        ("left to the twin", [r for r in timed if r["planned"] < r["safety"] + r["allowance"]])):
        ratios = [r["twin_s"] / r["estimate_s"] for r in group if r["reached"]]
        if not ratios:
            continue
        off = sum(1 for r in group if not r["reached"] or not
                  estimate_band(r["method"])[0] <= r["twin_s"] / r["estimate_s"] <= estimate_band(r["method"])[1])
        outside += off if name.startswith("plan") else 0
        print(f"  {name:<28}{len(group):>5} {min(ratios):>7.3f} {statistics.median(ratios):>7.3f} {max(ratios):>7.3f}; "
              f"{off} outside the band (timed {estimate_band('timed')[0]:g}-{estimate_band('timed')[1]:g}) or not "
              f"arriving")
    return outside


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", choices=("full", "quick"), default="full")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, help="write every row as JSON lines here")
    parser.add_argument("--from", dest="source", type=Path, help="print the figures of a recorded run")
    parser.add_argument("--default-dt", action="store_true",
                        help="only the cases at the default --dt (the only step with a finite allowance)")
    parser.add_argument("--dispatched-only", action="store_true",
                        help="drive the dispatched routes only, not the same routes as the paper's route too")
    args = parser.parse_args(argv)
    if args.source is not None:
        rows = [json.loads(line) for line in args.source.read_text().splitlines() if line.strip()]
        return summary(rows)
    todo = [c for c in cases(args.grid) if not args.default_dt or c["dt"] == DEFAULT_DT]
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    sink = args.out.open("w") if args.out is not None else None
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        jobs = pool.map(measure, todo, itertools.repeat(not args.dispatched_only))
        for i, result in enumerate(jobs, 1):
            rows += result
            if sink is not None:
                sink.writelines(json.dumps(r) + "\n" for r in result)
                sink.flush()
            print(f"\r{i}/{len(todo)} cases, {time.perf_counter() - t0:.0f} s", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    if sink is not None:
        sink.close()
    return summary(rows)


if __name__ == "__main__":
    sys.exit(main())
