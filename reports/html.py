"""The self-contained HTML report: one file, inline CSS and SVG, no external references."""
from __future__ import annotations

import importlib.resources
import math
from pathlib import Path

import jinja2
from markupsafe import Markup

from reports.model import METHOD_LABELS, RunResult
from reports.svg import RAW_COLOUR, SMOOTH_COLOUR, line_chart, map_svg


def _template_text(name: str) -> str:
    return importlib.resources.files("reports").joinpath("templates", name).read_text(encoding="utf-8")


def _pct(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:+.1f} %"


def _value(value: object) -> str:
    """A parameter for display: floats to 6 significant digits (0.45, not 0.44999999999999996)."""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _sim_series(run: RunResult, column: int) -> list[tuple[str, str, list[tuple[float, float]]]]:
    series = []
    for method, colour in (("astar8safe", RAW_COLOUR), ("smoothed", SMOOTH_COLOUR)):
        path = run.paths.get(method)
        if path is not None and path.sim is not None:
            series.append((path.label, colour, [(row[0], row[column]) for row in path.sim.trajectory]))
    return series


def render_html(run: RunResult) -> str:
    """The report as one HTML string (deterministic apart from the timestamp, versions and measured times)."""
    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True), undefined=jinja2.StrictUndefined)
    env.filters["value"] = _value
    template = env.from_string(_template_text("report.html.j2"))
    rows = list(run.paths.values())
    clearance = [("smoothed path", SMOOTH_COLOUR, list(run.clearance_profile))]
    return template.render(
        css=Markup(_template_text("report.css")),
        input=run.input,
        input_file_name=Path(run.input.file).name,
        params=run.params,
        start_label=run.start_label,
        goal_label=run.goal_label,
        start_m=run.start_m,
        goal_m=run.goal_m,
        start_snap_m=run.start_snap_m,
        goal_snap_m=run.goal_snap_m,
        rows=rows,
        labels=METHOD_LABELS,
        comparisons=run.comparisons,
        pct=_pct,
        verdict=run.verdict,
        sim_ran=any(r.sim is not None for r in rows),
        notes=run.notes,
        grid_time_s=run.grid_time_s,
        versions=run.versions,
        timestamp=run.timestamp,
        map_svg=Markup(map_svg(run)),
        speed_svg=Markup(
            line_chart(_sim_series(run, 4), x_label="time (s)", y_label="speed (m/s)", chart_id="speed-chart")
        ),
        yaw_svg=Markup(
            line_chart(_sim_series(run, 5), x_label="time (s)", y_label="yaw rate (rad/s)", chart_id="yaw-chart")
        ),
        clearance_svg=Markup(
            line_chart(clearance, x_label="distance along path (m)", y_label="clearance (m)", chart_id="clearance-chart")
        ),
    ) + "\n"
