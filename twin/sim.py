"""Run the robot along a path in the PyBullet twin: :func:`simulate`.

With one small robot almost all of the run is ``stepSimulation`` plus the Python round trip per call
(``benchmarks/bench_twin.py`` measures it). The loop therefore

* runs the controller at ``control_hz`` (default 60 Hz) while the physics integrates at ``dt`` (one
  ``stepSimulation`` per physics step, so that contacts can be read after every step);
* uses 10 solver iterations instead of Bullet's 50 (a rigid robot on a floor converges in a few);
* keeps the robot to 5 links with primitive shapes (box body, implicit-cylinder wheels, sphere casters on fixed
  joints);
* samples the trajectory at the control rate and computes the clearance afterwards with the compiled exact
  distance kernel (:meth:`planner.body.ObstacleIndex.polyline_distances`: GEOS's arithmetic operation for operation,
  so the values are shapely's);
* reads the contacts only in the control ticks where the robot may touch an obstacle (:class:`ContactGuard`).

Contacts are read after EVERY physics step of a tick in which the robot may come within :data:`CONTACT_GUARD_M` of
an obstacle (``getContactPoints`` of the robot), so a contact shorter than the control period cannot be missed;
outside those ticks no contact can begin (:class:`ContactGuard` bounds the robot's tilt and its motion in the tick).
A contact with an obstacle body is recorded as a :class:`~twin.types.Collision` when it begins. The body clearance
(exact footprint rectangle to obstacle polygons) is computed for every trajectory sample
(:attr:`~twin.types.SimResult.clearance_trace`, :attr:`~twin.types.SimResult.min_clearance_at`).

The follower drives the given path as :func:`planner.body.driven_route` makes it: grid staircases straightened (no
chord closer to the obstacles than the steps it replaces) and turns without room for the body moved to where it
has room, see :class:`~twin.controller.FollowerParams`.

Budget: ``dt`` must lie in ``[1e-4, 0.05]`` s and ``max_time_s / dt`` must not exceed :data:`MAX_PHYSICS_STEPS`, so
that no run can hang; both are refused up front with a message naming the parameter.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray
import shapely

from cad_import.layout import Layout
from basis.checks import check_finite
from basis.errors import ConfigError
from planner.body import ObstacleIndex, driven_route
from twin._bullet import p
from twin._clearance import footprint_distance, points_to_polyline
from twin.controller import FollowerParams, PathFollower, Phase, TimedFollower, clean_waypoints
from twin.robot import WHEEL_JOINTS
from twin.scene import FLOOR_LAYER, Scene, SceneRepresentation
from twin.types import ClearanceSample, Collision, RobotSpec, SimResult, SimulationError, StopReason

SETTLE_S = 0.25  # sim seconds with the wheels held still before the clock starts (the robot lands on its wheels)
CONTACT_DISTANCE_M = 1e-3  # a manifold point closer than this counts as touching
#: contacts are read in a control tick only when the robot may come this close (m) to an obstacle in it
#: (:class:`ContactGuard`): far above what one tick adds beyond its start velocity (a 60 Hz tick at 10 m/s^2: 1.4 mm)
CONTACT_GUARD_M = 0.05
#: allowed physics time step, seconds
DT_RANGE_S = (1e-4, 0.05)
#: the most physics steps one run may take (``max_time_s / dt``); 2e6 steps of a small robot are ~1 min of wall time
MAX_PHYSICS_STEPS = 2_000_000


class LayeredObstacles:
    """The layout's obstacle polygons with their layer names, in one :class:`planner.body.ObstacleIndex`."""

    def __init__(self, layout: Layout) -> None:
        polygons: list[Any] = []
        layers: list[str] = []
        for layer in sorted(layout.obstacles_by_layer):
            parts = [g for g in shapely.get_parts(layout.obstacles_by_layer[layer]) if not g.is_empty]
            polygons.extend(parts)
            layers.extend([layer] * len(parts))
        self.layers = tuple(layers)
        self.index = ObstacleIndex(shapely.GeometryCollection(polygons) if polygons else None)

    def clearance(self, trajectory: NDArray[np.float64], robot: RobotSpec) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Body clearance (m) at every trajectory sample and the index of the nearest polygon (-1: none)."""
        if len(trajectory) == 0:
            return np.zeros(0), np.zeros(0, dtype=np.int64)
        return self.index.nearest(footprint_polygons(trajectory, robot))

    def least_clearance(self, trajectory: NDArray[np.float64], robot: RobotSpec) -> tuple[NDArray[np.float64], str]:
        """The distances of :meth:`clearance` (compiled: the same values, GEOS's arithmetic operation for operation,
        :meth:`planner.body_turns.ObstacleIndex.polyline_distances`) and the layer of the polygon nearest the
        footprint where the distance is least (:meth:`clearance` of that one sample; ``""``: none)."""
        if len(trajectory) == 0:
            return np.zeros(0), ""
        distances = self.index.polyline_distances(footprint_rings(trajectory, robot), closed=True)
        i = int(np.argmin(distances))
        _, nearest = self.clearance(trajectory[i : i + 1], robot)
        return distances, self.layers[int(nearest[0])] if nearest[0] >= 0 else ""


def footprint_polygons(trajectory: np.ndarray[Any, Any], robot: RobotSpec) -> np.ndarray[Any, Any]:
    """Footprint rectangles of the robot at trajectory samples.

    Parameters
    ----------
    trajectory : ndarray, shape (n, >=4)
        Columns t, x, y, yaw (s, m, m, rad).
    robot : RobotSpec
        Footprint ``length_m`` x ``width_m`` centred on the axle midpoint.

    Returns
    -------
    ndarray of shapely Polygons, shape (n,)
    """
    return np.asarray(shapely.polygons(footprint_rings(trajectory, robot)), dtype=object)


def footprint_rings(trajectory: np.ndarray[Any, Any], robot: RobotSpec) -> NDArray[np.float64]:
    """The closed corner rings ``(n, 5, 2)`` of :func:`footprint_polygons` (metres; the same coordinates)."""
    hl, hw = robot.length_m / 2, robot.width_m / 2
    corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw], [hl, hw]])
    yaw = trajectory[:, 3]
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    xs = trajectory[:, 1:2] + c * corners[:, 0] - s * corners[:, 1]
    ys = trajectory[:, 2:3] + s * corners[:, 0] + c * corners[:, 1]
    return np.stack([xs, ys], axis=-1)


def min_clearance(layout: Layout, trajectory: np.ndarray[Any, Any], robot: RobotSpec) -> float:
    """Smallest distance (m) from the footprint at any trajectory sample to any obstacle polygon (0 if overlapping).

    Exact (shapely): the distance to the union of polygons is 0 where a footprint intersects one, otherwise the
    distance to the nearest boundary edge. Boundaries are split into single edges in an STRtree, so each query only
    measures a few nearby edges instead of whole 1024-vertex circles or the perimeter wall ring.
    """
    distances, _ = LayeredObstacles(layout).clearance(np.asarray(trajectory, dtype=float), robot)
    return float(distances.min()) if len(distances) else math.inf


def max_cross_track(points: np.ndarray[Any, Any], trajectory: np.ndarray[Any, Any]) -> float:
    """Largest distance (m) of the robot centre at any sample from the planned polyline (what
    ``shapely.distance`` of the points and the LineString gives, compiled: :func:`twin._clearance.points_to_polyline`)."""
    if len(trajectory) == 0:
        return 0.0
    line = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    centres = np.ascontiguousarray(np.asarray(trajectory, dtype=np.float64)[:, 1:3])
    return float(points_to_polyline(centres, line).max())


def _number(value: object, name: str, **rules: Any) -> float:
    """:func:`basis.checks.check_finite` raising :class:`SimulationError` (the twin's parameter error)."""
    try:
        return check_finite(value, name, **rules)
    except ConfigError as error:
        raise SimulationError(str(error)) from None


def _check_inside_drawing(points: np.ndarray[Any, Any], bounds: tuple[float, float, float, float], margin_m: object) -> None:
    """Raise SimulationError naming the first of the ``(n, 2)`` waypoints outside ``bounds`` grown by ``margin_m``."""
    if not (isinstance(margin_m, (int, float)) and not isinstance(margin_m, bool) and margin_m >= 0):
        raise SimulationError(f"bounds_margin_m must be a non-negative number of metres, got {margin_m!r}")
    minx, miny, maxx, maxy = bounds
    if not all(math.isfinite(v) for v in bounds) or math.isinf(margin_m):
        return  # an empty drawing has no bounds to check against
    outside = np.flatnonzero((points[:, 0] < minx - margin_m) | (points[:, 0] > maxx + margin_m)
                             | (points[:, 1] < miny - margin_m) | (points[:, 1] > maxy + margin_m))
    if len(outside):
        i = int(outside[0])
        raise SimulationError(
            f"waypoints_xy[{i}] = ({points[i, 0]:.6g}, {points[i, 1]:.6g}) m lies outside the drawing: layout bounds "
            f"x {minx:.6g}..{maxx:.6g}, y {miny:.6g}..{maxy:.6g} m (+/- {margin_m:g} m); {len(outside)} of "
            f"{len(points)} waypoints are outside (wrong units or offset?)"
        )


# long function: over 80 lines only through its docstring (59 lines of code)
def simulate(
    layout: Layout,
    waypoints_xy: object,
    robot: RobotSpec | None = None,
    dt: float = 1 / 240,
    max_time_s: float = 600.0,
    *,
    start_heading_rad: float | None = None,
    heights: Mapping[str, float] | None = None,
    position_tolerance_m: float = 0.10,
    scene: Scene | None = None,
    control_hz: float = 60.0,
    stuck_after_s: float = 10.0,
    follower: FollowerParams | None = None,
    representation: SceneRepresentation | str = SceneRepresentation.TRIMESH,
    bounds_margin_m: float = 1.0,
    timed: Any = None,
) -> SimResult:
    """Drive the robot along ``waypoints_xy`` through the layout in a headless, deterministic PyBullet run.

    Parameters
    ----------
    layout : Layout
        The warehouse, metres.
    waypoints_xy : array-like, shape (n, 2)
        The path (smoothed or raw), metres; the robot starts on the first point, the goal is the last.
    robot : RobotSpec, optional
        The robot (default ``RobotSpec()``).
    dt : float
        Physics time step, seconds, within :data:`DT_RANGE_S`.
    max_time_s : float
        Sim-time limit, seconds (reason ``"timeout"``); ``max_time_s / dt`` must not exceed
        :data:`MAX_PHYSICS_STEPS`.
    start_heading_rad : float, optional
        Initial heading, radians; ``None`` = facing the first segment (no initial turn). A dock's heading goes here.
    heights : Mapping[str, float], optional
        Extrusion height per obstacle kind, metres (ignored when ``scene`` is given).
    position_tolerance_m : float
        Goal tolerance, metres.
    scene : Scene, optional
        A built scene of this layout to reuse (its ``dt`` must equal ``dt``); it is left open. Without one, a scene
        is built and closed here.
    control_hz : float
        Controller and trajectory-sampling rate, Hz (>= 20; rounded to a whole number of physics steps).
    stuck_after_s : float
        No progress along the path for this many sim seconds ends the run with reason ``"stuck"``.
    follower : FollowerParams, optional
        Controller tuning.
    representation : {"trimesh", "convex"}
        Static-body representation when the scene is built here.
    bounds_margin_m : float
        Every waypoint must lie within ``layout.bounds`` grown by this much, metres (default 1 m); a path outside
        the drawing is a mistake (wrong units or offset), not a run. ``math.inf`` turns the check off.
    timed : planner.timed.TimedRoute, optional
        Drive this timed route (its arcs, rotations and speed profile, :class:`twin.controller.TimedFollower`)
        instead of following ``waypoints_xy`` (which then only gives the start and the bounds check).

    Returns
    -------
    SimResult

    Raises
    ------
    SimulationError
        For bad waypoints (not an ``(n, 2)`` array of finite metres with ``n >= 2``, or outside the drawing) or
        parameters (``dt`` outside its range, a run over the step budget; also a ``ValueError``).

    Notes
    -----
    The run is deterministic: it has no random inputs, the same arguments give the same result.
    """
    spec = robot or RobotSpec()
    params = follower or FollowerParams()
    points = clean_waypoints(waypoints_xy)
    for name, value in (("max_time_s", max_time_s), ("position_tolerance_m", position_tolerance_m),
                        ("stuck_after_s", stuck_after_s), ("control_hz", control_hz)):
        _number(value, name, positive=True)
    low, high = DT_RANGE_S
    _number(dt, "dt", minimum=low, maximum=high, unit="s")
    steps = max_time_s / dt
    if steps > MAX_PHYSICS_STEPS:
        raise SimulationError(
            f"max_time_s / dt = {max_time_s:g} s / {dt:g} s = {steps:,.0f} physics steps is over the budget of "
            f"{MAX_PHYSICS_STEPS:,} steps: use a larger dt or a shorter max_time_s"
        )
    substeps = max(1, int(round(1.0 / (control_hz * dt))))
    if substeps * dt > 1 / 20 + 1e-12:
        raise SimulationError(f"control_hz={control_hz!r} gives a trajectory slower than 20 Hz at dt={dt!r}")

    own_scene = scene is None
    if scene is not None:
        if scene.closed:
            raise ConfigError("scene is closed")
        if abs(scene.dt - dt) > 1e-15:
            raise ConfigError(f"scene was built with dt={scene.dt!r}, simulate got dt={dt!r}")
        if scene.layout is not layout and scene.layout != layout:
            raise ConfigError("scene was built from a different layout than the one passed to simulate")
    _check_inside_drawing(np.asarray(waypoints_xy, dtype=float), layout.bounds, bounds_margin_m)
    obstacles = LayeredObstacles(layout)
    if timed is not None:  # issue 19 seam: the timed route's own path, no driven_route of the waypoints
        points = np.asarray(timed.path_xy, dtype=float)
    elif params.straighten_tolerance_m > 0 or params.turn_room_m > 0:
        points = clean_waypoints(driven_route(
            points, None, length_m=spec.length_m, width_m=spec.width_m, room_m=params.turn_room_m,
            start_heading_rad=start_heading_rad, index=obstacles.index, tolerance_m=params.straighten_tolerance_m,
            slack_m=params.straighten_slack_m))
    active = scene if scene is not None else Scene(layout, heights=heights, dt=dt, representation=representation)
    try:
        return _run(active, obstacles, points, spec, params, dt, substeps, max_time_s, start_heading_rad,
                    position_tolerance_m, stuck_after_s, timed)
    finally:
        if own_scene:
            active.close()
        else:
            active.remove_robot()


class ContactGuard:
    """Whether the robot may touch an obstacle in the next control tick: the run loop reads the contacts after every
    physics step of a tick only then (outside the tick they cannot begin, so the run records the same collisions).

    The robot's collision shapes lie inside its footprint prism (the body box is the footprint; wheels and casters
    are inside it, :class:`~twin.types.RobotSpec` checks the wheels fit), and a contact is a manifold point closer
    than :data:`CONTACT_DISTANCE_M`. At the tick's start pose the footprint rectangle (from the base's x, y, yaw:
    the base inertial frame sits on the axle midpoint's vertical) is ``d`` from the obstacles (exact, compiled:
    :func:`twin._clearance.footprint_distance`); a point of the robot is off that rectangle's prism by at most
    ``r (|roll| + |pitch|)`` (``r``: the robot's reach from its base frame) and moves in the tick by at most
    ``T (|v| + r |omega|)`` at the tick's start velocity, plus what the motors' accelerations and a push can add
    in one tick, covered by :data:`CONTACT_GUARD_M`. A contact is possible only when ``d`` minus both is below
    :data:`CONTACT_GUARD_M`. ``d`` is measured again only when its lower bound from the last measured pose (that
    distance less the footprint's displacement since, ``|dxy| + r_xy |dyaw|``) no longer decides.
    """

    __slots__ = ("_arrays", "_half_length", "_half_width", "_corner", "_reach", "_tick", "_anchor")

    def __init__(self, index: ObstacleIndex, robot: RobotSpec, tick_s: float) -> None:
        self._arrays = None if index.empty else index._kernel_arrays()
        self._half_length, self._half_width = robot.length_m / 2, robot.width_m / 2
        self._corner = math.hypot(self._half_length, self._half_width)
        height = robot.ground_clearance_m + robot.body_height_m + robot.wheel_radius_m
        self._reach = math.sqrt(self._corner**2 + height**2)
        self._tick = tick_s
        self._anchor = (math.nan, math.nan, math.nan, -math.inf)  # x, y, yaw of the last measured pose, distance

    def far(self, x: float, y: float, yaw: float, quaternion: tuple[float, float, float, float],
            velocity: tuple[float, float, float], spin: tuple[float, float, float]) -> bool:
        """True when no obstacle contact can begin in the tick starting at this state (see the class)."""
        if self._arrays is None:
            return True
        # tilt: |roll| + |pitch| <= 2 theta (theta the body z axis's tilt, sin(theta / 2) = |(qx, qy)|), and
        # theta <= pi |(qx, qy)| <= pi (|qx| + |qy|); |v| <= |vx| + |vy| + |vz|, likewise |omega|
        need = CONTACT_GUARD_M + self._reach * 2 * math.pi * (abs(quaternion[0]) + abs(quaternion[1])) + self._tick * (
            abs(velocity[0]) + abs(velocity[1]) + abs(velocity[2])
            + self._reach * (abs(spin[0]) + abs(spin[1]) + abs(spin[2])))
        ax, ay, ayaw, distance = self._anchor
        moved = math.hypot(x - ax, y - ay) + self._corner * abs(yaw - ayaw)  # unwrapped: never less than the turn
        if distance - moved > need:  # (nan before the first measurement: never)
            return True
        distance = float(footprint_distance(x, y, yaw, self._half_length, self._half_width, *self._arrays))
        self._anchor = (x, y, yaw, distance)
        return distance > need


def _spawn_and_settle(scene: Scene, spec: RobotSpec, points: np.ndarray[Any, Any], start_yaw: float,
                      dt: float) -> tuple[int, list[int], list[float]]:
    """The robot at the path's start, wheels held, settled on the floor: its body id, wheel joints and torques."""
    c = scene.client
    body = scene.spawn_robot(spec, float(points[0, 0]), float(points[0, 1]), start_yaw)
    joints = list(WHEEL_JOINTS)
    forces = [spec.wheel_torque_limit_nm] * 2
    p.setJointMotorControlArray(body, joints, p.VELOCITY_CONTROL, targetVelocities=[0.0, 0.0], forces=forces,
                                physicsClientId=c)
    scene.set_control_substeps(1)  # one physics step per stepSimulation: contacts are read after each
    for _ in range(int(math.ceil(SETTLE_S / dt))):
        p.stepSimulation(physicsClientId=c)
    return body, joints, forces


def _run(
    scene: Scene,
    obstacles: LayeredObstacles,
    points: np.ndarray[Any, Any],
    spec: RobotSpec,
    params: FollowerParams,
    dt: float,
    substeps: int,
    max_time_s: float,
    start_heading_rad: float | None,
    tolerance: float,
    stuck_after_s: float,
    timed: Any = None,
) -> SimResult:
    c = scene.client
    first_heading = math.atan2(points[1, 1] - points[0, 1], points[1, 0] - points[0, 0])
    start_yaw = first_heading if start_heading_rad is None else float(start_heading_rad)
    body, joints, forces = _spawn_and_settle(scene, spec, points, start_yaw, dt)
    tick = substeps * dt

    follower: PathFollower | TimedFollower = (
        PathFollower(points, spec, params, start_yaw=start_yaw, position_tolerance_m=tolerance) if timed is None
        else TimedFollower(timed, spec, position_tolerance_m=tolerance))
    body_layer = dict(scene.body_layer)
    guard = ContactGuard(obstacles.index, spec, tick)
    half_track = spec.track_m / 2
    inv_r = 1.0 / spec.wheel_radius_m
    rows: list[tuple[float, float, float, float, float, float]] = []
    collisions: list[Collision] = []
    touching: set[str] = set()
    reason = StopReason.TIMEOUT
    best_progress, last_progress_t = -1.0, 0.0
    rotating_since_error = math.inf
    t = 0.0
    n_ticks = int(math.floor(max_time_s / tick + 1e-9))
    get_pose, get_vel, get_contacts = p.getBasePositionAndOrientation, p.getBaseVelocity, p.getContactPoints
    motor, step = p.setJointMotorControlArray, p.stepSimulation
    velocity_control = p.VELOCITY_CONTROL
    for k in range(n_ticks + 1):
        t = k * tick
        (x, y, z), (qx, qy, qz, qw) = get_pose(body, physicsClientId=c)
        velocity, spin = get_vel(body, physicsClientId=c)
        vx, vy, wz = velocity[0], velocity[1], spin[2]
        yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        v = vx * math.cos(yaw) + vy * math.sin(yaw)
        if not all(map(math.isfinite, (x, y, z, yaw, v, wz))) or z < -1.0 or z > 5.0:
            reason = StopReason.NAN
            break
        rows.append((t, x, y, yaw, v, wz))

        v_cmd, omega_cmd = follower.command(x, y, yaw, v, tick)
        if follower.phase is Phase.ARRIVED:
            reason = StopReason.REACHED
            break
        # watchdog: progress is arc length gained along the path, or a rotation in place closing in on its heading
        progress = follower.progress_m + 1e-3 * follower.segment
        if follower.phase is Phase.ROTATE:
            error = abs(follower.heading_error(yaw))
            if error < rotating_since_error - 0.05:
                rotating_since_error = error
                last_progress_t = t
        else:
            rotating_since_error = math.inf
        if progress > best_progress + 0.02:
            best_progress, last_progress_t = progress, t
        elif t - last_progress_t >= stuck_after_s:
            reason = StopReason.STUCK
            break
        if k == n_ticks:
            break
        left = (v_cmd - omega_cmd * half_track) * inv_r
        right = (v_cmd + omega_cmd * half_track) * inv_r
        motor(body, joints, velocity_control, targetVelocities=[left, right], forces=forces, physicsClientId=c)
        if not touching and guard.far(x, y, yaw, (qx, qy, qz, qw), velocity, spin):
            for sub in range(substeps):
                step(physicsClientId=c)
            continue
        for sub in range(substeps):
            step(physicsClientId=c)
            contacts = get_contacts(bodyA=body, physicsClientId=c)
            if contacts or touching:
                touching = _read_contacts(contacts, body_layer, touching, collisions, t + (sub + 1) * dt)

    return _result(rows, obstacles, spec, points, collisions, reason, t, dt)


def _read_contacts(contacts: Any, body_layer: Mapping[int, str], touching: set[str], collisions: list[Collision],
                   t: float) -> set[str]:
    """The layers the robot touches after a physics step; a contact with a layer not touched before is a
    collision (appended)."""
    now_touching: set[str] = set()
    for contact in contacts:
        layer = body_layer.get(contact[2])
        if layer is None or layer == FLOOR_LAYER or contact[8] > CONTACT_DISTANCE_M:
            continue
        if layer not in now_touching and layer not in touching:
            collisions.append(Collision(t, float(contact[6][0]), float(contact[6][1]), layer))
        now_touching.add(layer)
    return now_touching


def _result(rows: list[tuple[float, float, float, float, float, float]], obstacles: LayeredObstacles,
            spec: RobotSpec, points: np.ndarray, collisions: list[Collision], reason: StopReason, t: float,
            dt: float) -> SimResult:
    """The SimResult of a run: the trajectory, the footprint clearance at every sample and where it was least."""
    trajectory = np.asarray(rows, dtype=float).reshape(-1, 6)
    steps_xy = np.diff(trajectory[:, 1:3], axis=0)
    clearance, layer = obstacles.least_clearance(trajectory, spec)
    closest: ClearanceSample | None = None
    if len(clearance):
        i = int(np.argmin(clearance))
        closest = ClearanceSample(float(trajectory[i, 0]), float(trajectory[i, 1]), float(trajectory[i, 2]),
                                  float(trajectory[i, 3]), float(clearance[i]), layer)
    return SimResult(
        reached=reason is StopReason.REACHED,
        time_s=float(t),
        trajectory=trajectory,
        collisions=tuple(collisions),
        min_clearance_m=float(clearance.min()) if len(clearance) else math.inf,
        max_cross_track_m=max_cross_track(points, trajectory),
        distance_m=float(np.hypot(steps_xy[:, 0], steps_xy[:, 1]).sum()) if len(steps_xy) else 0.0,
        reason=reason,
        waypoints=points,
        dt=dt,
        clearance_trace=np.stack([trajectory[:, 0], clearance], axis=1) if len(clearance) else np.zeros((0, 2)),
        min_clearance_at=closest,
    )
