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
    """The path of the shipped reference warehouse drawing."""
    return Path(str(importlib.resources.files("warehouse_cad").joinpath(REFERENCE_DRAWING)))


@dataclass(frozen=True, slots=True)
class FailCondition:
    """One ``--fail-on`` threshold: ``metric`` compared with ``limit`` (SI units), e.g. time > 60 s."""

    metric: str
    op: str
    limit: float
    text: str


#: --fail-on metrics: name -> (description, unit kind); "length" kinds accept unit suffixes
FAIL_METRICS: dict[str, tuple[str, str]] = {
    "time": ("response time of the smoothed route in the twin (s)", "seconds"),
    "clearance": ("minimum clearance of the smoothed route (m; planned, and driven when simulated)", "length"),
    "length": ("length of the smoothed route (m)", "length"),
    "turns": ("inflection points of the smoothed route", "count"),
    "turn": ("cumulative turning angle of the smoothed route (deg)", "count"),
    "snap": ("distance from the dock/probe to the cell used (m)", "length"),
}
FAIL_FLAGS = ("collision", "not-reached")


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
        from firetwin.stages import body_for

        return float(body_for(self).grid_clearance_m)
