"""The response to one alarm: from the robot's pose (or its dock) to the probe's approach pose, facing the probe.

:func:`dispatch` is the Python API of ``firetwin alarm``; :func:`respond` is the planning part that
``firetwin coverage`` runs for every probe on one shared cost field, so that both give the same route for the
same probe and parameters. The approach rule is :func:`planner.approach.choose_approach` (the one rule, also used
by ``run --probe`` through :func:`planner.approach.approach_cell`).

A warm process with the grid built answers without the twin in a few milliseconds (``benchmarks/bench_coverage.py``).

Examples
--------
>>> from firetwin.config import RunConfig
>>> from firetwin.stages import grid_stage, load_stage
>>> config = RunConfig(simulate=False)
>>> layout = load_stage(config); grid = grid_stage(layout, config).grid
>>> response = dispatch("P-017", layout=layout, grid=grid, config=config)
>>> response.reachable, response.length_m > 0, response.estimated_response_s > 0
(True, True, True)
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

import planner
from basis.errors import ConfigError
from firetwin.config import RunConfig
from planner.body import BodyGrids
from planner.approach import Approach, TravelModel, arrival_heading, choose_approach, wrap_angle
from planner.costfield import CostField, cost_field
from reports.coverage import ProbeResponse, ProbeSim

if TYPE_CHECKING:
    from cad_import import Layout

__all__ = ["ProbeResponse", "ProbeSim", "Sources", "TwinTask", "approach_model", "dispatch", "find_probe", "respond", "run_twin_task",
           "sources_for", "twin_task"]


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
        names = [dock] if isinstance(dock, str) else list(dock)
        for name in names:
            if name not in layout.docks:
                raise ConfigError(f"--dock: no dock named {name!r} (the drawing has: {', '.join(sorted(layout.docks))})")
        names = sorted(set(names))
    poses = [layout.docks[n] for n in names]
    return Sources(tuple(names), tuple((float(p[0]), float(p[1])) for p in poses),
                   tuple(float(p[2]) for p in poses))


def find_probe(layout: Layout, address: str) -> tuple[float, float]:
    """The floor position of the probe with ``address``.

    Raises
    ------
    ConfigError
        No probe has that address (names the closest known addresses).
    """
    if address in layout.probes:
        x, y = layout.probes[address]
        return (float(x), float(y))
    if not layout.probes:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no probes")
    close = difflib.get_close_matches(address, sorted(layout.probes), n=5, cutoff=0.3)
    hint = ", ".join(close) if close else ", ".join(sorted(layout.probes)[:5])
    raise ConfigError(f"no probe with address {address!r} (closest known: {hint}; the drawing has {len(layout.probes)})")


def source_field(grid: planner.OccupancyGrid, sources: Sources, config: RunConfig) -> CostField:
    """The cost field of the sources on the grid (one multi-source Dijkstra with the config's move set)."""
    try:
        return cost_field(grid, list(sources.xy), moves=config.moves)
    except planner.PlanningError as error:
        where = ", ".join(n or f"({x:.2f}, {y:.2f}) m" for n, (x, y) in zip(sources.names, sources.xy))
        raise ConfigError(f"start {where}: {error}") from None


def approach_model(config: RunConfig) -> TravelModel:
    """The approach rule's model under ``config``: the robot's limits and footprint and the safety distance its
    final rotation on the spot must keep. ``run --probe`` must pass the same to
    :func:`planner.approach.approach_cell` (``model=approach_model(config)``)."""
    from twin.types import RobotSpec

    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    return TravelModel(speed_mps=robot.v_max, omega_max=robot.omega_max, alpha_max=robot.alpha_max,
                       body_length_m=robot.length_m, body_width_m=robot.width_m, safety_m=config.safety_m)


def _unreachable(address: str, probe: tuple[float, float], approach: Approach, grid: planner.OccupancyGrid,
                 config: RunConfig) -> ProbeResponse:
    reason = approach.reason
    if approach.max_clearance_m is not None:
        # the grid is inflated by clearance_m for safety_m; the same body connects with this much less safety
        safety = approach.max_clearance_m - (grid.clearance_m - config.safety_m)
        reason += (f" (largest safety distance that would connect: {max(0.0, math.floor(safety * 100) / 100):.2f} m)"
                   if safety > 0 else " (the body does not fit even without a safety distance)")
    return ProbeResponse(address, probe, False, reason, None, None, None, None, None, None, None, None, ())


def respond(
    address: str,
    *,
    layout: Layout,
    grid: planner.OccupancyGrid,
    config: RunConfig,
    sources: Sources,
    field: CostField,
    probe_xy: tuple[float, float] | None = None,
    prepared: BodyGrids | None = None,
) -> tuple[ProbeResponse, float | None, float]:
    """Plan the response to one probe on a cost field of ``sources`` (no twin).

    Returns
    -------
    (ProbeResponse, start heading (rad or None), final turn (rad))
        The response, and what the twin needs besides the waypoints.
    """
    from firetwin.stages import plan_route, route_from_dock
    from twin.controller import rotation_time
    from twin.estimate import kinematic_time_estimate
    from twin.types import RobotSpec

    probe = probe_xy if probe_xy is not None else find_probe(layout, address)
    approach = choose_approach(grid, field, probe, radius_m=config.approach_radius_m, model=approach_model(config),
                               source_headings=list(sources.headings_rad))
    if not approach.reachable or approach.xy is None:
        return _unreachable(address, probe, approach, grid, config), None, 0.0
    owner = approach.source
    name, start_xy, heading = sources.names[owner], sources.xy[owner], sources.headings_rad[owner]
    # the route itself: the main method of `firetwin run` from the serving start's cell to the approach cell (the
    # same search and smoothing, so run --probe, alarm and coverage give the same route; the cost-field path of
    # equal cost may differ from A*'s among equal-cost paths, and so after smoothing)
    start_cell_xy = grid.cell_to_world(tuple(int(v) for v in field.source_cells[owner]))
    plan = plan_route(layout, grid, start_cell_xy, approach.xy, config, heading_rad=heading, prepared=prepared,
                      driven=("smoothed",))  # coverage and alarm drive the smoothed route only
    # the body plan moves the goal when the way into it leaves no room to turn: the robot stops there instead
    goal_xy = (float(plan.goal_xy[0]), float(plan.goal_xy[1]))
    if math.dist(goal_xy, approach.xy) > 1e-9:
        approach = dataclasses.replace(approach, xy=goal_xy, distance_m=math.dist(goal_xy, probe),
                                       facing_rad=math.atan2(probe[1] - goal_xy[1], probe[0] - goal_xy[0]))
    smoothed_xy = np.asarray(plan.smoothed_xy, dtype=np.float64).reshape(-1, 2)
    clearance = min(grid.guaranteed_clearance_m, grid.clearance_m)
    route = route_from_dock(start_xy, smoothed_xy, layout.obstacles, clearance)
    arrival = arrival_heading(route, heading if heading is not None else 0.0)
    facing = approach.facing_rad if approach.facing_rad is not None else arrival
    final_turn = float(wrap_angle(facing - arrival))
    metrics = planner.path_metrics(route)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    moving = len(route) >= 2 and metrics.length > 1e-6
    estimate = kinematic_time_estimate(route, robot, start_heading_rad=heading) if moving else (
        rotation_time(float(wrap_angle(arrival - heading)), robot.omega_max, robot.alpha_max)
        if heading is not None else 0.0)
    estimate += rotation_time(final_turn, robot.omega_max, robot.alpha_max) if abs(final_turn) > 1e-9 else 0.0
    planned = float(shapely.distance(shapely.LineString(route) if len(route) > 1 else shapely.points(route[0]),
                                     layout.obstacles))
    timed = dispatch_timed(layout, config, route, heading, arrival + final_turn if abs(final_turn) > 1e-9 else None,
                           prepared) if moving else None
    bound_length, bound_s = dispatch_bound(layout, config, route, goal_xy)
    response = ProbeResponse(
        address=address,
        probe_m=(round(probe[0], 4), round(probe[1], 4)),
        reachable=True,
        reason="",
        dock=name,
        approach_m=(round(goal_xy[0], 4), round(goal_xy[1], 4)),
        approach_distance_m=float(approach.distance_m),
        length_m=float(metrics.length),
        inflection_points=int(metrics.inflection_points),
        cumulative_turn_deg=float(metrics.cumulative_turn_deg + abs(math.degrees(final_turn))),
        final_turn_deg=float(math.degrees(final_turn)),
        estimated_response_s=float(timed.estimate_s if timed is not None else estimate),
        waypoints_m=tuple((round(float(x), 4), round(float(y), 4)) for x, y in route),
        planned_clearance_m=planned,
        route_method="timed" if timed is not None else "smoothed",
        paper_estimated_response_s=float(estimate),
        bound_s=bound_s,
        bound_length_m=bound_length,
    )
    return response, heading, final_turn


# ---------------------------------------------------------------------------------- issue 19: the timed route
def dispatch_timed(layout: Layout, config: RunConfig, route: np.ndarray, heading: float | None,
                   facing: float | None, prepared: BodyGrids | None) -> Any:
    """The timed route alarm and coverage dispatch (:func:`planner.timed.timed_route` of the smoothed route),
    or ``None`` where none keeps the clearances (the paper's route is dispatched then)."""
    from firetwin.stages import body_for
    from planner.timed import timed_route
    from twin.types import RobotSpec

    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    try:
        return timed_route(layout, route, heading, facing, robot, config.safety_m,
                           tracking_margin_m=body_for(config).tracking_margin_m,
                           index=prepared.index if prepared is not None else None)
    except ValueError:
        return None


def dispatch_bound(layout: Layout, config: RunConfig, route: np.ndarray,
                   goal_xy: tuple[float, float]) -> tuple[float | None, float | None]:
    """``(length m, time s)`` of the response's physical lower bound from the route's start to the approach
    point (:func:`planner.timed_graph.response_lower_bound`), ``(None, None)`` when not connected."""
    from planner.timed_graph import response_lower_bound
    from twin.types import RobotSpec

    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    length, time_s = response_lower_bound(layout.obstacles, layout.bounds, route[0], goal_xy,
                                          clearance_m=robot.width_m / 2 + config.safety_m, v_max=robot.v_max,
                                          a_max=robot.a_max)
    return (length, time_s) if math.isfinite(length) else (None, None)


# ----------------------------------------------------------------------------------------------- the twin
@dataclass(frozen=True, slots=True)
class TwinTask:
    """One probe's route for the twin, self-contained and picklable (a worker needs nothing else).

    ``layout_fields`` are the :class:`cad_import.Layout` fields the twin reads, as plain values (a Layout holds
    read-only mapping proxies, which do not pickle; the import records are left out); ``config`` gives the robot,
    time step and safety distance.
    """

    address: str
    layout_fields: Mapping[str, Any]
    config: RunConfig
    route_xy: tuple[tuple[float, float], ...]
    heading_rad: float | None
    final_turn_rad: float
    probe_xy: tuple[float, float] = (math.nan, math.nan)
    timed: bool = False  # issue 19: drive the timed route, the final rotation in the twin


#: the Layout fields a twin task carries (what the scene, the run and the clearance measure read)
TWIN_LAYOUT_FIELDS = ("obstacles", "bounds", "probes", "docks", "units", "obstacles_by_layer", "source")


def _plain(value: Any) -> Any:
    return dict(value) if isinstance(value, Mapping) else value


def twin_task(layout: Layout, config: RunConfig, response: ProbeResponse, heading_rad: float | None,
              final_turn_rad: float) -> TwinTask:
    """The twin task of a reachable probe's response."""
    fields = {name: _plain(getattr(layout, name)) for name in TWIN_LAYOUT_FIELDS}
    return TwinTask(response.address, fields, config, response.waypoints_m, heading_rad, final_turn_rad,
                    response.probe_m, timed=response.route_method == "timed")


#: angular step of the final rotation's footprint samples, radians (a corner moves at most half-diagonal * step / 2
#: between a sample and the nearest one, which is subtracted from the measured clearance)
TURN_SAMPLE_RAD = math.radians(1.0)


def final_rotation(
    layout: Layout, robot: Any, x: float, y: float, yaw: float, probe_xy: tuple[float, float], cell_m: float
) -> tuple[float, float]:
    """The rotation in place from the twin's final pose to face the probe: (angle rad, body clearance m).

    The clearance is the exact footprint distance to the obstacles at samples every :data:`TURN_SAMPLE_RAD`,
    minus the largest distance a footprint corner moves between samples (a lower bound of the swept clearance).
    No rotation (0, inf) when the robot stands under the probe (within half a cell) or no probe is given.
    """
    from twin.sim import min_clearance

    px, py = probe_xy
    if not (math.isfinite(px) and math.isfinite(py)) or math.hypot(px - x, py - y) < 0.5 * cell_m:
        return 0.0, math.inf
    turn = float(wrap_angle(math.atan2(py - y, px - x) - yaw))
    count = max(2, int(math.ceil(abs(turn) / TURN_SAMPLE_RAD)) + 1)
    yaws = yaw + np.linspace(0.0, turn, count)
    samples = np.column_stack([np.zeros(count), np.full(count, x), np.full(count, y), yaws])
    step = abs(turn) / (count - 1)
    return turn, float(min_clearance(layout, samples, robot)) - robot.half_diagonal_m * step / 2


def run_twin_task(task: TwinTask) -> ProbeSim:
    """Drive one route in a fresh twin scene and add the final rotation in place (a module-level task function).

    The rotation in place to face the probe is not driven by the twin (its follower stops at the last waypoint):
    it starts from the twin's final pose, its time is the kinematic rotation time, and its body clearance is
    measured on footprint samples (:func:`final_rotation`).
    """
    from cad_import import Layout
    from firetwin.pipeline import sim_failures
    from firetwin.stages import drive_stage
    from twin.scene import Scene
    from twin.controller import rotation_time
    from twin.types import RobotSpec

    layout = Layout(**task.layout_fields)
    config = task.config
    route = np.asarray(task.route_xy, dtype=np.float64)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    if task.timed:
        return _run_timed_task(task, layout, route)
    with Scene(layout, dt=config.dt) as scene:
        report = drive_stage(layout, route, config, heading_rad=task.heading_rad, scene=scene)
    _t_end, x_end, y_end, yaw_end = (float(v) for v in report.trajectory[-1][:4])
    turn, turn_clearance = final_rotation(layout, robot, x_end, y_end, yaw_end, task.probe_xy, config.cell_m)
    turn_s = rotation_time(turn, robot.omega_max, robot.alpha_max) if abs(turn) > 1e-9 else 0.0
    clearance = min(float(report.min_clearance_m), turn_clearance)
    failures = list(sim_failures(report, config))
    if clearance < report.min_clearance_m and clearance < config.safety_m - 1e-3:
        failures.append(f"turning in place to face the probe, the body may come within {clearance:.3f} m of an "
                        f"obstacle: below the safety distance {config.safety_m:g} m")
    return ProbeSim(
        reached=bool(report.reached),
        time_s=float(report.time_s) + turn_s,
        collisions=len(report.collisions),
        min_clearance_m=clearance,
        reason=str(report.reason),
        drive_time_s=float(report.time_s),
        turn_time_s=turn_s,
        failures=tuple(failures),
    )


def _run_timed_task(task: TwinTask, layout: Layout, route: np.ndarray) -> ProbeSim:
    """The twin's run of the timed route: the final rotation to face the probe is driven in the physics run (its
    clearance is the twin's own), so no kinematic turn is added."""
    from firetwin.pipeline import sim_failures
    from firetwin.stages import drive_stage
    from twin.scene import Scene

    facing = None
    if abs(task.final_turn_rad) > 1e-9:
        facing = float(arrival_heading(route, task.heading_rad if task.heading_rad is not None else 0.0)
                       + task.final_turn_rad)
    with Scene(layout, dt=task.config.dt) as scene:
        report = drive_stage(layout, route, task.config, heading_rad=task.heading_rad, scene=scene, timed=True,
                             facing_rad=facing)
    return ProbeSim(reached=bool(report.reached), time_s=float(report.time_s), collisions=len(report.collisions),
                    min_clearance_m=float(report.min_clearance_m), reason=str(report.reason),
                    drive_time_s=float(report.time_s), turn_time_s=0.0,
                    failures=tuple(sim_failures(report, task.config)))


def dispatch(
    address: str,
    *,
    layout: Layout,
    grid: planner.OccupancyGrid,
    config: RunConfig,
    dock: str | None = None,
    from_pose: tuple[float, float, float | None] | tuple[float, float] | None = None,
    field: CostField | None = None,
    prepared: BodyGrids | None = None,
) -> ProbeResponse:
    """The response to the alarm of probe ``address``: route, turns, estimated (and simulated) response time.

    Parameters
    ----------
    address : str
        The probe's address code.
    layout : Layout
        The drawing, metres.
    grid : OccupancyGrid
        The planning grid of ``layout`` under ``config`` (:func:`firetwin.stages.grid_stage`).
    config : RunConfig
        Planning and twin parameters; ``config.simulate`` drives the route in the twin.
    dock : str, optional
        Start from this dock (with its heading). Default: every dock of the drawing, the one that reaches the
        probe first serves it (as in ``firetwin coverage``).
    from_pose : (x, y) or (x, y, heading_rad), optional
        Start from this pose instead (metres, radians; no heading: facing the first segment).
    field : CostField, optional
        The cost field of the same start(s) on ``grid``, when the caller keeps one (saves one search, ~10 ms on the
        reference warehouse at 10 cm).
    prepared : planner.body.BodyGrids, optional
        :func:`firetwin.stages.prepare_body` of ``layout`` and ``grid``, when the caller keeps it (saves the turning
        grid and the obstacle index of the body planner).

    Returns
    -------
    ProbeResponse
        ``reachable`` False with the ``reason`` when no approach point can be reached (not an exception).

    Raises
    ------
    ConfigError
        Unknown address (names the closest known addresses), unknown dock, a start off the grid.
    """
    if dock is not None and from_pose is not None:
        raise ConfigError("give either dock or from_pose, not both")
    probe = find_probe(layout, address)
    sources = sources_for(layout, dock=dock, from_pose=from_pose)
    if field is None:
        field = source_field(grid, sources, config)
    elif field.shape != grid.shape or len(field.source_cells) != len(sources.xy):
        raise ConfigError("field: the cost field was not computed for these starts on this grid")
    response, heading, final_turn = respond(address, layout=layout, grid=grid, config=config, sources=sources,
                                            field=field, probe_xy=probe, prepared=prepared)
    if not config.simulate or not response.reachable:
        return response
    sim = run_twin_task(twin_task(layout, config, response, heading, final_turn))
    return dataclasses.replace(response, sim=sim)
