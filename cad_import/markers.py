"""Markers: probes (flame-detector positions with address codes) and docks (robot docks with headings), in metres.

A probe is a block reference on a probe layer (its address from an ADDRESS/ADDR/CODE/ID/NAME attribute, else the
first non-empty attribute, else generated as ``LAYER-n``) or a POINT on a probe layer. A dock is a block reference on
a dock layer (named by its NAME attribute, else its first attribute, else the block name); its heading is the
direction of the block's +x axis. Duplicate names get ``-2``, ``-3``... suffixes (named in a warning).
"""
from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from basis.text import one_line
from cad_import.blocks import handles_text
from cad_import.layout import LayerRole
from cad_import.records import MAX_COORDINATE_M, Mark, Piece, PieceKind

_ADDRESS_TAGS = ("ADDRESS", "ADDR", "CODE", "ID", "NAME")
_V = TypeVar("_V")


@dataclass(slots=True)
class Markers:
    """Probes and docks found, in metres, with the entity handle of each (``"probe ADDR"`` -> handle)."""

    probes: dict[str, tuple[float, float]] = field(default_factory=dict)
    docks: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    handles: dict[str, str] = field(default_factory=dict)
    unusable: list[str] = field(default_factory=list)
    generated: list[str] = field(default_factory=list)
    renamed_probes: list[str] = field(default_factory=list)
    renamed_docks: list[str] = field(default_factory=list)
    counters: Counter[str] = field(default_factory=Counter)
    probe_suffixes: dict[str, int] = field(default_factory=dict)
    dock_suffixes: dict[str, int] = field(default_factory=dict)


def _unique(name: str, taken: Mapping[str, _V], renamed: list[str], suffixes: dict[str, int]) -> str:
    """``name``, or ``name-2``, ``name-3``... when taken (``suffixes`` remembers the next one to try per name)."""
    if name not in taken:
        return name
    suffix = suffixes.get(name, 2)
    while f"{name}-{suffix}" in taken:
        suffix += 1
    suffixes[name] = suffix + 1
    renamed.append(f"{name} -> {name}-{suffix}")
    return f"{name}-{suffix}"


def probe_address(attribs: tuple[tuple[str, str], ...]) -> str | None:
    """The address of a probe from its attributes (None when it has none)."""
    by_tag = {tag.upper(): text for tag, text in attribs if text.strip()}
    for tag in _ADDRESS_TAGS:
        if tag in by_tag:
            return by_tag[tag].strip()
    for _, text in attribs:
        if text.strip():
            return text.strip()
    return None


def _usable(point: np.ndarray[Any, Any], factor: float) -> bool:
    return all(abs(float(v) * factor) <= MAX_COORDINATE_M for v in point[:2])  # NaN compares False


def _probe(found: Markers, layer: str, piece: Piece, factor: float) -> None:
    mark = piece.mark
    point = mark.point if mark is not None else piece.data
    if not _usable(point, factor):
        found.unusable.append(f"probe {piece.dxftype} {one_line(piece.handle)} on layer {one_line(layer)}")
        return
    address = probe_address(mark.attribs) if mark is not None else None
    if address is None:
        found.counters[layer] += 1
        address = f"{layer}-{found.counters[layer]}"
        found.generated.append(address)
    address = _unique(address, found.probes, found.renamed_probes, found.probe_suffixes)
    found.probes[address] = (float(point[0] * factor), float(point[1] * factor))
    found.handles[f"probe {address}"] = piece.handle


def _dock(found: Markers, layer: str, piece: Piece, mark: Mark, factor: float) -> None:
    if not (_usable(mark.point, factor) and bool(np.all(np.isfinite(mark.xdir[:2])))):
        found.unusable.append(f"dock INSERT {one_line(piece.handle)} on layer {one_line(layer)}")
        return
    named = {tag.upper(): text.strip() for tag, text in mark.attribs if text.strip()}
    name = named.get("NAME") or next(iter(named.values()), None) or mark.block
    name = _unique(name, found.docks, found.renamed_docks, found.dock_suffixes)
    heading = math.atan2(float(mark.xdir[1]), float(mark.xdir[0]))
    found.docks[name] = (float(mark.point[0] * factor), float(mark.point[1] * factor), heading)
    found.handles[f"dock {name}"] = piece.handle


def find_markers(pieces_by_layer: Mapping[str, list[Piece]], roles: Mapping[str, LayerRole], factor: float,
                 warnings: list[str], losses: list[str]) -> Markers:
    """Probes and docks in metres. Markers with non-finite or absurd positions (or heading) go to ``losses``."""
    found = Markers()
    for layer, pieces in pieces_by_layer.items():
        role = roles.get(layer)
        for piece in pieces:
            if role is LayerRole.PROBE and piece.kind in (PieceKind.MARK, PieceKind.POINT):
                _probe(found, layer, piece, factor)
            elif role is LayerRole.DOCK and piece.kind is PieceKind.MARK and piece.mark is not None:
                _dock(found, layer, piece, piece.mark, factor)
    if found.unusable:
        text = (f"dropped {len(found.unusable)} probe(s)/dock(s) with non-finite positions or positions beyond "
                f"{MAX_COORDINATE_M:g} m: {handles_text(found.unusable)}")
        warnings.append(text)
        losses.append(text)
    if found.generated:
        warnings.append(f"{len(found.generated)} probe(s) without an ADDRESS attribute got generated addresses "
                        f"({handles_text(found.generated)})")
    if found.renamed_probes:
        warnings.append(f"duplicate probe addresses renamed: {handles_text(found.renamed_probes)}")
    if found.renamed_docks:
        warnings.append(f"duplicate dock names renamed: {handles_text(found.renamed_docks)}")
    return found
