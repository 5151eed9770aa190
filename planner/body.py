"""The robot's body in planning: the clearances a footprint needs, the polyline the follower drives, turn checks.

The promise (issue 10): the safety distance is the distance from the robot's FOOTPRINT (its ``length x width``
rectangle, not its centre) to every obstacle polygon, at every instant of the driven run, for every route the twin
drives (the raw improved 8-way route and the smoothed route), at every cell size. The planner keeps it by

* ONE occupancy grid built with the **travel clearance** ``width / 2 + safety + tracking margin``
  (``BodyClearance.grid_clearance_m``; conservative rasterisation guarantees it for every point of a line-of-sight
  path at any cell size): along every segment the body's sides keep the safety distance. It decides whether the
  drawing has room for the body at all (:class:`BodyNoPathError` in safety terms otherwise), and coverage, alarm and
  sweep can reuse it;
* :func:`body_plan`: the route is re-planned on :func:`turning_room_grid` of that grid (cells with room for a full
  rotation, plus the travel-only cells on the runs the route needs: doors, the way into a probe's aisle), so that it
  keeps turning room wherever the drawing has it;
* the **turn fan** of every vertex of the polyline the follower drives (the footprint rotated about the vertex from
  the incoming to the outgoing heading; the start rotation and the goal pose too) must keep
  ``safety + tracking margin`` (:func:`turn_clearances`, exact with shapely); turns without that room are moved back
  or on along their lines or spread over an arc (:func:`repair_turns`), and a turn that cannot be placed is refused
  with the place named;
* the follower drives a grid staircase as a straight chord (:func:`straighten`: only where the chord is no closer to
  the obstacles than the steps it replaces), so that it neither stops nor weaves at every cell.

The twin's follower applies the same :func:`driven_route` (``twin.FollowerParams(turn_room_m=...)``), so that the
polyline checked here is the one driven. Pure numpy/shapely/scipy; never imports the twin.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Optional

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from basis.checks import check_finite
from planner.errors import NoPathError, PlanningError
from planner.grid import OccupancyGrid
from planner.plan import plan
from planner.types import PlanResult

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


# ------------------------------------------------------------------------------------------------ geometry
class ObstacleIndex:
    """Obstacle boundaries split into single edges in an STRtree, for fast exact distances (metres).

    Parameters
    ----------
    obstacles : shapely geometry
        The obstacle polygons, metres.
    """

    __slots__ = ("geometry", "_polygons", "_poly_tree", "_edge_tree", "_edge_polygon")

    def __init__(self, obstacles: Any) -> None:
        self.geometry = obstacles
        parts = [g for g in shapely.get_parts(obstacles) if not g.is_empty] if obstacles is not None else []
        self._polygons = np.asarray(parts, dtype=object)
        self._poly_tree = shapely.STRtree(self._polygons)
        edges: list[NDArray[np.float64]] = []
        owner: list[NDArray[np.int64]] = []
        for index, polygon in enumerate(parts):
            for ring in shapely.get_rings(polygon):
                coords = shapely.get_coordinates(ring)
                if len(coords) >= 2:
                    edges.append(np.stack([coords[:-1], coords[1:]], axis=1))
                    owner.append(np.full(len(coords) - 1, index, dtype=np.int64))
        lines = shapely.linestrings(np.concatenate(edges)) if edges else np.zeros(0, dtype=object)
        self._edge_polygon = np.concatenate(owner) if owner else np.zeros(0, dtype=np.int64)
        self._edge_tree = shapely.STRtree(lines)

    @property
    def empty(self) -> bool:
        return len(self._polygons) == 0

    def nearest(self, geometries: Any) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Exact distance (m) of each geometry to the obstacles (0 when touching/overlapping) and the index of the
        nearest obstacle polygon (``-1`` without obstacles)."""
        geoms = np.asarray(geometries, dtype=object).reshape(-1)
        n = len(geoms)
        dist = np.full(n, np.inf)
        which = np.full(n, -1, dtype=np.int64)
        if n == 0 or self.empty:
            return dist, which
        (src, dst), d = self._edge_tree.query_nearest(geoms, return_distance=True, all_matches=False)
        dist[src] = d
        which[src] = self._edge_polygon[dst]
        hit_src, hit_poly = self._poly_tree.query(geoms, predicate="intersects")
        dist[hit_src] = 0.0
        which[hit_src] = hit_poly
        return dist, which

    def polygon(self, index: int) -> Any:
        """The obstacle polygon of ``index`` (from :meth:`nearest`)."""
        return self._polygons[index]


def footprints(xy: ArrayLike, yaw: ArrayLike, length_m: float, width_m: float) -> NDArray[Any]:
    """Footprint rectangles (shapely polygons) centred on ``xy`` ``(n, 2)`` metres with headings ``yaw`` ``(n,)``."""
    pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    heading = np.asarray(yaw, dtype=np.float64).reshape(-1)
    hl, hw = length_m / 2, width_m / 2
    corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw], [hl, hw]])
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    xs = pts[:, 0:1] + c * corners[:, 0] - s * corners[:, 1]
    ys = pts[:, 1:2] + s * corners[:, 0] + c * corners[:, 1]
    return np.asarray(shapely.polygons(np.stack([xs, ys], axis=-1)), dtype=object)


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def _compress(points: Points) -> Points:
    """Drop repeated points and interior vertices on a straight line (exactly collinear, same direction)."""
    keep = np.ones(len(points), dtype=bool)
    d = np.diff(points, axis=0)
    keep[1:] = np.hypot(d[:, 0], d[:, 1]) > 1e-12
    pts: Points = points[keep]
    if len(pts) <= 2:
        return pts
    d = np.diff(pts, axis=0)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    dot = (d[:-1] * d[1:]).sum(axis=1)
    scale = np.hypot(d[:-1, 0], d[:-1, 1]) * np.hypot(d[1:, 0], d[1:, 1])
    straight = (np.abs(cross) <= 1e-9 * scale) & (dot > 0)
    kept: Points = pts[np.concatenate([[True], ~straight, [True]])]
    return kept


def straighten(
    points: ArrayLike,
    obstacles: Any,
    *,
    tolerance_m: float = DEFAULT_STRAIGHTEN_TOLERANCE_M,
    slack_m: float = DEFAULT_STRAIGHTEN_SLACK_M,
    index: Optional[ObstacleIndex] = None,
) -> Points:
    """The polyline the follower drives: grid staircases replaced by straight chords where that costs no clearance.

    Douglas-Peucker with a clearance test: the chord from vertex ``i`` to vertex ``j`` replaces the vertices between
    them when all of them lie within ``tolerance_m`` of the chord and the chord is at least as far from the
    obstacles as the closest of the segments it replaces, minus ``slack_m``. The result is a subsequence of the
    input vertices (first and last kept) whose clearance is >= the input's clearance - ``slack_m``.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Path vertices, metres (e.g. every cell centre of a grid route).
    obstacles : shapely geometry or None
        Obstacle polygons, metres.
    tolerance_m, slack_m : float
        See above, metres.
    index : ObstacleIndex, optional
        A prepared index of ``obstacles`` (reused across calls).

    Returns
    -------
    ndarray, shape (k, 2)

    Examples
    --------
    >>> stairs = [(0, 0), (1, 0), (2, 1), (3, 1), (4, 2)]
    >>> straighten(stairs, None, tolerance_m=1.0).tolist()
    [[0.0, 0.0], [4.0, 2.0]]
    """
    pts = _compress(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    n = len(pts)
    if n <= 2:
        return pts
    tree = index if index is not None else ObstacleIndex(obstacles)
    segments = shapely.linestrings(np.stack([pts[:-1], pts[1:]], axis=1))
    seg_clear, _ = tree.nearest(segments)
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = pts[i], pts[j]
        ab = b - a
        length = math.hypot(ab[0], ab[1])
        inner = pts[i + 1 : j]
        if length < 1e-12:
            dev = np.hypot(inner[:, 0] - a[0], inner[:, 1] - a[1])
        else:
            t = np.clip(((inner - a) @ ab) / (length * length), 0.0, 1.0)
            proj = a + t[:, None] * ab
            dev = np.hypot(inner[:, 0] - proj[:, 0], inner[:, 1] - proj[:, 1])
        k = i + 1 + int(np.argmax(dev))
        if float(dev.max()) <= tolerance_m:
            chord_clear, _ = tree.nearest([shapely.LineString([a, b])])
            if chord_clear[0] >= float(seg_clear[i:j].min()) - slack_m:
                continue
        keep[k] = True
        stack.append((i, k))
        stack.append((k, j))
    kept: Points = pts[keep]
    return kept


@dataclass(frozen=True, slots=True)
class TurnClearance:
    """Clearance of the body where it turns on a driven polyline.

    Attributes
    ----------
    index : int
        Vertex index in the polyline (0 = start pose, last = goal pose).
    x_m, y_m : float
        The vertex, metres.
    turn_rad : float
        Signed heading change there, radians (start: from the start heading to the first segment; goal: 0).
    clearance_m : float
        Exact distance from the turn fan (footprint rotated about the vertex through the turn) to the obstacles,
        metres.
    """

    index: int
    x_m: float
    y_m: float
    turn_rad: float
    clearance_m: float


def _fan_clearances(
    pts: Points, length_m: float, width_m: float, tree: ObstacleIndex, start_heading_rad: Optional[float],
    enough_m: Optional[float] = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-vertex turn-fan clearance (m) and signed turn (rad) of a compressed polyline ``pts`` (k >= 2).

    With ``enough_m``, a vertex whose distance to the obstacles minus the half-diagonal (a lower bound of any fan's
    clearance there: the footprint stays within that circle) is already ``>= enough_m`` gets that lower bound, and
    only the other vertices have their fans measured exactly.
    """
    d = np.diff(pts, axis=0)
    headings = np.arctan2(d[:, 1], d[:, 0])
    incoming = np.concatenate([[headings[0] if start_heading_rad is None else float(start_heading_rad)], headings])
    outgoing = np.concatenate([headings, [headings[-1]]])
    turns = _wrap(outgoing - incoming)
    per_vertex = np.full(len(pts), np.inf)
    exact = np.ones(len(pts), dtype=bool)
    if enough_m is not None:
        bound = tree.nearest(shapely.points(pts))[0] - math.hypot(length_m, width_m) / 2.0
        exact = bound < enough_m
        per_vertex[~exact] = bound[~exact]
    chosen = np.flatnonzero(exact)
    if len(chosen):
        steps = np.maximum(1, np.ceil(np.abs(turns[chosen]) / FAN_STEP_RAD).astype(np.int64))
        owner = np.repeat(chosen, steps + 1)
        offsets = np.concatenate([np.linspace(0.0, 1.0, k + 1) for k in steps])
        yaws = incoming[owner] + offsets * turns[owner]
        dist, _ = tree.nearest(footprints(pts[owner], yaws, length_m, width_m))
        np.minimum.at(per_vertex, owner, dist)
    return per_vertex, turns


def turn_clearances(
    route_xy: ArrayLike,
    body: BodyClearance,
    obstacles: Any,
    *,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
    enough_m: Optional[float] = None,
) -> tuple[TurnClearance, ...]:
    """The turn fan clearance at every vertex of a driven polyline (the start and goal poses included), metres.

    The fan at a vertex is the footprint at the vertex, rotated from the incoming segment's heading to the outgoing
    one (sampled every :data:`FAN_STEP_RAD`); at the start from ``start_heading_rad`` (None: no initial turn) to the
    first segment, at the goal the footprint at the last heading. The promise needs every value
    >= ``body.fan_required_m``. With ``enough_m``, a vertex so far from every obstacle that no fan there can come
    within ``enough_m`` gets that lower bound (its distance minus the half-diagonal) instead of the exact fan
    distance (a check against a threshold needs no more, and costs one distance query for such a vertex).
    """
    pts = _compress(np.asarray(route_xy, dtype=np.float64).reshape(-1, 2))
    if len(pts) < 2:
        return ()
    tree = index if index is not None else ObstacleIndex(obstacles)
    per_vertex, turns = _fan_clearances(pts, body.length_m, body.width_m, tree, start_heading_rad, enough_m=enough_m)
    return tuple(
        TurnClearance(i, float(pts[i, 0]), float(pts[i, 1]), float(turns[i]), float(per_vertex[i]))
        for i in range(len(pts))
    )


def _key(point: NDArray[np.float64]) -> tuple[float, float]:
    return (round(float(point[0]), 6), round(float(point[1]), 6))


def _arc(v: NDArray[np.float64], u_in: NDArray[np.float64], u_out: NDArray[np.float64], t: float,
         pieces: int) -> list[NDArray[np.float64]]:
    """Vertices of ``pieces`` chords of the circular arc tangent to the incoming line ``t`` before ``v`` and to the
    outgoing line ``t`` after it (its end points included: ``pieces + 1`` vertices)."""
    a, b = v - t * u_in, v + t * u_out
    turn = math.atan2(u_in[0] * u_out[1] - u_in[1] * u_out[0], float(u_in @ u_out))
    if abs(turn) < 1e-9 or pieces == 1:
        return [a, b]
    radius = t / math.tan(abs(turn) / 2)
    side = math.copysign(1.0, turn)
    normal = np.array([-u_in[1], u_in[0]]) * side
    centre = a + radius * normal
    start = math.atan2(a[1] - centre[1], a[0] - centre[0])
    angles = start + side * np.linspace(0.0, abs(turn), pieces + 1)
    return [centre + radius * np.array([math.cos(x), math.sin(x)]) for x in angles]


def _move_turn(
    pts: Points, fans: NDArray[np.float64], i: int, length_m: float, width_m: float, room_m: float,
    tree: ObstacleIndex, start_heading_rad: Optional[float], shifts: NDArray[np.float64], slack_m: float,
) -> Optional[Points]:
    """``pts`` with the turn at interior vertex ``i`` moved or split where the body has room (None: nowhere)."""
    p_, v, q = pts[i - 1], pts[i], pts[i + 1]
    len_in, len_out = float(np.hypot(*(v - p_))), float(np.hypot(*(q - v)))
    u_in = (v - p_) / max(len_in, 1e-12)
    u_out = (q - v) / max(len_out, 1e-12)
    bar = float(tree.nearest(shapely.linestrings(np.stack([[p_, v], [v, q]])))[0].min()) - slack_m
    for t in shifts:
        options: list[list[NDArray[np.float64]]] = [[v - t * u_out], [v + t * u_in]]
        if t < min(len_in, len_out):  # spread the turn over an arc tangent to both lines t before and after
            options.extend(_arc(v, u_in, u_out, t, pieces) for pieces in (1, 2, 4))
        for moved in options:
            chain = [p_, *moved, q]
            segs = shapely.linestrings(np.stack([[chain[k], chain[k + 1]] for k in range(len(chain) - 1)]))
            if float(tree.nearest(segs)[0].min()) < bar:
                continue
            candidate = np.vstack([pts[:i], np.asarray(moved), pts[i + 1 :]])
            lo, hi = max(0, i - 2), min(len(candidate), i + len(moved) + 2)
            heading = start_heading_rad if lo == 0 else float(np.arctan2(*(candidate[lo] - candidate[lo - 1])[::-1]))
            window_fans, _ = _fan_clearances(candidate[lo:hi], length_m, width_m, tree, heading)
            if hi < len(candidate):
                window_fans[-1] = np.inf  # not the goal: its outgoing heading lies outside the window
            new = window_fans[i - lo : i - lo + len(moved)]
            before = window_fans[i - 1 - lo] if i - 1 >= lo else np.inf
            after = window_fans[i + len(moved) - lo] if i + len(moved) - lo < len(window_fans) else np.inf
            if (new.min() >= room_m and before >= min(room_m, fans[i - 1]) - 1e-9
                    and after >= min(room_m, fans[i + 1]) - 1e-9):
                return candidate
    return None


def _move_goal(
    pts: Points, fans: NDArray[np.float64], i: int, length_m: float, width_m: float, room_m: float,
    tree: ObstacleIndex, start_heading_rad: Optional[float], shifts: NDArray[np.float64],
) -> Optional[Points]:
    """``pts`` with the goal moved back along the last segment until the footprint there keeps ``room_m``."""
    p_, g = pts[i - 1], pts[i]
    length = float(np.hypot(*(g - p_)))
    u = (g - p_) / max(length, 1e-12)
    for t in shifts:
        if t > length - 0.05:
            break
        candidate = np.vstack([pts[:i], (g - t * u)[None, :]])
        clear, _ = tree.nearest(footprints(candidate[-1:], [math.atan2(u[1], u[0])], length_m, width_m))
        if clear[0] >= room_m:
            return candidate
    return None


def repair_turns(
    points: ArrayLike,
    obstacles: Any,
    *,
    length_m: float,
    width_m: float,
    room_m: float,
    start_heading_rad: Optional[float] = None,
    slack_m: float = DEFAULT_STRAIGHTEN_SLACK_M,
    max_shift_m: float = 3.0,
    step_m: float = 0.05,
    move_goal: bool = False,
    index: Optional[ObstacleIndex] = None,
) -> Points:
    """Move turns the body has no room for to where it has: align before entering a narrow passage, leave it first.

    For an interior vertex ``V`` (between ``P`` and ``Q``) whose turn fan is closer than ``room_m`` to an obstacle,
    the turn is moved by ``t = step_m, 2 step_m, ... max_shift_m`` metres either back along the outgoing line
    (``V' = V - t u_out``: the robot lines up with the passage before it enters) or on along the incoming line
    (``V' = V + t u_in``: it leaves the passage straight before it turns), or split into two half turns ``t`` before
    and after it. The first change is taken whose fans keep ``room_m``, whose new segments are no closer to the
    obstacles than the segments they replace (minus ``slack_m``), and that does not make a neighbouring turn worse.
    With ``move_goal`` a goal pose without room is moved back along the last segment (the robot stops short; the
    twin never does this: its goal is the goal). Turns that cannot be moved stay (the caller's check reports them);
    the start pose is never moved.

    Returns
    -------
    ndarray, shape (k, 2)
        The polyline, metres (the input, compressed, when no turn needed moving).
    """
    pts = _compress(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    if len(pts) < 2:
        return pts
    tree = index if index is not None else ObstacleIndex(obstacles)
    shifts = np.arange(step_m, max_shift_m + 1e-9, step_m)
    tried: set[tuple[float, float]] = set()
    for _ in range(4 * len(pts)):
        fans, _turns = _fan_clearances(pts, length_m, width_m, tree, start_heading_rad, enough_m=room_m + 0.05)
        last = len(pts) if move_goal else len(pts) - 1
        bad = [i for i in range(1, last) if fans[i] < room_m and _key(pts[i]) not in tried]
        if not bad:
            break
        i = min(bad, key=lambda k: fans[k])
        tried.add(_key(pts[i]))
        candidate = _move_goal(pts, fans, i, length_m, width_m, room_m, tree, start_heading_rad, shifts) \
            if i == len(pts) - 1 else \
            _move_turn(pts, fans, i, length_m, width_m, room_m, tree, start_heading_rad, shifts, slack_m)
        if candidate is not None:
            pts = _compress(candidate)
    return pts


def tight_turns(
    route_xy: ArrayLike,
    body: BodyClearance,
    obstacles: Any,
    *,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
) -> tuple[TurnClearance, ...]:
    """The turns of ``route_xy`` whose fan is closer to an obstacle than ``body.fan_required_m`` (worst first)."""
    found = [t for t in turn_clearances(route_xy, body, obstacles, start_heading_rad=start_heading_rad, index=index,
                                        enough_m=body.fan_required_m + 0.05)
             if t.clearance_m < body.fan_required_m - 1e-9]
    return tuple(sorted(found, key=lambda t: t.clearance_m))


def driven_route(
    points: ArrayLike,
    obstacles: Any,
    *,
    length_m: float = 0.0,
    width_m: float = 0.0,
    room_m: float = 0.0,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
    tolerance_m: float = DEFAULT_STRAIGHTEN_TOLERANCE_M,
    slack_m: float = DEFAULT_STRAIGHTEN_SLACK_M,
) -> Points:
    """The polyline the twin's follower drives for ``points``: :func:`straighten`, then (with a footprint and
    ``room_m > 0``) :func:`repair_turns` (the twin's :class:`twin.controller.FollowerParams` defaults)."""
    tree = index if index is not None else ObstacleIndex(obstacles)
    route = straighten(points, None, tolerance_m=tolerance_m, slack_m=slack_m, index=tree) if tolerance_m > 0 else \
        _compress(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    if room_m > 0 and length_m > 0 and width_m > 0:
        route = repair_turns(route, None, length_m=length_m, width_m=width_m, room_m=room_m,
                             start_heading_rad=start_heading_rad, slack_m=slack_m, index=tree)
    return route


def route_tight_turns(
    route_xy: ArrayLike,
    body: BodyClearance,
    obstacles: Any,
    *,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
) -> tuple[TurnClearance, ...]:
    """The turns the body has no room for on ``route_xy`` as the twin's follower will drive it (worst first).

    The route is made into the driven polyline exactly as :func:`twin.simulate` does with
    ``FollowerParams(turn_room_m=body.fan_required_m)`` (:func:`driven_route`); an empty tuple means every turn fan,
    the start rotation (from ``start_heading_rad``) and the goal pose keep ``body.fan_required_m``. Use it on the
    final route (e.g. after prepending a dock pose) before driving it.
    """
    tree = index if index is not None else ObstacleIndex(obstacles)
    driven = driven_route(route_xy, None, length_m=body.length_m, width_m=body.width_m, room_m=body.fan_required_m,
                          start_heading_rad=start_heading_rad, index=tree)
    return tight_turns(driven, body, None, start_heading_rad=start_heading_rad, index=tree)


@dataclass(frozen=True, slots=True, eq=False)
class BodyGrids:
    """What :func:`body_plan` derives from the travel grid and the drawing, made once for many routes on one grid.

    Attributes
    ----------
    grid : OccupancyGrid
        The travel grid (clearance ``body.grid_clearance_m``).
    turning : OccupancyGrid
        The grid inflated to the turning clearance (``body.turning_m``): where the body can rotate fully.
    labels : (H, W) int ndarray, read-only
        Connected regions of ``turning``'s free cells (8-connected), 0 on blocked cells.
    index : ObstacleIndex
        The drawing's obstacles for the exact turn-fan distances.
    body : BodyClearance
    """

    grid: OccupancyGrid
    turning: OccupancyGrid
    labels: NDArray[np.int32]
    index: ObstacleIndex
    body: BodyClearance


def body_grids(layout: Any, grid: OccupancyGrid, body: BodyClearance) -> BodyGrids:
    """Prepare :class:`BodyGrids` for ``body_plan(..., prepared=...)`` (coverage, alarm and sweep plan many routes
    on one grid; each would otherwise inflate the turning grid and index the obstacles again)."""
    from scipy import ndimage

    from planner.inflate import inflate

    turning = inflate(grid, body.turning_m)
    labels, _count = ndimage.label(~turning.blocked, structure=np.ones((3, 3), dtype=bool))
    labels = np.asarray(labels, dtype=np.int32)
    labels.flags.writeable = False
    return BodyGrids(grid, turning, labels, ObstacleIndex(getattr(layout, "obstacles", grid.obstacles)), body)


def turning_room_grid(
    grid: OccupancyGrid, body: BodyClearance, narrow_cells: ArrayLike, *, turning: Optional[OccupancyGrid] = None,
    labels: Optional[NDArray[np.int32]] = None,
) -> OccupancyGrid:
    """The body's planning grid: turning clearance everywhere, travel clearance only near ``narrow_cells``.

    A cell is free when it keeps ``body.turning_m`` (the footprint can rotate fully there), or when it keeps
    ``grid.clearance_m`` (= ``body.travel_m``) and lies within ``turning_m - travel_m`` plus one cell of a narrow cell:
    a cell of the travel-grid route ``narrow_cells`` that lacks turning room on a run the route needs (a run that
    bridges two regions with turning room, like a door, or that leads to the start or the goal; a run that leaves
    and re-enters the same region only hugs an obstacle and is dropped). Routes on it therefore
    keep the travel clearance everywhere (the grid's guarantee) and leave turning room wherever the drawing has it.
    """
    from planner.inflate import inflate

    if turning is None:
        turning = inflate(grid, body.turning_m)
    narrow = np.zeros(grid.shape, dtype=bool)
    cells = np.asarray(narrow_cells, dtype=np.int64).reshape(-1, 2)
    if len(cells):
        if labels is None:
            from scipy import ndimage

            labels, _count = ndimage.label(~turning.blocked, structure=np.ones((3, 3), dtype=bool))
        on_path = labels[cells[:, 0], cells[:, 1]]
        k = 0
        while k < len(cells):  # runs of route cells without turning room
            if on_path[k]:
                k += 1
                continue
            end = k
            while end < len(cells) and not on_path[end]:
                end += 1
            before = int(on_path[k - 1]) if k > 0 else -1
            after = int(on_path[end]) if end < len(cells) else -1
            if before < 0 or after < 0 or before != after:  # needed: a bridge, or the way to the start/goal
                narrow[cells[k:end, 0], cells[k:end, 1]] = True
            k = end
    rows, cols = np.nonzero(narrow)
    if len(rows):
        radius = int(math.ceil((body.turning_m - grid.clearance_m) / grid.cell_m)) + 1
        dy, dx = np.mgrid[-radius : radius + 1, -radius : radius + 1]
        inside = (dy * dy + dx * dx) <= radius * radius
        rr = np.clip(rows[:, None] + dy[inside][None, :], 0, grid.shape[0] - 1)
        cc = np.clip(cols[:, None] + dx[inside][None, :], 0, grid.shape[1] - 1)
        narrow[rr.ravel(), cc.ravel()] = True
    free = ~turning.blocked | (narrow & ~grid.blocked)
    return replace(grid, blocked=~free)


def _tight_routes(
    result: PlanResult, body: BodyClearance, index: ObstacleIndex, start_heading_rad: Optional[float],
    driven: tuple[str, ...] = ("smoothed", "raw"),
) -> list[tuple[str, TurnClearance, int]]:
    """``(route name, worst tight turn, vertex count)`` of the driven routes (``driven``: ``"smoothed"``,
    ``"raw"``) of ``result``."""
    found = []
    routes = {"smoothed": result.smoothed_xy, "raw": result.raw_xy}
    for name, xy in ((name, routes[name]) for name in driven):
        bad = route_tight_turns(xy, body, None, start_heading_rad=start_heading_rad, index=index)
        if bad:
            count = len(driven_route(xy, None, length_m=body.length_m, width_m=body.width_m,
                                     room_m=body.fan_required_m, start_heading_rad=start_heading_rad, index=index))
            found.append((name, bad[0], count))
    return found


# long function: over 80 lines only through its docstring (66 lines of code)
def body_plan(
    layout: Any,
    start_xy: Any,
    goal_xy: Any,
    *,
    body: BodyClearance,
    cell_m: float,
    moves: str = "8-safe",
    smoothing: str = "inflection-floyd",
    algorithm: str = "astar",
    rasterisation: str = "conservative",
    keep_expanded: bool = False,
    grid: Optional[OccupancyGrid] = None,
    start_heading_rad: Optional[float] = None,
    snap: bool = False,
    prepared: Optional[BodyGrids] = None,
    driven: tuple[str, ...] = ("smoothed", "raw"),
) -> PlanResult:
    """Plan a route the body can drive: travel clearance where the drawing is narrow, turning room elsewhere.

    1. Plan on the travel grid (``grid``, built with ``body.grid_clearance_m``; built here when None): this decides
       whether the drawing gives the body room at all (else :class:`BodyNoPathError` in safety terms).
    2. Re-plan on :func:`turning_room_grid` of it (the cells of step 1's route that lack turning room, widened):
       the route keeps turning room wherever the drawing has it, and uses the travel corridor only where it must.
    3. Check every turn fan of both driven routes (raw and smoothed, made into the polyline the twin drives by
       :func:`driven_route`: straightened, turns without room moved; with the start heading) against
       ``body.fan_required_m``. When the failing turn is the way into the goal, the goal is moved to the nearest
       cell with room for a full rotation and the route re-planned (``result.goal_xy`` says where; the caller
       reports the extra distance to the probe).

    Parameters
    ----------
    layout : Layout
        The drawing (its ``obstacles`` are used for the exact turn checks), metres.
    start_xy, goal_xy : (x, y)
        Metres; with ``snap`` a blocked point moves to the nearest free cell of the travel grid.
    body : BodyClearance
        From :func:`body_clearance`.
    cell_m, moves, smoothing, algorithm, rasterisation, keep_expanded
        As :func:`planner.plan`.
    grid : OccupancyGrid, optional
        The travel grid (``OccupancyGrid.from_layout(layout, cell_m, clearance_m=body.grid_clearance_m)``), reused.
    start_heading_rad : float, optional
        The robot's heading at the start (a dock's), radians: the initial rotation is checked too.
    prepared : BodyGrids, optional
        :func:`body_grids` of ``layout``, ``grid`` and ``body``, when the caller plans many routes on one grid.
    driven : tuple of {"smoothed", "raw"}
        The routes the caller will drive, whose turns are checked (``coverage`` and ``alarm`` drive only the
        smoothed one).

    Returns
    -------
    PlanResult
        Of step 2 or 3 (its ``grid`` is the turning-room grid; its clearance guarantee is the travel clearance).
        Drive ``raw_xy`` and ``smoothed_xy`` with ``twin.FollowerParams(turn_room_m=body.fan_required_m)``.

    Raises
    ------
    BodyNoPathError
        When the corridor is too narrow for the body (message in safety-distance terms with the largest safety
        distance that connects), or when a turn of a route does not fit the body (names the place, the fan's
        clearance and the room it needs).
    PlanningError, ConfigError
        As :func:`planner.plan`.
    """
    if grid is None:
        grid = OccupancyGrid.from_layout(layout, cell_m, clearance_m=body.grid_clearance_m, rasterisation=rasterisation)
    elif not math.isclose(grid.clearance_m, body.grid_clearance_m, rel_tol=1e-9, abs_tol=1e-12):
        raise PlanningError(
            f"body_plan: the grid was built with clearance {grid.clearance_m:g} m, the body needs "
            f"{body.grid_clearance_m:g} m (BodyClearance.grid_clearance_m)")
    try:
        travel = plan(grid, start_xy, goal_xy, moves=moves, smoothing="none", algorithm=algorithm, snap=snap)
    except NoPathError as error:
        raise body_no_path_error(error, body) from None
    from planner.plan import nearest_free_cell

    if prepared is not None and (prepared.grid is not grid or prepared.body != body):
        raise PlanningError("body_plan: prepared was made for another grid or body (body_grids(layout, grid, body))")
    ready = prepared if prepared is not None else body_grids(layout, grid, body)
    turning = ready.turning
    room = turning_room_grid(grid, body, travel.raw_cells, turning=turning, labels=ready.labels)
    start = grid.cell_to_world(travel.start_cell)
    goal = grid.cell_to_world(travel.goal_cell)
    index = ready.index
    try:
        result = plan(room, start, goal, moves=moves, smoothing=smoothing, keep_expanded=keep_expanded,
                      algorithm=algorithm)
    except NoPathError:  # not expected (the needed runs of the travel route are free in ``room``): the travel grid
        result = plan(grid, start, goal, moves=moves, smoothing=smoothing, keep_expanded=keep_expanded,
                      algorithm=algorithm)
    bad = _tight_routes(result, body, index, start_heading_rad, driven)
    if bad and any(t.index >= count - 2 for _, t, count in bad):
        # the body cannot turn into the goal: stop where it can turn (the nearest cell with turning room)
        try:
            cell, _dist = nearest_free_cell(turning, goal)
            retry = plan(room, start, turning.cell_to_world(cell), moves=moves, smoothing=smoothing,
                         keep_expanded=keep_expanded, algorithm=algorithm)
        except PlanningError:
            retry = None
        if retry is not None:
            retry_bad = _tight_routes(retry, body, index, start_heading_rad, driven)
            if not retry_bad:
                return retry
    if bad:
        name, worst, _count = bad[0]
        raise BodyNoPathError(
            f"no path at safety distance {body.safety_m:.2f} m for the {body.length_m:g} x {body.width_m:g} m "
            f"body: the {name} route turns by {math.degrees(worst.turn_rad):.0f} deg at ({worst.x_m:.2f}, "
            f"{worst.y_m:.2f}) m where the turning body comes within {worst.clearance_m:.3f} m of an obstacle "
            f"(needs {body.fan_required_m:.3f} m; a full rotation needs {body.turning_m:.3f} m of room)",
            safety_m=body.safety_m, max_safety_m=None, where_xy=(worst.x_m, worst.y_m),
            clearance_m=grid.clearance_m)
    return result
