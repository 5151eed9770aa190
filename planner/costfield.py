"""Travel cost from the nearest of several sources (docks) to every free cell: one multi-source Dijkstra.

``firetwin coverage`` answers "how far is every probe from its dock" with one search instead of one A* per probe:
the field's value at a cell equals the A* cost from the serving source to that cell (same move set, same step
costs), and the path read back from the field's parents is an optimal path of that cost.

>>> import numpy as np, planner
>>> blocked = np.zeros((3, 6), bool); blocked[0:2, 2] = True
>>> field = cost_field_cells(blocked, [(0, 0), (0, 5)], cell_m=1.0)
>>> field.cost.round(3).tolist()
[[0.0, 1.0, inf, 2.0, 1.0, 0.0], [1.0, 1.414, inf, 2.414, 1.414, 1.0], [2.0, 2.414, 3.414, 2.828, 2.414, 2.0]]
>>> field.source.tolist()
[[0, 0, -1, 1, 1, 1], [0, 0, -1, 1, 1, 1], [0, 0, 0, 1, 1, 1]]
>>> float(field.cost[2, 2]) == float(planner.astar(blocked, (0, 0), (2, 2)).cost)
True
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from basis.checks import check_finite
from basis.errors import ConfigError
from planner import _costfield_kernels as _k
from planner.errors import OutOfBoundsError, PlanningError
from planner.grid import OccupancyGrid, search_view_of
from planner.types import CellArray, Moves, SearchView


#: the kernels' move codes
MOVE_CODE = {Moves.FOUR: _k.MOVES_4, Moves.EIGHT: _k.MOVES_8, Moves.EIGHT_SAFE: _k.MOVES_8_SAFE}


#: ``targets`` of :func:`planner._costfield_kernels.dijkstra_multi` for a search without target cells
NO_TARGETS = np.zeros(0, np.uint8)


def padded_free(blocked: NDArray[np.bool_]) -> NDArray[np.uint8]:
    """Flat uint8 free mask (1 = free) of ``blocked`` with a blocked one-cell border: ``((H + 2) * (W + 2),)``."""
    rows, cols = blocked.shape
    out = np.zeros((rows + 2, cols + 2), np.uint8)
    out[1:-1, 1:-1] = ~blocked
    return out.reshape(-1)


def _readonly(array: NDArray[Any]) -> NDArray[Any]:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, slots=True, eq=False)
class CostField:
    """Shortest travel cost from the nearest source to every cell, and the paths behind it.

    Attributes
    ----------
    cost : (H, W) float64 ndarray, read-only
        Cost of the shortest path from the serving source, metres (``cells * cell_m``, plus that source's starting
        cost); ``inf`` where no source reaches the cell (blocked or disconnected).
    source : (H, W) int32 ndarray, read-only
        Index (into ``source_cells``) of the source whose path reaches the cell first; -1 where unreached.
    source_cells : (s, 2) int64 ndarray, read-only
        The ``(row, col)`` cell each source starts from.
    source_snap_m : (s,) float64 ndarray, read-only
        Distance from each requested source point to the centre of its cell when it was moved to the nearest free
        cell (0 when its own cell is free), metres.
    cell_m : float
        Cell edge length, metres.
    moves : str
        The move set searched (``"4"``, ``"8"`` or ``"8-safe"``).
    settled : int
        Cells settled by the search.
    """

    cost: NDArray[np.float64]
    source: NDArray[np.int32]
    source_cells: NDArray[np.int64]
    source_snap_m: NDArray[np.float64]
    cell_m: float
    moves: str
    settled: int
    _parent: NDArray[np.int32]

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)`` of the grid."""
        return (int(self.cost.shape[0]), int(self.cost.shape[1]))

    def reachable(self, cell: Sequence[int]) -> bool:
        """Whether a source reaches cell ``(row, col)`` (False off the grid)."""
        r, c = int(cell[0]), int(cell[1])
        rows, cols = self.shape
        return 0 <= r < rows and 0 <= c < cols and math.isfinite(self.cost[r, c])

    def path_to(self, cell: Sequence[int]) -> CellArray:
        """The optimal cell path from the serving source to ``cell``, source first.

        Returns
        -------
        (k, 2) int64 ndarray
            ``(row, col)`` cells; consecutive cells are one allowed move apart and the summed step costs (1 or
            sqrt(2) cells) times ``cell_m`` equal ``cost[cell]`` minus the source's starting cost.

        Raises
        ------
        OutOfBoundsError
            For a cell off the grid.
        PlanningError
            For a cell no source reaches.
        """
        r, c = int(cell[0]), int(cell[1])
        rows, cols = self.shape
        if not (0 <= r < rows and 0 <= c < cols):
            raise OutOfBoundsError(f"cell (row {r}, col {c}) is outside the {rows} x {cols} grid")
        if not math.isfinite(self.cost[r, c]):
            raise PlanningError(f"cell (row {r}, col {c}) is not reached from any source")
        wp = cols + 2
        path: CellArray = _k.read_back(self._parent, (r + 1) * wp + c + 1, wp)
        return path


def cost_field_cells(
    blocked: ArrayLike,
    source_cells: ArrayLike,
    *,
    cell_m: float = 1.0,
    moves: str = "8-safe",
    source_costs: ArrayLike | None = None,
) -> CostField:
    """Multi-source Dijkstra on a bool grid from source cells (see :func:`cost_field` for the world version).

    Parameters
    ----------
    blocked : (H, W) bool array_like
        True = blocked, ``[row, col]``.
    source_cells : (s, 2) int array_like
        ``(row, col)`` of each source, each on the grid and free (s >= 1).
    cell_m : float
        Metres per cell: the costs are ``cells * cell_m``.
    moves : {"4", "8", "8-safe"}
        Move set (``"8-safe"``: no diagonal step past a blocked corner).
    source_costs : (s,) float array_like, optional
        Cost each source starts with, metres (>= 0, finite); default 0. A cell is served by the source with the
        smallest starting cost plus path cost.

    Raises
    ------
    ConfigError
        Bad shapes, options or costs.
    OutOfBoundsError, PlanningError
        A source off the grid or on a blocked cell.
    """
    mode = Moves(Moves.parse(moves, "moves"))
    step = check_finite(cell_m, "cell_m", positive=True)
    grid = np.asarray(blocked, dtype=bool)
    if grid.ndim != 2:
        raise ConfigError(f"blocked must be a 2-D (H, W) bool array, got shape {grid.shape}")
    cells = np.asarray(source_cells)
    if cells.ndim != 2 or cells.shape[1] != 2 or cells.shape[0] == 0 or cells.dtype.kind not in "iu":
        raise ConfigError(f"source_cells must be a (s, 2) integer array of (row, col) with s >= 1, got {cells.shape}")
    cells = cells.astype(np.int64)
    rows, cols = grid.shape
    for i, (r, c) in enumerate(cells.tolist()):
        if not (0 <= r < rows and 0 <= c < cols):
            raise OutOfBoundsError(f"source_cells[{i}]=(row {r}, col {c}) is outside the {rows} x {cols} grid")
        if grid[r, c]:
            raise PlanningError(f"source_cells[{i}]=(row {r}, col {c}) is a blocked cell")
    view = search_view_of(grid, mode.value)
    return _search(view, cells, step, mode, _starts(source_costs, len(cells)), np.zeros(len(cells)))


def _starts(source_costs: ArrayLike | None, count: int) -> NDArray[np.float64]:
    if source_costs is None:
        return np.zeros(count)
    try:
        starts = np.asarray(source_costs, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        starts = np.full(0, np.nan)
    if starts.shape != (count,) or not np.all(np.isfinite(starts)) or np.any(starts < 0):
        raise ConfigError(f"source_costs must be {count} finite non-negative numbers of metres, got {source_costs!r}")
    return starts


def _search(
    view: SearchView, cells: NDArray[np.int64], step: float, mode: Moves, starts: NDArray[np.float64],
    snaps: NDArray[np.float64],
) -> CostField:
    rows, cols = view.shape
    wp = cols + 2
    flat = (cells[:, 0] + 1) * wp + cells[:, 1] + 1
    dist, parent, owner, settled, _hit = _k.dijkstra_multi(
        view.neighbours, view.move_table, wp, flat.astype(np.int64), starts / step, np.inf, NO_TARGETS)
    cost = dist.reshape(rows + 2, wp)[1:-1, 1:-1] * step
    return CostField(
        cost=_readonly(cost),
        source=_readonly(owner.reshape(rows + 2, wp)[1:-1, 1:-1]),
        source_cells=_readonly(cells),
        source_snap_m=_readonly(snaps),
        cell_m=step,
        moves=mode.value,
        settled=int(settled),
        _parent=_readonly(parent),
    )


def cost_field(
    grid: OccupancyGrid,
    sources_xy: ArrayLike,
    *,
    moves: str = "8-safe",
    source_costs: ArrayLike | None = None,
) -> CostField:
    """Travel cost (metres) from the nearest of ``sources_xy`` to every cell of ``grid``: one multi-source Dijkstra.

    Parameters
    ----------
    grid : OccupancyGrid
        The inflated grid (its blocked cells are never entered).
    sources_xy : (s, 2) array_like
        World ``(x, y)`` of each source (a dock), metres. A point on a blocked cell starts from the nearest free
        cell instead (as a dock does in ``firetwin run``); ``source_snap_m`` records how far that is.
    moves : {"4", "8", "8-safe"}
        Move set; the paper's improved 8-way by default.
    source_costs : (s,) array_like, optional
        Starting cost of each source, metres (e.g. a dock's turn time times the speed); default 0.

    Returns
    -------
    CostField
        ``cost[r, c]`` equals the A* cost (cells x ``cell_m``) from the serving source's cell to ``(r, c)``.

    Raises
    ------
    ConfigError
        Bad ``sources_xy`` (not finite ``(s, 2)``, s >= 1), ``moves`` or ``source_costs``.
    OutOfBoundsError
        A source off the grid.
    PlanningError
        The grid has no free cell.
    """
    from planner.plan import nearest_free_cell

    points = np.asarray(sources_xy, dtype=np.float64)
    if points.ndim == 1 and points.shape == (2,):
        points = points[None, :]
    if points.ndim != 2 or points.shape[1] != 2 or len(points) == 0 or not np.all(np.isfinite(points)):
        raise ConfigError(f"sources_xy must be a non-empty (s, 2) array of finite (x, y) metres, got shape {points.shape}")
    cells = np.empty((len(points), 2), np.int64)
    snaps = np.zeros(len(points))
    for i, point in enumerate(points):
        if not grid.in_bounds(point):
            raise OutOfBoundsError(
                f"sources_xy[{i}]=({point[0]:.3f}, {point[1]:.3f}) m is outside the grid extent {grid.extent_xy}"
            )
        cell = grid.world_to_cell(point)
        if grid.blocked[cell]:
            cell, snaps[i] = nearest_free_cell(grid, point)
        cells[i] = cell
    mode = Moves(Moves.parse(moves, "moves"))
    starts = _starts(source_costs, len(cells))
    return _search(grid.search_view(mode.value), cells, grid.cell_m, mode, starts, snaps)
