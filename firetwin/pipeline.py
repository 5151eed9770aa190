"""The main job: drawing -> layout -> grid -> four planning methods -> twin -> :class:`reports.RunResult`.

This is the only place that ties the stages together; each stage stays pure and the report only formats what
this module computed. Data flows one way: DXF -> Layout -> OccupancyGrid -> path -> SimResult -> report.
"""
from __future__ import annotations

import datetime as _dt
import importlib.metadata
import importlib.resources
import math
import platform
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

import planner
from cad_import import Layout, load_layout
from firetwin.errors import ConfigError, FiretwinError
from reports.model import (
    METHOD_LABELS,
    CollisionReport,
    InputInfo,
    LayerRow,
    MapData,
    PathReport,
    RunResult,
    SimReport,
    Verdict,
)

#: relative path of the shipped reference warehouse inside the ``warehouse_cad`` package
REFERENCE_DRAWING = "warehouse.dxf"


def reference_drawing() -> Path:
    """The path of the shipped reference warehouse drawing."""
    return Path(str(importlib.resources.files("warehouse_cad").joinpath(REFERENCE_DRAWING)))


class ValidationFailed(FiretwinError):
    """The route failed validation (no path, collision, not reached, a --fail-on threshold): exit code 1."""


@dataclass(frozen=True, slots=True)
class FailCondition:
    """One ``--fail-on`` threshold: ``metric`` compared with ``limit`` (SI units), e.g. time > 60 s."""

    metric: str
    op: str
    limit: float
    text: str


#: --fail-on metrics: name -> (description, unit kind); "length" kinds accept unit suffixes
FAIL_METRICS: dict[str, tuple[str, str]] = {
    "time": ("response time of the smoothed route in the twin (s)", "seconds"),
    "clearance": ("minimum clearance of the smoothed route (m; planned, and driven when simulated)", "length"),
    "length": ("length of the smoothed route (m)", "length"),
    "turns": ("inflection points of the smoothed route", "count"),
    "turn": ("cumulative turning angle of the smoothed route (deg)", "count"),
    "snap": ("distance from the dock/probe to the cell used (m)", "length"),
}
FAIL_FLAGS = ("collision", "not-reached")


def parse_fail_on(items: Sequence[str]) -> tuple[tuple[FailCondition, ...], frozenset[str]]:
    """Parse ``--fail-on`` values: ``time>60``, ``clearance<40cm``, ``turns>4``, ``collision``, comma-separated too.

    ``collision`` and ``not-reached`` always fail a simulated run; they are accepted for explicitness.

    Raises
    ------
    ConfigError
        Naming the bad condition.
    """
    from firetwin.units import parse_length

    conditions: list[FailCondition] = []
    flags: set[str] = set()
    for item in items:
        for text in (part.strip() for part in item.split(",")):
            if not text:
                continue
            if text in FAIL_FLAGS:
                flags.add(text)
                continue
            match = re.fullmatch(r"([a-z-]+)\s*([<>])\s*(.+)", text)
            if not match or match.group(1) not in FAIL_METRICS:
                known = ", ".join([f"{m}>N" for m in FAIL_METRICS] + list(FAIL_FLAGS))
                raise ConfigError(f"--fail-on: {text!r} is not a condition (use e.g. time>60, clearance<40cm; known: {known})")
            metric, op, raw = match.groups()
            kind = FAIL_METRICS[metric][1]
            if kind == "length":
                limit = parse_length(raw, name=f"--fail-on {metric}")
            else:
                try:
                    limit = float(raw.removesuffix("s").removesuffix("deg"))
                except ValueError:
                    raise ConfigError(f"--fail-on: {text!r}: {raw!r} is not a number") from None
                if not math.isfinite(limit) or limit < 0:
                    raise ConfigError(f"--fail-on: {text!r}: the limit must be a non-negative number")
            conditions.append(FailCondition(metric, op, limit, text))
    return tuple(conditions), frozenset(flags)


@dataclass(frozen=True, slots=True)
class RunConfig:
    """Parameters of one run, SI units (lengths in metres, angles in radians).

    ``start_xy``/``dock`` and ``goal_xy``/``probe`` are alternatives; with neither, the first dock (by name) and
    the probe farthest from the start are used.
    """

    drawing: Path | None = None
    units: str | None = None
    image_width_m: float | None = None
    obstacle_layers: tuple[str, ...] | None = None
    ignore_layers: tuple[str, ...] | None = None
    start_xy: tuple[float, float] | None = None
    dock: str | None = None
    goal_xy: tuple[float, float] | None = None
    probe: str | None = None
    cell_m: float = 0.10
    safety_m: float = 0.15
    robot_length_m: float = 0.70
    robot_width_m: float = 0.60
    moves: str = "8-safe"
    smoothing: str = "inflection-floyd"
    rasterisation: str = "conservative"
    algorithm: str = "astar"
    snap: bool = False
    simulate: bool = True
    dt: float = 1.0 / 240.0
    max_time_s: float = 600.0
    fail_on: tuple[FailCondition, ...] = ()
    show_expanded: bool = True
    memory_budget_bytes: int | None = None

    @property
    def clearance_m(self) -> float:
        """Planning clearance: robot half-width plus the safety margin (m)."""
        return self.robot_width_m / 2.0 + self.safety_m


Progress = Callable[[str], None]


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


def _rings(geometry: Polygon | MultiPolygon) -> tuple[tuple[tuple[tuple[float, float], ...], ...], ...]:
    out = []
    for poly in _polygons(geometry):
        rings = [poly.exterior, *poly.interiors]
        out.append(tuple(tuple((round(x, 4), round(y, 4)) for x, y in ring.coords) for ring in rings))
    return tuple(out)


def mask_rectangles(mask: np.ndarray, grid: planner.OccupancyGrid) -> tuple[tuple[float, float, float, float], ...]:
    """Cover the True cells of a [row, col] mask with rectangles ``(x0, y0, w, h)`` in metres.

    Runs along each row are merged with identical runs of the following rows, which keeps the SVG small.
    """
    rows, _ = mask.shape
    padded = np.zeros((rows, mask.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    diff = np.diff(padded, axis=1)
    open_runs: dict[tuple[int, int], int] = {}
    rects: list[tuple[int, int, int, int]] = []
    for r in range(rows):
        starts = np.flatnonzero(diff[r] == 1)
        ends = np.flatnonzero(diff[r] == -1)
        current = set(zip(starts.tolist(), ends.tolist()))
        for run in list(open_runs):
            if run not in current:
                rects.append((run[0], open_runs.pop(run), run[1] - run[0], r - 1))
        for run in current:
            open_runs.setdefault(run, r)
    for run, r0 in open_runs.items():
        rects.append((run[0], r0, run[1] - run[0], rows - 1))
    if not rects:
        return ()
    c0, r0, n, r1 = (np.asarray(column) for column in zip(*rects))
    x0, y0, w, h = grid.cell_rect_to_world(c0, r0, n, r1 - r0 + 1)
    return tuple(sorted(zip(np.round(x0, 4).tolist(), np.round(y0, 4).tolist(), np.round(w, 4).tolist(), np.round(h, 4).tolist())))


def _clearance_profile(obstacles: Polygon | MultiPolygon, points: np.ndarray, step_m: float) -> tuple[tuple[float, float], ...]:
    if len(points) < 2:
        return ()
    line = LineString(points)
    count = int(min(max(line.length / step_m, 2), 2000)) + 1
    s = np.linspace(0.0, line.length, count)
    samples = shapely.line_interpolate_point(line, s)
    dist = shapely.distance(samples, obstacles)
    return tuple((round(float(a), 4), round(float(b), 4)) for a, b in zip(s, dist))


def route_from_dock(
    dock_xy: tuple[float, float] | None, path_xy: np.ndarray, obstacles: Polygon | MultiPolygon, clearance_m: float
) -> np.ndarray:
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


def _warm_up() -> None:
    """Load the planner's compiled kernels (from numba's disk cache) on a tiny grid of the same array types,
    so that the reported planning times measure planning only."""
    ring = shapely.box(0.0, 0.0, 0.2, 0.2).difference(shapely.box(0.02, 0.02, 0.18, 0.18))
    grid = planner.OccupancyGrid.from_layout(Layout.from_polygons({"WARMUP": ring}), 0.02, clearance_m=0.0)
    for moves, algorithm in (("4", "astar"), ("8", "astar"), ("8-safe", "astar"), ("8-safe", "jps")):
        for smoothing in ("none", "inflection-floyd", "all-nodes"):
            for keep in (False, True):
                planner.plan(grid, (0.05, 0.05), (0.15, 0.11), moves=moves, smoothing=smoothing, keep_expanded=keep,
                             algorithm=algorithm)


def _resolve_endpoints(
    layout: Layout, config: RunConfig
) -> tuple[tuple[float, float], str, tuple[float, float] | None, float | None, tuple[float, float], str, bool]:
    """Start point, its label, the dock pose to drive from (if any), its heading, goal point, label, goal is a probe."""
    if config.start_xy is not None:
        start, start_label, dock_xy, heading = config.start_xy, f"start ({config.start_xy[0]:g}, {config.start_xy[1]:g}) m", None, None
    else:
        if not layout.docks:
            raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no dock: pass --start X,Y")
        name = config.dock if config.dock is not None else sorted(layout.docks)[0]
        if name not in layout.docks:
            raise ConfigError(f"--dock: no dock named {name!r} (the drawing has: {', '.join(sorted(layout.docks))})")
        x, y, heading = layout.docks[name]
        start, start_label, dock_xy = (x, y), f"dock {name}", (x, y)
    if config.goal_xy is not None:
        return start, start_label, dock_xy, heading, config.goal_xy, f"goal ({config.goal_xy[0]:g}, {config.goal_xy[1]:g}) m", False
    if not layout.probes:
        raise ConfigError(f"{layout.source or 'drawing'}: the drawing has no probes: pass --goal X,Y")
    if config.probe is not None:
        if config.probe not in layout.probes:
            some = ", ".join(sorted(layout.probes)[:12])
            raise ConfigError(f"--probe: no probe with address {config.probe!r} (the drawing has {len(layout.probes)}: {some}, ...)")
        address = config.probe
    else:
        minx, miny, maxx, maxy = layout.bounds
        inside = [a for a, (x, y) in sorted(layout.probes.items()) if minx <= x <= maxx and miny <= y <= maxy]
        if not inside:
            raise ConfigError(f"{layout.source or 'drawing'}: no probe lies inside the drawing's obstacle extent: pass --probe or --goal")
        address = max(inside, key=lambda a: math.dist(layout.probes[a], start))
    return start, start_label, dock_xy, heading, tuple(layout.probes[address]), f"probe {address}", True


def _snap(grid: planner.OccupancyGrid, xy: tuple[float, float], label: str) -> tuple[tuple[float, float], float]:
    """The centre of the free cell nearest ``xy`` and its distance (m); errors name the dock/probe/point."""
    try:
        cell, distance = planner.nearest_free_cell(grid, xy)
    except planner.PlanningError as error:
        raise ConfigError(f"{label} at ({xy[0]:.3f}, {xy[1]:.3f}) m: {error}") from None
    centre = grid.cell_to_world(np.asarray([cell]))[0]
    return (float(centre[0]), float(centre[1])), float(distance)


def run_pipeline(config: RunConfig, *, progress: Progress | None = None) -> RunResult:
    """Run the whole job and return the result (no files written).

    Raises
    ------
    cad_import.CadImportError, planner.PlanningError, ConfigError
        For bad input; :class:`planner.NoPathError` when the goal cannot be reached with the clearance.
    """
    step = progress or (lambda _msg: None)
    drawing = (Path(config.drawing) if config.drawing is not None else reference_drawing()).resolve()
    step("import")
    if config.image_width_m is not None:
        from cad_import import load_image

        layout = load_image(drawing, width_m=config.image_width_m)
    else:
        layout = load_layout(
            drawing, units=config.units, obstacle_layers=config.obstacle_layers, ignore_layers=config.ignore_layers
        )
    start, start_label, dock_xy, heading, goal, goal_label, goal_is_probe = _resolve_endpoints(layout, config)

    step("grid")
    grid_kwargs = {} if config.memory_budget_bytes is None else {"memory_budget_bytes": config.memory_budget_bytes}
    t0 = time.perf_counter()
    grid = planner.OccupancyGrid.from_layout(
        layout, config.cell_m, clearance_m=config.clearance_m, rasterisation=config.rasterisation, **grid_kwargs
    )
    grid_time = time.perf_counter() - t0
    start_cell_xy, start_snap = _snap(grid, start, start_label) if (dock_xy is not None or config.snap) else (start, 0.0)
    goal_cell_xy, goal_snap = _snap(grid, goal, goal_label) if (goal_is_probe or config.snap) else (goal, 0.0)

    _warm_up()
    plans: dict[str, planner.PlanResult] = {}
    specs = (("smoothed", config.moves, config.smoothing), ("astar4", "4", "none"), ("astar8", "8", "none"))
    for key, moves, smoothing in specs:
        step(f"plan {key}")
        plans[key] = planner.plan(
            grid, start_cell_xy, goal_cell_xy, moves=moves, smoothing=smoothing, keep_expanded=(key == "smoothed"),
            algorithm=config.algorithm if key == "smoothed" else "astar",
        )
    main = plans["smoothed"]
    obstacles = layout.obstacles

    def route_report(key: str, label: str, cells_xy: np.ndarray, plan: planner.PlanResult, time_s: float, los: int) -> PathReport:
        route = route_from_dock(dock_xy, np.asarray(cells_xy, dtype=float), obstacles, min(grid.guaranteed_clearance_m, config.clearance_m))
        metrics = planner.path_metrics(route)
        clearance = float(LineString(route).distance(obstacles)) if len(route) > 1 else float(shapely.distance(shapely.points(route[0]), obstacles))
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

    label_main = METHOD_LABELS["smoothed"] if (config.moves, config.smoothing) == ("8-safe", "inflection-floyd") else f"{config.moves} A* + {config.smoothing}"
    if config.algorithm != "astar":
        label_main += f" ({config.algorithm.upper()})"
    paths: dict[str, PathReport] = {
        "astar4": route_report("astar4", METHOD_LABELS["astar4"], plans["astar4"].raw_xy, plans["astar4"], plans["astar4"].search_time_s, 0),
        "astar8": route_report("astar8", METHOD_LABELS["astar8"], plans["astar8"].raw_xy, plans["astar8"], plans["astar8"].search_time_s, 0),
        "astar8safe": route_report(
            "astar8safe",
            (METHOD_LABELS["astar8safe"] if config.moves == "8-safe" else f"{config.moves} A* (raw)")
            + (f" ({config.algorithm.upper()})" if config.algorithm != "astar" else ""),
            main.raw_xy, main, main.search_time_s, 0,
        ),
        "smoothed": route_report("smoothed", label_main, main.smoothed_xy, main, main.search_time_s + main.smooth_time_s, int(main.los_checks)),
    }

    notes: list[str] = []
    half_diagonal = math.hypot(config.robot_length_m, config.robot_width_m) / 2.0
    if half_diagonal > config.clearance_m:
        notes.append(
            f"turning in place, the {config.robot_length_m * 100:g} x {config.robot_width_m * 100:g} cm footprint sweeps "
            f"a circle of radius {half_diagonal:.3f} m, {half_diagonal - config.clearance_m:.3f} m more than the "
            f"planning clearance: the twin's measured clearance is the one to trust at turns"
        )
    if config.simulate:
        from twin import RobotSpec, Scene, kinematic_time_estimate, simulate

        robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
        with Scene(layout, dt=config.dt) as scene:
            for key in ("astar8safe", "smoothed"):
                step(f"simulate {key}")
                report = paths[key]
                route = np.asarray(report.waypoints_m, dtype=float)
                if report.length_m < 1e-3:  # the goal is where the robot stands: reached at once
                    paths[key] = _replace_sim(report, _standing_still(route[0], heading, report.min_clearance_m))
                    continue
                t0 = time.perf_counter()
                sim = simulate(
                    layout, route, robot=robot, dt=config.dt, max_time_s=config.max_time_s,
                    start_heading_rad=heading, scene=scene,
                )
                wall = time.perf_counter() - t0
                estimate = kinematic_time_estimate(route, robot, start_heading_rad=heading)
                sim_report = SimReport(
                    reached=bool(sim.reached),
                    reason=str(getattr(sim.reason, "value", sim.reason)),
                    time_s=float(sim.time_s),
                    distance_m=float(sim.distance_m),
                    min_clearance_m=float(sim.min_clearance_m),
                    max_cross_track_m=float(sim.max_cross_track_m),
                    collisions=tuple(CollisionReport(float(c.t), float(c.x), float(c.y), str(c.layer)) for c in sim.collisions),
                    kinematic_estimate_s=float(estimate),
                    trajectory=tuple(tuple(round(float(v), 4) for v in row) for row in np.asarray(sim.trajectory)[:, :6]),
                    wall_time_s=wall,
                )
                paths[key] = _replace_sim(report, sim_report)

    comparisons: dict[str, dict[str, float | None]] = {}
    best = paths["smoothed"]

    def change(new: float | None, old: float | None) -> float | None:
        if new is None or old is None or old == 0:
            return None
        return round((new - old) / old * 100.0, 3)

    for base in ("astar4", "astar8", "astar8safe"):
        other = paths[base]
        comparisons[base] = {
            "length_m": change(best.length_m, other.length_m),
            "inflection_points": change(best.inflection_points, other.inflection_points),
            "cumulative_turn_deg": change(best.cumulative_turn_deg, other.cumulative_turn_deg),
            "time_s": change(best.sim.time_s if best.sim else None, other.sim.time_s if other.sim else None),
        }

    verdict = _verdict(best, config, max(start_snap, goal_snap))
    params = {
        "cell_m": config.cell_m,
        "clearance_m": config.clearance_m,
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
    }
    zone = shapely.intersection(shapely.buffer(obstacles, config.clearance_m, quad_segs=4), shapely.box(*layout.bounds))
    map_data = MapData(
        bounds_m=tuple(layout.bounds),
        obstacles=_rings(obstacles),
        inflated=_rings(zone),
        expanded_cells=mask_rectangles(main.expanded_mask, grid) if (config.show_expanded and main.expanded_mask is not None) else (),
        probes=dict(layout.probes),
        docks=dict(layout.docks),
    )
    return RunResult(
        input=_input_info(layout, drawing),
        params=params,
        start_m=tuple(float(v) for v in (start if dock_xy is not None else start_cell_xy)),
        goal_m=tuple(float(v) for v in goal_cell_xy),
        start_label=start_label,
        goal_label=goal_label,
        start_snap_m=start_snap,
        goal_snap_m=goal_snap,
        paths=paths,
        map=map_data,
        clearance_profile=_clearance_profile(obstacles, np.asarray(best.waypoints_m), max(config.cell_m / 2, 0.02)),
        comparisons=comparisons,
        verdict=verdict,
        versions=_versions(),
        timestamp=_dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        notes=tuple(notes),
        grid_time_s=grid_time,
    )


def _standing_still(xy: np.ndarray, heading: float | None, clearance_m: float) -> SimReport:
    """The twin's result for a route of zero length: reached at t = 0 without moving."""
    yaw = 0.0 if heading is None else float(heading)
    return SimReport(
        reached=True, reason="reached", time_s=0.0, distance_m=0.0, min_clearance_m=float(clearance_m),
        max_cross_track_m=0.0, collisions=(), kinematic_estimate_s=0.0,
        trajectory=((0.0, round(float(xy[0]), 4), round(float(xy[1]), 4), round(yaw, 4), 0.0, 0.0),), wall_time_s=0.0,
    )


def _replace_sim(report: PathReport, sim: SimReport) -> PathReport:
    from dataclasses import replace

    return replace(report, sim=sim)


def _verdict(best: PathReport, config: RunConfig, snap_m: float) -> Verdict:
    """Validation of the smoothed route: collisions and not reaching the goal always fail; then --fail-on."""
    failures: list[str] = []
    sim = best.sim
    if sim is not None:
        if not sim.reached:
            failures.append(f"the robot did not reach the goal ({sim.reason}) within {config.max_time_s:g} s")
        if sim.collisions:
            first = sim.collisions[0]
            failures.append(
                f"{len(sim.collisions)} collision(s); first with {first.layer} at t = {first.t_s:.2f} s, "
                f"({first.x_m:.2f}, {first.y_m:.2f}) m"
            )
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


def _input_info(layout: Layout, drawing: Path) -> InputInfo:
    rows = tuple(
        LayerRow(
            name=info.name,
            role=info.role.value,
            kind=info.kind.value,
            entity_counts=dict(sorted(info.entity_counts.items())),
        )
        for _, info in sorted(layout.layers.items())
    )
    return InputInfo(
        file=str(drawing),
        units=layout.units,
        bounds_m=tuple(float(v) for v in layout.bounds),
        obstacle_area_m2=float(layout.obstacles.area),
        polygon_count=len(_polygons(layout.obstacles)),
        layers=rows,
        warnings=tuple(layout.warnings),
    )
