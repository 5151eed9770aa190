"""``run --obstacle-at``'s re-planning run (firetwin.replanning) against the run it belongs to: the same start and
heading, the same dispatched route, the same twin time without the obstacles, the final turn to face the probe."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from firetwin.config import RunConfig
from firetwin.dispatch import respond
from firetwin.replanning import facing_the_probe, replan_dict, replan_run, replanner, run_sources
from firetwin.route import drive_dispatch, drive_route, make_route, source_field, sources_for
from firetwin.stages import grid_stage
from tests.firetwin._resilience_layouts import two_doors
from twin.replan import AppearingObstacle, ReplanRun, parse_obstacle_at

#: the robot standing in the west room's north part facing west (away from the doors): ``alarm --from 6,8.5,180``
POSE = (6.0, 8.5, math.pi)
#: a box on the route from POSE to P-002 (through the north door), over 0.6 m from the route from the dock
BOX_ON_THE_POSE_ROUTE = "3:8.0,7.5,8.5,8.0"
#: a box in a corner of the east room, far from every route to P-001
BOX_FAR_AWAY = "0:19.0,9.0,19.5,9.5"


def _pose_config() -> RunConfig:
    return RunConfig(simulate=False, start_xy=POSE[:2], start_heading_rad=POSE[2], start_is_pose=True)


def test_run_sources_are_the_runs_start() -> None:
    layout = two_doors()
    config = _pose_config()
    grid = grid_stage(layout, config).grid
    pose = run_sources(layout, grid, config, "P-002")
    assert pose.xy == (POSE[:2],) and pose.headings_rad == (POSE[2],) and pose.names == (None,)
    docked = run_sources(layout, grid, RunConfig(simulate=False), "P-002")
    assert docked.xy == ((3.0, 5.0),) and docked.headings_rad == (0.0,) and docked.names == ("DOCK-A",)
    plain = run_sources(layout, grid, RunConfig(simulate=False, start_xy=(6.0, 8.5)), "P-002")
    assert plain.xy == ((6.0, 8.5),) and plain.headings_rad == (None,)


@pytest.mark.slow
def test_the_replanning_run_starts_where_the_run_starts_and_meets_the_box_on_its_own_route() -> None:
    layout = two_doors()
    config = _pose_config()
    report = replan_run(layout, config, "P-002", [parse_obstacle_at(BOX_ON_THE_POSE_ROUTE)])
    run = report.run
    x0, y0, yaw0 = (float(v) for v in run.trajectory[0, 1:4])
    assert math.dist((x0, y0), POSE[:2]) < 0.01 and abs(math.remainder(yaw0 - POSE[2], 2 * math.pi)) < 0.01
    # the route driven first is the one alarm --from gives from that pose: its dispatched (timed) route
    grid = grid_stage(layout, config).grid
    expected = make_route(layout, grid, config, sources=sources_for(layout, from_pose=POSE), probe="P-002")
    assert expected.timed is not None and report.route_method == "timed" and run.original_timed
    np.testing.assert_allclose(run.original_route, expected.timed.path_xy, atol=1e-9)
    assert run.replans, "the box on the route from the pose was not met"
    assert run.replans[0].detected_s >= 3.0
    assert report.passed and run.reached and run.collisions == 0


@pytest.mark.slow
def test_the_baseline_is_the_twin_time_of_the_dispatched_route_with_its_final_turn() -> None:
    """Without the obstacle in the way the re-planning run is the twin run of the dispatched (timed) route: the
    same time, body clearance and final heading (facing the probe) as ``run``'s timed row."""
    layout = two_doors()
    config = RunConfig(simulate=False)
    report = replan_run(layout, config, "P-001", [parse_obstacle_at(BOX_FAR_AWAY)])
    grid = grid_stage(layout, config).grid
    sources = sources_for(layout, dock="DOCK-A")
    _response, route = respond("P-001", layout=layout, grid=grid, config=config, sources=sources,
                               field=source_field(grid, sources, config), bound=False)
    assert route is not None and route.timed is not None
    dispatched = drive_dispatch(layout, route, config)  # what run's timed row and alarm drive
    assert report.route_method == "timed" and report.route_estimate_s == pytest.approx(route.timed.estimate_s)
    assert report.baseline_time_s == pytest.approx(dispatched.time_s, abs=1e-9)
    assert report.run.time_s == pytest.approx(report.baseline_time_s, abs=1e-9) and not report.run.replans
    assert report.time_lost_s == pytest.approx(0.0, abs=1e-9)
    assert report.run.min_clearance_m == pytest.approx(dispatched.min_clearance_m, abs=1e-6)
    x, y, yaw = (float(v) for v in report.run.trajectory[-1, 1:4])
    probe = route.goal.probe_xy
    assert probe is not None and abs(route.final_turn_rad) > math.radians(5)  # the route ends with a turn
    facing = math.atan2(probe[1] - y, probe[0] - x)
    assert abs(math.remainder(yaw - facing, 2 * math.pi)) < math.radians(3)
    data = replan_dict(report)
    assert data["route_method"] == "timed" and data["baseline_time_s"] == round(dispatched.time_s, 4)


@pytest.mark.slow
def test_a_polyline_route_is_driven_and_turned_as_run_drives_the_papers_route() -> None:
    """Where the robot is dispatched on the paper's route (no timed route), the re-planning loop drives its
    polyline and adds the final rotation as ``run``'s twin does (firetwin.route.drive_route): the same time and
    clearance."""
    from firetwin.route import drive_as_given
    from firetwin.stages import follower_for
    from twin.replan import drive_with_replanning
    from twin.types import RobotSpec

    layout = two_doors()
    config = RunConfig(simulate=False)
    grid = grid_stage(layout, config).grid
    route = make_route(layout, grid, config, sources=sources_for(layout, dock="DOCK-A"), probe="P-001")
    paper = dataclasses.replace(route, timed=None)
    expected = drive_route(layout, paper, config)
    callback = replanner(layout, config, paper.goal.xy, probe_xy=paper.goal.probe_xy)
    run = drive_with_replanning(layout, np.asarray(paper.driven_xy), callback,
                                clearance_m=min(grid.guaranteed_clearance_m, grid.clearance_m),
                                robot=RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m),
                                dt=config.dt, max_time_s=config.max_time_s, start_heading_rad=paper.start.heading_rad,
                                follower=drive_as_given(follower_for(config)))
    assert not run.final_timed and run.reached
    faced = facing_the_probe(layout, run, config, paper.goal.probe_xy)
    assert faced.time_s > run.time_s  # the final turn's time is in
    assert faced.time_s == pytest.approx(expected.time_s, abs=1e-9)
    assert faced.min_clearance_m == pytest.approx(expected.min_clearance_m, abs=1e-6)


def test_the_final_turn_of_a_polyline_run_is_measured_against_the_boxes_there() -> None:
    """facing_the_probe adds the rotation's time and measures its footprint against the drawing and the boxes
    dropped by then (a box beside the robot's end pose: the turn comes within a few centimetres of it)."""
    from firetwin.route import rotation_clearance
    from twin.controller import rotation_time
    from twin.types import RobotSpec

    layout = two_doors()
    config = RunConfig(simulate=False)
    robot = RobotSpec()
    end = (15.0, 5.0)
    trajectory = np.array([[0.0, 13.0, 5.0, 0.0, 0.0, 0.0], [4.0, end[0], end[1], 0.0, 0.0, 0.0]])
    box = AppearingObstacle(1.0, (15.0, 5.40, 15.5, 5.6))  # north of the end pose, 0.1 m off the footprint
    run = ReplanRun(reached=True, reason="reached", time_s=4.0, trajectory=trajectory, original_route=trajectory[:, 1:3],
                    final_route=trajectory[:, 1:3], replans=(), obstacles=(box,), sensed_xy=np.zeros((0, 2)),
                    collisions=0, min_clearance_m=0.1)
    probe = (15.0, 9.0)  # straight north: a quarter turn
    faced = facing_the_probe(layout, run, config, probe)
    assert faced.time_s == pytest.approx(4.0 + rotation_time(math.pi / 2, robot.omega_max, robot.alpha_max))
    import shapely

    alone = rotation_clearance(layout.obstacles, robot, end, 0.0, math.pi / 2)
    with_box = rotation_clearance(shapely.union_all([layout.obstacles, shapely.box(*box.rect)]), robot, end, 0.0,
                                  math.pi / 2)
    assert with_box < 0.1 < alone  # the turning corners sweep into the box
    assert faced.min_clearance_m == pytest.approx(with_box)
    # a run on a timed route turned in the twin already; a run that did not arrive does not turn
    assert facing_the_probe(layout, dataclasses.replace(run, final_timed=True), config, probe) is not None
    assert facing_the_probe(layout, dataclasses.replace(run, final_timed=True), config, probe).time_s == 4.0
    assert facing_the_probe(layout, dataclasses.replace(run, reached=False), config, probe).time_s == 4.0


@pytest.mark.slow
def test_a_box_dropped_where_the_robot_has_been_is_no_closeness() -> None:
    """A box dropped on the route behind the robot (it passed there 3 s before) does not count over the time before
    it appeared: the run keeps the safety distance and passes."""
    layout = two_doors()
    config = RunConfig(simulate=False)
    first = replan_run(layout, config, "P-001", [parse_obstacle_at(BOX_FAR_AWAY)])
    trajectory = first.run.trajectory
    at = int(np.searchsorted(trajectory[:, 0], 4.0))  # where the robot is at t = 4 s
    x, y = (float(v) for v in trajectory[at, 1:3])
    box = AppearingObstacle(7.0, (x - 0.25, y - 0.25, x + 0.25, y + 0.25))
    report = replan_run(layout, config, "P-001", [box])
    run = report.run
    later = run.trajectory[run.trajectory[:, 0] >= 7.0]
    assert len(later) and float(np.min(np.hypot(later[:, 1] - x, later[:, 2] - y))) > 1.0  # it has gone on
    assert run.reached and run.collisions == 0 and not run.replans
    assert run.min_clearance_m >= config.safety_m and report.passed, report.failures


@pytest.mark.slow
def test_the_robot_brakes_along_its_arc_and_goes_round(reference_warehouse) -> None:  # type: ignore[no-untyped-def]
    """P-007's timed route turns on an arc where the robot sees a box beside its way and brakes from speed: it stops
    on its path (braking straight ahead ran it 0.24 m off the arc, towards the shelf, where it could not turn to go
    round: no route), re-plans and arrives."""
    import shapely

    _config, layout, _grid = reference_warehouse
    config = RunConfig(simulate=False, probe="P-007")
    report = replan_run(layout, config, "P-007", [parse_obstacle_at("0:11.752,27.31,12.352,27.91")])
    run = report.run
    assert run.replans and run.original_timed
    path = shapely.LineString(run.original_route)
    first = run.replans[0]
    assert first.time_s - first.detected_s > 1.0  # it braked from speed
    assert path.distance(shapely.Point(first.pose[:2])) < 0.05
    assert report.passed and run.reached, report.failures


def test_a_replan_from_within_the_clearance_of_what_was_sensed_starts_from_the_nearest_free_cell() -> None:
    """The robot stands where its cell of the robot's map is in the inflated zone of the sensed points (the body
    has room; a timed route keeps the body's clearance, not the grid's centre clearance): the route starts at the
    robot, its search from the nearest free cell, as from a dock (it raised StartOccupiedError)."""
    from planner.timed import TimedRoute
    from firetwin.replanning import sensed_layout

    layout = two_doors()
    config = RunConfig(simulate=False)
    points = np.column_stack([np.arange(4.0, 6.01, 0.1), np.full(21, 5.6)])  # a box's face 0.6 m north of it
    grid = grid_stage(sensed_layout(layout, points, config.cell_m), config).grid
    assert grid.blocked[grid.world_to_cell((5.0, 5.0))]
    route = replanner(layout, config, (8.0, 5.0), probe_xy=(9.0, 5.0), timed=True)((5.0, 5.0, 0.0), points)
    assert isinstance(route, TimedRoute)
    assert math.dist(tuple(route.path_xy[0]), (5.0, 5.0)) < 1e-6
    assert math.dist(tuple(route.path_xy[-1]), (8.0, 5.0)) < config.cell_m
