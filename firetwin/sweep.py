"""``firetwin sweep``: every combination of cell size, safety distance, method and start/goal pair, one row each.

The sweep is a composition of the run's stages (:mod:`firetwin.stages`): one task per (cell size, safety
distance) builds that grid once and plans every method for every goal on it (and drives the driven methods in one
twin scene with ``sim``). Tasks run through :func:`firetwin.executor.run_tasks` (in-process, local processes, or
a Dask scheduler) and come back in task order, so the result does not depend on how it ran. A pair without a path
is a row that says so, with the largest safety distance that would connect it on the same grid.

>>> from firetwin.sweep import sweep
>>> result = sweep(cells_m=(0.6, 0.3), safeties_m=(0.0,), methods="astar8safe,smoothed", jobs=1)
>>> [(r.cell_m, r.method, r.status) for r in result.rows]
[(0.6, 'astar8safe', 'no-path'), (0.6, 'smoothed', 'no-path'), (0.3, 'astar8safe', 'ok'), (0.3, 'smoothed', 'ok')]
>>> result.rows[0].max_safety_m is None  # a 60 cm grid cuts the dock off even without a safety distance
True
"""
from __future__ import annotations

import contextlib
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any


import planner
from basis.checks import check_finite
from basis.errors import ConfigError
from firetwin import ApiModule
from firetwin.config import RunConfig
from planner.methods import MAIN_METHOD, METHODS, RAW_METHOD, RouteMethod, parse_methods, route_method
from planner.types import Smoothing
from reports.sweep import STATUS_NO_PATH, STATUS_OK, SweepResult, SweepRow

if TYPE_CHECKING:
    from cad_import import Layout
    from firetwin.route import Route

#: ``progress(done, total)`` of the tasks (one per grid)
SweepProgress = Callable[[int, int], None]


@dataclass(frozen=True, slots=True)
class GridTask:
    """One grid of a sweep: the run config (its ``cell_m`` and ``safety_m`` set) and what to plan.

    Picklable (sent to worker processes or a Dask cluster); :func:`run_grid_task` needs nothing else. ``layout``
    is the already loaded drawing for a run in this process (a Layout does not pickle); None makes the task load
    the drawing itself (``load_stage``). ``drive``: with ``simulate``, the methods driven (keys of driven methods;
    None: every driven method in ``methods``); the others are planned only.
    """

    config: RunConfig
    methods: tuple[str, ...]
    probes: tuple[str | None, ...]
    simulate: bool
    layout: Layout | None = None
    drive: tuple[str, ...] | None = None


def machine_description() -> str:
    """The machine the timings come from: logical CPU count and processor model (Linux: /proc/cpuinfo)."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.lower().startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count() or 1}-core {model} ({platform.system()}, Python {platform.python_version()})"


def _no_path_row(base: dict[str, Any], error: planner.PlanningError, config: RunConfig) -> SweepRow:
    max_clearance = getattr(error, "max_clearance_m", None)
    from firetwin.stages import largest_safety_m

    return SweepRow(**base, status=STATUS_NO_PATH, max_safety_m=largest_safety_m(config, max_clearance),
                    message=" ".join(str(error).split()))


def _route_row(base: dict[str, Any], method: RouteMethod, plan: planner.PlanResult, route: Route) -> SweepRow:
    """A method's row: the route's own numbers (:class:`firetwin.route.Route`) and its search's figures."""
    smoothed = method.smoothing is not Smoothing.NONE
    timed = route.timed if method.timed else None  # the timed row: the timed route's length and estimate
    return SweepRow(
        **base,
        status=STATUS_OK,
        length_m=float(timed.length_m if timed is not None else route.length_m),
        inflection_points=int(route.inflection_points),
        cumulative_turn_deg=float(route.turning_deg),
        expanded_cells=int(plan.expanded),
        plan_time_s=float(plan.search_time_s + (plan.smooth_time_s if smoothed else 0.0)),
        los_checks=int(plan.los_checks) if smoothed else 0,
        min_clearance_m=float(route.planned_clearance_m),
        estimate_s=float(timed.estimate_s if timed is not None else route.estimate_s),
    )


class StartFields:
    """The cost field and the body's route fields of each start a grid task's routes leave from, made once per
    start (:func:`firetwin.route.start_fields`, as ``RoutePlanner`` keeps them): every route from it is read back
    from them instead of searching the whole grid again. Batched routes are identical to single ones (the searches' canonical
    parents, :mod:`planner.body_route`), so each row is the one ``run`` gives. With ``shared`` False (a task of one
    goal, or ``show_expanded`` off: a route's expanded cells are then its searches' settled cells, which a shared
    field counts over the whole grid) nothing is kept: the route's own searches stop at its goal."""

    def __init__(self, grid: planner.OccupancyGrid, config: RunConfig, prepared: Any, *, shared: bool) -> None:
        self.grid, self.config, self.prepared, self.shared = grid, config, prepared, shared
        self._by_start: dict[Any, tuple[Any, Any]] = {}

    def of(self, sources: Any) -> tuple[Any, Any]:
        """``(field, prepared)`` for ``sources`` (a :class:`firetwin.route.Sources`); ``(None, prepared)`` unshared."""
        if not self.shared:
            return None, self.prepared
        if sources not in self._by_start:
            from firetwin.route import start_fields

            self._by_start[sources] = start_fields(self.grid, sources, self.config, self.prepared)
        return self._by_start[sources]


def _pair_routes(layout: Layout, grid: planner.OccupancyGrid, config: RunConfig, methods: Sequence[RouteMethod],
                 starts: StartFields) -> dict[str, tuple[planner.PlanResult, Route] | planner.PlanningError]:
    """Every method's plan and route for one start/goal pair, or its planning error: the main route is
    :func:`firetwin.route.build_route` (as ``run`` makes it, from the start's shared fields); the other methods plan
    to its goal."""
    from firetwin.route import build_route, endpoint_sources, method_route
    from firetwin.stages import endpoints_stage, plan_stage, route_cells_xy

    try:
        ends = endpoints_stage(layout, grid, config)
        sources = endpoint_sources(ends)
        field, prepared = starts.of(sources)
        built = build_route(layout, grid, config, sources=sources, probe=ends.probe,
                            goal_xy=None if ends.probe is not None else ends.goal_xy, field=field,
                            prepared=prepared, timed=any(m.timed for m in methods))
    except (planner.PlanningError, ConfigError) as error:  # no free cell near the dock or the probe, no route
        failure = error if isinstance(error, planner.PlanningError) else planner.PlanningError(str(error))
        return {m.key: failure for m in methods}
    cx, cy = grid.cell_to_world(built.plan.start_cell)
    start = (float(cx), float(cy))
    out: dict[str, tuple[planner.PlanResult, Route] | planner.PlanningError] = {}
    for method in methods:
        if method.timed and built.route.timed is None:
            out[method.key] = planner.PlanningError("no timed route keeps the safety distance plus the tracking "
                                                    "margin along this route (the paper's route is dispatched)")
            continue
        if method.key in (MAIN_METHOD.key, RAW_METHOD.key) or method.timed:
            plan = built.plan
        else:
            try:
                plan = plan_stage(grid, start, built.route.goal.xy, config, (method,))[method.key]
            except planner.PlanningError as error:
                out[method.key] = error
                continue
        route = built.route if method.key == MAIN_METHOD.key or method.timed else method_route(
            layout, grid, config, built.route, route_cells_xy(method, plan), prepared)
        out[method.key] = (plan, route)
    return out


def run_grid_task(task: GridTask) -> tuple[SweepRow, ...]:
    """Build one grid and plan (and with ``simulate`` drive) every method for every goal on it; the rows.

    Module-level and free of process state, for :func:`firetwin.executor.run_tasks`.
    """
    from firetwin.route import drive_route, drive_timed_route
    from firetwin.stages import grid_stage, prepare_body

    config = task.config
    if task.layout is not None:
        layout = task.layout
    else:
        from firetwin.stages import load_stage

        layout = load_stage(config)
    methods = tuple(route_method(key) for key in task.methods)
    built = grid_stage(layout, config)
    grid = built.grid
    unknown = sorted(set(task.drive or ()) - {m.key for m in methods if m.driven})
    if unknown:
        raise ConfigError(f"GridTask.drive: {', '.join(unknown)} is not a driven method of this task "
                          f"({', '.join(m.key for m in methods if m.driven) or 'none'})")
    starts = StartFields(grid, config, prepare_body(layout, grid, config),
                         shared=len(task.probes) > 1 and config.show_expanded)
    common = {"cell_m": config.cell_m, "safety_m": config.safety_m, "clearance_m": float(grid.clearance_m),
              "grid_rows": grid.shape[0], "grid_cols": grid.shape[1], "grid_time_s": float(built.time_s)}
    rows: list[SweepRow] = []
    scene: Any = None
    with contextlib.ExitStack() as stack:
        for probe in task.probes:
            pair_config = replace(config, probe=probe) if probe is not None else config
            goal_label = f"probe {probe}" if probe is not None else "goal"
            base = {**common, "start": _start_label(layout, config), "goal": goal_label}
            outcomes = _pair_routes(layout, grid, pair_config, methods, starts)
            for method in methods:
                outcome = outcomes[method.key]
                if isinstance(outcome, planner.PlanningError):
                    rows.append(_no_path_row({**base, "method": method.key}, outcome, config))
                    continue
                plan, route = outcome
                row = _route_row({**base, "method": method.key, "start": route.start.label,
                                  "goal": route.goal.label}, method, plan, route)
                if task.simulate and method.driven and (task.drive is None or method.key in task.drive):
                    if scene is None:  # one scene per grid task, built when the first route is driven
                        from twin.scene import Scene

                        scene = stack.enter_context(Scene(layout, dt=config.dt))
                    sim = (drive_timed_route if method.timed else drive_route)(layout, route, config, scene=scene)
                    row = replace(row, sim_reached=bool(sim.reached), sim_reason=str(sim.reason),
                                  sim_time_s=float(sim.time_s), sim_min_clearance_m=float(sim.min_clearance_m),
                                  sim_collisions=len(sim.collisions))
                rows.append(row)
    return tuple(rows)


def _check_start_and_goal(layout: Layout, config: RunConfig, goals: tuple[str | None, ...]) -> None:
    """Refuse a missing dock or probe before any task runs (a task's endpoint error then only means "no path")."""
    from firetwin.stages import choose_dock, choose_probe

    if config.start_xy is not None:
        start = (float(config.start_xy[0]), float(config.start_xy[1]))
    else:
        _name, pose = choose_dock(layout, config.dock)
        start = (pose[0], pose[1])
    if goals == (None,) and config.goal_xy is None:
        choose_probe(layout, config.probe, start)


def _start_label(layout: Layout, config: RunConfig) -> str:
    if config.start_xy is not None:
        return f"start ({config.start_xy[0]:g}, {config.start_xy[1]:g}) m"
    return f"dock {config.dock if config.dock is not None else (sorted(layout.docks) or ['?'])[0]}"


def sweep_settings(config: RunConfig, simulate: bool) -> tuple[tuple[str, str], ...]:
    """What every row of a sweep shares besides its cell and safety, as the report shows it (the robot, the
    rasterisation, the approach radius, the what-if blockages and, driven, the twin's step and time limit)."""
    out = [("robot", f"{config.robot_length_m * 100:g} x {config.robot_width_m * 100:g} cm"),
           ("rasterisation", config.rasterisation),
           ("approach radius", f"{config.approach_radius_m:g} m")]
    if config.blocks:
        out.append(("what-if blockages", "; ".join(f"({x1:g}, {y1:g})-({x2:g}, {y2:g}) m"
                                                    for x1, y1, x2, y2 in config.blocks)))
    if simulate:
        out += [("twin step", f"{config.dt:.6g} s"), ("twin limit", f"{config.max_time_s:g} s")]
    return tuple(out)


def _lengths(values: Sequence[float], name: str, *, positive: bool) -> tuple[float, ...]:
    if isinstance(values, (int, float)):
        values = (values,)
    if not values:
        raise ConfigError(f"{name}: give at least one value")
    out: list[float] = []
    for value in values:
        number = check_finite(value, name, positive=positive, non_negative=not positive)
        if not any(math.isclose(number, v, abs_tol=1e-12) for v in out):
            out.append(number)
    return tuple(out)


def resolve_probes(layout: Layout, probes: str | Sequence[str] | None) -> tuple[str | None, ...]:
    """The goals of a sweep: None -> the default probe of ``run`` (one None entry); ``"all"`` -> every probe by
    address; otherwise the listed addresses (comma-separated text or a sequence), each checked against the drawing.

    Raises
    ------
    ConfigError
        An address the drawing does not have (``--probes``), or ``"all"`` on a drawing without probes.
    """
    if probes is None:
        return (None,)
    if isinstance(probes, str):
        items = [p.strip() for p in probes.split(",") if p.strip()]
    else:
        items = [str(p).strip() for p in probes]
    if not items:
        raise ConfigError("--probes: give probe addresses (comma-separated) or all")
    if items == ["all"]:
        if not layout.probes:
            raise ConfigError(f"--probes all: {layout.source or 'the drawing'} has no probes")
        return tuple(sorted(layout.probes))
    unknown = [p for p in items if p not in layout.probes]
    if unknown:
        raise ConfigError(f"--probes: no probe with address {unknown[0]!r} (the drawing has {len(layout.probes)}: "
                          f"{', '.join(sorted(layout.probes)[:8])}, ...)")
    return tuple(dict.fromkeys(items))


# long function: over 80 lines only through its docstring (60 lines of code)
def sweep(
    drawing: str | os.PathLike[str] | None = None,
    *,
    cells_m: Sequence[float] = (0.60, 0.30, 0.20, 0.10, 0.05),
    safeties_m: Sequence[float] = (0.0, 0.10, 0.15),
    methods: str | Sequence[RouteMethod] = METHODS,
    probes: str | Sequence[str] | None = None,
    base: RunConfig | None = None,
    simulate: bool = False,
    jobs: int | None = 1,
    scheduler: str | None = None,
    progress: SweepProgress | None = None,
    layout: Layout | None = None,
) -> SweepResult:
    """Run every combination of cell size, safety distance, method and goal.

    Parameters
    ----------
    drawing : path, optional
        The drawing (default: ``base.drawing``, else the shipped reference warehouse).
    cells_m : sequence of float
        Cell sizes, metres (> 0), in the order of the result.
    safeties_m : sequence of float
        Safety distances, metres (>= 0): the ``--safety`` of each run; the grid's clearance comes from
        :func:`firetwin.stages.grid_stage`.
    methods : "astar4,smoothed" or sequence of RouteMethod
        The methods (:func:`planner.methods.parse_methods`).
    probes : None, "all", "P-001,P-002" or sequence of str
        Goals: the default probe of ``run``, every probe, or these addresses. The start is ``base``'s dock/start.
    base : RunConfig, optional
        Everything else (robot, moves, rasterisation, approach radius, what-if blockages, dock, drawing options,
        twin dt and time limit). Its cell and safety are replaced by each combination's.
    simulate : bool
        Drive the driven methods (:data:`planner.methods.METHODS` ``driven``) in the twin: response times.
    jobs, scheduler : see :func:`firetwin.executor.run_tasks`
        One task per (cell, safety) grid.
    progress : callable, optional
        ``progress(done, total)`` over the grids.
    layout : Layout, optional
        An already loaded layout of the drawing (skips the load stage).

    Returns
    -------
    SweepResult
        Rows in (cell, safety, goal, method) order.

    Raises
    ------
    ConfigError
        Bad cell sizes, safety distances, methods or probe addresses (before any planning).
    cad_import.CadImportError
        The drawing cannot be read.
    """
    from firetwin.executor import run_tasks
    from firetwin.stages import load_stage

    config = base if base is not None else RunConfig()
    if drawing is not None:
        config = replace(config, drawing=Path(drawing))
    cells = _lengths(cells_m, "--cell", positive=True)
    safeties = _lengths(safeties_m, "--safety", positive=False)
    chosen = parse_methods(methods) if isinstance(methods, str) else tuple(methods)
    if not chosen:
        raise ConfigError("--methods: no method given")
    t0 = time.perf_counter()
    if layout is None:
        layout = load_stage(config)
    goals = resolve_probes(layout, probes)
    _check_start_and_goal(layout, config, goals)
    keys = tuple(m.key for m in chosen)
    inline = scheduler is None and (jobs == 1 or len(cells) * len(safeties) == 1)
    tasks = [
        GridTask(config=replace(config, cell_m=cell, safety_m=safety, simulate=simulate), methods=keys,
                 probes=goals, simulate=simulate, layout=layout if inline else None)
        for cell in cells for safety in safeties
    ]
    # finest grids first: the longest tasks start at once, so the workers finish together (longest-first order)
    order = sorted(range(len(tasks)), key=lambda i: (tasks[i].config.cell_m, i))
    done = run_tasks(run_grid_task, [tasks[i] for i in order], jobs=jobs, scheduler=scheduler, progress=progress)
    results: list[tuple[SweepRow, ...]] = [()] * len(tasks)
    for index, task_rows in zip(order, done):
        results[index] = task_rows
    rows = tuple(row for task_rows in results for row in task_rows)
    goal_labels = tuple(dict.fromkeys(r.goal for r in rows))
    workers = 1 if inline else min(jobs or os.cpu_count() or 1, len(tasks))
    how = f"Dask scheduler {scheduler}" if scheduler else (
        "1 process" if workers == 1 else f"{workers} local processes")
    return SweepResult(
        drawing=str(config.drawing_path),
        cells_m=cells,
        safeties_m=safeties,
        methods=keys,
        goals=goal_labels,
        rows=rows,
        simulated=simulate,
        jobs=how,
        wall_time_s=time.perf_counter() - t0,
        machine=machine_description(),
        method_labels=tuple((m.key, m.label) for m in chosen),
        settings=sweep_settings(config, simulate),
    )


# ``firetwin.sweep`` is this module and the API function (firetwin.api.sweep): the module calls the function
sys.modules[__name__].__class__ = ApiModule
