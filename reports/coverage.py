"""The coverage report: every probe's response from its dock, as ``coverage.html``, ``coverage.json`` and ``coverage.csv``.

The result objects here (:class:`ProbeSim`, :class:`ProbeResponse`, :class:`CoverageResult`) are plain frozen data
filled by ``firetwin.coverage`` and ``firetwin.dispatch``; this module only formats them (the heat map is the
cost field they carry, coloured), it never recomputes a route or a metric.
"""
from __future__ import annotations

import base64
import csv
import importlib.resources
import io
import json
import math
import os
from dataclasses import dataclass, field
from html import escape
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from basis.text import csv_safe
from reports.axes import MapFrame, hover_script
from reports.model import Verdict
from reports.writer import write_set

#: a polyline or ring in metres: ((x, y), ...)
PointsM = tuple[tuple[float, float], ...]

#: the files :func:`render_coverage` writes
COVERAGE_FILES = ("coverage.html", "coverage.json", "coverage.csv")
#: version of the coverage.json layout
COVERAGE_SCHEMA_VERSION = 1


@dataclass(frozen=True, slots=True)
class ProbeSim:
    """The twin's run of one probe's route.

    Attributes
    ----------
    reached : bool
        The robot reached the approach point.
    time_s : float
        Simulated response time, seconds: the twin's arrival time plus the final rotation in place to face the
        probe (kinematic, see ``turn_time_s``).
    collisions : int
        Contacts with obstacles.
    min_clearance_m : float
        Smallest distance from the robot's footprint to any obstacle during the run and the final rotation, metres.
    reason : str
        Why the run ended (``"reached"``, ``"stuck"``, ``"timeout"``, ``"nan"``).
    drive_time_s : float
        The twin's time to arrive, seconds.
    turn_time_s : float
        Time of the final rotation in place, seconds.
    failures : tuple[str, ...]
        What the twin's run failed (not reached, collisions, body closer than the safety distance).
    trajectory : tuple of (t_s, x_m, y_m, yaw_rad)
        The driven run as the twin sampled it (``coverage.json`` keeps it thinned, as ``result.json`` does).
    """

    reached: bool
    time_s: float
    collisions: int
    min_clearance_m: float
    reason: str = "reached"
    drive_time_s: float = 0.0
    turn_time_s: float = 0.0
    failures: tuple[str, ...] = ()
    trajectory: tuple[tuple[float, float, float, float], ...] = ()


@dataclass(frozen=True, slots=True)
class ProbeResponse:
    """The response to one probe's alarm: where the robot goes, how, and how long it takes.

    Attributes
    ----------
    address : str
        The probe's address code.
    probe_m : tuple[float, float]
        The probe's floor position, metres.
    reachable : bool
        Whether an approach point is reached.
    reason : str
        Why not (empty when reachable).
    dock : str or None
        The serving dock (None when the route starts from a given pose, or when unreachable).
    approach_m : tuple[float, float] or None
        The approach point, metres.
    approach_distance_m : float or None
        From the approach point to the probe, metres.
    length_m : float or None
        Route length from the start pose to the approach point, metres.
    inflection_points : int or None
        Inflection points of the route.
    cumulative_turn_deg : float or None
        Sum of the route's heading changes plus the final rotation to face the probe, degrees.
    final_turn_deg : float or None
        The final rotation in place, degrees (signed, counter-clockwise positive).
    estimated_response_s : float or None
        Kinematic estimate from the start pose (initial turn included) to facing the probe, seconds.
    waypoints_m : PointsM
        The route, start first, metres.
    planned_clearance_m : float or None
        Exact distance of the route polyline to the obstacles, metres.
    sim : ProbeSim or None
        The twin's run, when simulated.
    initial_rotation_deg : float
        The rotation in place from the start heading onto the route, degrees (signed; counted in
        ``cumulative_turn_deg``).
    driven_m : PointsM
        The polyline the twin drives as given (its last segment gives the arrival heading of the final turn).
    route_method : str
        The route method dispatched (``"timed"``: the smoothed route driven for time, issue 19; ``"smoothed"``
        where no timed route keeps the clearances): ``estimated_response_s`` and ``sim`` are its figures.
    paper_estimated_response_s : float or None
        The kinematic estimate of the paper's smoothed route driven by the paper's follower (the comparison
        column), seconds.
    bound_s, bound_length_m : float or None
        The physical lower bound of the response (:func:`planner.timed_graph.response_lower_bound`): the
        rest-to-rest trapezoid time over the exact shortest path at half the width + safety, and its length.
    planned_body_clearance_m : float or None
        The least distance of the footprint swept along the dispatched route as planned, rotations in place
        included (:func:`firetwin.route.dispatch_clearance`), metres; None when not measured (the gate then passes
        the probe only when driven).
    yaw_rate_swing_rps : float
        The largest change of the yaw rate the dispatched route asks of the follower within a third of a second
        (:func:`planner.timed.yaw_rate_swing`; 0 for the paper's route), rad/s: above what the route's speed profile
        is designed for, the twin's tracking loss is not bounded (:func:`firetwin.verdict.tracking_allowance_m`).
    paper_corner_deg : float
        Dispatched on the paper's route: the largest corner its follower takes on the move
        (:func:`firetwin.route.paper_corner_rad`), degrees; 0 for the timed route.
    """

    address: str
    probe_m: tuple[float, float]
    reachable: bool
    reason: str
    dock: str | None
    approach_m: tuple[float, float] | None
    approach_distance_m: float | None
    length_m: float | None
    inflection_points: int | None
    cumulative_turn_deg: float | None
    final_turn_deg: float | None
    estimated_response_s: float | None
    waypoints_m: PointsM
    planned_clearance_m: float | None = None
    sim: ProbeSim | None = None
    initial_rotation_deg: float = 0.0
    driven_m: PointsM = ()
    route_method: str = "smoothed"
    paper_estimated_response_s: float | None = None
    bound_s: float | None = None
    bound_length_m: float | None = None
    planned_body_clearance_m: float | None = None
    yaw_rate_swing_rps: float = 0.0
    paper_corner_deg: float = 0.0

    @property
    def bound_ratio(self) -> float | None:
        """The response time (simulated where simulated) over the lower bound, ``None`` without a bound."""
        response = self.response_s
        if response is None or self.bound_s is None or self.bound_s <= 0:
            return None
        return response / self.bound_s

    @property
    def response_s(self) -> float | None:
        """The response time the gate judges: simulated where simulated, estimated otherwise (s)."""
        if self.sim is not None:
            return self.sim.time_s
        return self.estimated_response_s


@dataclass(frozen=True, slots=True, eq=False)
class HeatMap:
    """Travel distance from the serving dock over the free floor, for the map.

    Attributes
    ----------
    cost_m : (H, W) float64 ndarray, read-only
        Cost-field value per grid cell, metres; ``inf`` where unreached (blocked or disconnected). ``[row, col]``
        with row 0 at the bottom (``origin_xy``).
    origin_xy : tuple[float, float]
        World position of the lower-left corner of cell ``[0, 0]``, metres.
    cell_m : float
        Cell size, metres.
    """

    cost_m: NDArray[np.float64]
    origin_xy: tuple[float, float]
    cell_m: float


@dataclass(frozen=True, slots=True)
class CoverageResult:
    """Everything ``firetwin coverage`` computed, ready to be rendered.

    Attributes
    ----------
    drawing : str
        The drawing file.
    params : Mapping[str, object]
        Parameters (the keys of ``result.json``'s ``params`` plus the coverage options).
    docks : Mapping[str, tuple[float, float, float]]
        The docks used: name -> ``(x, y, heading_rad)``.
    probes : tuple[ProbeResponse, ...]
        One per probe, in address order.
    verdict : Verdict
        Passed, or the failures naming the probes.
    heat : HeatMap
        The cost field for the map.
    bounds_m : tuple[float, float, float, float]
        ``(minx, miny, maxx, maxy)`` of the drawing, metres.
    obstacles : tuple of polygons as rings
        The obstacle polygons (first ring exterior, then holes), metres.
    timings_s : Mapping[str, float]
        Wall times of the stages, seconds (``grid``, ``field``, ``routes``, ``twin``).
    notes : tuple[str, ...]
        How the figures were obtained (stated in the report).
    """

    drawing: str
    params: Mapping[str, object]
    docks: Mapping[str, tuple[float, float, float]]
    probes: tuple[ProbeResponse, ...]
    verdict: Verdict
    heat: HeatMap
    bounds_m: tuple[float, float, float, float]
    obstacles: tuple[tuple[PointsM, ...], ...] = ()
    timings_s: Mapping[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    #: the drawing's units and the damage the user accepted ("input repaired: ..."), as in ``result.json``
    units: str = ""
    repairs: tuple[str, ...] = ()


# ----------------------------------------------------------------------------------------------- JSON / CSV
def _num(value: float | None, digits: int = 4) -> float | None:
    if value is None:
        return None
    number = float(value)
    return round(number, digits) if math.isfinite(number) else None


def _pair(value: tuple[float, float] | None) -> list[float | None] | None:
    return None if value is None else [_num(value[0]), _num(value[1])]


def probe_dict(probe: ProbeResponse) -> dict[str, Any]:
    """One probe as in ``coverage.json``: the issue's keys, in this order, then the rotations and the driven polyline."""
    sim = None
    if probe.sim is not None:
        sim = {
            "reached": probe.sim.reached,
            "time_s": _num(probe.sim.time_s, 3),
            "collisions": int(probe.sim.collisions),
            "min_clearance_m": _num(probe.sim.min_clearance_m),
            "drive_time_s": _num(probe.sim.drive_time_s, 3),
            "turn_time_s": _num(probe.sim.turn_time_s, 3),
            "trajectory": [[_num(t), _num(x), _num(y), _num(yaw)] for t, x, y, yaw in probe.sim.trajectory],
        }
    return {
        "address": probe.address,
        "probe_m": _pair(probe.probe_m),
        "reachable": probe.reachable,
        "reason": probe.reason,
        "dock": probe.dock,
        "approach_m": _pair(probe.approach_m),
        "length_m": _num(probe.length_m),
        "inflection_points": probe.inflection_points,
        "cumulative_turn_deg": _num(probe.cumulative_turn_deg, 3),
        "estimated_response_s": _num(probe.estimated_response_s, 3),
        "waypoints_m": [[_num(x), _num(y)] for x, y in probe.waypoints_m],
        "sim": sim,
        "initial_rotation_deg": _num(probe.initial_rotation_deg, 3),
        "final_turn_deg": _num(probe.final_turn_deg, 3),
        "driven_m": [[_num(x), _num(y)] for x, y in probe.driven_m],
        "route_method": probe.route_method,
        "paper_estimated_response_s": _num(probe.paper_estimated_response_s, 3),
        "bound_s": _num(probe.bound_s, 3),
        "bound_length_m": _num(probe.bound_length_m),
        "bound_ratio": _num(probe.bound_ratio, 4),
        "planned_body_clearance_m": _num(probe.planned_body_clearance_m),
        "yaw_rate_swing_rps": _num(probe.yaw_rate_swing_rps, 4) if probe.reachable else None,
        "paper_corner_deg": _num(probe.paper_corner_deg, 3) if probe.reachable else None,
    }


def _json_params(params: Mapping[str, object]) -> dict[str, object]:
    out: dict[str, object] = {}
    for key, value in params.items():
        if isinstance(value, float):
            out[key] = value if math.isfinite(value) else None
        elif isinstance(value, (str, int, bool)) or value is None:
            out[key] = value
        else:
            out[key] = str(value)
    return out


def coverage_dict(result: CoverageResult) -> dict[str, Any]:
    """``coverage.json`` as a dict: ``schema``, ``verdict`` (``passed``, ``failures``), ``params``, ``probes``."""
    return {
        "schema": COVERAGE_SCHEMA_VERSION,
        "verdict": {"passed": result.verdict.passed, "failures": list(result.verdict.failures)},
        "params": _json_params(result.params),
        "input": {"file": result.drawing, "units": result.units, "repairs": list(result.repairs)},
        "docks": {name: [_num(x), _num(y), _num(h, 6)] for name, (x, y, h) in sorted(result.docks.items())},
        "probes": [probe_dict(p) for p in result.probes],
        "timings_s": {k: _num(v, 4) for k, v in result.timings_s.items()},
    }


def coverage_json_text(result: CoverageResult) -> str:
    """``coverage.json`` as text."""
    return json.dumps(coverage_dict(result), indent=2, allow_nan=False) + "\n"


CSV_COLUMNS = (
    "address", "probe_x_m", "probe_y_m", "reachable", "dock", "approach_x_m", "approach_y_m", "approach_distance_m",
    "length_m", "inflection_points", "cumulative_turn_deg", "estimated_response_s", "sim_reached", "sim_time_s",
    "sim_collisions", "sim_min_clearance_m", "status", "reason", "route_method", "paper_estimated_response_s",
    "bound_s", "bound_ratio", "planned_body_clearance_m",
)


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.4f}".rstrip("0").rstrip(".")
    return csv_safe(value)  # a drawing's text (address, layer, reason) must not run as a formula


def coverage_csv_text(result: CoverageResult) -> str:
    """``coverage.csv``: one row per probe (``status`` is pass, fail or unreachable)."""
    failed = failing_probes(result)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for p in result.probes:
        approach = p.approach_m or (None, None)
        sim = p.sim
        writer.writerow([_cell(v) for v in (
            p.address, p.probe_m[0], p.probe_m[1], p.reachable, p.dock, approach[0], approach[1],
            p.approach_distance_m, p.length_m, p.inflection_points, p.cumulative_turn_deg, p.estimated_response_s,
            None if sim is None else sim.reached, None if sim is None else sim.time_s,
            None if sim is None else sim.collisions, None if sim is None else sim.min_clearance_m,
            status(p, failed), p.reason, p.route_method if p.reachable else None, p.paper_estimated_response_s,
            p.bound_s, p.bound_ratio, p.planned_body_clearance_m,
        )])
    return buffer.getvalue()


def failing_probes(result: CoverageResult) -> frozenset[str]:
    """Addresses named by a verdict failure (a failure starts with ``ADDRESS:``)."""
    names = {p.address for p in result.probes}
    return frozenset(f.split(":", 1)[0] for f in result.verdict.failures if f.split(":", 1)[0] in names)


def status(probe: ProbeResponse, failed: frozenset[str]) -> str:
    """``unreachable``, ``fail`` or ``pass``."""
    if not probe.reachable:
        return "unreachable"
    return "fail" if probe.address in failed else "pass"


# ----------------------------------------------------------------------------------------------- HTML
def _template_text(name: str) -> str:
    return importlib.resources.files("reports").joinpath("templates", name).read_text(encoding="utf-8")


#: heat-map colour stops (near -> far), a perceptually ordered blue-green-yellow-red ramp
_RAMP = np.array([[49, 54, 149], [69, 117, 180], [116, 173, 209], [171, 217, 233], [254, 224, 144],
                  [253, 174, 97], [244, 109, 67], [215, 48, 39], [165, 0, 38]], dtype=np.float64)
#: the colour of blocked or unreached floor
_NO_VALUE = (236, 236, 236)
#: the heat map is downsampled so that its longer side has at most this many pixels
MAX_HEAT_PIXELS = 900


def _ramp(t: NDArray[np.float64]) -> NDArray[np.uint8]:
    t = np.clip(t, 0.0, 1.0) * (len(_RAMP) - 1)
    low = np.floor(t).astype(int)
    high = np.minimum(low + 1, len(_RAMP) - 1)
    frac = (t - low)[..., None]
    return np.asarray(_RAMP[low] * (1 - frac) + _RAMP[high] * frac, dtype=np.float64).round().astype(np.uint8)


def heat_png(heat: HeatMap) -> tuple[str, float]:
    """The heat map as a base64 PNG (north up) and the maximum cost shown (m, the legend's top)."""
    from PIL import Image

    cost = np.asarray(heat.cost_m, dtype=np.float64)
    step = max(1, int(math.ceil(max(cost.shape) / MAX_HEAT_PIXELS)))
    cost = cost[::step, ::step]
    finite = np.isfinite(cost)
    top = float(cost[finite].max()) if finite.any() else 1.0
    top = top if top > 0 else 1.0
    rgb = np.empty(cost.shape + (3,), np.uint8)
    rgb[...] = _NO_VALUE
    rgb[finite] = _ramp(cost[finite] / top)
    image = Image.fromarray(rgb[::-1].copy(), mode="RGB")  # row 0 is the bottom of the drawing
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", compress_level=6)
    return base64.b64encode(buffer.getvalue()).decode("ascii"), top


def _f(value: float) -> str:
    text = f"{value:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


class _Frame(MapFrame):
    """The run report's map frame (axes, ticks, grid, hover read-out), with the corner names this map uses."""

    def __init__(self, bounds: tuple[float, float, float, float]) -> None:
        super().__init__(bounds)
        self.minx, self.maxy = self.x0, self.y0


STATUS_COLOURS = {"pass": "#1a9850", "fail": "#d73027", "unreachable": "#000000"}
#: routes drawn on the map: the slowest ones
SLOWEST_ROUTES = 5


def map_svg(result: CoverageResult, png: str | None = None) -> str:
    """The map: heat map image at true scale, obstacles, slowest routes, docks and probes (by status).

    ``png`` is :func:`heat_png`'s image when the caller already has it.
    """
    heat = result.heat
    rows, cols = heat.cost_m.shape
    gx0, gy0 = heat.origin_xy
    gx1, gy1 = gx0 + cols * heat.cell_m, gy0 + rows * heat.cell_m
    bounds = result.bounds_m  # the drawing's extent: one map extent for every map (the heat image is clipped to it)
    span = max(bounds[2] - bounds[0], bounds[3] - bounds[1], 1e-6)
    frame = _Frame(bounds)
    stroke = span / 500.0
    if png is None:
        png = heat_png(heat)[0]
    out = [
        frame.svg_open(svg_id="coverage-map", label="Travel distance from the serving dock"),
        frame.grid(),
        f'<image class="heat" x="{_f(gx0 - frame.minx)}" y="{_f(frame.maxy - gy1)}" width="{_f(gx1 - gx0)}" '
        f'height="{_f(gy1 - gy0)}" preserveAspectRatio="none" style="image-rendering:pixelated" opacity="0.92" '
        f'href="data:image/png;base64,{png}"/>',
    ]
    if result.obstacles:
        d = "".join("M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z" for poly in result.obstacles for ring in poly)
        out.append(f'<path class="obstacles" d="{d}" fill="#3a3a3a" fill-rule="evenodd"/>')
    slow = sorted((p for p in result.probes if p.reachable and p.response_s is not None),
                  key=lambda p: -float(p.response_s or 0.0))[:SLOWEST_ROUTES]
    for p in slow:
        pts = " ".join(frame.pt(x, y) for x, y in p.waypoints_m)
        out.append(f'<polyline class="route" data-address="{escape(p.address)}" points="{pts}" fill="none" '
                   f'stroke="#ffffff" stroke-width="{_f(stroke * 4)}" stroke-linejoin="round" opacity="0.9"/>')
        out.append(f'<polyline class="route" points="{pts}" fill="none" stroke="#111111" '
                   f'stroke-width="{_f(stroke * 2)}" stroke-linejoin="round"/>')
    for name, (x, y, heading) in sorted(result.docks.items()):
        hx, hy = x + 0.9 * math.cos(heading), y + 0.9 * math.sin(heading)
        out.append(f'<g class="dock"><title>dock {escape(name)}</title>'
                   f'<rect x="{_f(x - 0.4 - frame.minx)}" y="{_f(frame.maxy - y - 0.4)}" width="0.8" height="0.8" '
                   f'fill="#ffffff" stroke="#000000" stroke-width="{_f(stroke * 1.5)}"/>'
                   f'<line x1="{frame.pt(x, y).split(",")[0]}" y1="{frame.pt(x, y).split(",")[1]}" '
                   f'x2="{frame.pt(hx, hy).split(",")[0]}" y2="{frame.pt(hx, hy).split(",")[1]}" stroke="#000000" '
                   f'stroke-width="{_f(stroke * 1.5)}"/></g>')
    failed = failing_probes(result)
    for p in result.probes:
        state = status(p, failed)
        cx, cy = frame.pt(*p.probe_m).split(",")
        title = f"{p.address}: {state}" + (f", {p.response_s:.1f} s" if p.response_s is not None else "")
        if p.approach_m is not None:
            ax, ay = frame.pt(*p.approach_m).split(",")
            out.append(f'<line class="approach" x1="{cx}" y1="{cy}" x2="{ax}" y2="{ay}" stroke="#555555" '
                       f'stroke-width="{_f(stroke)}" stroke-dasharray="{_f(stroke * 3)}"/>')
        out.append(f'<circle class="probe probe-{state}" data-address="{escape(p.address)}" cx="{cx}" cy="{cy}" '
                   f'r="{_f(span / 120)}" fill="{STATUS_COLOURS[state]}" stroke="#ffffff" '
                   f'stroke-width="{_f(stroke)}"><title>{escape(title)}</title></circle>')
    out.append(frame.axes())
    out.append("</svg>")
    return "".join(out)


def legend_svg(top_m: float) -> str:
    """A horizontal colour bar from 0 to ``top_m`` metres with five ticks."""
    stops = "".join(
        f'<stop offset="{i / (len(_RAMP) - 1):.3f}" stop-color="rgb({int(c[0])},{int(c[1])},{int(c[2])})"/>'
        for i, c in enumerate(_RAMP))
    ticks = []
    for i in range(5):
        x = 10 + i * 75
        ticks.append(f'<line x1="{x}" y1="22" x2="{x}" y2="27" stroke="#333"/>'
                     f'<text x="{x}" y="39" text-anchor="middle">{top_m * i / 4:.0f}</text>')
    return (f'<svg id="heat-legend" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 420 44" width="420" height="44">'
            f'<defs><linearGradient id="heat-ramp">{stops}</linearGradient></defs>'
            f'<rect x="10" y="4" width="300" height="18" fill="url(#heat-ramp)" stroke="#333"/>{"".join(ticks)}'
            f'<text x="318" y="18">m from the dock</text></svg>')


def render_coverage_html(result: CoverageResult) -> str:
    """``coverage.html`` as one string (self-contained: inline CSS, SVG, PNG and script)."""
    import jinja2
    from markupsafe import Markup

    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True), undefined=jinja2.StrictUndefined)
    template = env.from_string(_template_text("coverage.html.j2"))
    failed = failing_probes(result)
    png, top = heat_png(result.heat)
    rows = []
    for p in result.probes:
        rows.append({
            "p": p,
            "status": status(p, failed),
            "response": p.response_s,
            "source": "twin" if p.sim is not None else ("estimate" if p.estimated_response_s is not None else ""),
        })
    reachable = [p for p in result.probes if p.reachable]
    return template.render(
        css=Markup(_template_text("coverage.css")),
        result=result,
        file_name=Path(result.drawing).name,
        rows=rows,
        reachable=len(reachable),
        simulated=sum(p.sim is not None for p in result.probes),
        map_svg=Markup(map_svg(result, png) + hover_script()),
        legend_svg=Markup(legend_svg(top)),
        fmt=lambda v, d=2: "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{d}f}",
    ) + "\n"


def render_coverage(result: CoverageResult, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``coverage.html``, ``coverage.csv`` and ``coverage.json`` into ``out_dir``; return the HTML's path.

    All three are rendered in memory first and written atomically; ``coverage.json`` is written last (its presence
    means the others beside it are complete).

    Raises
    ------
    ReportError
        If the folder cannot be created or written.
    """
    return write_set(out_dir, [("coverage.html", render_coverage_html(result)), ("coverage.csv", coverage_csv_text(result)),
                               ("coverage.json", coverage_json_text(result))], "the coverage report")
