"""The drawing preview: what the importer made of a drawing, with coordinates, before any route is planned.

:func:`preview_data` turns a :class:`cad_import.Layout` into plain, frozen :class:`PreviewData` (metres), and
:func:`render_preview` writes ``preview.html`` (self-contained: inline CSS, SVG and the hover script) and
``preview.svg`` beside it, atomically. Given ``layer_notes`` (what ``firetwin preview`` passes: every layer of the
drawing with the role a run would give it, its entity counts and closed/open shapes), every layer is drawn in its
own colour and listed with its role; without them obstacle layers are coloured by kind and unassigned layers
greyed. Outlines are drawn with non-scaling strokes, so thin lines stay visible at any zoom. Probes carry their
addresses and docks an arrow along their heading; the map has the same axes (ticks in metres, light coordinate
grid, bounds, units) as every map of the run report.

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
from cad_import import LayerRole, Layout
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
#: one colour per layer, in layer order (then repeated), when every layer is drawn in its own colour
LAYER_PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
                 "#ff7f0e", "#393b79", "#637939", "#843c39", "#7b4173", "#3182bd", "#31a354", "#756bb1")
#: outline width in screen pixels (non-scaling: thin lines stay visible at any zoom)
OUTLINE_PX = 1.2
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
    reason: str = ""
    counts: str = ""
    closed: int = 0
    open: int = 0

    @property
    def greyed(self) -> bool:
        """Whether the layer has no role (a run stops until the user decides; drawn dashed, or greyed)."""
        return self.role == LayerRole.UNASSIGNED.value

    @property
    def role_text(self) -> str:
        """``"obstacle (shelf)"``, ``"no role"``, ``"ignored"``..."""
        if self.greyed:
            return "no role"
        return f"{self.role} ({self.kind})" if self.kind else self.role


@dataclass(frozen=True, slots=True)
class LayerNote:
    """What ``firetwin preview`` knows of a layer besides its geometry: the role a run would give it and why, its
    entity counts and its closed and open shapes."""

    role: str
    kind: str = ""
    reason: str = ""
    counts: str = ""
    closed: int = 0
    open: int = 0
    entity_count: int = 0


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
    notes : tuple[str, ...]
        What the preview decided (units guessed, the layer map used), shown above the map.
    damage, repairs : tuple[str, ...]
        What the import lost, and what a run on this input would report as repaired.
    extent_units : str
        The extent in drawing units (``"1100 x 777 cm"``), "" when not known.
    """

    drawing: str
    units: str
    bounds_m: tuple[float, float, float, float]
    frame_m: tuple[float, float, float, float]
    layers: tuple[PreviewLayer, ...]
    probes: tuple[tuple[str, float, float], ...]
    docks: tuple[tuple[str, float, float, float], ...]
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    damage: tuple[str, ...] = ()
    repairs: tuple[str, ...] = ()
    extent_units: str = ""

    @property
    def coloured(self) -> bool:
        """Whether every layer has its own colour (the layers were described by ``layer_notes``)."""
        return any(layer.counts for layer in self.layers)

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
    layer_notes: Mapping[str, LayerNote] | None = None,
    notes: Iterable[str] = (),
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
    layers = (_noted_layers(layout, layer_notes) if layer_notes is not None
              else _role_layers(layout, unassigned_layers))
    probes = tuple((str(a), float(x), float(y)) for a, (x, y) in sorted(layout.probes.items()))
    docks = tuple((str(n), float(x), float(y), float(h)) for n, (x, y, h) in sorted(layout.docks.items()))
    drawn = bool(layout.obstacles_by_layer) or not layout.obstacles.is_empty
    xs = ([layout.bounds[0], layout.bounds[2]] if drawn else []) + [p[1] for p in probes] + [d[1] for d in docks]
    ys = ([layout.bounds[1], layout.bounds[3]] if drawn else []) + [p[2] for p in probes] + [d[2] for d in docks]
    for layer in layers:
        for polygon in layer.polygons:
            xs.extend(x for x, _ in polygon[0])
            ys.extend(y for _, y in polygon[0])
    finite_x = [v for v in xs if math.isfinite(v)] or [0.0, 1.0]
    finite_y = [v for v in ys if math.isfinite(v)] or [0.0, 1.0]
    integrity = getattr(layout, "integrity", None)
    return PreviewData(
        drawing=str(drawing),
        units=str(layout.units),
        bounds_m=(float(layout.bounds[0]), float(layout.bounds[1]), float(layout.bounds[2]), float(layout.bounds[3])),
        frame_m=(min(finite_x), min(finite_y), max(finite_x), max(finite_y)),
        layers=layers,
        probes=probes,
        docks=docks,
        warnings=tuple(layout.warnings),
        notes=tuple(notes),
        damage=tuple(getattr(integrity, "damage", ()) or ()),
        repairs=tuple(getattr(integrity, "repairs", ()) or ()),
        extent_units=_extent_units(layout) if drawn else "",
    )


def _extent_units(layout: Layout) -> str:
    from basis.errors import ConfigError
    from basis.units import unit_metres

    try:
        factor = unit_metres(layout.units)[1]
    except ConfigError:
        return ""
    minx, miny, maxx, maxy = layout.bounds
    return f"{(maxx - minx) / factor:.4g} x {(maxy - miny) / factor:.4g} {layout.units}"


def _noted_layers(layout: Layout, layer_notes: Mapping[str, LayerNote]) -> tuple[PreviewLayer, ...]:
    """Every layer in its own colour, in the notes' order (then layers only the import found, by name)."""
    names = list(layer_notes) + sorted(set(layout.obstacles_by_layer) - set(layer_notes))
    out = []
    for index, name in enumerate(names):
        note = layer_notes.get(name) or LayerNote(LayerRole.OBSTACLE.value, layout.kind_of(name).value,
                                                  "found inside block definitions")
        out.append(PreviewLayer(
            name=name, role=note.role, kind=note.kind, colour=LAYER_PALETTE[index % len(LAYER_PALETTE)],
            polygons=geometry_rings(layout.obstacles_by_layer.get(name)),
            entity_count=note.entity_count or _layer_count(layout, name), reason=note.reason,
            counts=note.counts or "entities inside blocks", closed=note.closed, open=note.open,
        ))
    return tuple(out)


def _role_layers(layout: Layout, unassigned_layers: Iterable[str] | Mapping[str, Any]) -> tuple[PreviewLayer, ...]:
    """Obstacle layers coloured by kind, then the layers without a role, greyed."""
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
            kind=layout.kind_of(name).value,
            colour=KIND_COLOURS.get(layout.kind_of(name).value, KIND_COLOURS["other"]),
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
    return (*obstacle_layers, *greyed)


def _ring_path(frame: MapFrame, ring: PointsM) -> str:
    return "M" + " L".join(frame.pt(x, y) for x, y in ring) + "Z"


def _draw_order(data: PreviewData) -> list[PreviewLayer]:
    """Layers without a role and ignored ones underneath, then the obstacle layers (larger first)."""
    def key(layer: PreviewLayer) -> tuple[int, float]:
        rank = 0 if layer.greyed else (1 if layer.role == LayerRole.IGNORED.value else 2)
        area = sum(_ring_area(polygon[0]) for polygon in layer.polygons)
        return rank, -area

    return sorted(data.layers, key=key)


def _ring_area(ring: PointsM) -> float:
    return abs(sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(ring, ring[1:]))) / 2.0


def _layer_style(layer: PreviewLayer, coloured: bool, stroke: float) -> str:
    """Fill opacity and a non-scaling outline (screen pixels), dashed for a layer without a role."""
    if not coloured:  # by kind: unassigned greyed and dashed, obstacles solid
        if layer.greyed:
            return (f' fill-opacity="0.7" stroke="#8a8a8a" stroke-width="{fmt(stroke)}" '
                    f'stroke-dasharray="{fmt(stroke * 4)}"')
        return f' stroke="{layer.colour}" stroke-width="{OUTLINE_PX}" vector-effect="non-scaling-stroke"'
    opacity = "0.25" if layer.role == LayerRole.IGNORED.value else ("0.45" if layer.greyed else "0.75")
    dash = ' stroke-dasharray="4 3"' if layer.greyed or layer.role == LayerRole.IGNORED.value else ""
    return (f' fill-opacity="{opacity}" stroke="{layer.colour}" stroke-width="{OUTLINE_PX}" '
            f'vector-effect="non-scaling-stroke"{dash}')


def preview_svg(data: PreviewData) -> str:
    """The preview map as one standalone SVG (1 SVG unit = 1 m, y up), with axes, grid, bounds and a legend title."""
    frame = MapFrame(data.frame_m)
    font, stroke = frame.font, frame.stroke
    out = [frame.svg_open(svg_id="preview-map", label=f"Drawing preview of {escape(Path(data.drawing).name)}")]
    out.append(f"<title>{escape(Path(data.drawing).name)}: imported layout, units {escape(data.units)}</title>")
    out.append(frame.grid())
    for layer in _draw_order(data):
        if not layer.polygons:
            continue
        d = "".join(_ring_path(frame, ring) for polygon in layer.polygons for ring in polygon)
        out.append(
            f'<path class="layer{" unassigned" if layer.greyed else ""}" data-layer="{escape(layer.name)}" d="{d}" '
            f'fill="{layer.colour}" fill-rule="evenodd"{_layer_style(layer, data.coloured, stroke)}><title>layer '
            f'{escape(layer.name)}: {escape(layer.role_text)}</title></path>'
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
        obstacle_layers=[layer for layer in data.layers if not layer.greyed and layer.role != "ignored"],
        ignored_layers=[layer for layer in data.layers if layer.role == "ignored"],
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
