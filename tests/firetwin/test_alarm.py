"""``firetwin alarm`` and ``firetwin coverage`` on the command line: output, exit codes, files."""
from __future__ import annotations

import json
from pathlib import Path

import ezdxf
import pytest

import firetwin.cli


@pytest.fixture(autouse=True)
def _commands_registered(monkeypatch: pytest.MonkeyPatch) -> None:
    """The two commands in the CLI's command list (until the lead registers them in ``firetwin.commands``)."""
    names = tuple(firetwin.cli.COMMANDS)
    monkeypatch.setattr(firetwin.cli, "COMMANDS", names + tuple(n for n in ("coverage", "alarm") if n not in names))


def _drawing(path: Path) -> Path:
    """A 12 x 6 m room (cm) with one dock D1 facing east, probe P-OPEN in the open, and probe P-SEALED behind a
    full-height wall more than the approach radius away from the part the dock reaches."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 5
    probe = doc.blocks.new("FLAME_PROBE")
    probe.add_circle((0, 0), 10)
    probe.add_attdef("ADDRESS", (0, 0))
    dock = doc.blocks.new("DOCK")
    dock.add_lwpolyline([(-30, -30), (30, -30), (30, 30), (-30, 30)], close=True)
    dock.add_attdef("NAME", (0, 0))
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (1200, 0), (1200, 600), (0, 600)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_lwpolyline([(-20, -20), (1220, -20), (1220, 620), (-20, 620)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_lwpolyline([(600, 0), (620, 0), (620, 600), (600, 600)], close=True, dxfattribs={"layer": "SHELVES"})
    msp.add_blockref("DOCK", (100, 300), dxfattribs={"layer": "DOCK"}).add_auto_attribs({"NAME": "D1"})
    msp.add_blockref("FLAME_PROBE", (450, 450), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": "P-OPEN"})
    msp.add_blockref("FLAME_PROBE", (1000, 300), dxfattribs={"layer": "PROBES"}).add_auto_attribs(
        {"ADDRESS": "P-SEALED"})
    doc.saveas(path)
    return path


@pytest.fixture(scope="module")
def drawing(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _drawing(tmp_path_factory.mktemp("alarm") / "room.dxf")


def test_alarm_prints_the_route(drawing: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--no-sim"])
    out = capsys.readouterr().out
    assert code == 0
    assert "probe P-OPEN" in out and "dock D1" in out and "approach point" in out and "waypoints (m)" in out
    assert "estimated response" in out and "twin:" not in out


def test_alarm_json_is_one_coverage_object(drawing: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--no-sim", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    for key in ("address", "probe_m", "reachable", "reason", "dock", "approach_m", "length_m", "inflection_points",
                "cumulative_turn_deg", "estimated_response_s", "waypoints_m", "sim", "approach_distance_m"):
        assert key in data
    assert data["address"] == "P-OPEN" and data["reachable"] and data["sim"] is None
    assert data["waypoints_m"][0] == [1.0, 3.0] and data["waypoints_m"][-1] == data["approach_m"]


def test_alarm_from_a_pose(drawing: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--no-sim", "--json", "--from", "3,1.5,90"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["dock"] is None and data["waypoints_m"][0] == [3.0, 1.5]


def test_unknown_address_is_exit_2_naming_the_closest(drawing: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["alarm", "P-OPN", str(drawing), "--no-sim"])
    err = capsys.readouterr().err
    assert code == 2 and "P-OPN" in err and "closest known: P-OPEN" in err and len(err.strip().splitlines()) == 1


def test_unreachable_probe_is_exit_1_with_the_reason(drawing: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["alarm", "P-SEALED", str(drawing), "--no-sim"])
    captured = capsys.readouterr()
    assert code == 1 and "unreachable" in captured.out and "P-SEALED" in captured.err


@pytest.mark.slow
def test_alarm_with_the_twin(drawing: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["sim"]["reached"] and data["sim"]["collisions"] == 0
    assert data["sim"]["time_s"] >= data["sim"]["drive_time_s"]


def test_coverage_gate_names_the_unreachable_probe(drawing: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cov"
    code = firetwin.cli.main(["coverage", str(drawing), "--sim", "none", "--max-response", "60s", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1
    assert "P-SEALED" in captured.err and "P-OPEN" not in captured.err.split("validation failed:", 1)[1]
    data = json.loads((out / "coverage.json").read_text())
    assert data["verdict"]["passed"] is False and data["verdict"]["failures"][0].startswith("P-SEALED:")
    assert (out / "coverage.html").is_file() and (out / "coverage.csv").is_file()


def test_coverage_gate_on_time(drawing: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["coverage", str(drawing), "--sim", "none", "--probes", "P-OPEN", "--max-response",
                              "0.5", "--out", str(tmp_path / "c"), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 1 and data["verdict"]["failures"][0].startswith("P-OPEN: response")
    code = firetwin.cli.main(["coverage", str(drawing), "--sim", "none", "--probes", "P-OPEN", "--max-response",
                              "600", "--out", str(tmp_path / "c")])
    assert code == 0


def test_coverage_fail_on(drawing: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = firetwin.cli.main(["coverage", str(drawing), "--sim", "none", "--probes", "P-OPEN", "--fail-on",
                              "length>0.5m", "--out", str(tmp_path / "c"), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 1 and "--fail-on length>0.5m" in data["verdict"]["failures"][0]


@pytest.mark.parametrize("flags, message", [
    (["--sim", "worst:0"], "--sim"),
    (["--jobs", "0"], "--jobs"),
    (["--max-response", "-3"], "--max-response"),
    (["--dock", "NOPE"], "no dock named 'NOPE'"),
    (["--probes", "P-OPNE"], "closest known: P-OPEN"),
])
def test_coverage_bad_input_is_exit_2(drawing: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      flags: list[str], message: str) -> None:
    code = firetwin.cli.main(["coverage", str(drawing), "--out", str(tmp_path / "c"), *flags])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1



def test_alarm_out_writes_the_run_report(drawing: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "report"
    code = firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--no-sim", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0 and (out / "report.html").is_file() and f"report: {out / 'report.html'}" in printed
    result = json.loads((out / "result.json").read_text())
    assert result["goal"]["label"] == "probe P-OPEN"
    assert result["goal"]["snap_m"] <= 3.0 + 1e-9, "the run goes to an approach point within the radius"


def test_run_probe_and_alarm_take_the_same_approach_point(drawing: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert firetwin.cli.main(["plan", str(drawing), "--probe", "P-OPEN", "--out", str(tmp_path / "r"), "--quiet"]) == 0
    result = json.loads((tmp_path / "r" / "result.json").read_text())
    assert firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--no-sim", "--json"]) == 0
    alarm = json.loads(capsys.readouterr().out)
    assert result["goal_m"] == pytest.approx(alarm["approach_m"], abs=1e-3)


def test_alarm_from_a_pose_in_the_inflated_zone_is_refused_or_snapped_as_plan_snaps(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--from`` 0.3 m from the reference warehouse's west wall (in the inflated zone): the robot's body there is
    inside the wall, so no route from it keeps the safety distance: refused in one line naming the wall and the fix
    (the route used to start there and pass without the twin); with --snap the start moves to the nearest free cell,
    as ``plan --start --snap`` moves it, and both give the same route."""
    from firetwin.config import reference_drawing

    drawing = str(reference_drawing())
    assert firetwin.cli.main(["alarm", "P-008", drawing, "--no-sim", "--json", "--from", "0.3,20",
                              "--out", str(tmp_path / "pose")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "within 0.000 m of WALLS" in err and "--snap" in err
    assert firetwin.cli.main(["alarm", "P-008", drawing, "--no-sim", "--json", "--from", "0.3,20", "--snap"]) == 0
    alarm = json.loads(capsys.readouterr().out)
    assert firetwin.cli.main(["plan", drawing, "--probe", "P-008", "--start", "0.3,20", "--snap", "--quiet",
                              "--out", str(tmp_path / "r")]) == 0
    smoothed = json.loads((tmp_path / "r" / "result.json").read_text())["paths"]["smoothed"]
    assert alarm["waypoints_m"][0] == pytest.approx(smoothed["waypoints_m"][0], abs=1e-4)
    assert alarm["waypoints_m"][0][0] > 0.5  # moved out of the inflated zone
    assert alarm["length_m"] == pytest.approx(smoothed["length_m"], abs=1e-3)
    assert alarm["cumulative_turn_deg"] == pytest.approx(smoothed["cumulative_turn_deg"], abs=0.06)


def test_alarm_out_report_starts_with_the_pose_s_heading(drawing: Path, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """The run report of ``alarm --from X,Y,HEADING --out`` has the alarm's numbers: the first rotation from the
    given heading counts in both."""
    out = tmp_path / "report"
    assert firetwin.cli.main(["alarm", "P-OPEN", str(drawing), "--no-sim", "--json", "--from", "3,1.5,180",
                              "--out", str(out)]) == 0
    alarm = json.loads(capsys.readouterr().out)
    result = json.loads((out / "result.json").read_text())
    assert result["start"]["heading_rad"] == pytest.approx(3.141592654, abs=1e-6)
    timed = result["paths"]["timed"]
    assert timed["cumulative_turn_deg"] == pytest.approx(alarm["cumulative_turn_deg"], abs=0.06)
    assert timed["estimate_s"] == pytest.approx(alarm["estimated_response_s"], abs=1e-3)
