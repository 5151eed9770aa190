"""Path shape metrics: length, inflection points, cumulative turning angle."""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from basis.errors import ConfigError
from planner._route_kernels import cell_turns, polyline_metrics
from planner.types import InflectionCriterion, PathMetrics

_ANGLE_TOL = 1e-9


def path_metrics(points: ArrayLike, *, criterion: str = "direction") -> PathMetrics:
    """Length, inflection points and cumulative turn of a polyline.

    Parameters
    ----------
    points : (n, 2) array_like
        Finite vertices in any unit (cells or metres); repeated consecutive points are ignored. ``n`` may be 0 or 1
        (length 0).
    criterion : {"direction", "paper"}
        "direction": an interior vertex is an inflection point when the heading changes. "paper": the paper's
        eq. (2), when the lengths of the two adjacent segments differ (for grid paths: an orthogonal step next
        to a diagonal one). The paper's criterion misses 90-degree turns between two orthogonal or two diagonal
        steps and counts no turn where a long segment meets a short collinear one... it is offered for reproduction.

    Returns
    -------
    PathMetrics
        ``length`` (unit of ``points``), ``inflection_points``, ``cumulative_turn_deg`` (sum of absolute heading
        changes, degrees; the same for both criteria).

    Raises
    ------
    ConfigError
        ``points`` is not an (n, 2) array of numbers or holds NaN/inf (names the row); unknown ``criterion``.

    Examples
    --------
    >>> m = path_metrics([(0, 0), (0, 1), (0, 2), (1, 2)])
    >>> m.length, m.inflection_points, round(m.cumulative_turn_deg, 6)
    (3.0, 1, 90.0)
    >>> path_metrics([(0, 0), (0, 1), (1, 1)], criterion="paper").inflection_points
    0
    """
    crit = InflectionCriterion.parse(criterion, "criterion")
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"points must be an (n, 2) array of (x, y) numbers: {exc}") from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ConfigError(f"points must be an (n, 2) array of (x, y) vertices, got shape {pts.shape}")
    finite = np.isfinite(pts)
    if not finite.all():
        row = int(np.flatnonzero(~finite.all(axis=1))[0])
        raise ConfigError(f"points[{row}]={tuple(pts[row].tolist())} is not finite")
    if crit is InflectionCriterion.DIRECTION:  # compiled, the same arithmetic (turns above _ANGLE_TOL)
        length, inflections, turned = polyline_metrics(np.ascontiguousarray(pts, dtype=np.float64))
        return PathMetrics(float(length), int(inflections), float(turned), crit.value)
    if len(pts) > 1:
        keep = np.ones(len(pts), bool)
        keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
        pts = pts[keep]
    if len(pts) < 2:
        return PathMetrics(0.0, 0, 0.0, crit.value)
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    turn = np.abs((np.diff(heading) + math.pi) % (2 * math.pi) - math.pi)
    inflections = int(np.count_nonzero(np.abs(np.diff(lengths)) > 1e-9 * max(1.0, float(lengths.max()))))
    return PathMetrics(float(lengths.sum()), inflections, float(np.degrees(turn.sum())), crit.value)


#: a cell path spanning at most this many cells has its inflection points counted exactly in integers: two
#: non-parallel steps of at most this length differ in heading by more than 1 / span**2 > path_metrics' tolerance
_EXACT_SPAN_CELLS = 30000


def cell_inflections(cells: NDArray[np.int64]) -> int:
    """``path_metrics(cells).inflection_points`` ("direction") of an integer cell path ``(k, 2)``, counted in integer
    arithmetic (a vertex turns unless the steps into and out of it are parallel and point the same way): the same
    count, without the floating-point headings."""
    pts = np.asarray(cells)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.dtype.kind not in "iu" or len(pts) < 3:
        return path_metrics(pts).inflection_points if len(pts) else 0
    count = int(cell_turns(np.ascontiguousarray(pts, dtype=np.int64), _EXACT_SPAN_CELLS))
    return count if count >= 0 else path_metrics(pts).inflection_points
