"""The twin's evidence for the body-safety promise (issue 10) and its run budget, lazy imports (issue 9)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import shapely
from shapely.geometry import box

import planner
from cad_import.layout import Layout
from planner import body as B
from twin import FollowerParams, RobotSpec, Scene, SimulationError, simulate
from twin.sim import MAX_PHYSICS_STEPS

SAFETY_M = 0.15


@pytest.fixture(scope="module")
def corridor() -> Layout:
    """A shelf row north and a wall south of a 2 m corridor along y = 0."""
    return Layout.from_polygons({"SHELVES": box(-1, 0.9, 12, 1.5), "WALLS": box(-1, -1.6, 12, -1.1)})


def _footprint_clearance(trajectory: np.ndarray, obstacles: object) -> np.ndarray:
    """Independent body clearance: a shapely rectangle per trajectory sample, its distance to the nearest obstacle
    part (the distance to their union), all samples at once."""
    spec = RobotSpec()
    hl, hw = spec.length_m / 2, spec.width_m / 2
    x, y, yaw = trajectory[:, 1:2], trajectory[:, 2:3], trajectory[:, 3:4]
    a, b = np.array([hl, -hl, -hl, hl]), np.array([hw, hw, -hw, -hw])
    corners = np.stack([x + np.cos(yaw) * a - np.sin(yaw) * b, y + np.sin(yaw) * a + np.cos(yaw) * b], axis=-1)
    rects = shapely.polygons(corners)
    tree = shapely.STRtree(shapely.get_parts(obstacles))
    (index, _part), distance = tree.query_nearest(rects, return_distance=True, all_matches=False)
    out = np.full(len(rects), np.nan)
    out[index] = distance
    assert not np.isnan(out).any()
    return out


def test_pure_modules_do_not_load_pybullet():
    code = "import twin.types, twin.controller, twin, sys; assert 'pybullet' not in sys.modules, 'pybullet loaded'"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("dt", [0.0, 5e-5, 0.06, float("nan"), True])
def test_dt_outside_its_range_is_refused_by_name(corridor, dt):
    with pytest.raises(SimulationError, match="dt"):
        simulate(corridor, [(0, 0), (1, 0)], dt=dt)


def test_a_run_over_the_step_budget_is_refused_up_front(corridor):
    dt = 1e-4
    with pytest.raises(SimulationError, match="physics steps is over the budget") as caught:
        simulate(corridor, [(0, 0), (1, 0)], dt=dt, max_time_s=(MAX_PHYSICS_STEPS + 10) * dt)
    assert "max_time_s" in str(caught.value)


def test_closest_approach_names_time_place_and_layer(corridor):
    result = simulate(corridor, [(0.0, 0.3), (8.0, 0.3)])  # 0.3 m north of the axis: nearer the shelf row
    assert result.reached and result.collisions == ()
    closest = result.min_clearance_at
    assert closest is not None and closest.layer == "SHELVES"
    assert closest.clearance_m == pytest.approx(result.min_clearance_m)
    assert closest.clearance_m == pytest.approx(0.9 - 0.3 - 0.3, abs=0.03)
    trace = result.clearance_trace
    assert trace.shape == (len(result.trajectory), 2) and not trace.flags.writeable
    assert np.max(np.diff(trace[:, 0])) <= 0.1
    independent = _footprint_clearance(result.trajectory, corridor.obstacles)
    assert np.allclose(trace[:, 1], independent, atol=1e-9)


def test_trajectory_samples_are_at_most_max_dt_apart_and_keep_the_closest_one(corridor):
    result = simulate(corridor, [(0.0, 0.3), (8.0, 0.3)])
    rows = result.trajectory_samples(0.1)
    assert rows.shape[1] == 4 and len(rows) < len(result.trajectory)
    assert np.max(np.diff(rows[:, 0])) <= 0.1 + 1e-9
    assert rows[0, 0] == result.trajectory[0, 0] and rows[-1, 0] == result.trajectory[-1, 0]
    closest = result.min_clearance_at
    assert closest is not None and closest.t_s in rows[:, 0]
    coarse = result.trajectory_samples(0.5)
    assert np.max(np.diff(coarse[:, 0])) <= 0.5 + 1e-9 and len(coarse) < len(rows)


def test_contacts_are_read_after_every_physics_step_not_only_at_control_ticks():
    # drive into a wall at a 20 Hz control rate (12 physics steps per tick): the first contact is stamped with the
    # physics step it began on, which lies between control ticks
    layout = Layout.from_polygons({"WALLS": box(3.0, -2, 3.2, 2)})
    result = simulate(layout, [(0.0, 0.0), (3.1, 0.0)], control_hz=20.0, stuck_after_s=2.0,
                      follower=FollowerParams(turn_room_m=0.0), bounds_margin_m=5.0)
    assert result.collisions and result.collisions[0].layer == "WALLS"
    tick = 12 * result.dt
    t = result.collisions[0].t
    assert abs(t / tick - round(t / tick)) > 1e-6  # not on a control tick
    assert abs(t / result.dt - round(t / result.dt)) < 1e-6  # on a physics step


@pytest.mark.slow
def test_the_follower_drives_a_grid_staircase_as_a_straight_line(corridor):
    steps = [(0.0, 0.0)]
    while steps[-1][0] < 4.0:  # 4 m of 10 cm stairs: the legacy follower zigzags along all of them
        x, y = steps[-1]
        steps += [(x + 0.1, y), (x + 0.2, y + 0.1 if y < 0.05 else y - 0.1)]
    result = simulate(corridor, steps)
    assert result.reached and len(result.waypoints) <= 3
    assert result.max_cross_track_m < 0.02
    legacy = simulate(corridor, steps, follower=FollowerParams.legacy())
    assert result.time_s < legacy.time_s


@pytest.mark.slow
def test_warehouse_routes_keep_the_safety_distance_from_the_body(warehouse_layout):
    """DOCK-A to a sample of probes at 10 and 2.5 cm: both driven routes keep safety - 5 mm, no contact, reached.

    Three probes, six twin runs (the physics is most of the test's time): a near (9 m) and a far one (40 m) at 10 cm,
    one at 2.5 cm (31 m; its grid has 16 times the cells)."""
    x, y, heading = warehouse_layout.docks["DOCK-A"]
    robot = RobotSpec()
    with Scene(warehouse_layout) as scene:
        for cell, probes in ((0.10, ("P-030", "P-004")), (0.025, ("P-034",))):
            body = B.body_clearance(robot.length_m, robot.width_m, SAFETY_M, cell_m=cell)
            grid = planner.OccupancyGrid.from_layout(warehouse_layout, cell, clearance_m=body.grid_clearance_m)
            follower = FollowerParams(turn_room_m=body.fan_required_m)
            for probe in probes:
                result = B.body_plan(warehouse_layout, (x, y), warehouse_layout.probes[probe], body=body, cell_m=cell,
                                     grid=grid, snap=True, start_heading_rad=heading)
                for name, xy in (("raw", result.raw_xy), ("smoothed", result.smoothed_xy)):
                    route = np.vstack([[x, y], xy])
                    assert B.route_tight_turns(route, body, warehouse_layout.obstacles, start_heading_rad=heading) == ()
                    sim = simulate(warehouse_layout, route, robot=robot, start_heading_rad=heading, scene=scene,
                                   follower=follower)
                    where = (cell, probe, name, sim.min_clearance_at)
                    assert sim.reached and sim.collisions == (), where
                    assert sim.min_clearance_m >= SAFETY_M - 0.005, where
                    independent = _footprint_clearance(sim.trajectory, warehouse_layout.obstacles).min()
                    assert abs(independent - sim.min_clearance_m) <= 0.01, where


@pytest.fixture(scope="module")
def warehouse_layout() -> Layout:
    from pathlib import Path

    from cad_import import load_layout

    return load_layout(Path(__file__).resolve().parents[2] / "warehouse_cad" / "warehouse.dxf")
