"""Re-planning in the twin for one alarm (``run --obstacle-at T:x1,y1,x2,y2``): the planner side of
:func:`twin.replan.drive_with_replanning`.

The alarm starts where ``run`` starts (``--start`` with its heading, ``--dock``, or the first dock:
:func:`firetwin.stages.endpoints_stage`), and its route is the one route of every command
(:func:`firetwin.dispatch.respond`, the route ``run`` plans). The robot drives the route it is dispatched on
(:attr:`firetwin.route.Route.dispatch_method`): the timed route where there is one, with its final rotation to face
the probe, as ``run``'s ``timed`` row is driven; else the paper's route as given, then the rotation in place to face
the probe (:func:`firetwin.route.face_the_probe`'s measure). The robot's map at a re-plan is the drawing plus what its
sensor saw (each new point a square of one cell, on the layer ``SENSED (twin)``): the grid is built again from it and
the one route function (:func:`firetwin.route.make_route`) plans from the standing pose (with its heading) to the
same approach point, turned to face the probe; the new route is dispatched by the same rule. The same route is driven
once without obstacles for the time lost: that baseline is the twin time ``run`` reports for the dispatched route.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

import planner
from basis.errors import ConfigError
from firetwin.config import RunConfig
from planner.methods import DISPATCH_METHOD, MAIN_METHOD
from twin.replan import AppearingObstacle, RangeSensor, ReplanRun, Replanner

if TYPE_CHECKING:
    from cad_import import Layout
    from firetwin.route import Sources
    from planner.timed import TimedRoute

__all__ = ["REPLAN_FILE", "SENSED_LAYER", "ReplanReport", "facing_the_probe", "replan_dict", "replan_run", "replanner",
           "run_sources", "sensed_layout", "write_replanning"]

#: the layer of the sensed points in the robot's map
SENSED_LAYER = "SENSED (twin)"


@dataclass(frozen=True, slots=True, eq=False)
class ReplanReport:
    """One alarm driven with obstacles appearing: the data ``result.json`` and the report need.

    Attributes
    ----------
    address : str
        The probe.
    run : ReplanRun
        The twin's run with its re-plans (original route, sensed points, every new route).
    baseline_time_s : float
        The same route driven without the obstacles, seconds (the twin time ``run`` reports for the dispatched
        route, its final rotation to face the probe included).
    time_lost_s : float
        ``run.time_s - baseline_time_s`` (when both reached), seconds.
    safety_m : float
        The safety distance the body must keep.
    failures : tuple[str, ...]
        Not reached, a collision, the body closer than the safety distance (any instant, re-plans and the final
        rotation included).
    route_method : str
        The method of the route the robot was dispatched on (``"timed"``, or ``"smoothed"`` where the route has no
        timed route: :attr:`firetwin.route.Route.dispatch_method`).
    route_estimate_s : float
        That route's kinematic estimate, seconds (:attr:`firetwin.route.Route.dispatch_estimate_s`).
    """

    address: str
    run: ReplanRun
    baseline_time_s: float
    time_lost_s: float | None
    safety_m: float
    failures: tuple[str, ...]
    route_method: str = MAIN_METHOD.key
    route_estimate_s: float = math.nan

    @property
    def passed(self) -> bool:
        """No failure."""
        return not self.failures


def sensed_layout(layout: Layout, points: NDArray[np.float64], cell_m: float) -> Layout:
    """The robot's map: the drawing plus a square of one cell around every sensed point."""
    from cad_import.blockages import with_blockages

    half = cell_m / 2
    rects = [(float(x) - half, float(y) - half, float(x) + half, float(y) + half) for x, y in points]
    return with_blockages(layout, rects, flag="sensor", layer=SENSED_LAYER) if rects else layout


def replanner(layout: Layout, config: RunConfig, goal_xy: tuple[float, float], *,
              probe_xy: tuple[float, float] | None = None, timed: bool = False) -> Replanner:
    """The planner callback of :func:`twin.replan.drive_with_replanning` for ``goal_xy``: the one route function
    (:func:`firetwin.route.make_route`) on the robot's map, from the standing pose; its driven polyline.

    ``probe_xy``: the route ends turned to face the probe (its final rotation in the route's estimate and in its
    timed route). ``timed``: the route the robot is dispatched on, as ``alarm`` dispatches: its timed route
    (:func:`firetwin.route.timed_of` on the robot's map, a :class:`planner.timed.TimedRoute`) where there is one,
    else the driven polyline."""
    from firetwin.route import given_route, make_route, sources_for, timed_of
    from firetwin.stages import grid_stage

    def replan(pose: tuple[float, float, float], points: NDArray[np.float64]) -> NDArray[np.float64] | TimedRoute | None:
        x, y, yaw = pose
        known = sensed_layout(layout, points, config.cell_m)
        grid = grid_stage(known, config).grid
        # the robot stands where it braked: on a cell of the travel grid's inflated zone (a timed route's arcs keep
        # the body's clearance, not the grid's centre clearance) its search starts from the nearest free cell, as
        # from a dock, the route joined to its pose
        standing = config if not (grid.in_bounds((x, y)) and grid.blocked[grid.world_to_cell((x, y))]) else \
            dataclasses.replace(config, snap=True)
        try:
            route = make_route(known, grid, standing, sources=sources_for(known, from_pose=(x, y, yaw)),
                               goal_xy=goal_xy, timed=False)
        except (planner.PlanningError, ConfigError):
            return None
        if probe_xy is not None and route.moving:  # the same polylines, ending turned to face the probe
            route = given_route(known, config, route.planned_xy, driven_xy=route.driven_xy, heading_rad=yaw,
                                probe_xy=probe_xy)
        if timed:
            dispatched = timed_of(known, config, route).timed
            if dispatched is not None and route.moving:
                return dispatched
        if route.start_clearance_m < config.safety_m - 1e-3:  # the paper's route from here: as build_route refuses it
            return None
        driven: NDArray[np.float64] = np.asarray(route.driven_xy, dtype=np.float64).reshape(-1, 2)
        return driven if len(driven) >= 2 else None

    return replan


def run_sources(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, address: str,
                dock: str | None = None) -> Sources:
    """Where ``run`` starts the alarm of ``address`` (:func:`firetwin.stages.endpoints_stage`, as
    :func:`firetwin.pipeline.run_pipeline` takes it): ``config.start_xy`` with its heading (a pose, or a point as
    given or snapped), ``dock`` or ``config.dock`` with its heading, or the drawing's first dock.

    Raises
    ------
    ConfigError
        Unknown probe or dock, a drawing without a dock and no start, a start on an obstacle.
    """
    from dataclasses import replace

    from firetwin.route import endpoint_sources
    from firetwin.stages import endpoints_stage

    start = config if dock is None else replace(config, dock=dock, start_xy=None, start_heading_rad=None,
                                                start_is_pose=False)
    try:
        ends = endpoints_stage(layout, grid, replace(start, goal_xy=None, probe=address))
    except planner.PlanningError as error:  # a start on an obstacle (the same refusal as run's)
        raise ConfigError(str(error)) from None
    return endpoint_sources(ends)


def facing_the_probe(layout: Layout, run: ReplanRun, config: RunConfig, probe_xy: tuple[float, float] | None
                     ) -> ReplanRun:
    """A run that ended on a polyline (the paper's follower) with its rotation in place to face the probe, as
    :func:`firetwin.route.face_the_probe` adds it to ``run``'s twin run (its time added, the footprint's clearance
    during it measured, here against the drawing and the boxes there by then). A run on a timed route drove the
    rotation in the twin already; a run that did not arrive does not turn."""
    from dataclasses import replace

    import shapely

    from firetwin.route import NO_TURN_RAD, facing_turn, rotation_clearance
    from twin.controller import rotation_time
    from twin.types import RobotSpec

    if probe_xy is None or run.final_timed or not run.reached or not len(run.trajectory):
        return run
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    # the end pose as run's twin report keeps it (rounded to 0.1 mm and 1e-4 rad: firetwin.stages.sim_report), which
    # face_the_probe turns from: the same turn, time and clearance
    _t, x, y, yaw = (round(float(v), 4) for v in run.trajectory[-1][:4])
    turn, _facing = facing_turn((x, y), yaw, probe_xy, config.cell_m)
    if abs(turn) <= NO_TURN_RAD:
        return run
    turn_s = rotation_time(turn, robot.omega_max, robot.alpha_max)
    boxes = [shapely.box(*o.rect) for o in run.obstacles if o.t_s <= run.time_s + turn_s]
    world = shapely.union_all([layout.obstacles, *boxes]) if boxes else layout.obstacles
    clearance = rotation_clearance(world, robot, (x, y), yaw, turn)
    return replace(run, time_s=run.time_s + turn_s, min_clearance_m=min(run.min_clearance_m, clearance))


def replan_run(
    layout: Layout,
    config: RunConfig,
    address: str,
    obstacles: Sequence[AppearingObstacle],
    *,
    dock: str | None = None,
    sensor: RangeSensor = RangeSensor(),
) -> ReplanReport:
    """Respond to probe ``address`` from where ``run`` starts (:func:`run_sources`: ``config.start_xy`` and its
    heading, ``dock`` / ``config.dock``, or the first dock) with ``obstacles`` appearing; re-plan when the sensor
    sees them. The robot drives the dispatched route (the timed route where there is one) to the end, facing the
    probe.

    Raises
    ------
    ConfigError
        Unknown probe or dock, an unreachable probe (before any obstacle), a start at the approach point (nothing
        to drive), a sensor too short-sighted.
    """
    from firetwin.dispatch import respond
    from firetwin.route import drive_as_given, source_field
    from firetwin.stages import follower_for, grid_stage, prepare_body
    from twin.replan import drive_with_replanning
    from twin.types import RobotSpec

    grid = grid_stage(layout, config).grid
    sources = run_sources(layout, grid, config, address, dock)
    field = source_field(grid, sources, config)
    response, planned = respond(address, layout=layout, grid=grid, config=config, sources=sources, field=field,
                                prepared=prepare_body(layout, grid, config), bound=False)
    if not response.reachable or planned is None:
        raise ConfigError(f"{address}: unreachable before any obstacle appears: {response.reason}")
    if not planned.moving:
        raise ConfigError(f"{address}: the start is the approach point already: there is no route for an obstacle "
                          f"to block")
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    common: dict[str, Any] = dict(clearance_m=min(grid.guaranteed_clearance_m, grid.clearance_m), robot=robot,
                                  sensor=sensor, dt=config.dt, max_time_s=config.max_time_s,
                                  start_heading_rad=planned.start.heading_rad,
                                  follower=drive_as_given(follower_for(config)), timed=planned.timed)
    route = np.asarray(planned.driven_xy, dtype=np.float64)
    probe_xy = planned.goal.probe_xy
    callback = replanner(layout, config, planned.goal.xy, probe_xy=probe_xy, timed=True)
    baseline = facing_the_probe(layout, drive_with_replanning(layout, route, callback, obstacles=(), **common),
                                config, probe_xy)
    run = facing_the_probe(layout, drive_with_replanning(layout, route, callback, obstacles=obstacles, **common),
                           config, probe_xy)
    failures = []
    if not run.reached:
        failures.append(f"{address}: not reached with the obstacle{'s' if len(obstacles) > 1 else ''} ({run.reason})")
    if run.collisions:
        failures.append(f"{address}: {run.collisions} collision{'s' if run.collisions > 1 else ''} during the run")
    if run.min_clearance_m < config.safety_m - 1e-3:
        failures.append(f"{address}: the body came within {run.min_clearance_m:.3f} m of an obstacle (safety "
                        f"distance {config.safety_m:g} m), re-plans and the final turn included")
    lost = run.time_s - baseline.time_s if run.reached and baseline.reached else None
    return ReplanReport(address, run, float(baseline.time_s), lost, config.safety_m, tuple(failures),
                        route_method=planned.dispatch_method, route_estimate_s=planned.dispatch_estimate_s)


def _pairs(points: Any) -> list[list[float]]:
    return [[round(float(x), 4), round(float(y), 4)] for x, y in np.asarray(points).reshape(-1, 2)]


def replan_dict(report: ReplanReport) -> dict[str, Any]:
    """The ``replanning`` block for ``result.json``: sensor, obstacles, every re-plan, time lost, verdict."""
    run = report.run
    sensor = run.sensor
    return {
        "probe": report.address,
        "route_method": report.route_method,
        "route_estimate_s": round(report.route_estimate_s, 4) if math.isfinite(report.route_estimate_s) else None,
        "passed": report.passed,
        "failures": list(report.failures),
        "reached": run.reached,
        "reason": run.reason,
        "time_s": round(run.time_s, 4),
        "baseline_time_s": round(report.baseline_time_s, 4),
        "time_lost_s": None if report.time_lost_s is None else round(report.time_lost_s, 4),
        "min_clearance_m": round(run.min_clearance_m, 4) if math.isfinite(run.min_clearance_m) else None,
        "collisions": run.collisions,
        "sensor": {"range_m": sensor.range_m, "fov_deg": round(math.degrees(sensor.fov_rad), 3),
                   "rays": sensor.rays, "rate_hz": sensor.rate_hz, "height_m": sensor.height_m},
        "obstacles": [{"t_s": o.t_s, "rect_m": list(o.rect), "height_m": o.height_m} for o in run.obstacles],
        "original_route_m": _pairs(run.original_route),
        "final_route_m": _pairs(run.final_route),
        "replans": [{
            "time_s": round(r.time_s, 4), "detected_s": round(r.detected_s, 4), "braking_s": round(r.braking_s, 4),
            "pose": [round(r.pose[0], 4), round(r.pose[1], 4), round(r.pose[2], 6)],
            "sensed_box_m": [round(v, 4) for v in r.sensed_box], "route_m": _pairs(r.route),
            "added_route_s": None if r.added_route_s is None else round(r.added_route_s, 4),
            "planning_s": round(r.planning_s, 4), "stop_distance_m": round(r.stop_distance_m, 4),
            "route_method": DISPATCH_METHOD.key if r.timed else MAIN_METHOD.key,
        } for r in run.replans],
    }


#: the file ``run --obstacle-at`` writes beside ``result.json``
REPLAN_FILE = "replanning.json"


def write_replanning(config: RunConfig, obstacles: Sequence[AppearingObstacle], out_dir: Any,
                     *, on_warning: Any = None) -> ReplanReport:
    """``run --obstacle-at``: drive ``config.probe``'s alarm with the obstacles appearing and write
    ``DIR/replanning.html`` and ``DIR/replanning.json`` (atomically, the JSON last).

    Raises
    ------
    ConfigError
        ``--obstacle-at`` without ``--probe``, or an obstacle outside the drawing.
    """
    import json
    from pathlib import Path

    from basis.atomic import write_atomic
    from firetwin.stages import load_stage

    if config.probe is None:
        raise ConfigError("--obstacle-at needs --probe ADDRESS (the alarm whose route meets the obstacle)")
    layout = load_stage(config, on_warning=on_warning)
    minx, miny, maxx, maxy = layout.bounds
    for o in obstacles:
        x1, y1, x2, y2 = o.rect
        if x2 <= minx or x1 >= maxx or y2 <= miny or y1 >= maxy:
            raise ConfigError(f"--obstacle-at: {o.t_s:g}:{x1:g},{y1:g},{x2:g},{y2:g} lies outside the drawing")
    report = replan_run(layout, config, config.probe, obstacles, dock=config.dock)
    from reports.preview import geometry_rings
    from reports.replanning import render_replanning

    data = replan_dict(report)
    render_replanning(layout.bounds, geometry_rings(layout.obstacles), data, out_dir, drawing=layout.source)
    write_atomic(Path(out_dir) / REPLAN_FILE, json.dumps(data, indent=2, allow_nan=False) + "\n")
    return report
