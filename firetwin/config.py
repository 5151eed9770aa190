"""The parameters of a run: :class:`RunConfig` (SI units) and the ``--fail-on`` conditions.

One typed, frozen configuration that every stage reads (:mod:`firetwin.stages`); the CLI builds it from flags
(:func:`firetwin.cli_options.config_from_args`) and the Python API from keywords.
"""
from __future__ import annotations

import importlib.resources
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from basis.errors import ConfigError
from basis.units import parse_length

#: relative path of the shipped reference warehouse inside the ``warehouse_cad`` package
REFERENCE_DRAWING = "warehouse.dxf"

#: the physics time step range the twin accepts (s): below it a run takes hours, above it the contacts are wrong
DT_RANGE_S = (1e-4, 0.05)


def reference_drawing() -> Path:
    """The path of the shipped reference warehouse drawing: ``warehouse_cad/warehouse.dxf`` in the current folder
    when it is the same file (a checkout, as the README's quick start runs it), else the installed package's copy.
    """
    shipped = Path(str(importlib.resources.files("warehouse_cad").joinpath(REFERENCE_DRAWING)))
    local = Path("warehouse_cad") / REFERENCE_DRAWING
    try:
        if local.is_file() and local.resolve() != shipped.resolve() and local.stat().st_size == shipped.stat().st_size \
                and local.read_bytes() == shipped.read_bytes():
            return local.resolve()
    except OSError:
        pass
    return shipped


@dataclass(frozen=True, slots=True)
class FailCondition:
    """One ``--fail-on`` threshold: ``metric`` compared with ``limit`` (SI units), e.g. time > 60 s."""

    metric: str
    op: str
    limit: float
    text: str


#: --fail-on metrics: name -> (description, unit kind); "length" kinds accept unit suffixes
FAIL_METRICS: dict[str, tuple[str, str]] = {
    "time": ("response time in the twin of the route the robot is dispatched on (s; the timed route, as alarm and "
             "coverage dispatch it)", "seconds"),
    "clearance": ("minimum clearance (m): the smoothed route's planned one, and the driven ones when simulated",
                  "length"),
    "length": ("length of the smoothed route (m)", "length"),
    "turns": ("inflection points of the smoothed route", "count"),
    "turn": ("cumulative turning angle of the smoothed route (deg)", "count"),
    "snap": ("distance from the dock/probe to the cell used (m)", "length"),
}
FAIL_FLAGS = ("collision", "not-reached")
#: ``resilience --fail-on`` conditions (:data:`firetwin.resilience.FAIL_CHOICES`; here, where the parser reads them
#: without loading the passage finder)
RESILIENCE_FAIL_CHOICES = ("single-point", "over-limit")


def parse_fail_on(items: Sequence[str]) -> tuple[tuple[FailCondition, ...], frozenset[str]]:
    """Parse ``--fail-on`` values: ``time>60``, ``clearance<40cm``, ``turns>4``, ``collision``, comma-separated too.

    ``collision`` and ``not-reached`` always fail a simulated run; they are accepted for explicitness.

    Raises
    ------
    ConfigError
        Naming the bad condition.

    Examples
    --------
    >>> parse_fail_on(["time>60,clearance<40cm"])[0][1].limit
    0.4
    """
    conditions: list[FailCondition] = []
    flags: set[str] = set()
    for item in items:
        for text in (part.strip() for part in item.split(",")):
            if not text:
                continue
            if text in FAIL_FLAGS:
                flags.add(text)
                continue
            match = re.fullmatch(r"([a-z-]+)\s*([<>])\s*(.+)", text)
            if not match or match.group(1) not in FAIL_METRICS:
                known = ", ".join([f"{m}>N" for m in FAIL_METRICS] + list(FAIL_FLAGS))
                raise ConfigError(f"--fail-on: {text!r} is not a condition (use e.g. time>60, clearance<40cm; known: {known})")
            metric, op, raw = match.groups()
            kind = FAIL_METRICS[metric][1]
            if kind == "length":
                limit = parse_length(raw, name=f"--fail-on {metric}")
            else:
                try:
                    limit = float(raw.removesuffix("s").removesuffix("deg"))
                except ValueError:
                    raise ConfigError(f"--fail-on: {text!r}: {raw!r} is not a number") from None
                if not math.isfinite(limit) or limit < 0:
                    raise ConfigError(f"--fail-on: {text!r}: the limit must be a non-negative number")
            conditions.append(FailCondition(metric, op, limit, text))
    return tuple(conditions), frozenset(flags)


@dataclass(frozen=True, slots=True)
class InputConfig:
    """The drawing (or image), its units, the layer decisions and the what-if blockages (metres)."""

    drawing: Path | None
    units: str | None
    image_width_m: float | None
    obstacle_layers: tuple[str, ...] | None
    ignore_layers: tuple[str, ...] | None
    layer_map: Path | None
    unassigned: str
    accept_damaged: bool
    blocks: tuple[tuple[float, float, float, float], ...]


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """The footprint (length along the heading, width; metres) and the safety distance of the body (metres)."""

    length_m: float
    width_m: float
    safety_m: float


@dataclass(frozen=True, slots=True)
class PlanningConfig:
    """Cell size (m), move set, smoothing, rasterisation, search engine, snapping, approach radius (m), memory budget."""

    cell_m: float
    moves: str
    smoothing: str
    rasterisation: str
    algorithm: str
    snap: bool
    approach_radius_m: float
    memory_budget_bytes: int | None


@dataclass(frozen=True, slots=True)
class TwinConfig:
    """Whether the twin drives, its physics step (s) and its time limit (s)."""

    simulate: bool
    dt: float
    max_time_s: float


@dataclass(frozen=True, slots=True)
class GateConfig:
    """The ``--fail-on`` conditions every verdict adds."""

    fail_on: tuple[FailCondition, ...]


@dataclass(frozen=True, slots=True)
class RunConfig:
    """Parameters of one run, SI units (lengths in metres, angles in radians, times in seconds).

    ``start_xy``/``dock`` and ``goal_xy``/``probe`` are alternatives; with neither, the first dock (by name) and
    the probe farthest from the start are used.

    The integrity options are the user's explicit decisions about a drawing that lost geometry: ``unassigned``
    (``"error"``, ``"ignore"`` or ``"obstacle"``) for layers with geometry and no role, ``accept_damaged`` for
    dropped or unreadable entities and damaged files, ``layer_map`` for a ``firetwin-layers.toml`` file.
    """

    drawing: Path | None = None
    units: str | None = None
    image_width_m: float | None = None
    obstacle_layers: tuple[str, ...] | None = None
    ignore_layers: tuple[str, ...] | None = None
    layer_map: Path | None = None
    unassigned: str = "error"
    accept_damaged: bool = False
    start_xy: tuple[float, float] | None = None
    dock: str | None = None
    goal_xy: tuple[float, float] | None = None
    probe: str | None = None
    approach_radius_m: float = 3.0
    cell_m: float = 0.10
    safety_m: float = 0.15
    robot_length_m: float = 0.70
    robot_width_m: float = 0.60
    moves: str = "8-safe"
    smoothing: str = "inflection-floyd"
    rasterisation: str = "conservative"
    algorithm: str = "astar"
    snap: bool = False
    simulate: bool = True
    dt: float = 1.0 / 240.0
    max_time_s: float = 600.0
    fail_on: tuple[FailCondition, ...] = ()
    show_expanded: bool = True
    memory_budget_bytes: int | None = None
    #: what-if blockages ``(minx, miny, maxx, maxy)`` in metres, added as obstacles (``--block``)
    blocks: tuple[tuple[float, float, float, float], ...] = ()
    #: the robot's heading at ``start_xy`` (radians from +x; ``alarm --from X,Y,HEADING``): its first rotation is
    #: part of the route, as from a dock. None: facing the first segment
    start_heading_rad: float | None = None
    #: ``start_xy`` is where the robot stands (``alarm --from``): as from a dock, the route starts there and its
    #: search from the nearest free cell, instead of refusing a point in the inflated zone (``snap`` still moves it)
    start_is_pose: bool = False

    def __post_init__(self) -> None:
        check_config(self)

    # the parameter groups, as frozen values (each stage reads its group; the fields stay flat for the CLI)
    @property
    def input(self) -> InputConfig:
        """What is read and the user's decisions about it."""
        return InputConfig(self.drawing, self.units, self.image_width_m, self.obstacle_layers, self.ignore_layers,
                           self.layer_map, self.unassigned, self.accept_damaged, self.blocks)

    @property
    def robot(self) -> RobotConfig:
        """The robot's footprint and the safety distance its body keeps."""
        return RobotConfig(self.robot_length_m, self.robot_width_m, self.safety_m)

    @property
    def planning(self) -> PlanningConfig:
        """Grid, search, smoothing and the approach rule."""
        return PlanningConfig(self.cell_m, self.moves, self.smoothing, self.rasterisation, self.algorithm, self.snap,
                              self.approach_radius_m, self.memory_budget_bytes)

    @property
    def twin(self) -> TwinConfig:
        """Whether and how the physics twin drives."""
        return TwinConfig(self.simulate, self.dt, self.max_time_s)

    @property
    def gate(self) -> GateConfig:
        """The ``--fail-on`` conditions."""
        return GateConfig(self.fail_on)

    @property
    def drawing_path(self) -> Path:
        """The drawing to read: the given one, or the shipped reference warehouse (absolute)."""
        return (Path(self.drawing) if self.drawing is not None else reference_drawing()).resolve()

    @property
    def half_width_clearance_m(self) -> float:
        """Robot half-width plus the safety distance (m): the clearance of a body that never turns."""
        return self.robot_width_m / 2.0 + self.safety_m

    @property
    def clearance_m(self) -> float:
        """The planning clearance (m): the grid's obstacles are inflated by it.

        It comes from the robot's body and the safety distance (:func:`firetwin.stages.body_for`), so that the
        footprint keeps ``safety_m`` from every obstacle at every instant of the driven run.
        """
        from planner.body import body_clearance

        body = body_clearance(self.robot_length_m, self.robot_width_m, self.safety_m, cell_m=self.cell_m)
        return float(body.grid_clearance_m)


#: the ranges a run's numbers must lie in (field -> (low, high), SI units): physically sensible, and small enough
#: that no kernel overflows (a float32 distance field, a cell count, a step budget)
RANGES: dict[str, tuple[float, float]] = {
    "cell_m": (1e-3, 5.0),
    "safety_m": (0.0, 10.0),
    "robot_length_m": (0.05, 20.0),
    "robot_width_m": (0.05, 20.0),
    "approach_radius_m": (1e-3, 1000.0),
    "max_time_s": (1e-3, 86400.0),
    "image_width_m": (1e-3, 1e5),
}
#: the choices of the option fields (field -> accepted values)
CHOICES: dict[str, tuple[str, ...]] = {
    "moves": ("4", "8", "8-safe"),
    "smoothing": ("none", "inflection-floyd", "all-nodes"),
    "rasterisation": ("conservative", "centre"),
    "algorithm": ("astar", "jps"),
    "unassigned": ("error", "ignore", "obstacle"),
}


def check_config(config: RunConfig) -> None:
    """Refuse a config with a value out of range or not among the choices, naming the field (and its flag).

    >>> RunConfig(cell_m=-1)
    Traceback (most recent call last):
    ...
    basis.errors.ConfigError: RunConfig.cell_m (--cell): -1 is out of range: it must be within 0.001..5 (metres)
    """
    for name, (low, high) in RANGES.items():
        value = getattr(config, name)
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or not low <= value <= high:
            raise ConfigError(f"RunConfig.{name} ({FIELD_FLAGS.get(name, name)}): {value!r} is out of range: it must "
                              f"be within {low:g}..{high:g} ({'seconds' if name.endswith('_s') else 'metres'})")
    for name, choices in CHOICES.items():
        if getattr(config, name) not in choices:
            raise ConfigError(f"RunConfig.{name} ({FIELD_FLAGS.get(name, name)}): {getattr(config, name)!r} is not "
                              f"one of {', '.join(choices)}")
    low, high = DT_RANGE_S
    if not (isinstance(config.dt, (int, float)) and math.isfinite(config.dt) and low <= config.dt <= high):
        raise ConfigError(f"RunConfig.dt (--dt): {config.dt!r} must be within {low:g}..{high:g} s")
    if config.algorithm == "jps" and config.moves != "8-safe":
        raise ConfigError("RunConfig.algorithm (--algorithm): jps needs moves 8-safe (the improved 8-way search)")
    for name in ("start_xy", "goal_xy"):
        point = getattr(config, name)
        if point is not None and (len(point) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                                             for v in point)):
            raise ConfigError(f"RunConfig.{name} ({FIELD_FLAGS[name]}): {point!r} must be finite x, y metres")
    if config.start_xy is not None and config.dock is not None:
        raise ConfigError("RunConfig: give start_xy (--start) or dock (--dock), not both")
    heading = config.start_heading_rad
    if heading is not None and (isinstance(heading, bool) or not isinstance(heading, (int, float))
                                or not math.isfinite(heading)):
        raise ConfigError(f"RunConfig.start_heading_rad (--from X,Y,HEADING): {heading!r} must be a finite angle")
    if (heading is not None or config.start_is_pose) and config.start_xy is None:
        raise ConfigError("RunConfig.start_heading_rad, start_is_pose: a start pose needs start_xy (a dock has its "
                          "own)")
    if config.goal_xy is not None and config.probe is not None:
        raise ConfigError("RunConfig: give goal_xy (--goal) or probe (--probe), not both")


#: the command-line flag of each RunConfig field, for messages
FIELD_FLAGS: dict[str, str] = {
    "cell_m": "--cell", "safety_m": "--safety", "robot_length_m": "--robot", "robot_width_m": "--robot",
    "approach_radius_m": "--approach-radius", "max_time_s": "--max-time", "image_width_m": "--image-width",
    "moves": "--moves", "smoothing": "--smoothing", "rasterisation": "--rasterisation", "algorithm": "--algorithm",
    "unassigned": "--unassigned", "dt": "--dt", "start_xy": "--start", "goal_xy": "--goal",
}
