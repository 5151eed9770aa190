"""The twin driving a timed route (twin.controller.TimedFollower): it arrives, keeps the body clearance, turns on
arcs without stopping, ends facing the probe, and takes the time the kinematic estimate says (within 3 %)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import box

from cad_import.layout import Layout
from planner.timed import timed_route
from twin import RobotSpec, kinematic_time_estimate, simulate
from twin.estimate import timed_time_estimate

SAFETY = 0.15


@pytest.fixture(scope="module")
def l_corridor() -> Layout:
    """An L-shaped floor: a block inside the turn (corner at (3.8, 0.8)) and walls outside it."""
    return Layout.from_polygons({
        "SHELVES": box(-1.0, 0.8, 3.8, 7.0),
        "WALLS": box(-1.0, -2.0, 7.0, -1.3).union(box(6.3, -2.0, 7.0, 7.0)),
    })


def _drive(layout: Layout, path, heading: float, facing: float):
    robot = RobotSpec()
    route = timed_route(layout, path, heading, facing, robot, SAFETY)
    sim = simulate(layout, path, robot, start_heading_rad=heading, timed=route)
    return route, sim


def test_timed_route_turns_on_the_move_and_keeps_the_safety_distance(l_corridor):
    path = [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)]
    route, sim = _drive(l_corridor, path, 0.0, math.pi / 2)
    assert [p.kind for p in route.pieces] == ["line", "arc", "line"]  # facing north at the end: no final turn
    assert sim.reached and sim.collisions == ()
    assert sim.min_clearance_m >= SAFETY
    traj = sim.trajectory
    moving = traj[(traj[:, 0] > 2.0) & (traj[:, 0] < sim.time_s - 2.5)]
    assert moving[:, 4].min() > 0.3  # it never stops in the turn
    assert math.hypot(traj[-1, 1] - 5.0, traj[-1, 2] - 5.0) <= 0.10
    assert sim.max_cross_track_m <= 0.04  # within the planner's tracking margin
    estimate = timed_time_estimate(route)
    assert estimate == pytest.approx(sim.time_s, rel=0.03)
    # faster than the paper's follower, which stops and rotates on the vertex (90 deg > 30 deg)
    assert sim.time_s < kinematic_time_estimate(path, RobotSpec(), start_heading_rad=0.0) - 1.0


@pytest.mark.slow
def test_start_and_final_rotations_are_driven_in_the_twin(l_corridor):
    path = [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)]
    route, sim = _drive(l_corridor, path, -math.pi / 2, math.pi)  # starts facing south, ends facing west
    assert route.pieces[-1].kind == "spin"
    assert sim.reached and sim.collisions == () and sim.min_clearance_m >= SAFETY
    yaw = sim.trajectory[-1, 3]
    assert abs(math.remainder(yaw - math.pi, 2 * math.pi)) < 0.05
    assert timed_time_estimate(route) == pytest.approx(sim.time_s, rel=0.03)
    assert np.all(np.abs(sim.trajectory[:, 5]) <= RobotSpec().omega_max * 1.05)
