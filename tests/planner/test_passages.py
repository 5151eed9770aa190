"""Passages of layouts built in code: doors, a dead-end aisle, the cuts that close them."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from firetwin.config import RunConfig
from firetwin.stages import grid_stage
from planner.passages import find_passages, thin
from tests.firetwin._resilience_layouts import dead_end, dock_door, outer_walls, two_doors

CONFIG = RunConfig(simulate=False)


def _grid(layout):  # type: ignore[no-untyped-def]
    return grid_stage(layout, CONFIG).grid


def test_thin_keeps_one_connected_line_of_a_bar() -> None:
    mask = np.zeros((9, 30), bool)
    mask[2:7, 2:28] = True
    skeleton = thin(mask)
    assert skeleton.any() and not (skeleton & ~mask).any()
    assert skeleton.sum(axis=0).max() == 1  # one cell wide
    assert ndimage.label(skeleton, structure=np.ones((3, 3)))[1] == 1


def test_two_doors_are_found_as_doors_of_their_width() -> None:
    layout = two_doors()
    grid = _grid(layout)
    passages = find_passages(grid, layout, docks_xy=[(3.0, 5.0)])
    doors = [p for p in passages if p.kind == "door"]
    assert len(doors) == 2
    centres = sorted(float(np.mean(p.skeleton_xy[:, 1])) for p in doors)
    assert centres[0] == pytest.approx(2.8, abs=0.6) and centres[1] == pytest.approx(7.2, abs=0.6)
    for door in doors:
        assert door.width_m == pytest.approx(1.6, abs=0.15)
        assert "wall" in door.name


@pytest.mark.parametrize("index", [0, 1])
def test_a_door_cut_separates_the_rooms_through_that_door(index: int) -> None:
    layout = two_doors()
    grid = _grid(layout)
    doors = [p for p in find_passages(grid, layout) if p.kind == "door"]
    free = ~np.asarray(grid.blocked)
    other = doors[1 - index]
    closed = free & ~doors[index].cut_mask(grid.shape, 0) & ~other.cut_mask(grid.shape, 0)
    labels, _count = ndimage.label(closed, structure=np.ones((3, 3)))
    west, east = grid.world_to_cell((3.0, 5.0)), grid.world_to_cell((16.0, 5.0))
    assert labels[west] != labels[east]  # both doors cut: the rooms are apart
    opened = free & ~doors[index].cut_mask(grid.shape, 0)
    labels, _count = ndimage.label(opened, structure=np.ones((3, 3)))
    assert labels[west] == labels[east]  # one door cut: the other still connects


def test_dead_end_aisle_is_cut_at_its_mouth() -> None:
    layout = dead_end()
    grid = _grid(layout)
    passages = find_passages(grid, layout, docks_xy=[(2.0, 2.0)])
    aisles = [p for p in passages if p.dead_end and "shelf rows 1 and 2" in p.name]
    assert len(aisles) == 1
    aisle = aisles[0]
    assert aisle.kind == "dead-end aisle" and len(aisle.cuts) == 1
    assert aisle.width_m == pytest.approx(1.6, abs=0.15)
    cut_x = grid.cell_to_world(aisle.cuts[0])[:, 0]
    assert float(np.max(cut_x)) < 9.0  # at the mouth (x 5), not deep in the aisle
    assert "shelf row" in aisle.name and "x " in aisle.name


def test_dock_floor_is_never_cut() -> None:
    layout = two_doors()
    grid = _grid(layout)
    for passage in find_passages(grid, layout, docks_xy=[(3.0, 5.0)]):
        for cells in passage.cuts:
            xy = grid.cell_to_world(cells)
            assert float(np.min(np.hypot(xy[:, 0] - 3.0, xy[:, 1] - 5.0))) > 1.5


def _start_cell(grid, xy):  # type: ignore[no-untyped-def]
    """The cell a route from a dock at ``xy`` starts on (as planner.costfield.cost_field starts it)."""
    from planner.plan import nearest_free_cell

    cell = grid.world_to_cell(xy)
    return cell if not grid.blocked[cell] else nearest_free_cell(grid, xy)[0]


# the dock 5 m, 1 m, 0.7 m, 0.5 m from the door's wall (x 8.0), and 0.2 m: its cell blocked by the wall's inflation,
# the routes start from the free cell nearest it, in the door's own way
@pytest.mark.parametrize("dock_x", [3.0, 7.0, 7.3, 7.5, 7.8])
def test_a_door_right_beside_the_dock_is_found_and_its_cuts_close_it(dock_x: float) -> None:
    layout = dock_door(dock_x)
    grid = _grid(layout)
    dock = (dock_x, 4.0)
    doors = [p for p in find_passages(grid, layout, docks_xy=[dock]) if p.kind == "door"]
    assert len(doors) == 1, [p.name for p in find_passages(grid, layout, docks_xy=[dock])]
    door = doors[0]
    assert float(np.mean(door.skeleton_xy[:, 0])) == pytest.approx(8.1, abs=0.6)
    assert door.cuts
    free = ~np.asarray(grid.blocked)
    start = _start_cell(grid, dock)
    east = grid.world_to_cell((13.25, 4.0))
    for index, cells in enumerate(door.cuts):
        closed = free & ~door.cut_mask(grid.shape, index)
        assert closed[start], "a cut never covers the dock's start cell"
        labels, _count = ndimage.label(closed, structure=np.ones((3, 3)))
        assert labels[start] != labels[east], f"cut {index} leaves the rooms connected"


def test_a_cut_reaching_into_the_dock_floor_moves_along_its_passage_out_of_it() -> None:
    """The dead-end aisle's mouth (x 5) is 1 m from the dock: its cut moves into the aisle, off the floor within
    DOCK_FLOOR_M of the dock (where the robot turns out of its dock), and still closes the aisle."""
    from shapely.geometry import box

    from cad_import import Layout
    from planner.passages import DOCK_FLOOR_M

    shelves = box(5, 3, 20, 6).union(box(5, 7.6, 20, 10))
    layout = Layout.from_polygons({"WALLS": outer_walls(20, 10), "SHELVES": shelves},
                                  probes={"P-END": (18.5, 6.8)}, docks={"DOCK-A": (4.0, 6.8, 0.0)})
    grid = _grid(layout)
    aisle = next(p for p in find_passages(grid, layout, docks_xy=[(4.0, 6.8)])
                 if p.dead_end and "shelf rows 1 and 2" in p.name)
    assert len(aisle.cuts) == 1
    xy = grid.cell_to_world(aisle.cuts[0])
    assert float(np.min(np.hypot(xy[:, 0] - 4.0, xy[:, 1] - 6.8))) > DOCK_FLOOR_M
    closed = ~np.asarray(grid.blocked) & ~aisle.cut_mask(grid.shape, 0)
    labels, _count = ndimage.label(closed, structure=np.ones((3, 3)))
    assert labels[grid.world_to_cell((4.0, 6.8))] != labels[grid.world_to_cell((18.5, 6.8))]


@pytest.mark.slow
def test_reference_warehouse_passages_include_both_doors_and_the_aisles() -> None:
    from firetwin.stages import load_stage

    layout = load_stage(CONFIG)
    grid = _grid(layout)
    passages = find_passages(grid, layout, docks_xy=[(5.2, 39.2)])
    assert 40 <= len(passages) <= 90
    doors = [p for p in passages if p.kind == "door"]
    centres = sorted((round(float(np.mean(p.skeleton_xy[:, 0]))), round(float(np.mean(p.skeleton_xy[:, 1]))))
                     for p in doors)
    assert (3, 35) in centres or (3, 34) in centres  # the charging-room door (x 2.5-4.0, y 34.5)
    assert (6, 3) in centres or (6, 4) in centres  # the office door (x 6.0, y 2.5-4.0)
    for door in doors:
        assert door.width_m == pytest.approx(1.45, abs=0.1)
    aisles = [p for p in passages if p.kind == "aisle"]
    assert len(aisles) >= 15 and all(p.width_m == pytest.approx(1.5, abs=0.15) for p in aisles)
    assert len({p.id for p in passages}) == len(passages)
