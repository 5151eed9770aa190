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


def test_run_drives_around_a_blockage_and_simulate_of_its_result_does_too(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """``run --block`` drives the twin (its picture draws the blockage), and ``simulate`` of its result.json drives
    the same timed route on the same blocked floor: the run's numbers. Without the file's blockage the timed route
    is made again straight through the box: another time."""
    out = tmp_path / "run"
    block = "10.2,19.2,11.2,20.2"  # beside P-017's route: the timed route bends around it
    assert main(["run", "--probe", "P-017", "--cell", "30cm", "--block", block, "--quiet", "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    assert data["params"]["blocks"] == [[10.2, 19.2, 11.2, 20.2]]
    driven = data["paths"]["timed"]["sim"]
    capsys.readouterr()
    assert main(["simulate", str(out / "result.json"), "--method", "timed", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert (again["time_s"], again["min_clearance_m"]) == (driven["time_s"], driven["min_clearance_m"])
    data["params"].pop("blocks")
    data["input"]["layers"].pop("BLOCKED (what-if)")
    (tmp_path / "unblocked.json").write_text(json.dumps(data))
    assert main(["simulate", str(tmp_path / "unblocked.json"), "--method", "timed", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["time_s"] != driven["time_s"]


def test_simulate_refuses_a_drawing_read_otherwise_than_by_the_run(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """The run's layer roles are the floor its verdict is about: a simulate whose flags read a layer otherwise (here
    the walls and columns left out) stops with the layer and the fix, instead of judging against fewer obstacles."""
    out = tmp_path / "plan"
    assert main(["plan", "--probe", "P-017", "--cell", "30cm", "--quiet", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["simulate", str(out / "result.json"), "--obstacle-layers", "SHELVES"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "layer 'COLUMNS' was obstacle in the run" in err and "--obstacle-layers" in err
