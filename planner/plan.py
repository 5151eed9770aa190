"""World-level planning: layout or grid in, raw and smoothed paths in metres with metrics out."""
from __future__ import annotations

import math
import time
from typing import Any, Optional

import numpy as np
import shapely
from numpy.typing import ArrayLike

from basis.checks import check_finite
from basis.errors import ConfigError
from planner.astar import SearchWorkspace, parse_algorithm, search
from planner.diagnose import pinch_between_cells
from planner.errors import GoalOccupiedError, NoPathError, OutOfBoundsError, PlanningError, StartOccupiedError
from planner.grid import DEFAULT_MEMORY_BUDGET_BYTES, OccupancyGrid, endpoint_cell
from planner.metrics import path_metrics
from planner.smooth import smooth_with_stats
from planner.types import Moves, PlanResult, Rasterisation, Smoothing


def _fmt_xy(xy: tuple[float, float]) -> str:
    return f"({xy[0]:.3f}, {xy[1]:.3f}) m"


def nearest_free_cell(grid: OccupancyGrid, xy: ArrayLike) -> tuple[tuple[int, int], float]:
    """The free cell whose centre is nearest (Euclidean) to world point ``xy``, and that distance in metres.

    Searches growing square windows around the point's cell; exact (a cell outside a window of half-size R cells
    is at least ``(R + 0.5) * cell_m`` away).

    Raises
    ------
    OutOfBoundsError
        When ``xy`` is off the grid.
    PlanningError
        When the grid has no free cell.
    """
    point = np.asarray(xy, dtype=float).reshape(2)
    if not grid.in_bounds(point):
        raise OutOfBoundsError(f"point {_fmt_xy(tuple(point))} is outside the grid extent {grid.extent_xy}")
    row, col = grid.world_to_cell(point)
    rows, cols = grid.shape
    radius = 1
    while True:
        r0, r1 = max(0, row - radius), min(rows, row + radius + 1)
        c0, c1 = max(0, col - radius), min(cols, col + radius + 1)
        window = grid.blocked[r0:r1, c0:c1]
        free_r, free_c = np.nonzero(~window)
        if len(free_r):
            centres = grid.cell_to_world(np.stack([free_r + r0, free_c + c0], axis=1))
            dist = np.hypot(centres[:, 0] - point[0], centres[:, 1] - point[1])
            best = int(np.argmin(dist))
            whole = r0 == 0 and c0 == 0 and r1 == rows and c1 == cols
            if dist[best] <= (radius + 0.5) * grid.cell_m or whole:
                return (int(free_r[best] + r0), int(free_c[best] + c0)), float(dist[best])
        elif r0 == 0 and c0 == 0 and r1 == rows and c1 == cols:
            raise PlanningError(f"the grid has no free cell at clearance {grid.clearance_m:g} m")
        radius *= 2


def _resolve_endpoint(grid: OccupancyGrid, name: str, xy: Any, snap: bool) -> tuple[tuple[float, float], tuple[int, int], float]:
    point, cell = endpoint_cell(grid, name, xy)
    if not grid.blocked[cell]:
        return point, cell, 0.0
    free_cell, dist = nearest_free_cell(grid, point)
    if snap:
        return point, free_cell, dist
    error = StartOccupiedError if name == "start" else GoalOccupiedError
    inside = grid.obstacle_distance_m[cell] <= 0
    why = "inside an obstacle" if inside else f"within the {grid.clearance_m:g} m clearance of an obstacle"
    raise error(
        f"{name} {_fmt_xy(point)} is in cell (row {cell[0]}, col {cell[1]}), which is blocked ({why}); "
        f"the nearest free cell is {dist:.2f} m away (use snap)"
    )


def _no_path_error(grid: OccupancyGrid, start: tuple[int, int], goal: tuple[int, int], moves: str) -> NoPathError:
    """Explain a failed search with a bottleneck search on the obstacle-distance field (and name its pinch)."""
    pinch = pinch_between_cells(grid, start, goal, moves)
    context = f"(cell {grid.cell_m * 100:g} cm, {grid.rasterisation} rasterisation, moves {moves})"
    if pinch is None:
        return NoPathError(
            f"no path with clearance {grid.clearance_m:.2f} m; start and goal are not connected even for a point "
            f"robot {context}",
            clearance_m=grid.clearance_m,
            max_clearance_m=None,
            point_robot_connected=False,
            start_cell=start,
            goal_cell=goal,
        )
    best = pinch.clearance_m
    asked, shown = f"{grid.clearance_m:.2f}", f"{math.floor(best * 100 + 1e-9) / 100:.2f}"  # round down: it connects
    if asked == shown:  # e.g. 0.400001 m asked, 0.40 m possible: show the digits that differ
        asked, shown = f"{grid.clearance_m:.6f}", f"{math.floor(best * 1e6) / 1e6:.6f}"
    return NoPathError(
        f"no path with clearance {asked} m; the largest clearance that still connects start and goal "
        f"is {shown} m {context}, limited at ({pinch.xy_m[0]:.2f}, {pinch.xy_m[1]:.2f}) m",
        clearance_m=grid.clearance_m,
        max_clearance_m=best,
        point_robot_connected=True,
        start_cell=start,
        goal_cell=goal,
        pinch=pinch,
    )


#: the endpoint rule of :func:`plan` (a blocked point snapped or refused) for planners built on its grids
resolve_endpoint = _resolve_endpoint
#: the no-path diagnosis of :func:`plan` (bottleneck search, pinch named)
no_path_error = _no_path_error


def polyline_clearance(obstacles: Any, xy: np.ndarray) -> float:
    """Exact minimum distance (metres) of a polyline ``(k, 2)`` to the obstacle geometry (0 when it touches/enters)."""
    if len(xy) == 0:
        return float("nan")
    from planner.body_turns import ObstacleIndex

    index = ObstacleIndex.of(obstacles) if obstacles is not None else None
    if index is None or index.empty:
        geom = shapely.Point(xy[0]) if len(xy) == 1 else shapely.LineString(xy)
        return float(shapely.distance(geom, obstacles))
    # the edges near the polyline only (exact, the value shapely gives): local, whatever the floor's size
    return float(index.polyline_distances(np.asarray(xy, dtype=np.float64).reshape(1, -1, 2))[0])


def _grid_for(
    source: Any, cell_m: Optional[float], clearance_m: Optional[float], rasterisation: Optional[str], memory_budget_bytes: int
) -> OccupancyGrid:
    """The grid to plan on: ``source`` itself (checking that the options given agree with it) or built from a Layout."""
    ras = Rasterisation.parse(rasterisation if rasterisation is not None else "conservative", "rasterisation")
    if isinstance(source, OccupancyGrid):
        grid = source
        if cell_m is not None and not math.isclose(check_finite(cell_m, "cell_m"), grid.cell_m, rel_tol=1e-9):
            raise ConfigError(f"cell_m={cell_m!r} differs from the given grid's cell size {grid.cell_m:g} m")
        if clearance_m is not None and not math.isclose(
            check_finite(clearance_m, "clearance_m"), grid.clearance_m, rel_tol=1e-9, abs_tol=1e-12
        ):
            raise ConfigError(f"clearance_m={clearance_m!r} differs from the given grid's clearance {grid.clearance_m:g} m")
        if rasterisation is not None and ras.value != grid.rasterisation:
            raise ConfigError(f"rasterisation={rasterisation!r} contradicts the given grid's {grid.rasterisation!r}")
        return grid
    if hasattr(source, "obstacles") and hasattr(source, "bounds"):
        if cell_m is None or clearance_m is None:
            raise ConfigError("planning on a Layout needs cell_m and clearance_m (metres)")
        return OccupancyGrid.from_layout(
            source, cell_m, clearance_m=clearance_m, rasterisation=ras.value, memory_budget_bytes=memory_budget_bytes
        )
    raise ConfigError(f"source must be a Layout or an OccupancyGrid, got {type(source).__name__}")


# long function: over 80 lines only through its docstring (62 lines of code)
def plan(  # over 80 lines only through its numpydoc docstring (the body is ~40 lines)
    source: Any,
    start_xy: Any,
    goal_xy: Any,
    *,
    cell_m: Optional[float] = None,
    clearance_m: Optional[float] = None,
    moves: str = "8-safe",
    smoothing: str = "inflection-floyd",
    rasterisation: Optional[str] = None,
    snap: bool = False,
    keep_expanded: bool = False,
    memory_budget_bytes: int = DEFAULT_MEMORY_BUDGET_BYTES,
    algorithm: str = "astar",
    workspace: Optional[SearchWorkspace] = None,
) -> PlanResult:
    """Plan a route in metres: rasterise and inflate (or reuse a grid), A*, smooth, measure.

    Parameters
    ----------
    source : Layout or OccupancyGrid
        A Layout (then ``cell_m`` and ``clearance_m`` are required) or a prepared grid (reused as is; ``cell_m``,
        ``clearance_m`` and ``rasterisation`` must then be omitted or match it).
    start_xy, goal_xy : (x, y)
        World points, metres.
    cell_m, clearance_m : float
        Cell size and inflation clearance, metres.
    moves : {"4", "8", "8-safe"}
    smoothing : {"inflection-floyd", "all-nodes", "none"}
    rasterisation : {"conservative", "centre"}, optional
        How a Layout is rasterised (default "conservative"); with a grid, omit it or give the grid's own.
    snap : bool
        Move a blocked start/goal to the nearest free cell instead of raising.
    keep_expanded : bool
        Keep the mask of cells A* closed (for drawing).
    memory_budget_bytes : int
        Refuse grids above this estimate (only when building from a Layout).
    algorithm : {"astar", "jps"}
        Search engine (see :func:`planner.astar`): "jps" (only with ``moves="8-safe"``) finds a path of the same
        optimal cost faster, but ``expanded`` then counts jump points, not cells.
    workspace : SearchWorkspace, optional
        Search scratch memory to reuse (one per thread); allocated per call when omitted.

    Returns
    -------
    PlanResult

    Raises
    ------
    StartOccupiedError, GoalOccupiedError
        Endpoint in an inflated obstacle (without ``snap``); the message says how far the nearest free cell is.
    OutOfBoundsError
        Endpoint off the grid.
    NoPathError
        Not connected; the message gives the largest clearance that still connects them (bottleneck search) or
        says that not even a point robot connects them.
    GridTooLargeError
        Grid estimate above ``memory_budget_bytes``.
    ConfigError
        Invalid option values (also "jps" with moves other than "8-safe"), missing ``cell_m`` / ``clearance_m``,
        or ``cell_m`` / ``clearance_m`` / ``rasterisation`` contradicting a given grid.
    """
    mv = Moves.parse(moves, "moves")
    sm = Smoothing.parse(smoothing, "smoothing")
    parse_algorithm(algorithm, mv.value)
    grid = _grid_for(source, cell_m, clearance_m, rasterisation, memory_budget_bytes)

    start_pt, start_cell, start_snap = _resolve_endpoint(grid, "start", start_xy, snap)
    goal_pt, goal_cell, goal_snap = _resolve_endpoint(grid, "goal", goal_xy, snap)

    view = grid.search_view(mv.value)
    t0 = time.perf_counter()
    result = search(view, start_cell, goal_cell, algorithm=algorithm, keep_expanded=keep_expanded, workspace=workspace)
    search_time = time.perf_counter() - t0
    if result is None:
        raise _no_path_error(grid, start_cell, goal_cell, mv.value)

    t0 = time.perf_counter()
    smoothed = smooth_with_stats(grid.blocked, result.cells, method=sm.value)
    smooth_time = time.perf_counter() - t0

    raw_xy = grid.cell_to_world(result.cells).reshape(-1, 2)
    smoothed_xy = grid.cell_to_world(smoothed.cells).reshape(-1, 2)
    return PlanResult(
        grid=grid,
        moves=mv.value,
        smoothing=sm.value,
        start_xy=start_pt,
        goal_xy=goal_pt,
        start_cell=start_cell,
        goal_cell=goal_cell,
        start_snap_m=start_snap,
        goal_snap_m=goal_snap,
        raw_cells=result.cells,
        raw_xy=raw_xy,
        smoothed_cells=smoothed.cells,
        smoothed_xy=smoothed_xy,
        raw_metrics=path_metrics(raw_xy),
        smoothed_metrics=path_metrics(smoothed_xy),
        cost_cells=result.cost,
        expanded=result.expanded,
        expanded_mask=result.expanded_mask,
        search_time_s=search_time,
        smooth_time_s=smooth_time,
        los_checks=smoothed.los_checks,
        min_clearance_m=polyline_clearance(grid.obstacles, smoothed_xy),
        raw_min_clearance_m=polyline_clearance(grid.obstacles, raw_xy),
    )
