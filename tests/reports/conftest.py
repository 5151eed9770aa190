"""A small RunResult built in code: a 10 x 8 m room with one shelf, for rendering tests."""
from __future__ import annotations

import math

import pytest

from reports import CollisionReport, InputInfo, LayerRow, MapData, PathReport, RunResult, SimReport, Verdict

SQUARE = ((0.0, 0.0), (10.0, 0.0), (10.0, 8.0), (0.0, 8.0), (0.0, 0.0))
HOLE = ((0.2, 0.2), (0.2, 7.8), (9.8, 7.8), (9.8, 0.2), (0.2, 0.2))
SHELF = ((4.0, 2.0), (4.6, 2.0), (4.6, 6.0), (4.0, 6.0), (4.0, 2.0))


def _sim(time_s: float, collisions: tuple[CollisionReport, ...] = ()) -> SimReport:
    trajectory = tuple(
        (t / 10, 1.0 + t / 10, 1.0, 0.0, min(1.0, t / 20), 0.1 * math.sin(t / 10)) for t in range(0, int(time_s * 10))
    )
    return SimReport(
        reached=not collisions,
        reason="reached" if not collisions else "stuck",
        time_s=time_s,
        distance_m=8.4,
        min_clearance_m=0.41,
        max_cross_track_m=0.05,
        collisions=collisions,
        kinematic_estimate_s=time_s * 0.95,
        trajectory=trajectory,
        wall_time_s=0.1,
    )


def make_run(*, collisions: tuple[CollisionReport, ...] = (), timestamp: str = "2026-12-13T00:00:00+00:00") -> RunResult:
    raw = ((1.0, 1.0), (2.0, 1.0), (3.0, 1.5), (5.5, 1.5), (8.0, 4.0), (9.0, 4.0))
    smooth = ((1.0, 1.0), (3.0, 1.5), (5.5, 1.5), (9.0, 4.0))
    paths = {
        "astar4": PathReport("astar4", "Conventional 4-way A*", raw, 10.5, 6, 540.0, 400, 0.001, 0.2),
        "astar8": PathReport("astar8", "Conventional 8-way A*", raw, 9.3, 5, 270.0, 300, 0.001, 0.2),
        "astar8safe": PathReport("astar8safe", "Improved 8-way A*", raw, 9.4, 5, 270.0, 310, 0.001, 0.45, sim=_sim(20.0)),
        "smoothed": PathReport(
            "smoothed", "Improved 8-way A* + inflection-first Floyd", smooth, 9.0, 2, 60.0, 310, 0.0012, 0.45, 7,
            sim=_sim(15.0, collisions),
        ),
    }
    return RunResult(
        input=InputInfo(
            file="/data/room.dxf",
            units="cm",
            bounds_m=(0.0, 0.0, 10.0, 8.0),
            obstacle_area_m2=6.24,
            polygon_count=2,
            layers=(LayerRow("WALLS", "obstacle", "wall", {"LWPOLYLINE": 2}), LayerRow("TEXT", "ignored", "other", {"TEXT": 3})),
            warnings=("layer 'MISC' has no role <and> was skipped",),
        ),
        params={"cell_m": 0.1, "clearance_m": 0.45, "safety_m": 0.15, "robot_width_m": 0.6, "robot_length_m": 0.7,
                "rasterisation": "conservative", "guaranteed_clearance_m": 0.45, "grid_rows": 80, "grid_cols": 100,
                "moves": "8-safe", "smoothing": "inflection-floyd"},
        start_m=(1.0, 1.0),
        goal_m=(9.0, 4.0),
        start_label="dock D1",
        goal_label="probe P-001",
        start_snap_m=0.05,
        goal_snap_m=0.8,
        paths=paths,
        map=MapData(
            bounds_m=(0.0, 0.0, 10.0, 8.0),
            obstacles=((SQUARE, HOLE), (SHELF,)),
            inflated=((((3.55, 1.55), (5.05, 1.55), (5.05, 6.45), (3.55, 6.45), (3.55, 1.55)),),),
            expanded_cells=((1.0, 1.0, 2.0, 0.5), (2.0, 1.5, 3.0, 0.1)),
            probes={"P-001": (9.2, 4.5)},
            docks={"D1": (1.0, 0.9, math.pi / 2)},
        ),
        clearance_profile=((0.0, 0.5), (4.0, 0.46), (9.0, 0.6)),
        comparisons={"astar8safe": {"length_m": -4.2, "inflection_points": -60.0, "cumulative_turn_deg": -77.7, "time_s": -25.0},
                     "astar4": {"length_m": -14.3, "inflection_points": -66.7, "cumulative_turn_deg": None, "time_s": None}},
        verdict=Verdict(passed=not collisions, failures=("1 collision(s)",) if collisions else ()),
        versions={"firetwin": "0.1.0", "python": "3.11"},
        timestamp=timestamp,
    )


@pytest.fixture
def run_result() -> RunResult:
    return make_run()
