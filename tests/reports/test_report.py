"""The report: valid, self-contained, deterministic HTML; result.json with the documented keys; atomic writes."""
from __future__ import annotations

import json
import re
from pathlib import Path

import html5lib
import pytest

from reports import CollisionReport, ReportError, render, render_html, to_dict

from .conftest import make_run


def test_html_parses_without_errors_under_a_strict_html5_parser(run_result):
    parser = html5lib.HTMLParser(strict=True, namespaceHTMLElements=False)
    document = parser.parse(render_html(run_result))
    svgs = document.findall(".//{http://www.w3.org/2000/svg}svg")
    assert [s.get("id") for s in svgs][:1] == ["map"] and len(svgs) == 4


def test_html_is_self_contained(run_result):
    text = render_html(run_result)
    assert not re.search(r"https?:", text.replace('xmlns="http://www.w3.org/2000/svg"', ""))
    assert "<script src" not in text and "<link" not in text and "url(" not in text


def test_map_shows_obstacles_paths_probes_dock_and_scale_bar(run_result):
    text = render_html(run_result)
    for cls in ("obstacles", "inflated", "expanded", "path-raw", "path-smoothed", "trajectory", "probe", "dock", "scalebar"):
        assert f'class="{cls}"' in text, cls
    assert "P-001" in text and "D1" in text
    # true scale: the viewBox spans the bounds (10 m) plus the margins in metres
    width = float(re.search(r'<svg id="map"[^>]*viewBox="0 0 ([\d.]+) ', text).group(1))
    assert 10.0 < width < 11.0


def test_user_text_is_escaped(run_result):
    text = render_html(run_result)
    assert "<and>" not in text and "&lt;and&gt;" in text


def test_rendering_is_deterministic_apart_from_the_timestamp():
    a = render_html(make_run(timestamp="2026-01-01T00:00:00+00:00"))
    b = render_html(make_run(timestamp="2026-12-31T23:59:59+00:00"))
    assert a != b
    scrub = lambda s: re.sub(r'<p id="timestamp">.*?</p>', "", s)  # noqa: E731
    assert scrub(a) == scrub(b)
    assert render_html(make_run()) == render_html(make_run())


def test_collisions_are_drawn_and_the_verdict_says_failed():
    run = make_run(collisions=(CollisionReport(3.0, 4.1, 2.2, "SHELVES"),))
    text = render_html(run)
    assert 'class="collision"' in text and "collision with SHELVES" in text
    assert 'class="verdict fail"' in text


def test_comparison_table_shows_relative_changes(run_result):
    text = render_html(run_result)
    assert "-60.0 %" in text and "-77.7 %" in text and "–" in text


def test_json_has_the_documented_keys_and_the_model_numbers(run_result):
    data = to_dict(run_result)
    assert data["input"]["file"] == "/data/room.dxf" and data["input"]["units"] == "cm"
    assert data["params"]["cell_m"] == 0.1 and data["params"]["clearance_m"] == 0.45
    assert data["start_m"] == [1.0, 1.0] and data["goal_m"] == [9.0, 4.0]
    for method in ("astar4", "astar8", "astar8safe", "smoothed"):
        entry = data["paths"][method]
        for key in ("waypoints_m", "length_m", "inflection_points", "cumulative_turn_deg", "expanded_cells",
                    "plan_time_s", "min_clearance_m"):
            assert key in entry, (method, key)
        assert entry["length_m"] == run_result.paths[method].length_m
    assert data["paths"]["smoothed"]["sim"]["reached"] is True
    assert data["paths"]["smoothed"]["sim"]["time_s"] == 15.0
    assert "sim" not in data["paths"]["astar4"]


def test_render_writes_both_files(tmp_path, run_result):
    report = render(run_result, tmp_path / "out")
    assert report == tmp_path / "out" / "report.html"
    assert json.loads((tmp_path / "out" / "result.json").read_text())["goal"]["label"] == "probe P-001"
    assert not list((tmp_path / "out").glob("*.tmp"))


def test_failed_write_leaves_no_report_behind(tmp_path, run_result):
    blocker = tmp_path / "out"
    blocker.write_text("a file where the folder should be")
    with pytest.raises(ReportError, match="cannot write the report"):
        render(run_result, blocker / "sub")
    assert blocker.read_text() == "a file where the folder should be"


def test_a_failing_render_does_not_replace_the_previous_report(tmp_path, run_result, monkeypatch):
    out = tmp_path / "out"
    render(run_result, out)
    before = (out / "report.html").read_text()
    import reports.writer as writer

    def broken(_run):
        raise RuntimeError("renderer crashed")

    monkeypatch.setattr(writer, "render_html", broken)
    with pytest.raises(RuntimeError):
        render(run_result, out)
    assert (out / "report.html").read_text() == before
    assert not list(Path(out).glob("*.tmp"))
