"""The layer map file: a facility's decision of what every layer of its drawing is, kept beside the drawing.

A TOML file (``firetwin-layers.toml`` next to the drawing is found by :func:`find_layer_map`) with one table per
layer::

    [layers."SHELVES"]
    role = "obstacle"   # obstacle | probe | dock | ignored | unassigned | blocked (a what-if blockage)
    kind = "shelf"      # wall | shelf | column | nogo | other (obstacle layers)

:func:`write_layer_map` writes one from :func:`cad_import.read_layers` (every layer with its current role and kind),
:func:`read_layer_map` reads it back into a :class:`LayerMap`, which ``load_layout(..., layer_map=...)`` applies:
map entries win over the name patterns, the caller's explicit ``obstacle_layers`` / ``ignore_layers`` win over
the map. Layer names match case-insensitively (as in CAD programs).
"""
from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING

from basis.atomic import write_atomic
from basis.text import one_line
from cad_import.errors import CadImportError
from cad_import.layout import LayerRole, ObstacleKind

if TYPE_CHECKING:
    from cad_import.dxf_reader import DrawingLayers

__all__ = ["LAYER_MAP_NAME", "LayerMap", "LayerMapEntry", "find_layer_map", "read_layer_map", "write_layer_map"]

#: the file name :func:`find_layer_map` looks for beside a drawing
LAYER_MAP_NAME = "firetwin-layers.toml"
#: the layer map role of a what-if blockage layer (read as an obstacle of kind blocked)
BLOCKED_ROLE = "blocked"
_ROLES = ", ".join([*(role.value for role in LayerRole), BLOCKED_ROLE])
_KINDS = ", ".join(kind.value for kind in ObstacleKind)


@dataclass(frozen=True, slots=True)
class LayerMapEntry:
    """One layer's decision: its role and (for obstacle layers) its kind (None: from the name)."""

    role: LayerRole
    kind: ObstacleKind | None = None


@dataclass(frozen=True, slots=True)
class LayerMap:
    """Layer name -> :class:`LayerMapEntry`, as read from a layer map file.

    Attributes
    ----------
    entries : Mapping[str, LayerMapEntry]
        Keyed by the layer name as written in the file.
    source : str
        The file it came from ("" when built in code).

    Examples
    --------
    >>> lm = LayerMap({"Regale": LayerMapEntry(LayerRole.OBSTACLE, ObstacleKind.SHELF)})
    >>> lm.get("REGALE").kind.value
    'shelf'
    """

    entries: Mapping[str, LayerMapEntry] = field(default_factory=dict)
    source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "entries", MappingProxyType(dict(self.entries)))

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


def read_layer_map(path: str | os.PathLike[str]) -> LayerMap:
    """Read a layer map file (TOML, ``[layers."NAME"]`` tables with ``role`` and optional ``kind``).

    Raises
    ------
    CadImportError
        One line naming the file and the key, for a missing or unreadable file, bad TOML, an unknown role or kind,
        a kind on a layer that is not an obstacle layer, or unknown keys.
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
    unknown = sorted(set(data) - {"layers"})
    if unknown:
        raise CadImportError(f"{name}: unknown key '{one_line(unknown[0])}' (a layer map has only [layers.\"NAME\"] "
                             f"tables)")
    layers = data.get("layers", {})
    if not isinstance(layers, dict):
        raise CadImportError(f"{name}: layers must be a table of [layers.\"NAME\"] tables")
    entries: dict[str, LayerMapEntry] = {}
    seen: dict[str, str] = {}
    for layer, table in layers.items():
        where = f"{name}: layers.{json.dumps(layer)}"
        if not isinstance(table, dict):
            raise CadImportError(f"{one_line(where)}: expected a table with role (and kind)")
        extra = sorted(set(table) - {"role", "kind"})
        if extra:
            raise CadImportError(f"{one_line(where)}: unknown key '{one_line(extra[0])}' (use role and kind)")
        if "role" not in table:
            raise CadImportError(f"{one_line(where)}: role is missing ({_ROLES})")
        if isinstance(table["role"], str) and table["role"].strip().lower() == BLOCKED_ROLE:
            # a what-if blockage drawn on its own layer: an obstacle of kind blocked (cad_import.blockages)
            if table.get("kind") is not None:
                raise CadImportError(f"{one_line(where)}: kind is implied by role \"blocked\" (leave it out)")
            if layer.upper() in seen:
                raise CadImportError(f"{one_line(where)}: the layer is listed twice (names are case-insensitive)")
            entries[layer] = LayerMapEntry(LayerRole.OBSTACLE, ObstacleKind.BLOCKED)
            seen[layer.upper()] = layer
            continue
        role = _choice(table["role"], LayerRole, where=one_line(where), key="role", accepted=_ROLES)
        kind = None
        if table.get("kind") is not None:
            kind = _choice(table["kind"], ObstacleKind, where=one_line(where), key="kind", accepted=_KINDS)
            if role is not LayerRole.OBSTACLE:
                raise CadImportError(f"{one_line(where)}: kind is only for obstacle layers (role is {role.value})")
        if layer.upper() in seen:
            raise CadImportError(f"{one_line(where)}: the layer is listed twice (also as "
                                 f"{one_line(json.dumps(seen[layer.upper()]))}; names are case-insensitive)")
        seen[layer.upper()] = layer
        entries[layer] = LayerMapEntry(LayerRole(role), None if kind is None else ObstacleKind(kind))
    return LayerMap(entries, str(file_path))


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


def layer_map_text(layers: "DrawingLayers", *, drawing: str = "") -> str:
    """The TOML text :func:`write_layer_map` writes."""
    lines = [
        "# Firetwin layer map: what each layer of the drawing is, reused for every revision of it.",
        f"# Written by `firetwin layers --write-map` from {one_line(drawing) or 'a drawing'}; edit the roles and kinds.",
        "# Put it beside the drawing as firetwin-layers.toml (found automatically) or pass it with --layer-map FILE.",
        f"# role: {_ROLES} (unassigned layers stop a run until you decide).",
        f"# kind (obstacle layers only): {_KINDS} (sets the twin's extrusion height).",
        "# Command-line --obstacle-layers / --ignore-layers win over this file.",
        "",
    ]
    for name, info in layers.layers.items():
        lines.append(f"[layers.{_toml_string(name)}]")
        lines.append(f"role = {_toml_string(info.role.value)}")
        if info.role is LayerRole.OBSTACLE:
            lines.append(f"kind = {_toml_string(info.kind.value)}")
        counts = ", ".join(f"{count} {kind}" for kind, count in info.entity_counts.items())
        if counts or info.reason:
            lines.append(f"# {one_line(counts or 'no top-level entities')}; {one_line(info.reason)}")
        lines.append("")
    return "\n".join(lines)


def write_layer_map(layers: "DrawingLayers", path: str | os.PathLike[str]) -> Path:
    """Write every layer of ``layers`` (from :func:`cad_import.read_layers`) with its role and kind to ``path``.

    The file is written atomically (:func:`basis.atomic.write_atomic`) and is read back by :func:`read_layer_map`
    to the same roles and kinds.

    Raises
    ------
    CadImportError
        When the file cannot be written.
    """
    from cad_import.document import check_path

    target = check_path(path, what="layer map")
    try:
        return write_atomic(target, layer_map_text(layers, drawing=layers.source))
    except OSError as error:
        raise CadImportError(f"{one_line(target)}: the layer map cannot be written "
                             f"({one_line(error.strerror or error)})") from None


def find_layer_map(drawing_path: str | os.PathLike[str]) -> Path | None:
    """The ``firetwin-layers.toml`` beside ``drawing_path``, or None when there is none."""
    from cad_import.document import check_path

    candidate = check_path(drawing_path).resolve().parent / LAYER_MAP_NAME
    return candidate if candidate.is_file() else None
