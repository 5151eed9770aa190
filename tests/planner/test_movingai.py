"""MovingAI benchmark: the 8-safe A* reproduces every listed optimal length; the other move sets do not."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import planner

MOVINGAI = Path(__file__).resolve().parents[2].parent / "shared" / "benchmarks" / "movingai"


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
    if not MOVINGAI.is_dir():
        return []
    return sorted(MOVINGAI.glob("*.scen"))


@pytest.mark.parametrize("scen", _cases(), ids=lambda p: p.stem)
def test_eight_safe_matches_every_optimal_length(scen):
    scenarios = list(_scenarios(scen))
    grid = _load_map(MOVINGAI / scenarios[0][0])
    assert len(scenarios) > 0
    for _, start, goal, optimal in scenarios:
        res = planner.astar(grid, start, goal, moves="8-safe")
        assert abs(res.cost - optimal) <= 1e-6, (scen.name, start, goal, res.cost, optimal)


def test_movingai_folder_present_or_skip():
    if not MOVINGAI.is_dir():
        pytest.skip(f"MovingAI data not found at {MOVINGAI}")
    assert _cases(), "no .scen files"


@pytest.mark.parametrize("moves", ["8", "4"])
def test_other_move_sets_do_not_match(moves):
    if not MOVINGAI.is_dir():
        pytest.skip(f"MovingAI data not found at {MOVINGAI}")
    mismatches = 0
    total = 0
    for scen in _cases():
        scenarios = list(_scenarios(scen))[:60]
        grid = _load_map(MOVINGAI / scenarios[0][0])
        for _, start, goal, optimal in scenarios:
            total += 1
            mismatches += abs(planner.astar(grid, start, goal, moves=moves).cost - optimal) > 1e-6
    assert mismatches > total // 4, f"{moves!r} matched {total - mismatches} of {total} listed lengths"
