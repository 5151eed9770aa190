"""reports.coverage: coverage.html/.json/.csv from a CoverageResult built in code; the page works in Chromium."""
from __future__ import annotations

import csv
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from reports.coverage import (
    CoverageResult,
    HeatMap,
    ProbeResponse,
    ProbeSim,
    coverage_csv_text,
    coverage_dict,
    render_coverage,
)
from reports.model import Verdict

ROOM = (((0.0, 0.0), (10.0, 0.0), (10.0, 8.0), (0.0, 8.0), (0.0, 0.0)),
        ((0.2, 0.2), (0.2, 7.8), (9.8, 7.8), (9.8, 0.2), (0.2, 0.2)))
SHELF = (((4.0, 2.0), (4.6, 2.0), (4.6, 6.0), (4.0, 6.0), (4.0, 2.0)),)


def _probe(address: str, xy: tuple[float, float], estimate: float, sim: ProbeSim | None = None) -> ProbeResponse:
    route = ((1.0, 1.0), (3.0, 1.0), (xy[0] - 1.0, xy[1]))
    return ProbeResponse(address, xy, True, "", "D1", route[-1], 1.0, 6.0, 1, 95.0, 5.0, estimate, route, 0.45, sim)


def make_result() -> CoverageResult:
    cost = np.fromfunction(lambda r, c: np.hypot(r - 10, c - 10) * 0.1, (80, 100))
    cost[20:60, 40:46] = np.inf  # the shelf
    cost.setflags(write=False)
    probes = (
        _probe("P-001", (8.0, 6.0), 12.5, ProbeSim(True, 14.0, 0, 0.21)),
        _probe("P-002", (2.0, 6.0), 30.25),
        _probe("P-003", (6.0, 1.5), 7.0),
        ProbeResponse("P-004", (9.5, 7.5), False, "no free cell within 3 m of the probe", None, None, None, None,
                      None, None, None, None, ()),
    )
    return CoverageResult(
        drawing="/data/room.dxf",
        params={"cell_m": 0.1, "clearance_m": 0.49, "safety_m": 0.15, "sim": "worst:1", "max_response_s": 20.0},
        docks={"D1": (1.0, 1.0, 0.0)},
        probes=probes,
        verdict=Verdict(False, ("P-002: response 30.2 s (estimated) is over 20 s",
                                "P-004: unreachable: no free cell within 3 m of the probe")),
        heat=HeatMap(cost, (0.0, 0.0), 0.1),
        bounds_m=(0.0, 0.0, 10.0, 8.0),
        obstacles=(ROOM, SHELF),
        timings_s={"field": 0.01, "routes": 0.05},
    )


def test_json_has_the_issue_keys() -> None:
    data = coverage_dict(make_result())
    assert data["verdict"] == {"passed": False, "failures": list(make_result().verdict.failures)}
    assert data["params"]["cell_m"] == 0.1
    first = data["probes"][0]
    assert list(first) == ["address", "probe_m", "reachable", "reason", "dock", "approach_m", "length_m",
                           "inflection_points", "cumulative_turn_deg", "estimated_response_s", "waypoints_m", "sim",
                           "initial_rotation_deg", "final_turn_deg", "driven_m", "route_method",
                           "paper_estimated_response_s", "bound_s", "bound_length_m", "bound_ratio",
                           "planned_body_clearance_m", "yaw_rate_swing_rps", "paper_corner_deg"]
    assert {k: first["sim"][k] for k in ("reached", "time_s", "collisions", "min_clearance_m")} == {
        "reached": True, "time_s": 14.0, "collisions": 0, "min_clearance_m": 0.21}
    assert first["sim"]["trajectory"] == []  # the driven run, as result.json keeps it (none in this made-up row)
    assert data["probes"][3]["reachable"] is False and data["probes"][3]["approach_m"] is None


def test_csv_statuses() -> None:
    rows = list(csv.DictReader(io.StringIO(coverage_csv_text(make_result()))))
    assert [r["status"] for r in rows] == ["pass", "fail", "pass", "unreachable"]
    assert rows[0]["sim_time_s"] == "14" and rows[1]["sim_time_s"] == ""
    assert rows[0]["route_method"] == "smoothed" and rows[3]["route_method"] == ""  # an unreachable probe has none


def test_files_are_written_and_self_contained(tmp_path: Path) -> None:
    html = render_coverage(make_result(), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["coverage.csv", "coverage.html", "coverage.json"]
    text = html.read_text()
    assert not re.search(r'(src|href)="(?!data:|#)', text), "no external references"
    assert text.count('class="probe probe-') == 4 and "probe-unreachable" in text and "probe-fail" in text
    assert html.stat().st_size < 400_000
    json.loads((tmp_path / "coverage.json").read_text())


def test_a_failed_write_leaves_no_json(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError):
        render_coverage(make_result(), blocker)


def _chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip("Chromium is not installed here (.ci/run installs Debian's chromium)")
    return path


def _browser_args(chromium: str, tmp_path: Path) -> list[str]:
    return [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}"]


def test_page_sorts_and_shows_the_heat_map_in_chromium(tmp_path: Path) -> None:
    chromium = _chromium()
    from PIL import Image

    html = render_coverage(make_result(), tmp_path / "out").resolve().as_uri()
    dom = subprocess.run(_browser_args(chromium, tmp_path) + ["--dump-dom", html],
                         check=True, capture_output=True, timeout=120, text=True).stdout
    assert 'data-sorted="yes"' in dom, "the table script ran"
    order = re.findall(r'<tr class="status-\w+" data-address="([^"]+)"', dom)
    assert order == ["P-002", "P-001", "P-003", "P-004"], "sorted by response time, slowest first, none last"
    png = tmp_path / "coverage.png"
    subprocess.run(_browser_args(chromium, tmp_path) + ["--window-size=1200,1000", f"--screenshot={png}", html],
                   check=True, capture_output=True, timeout=120)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert image.std() > 10, "the screenshot is blank"
    # the heat map's ramp ends: deep blue near the dock and red far from it are on screen
    blue = ((image[:, :, 2] > 130) & (image[:, :, 0] < 90) & (image[:, :, 1] < 140)).sum()
    red = ((image[:, :, 0] > 180) & (image[:, :, 1] < 90) & (image[:, :, 2] < 80)).sum()
    assert blue > 500 and red > 500
