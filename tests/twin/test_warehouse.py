"""Integration on the reference warehouse (warehouse_cad/warehouse.dxf through cad_import and planner.plan).

Checks of issue 4: dock to >= 5 probes with clearance 0.45 m reaches every goal without a collision, the smoothed
path arrives sooner than the raw improved-8-way path, the kinematic estimate is within 15 % of the physics time, and
a point-robot plan through the 60 cm passage is caught (collision or "stuck").
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from twin import Scene, kinematic_time_estimate, simulate

REPO = Path(__file__).resolve().parents[2]
DXF = REPO / "warehouse_cad" / "warehouse.dxf"

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def warehouse():
    if not DXF.exists():
        pytest.skip("warehouse_cad/warehouse.dxf is not present")
    from cad_import import load_layout

    return load_layout(DXF)


@pytest.fixture(scope="module")
def scene(warehouse):
    with Scene(warehouse) as built:
        yield built


def _dock(layout):
    name = sorted(layout.docks)[0]
    return layout.docks[name]


def _probes_spread_by_distance(layout, count=5):
    """``count`` probes from nearest to farthest from the dock, evenly spaced in that order (deterministic)."""
    x, y, _ = _dock(layout)
    ordered = sorted(layout.probes, key=lambda a: (math.hypot(layout.probes[a][0] - x, layout.probes[a][1] - y), a))
    picks = np.linspace(len(ordered) // 6, len(ordered) - 1, count).round().astype(int)
    return [ordered[i] for i in dict.fromkeys(picks)]


def _waypoints(layout, probe, smoothing, clearance_m=0.45):
    import planner

    x, y, _ = _dock(layout)
    result = planner.plan(layout, (x, y), layout.probes[probe], cell_m=0.1, clearance_m=clearance_m, moves="8-safe",
                          smoothing=smoothing, snap=True)
    path = result.smoothed_xy if smoothing != "none" else result.raw_xy
    return np.vstack([[x, y], np.asarray(path, dtype=float)])  # start on the dock pose, not the snapped cell


@pytest.fixture(scope="module")
def runs(warehouse, scene):
    _, _, heading = _dock(warehouse)
    out = {}
    for probe in _probes_spread_by_distance(warehouse):
        for smoothing in ("inflection-floyd", "none"):
            wp = _waypoints(warehouse, probe, smoothing)
            out[probe, smoothing] = (wp, simulate(warehouse, wp, scene=scene, start_heading_rad=heading))
    return out


def test_at_least_five_probes_are_driven(runs):
    assert len({probe for probe, _ in runs}) >= 5


def test_every_goal_is_reached_without_collision(runs):
    for (probe, smoothing), (wp, result) in runs.items():
        assert result.reached, (probe, smoothing, result.reason)
        assert result.collisions == (), (probe, smoothing, result.collisions[:3])
        assert math.dist(result.trajectory[-1, 1:3], wp[-1]) <= 0.10
        assert result.min_clearance_m > 0.0


def test_smoothed_path_arrives_sooner_than_the_raw_path(runs):
    for probe in {probe for probe, _ in runs}:
        smoothed = runs[probe, "inflection-floyd"][1]
        raw = runs[probe, "none"][1]
        assert smoothed.time_s < raw.time_s, (probe, smoothed.time_s, raw.time_s)


def test_kinematic_estimate_within_15_percent_of_physics(runs, warehouse):
    _, _, heading = _dock(warehouse)
    for (probe, smoothing), (wp, result) in runs.items():
        estimate = kinematic_time_estimate(wp, start_heading_rad=heading, obstacles=warehouse.obstacles)
        assert abs(estimate - result.time_s) <= 0.15 * result.time_s, (probe, smoothing, estimate, result.time_s)


def _passage():
    from warehouse_cad.generate import reference_figures

    return reference_figures()["narrow_passage"]


def test_point_robot_plan_through_the_narrow_passage_is_caught(warehouse, scene):
    passage = _passage()
    _, _, heading = _dock(warehouse)
    wp = _waypoints(warehouse, passage["shortcut_probe"], "inflection-floyd", clearance_m=0.0)
    assert LineString(wp).distance(Point(passage["centre"])) < passage["width_m"] / 2  # it does use the passage
    result = simulate(warehouse, wp, scene=scene, start_heading_rad=heading, max_time_s=300)
    assert not (result.reached and not result.collisions)
    assert result.collisions or result.reason == "stuck"


def test_the_passage_itself_stops_the_robot(warehouse, scene):
    """Only the stretch of the point-robot path within 2.5 m of the passage: the robot cannot get through it."""
    passage = _passage()
    centre = Point(passage["centre"])
    full = LineString(_waypoints(warehouse, passage["shortcut_probe"], "inflection-floyd", clearance_m=0.0))
    along = full.project(centre)
    stretch = [full.interpolate(s) for s in np.linspace(max(along - 2.5, 0), min(along + 2.5, full.length), 51)]
    wp = np.array([(pt.x, pt.y) for pt in stretch])
    result = simulate(warehouse, wp, scene=scene, max_time_s=120)
    assert not result.reached
    assert result.collisions, result.reason
    assert min(Point(c.x, c.y).distance(centre) for c in result.collisions) < 1.5  # hit at the passage
