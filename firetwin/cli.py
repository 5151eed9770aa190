"""The ``firetwin`` command line: ``run``, ``plan``, ``simulate``, ``import``, ``layers``, ``scene``.

Exit codes (one place, :func:`main`): 0 success; 1 validation failed (no path, collision, not reached, a
``--fail-on`` threshold); 2 bad input or usage. Errors are one line on stderr; ``--verbose`` adds the detail.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import traceback
from pathlib import Path
from typing import Any, Callable, Sequence

from firetwin.errors import ConfigError, FiretwinError
from firetwin.units import parse_length

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class UsageError(ConfigError):
    """A command-line usage mistake (exit code 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of exiting, so usage errors go through the one error path."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


# ----------------------------------------------------------------------------------------------- value parsers
def _argtype(parse: Callable[[str], Any], flag: str) -> Callable[[str], Any]:
    """Turn a ConfigError of a value parser into argparse's error (argparse prefixes 'argument FLAG:')."""

    def wrapped(text: str) -> Any:
        try:
            return parse(text)
        except ConfigError as exc:
            message = str(exc)
            if message.startswith(flag + ": ") or message.startswith(flag + " "):
                message = message[len(flag) + 1:].lstrip(": ")
            raise argparse.ArgumentTypeError(message) from None

    wrapped.__name__ = parse.__name__
    return wrapped


def _length(flag: str, *, allow_zero: bool = True) -> Callable[[str], float]:
    def parse(text: str) -> float:
        return parse_length(text, name=flag, allow_zero=allow_zero)

    return _argtype(parse, flag)


def _point(flag: str) -> Callable[[str], tuple[float, float]]:
    def parse(text: str) -> tuple[float, float]:
        parts = text.replace(";", ",").split(",")
        if len(parts) != 2:
            raise ConfigError(f"{flag}: {text!r} is not a point; use X,Y in metres (units allowed: 12.5,3m or 1250cm,300cm)")
        try:
            x, y = (_signed_length(p, flag) for p in parts)
        except ConfigError:
            raise ConfigError(f"{flag}: {text!r} is not a point; use X,Y in metres, e.g. 12.5,3.0") from None
        return (x, y)

    return _argtype(parse, flag)


def _signed_length(text: str, flag: str) -> float:
    text = text.strip()
    sign = -1.0 if text.startswith("-") else 1.0
    return sign * parse_length(text.lstrip("+-"), name=flag)


def _robot(text: str) -> tuple[float, float]:
    """``70x60cm`` -> (0.70, 0.60): length x width, one unit suffix for both (or one each)."""
    parts = text.lower().replace("×", "x").split("x")
    if len(parts) != 2:
        raise ConfigError(f"--robot: {text!r} is not LENGTHxWIDTH (e.g. 70x60cm or 0.7x0.6m)")
    first, second = parts[0].strip(), parts[1].strip()
    unit = "".join(ch for ch in second if ch.isalpha())
    if first and first[-1].isdigit() and unit:
        first += unit
    length = parse_length(first, name="--robot", allow_zero=False)
    width = parse_length(second, name="--robot", allow_zero=False)
    if not (0.2 <= length <= 5.0 and 0.2 <= width <= 5.0):
        raise ConfigError(f"--robot: {text!r}: each side must be between 20cm and 5m (length x width)")
    return length, width


def _positive_float(flag: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text.removesuffix("s"))
        except ValueError:
            raise ConfigError(f"{flag}: {text!r} is not a number") from None
        if not math.isfinite(value) or value <= 0:
            raise ConfigError(f"{flag}: {text!r} must be a positive number")
        return value

    return _argtype(parse, flag)


def _finite_float(flag: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise ConfigError(f"{flag}: {text!r} is not a number") from None
        if not math.isfinite(value):
            raise ConfigError(f"{flag}: {text!r} must be a finite number")
        return value

    return parse


def _layer_list(text: str) -> tuple[str, ...]:
    return tuple(part.strip() for part in text.split(",") if part.strip())


# ----------------------------------------------------------------------------------------------- parser
MOVES = ("4", "8", "8-safe")
SMOOTHING = ("inflection-floyd", "all-nodes", "none")
RASTERISATION = ("conservative", "centre")
ALGORITHMS = ("astar", "jps")


def _add_drawing_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("drawing")
    g.add_argument("--units", metavar="U", help="units of a drawing without $INSUNITS (or to override it): mm, cm, m, in, ft")
    g.add_argument("--obstacle-layers", metavar="L1,L2", type=_layer_list, default=None,
                   help="exactly these layers (names or glob patterns, comma-separated) are obstacles")
    g.add_argument("--ignore-layers", metavar="L1,L2", type=_layer_list, default=None,
                   help="also ignore these layers (names or glob patterns)")


def _add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print the machine-readable result on stdout")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar and no summary")
    p.add_argument("--verbose", "-v", action="store_true", help="show details (and tracebacks) of errors")


def _add_plan_options(p: argparse.ArgumentParser, *, with_sim: bool) -> None:
    p.add_argument("drawing", nargs="?", type=Path, default=None,
                   help="the warehouse DXF drawing (default: the shipped reference warehouse), or a PNG/BMP/JPG "
                        "floor plan with --image-width")
    p.add_argument("--image-width", metavar="LEN", type=_length("--image-width", allow_zero=False), default=None,
                   help="read DRAWING as a black-on-white raster image of this real width (e.g. 45.24m)")
    where = p.add_argument_group("start and goal")
    start = where.add_mutually_exclusive_group()
    start.add_argument("--start", metavar="X,Y", type=_point("--start"), help="start point in metres")
    start.add_argument("--dock", metavar="NAME", help="start at this dock (default: the first dock by name)")
    goal = where.add_mutually_exclusive_group()
    goal.add_argument("--goal", metavar="X,Y", type=_point("--goal"), help="goal point in metres")
    goal.add_argument("--probe", metavar="ADDRESS",
                      help="drive to the nearest free cell to this flame-detector probe (default: the probe farthest from the start)")
    plan = p.add_argument_group("planning")
    plan.add_argument("--snap", action="store_true",
                      help="move a --start/--goal point that falls in an inflated obstacle to the nearest free cell "
                           "(--dock and --probe always do)")
    plan.add_argument("--cell", metavar="LEN", type=_length("--cell", allow_zero=False), default=0.10,
                      help="grid cell size, e.g. 10cm (default), 5cm, 0.3m; a bare number is metres")
    plan.add_argument("--safety", metavar="LEN", type=_length("--safety"), default=0.15,
                      help="safety margin added to the robot's half-width (default 15cm)")
    plan.add_argument("--robot", metavar="LxW", type=_argtype(_robot, "--robot"), default=(0.70, 0.60),
                      help="robot footprint length x width (default 70x60cm)")
    plan.add_argument("--moves", choices=MOVES, default="8-safe",
                      help="move set of the main planner: 4-way, 8-way, or improved 8-way (default 8-safe)")
    plan.add_argument("--smoothing", choices=SMOOTHING, default="inflection-floyd",
                      help="smoothing of the main path (default inflection-floyd, the paper's method)")
    plan.add_argument("--algorithm", choices=ALGORITHMS, default="astar",
                      help="search engine of the main planner: astar (default; expanded cells comparable across move "
                           "sets) or jps (exact Jump Point Search, 8-safe only, several times faster on fine grids)")
    plan.add_argument("--rasterisation", choices=RASTERISATION, default="conservative",
                      help="conservative: a cell is free only if its whole square keeps the clearance (default); "
                           "centre: the paper's cell-centre test, guarantees less (stated in the report)")
    plan.add_argument("--no-expanded", action="store_true", help="leave the expanded-cells layer out of the map")
    if with_sim:
        sim = p.add_argument_group("twin")
        sim.add_argument("--no-sim", action="store_true", help="plan only; do not drive the paths in the physics twin")
        sim.add_argument("--dt", metavar="S", type=_positive_float("--dt"), default=1 / 240, help="physics time step (default 1/240 s)")
        sim.add_argument("--max-time", metavar="S", type=_positive_float("--max-time"), default=600.0,
                         help="simulated time limit per run (default 600 s)")
    out = p.add_argument_group("output")
    out.add_argument("--out", metavar="DIR", type=Path, default=Path("firetwin-report"),
                     help="folder for report.html and result.json (default firetwin-report)")
    out.add_argument("--fail-on", metavar="COND", action="append", default=[],
                     help="exit 1 when a condition holds: time>60, clearance<40cm, length>50m, turns>4, turn>270, "
                          "snap>1m (comma-separated or repeated); collisions and not reaching the goal always fail")
    _add_drawing_options(p)
    _add_output_options(p)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="firetwin",
        description="Plan and validate fire-robot routes in a warehouse, from the CAD drawing to a physics-checked verdict.",
        epilog="Exit codes: 0 success, 1 validation failed, 2 bad input or usage. `firetwin CMD --help` for each command.",
    )
    from firetwin import __version__

    parser.add_argument("--version", action="version", version=f"firetwin {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    p = sub.add_parser("run", help="import, plan with four methods, drive in the twin, write the report",
                       description="Import the drawing, plan with 4-way, 8-way and improved 8-way A* and the smoothed "
                                   "path, drive the improved and smoothed paths in the PyBullet twin, and write "
                                   "DIR/report.html and DIR/result.json.")
    _add_plan_options(p, with_sim=True)
    p = sub.add_parser("plan", help="like run, without the physics twin",
                       description="Plan with the four methods and write the report, without the physics twin.")
    _add_plan_options(p, with_sim=False)
    p = sub.add_parser("simulate", help="drive a given path file in the twin",
                       description="Drive a path in the PyBullet twin. PATH is a result.json (its smoothed path and "
                                   "drawing are used), a JSON list of [x, y] points, or a CSV/text file with x,y per line (metres).")
    p.add_argument("path", type=Path, help="result.json, a JSON list of [x, y], or a CSV with x,y columns (metres)")
    p.add_argument("--drawing", type=Path, default=None, help="the DXF (default: input.file of a result.json, else the reference warehouse)")
    p.add_argument("--method", default="smoothed", choices=("astar4", "astar8", "astar8safe", "smoothed"),
                   help="which path of a result.json to drive (default smoothed)")
    p.add_argument("--robot", metavar="LxW", type=_argtype(_robot, "--robot"), default=(0.70, 0.60), help="robot footprint (default 70x60cm)")
    p.add_argument("--start-heading", metavar="DEG", type=_argtype(_finite_float("--start-heading"), "--start-heading"), default=None,
                   help="initial heading in degrees from +x (default: facing the first segment)")
    p.add_argument("--dt", metavar="S", type=_positive_float("--dt"), default=1 / 240, help="physics time step (default 1/240 s)")
    p.add_argument("--max-time", metavar="S", type=_positive_float("--max-time"), default=600.0, help="time limit (default 600 s)")
    _add_drawing_options(p)
    _add_output_options(p)
    p = sub.add_parser("import", help="summarise what the importer reads from a drawing",
                       description="Import a DXF drawing (or a PNG/BMP/JPG with --image-width) and print bounds, obstacle "
                                   "area, number of polygons, probes, docks and warnings.")
    p.add_argument("file", type=Path, help="the DXF drawing or raster image")
    p.add_argument("--image-width", metavar="LEN", type=_length("--image-width", allow_zero=False), default=None,
                   help="treat FILE as a raster image of this real width (e.g. 45.24m)")
    _add_drawing_options(p)
    _add_output_options(p)
    p = sub.add_parser("layers", help="list the drawing's layers, entity counts and roles",
                       description="List every layer with entities: the role Firetwin gives it and its entity counts per type.")
    p.add_argument("file", type=Path, help="the DXF drawing")
    _add_drawing_options(p)
    _add_output_options(p)
    p = sub.add_parser("scene", help="build the twin's 3-D scene and export it for a look",
                       description="Extrude the drawing's obstacles as the twin does and export the scene (.glb or .obj).")
    p.add_argument("file", type=Path, nargs="?", default=None, help="the DXF drawing (default: the reference warehouse)")
    p.add_argument("--export", metavar="FILE", type=Path, required=True, help="output file, .glb or .obj")
    _add_drawing_options(p)
    _add_output_options(p)
    return parser


# ----------------------------------------------------------------------------------------------- commands
class _Progress:
    """A tqdm bar on stderr when it is a terminal (and not --quiet); silent otherwise."""

    def __init__(self, total: int, enabled: bool) -> None:
        self._bar = None
        self._started = False
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, file=sys.stderr, leave=False, bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}]")

    def __call__(self, stage: str) -> None:
        """A stage starts: the previous one (if any) is counted as done and ``stage`` is shown."""
        if self._bar is not None:
            if self._started:
                self._bar.update(1)
            self._started = True
            self._bar.set_description(stage)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _load(args: argparse.Namespace, file: Path) -> Any:
    from cad_import import load_layout

    return load_layout(file, units=args.units, obstacle_layers=args.obstacle_layers, ignore_layers=args.ignore_layers)


def _cmd_run(args: argparse.Namespace, *, simulate: bool) -> int:
    from firetwin.pipeline import RunConfig, parse_fail_on, run_pipeline
    from reports import render, result_json_text

    conditions, _flags = parse_fail_on(args.fail_on)
    length, width = args.robot
    config = RunConfig(
        drawing=args.drawing,
        units=args.units,
        image_width_m=args.image_width,
        obstacle_layers=args.obstacle_layers,
        ignore_layers=args.ignore_layers,
        start_xy=args.start,
        dock=args.dock,
        goal_xy=args.goal,
        probe=args.probe,
        cell_m=args.cell,
        safety_m=args.safety,
        robot_length_m=length,
        robot_width_m=width,
        moves=args.moves,
        smoothing=args.smoothing,
        rasterisation=args.rasterisation,
        algorithm=args.algorithm,
        snap=args.snap,
        simulate=simulate and not args.no_sim,
        dt=getattr(args, "dt", 1 / 240),
        max_time_s=getattr(args, "max_time", 600.0),
        fail_on=conditions,
        show_expanded=not args.no_expanded,
    )
    from planner import NoPathError
    from reports import clear_previous, write_failure

    clear_previous(args.out)  # a failed run must not leave the last run's report looking current
    progress = _Progress(total=7 if config.simulate else 5, enabled=not args.quiet)
    try:
        run = run_pipeline(config, progress=progress)
        progress("report")
        report = render(run, args.out)
    except NoPathError as exc:
        from firetwin.pipeline import reference_drawing

        failure = write_failure(args.out, _cli_wording(str(exc)), drawing=str(Path(config.drawing or reference_drawing()).resolve()))
        if args.json:
            sys.stdout.write(failure.read_text(encoding="utf-8"))
        raise
    finally:
        progress.close()
    if args.json:
        sys.stdout.write(result_json_text(run))
    elif not args.quiet:
        _print_summary(run, report)
    if not run.verdict.passed:
        print(f"firetwin: validation failed: {'; '.join(run.verdict.failures)}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _print_summary(run: Any, report: Path) -> None:
    print(f"{run.start_label} -> {run.goal_label}: grid {run.params['grid_cols']} x {run.params['grid_rows']} "
          f"cells of {run.params['cell_m'] * 100:g} cm, clearance {run.params['clearance_m']:.2f} m")
    header = f"{'method':<44} {'length m':>9} {'turns':>5} {'turn deg':>8} {'expanded':>8} {'plan ms':>8} {'clear m':>7} {'twin s':>7}"
    print(header)
    for path in run.paths.values():
        twin = "-" if path.sim is None else (f"{path.sim.time_s:.1f}" + ("" if path.sim.reached else "!"))
        print(f"{path.label:<44} {path.length_m:>9.2f} {path.inflection_points:>5d} {path.cumulative_turn_deg:>8.1f} "
              f"{path.expanded_cells:>8d} {path.plan_time_s * 1000:>8.2f} {path.min_clearance_m:>7.3f} {twin:>7}")
    print(f"{'PASSED' if run.verdict.passed else 'FAILED'}; report: {report}")


def _read_path_file(path: Path, method: str) -> tuple[list[tuple[float, float]], str | None]:
    """Waypoints in metres and, for a result.json, the drawing it was planned on."""
    if not path.is_file():
        raise ConfigError(f"{path}: no such path file")
    text = path.read_text(encoding="utf-8", errors="replace")
    drawing = None
    points: Any
    if path.suffix.lower() == ".json" or text.lstrip().startswith(("{", "[")):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        if isinstance(data, dict):
            try:
                points = data["paths"][method]["waypoints_m"]
            except (KeyError, TypeError):
                raise ConfigError(f"{path}: a result.json needs paths.{method}.waypoints_m") from None
            source = data.get("input") or {}
            drawing = source.get("file") if isinstance(source, dict) else None
            if drawing is not None and not isinstance(drawing, str):
                raise ConfigError(f"{path}: input.file must be a string (the drawing's path)")
        else:
            points = data
    else:
        points = []
        for number, line in enumerate(text.splitlines(), 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            cells = [c for c in line.replace(";", ",").replace("\t", ",").replace(" ", ",").split(",") if c]
            try:
                points.append((float(cells[0]), float(cells[1])))
            except (ValueError, IndexError):
                if points or number > 1:
                    raise ConfigError(f"{path}:{number}: expected 'x,y' in metres, got {line!r}") from None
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
    return out, drawing


def _cmd_simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from firetwin.pipeline import reference_drawing
    from twin import RobotSpec, kinematic_time_estimate, simulate

    points, drawing = _read_path_file(args.path, args.method)
    file = args.drawing or (Path(drawing) if drawing else reference_drawing())
    layout = _load(args, file)
    length, width = args.robot
    robot = RobotSpec.for_footprint(length, width)
    heading = None if args.start_heading is None else math.radians(args.start_heading)
    waypoints = np.asarray(points, dtype=float)
    result = simulate(layout, waypoints, robot=robot, dt=args.dt, max_time_s=args.max_time, start_heading_rad=heading)
    estimate = kinematic_time_estimate(waypoints, robot, start_heading_rad=heading)
    reason = str(getattr(result.reason, "value", result.reason))
    summary = {
        "drawing": str(file),
        "reached": bool(result.reached),
        "reason": reason,
        "time_s": round(float(result.time_s), 3),
        "kinematic_estimate_s": round(float(estimate), 3),
        "distance_m": round(float(result.distance_m), 3),
        "min_clearance_m": round(float(result.min_clearance_m), 4),
        "max_cross_track_m": round(float(result.max_cross_track_m), 4),
        "collisions": [{"t_s": round(float(c.t), 3), "x_m": round(float(c.x), 3), "y_m": round(float(c.y), 3), "layer": c.layer}
                       for c in result.collisions],
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        state = "reached" if result.reached else f"NOT reached ({reason})"
        print(f"{state} in {result.time_s:.2f} s (kinematic estimate {estimate:.2f} s); drove {result.distance_m:.2f} m; "
              f"min clearance {result.min_clearance_m:.3f} m; max cross-track {result.max_cross_track_m:.3f} m; "
              f"{len(result.collisions)} collision(s)")
    if not result.reached or result.collisions:
        print(f"firetwin: validation failed: {'not reached (' + reason + ')' if not result.reached else ''}"
              f"{'; ' if not result.reached and result.collisions else ''}"
              f"{str(len(result.collisions)) + ' collision(s)' if result.collisions else ''}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _import_summary(layout: Any) -> dict[str, Any]:
    geoms = getattr(layout.obstacles, "geoms", [layout.obstacles])
    minx, miny, maxx, maxy = layout.bounds
    return {
        "file": layout.source,
        "units": layout.units,
        "bounds_m": [round(v, 4) for v in layout.bounds],
        "size_m": [round(maxx - minx, 4), round(maxy - miny, 4)],
        "obstacle_area_m2": round(float(layout.obstacles.area), 4),
        "polygons": len(geoms),
        "probes": {k: [round(v[0], 4), round(v[1], 4)] for k, v in sorted(layout.probes.items())},
        "docks": {k: {"x_m": round(v[0], 4), "y_m": round(v[1], 4), "heading_deg": round(math.degrees(v[2]), 3)}
                  for k, v in sorted(layout.docks.items())},
        "layers": _layers_dict(layout),
        "warnings": list(layout.warnings),
    }


def _layers_dict(layout: Any) -> dict[str, Any]:
    return {
        name: {"role": info.role.value, "kind": info.kind.value if info.role.value == "obstacle" else None,
               "entities": dict(sorted(info.entity_counts.items())), "reason": info.reason}
        for name, info in sorted(layout.layers.items())
    }


def _cmd_import(args: argparse.Namespace) -> int:
    if args.image_width is not None:
        from cad_import import load_image

        layout = load_image(args.file, width_m=args.image_width)
    else:
        layout = _load(args, args.file)
    summary = _import_summary(layout)
    if args.json:
        print(json.dumps(summary, indent=2))
        return EXIT_OK
    if args.quiet:
        return EXIT_OK
    w, h = summary["size_m"]
    print(f"{args.file}: units {layout.units}; bounds ({', '.join(f'{v:.2f}' for v in layout.bounds)}) m, {w:.2f} x {h:.2f} m")
    print(f"obstacles: {summary['polygons']} polygon(s), {summary['obstacle_area_m2']:.2f} m^2")
    probes = sorted(layout.probes)
    print(f"probes: {len(probes)}" + (f" ({', '.join(probes[:8])}{', ...' if len(probes) > 8 else ''})" if probes else ""))
    docks = [f"{k} at ({v[0]:.2f}, {v[1]:.2f}) m heading {math.degrees(v[2]):.0f} deg" for k, v in sorted(layout.docks.items())]
    print(f"docks: {len(docks)}" + (f" ({'; '.join(docks)})" if docks else ""))
    for warning in layout.warnings:
        print(f"warning: {warning}")
    return EXIT_OK


def _cmd_layers(args: argparse.Namespace) -> int:
    from cad_import import read_layers

    found = read_layers(args.file, obstacle_layers=args.obstacle_layers, ignore_layers=args.ignore_layers)
    layers = {
        name: {"role": info.role.value, "kind": info.kind.value if info.role.value == "obstacle" else None,
               "entities": dict(info.entity_counts), "reason": info.reason}
        for name, info in found.layers.items()
    }
    if args.json:
        print(json.dumps({"units": found.units, "layers": layers, "warnings": list(found.warnings)}, indent=2))
        return EXIT_OK
    if not args.quiet:
        print(f"{args.file}: units {found.units or 'none ($INSUNITS=0: pass --units to import)'}; {len(layers)} layer(s)")
        width = max([5] + [len(n) for n in layers])
        print(f"{'layer':<{width}}  {'role':<10}  {'kind':<6}  entities")
        for name, info in layers.items():
            counts = ", ".join(f"{k} {v}" for k, v in info["entities"].items()) or "-"
            print(f"{name:<{width}}  {info['role']:<10}  {info['kind'] or '':<6}  {counts}")
        for warning in found.warnings:
            print(f"warning: {warning}")
    return EXIT_OK


def _cmd_scene(args: argparse.Namespace) -> int:
    from firetwin.pipeline import reference_drawing
    from twin import export_scene

    if args.export.suffix.lower() not in (".glb", ".obj"):
        raise ConfigError(f"--export: {args.export} must end in .glb or .obj")
    layout = _load(args, args.file or reference_drawing())
    export_scene(layout, args.export)
    if not args.quiet:
        print(f"scene written to {args.export}")
    return EXIT_OK


# ----------------------------------------------------------------------------------------------- entry point
def _is_validation_failure(exc: FiretwinError) -> bool:
    """No path to the goal is a validation verdict (exit 1), not bad input (exit 2)."""
    from firetwin.pipeline import ValidationFailed
    from planner import NoPathError

    return isinstance(exc, (NoPathError, ValidationFailed))


_POINT_FLAGS = ("--start", "--goal")


def _join_negative_points(argv: list[str]) -> list[str]:
    """``--start -1,-2`` -> ``--start=-1,-2``: argparse would take a leading minus for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _POINT_FLAGS and i + 1 < len(argv) and argv[i + 1].startswith("-") and argv[i + 1][1:2].isdigit():
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


def _cli_wording(message: str) -> str:
    """Library messages name keyword arguments; on the command line the flags are meant."""
    return message.replace("(use snap)", "(use --snap, or --dock/--probe)").replace(
        "use a larger cell_m", "use a larger --cell")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code (the console script exits with it)."""
    parser = build_parser()
    args: argparse.Namespace | None = None
    try:
        args = parser.parse_args(_join_negative_points(list(sys.argv[1:] if argv is None else argv)))
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_BAD_INPUT
        if args.command in ("run", "plan"):
            return _cmd_run(args, simulate=args.command == "run")
        handlers = {"simulate": _cmd_simulate, "import": _cmd_import, "layers": _cmd_layers, "scene": _cmd_scene}
        return handlers[args.command](args)
    except FiretwinError as exc:
        if args is not None and getattr(args, "verbose", False):
            traceback.print_exc()
        print(f"firetwin: {_cli_wording(str(exc))}", file=sys.stderr)
        return EXIT_FAILED if _is_validation_failure(exc) else EXIT_BAD_INPUT
    except BrokenPipeError:  # e.g. `firetwin layers FILE | head`: stop quietly, as shell tools do
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except OSError as exc:
        name = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"firetwin: {name}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("firetwin: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("firetwin: out of memory (try a larger --cell)", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug or an input nothing above foresaw: still one line, detail with --verbose
        if args is not None and getattr(args, "verbose", False):
            traceback.print_exc()
        print(f"firetwin: internal error ({type(exc).__name__}: {exc}); rerun with --verbose for the details",
              file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
