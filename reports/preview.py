"""The drawing preview: what the importer made of a drawing, with coordinates, before any route is planned.

:func:`preview_data` turns a :class:`cad_import.Layout` into plain, frozen :class:`PreviewData` (metres), and
:func:`render_preview` writes ``preview.html`` (self-contained: inline CSS, SVG and the hover script) and
``preview.svg`` beside it, atomically. Obstacle layers are coloured by kind, unassigned layers are greyed and named
in the legend, probes carry their addresses and docks an arrow along their heading; the map has the same axes
(ticks in metres, light coordinate grid, bounds, units) as every map of the run report.

>>> import tempfile
>>> from pathlib import Path
>>> from shapely.geometry import box
>>> from cad_import import Layout
>>> layout = Layout.from_polygons({"WALLS": box(0, 0, 10, 0.2)})
>>> with tempfile.TemporaryDirectory() as out:
...     render_preview(preview_data(layout, drawing="room.dxf"), out).name
'preview.html'
"""
from __future__ import annotations

import importlib.resources
import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from html import escape
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

from basis.atomic import write_atomic
from cad_import import LayerRole, Layout, obstacle_kind
from reports.axes import MapFrame, fmt, hover_script
from reports.model import PointsM
from reports.svg import dock_marker
from reports.writer import ReportError

#: fill colour of each obstacle kind (``cad_import.ObstacleKind`` values)
KIND_COLOURS: Mapping[str, str] = {
    "wall": "#3a3a3a",
    "shelf": "#1f5fbf",
    "column": "#8c564b",
    "nogo": "#d62728",
    "other": "#6b6b6b",
    "blocked": "#ff7f0e",  # what-if blockages (cad_import.blockages)
}
#: fill colour of layers without a role (greyed)
UNASSIGNED_COLOUR = "#c9c9c9"
PROBE_COLOUR = "#ffcc00"
DOCK_COLOUR = "#17becf"

#: the files :func:`render_preview` writes
PREVIEW_FILES = ("preview.html", "preview.svg")


@dataclass(frozen=True, slots=True)
class PreviewLayer:
    """One layer of the preview.

    Attributes
    ----------
    name : str
        Layer name as drawn.
    role : str
        ``cad_import.LayerRole`` value (``"obstacle"``, ``"unassigned"``, ...).
    kind : str
        ``cad_import.ObstacleKind`` value for obstacle layers, ``""`` otherwise.
    colour : str
        Fill colour on the map and in the legend.
    polygons : tuple of polygons
        Each polygon as rings in metres (first the exterior, then holes); empty when the geometry was not imported.
    entity_count : int
        Entities on the layer in modelspace (0 when unknown).
    """

    name: str
    role: str
    kind: str
    colour: str
    polygons: tuple[tuple[PointsM, ...], ...]
    entity_count: int = 0

    @property
    def greyed(self) -> bool:
        """Whether the layer is shown greyed (it has no role: the run would not use it)."""
        return self.role == LayerRole.UNASSIGNED.value


@dataclass(frozen=True, slots=True)
class PreviewData:
    """Everything the preview shows, in metres.

    Attributes
    ----------
    drawing : str
        The drawing's path as the user gave it.
    units : str
        The drawing's length unit (``"cm"``, ``"mm"``, ``"m"``, ...).
    bounds_m : tuple[float, float, float, float]
        ``(minx, miny, maxx, maxy)`` of the obstacle geometry (m), as imported.
    frame_m : tuple[float, float, float, float]
        The bounds of the map: ``bounds_m`` grown to include probes, docks and unassigned geometry (m).
    layers : tuple[PreviewLayer, ...]
        Obstacle layers (coloured by kind) then layers without a role (greyed), each sorted by name.
    probes : tuple[tuple[str, float, float], ...]
        ``(address, x_m, y_m)``, sorted by address.
    docks : tuple[tuple[str, float, float, float], ...]
        ``(name, x_m, y_m, heading_rad)``, sorted by name.
    warnings : tuple[str, ...]
        The importer's warnings.
    """

    drawing: str
    units: str
    bounds_m: tuple[float, float, float, float]
    frame_m: tuple[float, float, float, float]
    layers: tuple[PreviewLayer, ...]
    probes: tuple[tuple[str, float, float], ...]
    docks: tuple[tuple[str, float, float, float], ...]
    warnings: tuple[str, ...] = ()

    @property
    def unassigned(self) -> tuple[str, ...]:
        """Names of the layers without a role."""
        return tuple(layer.name for layer in self.layers if layer.greyed)


def _round_ring(coords: Iterable[Any]) -> PointsM:
    return tuple((round(float(x), 4), round(float(y), 4)) for x, y, *_ in coords)


def geometry_rings(geometry: Any) -> tuple[tuple[PointsM, ...], ...]:
    """Polygons of a shapely (Multi)Polygon or GeometryCollection as rings in metres (exterior first, then holes).

    Non-areal parts (points, lines) are skipped; ``None`` and empty geometry give ``()``.
    """
    if geometry is None or getattr(geometry, "is_empty", True):
        return ()
    kind = getattr(geometry, "geom_type", "")
    if kind == "Polygon":
        rings = (_round_ring(geometry.exterior.coords), *(_round_ring(r.coords) for r in geometry.interiors))
        return (rings,)
    if kind in ("MultiPolygon", "GeometryCollection"):
        return tuple(polygon for part in geometry.geoms for polygon in geometry_rings(part))
    return ()


_DESCRIBED = re.compile(r"^'(?P<name>.+?)' \(.*\)$", re.S)


def _layer_name(text: str, known: Mapping[str, Any]) -> str:
    """A layer name from a name or from the importer's description of it (``"'REGALE' (308 INSERT)"``)."""
    if text in known:
        return text
    match = _DESCRIBED.match(text)
    return match.group("name") if match and match.group("name") in known else text


def _layer_count(layout: Layout, name: str) -> int:
    info = layout.layers.get(name)
    return int(sum(info.entity_counts.values())) if info is not None else 0


def preview_data(
    layout: Layout,
    *,
    drawing: str,
    unassigned_layers: Iterable[str] | Mapping[str, Any] = (),
) -> PreviewData:
    """The preview of an imported layout.

    Parameters
    ----------
    layout : cad_import.Layout
        The imported drawing (metres).
    drawing : str
        The drawing's path for the title.
    unassigned_layers : iterable of str, or mapping of str to shapely geometry
        Layers with geometry and no role. Names are listed (greyed) in the legend; with a mapping, the geometry
        (metres) is drawn greyed as well. The importer's descriptions (``"'REGALE' (308 INSERT)"``, as in
        ``layout.integrity.unassigned``) are accepted for names of ``layout.layers``. Layers whose role in
        ``layout.layers`` is ``unassigned`` and those of ``layout.integrity.unassigned`` (when the layout has it)
        are added.

    Returns
    -------
    PreviewData
    """
    known = layout.layers
    geometry_of: dict[str, Any] = {}
    names: list[str] = []
    if isinstance(unassigned_layers, Mapping):
        geometry_of = {_layer_name(str(name), known): geometry for name, geometry in unassigned_layers.items()}
        names.extend(geometry_of)
    else:
        names.extend(_layer_name(str(name), known) for name in unassigned_layers)
    names.extend(name for name, info in known.items() if info.role == LayerRole.UNASSIGNED)
    integrity = getattr(layout, "integrity", None)
    names.extend(_layer_name(str(text), known) for text in getattr(integrity, "unassigned", ()) or ())

    obstacle_layers = [
        PreviewLayer(
            name=name,
            role=LayerRole.OBSTACLE.value,
            kind=obstacle_kind(name).value,
            colour=KIND_COLOURS.get(obstacle_kind(name).value, KIND_COLOURS["other"]),
            polygons=geometry_rings(geometry),
            entity_count=_layer_count(layout, name),
        )
        for name, geometry in sorted(layout.obstacles_by_layer.items())
    ]
    if not obstacle_layers and not layout.obstacles.is_empty:  # a layout built without per-layer geometry
        obstacle_layers.append(
            PreviewLayer("obstacles", LayerRole.OBSTACLE.value, "other", KIND_COLOURS["other"],
                         geometry_rings(layout.obstacles))
        )
    drawn = {layer.name for layer in obstacle_layers}
    greyed = [
        PreviewLayer(name, LayerRole.UNASSIGNED.value, "", UNASSIGNED_COLOUR, geometry_rings(geometry_of.get(name)),
                     _layer_count(layout, name))
        for name in sorted(set(names) - drawn)
    ]
    probes = tuple((str(a), float(x), float(y)) for a, (x, y) in sorted(layout.probes.items()))
    docks = tuple((str(n), float(x), float(y), float(h)) for n, (x, y, h) in sorted(layout.docks.items()))

    xs = [layout.bounds[0], layout.bounds[2]] + [p[1] for p in probes] + [d[1] for d in docks]
    ys = [layout.bounds[1], layout.bounds[3]] + [p[2] for p in probes] + [d[2] for d in docks]
    for layer in greyed:
        for polygon in layer.polygons:
            xs.extend(x for x, _ in polygon[0])
            ys.extend(y for _, y in polygon[0])
    finite_x = [v for v in xs if math.isfinite(v)] or [0.0, 1.0]
    finite_y = [v for v in ys if math.isfinite(v)] or [0.0, 1.0]
    return PreviewData(
        drawing=str(drawing),
        units=str(layout.units),
        bounds_m=(float(layout.bounds[0]), float(layout.bounds[1]), float(layout.bounds[2]), float(layout.bounds[3])),
        frame_m=(min(finite_x), min(finite_y), max(finite_x), max(finite_y)),
        layers=(*obstacle_layers, *greyed),
        probes=probes,
        docks=docks,
        warnings=tuple(layout.warnings),
    )


def _ring_path(frame: MapFrame, ring: PointsM) -> str:
    return "M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z"


def preview_svg(data: PreviewData) -> str:
    """The preview map as one standalone SVG (1 SVG unit = 1 m, y up), with axes, grid, bounds and a legend title."""
    frame = MapFrame(data.frame_m)
    font, stroke = frame.font, frame.stroke
    out = [frame.svg_open(svg_id="preview-map", label=f"Drawing preview of {escape(Path(data.drawing).name)}")]
    out.append(f"<title>{escape(Path(data.drawing).name)}: imported layout, units {escape(data.units)}</title>")
    out.append(frame.grid())
    for layer in sorted(data.layers, key=lambda item: not item.greyed):  # greyed layers underneath
        if not layer.polygons:
            continue
        d = "".join(_ring_path(frame, ring) for polygon in layer.polygons for ring in polygon)
        extra = (
            f' fill-opacity="0.7" stroke="#8a8a8a" stroke-width="{fmt(stroke)}" stroke-dasharray="{fmt(stroke * 4)}"'
            if layer.greyed
            else ""
        )
        out.append(
            f'<path class="layer{" unassigned" if layer.greyed else ""}" data-layer="{escape(layer.name)}" d="{d}" '
            f'fill="{layer.colour}" fill-rule="evenodd"{extra}><title>layer {escape(layer.name)} '
            f'({escape(layer.kind or layer.role)})</title></path>'
        )
    for address, x, y in data.probes:
        cx, cy = frame.xy(x, y)
        out.append(
            f'<g class="probe"><circle cx="{cx}" cy="{cy}" r="{fmt(font * 0.35)}" fill="{PROBE_COLOUR}" '
            f'stroke="#7a5c00" stroke-width="{fmt(stroke)}"/><text x="{fmt(float(cx) + font * 0.5)}" '
            f'y="{fmt(float(cy) - font * 0.3)}" font-size="{fmt(font)}" fill="#5a4300">{escape(address)}</text>'
            f"<title>probe {escape(address)} ({x:.2f}, {y:.2f}) m</title></g>"
        )
    for name, x, y, heading in data.docks:
        out.append(dock_marker(frame, name, x, y, heading))
    out.append(frame.axes(units=data.units))
    out.append("</svg>")
    return "".join(out)


def _template_text(name: str) -> str:
    return importlib.resources.files("reports").joinpath("templates", name).read_text(encoding="utf-8")


def preview_html(data: PreviewData, *, svg: str | None = None) -> str:
    """The preview page as one self-contained HTML string (inline CSS, SVG and hover script)."""
    env = jinja2.Environment(autoescape=jinja2.select_autoescape(default=True), undefined=jinja2.StrictUndefined)
    template = env.from_string(_template_text("preview.html.j2"))
    return template.render(
        css=Markup(_template_text("report.css")),
        hover_script=Markup(hover_script()),
        data=data,
        drawing_name=Path(data.drawing).name,
        svg=Markup(svg if svg is not None else preview_svg(data)),
        obstacle_layers=[layer for layer in data.layers if not layer.greyed],
        unassigned_layers=[layer for layer in data.layers if layer.greyed],
        probe_colour=PROBE_COLOUR,
        dock_colour=DOCK_COLOUR,
        degrees=math.degrees,
    ) + "\n"


def render_preview(data: PreviewData, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``out_dir/preview.html`` and ``out_dir/preview.svg`` atomically; return the HTML file's path.

    Raises
    ------
    ReportError
        If the folder cannot be created or written (names the folder).
    """
    out = Path(out_dir)
    svg = preview_svg(data)
    html_text = preview_html(data, svg=svg)
    svg_text = '<?xml version="1.0" encoding="UTF-8"?>\n' + svg + "\n"
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / "preview.svg", svg_text)
        write_atomic(out / "preview.html", html_text)
    except OSError as exc:
        raise ReportError(f"{out}: cannot write the preview: {exc.strerror or exc}") from exc
    return out / "preview.html"
