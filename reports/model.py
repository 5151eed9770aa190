"""Result objects the reports render: plain, frozen data in SI units (metres, seconds, radians, degrees only where named).

The pipeline (:mod:`firetwin.pipeline`) fills these from the planner and the twin; :mod:`reports` only formats them
and never recomputes a metric.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

#: a polyline or ring in metres: ((x, y), ...)
PointsM = tuple[tuple[float, float], ...]

#: the path methods of a run, in table order, with their display labels
METHOD_LABELS: dict[str, str] = {
    "astar4": "Conventional 4-way A*",
    "astar8": "Conventional 8-way A*",
    "astar8safe": "Improved 8-way A*",
    "smoothed": "Improved 8-way A* + inflection-first Floyd",
}


@dataclass(frozen=True, slots=True)
class CollisionReport:
    """One contact between the robot and an obstacle: sim time (s), position (m) and the obstacle's layer."""

    t_s: float
    x_m: float
    y_m: float
    layer: str


@dataclass(frozen=True, slots=True)
class SimReport:
    """The twin's run of one path.

    ``trajectory`` rows are ``(t_s, x_m, y_m, yaw_rad, v_mps, omega_radps)``.
    """

    reached: bool
    reason: str
    time_s: float
    distance_m: float
    min_clearance_m: float
    max_cross_track_m: float
    collisions: tuple[CollisionReport, ...]
    kinematic_estimate_s: float
    trajectory: tuple[tuple[float, float, float, float, float, float], ...]
    wall_time_s: float


@dataclass(frozen=True, slots=True)
class PathReport:
    """One row of the metrics table: a planning method's path and its figures."""

    method: str
    label: str
    waypoints_m: PointsM
    length_m: float
    inflection_points: int
    cumulative_turn_deg: float
    expanded_cells: int
    plan_time_s: float
    min_clearance_m: float
    los_checks: int = 0
    sim: SimReport | None = None


@dataclass(frozen=True, slots=True)
class LayerRow:
    """One imported layer: name, role, kind and entity counts per DXF type."""

    name: str
    role: str
    kind: str
    entity_counts: Mapping[str, int]


@dataclass(frozen=True, slots=True)
class InputInfo:
    """What was read: the file, its units and layers, and the importer's warnings."""

    file: str
    units: str
    bounds_m: tuple[float, float, float, float]
    obstacle_area_m2: float
    polygon_count: int
    layers: tuple[LayerRow, ...]
    warnings: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class MapData:
    """Geometry for the map, prepared in metres.

    ``obstacles`` and ``inflated`` (the obstacles grown by the clearance) are polygons as rings (first ring the
    exterior, then holes); ``expanded_cells`` are axis-aligned rectangles ``(x0, y0, width, height)`` covering
    the cells the search expanded.
    """

    bounds_m: tuple[float, float, float, float]
    obstacles: tuple[tuple[PointsM, ...], ...]
    inflated: tuple[tuple[PointsM, ...], ...]
    expanded_cells: tuple[tuple[float, float, float, float], ...]
    probes: Mapping[str, tuple[float, float]]
    docks: Mapping[str, tuple[float, float, float]]


@dataclass(frozen=True, slots=True)
class Verdict:
    """Whether the run passed validation, and why not."""

    passed: bool
    failures: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class RunResult:
    """Everything one ``firetwin run`` computed, ready to be rendered.

    ``clearance_profile`` is ``((s_m, clearance_m), ...)`` along the smoothed path (arc length, exact distance to
    the obstacle polygons). ``grid_time_s`` is the wall time of the grid build and inflation (s).
    ``comparisons[baseline][metric]`` is the relative change of the smoothed path against a
    baseline method in percent (``length_m``, ``inflection_points``, ``cumulative_turn_deg``, ``time_s``), ``None``
    where the baseline value is 0 or missing.
    """

    input: InputInfo
    params: Mapping[str, object]
    start_m: tuple[float, float]
    goal_m: tuple[float, float]
    start_label: str
    goal_label: str
    start_snap_m: float
    goal_snap_m: float
    paths: Mapping[str, PathReport]
    map: MapData
    clearance_profile: tuple[tuple[float, float], ...]
    comparisons: Mapping[str, Mapping[str, float | None]]
    verdict: Verdict
    versions: Mapping[str, str]
    timestamp: str
    notes: tuple[str, ...] = field(default_factory=tuple)
    grid_time_s: float = 0.0
