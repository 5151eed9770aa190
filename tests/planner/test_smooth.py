"""Smoothing: subsequence with the same endpoints, line of sight kept, never longer, never more turns;
the paper's claim that inflection-first needs fewer line-of-sight checks than node-by-node."""
from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planner
from basis.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]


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
    k = len(cells)
    if method == "none" or k <= 2:
        assert res.los_checks == 0
    else:
        # the first candidate is always checked, and every kept shortcut (a segment skipping nodes) was proved by a
        # check of its own (single raw steps are visible on "4" / "8-safe" paths and may be kept unchecked)
        shortcuts = int(np.count_nonzero(np.diff(res.indices) >= 2))
        assert res.los_checks >= max(1, shortcuts)
    if method == "all-nodes":
        assert res.los_checks <= k - 1  # each check either drops a node or ends a segment
        ref_idx, ref_checks = _all_nodes_reference(blocked, cells)
        assert res.indices.tolist() == ref_idx and res.los_checks == ref_checks


def _all_nodes_reference(blocked, cells):
    """Node-by-node backtracking written out with the public line_of_sight: (indices, checks)."""
    keep, checks, anchor = [len(cells) - 1], 0, len(cells) - 1
    while anchor > 0:
        node = anchor - 1
        while node > 0:
            checks += 1
            if not planner.line_of_sight(blocked, cells[anchor], cells[node - 1]):
                break
            node -= 1
        anchor = node
        keep.append(anchor)
    return keep[::-1], checks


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


# ------------------------------------------------------------------------------------------------ input validation
@pytest.mark.slow
def test_far_out_of_range_cell_raises_instead_of_crashing_the_process():
    # before validation this read far outside the array in the compiled kernel and killed the process (SIGSEGV)
    code = textwrap.dedent(
        """
        import numpy as np, planner
        try:
            planner.smooth(np.zeros((3, 3), bool), [(0, 0), (1, 1), (400000000, 400000000)])
        except planner.OutOfBoundsError as exc:
            print("raised:", exc)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "raised: cells[2]=(row 400000000, col 400000000) is outside the 3 x 3 grid" in proc.stdout


@pytest.mark.parametrize(
    "cells, bad",
    [
        ([(0, 0), (0, 1), (-1, 2), (-2, 2)], 2),  # negative rows used to wrap around silently
        ([(1, 1), (2, 2), (3, 3)], 2),  # one past the last row and column
        ([(2, 1), (2, 2), (2, 3)], 2),  # one past the last column only
        ([(0, -1), (0, 0), (0, 1)], 0),  # a negative column at the start
    ],
)
@pytest.mark.parametrize("method", ["inflection-floyd", "all-nodes", "none"])
def test_cells_outside_the_grid_raise_out_of_bounds_naming_the_index(cells, bad, method):
    free = np.zeros((3, 3), bool)
    assert not all(0 <= r < 3 and 0 <= c < 3 for r, c in cells)
    with pytest.raises(planner.OutOfBoundsError, match=rf"cells\[{bad}\]=\(row {cells[bad][0]}, col {cells[bad][1]}\).*3 x 3"):
        planner.smooth_with_stats(free, cells, method=method)
    with pytest.raises(planner.OutOfBoundsError):
        planner.smooth(free, cells, method=method)


@st.composite
def walk_around_a_grid(draw):
    """A chain of 8-neighbour steps that starts anywhere near a free grid and may leave it."""
    rows, cols = draw(st.integers(1, 8)), draw(st.integers(1, 8))
    start = (draw(st.integers(-2, rows + 1)), draw(st.integers(-2, cols + 1)))
    steps = draw(st.lists(st.sampled_from([(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]), max_size=12))
    cells = [start]
    for dr, dc in steps:
        cells.append((cells[-1][0] + dr, cells[-1][1] + dc))
    return np.zeros((rows, cols), bool), cells


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(case=walk_around_a_grid())
def test_out_of_bounds_is_raised_exactly_when_a_cell_leaves_the_grid(case):
    free, cells = case
    rows, cols = free.shape
    outside = [i for i, (r, c) in enumerate(cells) if not (0 <= r < rows and 0 <= c < cols)]
    if outside:
        with pytest.raises(planner.OutOfBoundsError, match=rf"cells\[{outside[0]}\]="):
            planner.smooth_with_stats(free, cells)
    else:
        res = planner.smooth_with_stats(free, cells)
        assert tuple(res.cells[0]) == cells[0] and tuple(res.cells[-1]) == cells[-1]


def test_malformed_inputs_raise_config_error_naming_the_parameter():
    free = np.zeros((4, 4), bool)
    path = [(0, 0), (1, 1), (2, 2)]
    with pytest.raises(ConfigError, match="blocked must be a 2-D"):
        planner.smooth(free.ravel(), path)
    with pytest.raises(ConfigError, match="blocked must be a 2-D"):
        planner.smooth(free[None], path)
    for bad in ([0, 0, 1], [(0, 0, 0), (1, 1, 1)], np.zeros((0, 2), int), [[(0, 0)], [(1, 1)]]):
        with pytest.raises(ConfigError, match=r"cells must be a \(k, 2\) array"):
            planner.smooth(free, bad)
    for bad in ([(0, 0), (0.5, 1)], np.array([(0.0, 0.0), (1.0, 1.0)]), np.array([(True, False), (False, True)])):
        with pytest.raises(ConfigError, match="cells must hold integer"):
            planner.smooth_with_stats(free, bad)
    with pytest.raises(ConfigError, match=r"cells must be a \(k, 2\) array"):
        planner.inflection_indices([0, 1, 2, 3])
    # integer dtypes other than int64 are fine
    assert planner.smooth(free, np.array(path, dtype=np.uint8)).tolist() == [[0, 0], [2, 2]]


def test_blocked_cells_and_jumps_raise_config_error_naming_the_index():
    grid = np.zeros((4, 6), bool)
    grid[1, 2] = True
    with pytest.raises(ConfigError, match=r"cells\[2\]=\(row 1, col 2\) is a blocked cell"):
        planner.smooth_with_stats(grid, [(1, 0), (1, 1), (1, 2), (1, 3)])
    with pytest.raises(ConfigError, match=r"cells\[1\]=\(row 0, col 1\) and cells\[2\]=\(row 0, col 3\) are not 8-neighbours"):
        planner.smooth_with_stats(grid, [(0, 0), (0, 1), (0, 3)], method="none")
    with pytest.raises(ConfigError, match=r"cells\[0\].*cells\[1\].*not 8-neighbours"):
        planner.smooth(grid, [(3, 3), (3, 3), (3, 4)])  # a repeated cell is not a step
    with pytest.raises(ConfigError, match="not 8-neighbours"):
        planner.smooth(grid, [(0, 0), (2, 2)])  # also for two-cell paths, which are returned unchanged otherwise
