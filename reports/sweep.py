"""The result of ``firetwin sweep`` and its two files: ``sweep.csv`` (one row per combination) and ``sweep.html``.

:class:`SweepRow` and :class:`SweepResult` are plain frozen values (SI units) filled by :mod:`firetwin.sweep`;
this module only formats them (tables, inline SVG charts) and never recomputes a plan. The charts are small
hand-written SVG (log axes for planning time against cell count) so the page has no external reference.
"""
from __future__ import annotations

import csv
import importlib.resources
import io
import math
import os
import statistics
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, fields
from html import escape
from pathlib import Path

import jinja2
from markupsafe import Markup

from basis.atomic import write_atomic
from basis.text import csv_safe

#: status of a row whose route was planned
STATUS_OK = "ok"
#: status of a row without a path at this clearance
STATUS_NO_PATH = "no-path"

#: colour of each method's series (table order of :data:`planner.methods.METHODS`)
METHOD_COLOURS: dict[str, str] = {"astar4": "#7f7f7f", "astar8": "#d62728", "astar8safe": "#1f77b4", "smoothed": "#2ca02c"}
#: dash pattern of the i-th cell size's series
DASHES: tuple[str, ...] = ("", "6 3", "2 2", "8 3 2 3", "1 3", "10 4")


@dataclass(frozen=True, slots=True)
class SweepRow:
    """One combination (cell size, safety distance, method, start/goal pair) of a sweep.

    Lengths in metres, times in seconds, angles in degrees. A row without a path (``status == "no-path"``) has
    ``None`` for every route measure and says in ``max_safety_m`` the largest safety distance that would connect
    the pair on the same grid (None when not even a safety distance of 0 connects it) and in ``message`` why.
    """

    cell_m: float
    safety_m: float
    clearance_m: float
    grid_rows: int
    grid_cols: int
    method: str
    start: str
    goal: str
    status: str
    length_m: float | None = None
    inflection_points: int | None = None
    cumulative_turn_deg: float | None = None
    expanded_cells: int | None = None
    plan_time_s: float | None = None
    los_checks: int | None = None
    min_clearance_m: float | None = None
    max_safety_m: float | None = None
    sim_reached: bool | None = None
    sim_reason: str | None = None
    sim_time_s: float | None = None
    sim_min_clearance_m: float | None = None
    sim_collisions: int | None = None
    grid_time_s: float = 0.0
    message: str = ""
    estimate_s: float | None = None

    @property
    def cell_count(self) -> int:
        """Cells of the grid (rows x columns)."""
        return self.grid_rows * self.grid_cols


#: the CSV columns, in order (the fields of :class:`SweepRow`)
CSV_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(SweepRow))


@dataclass(frozen=True, slots=True)
class SweepResult:
    """Every row of a sweep and what it was run with.

    Attributes
    ----------
    drawing : str
        The drawing file.
    cells_m, safeties_m : tuple of float
        The cell sizes and safety distances swept, metres.
    methods : tuple of str
        Method keys (:data:`planner.methods.METHOD_KEYS`), table order.
    goals : tuple of str
        The goal labels (e.g. ``probe P-001``), in order.
    rows : tuple of SweepRow
        One per (cell, safety, goal, method), in that nesting order.
    simulated : bool
        Whether the driven methods ran in the twin.
    jobs : str
        How the tasks ran (``"2 local processes"``, ``"dask tcp://..."``).
    wall_time_s : float
        Wall time of the whole sweep, seconds.
    machine : str
        The machine the timings come from (CPU count and model).
    method_labels : tuple of (str, str)
        ``(key, label)`` of each method.
    settings : tuple of (str, str)
        ``(name, value)`` of what every row shares besides its cell and safety (robot, rasterisation, approach
        radius, what-if blockages, the twin's step and limit), for display as given.
    """

    drawing: str
    cells_m: tuple[float, ...]
    safeties_m: tuple[float, ...]
    methods: tuple[str, ...]
    goals: tuple[str, ...]
    rows: tuple[SweepRow, ...]
    simulated: bool
    jobs: str
    wall_time_s: float
    machine: str
    method_labels: tuple[tuple[str, str], ...] = ()
    settings: tuple[tuple[str, str], ...] = ()

    def select(self, *, cell_m: float | None = None, safety_m: float | None = None, method: str | None = None,
               goal: str | None = None) -> list[SweepRow]:
        """The rows matching every given value (cell and safety compared to 1e-9 m)."""
        out = []
        for row in self.rows:
            if cell_m is not None and not math.isclose(row.cell_m, cell_m, abs_tol=1e-9):
                continue
            if safety_m is not None and not math.isclose(row.safety_m, safety_m, abs_tol=1e-9):
                continue
            if method is not None and row.method != method:
                continue
            if goal is not None and row.goal != goal:
                continue
            out.append(row)
        return out


@dataclass(frozen=True, slots=True)
class SummaryRow:
    """The rows of one (cell, safety, method) over every goal: medians of the planned ones."""

    cell_m: float
    safety_m: float
    method: str
    grid: str
    planned: int
    no_path: int
    length_m: float | None
    inflection_points: float | None
    cumulative_turn_deg: float | None
    expanded_cells: float | None
    plan_time_s: float | None
    sim_time_s: float | None
    max_safety_m: float | None


def _median(values: Iterable[float | int | None]) -> float | None:
    kept = [float(v) for v in values if v is not None]
    return statistics.median(kept) if kept else None


def summarise(result: SweepResult) -> list[SummaryRow]:
    """One :class:`SummaryRow` per (cell, safety, method), in sweep order."""
    out = []
    for cell in result.cells_m:
        for safety in result.safeties_m:
            for method in result.methods:
                rows = result.select(cell_m=cell, safety_m=safety, method=method)
                if not rows:
                    continue
                ok = [r for r in rows if r.status == STATUS_OK]
                missing = [r.max_safety_m for r in rows if r.status != STATUS_OK and r.max_safety_m is not None]
                out.append(SummaryRow(
                    cell_m=cell, safety_m=safety, method=method, grid=f"{rows[0].grid_cols} x {rows[0].grid_rows}",
                    planned=len(ok), no_path=len(rows) - len(ok),
                    length_m=_median(r.length_m for r in ok),
                    inflection_points=_median(r.inflection_points for r in ok),
                    cumulative_turn_deg=_median(r.cumulative_turn_deg for r in ok),
                    expanded_cells=_median(r.expanded_cells for r in ok),
                    plan_time_s=_median(r.plan_time_s for r in ok),
                    sim_time_s=_median(r.sim_time_s for r in ok),
                    max_safety_m=min(missing) if missing else None,
                ))
    return out


# ----------------------------------------------------------------------------------------------- CSV
def _csv_value(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else ""
    return csv_safe(value)  # a drawing's text (address, layer, reason) must not run as a formula


def csv_text(result: SweepResult) -> str:
    """``sweep.csv``: a header of :data:`CSV_COLUMNS` and one line per row (empty cell = not measured)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in result.rows:
        writer.writerow([_csv_value(getattr(row, name)) for name in CSV_COLUMNS])
    return buffer.getvalue()


# ----------------------------------------------------------------------------------------------- charts
Series = tuple[str, str, str, Sequence[tuple[float, float]]]  # (name, colour, dash, points)


def _f(value: float) -> str:
    text = f"{value:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _ticks(lo: float, hi: float, log: bool) -> list[float]:
    if log:
        first, last = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
        return [10.0 ** k for k in range(first, last + 1)]
    span = hi - lo
    step = 10 ** math.floor(math.log10(span / 4)) if span > 0 else 1.0
    for mult in (1, 2, 5, 10):
        if span / (step * mult) <= 6:
            step *= mult
            break
    start = math.floor(lo / step) * step
    return [start + i * step for i in range(int(math.ceil((hi - start) / step)) + 1)]


def _tick_text(value: float) -> str:
    if value == 0:
        return "0"
    if abs(value) >= 1e4 or abs(value) < 1e-3:
        return f"{value:.0e}".replace("e+0", "e").replace("e-0", "e-")
    return f"{value:.6g}"


# long function: one chart: frame, log or linear ticks, series and legend in drawing order
def _axis_range(values: Sequence[float], log: bool, *, from_zero: bool) -> tuple[float, float]:
    """The span of an axis: the data's (from 0 on a linear axis with ``from_zero``), whole decades on a log axis,
    widened when the data is a single value."""
    lo, hi = min(values), max(values)
    if from_zero and not log:
        lo = min(0.0, lo)
    if log:
        lo, hi = 10 ** math.floor(math.log10(lo)), 10 ** math.ceil(math.log10(hi))
    if hi - lo < 1e-12:
        if log:
            return lo / 10, hi * 10
        return (lo, hi + 1) if from_zero else (lo - 1, hi + 1)
    return lo, hi


def xy_chart(
    series: Sequence[Series],
    *,
    x_label: str,
    y_label: str,
    chart_id: str,
    title: str = "",
    log_x: bool = False,
    log_y: bool = False,
    width: int = 640,
    height: int = 300,
    markers: bool = True,
) -> str:
    """A line chart as a standalone SVG element (deterministic text; log axes for positive data).

    Parameters
    ----------
    series : sequence of (name, colour, dash, [(x, y), ...])
        One polyline each (points sorted by x by the caller); ``dash`` an SVG ``stroke-dasharray`` or "".
    x_label, y_label : str
        Axis titles (with units).
    chart_id : str
        The SVG element's id.
    log_x, log_y : bool
        Logarithmic axes (points with a non-positive coordinate are left out).
    """
    def usable(p: tuple[float, float]) -> bool:
        return all(math.isfinite(v) for v in p) and (not log_x or p[0] > 0) and (not log_y or p[1] > 0)

    data = [(name, colour, dash, [p for p in pts if usable(p)]) for name, colour, dash, pts in series]
    points = [p for *_, pts in data for p in pts]
    if not points:
        return f'<p class="empty">No data for {escape(y_label)}.</p>'
    x_lo, x_hi = _axis_range([p[0] for p in points], log_x, from_zero=False)
    y_lo, y_hi = _axis_range([p[1] for p in points], log_y, from_zero=True)
    legend_rows = (len(data) + 2) // 3
    left, right, top, bottom = 62, 16, 28 + 14 * legend_rows, 40
    plot_w, plot_h = width - left - right, height - top - bottom

    def tx(v: float, lo: float, hi: float, log: bool) -> float:
        if log:
            return (math.log10(v) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
        return (v - lo) / (hi - lo)

    def sx(x: float) -> str:
        return _f(left + tx(x, x_lo, x_hi, log_x) * plot_w)

    def sy(y: float) -> str:
        return _f(top + (1 - tx(y, y_lo, y_hi, log_y)) * plot_h)

    out = [
        f'<svg id="{escape(chart_id)}" class="chart" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" '
        f'width="{width}" height="{height}" role="img" aria-label="{escape(y_label)} against {escape(x_label)}" '
        f'font-family="sans-serif">',
        f'<rect x="0" y="0" width="{width}" height="{height}" fill="#ffffff"/>',
        f'<rect x="{left}" y="{top}" width="{plot_w}" height="{plot_h}" fill="#fafafa" stroke="#999"/>',
    ]
    if title:
        out.append(f'<text x="{left}" y="14" font-size="12" font-weight="bold">{escape(title)}</text>')
    for value in _ticks(y_lo, y_hi, log_y):
        if y_lo - 1e-12 <= value <= y_hi + 1e-12:
            y = sy(value)
            out.append(f'<line x1="{left}" y1="{y}" x2="{left + plot_w}" y2="{y}" stroke="#e3e3e3"/>'
                       f'<text x="{left - 4}" y="{_f(float(y) + 4)}" font-size="10" text-anchor="end">'
                       f'{_tick_text(value)}</text>')
    for value in _ticks(x_lo, x_hi, log_x):
        if x_lo - 1e-12 <= value <= x_hi + 1e-12:
            x = sx(value)
            out.append(f'<line x1="{x}" y1="{top}" x2="{x}" y2="{top + plot_h}" stroke="#eeeeee"/>'
                       f'<text x="{x}" y="{top + plot_h + 14}" font-size="10" text-anchor="middle">'
                       f'{_tick_text(value)}</text>')
    out.append(
        f'<text x="{left + plot_w / 2:.1f}" y="{height - 6}" font-size="11" text-anchor="middle">{escape(x_label)}</text>'
        f'<text x="14" y="{top + plot_h / 2:.1f}" font-size="11" text-anchor="middle" '
        f'transform="rotate(-90 14 {top + plot_h / 2:.1f})">{escape(y_label)}</text>'
    )
    for index, (name, colour, dash, pts) in enumerate(data):
        dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
        if len(pts) >= 2:
            coords = " ".join(f"{sx(x)},{sy(y)}" for x, y in pts)
            out.append(f'<polyline points="{coords}" fill="none" stroke="{colour}" stroke-width="1.6"{dash_attr}/>')
        if markers or len(pts) == 1:
            out.extend(f'<circle cx="{sx(x)}" cy="{sy(y)}" r="2.5" fill="{colour}"/>' for x, y in pts)
        lx = left + (index % 3) * (plot_w // 3)
        ly = 24 + 14 * (index // 3)
        out.append(f'<line x1="{lx}" y1="{ly - 4}" x2="{lx + 18}" y2="{ly - 4}" stroke="{colour}" stroke-width="2"'
                   f'{dash_attr}/><text x="{lx + 22}" y="{ly}" font-size="10">{escape(name)}</text>')
    out.append("</svg>")
    return "".join(out)


def _series_by(result: SweepResult, value: Callable[[SummaryRow], float | None], x_of: Callable[[SummaryRow], float],
               *, group_by_cell: bool) -> list[Series]:
    summary = summarise(result)
    labels = dict(result.method_labels)
    out: list[Series] = []
    groups = result.cells_m if group_by_cell else (None,)
    for ci, cell in enumerate(groups):
        for method in result.methods:
            pts = []
            for row in summary:
                if row.method != method or (cell is not None and not math.isclose(row.cell_m, cell)):
                    continue
                v = value(row)
                if v is not None:
                    pts.append((x_of(row), float(v)))
            if pts:
                name = labels.get(method, method) if cell is None else f"{method} @ {cell * 100:g} cm"
                out.append((name, METHOD_COLOURS.get(method, "#000000"), DASHES[ci % len(DASHES)] if cell is not None else "",
                            sorted(pts)))
    return out


def sweep_charts(result: SweepResult) -> dict[str, str]:
    """The charts of the page, by id: planning time against cells (log-log), and four measures against safety."""
    cells = {(r.cell_m, r.safety_m): r.cell_count for r in result.rows}
    charts: dict[str, str] = {}
    time_series: list[Series] = []
    for si, safety in enumerate(result.safeties_m):
        for method in result.methods:
            pts = sorted(
                (float(cells[(row.cell_m, row.safety_m)]), row.plan_time_s)
                for row in summarise(result)
                if row.method == method and math.isclose(row.safety_m, safety) and row.plan_time_s is not None
            )
            if pts:
                time_series.append((f"{method}, safety {safety * 100:g} cm", METHOD_COLOURS.get(method, "#000"),
                                    DASHES[si % len(DASHES)], pts))
    charts["time-vs-cells"] = xy_chart(time_series, x_label="grid cells (rows x columns)",
                                       y_label="planning time, median over goals (s)", chart_id="time-vs-cells",
                                       title="Planning time against cell count", log_x=True, log_y=True)
    for key, label, getter in (
        ("length", "route length, median (m)", lambda r: r.length_m),
        ("inflections", "inflection points, median", lambda r: r.inflection_points),
        ("turn", "cumulative turning angle, median (deg)", lambda r: r.cumulative_turn_deg),
        ("response", "response time in the twin, median (s)", lambda r: r.sim_time_s),
    ):
        charts[f"{key}-vs-safety"] = xy_chart(
            _series_by(result, getter, lambda r: r.safety_m * 100, group_by_cell=True),
            x_label="safety distance (cm)", y_label=label, chart_id=f"{key}-vs-safety",
            title=label.split(",")[0].capitalize() + " against safety distance")
    return charts


# ----------------------------------------------------------------------------------------------- HTML
def _template_text(name: str) -> str:
    return importlib.resources.files("reports").joinpath("templates", name).read_text(encoding="utf-8")


def _num(value: float | int | None, digits: int = 3) -> str:
    if value is None:
        return "–"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}f}"


def render_sweep_html(result: SweepResult) -> str:
    """``sweep.html`` as one string (inline CSS and SVG, no external reference)."""
    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True), undefined=jinja2.StrictUndefined)
    env.filters["num"] = _num
    template = env.from_string(_template_text("sweep.html.j2"))
    charts = {k: Markup(v) for k, v in sweep_charts(result).items()}
    return template.render(
        result=result,
        drawing_name=Path(result.drawing).name,
        labels=dict(result.method_labels),
        summary=summarise(result),
        rows=result.rows,
        charts=charts,
        no_path=[r for r in result.rows if r.status != STATUS_OK],
    ) + "\n"


def render_sweep(result: SweepResult, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``out_dir/sweep.csv`` and ``out_dir/sweep.html`` (each atomically; the HTML last) and return the HTML path.

    Both texts are rendered in memory first, so a failure leaves neither file half-written.
    """
    out = Path(out_dir)
    html_text = render_sweep_html(result)
    csv_body = csv_text(result)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.html").unlink(missing_ok=True)
    write_atomic(out / "sweep.csv", csv_body)
    return write_atomic(out / "sweep.html", html_text)
