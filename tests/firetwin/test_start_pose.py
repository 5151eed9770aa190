"""The way from the start pose is measured with the body: a dock (or ``--start``/``--from`` pose) whose footprint
does not keep the safety distance, or whose first segment to the free cells crosses an obstacle, gives no PASSED.

A route of no length (the probe straight ahead of the dock) was judged by the centre's distance, and a dock whose
nearest free cell lay outside the building was joined to it through the wall; both passed without the twin."""
from __future__ import annotations

import json
import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
import shapely

from firetwin.cli import main
from tests.firetwin.conftest import _blocks, _room
from warehouse_cad import small


def _facing_rack(path: Path, rack_x_cm: float) -> Path:
    """A 10 x 6 m room (cm) with dock D1 at (2, 2) m facing +x, a rack whose face is ``rack_x_cm`` ahead of the
    drawing's origin (the dock's front is at 2.35 m), and probe P-001 straight ahead above the rack."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 5
    _blocks(doc)
    _room(doc, 1000, 600)
    msp = doc.modelspace()
    msp.add_lwpolyline([(rack_x_cm, 100), (rack_x_cm + 100, 100), (rack_x_cm + 100, 300), (rack_x_cm, 300)],
                       close=True, dxfattribs={"layer": "RACKS"})
    msp.add_blockref("DOCK", (200, 200), dxfattribs={"layer": "DOCK"}).add_auto_attribs({"NAME": "D1"})
    msp.add_blockref("FLAME_PROBE", (300, 200), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": "P-001"})
    doc.saveas(path)
    return path


def _aisles_by_the_wall(path: Path) -> Path:
    """Three rows of racks 1.03 m apart (metres), the dock in the cross aisle by the west wall: at a 30 cm grid
    its nearest free cell lies outside the building, 1.7 m away through the wall."""
    doc = small.new_drawing()
    msp = doc.modelspace()
    aisle, cross, length, depth = 1.03, 1.45, 10.0, 1.2
    width, height = length + 2 * cross, aisle + 3 * (depth + aisle)
    small.walls(msp, width, height)
    for row in range(3):
        y = aisle + row * (depth + aisle)
        small.rect(msp, cross, y, cross + length, y + depth, "RACKS")
    small.dock(msp, cross / 2, aisle / 2 + 0.3, 90)
    for k, y in enumerate((aisle / 2, aisle + depth + aisle / 2), 1):
        small.probe(msp, cross + length - 0.5, y, f"P-{k:03d}")
    small.probe(msp, 0.5, height - 0.6, "P-007")
    doc.saveas(path)
    return path


@pytest.mark.parametrize("rack_x_cm, clearance", [(230, "0.000"), (244, "0.090")])
def test_a_dock_whose_body_is_within_the_safety_distance_gives_no_route(tmp_path: Path, capsys, rack_x_cm: float,
                                                                          clearance: str) -> None:
    """The body at the dock overlaps the rack (0.30 m ahead of its centre), or comes 0.09 m from it: the route of no
    length to the probe straight ahead passed with the centre's 0.30 / 0.44 m; now plan, alarm and coverage all
    refuse it in one line naming the rack, the clearance and the fix."""
    drawing = str(_facing_rack(tmp_path / "dock.dxf", rack_x_cm))
    for argv in (["plan", drawing, "--probe", "P-001", "--quiet", "--out", str(tmp_path / "plan")],
                 ["alarm", "P-001", drawing, "--no-sim"],
                 ["coverage", drawing, "--sim", "none", "--quiet", "--out", str(tmp_path / "cov")]):
        assert main(argv) == 2, argv[0]
        err = capsys.readouterr().err.strip().splitlines()[-1]
        assert f"dock D1: the robot's body comes within {clearance} m of RACKS" in err, (argv[0], err)
        assert "move the dock away from it" in err


def test_a_route_of_no_length_is_judged_by_the_body_where_it_stands(tmp_path: Path) -> None:
    """With a safety distance the dock keeps (5 cm), the probe straight ahead is served where the robot stands: the
    twin's body clearance is the footprint's 0.09 m from the rack, not the centre's 0.44 m."""
    drawing = _facing_rack(tmp_path / "dock.dxf", 244)
    out = tmp_path / "run"
    assert main(["run", str(drawing), "--probe", "P-001", "--safety", "5cm", "--quiet", "--out", str(out)]) == 0
    smoothed = json.loads((out / "result.json").read_text())["paths"]["smoothed"]
    assert smoothed["length_m"] == 0.0
    assert smoothed["sim"]["min_clearance_m"] == pytest.approx(0.09, abs=1e-4)


def test_standing_still_measures_the_footprint_and_an_overlap_is_a_collision() -> None:
    from cad_import.layout import Layout
    from firetwin.config import RunConfig
    from firetwin.stages import standing_still

    layout = Layout.from_polygons({"RACKS": shapely.box(2.3, 1.0, 3.3, 3.0)})
    config = RunConfig(simulate=False)
    overlapping = standing_still(layout, config, np.array([2.0, 2.0]), 0.0)
    assert overlapping.min_clearance_m == 0.0 and [c.layer for c in overlapping.collisions] == ["RACKS"]
    clear = standing_still(layout, config, np.array([1.5, 2.0]), 0.0)  # front at 1.85: 0.45 m from the rack
    assert clear.min_clearance_m == pytest.approx(0.45) and not clear.collisions
    # without a heading the body may stand any way: the circle of its corners, 0.8 - hypot(0.35, 0.3)
    anyway = standing_still(layout, config, np.array([1.5, 2.0]), None)
    assert anyway.min_clearance_m == pytest.approx(0.8 - math.hypot(0.35, 0.30))


def test_a_dock_joined_to_its_free_cell_through_the_wall_gives_no_route(tmp_path: Path, capsys) -> None:
    """At a 30 cm grid the dock's nearest free cell lies outside the building: the route left through the wall to
    an approach point outside and passed without the twin. Now no command passes it (the way from the dock crosses
    the wall, and the probe is behind the wall from outside), and at 10 cm the route stays in the building."""
    drawing = str(_aisles_by_the_wall(tmp_path / "aisles.dxf"))
    for argv in (["plan", drawing, "--cell", "30cm", "--probe", "P-007", "--quiet", "--out", str(tmp_path / "p")],
                 ["alarm", "P-007", drawing, "--cell", "30cm", "--no-sim"]):
        assert main(argv) in (1, 2), argv[0]
        err = capsys.readouterr().err.strip().splitlines()[-1]
        assert "WALLS" in err or "behind a wall" in err, err
    # at 10 cm the dock's own cell is free: the same drawing plans, inside the building
    assert main(["plan", drawing, "--probe", "P-007", "--quiet", "--out", str(tmp_path / "fine")]) == 0
    route = json.loads((tmp_path / "fine" / "result.json").read_text())["paths"]["smoothed"]["waypoints_m"]
    assert all(0.0 < x < 12.9 and 0.0 < y < 7.7 for x, y in route)


def test_the_first_segment_is_measured_with_the_body_it_sweeps() -> None:
    """start_clearance: the footprint at the start, the rotation to the first segment and the segment's swept
    footprint; a first segment through a wall (the join of a dock to a free cell behind it) measures 0."""
    from firetwin.route import start_clearance
    from twin.types import RobotSpec

    robot = RobotSpec.for_footprint(0.7, 0.6)
    wall = shapely.box(-1.1, -2.0, -0.9, 2.0)
    through = start_clearance(wall, robot, (0.0, 0.0), math.pi / 2, np.array([[0.0, 0.0], [-2.0, 0.0]]), math.pi)
    assert through == 0.0
    # along the wall instead: the body 0.9 - 0.3 from it all the way, and 0.9 - 0.35 facing it before the rotation
    along = start_clearance(wall, robot, (0.0, 0.0), 0.0, np.array([[0.0, 0.0], [0.0, 1.5]]), math.pi / 2)
    assert along == pytest.approx(0.9 - math.hypot(0.35, 0.30), abs=0.01)  # the rotation's corners reach farthest
    assert start_clearance(wall, robot, (0.0, 0.0), math.pi / 2, np.array([[0.0, 0.0], [0.0, 1.5]]),
                           math.pi / 2) == pytest.approx(0.6)
