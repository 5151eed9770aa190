"""Routes planned for time: curvature-limited arcs whose swept footprint keeps the safety distance, rotations in
place only where no arc fits, and a time-optimal speed profile along the path (numpy/shapely, numba kernels in
:mod:`planner.timed_sweep`).

A route is a chain of :class:`Piece` s: straight lines, circular arcs and rotations in place (spins). It is made
from a polyline in three steps (:func:`timed_route`):

1. **Wide corners** (:func:`widen_corners`): each corner of the polyline (a run of vertices that wrap the same
   obstacle point ``C``) is replaced by the tangents from the neighbouring segments' midpoints to a circle about
   ``C`` of the radius that gives the least local time (a larger radius is longer but faster: on an arc of radius
   ``R`` the yaw-rate limit allows ``v = omega_max * R``), among the radii whose swept footprint keeps
   ``required_m``.
2. **Fillets** (:func:`fillet`): every vertex becomes a circular arc tangent to its two segments, as large as the
   segments allow (up to the full-speed radius ``v_max / omega_max``), shrunk until the swept footprint along the
   arc keeps ``required_m`` from every obstacle (exact distances of footprint rectangles sampled every degree and
   2 cm to the obstacles' edges, minus the largest distance a footprint point moves between samples: a lower bound
   of the swept footprint's clearance, :class:`SweptCheck`); where no arc of radius ``>= a_max / alpha_max`` fits
   the robot stops and rotates in place, if the rotation's fan fits. The straight pieces are checked exactly too
   (the footprint swept by a translation along its heading is one box). The tries of all vertices are measured in
   one batch per arc size, so a route costs a few kernel calls, not one shapely query per footprint.
3. **Speed profile** (:func:`speed_profile`): the time-optimal profile along the path for the limits
   ``v <= v_max``, ``|dv/dt| <= a_max``, ``|omega| = v |kappa| <= omega_max`` and the yaw-acceleration limit at
   the ends of an arc (the follower ramps the yaw rate within ``alpha_max`` starting half the ramp early; the
   speed there is capped so the ramp's clothoid stays within :data:`RAMP_SHIFT_M` of the arc): on samples every
   :data:`PROFILE_STEP_M` a forward pass (accelerate at ``a_max``) and a backward pass (brake at ``a_max``) under
   the speed limit, which for this one-dimensional case is exactly TOPP-RA's solution (each pass a min-plus
   recurrence on ``v^2``, solved in closed form with running minima); rest at the start, at every spin and at the
   goal.

The rest-to-rest time of the profile plus the spins' trapezoidal yaw profiles is :attr:`TimedRoute.profile_time_s`.

>>> from shapely.geometry import box
>>> spec = Limits(v_max=1.2, a_max=0.5, omega_max=1.0, alpha_max=1.5, length_m=0.7, width_m=0.6)
>>> route = fastest_route(box(1, 1, 9, 20), [(0, 0), (10, 0), (10, 10)], spec, required_m=0.19,
...                       start_heading_rad=0.0, final_facing_rad=math.pi / 2)
>>> [p.kind for p in route.pieces], route.rotations
(['line', 'arc', 'line'], 0)
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Protocol, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray

from planner.body import ObstacleIndex, footprints
from planner.timed_sweep import EdgeIndex, box_clearances, piece_poses

#: sample step of the speed profile, metres
PROFILE_STEP_M = 0.05
#: arc samples of the swept-footprint check: at most this much heading and this much arc length apart
SWEEP_STEP_RAD = math.radians(1.0)
SWEEP_STEP_M = 0.02
#: how far the follower's yaw-rate ramp into and out of an arc may stray from the arc, metres
RAMP_SHIFT_M = 0.01
#: radii tried for a widened corner, metres (with the corner's own radius)
CORNER_RADII_M = (1.2, 1.0, 0.85, 0.7, 0.6)
#: a fillet shrinks by this factor per try
SHRINK = 0.75
#: a rotation in place ends within this much of its heading (the follower's tolerance), radians
SPIN_TOLERANCE_RAD = 0.02
#: a leg that ends at a rotation in place ends within 1 cm of its stop below this speed (the follower's), m/s
LEG_END_SPEED_MPS = 0.05
#: the route's last leg ends within the goal tolerance below this speed, at rest (the timed follower's arrival:
#: a response ends with the robot standing at the approach point, as the lower bound's rest-to-rest trapezoid), m/s
ARRIVE_SPEED_MPS = 0.01
#: time the twin's follower spends per event of a timed route (each leg and each rotation in place) beyond the
#: profile with the follower's leg ends (:func:`estimate_s`), seconds: the commands' ramps and the control tick.
#: Measured with ``benchmarks/bench_response.py`` on the 42 probes at 10 and 5 cm: 0.03 s per event (the twin
#: beyond the profile); with it the estimate is within 0.6 % of the twin on every probe (median 0.04 %)
FOLLOWER_EVENT_LAG_S = 0.03
#: a straight piece's swept box is measured as boxes of at most this length (m) laid end to end: their union is the
#: box, and each looks only at the edges near it (the cost grows with the length, not with its square)
LINE_BOX_M = 2.0
#: without a clearance that is enough (:attr:`SweptCheck.enough_m`) the checks are exact up to this, metres
EXACT_REACH_M = 5.0


class RobotLimits(Protocol):
    """What the planner needs of the robot (``twin.types.RobotSpec`` and :class:`Limits` have these attributes)."""

    @property
    def v_max(self) -> float: ...
    @property
    def a_max(self) -> float: ...
    @property
    def omega_max(self) -> float: ...
    @property
    def alpha_max(self) -> float: ...
    @property
    def length_m(self) -> float: ...
    @property
    def width_m(self) -> float: ...


@dataclass(frozen=True, slots=True)
class Limits:
    """Plain robot limits (m/s, m/s^2, rad/s, rad/s^2) and footprint (m)."""

    v_max: float
    a_max: float
    omega_max: float
    alpha_max: float
    length_m: float
    width_m: float


@dataclass(frozen=True, slots=True)
class Piece:
    """One piece of a timed route.

    Attributes
    ----------
    kind : {"line", "arc", "spin"}
    x0, y0, heading0 : float
        Start pose, metres and radians.
    length_m : float
        Path length (0 for a spin), metres.
    curvature : float
        Signed curvature, 1/m (0 for a line and a spin; > 0 turns left).
    turn_rad : float
        Heading change: ``length * curvature`` for an arc, the rotation for a spin, 0 for a line.
    """

    kind: str
    x0: float
    y0: float
    heading0: float
    length_m: float
    curvature: float
    turn_rad: float

    def pose_at(self, s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Poses ``(x, y, heading)`` at arc lengths ``s`` (m) from the piece's start."""
        s = np.asarray(s, dtype=np.float64)
        if self.kind == "spin":
            n = s.shape
            return np.full(n, self.x0), np.full(n, self.y0), np.full(n, self.heading0)
        if abs(self.curvature) < 1e-12:
            return (self.x0 + s * math.cos(self.heading0), self.y0 + s * math.sin(self.heading0),
                    np.full(s.shape, self.heading0))
        k = self.curvature
        heading = self.heading0 + k * s
        x = self.x0 + (np.sin(heading) - math.sin(self.heading0)) / k
        y = self.y0 - (np.cos(heading) - math.cos(self.heading0)) / k
        return x, y, heading

    @property
    def end(self) -> tuple[float, float, float]:
        if self.kind == "spin":
            return self.x0, self.y0, self.heading0 + self.turn_rad
        if abs(self.curvature) < 1e-12:
            return (self.x0 + self.length_m * math.cos(self.heading0), self.y0 + self.length_m * math.sin(self.heading0),
                    self.heading0)
        k = self.curvature
        heading = self.heading0 + k * self.length_m
        return (self.x0 + (math.sin(heading) - math.sin(self.heading0)) / k,
                self.y0 - (math.cos(heading) - math.cos(self.heading0)) / k, heading)


def wrap(angle: float) -> float:
    """Wrap to ``[-pi, pi)`` radians."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def spin_time(angle_rad: float, omega_max: float, alpha_max: float) -> float:
    """Time (s) of a rotation in place by ``|angle_rad|`` from and to rest (trapezoidal yaw rate)."""
    angle = abs(angle_rad)
    if angle < 1e-12:
        return 0.0
    if angle <= omega_max**2 / alpha_max:
        return 2 * math.sqrt(angle / alpha_max)
    return angle / omega_max + omega_max / alpha_max


# ------------------------------------------------------------------------------------------ swept footprint checks
#: per obstacle geometry (kept alive with it, so that its id stays its own): its ObstacleIndex and EdgeIndex
_INDEXES: dict[int, tuple[Any, ObstacleIndex | None, EdgeIndex | None]] = {}


def _indexes(obstacles: Any) -> tuple[Any, ObstacleIndex | None, EdgeIndex | None]:
    known = _INDEXES.get(id(obstacles))
    if known is not None and known[0] is obstacles:
        return known
    if len(_INDEXES) >= 4:
        _INDEXES.pop(next(iter(_INDEXES)))
    entry: tuple[Any, ObstacleIndex | None, EdgeIndex | None] = (obstacles, None, None)
    _INDEXES[id(obstacles)] = entry
    return entry


def obstacle_index_for(obstacles: Any) -> ObstacleIndex:
    """An :class:`planner.body.ObstacleIndex` of ``obstacles``, built once per geometry (the last few are kept:
    every probe of a coverage run shares the layout's)."""
    geometry, tree, edges = _indexes(obstacles)
    if tree is None:
        tree = ObstacleIndex(obstacles)
        _INDEXES[id(obstacles)] = (geometry, tree, edges)
    return tree


def edge_index_for(index: ObstacleIndex) -> EdgeIndex:
    """The :class:`planner.timed_sweep.EdgeIndex` of an obstacle index's geometry, built once per geometry."""
    geometry, tree, edges = _indexes(index.geometry)
    if edges is None:
        edges = EdgeIndex(index.geometry)
        _INDEXES[id(index.geometry)] = (geometry, tree, edges)
    return edges


class SweptCheck:
    """Footprint clearances of pieces against the obstacles (an :class:`planner.body.ObstacleIndex`), as lower
    bounds that are exact wherever they are below :attr:`enough_m` (plus the piece's sampling slack).

    Every footprint is a box measured exactly against the obstacles' edges nearby, many pieces in one numba call
    (:meth:`pieces`, :meth:`planner.timed_sweep.EdgeIndex.swept`): a straight piece is the box swept along its
    heading (as boxes of at most :data:`LINE_BOX_M` end to end), an arc or a rotation its footprints sampled every
    :data:`SWEEP_STEP_RAD` and :data:`SWEEP_STEP_M`, minus half the largest distance a footprint point moves between
    two samples; a piece that starts inside an obstacle has 0. The result never exceeds the true clearance of the
    swept footprint (``tests/planner/test_timed_sweep.py`` compares it with shapely's on random pieces).
    """

    def __init__(self, obstacles: Any, limits: RobotLimits, *, index: ObstacleIndex | None = None) -> None:
        self.index = index if index is not None else obstacle_index_for(obstacles)
        self.edges = edge_index_for(self.index)
        self.length_m, self.width_m = float(limits.length_m), float(limits.width_m)
        self.half_diagonal = math.hypot(self.length_m, self.width_m) / 2
        self._shape = np.array([self.length_m / 2, self.width_m / 2, self.half_diagonal, SWEEP_STEP_RAD, SWEEP_STEP_M,
                                LINE_BOX_M])
        self._seen: dict[Piece, tuple[float, float]] = {}
        #: a clearance that is enough for every caller: above it :meth:`piece` may return a lower bound (at least
        #: this much); without one (``inf``) the values are exact up to :data:`EXACT_REACH_M`
        self.enough_m = math.inf

    def _reach(self) -> float:
        return float(self.enough_m) if math.isfinite(self.enough_m) else EXACT_REACH_M

    def poses(self, xy: NDArray[np.float64], yaw: NDArray[np.float64], *, at_least_m: float = math.inf) -> float:
        """Least clearance (m) of the footprints at these poses (exact; with a finite ``at_least_m`` a lower bound
        of at least ``at_least_m`` where the exact value is larger)."""
        pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if len(pts) == 0:
            return math.inf
        if not math.isfinite(at_least_m):
            dist, _ = self.index.nearest(footprints(pts, yaw, self.length_m, self.width_m))
            return float(dist.min())
        boxes = np.column_stack([pts, np.asarray(yaw, dtype=np.float64).reshape(-1), np.full(len(pts),
                                                                                              self.length_m / 2)])
        group = np.arange(len(pts), dtype=np.int64)  # single poses: each its own group (inside test per pose)
        clear = box_clearances(self.edges, boxes, group, self.width_m / 2, np.full(len(pts), float(at_least_m)))
        return float(clear.min())

    def piece(self, piece: Piece) -> float:
        """Lower bound of the clearance (m) of the footprint swept by ``piece`` (remembered per piece)."""
        return self.pieces([piece])[0]

    def pieces(self, pieces: Sequence[Piece]) -> list[float]:
        """:meth:`piece` of each, the ones not yet known measured in one batch."""
        reach = self._reach()
        seen = self._seen
        out: list[float] = []
        todo: dict[Piece, int] = {}
        for p in pieces:
            known = seen.get(p)
            # known, unless it was measured with a smaller reach and kept it (then it may be more now)
            if known is not None and not (known[1] < reach and known[0] >= known[1] - 1e-9):
                out.append(known[0])
            else:
                todo.setdefault(p, len(todo))
                out.append(math.nan)
        if todo:
            values = self._measure(list(todo), reach)
            for p, value in zip(todo, values):
                seen[p] = value
            out = [seen[p][0] if math.isnan(v) else v for p, v in zip(pieces, out)]
        return out

    def _measure(self, pieces: Sequence[Piece], reach: float) -> list[tuple[float, float]]:
        """The pieces' clearances (:meth:`planner.timed_sweep.EdgeIndex.swept`): a line is its swept box as boxes
        of at most :data:`LINE_BOX_M` end to end; an arc or a rotation its footprints every
        :data:`SWEEP_STEP_RAD` and :data:`SWEEP_STEP_M`, less half the largest distance a footprint point moves
        between two of them."""
        table = np.array([(p.x0, p.y0, p.heading0, p.length_m, p.curvature, p.turn_rad) for p in pieces],
                         dtype=np.float64).reshape(-1, 6)
        kinds = np.array([_KIND_CODE[p.kind] for p in pieces], dtype=np.int64)
        values = self.edges.swept(table, kinds, self._shape, reach)
        return [(float(v), reach) for v in values]


_KIND_CODE = {"line": 0, "arc": 1, "spin": 2}


# ------------------------------------------------------------------------------------------------- geometry
ArrayLike2 = Any


def _clean(points: ArrayLike2) -> NDArray[np.float64]:
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > 1e-6])
    kept: NDArray[np.float64] = pts[keep]
    return kept


def _turns(points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    d = np.diff(points, axis=0)
    lengths = np.hypot(d[:, 0], d[:, 1])
    headings = np.arctan2(d[:, 1], d[:, 0])
    turns = np.zeros(len(points))
    turns[1:-1] = (np.diff(headings) + np.pi) % (2 * np.pi) - np.pi
    return lengths, headings, turns


def _circle_tangents(a: NDArray[np.float64], centre: NDArray[np.float64], radius: float, side: float,
                     entering: bool) -> NDArray[np.float64] | None:
    """The tangent point on the circle from external point ``a`` for travel around it with the centre on
    ``side`` (+1 left, -1 right), entering (``a`` before the circle) or leaving (``a`` after it)."""
    d = float(np.hypot(*(a - centre)))
    if d <= radius + 1e-9:
        return None
    theta = math.atan2(a[1] - centre[1], a[0] - centre[0])
    phi = math.acos(radius / d)
    sign = side if entering else -side
    angle = theta + sign * phi
    return centre + radius * np.array([math.cos(angle), math.sin(angle)])


def _corner_polyline(a: NDArray[np.float64], b: NDArray[np.float64], centre: NDArray[np.float64], radius: float,
                     side: float, step_rad: float = math.radians(5.0)) -> NDArray[np.float64] | None:
    """``a`` -> tangent -> arc about ``centre`` (vertices every ``step_rad`` on the circle) -> tangent -> ``b``."""
    ta = _circle_tangents(a, centre, radius, side, True)
    tb = _circle_tangents(b, centre, radius, side, False)
    if ta is None or tb is None:
        return None
    start = math.atan2(ta[1] - centre[1], ta[0] - centre[0])
    end = math.atan2(tb[1] - centre[1], tb[0] - centre[0])
    sweep = (end - start) % (2 * math.pi) if side > 0 else -((start - end) % (2 * math.pi))
    if abs(sweep) > 1.5 * math.pi:
        return None
    count = max(1, int(math.ceil(abs(sweep) / step_rad)))
    angles = start + np.linspace(0.0, sweep, count + 1)
    arc = centre + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return np.vstack([a[None, :], arc, b[None, :]])


def _corner_time(poly: NDArray[np.float64], radius: float, limits: RobotLimits) -> float:
    """Rough local time (s) of a corner polyline at the arc speed ``omega_max * radius`` (for choosing radii)."""
    lengths, _, turns = _turns(poly)
    v_arc = min(limits.v_max, limits.omega_max * radius)
    arc_len = radius * float(np.abs(turns).sum())
    straight = float(lengths.sum()) - arc_len
    brake = (limits.v_max - v_arc) ** 2 / (limits.a_max * limits.v_max)
    return straight / limits.v_max + arc_len / v_arc + brake


def _segment_lines(poly: NDArray[np.float64]) -> list[Piece]:
    lengths, headings, _ = _turns(poly)
    return [Piece("line", float(poly[i, 0]), float(poly[i, 1]), float(headings[i]), float(lengths[i]), 0.0, 0.0)
            for i in range(len(lengths)) if lengths[i] > 1e-9]


def _polyline_clearance(check: SweptCheck, poly: NDArray[np.float64]) -> float:
    """Clearance (m) of the footprint driven straight along each segment of a polyline (heading along the
    segment; the turns at the vertices are not included)."""
    return min(check.pieces(_segment_lines(poly)), default=math.inf)


def _corner_groups(points: NDArray[np.float64], obstacles: Any) -> list[tuple[int, int, NDArray[np.float64]]]:
    """Runs ``(first, last, C)`` of interior vertices whose nearest obstacle point ``C`` is the same and whose
    turns have one sign."""
    if len(points) < 3 or obstacles is None or obstacles.is_empty:
        return []
    _, _, turns = _turns(points)
    lines = shapely.shortest_line(shapely.points(points[1:-1]), obstacles)
    nearest = shapely.get_coordinates(lines).reshape(-1, 2, 2)[:, 1, :]
    groups: list[tuple[int, int, NDArray[np.float64]]] = []
    for k, c in enumerate(nearest):
        i = k + 1
        if abs(turns[i]) < 1e-6:
            continue
        if groups and groups[-1][1] == i - 1 and np.hypot(*(groups[-1][2] - c)) < 1e-6 and \
                turns[i] * turns[groups[-1][0]] > 0:
            groups[-1] = (groups[-1][0], i, groups[-1][2])
        else:
            groups.append((i, i, c))
    return groups


def widen_corners(points: ArrayLike2, obstacles: Any, check: SweptCheck, limits: RobotLimits, required_m: float,
                  radii: Sequence[float] = CORNER_RADII_M) -> NDArray[np.float64]:
    """The polyline with each corner replaced by the tangent-arc-tangent about its obstacle point of least local
    time among the radii whose footprint keeps ``required_m`` (the corner stays as it is when none is faster)."""
    pts = _clean(points)
    out = [pts[0]]
    cursor = 0  # index of the last vertex already emitted (as out[-1] or before the midpoint in out)
    for first, last, centre in _corner_groups(pts, obstacles):
        if first <= cursor:
            continue
        a = 0.5 * (pts[first - 1] + pts[first])
        b = 0.5 * (pts[last] + pts[last + 1])
        _, _, turns = _turns(pts)
        side = 1.0 if turns[first] > 0 else -1.0
        own = np.vstack([a[None, :], pts[first:last + 1], b[None, :]])
        own_radius = float(np.hypot(*(pts[first] - centre)))
        best, best_time = own, _corner_time(own, own_radius, limits)
        for radius in radii:
            if radius <= own_radius + 1e-3:
                continue
            poly = _corner_polyline(a, b, centre, radius, side)
            if poly is None:
                continue
            time_s = _corner_time(poly, radius, limits)
            if time_s < best_time and _polyline_clearance(check, poly) >= required_m:
                best, best_time = poly, time_s
                break  # the radii are tried from the largest: the first that fits and is faster
        if best is own:
            continue
        out.extend(pts[cursor + 1:first])
        out.extend(best)
        cursor = last
    out.extend(pts[cursor + 1:])
    return _clean(np.asarray(out))


@dataclass(frozen=True, slots=True)
class _Vertex:
    radius: float  # 0: spin here
    tangent: float  # tangent length of the arc, metres


def _fillet_sizes(lengths: NDArray[np.float64], turns: NDArray[np.float64], r_cap: float) -> NDArray[np.float64]:
    """Largest tangent length per vertex: each segment is shared between its two ends in proportion to need."""
    need = r_cap * np.tan(np.abs(turns) / 2)
    need[0] = need[-1] = 0.0
    avail = np.full(len(turns), np.inf)
    for k, length in enumerate(lengths):
        a, b = need[k], need[k + 1]
        share = 1.0 if a + b <= length else length / (a + b)
        avail[k] = min(avail[k], a * share)
        avail[k + 1] = min(avail[k + 1], b * share)
    sizes: NDArray[np.float64] = np.minimum(avail, need)
    return sizes


def _arc_at(vertex: NDArray[np.float64], h_in: float, turn: float, radius: float) -> Piece:
    tangent = radius * math.tan(abs(turn) / 2)
    x0 = vertex[0] - tangent * math.cos(h_in)
    y0 = vertex[1] - tangent * math.sin(h_in)
    curvature = math.copysign(1.0 / radius, turn)
    return Piece("arc", float(x0), float(y0), float(h_in), radius * abs(turn), curvature, float(turn))


def _fit_corners(pts: NDArray[np.float64], headings: NDArray[np.float64], turns: NDArray[np.float64],
                 avail: NDArray[np.float64], check: SweptCheck, limits: RobotLimits,
                 required_m: float) -> list[Piece | None] | None:
    """The corner piece of every vertex: the largest arc (from its tangent length ``avail``, shrunk by
    :data:`SHRINK`) that keeps ``required_m``, else a rotation in place; all vertices' tries of one size in one
    batch. ``None`` where neither fits."""
    r_min = max(limits.a_max / limits.alpha_max, 0.05)
    corners: list[Piece | None] = [None] * len(pts)
    radius = {i: float(avail[i]) / math.tan(abs(float(turns[i])) / 2)
              for i in range(1, len(pts) - 1) if abs(float(turns[i])) >= 1e-6}
    pending = [i for i, r in radius.items() if r >= r_min]
    spins = [i for i, r in radius.items() if r < r_min]
    while pending:
        arcs = [_arc_at(pts[i], float(headings[i - 1]), float(turns[i]), radius[i]) for i in pending]
        tries: list[int] = []
        for i, arc, clear in zip(pending, arcs, check.pieces(arcs)):
            if clear >= required_m:
                corners[i] = arc
                continue
            radius[i] *= SHRINK
            (tries if radius[i] >= r_min else spins).append(i)
        pending = tries
    rotations = [Piece("spin", float(pts[i, 0]), float(pts[i, 1]), float(headings[i - 1]), 0.0, 0.0,
                       float(turns[i])) for i in spins]
    if any(clear < required_m for clear in check.pieces(rotations)):
        return None
    for i, spin in zip(spins, rotations):
        corners[i] = spin
    return corners


def fillet(points: ArrayLike2, check: SweptCheck, limits: RobotLimits, required_m: float) -> list[Piece] | None:
    """Lines, arcs and spins along the polyline (see the module docstring); ``None`` when a vertex has neither an
    arc nor a rotation in place that keeps ``required_m``, or a straight piece does not."""
    pts = _clean(points)
    if len(pts) < 2:
        return []
    lengths, headings, turns = _turns(pts)
    avail = _fillet_sizes(lengths, turns, limits.v_max / limits.omega_max)
    corners = _fit_corners(pts, headings, turns, avail, check, limits, required_m)
    if corners is None:
        return None
    pieces: list[Piece] = []
    lines: list[Piece] = []
    cursor = (float(pts[0, 0]), float(pts[0, 1]))
    for i in range(1, len(pts)):
        corner = corners[i] if i < len(pts) - 1 else None
        target = (corner.x0, corner.y0) if corner is not None else (float(pts[i, 0]), float(pts[i, 1]))
        length = math.dist(cursor, target)
        if length > 1e-9:
            line = Piece("line", cursor[0], cursor[1], float(headings[i - 1]), length, 0.0, 0.0)
            lines.append(line)
            pieces.append(line)
        if corner is not None:
            pieces.append(corner)
            cursor = corner.end[:2]
        else:
            cursor = target
    if any(clear < required_m for clear in check.pieces(lines)):
        return None
    return pieces


# ------------------------------------------------------------------------------------------------ speed profile
@dataclass(frozen=True, slots=True)
class Profile:
    """Samples along the driven path (every :data:`PROFILE_STEP_M` at most, both ends of each piece).

    Attributes
    ----------
    samples : ndarray, shape (n, 6)
        Columns s (m), x, y (m), heading (rad), curvature (1/m), piece index.
    speed : ndarray, shape (n,)
        The time-optimal speed at each sample, m/s.
    time : ndarray, shape (n,)
        Time at each sample from the start, spins included, seconds.
    stops : ndarray of int
        Sample indices where the robot is at rest (start, each spin, goal).
    spin_index : ndarray of int
        For each spin, the sample it follows (-1: before the first sample).
    spin_turn : ndarray
        For each spin, its angle, radians.
    total_time_s : float
        Rest-to-rest time, every spin included, seconds.
    """

    samples: NDArray[np.float64]
    speed: NDArray[np.float64]
    time: NDArray[np.float64]
    stops: NDArray[np.int64]
    spin_index: NDArray[np.int64]
    spin_turn: NDArray[np.float64]
    total_time_s: float



def _arc_speed_limit(curvature: float, limits: RobotLimits) -> float:
    """The speed limit on an arc of ``curvature``: ``omega_max`` times its radius, and its entry from a line
    (:func:`_jump_speed_limit` of its curvature)."""
    if abs(curvature) < 1e-12:
        return float(limits.v_max)
    return float(min(limits.omega_max / abs(curvature), _jump_speed_limit(abs(curvature), limits)))


def _sample_pieces(pieces: Sequence[Piece], limits: RobotLimits) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                                         list[tuple[int, float]]]:
    """Samples ``(n, 6)``, their speed limits, and the spins as ``(sample index they follow, angle)`` (index -1:
    before the first sample)."""
    spins: list[tuple[int, float]] = []
    drive: list[Piece] = []
    index: list[int] = []
    done = -1  # the last sample so far
    for k, piece in enumerate(pieces):
        if piece.kind == "spin":
            spins.append((done, piece.turn_rad))
            continue
        count = max(2, int(math.ceil(piece.length_m / PROFILE_STEP_M)) + 1)
        done += count if not drive else count - 1  # the first sample of a piece repeats the previous one's last
        drive.append(piece)
        index.append(k)
    if not drive:
        return np.zeros((0, 6)), np.zeros(0), spins
    table = np.array([(p.x0, p.y0, p.heading0, p.length_m, p.curvature, p.turn_rad) for p in drive],
                     dtype=np.float64)
    counts = np.maximum(2, np.ceil(table[:, 3] / PROFILE_STEP_M).astype(np.int64) + 1)
    poses = piece_poses(table, np.array([_KIND_CODE[p.kind] for p in drive], dtype=np.int64), counts)
    owner = np.repeat(np.arange(len(drive)), counts)
    keep = np.ones(len(owner), dtype=bool)
    keep[(np.cumsum(counts) - counts)[1:]] = False
    start_s = np.concatenate([[0.0], np.cumsum(table[:, 3])[:-1]])
    samples = np.column_stack([start_s[owner] + poses[:, 0], poses[:, 1:], table[owner, 4],
                               np.asarray(index, dtype=np.float64)[owner]])[keep]
    cap = np.array([_arc_speed_limit(float(p.curvature), limits) for p in drive])[owner][keep]
    # a sample at a piece boundary takes the lower limit of both pieces
    cap[:-1] = np.minimum(cap[:-1], np.where(np.diff(samples[:, 5]) != 0, cap[1:], cap[:-1]))
    _cap_joined_changes(drive, index, counts, cap, limits)
    return samples, cap, spins


def _jump_speed_limit(change: float, limits: RobotLimits) -> float:
    """The speed at which the follower's yaw-rate ramp (within ``alpha_max``, centred on the change) strays at most
    :data:`RAMP_SHIFT_M` from a path whose curvature changes by ``change`` (1/m) at once: the ramp's clothoid shift
    ``v^4 change^3 / (24 alpha^2)`` (:func:`_arc_speed_limit` is the case of an arc entered from a line)."""
    if change < 1e-12:
        return float(limits.v_max)
    return float(min(limits.v_max, (RAMP_SHIFT_M * 24 * limits.alpha_max**2 / change**3) ** 0.25))


def _cap_joined_changes(drive: Sequence[Piece], index: Sequence[int], counts: NDArray[np.int64],
                        cap: NDArray[np.float64], limits: RobotLimits) -> None:
    """Lower ``cap`` (in place) where changes of the curvature of the same sign follow closer than the follower's
    ramps: an S-turn (an arc into the opposite arc, or with a short line between) is, to the follower, one change of
    both arcs' curvatures together, twice an arc's entry, and its ramp strays eight times as far at the arcs' own
    speed (``benchmarks/bench_tracking.py``: the body 10-15 cm off the plan, a wall touched). Each group of such
    changes is capped, from its first change to its last, at the speed :func:`_jump_speed_limit` gives their sum
    (one change alone at the speed its own size gives: an arc straight into the opposite arc changes by both).
    Changes of opposite signs (a short arc between two lines, turning one way) are not joined."""
    if len(drive) < 2:
        return
    kappa = np.array([p.curvature for p in drive], dtype=np.float64)
    change = np.diff(kappa)  # at the boundary after drive piece b
    ends = np.cumsum(counts - 1)  # the sample at the end of drive piece b (the boundary)
    alpha = float(limits.alpha_max)
    ramp = cap[ends[:-1]] ** 2 * np.abs(change) / alpha  # the ramp's length at the speed allowed there alone
    b = 0
    while b < len(change):
        last, total = b, abs(float(change[b]))
        while (last + 1 < len(change) and index[last + 2] == index[last + 1] + 1 and index[last + 1] == index[last] + 1
               and change[last + 1] * change[b] > 0
               and drive[last + 1].length_m < 0.5 * (ramp[last] + ramp[last + 1])):
            last += 1
            total += abs(float(change[last]))
        lo, hi = int(ends[b]), int(ends[last])  # one change alone: an arc straight into the opposite arc counts both
        cap[lo:hi + 1] = np.minimum(cap[lo:hi + 1], _jump_speed_limit(total, limits))
        b = last + 1


def _passes(cap_sq: NDArray[np.float64], gain: NDArray[np.float64]) -> NDArray[np.float64]:
    """The forward and the backward pass on squared speeds: ``w[i+1] = min(cap[i+1], w[i] + gain[i])`` and
    ``w[i] = min(w[i], w[i+1] + gain[i])``. Each is a min-plus recurrence, solved in closed form: with ``G`` the
    running sum of the gains, ``w = G + running minimum of (cap - G)`` (and the same from the other end)."""
    total = np.concatenate([[0.0], np.cumsum(gain)])
    forward = total + np.minimum.accumulate(cap_sq - total)
    back = total[-1] - total  # the gains summed from each sample to the end
    out: NDArray[np.float64] = back + np.minimum.accumulate((forward - back)[::-1])[::-1]
    return np.maximum(out, 0.0)


def speed_profile(pieces: Sequence[Piece], limits: RobotLimits) -> Profile:
    """The time-optimal rest-to-rest speed profile of ``pieces`` (forward and backward pass, see the module)."""
    samples, cap, spins = _sample_pieces(pieces, limits)
    spin_index = np.asarray([i for i, _ in spins], dtype=np.int64)
    spin_turn = np.asarray([a for _, a in spins], dtype=np.float64)
    if len(samples) == 0:
        total = sum(spin_time(a, limits.omega_max, limits.alpha_max) for a in spin_turn)
        return Profile(np.zeros((0, 6)), np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64), spin_index, spin_turn,
                       float(total))
    stops = sorted({0, len(samples) - 1, *(int(i) for i in spin_index if 0 <= i < len(samples))})
    limit = cap.copy()
    limit[stops] = 0.0
    ds = np.diff(samples[:, 0])
    v = np.sqrt(_passes(limit**2, 2 * limits.a_max * ds))
    v[stops] = 0.0  # exactly (the closed form leaves round-off of the order of 1e-16 m^2/s^2)
    mean = 0.5 * (v[:-1] + v[1:])
    dt = np.where(mean > 1e-12, ds / np.maximum(mean, 1e-12), 0.0)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    after_last = 0.0  # spins after the last sample (the final rotation to face the probe)
    for index, turn in spins:
        duration = spin_time(turn, limits.omega_max, limits.alpha_max)
        t[index + 1:] += duration
        after_last += duration if index >= len(t) - 1 else 0.0
    total = float(t[-1]) + after_last
    return Profile(samples, v, t, np.asarray(stops, dtype=np.int64), spin_index, spin_turn, total)


# ------------------------------------------------------------------------------------------------ the route
@dataclass(frozen=True, slots=True)
class TimedRoute:
    """A route planned for time (see the module docstring).

    Attributes
    ----------
    pieces : tuple of Piece
        Lines, arcs and spins in driving order; an initial spin from the start heading and a final spin to face the
        probe are pieces too.
    polyline : ndarray, shape (k, 2)
        The polyline the arcs were fitted to (after the corners were widened), metres.
    profile : Profile
        The speed profile.
    profile_time_s : float
        Rest-to-rest time of the profile and the spins, seconds.
    min_clearance_m : float
        Least planned body clearance over all pieces (a lower bound of the swept footprint's), metres.
    design : str
        Which polyline it was made from (``"visibility"``, ``"given"``).
    """

    pieces: tuple[Piece, ...]
    polyline: NDArray[np.float64]
    profile: Profile
    profile_time_s: float
    min_clearance_m: float
    design: str = "given"
    estimate_s: float = field(default=math.nan)

    @property
    def rotations(self) -> int:
        """How many rotations in place (initial and final included)."""
        return sum(1 for p in self.pieces if p.kind == "spin")

    @property
    def length_m(self) -> float:
        return float(sum(p.length_m for p in self.pieces))

    @property
    def path_xy(self) -> NDArray[np.float64]:
        """The driven path sampled every :data:`PROFILE_STEP_M`, ``(n, 2)`` metres."""
        return self.profile.samples[:, 1:3]


def _with_start(points: NDArray[np.float64], heading: float, check: SweptCheck, limits: RobotLimits,
                required_m: float) -> NDArray[np.float64]:
    """The polyline with a short straight piece along the start heading, so the first turn is an arc (when it
    fits; otherwise the polyline, and the robot first rotates in place)."""
    lengths, headings, _ = _turns(points)
    turn = abs(wrap(float(headings[0]) - heading))
    if turn < 1e-3 or turn > math.radians(150):
        return points
    ahead = min(limits.v_max / limits.omega_max * math.tan(turn / 2), 0.45 * float(lengths[0]))
    first = points[0] + ahead * np.array([math.cos(heading), math.sin(heading)])
    candidate = np.vstack([points[:1], first[None, :], points[1:]])
    if _polyline_clearance(check, candidate[:3]) < required_m:
        return points
    return candidate


def _chord(a: NDArray[np.float64], b: NDArray[np.float64]) -> Piece:
    """The straight piece from ``a`` to ``b``."""
    heading = math.atan2(float(b[1] - a[1]), float(b[0] - a[0]))
    return Piece("line", float(a[0]), float(a[1]), heading, float(np.hypot(*(b - a))), 0.0, 0.0)


def simplify(points: ArrayLike2, check: SweptCheck, required_m: float) -> NDArray[np.float64]:
    """The polyline with every vertex dropped whose neighbours' chord keeps ``required_m`` of body clearance
    (the footprint swept along the chord, exact): the grid's zigzags (two opposite turns a few decimetres apart)
    become one straight, which arcs take faster than two small opposite ones. From each kept vertex the chord goes
    to the farthest vertex before the first chord that does not keep it (the chords tried in batches of 2, 4, 8,
    ...)."""
    pts = _clean(points)
    keep = [0]
    while keep[-1] < len(pts) - 1:
        a, first = pts[keep[-1]], keep[-1] + 2
        passed, size = 0, 2  # chords to pts[first:first + passed] keep the clearance; tried in doubling batches
        while first + passed < len(pts):
            ends = pts[first + passed:first + passed + size]
            clear = check.pieces([_chord(a, b) for b in ends])
            failing = [k for k, c in enumerate(clear) if c < required_m]
            passed += failing[0] if failing else len(clear)
            if failing:
                break
            size *= 2
        keep.append(keep[-1] + 1 + passed)
    out: NDArray[np.float64] = pts[keep]
    return out


def _with_end(points: NDArray[np.float64], facing: float, check: SweptCheck, limits: RobotLimits,
              required_m: float) -> NDArray[np.float64]:
    """The polyline with a short straight piece into the goal along ``facing``, so the turn to face the probe is an
    arc before the goal (when it fits; otherwise the polyline, and the robot rotates on the goal)."""
    reverse = _with_start(points[::-1].copy(), wrap(facing + math.pi), check, limits, required_m)
    out: NDArray[np.float64] = reverse[::-1].copy()
    return out


def _variants(pts: NDArray[np.float64], start_heading: float | None, final_facing: float | None,
              check: SweptCheck, limits: RobotLimits, required_m: float) -> list[tuple[NDArray[np.float64], bool, bool]]:
    """The polylines to try: with the start turn and/or the final turn as arcs (a short straight along the start
    heading / into the goal along the facing), and as given; ``(polyline, start inserted, end inserted)``."""
    starts: list[tuple[NDArray[np.float64], bool]] = [(pts, False)]
    if start_heading is not None:
        ahead = _with_start(pts, float(start_heading), check, limits, required_m)
        if len(ahead) > len(pts):
            starts.insert(0, (ahead, True))
    out: list[tuple[NDArray[np.float64], bool, bool]] = []
    for poly, inserted in starts:
        if final_facing is not None:
            into = _with_end(poly, float(final_facing), check, limits, required_m)
            if len(into) > len(poly):
                out.append((into, inserted, True))
        out.append((poly, inserted, False))
    return out


def _assemble(pieces: list[Piece], start_heading: float | None, final_facing: float | None,
              check: SweptCheck, required_m: float, final_required_m: float) -> list[Piece] | None:
    moving = [p for p in pieces if p.kind != "spin"]
    if not moving:
        return pieces
    if start_heading is not None:
        turn = wrap(moving[0].heading0 - start_heading) if pieces[0].kind != "spin" else 0.0
        if abs(turn) > 1e-3:
            spin = Piece("spin", pieces[0].x0, pieces[0].y0, float(start_heading), 0.0, 0.0, turn)
            if check.piece(spin) < required_m:
                return None
            pieces = [spin, *pieces]
    if final_facing is not None:
        x, y, heading = pieces[-1].end
        turn = wrap(final_facing - heading)
        if abs(turn) > 1e-3:
            spin = Piece("spin", x, y, heading, 0.0, 0.0, turn)
            if check.piece(spin) < final_required_m:
                return None
            pieces = [*pieces, spin]
    return pieces


def route_from_polyline(points: ArrayLike2, obstacles: Any, limits: RobotLimits, *, required_m: float,
                        start_heading_rad: float | None = None, final_facing_rad: float | None = None,
                        widen: bool = False, check: SweptCheck | None = None, design: str = "given",
                        final_required_m: float | None = None) -> TimedRoute | None:
    """The timed route along one polyline (steps 1-3 of the module), or ``None`` where it cannot keep
    ``required_m`` (a vertex where neither an arc nor a rotation fits).

    ``final_required_m`` is the clearance the final rotation in place to ``final_facing_rad`` must keep (default
    ``required_m``; a rotation in place has no tracking error, the pipeline asks the safety distance of it).
    ``widen`` replaces corners by wider arcs first (:func:`widen_corners`; measured slower on the reference
    warehouse, off by default)."""
    checker = check if check is not None else SweptCheck(obstacles, limits)
    checker.enough_m = min(checker.enough_m, required_m)
    pts = _clean(points)
    if len(pts) < 2:
        return None
    if widen:
        pts = widen_corners(pts, obstacles, checker, limits, required_m)
    final_required = required_m if final_required_m is None else final_required_m
    best: tuple[list[Piece], Profile, NDArray[np.float64]] | None = None
    for poly, start_inserted, end_inserted in _variants(pts, start_heading_rad, final_facing_rad, checker, limits,
                                                       required_m):
        pieces = fillet(poly, checker, limits, required_m)
        if pieces is None or (start_inserted and len(pieces) > 1 and pieces[1].kind == "spin") or (
                end_inserted and len(pieces) > 1 and pieces[-2].kind == "spin"):
            continue  # no arc fits at the inserted vertex: rotating in place there is not faster
        assembled = _assemble(pieces, start_heading_rad, final_facing_rad, checker, required_m, final_required)
        if assembled is None:
            continue
        # the variants come in order of preference (both turns as arcs first): the first that fits is taken (an
        # arc at an inserted vertex replaces a stop and a rotation, it is never slower)
        best = (assembled, speed_profile(assembled, limits), poly)
        break
    if best is None:
        return None
    assembled, profile, pts = best
    total = profile.total_time_s
    clearance = min((checker.piece(p) for p in assembled), default=math.inf)
    return TimedRoute(tuple(assembled), pts, profile, total, clearance, design)


def fastest_route(obstacles: Any, polyline_xy: ArrayLike2, limits: RobotLimits, *, required_m: float,
                start_heading_rad: float | None = None, final_facing_rad: float | None = None,
                alternatives: Sequence[tuple[str, ArrayLike2]] = (), index: ObstacleIndex | None = None,
                final_required_m: float | None = None) -> TimedRoute:
    """The fastest timed route among the given polyline and the ``alternatives`` (each ``(design name,
    polyline)``, e.g. the visibility-graph shortest path), all from the same start to the same goal.

    Raises
    ------
    ValueError
        When no candidate keeps ``required_m`` (the caller drives the polyline as before).
    """
    check = SweptCheck(obstacles, limits, index=index)
    check.enough_m = required_m
    best: TimedRoute | None = None
    given = _clean(polyline_xy)
    simplified = simplify(given, check, required_m)
    candidates = [("given", given)] + ([("simplified", simplified)] if len(simplified) < len(given) else [])
    for design, poly in (*candidates, *alternatives):
        route = route_from_polyline(poly, obstacles, limits, required_m=required_m, start_heading_rad=start_heading_rad,
                                    final_facing_rad=final_facing_rad, check=check, design=design,
                                    final_required_m=final_required_m)
        if route is not None and (best is None or route.profile_time_s < best.profile_time_s):
            best = route
    if best is None:
        raise ValueError(f"no timed route keeps {required_m:.3f} m of body clearance along the given polylines")
    return best


def _leg_end_saving(route: TimedRoute, a_max: float) -> float:
    """Time (s) the follower's leg ends save against the profile's rest-to-rest legs: a leg before a rotation ends
    below :data:`LEG_END_SPEED_MPS` within a centimetre of the stop, the last leg (to the goal) below
    :data:`ARRIVE_SPEED_MPS` within the goal tolerance; the rest of the braking at ``a_max`` is not driven."""
    prof = route.profile
    n = len(prof.samples)
    if n == 0:
        return 0.0
    ends = sorted({int(i) for i in prof.spin_index if 1 <= int(i) < n})  # legs that end at a rotation
    saving, first = 0.0, 0
    for end in ends:
        peak = float(prof.speed[first:end + 1].max())
        saving += min(peak, LEG_END_SPEED_MPS) / a_max
        first = end
    if n - 1 not in ends:  # the last leg ends on the goal
        saving += min(float(prof.speed[first:].max()), ARRIVE_SPEED_MPS) / a_max
    return saving


#: the window of :func:`yaw_rate_swing`, seconds: the follower changes its yaw rate by at most ``alpha_max`` times
#: this within it (0.5 rad/s at 1.5 rad/s^2), a third of the change an arc entered from a line at ``omega_max`` asks
YAW_SWING_WINDOW_S = 1.0 / 3.0


def yaw_rate_swing(route: TimedRoute, window_s: float = YAW_SWING_WINDOW_S) -> float:
    """The largest total change of the yaw rate (rad/s) the route's speed profile asks of its follower within any
    ``window_s`` seconds: the sum of ``|d(v kappa)|`` over the profile's samples in the window (a jump of the curvature
    between two pieces at speed ``v`` is a change of ``v |dkappa|``).

    The profile caps the speed where an arc is entered from a line so that the follower's yaw-rate ramp strays at
    most :data:`RAMP_SHIFT_M` from the arc; that holds for one change of at most ``omega_max`` at a time. An S-turn
    (an arc to the opposite arc) asks twice that at once, and short arcs and lines in a row (a staircase's fillets)
    ask a change after change, faster than the ramps: there the twin tracks the route with a heading error of many
    degrees (``benchmarks/bench_tracking.py`` measured body clearances 10-15 cm below the plan's). 0 for a route
    of rotations in place only."""
    prof = route.profile
    if len(prof.samples) < 2:
        return 0.0
    omega = np.asarray(prof.speed, dtype=np.float64) * prof.samples[:, 4]
    change = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(omega)))])
    times = np.asarray(prof.time, dtype=np.float64)
    last = np.searchsorted(times, times + float(window_s), side="right") - 1  # the last sample within the window
    return float(np.max(change[last] - change))


def estimate_s(route: TimedRoute, limits: RobotLimits | None = None) -> float:
    """Kinematic estimate (s) of the twin's time for ``route`` as :class:`twin.controller.TimedFollower` drives
    it: the profile plus :data:`FOLLOWER_EVENT_LAG_S` per event (every rotation in place and every leg between
    them), each rotation ending within :data:`SPIN_TOLERANCE_RAD` of its heading and each leg ending as the
    follower ends it (:func:`_leg_end_saving`). ``limits``: the robot's (the profile does not store them); without
    them the profile's time with the event lags only."""
    spins = route.rotations
    legs = len(route.profile.stops) - 1 if len(route.profile.samples) else 0
    total = float(route.profile_time_s) + FOLLOWER_EVENT_LAG_S * (spins + max(legs, 0))
    if limits is not None:
        for piece in route.pieces:
            if piece.kind == "spin":
                full = spin_time(piece.turn_rad, limits.omega_max, limits.alpha_max)
                total -= full - spin_time(max(abs(piece.turn_rad) - SPIN_TOLERANCE_RAD, 0.0), limits.omega_max,
                                          limits.alpha_max)
        total -= _leg_end_saving(route, float(limits.a_max))
    return total


def timed_route(layout: Any, polyline_xy: ArrayLike2, start_heading_rad: float | None, final_facing_rad: float | None,
                robot: RobotLimits, safety_m: float, *, tracking_margin_m: float = 0.04,
                index: ObstacleIndex | None = None, alternatives: Sequence[tuple[str, ArrayLike2]] = (),
                driven_xy: ArrayLike2 | None = None) -> TimedRoute:
    """The route of method ``timed`` for one planned polyline (the paper's smoothed route from the start pose to
    the approach point): the polyline as the twin drives it (:func:`planner.body.driven_route`: staircases
    straightened, turns without room moved), then arcs, rotations and the speed profile (:func:`fastest_route`).

    ``driven_xy``: that driven polyline when the caller already has it (``firetwin.route.Route.driven_xy`` is
    made by the same :func:`planner.body.driven_route` call, turn room ``safety_m + tracking_margin_m``): it is
    used as given, which saves a third of the time of a call. ``index``: the layout's obstacle index (default one
    kept per obstacle geometry).

    Arcs and straight pieces keep ``safety_m + tracking_margin_m`` of body clearance (the follower's tracking
    error stays within the margin), as does the rotation from ``start_heading_rad``; the final rotation in place to
    ``final_facing_rad`` (the monitor faces the fire) keeps ``safety_m``, the pipeline's rule for it.

    Returns
    -------
    TimedRoute
        With :attr:`TimedRoute.estimate_s` set (:func:`estimate_s`).

    Raises
    ------
    ValueError
        When no timed route keeps the clearances (drive the paper's route instead).
    """
    from planner.body import driven_route

    obstacles = layout.obstacles
    tree = index if index is not None else obstacle_index_for(obstacles)
    required = float(safety_m) + float(tracking_margin_m)
    driven = np.asarray(driven_xy, dtype=np.float64).reshape(-1, 2) if driven_xy is not None else driven_route(
        np.asarray(polyline_xy, dtype=np.float64), None, length_m=robot.length_m, width_m=robot.width_m,
        room_m=required, start_heading_rad=start_heading_rad, index=tree)
    route = fastest_route(obstacles, driven, robot, required_m=required, start_heading_rad=start_heading_rad,
                          final_facing_rad=final_facing_rad, alternatives=alternatives, index=tree,
                          final_required_m=float(safety_m))
    return dataclasses.replace(route, estimate_s=estimate_s(route, robot))
