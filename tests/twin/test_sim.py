"""simulate(): reaching goals, limits, watchdogs, determinism, clearance and cross-track figures, narrow gaps."""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, box

from cad_import.layout import Layout
from firetwin.errors import ConfigError
from twin import RobotSpec, Scene, SimulationError, kinematic_time_estimate, simulate
from twin.controller import rotation_time


@pytest.fixture(scope="module")
def corridor() -> Layout:
    """Two long shelf rows with a 2.4 m corridor between them (y in -1.2..1.2) and a wall far to the east."""
    return Layout.from_polygons(
        {"SHELVES": box(-1, 1.2, 12, 2.0).union(box(-1, -2.0, 12, -1.2)), "WALLS": box(14, -3, 14.2, 3)}
    )


@pytest.fixture(scope="module")
def open_floor() -> Layout:
    """Two far-apart columns: the paths of the tests (within x, y in 0..10) are free, and inside the drawing."""
    return Layout.from_polygons({"COLUMNS": box(20, 20, 20.4, 20.4).union(box(-3, -3, -2.6, -2.6))})


def _footprint(x: float, y: float, yaw: float, spec: RobotSpec):
    hl, hw = spec.length_m / 2, spec.width_m / 2
    c, s = math.cos(yaw), math.sin(yaw)
    return shapely.Polygon([(x + c * a - s * b, y + s * a + c * b) for a, b in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))])


def test_straight_run_reaches_the_goal_within_limits(corridor):
    spec = RobotSpec()
    result = simulate(corridor, [(0.0, 0.0), (10.0, 0.0)])
    assert result.reached and result.reason == "reached" and result.collisions == ()
    traj = result.trajectory
    assert traj.shape[1] == 6 and np.all(np.diff(traj[:, 0]) > 0)
    assert np.max(np.diff(traj[:, 0])) <= 1 / 20 + 1e-9  # sampled at >= 20 Hz
    assert math.hypot(traj[-1, 1] - 10.0, traj[-1, 2]) <= 0.10
    assert result.time_s == pytest.approx(traj[-1, 0])
    assert np.max(traj[:, 4]) <= spec.v_max * 1.03
    assert np.max(np.abs(traj[:, 5])) <= spec.omega_max * 1.05
    # time: the trapezoidal profile, 10 m / v_max + v_max / a_max, give or take the settling at the goal
    assert result.time_s == pytest.approx(10.0 / spec.v_max + spec.v_max / spec.a_max, rel=0.05)
    assert result.distance_m == pytest.approx(10.0, abs=0.12)
    assert result.max_cross_track_m < 0.02


def test_figures_match_an_independent_shapely_computation(corridor):
    spec = RobotSpec()
    path = [(0.0, 0.0), (5.0, 0.0), (5.0, 0.8), (9.0, 0.8)]
    result = simulate(corridor, path)
    assert result.reached
    line = LineString(result.waypoints)  # cross-track is measured from the polyline the follower drove
    clearance, cross, per_sample = math.inf, 0.0, []
    for t, x, y, yaw, _, _ in result.trajectory:
        per_sample.append(_footprint(x, y, yaw, spec).distance(corridor.obstacles))
        clearance = min(clearance, per_sample[-1])
        cross = max(cross, Point(x, y).distance(line))
    assert result.min_clearance_m == pytest.approx(clearance, abs=1e-9)
    assert result.max_cross_track_m == pytest.approx(cross, abs=1e-9)
    assert np.allclose(result.clearance_trace[:, 1], per_sample, atol=1e-9)
    assert np.array_equal(result.clearance_trace[:, 0], result.trajectory[:, 0])
    closest = result.min_clearance_at
    assert closest is not None and closest.clearance_m == pytest.approx(clearance, abs=1e-9)
    row = result.trajectory[int(np.argmin(per_sample))]
    assert (closest.t_s, closest.x_m, closest.y_m, closest.yaw_rad) == tuple(row[:4])
    steps = np.diff(result.trajectory[:, 1:3], axis=0)
    assert result.distance_m == pytest.approx(np.hypot(steps[:, 0], steps[:, 1]).sum())


def test_right_angle_is_taken_by_rotating_in_place(open_floor):
    spec = RobotSpec()
    result = simulate(open_floor, [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)])
    assert result.reached
    traj = result.trajectory
    near_corner = np.hypot(traj[:, 1] - 4.0, traj[:, 2]) < 0.05
    turning = near_corner & (np.abs(traj[:, 5]) > 0.5)
    assert turning.any() and np.all(np.abs(traj[turning, 4]) < 0.05)  # yawing fast only while standing still
    assert np.max(np.abs(traj[:, 5])) <= spec.omega_max * 1.05
    assert result.max_cross_track_m < 0.05


def test_small_turn_is_taken_on_the_move(open_floor):
    result = simulate(open_floor, [(0.0, 0.0), (5.0, 0.0), (10.0, 0.5)])  # a 5.7 deg turn
    assert result.reached
    traj = result.trajectory
    near_vertex = np.hypot(traj[:, 1] - 5.0, traj[:, 2]) < 0.3
    assert np.min(traj[near_vertex, 4]) > 0.9  # no stop at the vertex


def test_start_heading_adds_a_rotation_in_place(open_floor):
    path = [(0.0, 0.0), (6.0, 0.0)]
    facing = simulate(open_floor, path)
    backwards = simulate(open_floor, path, start_heading_rad=math.pi)
    extra = backwards.time_s - facing.time_s
    assert extra == pytest.approx(rotation_time(math.pi, 1.0, 1.5), rel=0.15)
    assert backwards.trajectory[0, 3] == pytest.approx(math.pi, abs=0.02) or backwards.trajectory[0, 3] == pytest.approx(
        -math.pi, abs=0.02
    )


@pytest.mark.slow
def test_physics_time_agrees_with_the_kinematic_estimate(open_floor):
    path = [(0, 0), (3, 0), (3.5, 2), (8, 2.5), (8, 6), (2, 6)]
    result = simulate(open_floor, path, start_heading_rad=-math.pi / 2)
    estimate = kinematic_time_estimate(path, start_heading_rad=-math.pi / 2)
    assert result.reached
    assert result.time_s == pytest.approx(estimate, rel=0.15)


@pytest.mark.slow
def test_runs_are_deterministic_fresh_and_with_a_reused_scene(corridor):
    path = [(0.0, 0.0), (2.0, 0.0), (3.5, 0.9), (5.0, -0.5)]  # turns both ways; short: four runs of it
    first = simulate(corridor, path, start_heading_rad=0.3)
    second = simulate(corridor, path, start_heading_rad=0.3)
    np.testing.assert_array_equal(first.trajectory, second.trajectory)
    assert first.time_s == second.time_s and first.collisions == second.collisions
    with Scene(corridor) as scene:
        reused = [simulate(corridor, path, start_heading_rad=0.3, scene=scene) for _ in range(2)]
        assert not scene.closed
    np.testing.assert_array_equal(reused[0].trajectory, reused[1].trajectory)
    np.testing.assert_array_equal(reused[0].trajectory, first.trajectory)


def test_gap_narrower_than_the_robot_is_never_a_silent_success():
    wall = box(-0.1, -5, 0.1, 5).difference(box(-0.2, -0.25, 0.2, 0.25))  # a 0.50 m gap; the robot is 0.60 m wide
    layout = Layout.from_polygons({"WALLS": wall})
    # the wall alone spans x in -0.1..0.1: the run starts and ends 2.9 m beside it
    result = simulate(layout, [(-3.0, 0.0), (3.0, 0.0)], max_time_s=60, bounds_margin_m=3.0)
    assert not (result.reached and not result.collisions)
    assert result.collisions and {c.layer for c in result.collisions} == {"WALLS"}
    assert not result.reached and result.reason == "stuck"
    assert result.time_s < 60
    # a robot narrower than the gap passes the same wall cleanly
    small = RobotSpec(length_m=0.45, width_m=0.36, track_m=0.30, wheel_radius_m=0.08, mass_kg=20)
    passed = simulate(layout, [(-3.0, 0.0), (3.0, 0.0)], robot=small, max_time_s=60, bounds_margin_m=3.0)
    assert passed.reached and passed.collisions == ()


def test_time_limit_and_stuck_watchdogs(corridor):
    timed_out = simulate(corridor, [(0.0, 0.0), (10.0, 0.0)], max_time_s=2.0)
    assert timed_out.reason == "timeout" and not timed_out.reached
    assert timed_out.time_s == pytest.approx(2.0, abs=0.02)
    # the goal is 1.8 m beyond the east wall (x = 14.2)
    into_wall = simulate(corridor, [(11.0, 0.0), (16.0, 0.0)], stuck_after_s=2.0, max_time_s=60, bounds_margin_m=2.0)
    assert into_wall.reason == "stuck" and into_wall.collisions[0].layer == "WALLS"
    assert into_wall.time_s < 10.0


@pytest.mark.parametrize(
    "waypoints",
    [[(0, 0)], [(0, 0), (0, 0)], [(0, 0, 0), (1, 1, 1)], [(0, 0), (float("nan"), 1)], "path"],
)
def test_bad_waypoints_raise_simulation_error(corridor, waypoints):
    with pytest.raises(SimulationError):
        simulate(corridor, waypoints)


@pytest.mark.parametrize(
    ("waypoints", "message"),
    [
        ([(0, 0), (1, 0, 0)], None),  # ragged
        ([(0, 0, 0), (1, 0, 0)], r"shape \(n, 2\) .*no z column.*got shape \(2, 3\)"),  # a z column is not dropped
        ([(0, 0, 1, 0)], r"got shape \(1, 4\)"),
        ([0.0, 1.0], r"got shape \(2,\)"),
        (np.empty((0, 2)), "at least two points"),
        ([(0, 0), (1, 0), (2, float("inf")), (3, float("nan"))], r"^waypoints_xy\[2\] = \(2\.0, inf\) is not finite"),
    ],
)
def test_malformed_waypoints_are_named(corridor, waypoints, message):
    with pytest.raises(SimulationError, match=message or "waypoints_xy"):
        simulate(corridor, waypoints)


def test_waypoints_outside_the_drawing_are_rejected(corridor):
    minx, miny, maxx, maxy = corridor.bounds  # x -1..14.2, y -3..3
    with pytest.raises(SimulationError) as info:
        simulate(corridor, [[-100, -100], [-90, -100]])  # used to "reach" with 133.7 m clearance
    message = str(info.value)
    assert message.startswith("waypoints_xy[0] = (-100, -100) m lies outside the drawing")
    assert f"x {minx:.6g}..{maxx:.6g}, y {miny:.6g}..{maxy:.6g} m" in message
    # the first offending index is named, not just the first point
    with pytest.raises(SimulationError, match=r"^waypoints_xy\[2\] = \(5, 4\.5\) m lies outside"):
        simulate(corridor, [(0, 0), (5, 0), (5, maxy + 1.5), (5, maxy + 3)])
    # within the 1 m margin is fine (a dock just outside the outermost shelf), and the margin is adjustable
    inside = simulate(corridor, [(maxx + 0.9, 0.0), (maxx + 0.9, 1.0)])
    assert inside.reached
    with pytest.raises(SimulationError, match="outside the drawing"):
        simulate(corridor, [(maxx + 0.9, 0.0), (maxx + 0.9, 1.0)], bounds_margin_m=0.5)
    with pytest.raises(SimulationError, match="bounds_margin_m"):
        simulate(corridor, [(0, 0), (1, 0)], bounds_margin_m=-1)


def test_bad_parameters_raise(corridor):
    with pytest.raises(ValueError, match="dt"):
        simulate(corridor, [(0, 0), (1, 0)], dt=0)
    with pytest.raises(ValueError, match="max_time_s"):
        simulate(corridor, [(0, 0), (1, 0)], max_time_s=-1)
    with pytest.raises(ValueError, match="control_hz"):
        simulate(corridor, [(0, 0), (1, 0)], control_hz=5)
    with Scene(corridor, dt=1 / 120) as scene:
        with pytest.raises(ConfigError, match="dt"):
            simulate(corridor, [(0, 0), (1, 0)], scene=scene)
        other = Layout.from_polygons({"WALLS": box(50, 50, 51, 51)})
        with pytest.raises(ConfigError, match="different layout"):
            simulate(other, [(0, 0), (1, 0)], scene=scene, dt=1 / 120)
    with pytest.raises(ConfigError, match="closed"):
        simulate(corridor, [(0, 0), (1, 0)], scene=scene)


def test_other_time_step_still_reaches(corridor):
    result = simulate(corridor, [(0.0, 0.0), (5.0, 0.0)], dt=1 / 120)
    assert result.reached and result.dt == pytest.approx(1 / 120)
    assert np.max(np.diff(result.trajectory[:, 0])) <= 1 / 20 + 1e-9
