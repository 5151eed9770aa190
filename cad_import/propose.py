"""Proposals for a drawing that was not made for Firetwin: units, layer roles, a start and probes.

:func:`survey_drawing` reads a drawing once with ezdxf and describes every modelspace layer (entity counts, closed
and open shapes, text, block references and their attributes) plus ``$INSUNITS`` and the extent in drawing units.
:func:`guess_units` picks the unit from ``$INSUNITS`` or, when there is none or it makes the drawing implausible for
a building, from the extent (a warehouse is 10 to 500 m across). :func:`role_from_name` knows layer names in
English, German, French, Spanish, Italian, Dutch and Chinese (pinyin and characters); :func:`propose_roles` adds
what the geometry says (repeated closed blocks are shelves, the outermost closed outline is the building's walls
with the inside as floor, text/attributes in blocks are probe addresses, a block with a heading is a dock, open
lines are walls). :func:`propose_markers` lays a start and a probe grid over the free floor of an imported layout.

Every guess carries its reason (a sentence for the user); nothing is dropped silently: layers a proposal leaves
without a role are listed as such.

>>> role_from_name("Regale EG")[0:2]
(<LayerRole.OBSTACLE: 'obstacle'>, <ObstacleKind.SHELF: 'shelf'>)
>>> role_from_name("墙体")[1].value
'wall'
>>> role_from_name("Bemaßung")[0].value
'ignored'
"""
from __future__ import annotations

import math
import os
import re
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from basis.text import one_line
from cad_import.unit_guess import UnitGuess, guess_units
from cad_import.errors import CadImportError
from cad_import.layout import LayerRole, Layout, ObstacleKind
from cad_import.records import ANNOTATION

if TYPE_CHECKING:
    from ezdxf.document import Drawing

    from cad_import.layer_map import LayerMap

__all__ = [
    "LayerSurvey",
    "LayerProposal",
    "Proposal",
    "Survey",
    "UnitGuess",
    "guess_units",
    "propose",
    "propose_markers",
    "propose_roles",
    "role_from_name",
    "survey_drawing",
]

#: $INSUNITS code -> unit name for the codes Firetwin reads (as cad_import.document)
_INSUNITS = {1: "in", 2: "ft", 4: "mm", 5: "cm", 6: "m", 14: "dm"}
#: a block placed this many times is "repeated"
REPEATED = 3
#: most probes a proposal lays out (the spacing grows to stay below)
MAX_PROBES = 400

# ---- layer names ----------------------------------------------------------------------------------------------------
# (role, kind, words): a word of 3 letters or fewer matches a whole token of the name, a longer one the start of a
# token, one of 5 letters or more anywhere in a token (German compounds: LAGERREGAL, RAUCHMELDER); CJK characters
# anywhere in the name. Tried in this order: annotation first (a "WALL-DIM" layer holds dimensions of walls).
_NAME_WORDS: tuple[tuple[LayerRole, ObstacleKind | None, str, tuple[str, ...]], ...] = (
    (LayerRole.IGNORED, None, "dimensions",
     ("DIM", "DIMS", "BEMASS", "BEMAß", "BEMASSUNG", "MASSE", "COTE", "COTES", "COTATION", "COTA", "COTAS",
      "ACOTACION", "ACOTACIÓN", "QUOTA", "QUOTE", "QUOTATURA", "MAAT", "MATEN", "MAATVOERING", "CHICUN", "BIAOZHU",
      "尺寸", "标注", "標註")),
    (LayerRole.IGNORED, None, "text",
     ("TEXT", "TEXTE", "TXT", "BESCHRIFTUNG", "TEXTO", "TESTO", "TESTI", "TEKST", "ANNO", "NOTE", "NOTES", "LABEL",
      "WENZI", "ZHUSHI", "文字", "注释", "註釋")),
    (LayerRole.IGNORED, None, "doors",
     ("DOOR", "DOORS", "TUER", "TÜR", "TÜREN", "TUEREN", "TOR", "TORE", "PORTE", "PORTES", "PUERTA", "PUERTAS",
      "PORTA", "PORTE", "DEUR", "DEUREN", "MEN", "门", "門")),
    (LayerRole.IGNORED, None, "construction axes",
     ("DEFPOINTS", "AXIS", "AXES", "ACHSE", "ACHSEN", "GRID")),
    (LayerRole.PROBE, None, "probes",
     ("PROBE", "DETECT", "SENSOR", "MELDER", "DETECTEUR", "DÉTECTEUR", "DETECTOR", "DETECTORES", "RIVELATORE",
      "RILEVATORE", "SENSORE", "TANCEQI", "CHUANGANQI", "探测", "探測", "传感", "傳感")),
    (LayerRole.DOCK, None, "docks",
     ("DOCK", "CHARG", "LADESTATION", "LADEPLATZ", "RECHARGE", "CARGADOR", "RICARICA", "LAADSTATION", "START",
      "CHONGDIAN", "充电", "充電")),
    (LayerRole.OBSTACLE, ObstacleKind.NOGO, "no-go zones",
     ("NOGO", "NO-GO", "KEEPOUT", "SPERRZONE", "SPERRFLÄCHE", "SPERRFLAECHE", "INTERDIT", "PROHIBIDO", "VIETATO",
      "VERBODEN", "JINQU", "禁区", "禁區")),
    (LayerRole.OBSTACLE, ObstacleKind.COLUMN, "columns",
     ("COLUMN", "COLUMNS", "PILLAR", "STUETZE", "STÜTZE", "STÜTZEN", "STUETZEN", "SAEULE", "SÄULE", "PFEILER",
      "COLONNE", "POTEAU", "POTEAUX", "PILIER", "COLUMNA", "COLUMNAS", "PILAR", "PILARES", "COLONNA", "PILASTRO",
      "KOLOM", "KOLOMMEN", "PILAAR", "ZHUZI", "柱")),
    (LayerRole.OBSTACLE, ObstacleKind.SHELF, "shelves",
     ("SHELF", "SHELV", "RACK", "RACKS", "REGAL", "REGALE", "ETAGERE", "ÉTAGÈRE", "RAYONNAGE", "RAYON", "ESTANTE",
      "ESTANTERIA", "ESTANTERÍA", "ANAQUEL", "SCAFFAL", "STELLING", "STELLINGEN",
      "SCHAP", "SCHAPPEN", "REK", "REKKEN", "HUOJIA", "货架", "貨架")),
    (LayerRole.OBSTACLE, ObstacleKind.WALL, "walls",
     ("WALL", "WALLS", "WAND", "WÄNDE", "WAENDE", "MAUER", "MAUERN", "MUR", "MURS", "MURO", "MUROS", "PARED",
      "PAREDES", "PARETE", "PARETI", "MUUR", "MUREN", "QIANG", "墙", "牆")),
    (LayerRole.OBSTACLE, ObstacleKind.OTHER, "obstacles",
     ("OBST", "OBSTACLE", "HINDERNIS", "OBSTACULO", "OSTACOLO", "OBSTAKEL", "ZHANGAI", "障碍", "障礙")),
)
_CJK = re.compile(r"[\u3400-\u9fff]")
_TOKEN_SPLIT = re.compile(r"[^0-9A-Za-zÀ-ÖØ-öø-ÿß\-]+|(?<=[a-zà-ÿ])(?=[A-ZÀ-Ý])|(?<=[A-Za-z])(?=\d)|(?<=\d)(?=[A-Za-z])")


def _tokens(name: str) -> list[str]:
    return [token.upper() for token in _TOKEN_SPLIT.split(name) if token]


def _word_matches(word: str, tokens: list[str], name: str) -> bool:
    if _CJK.search(word):
        return word in name
    for token in tokens:
        parts = [token, *token.split("-")] if "-" in token and "-" not in word else [token]
        for part in parts:
            if part == word or (len(word) >= 4 and part.startswith(word)) or (len(word) >= 5 and word in part):
                return True
    return False


def role_from_name(name: str) -> tuple[LayerRole, ObstacleKind | None, str] | None:
    """The role (and obstacle kind) a layer name implies, with the reason; None when no word matches.

    Examples
    --------
    >>> role_from_name("A-WALL-EXT")[1].value, role_from_name("Stützen")[1].value
    ('wall', 'column')
    >>> role_from_name("Pocket") is None, role_from_name("MENU") is None
    (True, True)
    """
    tokens = _tokens(name)
    for role, kind, what, words in _NAME_WORDS:
        for word in words:
            if _word_matches(word, tokens, name):
                said = "" if word.lower() in what else f" ({word.lower()})"
                return role, kind, f"the name says {what}{said}"
    return None


# ---- the survey ------------------------------------------------------------------------------------------------------
@dataclass(slots=True)
class LayerSurvey:
    """One modelspace layer as drawn (drawing units).

    Attributes
    ----------
    name : str
    counts : Counter
        Entities per DXF type (top level).
    closed, open : int
        Closed shapes (closed polylines, circles, hatches, solids, closed splines/ellipses) and open curves (lines,
        arcs, open polylines), top level and inside the blocks it places.
    texts : int
        TEXT/MTEXT entities.
    inserts : Counter
        Block references per block name.
    attributed : int
        Block references carrying non-empty attribute text (or text inside their block).
    heading_blocks : int
        Block references whose block or attributes name a dock/start or carry a heading.
    frozen, off : bool
        The layer's state in the drawing's layer table.
    """

    name: str
    counts: Counter[str] = field(default_factory=Counter)
    closed: int = 0
    open: int = 0
    texts: int = 0
    inserts: Counter[str] = field(default_factory=Counter)
    attributed: int = 0
    heading_blocks: int = 0
    frozen: bool = False
    off: bool = False
    closed_sizes: Counter[tuple[float, float]] = field(default_factory=Counter)

    @property
    def frozen_or_off(self) -> bool:
        """Whether the layer is frozen or off (CAD programs hide it; Firetwin ignores it)."""
        return self.frozen or self.off

    @property
    def geometry(self) -> int:
        """Entities that can hold geometry (not annotation)."""
        return sum(n for kind, n in self.counts.items() if kind not in ANNOTATION)

    def counts_text(self) -> str:
        """``"12 LWPOLYLINE, 1 MTEXT (12 closed, 0 open)"``."""
        counts = ", ".join(f"{n} {kind}" for kind, n in sorted(self.counts.items())) or "no entities"
        return f"{counts} ({self.closed} closed, {self.open} open)"


@dataclass(frozen=True, slots=True)
class Survey:
    """What :func:`survey_drawing` found: layers, ``$INSUNITS`` and warnings."""

    source: str
    layers: Mapping[str, LayerSurvey]
    insunits: int
    header_units: str | None
    warnings: tuple[str, ...] = ()
    damage: tuple[str, ...] = ()


_CLOSED_TYPES = frozenset({"CIRCLE", "HATCH", "MPOLYGON", "SOLID", "TRACE", "3DFACE"})
_OPEN_TYPES = frozenset({"LINE", "ARC", "POINT"})
_HEADING_TAGS = frozenset({"HEADING", "DIRECTION", "RICHTUNG", "ORIENTATION", "ANGLE", "WINKEL"})


def _closed(entity: Any) -> bool | None:
    """True closed, False open, None not a shape."""
    kind = entity.dxftype()
    if kind in _CLOSED_TYPES:
        return True
    if kind in _OPEN_TYPES:
        return False
    if kind in ("LWPOLYLINE", "POLYLINE"):
        return bool(entity.closed)
    if kind == "SPLINE":
        return bool(entity.closed)
    if kind == "ELLIPSE":
        return abs(abs(float(entity.dxf.end_param) - float(entity.dxf.start_param)) - math.tau) < 1e-6
    return None


def _lwpolyline_size(entity: Any) -> tuple[float, float] | None:
    try:
        points = [(float(x), float(y)) for x, y in entity.get_points("xy")]
    except Exception:
        return None
    if len(points) < 3:
        return None
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return (round(max(xs) - min(xs), 3), round(max(ys) - min(ys), 3))


def _block_shapes(doc: "Drawing", name: str, depth: int = 0) -> tuple[int, int, bool]:
    """Closed and open shapes inside a block (nested blocks counted) and whether it holds text/attribute definitions."""
    block = doc.blocks.get(name)
    if block is None or depth > 4:
        return 0, 0, False
    closed = opened = 0
    text = False
    for entity in block:  # a nested INSERT's text is a label of its geometry, not an address of this block
        if entity.dxftype() in ("TEXT", "MTEXT", "ATTDEF") and depth > 0:
            continue
        kind = entity.dxftype()
        if kind in ("TEXT", "MTEXT", "ATTDEF"):
            text = True
        elif kind == "INSERT":
            c, o, t = _block_shapes(doc, entity.dxf.name, depth + 1)
            closed, opened, text = closed + c, opened + o, text or t
        else:
            state = _closed(entity)
            if state is True:
                closed += 1
            elif state is False:
                opened += 1
    return closed, opened, text


def _add_insert(doc: "Drawing", entity: Any, info: LayerSurvey, blocks: dict[str, tuple[int, int, bool]]) -> None:
    name = str(entity.dxf.name)
    info.inserts[name] += 1
    if name not in blocks:
        blocks[name] = _block_shapes(doc, name)
    closed, opened, text = blocks[name]
    info.closed += closed
    info.open += opened
    attribs = [(str(a.dxf.tag).upper(), str(a.dxf.text)) for a in getattr(entity, "attribs", [])]
    if any(text.strip() for _, text in attribs) or (text and not attribs and closed + opened <= 2):
        info.attributed += 1  # attribute text, or a text beside a small symbol: an address
    named = role_from_name(name)
    if (named is not None and named[0] is LayerRole.DOCK) or any(tag in _HEADING_TAGS for tag, _ in attribs):
        info.heading_blocks += 1


def _survey_entity(doc: "Drawing", entity: Any, layers: dict[str, LayerSurvey],
                   blocks: dict[str, tuple[int, int, bool]]) -> None:
    layer = str(entity.dxf.get("layer", "0") or "0")
    kind = entity.dxftype()
    info = layers.get(layer)
    if info is None:
        info = layers[layer] = LayerSurvey(layer)
    info.counts[kind] += 1
    if kind in ("TEXT", "MTEXT"):
        info.texts += 1
    elif kind == "INSERT":
        _add_insert(doc, entity, info, blocks)
    else:
        state = _closed(entity)
        if state is True:
            info.closed += 1
            size = _lwpolyline_size(entity) if kind == "LWPOLYLINE" else None
            if size is not None:
                info.closed_sizes[size] += 1
        elif state is False:
            info.open += 1


def survey_drawing(path: str | os.PathLike[str]) -> Survey:
    """Describe every modelspace layer of a DXF drawing (one read, damaged files through ``ezdxf.recover``).

    Raises
    ------
    CadImportError
        For a missing, unreadable or non-DXF file (the message starts with the file path).
    """
    from cad_import.document import captured_ezdxf_log, check_path, log_damage, read_document

    file_path = check_path(path)
    source = one_line(file_path, limit=300)
    warnings: list[str] = []
    with captured_ezdxf_log(warnings) as log:
        read = read_document(file_path)
        read_log = log.drain()
        doc = read.doc
        layers: dict[str, LayerSurvey] = {}
        blocks: dict[str, tuple[int, int, bool]] = {}
        for entity in doc.modelspace():
            try:
                _survey_entity(doc, entity, layers, blocks)
            except Exception:  # a damaged entity: the importer names it; the survey only counts
                continue
        for name, info in layers.items():
            try:
                entry = doc.layers.get(name)
                if entry is not None:
                    info.frozen, info.off = bool(entry.is_frozen()), bool(entry.is_off())
            except Exception:
                pass
        try:
            code = int(doc.header.get("$INSUNITS", 0) or 0)
        except (TypeError, ValueError):
            code = 0
    damage = tuple(read.damage) + tuple(log_damage(read_log))
    return Survey(source=source, layers=dict(sorted(layers.items(), key=lambda item: item[0].upper())),
                  insunits=code, header_units=_INSUNITS.get(code), warnings=tuple(read_log + read.warnings),
                  damage=damage)


# ---- roles -----------------------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class LayerProposal:
    """The proposed role of one layer and why.

    ``closed_outline``: closed shapes on this layer are the building's walls (their outline), not solid blocks.
    """

    name: str
    role: LayerRole
    kind: ObstacleKind | None
    reason: str
    closed_outline: bool = False
    counts: str = ""


def _geometry_role(info: LayerSurvey) -> tuple[LayerRole, ObstacleKind | None, str]:
    if info.geometry == 0:
        what = "text" if info.texts else "annotation"
        return LayerRole.IGNORED, None, f"only {what} (no geometry)"
    inserts = sum(info.inserts.values())
    if inserts and inserts == info.geometry:
        if info.heading_blocks and inserts <= 4:
            return LayerRole.DOCK, None, "a block with a heading (its name or attributes say dock/start)"
        if info.attributed == inserts:
            return LayerRole.PROBE, None, "block references carrying text/attributes (probe addresses)"
        block, copies = info.inserts.most_common(1)[0]
        if copies >= REPEATED and info.closed:
            return LayerRole.OBSTACLE, ObstacleKind.SHELF, f"block '{block}' placed {copies} times with closed shapes"
    if info.closed_sizes:
        size, copies = info.closed_sizes.most_common(1)[0]
        if copies >= REPEATED and copies * 2 >= info.closed:
            return (LayerRole.OBSTACLE, ObstacleKind.SHELF,
                    f"{copies} closed shapes of the same size {size[0]:g} x {size[1]:g}")
    if info.open > info.closed:
        return LayerRole.OBSTACLE, ObstacleKind.WALL, f"mostly open lines ({info.open} open, {info.closed} closed)"
    return LayerRole.OBSTACLE, ObstacleKind.OTHER, f"closed shapes ({info.closed} closed, {info.open} open)"


def propose_roles(survey: Survey, *, outline_layer: str | None = None,
                  fixed: Mapping[str, tuple[LayerRole, ObstacleKind | None, str]] | None = None
                  ) -> dict[str, LayerProposal]:
    """A role for every layer of ``survey``: ``fixed`` first (e.g. an existing layer map), then the layer's
    name, then its geometry; ``outline_layer`` holds the building's outline (its closed shapes become walls)."""
    proposals: dict[str, LayerProposal] = {}
    for name, info in survey.layers.items():
        fixed_role = (fixed or {}).get(name)
        if fixed_role is not None:
            role, kind, reason = fixed_role
        else:  # a frozen or off layer is proposed as a visible one: hidden in the CAD view is not off the floor
            role, kind, reason = role_from_name(name) or _geometry_role(info)
            if info.frozen_or_off:
                reason = f"{reason} (the layer is frozen or off in the drawing: hidden in the view, still on the floor)"
        outline = name == outline_layer and role is LayerRole.OBSTACLE
        if outline:
            kind = ObstacleKind.WALL
            reason = f"{reason}; its closed outline encloses the drawing: the building's walls, the inside is floor"
        proposals[name] = LayerProposal(name, role, kind, reason, outline, info.counts_text())
    return proposals


def outline_layer(layout: Layout) -> str | None:
    """The layer whose closed shape encloses (almost) the whole drawing: the building's outline, or None.

    A polygon of a layer whose bounds reach within 3 % of every side of the drawing's bounds and which holds most
    of the other geometry inside it.
    """
    minx, miny, maxx, maxy = layout.bounds
    width, height = maxx - minx, maxy - miny
    if width <= 0 or height <= 0:
        return None
    for name, geometry in sorted(layout.obstacles_by_layer.items(), key=lambda item: -item[1].area):
        for polygon in getattr(geometry, "geoms", [geometry]):
            px0, py0, px1, py1 = polygon.bounds
            if (px0 - minx > 0.03 * width or maxx - px1 > 0.03 * width or py0 - miny > 0.03 * height
                    or maxy - py1 > 0.03 * height):
                continue
            if polygon.area >= 0.5 * width * height:
                return name
    return None


# ---- markers ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Markers:
    """A proposed start (dock) and probe grid, metres."""

    dock: tuple[str, float, float, float] | None
    probes: tuple[tuple[str, float, float], ...]
    spacing_m: float
    notes: tuple[str, ...] = ()


def _floor(layout: Layout, outline: str | None) -> Any:
    from shapely import Polygon, box, union_all

    if outline is not None:
        geometry = layout.obstacles_by_layer[outline]
        shells = [Polygon(p.exterior) for p in getattr(geometry, "geoms", [geometry])]
        return union_all(shells)
    return box(*layout.bounds)


def propose_markers(layout: Layout, *, clearance_m: float, spacing_m: float | None = None,
                    outline: str | None = None, want_dock: bool = True, want_probes: bool = True) -> Markers:
    """A start and a probe grid on the free floor of ``layout``.

    The floor is the inside of the ``outline`` layer's shape (else the drawing's bounds); the free floor keeps
    ``clearance_m`` from every obstacle. Probes: one per ``spacing_m`` square (default: 10 m, less on a small
    drawing so that it gets at least a 3 x 3 grid; grown when more than :data:`MAX_PROBES`), at a free point of
    the square, named ``P-001``... . The start: dock ``START`` at the free point nearest the floor's lower-left
    corner in the largest free area, heading +x.
    """
    import numpy as np
    from shapely import Point, box
    from shapely.ops import nearest_points

    floor = _floor(layout, outline)
    free = floor.difference(layout.obstacles.buffer(clearance_m, quad_segs=4))
    notes: list[str] = []
    minx, miny, maxx, maxy = floor.bounds
    if spacing_m is None:
        spacing_m = min(10.0, max(maxx - minx, maxy - miny) / 3.0)
    if free.is_empty:
        return Markers(None, (), spacing_m, (f"no free floor keeps {clearance_m:.2f} m from the obstacles: no start "
                                             f"or probes proposed",))
    while math.ceil((maxx - minx) / spacing_m) * math.ceil((maxy - miny) / spacing_m) > MAX_PROBES * 4:
        spacing_m *= 2
    probes: list[tuple[float, float]] = []
    if want_probes:
        for y in np.arange(miny, maxy, spacing_m):
            for x in np.arange(minx, maxx, spacing_m):
                patch = free.intersection(box(x, y, x + spacing_m, y + spacing_m))
                if patch.is_empty or patch.area <= 0:
                    continue
                centre = Point(x + spacing_m / 2, y + spacing_m / 2)
                point = centre if patch.contains(centre) else patch.point_on_surface()
                probes.append((round(float(point.x), 3), round(float(point.y), 3)))
        if len(probes) > MAX_PROBES:
            step = math.ceil(len(probes) / MAX_PROBES)
            notes.append(f"{len(probes)} grid squares have free floor; every {step}. kept ({MAX_PROBES} probes at "
                         f"most): pass a larger --probe-spacing")
            probes = probes[::step]
    dock = None
    if want_dock:
        largest = max(getattr(free, "geoms", [free]), key=lambda part: part.area)
        corner = nearest_points(largest, Point(minx, miny))[0]
        inside = largest.buffer(-0.05) if largest.buffer(-0.05).area > 0 else largest
        point = nearest_points(inside, corner)[0]
        dock = ("START", round(float(point.x), 3), round(float(point.y), 3), 0.0)
    width = len(str(len(probes)))
    named = tuple((f"P-{i + 1:0{max(3, width)}d}", x, y) for i, (x, y) in enumerate(probes))
    return Markers(dock, named, float(spacing_m), tuple(notes))


def escape_glob(name: str) -> str:
    """A layer name as a glob pattern that matches only itself.

    Examples
    --------
    >>> escape_glob("A[1]*")
    'A[[]1][*]'
    """
    return re.sub(r"([\[\]*?])", lambda m: "[[]" if m.group(1) == "[" else ("]" if m.group(1) == "]" else
                                                                              f"[{m.group(1)}]"), name)


def all_layer_patterns(names: Iterable[str]) -> list[str]:
    """Patterns matching exactly these layer names."""
    return [escape_glob(name) for name in names]


def measure_extent(path: str | os.PathLike[str], names: Iterable[str]) -> float | None:
    """The larger side of the geometry on the layers ``names`` in drawing units (None: nothing to measure)."""
    from cad_import.dxf_reader import load_layout

    patterns = all_layer_patterns(names)
    if not patterns:
        return None
    try:  # measured as millimetres: drawings of 1 unit to 10^7 units fit the importer's limits
        layout = load_layout(path, units="mm", obstacle_layers=patterns, accept_damaged=True, unassigned="ignore",
                             line_width_m=0.0001, chord_tolerance_m=0.0001)
    except CadImportError:
        return None
    minx, miny, maxx, maxy = layout.bounds
    return max(maxx - minx, maxy - miny) / 0.001


# ---- the whole proposal ----------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Proposal:
    """What ``firetwin setup`` proposes for one drawing.

    Attributes
    ----------
    survey : Survey
    units : UnitGuess
    layers : Mapping[str, LayerProposal]
        Every modelspace layer with its proposed role.
    layout : Layout or None
        The drawing imported with the proposal (None when nothing could be imported; ``notes`` says why).
    markers : Markers
        The proposed start and probes (empty when the drawing has its own).
    unassigned : tuple[str, ...]
        Geometry the proposal gives no role (layers used only inside blocks): listed, never dropped silently.
    notes : tuple[str, ...]
    """

    survey: Survey
    units: UnitGuess
    layers: Mapping[str, LayerProposal]
    layout: Layout | None
    markers: Markers
    unassigned: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def layer_map(self, *, with_markers: bool = True) -> "LayerMap":
        """The proposal as a :class:`cad_import.LayerMap` (what the written file reads back to)."""
        return _as_map(self.survey.source, self.units.units, self.layers, self.markers if with_markers else None)


def _as_map(source: str, units: str, layers: Mapping[str, LayerProposal], markers: Markers | None) -> "LayerMap":
    from pathlib import Path

    from cad_import.layer_map import LayerMap, LayerMapEntry

    entries = {name: LayerMapEntry(p.role, p.kind if p.role is LayerRole.OBSTACLE else None, p.closed_outline)
               for name, p in layers.items()}
    docks = {markers.dock[0]: markers.dock[1:]} if markers is not None and markers.dock is not None else {}
    probes = {a: (x, y) for a, x, y in markers.probes} if markers is not None else {}
    return LayerMap(entries, "", drawing=Path(source).name, units=units, docks=docks, probes=probes)


def _import(path: str | os.PathLike[str], units: str, layers: Mapping[str, LayerProposal],
            notes: list[str]) -> Layout | None:
    from cad_import.dxf_reader import load_layout

    try:
        return load_layout(path, layer_map=_as_map(str(path), units, layers, None), accept_damaged=True,
                           unassigned="ignore")
    except CadImportError as error:
        notes.append(f"the drawing cannot be imported with this proposal: {one_line(error, limit=400)}")
        return None


def propose(path: str | os.PathLike[str], *, units: str | None = None, clearance_m: float = 0.75,
            probe_spacing_m: float | None = None,
            fixed: Mapping[str, tuple[LayerRole, ObstacleKind | None, str]] | None = None) -> Proposal:
    """Propose units, layer roles, a start and probes for the DXF drawing at ``path``.

    ``units`` (the caller's) wins over the guess; ``fixed`` roles (an existing layer map) over the layer names and
    geometry. ``clearance_m``: the room a proposed start and probe keep from every obstacle.

    Raises
    ------
    CadImportError
        For an unreadable drawing or bad ``units``.
    """
    from basis.errors import ConfigError
    from basis.units import unit_metres

    survey = survey_drawing(path)
    notes: list[str] = []
    if units is not None:
        try:
            name = unit_metres(units)[0]
        except ConfigError as error:
            raise CadImportError(f"{survey.source}: {one_line(error)}") from None
        guess = UnitGuess(name, f"given with --units {name}", guessed=False)
    else:
        guess = guess_units(survey.header_units, measure_extent(path, [n for n, i in survey.layers.items()
                                                                       if i.geometry]))
    layers = propose_roles(survey, fixed=fixed)
    layout = _import(path, guess.units, layers, notes)
    if layout is not None:
        outline = outline_layer(layout)
        if outline is not None and layers[outline].kind in (ObstacleKind.WALL, ObstacleKind.OTHER) \
                and (fixed is None or outline not in fixed):
            layers = propose_roles(survey, outline_layer=outline, fixed=fixed)
            layout = _import(path, guess.units, layers, notes) or layout
    markers = Markers(None, (), 0.0)
    if layout is not None and not (layout.docks and layout.probes):
        outline = next((n for n, p in layers.items() if p.closed_outline), None)
        markers = propose_markers(layout, clearance_m=clearance_m, spacing_m=probe_spacing_m, outline=outline,
                                  want_dock=not layout.docks, want_probes=not layout.probes)
        notes.extend(markers.notes)
    unassigned = tuple(layout.integrity.unassigned) if layout is not None else ()
    return Proposal(survey, guess, layers, layout, markers, unassigned, tuple(notes))
