"""The layer map file: a facility's decision of what every layer of its drawing is, kept beside the drawing.

A TOML file named after its drawing (``plan.firetwin.toml`` beside ``plan.dxf``, found by :func:`find_layer_map`;
written by ``firetwin setup``) with the drawing it is for, its units, one table per layer and, when the drawing has
none, a start and probes (metres)::

    [drawing]
    file = "plan.dxf"   # the map applies to this drawing only
    units = "cm"        # wins over $INSUNITS; --units wins over it

    [layers."SHELVES"]
    role = "obstacle"   # obstacle | probe | dock | ignored | unassigned | blocked (a what-if blockage)
    kind = "shelf"      # wall | shelf | column | nogo | other (obstacle layers)
    closed = "outline"  # closed shapes are walls (their outline), not solid blocks; default "solid"

    [docks."START"]
    x = 1.5
    y = 2.0
    heading_deg = 0.0

    [probes."P-001"]
    x = 10.0
    y = 12.5

The older folder-wide ``firetwin-layers.toml`` is found only when its ``[drawing] file`` names the drawing.

:func:`write_layer_map` writes one from :func:`cad_import.read_layers` (every layer with its current role and kind),
:func:`read_layer_map` reads it back into a :class:`LayerMap`, which ``load_layout(..., layer_map=...)`` applies:
map entries win over the name patterns, the caller's explicit ``obstacle_layers`` / ``ignore_layers`` win over
the map; :func:`apply_layer_map` adds its docks and probes and records, as repairs, the layers with geometry it
leaves out (role ``ignored``). Layer names match case-insensitively (as in CAD programs).
"""
from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from basis.atomic import write_atomic
from basis.errors import ConfigError
from basis.text import one_line
from basis.units import unit_metres
from cad_import.errors import CadImportError
from cad_import.layout import Integrity, LayerRole, Layout, ObstacleKind
from cad_import.records import ANNOTATION

if TYPE_CHECKING:
    from cad_import.dxf_reader import DrawingLayers
    from cad_import.records import Piece

__all__ = ["LAYER_MAP_NAME", "LAYER_MAP_SUFFIX", "LayerMap", "LayerMapEntry", "apply_layer_map", "find_layer_map",
           "layer_map_for", "read_layer_map", "write_layer_map"]

#: the folder-wide file name of older versions (used only when its ``[drawing] file`` names the drawing)
LAYER_MAP_NAME = "firetwin-layers.toml"
#: a drawing's own map: ``<drawing stem>.firetwin.toml`` beside it
LAYER_MAP_SUFFIX = ".firetwin.toml"
_CLOSED = ("solid", "outline")
#: the layer map role of a what-if blockage layer (read as an obstacle of kind blocked, cad_import.blockages)
BLOCKED_ROLE = "blocked"
_ROLES = ", ".join([*(role.value for role in LayerRole), BLOCKED_ROLE])
_KINDS = ", ".join(kind.value for kind in ObstacleKind)


@dataclass(frozen=True, slots=True)
class LayerMapEntry:
    """One layer's decision: its role and (for obstacle layers) its kind (None: from the name)."""

    role: LayerRole
    kind: ObstacleKind | None = None
    #: closed shapes on the layer are walls (their outline), not solid blocks
    closed_outline: bool = False


@dataclass(frozen=True, slots=True)
class LayerMap:
    """Layer name -> :class:`LayerMapEntry`, as read from a layer map file.

    Attributes
    ----------
    entries : Mapping[str, LayerMapEntry]
        Keyed by the layer name as written in the file.
    source : str
        The file it came from ("" when built in code).
    drawing : str
        The file name of the drawing it is for ("": any, as given by the caller).
    units : str or None
        The drawing unit (wins over ``$INSUNITS``; the caller's ``units`` wins over it).
    docks : Mapping[str, tuple[float, float, float]]
        Docks to add, ``(x, y, heading_rad)`` in metres/radians.
    probes : Mapping[str, tuple[float, float]]
        Probes to add, ``(x, y)`` in metres.

    Examples
    --------
    >>> lm = LayerMap({"Regale": LayerMapEntry(LayerRole.OBSTACLE, ObstacleKind.SHELF)})
    >>> lm.get("REGALE").kind.value
    'shelf'
    """

    entries: Mapping[str, LayerMapEntry] = field(default_factory=dict)
    source: str = ""
    drawing: str = ""
    units: str | None = None
    docks: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    probes: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("entries", "docks", "probes"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    def outline_layers(self) -> frozenset[str]:
        """Upper-case names of the layers whose closed shapes are walls (``closed = "outline"``)."""
        return frozenset(name.upper() for name, entry in self.entries.items() if entry.closed_outline)

    def is_for(self, drawing: str | os.PathLike[str]) -> bool:
        """Whether the map names ``drawing`` (its file name, case-insensitive) or names no drawing."""
        return not self.drawing or Path(self.drawing).name.casefold() == Path(drawing).name.casefold()

    def get(self, layer: str) -> LayerMapEntry | None:
        """The entry of ``layer`` (case-insensitive), or None."""
        upper = layer.upper()
        for name, entry in self.entries.items():
            if name.upper() == upper:
                return entry
        return None

    def by_upper_name(self) -> dict[str, tuple[LayerRole, ObstacleKind | None]]:
        """Upper-case layer name -> (role, kind), the form the role rules use."""
        return {name.upper(): (entry.role, entry.kind) for name, entry in self.entries.items()}


def _choice(value: object, enum_type: type[LayerRole] | type[ObstacleKind], *, where: str, key: str,
            accepted: str) -> LayerRole | ObstacleKind:
    if not isinstance(value, str):
        raise CadImportError(f"{where}: {key} must be a string ({accepted}), got {one_line(repr(value))}")
    try:
        return enum_type(value.strip().lower())
    except ValueError:
        raise CadImportError(f"{where}: {key} = {one_line(repr(value))} is not one of {accepted}") from None


def _table(data: dict[str, Any], key: str, name: str, what: str) -> dict[str, Any]:
    table = data.get(key, {})
    if not isinstance(table, dict):
        raise CadImportError(f"{name}: {key} must be a table of {what}")
    return table


def _entry(layer: str, table: object, name: str) -> LayerMapEntry:
    where = one_line(f"{name}: layers.{json.dumps(layer)}")
    if not isinstance(table, dict):
        raise CadImportError(f"{where}: expected a table with role (and kind)")
    extra = sorted(set(table) - {"role", "kind", "closed"})
    if extra:
        raise CadImportError(f"{where}: unknown key '{one_line(extra[0])}' (use role, kind and closed)")
    if "role" not in table:
        raise CadImportError(f"{where}: role is missing ({_ROLES})")
    if isinstance(table["role"], str) and table["role"].strip().lower() == BLOCKED_ROLE:
        if table.get("kind") is not None:
            raise CadImportError(f"{where}: kind is implied by role \"blocked\" (leave it out)")
        return LayerMapEntry(LayerRole.OBSTACLE, ObstacleKind.BLOCKED)
    role = LayerRole(_choice(table["role"], LayerRole, where=where, key="role", accepted=_ROLES))
    kind = None
    if table.get("kind") is not None:
        kind = ObstacleKind(_choice(table["kind"], ObstacleKind, where=where, key="kind", accepted=_KINDS))
        if role is not LayerRole.OBSTACLE:
            raise CadImportError(f"{where}: kind is only for obstacle layers (role is {role.value})")
    closed = table.get("closed", "solid")
    if closed not in _CLOSED:
        raise CadImportError(f"{where}: closed = {one_line(repr(closed))} is not one of {', '.join(_CLOSED)}")
    return LayerMapEntry(role, kind, closed == "outline")


def _number(table: dict[str, Any], key: str, where: str, *, default: float | None = None) -> float:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CadImportError(f"{where}: {key} must be a finite number (metres{', degrees' if 'deg' in key else ''}), "
                             f"got {one_line(repr(value))}")
    return float(value)


def _points(data: dict[str, Any], key: str, name: str, *, dock: bool) -> dict[str, tuple[float, ...]]:
    allowed = {"x", "y", "heading_deg"} if dock else {"x", "y"}
    found: dict[str, tuple[float, ...]] = {}
    for label, table in _table(data, key, name, f'[{key}."NAME"] tables').items():
        where = one_line(f"{name}: {key}.{json.dumps(label)}")
        if not isinstance(table, dict):
            raise CadImportError(f"{where}: expected a table with x and y (metres)")
        extra = sorted(set(table) - allowed)
        if extra:
            raise CadImportError(f"{where}: unknown key '{one_line(extra[0])}' (use {', '.join(sorted(allowed))})")
        x, y = _number(table, "x", where), _number(table, "y", where)
        found[str(label)] = (x, y, math.radians(_number(table, "heading_deg", where, default=0.0))) if dock else (x, y)
    return found


def _drawing_table(data: dict[str, Any], name: str) -> tuple[str, str | None]:
    table = _table(data, "drawing", name, "file and units")
    extra = sorted(set(table) - {"file", "units"})
    if extra:
        raise CadImportError(f"{name}: drawing: unknown key '{one_line(extra[0])}' (use file and units)")
    drawing, units = table.get("file", ""), table.get("units")
    if not isinstance(drawing, str):
        raise CadImportError(f"{name}: drawing.file must be the drawing's file name, got {one_line(repr(drawing))}")
    if units is not None:
        try:
            units = unit_metres(units, parameter=f"{name}: drawing.units")[0]
        except ConfigError as error:
            raise CadImportError(one_line(error)) from None
    return drawing, units


def read_layer_map(path: str | os.PathLike[str]) -> LayerMap:
    """Read a layer map file (TOML: ``[drawing]``, ``[layers."NAME"]`` tables with ``role`` and optional ``kind``
    and ``closed``, ``[docks."NAME"]`` and ``[probes."ADDRESS"]`` in metres).

    Raises
    ------
    CadImportError
        One line naming the file and the key, for a missing or unreadable file, bad TOML, an unknown role, kind or
        unit, a kind on a layer that is not an obstacle layer, a position that is not a number, or unknown keys.
    """
    from cad_import.document import check_path

    file_path = check_path(path, what="layer map")
    name = one_line(file_path)
    try:
        data = tomllib.loads(file_path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CadImportError(f"{name}: no such layer map file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise CadImportError(f"{name}: the layer map cannot be read ({one_line(error)})") from None
    except tomllib.TOMLDecodeError as error:
        raise CadImportError(f"{name}: not a valid TOML layer map ({one_line(error)})") from None
    unknown = sorted(set(data) - {"layers", "drawing", "docks", "probes"})
    if unknown:
        raise CadImportError(f"{name}: unknown key '{one_line(unknown[0])}' (a layer map has [drawing], "
                             f"[layers.\"NAME\"], [docks.\"NAME\"] and [probes.\"ADDRESS\"] tables)")
    entries: dict[str, LayerMapEntry] = {}
    seen: dict[str, str] = {}
    for layer, table in _table(data, "layers", name, '[layers."NAME"] tables').items():
        entry = _entry(layer, table, name)
        if layer.upper() in seen:
            raise CadImportError(f"{one_line(name + ': layers.' + json.dumps(layer))}: the layer is listed twice (also "
                                 f"as {one_line(json.dumps(seen[layer.upper()]))}; names are case-insensitive)")
        seen[layer.upper()] = layer
        entries[layer] = entry
    drawing, units = _drawing_table(data, name)
    docks = _points(data, "docks", name, dock=True)
    probes = _points(data, "probes", name, dock=False)
    return LayerMap(entries, str(file_path), drawing=drawing, units=units,
                    docks={k: (v[0], v[1], v[2]) for k, v in docks.items()},
                    probes={k: (v[0], v[1]) for k, v in probes.items()})


def _toml_string(text: str) -> str:
    r"""``text`` as a TOML basic string (quotes, backslashes, control characters and DEL escaped).

    Examples
    --------
    >>> print(_toml_string('say "hi"'))
    "say \"hi\""
    """
    out = ['"']
    for ch in text:
        code = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        elif 0xD800 <= code <= 0xDFFF:  # a lone surrogate cannot be written in TOML
            out.append("\\uFFFD")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


@dataclass(frozen=True, slots=True)
class MapLayer:
    """One ``[layers."NAME"]`` table to write, with the comment that says why (the guess, the counts)."""

    name: str
    role: LayerRole
    kind: ObstacleKind | None = None
    closed_outline: bool = False
    comment: str = ""


def _comment_lines(text: str) -> list[str]:
    return [f"# {one_line(part)}" for part in text.split("\n") if part.strip()]


def map_text(*, header: Iterable[str], drawing: str, units: str | None, units_comment: str,
             layers: Iterable[MapLayer], docks: Mapping[str, tuple[float, float, float]] | None = None,
             probes: Mapping[str, tuple[float, float]] | None = None, markers_comment: str = "") -> str:
    """The TOML text of a layer map (read back by :func:`read_layer_map`); every value with its comment."""
    lines = [f"# {one_line(line)}" if line else "#" for line in header]
    lines += ["", "[drawing]", f"file = {_toml_string(drawing)}  # this map applies to this drawing only"]
    if units is not None:
        lines.append(f"units = {_toml_string(units)}")
    else:
        lines.append('# units = "cm"  # the drawing states no units: set them here or pass --units')
    lines += _comment_lines(units_comment) + [""]
    for layer in layers:
        lines += _comment_lines(layer.comment)
        lines.append(f"[layers.{_toml_string(layer.name)}]")
        lines.append(f"role = {_toml_string(layer.role.value)}")
        if layer.role is LayerRole.OBSTACLE and layer.kind is not None:
            lines.append(f"kind = {_toml_string(layer.kind.value)}")
        if layer.closed_outline:
            lines.append('closed = "outline"  # closed shapes are walls (their outline), the inside is floor; '
                         '"solid" fills them')
        lines.append("")
    if docks or probes:
        lines += _comment_lines(markers_comment)
    for name, (x, y, heading) in (docks or {}).items():
        lines += [f"[docks.{_toml_string(name)}]", f"x = {x:.3f}", f"y = {y:.3f}",
                  f"heading_deg = {math.degrees(heading):.1f}", ""]
    for address, (x, y) in (probes or {}).items():
        lines += [f"[probes.{_toml_string(address)}]", f"x = {x:.3f}", f"y = {y:.3f}", ""]
    return "\n".join(lines)


def layer_map_text(layers: "DrawingLayers", *, drawing: str = "") -> str:
    """The TOML text :func:`write_layer_map` writes."""
    drawing_name = Path(drawing).name if drawing else ""
    stem = Path(drawing_name).stem or "DRAWING"
    header = [
        "Firetwin layer map: what each layer of the drawing is, reused for every revision of it.",
        f"Written by `firetwin layers --write-map` from {one_line(drawing) or 'a drawing'}; edit the roles and kinds.",
        f"Keep it beside the drawing as {stem}{LAYER_MAP_SUFFIX} (found automatically) or pass it with --layer-map.",
        f"role: {_ROLES} (unassigned layers stop a run until you decide).",
        f"kind (obstacle layers only): {_KINDS} (sets the twin's extrusion height).",
        "Command-line --units, --obstacle-layers and --ignore-layers win over this file.",
    ]
    entries = []
    for name, info in layers.layers.items():
        counts = ", ".join(f"{count} {kind}" for kind, count in info.entity_counts.items())
        entries.append(MapLayer(name, info.role, info.kind if info.role is LayerRole.OBSTACLE else None,
                                comment=f"{counts or 'no top-level entities'}; {info.reason}"))
    units_comment = "from $INSUNITS" if layers.units else ""
    return map_text(header=header, drawing=drawing_name, units=layers.units, units_comment=units_comment,
                    layers=entries)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write a layer map's text atomically (:func:`basis.atomic.write_atomic`); CadImportError naming the file."""
    from cad_import.document import check_path

    target = check_path(path, what="layer map")
    try:
        return write_atomic(target, text)
    except OSError as error:
        raise CadImportError(f"{one_line(target)}: the layer map cannot be written "
                             f"({one_line(error.strerror or error)})") from None


def write_layer_map(layers: "DrawingLayers", path: str | os.PathLike[str]) -> Path:
    """Write every layer of ``layers`` (from :func:`cad_import.read_layers`) with its role and kind to ``path``.

    The file is written atomically (:func:`basis.atomic.write_atomic`) and is read back by :func:`read_layer_map`
    to the same roles and kinds.

    Raises
    ------
    CadImportError
        When the file cannot be written.
    """
    return write_text(path, layer_map_text(layers, drawing=layers.source))


def own_map_path(drawing_path: str | os.PathLike[str]) -> Path:
    """``<drawing stem>.firetwin.toml`` beside the drawing (the file ``firetwin setup`` writes)."""
    drawing = Path(drawing_path)
    return drawing.with_name(drawing.stem + LAYER_MAP_SUFFIX)


def layer_map_for(drawing_path: str | os.PathLike[str]) -> tuple[Path | None, str]:
    """The layer map beside a drawing and a note on the choice.

    ``<stem>.firetwin.toml`` when it exists; else a folder-wide ``firetwin-layers.toml`` only when its
    ``[drawing] file`` names this drawing. A folder-wide file that names no or another drawing is not used, and the
    note says so (it was silently applied to every drawing of the folder before).
    """
    from cad_import.document import check_path

    drawing = check_path(drawing_path)
    own = own_map_path(drawing)
    if own.is_file():
        return own, f"using the layer map {own} (named after the drawing)"
    shared = drawing.resolve().parent / LAYER_MAP_NAME
    if not shared.is_file():
        return None, ""
    try:
        named = read_layer_map(shared).drawing
    except CadImportError:
        named = ""
    if named and Path(named).name.casefold() == drawing.name.casefold():
        return shared, f"using the layer map {shared} (it names {drawing.name})"
    whom = f"it is for {one_line(named)}" if named else "it names no drawing"
    return None, (f"not using {shared}: {whom}; pass --layer-map {shared} to use it for {drawing.name}, or run "
                  f"firetwin setup {drawing} to write {own.name}")


def find_layer_map(drawing_path: str | os.PathLike[str]) -> Path | None:
    """The layer map for ``drawing_path`` (:func:`layer_map_for`), or None when there is none."""
    return layer_map_for(drawing_path)[0]


def _left_out(layout: Layout, source: str) -> list[str]:
    """The repair for layers with geometry that the map ignores and the name patterns alone would not (a DOORS
    layer is left out by its name with or without a map)."""
    from cad_import.roles import RoleRules

    defaults = RoleRules()
    out = []
    for name, info in layout.layers.items():
        geometry = {kind: n for kind, n in info.entity_counts.items() if kind not in ANNOTATION}
        if info.role is LayerRole.IGNORED and geometry and info.reason.startswith("layer map") \
                and defaults.role_of(name, frozen=False, off=False)[0] is not LayerRole.IGNORED:
            out.append(f"'{one_line(name)}' ({', '.join(f'{n} {kind}' for kind, n in geometry.items())})")
    if not out:
        return []
    return [f"input repaired: the layer map {one_line(source) or ''} leaves out layers with geometry (role "
            f"ignored): {', '.join(out)}".replace("map  leaves", "map leaves")]


def apply_layer_map(layout: Layout, layer_map: LayerMap | None) -> Layout:
    """``layout`` with the map's docks and probes added and, as repairs, the layers with geometry it leaves out.

    Raises
    ------
    CadImportError
        When a dock or probe of the map has the name of one in the drawing.
    """
    if layer_map is None:
        return layout
    source = one_line(layer_map.source) or "layer map"
    for kind, ours, theirs in (("probe", layer_map.probes, layout.probes), ("dock", layer_map.docks, layout.docks)):
        clash = sorted(set(ours) & set(theirs))
        if clash:
            raise CadImportError(f"{source}: {kind} {one_line(clash[0])} is also in the drawing; rename or remove it "
                                 f"in the layer map")
    repairs = _left_out(layout, layer_map.source)
    warnings = list(layout.warnings)
    if layer_map.drawing and layout.source and not layer_map.is_for(layout.source):
        warnings.append(f"the layer map {source} was written for {one_line(layer_map.drawing)}, not "
                        f"{Path(layout.source).name}")
    if not (layer_map.probes or layer_map.docks or repairs or len(warnings) != len(layout.warnings)):
        return layout
    integrity = Integrity(layout.integrity.damage, layout.integrity.unassigned,
                          (*layout.integrity.repairs, *repairs))
    return replace(layout, probes={**layout.probes, **layer_map.probes}, docks={**layout.docks, **layer_map.docks},
                   integrity=integrity, warnings=tuple(warnings))


def outline_pieces(pieces: "list[Piece]") -> "list[Piece]":
    """The pieces of a ``closed = "outline"`` layer: every closed ring becomes a closed open curve (a wall along
    its outline) instead of a filled shape; everything else is kept."""
    import numpy as np

    from cad_import.records import PieceKind

    out = []
    for piece in pieces:
        if piece.kind is PieceKind.RING and piece.data.size:
            axis = 1 if piece.handles is not None else 0
            first = piece.data[:, :1] if axis == 1 else piece.data[:1]
            piece = replace(piece, kind=PieceKind.LINE, data=np.concatenate([piece.data, first], axis=axis))
        out.append(piece)
    return out
