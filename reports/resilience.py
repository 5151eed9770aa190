"""``resilience.html``, ``resilience.json`` and ``resilience.csv`` from a :class:`firetwin.resilience.ResilienceResult`.

The map colours each passage by how many probes its blockage cuts off or pushes over the limit; hovering or clicking
a passage lists them. Computes nothing: every number comes from the result.
"""
from __future__ import annotations

import csv
import importlib.resources
import io
import json
import math
import os
from html import escape
from pathlib import Path
from typing import Any

from reports.axes import MapFrame, hover_script
from reports.writer import write_set

__all__ = ["RESILIENCE_FILES", "RESILIENCE_SCHEMA_VERSION", "render_resilience", "resilience_csv_text",
           "resilience_dict", "resilience_json_text"]

#: the files ``firetwin resilience`` writes (the JSON last: its presence means the others are complete)
RESILIENCE_FILES = ("resilience.html", "resilience.json", "resilience.csv")
RESILIENCE_SCHEMA_VERSION = 1
#: passage colours by how many probes its blockage affects: 0, 1, 2-4, 5 or more
_COLOURS = ((0, "#9ecae1"), (1, "#fdae61"), (2, "#f46d43"), (5, "#a50026"))


def _num(value: float | None, digits: int = 3) -> float | None:
    return None if value is None or not math.isfinite(value) else round(float(value), digits)


def _rings(polygon: Any) -> list[list[list[list[float]]]]:
    out = []
    for poly in getattr(polygon, "geoms", [polygon]):
        if poly.is_empty:
            continue
        rings = [poly.exterior, *poly.interiors]
        out.append([[[round(x, 4), round(y, 4)] for x, y in ring.coords] for ring in rings])
    return out


def passage_dict(item: Any) -> dict[str, Any]:
    """One passage as ``resilience.json`` writes it."""
    p = item.passage
    return {
        "id": p.id,
        "name": p.name,
        "kind": p.kind,
        "width_m": _num(p.width_m),
        "length_m": _num(p.length_m),
        "dead_end": p.dead_end,
        "polygon": {"type": "MultiPolygon", "coordinates": _rings(p.polygon)},
        "probes_lost": list(item.lost),
        "probes_over_limit": list(item.over_limit),
        "worst_added_s": _num(item.worst_added_s),
        "impacts": [{"address": i.address, "baseline_s": _num(i.baseline_s), "blocked_s": _num(i.blocked_s),
                     "added_s": _num(i.added_s), "reason": i.reason} for i in item.impacts],
        "rerouted": item.rerouted,
    }


def resilience_dict(result: Any) -> dict[str, Any]:
    """``resilience.json`` as a dict: ``schema``, ``verdict``, ``params``, ``passages``, ``single_points``."""
    return {
        "schema": RESILIENCE_SCHEMA_VERSION,
        "verdict": {"passed": result.verdict.passed, "failures": list(result.verdict.failures)},
        "params": {k: (v if isinstance(v, (int, float, str, bool)) or v is None else str(v))
                   for k, v in result.params.items()},
        "input": {"file": result.drawing},
        "passages": [passage_dict(item) for item in result.passages],
        "single_points": {a: list(ids) for a, ids in result.single_points.items()},
        "baseline": [{"address": r.address, "reachable": r.reachable, "estimated_response_s":
                      _num(r.estimated_response_s), "reason": r.reason} for r in result.baseline],
        "timings_s": {k: _num(v, 4) for k, v in result.timings_s.items()},
    }


def resilience_json_text(result: Any) -> str:
    """``resilience.json`` as text."""
    return json.dumps(resilience_dict(result), indent=2, allow_nan=False) + "\n"


CSV_COLUMNS = ("id", "name", "kind", "width_m", "length_m", "dead_end", "probes_lost", "probes_over_limit",
               "worst_added_s", "lost", "over_limit")


def resilience_csv_text(result: Any) -> str:
    """``resilience.csv``: one row per passage (the probe lists space-separated)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for item in result.passages:
        p = item.passage
        added = _num(item.worst_added_s)
        writer.writerow([p.id, p.name, p.kind, f"{p.width_m:.3f}", f"{p.length_m:.3f}", str(p.dead_end).lower(),
                         len(item.lost), len(item.over_limit), "" if added is None else f"{added:.3f}",
                         " ".join(item.lost), " ".join(item.over_limit)])
    return buffer.getvalue()


# ----------------------------------------------------------------------------------------------- HTML
def _colour(count: int) -> str:
    colour = _COLOURS[0][1]
    for low, value in _COLOURS:
        if count >= low:
            colour = value
    return colour


def _passage_svg(frame: MapFrame, item: Any) -> str:
    p = item.passage
    d = "".join("M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z"
                for poly in _rings(p.polygon) for ring in poly)
    lost, over = ", ".join(item.lost) or "none", ", ".join(item.over_limit) or "none"
    added = "" if item.worst_added_s is None else f"; worst added {item.worst_added_s:.1f} s"
    title = f"{p.id} {p.name} (width {p.width_m:.2f} m): lost {lost}; over the limit {over}{added}"
    return (f'<path class="passage" id="map-{escape(p.id)}" data-id="{escape(p.id)}" data-affected="{item.affected}" '
            f'd="{d}" fill="{_colour(item.affected)}" fill-opacity="0.75" fill-rule="evenodd" stroke="#333" '
            f'stroke-width="{frame.stroke:.4f}"><title>{escape(title)}</title></path>')


def map_svg(result: Any) -> str:
    """The map: obstacles, passages coloured by the probes their blockage affects, docks and probes."""
    frame = MapFrame(result.bounds_m)
    out = [frame.svg_open(svg_id="resilience-map", label="Passages by the probes their blockage affects"),
           frame.grid()]
    if result.obstacles:
        d = "".join("M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z" for poly in result.obstacles for ring in poly)
        out.append(f'<path class="obstacles" d="{d}" fill="#3a3a3a" fill-rule="evenodd"/>')
    out.extend(_passage_svg(frame, item) for item in sorted(result.passages, key=lambda i: i.affected))
    single = result.single_points
    r = frame.span / 130
    for probe in result.baseline:
        x, y = frame.xy(*probe.probe_m)
        fill = "#000000" if not probe.reachable else ("#d73027" if probe.address in single else "#1a9850")
        note = "unreachable" if not probe.reachable else (
            f"lost when one of {', '.join(single[probe.address])} is blocked" if probe.address in single else
            "no single passage cuts it off")
        out.append(f'<circle class="probe" cx="{x}" cy="{y}" r="{r:.4f}" fill="{fill}" stroke="#fff" '
                   f'stroke-width="{frame.stroke:.4f}"><title>{escape(probe.address)}: {escape(note)}</title></circle>')
    for name, (x, y, _heading) in sorted(result.docks.items()):
        u, v = frame.xy(x - 0.4, y + 0.4)
        out.append(f'<rect class="dock" x="{u}" y="{v}" width="0.8" height="0.8" fill="#fff" stroke="#000" '
                   f'stroke-width="{frame.stroke * 2:.4f}"><title>dock {escape(name)}</title></rect>')
    out.append(frame.axes())
    out.append("</svg>")
    return "".join(out)


def _template_text(name: str) -> str:
    return importlib.resources.files("reports").joinpath("templates", name).read_text(encoding="utf-8")


def render_resilience_html(result: Any) -> str:
    """``resilience.html`` as one string (self-contained)."""
    import jinja2
    from markupsafe import Markup

    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True), undefined=jinja2.StrictUndefined)
    template = env.from_string(_template_text("resilience.html.j2"))
    return template.render(
        css=Markup(_template_text("coverage.css")),
        result=result,
        file_name=Path(result.drawing).name,
        single=result.single_points,
        colours=_COLOURS,
        map_svg=Markup(map_svg(result) + hover_script()),
        fmt=lambda v, d=1: "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{d}f}",
    ) + "\n"


def render_resilience(result: Any, out_dir: str | os.PathLike[str]) -> Path:
    """Write the three files into ``out_dir`` (atomically, the JSON last); return the HTML's path.

    Raises
    ------
    ReportError
        If the folder cannot be written.
    """
    return write_set(out_dir, [("resilience.html", render_resilience_html(result)), ("resilience.csv", resilience_csv_text(result)),
                               ("resilience.json", resilience_json_text(result))], "the resilience report")
