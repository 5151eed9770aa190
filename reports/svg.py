"""Inline SVG for the report: the map at true scale and small line charts. Formatting only, no metrics."""
from __future__ import annotations

import math
from html import escape
from typing import Sequence

from reports.model import MapData, PathReport, RunResult

RAW_COLOUR = "#d62728"
SMOOTH_COLOUR = "#1f5fbf"
TRAJ_COLOUR = "#2ca02c"
BASELINE_COLOURS = {"astar4": "#9467bd", "astar8": "#ff7f0e"}


def _f(value: float) -> str:
    """Fixed 3-decimal formatting (millimetres): compact and byte-deterministic."""
    text = f"{value:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


class _Frame:
    """World metres -> SVG user units (metres, y flipped so +y points up on screen)."""

    def __init__(self, bounds: tuple[float, float, float, float], margin: float) -> None:
        minx, miny, maxx, maxy = bounds
        self.minx, self.maxy = minx - margin, maxy + margin
        self.width = (maxx - minx) + 2 * margin
        self.height = (maxy - miny) + 2 * margin

    def pt(self, x: float, y: float) -> str:
        return f"{_f(x - self.minx)},{_f(self.maxy - y)}"

    def xy(self, x: float, y: float) -> tuple[str, str]:
        return _f(x - self.minx), _f(self.maxy - y)


def _ring_path(frame: _Frame, ring: Sequence[tuple[float, float]]) -> str:
    return "M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z"


def _rects_path(frame: _Frame, rects: Sequence[tuple[float, float, float, float]]) -> str:
    parts = []
    for x0, y0, w, h in rects:
        sx, sy = frame.xy(x0, y0 + h)
        parts.append(f"M{sx},{sy}h{_f(w)}v{_f(h)}h{_f(-w)}z")
    return "".join(parts)


def _nice_length(span: float) -> float:
    """A round scale-bar length (1, 2, 5 x 10^k metres) of about a fifth of ``span``."""
    target = max(span / 5.0, 1e-3)
    power = 10 ** math.floor(math.log10(target))
    for step in (1, 2, 5, 10):
        if step * power >= target:
            return step * power
    return 10 * power


def map_svg(run: RunResult, *, show_expanded: bool = True) -> str:
    """The warehouse map at true scale (1 SVG unit = 1 m) with paths, trajectory, probes, dock, scale bar."""
    data: MapData = run.map
    span = max(data.bounds_m[2] - data.bounds_m[0], data.bounds_m[3] - data.bounds_m[1])
    margin = 0.04 * span
    frame = _Frame(data.bounds_m, margin)
    stroke = span / 600.0
    out: list[str] = [
        f'<svg id="map" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {_f(frame.width)} {_f(frame.height + margin)}" '
        f'role="img" aria-label="Warehouse map with planned paths">',
        f'<rect x="0" y="0" width="{_f(frame.width)}" height="{_f(frame.height + margin)}" fill="#ffffff"/>',
    ]
    if data.inflated:
        zone_d = "".join(_ring_path(frame, ring) for polygon in data.inflated for ring in polygon)
        out.append(f'<path class="inflated" d="{zone_d}" fill="#f4c7a1" fill-rule="evenodd"/>')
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
            f'stroke="{colour}" stroke-width="{_f(width)}" stroke-linejoin="round"{dash_attr}/>'
        )

    for method, colour in BASELINE_COLOURS.items():
        if method in run.paths:
            polyline(run.paths[method].waypoints_m, colour, f"path-{method}", stroke * 1.2, _f(stroke * 4))
    raw: PathReport | None = run.paths.get("astar8safe")
    smoothed: PathReport | None = run.paths.get("smoothed")
    if raw is not None:
        polyline(raw.waypoints_m, RAW_COLOUR, "path-raw", stroke * 2.2)
    if smoothed is not None:
        polyline(smoothed.waypoints_m, SMOOTH_COLOUR, "path-smoothed", stroke * 2.2)
        if smoothed.sim is not None:
            traj = [(row[1], row[2]) for row in smoothed.sim.trajectory]
            polyline(traj, TRAJ_COLOUR, "trajectory", stroke * 1.2, _f(stroke * 2))
        for x, y in smoothed.waypoints_m[1:-1]:
            cx, cy = frame.xy(x, y)
            out.append(f'<circle class="waypoint" cx="{cx}" cy="{cy}" r="{_f(stroke * 3)}" fill="{SMOOTH_COLOUR}"/>')

    font = span / 90.0
    for address, (x, y) in sorted(data.probes.items()):
        cx, cy = frame.xy(x, y)
        out.append(
            f'<g class="probe"><circle cx="{cx}" cy="{cy}" r="{_f(font * 0.35)}" fill="#ffcc00" stroke="#7a5c00" '
            f'stroke-width="{_f(stroke)}"/><text x="{_f(float(cx) + font * 0.5)}" y="{_f(float(cy) - font * 0.3)}" '
            f'font-size="{_f(font)}" fill="#5a4300">{escape(address)}</text></g>'
        )
    for name, (x, y, heading) in sorted(data.docks.items()):
        cx, cy = frame.xy(x, y)
        hx, hy = frame.xy(x + math.cos(heading) * font * 1.5, y + math.sin(heading) * font * 1.5)
        out.append(
            f'<g class="dock"><rect x="{_f(float(cx) - font * 0.6)}" y="{_f(float(cy) - font * 0.6)}" '
            f'width="{_f(font * 1.2)}" height="{_f(font * 1.2)}" fill="#17becf" stroke="#0b5c63" '
            f'stroke-width="{_f(stroke)}"/><line x1="{cx}" y1="{cy}" x2="{hx}" y2="{hy}" stroke="#0b5c63" '
            f'stroke-width="{_f(stroke * 2)}"/><text x="{_f(float(cx) + font * 0.8)}" y="{_f(float(cy) + font * 1.4)}" '
            f'font-size="{_f(font)}" fill="#0b5c63">{escape(name)}</text></g>'
        )
    for label, (x, y), colour in (("start", run.start_m, "#000000"), ("goal", run.goal_m, "#d62728")):
        cx, cy = frame.xy(x, y)
        out.append(
            f'<circle class="{label}" cx="{cx}" cy="{cy}" r="{_f(font * 0.5)}" fill="none" stroke="{colour}" '
            f'stroke-width="{_f(stroke * 2)}"><title>{label} ({x:.2f}, {y:.2f}) m</title></circle>'
        )
    for path in run.paths.values():
        if path.sim is None:
            continue
        for hit in path.sim.collisions:
            cx, cy = frame.xy(hit.x_m, hit.y_m)
            r = font * 0.6
            out.append(
                f'<g class="collision"><line x1="{_f(float(cx) - r)}" y1="{_f(float(cy) - r)}" x2="{_f(float(cx) + r)}" '
                f'y2="{_f(float(cy) + r)}" stroke="#ff00ff" stroke-width="{_f(stroke * 2.5)}"/><line '
                f'x1="{_f(float(cx) - r)}" y1="{_f(float(cy) + r)}" x2="{_f(float(cx) + r)}" y2="{_f(float(cy) - r)}" '
                f'stroke="#ff00ff" stroke-width="{_f(stroke * 2.5)}"/><title>collision with {escape(hit.layer)} at '
                f't = {hit.t_s:.2f} s</title></g>'
            )
    # scale bar, bottom left, in the bottom margin
    bar = _nice_length(span)
    x0 = margin
    y0 = frame.height + margin * 0.55
    out.append(
        f'<g class="scalebar"><rect x="{_f(x0)}" y="{_f(y0 - stroke * 3)}" width="{_f(bar)}" height="{_f(stroke * 6)}" '
        f'fill="#000"/><text x="{_f(x0 + bar + font * 0.5)}" y="{_f(y0 + font * 0.35)}" font-size="{_f(font * 1.2)}">'
        f"{_f(bar)} m</text></g>"
    )
    out.append("</svg>")
    return "".join(out)


def line_chart(
    series: Sequence[tuple[str, str, Sequence[tuple[float, float]]]],
    *,
    x_label: str,
    y_label: str,
    chart_id: str,
    width: int = 560,
    height: int = 220,
) -> str:
    """A small line chart in pixel units: ``series`` is ``[(name, colour, [(x, y), ...]), ...]``."""
    points = [p for _, _, data in series for p in data]
    if not points:
        return f'<p class="empty">No data for {escape(y_label)}.</p>'
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    x_min, x_max = min(xs), max(xs)
    y_min, y_max = min(0.0, min(ys)), max(ys)
    if x_max - x_min < 1e-9:
        x_max = x_min + 1.0
    if y_max - y_min < 1e-9:
        y_max = y_min + 1.0
    left, right, top, bottom = 52, 24, 12, 36
    plot_w, plot_h = width - left - right, height - top - bottom

    def sx(x: float) -> str:
        return _f(left + (x - x_min) / (x_max - x_min) * plot_w)

    def sy(y: float) -> str:
        return _f(top + (1 - (y - y_min) / (y_max - y_min)) * plot_h)

    out = [
        f'<svg id="{chart_id}" class="chart" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" '
        f'role="img" aria-label="{escape(y_label)} over {escape(x_label)}">',
        f'<rect x="{left}" y="{top}" width="{plot_w}" height="{plot_h}" fill="#fafafa" stroke="#999"/>',
    ]
    for i in range(5):
        yv = y_min + (y_max - y_min) * i / 4
        xv = x_min + (x_max - x_min) * i / 4
        out.append(
            f'<line x1="{left}" y1="{sy(yv)}" x2="{left + plot_w}" y2="{sy(yv)}" stroke="#e3e3e3"/>'
            f'<text x="{left - 4}" y="{_f(float(sy(yv)) + 4)}" font-size="10" text-anchor="end">{yv:.2f}</text>'
            f'<text x="{sx(xv)}" y="{top + plot_h + 14}" font-size="10" text-anchor="middle">{xv:.1f}</text>'
        )
    out.append(
        f'<text x="{left + plot_w / 2}" y="{height - 4}" font-size="11" text-anchor="middle">{escape(x_label)}</text>'
        f'<text x="12" y="{top + plot_h / 2}" font-size="11" text-anchor="middle" '
        f'transform="rotate(-90 12 {top + plot_h / 2})">{escape(y_label)}</text>'
    )
    for index, (name, colour, data) in enumerate(series):
        if len(data) >= 2:
            pts = " ".join(f"{sx(x)},{sy(y)}" for x, y in data)
            out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1.5"/>')
        lx = left + 8 + index * 170
        out.append(
            f'<rect x="{lx}" y="{top + 6}" width="12" height="3" fill="{colour}"/>'
            f'<text x="{lx + 16}" y="{top + 11}" font-size="10">{escape(name)}</text>'
        )
    out.append("</svg>")
    return "".join(out)
