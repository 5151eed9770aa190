"""Path smoothing by line-of-sight shortcuts: the paper's inflection-first Floyd method and node-by-node backtracking.

Both methods backtrack from the goal and return a subsequence of the path's cells with the same endpoints; every
kept segment was checked with :func:`planner.line_of_sight` (except a raw step kept because nothing else was
visible, which only happens for "8" corner-cutting steps). By the triangle inequality the result is never longer.
"""
from __future__ import annotations


import numpy as np
from numpy.typing import ArrayLike, NDArray

from basis.errors import ConfigError
from planner import _kernels
from planner.errors import OutOfBoundsError
from planner._route_kernels import cell_turns
from planner.metrics import _EXACT_SPAN_CELLS, cell_inflections
from planner.types import CellArray, InflectionCriterion, Smoothing, SmoothResult

_CRITERION_CODE = {InflectionCriterion.DIRECTION: 0, InflectionCriterion.PAPER: 1}


def _as_cells(cells: ArrayLike, name: str = "cells") -> NDArray[np.int64]:
    """``cells`` as a C-contiguous ``(k, 2)`` int64 array (k >= 1); ConfigError naming ``name`` otherwise."""
    try:
        arr = np.asarray(cells)
    except (TypeError, ValueError) as exc:  # ragged nesting
        raise ConfigError(f"{name} must be a (k, 2) array of (row, col) integer cells: {exc}") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0:
        raise ConfigError(f"{name} must be a (k, 2) array of (row, col) cells with k >= 1, got shape {arr.shape}")
    if arr.dtype.kind not in "iu":
        raise ConfigError(f"{name} must hold integer (row, col) cell indices, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _as_blocked(blocked: ArrayLike) -> NDArray[np.bool_]:
    grid = np.asarray(blocked, dtype=bool)
    if grid.ndim != 2:
        raise ConfigError(f"blocked must be a 2-D (H, W) bool array, got {grid.ndim}-D shape {grid.shape}")
    return grid


def _check_path(grid: NDArray[np.bool_], path: NDArray[np.int64], name: str = "cells") -> None:
    """Raise unless every cell is on the grid and free and consecutive cells are 8-neighbours (one compiled pass)."""
    code, i = _kernels.check_path(grid, path)
    if code == 0:
        return
    r, c = int(path[i, 0]), int(path[i, 1])
    rows, cols = grid.shape
    if code == 1:
        raise OutOfBoundsError(f"{name}[{i}]=(row {r}, col {c}) is outside the {rows} x {cols} grid")
    if code == 2:
        raise ConfigError(f"{name}[{i}]=(row {r}, col {c}) is a blocked cell; a path must run over free cells")
    r1, c1 = int(path[i + 1, 0]), int(path[i + 1, 1])
    raise ConfigError(
        f"{name}[{i}]=(row {r}, col {c}) and {name}[{i + 1}]=(row {r1}, col {c1}) are not 8-neighbours; "
        "a path must step to an adjacent cell"
    )


def inflection_indices(cells: ArrayLike, *, criterion: str = "direction") -> NDArray[np.int64]:
    """Indices of the interior nodes of a grid path that are inflection points (see :func:`planner.path_metrics`).

    ``cells`` is a non-empty ``(k, 2)`` integer array of ``(row, col)`` cells (no grid, so no bounds check); anything
    else raises :class:`basis.errors.ConfigError` naming ``cells``.
    """
    crit = InflectionCriterion.parse(criterion, "criterion")
    arr = _as_cells(cells)
    return np.flatnonzero(_kernels._inflection_flags(arr, _CRITERION_CODE[crit])).astype(np.int64)


def smooth_with_stats(
    blocked: ArrayLike,
    cells: ArrayLike,
    *,
    method: str = "inflection-floyd",
    criterion: str = "direction",
) -> SmoothResult:
    """Smooth a grid path and count the line-of-sight checks.

    Parameters
    ----------
    blocked : (H, W) bool array_like
        True = blocked, ``[row, col]``.
    cells : (k, 2) int array_like
        A grid path, start first (k >= 1): every cell on the grid and free, consecutive cells 8-neighbours.
    method : {"inflection-floyd", "all-nodes", "none"}
        "inflection-floyd" (paper 2.2.2): from the goal, connect to successive inflection points while the line of
        sight holds; when it breaks at an inflection point, walk back node by node from it toward the last visible
        point, fix the segment to the first visible node, and continue from there to the start. "all-nodes": try
        every node in turn and keep the last visible one. "none": the input unchanged.
    criterion : {"direction", "paper"}
        Which nodes count as inflection points for "inflection-floyd".

    Returns
    -------
    SmoothResult
        ``cells`` (m, 2), ``los_checks``, ``indices`` into the input.

    Raises
    ------
    OutOfBoundsError
        A cell lies outside ``blocked`` (names its index).
    ConfigError
        ``blocked`` not 2-D; ``cells`` not a non-empty (k, 2) integer array; a blocked cell or a step between
        non-adjacent cells (names the index); an unknown ``method`` or ``criterion``.
    """
    mode = Smoothing.parse(method, "method")
    crit = InflectionCriterion.parse(criterion, "criterion")
    grid = _as_blocked(blocked)
    path = _as_cells(cells)
    _check_path(grid, path)
    k = len(path)
    if mode is Smoothing.NONE or k <= 2:
        idx = np.arange(k, dtype=np.int64)
        return SmoothResult(cells=path.copy(), los_checks=0, indices=idx, method=mode.value)
    if mode is Smoothing.INFLECTION_FLOYD:
        idx, checks = _kernels.smooth_inflection_floyd(grid, path, _CRITERION_CODE[crit])
    else:
        idx, checks = _kernels.smooth_all_nodes(grid, path)
    out = path[idx]
    fell_back = False
    if cell_inflections(out) > cell_inflections(path):
        # Safety net: never return more turns than the input. The input reduced to its own turning nodes has the
        # same shape; its straight runs keep line of sight on 4/8-safe paths.
        flags = np.zeros(k, bool)
        flags[[0, k - 1]] = True
        flags[inflection_indices(path)] = True
        idx = np.flatnonzero(flags).astype(np.int64)
        out = path[idx]
        fell_back = True
    return SmoothResult(cells=out, los_checks=int(checks), indices=idx, method=mode.value, fell_back=fell_back)


def _inflections(cells: CellArray) -> int:
    """:func:`planner.metrics.cell_inflections` of a C-contiguous int64 ``(k, 2)`` path, the kernel called directly."""
    count = int(cell_turns(cells, _EXACT_SPAN_CELLS))
    return count if count >= 0 else cell_inflections(cells)


def smooth_valid_path(blocked: NDArray[np.bool_], cells: NDArray[np.int64]) -> CellArray:
    """:func:`smooth` ("inflection-floyd", "direction") of a path known to be valid (a cost field's or a search's
    read-back: free cells, 8-neighbour steps, int64 ``(k, 2)``): the same cells, without the checks and the
    statistics, for the many candidate routes of the approach rule."""
    path = np.ascontiguousarray(cells, dtype=np.int64)
    k = len(path)
    if k <= 2:
        return path.copy()
    idx, _checks = _kernels.smooth_inflection_floyd(blocked, path, _CRITERION_CODE[InflectionCriterion.DIRECTION])
    out: CellArray = path[idx]
    if _inflections(out) > _inflections(path):  # the safety net of smooth_with_stats
        flags = np.zeros(k, bool)
        flags[[0, k - 1]] = True
        flags[inflection_indices(path)] = True
        out = path[np.flatnonzero(flags)]
    return out


def smooth(blocked: ArrayLike, cells: ArrayLike, *, method: str = "inflection-floyd", criterion: str = "direction") -> CellArray:
    """Smoothed waypoints ``(m, 2)`` of a grid path; see :func:`smooth_with_stats` (same validation and errors).

    Examples
    --------
    >>> import numpy as np
    >>> free = np.zeros((3, 5), bool)
    >>> smooth(free, [(0, 0), (0, 1), (1, 2), (1, 3), (2, 4)]).tolist()
    [[0, 0], [2, 4]]
    """
    return smooth_with_stats(blocked, cells, method=method, criterion=criterion).cells
