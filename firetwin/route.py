"""One route, one set of numbers: the :class:`Route` value and the ONE function that makes it (:func:`make_route`).

``run``, ``plan``, ``alarm``, ``coverage``, ``sweep`` and the Python API all take the robot's route from here, and
the twin drives :attr:`Route.driven_xy` as given (it derives no polyline of its own), so that every command gives the
same length, inflection points, turning angle, estimate and (where driven) twin time for the same route.

A route runs from a start pose (a dock with its heading, or a given point) to a goal: a given point, or a probe's
*approach point* (:mod:`planner.approach`: the reachable free cell within the approach radius with the shortest
estimated response time where the body can turn to face the probe keeping the safety distance). The body plan
(:func:`planner.body.body_plan`) may move the goal to where the body can turn into it; the move must stay within
the approach radius and the final turn must keep the safety distance, or the next candidate is tried; a probe with
no such candidate is unreachable, with the reason (:class:`planner.approach.ProbeUnreachableError`).

Examples
--------
>>> from firetwin.config import RunConfig
>>> from firetwin.stages import grid_stage, load_stage
>>> config = RunConfig(simulate=False)
>>> layout = load_stage(config); grid = grid_stage(layout, config).grid
>>> sources = sources_for(layout, dock="DOCK-A")
>>> route = make_route(layout, grid, config, sources=sources, probe="P-017")
>>> route.goal.distance_m <= config.approach_radius_m, route.length_m > 0
(True, True)
"""
from __future__ import annotations

import difflib
import functools
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

import planner
from basis.errors import ConfigError
from firetwin.config import RunConfig
from firetwin.robot import approach_model
from firetwin.stages import (
    Endpoints,
    body_for,
    drive_stage,
    follower_for,
    largest_safety_m,
    obstacle_layer_near,
    prepare_body,
)
from planner.approach import ProbeUnreachableError, arrival_heading, choose_approach, wrap_angle
from planner.body import BodyGrids, body_plan, driven_route
from planner.costfield import CostField, cost_field
from planner.methods import DISPATCH_METHOD, MAIN_METHOD

if TYPE_CHECKING:
    from cad_import import Layout
    from planner.timed import TimedRoute
    from reports.model import SimReport
    from twin.controller import FollowerParams

__all__ = ["Built", "Goal", "Route", "Sources", "StartPose", "approach_model", "build_route", "drive_as_given",
           "dispatch_clearance", "dispatch_yaw_rate_swing", "drive_dispatch", "drive_route", "drive_timed_route", "face_the_probe", "find_probe", "given_route", "make_route", "method_route", "missed_waypoints",
           "paper_clearance", "paper_corner_rad", "paper_pieces", "source_field", "sources_for", "timed_of", "bound_of", "bound_affordable"]

#: approach candidates re-planned at most when the route into the best one cannot turn to face the probe
MAX_APPROACH_TRIES = 8
#: a rotation in place this small (rad) is not made (the follower's heading tolerance is larger)
NO_TURN_RAD = 1e-9
#: angular step of a final rotation's footprint samples, radians (the corner travel between samples is subtracted)
TURN_SAMPLE_RAD = math.radians(1.0)
#: obstacle vertices above which the response's lower bound is not computed: its exact visibility graph grows with
#: their square (measured: 0.6 s for the reference warehouse's 660, 13 s for its 2 x 2 tiling's 2624)
BOUND_MAX_VERTICES = 1500


# ----------------------------------------------------------------------------------------------- where from
@dataclass(frozen=True, slots=True)
class Sources:
    """Where routes start: one or more docks, or one given pose.

    Attributes
    ----------
    names : tuple[str | None, ...]
        Dock names (None for a given pose).
    xy : tuple[tuple[float, float], ...]
        Positions, metres.
    headings_rad : tuple[float | None, ...]
        Headings, radians (None: the robot already faces its first segment).
    """

    names: tuple[str | None, ...]
    xy: tuple[tuple[float, float], ...]
    headings_rad: tuple[float | None, ...]


def _dock_name(layout: Layout, name: str) -> str:
    """The drawing's dock called ``name`` (case-insensitive), or a ConfigError listing the docks."""
    if name in layout.docks:
        return name
    folded = {d.casefold(): d for d in layout.docks}
    if name.casefold() in folded:
        return folded[name.casefold()]
    raise ConfigError(f"--dock: no dock named {name!r} (the drawing has: {', '.join(sorted(layout.docks))})")


def sources_for(
    layout: Layout,
    *,
    dock: str | Sequence[str] | None = None,
    from_pose: tuple[float, float, float | None] | tuple[float, float] | None = None,
) -> Sources:
    """The start(s) of the routes: ``from_pose`` (x, y[, heading_rad]), the named dock(s), or every dock.

    Raises
    ------
    ConfigError
        The drawing has no dock (and no pose is given), or an unknown dock name (lists the docks).
    """
    if from_pose is not None:
        x, y = float(from_pose[0]), float(from_pose[1])
        heading = float(from_pose[2]) if len(from_pose) > 2 and from_pose[2] is not None else None
        if not all(math.isfinite(v) for v in (x, y)) or (heading is not None and not math.isfinite(heading)):
            raise ConfigError(f"--from: {from_pose!r} must be finite x, y metres (and a heading)")
        return Sources((None,), ((x, y),), (heading,))
    if not layout.docks:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no dock: pass --from X,Y[,HEADING]")
    if dock is None or dock == "all":
        names = sorted(layout.docks)
    else:
        names = sorted({_dock_name(layout, n) for n in ([dock] if isinstance(dock, str) else list(dock))})
    poses = [layout.docks[n] for n in names]
    return Sources(tuple(names), tuple((float(p[0]), float(p[1])) for p in poses),
                   tuple(float(p[2]) for p in poses))


def find_probe(layout: Layout, address: str) -> tuple[str, tuple[float, float]]:
    """The probe with ``address`` (case-insensitive): its address as drawn and its floor position.

    Raises
    ------
    ConfigError
        No probe has that address (names the closest known addresses).
    """
    if address not in layout.probes:
        folded = {a.casefold(): a for a in layout.probes}
        address = folded.get(address.casefold(), address)
    if address in layout.probes:
        x, y = layout.probes[address]
        return address, (float(x), float(y))
    if not layout.probes:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no probes")
    by_fold = {a.casefold(): a for a in sorted(layout.probes)}
    close = [by_fold[c] for c in difflib.get_close_matches(address.casefold(), sorted(by_fold), n=5, cutoff=0.3)]
    hint = ", ".join(close) if close else ", ".join(sorted(layout.probes)[:5])
    raise ConfigError(f"no probe with address {address!r} (closest known: {hint}; the drawing has {len(layout.probes)})")


def endpoint_sources(ends: Endpoints) -> Sources:
    """The one start of ``run``'s endpoints (:func:`firetwin.stages.endpoints_stage`) as Sources: the dock pose, or
    the start point."""
    xy = ends.dock_xy if ends.dock_xy is not None else ends.start_xy
    return Sources((ends.dock,), (xy,), (ends.heading_rad,))


def source_field(grid: planner.OccupancyGrid, sources: Sources, config: RunConfig) -> CostField:
    """The cost field of the sources on the grid (one multi-source Dijkstra with the config's move set)."""
    minx, miny, maxx, maxy = grid.extent_xy
    for name, (x, y) in zip(sources.names, sources.xy):
        if not (minx <= x <= maxx and miny <= y <= maxy):
            what = f"dock {name}" if name else "--from"
            raise ConfigError(f"{what}: ({x:g}, {y:g}) m lies outside the drawing (x {minx:.2f}..{maxx:.2f}, "
                              f"y {miny:.2f}..{maxy:.2f} m): check the position")
    try:
        return cost_field(grid, list(sources.xy), moves=config.moves)
    except planner.PlanningError as error:
        where = ", ".join(f"dock {n}" if n else f"--from ({x:g}, {y:g}) m" for n, (x, y) in zip(sources.names,
                                                                                              sources.xy))
        text = re.sub(r"sources_xy\[\d+\]=\S+ ", "", str(error)).replace("sources_xy", "start")
        raise ConfigError(f"{where}: {text}") from None


def start_fields(grid: planner.OccupancyGrid, sources: Sources, config: RunConfig,
                 prepared: BodyGrids) -> tuple[CostField, BodyGrids]:
    """The sources' cost field and ``prepared`` with the body's route fields of the same starts
    (:func:`planner.body.with_sources`): every later route from one of them is read back from these fields, the same
    route a search of its own gives. For callers that plan many routes from the same starts."""
    from planner.body import with_sources

    field = source_field(grid, sources, config)
    return field, with_sources(prepared, sources.xy, moves=config.moves, travel=field)


# ----------------------------------------------------------------------------------------------- the value
@dataclass(frozen=True, slots=True)
class StartPose:
    """Where the robot stands when the alarm comes: position (m), heading (rad, None = facing its first segment),
    the dock's name (None for a given point) and a label for messages (``"dock DOCK-A"``)."""

    xy: tuple[float, float]
    heading_rad: float | None
    dock: str | None
    label: str


@dataclass(frozen=True, slots=True)
class Goal:
    """Where the route ends.

    ``xy`` is the point the robot drives to; for a probe, its approach point (``probe_xy`` the probe's floor
    position, ``distance_m`` between them, within the approach radius). ``moved_m`` is how far the body plan moved
    the goal from the approach cell first chosen (0 when not) and ``why`` says why; ``facing_rad`` is the heading
    the robot turns to at the end (None for a plain goal point).
    """

    label: str
    xy: tuple[float, float]
    probe: str | None = None
    probe_xy: tuple[float, float] | None = None
    distance_m: float = math.nan
    moved_m: float = 0.0
    why: str = ""
    facing_rad: float | None = None


@dataclass(frozen=True, slots=True)
class Route:
    """One route: what the robot drives, how it turns, and its figures (SI units; the one source of the numbers).

    Attributes
    ----------
    start, goal : StartPose, Goal
    planned_xy : tuple of (x, y)
        The planned polyline from the start position (the paper's smoothed route joined to the dock pose), metres:
        length, inflection points and the path's turning angle are measured on it.
    driven_xy : tuple of (x, y)
        The polyline the twin's follower drives as given (staircases straightened, turns without room moved).
    initial_rotation_rad : float
        The rotation in place from the start heading onto the first segment (0 without a start heading).
    final_turn_rad : float
        The rotation in place at the goal to face the probe (0 for a plain goal).
    length_m : float
    inflection_points : int
    turning_deg : float
        Cumulative turning angle, degrees: the path's turns plus both rotations in place.
    estimate_s : float
        Kinematic response-time estimate: the driven polyline at the robot's limits plus both rotations.
    final_turn_clearance_m : float
        Lower bound of the footprint's distance to the obstacles during the final rotation (inf without one).
    planned_clearance_m : float
        Distance of the planned polyline (the robot's centre) to the obstacles, metres.
    start_clearance_m : float
        Lower bound of the footprint's distance to the obstacles from the start pose to the end of the first
        segment (:func:`start_clearance`; inf when not measured), metres.
    timed : planner.timed.TimedRoute or None
        The same planned polyline driven for time (issue 19, :func:`timed_of`: arcs whose swept footprint keeps the
        safety distance plus the tracking margin, rotations in place only where no arc fits, the time-optimal speed
        profile, the final rotation to face the probe): the route ``alarm`` and ``coverage`` dispatch and ``run``
        drives as its ``timed`` row. None where no timed route keeps the clearances (the paper's route is then
        dispatched) and for the other methods' routes.
    """

    start: StartPose
    goal: Goal
    planned_xy: tuple[tuple[float, float], ...]
    driven_xy: tuple[tuple[float, float], ...]
    initial_rotation_rad: float
    final_turn_rad: float
    length_m: float
    inflection_points: int
    turning_deg: float
    estimate_s: float
    final_turn_clearance_m: float
    planned_clearance_m: float
    timed: TimedRoute | None = None
    start_clearance_m: float = math.inf

    @property
    def moving(self) -> bool:
        """Whether the robot drives at all (a start inside the approach area only turns)."""
        return len(self.driven_xy) >= 2 and self.length_m > 1e-3

    @property
    def dispatch_method(self) -> str:
        """The method the robot is dispatched on: ``"timed"`` when the route has its timed route, else
        ``"smoothed"`` (the paper's route as driven by the paper's follower)."""
        return DISPATCH_METHOD.key if self.timed is not None else MAIN_METHOD.key

    @property
    def dispatch_estimate_s(self) -> float:
        """The kinematic estimate of the dispatched route (the timed route's where there is one), seconds."""
        return float(self.timed.estimate_s) if self.timed is not None else float(self.estimate_s)


# ----------------------------------------------------------------------------------------------- helpers
def drive_as_given(follower: FollowerParams) -> FollowerParams:
    """The follower that drives a polyline as given (it was already made the driven polyline)."""
    from dataclasses import replace

    return replace(follower, straighten_tolerance_m=0.0, turn_room_m=0.0)


def join_start(
    start_xy: tuple[float, float], path_xy: np.ndarray, obstacles: Any, clearance_m: float, *, index: Any = None
) -> np.ndarray:
    """The planned path joined to the start position.

    The path starts at the centre of the free cell nearest the start. When the straight segment from the start
    position to the path's second waypoint keeps ``clearance_m`` from every obstacle (exact, shapely; or with
    ``index``, a non-empty :class:`planner.body.ObstacleIndex` of them, its exact distance of the edges near the
    segment, the same value), the start position replaces the first waypoint; otherwise the robot first drives
    from the start to the first cell centre.
    """
    if math.dist(start_xy, (float(path_xy[0, 0]), float(path_xy[0, 1]))) < 1e-6:
        return path_xy
    first = np.asarray(start_xy, dtype=float)[None, :]
    if len(path_xy) >= 2 and (float(index.segment_distances(first[0], path_xy[1])[0]) if index is not None else
                              shapely.LineString([first[0], path_xy[1]]).distance(obstacles)) >= clearance_m - 1e-9:
        return np.vstack([first, path_xy[1:]])
    return np.vstack([first, path_xy])


def _rounded(points: Any) -> np.ndarray:
    """A polyline rounded to 0.1 mm with repeated points dropped (what ``result.json`` keeps)."""
    xy = np.round(np.asarray(points, dtype=np.float64).reshape(-1, 2), 4)
    if len(xy) < 2:
        return xy
    keep = np.concatenate([[True], np.any(np.diff(xy, axis=0) != 0, axis=1)])
    return np.asarray(xy[keep], dtype=np.float64)


def _first_heading(xy: np.ndarray, default: float) -> float:
    steps = np.diff(xy, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    moving = np.flatnonzero(lengths > 1e-9)
    if not len(moving):
        return default
    k = int(moving[0])
    return math.atan2(float(steps[k, 1]), float(steps[k, 0]))


def rotation_clearance(
    obstacles: Any, robot: Any, xy: tuple[float, float], yaw_rad: float, turn_rad: float
) -> float:
    """Lower bound of the footprint's distance to ``obstacles`` while rotating in place at ``xy`` from ``yaw_rad`` by
    ``turn_rad``: exact distances at samples every :data:`TURN_SAMPLE_RAD` minus the largest distance a corner
    moves between samples (the same measure the twin's final rotation uses), metres; inf without a turn."""
    from planner.body import ObstacleIndex
    from planner.body_turns import footprint_rings

    if abs(turn_rad) <= NO_TURN_RAD:
        return math.inf
    count = max(2, int(math.ceil(abs(turn_rad) / TURN_SAMPLE_RAD)) + 1)
    yaws = yaw_rad + np.linspace(0.0, turn_rad, count)
    # the corners of twin.sim.footprint_polygons (the same arithmetic), measured against the edges near them only
    rings = footprint_rings(np.column_stack([np.full(count, xy[0]), np.full(count, xy[1])]), yaws,
                            float(robot.length_m), float(robot.width_m))
    step = abs(turn_rad) / (count - 1)
    index = ObstacleIndex.of(obstacles)
    if index.empty:
        closest = float(np.min(shapely.distance(shapely.polygons(rings), obstacles)))
    else:
        closest = float(np.min(index.polyline_distances(rings, closed=True)))
    return closest - float(robot.half_diagonal_m) * step / 2


def start_clearance(obstacles: Any, robot: Any, start_xy: tuple[float, float], heading_rad: float | None,
                    driven: np.ndarray, first_rad: float) -> float:
    """Lower bound of the footprint's distance to ``obstacles`` from the start until the end of the driven polyline's first segment, metres: standing at the start pose (any
    heading when it has none and the route does not move), the rotation in place to face the first segment
    (``first_rad``), and that segment driven at its heading (the footprint swept by a translation: the convex hull
    of the footprints at its ends). The body plan keeps the body clear from the start's free cell on; this is the
    way from the start pose itself, which a dock or a ``--from`` pose inside the inflated obstacles does not
    keep (a route of no length, or a first segment through a wall, was never measured with the body)."""
    from planner.body import ObstacleIndex
    from planner.body_turns import footprint_rings

    index = ObstacleIndex.of(obstacles)
    length, width = float(robot.length_m), float(robot.width_m)

    def footprint(xy: Any, yaw: float) -> np.ndarray:
        rings: np.ndarray = footprint_rings(np.asarray(xy, dtype=np.float64).reshape(1, 2), np.array([yaw]), length,
                                            width)
        return np.asarray(rings[0], dtype=np.float64)

    if index.empty:
        return math.inf
    pts = np.asarray(driven, dtype=np.float64).reshape(-1, 2)
    steps = np.hypot(*np.diff(pts, axis=0).T) if len(pts) > 1 else np.zeros(0)
    moving = np.flatnonzero(steps > 1e-9)
    if not len(moving):
        if heading_rad is None:  # it may stand any way: the circle its corners sweep
            return float(index.polyline_distances(np.asarray(start_xy, dtype=np.float64).reshape(1, 1, 2))[0]) - \
                float(robot.half_diagonal_m)
        return float(index.polyline_distances(footprint(start_xy, heading_rad)[None], closed=True)[0])
    k = int(moving[0])
    turn = 0.0 if heading_rad is None else float(wrap_angle(first_rad - heading_rad))
    closest = math.inf
    if abs(turn) > NO_TURN_RAD:  # the rotation's samples hold the standing pose
        closest = rotation_clearance(obstacles, robot, start_xy, float(heading_rad or 0.0), turn)
    elif math.dist(start_xy, (float(pts[k, 0]), float(pts[k, 1]))) > 1e-9:  # else the sweep's hull holds it
        closest = float(index.polyline_distances(footprint(start_xy, first_rad)[None], closed=True)[0])
    corners = np.vstack([footprint(pts[k], first_rad)[:4], footprint(pts[k + 1], first_rad)[:4]])
    hull = np.asarray(shapely.convex_hull(shapely.multipoints(corners)).exterior.coords, dtype=np.float64)
    return min(closest, float(index.polyline_distances(hull[None], closed=True)[0]))


def facing_turn(end_xy: tuple[float, float], arrival_rad: float, probe_xy: tuple[float, float] | None,
                cell_m: float) -> tuple[float, float | None]:
    """``(turn rad, facing rad)``: the rotation in place at ``end_xy`` to face the probe (0 when there is no probe
    or the robot stands under it, within half a cell)."""
    if probe_xy is None or math.dist(end_xy, probe_xy) < 0.5 * cell_m:
        return 0.0, None if probe_xy is None else arrival_rad
    facing = math.atan2(probe_xy[1] - end_xy[1], probe_xy[0] - end_xy[0])
    return float(wrap_angle(facing - arrival_rad)), facing


# ----------------------------------------------------------------------------------------------- the one function
@dataclass(frozen=True, slots=True)
class Built:
    """A route and the plan it came from (search statistics for ``run``'s table)."""

    route: Route
    plan: planner.PlanResult


def make_route(
    layout: Layout,
    grid: planner.OccupancyGrid,
    config: RunConfig,
    *,
    sources: Sources,
    probe: str | None = None,
    goal_xy: tuple[float, float] | None = None,
    field: CostField | None = None,
    prepared: BodyGrids | None = None,
    timed: bool = True,
) -> Route:
    """The route from ``sources`` (the serving one) to a probe's approach point or to ``goal_xy``: the one function
    every command takes its route from (see :func:`build_route` for the parameters)."""
    return build_route(layout, grid, config, sources=sources, probe=probe, goal_xy=goal_xy, field=field,
                       prepared=prepared, timed=timed, expanded=False).route


# long function: the approach retry loop keeps its candidate bookkeeping in locals (85 lines with the docstring)
def build_route(
    layout: Layout,
    grid: planner.OccupancyGrid,
    config: RunConfig,
    *,
    sources: Sources,
    probe: str | None = None,
    goal_xy: tuple[float, float] | None = None,
    field: CostField | None = None,
    prepared: BodyGrids | None = None,
    timed: bool = True,
    expanded: bool = True,
) -> Built:
    """The route and its plan.

    Parameters
    ----------
    layout, grid, config
        The drawing, its travel grid (:func:`firetwin.stages.grid_stage`) and the parameters.
    sources : Sources
        Where the robot may start (:func:`sources_for`); with several, the one that reaches the goal first serves.
    probe : str, optional
        A probe's address (case-insensitive): the route ends at its approach point, facing it.
    goal_xy : (x, y), optional
        A plain goal point instead (metres; with one source only).
    field : CostField, optional
        The cost field of ``sources`` on ``grid`` (:func:`source_field`), when the caller keeps one.
    prepared : BodyGrids, optional
        :func:`firetwin.stages.prepare_body` of ``layout`` and ``grid``, when the caller keeps it.
    timed : bool
        Also make the route's timed route (:func:`timed_of`, the dispatched one); False for callers that only
        compare the paper's methods.
    expanded : bool
        Also count the cells the plain search expands (``plan.expanded``, ``run``'s method table; with
        ``config.show_expanded``): an extra search, which :func:`make_route` (coverage, alarm) does not make.

    Raises
    ------
    ProbeUnreachableError
        No approach point within the radius can be reached and turned in keeping the safety distance.
    planner.NoPathError
        No path to the goal point (the body plan's diagnosis).
    ConfigError
        Unknown probe, bad combination of arguments.
    """

    if (probe is None) == (goal_xy is None):
        raise ConfigError("make_route: give exactly one of probe and goal_xy")
    ready = prepared if prepared is not None else prepare_body(layout, grid, config)
    if goal_xy is not None:
        if len(sources.xy) != 1:
            raise ConfigError("make_route: a goal point needs exactly one start")
        start_cell = _start_cell(grid, sources.xy[0], config, sources.names[0])
        plan = _body_plan(layout, grid, config, start_cell, goal_xy, sources.headings_rad[0], ready, snap=config.snap,
                          keep_expanded=expanded)
        goal = Goal(label=f"goal ({goal_xy[0]:g}, {goal_xy[1]:g}) m", xy=(float(plan.goal_xy[0]), float(plan.goal_xy[1])))
        built = _with_timed(layout, config, _finish(layout, grid, config, sources, 0, plan, goal, ready), ready, timed)
        return _check_start(layout, config, built) if timed else built
    address, probe_xy = find_probe(layout, probe or "")
    _check_on_grid(grid, probe_xy, f"probe {address}")
    if field is None:
        field = source_field(grid, sources, config)
    model = approach_model(config)
    excluded: set[tuple[int, int]] = set()
    refused: list[str] = []
    for _attempt in range(MAX_APPROACH_TRIES):
        approach = choose_approach(grid, field, probe_xy, radius_m=config.approach_radius_m, model=model,
                                   source_headings=list(sources.headings_rad), exclude=excluded,
                                   sees=sight_of(layout, probe_xy))
        if not approach.reachable or approach.xy is None or approach.cell is None:
            raise _unreachable(address, approach, grid, config, refused, sources.xy[0] if len(sources.xy) == 1
                               else _nearest_source(sources, probe_xy), layout)
        owner = approach.source
        start_cell = grid.cell_to_world(tuple(int(v) for v in field.source_cells[owner]))
        plan = _body_plan(layout, grid, config, (float(start_cell[0]), float(start_cell[1])), approach.xy,
                          sources.headings_rad[owner], ready, snap=False, keep_expanded=expanded)
        end = (float(plan.goal_xy[0]), float(plan.goal_xy[1]))
        moved = math.dist(end, approach.xy)
        distance = math.dist(end, probe_xy)
        goal = Goal(label=f"probe {address}", xy=end, probe=address, probe_xy=probe_xy, distance_m=distance,
                    moved_m=moved, why="" if moved < 1e-9 else "the way into the approach point leaves the body no "
                    "room to turn: the robot stops where it can", facing_rad=approach.facing_rad)
        if distance > config.approach_radius_m + 1e-9:
            excluded.add(approach.cell)
            refused.append(f"({approach.xy[0]:.2f}, {approach.xy[1]:.2f}) m: the body can only stop {distance:.2f} m "
                           f"from the probe")
            continue
        built = _finish(layout, grid, config, sources, owner, plan, goal, ready)
        if built.route.final_turn_clearance_m < model.safety_m - 1e-3:
            excluded.add(approach.cell)
            refused.append(f"({end[0]:.2f}, {end[1]:.2f}) m: the final turn comes within "
                           f"{max(0.0, built.route.final_turn_clearance_m):.3f} m")
            continue
        built = _with_timed(layout, config, built, ready, timed)
        return _check_start(layout, config, built) if timed else built
    raise ProbeUnreachableError(
        f"probe {address}: no approach point within {config.approach_radius_m:g} m where the body can stop and turn "
        f"to face it keeping the safety distance {config.safety_m:g} m plus the {model.safety_m - config.safety_m:g} m "
        f"tracking margin (tried {len(refused)}: {'; '.join(refused[:3])})",
        clearance_m=grid.clearance_m)


#: the walls' edges of the last layouts (:func:`wall_edges`), by ``id`` (checked by identity)
_WALLS: dict[int, tuple[Any, Any]] = {}


def wall_layers(layout: Layout) -> list[str]:
    """The names of the obstacle layers of kind wall of ``layout``, sorted."""
    from cad_import.layout import ObstacleKind

    layers: Mapping[str, Any] = getattr(layout, "obstacles_by_layer", {}) or {}
    return sorted(name for name in layers if layout.kind_of(name) is ObstacleKind.WALL)


def wall_edges(layout: Layout) -> Any:
    """The edges of the walls of ``layout`` (:func:`wall_layers`) in a ``shapely.STRtree`` of segments, and the
    walls themselves, made once per layout: ``(tree, walls)``; None without walls."""
    hit = _WALLS.get(id(layout))
    if hit is not None and hit[0] is layout:
        return hit[1]
    parts = [layout.obstacles_by_layer[name] for name in wall_layers(layout)
             if not layout.obstacles_by_layer[name].is_empty]
    found = None
    if parts:
        walls = shapely.union_all(parts)
        rings = shapely.get_rings(shapely.get_parts(walls))
        coords = [np.asarray(shapely.get_coordinates(ring), dtype=np.float64) for ring in rings]
        edges = shapely.linestrings(np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in coords]))
        found = (shapely.STRtree(edges), walls)
    while len(_WALLS) >= 4:
        _WALLS.pop(next(iter(_WALLS)))
    _WALLS[id(layout)] = (layout, found)
    return found


def sight_of(layout: Layout, probe_xy: tuple[float, float]) -> Callable[[np.ndarray], np.ndarray] | None:
    """``sees(centres)`` for :func:`planner.choose_approach`: True where the straight line from a cell centre to the
    probe crosses no wall (a cell behind a wall is in another room, however near: the robot cannot fight the fire
    from there). Racks, columns and no-go zones do not hide a probe (probes hang over racks). None without walls,
    and for a probe drawn on a wall (every line to it ends in that wall). The centres are free cells and the probe
    is off the walls, so a line meets a wall where it meets one of its edges (exact, shapely)."""
    found = wall_edges(layout)
    if found is None:
        return None
    tree, walls = found
    if float(shapely.distance(shapely.points(probe_xy), walls)) <= 1e-6:
        return None
    probe = np.asarray(probe_xy, dtype=np.float64).reshape(1, 2)

    def sees(centres: np.ndarray) -> np.ndarray:
        points = np.asarray(centres, dtype=np.float64).reshape(-1, 2)
        lines = shapely.linestrings(np.stack([points, np.repeat(probe, len(points), axis=0)], axis=1))
        crossing = tree.query(lines, predicate="intersects")[0]
        seen = np.ones(len(points), dtype=bool)
        seen[crossing] = False
        return seen

    return sees


def _check_start(layout: Layout, config: RunConfig, built: Built) -> Built:
    """``built`` (with its timed route made), unless the route it dispatches does not keep the safety distance on
    its way from the start pose (a caller that makes the timed route itself checks :func:`start_refused`):
    the paper's route (dispatched where it has no timed route, and a route of no length: the start pose itself,
    the rotation there, the first segment, :attr:`Route.start_clearance_m`); a timed route checks its own pieces
    from the start pose with the tracking margin on top. A dock, ``--start`` or ``--from`` pose too close to an
    obstacle, or a first segment out of it through one, is refused.

    Raises
    ------
    planner.StartOccupiedError
        Naming the start, the clearance, the obstacle's layer and the fix.
    """
    route = built.route
    if (route.timed is not None and route.moving) or route.start_clearance_m >= config.safety_m - 1e-3:
        return built
    raise start_refused(layout, config, route)


def start_refused(layout: Layout, config: RunConfig, route: Route) -> planner.StartOccupiedError:
    """The refusal of a route whose paper route leaves its start pose closer than the safety distance
    (:attr:`Route.start_clearance_m`), naming the start, the clearance, the obstacle's layer and the fix."""
    from firetwin.stages import obstacle_layer_near

    where = "at its start pose" if not route.moving else "leaving its start pose"
    fix = ("move the dock away from it in the drawing" if route.start.dock is not None else
           "start farther from it, or add --snap to start from the nearest free cell")
    return planner.StartOccupiedError(
        f"{route.start.label}: the robot's body comes within {max(0.0, route.start_clearance_m):.3f} m of "
        f"{obstacle_layer_near(layout, route.start.xy)} {where} ({route.start.xy[0]:.2f}, {route.start.xy[1]:.2f}) m, "
        f"below the safety distance {config.safety_m:g} m: {fix}, or lower --safety")


def _with_timed(layout: Layout, config: RunConfig, built: Built, ready: BodyGrids, timed: bool) -> Built:
    return Built(timed_of(layout, config, built.route, index=ready.index), built.plan) if timed else built


def timed_of(layout: Layout, config: RunConfig, route: Route, *, index: Any = None) -> Route:
    """The route with its timed route (:attr:`Route.timed`): the route's driven polyline (:attr:`Route.driven_xy`)
    driven for time by :func:`planner.timed.timed_route` (arcs and straights keep the safety distance plus the tracking margin, the
    rotation from the start heading too, the final rotation to face the probe the safety distance). The route
    unchanged where it does not move or where no timed route keeps the clearances (the paper's route is then the
    dispatched one)."""
    from dataclasses import replace

    from planner.timed import timed_route
    from twin.types import RobotSpec

    if not route.moving:
        return route
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    facing = route.goal.facing_rad if route.goal.probe_xy is not None else None
    try:
        plan = timed_route(layout, np.asarray(route.planned_xy, dtype=np.float64), route.start.heading_rad, facing,
                           robot, config.safety_m, tracking_margin_m=body_for(config).tracking_margin_m, index=index,
                           driven_xy=np.asarray(route.driven_xy, dtype=np.float64))
    except ValueError:
        return route
    return replace(route, timed=plan)


def bound_affordable(layout: Layout) -> bool:
    """Whether the drawing is small enough for the exact lower bound (:data:`BOUND_MAX_VERTICES`)."""
    obstacles = layout.obstacles
    return obstacles is None or int(shapely.get_num_coordinates(obstacles)) <= BOUND_MAX_VERTICES


def bound_of(layout: Layout, route: Route, config: RunConfig) -> tuple[float, float] | None:
    """The physical lower bound of the route's response, ``(length m, time s)``: the exact any-angle shortest path
    of the centre at half the width + safety from the route's start to its end, at the robot's ``v_max`` /
    ``a_max`` from rest to rest (:func:`planner.timed_graph.response_lower_bound`). None for a route that does not
    move, where start and end do not connect at that clearance, or on a drawing above :data:`BOUND_MAX_VERTICES`."""
    from planner.timed_graph import response_lower_bound
    from twin.types import RobotSpec

    if not route.moving or not bound_affordable(layout):
        return None
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    length, time_s = response_lower_bound(layout.obstacles, layout.bounds, route.planned_xy[0], route.planned_xy[-1],
                                          clearance_m=robot.width_m / 2 + config.safety_m, v_max=robot.v_max,
                                          a_max=robot.a_max)
    if not math.isfinite(length):
        return None
    return float(length), float(time_s)


def _nearest_source(sources: Sources, xy: tuple[float, float]) -> tuple[float, float]:
    """The source nearest a point (straight line): where a pinch toward an unreachable probe is looked for."""
    return min(sources.xy, key=lambda s: math.dist(s, xy))


def _check_on_grid(grid: planner.OccupancyGrid, xy: tuple[float, float], label: str) -> None:
    minx, miny, maxx, maxy = grid.extent_xy
    if not (minx <= xy[0] <= maxx and miny <= xy[1] <= maxy):
        raise ConfigError(f"{label} at ({xy[0]:.3f}, {xy[1]:.3f}) m lies outside the drawing's grid "
                          f"(x {minx:.2f}..{maxx:.2f}, y {miny:.2f}..{maxy:.2f} m): check its position in the drawing")


def _start_cell(grid: planner.OccupancyGrid, xy: tuple[float, float], config: RunConfig,
                dock: str | None) -> tuple[float, float]:
    """The cell centre the search starts from: a dock's nearest free cell; a given point as given (or snapped)."""
    if dock is None and not config.snap:
        return xy
    try:
        cell, _distance = planner.nearest_free_cell(grid, xy)
    except planner.PlanningError as error:
        label = f"dock {dock}" if dock else f"start ({xy[0]:g}, {xy[1]:g}) m"
        raise ConfigError(f"{label} at ({xy[0]:.3f}, {xy[1]:.3f}) m: {error}") from None
    centre = grid.cell_to_world(np.asarray([cell]))[0]
    return float(centre[0]), float(centre[1])


def _body_plan(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, start: tuple[float, float],
               goal: tuple[float, float], heading: float | None, ready: BodyGrids, *, snap: bool,
               keep_expanded: bool = False) -> planner.PlanResult:
    """The body plan of the main method (improved 8-way + the configured smoothing), the smoothed route checked.
    With ``keep_expanded`` (and ``config.show_expanded``) also the plain search's expanded cells for ``run``'s
    method table (an extra search: coverage and alarm never show it, and do not pay for it)."""

    return body_plan(layout, start, goal, body=_kinematics_of(config)[3], cell_m=config.cell_m, moves=config.moves,
                     smoothing=config.smoothing, algorithm=config.algorithm, rasterisation=config.rasterisation,
                     grid=grid, start_heading_rad=heading, prepared=ready, driven=("smoothed",), snap=snap,
                     keep_expanded=keep_expanded and config.show_expanded)


def pinch_towards(
    grid: planner.OccupancyGrid, start_xy: tuple[float, float], probe_xy: tuple[float, float], config: RunConfig
) -> planner.Pinch | None:
    """The pinch between the start and the roomiest cell within the approach radius of a probe (if any)."""
    rows, cols = np.indices(grid.shape)
    centres = grid.cell_to_world(np.stack([rows.ravel(), cols.ravel()], axis=1))
    near = np.hypot(centres[:, 0] - probe_xy[0], centres[:, 1] - probe_xy[1]) <= config.approach_radius_m
    distance = np.asarray(grid.obstacle_distance_m, dtype=float).ravel()
    candidates = np.flatnonzero(near & (distance > 0))
    if not len(candidates):
        return None
    best = int(candidates[np.argmax(distance[candidates])])
    try:
        return planner.pinch_point(grid, start_xy, tuple(centres[best]), moves=config.moves)
    except planner.PlanningError:
        return None


def _unreachable(address: str, approach: Any, grid: planner.OccupancyGrid, config: RunConfig,
                 refused: list[str], start_xy: tuple[float, float] | None = None,
                 layout: Layout | None = None) -> ProbeUnreachableError:

    reason = approach.reason
    if layout is not None and "behind a wall" in reason:  # which layers are walls, and how to say one is not
        walls = wall_layers(layout)
        reason += (f" (walls: layer {', '.join(repr(w) for w in walls[:4])}{', ...' if len(walls) > 4 else ''}; a "
                   f"door drawn closed keeps the robot out; a layer that is not walls: give it another kind in the "
                   f"layer map, see `firetwin layers`)")
    if approach.max_clearance_m is not None:
        safety = largest_safety_m(config, approach.max_clearance_m)
        reason += (f" (largest safety distance that would connect: {safety:.3f} m)" if safety is not None
                   else " (the body does not fit even without a safety distance)")
    pinch = None
    if approach.max_clearance_m is not None and start_xy is not None:  # connected for a smaller body: where not
        pinch = pinch_towards(grid, start_xy, approach.probe_xy, config)
        if pinch is not None:
            x, y = (float(v) for v in pinch.xy_m)
            reason += (f"; the narrowest place on the way is at ({x:.2f}, {y:.2f}) m, {pinch.clearance_m:.2f} m from "
                       f"the obstacles")
    if refused:
        reason += f"; refused after planning: {'; '.join(refused[:3])}"
    return ProbeUnreachableError(f"probe {address}: {reason}", clearance_m=grid.clearance_m,
                                 max_clearance_m=approach.max_clearance_m,
                                 point_robot_connected=approach.max_clearance_m is not None, pinch=pinch)


def _finish(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, sources: Sources, owner: int,
            plan: planner.PlanResult, goal: Goal, ready: BodyGrids) -> Built:
    """The main route of a plan from the serving source."""
    name, start_xy, heading = sources.names[owner], sources.xy[owner], sources.headings_rad[owner]
    label = f"dock {name}" if name is not None else f"start ({start_xy[0]:g}, {start_xy[1]:g}) m"
    start = StartPose(xy=(float(start_xy[0]), float(start_xy[1])), heading_rad=heading, dock=name, label=label)
    smoothed = np.asarray(plan.smoothed_xy, dtype=np.float64).reshape(-1, 2)
    return Built(_route_of(layout, grid, config, start, smoothed, goal, ready), plan)


def method_route(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, main: Route, path_xy: Any,
                 ready: BodyGrids) -> Route:
    """Another method's path between the main route's start and goal, made a :class:`Route` the same way (for
    ``run``'s and ``sweep``'s method tables: every row counts both rotations and is driven as given)."""
    return _route_of(layout, grid, config, main.start, np.asarray(path_xy, dtype=np.float64).reshape(-1, 2),
                     main.goal, ready)


@functools.lru_cache(maxsize=16)
def _kinematics_of(config: RunConfig) -> tuple[Any, Any, Any, Any]:
    """``(robot, follower, follower driving as given, body)`` of ``config`` (``RobotSpec.for_footprint``,
    :func:`follower_for`, :func:`drive_as_given`, :func:`body_for`; frozen values, made once: coverage builds a route
    per probe with the same ones)."""
    from twin.types import RobotSpec

    follower = follower_for(config)
    return (RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m), follower, drive_as_given(follower),
            body_for(config))


def _route_of(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, start: StartPose, path: np.ndarray,
              goal: Goal, ready: BodyGrids) -> Route:
    """The route of a planned path: joined to the start pose, made the driven polyline, turned to face the probe,
    timed."""
    heading = start.heading_rad
    robot, follower, _given, _body = _kinematics_of(config)
    clearance = min(grid.guaranteed_clearance_m, grid.clearance_m)
    # a goal in the start's own cell is reached at once: the robot stays where it stands
    if len(path) > 1:  # the joint's check measures only the edges near its segment (the same distance)
        from planner.body import ObstacleIndex

        index = ObstacleIndex.of(layout.obstacles)
        planned = join_start(start.xy, path, layout.obstacles, clearance, index=None if index.empty else index)
    else:
        planned = np.asarray([start.xy], dtype=np.float64)
    driven = driven_route(planned, None, length_m=robot.length_m, width_m=robot.width_m, room_m=follower.turn_room_m,
                          start_heading_rad=heading, index=ready.index, tolerance_m=follower.straighten_tolerance_m,
                          slack_m=follower.straighten_slack_m)
    return _assemble(layout, config, start, planned, driven, goal, robot=robot, follower=follower)


def _assemble(layout: Layout, config: RunConfig, start: StartPose, planned: np.ndarray, driven: Any,
              goal: Goal, *, robot: Any = None, follower: Any = None) -> Route:
    """The route of a planned and a driven polyline: metrics on the planned one, rotations and the estimate on the
    driven one (rounded to what a result file keeps, 0.1 mm, so that ``simulate`` of the file drives the same).
    ``robot`` and ``follower``: those of ``config``, when the caller has them."""
    from planner.body import ObstacleIndex
    from twin.controller import rotation_time
    from twin.estimate import kinematic_time_estimate

    heading = start.heading_rad
    own_robot, own_follower, given, _body = _kinematics_of(config)
    robot = robot if robot is not None else own_robot
    if follower is not None and follower != own_follower:
        given = drive_as_given(follower)
    planned, driven = _rounded(planned), _rounded(driven)
    metrics = planner.path_metrics(planned)
    moving = len(driven) >= 2 and float(metrics.length) > 1e-3
    default = heading if heading is not None else 0.0
    first = _first_heading(planned, default) if moving else default
    initial = float(wrap_angle(first - heading)) if heading is not None and moving else 0.0
    arrival = arrival_heading(driven, default) if moving else default
    end = (float(driven[-1, 0]), float(driven[-1, 1]))  # where the robot stops (the goal, or its start cell)
    turn, facing = facing_turn(end, arrival, goal.probe_xy, config.cell_m)
    estimate = kinematic_time_estimate(driven, robot, start_heading_rad=heading,
                                       follower=given) if moving else 0.0
    if abs(turn) > NO_TURN_RAD:
        estimate += rotation_time(turn, robot.omega_max, robot.alpha_max)
    turn_clearance = rotation_clearance(layout.obstacles, robot, end, arrival, turn)
    index = ObstacleIndex.of(layout.obstacles)  # the planned line's distance from the edges near it (exact)
    line = None if not index.empty else shapely.LineString(planned) if len(planned) > 1 else \
        shapely.points(planned[0])
    return Route(
        start=start,
        goal=Goal(goal.label, goal.xy, goal.probe, goal.probe_xy, goal.distance_m, goal.moved_m, goal.why, facing),
        planned_xy=tuple((float(x), float(y)) for x, y in planned),
        driven_xy=tuple((float(x), float(y)) for x, y in np.asarray(driven, dtype=np.float64).reshape(-1, 2)),
        initial_rotation_rad=initial,
        final_turn_rad=turn,
        length_m=float(metrics.length),
        inflection_points=int(metrics.inflection_points),
        turning_deg=float(metrics.cumulative_turn_deg) + abs(math.degrees(initial)) + abs(math.degrees(turn)),
        estimate_s=float(estimate),
        final_turn_clearance_m=float(turn_clearance),
        planned_clearance_m=float(shapely.distance(line, layout.obstacles)) if index.empty else
        float(index.polyline_distances(planned[None, :, :])[0]),
        start_clearance_m=start_clearance(layout.obstacles, robot, start.xy, heading, driven, first),
    )


def given_route(layout: Layout, config: RunConfig, points_xy: Any, *, driven_xy: Any = None,
                heading_rad: float | None = None, probe_xy: tuple[float, float] | None = None,
                label: str = "given path") -> Route:
    """A polyline from a file (``firetwin simulate``) as a :class:`Route` driven as given: ``points_xy`` is the
    planned polyline (a result.json's ``waypoints_m``), ``driven_xy`` the one to drive (its ``driven_m``; default the
    same). The same metrics, rotations and estimate as the route ``run`` made of them."""
    points = _rounded(points_xy)
    driven = points if driven_xy is None else _rounded(driven_xy)
    start = StartPose(xy=(float(points[0, 0]), float(points[0, 1])), heading_rad=heading_rad, dock=None, label=label)
    end = (float(driven[-1, 0]), float(driven[-1, 1]))
    goal = Goal(label="the path's end", xy=end, probe_xy=probe_xy,
                distance_m=math.nan if probe_xy is None else math.dist(end, probe_xy))
    return _assemble(layout, config, start, points, driven, goal)


def missed_waypoints(route: Route, trajectory: Any, tolerance_m: float) -> list[str]:
    """The route's vertices the driven run did not pass, in order, within ``tolerance_m`` (a path must be driven as
    given: a follower that turns back short of a reversal, or skips a loop, did not drive it)."""
    rows = np.asarray(trajectory, dtype=np.float64)
    if len(rows) == 0 or len(route.driven_xy) < 2:
        return []
    xy = rows[:, 1:3]
    missed: list[str] = []
    at = 0
    for i, (x, y) in enumerate(route.driven_xy):
        gaps = np.hypot(xy[at:, 0] - x, xy[at:, 1] - y)
        near = np.flatnonzero(gaps <= tolerance_m)
        if len(near):
            at += int(near[0])
            continue
        missed.append(f"waypoint {i} ({x:.2f}, {y:.2f}) m was not passed in order (closest {float(gaps.min()):.2f} m)")
    return missed


# ----------------------------------------------------------------------------------------------- the twin
def drive_route(layout: Layout, route: Route, config: RunConfig, *, scene: Any = None) -> SimReport:
    """Drive ``route`` in the twin as given (:attr:`Route.driven_xy` from its start pose), then the rotation in place
    from the twin's final pose to face the probe (its time added, its footprint clearance measured). The report's
    ``kinematic_estimate_s`` is the route's own estimate (one number everywhere)."""
    from dataclasses import replace


    sim = drive_stage(layout, np.asarray(route.driven_xy, dtype=np.float64), config,
                      heading_rad=route.start.heading_rad, scene=scene,
                      follower=drive_as_given(follower_for(config)))
    if route.goal.probe_xy is not None:
        sim = face_the_probe(layout, sim, route.goal.probe_xy, config)
    return replace(sim, kinematic_estimate_s=float(route.estimate_s))


def drive_timed_route(layout: Layout, route: Route, config: RunConfig, *, scene: Any = None) -> SimReport:
    """Drive the route's timed route (:attr:`Route.timed`) in the twin with :class:`twin.controller.TimedFollower`
    (its final rotation to face the probe included); the report's estimate is the timed route's own.

    Raises
    ------
    ValueError
        The route has no timed route.
    """
    from firetwin.stages import drive_timed

    if route.timed is None:
        raise ValueError("drive_timed_route: the route has no timed route (Route.timed is None)")
    facing = route.goal.facing_rad if route.goal.probe_xy is not None else None
    return drive_timed(layout, np.asarray(route.planned_xy, dtype=np.float64), config,
                       heading_rad=route.start.heading_rad, facing_rad=facing, scene=scene, timed=route.timed)


def paper_pieces(route: Route) -> list[Any]:
    """The route as the paper's follower drives it as given, as :class:`planner.timed.Piece` s: the rotation in place
    from the start heading, every segment of :attr:`Route.driven_xy` a line with a rotation in place at each vertex,
    and the final rotation to face the probe."""
    from planner.timed import Piece

    pts = np.asarray(route.driven_xy, dtype=np.float64).reshape(-1, 2)
    pieces: list[Piece] = []
    heading = route.start.heading_rad
    for a, b in zip(pts[:-1], pts[1:]):
        length = float(math.hypot(*(b - a)))
        if length < 1e-9:
            continue
        towards = math.atan2(float(b[1] - a[1]), float(b[0] - a[0]))
        if heading is not None and abs(turn := float(wrap_angle(towards - heading))) > NO_TURN_RAD:
            pieces.append(Piece("spin", float(a[0]), float(a[1]), heading, 0.0, 0.0, turn))
        pieces.append(Piece("line", float(a[0]), float(a[1]), towards, length, 0.0, 0.0))
        heading = towards
    if heading is not None and abs(route.final_turn_rad) > NO_TURN_RAD:
        pieces.append(Piece("spin", float(pts[-1, 0]), float(pts[-1, 1]), heading, 0.0, 0.0, route.final_turn_rad))
    return pieces


def _swept_clearance(layout: Layout, pieces: Sequence[Any], config: RunConfig) -> float:
    from planner.body import ObstacleIndex
    from planner.timed import SweptCheck

    if ObstacleIndex.of(layout.obstacles).empty:
        return math.inf
    robot, _follower, _given, _body = _kinematics_of(config)
    return float(min(SweptCheck(layout.obstacles, robot).pieces(list(pieces)), default=math.inf))


def paper_clearance(layout: Layout, route: Route, config: RunConfig) -> float:
    """The planned body clearance (m) of the route driven as the paper's route (:func:`drive_route`: ``run``'s
    smoothed row): the least distance of the footprint swept along :func:`paper_pieces`
    (:class:`planner.timed.SweptCheck`: a lower bound within about a centimetre of the exact distance, from
    footprints every degree and 2 cm less their travel between samples, measured up to
    :data:`planner.timed.EXACT_REACH_M`); for a route that does not move, the footprint where it stands and its
    rotation to face the probe (:attr:`Route.start_clearance_m`, :attr:`Route.final_turn_clearance_m`). inf on a
    drawing without obstacles."""
    if not route.moving:
        return float(min(route.start_clearance_m, route.final_turn_clearance_m))
    return _swept_clearance(layout, paper_pieces(route), config)


def dispatch_clearance(layout: Layout, route: Route, config: RunConfig) -> float:
    """The planned body clearance (m) of the route the robot is dispatched on (:attr:`Route.dispatch_method`, what
    :func:`drive_dispatch` drives), the figure the twin's measured body clearance is compared with: the least
    distance of the footprint swept along the timed route's pieces, its rotations in place included (as
    :func:`paper_clearance` measures them); without a timed route, :func:`paper_clearance`."""
    if route.timed is None or not route.moving:
        return paper_clearance(layout, route, config)
    return _swept_clearance(layout, route.timed.pieces, config)


def dispatch_yaw_rate_swing(route: Route) -> float:
    """The largest change of the yaw rate (rad/s) the dispatched route asks of its follower within a third of a
    second (:func:`planner.timed.yaw_rate_swing` of the timed route; 0 for the paper's route, which stops to rotate
    at its turns, and for a route that does not move)."""
    from planner.timed import yaw_rate_swing

    if route.timed is None or not route.moving:
        return 0.0
    return yaw_rate_swing(route.timed)


def paper_corner_rad(route: Route, config: RunConfig) -> float:
    """The largest corner (radians) the paper's follower takes on the move along the route as given
    (:func:`drive_route`): the summed turn of neighbouring vertices below its rotate-in-place angle
    (:func:`twin.controller.on_the_move_turns`); the follower caps its speed there for a corner cut of 2 cm, which
    holds up to its rotate-in-place angle (30 deg). 0 for a route that does not move."""
    from twin.controller import clean_waypoints, on_the_move_turns

    if not route.moving:
        return 0.0
    _robot, _follower, given, _body = _kinematics_of(config)
    _turns, _rotate, summed = on_the_move_turns(clean_waypoints(route.driven_xy), given)
    return float(np.max(summed)) if len(summed) else 0.0


def drive_dispatch(layout: Layout, route: Route, config: RunConfig, *, scene: Any = None) -> SimReport:
    """Drive the route the robot is dispatched on (:attr:`Route.dispatch_method`): the timed route where there is
    one (:func:`drive_timed_route`), else the paper's route as given (:func:`drive_route`)."""
    if route.timed is not None:
        return drive_timed_route(layout, route, config, scene=scene)
    return drive_route(layout, route, config, scene=scene)


def face_the_probe(layout: Layout, sim: SimReport, probe_xy: tuple[float, float], config: RunConfig) -> SimReport:
    """The twin's run plus the rotation in place from its final pose to face the probe (the monitor points at the
    fire): its time is added to the response time and its footprint clearance to the body clearance."""
    if not sim.trajectory:
        return sim
    _t, x, y, yaw = (float(v) for v in sim.trajectory[-1][:4])
    turn, _facing = facing_turn((x, y), yaw, probe_xy, config.cell_m)
    return turn_in_place(layout, sim, turn, config)


def turn_in_place(layout: Layout, sim: SimReport, turn: float, config: RunConfig) -> SimReport:
    """The twin's run plus a rotation in place by ``turn`` (rad) from its final pose: its time added to the run's,
    its footprint clearance to the body clearance (:func:`face_the_probe`)."""
    from dataclasses import replace

    from reports.model import ClearancePoint
    from twin.controller import rotation_time
    from twin.types import RobotSpec

    if not sim.trajectory or abs(turn) <= NO_TURN_RAD:
        return sim
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    _t, x, y, yaw = (float(v) for v in sim.trajectory[-1][:4])
    clearance = rotation_clearance(layout.obstacles, robot, (x, y), yaw, turn)
    turn_s = rotation_time(turn, robot.omega_max, robot.alpha_max)
    closest = sim.min_clearance_at
    if clearance < sim.min_clearance_m:
        closest = ClearancePoint(t_s=round(sim.time_s + turn_s / 2, 4), x_m=round(x, 4), y_m=round(y, 4),
                                 layer=obstacle_layer_near(layout, (x, y)), clearance_m=round(clearance, 4))
    return replace(sim, time_s=sim.time_s + turn_s, min_clearance_m=min(sim.min_clearance_m, clearance),
                   min_clearance_at=closest)
