"""``replanning.html``: the alarm driven with obstacles appearing, from ``replan_dict`` (``replanning.json``).

The map shows the original route (dashed), the boxes that appeared, the points the robot's sensor saw, where it
stopped, and every new route; a table lists the re-plans (when, where, braking, planner time, added time) and the
time lost. The SVG (:func:`replan_map_svg`) is also what ``report.html`` can embed. Computes nothing.
"""
from __future__ import annotations

import math
from html import escape
from pathlib import Path
from typing import Any, Mapping, Sequence

from basis.atomic import write_atomic
from reports.axes import MapFrame, hover_script
from reports.writer import ReportError

__all__ = ["REPLAN_HTML", "render_replanning", "replan_map_svg", "replanning_html"]

REPLAN_HTML = "replanning.html"
#: colours of the successive new routes
ROUTE_COLOURS = ("#1a9850", "#2c7bb6", "#984ea3", "#ff7f00", "#a65628")


def _polyline(frame: MapFrame, points: Sequence[Sequence[float]], colour: str, width: float, dash: str = "",
              cls: str = "route") -> str:
    pts = " ".join(frame.pt(float(x), float(y)) for x, y, *_ in points)
    extra = f' stroke-dasharray="{dash}"' if dash else ""
    return (f'<polyline class="{cls}" points="{pts}" fill="none" stroke="{colour}" stroke-width="{width:.4f}" '
            f'stroke-linejoin="round"{extra}/>')


def replan_map_svg(bounds: tuple[float, float, float, float], obstacles: Any, data: Mapping[str, Any]) -> str:
    """The map of one re-planned run: ``obstacles`` are rings (``reports.preview.geometry_rings``), ``data`` is
    :func:`firetwin.replanning.replan_dict`."""
    frame = MapFrame(bounds)
    w = frame.stroke
    out = [frame.svg_open(svg_id="replan-map", label="Re-planning around an obstacle that appeared"), frame.grid()]
    if obstacles:
        d = "".join("M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z" for poly in obstacles for ring in poly)
        out.append(f'<path class="obstacles" d="{d}" fill="#3a3a3a" fill-rule="evenodd"/>')
    for o in data.get("obstacles", []):
        x1, y1, x2, y2 = o["rect_m"]
        u, v = frame.xy(x1, y2)
        out.append(f'<rect class="appeared" x="{u}" y="{v}" width="{x2 - x1:.4f}" height="{y2 - y1:.4f}" '
                   f'fill="#fdae61" stroke="#d7301f" stroke-width="{w * 2:.4f}"><title>box appearing at '
                   f'{o["t_s"]:g} s</title></rect>')
    out.append(_polyline(frame, data["original_route_m"], "#777777", w * 3, dash=f"{w * 8:.4f}", cls="original"))
    for i, r in enumerate(data.get("replans", [])):
        if r["route_m"]:
            out.append(_polyline(frame, r["route_m"], ROUTE_COLOURS[i % len(ROUTE_COLOURS)], w * 3))
        x1, y1, x2, y2 = r["sensed_box_m"]
        u, v = frame.xy(x1, y2)
        out.append(f'<rect class="sensed" x="{u}" y="{v}" width="{max(x2 - x1, w):.4f}" height="{max(y2 - y1, w):.4f}" '
                   f'fill="none" stroke="#e41a1c" stroke-width="{w * 2:.4f}"/>')
        cx, cy = frame.xy(r["pose"][0], r["pose"][1])
        out.append(f'<circle class="stop" cx="{cx}" cy="{cy}" r="{frame.span / 150:.4f}" fill="#000"><title>re-plan '
                   f'{i + 1} at {r["time_s"]:.1f} s</title></circle>')
    out.append(frame.axes())
    out.append("</svg>")
    return "".join(out)


def _fmt(value: Any, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}" if isinstance(value, float) else escape(str(value))


def replanning_html(bounds: tuple[float, float, float, float], obstacles: Any, data: Mapping[str, Any],
                    drawing: str = "") -> str:
    """``replanning.html`` as one self-contained string."""
    rows = "".join(
        f"<tr><td>{i + 1}</td><td>{_fmt(r['detected_s'], 2)}</td><td>{_fmt(r['time_s'], 2)}</td>"
        f"<td>{_fmt(r['pose'][0])}, {_fmt(r['pose'][1])}</td><td>{_fmt(r['braking_s'])}</td>"
        f"<td>{_fmt(r['stop_distance_m'])}</td><td>{_fmt(r['planning_s'] * 1000, 0)}</td>"
        f"<td>{_fmt(r['added_route_s'], 1)}</td></tr>" for i, r in enumerate(data.get("replans", [])))
    sensor = data["sensor"]
    verdict = "PASSED" if data["passed"] else "FAILED"
    failures = "".join(f"<li>{escape(f)}</li>" for f in data.get("failures", []))
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>Firetwin re-planning: {escape(str(data['probe']))}</title>"
        "<style>body{font-family:sans-serif;margin:1.5em;max-width:1100px}svg{width:100%;height:auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}"
        ".passed{color:#1a9850}.failed{color:#d73027}</style></head><body>"
        f"<h1>Re-planning in the twin: {escape(str(data['probe']))} {escape(Path(drawing).name)}</h1>"
        f"<p id=\"verdict\" class=\"{verdict.lower()}\">{verdict}: {len(data.get('replans', []))} re-plan(s)"
        + (f" on the {escape(str(data['route_method']))} route" if data.get("route_method") else "")
        + f"; arrival "
        f"{_fmt(data['time_s'], 1)} s against {_fmt(data['baseline_time_s'], 1)} s without the obstacle(s): "
        f"<b>{_fmt(data['time_lost_s'], 1)} s lost</b>; body clearance {_fmt(data['min_clearance_m'], 3)} m over the "
        f"whole run; {data['collisions']} collision(s).</p>"
        + (f"<ul id=\"failures\">{failures}</ul>" if failures else "")
        + replan_map_svg(bounds, obstacles, data) + hover_script()
        + "<p>Dashed grey: the original route; orange: the box(es) dropped into the scene; red frames: what the "
        "sensor saw by each re-plan; black dots: where the robot stood still to re-plan; coloured: each new route.</p>"
        f"<p>Sensor: range {sensor['range_m']:g} m, field of view {sensor['fov_deg']:g} deg, {sensor['rays']} rays, "
        f"{sensor['rate_hz']:g} Hz, {sensor['height_m']:g} m above the floor.</p>"
        "<table id=\"replans\"><thead><tr><th>#</th><th>seen (s)</th><th>stood still (s)</th><th>pose (m)</th>"
        "<th>braking (s)</th><th>to the obstacle (m)</th><th>planner (ms)</th><th>added route (s)</th></tr></thead>"
        f"<tbody>{rows}</tbody></table></body></html>\n"
    )


def render_replanning(bounds: tuple[float, float, float, float], obstacles: Any, data: Mapping[str, Any],
                      out_dir: Any, drawing: str = "") -> Path:
    """Write ``DIR/replanning.html`` atomically; return its path.

    Raises
    ------
    ReportError
        If it cannot be written.
    """
    path = Path(out_dir) / REPLAN_HTML
    try:
        write_atomic(path, replanning_html(bounds, obstacles, data, drawing))
    except OSError as exc:
        raise ReportError(f"{path}: cannot write the re-planning report: {exc.strerror or exc}") from exc
    return path
