"""The clearances a rectangular robot body needs, and a no-path error stated in safety-distance terms.

Part of :mod:`planner.body` (its public names are re-exported there): the margins (:class:`BodyClearance`) every
body check and the travel grid are built from.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from basis.checks import check_finite
from planner.errors import NoPathError

#: default tracking margin of the path follower, metres: how far the driven centre may stray from the polyline toward
#: an obstacle (on-the-move corner cut <= 2 cm, physics drift, straightening slack). ``benchmarks/bench_safety.py``
#: (reference warehouse, 30/10/5/2.5 cm, both routes): with it the body keeps >= 0.198 m for a 0.15 m safety
#: distance; the largest cross-track error from the driven polyline was 0.076 m, where the body had >= 0.28 m of room
DEFAULT_TRACKING_MARGIN_M = 0.04
#: default largest distance a straightened chord may lie from the grid steps it replaces, metres
DEFAULT_STRAIGHTEN_TOLERANCE_M = 1.0
#: a straightened chord may be this much closer to the obstacles than the steps it replaces, metres
DEFAULT_STRAIGHTEN_SLACK_M = 0.002
#: headings of a turn fan are sampled at most this far apart, radians (the sampled fan misses < 0.5 mm of a 0.46 m arc)
FAN_STEP_RAD = math.radians(2.5)

Points = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class BodyClearance:
    """The clearances a rectangular robot body needs to keep ``safety_m`` from every obstacle, metres.

    The promise: the distance from the robot's footprint (its ``length_m x width_m`` rectangle centred on the axle
    midpoint) to every obstacle polygon stays >= ``safety_m`` at every instant of the driven run, for every route the
    twin drives (the raw grid route and the smoothed route), at every cell size. It is kept by planning on ONE grid
    built with ``grid_clearance_m`` (= ``travel_m``) and by requiring every turn of the driven polyline (turn fan,
    start and goal pose) to keep ``safety_m + tracking_margin_m`` (:func:`turn_clearances`); the twin measures it.

    Attributes
    ----------
    length_m, width_m : float
        Footprint along and across the driving direction, metres.
    safety_m : float
        The safety distance of the footprint from every obstacle, metres.
    tracking_margin_m : float
        The largest distance the driven centre strays from the planned polyline toward an obstacle, metres.
    travel_m : float
        Clearance of the centre line along a segment: ``width_m / 2 + safety_m + tracking_margin_m``, metres.
    turning_m : float
        Clearance of the centre for a full rotation in place (circumscribed radius ``hypot(L, W) / 2`` + safety +
        tracking margin), metres. A turn whose fan does not fit needs at most this much room.
    grid_clearance_m : float
        The clearance the planning grid is built with (``travel_m``), metres.
    cell_m : float
        The cell size the clearances were derived for, metres (the margins do not depend on it: conservative
        rasterisation guarantees the grid clearance at any cell size, and the straightened chords never lose it).
    """

    length_m: float
    width_m: float
    safety_m: float
    tracking_margin_m: float
    travel_m: float
    turning_m: float
    grid_clearance_m: float
    cell_m: float

    @property
    def half_diagonal_m(self) -> float:
        """Circumscribed radius of the footprint about its centre, metres."""
        return math.hypot(self.length_m, self.width_m) / 2

    @property
    def fan_required_m(self) -> float:
        """Distance a turn fan (nominal swept footprint) must keep from every obstacle, metres."""
        return self.safety_m + self.tracking_margin_m


def body_clearance(
    robot_length_m: float,
    robot_width_m: float,
    safety_m: float,
    *,
    cell_m: float,
    tracking_margin_m: float = DEFAULT_TRACKING_MARGIN_M,
) -> BodyClearance:
    """The clearances of a ``robot_length_m x robot_width_m`` body keeping ``safety_m`` (all metres).

    Raises
    ------
    ConfigError
        For a non-positive size or cell, a negative safety distance or margin.

    Examples
    --------
    >>> b = body_clearance(0.70, 0.60, 0.15, cell_m=0.1)
    >>> round(b.travel_m, 3), round(b.turning_m, 3), b.grid_clearance_m == b.travel_m
    (0.49, 0.651, True)
    """
    length = check_finite(robot_length_m, "robot_length_m", positive=True)
    width = check_finite(robot_width_m, "robot_width_m", positive=True)
    safety = check_finite(safety_m, "safety_m", non_negative=True)
    cell = check_finite(cell_m, "cell_m", positive=True)
    margin = check_finite(tracking_margin_m, "tracking_margin_m", non_negative=True)
    travel = width / 2 + safety + margin
    turning = math.hypot(length, width) / 2 + safety + margin
    return BodyClearance(
        length_m=length, width_m=width, safety_m=safety, tracking_margin_m=margin, travel_m=travel,
        turning_m=turning, grid_clearance_m=travel, cell_m=cell,
    )


def largest_safety_m(body: BodyClearance, max_clearance_m: float) -> float:
    """The largest safety distance (metres) that still connects, from the largest connecting grid clearance.

    ``max_clearance_m`` is :attr:`planner.NoPathError.max_clearance_m` of a grid built with
    ``body.grid_clearance_m``; the grid clearance is ``safety + (grid_clearance_m - safety_m)``, so the safety
    distance that fits is ``max_clearance_m - (grid_clearance_m - safety_m)`` (negative: not even without a safety
    distance).

    Examples
    --------
    >>> round(largest_safety_m(body_clearance(0.7, 0.6, 0.15, cell_m=0.1), 0.41), 3)
    0.07
    """
    return float(max_clearance_m) - (body.grid_clearance_m - body.safety_m)


class BodyNoPathError(NoPathError):
    """No route keeps the safety distance from the body: the message says so in safety terms.

    Attributes (besides :class:`planner.NoPathError`'s)
    ----------
    safety_m : float
        The safety distance asked for, metres.
    max_safety_m : float or None
        The largest safety distance that connects start and goal (None when not even a point robot connects).
    where_xy : tuple[float, float] or None
        A turn that does not fit the body (when the corridor fits but a turn does not), metres.
    """

    def __init__(self, message: str, *, safety_m: float, max_safety_m: Optional[float],
                 where_xy: Optional[tuple[float, float]] = None, clearance_m: Optional[float] = None,
                 max_clearance_m: Optional[float] = None, point_robot_connected: Optional[bool] = None) -> None:
        super().__init__(message, clearance_m=clearance_m, max_clearance_m=max_clearance_m,
                         point_robot_connected=point_robot_connected)
        self.safety_m = safety_m
        self.max_safety_m = max_safety_m
        self.where_xy = where_xy


def body_no_path_error(error: NoPathError, body: BodyClearance) -> BodyNoPathError:
    """Restate a grid :class:`NoPathError` (grid built with ``body.grid_clearance_m``) in safety-distance terms."""
    if error.max_clearance_m is None:
        return BodyNoPathError(
            f"no path at safety distance {body.safety_m:.2f} m for the {body.length_m:g} x {body.width_m:g} m body: "
            f"{error}", safety_m=body.safety_m, max_safety_m=None, clearance_m=error.clearance_m,
            point_robot_connected=error.point_robot_connected)
    best = largest_safety_m(body, error.max_clearance_m)
    if best < 0:
        tail = "the body does not fit through even without a safety distance"
    else:
        tail = f"the largest safety distance that connects start and goal is {math.floor(best * 100 + 1e-9) / 100:.2f} m"
    return BodyNoPathError(
        f"no path at safety distance {body.safety_m:.2f} m for the {body.length_m:g} x {body.width_m:g} m body; "
        f"{tail} (grid clearance {body.grid_clearance_m:.3f} m = half-width + safety + "
        f"{body.tracking_margin_m:.3f} m tracking margin, cell {body.cell_m * 100:g} cm)",
        safety_m=body.safety_m, max_safety_m=best, clearance_m=error.clearance_m,
        max_clearance_m=error.max_clearance_m, point_robot_connected=error.point_robot_connected)
