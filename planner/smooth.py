"""Path smoothing by line-of-sight shortcuts: the paper's inflection-first Floyd method and node-by-node backtracking.

Both methods backtrack from the goal and return a subsequence of the path's cells with the same endpoints; every
kept segment was checked with :func:`planner.line_of_sight` (except a raw step kept because nothing else was
visible, which only happens for "8" corner-cutting steps). By the triangle inequality the result is never longer.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from planner import _kernels
from planner.metrics import path_metrics
from planner.types import CellArray, InflectionCriterion, Smoothing, SmoothResult

_CRITERION_CODE = {InflectionCriterion.DIRECTION: 0, InflectionCriterion.PAPER: 1}


def inflection_indices(cells: ArrayLike, *, criterion: str = "direction") -> NDArray[np.int64]:
    """Indices of the interior nodes of a grid path that are inflection points (see :func:`planner.path_metrics`)."""
    crit = InflectionCriterion.parse(criterion, "criterion")
    arr = np.ascontiguousarray(np.asarray(cells, dtype=np.int64).reshape(-1, 2))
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
        A connected grid path, start first.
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
    """
    mode = Smoothing.parse(method, "method")
    crit = InflectionCriterion.parse(criterion, "criterion")
    grid = np.asarray(blocked, dtype=bool)
    path = np.ascontiguousarray(np.asarray(cells, dtype=np.int64).reshape(-1, 2))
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
    if path_metrics(out).inflection_points > path_metrics(path).inflection_points:
        # Safety net: never return more turns than the input. The input reduced to its own turning nodes has the
        # same shape; its straight runs keep line of sight on 4/8-safe paths.
        flags = np.zeros(k, bool)
        flags[[0, k - 1]] = True
        flags[inflection_indices(path)] = True
        idx = np.flatnonzero(flags).astype(np.int64)
        out = path[idx]
        fell_back = True
    return SmoothResult(cells=out, los_checks=int(checks), indices=idx, method=mode.value, fell_back=fell_back)


def smooth(blocked: ArrayLike, cells: ArrayLike, *, method: str = "inflection-floyd", criterion: str = "direction") -> CellArray:
    """Smoothed waypoints ``(m, 2)`` of a grid path; see :func:`smooth_with_stats`.

    Examples
    --------
    >>> import numpy as np
    >>> free = np.zeros((3, 5), bool)
    >>> smooth(free, [(0, 0), (0, 1), (1, 2), (1, 3), (2, 4)]).tolist()
    [[0, 0], [2, 4]]
    """
    return smooth_with_stats(blocked, cells, method=method, criterion=criterion).cells
