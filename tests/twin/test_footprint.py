"""RobotSpec.for_footprint: other robot sizes get a consistent spec that pybullet loads and drives."""
from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

from cad_import import Layout
from firetwin.errors import ConfigError
from twin import RobotSpec, simulate


def test_default_footprint_is_the_default_robot():
    assert RobotSpec.for_footprint(0.70, 0.60) == RobotSpec()


@pytest.mark.parametrize(("length", "width"), [(0.5, 0.4), (0.3, 0.25), (1.2, 0.9), (2.0, 1.5)])
def test_resized_robot_keeps_its_proportions_and_drives_straight(length, width):
    spec = RobotSpec.for_footprint(length, width)
    assert (spec.length_m, spec.width_m) == (length, width)
    assert spec.track_m + spec.wheel_width_m <= spec.width_m
    assert 2 * spec.wheel_radius_m <= spec.length_m
    room = box(-1, -1, 13, 5).difference(box(-0.9, -0.9, 12.9, 4.9))
    layout = Layout.from_polygons({"WALLS": room})
    run = simulate(layout, np.array([[1.0, 2.0], [9.0, 2.0]]), robot=spec)
    assert run.reached and not run.collisions
    assert run.distance_m == pytest.approx(8.0, abs=0.3)


@pytest.mark.parametrize(("length", "width"), [(0.1, 0.1), (6.0, 1.0), (float("nan"), 0.5)])
def test_implausible_footprints_are_refused(length, width):
    with pytest.raises(ConfigError, match="robot"):
        RobotSpec.for_footprint(length, width)
