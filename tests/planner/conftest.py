"""The planner tests' shared computation: the improved 8-way A* of every MovingAI scenario."""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest


@pytest.fixture(scope="session")
def movingai_astar() -> Callable[[Path], list[tuple[Any, Any, float, Any]]]:
    """``results(scen)``: ``(start, goal, listed optimal length, planner.astar(..., moves="8-safe"))`` of every
    scenario of the ``.scen`` file, searched once per file for the session (about 1.5 s over the six files):
    test_movingai holds them to the listed lengths, test_jps holds Jump Point Search to them."""
    import planner
    from tests.planner.test_movingai import MOVINGAI, _load_map, _scenarios

    searched: dict[Path, list[tuple[Any, Any, float, Any]]] = {}

    def results(scen: Path) -> list[tuple[Any, Any, float, Any]]:
        if scen not in searched:
            scenarios = list(_scenarios(scen))
            assert len(scenarios) > 0, scen
            grid = _load_map(MOVINGAI / scenarios[0][0])
            searched[scen] = [(start, goal, optimal, planner.astar(grid, start, goal, moves="8-safe"))
                              for _, start, goal, optimal in scenarios]
        return searched[scen]

    return results
