"""Path following for the differential-drive twin: a speed plan along the polyline and a state machine that turns it
into ``(v, omega)`` commands (pure Python, no pybullet; the simulator converts them into wheel velocities).

Policy (shared with :func:`twin.estimate.kinematic_time_estimate`, so estimate and physics agree by construction):

* A vertex whose turn angle exceeds ``rotate_above_rad`` (default 30 deg) is taken by stopping on the vertex and
  rotating in place (trapezoidal yaw-rate profile within ``omega_max`` / ``alpha_max``).
* A smaller turn is taken on the move, starting half a curve length before the vertex; the vertex speed is capped so
  that the curve (yaw rate within ``omega_max`` / ``alpha_max``) stays within ``corner_error_m`` of the corner
  (:func:`corner_speed`); nearby vertices' turns add up (``corner_window_m``).
* Vertex speeds are made reachable by a backward and a forward pass with ``a_max`` (the robot starts and ends at rest);
  on a segment the robot accelerates at ``a_max`` to ``v_max`` and brakes at ``a_max`` to the next vertex's speed.
* On a segment the heading command is the segment heading corrected for cross-track error (Stanley-like:
  ``psi_path - atan(k_e * e / (|v| + v_soft))``), with a proportional yaw-rate command limited by ``omega_max`` and
  ``alpha_max``.
* At the goal the robot brakes to rest; it has arrived when it is within the position tolerance and slower than
  ``arrive_speed``.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from basis.checks import check_finite
from basis.errors import ConfigError
from planner.timed import ARRIVE_SPEED_MPS, LEG_END_SPEED_MPS, SPIN_TOLERANCE_RAD
from twin._tracking import feed_forward_index, interp_at, nearest_sample
from twin.types import RobotSpec, SimulationError, WaypointsArray


@dataclass(frozen=True, slots=True)
class FollowerParams:
    """Tuning of the path follower.

    Attributes
    ----------
    rotate_above_rad : float
        Turns larger than this (radians) are made in place, at rest, on the vertex.
    corner_error_m : float
        Allowed corner cut of an on-the-move turn, metres (sets the vertex speed).
    heading_gain : float
        Yaw-rate command per radian of heading error, 1/s.
    cross_track_gain : float
        Stanley cross-track gain (dimensionless, per m/s).
    soft_speed : float
        Softening speed of the cross-track term, m/s.
    creep_speed : float
        Minimum forward speed on a segment before the vertex is reached, m/s.
    arrive_speed : float
        Below this speed within the tolerance the goal counts as reached, m/s.
    heading_tolerance_rad : float
        A rotation in place ends when the heading error is below this, radians.
    corner_window_m : float
        Turns of on-the-move vertices closer than this along the path add up: the corner speed of a vertex is set
        by the summed turn of its neighbours within half the window on each side, metres (two 22 deg vertices
        0.5 m apart are one 44 deg corner for the speed plan).
    straighten_tolerance_m : float
        Grid staircases are driven as straight chords (:func:`planner.body.straighten`): a chord replaces vertices
        within this distance of it when it is no closer to the obstacles than the steps it replaces, metres
        (``0`` = drive every vertex as given).
    straighten_slack_m : float
        A straightened chord may be this much closer to the obstacles than the steps it replaces, metres.
    turn_room_m : float
        Turns of the driven polyline whose turn fan (the footprint rotated about the vertex) comes closer than this
        to an obstacle are moved to where the body has room (:func:`planner.body.repair_turns`), metres; set it to
        :attr:`planner.body.BodyClearance.fan_required_m` (the default is the default safety distance 0.15 m plus
        the default tracking margin 0.04 m; ``0`` = never move a turn).
    align_before_speeding : bool
        On a segment, the forward speed is capped by :func:`corner_speed` of the remaining heading error, so that the
        robot does not accelerate away from the path while it is still turning onto it (the overshoot after an
        on-the-move turn then stays within ``corner_error_m``).

    The defaults are the body-safe follower of issue 10: staircases straightened, turns above 30 deg in place on the
    vertex (the body then sweeps exactly the turn fan that :mod:`planner.body` checks; a 41 deg turn taken on the move
    swept 7.5 cm beyond its fan), smaller turns on the move with a corner cut <= 2 cm, no speeding up before the robot
    is aligned, turns without room moved. :meth:`legacy` is the follower before it (turns above 30 deg in place,
    8 cm corner cut, every grid vertex driven, full speed while still turning onto a segment).
    """

    rotate_above_rad: float = math.radians(30.0)
    corner_error_m: float = 0.02
    heading_gain: float = 3.0
    cross_track_gain: float = 1.0
    soft_speed: float = 0.3
    creep_speed: float = 0.05
    arrive_speed: float = 0.10
    heading_tolerance_rad: float = 0.02
    corner_window_m: float = 1.0
    straighten_tolerance_m: float = 1.0
    straighten_slack_m: float = 0.002
    turn_room_m: float = 0.19
    align_before_speeding: bool = True

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            if name == "align_before_speeding":
                if not isinstance(self.align_before_speeding, bool):
                    raise ConfigError(f"FollowerParams.align_before_speeding must be a bool, got {self.align_before_speeding!r}")
                continue
            allow_zero = name.startswith("straighten_") or name == "turn_room_m"
            check_finite(getattr(self, name), f"FollowerParams.{name}", positive=not allow_zero,
                         non_negative=allow_zero)

    @classmethod
    def legacy(cls) -> "FollowerParams":
        """The follower before issue 10: turns above 30 deg in place, 8 cm corner cut, no straightening, no turn
        moved, full speed while still turning onto a segment."""
        return cls(rotate_above_rad=math.radians(30.0), corner_error_m=0.08, straighten_tolerance_m=0.0,
                   turn_room_m=0.0, align_before_speeding=False)


_TAU = 2 * math.pi


def wrap_angle(angle: float) -> float:
    """Wrap an angle to ``[-pi, pi)`` radians."""
    return (angle + math.pi) % _TAU - math.pi


def clean_waypoints(waypoints_xy: object, *, merge_m: float = 0.05) -> WaypointsArray:
    """Validate a waypoint list and merge points closer than ``merge_m`` to the previous kept point.

    The first point (the start) and the last point (the goal) are always kept; a kept interior point too close to
    the goal is dropped instead. This removes the stub segment that appears when a dock pose is prepended to a plan
    whose first point is the nearest free cell's centre a few cm away (its heading would be arbitrary and cost two
    rotations in place).

    Parameters
    ----------
    waypoints_xy : array-like, shape (n, 2)
        Metres.
    merge_m : float
        Merge distance, metres (default 5 cm, half a typical grid cell).

    Returns
    -------
    ndarray, shape (k, 2)

    Raises
    ------
    SimulationError
        When the input is not an ``(n, 2)`` array of finite metres with two points more than 1 mm apart.

    Examples
    --------
    >>> clean_waypoints([(0, 0), (0.01, 0.0), (1, 0), (2, 0), (2.02, 0)]).tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.02, 0.0]]
    """
    try:
        pts = np.asarray(waypoints_xy, dtype=float)
    except (TypeError, ValueError):
        raise SimulationError("waypoints_xy must be an (n, 2) array of metres") from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise SimulationError(f"waypoints_xy must have shape (n, 2) with n >= 2 (x, y in metres, no z column), "
                              f"got shape {pts.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(pts), axis=1))
    if len(bad):
        first = int(bad[0])
        x, y = float(pts[first, 0]), float(pts[first, 1])
        raise SimulationError(f"waypoints_xy[{first}] = ({x!r}, {y!r}) is not finite ({len(bad)} non-finite waypoint(s))")
    if len(pts) < 2 or np.max(np.hypot(*(pts - pts[0]).T)) <= 1e-3:
        raise SimulationError("waypoints_xy needs at least two points more than 1 mm apart")
    keep = [0]
    for i in range(1, len(pts) - 1):
        if np.hypot(*(pts[i] - pts[keep[-1]])) > merge_m:
            keep.append(i)
    while len(keep) > 1 and np.hypot(*(pts[-1] - pts[keep[-1]])) <= merge_m:
        keep.pop()
    if np.hypot(*(pts[-1] - pts[keep[-1]])) > 1e-3:
        keep.append(len(pts) - 1)
    elif len(keep) == 1:  # start and goal coincide after merging: keep the farthest point as a turn-around vertex
        keep.append(int(np.argmax(np.hypot(*(pts - pts[0]).T))))
        keep.append(len(pts) - 1)
    return pts[keep]


@dataclass(frozen=True, slots=True)
class SpeedPlan:
    """The speed plan of a polyline (all arrays per vertex or per segment).

    Attributes
    ----------
    points : ndarray, shape (n, 2)
        Vertices, metres.
    lengths : ndarray, shape (n - 1,)
        Segment lengths, metres.
    headings : ndarray, shape (n - 1,)
        Segment headings, radians.
    turns : ndarray, shape (n,)
        Signed turn at each vertex, radians (0 at start and goal).
    rotate : ndarray of bool, shape (n,)
        True where the robot stops and rotates in place.
    vertex_speed : ndarray, shape (n,)
        Reachable speed at each vertex, m/s (0 at start, goal and rotate vertices).
    """

    points: np.ndarray[Any, Any]
    lengths: np.ndarray[Any, Any]
    headings: np.ndarray[Any, Any]
    turns: np.ndarray[Any, Any]
    rotate: np.ndarray[Any, Any]
    vertex_speed: np.ndarray[Any, Any]


def rotation_time(angle_rad: float, omega_max: float, alpha_max: float) -> float:
    """Time (s) to turn by ``|angle_rad|`` from zero to zero yaw rate within ``omega_max`` and ``alpha_max``.

    Examples
    --------
    >>> round(rotation_time(math.pi, 1.0, 1.5), 4)  # trapezoid: angle / omega + omega / alpha
    3.8083
    """
    angle = abs(angle_rad)
    if angle <= omega_max**2 / alpha_max:
        return 2 * math.sqrt(angle / alpha_max)
    return angle / omega_max + omega_max / alpha_max


def corner_speed(turn_rad: float, robot: RobotSpec, params: FollowerParams) -> float:
    """Highest speed (m/s) at which a turn of ``turn_rad`` is taken on the move within ``corner_error_m``.

    Turning by ``delta`` with the yaw-rate profile of :func:`rotation_time` (duration ``T``) at speed ``v`` makes a
    curve of length ``v * T`` centred on the vertex; its distance from the sharp corner is about
    ``v * T * delta / 8`` (exact for a circular arc to second order), so ``v <= 8 * corner_error_m / (T * delta)``.
    """
    delta = abs(turn_rad)
    if delta < 1e-9:
        return robot.v_max
    duration = rotation_time(delta, robot.omega_max, robot.alpha_max)
    return min(robot.v_max, 8 * params.corner_error_m / (duration * delta))


def on_the_move_turns(points: WaypointsArray, params: FollowerParams) -> tuple[np.ndarray[Any, Any],
                                                                               np.ndarray[Any, Any],
                                                                               np.ndarray[Any, Any]]:
    """``(turns, rotate, summed)`` per vertex of a cleaned polyline: the signed turn (radians, 0 at start and goal),
    whether the robot stops there to rotate in place (a turn over ``rotate_above_rad``), and for a vertex taken on
    the move the largest summed turn over a run of neighbouring on-the-move vertices within half the corner window
    on each side that includes it (radians, 0 elsewhere): the corner the follower drives there."""
    deltas = np.diff(points, axis=0)
    lengths = np.hypot(deltas[:, 0], deltas[:, 1])
    headings = np.arctan2(deltas[:, 1], deltas[:, 0])
    n = len(points)
    turns = np.zeros(n)
    rotate = np.zeros(n, dtype=bool)
    summed = np.zeros(n)
    for i in range(1, n - 1):
        turns[i] = wrap_angle(float(headings[i] - headings[i - 1]))
        rotate[i] = abs(turns[i]) > params.rotate_above_rad
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    half = params.corner_window_m / 2
    for i in range(1, n - 1):
        if rotate[i]:
            continue
        near = (np.abs(arc - arc[i]) <= half) & ~rotate
        near[0] = near[-1] = False
        lo = i
        while lo - 1 >= 1 and near[lo - 1]:
            lo -= 1
        hi = i
        while hi + 1 <= n - 2 and near[hi + 1]:
            hi += 1
        summed[i] = max(abs(float(turns[a : b + 1].sum())) for a in range(lo, i + 1) for b in range(i, hi + 1))
    return turns, rotate, summed


def plan_speeds(points: WaypointsArray, robot: RobotSpec, params: FollowerParams) -> SpeedPlan:
    """Turn angles, rotate-in-place vertices and reachable vertex speeds of a cleaned polyline (the corner speed of
    an on-the-move vertex is that of its summed turn, :func:`on_the_move_turns`)."""
    deltas = np.diff(points, axis=0)
    lengths = np.hypot(deltas[:, 0], deltas[:, 1])
    headings = np.arctan2(deltas[:, 1], deltas[:, 0])
    n = len(points)
    turns, rotate, summed = on_the_move_turns(points, params)
    limit = np.zeros(n)
    for i in range(1, n - 1):
        if not rotate[i]:
            limit[i] = corner_speed(float(summed[i]), robot, params)
    speed = limit.copy()
    a = robot.a_max
    for i in range(n - 2, -1, -1):  # backward: able to brake to the next vertex
        speed[i] = min(speed[i], math.sqrt(speed[i + 1] ** 2 + 2 * a * lengths[i]))
    for i in range(n - 1):  # forward: able to accelerate from the previous vertex
        speed[i + 1] = min(speed[i + 1], math.sqrt(speed[i] ** 2 + 2 * a * lengths[i]))
    return SpeedPlan(points, lengths, headings, turns, rotate, speed)


class Phase(enum.Enum):
    ROTATE = "rotate"
    DRIVE = "drive"
    ARRIVED = "arrived"


class _CommandRamp:
    """The followers' last command, moved towards a target within the robot's acceleration limits per tick."""

    robot: RobotSpec
    v_cmd: float
    omega_cmd: float

    def _ramp(self, v_target: float, omega_target: float, dt: float) -> tuple[float, float]:
        # min(max(target, now - d), now + d), written out (the same choice: max keeps its first argument unless
        # the second is larger, min unless the second is smaller)
        dv = self.robot.a_max * dt
        dw = self.robot.alpha_max * dt
        low, high = self.v_cmd - dv, self.v_cmd + dv
        v_cmd = low if low > v_target else v_target
        self.v_cmd = v_cmd = high if high < v_cmd else v_cmd
        low, high = self.omega_cmd - dw, self.omega_cmd + dw
        omega_cmd = low if low > omega_target else omega_target
        self.omega_cmd = omega_cmd = high if high < omega_cmd else omega_cmd
        return v_cmd, omega_cmd


class PathFollower(_CommandRamp):
    """Stateful follower of one polyline; call :meth:`command` once per control tick.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Cleaned waypoints (see :func:`clean_waypoints`), metres.
    robot : RobotSpec
        Limits.
    params : FollowerParams
        Tuning.
    start_yaw : float
        The robot's initial heading, radians; if it differs from the first segment by more than the heading
        tolerance the follower first rotates in place.
    position_tolerance_m : float
        Goal tolerance, metres.
    """

    def __init__(
        self,
        points: WaypointsArray,
        robot: RobotSpec,
        params: FollowerParams,
        *,
        start_yaw: float,
        position_tolerance_m: float,
    ) -> None:
        self.plan = plan_speeds(points, robot, params)
        self.robot = robot
        self.params = params
        self.tolerance = position_tolerance_m
        self.segment = 0
        self.v_cmd = 0.0
        self.omega_cmd = 0.0
        self.cum_length = np.concatenate([[0.0], np.cumsum(self.plan.lengths)])
        first_error = wrap_angle(float(self.plan.headings[0]) - start_yaw)
        self.phase = Phase.ROTATE if abs(first_error) > params.heading_tolerance_rad else Phase.DRIVE
        self.progress_m = 0.0  # arc length along the path of the robot's projection
        # the plan as Python floats for the per-tick arithmetic (the same values: IEEE operations on a numpy scalar
        # and on a float agree), and each vertex's on-the-move turn time (rotation_time of its turn, as command used)
        self._points = [(float(px), float(py)) for px, py in self.plan.points]
        self._lengths = [float(v) for v in self.plan.lengths]
        self._headings = [float(v) for v in self.plan.headings]
        self._rotate = [bool(v) for v in self.plan.rotate]
        self._vertex_speed = [float(v) for v in self.plan.vertex_speed]
        self._cum = [float(v) for v in self.cum_length]
        self._turn_time = [rotation_time(float(t), robot.omega_max, robot.alpha_max) for t in self.plan.turns]
        self._units = [(math.cos(h), math.sin(h)) for h in self._headings]  # each segment's direction
        # corner_speed's constants (the same expressions, evaluated once)
        self._spin_knee = robot.omega_max**2 / robot.alpha_max
        self._spin_tail = robot.omega_max / robot.alpha_max
        self._corner_cut = 8 * params.corner_error_m

    @property
    def goal(self) -> np.ndarray[Any, Any]:
        return np.asarray(self.plan.points[-1], dtype=np.float64)

    def heading_error(self, yaw: float) -> float:
        """Heading error (rad) to the current segment (what a rotation in place still has to turn)."""
        return wrap_angle(float(self.plan.headings[self.segment]) - yaw)

    def _rotation_rate(self, error: float) -> float:
        r = self.robot
        rate = min(r.omega_max, math.sqrt(2 * r.alpha_max * abs(error)))
        rate = max(rate, 0.05)
        return math.copysign(rate, error)

    def _heading_rate(self, error: float) -> float:
        """Yaw-rate command for a heading error: proportional near zero, capped by the rate from which the yaw
        acceleration limit can still stop the turn on the target heading (no overshoot limit cycle), and by
        ``omega_max``."""
        r = self.robot
        size = abs(error)
        magnitude = self.params.heading_gain * size  # min(gain |e|, sqrt(alpha |e|), omega_max), written out
        cap = math.sqrt(r.alpha_max * size)
        magnitude = cap if cap < magnitude else magnitude
        magnitude = r.omega_max if r.omega_max < magnitude else magnitude
        return math.copysign(magnitude, error)

    def _corner_speed(self, turn_rad: float) -> float:
        """:func:`corner_speed` of this follower's robot and parameters (the same arithmetic)."""
        delta = abs(turn_rad)
        v_max = self.robot.v_max
        if delta < 1e-9:
            return v_max
        if delta <= self._spin_knee:
            duration = 2 * math.sqrt(delta / self.robot.alpha_max)
        else:
            duration = delta / self.robot.omega_max + self._spin_tail
        speed = self._corner_cut / (duration * delta)
        return speed if speed < v_max else v_max

    def command(self, x: float, y: float, yaw: float, v: float, dt: float) -> tuple[float, float]:
        """Return ``(v_cmd, omega_cmd)`` in m/s and rad/s for the measured pose and forward speed ``v``.

        ``dt`` is the control period, seconds. After arrival the commands ramp to zero and :attr:`phase` is
        ``Phase.ARRIVED``.
        """
        r, prm = self.robot, self.params
        last = len(self._lengths) - 1
        goal_x, goal_y = self._points[-1]
        goal_dist = math.hypot(x - goal_x, y - goal_y)
        if self.phase is Phase.ARRIVED or (
            goal_dist <= self.tolerance and abs(v) < prm.arrive_speed and self.segment == last
        ):
            self.phase = Phase.ARRIVED
            return self._ramp(0.0, 0.0, dt)

        i = self.segment
        heading = self._headings[i]
        if self.phase is Phase.ROTATE:
            error = wrap_angle(heading - yaw)
            if abs(error) <= prm.heading_tolerance_rad:
                self.phase = Phase.DRIVE
            else:
                return self._ramp(0.0, self._rotation_rate(error), dt)

        # DRIVE on segment i
        px, py = self._points[i]
        ux, uy = self._units[i]
        dx, dy = x - px, y - py
        along = dx * ux + dy * uy
        cross = -dx * uy + dy * ux  # > 0: robot left of the path
        length = self._lengths[i]
        remaining = length - along
        on_segment = 0.0 if 0.0 > along else along  # min(max(along, 0), length), written out
        progress = self._cum[i] + (length if length < on_segment else on_segment)
        if progress > self.progress_m:
            self.progress_m = progress

        if i < last:
            if self._rotate[i + 1]:
                switch_at = 0.01
            else:
                # start the turn half its curve length before the vertex (see corner_speed)
                switch_at = 0.5 * max(abs(self.v_cmd), prm.creep_speed) * self._turn_time[i + 1]
            if remaining <= switch_at:
                self.segment = i + 1
                self.phase = Phase.ROTATE if self._rotate[i + 1] else Phase.DRIVE
                return self.command(x, y, yaw, v, dt)
            v_next = self._vertex_speed[i + 1]
            brake_dist = max(remaining - switch_at, 0.0)
            v_target = min(r.v_max, math.sqrt(v_next**2 + 2 * r.a_max * brake_dist))
            v_target = max(v_target, prm.creep_speed)
        else:
            # last segment: brake to rest on the goal; back up slowly if overshot
            if remaining > 0:
                v_target = max(min(r.v_max, math.sqrt(2 * r.a_max * remaining)), prm.creep_speed)
            elif remaining < -0.5 * self.tolerance:
                v_target = -prm.creep_speed
            else:
                v_target = 0.0

        correction = math.atan(prm.cross_track_gain * cross / (abs(v) + prm.soft_speed))
        correction = 0.6 if 0.6 < correction else (-0.6 if -0.6 > correction else correction)  # clipped, written out
        desired = heading - math.copysign(1.0, v_target if v_target != 0 else 1.0) * correction
        error = (desired - yaw + math.pi) % _TAU - math.pi  # wrap_angle
        if prm.align_before_speeding and v_target > 0:
            cap = self._corner_speed((heading - yaw + math.pi) % _TAU - math.pi)
            v_target = cap if cap < v_target else v_target
            v_target = prm.creep_speed if prm.creep_speed > v_target else v_target
        if abs(error) > max(prm.rotate_above_rad, 0.6) + 0.2:
            # far off the heading (pushed aside, or a turn larger than planned): stop and rotate toward the path
            return self._ramp(0.0, self._rotation_rate(wrap_angle(heading - yaw)), dt)
        return self._ramp(v_target, self._heading_rate(error), dt)


# ------------------------------------------------------------------------------------- the timed-route follower
@dataclass(frozen=True, slots=True)
class TimedParams:
    """Tuning of :class:`TimedFollower` (tracking of a :class:`planner.timed.TimedRoute`).

    Attributes
    ----------
    lookahead_s : float
        The speed and curvature commands are read this far ahead along the path (at the current speed), seconds:
        the yaw-rate ramp starts half a ramp early, so the curve of the ramp is centred on the arc's end.
    heading_gain : float
        Yaw-rate command per radian of heading error, 1/s.
    cross_track_gain : float
        Stanley cross-track gain (per m/s).
    soft_speed : float
        Softening speed of the cross-track term, m/s.
    creep_speed : float
        Least forward speed before a stop is reached, m/s.
    stop_tolerance_m : float
        A stop (rotation in place or goal) is reached within this distance along the path, metres.
    """

    lookahead_s: float = 0.05
    heading_gain: float = 3.0
    cross_track_gain: float = 1.5
    soft_speed: float = 0.3
    creep_speed: float = 0.04
    stop_tolerance_m: float = 0.01


class TimedFollower(_CommandRamp):
    """Stateful tracker of a timed route (lines, arcs, rotations in place and their speed profile); call
    :meth:`command` once per control tick, as :class:`PathFollower`.

    The route's events are driven in order: a rotation in place turns to its target heading at rest (trapezoidal
    yaw rate within ``omega_max`` / ``alpha_max``); a leg (the samples between two stops) is tracked with the
    profile's speed and the path's curvature as feed-forward (``omega = v * kappa``) read :attr:`TimedParams.lookahead_s`
    ahead, plus heading and Stanley cross-track feedback. A leg before a rotation ends within
    :attr:`TimedParams.stop_tolerance_m` of its stop below :data:`planner.timed.LEG_END_SPEED_MPS`; the last leg
    ends at rest on the goal (within ``position_tolerance_m``, below ``arrive_speed``). The goal is reached when
    the last event is done.
    """

    def __init__(self, route: Any, robot: RobotSpec, *, params: TimedParams | None = None,
                 position_tolerance_m: float = 0.10, arrive_speed: float = ARRIVE_SPEED_MPS) -> None:
        self.route = route
        self.robot = robot
        self.params = params or TimedParams()
        self.tolerance = position_tolerance_m
        self.arrive_speed = arrive_speed
        prof = route.profile
        self.samples = np.asarray(prof.samples, dtype=np.float64)
        self.speed = np.asarray(prof.speed, dtype=np.float64)
        self.speed_sq = self.speed**2
        # contiguous columns (arc length, x, y, curvature: the same values, no copy per tick) and the feed-forward's
        # lead times (constant per follower)
        self._s, self._xs, self._ys, self._kappa = (np.ascontiguousarray(self.samples[:, k]) if len(self.samples)
                                                    else np.zeros(0) for k in (0, 1, 2, 4))
        latency = self.params.lookahead_s
        longest = latency + robot.omega_max / (2 * robot.alpha_max)
        self._rows: list[list[float]] = self.samples.tolist()  # Python floats for the per-tick reads
        self._leads = np.arange(longest, latency - 1e-9, -0.02)  # from the longest lead down: the first that holds wins
        self._lead_slack = self._leads - latency
        self.events = self._events(route, prof)
        self.event = 0
        self.index = 0
        self.v_cmd = 0.0
        self.omega_cmd = 0.0
        self.progress_m = 0.0
        self.segment = 0  # events done (the watchdog's counter)
        self.phase = Phase.ARRIVED if not self.events else (
            Phase.ROTATE if self.events[0][0] == "spin" else Phase.DRIVE)

    @staticmethod
    def _events(route: Any, prof: Any) -> list[tuple[str, float, int, int]]:
        """``(kind, target heading, first sample, last sample)`` per event in driving order."""
        n = len(prof.samples)
        spins = list(zip((int(i) for i in prof.spin_index), (float(a) for a in prof.spin_turn)))
        spin_pieces = [p for p in route.pieces if p.kind == "spin"]
        events: list[tuple[str, float, int, int]] = []
        start = 0
        for (after, _turn), piece in zip(spins, spin_pieces):
            if after > start and n:
                events.append(("leg", 0.0, start, after))
            # the stop's own sample carries the heading of the piece before the spin: the next leg starts after it
            start = min(max(after + 1, 0), max(n - 1, 0)) if after >= 0 else 0
            events.append(("spin", float(piece.heading0 + piece.turn_rad), max(after, 0), max(after, 0)))
        if n and start < n - 1:
            events.append(("leg", 0.0, start, n - 1))
        return events

    @property
    def goal(self) -> np.ndarray:
        return np.asarray(self.samples[-1, 1:3] if len(self.samples) else [self.route.pieces[0].x0,
                                                                          self.route.pieces[0].y0])

    def heading_error(self, yaw: float) -> float:
        """Remaining rotation of the current rotation in place (radians; 0 while driving)."""
        if self.event >= len(self.events) or self.events[self.event][0] != "spin":
            return 0.0
        return wrap_angle(self.events[self.event][1] - yaw)

    def _next_event(self) -> None:
        self.event += 1
        self.segment += 1
        if self.event >= len(self.events):
            self.phase = Phase.ARRIVED
        else:
            kind, _, first, _ = self.events[self.event]
            self.phase = Phase.ROTATE if kind == "spin" else Phase.DRIVE
            self.index = first

    def _spin(self, yaw: float, dt: float) -> tuple[float, float] | None:
        r = self.robot
        error = self.heading_error(yaw)
        if abs(error) <= SPIN_TOLERANCE_RAD and abs(self.omega_cmd) <= r.alpha_max * dt * 2:
            return None
        rate = min(r.omega_max, math.sqrt(2 * r.alpha_max * abs(error)))
        return self._ramp(0.0, math.copysign(max(rate, 0.03), error), dt)

    def _nearest(self, x: float, y: float, first: int, last: int) -> int:
        lo = max(first, self.index - 5)
        hi = min(last, self.index + 200)
        return int(nearest_sample(self._xs, self._ys, x, y, lo, hi))

    def command(self, x: float, y: float, yaw: float, v: float, dt: float) -> tuple[float, float]:
        """Return ``(v_cmd, omega_cmd)`` in m/s and rad/s for the measured pose and forward speed ``v``."""
        while self.phase is not Phase.ARRIVED:
            out = self._spin(yaw, dt) if self.phase is Phase.ROTATE else self._drive(x, y, yaw, v, dt)
            if out is not None:
                return out
            self._next_event()
        return self._ramp(0.0, 0.0, dt)

    def _feed_forward_sample(self, i: int, last: int, s_now: float, speed: float) -> int:
        """The sample whose curvature is the feed-forward now: the farthest one ahead (within the longest yaw-rate
        ramp) whose yaw rate ``speed * kappa`` takes at least twice its lead time to ramp to within ``alpha_max``
        (so the ramp is centred on the change of curvature); else :attr:`TimedParams.lookahead_s` ahead."""
        return int(feed_forward_index(self._s, self._kappa, i, last, s_now, speed, self.omega_cmd,
                                      2 * self.robot.alpha_max, self._leads, self._lead_slack,
                                      self.params.lookahead_s))

    def _drive(self, x: float, y: float, yaw: float, v: float, dt: float) -> tuple[float, float] | None:
        r, prm = self.robot, self.params
        _, _, first, last = self.events[self.event]
        i = self.index = self._nearest(x, y, first, last)
        rows = self._rows
        s_now, sample_x, sample_y, psi = rows[i][:4]
        self.progress_m = max(self.progress_m, s_now)
        dx, dy = x - sample_x, y - sample_y
        along = dx * math.cos(psi) + dy * math.sin(psi)
        cross = -dx * math.sin(psi) + dy * math.cos(psi)
        remaining = rows[last][0] - s_now - along
        final = self.event == len(self.events) - 1
        if final:  # the goal: reached at rest (so that no run is faster than the rest-to-rest lower bound)
            if math.hypot(x - rows[last][1], y - rows[last][2]) <= self.tolerance and abs(v) < self.arrive_speed:
                return None
        elif remaining <= prm.stop_tolerance_m and abs(v) < LEG_END_SPEED_MPS:  # a rotation in place follows
            return None
        j = self._feed_forward_sample(i, last, s_now, abs(v))
        ahead = s_now + along + abs(v) * prm.lookahead_s  # the profile read between samples (v^2 is linear in s)
        profile_v = math.sqrt(max(0.0, float(interp_at(ahead, self._s, self.speed_sq, first, last + 1))))
        v_target = min(profile_v, math.sqrt(2 * r.a_max * max(remaining, 0.0)))
        v_target = max(v_target, prm.creep_speed) if remaining > prm.stop_tolerance_m else 0.0
        correction = math.atan(prm.cross_track_gain * cross / (abs(v) + prm.soft_speed))
        correction = max(-0.6, min(0.6, correction))
        error = wrap_angle(psi - correction - yaw)
        if abs(error) > 0.8:  # far off the path heading (pushed aside): stop and turn toward it
            return self._ramp(0.0, math.copysign(min(r.omega_max, 0.5), error), dt)
        omega = max(abs(v), 0.0) * rows[j][4] + prm.heading_gain * error
        omega = max(-r.omega_max, min(r.omega_max, omega))
        return self._ramp(v_target, omega, dt)
