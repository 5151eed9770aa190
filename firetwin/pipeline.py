"""The main job: drawing -> layout -> grid -> the route methods -> twin -> :class:`reports.RunResult`.

A short composition of the stages in :mod:`firetwin.stages`; the report only formats what this module computed.
Data flows one way: DXF -> Layout -> OccupancyGrid -> path -> SimResult -> report.
"""
from __future__ import annotations

import datetime as _dt
import importlib.metadata
import math
import platform
from collections.abc import Mapping
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

import planner
from basis.errors import TwinError
from basis.rects import mask_rectangles as _cell_rectangles
from firetwin.config import FAIL_FLAGS, FAIL_METRICS, FailCondition, RunConfig, parse_fail_on, reference_drawing
from firetwin.stages import (
    Endpoints,
    Progress,
    UnreachableGoal,
    WarningSink,
    body_for,
    drive_stage,
    endpoints_stage,
    grid_stage,
    load_stage,
    obstacle_layer_near,
    plan_stage,
    route_cells_xy,
    route_from_dock,
    run_params,
)
from planner.methods import MAIN_METHOD, METHODS, RAW_METHOD, ROUTE_METHODS
from reports.preview import geometry_rings
from reports.model import (ClearancePoint, InputInfo, LayerRow, MapData, PathReport, PinchReport, ResponseBound, RunResult,
                           SimReport, Verdict)

if TYPE_CHECKING:
    from cad_import import Layout

__all__ = [
    "FAIL_FLAGS",
    "FAIL_METRICS",
    "FailCondition",
    "NoRouteError",
    "RunConfig",
    "ValidationFailed",
    "mask_rectangles",
    "parse_fail_on",
    "reference_drawing",
    "route_from_dock",
    "run_pipeline",
]


class ValidationFailed(TwinError):
    """The route failed validation (no path, collision, not reached, a --fail-on threshold): exit code 1."""


class NoRouteError(planner.NoPathError):
    """No path at this safety distance, with the failure's :class:`reports.RunResult` (``result``) to render:
    the map, the region reachable from the start and the pinch point that limits the passage."""

    def __init__(self, message: str, *, result: RunResult, cause: planner.NoPathError) -> None:
        super().__init__(
            message, clearance_m=cause.clearance_m, max_clearance_m=cause.max_clearance_m,
            point_robot_connected=cause.point_robot_connected, start_cell=cause.start_cell,
            goal_cell=cause.goal_cell, pinch=cause.pinch,
        )
        self.result = result


def _versions() -> dict[str, str]:
    from firetwin import __version__

    out = {"firetwin": __version__, "python": platform.python_version()}
    for name in ("numpy", "shapely", "ezdxf", "numba", "pybullet", "trimesh"):
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _polygons(geometry: Polygon | MultiPolygon) -> list[Polygon]:
    return [g for g in getattr(geometry, "geoms", [geometry]) if isinstance(g, Polygon) and not g.is_empty]


def mask_rectangles(mask: np.ndarray, grid: planner.OccupancyGrid) -> tuple[tuple[float, float, float, float], ...]:
    """Cover the True cells of a [row, col] mask with rectangles ``(x0, y0, w, h)`` in metres (sorted).

    The cell rectangles come from :func:`basis.rects.mask_rectangles`; the world conversion is the grid's.
    """
    rects = _cell_rectangles(mask)
    if not len(rects):
        return ()
    r0, r1, c0, c1 = rects.T
    x0, y0, w, h = grid.cell_rect_to_world(c0, r0, c1 - c0, r1 - r0)
    return tuple(sorted(zip(np.round(x0, 4).tolist(), np.round(y0, 4).tolist(), np.round(w, 4).tolist(),
                            np.round(h, 4).tolist())))


def _clearance_profile(obstacles: Polygon | MultiPolygon, points: np.ndarray, step_m: float) -> tuple[tuple[float, float], ...]:
    if len(points) < 2:
        return ()
    line = LineString(points)
    count = int(min(max(line.length / step_m, 2), 2000)) + 1
    s = np.linspace(0.0, line.length, count)
    samples = shapely.line_interpolate_point(line, s)
    dist = shapely.distance(samples, obstacles)
    return tuple((round(float(a), 4), round(float(b), 4)) for a, b in zip(s, dist))


def _path_report(
    key: str, label: str, route: np.ndarray, plan: planner.PlanResult, time_s: float, los: int, obstacles: Polygon | MultiPolygon
) -> PathReport:
    metrics = planner.path_metrics(route)
    if len(route) > 1:
        clearance = float(LineString(route).distance(obstacles))
    else:
        clearance = float(shapely.distance(shapely.points(route[0]), obstacles))
    return PathReport(
        method=key,
        label=label,
        waypoints_m=tuple((round(float(x), 4), round(float(y), 4)) for x, y in route),
        length_m=float(metrics.length),
        inflection_points=int(metrics.inflection_points),
        cumulative_turn_deg=float(metrics.cumulative_turn_deg),
        expanded_cells=int(plan.expanded),
        plan_time_s=float(time_s),
        min_clearance_m=clearance,
        los_checks=los,
    )


def _labels(config: RunConfig) -> dict[str, str]:
    """Display labels of the methods under ``config`` (the main planner's options show when not the paper's)."""
    labels = {m.key: m.label for m in ROUTE_METHODS}
    suffix = f" ({config.algorithm.upper()})" if config.algorithm != "astar" else ""
    if (config.moves, config.smoothing) != (MAIN_METHOD.moves.value, MAIN_METHOD.smoothing.value):
        labels[MAIN_METHOD.key] = f"{config.moves} A* + {config.smoothing}"
    if config.moves != RAW_METHOD.moves.value:
        labels[RAW_METHOD.key] = f"{config.moves} A* (raw)"
    labels[MAIN_METHOD.key] += suffix
    labels[RAW_METHOD.key] += suffix
    return labels


def plan_routes(
    layout: Layout, grid: planner.OccupancyGrid, ends: Endpoints, config: RunConfig, *, progress: Progress | None = None
) -> tuple[dict[str, PathReport], np.ndarray | None, Endpoints]:
    """Plan every method and turn each into the route the robot drives (from the dock pose), as report rows;
    also the mask of the cells the main search expanded (when ``config.show_expanded``) and the endpoints (the
    goal moved to where the body can turn into it, when the body plan had to)."""
    plans = plan_stage(grid, ends.start_xy, ends.goal_xy, config, ROUTE_METHODS, keep_expanded=config.show_expanded,
                       progress=progress, layout=layout, heading_rad=ends.heading_rad)
    ends = moved_goal(ends, plans[MAIN_METHOD.key].goal_xy)
    labels = _labels(config)
    clearance = min(grid.guaranteed_clearance_m, grid.clearance_m)
    paths: dict[str, PathReport] = {}
    for method in ROUTE_METHODS:
        plan = plans[method.key]
        smoothed = method.smoothing.value != "none"
        route = route_from_dock(ends.dock_xy, route_cells_xy(method, plan), layout.obstacles, clearance)
        time_s = plan.search_time_s + (plan.smooth_time_s if smoothed else 0.0)
        report = _path_report(method.key, labels[method.key], route, plan, time_s,
                              int(plan.los_checks) if smoothed else 0, layout.obstacles)
        if ends.probe_xy is not None:  # the monitor faces the fire: the final turn counts in the turning angle
            turn = final_turn_rad(route, ends.probe_xy, ends.heading_rad)
            report = replace(report, cumulative_turn_deg=report.cumulative_turn_deg + abs(math.degrees(turn)))
        paths[method.key] = report
    return paths, plans[MAIN_METHOD.key].expanded_mask, ends


def face_the_probe(layout: Layout, sim: SimReport, probe_xy: tuple[float, float], config: RunConfig) -> SimReport:
    """The twin's run plus the rotation in place from its final pose to face the probe (the monitor points at the
    fire): its time is added to the response time and its footprint clearance to the body clearance
    (:func:`firetwin.dispatch.final_rotation`, the rule coverage and alarm use)."""
    from firetwin.dispatch import final_rotation
    from twin.controller import rotation_time
    from twin.types import RobotSpec

    if not sim.trajectory:
        return sim
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    _t, x, y, yaw = (float(v) for v in sim.trajectory[-1][:4])
    turn, clearance = final_rotation(layout, robot, x, y, yaw, probe_xy, config.cell_m)
    if abs(turn) < 1e-9:
        return sim
    turn_s = rotation_time(turn, robot.omega_max, robot.alpha_max)
    closest = sim.min_clearance_at
    if clearance < sim.min_clearance_m:
        closest = ClearancePoint(t_s=round(sim.time_s + turn_s / 2, 4), x_m=round(x, 4), y_m=round(y, 4),
                                 layer=obstacle_layer_near(layout, (x, y)), clearance_m=round(clearance, 4))
    return replace(sim, time_s=sim.time_s + turn_s, kinematic_estimate_s=sim.kinematic_estimate_s + turn_s,
                   min_clearance_m=min(sim.min_clearance_m, clearance), min_clearance_at=closest)


def moved_goal(ends: Endpoints, plans_goal_xy: tuple[float, float]) -> Endpoints:
    """The endpoints with the goal the body plan drove to (moved to where the body can turn, if it had to)."""
    goal = (float(plans_goal_xy[0]), float(plans_goal_xy[1]))
    if math.dist(goal, ends.goal_xy) < 1e-9:
        return ends
    target = ends.probe_xy if ends.probe_xy is not None else ends.goal_xy
    snap = math.dist(goal, target) if (ends.probe_xy is not None or ends.goal_snap_m > 0) else math.dist(goal, ends.goal_xy)
    return replace(ends, goal_xy=goal, goal_snap_m=snap)


def final_turn_rad(route: np.ndarray, probe_xy: tuple[float, float], heading_rad: float | None) -> float:
    """The rotation in place at the end of ``route`` to face the probe (rad; 0 when standing under it)."""
    from planner.approach import arrival_heading, wrap_angle

    end = np.asarray(route, dtype=float)[-1]
    if math.dist((float(end[0]), float(end[1])), probe_xy) < 0.05:
        return 0.0
    arrival = arrival_heading(np.asarray(route, dtype=float), heading_rad if heading_rad is not None else 0.0)
    facing = math.atan2(probe_xy[1] - end[1], probe_xy[0] - end[0])
    return float(wrap_angle(facing - arrival))


def drive_routes(
    layout: Layout, paths: Mapping[str, PathReport], ends: Endpoints, config: RunConfig, *, progress: Progress | None = None
) -> dict[str, PathReport]:
    """Drive every driven method's route in one twin scene; the rows with their ``sim`` filled."""
    from twin.scene import Scene

    out = dict(paths)
    with Scene(layout, dt=config.dt) as scene:
        for method in ROUTE_METHODS:
            if not method.driven:
                continue
            if progress is not None:
                progress(f"simulate {method.key}")
            report = out[method.key]
            route = np.asarray(report.waypoints_m, dtype=float)
            facing = None  # issue 19: the timed route turns to face the probe in the twin itself
            if method.timed and ends.probe_xy is not None and math.dist(ends.probe_xy, route[-1]) >= 0.05:
                facing = math.atan2(ends.probe_xy[1] - route[-1][1], ends.probe_xy[0] - route[-1][0])
            sim = drive_stage(layout, route, config, heading_rad=ends.heading_rad, scene=scene,
                              planned_clearance_m=report.min_clearance_m, timed=method.timed, facing_rad=facing)
            if ends.probe_xy is not None and not method.timed:
                sim = face_the_probe(layout, sim, ends.probe_xy, config)
            out[method.key] = replace(report, sim=sim)
    return out


def _comparisons(paths: Mapping[str, PathReport]) -> dict[str, dict[str, float | None]]:
    best = paths[MAIN_METHOD.key]

    def change(new: float | None, old: float | None) -> float | None:
        if new is None or old is None or old == 0:
            return None
        return round((new - old) / old * 100.0, 3)

    out: dict[str, dict[str, float | None]] = {}
    for method in METHODS:
        if method.key == MAIN_METHOD.key:
            continue
        other = paths[method.key]
        out[method.key] = {
            "length_m": change(best.length_m, other.length_m),
            "inflection_points": change(best.inflection_points, other.inflection_points),
            "cumulative_turn_deg": change(best.cumulative_turn_deg, other.cumulative_turn_deg),
            "time_s": change(best.sim.time_s if best.sim else None, other.sim.time_s if other.sim else None),
        }
    return out


def _notes(config: RunConfig, grid: planner.OccupancyGrid) -> tuple[str, ...]:
    body = body_for(config)
    return (
        f"the safety distance ({config.safety_m:g} m) is the distance from the robot's footprint to every obstacle "
        f"polygon, at every instant of the driven run; the grid is inflated by {grid.clearance_m:.3f} m so that the "
        f"body keeps it, turns included",
    ) if getattr(body, "turning_m", None) is not None else ()


def _bounds(layout: Layout) -> tuple[float, float, float, float]:
    minx, miny, maxx, maxy = (float(v) for v in layout.bounds)
    return (minx, miny, maxx, maxy)


def map_data(layout: Layout, grid: planner.OccupancyGrid, expanded: np.ndarray | None) -> MapData:
    """The map's geometry in metres: obstacles, the inflated zone, expanded cells, probes, docks."""
    zone = shapely.intersection(shapely.buffer(layout.obstacles, grid.clearance_m, quad_segs=4), shapely.box(*layout.bounds))
    return MapData(
        bounds_m=_bounds(layout),
        obstacles=geometry_rings(layout.obstacles),
        inflated=geometry_rings(zone),
        expanded_cells=mask_rectangles(expanded, grid) if expanded is not None else (),
        probes=dict(layout.probes),
        docks=dict(layout.docks),
    )


def run_pipeline(
    config: RunConfig, *, progress: Progress | None = None, on_warning: WarningSink | None = None,
    on_note: WarningSink | None = None,
) -> RunResult:
    """Run the whole job and return the result (no files written).

    Raises
    ------
    cad_import.CadImportError, planner.PlanningError, ConfigError
        For bad input; :class:`planner.NoPathError` when the goal cannot be reached with the clearance.
    """
    step = progress or (lambda _stage: None)
    step("import")
    layout = load_stage(config, on_warning=on_warning, on_note=on_note)
    step("grid")
    built = grid_stage(layout, config)
    grid = built.grid
    try:
        ends = endpoints_stage(layout, grid, config)
    except UnreachableGoal as error:
        message = str(error)
        if error.max_clearance_m is not None:
            largest = largest_safety_m(config, grid.clearance_m, error.max_clearance_m)
            message += (f" (the largest safety distance that connects is {largest:.3f} m)" if largest >= 0 else
                        " (not even at safety 0 for this robot)")
        if error.pinch is None:
            error.pinch = _pinch_towards(grid, error.endpoints.start_xy, error.endpoints.goal_xy, config)
        failed = no_route_result(layout, grid, error.endpoints, config, error, grid_time_s=built.time_s,
                                 message=message)
        raise NoRouteError(failed.error, result=failed, cause=error) from None
    try:
        paths, expanded, ends = plan_routes(layout, grid, ends, config, progress=step)
    except planner.NoPathError as error:
        failed = no_route_result(layout, grid, ends, config, error, grid_time_s=built.time_s)
        raise NoRouteError(failed.error, result=failed, cause=error) from None
    if config.simulate:
        paths = drive_routes(layout, paths, ends, config, progress=step)
    best = paths[MAIN_METHOD.key]
    twin_image = _twin_picture(layout, paths, config) if config.simulate else None
    judged = verdict(best, paths.get(RAW_METHOD.key), config, max(ends.start_snap_m, ends.goal_snap_m))
    judged = timed_verdict(judged, paths, config)
    return _result(
        layout, grid, ends, config,
        paths=paths,
        map=map_data(layout, grid, expanded),
        clearance_profile=_clearance_profile(layout.obstacles, np.asarray(best.waypoints_m), max(config.cell_m / 2, 0.02)),
        comparisons=_comparisons(paths),
        verdict=judged,
        grid_time_s=built.time_s,
        twin_image_png=twin_image,
        response_bound=response_bound(layout, best, config),
    )


# ---------------------------------------------------------------------------------- issue 19: the timed route
def response_bound(layout: Layout, route: PathReport, config: RunConfig) -> ResponseBound | None:
    """The physical lower bound of the response from the route's start to its end (the approach point): the exact
    any-angle shortest path of the centre at ``width / 2 + safety`` and its rest-to-rest trapezoid at the robot's
    ``v_max`` / ``a_max`` (:func:`planner.timed_graph.response_lower_bound`); ``None`` for a route of one point."""
    from planner.timed_graph import response_lower_bound
    from twin.types import RobotSpec

    if len(route.waypoints_m) < 2:
        return None
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    clearance = robot.width_m / 2 + config.safety_m
    length, time_s = response_lower_bound(layout.obstacles, layout.bounds, route.waypoints_m[0], route.waypoints_m[-1],
                                          clearance_m=clearance, v_max=robot.v_max, a_max=robot.a_max)
    if not math.isfinite(length):
        return None
    return ResponseBound(length_m=length, time_s=time_s, clearance_m=clearance, v_max=robot.v_max, a_max=robot.a_max)


def timed_verdict(judged: Verdict, paths: Mapping[str, PathReport], config: RunConfig) -> Verdict:
    """The verdict with the timed route's own twin failures (it is the route alarm and coverage dispatch: a
    collision, not arriving or the body closer than the safety distance on it fails the run too)."""
    timed = next((paths[m.key] for m in ROUTE_METHODS if m.timed and m.key in paths), None)
    if timed is None or timed.sim is None:
        return judged
    extra = tuple(f"{timed.method} route: {text}" for text in sim_failures(timed.sim, config))
    if not extra:
        return judged
    return Verdict(passed=False, failures=(*judged.failures, *extra))


def _result(layout: Layout, grid: planner.OccupancyGrid, ends: Endpoints, config: RunConfig, **fields: Any) -> RunResult:
    """A RunResult with the fields every run has (input, parameters, endpoints, versions, time, notes)."""
    return RunResult(
        input=input_info(layout, config),
        params=run_params(config, grid),
        start_m=ends.dock_xy if ends.dock_xy is not None else ends.start_xy,
        goal_m=ends.goal_xy,
        start_label=ends.start_label,
        goal_label=ends.goal_label,
        start_snap_m=ends.start_snap_m,
        goal_snap_m=ends.goal_snap_m,
        versions=_versions(),
        timestamp=_dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        notes=_notes(config, grid),
        safety_m=config.safety_m,
        **fields,
    )


def _twin_picture(layout: Layout, paths: Mapping[str, PathReport], config: RunConfig) -> bytes | None:
    """A rendered oblique view of the twin with the smoothed route's trajectory and the robot at the goal."""
    from twin.render import render_view
    sim = paths[MAIN_METHOD.key].sim
    if sim is None or not sim.trajectory:
        return None
    from twin.types import RobotSpec

    trajectory = np.asarray([row[:4] for row in sim.trajectory], dtype=float)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    png: bytes = render_view(layout, trajectory, robot=robot)
    return png


def largest_safety_m(config: RunConfig, grid_clearance_m: float, max_clearance_m: float) -> float:
    """The largest safety distance (m) whose planning clearance is still ``max_clearance_m`` or less."""
    return max_clearance_m - (grid_clearance_m - config.safety_m)


def _pinch_towards(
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


def no_route_message(config: RunConfig, grid: planner.OccupancyGrid, error: planner.NoPathError) -> str:
    """The no-path message in body terms: the safety distance asked and the largest one that connects."""
    cm = grid.cell_m * 100
    if error.max_clearance_m is None or error.point_robot_connected is False:
        return (f"no path at any safety distance: start and goal are not connected even for a point robot on the "
                f"{cm:g} cm grid (walled off)")
    largest = largest_safety_m(config, grid.clearance_m, error.max_clearance_m)
    if largest < 0:
        return (f"no path with safety distance {config.safety_m:g} m: even at safety 0 the "
                f"{config.robot_length_m * 100:g} x {config.robot_width_m * 100:g} cm robot does not pass (the passage "
                f"gives {error.max_clearance_m:.3f} m of clearance, the body needs {grid.clearance_m - config.safety_m:.3f} m"
                f" on the {cm:g} cm grid)")
    return (f"no path with safety distance {config.safety_m:g} m; the largest safety distance that still connects "
            f"start and goal is {largest:.3f} m (body clearance {error.max_clearance_m:.3f} m on the {cm:g} cm grid)")


def _pinch_report(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, pinch: planner.Pinch) -> PinchReport:
    x, y = (float(v) for v in pinch.xy_m)
    point = shapely.points((x, y))
    by_layer = dict(getattr(layout, "obstacles_by_layer", {}) or {})
    distances = sorted((float(shapely.distance(point, geometry)), name) for name, geometry in by_layer.items())
    near = tuple(sorted({name for d, name in distances if d <= distances[0][0] + grid.cell_m})) if distances else ()
    largest = largest_safety_m(config, grid.clearance_m, pinch.clearance_m)
    widen_cm = math.ceil(max(0.0, 2 * (grid.clearance_m - pinch.clearance_m)) * 100 + 1e-9)
    if largest >= 0:
        fix = (f"a safety distance of {largest * 100:.0f} cm or less (now {config.safety_m * 100:g} cm) or a smaller "
               f"robot would pass here; or widen this passage by about {widen_cm} cm")
    else:
        fix = (f"the {config.robot_length_m * 100:g} x {config.robot_width_m * 100:g} cm robot does not pass here even "
               f"at safety 0: widen this passage by about {widen_cm} cm, or use a smaller robot")
    return PinchReport(x_m=round(x, 4), y_m=round(y, 4), clearance_m=round(float(pinch.clearance_m), 4),
                       layers=near, fix=fix)


def no_route_result(
    layout: Layout, grid: planner.OccupancyGrid, ends: Endpoints, config: RunConfig, error: planner.NoPathError,
    *, grid_time_s: float, message: str | None = None,
) -> RunResult:
    """The result of a run that found no path: FAILED, the map with the reachable region and the pinch point."""
    message = message if message is not None else no_route_message(config, grid, error)
    reachable: tuple[tuple[float, float, float, float], ...] = ()
    start_cell = error.start_cell if error.start_cell is not None else grid.world_to_cell(ends.start_xy)
    start_centre = tuple(float(v) for v in grid.cell_to_world(start_cell))
    try:
        mask = planner.reachable_mask(grid, start_centre, moves=config.moves)
        reachable = mask_rectangles(mask, grid)
    except planner.PlanningError:
        pass
    found = error.pinch
    if found is None:
        try:
            found = planner.pinch_point(grid, ends.start_xy, ends.goal_xy, moves=config.moves)
        except planner.PlanningError:
            found = None
    pinch = _pinch_report(layout, grid, config, found) if found is not None else None
    if pinch is not None:
        message += f"; the passage at ({pinch.x_m:.2f}, {pinch.y_m:.2f}) m limits it: {pinch.fix}"
    base = map_data(layout, grid, None)
    return _result(
        layout, grid, ends, config,
        paths={},
        map=replace(base, reachable=reachable),
        clearance_profile=(),
        comparisons={},
        verdict=Verdict(passed=False, failures=(message,)),
        grid_time_s=grid_time_s,
        pinch=pinch,
        error=message,
    )


def sim_failures(sim: SimReport, config: RunConfig) -> list[str]:
    """Collisions, not reaching the goal and the body coming closer than the safety distance always fail."""
    failures: list[str] = []
    if not sim.reached:
        failures.append(f"the robot did not reach the goal ({sim.reason}) within {config.max_time_s:g} s")
    if sim.collisions:
        first = sim.collisions[0]
        failures.append(
            f"{len(sim.collisions)} collision(s); first with {first.layer} at t = {first.t_s:.2f} s, "
            f"({first.x_m:.2f}, {first.y_m:.2f}) m"
        )
    tolerance = 1e-3
    if sim.min_clearance_m < config.safety_m - tolerance:
        at = getattr(sim, "min_clearance_at", None)
        where = (f" at t = {at.t_s:.2f} s, ({at.x_m:.2f}, {at.y_m:.2f}) m, from {at.layer}" if at is not None else "")
        failures.append(
            f"the robot's body came within {sim.min_clearance_m:.3f} m of an obstacle{where}: below the safety "
            f"distance {config.safety_m:g} m"
        )
    return failures


def verdict(best: PathReport, raw: PathReport | None, config: RunConfig, snap_m: float) -> Verdict:
    """Validation of the smoothed route: collisions, not reaching the goal, a body closer than the safety distance
    always fail; then ``--fail-on``. The raw route's figures are shown beside it, they do not decide."""
    sim = best.sim
    failures = sim_failures(sim, config) if sim is not None else []
    values: dict[str, float | None] = {
        "time": sim.time_s if sim is not None else None,
        "clearance": min(best.min_clearance_m, sim.min_clearance_m) if sim is not None else best.min_clearance_m,
        "length": best.length_m,
        "turns": float(best.inflection_points),
        "turn": best.cumulative_turn_deg,
        "snap": snap_m,
    }
    for cond in config.fail_on:
        value = values[cond.metric]
        if value is None:
            failures.append(f"--fail-on {cond.text}: not measured (the twin did not run)")
            continue
        crossed = value > cond.limit if cond.op == ">" else value < cond.limit
        if crossed:
            failures.append(f"--fail-on {cond.text}: {cond.metric} is {value:.3f}")
    return Verdict(passed=not failures, failures=tuple(failures))


def input_info(layout: Layout, config: RunConfig) -> InputInfo:
    """What was read, for the report: file, units, bounds, area, layers, warnings (and repairs accepted)."""
    rows = tuple(
        LayerRow(name=info.name, role=info.role.value, kind=info.kind.value,
                 entity_counts=dict(sorted(info.entity_counts.items())))
        for _, info in sorted(layout.layers.items())
    )
    integrity = getattr(layout, "integrity", None)
    return InputInfo(
        file=str(config.drawing_path),
        units=layout.units,
        bounds_m=_bounds(layout),
        obstacle_area_m2=float(layout.obstacles.area),
        polygon_count=len(_polygons(layout.obstacles)),
        layers=rows,
        warnings=tuple(layout.warnings),
        repairs=tuple(getattr(integrity, "repairs", ())),
    )


