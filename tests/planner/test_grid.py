"""OccupancyGrid: extent and conversion, exact conservative inflation, the centre rasterisation's guarantee, budget."""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

import planner
from cad_import.layout import Layout
from basis.errors import ConfigError


def _room(obstacle) -> Layout:
    walls = box(0, 0, 6, 5).difference(box(0.2, 0.2, 5.8, 4.8))
    return Layout.from_polygons({"WALLS": walls, "SHELF": obstacle})


def _cell_boxes(grid):
    rows, cols = np.indices(grid.shape)
    x0 = grid.origin_xy[0] + cols * grid.cell_m
    y0 = grid.origin_xy[1] + rows * grid.cell_m
    return shapely.box(x0, y0, x0 + grid.cell_m, y0 + grid.cell_m)


def test_extent_origin_and_conversion_round_trip():
    grid = planner.OccupancyGrid.from_layout(_room(box(2, 2, 2.6, 4)), 0.1, clearance_m=0.3)
    assert grid.shape == (50, 60)
    assert grid.origin_xy == (0.0, 0.0)
    assert grid.blocked.flags.writeable is False
    with pytest.raises(ValueError):
        grid.blocked[0, 0] = False
    cells = np.array([[0, 0], [10, 25], [49, 59]])
    xy = grid.cell_to_world(cells)
    np.testing.assert_allclose(xy[1], [2.55, 1.05])
    np.testing.assert_array_equal(grid.world_to_cell(xy), cells)
    assert grid.world_to_cell((6.0, 5.0)) == (49, 59)  # the far edge belongs to the last cell
    assert grid.in_bounds((6.0, 5.0)) and not grid.in_bounds((6.01, 1.0))
    assert grid.cell_to_world((0, 0)) == pytest.approx((0.05, 0.05))


@settings(max_examples=25, deadline=None)
@given(
    cx=st.floats(1.5, 4.5),
    cy=st.floats(1.5, 3.5),
    half=st.floats(0.05, 0.6),
    angle=st.floats(0, 90),
    cell=st.sampled_from([0.07, 0.1, 0.13]),
    clearance=st.floats(0.0, 0.5),
)
def test_conservative_free_cells_are_a_whole_clearance_away(cx, cy, half, angle, cell, clearance):
    square = shapely.affinity.rotate(box(cx - half, cy - half, cx + half, cy + half), angle)
    layout = _room(square)
    grid = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=clearance)
    boxes = _cell_boxes(grid)
    dist = shapely.distance(boxes, layout.obstacles)
    free = ~grid.blocked
    assert np.all(dist[free] >= clearance - 1e-9)
    # exact, not just safe: every blocked cell is touching or within the clearance (up to float32 rounding)
    blocked = grid.blocked
    assert np.all((dist[blocked] < clearance + 1e-6) | (dist[blocked] <= 1e-6))
    assert grid.guaranteed_clearance_m == clearance
    # the distance field is the exact square distance within the clip
    np.testing.assert_allclose(grid.obstacle_distance_m, np.minimum(dist, grid.distance_clip_m), atol=1e-5)


def test_a_smoothed_path_keeps_the_clearance_everywhere():
    layout = _room(box(2.0, 1.5, 3.0, 3.5))
    for clearance in (0.25, 0.45):
        res = planner.plan(layout, (0.8, 2.5), (5.2, 2.5), cell_m=0.05, clearance_m=clearance)
        assert res.min_clearance_m >= clearance - 1e-9
        assert res.raw_min_clearance_m >= clearance - 1e-9
        direct = shapely.distance(shapely.LineString(res.smoothed_xy), layout.obstacles)
        assert res.min_clearance_m == pytest.approx(direct)


@pytest.mark.parametrize("cell", [0.1, 0.2])
def test_centre_rasterisation_states_what_it_guarantees(cell):
    clearance = 0.3
    layout = _room(shapely.affinity.rotate(box(2, 1.5, 3.4, 3.3), 30))
    grid = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=clearance, rasterisation="centre")
    assert grid.rasterisation == "centre"
    assert grid.guaranteed_clearance_m == pytest.approx(clearance - cell / math.sqrt(2))
    rows, cols = np.indices(grid.shape)
    centres = shapely.points(*grid.cell_to_world(np.stack([rows, cols], -1)).reshape(-1, 2).T).reshape(grid.shape)
    centre_dist = shapely.distance(centres, layout.obstacles)
    assert np.all(centre_dist[~grid.blocked] >= clearance - 1e-6)  # the paper's rule
    # the guarantee: every point of a free cell's square (what a line-of-sight path can touch)
    square_dist = shapely.distance(_cell_boxes(grid), layout.obstacles)
    free = ~grid.blocked
    assert np.all(square_dist[free] >= grid.guaranteed_clearance_m - 1e-6)
    # and it is tight: some free cell's square comes within a fifth of a cell of the bound
    assert square_dist[free].min() < grid.guaranteed_clearance_m + 0.2 * cell
    # the conservative grid never frees a cell the centre grid blocks
    conservative = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=clearance)
    assert not (~conservative.blocked & grid.blocked).any()


def test_inflate_composes_and_matches_building_directly():
    layout = _room(Point(3, 2.5).buffer(0.4))
    base = planner.OccupancyGrid.from_layout(layout, 0.05)
    inflated = planner.inflate(base, 0.35)
    direct = planner.OccupancyGrid.from_layout(layout, 0.05, clearance_m=0.35)
    np.testing.assert_array_equal(inflated.blocked, direct.blocked)
    assert inflated.clearance_m == 0.35 and base.clearance_m == 0.0
    assert inflated.blocked.sum() > base.blocked.sum()
    shrunk = planner.inflate(direct, 0.1)  # reuses the field
    np.testing.assert_array_equal(shrunk.blocked, planner.OccupancyGrid.from_layout(layout, 0.05, clearance_m=0.1).blocked)


def test_memory_budget_is_refused_before_allocating():
    layout = _room(box(2, 2, 2.6, 4))
    with pytest.raises(planner.GridTooLargeError, match=r"= 120,000,000 cells.*memory budget of 1,024 MiB") as info:
        planner.OccupancyGrid.from_layout(layout, 0.0005)  # 10000 x 12000 cells x 33 B > 1 GiB
    assert isinstance(info.value, planner.PlanningError)
    with pytest.raises(planner.GridTooLargeError, match="memory budget of 1 MiB"):
        planner.OccupancyGrid.from_layout(layout, 0.01, memory_budget_bytes=2**20)


def test_bad_parameters():
    layout = _room(box(2, 2, 2.6, 4))
    with pytest.raises(ConfigError, match="cell_m"):
        planner.OccupancyGrid.from_layout(layout, 0.0)
    with pytest.raises(ConfigError, match="clearance_m"):
        planner.OccupancyGrid.from_layout(layout, 0.1, clearance_m=-1)
    with pytest.raises(ConfigError, match="rasterisation"):
        planner.OccupancyGrid.from_layout(layout, 0.1, rasterisation="exact")


def test_world_to_cell_units_is_the_conversion_world_to_cell_and_the_rasteriser_use():
    from planner.inflate import _edges_in_cell_units

    origin, cell = (-1.5, 2.0), 0.25
    pts = np.array([(-1.5, 2.0), (-1.0, 2.75), (0.3, 4.1)])
    units = planner.world_to_cell_units(pts, origin, cell)
    np.testing.assert_allclose(units, [(0.0, 0.0), (2.0, 3.0), (7.2, 8.4)])
    assert units.shape == (3, 2) and planner.world_to_cell_units(pts[1], origin, cell).shape == (2,)
    grid = planner.OccupancyGrid(
        blocked=np.zeros((12, 10), bool), origin_xy=origin, cell_m=cell, clearance_m=0.0, guaranteed_clearance_m=0.0,
        rasterisation="conservative", obstacle_distance_m=np.ones((12, 10)), distance_clip_m=1.0, obstacles=None,
    )
    inside = pts[1:]
    np.testing.assert_array_equal(grid.world_to_cell(inside), np.floor(units[1:, ::-1]).astype(int))
    # the rasteriser's edge coordinates are the same units: a box's ring in metres lands on its corners in cells
    edges = _edges_in_cell_units(box(-1.0, 2.5, 0.0, 3.0), origin, cell)
    corners = planner.world_to_cell_units([(-1.0, 2.5), (0.0, 2.5), (0.0, 3.0), (-1.0, 3.0)], origin, cell)
    assert {tuple(np.round(e, 9)) for e in edges[:, :2]} == {tuple(np.round(c, 9)) for c in corners}


@pytest.mark.parametrize("origin", [(-1.44, -1.44), (512344.23, 5412344.45), (-3.2e6, 7.9e6)])
def test_world_to_cell_near_the_top_edge_does_not_depend_on_where_the_grid_lies(origin):
    """A point 1 m below the upper edge lies in its own row wherever the grid is (a georeferenced drawing at
    5,412 km put every point within 54 m of the edge on the last row: the dock of the reference warehouse, and no
    probe was reachable); a point on the edge is on the last row."""
    rows, cols, cell = 143, 159, 0.3
    grid = planner.OccupancyGrid(
        blocked=np.zeros((rows, cols), bool), origin_xy=origin, cell_m=cell, clearance_m=0.0,
        guaranteed_clearance_m=0.0, rasterisation="conservative", obstacle_distance_m=np.ones((rows, cols)),
        distance_clip_m=1.0, obstacles=None,
    )
    x0, y0 = origin
    below = (x0 + 6.65, y0 + rows * cell - 1.0)
    expected = (int((rows * cell - 1.0) // cell), int(6.65 // cell))
    assert grid.world_to_cell(below) == expected
    assert tuple(grid.world_to_cell(np.array([below, below]))[0]) == expected
    assert grid.world_to_cell((x0 + cols * cell, y0 + rows * cell)) == (rows - 1, cols - 1)


def test_cell_rect_to_world_matches_the_union_of_the_cells_and_broadcasts():
    grid = planner.OccupancyGrid.from_layout(_room(box(2, 2, 2.6, 4)), 0.1, clearance_m=0.3)
    boxes = _cell_boxes(grid)
    rng = np.random.default_rng(7)
    rows, cols = grid.shape
    r0 = rng.integers(0, rows, 40)
    c0 = rng.integers(0, cols, 40)
    nr = rng.integers(1, rows - r0 + 1)
    nc = rng.integers(1, cols - c0 + 1)
    x0, y0, w, h = grid.cell_rect_to_world(c0, r0, nc, nr)
    assert all(a.shape == (40,) for a in (x0, y0, w, h))
    for i in range(40):
        union = shapely.union_all(boxes[r0[i] : r0[i] + nr[i], c0[i] : c0[i] + nc[i]].ravel())
        np.testing.assert_allclose((x0[i], y0[i], x0[i] + w[i], y0[i] + h[i]), union.bounds, atol=1e-9)
        assert union.area == pytest.approx(w[i] * h[i], rel=1e-9)
    one = grid.cell_rect_to_world(int(c0[0]), int(r0[0]), 1, 1)
    assert all(type(v) is float for v in one)
    assert one == pytest.approx(grid.cell_box((int(r0[0]), int(c0[0])))[:2] + (grid.cell_m, grid.cell_m))
    # scalars broadcast against arrays: one row of single cells
    xs, ys, ws, hs = grid.cell_rect_to_world(np.arange(3), 5, 1, 1)
    np.testing.assert_allclose(xs, grid.cell_to_world(np.array([(5, 0), (5, 1), (5, 2)]))[:, 0] - grid.cell_m / 2)
    assert ys.shape == ws.shape == hs.shape == (3,)
