"""Re-planning in the twin: an obstacle that appears during the run, sensed, stopped for, planned around.

A box is dropped into the PyBullet scene at its time (:class:`AppearingObstacle`, ``--obstacle-at T:x1,y1,x2,y2``).
The robot carries a simulated 2-D range sensor (:class:`RangeSensor`: ``p.rayTestBatch`` in a horizontal fan, with
its range, field of view, ray count and rate). A hit farther than :data:`KNOWN_TOLERANCE_M` from the drawing's
obstacles is something the robot's map does not have. When such a point comes within the travel clearance of the
path ahead, the robot brakes to a standstill along its path (the sensor's range is checked to exceed the braking
distance plus the clearance, so it stops keeping the safety distance), hands its pose and every point sensed so far
to the planner (``replan``, a callback: the twin does not plan) and follows the new route from where it stands.
Every re-plan is recorded (:class:`Replan`). The footprint clearance of the whole run, re-plans included, is measured against the
drawing over the whole run and against each dropped box from the moment it is dropped (before, it is not there).

A route is a polyline (followed by :class:`~twin.controller.PathFollower`, the paper's follower) or a timed route
(:class:`planner.timed.TimedRoute`, followed by :class:`~twin.controller.TimedFollower` as :func:`twin.sim.simulate`
drives it: its arcs, speed profile and rotations in place, the final rotation to face the probe included), the
first route and every new one alike.

The loop is :func:`drive_with_replanning`; it uses the scene, robot and follower of :mod:`twin.sim` (which it does
not change) and is deterministic.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.ops
from numpy.typing import NDArray
from shapely.geometry import LineString

from basis.errors import ConfigError
from cad_import.layout import Layout
from planner.timed import TimedRoute, spin_time
from twin._bullet import p
from twin.controller import FollowerParams, PathFollower, Phase, TimedFollower, clean_waypoints
from twin.estimate import kinematic_time_estimate
from twin.robot import WHEEL_JOINTS
from twin.scene import FLOOR_LAYER, Scene
from twin.sim import CONTACT_DISTANCE_M, SETTLE_S, footprint_polygons, min_clearance
from twin.types import RobotSpec

__all__ = ["AppearingObstacle", "KNOWN_TOLERANCE_M", "RangeSensor", "Replan", "ReplanRun", "Replanner",
           "drive_with_replanning", "parse_obstacle_at", "run_clearance"]

#: a sensed point closer than this to the drawing's obstacles is a known obstacle, metres
KNOWN_TOLERANCE_M = 0.05
#: the layer name of the appeared boxes
APPEARED_LAYER = "APPEARED (twin)"
#: most re-plans in one run (a box seen face by face may take a few)
MAX_REPLANS = 20
#: the robot counts as standing still below this speed, m/s and rad/s
STANDSTILL = 0.02


@dataclass(frozen=True, slots=True)
class RangeSensor:
    """A 2-D scanning range sensor on the robot (a planar lidar), sensing in a horizontal fan ahead.

    Attributes
    ----------
    range_m : float
        Maximum range, metres, from the sensor's origin on the front of the body.
    fov_rad : float
        Field of view, radians, centred on the heading.
    rays : int
        Rays per scan.
    rate_hz : float
        Scans per second.
    height_m : float
        Height of the scan plane above the floor, metres.
    """

    range_m: float = 5.0
    fov_rad: float = math.radians(180.0)
    rays: int = 91
    rate_hz: float = 10.0
    height_m: float = 0.30

    def __post_init__(self) -> None:
        if not (self.range_m > 0 and 0 < self.fov_rad <= 2 * math.pi and self.rays >= 2 and self.rate_hz > 0):
            raise ConfigError(f"sensor: {self!r} needs a positive range and rate, a field of view in (0, 2 pi] and "
                              f">= 2 rays")


@dataclass(frozen=True, slots=True)
class AppearingObstacle:
    """A box dropped into the scene at ``t_s`` (seconds): ``rect`` = (minx, miny, maxx, maxy) metres."""

    t_s: float
    rect: tuple[float, float, float, float]
    height_m: float = 1.0


def parse_obstacle_at(text: str, *, flag: str = "--obstacle-at") -> AppearingObstacle:
    """``"T:x1,y1,x2,y2"`` (seconds : metres) -> :class:`AppearingObstacle`.

    >>> parse_obstacle_at("12.5:3,4,5,6")
    AppearingObstacle(t_s=12.5, rect=(3.0, 4.0, 5.0, 6.0), height_m=1.0)

    Raises
    ------
    ConfigError
        Naming ``flag``: no ``T:``, a negative or non-finite time, or a bad rectangle.
    """
    from cad_import.blockages import parse_block

    when, sep, rect = str(text).partition(":")
    try:
        t = float(when.strip().removesuffix("s"))
    except ValueError:
        t = math.nan
    if not sep or not math.isfinite(t) or t < 0:
        raise ConfigError(f"{flag}: {text!r} is not T:x1,y1,x2,y2 (seconds >= 0 : metres, e.g. 8:12,20,13,21)")
    return AppearingObstacle(t, parse_block(rect, flag=flag))


@dataclass(frozen=True, slots=True)
class Replan:
    """One re-plan during the run.

    Attributes
    ----------
    time_s : float
        When the robot stood still and re-planned (sim seconds).
    detected_s : float
        When the sensor saw the obstacle on the path ahead.
    pose : (x, y, yaw)
        Where it stood, metres and radians.
    sensed_box : (minx, miny, maxx, maxy)
        The bounding box of the new points sensed so far, metres.
    route : tuple of (x, y)
        The new route from the pose as the robot drives it, metres (a timed route's path sampled every
        :data:`planner.timed.PROFILE_STEP_M`, arcs included; empty: no route, the run stops).
    braking_s : float
        From detection to standstill, seconds.
    added_route_s : float or None
        Estimated time of the new route minus the old route's rest from the same pose, both from rest, seconds: a
        timed route's profile time (:attr:`planner.timed.TimedRoute.profile_time_s`; for the old one its profile
        from rest where the robot stands), a polyline's kinematic estimate
        (:func:`twin.estimate.kinematic_time_estimate`).
    planning_s : float
        Wall-clock time of the planner call, seconds (the re-plan delay).
    stop_distance_m : float
        Distance from the stopped body's centre to the nearest sensed point, metres.
    timed : bool
        The new route is a timed route (driven by :class:`~twin.controller.TimedFollower`, its final rotation
        included), not a polyline.
    """

    time_s: float
    detected_s: float
    pose: tuple[float, float, float]
    sensed_box: tuple[float, float, float, float]
    route: tuple[tuple[float, float], ...]
    braking_s: float
    added_route_s: float | None
    planning_s: float
    stop_distance_m: float
    timed: bool = False


@dataclass(frozen=True, slots=True, eq=False)
class ReplanRun:
    """A run with obstacles appearing and re-plans.

    Attributes
    ----------
    reached : bool
    reason : str
        ``"reached"``, ``"no route"`` (a re-plan found none), ``"timeout"``, ``"too many re-plans"``,
        :data:`ON_THE_ROBOT` (a box landed on the robot's footprint: the run ends when it is dropped).
    time_s : float
        Sim time at the end, seconds.
    trajectory : (n, 6) ndarray
        ``t, x, y, yaw, v, omega`` at the control rate.
    original_route : (k, 2) ndarray
        The first route as the robot drives it (a timed route's sampled path), metres.
    final_route : (m, 2) ndarray
        The route followed at the end.
    replans : tuple[Replan, ...]
    obstacles : tuple[AppearingObstacle, ...]
    sensed_xy : (s, 2) ndarray
        Every new point the sensor saw, metres.
    collisions : int
        Contacts with the drawing's obstacles or the dropped boxes.
    min_clearance_m : float
        Smallest footprint clearance over the run, metres: to the drawing's obstacles at every sample, to each
        dropped box at the samples from its drop time on.
    sensor : RangeSensor
    original_timed, final_timed : bool
        Whether the first and the last route followed are timed routes (their final rotation to face the probe
        driven in the twin, inside ``time_s`` and ``min_clearance_m``), not polylines.
    """

    reached: bool
    reason: str
    time_s: float
    trajectory: NDArray[np.float64]
    original_route: NDArray[np.float64]
    final_route: NDArray[np.float64]
    replans: tuple[Replan, ...]
    obstacles: tuple[AppearingObstacle, ...]
    sensed_xy: NDArray[np.float64]
    collisions: int
    min_clearance_m: float
    sensor: RangeSensor = field(default_factory=RangeSensor)
    original_timed: bool = False
    final_timed: bool = False


#: ``replan((x, y, yaw), sensed points (s, 2)) -> new route from (x, y), or None when there is none``: a polyline
#: ``(k, 2)`` (followed by the paper's follower) or a :class:`planner.timed.TimedRoute` (by the timed follower)
Replanner = Callable[[tuple[float, float, float], NDArray[np.float64]], "NDArray[np.float64] | TimedRoute | None"]


def braking_distance_m(robot: RobotSpec, reaction_s: float) -> float:
    """Distance covered from full speed through one reaction time and braking at ``a_max``, metres."""
    return robot.v_max * reaction_s + robot.v_max ** 2 / (2 * robot.a_max)


def check_sensor(sensor: RangeSensor, robot: RobotSpec, clearance_m: float) -> None:
    """The sensor must see far enough to stop keeping the clearance: range > braking distance (one scan period of
    reaction) + clearance + the body's half length.

    Raises
    ------
    ConfigError
        Naming the figures.
    """
    need = braking_distance_m(robot, 1.0 / sensor.rate_hz) + clearance_m + robot.length_m / 2
    if sensor.range_m <= need:
        raise ConfigError(f"sensor: range {sensor.range_m:g} m is too short to stop in time: braking from "
                          f"{robot.v_max:g} m/s needs {need:.2f} m with the clearance (raise the range or the rate)")


def _drop(client: int, obstacle: AppearingObstacle) -> int:
    x1, y1, x2, y2 = obstacle.rect
    half = [(x2 - x1) / 2, (y2 - y1) / 2, obstacle.height_m / 2]
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    return int(p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape,
                                 basePosition=[(x1 + x2) / 2, (y1 + y2) / 2, obstacle.height_m / 2],
                                 physicsClientId=client))


#: the reason of a run in which a box was dropped onto the robot's footprint
ON_THE_ROBOT = "a box was dropped onto the robot"


def _on_the_robot(obstacle: AppearingObstacle, x: float, y: float, yaw: float, robot: RobotSpec) -> bool:
    """Whether the box overlaps the robot's footprint at the pose (where it lands on the robot, not in its way)."""
    from shapely.geometry import box

    from twin.sim import footprint_polygons

    pose = np.array([[0.0, x, y, yaw, 0.0, 0.0]])
    return bool(footprint_polygons(pose, robot)[0].intersects(box(*obstacle.rect)))


def scan(client: int, sensor: RangeSensor, robot: RobotSpec, x: float, y: float, yaw: float) -> NDArray[np.float64]:
    """The hit points ``(h, 2)`` of one scan from the pose (rays start just outside the body)."""
    start = robot.half_diagonal_m + 0.02
    angles = yaw + np.linspace(-sensor.fov_rad / 2, sensor.fov_rad / 2, sensor.rays)
    c, s = np.cos(angles), np.sin(angles)
    z = sensor.height_m
    froms = [[x + start * ci, y + start * si, z] for ci, si in zip(c, s)]
    tos = [[x + (start + sensor.range_m) * ci, y + (start + sensor.range_m) * si, z] for ci, si in zip(c, s)]
    hits = p.rayTestBatch(froms, tos, physicsClientId=client)
    points = [h[3][:2] for h in hits if h[0] >= 0]
    return np.asarray(points, dtype=np.float64).reshape(-1, 2)


def _new_points(points: NDArray[np.float64], known: object) -> NDArray[np.float64]:
    if not len(points):
        return points
    distance = shapely.distance(shapely.points(points), known)
    new: NDArray[np.float64] = points[np.asarray(distance) > KNOWN_TOLERANCE_M]
    return new


def _ahead_blocked(points: NDArray[np.float64], route: NDArray[np.float64], x: float, y: float,
                   clearance_m: float) -> bool:
    """Whether a sensed point lies within the clearance of the route still ahead of (x, y)."""
    if not len(points) or len(route) < 2:
        return False
    line = LineString(route)
    along = line.project(shapely.Point(x, y))
    rest = shapely.ops.substring(line, along, line.length) if along < line.length - 1e-6 else shapely.Point(route[-1])
    return bool(np.min(shapely.distance(shapely.points(points), rest)) < clearance_m)


class _Robot:
    """The robot in the scene: pose, wheel commands, physics steps with contact onsets counted."""

    def __init__(self, scene: Scene, spec: RobotSpec, x: float, y: float, yaw: float) -> None:
        self.client = scene.client
        self.spec = spec
        self.body = scene.spawn_robot(spec, x, y, yaw)
        self.floor = {uid for uid, layer in scene.body_layer.items() if layer == FLOOR_LAYER}
        self.touching: set[int] = set()
        self.collisions = 0
        self.command(0.0, 0.0)
        scene.set_control_substeps(1)
        for _ in range(int(math.ceil(SETTLE_S / scene.dt))):
            p.stepSimulation(physicsClientId=self.client)

    def pose(self) -> tuple[float, float, float, float, float]:
        """x, y, yaw, forward speed, yaw rate."""
        (x, y, _z), (qx, qy, qz, qw) = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        (vx, vy, _), (_, _, wz) = p.getBaseVelocity(self.body, physicsClientId=self.client)
        yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        return x, y, yaw, vx * math.cos(yaw) + vy * math.sin(yaw), wz

    def command(self, v: float, omega: float) -> None:
        half, inv_r = self.spec.track_m / 2, 1.0 / self.spec.wheel_radius_m
        p.setJointMotorControlArray(self.body, list(WHEEL_JOINTS), p.VELOCITY_CONTROL,
                                    targetVelocities=[(v - omega * half) * inv_r, (v + omega * half) * inv_r],
                                    forces=[self.spec.wheel_torque_limit_nm] * 2, physicsClientId=self.client)

    def step(self, substeps: int) -> None:
        for _ in range(substeps):
            p.stepSimulation(physicsClientId=self.client)
            now = {int(c[2]) for c in p.getContactPoints(bodyA=self.body, physicsClientId=self.client)
                   if int(c[2]) not in self.floor and c[8] <= CONTACT_DISTANCE_M}
            self.collisions += len(now - self.touching)
            self.touching = now


@dataclass
class _State:
    """What the loop carries between ticks."""

    route: NDArray[np.float64]
    follower: PathFollower | TimedFollower
    sensed: list[NDArray[np.float64]] = field(default_factory=list)
    detected_s: float | None = None
    next_scan_s: float = 0.0
    dropped: dict[int, float] = field(default_factory=dict)  # obstacle index -> the sim time it was dropped
    replans: list[Replan] = field(default_factory=list)
    timed: TimedRoute | None = None  # the route followed, when it is a timed route (``route`` is its path)


def _sensed(state: _State) -> NDArray[np.float64]:
    return np.vstack(state.sensed) if state.sensed else np.zeros((0, 2))


def _rest_from_rest_s(timed: TimedRoute, index: int, robot: RobotSpec) -> float:
    """The profile time (s) of ``timed`` from rest at its sample ``index`` to the goal: the profile's speeds capped
    by accelerating at ``a_max`` from that sample (the backward and speed limits of the rest are the profile's
    own), plus the rotations in place still ahead (:func:`planner.timed.spin_time`)."""
    prof = timed.profile
    spins = sum(spin_time(float(turn), robot.omega_max, robot.alpha_max)
                for after, turn in zip(prof.spin_index.tolist(), prof.spin_turn.tolist()) if after >= index)
    if len(prof.samples) - index < 2:
        return float(spins)
    s = prof.samples[index:, 0]
    v = np.minimum(prof.speed[index:], np.sqrt(2 * robot.a_max * np.maximum(s - s[0], 0.0)))
    mean = 0.5 * (v[:-1] + v[1:])
    return float(np.sum(np.where(mean > 1e-12, np.diff(s) / np.maximum(mean, 1e-12), 0.0))) + float(spins)


def _old_rest_s(state: _State, x: float, y: float, yaw: float, robot: RobotSpec, reach_m: float) -> float:
    """The estimate (s) of the route being followed from rest at ``(x, y)`` (see :attr:`Replan.added_route_s`)."""
    if state.timed is not None and isinstance(state.follower, TimedFollower):
        samples = state.timed.profile.samples
        if not len(samples):
            return 0.0
        first = min(int(state.follower.index), len(samples) - 1)  # where the follower was when the robot braked
        ahead = np.flatnonzero(samples[first:, 0] <= samples[first, 0] + reach_m) + first
        index = int(ahead[np.argmin(np.hypot(samples[ahead, 1] - x, samples[ahead, 2] - y))])
        return _rest_from_rest_s(state.timed, index, robot)
    line = LineString(state.route)
    along = line.project(shapely.Point(x, y))
    rest = [(x, y)] + [tuple(q) for q, s in zip(state.route, [line.project(shapely.Point(q)) for q in state.route])
                       if s > along + 1e-6]
    return kinematic_time_estimate(np.asarray(rest), robot, start_heading_rad=yaw) if len(rest) >= 2 else 0.0


def _braking_turn(state: _State, x: float, y: float, yaw: float, v: float, tick: float) -> float:
    """The yaw rate while braking, rad/s: the follower's steering while it drives along the path (a robot braking on
    an arc stays on the arc instead of running straight off it towards the obstacles beside it), 0 otherwise (it
    never starts a rotation in place while braking)."""
    if state.follower.phase is not Phase.DRIVE:
        return 0.0
    _v, omega = state.follower.command(x, y, yaw, v, tick)
    return float(omega) if state.follower.phase is Phase.DRIVE else 0.0


def _follower(route: NDArray[np.float64], timed: TimedRoute | None, robot: RobotSpec, params: FollowerParams,
              yaw: float, tolerance: float) -> PathFollower | TimedFollower:
    """The follower of a route as :func:`twin.sim.simulate` makes it: a timed route's or the polyline's."""
    if timed is not None:
        return TimedFollower(timed, robot, position_tolerance_m=tolerance)
    return PathFollower(route, robot, params, start_yaw=yaw, position_tolerance_m=tolerance)


def _replan(state: _State, t: float, pose: tuple[float, float, float], replan: Replanner, robot: RobotSpec,
            params: FollowerParams, tolerance: float, reach_m: float) -> bool:
    """Call the planner from the standing pose; record it; follow the new route (False: no route)."""
    import time

    points = _sensed(state)
    x, y, yaw = pose
    t0 = time.perf_counter()
    new = replan(pose, points)
    planning = time.perf_counter() - t0
    timed = new if isinstance(new, TimedRoute) else None
    if timed is not None:
        route = np.asarray(timed.path_xy, dtype=np.float64).reshape(-1, 2)
    else:
        route = np.zeros((0, 2)) if new is None else clean_waypoints(np.asarray(new, dtype=np.float64))
    old_s = _old_rest_s(state, x, y, yaw, robot, reach_m)
    new_s = None if len(route) < 2 else float(timed.profile_time_s) if timed is not None else \
        kinematic_time_estimate(route, robot, start_heading_rad=yaw)
    lo, hi = points.min(axis=0), points.max(axis=0)
    state.replans.append(Replan(
        time_s=t, detected_s=float(state.detected_s if state.detected_s is not None else t), pose=(x, y, yaw),
        sensed_box=(float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])),
        route=tuple((float(a), float(b)) for a, b in route), braking_s=t - float(state.detected_s or t),
        added_route_s=None if new_s is None else float(new_s - old_s), planning_s=planning,
        stop_distance_m=float(np.min(np.hypot(points[:, 0] - x, points[:, 1] - y))), timed=timed is not None))
    state.detected_s = None
    if len(route) < 2:
        return False
    state.route, state.timed = route, timed
    state.follower = _follower(route, timed, robot, params, yaw, tolerance)
    return True


def drive_with_replanning(
    layout: Layout,
    route_xy: object,
    replan: Replanner,
    *,
    obstacles: Sequence[AppearingObstacle] = (),
    clearance_m: float,
    robot: RobotSpec | None = None,
    sensor: RangeSensor = RangeSensor(),
    dt: float = 1 / 240,
    control_hz: float = 60.0,
    max_time_s: float = 600.0,
    start_heading_rad: float | None = None,
    follower: FollowerParams | None = None,
    position_tolerance_m: float = 0.10,
    timed: TimedRoute | None = None,
) -> ReplanRun:
    """Drive ``route_xy`` in a fresh scene of ``layout``; boxes appear; the robot senses, stops and re-plans.

    ``clearance_m`` is the travel clearance of the planning grid: a new point within it of the path ahead stops
    the robot. ``replan`` gets the standing pose and every new point sensed so far and returns the route from the
    pose (or None): a polyline or a timed route. ``timed``: drive this timed route first (as :func:`twin.sim.simulate`
    drives it with ``timed=``: from its own path's start, :class:`~twin.controller.TimedFollower`, its final
    rotation included) instead of following ``route_xy``. Without obstacles the run is the one
    :func:`twin.sim.simulate` drives with the same arguments.

    Raises
    ------
    ConfigError
        A sensor too short-sighted to stop in time (:func:`check_sensor`); a timed route that does not move.
    """
    spec = robot or RobotSpec()
    params = follower or FollowerParams()
    check_sensor(sensor, spec, clearance_m)
    if timed is not None:  # as simulate: the timed route's own path (its start and first heading)
        route = np.asarray(timed.path_xy, dtype=np.float64).reshape(-1, 2)
        if len(route) < 2:
            raise ConfigError("drive_with_replanning: the timed route does not move (no path to drive)")
    else:
        route = clean_waypoints(route_xy)
    start_yaw = float(start_heading_rad) if start_heading_rad is not None else math.atan2(
        route[1, 1] - route[0, 1], route[1, 0] - route[0, 0])
    substeps = max(1, int(round(1.0 / (control_hz * dt))))
    tick = substeps * dt
    reach = sensor.range_m  # the robot stops within its sensor's range (check_sensor)
    rows: list[tuple[float, float, float, float, float, float]] = []
    reason = "timeout"
    with Scene(layout, dt=dt) as scene:
        bot = _Robot(scene, spec, float(route[0, 0]), float(route[0, 1]), start_yaw)
        state = _State(route, _follower(route, timed, spec, params, start_yaw, position_tolerance_m), timed=timed)
        t = 0.0
        for k in range(int(max_time_s / tick) + 1):
            t = k * tick
            x, y, yaw, v, wz = bot.pose()
            rows.append((t, x, y, yaw, v, wz))
            landed = False
            for i, obstacle in enumerate(obstacles):
                if i not in state.dropped and t >= obstacle.t_s:
                    _drop(bot.client, obstacle)
                    state.dropped[i] = t
                    landed = landed or _on_the_robot(obstacle, x, y, yaw, spec)
            if landed:  # the robot cannot drive out from under it: the run ends here, not at max_time_s
                reason = ON_THE_ROBOT
                break
            if t >= state.next_scan_s - 1e-9:
                state.next_scan_s += 1.0 / sensor.rate_hz
                new = _new_points(scan(bot.client, sensor, spec, x, y, yaw), layout.obstacles)
                if len(new):
                    state.sensed.append(new)
                    if state.detected_s is None and _ahead_blocked(new, state.route, x, y, clearance_m - 0.01):
                        state.detected_s = t
            if state.detected_s is not None:  # braking at a_max to a standstill along the path, then re-plan
                if abs(v) < STANDSTILL and abs(wz) < STANDSTILL:
                    if len(state.replans) >= MAX_REPLANS:
                        reason = "too many re-plans"
                        break
                    if not _replan(state, t, (x, y, yaw), replan, spec, params, position_tolerance_m, reach):
                        reason = "no route"
                        break
                    continue
                bot.command(math.copysign(max(0.0, abs(v) - spec.a_max * tick), v), _braking_turn(state, x, y, yaw,
                                                                                                   v, tick))
                bot.step(substeps)
                continue
            v_cmd, omega_cmd = state.follower.command(x, y, yaw, v, tick)
            if state.follower.phase is Phase.ARRIVED:
                reason = "reached"
                break
            bot.command(v_cmd, omega_cmd)
            bot.step(substeps)
        collisions = bot.collisions
    trajectory = np.asarray(rows, dtype=np.float64).reshape(-1, 6)
    return _finish(layout, obstacles, spec, sensor, reason, t, trajectory, route, state, collisions, timed is not None)


def run_clearance(layout: Layout, obstacles: Sequence[AppearingObstacle], dropped_at: dict[int, float],
                  trajectory: NDArray[np.float64], robot: RobotSpec) -> float:
    """The run's least footprint clearance (m): to the drawing's obstacles at every trajectory sample, and to each
    dropped box (``dropped_at``: obstacle index -> the sim time it appeared) at the samples from that time on (a
    box is not there before it is dropped: a spot the robot passed before is no closeness)."""
    if not len(trajectory):
        return math.inf
    clearance = float(min_clearance(layout, trajectory, robot))
    for i, t_drop in sorted(dropped_at.items()):
        rows = trajectory[trajectory[:, 0] >= t_drop]
        if len(rows):
            box = shapely.box(*obstacles[i].rect)
            clearance = min(clearance, float(np.min(shapely.distance(footprint_polygons(rows, robot), box))))
    return clearance


def _finish(layout: Layout, obstacles: Sequence[AppearingObstacle], spec: RobotSpec, sensor: RangeSensor,
            reason: str, t: float, trajectory: NDArray[np.float64], route: NDArray[np.float64], state: _State,
            collisions: int, original_timed: bool) -> ReplanRun:
    """The run's record, with the footprint clearance of :func:`run_clearance`."""
    return ReplanRun(
        reached=reason == "reached", reason=reason, time_s=float(t), trajectory=trajectory, original_route=route,
        final_route=state.route, replans=tuple(state.replans), obstacles=tuple(obstacles),
        sensed_xy=_sensed(state), collisions=collisions,
        min_clearance_m=run_clearance(layout, obstacles, state.dropped, trajectory, spec), sensor=sensor,
        original_timed=original_timed, final_timed=state.timed is not None)
