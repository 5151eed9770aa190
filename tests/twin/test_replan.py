"""Re-planning in the twin: a box appears on the route, the range sensor sees it, the robot stops and goes round."""
from __future__ import annotations

import math

import pytest

from basis.errors import ConfigError
from firetwin.config import RunConfig
from firetwin.replanning import replan_dict, replan_run
from tests.firetwin._resilience_layouts import two_doors
from twin.replan import RangeSensor, braking_distance_m, check_sensor, parse_obstacle_at
from twin.types import RobotSpec


def test_parse_obstacle_at() -> None:
    obstacle = parse_obstacle_at("8:12,20,13,21")
    assert obstacle.t_s == 8.0 and obstacle.rect == (12.0, 20.0, 13.0, 21.0)
    for bad in ("12,20,13,21", "-1:1,2,3,4", "x:1,2,3,4", "3:1,2,3"):
        with pytest.raises(ConfigError, match="--obstacle-at"):
            parse_obstacle_at(bad)


def test_a_short_sighted_sensor_is_refused() -> None:
    robot = RobotSpec()
    need = braking_distance_m(robot, 0.1) + 0.45 + robot.length_m / 2
    check_sensor(RangeSensor(range_m=need + 0.1), robot, 0.45)
    with pytest.raises(ConfigError, match="too short to stop"):
        check_sensor(RangeSensor(range_m=need - 0.1), robot, 0.45)


def test_a_box_counts_in_the_run_clearance_from_the_moment_it_is_dropped() -> None:
    """run_clearance: the drawing at every sample, each box only at the samples from its drop time on (a box dropped
    on a spot the robot left is no closeness; one there while the robot passes is)."""
    import numpy as np
    import shapely
    from shapely.geometry import box

    from cad_import import Layout
    from twin.replan import AppearingObstacle, run_clearance
    from twin.sim import footprint_polygons

    robot = RobotSpec()
    layout = Layout.from_polygons({"WALLS": box(0, 3, 12, 3.2)})  # a wall 3 m north of the robot's line y 0
    t = np.linspace(0.0, 10.0, 601)
    trajectory = np.column_stack([t, t, np.zeros_like(t), np.zeros_like(t), np.ones_like(t), np.zeros_like(t)])
    behind = AppearingObstacle(6.0, (2.0, -0.5, 3.0, 0.5))  # on x 2-3, the robot there at t = 2-3 s
    drawing = run_clearance(layout, [], {}, trajectory, robot)
    assert drawing == pytest.approx(3.0 - robot.width_m / 2)
    dropped_at = 6.0  # the loop records the tick it dropped the box
    clearance = run_clearance(layout, [behind], {0: dropped_at}, trajectory, robot)
    after = trajectory[trajectory[:, 0] >= dropped_at]
    expected = float(np.min(shapely.distance(footprint_polygons(after, robot), box(*behind.rect))))
    assert expected == pytest.approx(6.0 - robot.length_m / 2 - 3.0, abs=1e-9)  # the robot's back at x 5.65 m
    assert clearance == pytest.approx(min(drawing, expected))
    # the same box there from the start: the robot drove through it
    assert run_clearance(layout, [behind], {0: 0.0}, trajectory, robot) == 0.0


@pytest.mark.slow
def test_box_in_the_door_in_use_is_sensed_and_the_robot_takes_the_other_door() -> None:
    config = RunConfig(simulate=False)
    # P-001 (16, 2) is served through the south door (y 2.0-3.6); a box appears behind it at t = 1 s
    report = replan_run(two_doors(), config, "P-001", [parse_obstacle_at("1:11,1.8,12,3.8")])
    run = report.run
    assert report.passed and run.reached and run.collisions == 0
    assert run.replans, "the sensor must have seen the box"
    first = run.replans[0]
    assert first.detected_s >= 1.0 and first.time_s > first.detected_s
    # it stopped before the box, keeping more than the safety distance
    assert first.stop_distance_m > config.safety_m + RobotSpec().half_diagonal_m
    # the new route goes through the north door (y 6.4-8.0)
    assert max(y for _x, y in first.route) > 6.4
    assert run.min_clearance_m >= config.safety_m - 1e-3  # the body-safety promise, re-plans included
    assert report.time_lost_s is not None and report.time_lost_s > 0
    data = replan_dict(report)
    assert data["replans"][0]["route_m"] and data["sensor"]["rate_hz"] == 10.0
    assert math.isclose(data["time_lost_s"], report.time_lost_s, abs_tol=1e-3)


@pytest.mark.slow
def test_run_obstacle_at_writes_every_replan(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json

    from firetwin.cli import main

    out = tmp_path / "run"
    # a box on P-017's route from DOCK-A (the leg from the charging-room door to the cross aisle), there at t = 3 s
    code = main(["run", "--probe", "P-017", "--obstacle-at", "3:5.3,28.2,6.6,29.2", "--quiet", "--out", str(out)])
    assert code == 0
    data = json.loads((out / "replanning.json").read_text())
    assert data["passed"] and data["reached"] and data["replans"]
    assert data["time_lost_s"] > 0 and data["min_clearance_m"] >= 0.15 - 1e-3
    first = data["replans"][0]
    assert first["detected_s"] >= 3.0 and first["route_m"][0][:2] == [round(v, 4) for v in first["pose"][:2]]
    # result.json records every re-plan, and the report shows the original route, the obstacle and the new route
    assert data["route_method"] == "timed"  # the dispatched route; without the box it arrives at run's timed time
    result = json.loads((out / "result.json").read_text())
    assert result["replanning"] == data and result["verdict"]["passed"]
    assert data["baseline_time_s"] == round(result["paths"]["timed"]["sim"]["time_s"], 4)
    html = (out / "report.html").read_text()
    assert 'id="replanning"' in html and "time lost" in html


def test_obstacle_at_needs_a_probe(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from firetwin.cli import main

    code = main(["run", "--obstacle-at", "3:5,28,6,29", "--quiet", "--out", str(tmp_path / "x")])
    assert code == 2 and "--obstacle-at needs --probe" in capsys.readouterr().err
    code = main(["run", "--probe", "P-017", "--no-sim", "--obstacle-at", "3:5,28,6,29", "--quiet",
                 "--out", str(tmp_path / "x")])
    assert code == 2 and "drop --no-sim" in capsys.readouterr().err


def test_replanning_html_draws_every_route(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from reports.replanning import render_replanning

    data = {
        "probe": "P-1", "passed": True, "failures": [], "time_s": 20.0, "baseline_time_s": 15.0, "time_lost_s": 5.0,
        "min_clearance_m": 0.3, "collisions": 0,
        "sensor": {"range_m": 5.0, "fov_deg": 180.0, "rays": 91, "rate_hz": 10.0, "height_m": 0.3},
        "obstacles": [{"t_s": 1.0, "rect_m": [4.0, 4.0, 5.0, 5.0], "height_m": 1.0}],
        "original_route_m": [[1.0, 1.0], [9.0, 9.0]],
        "replans": [{"time_s": 5.0, "detected_s": 4.0, "braking_s": 1.0, "pose": [2.0, 2.0, 0.7],
                     "sensed_box_m": [4.0, 4.0, 4.0, 5.0], "route_m": [[2.0, 2.0], [2.0, 8.0], [9.0, 9.0]],
                     "added_route_s": 3.0, "planning_s": 0.2, "stop_distance_m": 2.5}],
    }
    html = render_replanning((0.0, 0.0, 10.0, 10.0), [], data, tmp_path).read_text()
    assert html.count('class="route"') == 1 and 'class="original"' in html and 'class="appeared"' in html
    assert "5.0 s lost" in html and "PASSED" in html
    assert "route" not in html.split('id="verdict"')[1].split("arrival")[0]  # no route named without route_method
    html = render_replanning((0.0, 0.0, 10.0, 10.0), [], {**data, "route_method": "timed"}, tmp_path).read_text()
    assert "1 re-plan(s) on the timed route; arrival 20.0 s" in html


def test_a_box_dropped_onto_the_robot_ends_the_run_when_it_lands() -> None:
    """A box dropped onto the robot's footprint (here over the dock at t = 0.5 s, while the robot still stands
    there) is no obstacle to sense and drive round: the run ends at once, not at the 600 s limit, and fails
    saying so, with the body's clearance 0 from that moment."""
    from twin.replan import ON_THE_ROBOT

    config = RunConfig(simulate=False)
    report = replan_run(two_doors(), config, "P-001", [parse_obstacle_at("0.5:2.6,4.6,3.4,5.4")])
    run = report.run
    assert run.reason == ON_THE_ROBOT and not run.reached and not report.passed
    assert 0.5 <= run.time_s < 1.0 and run.min_clearance_m == 0.0
    assert any(ON_THE_ROBOT in f for f in report.failures)
