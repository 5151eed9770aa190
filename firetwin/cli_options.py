"""Value parsers and option groups shared by the ``firetwin`` commands, and the flags -> :class:`RunConfig` mapping.

Every command module in :mod:`firetwin.commands` builds its parser from these groups, so a flag means the same
thing, with the same default and the same error message, in every command.
"""
from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from basis.errors import ConfigError
from basis.units import parse_length, split_length
from firetwin.config import DT_RANGE_S, RunConfig, parse_fail_on
from planner.types import Algorithm, Moves, Rasterisation, Smoothing

MOVES = tuple(m.value for m in Moves)
SMOOTHING = tuple(s.value for s in Smoothing)
RASTERISATION = tuple(r.value for r in Rasterisation)
ALGORITHMS = tuple(a.value for a in Algorithm)
UNASSIGNED = ("error", "ignore", "obstacle")

#: the defaults of every option: RunConfig's own (one place)
DEFAULTS = RunConfig()


#: physically sensible bounds of every length flag, metres: (lower, upper, whether the lower bound is allowed).
#: A value outside them is a typo or an attack (1e308 overflows the grid arithmetic, 1e39 the float32 fields).
LENGTH_LIMITS_M: dict[str, tuple[float, float, bool]] = {
    "--cell": (0.001, 5.0, True),
    "--safety": (0.0, 10.0, True),
    "--approach-radius": (0.0, 1000.0, False),
    "--image-width": (0.0, 10_000.0, False),
}
#: bound of a coordinate (``--start``, ``--goal``, ``--from``), metres
COORDINATE_LIMIT_M = 1e6


def _show(metres: float) -> str:
    return f"{metres * 1000:g}mm" if 0 < metres < 0.01 else (f"{metres / 1000:g}km" if metres >= 1000 else f"{metres:g}m")


def check_length_range(flag: str, value: float, text: str = "") -> float:
    """``value`` (metres) within :data:`LENGTH_LIMITS_M` of ``flag``, or a ConfigError naming the flag and range."""
    if flag not in LENGTH_LIMITS_M:
        return value
    low, high, low_ok = LENGTH_LIMITS_M[flag]
    if value > high or value < low or (value == low and not low_ok):
        shown = repr(text) if text else f"{value:g} m"
        lower = f"from {_show(low)}" if low_ok else f"above {_show(low)}"
        raise ConfigError(f"{flag}: {shown} is out of range: use a length {lower} up to {_show(high)}")
    return value


# ----------------------------------------------------------------------------------------------- value parsers
def argtype(parse: Callable[[str], Any], flag: str) -> Callable[[str], Any]:
    """Turn a ConfigError of a value parser into argparse's error (argparse prefixes 'argument FLAG:')."""

    def wrapped(text: str) -> Any:
        try:
            return parse(text)
        except ConfigError as exc:
            message = str(exc)
            if message.startswith(flag + ": ") or message.startswith(flag + " "):
                message = message[len(flag) + 1:].lstrip(": ")
            raise argparse.ArgumentTypeError(message) from None

    wrapped.__name__ = getattr(parse, "__name__", "value")
    return wrapped


def length(flag: str, *, allow_zero: bool = True) -> Callable[[str], float]:
    """A length with an optional unit (``30cm``; a bare number is metres)."""

    def parse(text: str) -> float:
        return check_length_range(flag, parse_length(text, name=flag, allow_zero=allow_zero), text)

    return argtype(parse, flag)


def signed_length(text: str, flag: str) -> float:
    """A length that may be negative (coordinates)."""
    text = text.strip()
    sign = -1.0 if text.startswith("-") else 1.0
    return sign * parse_length(text.lstrip("+-"), name=flag)


def _coordinates(values: tuple[float, ...], flag: str, text: str) -> None:
    if any(abs(v) > COORDINATE_LIMIT_M for v in values):
        raise ConfigError(f"{flag}: {text!r} is out of range: each coordinate within ±{COORDINATE_LIMIT_M / 1000:g} km")


def point(flag: str) -> Callable[[str], tuple[float, float]]:
    """``X,Y`` in metres (units allowed per coordinate)."""

    def parse(text: str) -> tuple[float, float]:
        parts = text.replace(";", ",").split(",")
        if len(parts) != 2:
            raise ConfigError(f"{flag}: {text!r} is not a point; use X,Y in metres (units allowed: 12.5,3m or 1250cm,300cm)")
        try:
            x, y = (signed_length(p, flag) for p in parts)
        except ConfigError:
            raise ConfigError(f"{flag}: {text!r} is not a point; use X,Y in metres, e.g. 12.5,3.0") from None
        _coordinates((x, y), flag, text)
        return (x, y)

    return argtype(parse, flag)


def pose(flag: str) -> Callable[[str], tuple[float, float, float | None]]:
    """``X,Y`` or ``X,Y,HEADING`` (metres, heading in degrees from +x): returns (x, y, heading_rad or None)."""

    def parse(text: str) -> tuple[float, float, float | None]:
        parts = text.replace(";", ",").split(",")
        if len(parts) not in (2, 3):
            raise ConfigError(f"{flag}: {text!r} is not a pose; use X,Y or X,Y,HEADING (metres, degrees)")
        try:
            x, y = (signed_length(p, flag) for p in parts[:2])
            heading = None if len(parts) == 2 else float(parts[2].strip().removesuffix("deg"))
        except (ConfigError, ValueError):
            raise ConfigError(f"{flag}: {text!r} is not a pose; use X,Y or X,Y,HEADING, e.g. 5.5,38,90") from None
        if heading is not None and not math.isfinite(heading):
            raise ConfigError(f"{flag}: {text!r}: the heading must be a finite angle in degrees")
        _coordinates((x, y), flag, text)
        return (x, y, None if heading is None else math.radians(heading))

    return argtype(parse, flag)


def robot(text: str) -> tuple[float, float]:
    """``70x60cm`` -> (0.70, 0.60): length x width, one unit suffix for both (or one each)."""
    parts = text.lower().replace("×", "x").split("x")
    if len(parts) != 2:
        raise ConfigError(f"--robot: {text!r} is not LENGTHxWIDTH (e.g. 70x60cm or 0.7x0.6m)")
    first, second = parts[0].strip(), parts[1].strip()
    if first.startswith("-") or second.startswith("-"):
        raise ConfigError(f"--robot: {text!r}: the robot's length and width must be positive (e.g. 70x60cm)")
    unit = split_length(second)[1]
    if first and first[-1].isdigit() and unit:
        first += unit
    try:
        long_side = parse_length(first, name="--robot", allow_zero=False)
        width = parse_length(second, name="--robot", allow_zero=False)
    except ConfigError as exc:
        reason = str(exc).removeprefix("--robot: ")
        raise ConfigError(f"--robot: {text!r} is not LENGTHxWIDTH of positive lengths (e.g. 70x60cm): {reason}") from None
    if not (0.2 <= long_side <= 5.0 and 0.2 <= width <= 5.0):
        raise ConfigError(f"--robot: {text!r}: each side must be between 20cm and 5m (length x width)")
    return long_side, width


#: the longest time any time flag accepts, seconds (one day)
MAX_SECONDS = 86400.0


def seconds(flag: str, *, minimum: float | None = None, maximum: float | None = None) -> Callable[[str], float]:
    """A positive time in seconds (``60`` or ``60s``), within [minimum, maximum] (at most :data:`MAX_SECONDS`)."""
    upper = MAX_SECONDS if maximum is None else maximum

    def parse(text: str) -> float:
        try:
            value = float(text.strip().removesuffix("s"))
        except ValueError:
            raise ConfigError(f"{flag}: {text!r} is not a number of seconds") from None
        if not math.isfinite(value) or value <= 0:
            raise ConfigError(f"{flag}: {text!r} must be a positive number of seconds")
        if (minimum is not None and value < minimum) or value > upper:
            lower = f"{minimum:g}" if minimum is not None else "0 (exclusive)"
            raise ConfigError(f"{flag}: {text!r} is outside {lower}..{upper:g} s")
        return value

    return argtype(parse, flag)


def finite_float(flag: str) -> Callable[[str], float]:
    """Any finite number."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise ConfigError(f"{flag}: {text!r} is not a number") from None
        if not math.isfinite(value):
            raise ConfigError(f"{flag}: {text!r} must be a finite number")
        return value

    return argtype(parse, flag)


def jobs(text: str) -> int:
    """``--jobs N``: a whole number of local worker processes, at least 1."""
    from basis.checks import check_int

    try:
        value: Any = int(text)
    except ValueError:
        value = text
    return check_int(value, "--jobs", minimum=1)


def scheduler(text: str) -> str:
    """``--scheduler ADDRESS``: a Dask scheduler address whose port answers (checked before any work, <= 3 s)."""
    from firetwin.executor import check_scheduler

    return check_scheduler(text, name="--scheduler")


def layer_list(text: str) -> tuple[str, ...]:
    """Comma-separated layer names or glob patterns."""
    return tuple(part.strip() for part in text.split(",") if part.strip())


def out_dir(text: str) -> Path:
    """An output folder name (an empty string is refused: it would mean the current directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the output folder must not be empty (e.g. --out firetwin-report)")
    return Path(text)


# ----------------------------------------------------------------------------------------------- option groups
def add_drawing_options(p: argparse.ArgumentParser) -> None:
    """Layer roles, units and the integrity decisions (every command that reads a drawing)."""
    g = p.add_argument_group("drawing")
    g.add_argument("--units", metavar="U", help="units of a drawing without $INSUNITS (or to override it): mm, cm, m, in, ft")
    g.add_argument("--obstacle-layers", metavar="L1,L2", type=layer_list, default=None,
                   help="exactly these layers (names or glob patterns, comma-separated) are obstacles")
    g.add_argument("--ignore-layers", metavar="L1,L2", type=layer_list, default=None,
                   help="also ignore these layers (names or glob patterns)")
    g.add_argument("--layer-map", metavar="FILE", type=Path, default=None,
                   help="layer roles from this file (written by `firetwin layers FILE --write-map`); default: "
                        "firetwin-layers.toml beside the drawing, if there is one")
    g.add_argument("--unassigned", choices=UNASSIGNED, default="error",
                   help="layers with geometry but no role: error (default: stop and list them), ignore, or obstacle")
    g.add_argument("--accept-damaged", action="store_true",
                   help="run on a drawing that lost geometry on import (damaged file, non-finite or unreadable "
                        "entities); the verdict and report then say 'input repaired: ...'")


def add_output_options(p: argparse.ArgumentParser) -> None:
    """``--json``, ``--quiet``, ``--verbose``."""
    p.add_argument("--json", action="store_true", help="print the machine-readable result on stdout")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar and no summary (warnings still show)")
    p.add_argument("--verbose", "-v", action="store_true", help="show details (and tracebacks) of errors")


def add_out_dir_option(p: argparse.ArgumentParser, default: str = "firetwin-report", what: str = "report.html and result.json") -> None:
    """``--out DIR`` (checked before any work; locked while a run writes into it)."""
    p.add_argument("--out", metavar="DIR", type=out_dir, default=Path(default),
                   help=f"folder for {what} (default {default})")


def add_twin_options(p: argparse.ArgumentParser, *, with_no_sim: bool = True) -> None:
    """``--no-sim``, ``--dt``, ``--max-time``."""
    sim = p.add_argument_group("twin")
    if with_no_sim:
        sim.add_argument("--no-sim", action="store_true", help="plan only; do not drive the paths in the physics twin")
    lo, hi = DT_RANGE_S
    sim.add_argument("--dt", metavar="S", type=seconds("--dt", minimum=lo, maximum=hi), default=DEFAULTS.dt,
                     help=f"physics time step, {lo:g}..{hi:g} s (default 1/240 s)")
    sim.add_argument("--max-time", metavar="S", type=seconds("--max-time", maximum=86400.0), default=DEFAULTS.max_time_s,
                     help="simulated time limit per run (default 600 s)")


def add_planning_options(p: argparse.ArgumentParser) -> None:
    """Grid, robot and search options (``--cell``, ``--safety``, ``--robot``, ``--moves``, ...)."""
    plan = p.add_argument_group("planning")
    plan.add_argument("--snap", action="store_true",
                      help="move a --start/--goal point that falls in an inflated obstacle to the nearest free cell "
                           "(--dock and --probe always do)")
    plan.add_argument("--cell", metavar="LEN", type=length("--cell", allow_zero=False), default=DEFAULTS.cell_m,
                      help="grid cell size, e.g. 10cm (default), 5cm, 0.3m; a bare number is metres")
    plan.add_argument("--safety", metavar="LEN", type=length("--safety"), default=DEFAULTS.safety_m,
                      help="safety distance from the robot's footprint to every obstacle (default 15cm)")
    plan.add_argument("--robot", metavar="LxW", type=argtype(robot, "--robot"), default=(DEFAULTS.robot_length_m, DEFAULTS.robot_width_m),
                      help="robot footprint length x width (default 70x60cm)")
    add_approach_radius_option(plan)
    plan.add_argument("--moves", choices=MOVES, default=DEFAULTS.moves,
                      help="move set of the main planner: 4-way, 8-way, or improved 8-way (default 8-safe)")
    plan.add_argument("--smoothing", choices=SMOOTHING, default="inflection-floyd",
                      help="smoothing of the main path (default inflection-floyd, the paper's method)")
    plan.add_argument("--algorithm", choices=ALGORITHMS, default="astar",
                      help="search engine of the main planner: astar (default; expanded cells comparable across move "
                           "sets) or jps (exact Jump Point Search, 8-safe only, several times faster on fine grids)")
    plan.add_argument("--rasterisation", choices=RASTERISATION, default="conservative",
                      help="conservative: a cell is free only if its whole square keeps the clearance (default); "
                           "centre: the paper's cell-centre test, guarantees less (stated in the report)")
    add_block_option(plan)


def add_approach_radius_option(group: Any) -> None:
    """``--approach-radius LEN`` (run, plan, alarm, coverage, sweep)."""
    group.add_argument("--approach-radius", metavar="LEN", type=length("--approach-radius", allow_zero=False),
                       default=DEFAULTS.approach_radius_m,
                       help="a probe is served from the best free cell within this distance of it (default 3m)")


def add_block_option(group: Any) -> None:
    """``--block X1,Y1,X2,Y2`` (repeatable; run, plan, alarm, coverage, sweep)."""
    from cad_import.blockages import parse_block  # what-if blockages (issue 20)

    group.add_argument("--block", metavar="X1,Y1,X2,Y2", action="append", default=[], type=argtype(parse_block, "--block"),
                       help="what-if: a blockage on the floor, a rectangle in metres (repeatable); an obstacle of kind "
                            "blocked on the layer 'BLOCKED (what-if)', drawn on every map")


def add_drawing_argument(p: argparse.ArgumentParser) -> None:
    """The optional DRAWING positional and ``--image-width``."""
    p.add_argument("drawing", nargs="?", type=Path, default=None,
                   help="the warehouse DXF drawing (default: the shipped reference warehouse), or a PNG/BMP/JPG "
                        "floor plan with --image-width")
    p.add_argument("--image-width", metavar="LEN", type=length("--image-width", allow_zero=False), default=None,
                   help="read DRAWING as a black-on-white raster image of this real width (e.g. 45.24m)")


def fail_on_item(text: str) -> str:
    """One ``--fail-on`` value, checked at parse time (a bad condition is a usage error, before any work)."""
    parse_fail_on([text])
    return text


def add_fail_on_option(p: argparse.ArgumentParser) -> None:
    """``--fail-on COND`` (repeatable)."""
    p.add_argument("--fail-on", metavar="COND", action="append", default=[], type=argtype(fail_on_item, "--fail-on"),
                   help="exit 1 when a condition holds: time>60, clearance<40cm, length>50m, turns>4, turn>270, "
                        "snap>1m (comma-separated or repeated); collisions, not reaching the goal and a body closer "
                        "than the safety distance always fail")


def add_plan_options(p: argparse.ArgumentParser, *, with_sim: bool) -> None:
    """Everything ``run`` and ``plan`` take (``with_sim``: the twin options too)."""
    add_drawing_argument(p)
    where = p.add_argument_group("start and goal")
    start = where.add_mutually_exclusive_group()
    start.add_argument("--start", metavar="X,Y", type=point("--start"), help="start point in metres")
    start.add_argument("--dock", metavar="NAME", help="start at this dock (default: the first dock by name)")
    goal = where.add_mutually_exclusive_group()
    goal.add_argument("--goal", metavar="X,Y", type=point("--goal"), help="goal point in metres")
    goal.add_argument("--probe", metavar="ADDRESS",
                      help="drive to this flame-detector probe's approach point (default: the probe farthest from the start)")
    add_planning_options(p)
    p.add_argument("--no-expanded", action="store_true", help="leave the expanded-cells layer out of the map")
    if with_sim:
        add_twin_options(p)
    add_out_dir_option(p)
    add_fail_on_option(p)
    add_drawing_options(p)
    add_output_options(p)


def config_from_args(args: argparse.Namespace, *, simulate: bool = True) -> RunConfig:
    """The :class:`RunConfig` of parsed flags (options a command lacks take their defaults)."""
    conditions, _flags = parse_fail_on(getattr(args, "fail_on", []) or [])
    base = RunConfig()  # the defaults live in one place: RunConfig's fields
    robot_length, robot_width = getattr(args, "robot", None) or (base.robot_length_m, base.robot_width_m)

    def get(name: str, default: Any = None) -> Any:
        value = getattr(args, name, None)
        return default if value is None else value

    return RunConfig(
        drawing=get("drawing"),
        units=get("units"),
        image_width_m=get("image_width"),
        obstacle_layers=get("obstacle_layers"),
        ignore_layers=get("ignore_layers"),
        layer_map=get("layer_map"),
        unassigned=get("unassigned", base.unassigned),
        accept_damaged=bool(get("accept_damaged", False)),
        start_xy=get("start"),
        dock=get("dock"),
        goal_xy=get("goal"),
        probe=get("probe"),
        approach_radius_m=get("approach_radius", base.approach_radius_m),
        cell_m=get("cell", base.cell_m),
        safety_m=get("safety", base.safety_m),
        robot_length_m=robot_length,
        robot_width_m=robot_width,
        moves=get("moves", base.moves),
        smoothing=get("smoothing", base.smoothing),
        rasterisation=get("rasterisation", base.rasterisation),
        algorithm=get("algorithm", base.algorithm),
        snap=bool(get("snap", False)),
        simulate=simulate and not get("no_sim", False),
        dt=get("dt", base.dt),
        max_time_s=get("max_time", base.max_time_s),
        fail_on=conditions,
        show_expanded=not get("no_expanded", False),
        blocks=tuple(get("block") or ()),
    )
