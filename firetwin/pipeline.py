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
from firetwin.route import (
    Built,
    Route,
    bound_of,
    build_route,
    drive_route,
    drive_timed_route,
    endpoint_sources,
    method_route,
    pinch_towards,
)
from firetwin.stages import (
    Endpoints,
    Progress,
    WarningSink,
    body_for,
    endpoints_stage,
    grid_stage,
    largest_safety_m,
    load_stage,
    plan_stage,
    prepare_body,
    route_cells_xy,
    run_params,
)
from planner.approach import ProbeUnreachableError
from planner.body import BodyGrids
from firetwin.verdict import run_verdict, sim_failures
from planner.methods import MAIN_METHOD, METHODS, RAW_METHOD, ROUTE_METHODS, TIMED
from reports.maps import obstacle_polygons
from reports.preview import geometry_rings
from reports.model import InputInfo, LayerRow, MapData, PathReport, PinchReport, ResponseBound, RunResult, Verdict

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
    for name in ("numpy", "shapely", "ezdxf", "numba", "pybullet", "mapbox-earcut"):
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


def _path_report(key: str, label: str, route: Route, plan: planner.PlanResult, time_s: float, los: int) -> PathReport:
    """A method's row: the route's numbers (the one set, :class:`firetwin.route.Route`) and its search's figures."""
    return PathReport(
        method=key,
        label=label,
        waypoints_m=tuple((round(float(x), 4), round(float(y), 4)) for x, y in route.planned_xy),
        length_m=float(route.length_m),
        inflection_points=int(route.inflection_points),
        cumulative_turn_deg=float(route.turning_deg),
        expanded_cells=int(plan.expanded),
        plan_time_s=float(time_s),
        min_clearance_m=float(route.planned_clearance_m),
        los_checks=los,
        driven_m=tuple((round(float(x), 4), round(float(y), 4)) for x, y in route.driven_xy),
        estimate_s=float(route.estimate_s),
        initial_rotation_deg=math.degrees(route.initial_rotation_rad),
        final_turn_deg=math.degrees(route.final_turn_rad),
    )


def _labels(config: RunConfig) -> dict[str, str]:
    """Display labels of the methods under ``config`` (the main planner's options show when not the paper's)."""
    labels = {m.key: m.label for m in METHODS}
    suffix = f" ({config.algorithm.upper()})" if config.algorithm != "astar" else ""
    if (config.moves, config.smoothing) != (MAIN_METHOD.moves.value, MAIN_METHOD.smoothing.value):
        labels[MAIN_METHOD.key] = f"{config.moves} A* + {config.smoothing}"
    if config.moves != RAW_METHOD.moves.value:
        labels[RAW_METHOD.key] = f"{config.moves} A* (raw)"
    labels[MAIN_METHOD.key] += suffix
    labels[RAW_METHOD.key] += suffix
    return labels


def plan_routes(
    layout: Layout, grid: planner.OccupancyGrid, ends: Endpoints, config: RunConfig, built: Built, ready: BodyGrids,
    *, progress: Progress | None = None,
) -> tuple[dict[str, PathReport], dict[str, Route], np.ndarray | None]:
    """Every method's row and route to the goal of the main route ``built`` (the one :func:`firetwin.route.build_route`
    made): the main method and the improved raw route read its plan, the conventional baselines are planned with
    A* to the same goal; each is made a :class:`Route` the same way (joined to the start pose, driven polyline,
    both rotations); also the mask of the cells the main search expanded (when ``config.show_expanded``)."""
    others = tuple(m for m in METHODS if m.key not in (MAIN_METHOD.key, RAW_METHOD.key))
    plans: dict[str, planner.PlanResult] = {MAIN_METHOD.key: built.plan, RAW_METHOD.key: built.plan}
    plans.update(plan_stage(grid, ends.start_xy, ends.goal_xy, config, others, progress=progress))
    labels = _labels(config)
    paths: dict[str, PathReport] = {}
    routes: dict[str, Route] = {}
    for method in METHODS:
        plan = plans[method.key]
        smoothed = method.smoothing.value != "none"
        route = built.route if method.key == MAIN_METHOD.key else method_route(
            layout, grid, config, built.route, route_cells_xy(method, plan), ready)
        time_s = plan.search_time_s + (plan.smooth_time_s if smoothed else 0.0)
        paths[method.key] = _path_report(method.key, labels[method.key], route, plan, time_s,
                                         int(plan.los_checks) if smoothed else 0)
        routes[method.key] = route
    timed = timed_row(layout, config, built.route, paths[MAIN_METHOD.key], labels.get(TIMED.key, TIMED.label))
    if timed is not None:
        paths[TIMED.key], routes[TIMED.key] = timed, built.route
    return paths, routes, built.plan.expanded_mask


def timed_row(layout: Layout, config: RunConfig, route: Route, smoothed: PathReport, label: str) -> PathReport | None:
    """The timed route's row (issue 19): the main route's timed route (:attr:`firetwin.route.Route.timed`, made once
    by :func:`firetwin.route.build_route`: the planned polyline driven for time, arcs whose swept footprint keeps
    safety + tracking margin, the time-optimal speed profile, the rotations); its own length, driven path and
    estimate. None where no timed route keeps the clearances (the paper's route is then the only one driven)."""
    timed = route.timed
    if timed is None or not route.moving:
        return None
    path = tuple((round(float(x), 4), round(float(y), 4)) for x, y in np.asarray(timed.path_xy, dtype=float))
    return replace(smoothed, method=TIMED.key, label=label, length_m=float(timed.length_m), driven_m=path,
                   estimate_s=float(timed.estimate_s), min_clearance_m=float(timed.min_clearance_m), sim=None)


def drive_routes(
    layout: Layout, paths: Mapping[str, PathReport], routes: Mapping[str, Route], config: RunConfig, *,
    progress: Progress | None = None,
) -> dict[str, PathReport]:
    """Drive every driven method's route in one twin scene (:func:`firetwin.route.drive_route`); the rows with
    their ``sim`` filled."""
    from twin.scene import Scene

    out = dict(paths)
    with Scene(layout, dt=config.dt) as scene:
        for method in ROUTE_METHODS:
            if not method.driven or method.key not in out:
                continue
            if progress is not None:
                progress(f"simulate {method.key}")
            route = routes[method.key]
            if method.timed:  # the timed route turns to face the probe in the twin itself
                sim = drive_timed_route(layout, route, config, scene=scene)
            else:
                sim = drive_route(layout, route, config, scene=scene)
            out[method.key] = replace(out[method.key], sim=sim)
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
        For bad input; :class:`NoRouteError` (a :class:`planner.NoPathError`) when the goal cannot be reached with the
        clearance, carrying the failure result.
    """
    step = progress or (lambda _stage: None)
    step("import")
    layout = load_stage(config, on_warning=on_warning, on_note=on_note)
    step("grid")
    built_grid = grid_stage(layout, config)
    grid = built_grid.grid
    ends = endpoints_stage(layout, grid, config)
    ready = prepare_body(layout, grid, config)
    step(f"plan {MAIN_METHOD.key}")
    try:
        built = build_route(layout, grid, config, sources=endpoint_sources(ends), probe=ends.probe,
                            goal_xy=None if ends.probe is not None else ends.goal_xy, prepared=ready)
    except planner.NoPathError as error:
        raise _no_route(layout, grid, ends, config, error, built_grid.time_s) from None
    route = built.route
    goal_snap = route.goal.distance_m if ends.probe is not None else (
        math.dist(route.goal.xy, ends.goal_xy) + ends.goal_snap_m)
    cx, cy = grid.cell_to_world(built.plan.start_cell)
    ends = replace(ends, start_xy=(float(cx), float(cy)),
                   goal_xy=route.goal.xy, goal_snap_m=goal_snap)
    paths, routes, expanded = plan_routes(layout, grid, ends, config, built, ready, progress=step)
    if config.simulate:
        paths = drive_routes(layout, paths, routes, config, progress=step)
    best = paths[MAIN_METHOD.key]
    twin_image = _twin_picture(layout, paths, config) if config.simulate else None
    return _result(
        layout, grid, ends, config,
        paths=paths,
        map=map_data(layout, grid, expanded),
        clearance_profile=_clearance_profile(layout.obstacles, np.asarray(best.waypoints_m), max(config.cell_m / 2, 0.02)),
        comparisons=_comparisons(paths),
        verdict=_verdict(layout, route, config, paths, max(ends.start_snap_m, ends.goal_snap_m)),
        notes=comparison_notes(paths, config),
        response_bound=response_bound(layout, route, config),
        grid_time_s=built_grid.time_s,
        twin_image_png=twin_image,
        start_heading_rad=route.start.heading_rad,
        probe=route.goal.probe,
        probe_m=route.goal.probe_xy,
    )


def _verdict(layout: Layout, route: Route, config: RunConfig, paths: Mapping[str, PathReport], snap_m: float) -> Verdict:
    """The run's verdict: the smoothed route's (:func:`firetwin.verdict.run_verdict`), the timed route's twin
    failures (:func:`timed_verdict`) and, without the twin, the planned clearances (:func:`undriven_verdict`)."""
    judged = timed_verdict(run_verdict(paths[MAIN_METHOD.key], config, snap_m, dispatched=timed_path(paths)), paths,
                           config)
    return judged if config.simulate else undriven_verdict(judged, layout, route, config)


def _no_route(layout: Layout, grid: planner.OccupancyGrid, ends: Endpoints, config: RunConfig,
              error: planner.NoPathError, grid_time_s: float) -> NoRouteError:
    """The failure of a run without a route: the result (FAILED, map, pinch point) inside the error."""
    message = None
    if isinstance(error, ProbeUnreachableError):
        message = str(error)
        if error.pinch is None and ends.probe_xy is not None:
            error.pinch = pinch_towards(grid, ends.start_xy, ends.probe_xy, config)
    failed = no_route_result(layout, grid, ends, config, error, grid_time_s=grid_time_s, message=message)
    return NoRouteError(failed.error, result=failed, cause=error)


# ---------------------------------------------------------------------------------- issue 19: the timed route
def response_bound(layout: Layout, route: Route, config: RunConfig) -> ResponseBound | None:
    """The physical lower bound of the route's response (:func:`firetwin.route.bound_of`, the one computation
    ``alarm`` and ``coverage`` show too: the exact any-angle shortest path of the centre at ``width / 2 + safety``,
    rest to rest at the robot's ``v_max`` / ``a_max``); ``None`` for a route that does not move, or on a drawing too
    large for the exact visibility graph."""
    from twin.types import RobotSpec

    bound = bound_of(layout, route, config)
    if bound is None:
        return None
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    return ResponseBound(length_m=bound[0], time_s=bound[1], clearance_m=robot.width_m / 2 + config.safety_m,
                         v_max=robot.v_max, a_max=robot.a_max)


def timed_path(paths: Mapping[str, PathReport]) -> PathReport | None:
    """The run's timed route (the one alarm and coverage dispatch), if it has one."""
    return next((paths[m.key] for m in ROUTE_METHODS if m.timed and m.key in paths), None)


def undriven_verdict(judged: Verdict, layout: Layout, route: Route, config: RunConfig) -> Verdict:
    """The verdict of a run without the twin (``plan``, ``run --no-sim``): a route the twin would drive (the smoothed
    route as the paper's follower drives it, and its timed route) passes only when its planned body clearance keeps
    the safety distance plus the twin's tracking allowance (:func:`firetwin.verdict.undriven_failures`); otherwise it
    is undecided, with the fix."""
    from firetwin.route import dispatch_clearance, dispatch_yaw_rate_swing, paper_clearance, paper_corner_rad
    from firetwin.verdict import undriven_failures

    rows = [(MAIN_METHOD.key, paper_clearance(layout, route, config), 0.0, paper_corner_rad(route, config))]
    if route.timed is not None and route.moving:
        rows.append((TIMED.key, dispatch_clearance(layout, route, config), dispatch_yaw_rate_swing(route), 0.0))
    extra = undriven_failures(config, rows, "firetwin run (without --no-sim)")
    if not extra:
        return judged
    return Verdict(passed=False, failures=(*judged.failures, *extra))


def timed_verdict(judged: Verdict, paths: Mapping[str, PathReport], config: RunConfig) -> Verdict:
    """The verdict with the timed route's own twin failures (it is the route alarm and coverage dispatch: a
    collision, not arriving or the body closer than the safety distance on it fails the run too)."""
    timed = timed_path(paths)
    if timed is None or timed.sim is None:
        return judged
    extra = tuple(f"{timed.method} route: {text}" for text in sim_failures(timed.sim, config))
    if not extra:
        return judged
    return Verdict(passed=False, failures=(*judged.failures, *extra))


def comparison_notes(paths: Mapping[str, PathReport], config: RunConfig) -> tuple[str, ...]:
    """A note for each route the twin drove for the paper's comparison only (not the smoothed or timed route, which
    the verdict judges and the robot is dispatched on) that would fail it: a PASSED report must not leave a
    collision in its table unexplained."""
    judged = {MAIN_METHOD.key} | {m.key for m in ROUTE_METHODS if m.timed}
    notes = []
    for key, path in paths.items():
        if key in judged or path.sim is None:
            continue
        failures = sim_failures(path.sim, config)
        if failures:
            notes.append(f"comparison only: {path.label}, driven for the paper's comparison and never dispatched, "
                         f"fails in the twin ({'; '.join(failures)}); the verdict is the dispatched routes'")
    return tuple(notes)


def _result(layout: Layout, grid: planner.OccupancyGrid, ends: Endpoints, config: RunConfig, *,
            notes: tuple[str, ...] = (), **fields: Any) -> RunResult:
    """A RunResult with the fields every run has (input, parameters, endpoints, versions, time, notes; ``notes``
    adds to the notes every run has)."""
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
        notes=_notes(config, grid) + notes,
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


def no_route_message(config: RunConfig, grid: planner.OccupancyGrid, error: planner.NoPathError) -> str:
    """The no-path message in body terms: the safety distance asked and the largest one that connects."""
    cm = grid.cell_m * 100
    if error.point_robot_connected is False:
        return (f"no path at any safety distance: start and goal are not connected even for a point robot on the "
                f"{cm:g} cm grid (walled off)")
    if error.max_clearance_m is None:  # not a connection the grid lacks: the error says why (e.g. no room to turn)
        return " ".join(str(error).split())
    largest = largest_safety_m(config, error.max_clearance_m)
    if largest is None:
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
    largest = largest_safety_m(config, pinch.clearance_m)
    if largest is not None:
        widen_cm = math.ceil(max(0.0, 2 * (grid.clearance_m - pinch.clearance_m)) * 100 + 1e-9)
        fix = (f"a safety distance of {largest * 100:.1f} cm or less (now {config.safety_m * 100:g} cm) or a smaller "
               f"robot would pass here; or widen this passage by about {widen_cm} cm")
    else:  # the widening the body needs at safety 0 (what the sentence names)
        at_zero = grid.clearance_m - config.safety_m
        widen_cm = math.ceil(max(0.0, 2 * (at_zero - pinch.clearance_m)) * 100 + 1e-9)
        fix = (f"the {config.robot_length_m * 100:g} x {config.robot_width_m * 100:g} cm robot does not pass here even "
               f"at safety 0: widen this passage by about {widen_cm} cm, or use a smaller robot")
    return PinchReport(x_m=round(x, 4), y_m=round(y, 4), clearance_m=round(float(pinch.clearance_m), 4),
                       layers=near, fix=fix)


def _at_an_end(grid: planner.OccupancyGrid, pinch: planner.Pinch, ends: Endpoints) -> bool:
    """Whether a pinch point lies within a cell of the start or the goal (the snapped end itself)."""
    xy = tuple(float(v) for v in pinch.xy_m)
    return min(math.dist(xy, ends.start_xy), math.dist(xy, ends.goal_xy)) <= 1.5 * grid.cell_m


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
    walled_off = error.point_robot_connected is False
    if found is not None and _at_an_end(grid, found, ends):
        found = None  # the narrowest place is the start or goal cell itself: not a passage to widen
    # a passage limits the route only where the grid's connection is what failed (not a turn without room)
    limited = not walled_off and error.max_clearance_m is not None
    pinch = _pinch_report(layout, grid, config, found) if found is not None and limited else None
    if pinch is not None:
        message += f"; the passage at ({pinch.x_m:.2f}, {pinch.y_m:.2f}) m limits it: {pinch.fix}"
    elif walled_off:
        message += ("; the map shows the floor the start reaches: open a way (a door layer drawn closed, a wall "
                    "layer that should be ignored) or choose a start and goal in one room")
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
        polygon_count=len(obstacle_polygons(layout)),
        layers=rows,
        warnings=tuple(layout.warnings),
        repairs=tuple(getattr(integrity, "repairs", ())),
    )


