"""The stages of a run, each a plain function: load, endpoints, grid, plan, drive (and the report in the pipeline).

``run``, ``plan``, ``coverage``, ``alarm`` and ``sweep`` are short compositions of these functions. Data flows one
way: DXF -> :class:`cad_import.Layout` -> :class:`planner.OccupancyGrid` -> path -> twin -> report model. Every
stage takes what it needs explicitly (the :class:`firetwin.config.RunConfig` and the previous stage's value);
nothing is kept between calls except the per-process JIT warm-up (:func:`ensure_warm`).
"""
from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

import planner
from basis.errors import ConfigError
from firetwin.config import RunConfig
from firetwin.robot import body_for as body_for  # re-exported: the stages and their callers use it
from planner.body import BodyGrids, body_grids, body_plan
from planner.methods import MAIN_METHOD, METHODS, RAW_METHOD, RouteMethod
from planner.types import Smoothing

if TYPE_CHECKING:
    from cad_import import Layout
    from reports.model import SimReport
    from twin.controller import FollowerParams

#: a stage callback: called with a stage name when the stage starts (progress bar, interrupt checkpoint)
Progress = Callable[[str], None]

#: the warning callback: one importer warning (already one line)
WarningSink = Callable[[str], None]


# ----------------------------------------------------------------------------------------------- body
def largest_safety_m(config: RunConfig, max_clearance_m: float | None) -> float | None:
    """The largest safety distance (m) at which the robot of ``config`` still passes where the grid gives
    ``max_clearance_m`` of clearance; None when not even safety 0 fits (or the clearance is unknown). Floored to
    1 mm, so that it still connects. The one rule of every "largest safety distance that connects" message.

    >>> largest_safety_m(RunConfig(), 0.41)
    0.07
    """
    if max_clearance_m is None or not math.isfinite(max_clearance_m):
        return None
    from planner.body import largest_safety_m as exact

    value = exact(body_for(config), float(max_clearance_m))
    return None if value < 0 else math.floor(value * 1000 + 1e-9) / 1000


def follower_for(config: RunConfig) -> FollowerParams:
    """The twin's path follower for ``config``: turns need ``safety + tracking margin`` of room (the turn fans the
    planner checked), staircases are driven straight."""
    from twin.controller import FollowerParams

    return FollowerParams(turn_room_m=body_for(config).fan_required_m)


# ----------------------------------------------------------------------------------------------- load
def find_layer_map(config: RunConfig) -> Path | None:
    """The layer map to use: the given ``layer_map``, else the drawing's own (``<stem>.firetwin.toml``, or a
    ``firetwin-layers.toml`` naming it: :func:`cad_import.layer_map.layer_map_for`), else None."""
    if config.layer_map is not None:
        return Path(config.layer_map)
    if config.image_width_m is not None:
        return None
    from cad_import.layer_map import find_layer_map as drawing_map

    return drawing_map(config.drawing_path)


def load_stage(config: RunConfig, *, on_warning: WarningSink | None = None, on_note: WarningSink | None = None) -> Layout:
    """Read the drawing (DXF, or a raster image with ``image_width_m``) into a Layout, with the integrity gate.

    Every importer warning is passed to ``on_warning`` (the CLI prints them on stderr); ``on_note`` hears what the
    stage decided on its own (e.g. the layer map picked up beside the drawing).

    Raises
    ------
    cad_import.CadImportError
        Unreadable input; ``cad_import.InputIntegrityError`` when geometry was lost (damaged file, non-finite
        entities, layers without a role) and the config does not accept it.
    """
    drawing = config.drawing_path
    if config.image_width_m is not None:
        from cad_import import load_image

        layout = load_image(drawing, width_m=config.image_width_m)
    else:
        from cad_import import load_layout

        layer_map = find_layer_map(config)
        if config.layer_map is None and on_note is not None:
            from cad_import.layer_map import layer_map_for

            said = layer_map_for(drawing)[1]  # which map is used, or why one beside the drawing is not
            if said:
                on_note(said)
        layout = load_layout(
            drawing,
            units=config.units,
            obstacle_layers=config.obstacle_layers,
            ignore_layers=config.ignore_layers,
            unassigned=config.unassigned,
            accept_damaged=config.accept_damaged,
            layer_map=layer_map,
        )
    if config.blocks:  # what-if blockages (--block): obstacles of kind blocked
        from cad_import.blockages import with_blockages

        layout = with_blockages(layout, config.blocks)
    if on_warning is not None:
        for warning in layout.warnings:
            on_warning(warning)
    return layout


# ----------------------------------------------------------------------------------------------- endpoints
@dataclass(frozen=True, slots=True)
class Endpoints:
    """Where a route starts and ends, metres.

    ``start_xy``/``goal_xy`` are the cells' centres the search uses; ``dock_xy`` and ``heading_rad`` the dock pose
    the robot drives from (None for a given start point); ``probe_xy`` the probe a goal serves (None for a given
    goal point); ``start_snap_m``/``goal_snap_m`` the distances from the dock/probe/point to the cells used.
    """

    start_xy: tuple[float, float]
    start_label: str
    goal_xy: tuple[float, float]
    goal_label: str
    start_snap_m: float = 0.0
    goal_snap_m: float = 0.0
    dock_xy: tuple[float, float] | None = None
    heading_rad: float | None = None
    probe_xy: tuple[float, float] | None = None
    probe: str | None = None
    dock: str | None = None


class UnreachableGoal(planner.NoPathError):
    """The probe's approach cell cannot be reached: ``endpoints`` has the start and, as the goal, the probe itself
    (for the failure report's map); ``cause`` is the planner's error with its diagnosis."""

    def __init__(self, message: str, *, endpoints: Endpoints, cause: planner.NoPathError) -> None:
        super().__init__(
            message, clearance_m=cause.clearance_m, max_clearance_m=cause.max_clearance_m,
            point_robot_connected=cause.point_robot_connected, start_cell=cause.start_cell,
            goal_cell=cause.goal_cell, pinch=cause.pinch,
        )
        self.endpoints = endpoints
        self.cause = cause


def choose_dock(layout: Layout, name: str | None) -> tuple[str, tuple[float, float, float]]:
    """The dock called ``name`` (default: the first by name) and its pose ``(x, y, heading_rad)``.

    Raises
    ------
    ConfigError
        The drawing has no dock, or none of that name (lists the docks).
    """
    if not layout.docks:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no dock: pass --start X,Y")
    chosen = name if name is not None else sorted(layout.docks)[0]
    chosen = {d.casefold(): d for d in layout.docks}.get(chosen.casefold(), chosen)
    if chosen not in layout.docks:
        raise ConfigError(f"--dock: no dock named {chosen!r} (the drawing has: {', '.join(sorted(layout.docks))})")
    x, y, heading = layout.docks[chosen]
    return chosen, (float(x), float(y), float(heading))


def choose_probe(layout: Layout, address: str | None, start_xy: tuple[float, float]) -> str:
    """The probe with ``address`` (default: the probe inside the drawing farthest from the start, straight line).

    Raises
    ------
    ConfigError
        The drawing has no probes, or none with that address (names the closest known addresses).
    """
    if not layout.probes:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no probes: pass --goal X,Y")
    if address is not None:
        folded = {a.casefold(): a for a in layout.probes}
        address = folded.get(address.casefold(), address)
        if address not in layout.probes:
            import difflib

            close = difflib.get_close_matches(address, sorted(layout.probes), n=5, cutoff=0.3)
            hint = ", ".join(close) if close else ", ".join(sorted(layout.probes)[:8])
            raise ConfigError(f"--probe: no probe with address {address!r} (closest known: {hint}; "
                              f"the drawing has {len(layout.probes)})")
        return address
    minx, miny, maxx, maxy = layout.bounds
    inside = [a for a, (x, y) in sorted(layout.probes.items()) if minx <= x <= maxx and miny <= y <= maxy]
    if not inside:
        raise ConfigError(f"{layout.source or 'drawing'}: no probe lies inside the drawing's obstacle extent: "
                          f"pass --probe or --goal")
    return max(inside, key=lambda a: math.dist(layout.probes[a], start_xy))


def snap_to_free(grid: planner.OccupancyGrid, xy: tuple[float, float], label: str) -> tuple[tuple[float, float], float]:
    """The centre of the free cell nearest ``xy`` and its distance (m); errors name the dock/probe/point."""
    try:
        cell, distance = planner.nearest_free_cell(grid, xy)
    except planner.PlanningError as error:
        raise ConfigError(f"{label} at ({xy[0]:.3f}, {xy[1]:.3f}) m: {error}") from None
    centre = grid.cell_to_world(np.asarray([cell]))[0]
    return (float(centre[0]), float(centre[1])), float(distance)


def _free_as_given(grid: planner.OccupancyGrid, xy: tuple[float, float], name: str) -> tuple[float, float]:
    """A given start or goal point, refused (with how far free space is, and ``--snap``) when its cell is blocked."""
    from planner.plan import resolve_endpoint

    resolve_endpoint(grid, name, xy, False)
    return xy


def endpoints_stage(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig) -> Endpoints:
    """Resolve the start (point or dock) and the goal (point or probe).

    A dock starts from the nearest free cell (the drive from the dock pose to it is part of the route); ``snap``
    moves a given point out of the inflated zone. A probe's goal is its floor position here: the route
    (:func:`firetwin.route.build_route`) chooses its approach point, and the endpoints take the route's goal.
    """
    dock: str | None = None
    if config.start_xy is not None:
        start = (float(config.start_xy[0]), float(config.start_xy[1]))
        label = f"start ({start[0]:g}, {start[1]:g}) m"
        dock_xy: tuple[float, float] | None = None
        heading: float | None = config.start_heading_rad
        if config.start_is_pose and not config.snap:  # the robot stands there: as from a dock (its drive to the
            start_cell, start_snap = snap_to_free(grid, start, label)  # nearest free cell is part of the route)
            dock_xy = start
        else:
            start_cell, start_snap = snap_to_free(grid, start, label) if config.snap else (
                _free_as_given(grid, start, "start"), 0.0)
    else:
        dock, (x, y, heading) = choose_dock(layout, config.dock)
        dock_xy, label = (x, y), f"dock {dock}"
        start_cell, start_snap = snap_to_free(grid, dock_xy, label)
    if config.goal_xy is not None:
        goal = (float(config.goal_xy[0]), float(config.goal_xy[1]))
        goal_label = f"goal ({goal[0]:g}, {goal[1]:g}) m"
        goal_cell, goal_snap = snap_to_free(grid, goal, goal_label) if config.snap else (_free_as_given(grid, goal,
                                                                                               "goal"), 0.0)
        return Endpoints(start_cell, label, goal_cell, goal_label, start_snap, goal_snap, dock_xy, heading, None,
                         None, dock)
    address = choose_probe(layout, config.probe, dock_xy if dock_xy is not None else start_cell)
    probe_xy = (float(layout.probes[address][0]), float(layout.probes[address][1]))
    return Endpoints(start_cell, label, probe_xy, f"probe {address}", start_snap, 0.0, dock_xy, heading, probe_xy,
                     address, dock)


# ----------------------------------------------------------------------------------------------- grid
@dataclass(frozen=True, slots=True)
class GridStage:
    """The planning grid and the wall time of building and inflating it (s)."""

    grid: planner.OccupancyGrid
    time_s: float


def grid_stage(layout: Layout, config: RunConfig) -> GridStage:
    """Build the occupancy grid over the drawing's extent plus a margin of the planning clearance, obstacles
    inflated by the body's planning clearance (:func:`body_for`).

    Raises
    ------
    planner.GridTooLargeError
        The grid would exceed the memory budget (before allocating).
    """
    kwargs: dict[str, Any] = {}
    if config.memory_budget_bytes is not None:
        kwargs["memory_budget_bytes"] = config.memory_budget_bytes
    ensure_warm(config.algorithm, config.smoothing)  # the kernels load first, so that the grid time measures the grid
    t0 = time.perf_counter()
    # a margin of the clearance plus two cells around the drawing: a goal just beyond an open line's end is on the
    # grid, and the robot can go round the end (a cell there is free only when its whole square keeps the clearance)
    grid = planner.OccupancyGrid.from_layout(
        layout, config.cell_m, clearance_m=config.clearance_m, rasterisation=config.rasterisation,
        margin_m=config.clearance_m + 2 * config.cell_m, **kwargs
    )
    return GridStage(grid, time.perf_counter() - t0)


def run_params(config: RunConfig, grid: planner.OccupancyGrid) -> dict[str, object]:
    """The parameters a result records (``result.json`` ``params``, ``coverage.json`` ``params``), SI units."""
    return {
        "cell_m": config.cell_m,
        "clearance_m": float(grid.clearance_m),
        "safety_m": config.safety_m,
        "robot_length_m": config.robot_length_m,
        "robot_width_m": config.robot_width_m,
        "moves": config.moves,
        "smoothing": config.smoothing,
        "rasterisation": config.rasterisation,
        "algorithm": config.algorithm,
        "guaranteed_clearance_m": float(grid.guaranteed_clearance_m),
        "grid_rows": int(grid.shape[0]),
        "grid_cols": int(grid.shape[1]),
        "simulate": config.simulate,
        "dt_s": config.dt,
        "max_time_s": config.max_time_s,
        "fail_on": ", ".join(c.text for c in config.fail_on),
        "approach_radius_m": config.approach_radius_m,
        "blocks": [list(rect) for rect in config.blocks],  # what-if blockages (--block): simulate applies them too
    }


# ----------------------------------------------------------------------------------------------- plan
@functools.cache
def ensure_warm(algorithm: str = "astar", smoothing: str = "inflection-floyd") -> None:
    """Load the planner's compiled kernels once per process (numba's disk cache; compiles on a first run).

    A small room runs the kernels of a run with this search and smoothing (:func:`firetwin.warmup.workload`), so
    that the planning times of a run measure planning only. Later calls return at once. A first run (nothing
    cached) compiles the kernels in parallel and says so (:func:`firetwin.warmup.warm`).
    """
    from firetwin.warmup import warm, workload

    warm(functools.partial(workload, algorithm, smoothing), variant=f"{algorithm}-{smoothing}")


def method_options(method: RouteMethod, config: RunConfig) -> tuple[str, str, str]:
    """``(moves, smoothing, algorithm)`` of a method under ``config``.

    The improved methods (the raw route and the smoothed one) follow ``--moves``, ``--smoothing`` and
    ``--algorithm`` (the "main planner"); the conventional baselines are always A* with their own move set.
    """
    if method.key in (MAIN_METHOD.key, RAW_METHOD.key) or method.timed:  # timed: the main planner's polyline
        smoothing = config.smoothing if method.smoothing is not Smoothing.NONE else "none"
        return config.moves, smoothing, config.algorithm
    return method.moves.value, method.smoothing.value, "astar"


def route_cells_xy(method: RouteMethod, result: planner.PlanResult) -> np.ndarray[Any, Any]:
    """The method's path in metres from its plan: the smoothed waypoints, or the raw path for unsmoothed methods."""
    return np.asarray(result.raw_xy if method.smoothing is Smoothing.NONE else result.smoothed_xy, dtype=float)


def plan_route(
    layout: Layout,
    grid: planner.OccupancyGrid,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    config: RunConfig,
    *,
    heading_rad: float | None = None,
    keep_expanded: bool = False,
    prepared: BodyGrids | None = None,
    driven: tuple[str, ...] = ("smoothed", "raw"),
) -> planner.PlanResult:
    """The main planner's route, made for the body (:func:`planner.body.body_plan` on the travel grid ``grid``).

    The route keeps turning room wherever the drawing has it, every turn fan is checked, and when the way into the
    goal leaves no room to turn, the goal moves to the nearest cell with room (``result.goal_xy``). Used by
    ``run``, ``alarm``, ``coverage`` and ``sweep`` alike, so all of them drive the same route; callers planning
    many routes on one grid pass ``prepared`` (:func:`prepare_body`).

    Raises
    ------
    planner.NoPathError
        :class:`planner.body.BodyNoPathError`, in safety-distance terms, when the body cannot pass.
    """
    ensure_warm(config.algorithm, config.smoothing)
    moves, smoothing, algorithm = method_options(MAIN_METHOD, config)
    return body_plan(layout, start_xy, goal_xy, body=body_for(config), cell_m=config.cell_m, moves=moves,
                     smoothing=smoothing, algorithm=algorithm, rasterisation=config.rasterisation,
                     keep_expanded=keep_expanded, grid=grid, start_heading_rad=heading_rad, prepared=prepared,
                     driven=driven)


def prepare_body(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig) -> BodyGrids:
    """The turning grid and obstacle index of the body planner, made once for many routes on ``grid``."""
    return body_grids(layout, grid, body_for(config))


def plan_stage(
    grid: planner.OccupancyGrid,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    config: RunConfig,
    methods: Sequence[RouteMethod] = METHODS,
    *,
    keep_expanded: bool = False,
    progress: Progress | None = None,
    layout: Layout | None = None,
    heading_rad: float | None = None,
    prepared: BodyGrids | None = None,
) -> dict[str, planner.PlanResult]:
    """Plan every method on one grid; ``{method key: PlanResult}``.

    Methods that share a search (the improved raw route and its smoothing) share one PlanResult: take each
    method's path with :func:`route_cells_xy`. With ``layout``, the driven methods' search is the body's
    (:func:`plan_route`, starting with ``heading_rad``), and when it moves the goal to where the body can turn, the
    other methods plan to that goal too; without it every method is a plain :func:`planner.plan`.

    Raises
    ------
    planner.NoPathError
        The goal cannot be reached at this clearance (the message gives the largest clearance that connects).
    """
    ensure_warm(config.algorithm, config.smoothing)
    # one search per (moves, algorithm, smoothing-if-any): a raw method reads the raw path of a smoothed search
    searches: dict[tuple[str, str], str] = {}
    for method in methods:
        moves, smoothing, algorithm = method_options(method, config)
        if smoothing != "none" or (moves, algorithm) not in searches:
            searches[(moves, algorithm)] = smoothing if smoothing != "none" else searches.get((moves, algorithm), "none")
    main_search = method_options(MAIN_METHOD, config)[::2]
    driven = {method_options(m, config)[::2] for m in methods if m.driven}
    results: dict[tuple[str, str], planner.PlanResult] = {}
    goal = goal_xy
    # the main search first: its no-path diagnosis is the one the user needs, and it may move the goal
    for moves, algorithm in sorted(searches, key=lambda k: k != main_search):
        if progress is not None:
            served = [m.key for m in methods if method_options(m, config)[::2] == (moves, algorithm)]
            progress(f"plan {MAIN_METHOD.key if MAIN_METHOD.key in served else served[0]}")
        keep = keep_expanded and (moves, algorithm) == main_search
        if layout is not None and (moves, algorithm) == main_search and main_search in driven:
            result = plan_route(layout, grid, start_xy, goal, config, heading_rad=heading_rad, keep_expanded=keep,
                                prepared=prepared)
            goal = (float(result.goal_xy[0]), float(result.goal_xy[1]))
        else:
            result = planner.plan(grid, start_xy, goal, moves=moves, smoothing=searches[(moves, algorithm)],
                                  keep_expanded=keep, algorithm=algorithm)
        results[(moves, algorithm)] = result
    out = {}
    for method in methods:
        moves, _smoothing, algorithm = method_options(method, config)
        out[method.key] = results[(moves, algorithm)]
    return {m.key: out[m.key] for m in methods}


def route_from_dock(
    dock_xy: tuple[float, float] | None, path_xy: np.ndarray[Any, Any], obstacles: Polygon | MultiPolygon, clearance_m: float
) -> np.ndarray[Any, Any]:
    """The route the robot drives: from the dock pose onto the planned path.

    The planned path starts at the centre of the free cell nearest the dock. When the straight segment from the
    dock position to the path's second waypoint keeps ``clearance_m`` from every obstacle (exact, shapely), the
    dock position replaces the first waypoint; otherwise the robot first drives from the dock to the first cell
    centre. Without a dock (an explicit ``--start``) the path is the route.
    """
    if dock_xy is None or math.dist(dock_xy, path_xy[0]) < 1e-6:
        return path_xy
    dock = np.asarray(dock_xy, dtype=float)[None, :]
    if len(path_xy) >= 2 and LineString([dock[0], path_xy[1]]).distance(obstacles) >= clearance_m - 1e-9:
        return np.vstack([dock, path_xy[1:]])
    return np.vstack([dock, path_xy])


# ----------------------------------------------------------------------------------------------- drive
def drive_stage(
    layout: Layout,
    route_xy: np.ndarray[Any, Any],
    config: RunConfig,
    *,
    heading_rad: float | None = None,
    scene: Any = None,
    follower: FollowerParams | None = None,
    timed: bool = False,
    facing_rad: float | None = None,
) -> SimReport:
    """Drive a polyline in the PyBullet twin and return the report model of the run.

    ``scene`` (a :class:`twin.Scene` of ``layout``) is reused when given. A route of zero length is reached at
    once without moving. ``follower`` defaults to :func:`follower_for` (which makes the polyline the driven one
    first); a :class:`firetwin.route.Route` is driven as given (:func:`firetwin.route.drive_route`). ``timed``
    drives the polyline for time (:func:`drive_timed`), ending with the rotation to ``facing_rad`` in the twin.
    """
    if timed:
        return drive_timed(layout, route_xy, config, heading_rad=heading_rad, facing_rad=facing_rad, scene=scene)
    from twin.estimate import kinematic_time_estimate
    from twin.sim import simulate
    from twin.types import RobotSpec

    route = np.asarray(route_xy, dtype=float)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    if len(route) < 2 or float(np.sum(np.hypot(*np.diff(route, axis=0).T))) < 1e-3:
        return standing_still(layout, config, route[0], heading_rad)
    from firetwin.interrupt import interruptible

    t0 = time.perf_counter()
    follower = follower if follower is not None else follower_for(config)
    with interruptible():  # the physics loop: nothing half-imported or half-compiled to corrupt
        sim = simulate(layout, route, robot=robot, dt=config.dt, max_time_s=config.max_time_s,
                       start_heading_rad=heading_rad, scene=scene, follower=follower)
    wall = time.perf_counter() - t0
    estimate = kinematic_time_estimate(route, robot, start_heading_rad=heading_rad, follower=follower,
                                       obstacles=layout.obstacles)
    return sim_report(sim, estimate_s=float(estimate), wall_time_s=wall)


def drive_timed(
    layout: Layout, route_xy: np.ndarray, config: RunConfig, *, heading_rad: float | None, facing_rad: float | None,
    scene: Any = None, timed: Any = None,
) -> SimReport:
    """Drive the timed route of a planned polyline (issue 19): :func:`planner.timed.timed_route` (arcs whose swept
    footprint keeps safety + tracking margin, rotations only where no arc fits, the time-optimal speed profile,
    the final rotation to ``facing_rad``) followed by :class:`twin.controller.TimedFollower`; the estimate is the
    route's own (:func:`twin.estimate.timed_time_estimate`). Where no timed route keeps the clearances the route is
    driven as the paper's (:func:`drive_stage`). ``timed`` is the timed route when the caller made it already
    (:attr:`firetwin.route.Route.timed`; it is not made again)."""
    from planner.timed import timed_route
    from twin.sim import simulate
    from twin.types import RobotSpec

    route = np.asarray(route_xy, dtype=float)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    if len(route) < 2 or float(np.sum(np.hypot(*np.diff(route, axis=0).T))) < 1e-3:
        still = drive_stage(layout, route, config, heading_rad=heading_rad, scene=scene)
        if facing_rad is None or heading_rad is None:  # no heading: the standing clearance holds for every one
            return still
        from firetwin.route import turn_in_place
        from twin.controller import wrap_angle

        return turn_in_place(layout, still, wrap_angle(facing_rad - heading_rad), config)
    if timed is None:
        try:
            timed = timed_route(layout, route, heading_rad, facing_rad, robot, config.safety_m,
                                tracking_margin_m=body_for(config).tracking_margin_m)
        except ValueError:
            return drive_stage(layout, route, config, heading_rad=heading_rad, scene=scene)
    from firetwin.interrupt import interruptible

    t0 = time.perf_counter()
    with interruptible():
        sim = simulate(layout, route, robot=robot, dt=config.dt, max_time_s=config.max_time_s,
                       start_heading_rad=heading_rad, scene=scene, timed=timed)
    return sim_report(sim, estimate_s=float(timed.estimate_s), wall_time_s=time.perf_counter() - t0)


def sim_report(sim: Any, *, estimate_s: float, wall_time_s: float) -> SimReport:
    """The report model of a :class:`twin.SimResult` (plain rounded numbers, no arrays)."""
    from reports.model import CollisionReport, SimReport

    from reports.model import ClearancePoint

    at = sim.min_clearance_at
    closest = None if at is None else ClearancePoint(
        t_s=round(float(at.t_s), 4), x_m=round(float(at.x_m), 4), y_m=round(float(at.y_m), 4),
        layer=str(at.layer), clearance_m=round(float(at.clearance_m), 4))
    # Python's round of Python floats (.tolist(): no numpy scalar per number), as before
    trace = tuple((round(t, 3), round(c, 4)) for t, c in np.asarray(sim.clearance_trace, dtype=float).tolist())
    rows = np.asarray(sim.trajectory, dtype=float)[:, :6].tolist()  # six columns for the charts; result.json thins
    trajectory = tuple((round(t, 4), round(x, 4), round(y, 4), round(yaw, 4), round(v, 4), round(w, 4))
                       for t, x, y, yaw, v, w in rows)
    return SimReport(
        reached=bool(sim.reached),
        reason=str(getattr(sim.reason, "value", sim.reason)),
        time_s=float(sim.time_s),
        distance_m=float(sim.distance_m),
        min_clearance_m=float(sim.min_clearance_m),
        max_cross_track_m=float(sim.max_cross_track_m),
        collisions=tuple(CollisionReport(float(c.t), float(c.x), float(c.y), str(c.layer)) for c in sim.collisions),
        kinematic_estimate_s=float(estimate_s),
        trajectory=trajectory,
        wall_time_s=float(wall_time_s),
        min_clearance_at=closest,
        clearance_trace=trace,
    )


def standing_still(layout: Layout, config: RunConfig, xy: np.ndarray[Any, Any], heading: float | None) -> SimReport:
    """The twin's result for a route of zero length: reached at t = 0 without moving.

    Its body clearance is the footprint's at the pose, measured as the twin measures it (the robot stands there:
    a route of no length is no reason to measure less), for every heading when the start has none (the body may
    stand any way); a footprint overlapping an obstacle is a collision there."""
    from planner.body_turns import footprint_rings
    from reports.model import ClearancePoint, CollisionReport, SimReport
    from twin.types import RobotSpec

    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    x, y = float(xy[0]), float(xy[1])
    if heading is None:  # any heading: the circle the footprint's corners sweep
        clearance = float(shapely.distance(shapely.points((x, y)), layout.obstacles)) - float(robot.half_diagonal_m)
    else:
        ring = footprint_rings(np.array([[x, y]]), np.array([float(heading)]), float(robot.length_m),
                               float(robot.width_m))[0]
        clearance = float(shapely.distance(shapely.polygons(ring), layout.obstacles))
    clearance = math.inf if layout.obstacles.is_empty else max(0.0, clearance)
    layer = obstacle_layer_near(layout, (x, y))
    yaw = 0.0 if heading is None else float(heading)
    collisions = (CollisionReport(t_s=0.0, x_m=round(x, 4), y_m=round(y, 4), layer=layer),) if clearance <= 0.0 else ()
    return SimReport(
        reached=True, reason="reached", time_s=0.0, distance_m=0.0, min_clearance_m=clearance,
        max_cross_track_m=0.0, collisions=collisions, kinematic_estimate_s=0.0,
        trajectory=((0.0, round(x, 4), round(y, 4), round(yaw, 4), 0.0, 0.0),), wall_time_s=0.0,
        min_clearance_at=ClearancePoint(t_s=0.0, x_m=round(x, 4), y_m=round(y, 4), layer=layer,
                                        clearance_m=round(clearance, 4)),
    )


def obstacle_layer_near(layout: Layout, xy: tuple[float, float]) -> str:
    """The name of the obstacle layer nearest a point (for messages that say what the robot came close to)."""
    layers: Mapping[str, Any] = getattr(layout, "obstacles_by_layer", {}) or {}
    if not layers:
        return "obstacle"
    point = shapely.points(xy)
    return min(layers, key=lambda name: float(shapely.distance(point, layers[name])))
