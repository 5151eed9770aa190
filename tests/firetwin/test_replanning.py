"""``run --obstacle-at``'s re-planning run (firetwin.replanning) against the run it belongs to: the same start and
heading, the same route."""
from __future__ import annotations

import math

import numpy as np
import pytest

from firetwin.config import RunConfig
from firetwin.replanning import replan_run, run_sources
from firetwin.route import make_route, sources_for
from firetwin.stages import grid_stage
from tests.firetwin._resilience_layouts import two_doors
from twin.replan import parse_obstacle_at

#: the robot standing in the west room's north part facing west (away from the doors): ``alarm --from 6,8.5,180``
POSE = (6.0, 8.5, math.pi)
#: a box on the route from POSE to P-002 (through the north door), over 0.6 m from the route from the dock
BOX_ON_THE_POSE_ROUTE = "3:8.0,7.5,8.5,8.0"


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
    # the route driven first is the one alarm --from gives from that pose
    grid = grid_stage(layout, config).grid
    expected = make_route(layout, grid, config, sources=sources_for(layout, from_pose=POSE), probe="P-002")
    np.testing.assert_allclose(run.original_route, np.asarray(expected.driven_xy), atol=1e-9)
    assert run.replans, "the box on the route from the pose was not met"
    assert run.replans[0].detected_s >= 3.0
    assert report.passed and run.reached and run.collisions == 0
