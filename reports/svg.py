"""Inline SVG for the report: the map at true scale with axes, and line charts. Formatting only, no metrics."""
from __future__ import annotations

import math
from html import escape
from typing import Sequence

from planner.methods import MAIN_METHOD, METHODS, RAW_METHOD
from reports.axes import MapFrame, fmt
from reports.model import MapData, PathReport, RunResult
from reports.result_json import sample_trajectory

RAW_COLOUR = "#d62728"
SMOOTH_COLOUR = "#1f5fbf"
TRAJ_COLOUR = "#2ca02c"
PINCH_COLOUR = "#c2185b"
REACHABLE_COLOUR = "#9ecbff"
#: colours of the methods that are neither the main nor the raw route, in table order
_OTHER_COLOURS = ("#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f")

#: kept for callers of the old name: the non-driven baselines' colours keyed by method
BASELINE_COLOURS: dict[str, str] = {}


def method_colour(key: str) -> str:
    """The line colour of a route method: blue for the main (smoothed) route, red for the raw route, then a palette.

    >>> method_colour(MAIN_METHOD.key), method_colour(RAW_METHOD.key)
    ('#1f5fbf', '#d62728')
    """
    if key == MAIN_METHOD.key:
        return SMOOTH_COLOUR
    if key == RAW_METHOD.key:
        return RAW_COLOUR
    others = [m.key for m in METHODS if m.key not in (MAIN_METHOD.key, RAW_METHOD.key)]
    index = others.index(key) if key in others else len(others)
    return _OTHER_COLOURS[index % len(_OTHER_COLOURS)]


BASELINE_COLOURS.update(
    {m.key: method_colour(m.key) for m in METHODS if m.key not in (MAIN_METHOD.key, RAW_METHOD.key)}
)

#: kept for callers of the old helper name
_f = fmt


def _ring_path(frame: MapFrame, ring: Sequence[tuple[float, float]]) -> str:
    return "M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z"


def _rects_path(frame: MapFrame, rects: Sequence[tuple[float, float, float, float]]) -> str:
    parts = []
    for x0, y0, w, h in rects:
        sx, sy = frame.xy(x0, y0 + h)
        parts.append(f"M{sx},{sy}h{fmt(w)}v{fmt(h)}h{fmt(-w)}z")
    return "".join(parts)


# long function: one SVG written in drawing order (layers bottom to top); the pieces are already helpers
def map_svg(run: RunResult, *, show_expanded: bool = True) -> str:
    """The warehouse map at true scale (1 SVG unit = 1 m) with axes, paths, trajectory, probes, docks, markers.

    Layers, bottom to top: coordinate grid, inflated zone, region reachable from the start (failed runs), expanded
    cells, obstacles, paths, the smoothed route's trajectory, probes, docks, start/goal, the closest approach of
    each driven route, collisions, the pinch point, then the axes.
    """
    data: MapData = run.map
    frame = MapFrame(data.bounds_m)
    stroke, font = frame.stroke, frame.font
    out: list[str] = [frame.svg_open(svg_id="map", label="Warehouse map with planned paths"), frame.grid()]
    if data.inflated:
        zone_d = "".join(_ring_path(frame, ring) for polygon in data.inflated for ring in polygon)
        out.append(f'<path class="inflated" d="{zone_d}" fill="#f4c7a1" fill-rule="evenodd"/>')
    if data.reachable:
        out.append(
            f'<path class="reachable" d="{_rects_path(frame, data.reachable)}" fill="{REACHABLE_COLOUR}" '
            f'fill-opacity="0.55"/>'
        )
    if show_expanded and data.expanded_cells:
        out.append(
            f'<path class="expanded" d="{_rects_path(frame, data.expanded_cells)}" fill="#b9e3b0" fill-opacity="0.55"/>'
        )
    obstacle_d = "".join(_ring_path(frame, ring) for polygon in data.obstacles for ring in polygon)
    out.append(f'<path class="obstacles" d="{obstacle_d}" fill="#3a3a3a" fill-rule="evenodd"/>')

    def polyline(points: Sequence[tuple[float, float]], colour: str, cls: str, width: float, dash: str = "") -> None:
        if len(points) < 2:
            return
        dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
        out.append(
            f'<polyline class="{cls}" points="{" ".join(frame.pt(x, y) for x, y in points)}" fill="none" '
            f'stroke="{colour}" stroke-width="{fmt(width)}" stroke-linejoin="round"{dash_attr}/>'
        )

    for method in METHODS:
        if method.key in (MAIN_METHOD.key, RAW_METHOD.key) or method.key not in run.paths:
            continue
        polyline(run.paths[method.key].waypoints_m, method_colour(method.key), f"path-{method.key}", stroke * 1.2,
                 fmt(stroke * 4))
    raw: PathReport | None = run.paths.get(RAW_METHOD.key)
    smoothed: PathReport | None = run.paths.get(MAIN_METHOD.key)
    if raw is not None:
        polyline(raw.waypoints_m, RAW_COLOUR, "path-raw", stroke * 2.2)
    if smoothed is not None:
        polyline(smoothed.waypoints_m, SMOOTH_COLOUR, "path-smoothed", stroke * 2.2)
        if smoothed.sim is not None:
            traj = [(row[1], row[2]) for row in sample_trajectory(smoothed.sim.trajectory, step_s=0.05)]
            polyline(traj, TRAJ_COLOUR, "trajectory", stroke * 1.2, fmt(stroke * 2))
        for x, y in smoothed.waypoints_m[1:-1]:
            cx, cy = frame.xy(x, y)
            out.append(f'<circle class="waypoint" cx="{cx}" cy="{cy}" r="{fmt(stroke * 3)}" fill="{SMOOTH_COLOUR}"/>')

    for address, (x, y) in sorted(data.probes.items()):
        cx, cy = frame.xy(x, y)
        out.append(
            f'<g class="probe"><circle cx="{cx}" cy="{cy}" r="{fmt(font * 0.35)}" fill="#ffcc00" stroke="#7a5c00" '
            f'stroke-width="{fmt(stroke)}"/><text x="{fmt(float(cx) + font * 0.5)}" y="{fmt(float(cy) - font * 0.3)}" '
            f'font-size="{fmt(font)}" fill="#5a4300">{escape(address)}</text></g>'
        )
    for name, (x, y, heading) in sorted(data.docks.items()):
        out.append(dock_marker(frame, name, x, y, heading))
    for label, (x, y), colour in (("start", run.start_m, "#000000"), ("goal", run.goal_m, "#d62728")):
        cx, cy = frame.xy(x, y)
        out.append(
            f'<circle class="{label}" cx="{cx}" cy="{cy}" r="{fmt(font * 0.5)}" fill="none" stroke="{colour}" '
            f'stroke-width="{fmt(stroke * 2)}"><title>{label} ({x:.2f}, {y:.2f}) m</title></circle>'
        )
    out.extend(_event_markers(run, frame))
    out.append(frame.axes(units=run.input.units))
    out.append("</svg>")
    return "".join(out)


def _event_markers(run: RunResult, frame: MapFrame) -> list[str]:
    """The markers of what happened on the map: each driven route's closest approach, the collisions and the pinch
    point of a failed run."""
    stroke, font = frame.stroke, frame.font
    out: list[str] = []
    for key in (RAW_METHOD.key, MAIN_METHOD.key):
        path = run.paths.get(key)
        if path is None or path.sim is None or path.sim.min_clearance_at is None:
            continue
        point = path.sim.min_clearance_at
        cx, cy = frame.xy(point.x_m, point.y_m)
        r = font * 0.75
        diamond = f"M{cx},{fmt(float(cy) - r)}l{fmt(r)},{fmt(r)}l{fmt(-r)},{fmt(r)}l{fmt(-r)},{fmt(-r)}z"
        out.append(
            f'<g class="min-clearance" data-method="{escape(key)}"><path d="{diamond}" fill="none" '
            f'stroke="{method_colour(key)}" stroke-width="{fmt(stroke * 2.5)}"/><title>{escape(path.label)}: closest '
            f"approach {point.clearance_m:.3f} m to {escape(point.layer)} at t = {point.t_s:.2f} s, "
            f"({point.x_m:.2f}, {point.y_m:.2f}) m</title></g>"
        )
    for path in run.paths.values():
        if path.sim is None:
            continue
        for hit in path.sim.collisions:
            cx, cy = frame.xy(hit.x_m, hit.y_m)
            r = font * 0.6
            out.append(
                f'<g class="collision"><line x1="{fmt(float(cx) - r)}" y1="{fmt(float(cy) - r)}" x2="{fmt(float(cx) + r)}" '
                f'y2="{fmt(float(cy) + r)}" stroke="#ff00ff" stroke-width="{fmt(stroke * 2.5)}"/><line '
                f'x1="{fmt(float(cx) - r)}" y1="{fmt(float(cy) + r)}" x2="{fmt(float(cx) + r)}" y2="{fmt(float(cy) - r)}" '
                f'stroke="#ff00ff" stroke-width="{fmt(stroke * 2.5)}"/><title>collision with {escape(hit.layer)} at '
                f't = {hit.t_s:.2f} s</title></g>'
            )
    if run.pinch is not None:
        pinch = run.pinch
        cx, cy = frame.xy(pinch.x_m, pinch.y_m)
        layers = " | ".join(pinch.layers) if pinch.layers else "obstacles"
        text = f"pinch: {pinch.clearance_m:.3f} m between {layers}"
        out.append(
            f'<g class="pinch"><circle cx="{cx}" cy="{cy}" r="{fmt(font * 1.4)}" fill="none" stroke="{PINCH_COLOUR}" '
            f'stroke-width="{fmt(stroke * 3)}"/><circle cx="{cx}" cy="{cy}" r="{fmt(stroke * 3)}" '
            f'fill="{PINCH_COLOUR}"/><text x="{fmt(float(cx) + font * 1.8)}" y="{fmt(float(cy) - font * 0.8)}" '
            f'font-size="{fmt(font * 1.2)}" fill="{PINCH_COLOUR}" stroke="#ffffff" stroke-width="{fmt(stroke * 2)}" '
            f'paint-order="stroke">{escape(text)}</text><title>{escape(text)} at ({pinch.x_m:.2f}, {pinch.y_m:.2f}) m'
            f"</title></g>"
        )
    return out


def dock_marker(frame: MapFrame, name: str, x: float, y: float, heading: float) -> str:
    """A dock: a square at ``(x, y)`` (m) with an arrow along its heading (rad, CCW from +x) and its name."""
    font, stroke = frame.font, frame.stroke
    cx, cy = frame.xy(x, y)
    length = font * 2.0
    tip_x, tip_y = x + math.cos(heading) * length, y + math.sin(heading) * length
    hx, hy = frame.xy(tip_x, tip_y)
    head = font * 0.6
    left = frame.pt(tip_x - math.cos(heading - 0.5) * head, tip_y - math.sin(heading - 0.5) * head)
    right = frame.pt(tip_x - math.cos(heading + 0.5) * head, tip_y - math.sin(heading + 0.5) * head)
    return (
        f'<g class="dock"><rect x="{fmt(float(cx) - font * 0.6)}" y="{fmt(float(cy) - font * 0.6)}" '
        f'width="{fmt(font * 1.2)}" height="{fmt(font * 1.2)}" fill="#17becf" stroke="#0b5c63" '
        f'stroke-width="{fmt(stroke)}"/><line x1="{cx}" y1="{cy}" x2="{hx}" y2="{hy}" stroke="#0b5c63" '
        f'stroke-width="{fmt(stroke * 2)}"/><polygon class="heading" points="{hx},{hy} {left} {right}" '
        f'fill="#0b5c63"/><text x="{fmt(float(cx) + font * 0.8)}" y="{fmt(float(cy) + font * 1.4)}" '
        f'font-size="{fmt(font)}" fill="#0b5c63">{escape(name)}</text>'
        f"<title>dock {escape(name)} ({x:.2f}, {y:.2f}) m, heading {math.degrees(heading):.1f}&#176;</title></g>"
    )


def _thin(data: Sequence[tuple[float, float]], limit: int = 1500) -> Sequence[tuple[float, float]]:
    """Every k-th point (and the last) so that a chart line has at most about ``limit`` points; deterministic."""
    if len(data) <= limit:
        return data
    stride = math.ceil(len(data) / limit)
    thinned = list(data[::stride])
    if thinned[-1] != data[-1]:
        thinned.append(data[-1])
    return thinned


# long function: one chart: frame, ticks, series and legend in drawing order
def _legend_rows(legend: Sequence[tuple[str, str, bool]], left: int, right_edge: int,
                 ) -> list[list[tuple[float, str, str, bool]]]:
    """A chart legend's rows above the plot: ``(x, name, colour, dashed)`` items laid out left to right, wrapped at
    the chart's right edge."""
    rows: list[list[tuple[float, str, str, bool]]] = [[]]
    cursor = float(left)
    for name, colour, dashed in legend:
        item_w = 22 + 6.4 * len(name) + 18
        if rows[-1] and cursor + item_w > right_edge:
            rows.append([])
            cursor = float(left)
        rows[-1].append((cursor, name, colour, dashed))
        cursor += item_w
    return rows


def line_chart(
    series: Sequence[tuple[str, str, Sequence[tuple[float, float]]]],
    *,
    x_label: str,
    y_label: str,
    chart_id: str,
    hlines: Sequence[tuple[str, str, float]] = (),
    markers: Sequence[tuple[str, str, float, float]] = (),
    width: int = 960,
    height: int = 260,
) -> str:
    """A line chart in pixel units that scales to the page width, with its legend above the plot area.

    Parameters
    ----------
    series : sequence of ``(name, colour, [(x, y), ...])``
        The lines.
    hlines : sequence of ``(name, colour, y)``
        Horizontal reference lines (dashed), e.g. the safety distance; they are in the legend and in the y range.
    markers : sequence of ``(name, colour, x, y)``
        Single marked points (e.g. the minimum), drawn as circles with a tooltip.
    """
    points = [p for _, _, data in series for p in data]
    if not points:
        return f'<p class="empty">No data for {escape(y_label)}.</p>'
    xs = [p[0] for p in points]
    ys = [p[1] for p in points] + [value for _, _, value in hlines]
    x_min, x_max = min(xs), max(xs)
    y_min, y_max = min(0.0, min(ys)), max(ys)
    if x_max - x_min < 1e-9:
        x_max = x_min + 1.0
    if y_max - y_min < 1e-9:
        y_max = y_min + 1.0
    y_max += (y_max - y_min) * 0.05
    legend = [(name, colour, False) for name, colour, _ in series] + [(name, colour, True) for name, colour, _ in hlines]
    left, right, bottom = 60, 16, 40
    rows = _legend_rows(legend, left, width - right)
    top = 10 + 16 * len(rows)
    plot_w, plot_h = width - left - right, height - top - bottom

    def sx(x: float) -> str:
        return fmt(left + (x - x_min) / (x_max - x_min) * plot_w)

    def sy(y: float) -> str:
        return fmt(top + (1 - (y - y_min) / (y_max - y_min)) * plot_h)

    out = [
        f'<svg id="{chart_id}" class="chart" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" '
        f'preserveAspectRatio="xMinYMin meet" role="img" aria-label="{escape(y_label)} over {escape(x_label)}">',
        f'<rect x="{left}" y="{top}" width="{plot_w}" height="{plot_h}" fill="#fafafa" stroke="#999"/>',
    ]
    for i in range(5):
        yv = y_min + (y_max - y_min) * i / 4
        xv = x_min + (x_max - x_min) * i / 4
        out.append(
            f'<line x1="{left}" y1="{sy(yv)}" x2="{left + plot_w}" y2="{sy(yv)}" stroke="#e3e3e3"/>'
            f'<text x="{left - 4}" y="{fmt(float(sy(yv)) + 4)}" font-size="11" text-anchor="end">{yv:.2f}</text>'
            f'<text x="{sx(xv)}" y="{top + plot_h + 15}" font-size="11" text-anchor="middle">{xv:.1f}</text>'
        )
    out.append(
        f'<text x="{fmt(left + plot_w / 2)}" y="{height - 6}" font-size="12" text-anchor="middle">{escape(x_label)}</text>'
        f'<text x="14" y="{fmt(top + plot_h / 2)}" font-size="12" text-anchor="middle" '
        f'transform="rotate(-90 14 {fmt(top + plot_h / 2)})">{escape(y_label)}</text>'
    )
    for name, colour, value in hlines:
        out.append(
            f'<line class="hline" x1="{left}" y1="{sy(value)}" x2="{left + plot_w}" y2="{sy(value)}" stroke="{colour}" '
            f'stroke-width="1.5" stroke-dasharray="6 4"><title>{escape(name)}: {value:.3f}</title></line>'
        )
    for name, colour, data in series:
        if len(data) >= 2:
            pts = " ".join(f"{sx(x)},{sy(y)}" for x, y in _thin(data))
            out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1.5"/>')
    for name, colour, x, y in markers:
        out.append(
            f'<circle class="marker" cx="{sx(x)}" cy="{sy(y)}" r="4" fill="none" stroke="{colour}" stroke-width="2">'
            f"<title>{escape(name)}</title></circle>"
        )
    out.append('<g class="chart-legend">')
    for row_index, row in enumerate(rows):
        y = 10 + 16 * row_index
        for lx, name, colour, dashed in row:
            dash = ' stroke-dasharray="4 3"' if dashed else ""
            out.append(
                f'<line x1="{fmt(lx)}" y1="{y + 5}" x2="{fmt(lx + 18)}" y2="{y + 5}" stroke="{colour}" stroke-width="3"{dash}/>'
                f'<text x="{fmt(lx + 22)}" y="{y + 9}" font-size="11">{escape(name)}</text>'
            )
    out.append("</g></svg>")
    return "".join(out)
