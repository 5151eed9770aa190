"""Jump Point Search (``algorithm="jps"``, 8-safe only): the same optimal cost as A* / an explicit-graph Dijkstra on
random and structured grids and on every MovingAI scenario, a full legal 8-safe cell path, smoothing unchanged."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planner
from basis.errors import ConfigError
from tests.planner._reference import dijkstra_cost
from tests.planner.test_movingai import MOVINGAI, _cases, _load_map, _scenarios


def _assert_legal_8safe_path(blocked, cells, start, goal, cost):
    assert cells.ndim == 2 and cells.shape[1] == 2
    assert tuple(cells[0]) == tuple(start) and tuple(cells[-1]) == tuple(goal)
    assert not blocked[cells[:, 0], cells[:, 1]].any(), "path enters a blocked cell"
    steps = np.diff(cells, axis=0)
    assert np.all(np.abs(steps).max(axis=1) == 1), "a step does not go to a neighbour"
    diagonal_from = cells[:-1][(steps[:, 0] != 0) & (steps[:, 1] != 0)]
    diagonal_step = steps[(steps[:, 0] != 0) & (steps[:, 1] != 0)]
    r, c, dr, dc = diagonal_from[:, 0], diagonal_from[:, 1], diagonal_step[:, 0], diagonal_step[:, 1]
    assert not (blocked[r + dr, c] | blocked[r, c + dc]).any(), "diagonal step passes a blocked corner"
    diagonal = np.abs(steps).sum(axis=1) == 2
    assert cost == pytest.approx(int((~diagonal).sum()) + math.sqrt(2) * int(diagonal.sum()), abs=1e-9)


@st.composite
def random_grid(draw):
    rows = draw(st.integers(1, 24))
    cols = draw(st.integers(1, 24))
    density = draw(st.sampled_from([0.0, 0.1, 0.2, 0.3, 0.45]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < density
    start = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    blocked[start] = blocked[goal] = False
    return blocked, start, goal


@st.composite
def rectangle_grid(draw):
    """Open floors with rectangular obstacles: long straight and diagonal jumps, forced neighbours at box corners."""
    rows = draw(st.integers(8, 48))
    cols = draw(st.integers(8, 48))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = np.zeros((rows, cols), bool)
    for _ in range(draw(st.integers(0, 12))):
        r0, c0 = int(rng.integers(0, rows)), int(rng.integers(0, cols))
        blocked[r0 : r0 + int(rng.integers(1, max(2, rows // 2))), c0 : c0 + int(rng.integers(1, max(2, cols // 2)))] = True
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    start = tuple(int(v) for v in free[draw(st.integers(0, len(free) - 1))])
    goal = tuple(int(v) for v in free[draw(st.integers(0, len(free) - 1))])
    return blocked, start, goal


def _check_against_dijkstra(blocked, start, goal):
    expected = dijkstra_cost(blocked, start, goal, "8-safe")
    if math.isinf(expected):
        with pytest.raises(planner.NoPathError):
            planner.astar(blocked, start, goal, moves="8-safe", algorithm="jps")
        return
    res = planner.astar(blocked, start, goal, moves="8-safe", algorithm="jps")
    assert res.algorithm == "jps"
    assert res.cost == pytest.approx(expected, abs=1e-9)
    _assert_legal_8safe_path(blocked, res.cells, start, goal, res.cost)
    assert 1 <= res.expanded <= blocked.size


@settings(max_examples=300, deadline=None)
@given(case=random_grid())
def test_jps_cost_equals_dijkstra_on_random_grids(case):
    _check_against_dijkstra(*case)


@settings(max_examples=200, deadline=None)
@given(case=rectangle_grid())
def test_jps_cost_equals_dijkstra_on_rectangle_floors(case):
    _check_against_dijkstra(*case)


@pytest.mark.slow
@pytest.mark.parametrize("scen", _cases(), ids=lambda p: p.stem)
def test_jps_matches_every_movingai_optimal_length_and_astar(scen, movingai_astar):
    scenarios = list(_scenarios(scen))
    grid = _load_map(MOVINGAI / scenarios[0][0])
    searched = movingai_astar(scen)  # the session's planner.astar(grid, start, goal, moves="8-safe") of each
    assert [(start, goal) for start, goal, _, _ in searched] == [(start, goal) for _, start, goal, _ in scenarios]
    for (_, start, goal, optimal), (_, _, _, astar) in zip(scenarios, searched):
        res = planner.astar(grid, start, goal, moves="8-safe", algorithm="jps")
        assert abs(res.cost - optimal) <= 1e-6, (scen.name, start, goal, res.cost, optimal)
        assert abs(res.cost - astar.cost) <= 1e-9
        _assert_legal_8safe_path(grid, res.cells, start, goal, res.cost)


def test_movingai_folder_present_or_skip():
    if not MOVINGAI.is_dir():
        pytest.skip(f"MovingAI data not found at {MOVINGAI}")
    assert _cases(), "no .scen files"


def test_jps_expands_only_the_two_endpoints_on_an_open_floor():
    blocked = np.zeros((120, 200), bool)
    res = planner.astar(blocked, (3, 5), (110, 190), algorithm="jps")
    astar = planner.astar(blocked, (3, 5), (110, 190))
    assert res.cost == pytest.approx(astar.cost)
    assert len(res.cells) == len(astar.cells) == 1 + 185  # max(|dr|, |dc|) steps on an open floor
    # nothing forces a turn: the start, the cell where the diagonal jump meets the goal's row, the goal
    assert res.expanded <= 3 < astar.expanded


def test_jps_rejects_other_move_sets_and_unknown_names():
    blocked = np.zeros((3, 3), bool)
    for moves in ("4", "8"):
        with pytest.raises(ConfigError, match="algorithm"):
            planner.astar(blocked, (0, 0), (2, 2), moves=moves, algorithm="jps")
    with pytest.raises(ConfigError, match="algorithm"):
        planner.astar(blocked, (0, 0), (2, 2), algorithm="theta*")


def test_jps_errors_match_astar():
    wall = np.zeros((3, 3), bool)
    wall[:, 1] = True
    with pytest.raises(planner.NoPathError):
        planner.astar(wall, (0, 0), (0, 2), algorithm="jps")
    with pytest.raises(planner.StartOccupiedError):
        planner.astar(wall, (0, 1), (0, 2), algorithm="jps")
    res = planner.astar(wall, (1, 2), (1, 2), algorithm="jps")
    assert res.cost == 0.0 and res.cells.tolist() == [[1, 2]]


def test_keep_expanded_marks_the_closed_jump_points():
    rng = np.random.default_rng(11)
    blocked = rng.random((40, 50)) < 0.2
    blocked[0, 0] = blocked[39, 49] = False
    try:
        res = planner.astar(blocked, (0, 0), (39, 49), algorithm="jps", keep_expanded=True)
    except planner.NoPathError:
        pytest.skip("random grid disconnected")
    assert int(res.expanded_mask.sum()) == res.expanded
    assert not (res.expanded_mask & blocked).any()
    assert res.expanded_mask[0, 0] and res.expanded_mask[39, 49]


@settings(max_examples=100, deadline=None)
@given(case=rectangle_grid())
def test_smoothing_works_unchanged_on_jps_paths(case):
    blocked, start, goal = case
    try:
        res = planner.astar(blocked, start, goal, algorithm="jps")
    except planner.NoPathError:
        return
    for method in ("inflection-floyd", "all-nodes"):
        sm = planner.smooth_with_stats(blocked, res.cells, method=method)
        assert tuple(sm.cells[0]) == start and tuple(sm.cells[-1]) == goal
        for a, b in zip(sm.cells[:-1], sm.cells[1:]):
            assert planner.line_of_sight(blocked, tuple(a), tuple(b))
        assert planner.path_metrics(sm.cells).length <= res.cost + 1e-9


def test_plan_with_jps_equals_astar_cost_and_smooths():
    from shapely.geometry import box

    from cad_import.layout import Layout

    walls = box(0, 0, 6.0, 4.2).difference(box(0.1, 0.1, 5.9, 4.1))
    layout = Layout.from_polygons({"WALLS": walls, "SHELVES": box(2, 0, 2.6, 3.0).union(box(4, 1.0, 4.6, 4.1))})
    args = dict(cell_m=0.1, clearance_m=0.2)
    a = planner.plan(layout, (0.5, 0.5), (5.5, 0.5), **args)
    j = planner.plan(layout, (0.5, 0.5), (5.5, 0.5), algorithm="jps", **args)
    assert j.cost_cells == pytest.approx(a.cost_cells, abs=1e-9)
    assert j.expanded < a.expanded
    assert j.min_clearance_m >= 0.2 - 1e-9
    assert j.smoothed_metrics.length <= j.raw_metrics.length + 1e-9
    with pytest.raises(ConfigError, match="algorithm"):
        planner.plan(layout, (0.5, 0.5), (5.5, 0.5), moves="4", algorithm="jps", **args)
