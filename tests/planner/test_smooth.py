"""Smoothing: subsequence with the same endpoints, line of sight kept, never longer, never more turns;
the paper's claim that inflection-first needs fewer line-of-sight checks than node-by-node."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planner
from firetwin.errors import ConfigError


@st.composite
def grid_path(draw):
    rows = draw(st.integers(3, 30))
    cols = draw(st.integers(3, 30))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.35]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < density
    free = np.argwhere(~blocked)
    if len(free) < 2:
        blocked[0, 0] = blocked[-1, -1] = False
        free = np.argwhere(~blocked)
    start = tuple(free[draw(st.integers(0, len(free) - 1))])
    goal = tuple(free[draw(st.integers(0, len(free) - 1))])
    moves = draw(st.sampled_from(["8-safe", "4"]))
    try:
        cells = planner.astar(blocked, start, goal, moves=moves).cells
    except planner.NoPathError:
        cells = None
    return blocked, cells


def _is_subsequence(sub, seq):
    it = iter(map(tuple, seq))
    return all(any(s == x for x in it) for s in map(tuple, sub))


@pytest.mark.parametrize("method", ["inflection-floyd", "all-nodes", "none"])
@settings(max_examples=150, deadline=None)
@given(case=grid_path())
def test_smoothing_properties(method, case):
    blocked, cells = case
    if cells is None:
        return
    res = planner.smooth_with_stats(blocked, cells, method=method)
    out = res.cells
    assert tuple(out[0]) == tuple(cells[0]) and tuple(out[-1]) == tuple(cells[-1])
    assert _is_subsequence(out, cells)
    np.testing.assert_array_equal(cells[res.indices], out)
    for a, b in zip(out[:-1], out[1:]):
        assert planner.line_of_sight(blocked, a, b)
    raw, smoothed = planner.path_metrics(cells), planner.path_metrics(out)
    assert smoothed.length <= raw.length + 1e-9
    assert smoothed.inflection_points <= raw.inflection_points
    assert res.los_checks >= 0


def test_inflection_first_needs_fewer_checks_than_node_by_node():
    # a long corridor path with few turns: node-by-node tests nearly every node, inflection-first only the turns
    blocked = np.zeros((60, 120), bool)
    blocked[10:60, 30] = True
    blocked[0:50, 70] = True
    cells = planner.astar(blocked, (55, 2), (5, 117)).cells
    floyd = planner.smooth_with_stats(blocked, cells, method="inflection-floyd")
    nodes = planner.smooth_with_stats(blocked, cells, method="all-nodes")
    assert floyd.los_checks < nodes.los_checks / 3
    assert len(nodes.cells) >= 3 and len(floyd.cells) >= 3  # both had to go around the walls


def test_paper_example_walk_back_from_the_blocking_inflection_point():
    # an L-shaped corridor: from the goal the corner inflection point is visible, the next (start) is not, so the
    # method walks back from the start toward the corner and fixes the farthest visible node
    blocked = np.ones((7, 12), bool)
    blocked[1:3, 1:11] = False  # horizontal corridor, rows 1-2
    blocked[1:6, 9:11] = False  # vertical corridor down, cols 9-10
    cells = np.array([(1, c) for c in range(1, 10)] + [(r, 9) for r in range(2, 6)])
    assert not planner.line_of_sight(blocked, tuple(cells[-1]), tuple(cells[0]))
    res = planner.smooth_with_stats(blocked, cells, method="inflection-floyd")
    for a, b in zip(res.cells[:-1], res.cells[1:]):
        assert planner.line_of_sight(blocked, a, b)
    assert len(res.cells) == 3
    # the middle waypoint is the node farthest from the goal still visible from it (checked directly)
    visible = [i for i in range(len(cells)) if planner.line_of_sight(blocked, tuple(cells[-1]), tuple(cells[i]))]
    assert res.indices[1] == min(visible)


def test_straight_and_trivial_paths():
    free = np.zeros((5, 5), bool)
    straight = np.array([(0, c) for c in range(5)])
    res = planner.smooth_with_stats(free, straight)
    assert res.cells.tolist() == [[0, 0], [0, 4]] and res.los_checks == 1
    assert planner.smooth(free, straight[:1]).tolist() == [[0, 0]]
    with pytest.raises(ConfigError, match="method"):
        planner.smooth(free, straight, method="spline")
