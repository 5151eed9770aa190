"""Why a route fails: the pinch point that limits the clearance between two points, and the cells reachable from one.

Both work on a grid where no path exists (that is their use: the failure report shades the region the robot can
reach and marks the place a wider passage, a smaller robot or a smaller safety distance would open).
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray

from basis.errors import ConfigError
from planner import _kernels
from planner.astar import widest_path_tree
from planner.errors import GoalOccupiedError, StartOccupiedError
from planner.grid import OccupancyGrid, endpoint_cell
from planner.types import Moves, OccupancyArray, Pinch, readonly


def _cell_of(grid: OccupancyGrid, name: str, xy: Any) -> tuple[int, int]:
    return endpoint_cell(grid, name, xy)[1]


def clearance_field(grid: OccupancyGrid) -> NDArray[np.float64]:
    """The grid's obstacle distance as float64 metres, ``-inf`` where a cell touches or lies inside an obstacle."""
    field = grid.obstacle_distance_m.astype(np.float64)
    field[field <= 0.0] = -np.inf
    return field


def pinch_between_cells(
    grid: OccupancyGrid, start: tuple[int, int], goal: tuple[int, int], moves: str = "8-safe"
) -> Optional[Pinch]:
    """:func:`pinch_point` for ``(row, col)`` cells on the grid (no endpoint checks beyond the bounds)."""
    mode = Moves.parse(moves, "moves")
    best, field, parent, s, t = widest_path_tree(clearance_field(grid), start, goal, mode.value)
    if best == -np.inf:
        return None
    code = {Moves.FOUR: _kernels.MOVES_4, Moves.EIGHT: _kernels.MOVES_8, Moves.EIGHT_SAFE: _kernels.MOVES_8_SAFE}[mode]
    wp = grid.shape[1] + 2
    flat = _kernels.path_pinch(field, parent, wp, t, best, code)
    cell = (flat // wp - 1, flat % wp - 1)
    xy: tuple[float, float] = grid.cell_to_world(cell)
    return Pinch(cell=cell, xy_m=xy, clearance_m=float(grid.obstacle_distance_m[cell]))


def pinch_point(grid: OccupancyGrid, start_xy: Any, goal_xy: Any, *, moves: str = "8-safe") -> Optional[Pinch]:
    """Where the largest clearance that connects ``start_xy`` and ``goal_xy`` is limited.

    A bottleneck (maximin) search over the grid's obstacle-distance field finds the largest clearance ``b`` at
    which the two points still connect (the same value :class:`planner.NoPathError` reports); the pinch is the cell
    on that widest path whose distance is ``b`` (the middle one of the first such run along the path). Works
    whether or not a path exists at the grid's own clearance.

    Parameters
    ----------
    grid : OccupancyGrid
        Its ``obstacle_distance_m`` is searched; its blocked cells are ignored.
    start_xy, goal_xy : (x, y)
        World points, metres.
    moves : {"4", "8", "8-safe"}

    Returns
    -------
    Pinch or None
        ``cell``, ``xy_m`` (its centre) and ``clearance_m`` (= ``b``, metres; on a grid whose distance field is
        clipped at ``distance_clip_m``, a value at the clip means "at least that much"). None when the points are
        not connected even for a point robot (walled off: there is no passage to widen).

    Raises
    ------
    OutOfBoundsError
        A point off the grid.
    StartOccupiedError, GoalOccupiedError
        A point inside (or touching) an obstacle.
    ConfigError
        A point that is not a finite ``(x, y)`` pair, or an unknown ``moves``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from cad_import import Layout
    >>> walls = box(0, 0, 4, 2).difference(box(0.1, 0.1, 3.9, 1.9)).union(box(1.9, 0, 2.1, 0.8)).union(box(1.9, 1.2, 2.1, 2))
    >>> grid = OccupancyGrid.from_layout(Layout.from_polygons({"WALLS": walls}), 0.05, clearance_m=0.3)
    >>> pinch = pinch_point(grid, (1.0, 1.0), (3.0, 1.0))
    >>> x, y = pinch.xy_m  # in the 40 cm door at x = 1.9..2.1, y = 0.8..1.2 (either middle cell of the door)
    >>> round(x, 3), abs(y - 1.0) <= 0.025 + 1e-9, round(pinch.clearance_m, 3)
    (1.975, True, 0.15)
    """
    start = _cell_of(grid, "start", start_xy)
    goal = _cell_of(grid, "goal", goal_xy)
    for name, cell, error in (("start", start, StartOccupiedError), ("goal", goal, GoalOccupiedError)):
        if grid.obstacle_distance_m[cell] <= 0:
            raise error(f"{name} cell (row {cell[0]}, col {cell[1]}) touches or lies inside an obstacle")
    return pinch_between_cells(grid, start, goal, moves)


def pinch_sides(
    grid: OccupancyGrid, pinch: Pinch
) -> tuple[tuple[float, float], Optional[tuple[float, float]]]:
    """The obstacle points that bound a pinch: the nearest one, and the nearest one on the opposite side, metres.

    The first is the obstacle point nearest to ``pinch.xy_m``; the second the nearest obstacle point in the opposite
    half-plane (through ``pinch.xy_m``, facing away from the first) within ``2 * clearance + 4 cells``; None when
    there is none (the pinch is limited by one obstacle, e.g. against the grid edge). Look the points up in the
    layout's per-layer geometry to name the layers on each side.

    Raises
    ------
    ConfigError
        When the grid has no obstacle geometry (``grid.obstacles`` is None or empty).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from cad_import import Layout
    >>> walls = box(0, 0, 4, 2).difference(box(0.1, 0.1, 3.9, 1.9)).union(box(1.9, 0, 2.1, 0.8)).union(box(1.9, 1.2, 2.1, 2))
    >>> grid = OccupancyGrid.from_layout(Layout.from_polygons({"WALLS": walls}), 0.05, clearance_m=0.3)
    >>> near, far = pinch_sides(grid, pinch_point(grid, (1.0, 1.0), (3.0, 1.0)))
    >>> sorted(round(p[1], 3) for p in (near, far))  # the door's jambs at y = 0.8 and 1.2
    [0.8, 1.2]
    """
    obstacles = grid.obstacles
    if obstacles is None or shapely.is_empty(obstacles):
        raise ConfigError("pinch_sides needs the grid's obstacle geometry (grid.obstacles is empty)")
    centre = shapely.Point(pinch.xy_m)
    _, near_pt = shapely.ops.nearest_points(centre, obstacles)
    near = (float(near_pt.x), float(near_pt.y))
    d = np.subtract(near, pinch.xy_m)
    length = float(np.hypot(d[0], d[1]))
    if length == 0.0:
        return near, None
    d /= length
    n = np.array([-d[1], d[0]])
    radius = 2.0 * max(pinch.clearance_m, length) + 4.0 * grid.cell_m
    c = np.asarray(pinch.xy_m)
    half = shapely.Polygon([c + n * radius, c + n * radius - d * radius, c - n * radius - d * radius, c - n * radius])
    opposite = shapely.intersection(obstacles, half)
    if shapely.is_empty(opposite):
        return near, None
    _, far_pt = shapely.ops.nearest_points(centre, opposite)
    return near, (float(far_pt.x), float(far_pt.y))


def reachable_mask(grid: OccupancyGrid, start_xy: ArrayLike, *, moves: str = "8-safe") -> OccupancyArray:
    """The free cells a search from ``start_xy`` can reach with ``moves``, for shading a failure map.

    Parameters
    ----------
    grid : OccupancyGrid
    start_xy : (x, y)
        World point, metres, in a free cell (give the cell a plan actually used, e.g. the centre of
        :attr:`NoPathError.start_cell <planner.NoPathError>`, when the start was snapped).
    moves : {"4", "8", "8-safe"}

    Returns
    -------
    (H, W) bool ndarray, read-only
        True where the cell is reachable, indexed ``[row, col]``; the start cell is True.

    Raises
    ------
    OutOfBoundsError, StartOccupiedError, ConfigError
        Start off the grid, in a blocked cell, or not a finite pair; an unknown ``moves``.

    Examples
    --------
    >>> g = OccupancyGrid(blocked=np.array([[0, 1, 0], [0, 1, 0]], bool), origin_xy=(0.0, 0.0), cell_m=1.0,
    ...     clearance_m=0.0, guaranteed_clearance_m=0.0, rasterisation="conservative",
    ...     obstacle_distance_m=np.ones((2, 3)), distance_clip_m=1.0, obstacles=None)
    >>> reachable_mask(g, (0.5, 0.5)).astype(int).tolist()
    [[1, 0, 0], [1, 0, 0]]
    """
    start = _cell_of(grid, "start", start_xy)
    if grid.blocked[start]:
        raise StartOccupiedError(f"start cell (row {start[0]}, col {start[1]}) is blocked")
    view = grid.search_view(moves)
    seen = _kernels.flood_fill(view.neighbours, view.move_table, view.padded_width, view.padded_index(start))
    rows, cols = grid.shape
    return readonly(seen.reshape(rows + 2, cols + 2)[1:-1, 1:-1] == 1)
