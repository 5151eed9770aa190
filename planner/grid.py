"""The occupancy grid: blocked cells, the obstacle-distance field, and the one place for grid <-> world conversion.

Cell ``[row, col]`` is the square ``[x0 + col * cell_m, x0 + (col + 1) * cell_m] x [y0 + row * cell_m, ...]`` where
``(x0, y0) = origin_xy`` is the lower-left corner of cell ``[0, 0]``; rows grow along +y, columns along +x.
"""
from __future__ import annotations

import math

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from basis.checks import check_finite, check_int
from basis.errors import ConfigError
from planner import _kernels
from planner.cells import world_to_cell_units
from planner.errors import GridTooLargeError, OutOfBoundsError
from planner.inflate import _blocked_from_field, _validate, distance_field, guaranteed_clearance
from planner.types import Moves, Rasterisation, SearchView, readonly

if TYPE_CHECKING:  # pragma: no cover
    from cad_import.layout import Layout

#: default memory budget of a grid and its search buffers, bytes
DEFAULT_MEMORY_BUDGET_BYTES = 1 << 30

#: bytes kept or allocated per cell: blocked (1) + distance field float32 (4) + padded search grid (1)
#: + neighbour mask (1) + build scratch (float64 field 8, inside mask 1, parity toggles 1) + A* buffers (g 8, parent 4, state 1) + heap (~4)
BYTES_PER_CELL = 34


def grid_shape_for(bounds: tuple[float, float, float, float], cell_m: float) -> tuple[int, int]:
    """``(rows, cols)`` of a grid covering ``bounds = (minx, miny, maxx, maxy)`` (metres) with square cells of ``cell_m``."""
    if len(bounds) != 4:
        raise ConfigError(f"grid bounds {bounds!r} must be (minx, miny, maxx, maxy) in metres")
    minx, miny, maxx, maxy = (check_finite(v, f"grid bounds {bounds!r}") for v in bounds)
    if maxx < minx or maxy < miny:
        raise ConfigError(f"grid bounds {bounds!r} must be ordered (minx, miny, maxx, maxy) in metres")
    cell = check_finite(cell_m, "cell_m", positive=True)
    cols = max(1, int(np.ceil((maxx - minx) / cell - 1e-9)))
    rows = max(1, int(np.ceil((maxy - miny) / cell - 1e-9)))
    return rows, cols


def check_memory_budget(shape: tuple[int, int], cell_m: float, memory_budget_bytes: int) -> None:
    """Raise :class:`GridTooLargeError` (before anything is allocated) when the grid would not fit the budget.

    Raises ConfigError when ``memory_budget_bytes`` is not a whole number >= 0.
    """
    memory_budget_bytes = check_int(memory_budget_bytes, "memory_budget_bytes", minimum=0)
    cells = int(shape[0]) * int(shape[1])
    need = cells * BYTES_PER_CELL
    if need > memory_budget_bytes:
        raise GridTooLargeError(
            f"a {cell_m * 100:g} cm grid needs {shape[0]} x {shape[1]} = {cells:,} cells "
            f"(~{need / 2**20:,.0f} MiB at {BYTES_PER_CELL} B/cell), over the memory budget of "
            f"{memory_budget_bytes / 2**20:,.0f} MiB (memory_budget_bytes); use a larger cell_m"
        )


def pad_free(blocked: ArrayLike) -> NDArray[np.uint8]:
    """Flat uint8 free-mask of ``blocked`` with a blocked one-cell border: shape ``((H + 2) * (W + 2),)``."""
    arr = np.asarray(blocked, dtype=bool)
    rows, cols = arr.shape
    out = np.zeros((rows + 2, cols + 2), np.uint8)
    np.logical_not(arr, out=out[1:-1, 1:-1], casting="unsafe")
    return out.reshape(-1)


def search_view_of(blocked: ArrayLike, moves: str = "8-safe") -> SearchView:
    """A :class:`SearchView` of a bare ``(H, W)`` bool array (True = blocked); computes its padded arrays."""
    arr = np.asarray(blocked, dtype=bool)
    if arr.ndim != 2:
        raise ConfigError(f"blocked must be a 2-D (H, W) bool array, got shape {arr.shape}")
    free = pad_free(arr)
    return _view(arr.shape, moves, free, _kernels.neighbour_mask(free, arr.shape[1] + 2))


def _view(shape: tuple[int, ...], moves: str, free: NDArray[np.uint8], neighbours: NDArray[np.uint8]) -> SearchView:
    mode = Moves.parse(moves, "moves")
    return SearchView(
        shape=(int(shape[0]), int(shape[1])), moves=mode.value, free_padded=free, neighbours=neighbours,
        move_table=_MOVE_TABLES[mode],
    )


_MOVE_TABLES = {
    Moves.FOUR: _kernels.move_table(_kernels.MOVES_4),
    Moves.EIGHT: _kernels.move_table(_kernels.MOVES_8),
    Moves.EIGHT_SAFE: _kernels.move_table(_kernels.MOVES_8_SAFE),
}


@dataclass(frozen=True, slots=True, eq=False)
class OccupancyGrid:
    """A rasterised, inflated obstacle map.

    Attributes
    ----------
    blocked : (H, W) bool ndarray, read-only
        True where the cell is blocked, indexed ``[row, col]``.
    origin_xy : tuple[float, float]
        World ``(x, y)`` in metres of the lower-left corner of cell ``[0, 0]``.
    cell_m : float
        Cell edge length, metres.
    clearance_m : float
        The requested clearance (robot half-width + safety margin), metres.
    guaranteed_clearance_m : float
        The clearance every path that keeps line of sight on this grid actually has, metres. Equals ``clearance_m``
        for "conservative"; ``clearance_m - cell_m / sqrt(2)`` for "centre" (negative: the path may enter an obstacle
        by up to that depth).
    rasterisation : str
        ``"conservative"`` or ``"centre"``.
    obstacle_distance_m : (H, W) float32 ndarray, read-only
        Exact distance from each cell's square ("conservative") or centre ("centre") to the nearest obstacle, metres,
        clipped at ``distance_clip_m``; 0 where the cell touches or lies inside an obstacle. A cell is blocked when
        this distance is 0 or below ``clearance_m``.
    distance_clip_m : float
        Upper clip of ``obstacle_distance_m``, metres (> ``clearance_m``).
    obstacles : shapely Polygon or MultiPolygon
        The obstacle geometry in metres, for exact clearance measurement.
    """

    blocked: NDArray[np.bool_]
    origin_xy: tuple[float, float]
    cell_m: float
    clearance_m: float
    guaranteed_clearance_m: float
    rasterisation: str
    obstacle_distance_m: NDArray[np.float32]
    distance_clip_m: float
    obstacles: Any
    _padded_free: NDArray[np.uint8] = field(init=False, repr=False)
    _padded_neighbours: NDArray[np.uint8] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "blocked", readonly(np.asarray(self.blocked, dtype=bool)))
        object.__setattr__(self, "obstacle_distance_m", readonly(np.asarray(self.obstacle_distance_m, np.float32)))
        object.__setattr__(self, "origin_xy", (float(self.origin_xy[0]), float(self.origin_xy[1])))
        object.__setattr__(self, "cell_m", float(self.cell_m))
        if self.blocked.ndim != 2 or self.blocked.shape != self.obstacle_distance_m.shape:
            raise ValueError("blocked and obstacle_distance_m must be 2-D arrays of the same shape")
        # the search arrays, computed once here (immutable, so a grid can be searched from many threads at once)
        free = pad_free(self.blocked)
        object.__setattr__(self, "_padded_free", readonly(free))
        object.__setattr__(self, "_padded_neighbours", readonly(_kernels.neighbour_mask(free, self.shape[1] + 2)))

    def search_view(self, moves: str = "8-safe") -> SearchView:
        """The read-only arrays the compiled searches read for move set ``moves`` (no copy; computed at construction).

        Parameters
        ----------
        moves : {"4", "8", "8-safe"}

        Returns
        -------
        SearchView
            ``free_padded`` and ``neighbours`` (shared by all move sets, ``(H + 2) * (W + 2)`` bytes each) and the
            ``move_table`` of ``moves``.

        Raises
        ------
        ConfigError
            For an unknown ``moves``.

        Examples
        --------
        >>> g = OccupancyGrid(blocked=np.eye(3, dtype=bool), origin_xy=(0.0, 0.0), cell_m=1.0, clearance_m=0.0,
        ...     guaranteed_clearance_m=0.0, rasterisation="conservative", obstacle_distance_m=np.ones((3, 3)),
        ...     distance_clip_m=1.0, obstacles=None)
        >>> view = g.search_view("8-safe")
        >>> view.free_padded.reshape(5, 5)[1:-1, 1:-1].tolist(), view.free_padded.flags.writeable
        ([[0, 1, 1], [1, 0, 1], [1, 1, 0]], False)
        >>> bits = int(view.move_table[view.neighbours[view.padded_index((0, 1))]])
        >>> [k for k in range(8) if bits >> k & 1]  # +col only: +row is blocked, the diagonal would pass its corner
        [0]
        >>> bits = int(g.search_view("8").move_table[view.neighbours[view.padded_index((0, 1))]])
        >>> [k for k in range(8) if bits >> k & 1]  # plain "8" also steps diagonally to (1, 2) and (1, 0)
        [0, 4, 5]
        """
        return _view(self.shape, moves, self._padded_free, self._padded_neighbours)

    # ----------------------------------------------------------------------------------------------- building
    @classmethod
    def from_layout(
        cls,
        layout: "Layout",
        cell_m: float,
        *,
        clearance_m: float = 0.0,
        rasterisation: str = "conservative",
        memory_budget_bytes: int = DEFAULT_MEMORY_BUDGET_BYTES,
        margin_m: float = 0.0,
    ) -> "OccupancyGrid":
        """Rasterise a layout's obstacles (grid extent = ``layout.bounds`` grown by ``margin_m``) and inflate them by
        ``clearance_m``.

        Parameters
        ----------
        layout : Layout
            Obstacles in metres.
        cell_m : float
            Cell size, metres (> 0).
        clearance_m : float
            Inflation distance, metres (>= 0; 0 = point robot).
        rasterisation : {"conservative", "centre"}
            See :class:`planner.types.Rasterisation`.
        memory_budget_bytes : int
            Refuse grids whose estimated memory exceeds this, before allocating.
        margin_m : float
            Free floor added around the drawing's extent, metres (rounded up to whole cells, so that the cells of
            the drawing stay where they are): a drawing of open lines leaves the robot room to go round their ends.

        Raises
        ------
        GridTooLargeError
            When the estimate exceeds the budget.
        ConfigError
            For a non-positive cell size, a negative clearance or an unknown rasterisation.

        Examples
        --------
        >>> from shapely.geometry import box
        >>> from cad_import import Layout
        >>> lay = Layout.from_polygons({"WALLS": box(0, 0, 2, 1).difference(box(0.1, 0.1, 1.9, 0.9))})
        >>> grid = OccupancyGrid.from_layout(lay, 0.1, clearance_m=0.1)
        >>> grid.shape, int(grid.blocked.sum())
        ((10, 20), 104)
        """
        minx, miny, maxx, maxy = layout.bounds
        if margin_m:
            cells = math.ceil(check_finite(margin_m, "margin_m", non_negative=True) / cell_m - 1e-9)
            pad = cells * cell_m
            minx, miny, maxx, maxy = minx - pad, miny - pad, maxx + pad, maxy + pad
        return rasterise(
            layout.obstacles,
            (minx, miny, maxx, maxy),
            cell_m,
            clearance_m=clearance_m,
            rasterisation=rasterisation,
            memory_budget_bytes=memory_budget_bytes,
        )

    # ------------------------------------------------------------------------------------------- conversion
    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return (int(self.blocked.shape[0]), int(self.blocked.shape[1]))

    @property
    def extent_xy(self) -> tuple[float, float, float, float]:
        """``(minx, miny, maxx, maxy)`` of the whole grid, metres."""
        x0, y0 = self.origin_xy
        return (x0, y0, x0 + self.shape[1] * self.cell_m, y0 + self.shape[0] * self.cell_m)

    def world_to_cell(self, xy: ArrayLike) -> Any:
        """Cell ``(row, col)`` containing world point(s) ``xy`` (metres).

        A single ``(x, y)`` gives a tuple of ints; an ``(k, 2)`` array gives a ``(k, 2)`` int array. Points on the
        grid's upper/right edge map to the last row/column; no bounds check (see :meth:`in_bounds`).
        """
        arr = np.asarray(xy, dtype=float)
        if arr.shape == (2,):  # one point: the same arithmetic on Python floats (np.isclose's rule written out)
            x, y = float(arr[0]), float(arr[1])
            rows, cols = self.shape
            x_edge, y_edge = self.origin_xy[0] + cols * self.cell_m, self.origin_xy[1] + rows * self.cell_m
            col1 = cols - 1 if abs(x - x_edge) <= self._edge_tolerance(x_edge) else \
                int(math.floor((x - self.origin_xy[0]) / self.cell_m))
            row1 = rows - 1 if abs(y - y_edge) <= self._edge_tolerance(y_edge) else \
                int(math.floor((y - self.origin_xy[1]) / self.cell_m))
            return (row1, col1)
        units = world_to_cell_units(arr, self.origin_xy, self.cell_m)
        col = np.floor(units[..., 0]).astype(np.int64)
        row = np.floor(units[..., 1]).astype(np.int64)
        rows, cols = self.shape
        x_at, y_at = self.origin_xy[0] + cols * self.cell_m, self.origin_xy[1] + rows * self.cell_m
        on_x = np.abs(arr[..., 0] - x_at) <= self._edge_tolerance(x_at)
        on_y = np.abs(arr[..., 1] - y_at) <= self._edge_tolerance(y_at)
        col = np.where(on_x, cols - 1, col)
        row = np.where(on_y, rows - 1, row)
        if arr.ndim == 1:
            return (int(row), int(col))
        return np.stack([row, col], axis=-1)

    def _edge_tolerance(self, edge: float) -> float:
        """How near the grid's upper or right edge (at ``edge``, metres) a point lies on it: the rounding of the
        coordinates and of the grid's span, never a share of the absolute coordinate (a georeferenced drawing at
        5,412 km put every point within 54 m of the edge on the last row)."""
        span = max(self.shape) * self.cell_m
        return 1e-8 + 1e-12 * abs(edge) + 1e-9 * span

    def cell_to_world(self, cells: ArrayLike) -> Any:
        """World ``(x, y)`` (metres) of the centre(s) of cell(s) ``(row, col)``; a tuple for one cell, ``(k, 2)`` for many."""
        arr = np.asarray(cells)
        if arr.shape == (2,) and arr.dtype.kind in "iu":  # one cell: the same arithmetic on Python numbers
            return (self.origin_xy[0] + (int(arr[1]) + 0.5) * self.cell_m,
                    self.origin_xy[1] + (int(arr[0]) + 0.5) * self.cell_m)
        x = self.origin_xy[0] + (arr[..., 1] + 0.5) * self.cell_m
        y = self.origin_xy[1] + (arr[..., 0] + 0.5) * self.cell_m
        if arr.ndim == 1:
            return (float(x), float(y))
        return np.stack([x, y], axis=-1).astype(np.float64)

    def in_bounds(self, xy: ArrayLike) -> Any:
        """Whether world point(s) ``xy`` (metres) lie on the grid (edges included); bool or ``(k,)`` bool array."""
        arr = np.asarray(xy, dtype=float)
        minx, miny, maxx, maxy = self.extent_xy
        tol = 1e-9 * max(1.0, abs(maxx), abs(maxy))
        ok = (
            (arr[..., 0] >= minx - tol)
            & (arr[..., 0] <= maxx + tol)
            & (arr[..., 1] >= miny - tol)
            & (arr[..., 1] <= maxy + tol)
        )
        return bool(ok) if arr.ndim == 1 else ok

    def cell_box(self, cell: tuple[int, int]) -> tuple[float, float, float, float]:
        """``(minx, miny, maxx, maxy)`` in metres of one cell's square."""
        x0, y0, w, h = self.cell_rect_to_world(int(cell[1]), int(cell[0]), 1, 1)
        return (x0, y0, x0 + w, y0 + h)

    def cell_rect_to_world(self, col0: ArrayLike, row0: ArrayLike, ncols: ArrayLike, nrows: ArrayLike) -> Any:
        """World rectangle(s) ``(x0, y0, w, h)`` in metres of block(s) of cells.

        The block starts at cell ``[row0, col0]`` (its lower-left cell) and spans ``ncols`` columns along +x and
        ``nrows`` rows along +y, i.e. cells ``[row0 : row0 + nrows, col0 : col0 + ncols]``. No bounds check.

        Parameters
        ----------
        col0, row0 : int or (n,) int array_like
            Lower-left cell of each block (column, row).
        ncols, nrows : int or (n,) int array_like
            Block size in cells (>= 0). All four broadcast together.

        Returns
        -------
        tuple of four floats, or of four (n,) float64 ndarrays
            ``x0, y0`` (lower-left corner) and ``w, h`` (width along +x, height along +y), metres. Floats when all
            inputs are scalars, broadcast arrays otherwise.

        Examples
        --------
        >>> import numpy as np
        >>> g = OccupancyGrid(blocked=np.zeros((4, 5), bool), origin_xy=(1.0, 2.0), cell_m=0.5, clearance_m=0.0,
        ...     guaranteed_clearance_m=0.0, rasterisation="conservative", obstacle_distance_m=np.ones((4, 5)),
        ...     distance_clip_m=1.0, obstacles=None)
        >>> g.cell_rect_to_world(2, 1, 3, 2)
        (2.0, 2.5, 1.5, 1.0)
        >>> [a.tolist() for a in g.cell_rect_to_world(np.array([0, 4]), np.array([0, 3]), 1, np.array([4, 1]))]
        [[1.0, 3.0], [2.0, 3.5], [0.5, 0.5], [2.0, 0.5]]
        """
        c0, r0, nc, nr = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (col0, row0, ncols, nrows)))
        x0 = self.origin_xy[0] + c0 * self.cell_m
        y0 = self.origin_xy[1] + r0 * self.cell_m
        w = nc * self.cell_m
        h = nr * self.cell_m
        if x0.ndim == 0:
            return (float(x0), float(y0), float(w), float(h))
        return (x0, y0, w, h)

    @property
    def nbytes(self) -> int:
        """Bytes held by the grid's arrays."""
        search = self._padded_free.nbytes + self._padded_neighbours.nbytes
        return int(self.blocked.nbytes + self.obstacle_distance_m.nbytes + search)


def endpoint_cell(grid: OccupancyGrid, name: str, xy: Any) -> tuple[tuple[float, float], tuple[int, int]]:
    """A finite world point ``xy`` (metres) on the grid and its ``(row, col)`` cell; errors name ``name``.

    Raises
    ------
    ConfigError
        Not a finite ``(x, y)`` pair.
    OutOfBoundsError
        Off the grid (names the extent).
    """
    try:
        x, y = xy
    except (TypeError, ValueError):
        raise ConfigError(f"{name}_xy={xy!r} must be an (x, y) pair in metres") from None
    point = (check_finite(x, f"{name}_xy={xy!r}: x"), check_finite(y, f"{name}_xy={xy!r}: y"))
    if not grid.in_bounds(point):
        minx, miny, maxx, maxy = grid.extent_xy
        raise OutOfBoundsError(
            f"{name} ({point[0]:.3f}, {point[1]:.3f}) m is outside the grid extent x {minx:.3f}..{maxx:.3f}, y {miny:.3f}..{maxy:.3f} m"
        )
    cell: tuple[int, int] = grid.world_to_cell(point)
    return point, cell


# ----------------------------------------------------------------------------------------------- constructors
def rasterise(
    geometry: Any,
    bounds: tuple[float, float, float, float],
    cell_m: float,
    *,
    clearance_m: float = 0.0,
    rasterisation: str = "conservative",
    memory_budget_bytes: int = DEFAULT_MEMORY_BUDGET_BYTES,
) -> OccupancyGrid:
    """Build an :class:`OccupancyGrid` over ``bounds`` (metres) from obstacle ``geometry`` (shapely, metres).

    See :meth:`OccupancyGrid.from_layout` for the parameters.
    """
    cell_m, clearance_m = _validate(cell_m, clearance_m)
    mode = Rasterisation.parse(rasterisation, "rasterisation")
    shape = grid_shape_for(bounds, cell_m)
    check_memory_budget(shape, cell_m, memory_budget_bytes)
    origin = (float(bounds[0]), float(bounds[1]))
    clip_m = clearance_m + cell_m
    field = distance_field(geometry, origin, shape, cell_m, clip_m, square=mode is Rasterisation.CONSERVATIVE)
    return OccupancyGrid(
        blocked=_blocked_from_field(field, clearance_m),
        origin_xy=origin,
        cell_m=cell_m,
        clearance_m=clearance_m,
        guaranteed_clearance_m=guaranteed_clearance(clearance_m, cell_m, mode.value),
        rasterisation=mode.value,
        obstacle_distance_m=field,
        distance_clip_m=clip_m,
        obstacles=geometry,
    )


def inflate(grid: OccupancyGrid, clearance_m: float) -> OccupancyGrid:
    """The same grid (extent, cell size, rasterisation, obstacles) inflated by ``clearance_m`` metres instead.

    Pure: returns a new grid. Reuses the distance field when it reaches far enough, else recomputes it exactly
    from ``grid.obstacles``.
    """
    _, clearance_m = _validate(grid.cell_m, clearance_m)
    clip_m = clearance_m + grid.cell_m
    if clip_m <= grid.distance_clip_m:
        field = np.array(grid.obstacle_distance_m)
        clip_m = grid.distance_clip_m
    else:
        field = distance_field(
            grid.obstacles,
            grid.origin_xy,
            grid.shape,
            grid.cell_m,
            clip_m,
            square=grid.rasterisation == Rasterisation.CONSERVATIVE.value,
        )
    return OccupancyGrid(
        blocked=_blocked_from_field(field, clearance_m),
        origin_xy=grid.origin_xy,
        cell_m=grid.cell_m,
        clearance_m=float(clearance_m),
        guaranteed_clearance_m=guaranteed_clearance(clearance_m, grid.cell_m, grid.rasterisation),
        rasterisation=grid.rasterisation,
        obstacle_distance_m=field,
        distance_clip_m=clip_m,
        obstacles=grid.obstacles,
    )
