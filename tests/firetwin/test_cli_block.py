"""--block on run, alarm and coverage: the what-if blockage is planned around, or cuts the probes off."""
from __future__ import annotations

import json

from firetwin.cli import main

#: the charging-room door of the reference warehouse (the dock's only way out)
DOOR = "2,33.5,4.5,35.5"


def test_alarm_with_the_dock_door_blocked_is_unreachable(capsys) -> None:  # type: ignore[no-untyped-def]
    code = main(["alarm", "P-017", "--no-sim", "--block", DOOR])
    assert code == 1
    assert "P-017: unreachable" in capsys.readouterr().err


def test_coverage_with_a_blockage_routes_around_it(tmp_path) -> None:  # type: ignore[no-untyped-def]
    base, blocked = tmp_path / "base", tmp_path / "blocked"
    assert main(["coverage", "--probes", "P-017", "--sim", "none", "--quiet", "--out", str(base)]) == 0
    route = json.loads((base / "coverage.json").read_text())["probes"][0]
    xs = [p[0] for p in route["waypoints_m"]]
    ys = [p[1] for p in route["waypoints_m"]]
    # a blockage across the middle of the route's bounding box pushes it elsewhere (or makes it longer)
    mid = len(xs) // 2
    rect = f"{xs[mid] - 0.5},{ys[mid] - 0.5},{xs[mid] + 0.5},{ys[mid] + 0.5}"
    assert main(["coverage", "--probes", "P-017", "--sim", "none", "--quiet", "--block", rect,
                 "--out", str(blocked)]) == 0
    other = json.loads((blocked / "coverage.json").read_text())["probes"][0]
    assert other["waypoints_m"] != route["waypoints_m"]
    assert other["length_m"] >= route["length_m"] - 1e-6


def test_bad_block_is_a_usage_error(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["alarm", "P-017", "--no-sim", "--block", "1,2,3"]) == 2
    assert "--block" in capsys.readouterr().err
