"""Result objects the reports render: plain, frozen data in SI units (metres, seconds, radians, degrees only where named).

The pipeline (:mod:`firetwin.pipeline`) fills these from the planner and the twin; :mod:`reports` only formats them
and never recomputes a metric.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from planner.methods import ROUTE_METHODS

#: a polyline or ring in metres: ((x, y), ...)
PointsM = tuple[tuple[float, float], ...]
#: an axis-aligned rectangle in metres: (x0, y0, width, height)
RectM = tuple[float, float, float, float]

#: key -> display label of every route method, in table order (derived from :data:`planner.methods.METHODS`;
#: kept for callers that only need the label)
METHOD_LABELS: Mapping[str, str] = {method.key: method.label for method in ROUTE_METHODS}


@dataclass(frozen=True, slots=True)
class CollisionReport:
    """One contact between the robot and an obstacle: sim time (s), position (m) and the obstacle's layer."""

    t_s: float
    x_m: float
    y_m: float
    layer: str


@dataclass(frozen=True, slots=True)
class ClearancePoint:
    """The instant of a driven run where the robot's body came closest to an obstacle.

    Attributes
    ----------
    t_s : float
        Simulation time (s).
    x_m, y_m : float
        Position of the robot's centre at that instant (m).
    layer : str
        The layer of the nearest obstacle.
    clearance_m : float
        Distance from the robot's footprint to that obstacle (m).
    """

    t_s: float
    x_m: float
    y_m: float
    layer: str
    clearance_m: float


@dataclass(frozen=True, slots=True)
class SimReport:
    """The twin's run of one path.

    ``trajectory`` rows are ``(t_s, x_m, y_m, yaw_rad, v_mps, omega_radps)`` at the twin's sampling (the report's
    charts use them as given; ``result.json`` keeps ``[t, x, y, yaw]`` rows at most 0.1 s apart, see
    :func:`reports.result_json.sample_trajectory`). ``min_clearance_at`` is the closest approach of the body,
    ``clearance_trace`` is ``((t_s, clearance_m), ...)``: the body (footprint) clearance the twin measured over time.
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
    min_clearance_at: ClearancePoint | None = None
    clearance_trace: tuple[tuple[float, float], ...] = ()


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
    #: the polyline the twin drives as given (metres), the route's kinematic estimate (s) and its two rotations in
    #: place (degrees, signed): from the start heading, and at the goal to face the probe
    driven_m: PointsM = ()
    estimate_s: float | None = None
    initial_rotation_deg: float = 0.0
    final_turn_deg: float = 0.0


@dataclass(frozen=True, slots=True)
class LayerRow:
    """One imported layer: name, role, kind and entity counts per DXF type."""

    name: str
    role: str
    kind: str
    entity_counts: Mapping[str, int]


@dataclass(frozen=True, slots=True)
class InputInfo:
    """What was read: the file, its units and layers, the importer's warnings and the repairs the user accepted.

    ``repairs`` are one-line descriptions of damage that the user accepted (``--accept-damaged``); a non-empty
    tuple puts an "input repaired: ..." banner beside the verdict.
    """

    file: str
    units: str
    bounds_m: tuple[float, float, float, float]
    obstacle_area_m2: float
    polygon_count: int
    layers: tuple[LayerRow, ...]
    warnings: tuple[str, ...]
    repairs: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class MapData:
    """Geometry for the map, prepared in metres.

    ``obstacles`` and ``inflated`` (the obstacles grown by the clearance) are polygons as rings (first ring the
    exterior, then holes); ``expanded_cells`` are axis-aligned rectangles ``(x0, y0, width, height)`` covering
    the cells the search expanded; ``reachable`` are rectangles of the same form covering the free cells
    reachable from the start (drawn shaded on a failed run's map).
    """

    bounds_m: tuple[float, float, float, float]
    obstacles: tuple[tuple[PointsM, ...], ...]
    inflated: tuple[tuple[PointsM, ...], ...]
    expanded_cells: tuple[RectM, ...]
    probes: Mapping[str, tuple[float, float]]
    docks: Mapping[str, tuple[float, float, float]]
    reachable: tuple[RectM, ...] = ()


@dataclass(frozen=True, slots=True)
class PinchReport:
    """Where a run without a path is blocked: the place that limits the largest connecting clearance.

    Attributes
    ----------
    x_m, y_m : float
        The pinch point (m).
    clearance_m : float
        The clearance available there (m): the largest clearance that still connects start and goal.
    layers : tuple[str, ...]
        The obstacle layers on each side of the passage.
    fix : str
        One sentence of what would fix it (a smaller robot or safety distance, or widening the passage by X cm).
    """

    x_m: float
    y_m: float
    clearance_m: float
    layers: tuple[str, ...]
    fix: str


@dataclass(frozen=True, slots=True)
class ResponseBound:
    """The physical lower bound of one response (issue 19), computed by the pipeline.

    Attributes
    ----------
    length_m : float
        The exact any-angle shortest path of the robot's centre at ``clearance_m`` from the start to the approach
        point (visibility graph on the drawing's polygons), metres.
    time_s : float
        The least time over that length from rest to rest at ``v_max`` / ``a_max`` (trapezoid), seconds: no
        body-safe route is faster.
    clearance_m : float
        The centre's clearance: half the robot's width plus the safety distance, metres.
    v_max, a_max : float
        The limits the time is computed at, m/s and m/s^2.
    """

    length_m: float
    time_s: float
    clearance_m: float
    v_max: float
    a_max: float

    def ratio(self, time_s: float | None) -> float | None:
        """``time_s`` over the bound's time (``None`` without a time or a zero bound)."""
        if time_s is None or self.time_s <= 0:
            return None
        return time_s / self.time_s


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
    safety_m: float | None = None
    pinch: PinchReport | None = None
    error: str = ""
    twin_image_png: bytes | None = None
    #: the start heading (rad, None = facing the first segment), the probe served and its floor position (m)
    start_heading_rad: float | None = None
    probe: str | None = None
    probe_m: tuple[float, float] | None = None
    #: ``run --obstacle-at``: every re-plan of the run with the obstacles appearing (plain JSON data, as
    #: ``replanning.json``) and its map (original route, sensed obstacle, new routes; SVG), or None / ""
    replanning: Mapping[str, object] | None = None
    replanning_svg: str = ""
    response_bound: ResponseBound | None = None

    @property
    def safety_distance_m(self) -> float | None:
        """The safety distance (m): ``safety_m``, else ``params["safety_m"]``, else ``None``."""
        if self.safety_m is not None:
            return float(self.safety_m)
        value = self.params.get("safety_m")
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None
