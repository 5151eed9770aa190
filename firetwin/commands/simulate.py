"""``firetwin simulate PATH``: drive a given path file in the twin and judge it like a run's route."""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from basis.errors import ConfigError
from firetwin.cli_options import (
    DEFAULTS,
    add_drawing_options,
    add_output_options,
    add_twin_options,
    argtype,
    config_from_args,
    finite_float,
    length,
    robot,
)
from firetwin.config import RunConfig
from firetwin.console import warn
from planner.methods import MAIN_METHOD, ROUTE_METHOD_KEYS, TIMED

EXIT_OK, EXIT_FAILED = 0, 1
#: a driven run must pass every waypoint of a given path within this distance (the follower's goal tolerance), m
WAYPOINT_TOLERANCE_M = 0.10


def register(sub: Any) -> None:
    """Add ``simulate``."""
    p = sub.add_parser("simulate", help="drive a given path file in the twin",
                       description="Drive a path in the PyBullet twin. PATH is a result.json (its smoothed path and "
                                   "drawing are used), a JSON list of [x, y] points, or a CSV/text file with x,y per "
                                   "line (metres). The run fails (exit 1) on a collision, on not reaching the end, and "
                                   "when the robot's body comes closer than --safety to an obstacle.")
    p.add_argument("path", type=Path, help="result.json, a JSON list of [x, y], or a CSV with x,y columns (metres)")
    p.add_argument("--drawing", type=Path, default=None,
                   help="the DXF (default: input.file of a result.json, else the reference warehouse)")
    p.add_argument("--method", default=MAIN_METHOD.key, choices=ROUTE_METHOD_KEYS,
                   help=f"which path of a result.json to drive (default {MAIN_METHOD.key}); {TIMED.key}: the "
                        "path driven for time, as alarm and coverage dispatch it (a plain path file too)")
    p.add_argument("--robot", metavar="LxW", type=argtype(robot, "--robot"), default=None,
                   help="robot footprint (default: the result.json's, else 70x60cm)")
    p.add_argument("--safety", metavar="LEN", type=length("--safety"), default=None,
                   help="safety distance the body must keep from every obstacle (default: the result.json's, else "
                        "15cm)")
    p.add_argument("--start-heading", metavar="DEG", type=finite_float("--start-heading"), default=None,
                   help="initial heading in degrees from +x (default: facing the first segment)")
    add_twin_options(p, with_no_sim=False)
    add_drawing_options(p)
    add_output_options(p)
    # --dt and --max-time too: a flag not given takes the result.json's value (the run's robot, safety distance and
    # twin), else the default (:data:`FROM_RESULT`)
    p.set_defaults(handler=simulate_command, dt=None, max_time=None)


#: the flags (their attributes) whose value a result.json gives when they are not given: attribute -> params keys
#: (--robot, --safety, --dt, --max-time)
FROM_RESULT: dict[str, tuple[str, ...]] = {
    "robot": ("robot_length_m", "robot_width_m"),
    "safety": ("safety_m",),
    "dt": ("dt_s",),
    "max_time": ("max_time_s",),
}


@dataclass(frozen=True, slots=True)
class PathFile:
    """What a path file gives: the polyline (metres), and from a result.json the drawing, the start heading (rad),
    the probe the route faces at its end and the run's parameters (``params``: robot, safety distance, twin)."""

    points: list[tuple[float, float]]
    drawing: str | None = None
    driven: list[tuple[float, float]] | None = None
    heading_rad: float | None = None
    probe_xy: tuple[float, float] | None = None
    params: dict[str, float] | None = None
    blocks: tuple[tuple[float, float, float, float], ...] = ()
    read: dict[str, Any] | None = None  # the result.json's ``input``: how its run read the drawing


def _run_params(path: Path, data: dict[str, Any]) -> dict[str, float]:
    """The result.json's parameters :data:`FROM_RESULT` reads (positive finite numbers; ConfigError otherwise)."""
    params = data.get("params")
    if params is None:
        return {}
    if not isinstance(params, dict):
        raise ConfigError(f"{path}: params must be an object (the run's parameters)")
    out: dict[str, float] = {}
    for keys in FROM_RESULT.values():
        for key in keys:
            value = params.get(key)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or (
                    value < 0 if key == "safety_m" else value <= 0):
                raise ConfigError(f"{path}: params.{key} must be a {'non-negative' if key == 'safety_m' else 'positive'} "
                                  f"number (got {value!r})")
            out[key] = float(value)
    if "dt_s" in out and abs(out["dt_s"] - DEFAULTS.dt) < 1e-6:  # the default 1/240 s, rounded in the file
        out["dt_s"] = DEFAULTS.dt
    return out


def _result_path(path: Path, data: dict[str, Any], method: str) -> PathFile:
    """A result.json's route: the polyline the twin drove (``driven_m``; ``waypoints_m`` in older files), the start
    heading and the probe, so that ``simulate`` drives what ``run`` drove."""
    try:
        entry = data["paths"][method]
        points, driven = entry["waypoints_m"], entry.get("driven_m") or None
        if method == TIMED.key:  # its driven_m samples the arcs: the timed route is made again from the route's
            # waypoints and driven polyline, which are the smoothed row's (one Route)
            driven = ((data["paths"].get(MAIN_METHOD.key) or {}).get("driven_m") or None)
    except (KeyError, TypeError, AttributeError):
        raise ConfigError(f"{path}: a result.json needs paths.{method}.waypoints_m") from None
    source = data.get("input") or {}
    drawing = source.get("file") if isinstance(source, dict) else None
    if drawing is not None and not isinstance(drawing, str):
        raise ConfigError(f"{path}: input.file must be a string (the drawing's path)")
    start, goal = data.get("start") or {}, data.get("goal") or {}
    heading = start.get("heading_rad") if isinstance(start, dict) else None
    probe = goal.get("probe_m") if isinstance(goal, dict) else None
    if heading is not None and not (isinstance(heading, (int, float)) and math.isfinite(heading)):
        raise ConfigError(f"{path}: start.heading_rad must be a finite number of radians")
    probe_xy = None
    if probe is not None:
        if not (isinstance(probe, list) and len(probe) == 2 and all(isinstance(v, (int, float)) for v in probe)):
            raise ConfigError(f"{path}: goal.probe_m must be [x, y] in metres")
        probe_xy = (float(probe[0]), float(probe[1]))
    return PathFile(_pairs(path, points), drawing, None if driven is None else _pairs(path, driven),
                    None if heading is None else float(heading), probe_xy, _run_params(path, data),
                    _run_blocks(path, data), source if isinstance(source, dict) else None)


def _run_blocks(path: Path, data: dict[str, Any]) -> tuple[tuple[float, float, float, float], ...]:
    """The run's what-if blockages (``params.blocks``, ``--block``), checked as ``--block`` checks them."""
    from cad_import.blockages import parse_block

    params = data.get("params")
    blocks = params.get("blocks") if isinstance(params, dict) else None
    if blocks is None:
        return ()
    if not isinstance(blocks, list):
        raise ConfigError(f"{path}: params.blocks must be a list of [x1, y1, x2, y2] rectangles in metres")
    out = []
    for rect in blocks:
        if not (isinstance(rect, list) and len(rect) == 4
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in rect)):
            raise ConfigError(f"{path}: params.blocks: {rect!r} is not an [x1, y1, x2, y2] rectangle in metres")
        out.append(parse_block(",".join(repr(float(v)) for v in rect), flag=f"{path}: params.blocks"))
    return tuple(out)


def check_same_reading(path: Path, read: dict[str, Any] | None, layout: Any) -> None:
    """The drawing must be read as the result.json's run read it: every layer both know has the same role, and the
    units are the same (else the route is judged against other obstacles than the run's: ConfigError naming the
    layer or the units, and the fix)."""
    if not read:
        return
    units = read.get("units")
    if isinstance(units, str) and units != layout.units:
        raise ConfigError(f"{path}: the run read the drawing in {units}, simulate reads it in {layout.units}: give "
                          f"--units {units}")
    layers = read.get("layers")
    if not isinstance(layers, dict):
        return
    for name, info in sorted(layers.items()):
        now = layout.layers.get(name)
        role = info.get("role") if isinstance(info, dict) else None
        if now is not None and isinstance(role, str) and now.role.value != role:
            raise ConfigError(f"{path}: layer {name!r} was {role} in the run and is {now.role.value} here: give "
                              f"simulate the run's drawing options (--obstacle-layers, --ignore-layers, --layer-map, "
                              f"--unassigned)")


def read_path_file(path: Path, method: str) -> PathFile:
    """The waypoints in metres and, for a result.json, the drawing, start heading and probe of its route.

    Raises
    ------
    ConfigError
        A missing or malformed file (names the file, and the line for text files).
    """
    if not path.exists():
        raise ConfigError(f"{path}: no such path file")
    if not path.is_file():
        raise ConfigError(f"{path}: not a regular file (a folder, a device or a FIFO): give a result.json, a JSON "
                          f"list of [x, y] or a CSV file")
    text = path.read_text(encoding="utf-8", errors="replace")
    if path.suffix.lower() == ".json" or text.lstrip().startswith(("{", "[")):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        if isinstance(data, dict):
            return _result_path(path, data, method)
        return PathFile(_pairs(path, data))
    return PathFile(_pairs(path, _text_points(path, text)))


def _pairs(path: Path, points: Any) -> list[tuple[float, float]]:
    def pair(item: Any) -> tuple[float, float]:
        if (not isinstance(item, (list, tuple)) or len(item) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in item)):
            raise ConfigError(f"{path}: waypoint {item!r} is not an [x, y] pair of numbers in metres")
        return (float(item[0]), float(item[1]))

    if not isinstance(points, list):
        raise ConfigError(f"{path}: waypoints must be a list of [x, y] pairs in metres")
    out = [pair(p) for p in points]
    if len(out) < 2 or not all(math.isfinite(v) for p in out for v in p):
        raise ConfigError(f"{path}: a path needs at least two finite [x, y] points")
    return out


def _text_points(path: Path, text: str) -> list[tuple[float, float]]:
    points: list[tuple[float, float]] = []
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = [c for c in line.replace(";", ",").replace("\t", ",").replace(" ", ",").split(",") if c]
        try:
            points.append((float(cells[0]), float(cells[1])))
        except (ValueError, IndexError):
            if points or number > 1:
                from basis.text import one_line

                raise ConfigError(f"{path}:{number}: expected 'x,y' in metres, got {one_line(line)!r}") from None
    return points


def simulate_command(args: argparse.Namespace) -> int:
    """Drive the path; exit 1 on collision, not reached, or a body closer than the safety distance."""
    import numpy as np

    from firetwin.config import reference_drawing
    from firetwin.verdict import sim_failures
    from firetwin.route import drive_route, drive_timed_route, given_route, missed_waypoints, timed_of
    from firetwin.stages import load_stage

    given = read_path_file(args.path, args.method)
    file = args.drawing or (Path(given.drawing) if given.drawing else reference_drawing())
    for attr, keys in FROM_RESULT.items():  # a flag not given: the run's value (else the default)
        if getattr(args, attr, None) is None and given.params and all(k in given.params for k in keys):
            values = tuple(given.params[k] for k in keys)
            setattr(args, attr, values if len(values) > 1 else values[0])
    base = config_from_args(args)
    config = RunConfig(**{**{f: getattr(base, f) for f in base.__dataclass_fields__}, "drawing": file,
                          "blocks": given.blocks})  # the run's what-if blockages are part of its floor
    layout = load_stage(config, on_warning=warn)
    check_same_reading(args.path, given.read, layout)
    heading = given.heading_rad if args.start_heading is None else math.radians(args.start_heading)
    route = given_route(layout, config, np.asarray(given.points, dtype=float), driven_xy=given.driven,
                        heading_rad=heading, probe_xy=given.probe_xy, label=str(args.path))
    length = route.length_m
    if args.method == TIMED.key:  # the same timed route run made of these waypoints (firetwin.route.timed_of)
        route = timed_of(layout, config, route)
        if route.timed is None:
            raise ConfigError(f"{args.path}: no timed route keeps the safety distance plus the tracking margin "
                              f"along this path; drive it with --method {MAIN_METHOD.key}")
        sim, length = drive_timed_route(layout, route, config), float(route.timed.length_m)
    else:
        sim = drive_route(layout, route, config)
    failures = sim_failures(sim, config)
    if sim.reached and route.timed is None:  # a path is driven as given, or the run fails: every waypoint passed
        failures += [f"not driven as given: {text}" for text in missed_waypoints(route, sim.trajectory, WAYPOINT_TOLERANCE_M)]
    at = getattr(sim, "min_clearance_at", None)
    summary: dict[str, Any] = {
        "drawing": str(file),
        "passed": not failures,
        "failures": failures,
        "reached": sim.reached,
        "reason": sim.reason,
        "time_s": sim.time_s,
        "kinematic_estimate_s": sim.kinematic_estimate_s,
        "length_m": length,
        "inflection_points": route.inflection_points,
        "cumulative_turn_deg": route.turning_deg,
        "initial_rotation_deg": math.degrees(route.initial_rotation_rad),
        "final_turn_deg": math.degrees(route.final_turn_rad),
        "distance_m": round(sim.distance_m, 3),
        "min_clearance_m": round(sim.min_clearance_m, 4),
        "min_clearance_at": None if at is None else {"t_s": at.t_s, "x_m": at.x_m, "y_m": at.y_m, "layer": at.layer},
        "safety_m": config.safety_m,
        "robot_m": [config.robot_length_m, config.robot_width_m],
        "dt_s": config.dt,
        "max_time_s": config.max_time_s,
        "max_cross_track_m": round(sim.max_cross_track_m, 4),
        "collisions": [{"t_s": round(c.t_s, 3), "x_m": round(c.x_m, 3), "y_m": round(c.y_m, 3), "layer": c.layer}
                       for c in sim.collisions],
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        state = "reached" if sim.reached else f"NOT reached ({sim.reason})"
        print(f"{state} in {sim.time_s:.2f} s (kinematic estimate {sim.kinematic_estimate_s:.2f} s); drove "
              f"{sim.distance_m:.2f} m; body clearance min {sim.min_clearance_m:.3f} m (safety {config.safety_m:g} m, "
              f"robot {config.robot_length_m:g} x {config.robot_width_m:g} m); "
              f"max cross-track {sim.max_cross_track_m:.3f} m; {len(sim.collisions)} collision(s)")
    if failures:
        print(f"firetwin: validation failed: {'; '.join(failures)}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK
