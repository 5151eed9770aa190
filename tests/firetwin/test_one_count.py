"""One drawing, one set of counts and one map extent: ``import``, ``layout.geojson`` and the report count the same
obstacle polygons, and the coverage map spans the drawing's extent as every other map does."""
from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

from firetwin.cli import main
from firetwin.config import RunConfig
from firetwin.coverage import coverage
from firetwin.pipeline import input_info
from firetwin.stages import grid_stage, load_stage
from reports.coverage import map_svg
from reports.maps import geojson_dict


def test_import_geojson_and_report_count_the_same_polygons(tmp_path: Path) -> None:
    config = RunConfig(simulate=False)
    layout = load_stage(config)
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["import", str(config.drawing_path), "--json"]) == 0
    printed = json.loads(buffer.getvalue())["polygons"]
    features = [f for f in geojson_dict(layout)["features"] if f["properties"]["role"] == "obstacle"]
    assert printed == len(features) == input_info(layout, config).polygon_count
    assert printed > len(getattr(layout.obstacles, "geoms", [layout.obstacles]))  # touching layers counted apart


def test_the_coverage_map_has_the_extent_of_the_run_report_map() -> None:
    import dataclasses

    from firetwin.pipeline import run_pipeline
    from reports.svg import map_svg as run_map_svg

    config = RunConfig(simulate=False)
    layout = load_stage(config)
    grid = grid_stage(layout, config).grid
    result = coverage(layout, config, grid=grid, sim="none", probes="P-001")
    run = run_pipeline(dataclasses.replace(config, probe="P-001"))
    frame = r'viewBox="(0 0 [0-9.]+ [0-9.]+)" data-x0="([-0-9.]+)" data-y0="([-0-9.]+)"'
    ours, theirs = re.search(frame, map_svg(result)), re.search(frame, run_map_svg(run))
    assert ours is not None and theirs is not None
    assert ours.groups() == theirs.groups()
