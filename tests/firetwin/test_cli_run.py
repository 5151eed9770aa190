"""The main job end to end: the default run, its report and JSON (golden against the library API), exit codes."""
from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString

from firetwin.cli import main

pytestmark = pytest.mark.slow


def test_default_run_succeeds_and_writes_both_files(default_run):
    code, out, data = default_run
    assert code == 0, data.get("verdict")
    assert (out / "report.html").is_file() and (out / "result.json").is_file()
    assert data["verdict"]["passed"] is True
    assert set(data["paths"]) == {"astar4", "astar8", "astar8safe", "smoothed", "timed"}  # issue 19: + timed
    for method in ("astar8safe", "smoothed", "timed"):
        assert data["paths"][method]["sim"]["reached"] is True
        assert data["paths"][method]["sim"]["collisions"] == []


def test_default_run_json_matches_the_library_api(default_run):
    """Golden test: re-plan the default scenario with the public API and compare every path number."""
    import planner
    from cad_import import load_layout
    from firetwin.pipeline import reference_drawing
    from planner.approach import approach_cell, arrival_heading, wrap_angle
    from planner.body import body_clearance, body_plan

    _, _, data = default_run
    layout = load_layout(reference_drawing())
    assert data["input"]["file"] == str(reference_drawing().resolve()) and data["input"]["units"] == layout.units
    cell = data["params"]["cell_m"]
    body = body_clearance(0.70, 0.60, 0.15, cell_m=cell)
    assert data["params"]["clearance_m"] == pytest.approx(body.grid_clearance_m) == pytest.approx(0.30 + 0.15 + 0.04)
    dock_name = sorted(layout.docks)[0]
    dock = layout.docks[dock_name]
    probe = max(sorted(layout.probes), key=lambda a: math.dist(layout.probes[a], dock[:2]))
    assert data["start"]["label"] == f"dock {dock_name}" and data["goal"]["label"] == f"probe {probe}"
    grid = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=body.grid_clearance_m,
                                             margin_m=body.grid_clearance_m + 2 * cell)
    start_cell, _ = planner.nearest_free_cell(grid, dock[:2])
    start_xy = tuple(grid.cell_to_world(np.asarray([start_cell]))[0])
    from firetwin.dispatch import approach_model
    from firetwin.config import RunConfig

    approach_xy, _ = approach_cell(grid, layout.probes[probe], dock[:2], radius_m=3.0, heading_rad=dock[2],
                                   model=approach_model(RunConfig()))
    main = body_plan(layout, start_xy, approach_xy, body=body, cell_m=cell, grid=grid, start_heading_rad=dock[2],
                     driven=("smoothed",), keep_expanded=True)
    goal_xy = tuple(main.goal_xy)
    assert data["goal_m"] == pytest.approx(list(goal_xy), abs=1e-4)
    assert data["goal"]["snap_m"] == pytest.approx(math.dist(goal_xy, layout.probes[probe]), abs=1e-3)
    for method, moves, which in (("astar4", "4", "raw"), ("astar8", "8", "raw"), ("astar8safe", "8-safe", "raw"),
                                 ("smoothed", "8-safe", "smoothed")):
        result = main if moves == "8-safe" else planner.plan(grid, start_xy, goal_xy, moves=moves, smoothing="none")
        cells_xy = result.raw_xy if which == "raw" else result.smoothed_xy
        # the documented route rule: the dock pose replaces the first cell centre when the straight segment to the
        # second waypoint keeps the clearance, otherwise the robot drives dock -> first cell centre first
        first_leg = LineString([dock[:2], cells_xy[1]])
        if first_leg.distance(layout.obstacles) >= grid.guaranteed_clearance_m - 1e-9:
            route = np.vstack([np.asarray(dock[:2])[None, :], cells_xy[1:]])
        else:
            route = np.vstack([np.asarray(dock[:2])[None, :], cells_xy])
        metrics = planner.path_metrics(route)
        # the rotation from the dock heading onto the route and the final rotation to face the probe (from the
        # heading the robot arrives in on the polyline it drives) count in the turning angle
        px, py = layout.probes[probe]
        driven = np.asarray(data["paths"][method]["driven_m"], dtype=float)
        first = math.atan2(route[1][1] - route[0][1], route[1][0] - route[0][0])
        initial = float(wrap_angle(first - dock[2]))
        final = float(wrap_angle(math.atan2(py - route[-1][1], px - route[-1][0]) - arrival_heading(driven, dock[2])))
        entry = data["paths"][method]
        assert np.allclose(driven[[0, -1]], route[[0, -1]], atol=1e-4), method
        assert np.allclose(entry["waypoints_m"], route, atol=1e-4), method
        assert entry["length_m"] == pytest.approx(metrics.length, abs=1e-4), method
        assert entry["inflection_points"] == metrics.inflection_points, method
        assert entry["cumulative_turn_deg"] == pytest.approx(
            metrics.cumulative_turn_deg + abs(math.degrees(initial)) + abs(math.degrees(final)), abs=1e-3), method
        assert entry["initial_rotation_deg"] == pytest.approx(math.degrees(initial), abs=1e-3), method
        assert entry["expanded_cells"] == result.expanded, method


def test_smoothed_route_beats_the_raw_routes(default_run):
    _, _, data = default_run
    paths = data["paths"]
    assert paths["smoothed"]["length_m"] <= paths["astar8safe"]["length_m"] + 1e-9
    assert paths["smoothed"]["inflection_points"] <= paths["astar8safe"]["inflection_points"]
    assert paths["smoothed"]["cumulative_turn_deg"] <= paths["astar8safe"]["cumulative_turn_deg"] + 1e-9
    assert paths["astar4"]["length_m"] >= paths["astar8safe"]["length_m"] - 1e-9
    assert paths["smoothed"]["min_clearance_m"] >= data["params"]["clearance_m"] - 1e-6


def test_report_renders_in_a_real_browser(default_run, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("Chromium is not installed here (.ci/run installs Debian's chromium)")
    from PIL import Image

    _, out, _ = default_run
    png = tmp_path / "report.png"
    subprocess.run(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1200,1400", f"--screenshot={png}",
         (out / "report.html").resolve().as_uri()],
        check=True, capture_output=True, timeout=120,
    )
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert image.shape[0] >= 1000 and image.shape[1] >= 1000
    assert image.std() > 10, "the screenshot is blank"
    # the map: dark obstacle pixels and the blue smoothed path are on screen
    dark = (image.sum(axis=2) < 200).mean()
    blue = ((image[:, :, 2] > 150) & (image[:, :, 0] < 80) & (image[:, :, 1] < 140)).sum()
    assert dark > 0.01, "no obstacles visible"
    assert blue > 50, "the smoothed path is not visible"


def test_no_path_to_the_probe_exits_1_with_the_reason(sealed_drawing, tmp_path, capsys):
    # within 0.5 m of P-001 there are only the cells inside its sealed box: none is connected to the dock
    code = main(["plan", str(sealed_drawing), "--probe", "P-001", "--approach-radius", "50cm",
                 "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert err.count("\n") == 1 and "connected to the start" in err and "point robot" in err
    failure = json.loads((tmp_path / "out" / "result.json").read_text())
    assert failure["verdict"]["passed"] is False and "connected to the start" in failure["error"]
    assert failure["input"]["file"] == str(sealed_drawing.resolve())
    # a run that got as far as a grid writes the failure report too (map, reachable region)
    assert "FAILED" in (tmp_path / "out" / "report.html").read_text()


def test_a_failed_run_removes_the_previous_report(sealed_drawing, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", str(sealed_drawing), "--probe", "P-002", "--out", str(out), "--quiet"]) == 0
    assert json.loads((out / "result.json").read_text())["verdict"]["passed"] is True
    assert main(["plan", str(sealed_drawing), "--probe", "P-404", "--out", str(out), "--quiet"]) == 2
    assert not (out / "result.json").exists() and not (out / "report.html").exists()


def test_snap_moves_an_explicit_start_out_of_an_obstacle(sealed_drawing, tmp_path, capsys):
    # 0.2 m south of the sealed box's outer wall: blocked by the 0.45 m clearance; free space starts 0.25 m further
    argv = ["plan", str(sealed_drawing), "--start", "7.5,1.7", "--probe", "P-002", "--out", str(tmp_path), "--json"]
    assert main(argv) == 2
    assert "--snap" in capsys.readouterr().err
    assert main(argv + ["--snap"]) == 0
    data = json.loads(capsys.readouterr().out)
    x, y = data["start_m"]
    assert y <= 1.9 - 0.45 and abs(x - 7.5) < 0.1
    assert data["start"]["snap_m"] == pytest.approx(math.dist((7.5, 1.7), (x, y)), abs=1e-3)


def test_negative_coordinates_are_values_not_options(sealed_drawing, tmp_path, capsys):
    code = main(["plan", str(sealed_drawing), "--start", "-0.05,3", "--probe", "P-002", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "(-0.050, 3.000)" in err and "--snap" in err


def test_reachable_probe_of_the_same_drawing_passes(sealed_drawing, tmp_path, capsys):
    code = main(["run", str(sealed_drawing), "--probe", "P-002", "--out", str(tmp_path / "out"), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["goal"]["label"] == "probe P-002"
    assert data["paths"]["smoothed"]["sim"]["reached"] is True


def test_fail_on_threshold_exits_1_and_still_writes_the_report(sealed_drawing, tmp_path, capsys):
    code = main(["plan", str(sealed_drawing), "--probe", "P-002", "--approach-radius", "50cm",
                 "--out", str(tmp_path / "out"), "--quiet", "--fail-on", "length>1m"])
    assert code == 1
    assert "length>1m" in capsys.readouterr().err
    data = json.loads((tmp_path / "out" / "result.json").read_text())
    assert data["verdict"]["passed"] is False


def test_unknown_probe_and_dock_exit_2(sealed_drawing, tmp_path, capsys):
    assert main(["plan", str(sealed_drawing), "--probe", "P-999", "--out", str(tmp_path)]) == 2
    assert "P-999" in capsys.readouterr().err
    assert main(["plan", str(sealed_drawing), "--dock", "NOPE", "--out", str(tmp_path)]) == 2
    assert "NOPE" in capsys.readouterr().err


def test_start_inside_an_obstacle_exits_2_saying_how_far_free_space_is(sealed_drawing, tmp_path, capsys):
    code = main(["plan", str(sealed_drawing), "--start", "7.5,2.0", "--probe", "P-002", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "nearest free cell" in err and err.count("\n") == 1


def test_simulate_a_result_json(default_run, capsys):
    _, out, data = default_run
    code = main(["simulate", str(out / "result.json"), "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert summary["drawing"] == data["input"]["file"]
    assert code == 0 and summary["reached"] is True and summary["collisions"] == []
    assert summary["time_s"] == pytest.approx(data["paths"]["smoothed"]["sim"]["time_s"], rel=0.2)


def test_simulate_drives_with_the_result_json_s_robot_safety_and_twin(sealed_drawing, tmp_path, capsys):
    """A result.json of a larger robot with a smaller safety distance is driven with that robot and judged against
    that distance (the defaults would drive a smaller body: larger clearances, another verdict); a flag given
    explicitly still wins."""
    out = tmp_path / "big"
    assert main(["run", str(sealed_drawing), "--no-sim", "--probe", "P-002", "--robot", "90x70cm", "--safety", "5cm",
                 "--max-time", "120", "--quiet", "--out", str(out)]) == 0
    main(["simulate", str(out / "result.json"), "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert summary["robot_m"] == [0.9, 0.7] and summary["safety_m"] == 0.05 and summary["max_time_s"] == 120.0
    main(["simulate", str(out / "result.json"), "--json", "--robot", "70x60cm", "--max-time", "300"])
    summary = json.loads(capsys.readouterr().out)
    assert summary["robot_m"] == [0.7, 0.6] and summary["safety_m"] == 0.05 and summary["max_time_s"] == 300.0


def test_scene_export_writes_a_glb(tmp_path, capsys):
    target = tmp_path / "scene.glb"
    assert main(["scene", "--export", str(target)]) == 0
    assert target.stat().st_size > 1000 and target.read_bytes()[:4] == b"glTF"


def test_import_and_layers_on_the_reference_warehouse(capsys):
    from firetwin.pipeline import reference_drawing

    assert main(["import", str(reference_drawing()), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["units"] == "cm" and summary["probes"] and summary["docks"]
    assert main(["layers", str(reference_drawing())]) == 0
    out = capsys.readouterr().out
    assert "SHELVES" in out and "obstacle" in out and "ignored" in out


def test_console_script_json_on_stdout_is_clean_and_stderr_is_empty(sealed_drawing, tmp_path):
    """pybullet's C-level build-time line must not reach stdout (it would corrupt --json) or stderr."""
    import sys

    script = "import sys; from firetwin.cli import main; sys.exit(main(sys.argv[1:]))"
    done = subprocess.run(
        [sys.executable, "-c", script, "run", str(sealed_drawing), "--probe", "P-002", "--json", "--quiet",
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["paths"]["smoothed"]["sim"]["reached"] is True
    assert done.stderr == ""


def test_console_script_error_is_exactly_one_line(sealed_drawing, tmp_path):
    import sys

    script = "import sys; from firetwin.cli import main; sys.exit(main(sys.argv[1:]))"
    done = subprocess.run(
        [sys.executable, "-c", script, "run", str(sealed_drawing), "--probe", "P-001", "--approach-radius", "0.5",
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("firetwin: probe P-001: ")
    assert done.stdout == ""


def _scrub_html(text: str) -> str:
    import re

    text = re.sub(r'<td class="timing">[^<]*</td>', "", text)
    text = re.sub(r'<span class="timing">[^<]*</span>', "", text)
    text = re.sub(r'<p id="timestamp">.*?</p>', "", text)
    return re.sub(r'<p id="versions">.*?</p>', "", text)


def _scrub_json(data: dict) -> dict:
    data = json.loads(json.dumps(data))
    for key in ("timestamp", "versions", "grid_time_s"):
        data.pop(key)
    for path in data["paths"].values():
        path.pop("plan_time_s")
        if "sim" in path:
            path["sim"].pop("wall_time_s")
    return data


def test_two_runs_give_the_same_report_apart_from_timestamp_versions_and_timings(sealed_drawing, tmp_path):
    outs = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert main(["run", str(sealed_drawing), "--probe", "P-002", "--out", str(out), "--quiet"]) == 0
        outs.append(out)
    html = [_scrub_html((out / "report.html").read_text()) for out in outs]
    assert html[0] == html[1]
    data = [_scrub_json(json.loads((out / "result.json").read_text())) for out in outs]
    assert data[0] == data[1]


def test_progress_bar_on_a_terminal_and_none_with_quiet(sealed_drawing, tmp_path, on_terminal):
    _, drawn = on_terminal(["plan", str(sealed_drawing), "--probe", "P-002", "--out", str(tmp_path / "a")])
    assert "%|" in drawn and "plan smoothed" in drawn
    _, quiet = on_terminal(["plan", str(sealed_drawing), "--probe", "P-002", "--out", str(tmp_path / "b"), "--quiet"])
    assert quiet == ""


def test_jps_engine_gives_the_same_optimal_length_as_astar(sealed_drawing, tmp_path, capsys):
    results = {}
    for algorithm in ("astar", "jps"):
        assert main(["plan", str(sealed_drawing), "--probe", "P-002", "--algorithm", algorithm, "--json",
                     "--out", str(tmp_path / algorithm)]) == 0
        results[algorithm] = json.loads(capsys.readouterr().out)
    assert results["jps"]["params"]["algorithm"] == "jps"
    raw = {k: v["paths"]["astar8safe"]["length_m"] for k, v in results.items()}
    assert raw["jps"] == pytest.approx(raw["astar"], abs=1e-6)
    assert main(["plan", str(sealed_drawing), "--algorithm", "jps", "--moves", "4", "--out", str(tmp_path / "x")]) == 2


def test_run_on_the_raster_floor_plan(tmp_path, capsys):
    """The paper's route: a binary image of the warehouse feeds the same pipeline as the DXF."""
    from firetwin.pipeline import reference_drawing

    image = reference_drawing().with_name("warehouse.png")
    code = main(["plan", str(image), "--image-width", "45.24m", "--start", "5.5,38", "--goal", "41.5,3", "--json",
                 "--out", str(tmp_path)])
    data = json.loads(capsys.readouterr().out)
    assert data["input"]["units"] == "px"
    # without the twin its timed route is undecided (it leaves the start with a short arc at speed, more yaw-rate
    # swing than the tracking allowance holds for: tests/firetwin/test_gate_clearance.py), the rest passes
    assert code == 1 and [f.split(":")[0] for f in data["verdict"]["failures"]] == ["timed route"]
    assert "undecided" in data["verdict"]["failures"][0]
    assert 55 < data["paths"]["smoothed"]["length_m"] < 75
    assert data["paths"]["smoothed"]["min_clearance_m"] >= 0.45 - 1e-6


def test_goal_in_the_start_cell_is_reached_at_once_with_and_without_the_twin(sealed_drawing, tmp_path, capsys):
    for extra in ([], ["--no-sim"]):
        code = main(["run", str(sealed_drawing), "--start", "3,3", "--goal", "3,3.01", "--json", "--out",
                     str(tmp_path / "out"), *extra])
        data = json.loads(capsys.readouterr().out)
        assert code == 0 and data["paths"]["smoothed"]["length_m"] == 0.0
        if not extra:
            assert data["paths"]["smoothed"]["sim"]["reached"] is True and data["paths"]["smoothed"]["sim"]["time_s"] == 0.0


def test_default_probe_ignores_probes_outside_the_drawing(tmp_path, capsys):
    import ezdxf

    from .conftest import write_sealed_probe_drawing

    path = write_sealed_probe_drawing(tmp_path / "d.dxf")
    doc = ezdxf.readfile(path)
    ref = doc.modelspace().add_blockref("FLAME_PROBE", (90000, 90000), dxfattribs={"layer": "PROBES"})
    ref.add_auto_attribs({"ADDRESS": "P-FAR"})
    doc.saveas(path)
    # the farthest probe inside the drawing is P-001, sealed in its box: unreachable (exit 1), and P-FAR is not chosen
    # (choosing it would fail as bad input, exit 2: it lies outside the grid)
    assert main(["plan", str(path), "--json", "--approach-radius", "50cm", "--out", str(tmp_path / "o")]) == 1
    captured = capsys.readouterr()
    verdict_line = captured.err.strip().splitlines()[-1]  # above it, the importer's warning names P-FAR
    assert "P-FAR" not in verdict_line and "probe P-001" in verdict_line and "connected to the start" in verdict_line
    assert json.loads(captured.out)["verdict"]["passed"] is False
    assert main(["plan", str(path), "--probe", "P-FAR", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "probe P-FAR" in err.strip().splitlines()[-1] and "outside the drawing" in err


def test_a_body_without_room_to_turn_is_told_so_not_walled_off(tmp_path, capsys):
    """A 160 x 40 cm robot cannot make the reference warehouse's first turn out of the dock: the run says where and
    why (the turning body's clearance), not "not connected even for a point robot (walled off)", and names no
    passage to widen (the floor is connected: it is the turn that fails)."""
    assert main(["plan", "--robot", "160x40cm", "--quiet", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "for the 1.6 x 0.4 m body: the smoothed route turns by" in err and "a full rotation needs" in err
    assert "walled off" not in err and "limits it" not in err
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["verdict"]["passed"] is False and "walled off" not in result["error"]
