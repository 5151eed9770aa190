"""MovingAI benchmark: the 8-safe A* reproduces every listed optimal length; the other move sets do not.

The maps and scenarios are vendored in ``tests/data/movingai`` (sources and licence in its README), so the test
runs on a fresh clone and never skips.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import planner

MOVINGAI = Path(__file__).resolve().parents[1] / "data" / "movingai"
MAPS = ("Berlin_1_256", "den312d", "maze-32-32-4", "room-64-64-8", "warehouse-10-20-10-2-1", "warehouse-20-40-10-2-2")


def _load_map(path: Path) -> np.ndarray:
    lines = path.read_text().splitlines()
    height = int(lines[1].split()[1])
    width = int(lines[2].split()[1])
    assert lines[3].strip() == "map"
    rows = lines[4 : 4 + height]
    grid = np.array([[ch not in ".GS" for ch in row[:width]] for row in rows], dtype=bool)
    assert grid.shape == (height, width)
    return grid  # True = blocked (@, O, T, W)


def _scenarios(path: Path):
    for line in path.read_text().splitlines()[1:]:
        if not line.strip():
            continue
        f = line.split("\t")
        sx, sy, gx, gy = (int(v) for v in f[4:8])
        yield f[1], (sy, sx), (gy, gx), float(f[8])  # x = column, y = row


def _cases():
    return sorted(MOVINGAI.glob("*.scen"))


@pytest.mark.parametrize("scen", _cases(), ids=lambda p: p.stem)
def test_eight_safe_matches_every_optimal_length(scen, movingai_astar):
    searched = movingai_astar(scen)  # planner.astar(grid, start, goal, moves="8-safe") of every scenario
    assert len(searched) == len(list(_scenarios(scen))) > 0
    for start, goal, optimal, res in searched:
        assert abs(res.cost - optimal) <= 1e-6, (scen.name, start, goal, res.cost, optimal)


def test_the_vendored_data_is_complete():
    assert sorted(p.stem.rsplit("-even-", 1)[0] for p in _cases()) == sorted(MAPS), MOVINGAI
    for name in MAPS:
        assert (MOVINGAI / f"{name}.map").is_file(), name
    readme = (MOVINGAI / "README.md").read_text()
    assert "movingai.com" in readme and "Licence" in readme


@pytest.mark.parametrize("moves", ["8", "4"])
def test_other_move_sets_do_not_match(moves):
    mismatches = 0
    total = 0
    for scen in _cases():
        scenarios = list(_scenarios(scen))[:60]
        grid = _load_map(MOVINGAI / scenarios[0][0])
        for _, start, goal, optimal in scenarios:
            total += 1
            mismatches += abs(planner.astar(grid, start, goal, moves=moves).cost - optimal) > 1e-6
    assert mismatches > total // 4, f"{moves!r} matched {total - mismatches} of {total} listed lengths"
