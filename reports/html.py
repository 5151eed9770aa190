"""The self-contained HTML report: one file, inline CSS, SVG and script, no external references."""
from __future__ import annotations

import base64
import importlib.resources
import math
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

from planner.methods import MAIN_METHOD, RAW_METHOD, ROUTE_METHODS
from reports.axes import hover_script
from reports.model import METHOD_LABELS, RunResult
from reports.svg import PINCH_COLOUR, TRAJ_COLOUR, line_chart, map_svg, method_colour


#: the promise the report states (skipped in the summary when a note of the run already states it)
PROMISE = "distance from the robot's footprint to every obstacle polygon, at every instant of the driven run"


#: the banner's words; the importer's repair texts may already start with them
REPAIR_PREFIX = "input repaired: "


def _strip_prefix(text: str, prefix: str) -> str:
    return text[len(prefix):] if text.lower().startswith(prefix) else text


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


def _driven_keys() -> tuple[str, ...]:
    """The driven methods, raw first and the main route last (so the main route's line is drawn on top)."""
    keys = [m.key for m in ROUTE_METHODS if m.driven and m.key != MAIN_METHOD.key]
    return (*keys, MAIN_METHOD.key)


def _sim_series(run: RunResult, column: int) -> list[tuple[str, str, list[tuple[float, float]]]]:
    series = []
    for key in _driven_keys():
        path = run.paths.get(key)
        if path is not None and path.sim is not None:
            series.append((path.label, method_colour(key), [(row[0], row[column]) for row in path.sim.trajectory]))
    return series


#: colour of the lower bound's reference line in the speed chart
BOUND_COLOUR = "#2ca02c"
#: a driven route counts as stopped where its speed stays below this for at least STOP_MIN_S (m/s, s)
STOP_SPEED = 0.03
STOP_MIN_S = 0.3


def _bound_trapezoid(run: RunResult) -> list[tuple[float, float]]:
    """The lower bound's speed over time: the trapezoid (or triangle) at v_max / a_max over the shortest length."""
    bound = run.response_bound
    if bound is None or bound.length_m <= 0:
        return []
    v, a, length = bound.v_max, bound.a_max, bound.length_m
    peak = min(v, math.sqrt(a * length))
    ramp = peak / a
    cruise = max(0.0, (length - peak * ramp) / v) if peak >= v else 0.0
    return [(0.0, 0.0), (ramp, peak), (ramp + cruise, peak), (2 * ramp + cruise, 0.0)]


def _stops(trajectory: Any) -> list[tuple[float, float]]:
    """``(start, end)`` times where a run stands still (rotations in place, waiting), the start and the end excluded."""
    out: list[tuple[float, float]] = []
    begin: float | None = None
    rows = list(trajectory)
    moved = False
    for row in rows:
        t, v = float(row[0]), abs(float(row[4]))
        if v >= STOP_SPEED:
            if begin is not None and moved and t - begin >= STOP_MIN_S:
                out.append((begin, t))
            begin, moved = None, True
        elif begin is None:
            begin = t
    return out


def _speed_svg(run: RunResult) -> str:
    """Speed over time of the driven routes beside the lower bound's trapezoid; each stop of a route (a rotation
    in place) is marked with its duration: where the time is lost against the bound."""
    series = _sim_series(run, 4)
    markers: list[tuple[str, str, float, float]] = []
    for key in _driven_keys():
        path = run.paths.get(key)
        if path is None or path.sim is None:
            continue
        for begin, end in _stops(path.sim.trajectory):
            markers.append((f"{path.label}: stopped {end - begin:.1f} s from t = {begin:.1f} s (rotation in place)",
                            method_colour(key), (begin + end) / 2, 0.0))
    trapezoid = _bound_trapezoid(run)
    if trapezoid and series and run.response_bound is not None:
        series.append((f"lower bound: {run.response_bound.time_s:.1f} s over the shortest path "
                       f"({run.response_bound.length_m:.2f} m)", BOUND_COLOUR, trapezoid))
    return line_chart(series, x_label="time (s)", y_label="speed (m/s)", chart_id="speed-chart", markers=markers)


def _body_clearance_svg(run: RunResult) -> str:
    """The twin's body clearance over time for both driven routes, the safety distance and the closest points."""
    series: list[tuple[str, str, list[tuple[float, float]]]] = []
    markers: list[tuple[str, str, float, float]] = []
    for key in _driven_keys():
        path = run.paths.get(key)
        if path is None or path.sim is None or not path.sim.clearance_trace:
            continue
        series.append((path.label, method_colour(key), [(float(t), float(c)) for t, c in path.sim.clearance_trace]))
        point = path.sim.min_clearance_at
        if point is not None:
            markers.append(
                (f"{path.label}: {point.clearance_m:.3f} m to {point.layer} at t = {point.t_s:.2f} s",
                 method_colour(key), point.t_s, point.clearance_m)
            )
    if not series:
        return ""
    safety = run.safety_distance_m
    hlines = [(f"safety distance {safety:.2f} m", PINCH_COLOUR, safety)] if safety is not None else []
    return line_chart(
        series, x_label="time (s)", y_label="body clearance (m)", chart_id="body-clearance-chart",
        hlines=hlines, markers=markers,
    )


def _method_legend(run: RunResult) -> list[dict[str, Any]]:
    items: list[dict[str, Any]] = []
    for method in ROUTE_METHODS:
        if method.key not in run.paths:
            continue
        label = run.paths[method.key].label
        if method.key == RAW_METHOD.key:
            label += " (raw)"
        dashed = method.key not in (MAIN_METHOD.key, RAW_METHOD.key)
        items.append({"label": label, "colour": method_colour(method.key), "dashed": dashed})
    main = run.paths.get(MAIN_METHOD.key)
    if main is not None and main.sim is not None:
        items.append({"label": "simulated trajectory", "colour": TRAJ_COLOUR, "dashed": True})
    return items


def render_html(run: RunResult) -> str:
    """The report as one HTML string (deterministic apart from the timestamp, versions and measured times).

    A run with no paths (planning found none) renders the FAILED banner, the error, the map with the region
    reachable from the start and the pinch point, and the sentence of what would fix it.
    """
    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True), undefined=jinja2.StrictUndefined)
    env.filters["value"] = _value
    template = env.from_string(_template_text("report.html.j2"))
    rows = list(run.paths.values())
    clearance = [("smoothed path (centre line)", method_colour(MAIN_METHOD.key), list(run.clearance_profile))]
    planning = run.params.get("clearance_m")
    planning_line = (
        [(f"planning clearance {float(planning):.2f} m", PINCH_COLOUR, float(planning))]
        if isinstance(planning, (int, float)) and not isinstance(planning, bool)
        else []
    )
    main = run.paths.get(MAIN_METHOD.key)
    twin_image = base64.b64encode(run.twin_image_png).decode("ascii") if run.twin_image_png else ""
    return template.render(
        css=Markup(_template_text("report.css")),
        hover_script=Markup(hover_script()),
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
        main_key=MAIN_METHOD.key,
        main_label=main.label if main is not None else MAIN_METHOD.label,
        method_legend=_method_legend(run),
        comparisons=run.comparisons,
        pct=_pct,
        verdict=run.verdict,
        no_path=not rows,
        error=run.error,
        pinch=run.pinch,
        safety_m=run.safety_distance_m,
        sim_ran=any(r.sim is not None for r in rows),
        reachable_shown=bool(run.map.reachable),
        expanded_shown=bool(run.map.expanded_cells),
        closest_shown=any(r.sim is not None and r.sim.min_clearance_at is not None for r in rows),
        twin_image=twin_image,
        replanning=run.replanning,
        replanning_svg=Markup(run.replanning_svg),
        repairs=[_strip_prefix(text, REPAIR_PREFIX) for text in run.input.repairs],
        notes=run.notes,
        promise_in_notes=any(PROMISE in note for note in run.notes),
        grid_time_s=run.grid_time_s,
        versions=run.versions,
        timestamp=run.timestamp,
        map_svg=Markup(map_svg(run)),
        speed_svg=Markup(_speed_svg(run)),
        bound=run.response_bound,
        yaw_svg=Markup(
            line_chart(_sim_series(run, 5), x_label="time (s)", y_label="yaw rate (rad/s)", chart_id="yaw-chart")
        ),
        body_clearance_svg=Markup(_body_clearance_svg(run)),
        clearance_svg=Markup(
            line_chart(clearance, x_label="distance along path (m)", y_label="clearance (m)",
                       chart_id="clearance-chart", hlines=planning_line)
        ),
    ) + "\n"
