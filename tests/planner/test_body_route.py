"""planner.body_route: routes read back from cost fields, one turning-room grid, batch routes equal single routes."""
from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

import planner
from cad_import.layout import Layout
from planner import body as B
from planner.costfield import cost_field
from planner.plan import resolve_endpoint

BODY = B.body_clearance(0.70, 0.60, 0.10, cell_m=0.05)


def _rooms_and_corridor() -> Layout:
    """Two wide rooms joined by a 1.0 m corridor (room to drive, none to turn) and a 1.0 m dead-end aisle."""
    outline = box(-9, -4, 9, 4)
    free = box(-8.8, -3.8, -2, 3.8).union(box(2, -3.8, 8.8, 3.8))  # west and east rooms
    free = free.union(box(-2.1, -0.5, 2.1, 0.5))  # the corridor
    free = free.union(box(4.5, 3.7, 5.5, 6.0))  # a dead-end aisle north of the east room
    outline = outline.union(box(4, 3.5, 6, 6.5))
    return Layout.from_polygons({"WALLS": outline.difference(free)})


def _same(one: planner.PlanResult, other: planner.PlanResult) -> bool:
    return (np.array_equal(one.raw_cells, other.raw_cells) and np.array_equal(one.smoothed_cells, other.smoothed_cells)
            and one.smoothed_metrics == other.smoothed_metrics and one.raw_metrics == other.raw_metrics
            and one.goal_xy == other.goal_xy)


def test_the_room_grid_keeps_the_corridors_and_drops_the_bands_along_walls():
    layout = _rooms_and_corridor()
    grid = planner.OccupancyGrid.from_layout(layout, 0.05, clearance_m=BODY.grid_clearance_m)
    ready = B.body_grids(layout, grid, BODY)
    room = ready.room
    assert ready.turning.blocked[grid.world_to_cell((0.0, 0.0))]  # no turning room in the corridor ...
    assert not room.blocked[grid.world_to_cell((0.0, 0.0))]  # ... but it is a corridor of the room grid
    assert not room.blocked[grid.world_to_cell((5.0, 5.5))]  # the dead end too
    band = grid.world_to_cell((-5.0, 3.8 - BODY.grid_clearance_m - 0.05))  # along the west room's north wall
    assert not grid.blocked[band] and ready.turning.blocked[band] and room.blocked[band]
    # the room grid connects what the travel grid connects here
    assert B.body_plan(layout, (-6.0, 0.0), (6.0, 0.0), body=BODY, cell_m=0.05, grid=grid, prepared=ready)


def test_a_route_keeps_turning_room_where_the_drawing_has_it():
    layout = _rooms_and_corridor()
    grid = planner.OccupancyGrid.from_layout(layout, 0.05, clearance_m=BODY.grid_clearance_m)
    ready = B.body_grids(layout, grid, BODY)
    result = B.body_plan(layout, (-8.0, 3.0), (8.0, -3.0), body=BODY, cell_m=0.05, grid=grid, prepared=ready)
    cells = result.raw_cells
    outside = ready.turning.blocked[cells[:, 0], cells[:, 1]]
    # the travel-only cells of the route are the corridor's (and its mouths), not the wall bands of the rooms
    xy = grid.cell_to_world(cells[outside])
    assert len(xy) and np.all(np.abs(xy[:, 0]) < 2.9) and np.all(np.abs(xy[:, 1]) < 0.5)


def test_batch_routes_are_the_single_routes_from_the_serving_start():
    layout = _rooms_and_corridor()
    grid = planner.OccupancyGrid.from_layout(layout, 0.05, clearance_m=BODY.grid_clearance_m)
    ready = B.body_grids(layout, grid, BODY)
    sources = [(-6.0, 0.0), (6.0, 0.0)]  # mirror images: many goals are exactly as far from both
    goals = [(x, y) for x in (-8.0, -4.0, -0.5, 0.0, 0.5, 4.0, 8.0) for y in (-3.0, 0.0, 3.0)] + [(5.0, 5.5)]
    for serving in (None, [0] * len(goals)):
        batch = B.body_plans(layout, grid, sources, goals, body=BODY, prepared=ready, start_headings_rad=[0.0, None],
                             serving=serving, snap=True)
        field = cost_field(grid, sources)
        for k, goal in enumerate(goals):
            i = serving[k] if serving is not None else int(field.source[resolve_endpoint(grid, "goal", goal, True)[1]])
            start = grid.cell_to_world(tuple(int(v) for v in field.source_cells[i]))
            try:
                one: planner.PlanResult | Exception = B.body_plan(
                    layout, start, goal, body=BODY, cell_m=0.05, grid=grid, start_heading_rad=[0.0, None][i],
                    snap=True)
            except planner.PlanningError as error:
                one = error
            got = batch[k]
            if isinstance(one, Exception):
                assert type(got) is type(one) and str(got) == str(one)
            else:
                assert isinstance(got, planner.PlanResult) and _same(one, got), goal


@pytest.mark.slow
def test_batch_routes_are_the_single_routes_for_every_probe_of_the_reference_warehouse():
    from cad_import import load_layout
    from warehouse_cad import __file__ as package

    layout = load_layout(str(__import__("pathlib").Path(package).parent / "warehouse.dxf"))
    body = B.body_clearance(0.70, 0.60, 0.15, cell_m=0.1)
    grid = planner.OccupancyGrid.from_layout(layout, 0.1, clearance_m=body.grid_clearance_m)
    ready = B.body_grids(layout, grid, body)
    dock = layout.docks["DOCK-A"]
    goals = [layout.probes[name] for name in sorted(layout.probes)]
    batch = B.body_plans(layout, grid, [dock[:2]], goals, body=body, prepared=ready, start_headings_rad=[dock[2]],
                         driven=("smoothed",), snap=True)
    start = grid.cell_to_world(tuple(int(v) for v in cost_field(grid, [dock[:2]]).source_cells[0]))
    routes = 0
    for goal, got in zip(goals, batch):
        try:
            one: planner.PlanResult | Exception = B.body_plan(
                layout, start, goal, body=body, cell_m=0.1, grid=grid, start_heading_rad=dock[2], snap=True,
                driven=("smoothed",))
        except planner.PlanningError as error:
            one = error
        if isinstance(one, Exception):
            assert type(got) is type(one) and str(got) == str(one)
        else:
            routes += 1
            assert isinstance(got, planner.PlanResult) and _same(one, got)
    assert routes >= 40
