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
import math
import threading
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any


import planner
from basis.errors import ConfigError
from firetwin.config import RunConfig
from firetwin.route import (
    Route,
    Sources,
    approach_model,
    bound_of,
    dispatch_clearance,
    dispatch_yaw_rate_swing,
    drive_dispatch,
    find_probe,
    make_route,
    paper_corner_rad,
    source_field,
    sources_for,
)
from planner.body import BodyGrids
from planner.costfield import CostField
from reports.coverage import ProbeResponse, ProbeSim

if TYPE_CHECKING:
    from cad_import import Layout
    from reports.model import SimReport

__all__ = ["ProbeResponse", "ProbeSim", "Sources", "TwinTask", "approach_model", "dispatch", "find_probe", "respond",
           "response_of", "run_twin_task", "source_field", "sources_for", "twin_task", "with_bound"]


def unreachable_response(address: str, probe: tuple[float, float], reason: str) -> ProbeResponse:
    """The response of a probe no route reaches: ``reason`` says why."""
    return ProbeResponse(address, probe, False, reason, None, None, None, None, None, None, None, None, ())


def response_of(route: Route, bound: tuple[float, float] | None = None, *,
                body_clearance_m: float | None = None, yaw_rate_swing_rps: float = 0.0,
                corner_rad: float = 0.0) -> ProbeResponse:
    """The coverage / alarm row of a route: the route's own numbers (no recomputation). Length, inflection points
    and turning angle are the planned route's (the paper's metrics); the estimate is the dispatched route's
    (:attr:`firetwin.route.Route.dispatch_method`: the timed one where there is one), the paper's route's estimate
    its comparison column; ``bound`` is :func:`firetwin.route.bound_of`; ``body_clearance_m``,
    ``yaw_rate_swing_rps`` and ``corner_rad`` the dispatched route's planned body clearance, yaw-rate swing
    and (the paper's route) largest corner on the move (:func:`firetwin.route.dispatch_clearance`,
    :func:`firetwin.route.dispatch_yaw_rate_swing`, :func:`firetwin.route.paper_corner_rad`; without the clearance
    the gate passes the probe only when the twin drives it)."""
    goal = route.goal
    assert goal.probe is not None and goal.probe_xy is not None
    return ProbeResponse(
        address=goal.probe,
        probe_m=(round(goal.probe_xy[0], 4), round(goal.probe_xy[1], 4)),
        reachable=True,
        reason="",
        dock=route.start.dock,
        approach_m=(round(goal.xy[0], 4), round(goal.xy[1], 4)),
        approach_distance_m=float(goal.distance_m),
        length_m=float(route.length_m),
        inflection_points=int(route.inflection_points),
        cumulative_turn_deg=float(route.turning_deg),
        final_turn_deg=float(math.degrees(route.final_turn_rad)),
        estimated_response_s=route.dispatch_estimate_s,
        waypoints_m=tuple((round(float(x), 4), round(float(y), 4)) for x, y in route.planned_xy),
        planned_clearance_m=float(route.planned_clearance_m),
        initial_rotation_deg=float(math.degrees(route.initial_rotation_rad)),
        driven_m=route.driven_xy,
        route_method=route.dispatch_method,
        paper_estimated_response_s=float(route.estimate_s),
        bound_s=None if bound is None else bound[1],
        bound_length_m=None if bound is None else bound[0],
        planned_body_clearance_m=None if body_clearance_m is None else float(body_clearance_m),
        yaw_rate_swing_rps=float(yaw_rate_swing_rps),
        paper_corner_deg=math.degrees(corner_rad),
    )


def with_bound(response: ProbeResponse, bound: tuple[float, float] | None) -> ProbeResponse:
    """The row with the response's lower bound ``(length m, time s)`` (:func:`firetwin.route.bound_of`)."""
    if bound is None:
        return response
    return dataclasses.replace(response, bound_length_m=bound[0], bound_s=bound[1])


def respond(
    address: str,
    *,
    layout: Layout,
    grid: planner.OccupancyGrid,
    config: RunConfig,
    sources: Sources,
    field: CostField,
    prepared: BodyGrids | None = None,
    bound: bool = True,
) -> tuple[ProbeResponse, Route | None]:
    """Plan the response to one probe on a cost field of ``sources`` (no twin): the row and its route
    (:func:`firetwin.route.make_route`, the one route of every command, with its timed route: the dispatched one);
    an unreachable probe is a row with the reason and no route. ``bound``: also the response's lower bound
    (:func:`firetwin.route.bound_of`, on drawings small enough for it)."""
    name, probe = find_probe(layout, address)
    try:
        route = make_route(layout, grid, config, sources=sources, probe=name, field=field, prepared=prepared)
    except planner.NoPathError as error:
        text = str(error)
        prefix = f"probe {name}: "
        return unreachable_response(name, probe, text[len(prefix):] if text.startswith(prefix) else text), None
    return response_of(route, bound_of(layout, route, config) if bound else None,
                       body_clearance_m=dispatch_clearance(layout, route, config),
                       yaw_rate_swing_rps=dispatch_yaw_rate_swing(route),
                       corner_rad=paper_corner_rad(route, config) if route.timed is None else 0.0), route


# ----------------------------------------------------------------------------------------------- the twin
@dataclass(frozen=True, slots=True)
class TwinTask:
    """One probe's route for the twin, self-contained and picklable (a worker needs nothing else).

    ``layout_fields`` are the :class:`cad_import.Layout` fields the twin reads, as plain values (a Layout holds
    read-only mapping proxies, which do not pickle; the import records are left out); ``config`` gives the robot,
    time step and safety distance; ``route`` is driven as given.
    """

    address: str
    layout_fields: Mapping[str, Any]
    config: RunConfig
    route: Route


#: the Layout fields a twin task carries (what the scene, the run and the clearance measure read; ``layers`` for the
#: obstacle kinds a layer map gives, which set the scene's extrusion heights as in ``run``'s twin)
TWIN_LAYOUT_FIELDS = ("obstacles", "bounds", "probes", "docks", "units", "obstacles_by_layer", "source", "layers")


def _plain(value: Any) -> Any:
    return dict(value) if isinstance(value, Mapping) else value


def twin_task(layout: Layout, config: RunConfig, route: Route) -> TwinTask:
    """The twin task of a reachable probe's route."""
    fields = {name: _plain(getattr(layout, name)) for name in TWIN_LAYOUT_FIELDS}
    return TwinTask(route.goal.probe or "", fields, config, route)


def probe_sim(sim: SimReport, config: RunConfig) -> ProbeSim:
    """The coverage / alarm twin figures of a driven route (:func:`firetwin.route.drive_dispatch`'s report)."""
    from firetwin.verdict import sim_failures
    from reports.result_json import sample_trajectory

    keep = sim.min_clearance_at.t_s if sim.min_clearance_at is not None else None
    turn_s = max(0.0, float(sim.time_s) - float(sim.trajectory[-1][0])) if sim.trajectory else 0.0
    return ProbeSim(
        reached=bool(sim.reached),
        time_s=float(sim.time_s),
        collisions=len(sim.collisions),
        min_clearance_m=float(sim.min_clearance_m),
        reason=str(sim.reason),
        drive_time_s=float(sim.time_s) - turn_s,
        turn_time_s=turn_s,
        failures=tuple(sim_failures(sim, config)),
        trajectory=tuple(sample_trajectory(sim.trajectory, keep_t_s=keep)),
    )


def run_twin_task(task: TwinTask) -> ProbeSim:
    """Drive one route's dispatched route in the twin (:func:`firetwin.route.drive_dispatch`: the timed route with its
    final rotation, else the paper's route as given and the rotation in place to face the probe; a module-level task
    function). The scene of the task's drawing is reused from this thread's previous task when it was the same
    drawing (:func:`_scene_of`)."""
    from cad_import import Layout

    scene = _scene_of(Layout(**task.layout_fields), task.config.dt)
    # the scene's own layout (equal to the task's): simulate's check that the two agree is then an identity test
    sim = drive_dispatch(scene.layout, task.route, task.config, scene=scene)
    return probe_sim(sim, task.config)


class _Scenes(threading.local):
    """The twin scene of the drawing this thread drove last (one per thread: a Dask worker runs several tasks at
    once in threads, and two runs must never share a PyBullet client)."""

    scene: Any = None


_SCENES = _Scenes()


def _scene_of(layout: Layout, dt: float) -> Any:
    """The PyBullet scene of ``layout`` at time step ``dt``: the one of this thread's previous twin task when that
    task's layout was equal to ``layout`` (every field: the test :func:`twin.sim.simulate` applies to a scene it is
    given) and its time step the same, else a new one (the previous one closed). A coverage run's tasks all drive
    one drawing, and building its scene took 0.09 s a task on the reference warehouse; a run in a reused scene is
    bit for bit the run in a fresh one (the robot is loaded again for each run; tests/twin/test_sim.py), so a
    task's result still depends on its argument alone, in this process, a pool worker or a Dask worker."""
    from twin.scene import Scene

    previous = _SCENES.scene
    if previous is not None and not previous.closed and previous.dt == float(dt) and previous.layout == layout:
        return previous
    _SCENES.scene = None
    if previous is not None:
        previous.close()
    _SCENES.scene = Scene(layout, dt=dt)
    return _SCENES.scene


def _from_start(grid: planner.OccupancyGrid, sources: Sources, config: RunConfig) -> Sources:
    """A ``--from`` pose: with ``snap`` moved to the nearest free cell's centre, as ``run --start --snap`` moves a
    start; without, the route starts where the robot stands, its search from the nearest free cell (as from a dock;
    ``RunConfig.start_is_pose`` makes ``run`` take it so)."""
    from firetwin.stages import snap_to_free

    (x, y), heading = sources.xy[0], sources.headings_rad[0]
    minx, miny, maxx, maxy = grid.extent_xy
    if not config.snap or not (minx <= x <= maxx and miny <= y <= maxy):
        return sources  # off the grid: the cost field says so, naming --from
    (x, y), _distance = snap_to_free(grid, (x, y), f"--from ({x:g}, {y:g}) m")
    return Sources(sources.names, ((x, y),), (heading,))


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
    find_probe(layout, address)
    sources = sources_for(layout, dock=dock, from_pose=from_pose)
    if from_pose is not None:
        sources = _from_start(grid, sources, config)
    if field is None:
        field = source_field(grid, sources, config)
    elif field.shape != grid.shape or len(field.source_cells) != len(sources.xy):
        raise ConfigError("field: the cost field was not computed for these starts on this grid")
    response, route = respond(address, layout=layout, grid=grid, config=config, sources=sources, field=field,
                              prepared=prepared)
    if not config.simulate or route is None:
        return response
    return dataclasses.replace(response, sim=run_twin_task(twin_task(layout, config, route)))
