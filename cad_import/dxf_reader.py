"""Read a DXF drawing (text or binary, damaged ones through ``ezdxf.recover``) into a :class:`Layout`.

Stages: read the file with ezdxf, its log captured (:mod:`cad_import.document`) -> give every layer a role
(:mod:`cad_import.roles`, a layer map from :mod:`cad_import.layer_map`) -> walk modelspace and convert entities into
pieces, expanding block references (:mod:`cad_import.converter`, :mod:`cad_import.entities`,
:mod:`cad_import.blocks`) -> per layer: polygons in metres (:mod:`cad_import.assembly`) -> probes and docks
(:mod:`cad_import.markers`) -> the integrity record and its gate (:mod:`cad_import.integrity`). No ezdxf object
leaves the importer.
"""
from __future__ import annotations

import contextlib
import gc
import math
import os
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from shapely.geometry import MultiPolygon, Polygon

from basis.checks import check_finite
from basis.errors import ConfigError
from basis.text import one_line
from basis.units import unit_metres
from cad_import import blocks
from cad_import.assembly import assemble_layer
from cad_import.budgets import ImportBudgets, check_regular_file, resolve_budgets
from cad_import.converter import Converter
from cad_import.document import (
    DocumentRead,
    captured_ezdxf_log,
    check_path,
    drawing_units,
    error_text,
    log_damage,
    read_document,
)
from cad_import.errors import CadImportError
from cad_import.geometry import fast_union
from cad_import.integrity import InputIntegrityError, Unassigned, damage_reasons, gate, parse_unassigned, unassigned_layers
from cad_import.layer_map import LayerMap, apply_layer_map, outline_pieces, read_layer_map
from cad_import.layout import Integrity, LayerInfo, LayerRole, Layout, obstacle_kind
from cad_import.markers import Markers, find_markers
from cad_import.records import MARKER_MARGIN_M, MAX_EXTENT_M, MIN_EXTENT_M, Piece, PieceKind
from cad_import.roles import RoleRules
from cad_import.unit_guess import LONG_UNITS

if TYPE_CHECKING:
    from ezdxf.document import Drawing
    from ezdxf.layouts.layout import Modelspace

__all__ = ["DrawingLayers", "load_layout", "read_layers"]

#: a layer list or glob patterns as the caller gives them
Patterns = Iterable[str] | str | None


@dataclass(frozen=True, slots=True)
class DrawingLayers:
    """What :func:`read_layers` found: every modelspace layer with its role, the drawing units and warnings.

    ``units`` is the unit name from ``$INSUNITS`` (``None`` for a unitless drawing); ``source`` the file read.
    """

    layers: Mapping[str, LayerInfo]
    units: str | None
    warnings: tuple[str, ...]
    source: str = ""


@dataclass(slots=True)
class _Collected:
    """Modelspace walked: entity counts per layer and type, and the converted pieces per layer."""

    counts: dict[str, Counter[str]] = field(default_factory=dict)
    by_layer: dict[str, list[Piece]] = field(default_factory=dict)


# ---- arguments -----------------------------------------------------------------------------------------------------
def _layer_map(layer_map: LayerMap | str | os.PathLike[str] | None, budgets: ImportBudgets) -> LayerMap | None:
    """The layer map given, read from its file (a regular file within the ``layer_map_kb`` budget: a FIFO or
    ``/dev/zero`` is refused before any read)."""
    if layer_map is None or isinstance(layer_map, LayerMap):
        return layer_map
    map_path = check_path(layer_map, what="layer_map")
    check_regular_file(map_path, one_line(map_path, limit=300), what="layer map", limit_bytes=budgets.layer_map_kb * 1e3,
                       budget="layer_map_kb")
    return read_layer_map(layer_map)


def _rules(source: str, *, obstacle_layers: Patterns, ignore_layers: Patterns, probe_layers: Patterns,
           dock_layers: Patterns, layer_map: LayerMap | None, unassigned: Unassigned) -> RoleRules:
    try:
        rules = RoleRules.from_arguments(obstacle_layers=obstacle_layers, ignore_layers=ignore_layers,
                                         probe_layers=probe_layers, dock_layers=dock_layers)
    except CadImportError as error:
        raise CadImportError(f"{source}: {error}") from None
    mapped = layer_map.by_upper_name() if layer_map is not None else {}
    return RoleRules(obstacle=rules.obstacle, ignore=rules.ignore, probe=rules.probe, dock=rules.dock,
                     mapped=mapped, map_source=one_line(layer_map.source) if layer_map is not None else "",
                     unassigned_obstacle=unassigned is Unassigned.OBSTACLE,
                     outlines=layer_map.outline_layers() if layer_map is not None else frozenset())


def _positive_metres(value: object, name: str, source: str) -> float:
    try:
        return check_finite(value, name, positive=True, unit="m")
    except ConfigError as error:
        raise CadImportError(f"{source}: {one_line(error)} (a length in metres)") from None


# ---- public API ----------------------------------------------------------------------------------------------------
# long function: over 80 lines only through its docstring (42 lines of code)
def load_layout(  # 100 lines: 60 of them the public numpydoc docstring; the body is 40
    path: str | os.PathLike[str],
    *,
    units: str | None = None,
    obstacle_layers: Patterns = None,
    ignore_layers: Patterns = None,
    unassigned: str = "error",
    accept_damaged: bool = False,
    layer_map: LayerMap | str | os.PathLike[str] | None = None,
    line_width_m: float = 0.05,
    probe_layers: Patterns = None,
    dock_layers: Patterns = None,
    chord_tolerance_m: float = 0.01,
    budgets: ImportBudgets | Mapping[str, float] | None = None,
) -> Layout:
    """Read a DXF drawing into a :class:`Layout` in world metres.

    Parameters
    ----------
    path : str or path-like
        A text or binary DXF file; damaged files are loaded with ``ezdxf.recover`` (its fixes go to ``warnings``,
        the damage to ``integrity.damage``).
    units : str, optional
        Drawing unit (``"m"``, ``"cm"``, ``"mm"``, ``"in"``, ``"ft"``, ...); overrides ``$INSUNITS``. Required when
        the drawing has no units.
    obstacle_layers, ignore_layers, probe_layers, dock_layers : iterable of str, optional
        Layer names or case-insensitive glob patterns. When ``obstacle_layers`` (``probe_layers``, ``dock_layers``)
        is given, exactly those layers get that role; ``ignore_layers`` wins over everything. An explicit
        ``obstacle_layers`` is the caller's decision about the layers it leaves out.
    unassigned : {"error", "ignore", "obstacle"}
        Layers with geometry and no role: stop with :class:`InputIntegrityError`, leave them out, or import them
        as obstacles of kind ``other`` (both recorded in ``integrity.repairs``).
    accept_damaged : bool
        Return the layout of a damaged input (lost geometry, see ``integrity.damage``) instead of raising
        :class:`InputIntegrityError`; ``integrity.repairs`` then says what was accepted.
    layer_map : LayerMap or path, optional
        Layer roles and kinds decided in a layer map file (:func:`cad_import.read_layer_map`); its entries win
        over the name patterns, explicit ``obstacle_layers`` / ``ignore_layers`` win over it.
    line_width_m : float
        Width in metres of the wall made from each open curve (LINE, ARC, open polyline, ...). A polyline drawn
        with a larger constant width (group 43) keeps its drawn width; a closed one also gets its wide outline.
    chord_tolerance_m : float
        Maximum distance in metres between a curve and its flattened chords.
    budgets : ImportBudgets or mapping, optional
        Raised resource budgets (:class:`~cad_import.budgets.ImportBudgets` field -> value, e.g.
        ``{"vertices": 2e7}``), over the defaults and ``FIRETWIN_IMPORT_BUDGETS``; checked before the work.

    Returns
    -------
    Layout
        Obstacles (valid, unioned), per-layer obstacles, probes, docks, layer roles, warnings and integrity.

    Notes
    -----
    Circles and arcs are flattened into chords that touch the curve from outside (obstacles are never smaller
    than drawn). Exact duplicate shapes count once. A file cut short is read up to the last complete entity (and
    is damage). ezdxf's log lines are captured into ``warnings`` (none reaches stderr).

    Raises
    ------
    InputIntegrityError
        When geometry was lost (non-finite, absurd or unreadable entities, a damaged or truncated file, block
        definitions that lost entities, undefined blocks, unsupported entity types on obstacle layers) and
        ``accept_damaged`` is false, or layers with geometry have no role and ``unassigned="error"`` (without an
        explicit ``obstacle_layers``). The message gives the reasons first, then the options that decide.
    CadImportError
        For a path that is not a file path, a missing, unreadable or non-DXF file, a drawing without units (and no
        ``units=``), no usable obstacle geometry, an absurd extent, block expansion beyond
        a resource budget (:mod:`cad_import.budgets`: file size, vertices, pieces, probes; the message names the
        budget and how to raise it), a FIFO or device as the drawing or layer map, or bad arguments. The message
        starts with the file path; for a damaged or truncated file it says so first.
    """
    file_path = check_path(path)
    source = one_line(file_path, limit=300)
    width = _positive_metres(line_width_m, "line_width_m", source)
    tolerance_m = _positive_metres(chord_tolerance_m, "chord_tolerance_m", source)
    try:
        limits = resolve_budgets(budgets)
        policy = parse_unassigned(unassigned)
        if units is not None:
            unit_metres(units)
        the_map = _layer_map(layer_map, limits)
    except (CadImportError, ConfigError) as error:
        raise CadImportError(f"{source}: {error}") from None
    if units is None and the_map is not None:  # the map's units win over $INSUNITS, the caller's over the map
        units = the_map.units
    if not isinstance(accept_damaged, bool):
        raise CadImportError(f"{source}: accept_damaged must be True or False, got {one_line(repr(accept_damaged))}")
    rules = _rules(source, obstacle_layers=obstacle_layers, ignore_layers=ignore_layers, probe_layers=probe_layers,
                   dock_layers=dock_layers, layer_map=the_map, unassigned=policy)

    def decide(damage: list[str], unassigned_found: list[str]) -> Integrity:
        return gate(source, damage, unassigned_found, policy=policy, accept_damaged=accept_damaged,
                    explicit_obstacles=obstacle_layers is not None)

    key = _read_key(file_path, limits, (units, _rules_key(rules), width, tolerance_m, policy, accept_damaged,
                                        obstacle_layers is not None))
    try:
        loaded = _READ.get(key)
        if loaded is None:
            loaded = _load(file_path, source, units, rules, width, tolerance_m, decide, limits)
            _READ.put(key, loaded, file_path)
        return apply_layer_map(loaded, the_map)
    except CadImportError:
        raise
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as error:  # last line of defence: no other exception type leaves the importer
        raise CadImportError(f"{source}: cannot import the drawing ({error_text(error)})") from None


class _ReadCache:
    """The last few drawings read in this process, keyed by their bytes and every option that shapes the import.

    Reading is a pure function of the file's content and the options, and a :class:`Layout` is a frozen value, so
    a drawing read again with the same options (the Python API planning many routes, a notebook running again) gets
    the same Layout back instead of a second parse (the reference warehouse: 0.15 s of ezdxf). Its warnings come
    with it (they are part of the Layout). A read that raises is never kept, nor one of a file whose bytes, size or
    modification time changed while it was read (the key is made again after the read and must be the same).
    """

    SIZE = 8

    def __init__(self) -> None:
        import collections
        import threading

        self._items: collections.OrderedDict[tuple[Any, ...], Layout] = collections.OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: tuple[Any, ...] | None) -> Layout | None:
        if key is None:
            return None
        with self._lock:
            layout = self._items.get(key)
            if layout is not None:
                self._items.move_to_end(key)
            return layout

    def put(self, key: tuple[Any, ...] | None, layout: Layout, file_path: Path) -> None:
        """Keep ``layout`` under ``key`` when the file still has the bytes (and size and time) the key was made of."""
        if key is None or _read_key(file_path, key[3], key[4]) != key:
            return
        with self._lock:
            self._items[key] = layout
            while len(self._items) > self.SIZE:
                self._items.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._items.clear()


_READ = _ReadCache()


def _read_key(file_path: Path, budgets: ImportBudgets, options: tuple[Any, ...]) -> tuple[Any, ...] | None:
    """The cache key of reading ``file_path`` with ``options``: the path as given, the file's size and modification
    time, the sha256 of its bytes, the budgets; None (no caching) for anything but a regular file within the
    ``file_mb`` budget, or a file that cannot be read (the read itself refuses or reports those, as before). The file
    is opened without blocking (a FIFO put in its place is never waited on) and hashed in pieces."""
    import hashlib
    import stat

    try:
        fd = os.open(file_path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_size > budgets.file_mb * 1e6:
            return None
        digest = hashlib.sha256()
        while chunk := os.read(fd, 1 << 20):
            digest.update(chunk)
    except OSError:
        return None
    finally:
        os.close(fd)
    return (str(file_path), (info.st_size, info.st_mtime_ns), digest.hexdigest(), budgets, options)


def _rules_key(rules: RoleRules) -> tuple[Any, ...]:
    """Every field of ``rules`` as a hashable value."""
    return (rules.obstacle, rules.ignore, rules.probe, rules.dock, tuple(sorted(rules.mapped.items())),
            rules.map_source, rules.unassigned_obstacle, rules.outlines)


@contextlib.contextmanager
def _no_cycle_collection() -> Iterator[None]:
    """Pause Python's cycle collector while converting (restored in ``finally`` if it was on), numpy warnings off.

    The ezdxf document is a heap of some 10^5 objects; every full collection triggered by the conversion's
    allocations walks all of them (a quarter of the conversion time on a 22,000-entity drawing). The conversion
    makes no reference cycles worth collecting early.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        with np.errstate(all="ignore"):  # NaN/overflow in ezdxf's numpy math: the values are checked, not warned
            yield
    finally:
        if was_enabled:
            gc.enable()


#: the integrity gate of one call: (damage reasons, unassigned layers) -> the record, or InputIntegrityError
Decide = Callable[[list[str], list[str]], Integrity]


def _load(file_path: Path, source: str, units: str | None, rules: RoleRules, line_width_m: float,
          tolerance_m: float, decide: Decide, budgets: ImportBudgets) -> Layout:
    warnings: list[str] = []
    with captured_ezdxf_log(warnings) as log:
        read = read_document(file_path, max_bytes=budgets.file_mb * 1e6, max_objects=budgets.entities)
        read_log = log.drain()
        read.damage.extend(log_damage(read_log))
        warnings.extend(read_log + read.warnings)
        try:
            with _no_cycle_collection():
                layout = _build_layout(read, source, units, rules, line_width_m, tolerance_m, warnings, decide,
                                       budgets)
            late = log.drain() + log.dropped_note()  # logged while converting
            return replace(layout, warnings=fold_repeats(layout.warnings + tuple(late)))
        except CadImportError as error:
            if not read.damage or isinstance(error, InputIntegrityError):
                raise
            message = str(error)
            if message.startswith(f"{source}: "):
                message = message[len(source) + 2:]
            raise CadImportError(f"{source}: {one_line(read.damage[0], limit=400)}; because of that: "
                                 f"{message}") from None


def _build_layout(read: DocumentRead, source: str, units: str | None, rules: RoleRules, line_width_m: float,
                  tolerance_m: float, warnings: list[str], decide: Decide, budgets: ImportBudgets) -> Layout:
    doc = read.doc
    unit_name, factor, code = drawing_units(doc, units)
    if factor is None or unit_name is None:
        raise CadImportError(_unitless_message(source, code, doc, rules))
    conv = Converter(doc=doc, rules=rules, tolerance=tolerance_m / factor, source=source, factor=factor,
                     budgets=budgets)
    collected = _collect(conv, doc.modelspace())
    warnings.extend(conv.notes)
    losses: list[str] = []
    obstacles_by_layer: dict[str, Polygon | MultiPolygon] = {}
    for layer, pieces in collected.by_layer.items():
        if conv.role(layer) is LayerRole.OBSTACLE:
            if layer.upper() in rules.outlines:
                pieces = outline_pieces(pieces)
            geometry = assemble_layer(layer, pieces, factor, line_width_m, warnings, losses)
            if not geometry.is_empty:
                obstacles_by_layer[layer] = geometry
    roles = {layer: conv.role(layer) for layer in set(collected.counts) | set(collected.by_layer)}
    markers = find_markers(collected.by_layer, roles, factor, warnings, losses)
    layers = _layer_infos(conv, collected.counts, obstacles_by_layer)
    damage = damage_reasons(read.damage, conv, losses)
    _warn_losses(conv, warnings)
    unassigned = unassigned_layers(layers, conv.block_layers, conv.unassigned_inserts)
    if unassigned and rules.unassigned_obstacle:
        warnings.append("layers without a role were imported as obstacles of kind other (--unassigned obstacle): "
                        + ", ".join(unassigned) + "; give them their own role with --obstacle-layers NAME or "
                        "--ignore-layers NAME (or a layer map)")
    elif unassigned:
        warnings.append("layers without a role were skipped: " + ", ".join(unassigned)
                        + "; include them with --obstacle-layers NAME (obstacle_layers=[...])")
    integrity = decide(damage, unassigned)  # the losses and open decisions come before their consequences
    if not obstacles_by_layer:
        raise CadImportError(_no_geometry_message(source, layers, damage))
    obstacles = _union(obstacles_by_layer)
    bounds = _check_extent(source, obstacles, unit_name, warnings)
    _warn_far_markers(markers, bounds, warnings)
    return Layout(obstacles=obstacles, bounds=bounds, probes=markers.probes, docks=markers.docks,
                  units=unit_name, warnings=tuple(warnings), layers=layers,
                  obstacles_by_layer=obstacles_by_layer, source=source, integrity=integrity)


def _layer_infos(conv: Converter, counts: Mapping[str, Counter[str]],
                 obstacles_by_layer: Mapping[str, Polygon | MultiPolygon]) -> dict[str, LayerInfo]:
    layers: dict[str, LayerInfo] = {}
    for layer in sorted(set(counts) | set(obstacles_by_layer), key=str.upper):
        conv.role(layer)
        role, reason = conv.roles[layer]
        kind = conv.rules.kind_of(layer, reason) or obstacle_kind(layer)
        if layer not in counts:
            reason += " (entities only inside blocks)"
        layers[layer] = LayerInfo(layer, role, dict(sorted(counts.get(layer, {}).items())), reason, kind)
    return layers


def _warn_losses(conv: Converter, warnings: list[str]) -> None:
    """The conversion's losses also as warnings (the integrity record has them as damage)."""
    if conv.failed:
        count = len(conv.failed)
        warnings.append(f"skipped {count} entit{'y' if count == 1 else 'ies'} that could not be converted: "
                        + "; ".join(conv.failed[:5]) + (f"; and {count - 5} more" if count > 5 else ""))
    for name, failures in sorted(conv.block_failures.items()):
        if failures:
            warnings.append(f"block '{one_line(name)}': skipped {len(failures)} entit"
                            f"{'y' if len(failures) == 1 else 'ies'}: " + "; ".join(failures[:5]))
    if conv.skipped:
        kinds = ", ".join(f"{count} {one_line(kind)} on {one_line(layer)}"
                          for (layer, kind), count in sorted(conv.skipped.items()))
        warnings.append(f"unsupported entity types on obstacle layers were skipped: {kinds}")


def _no_geometry_message(source: str, layers: Mapping[str, LayerInfo], damage: list[str]) -> str:
    summary = ", ".join(f"{one_line(info.name)} ({info.role.value})" for info in layers.values()) or "none"
    return (f"{source}: no usable obstacle geometry (layers: {one_line(summary, limit=400)}); name the obstacle "
            f"layers with --obstacle-layers NAME (obstacle_layers=[...])"
            + (f"; note: {one_line(damage[0], limit=300)}" if damage else ""))


def _union(obstacles_by_layer: Mapping[str, Polygon | MultiPolygon]) -> Polygon | MultiPolygon:
    # each layer is unioned already; layers overlap each other (walls and columns), so no coverage attempt
    return fast_union(list(obstacles_by_layer.values()), try_coverage=False)


def _check_extent(source: str, obstacles: Polygon | MultiPolygon, unit_name: str,
                  warnings: list[str]) -> tuple[float, float, float, float]:
    minx, miny, maxx, maxy = (float(v) for v in obstacles.bounds)
    extent = max(maxx - minx, maxy - miny)
    if not math.isfinite(extent) or extent > MAX_EXTENT_M:
        raise CadImportError(
            f"{source}: the obstacles span {_extent_text(maxx - minx, maxy - miny)} m read in {_long(unit_name)} "
            f"(more than {MAX_EXTENT_M / 1000:g} km); check the drawing units{_unit_hint(obstacles, unit_name)}"
        )
    if extent < MIN_EXTENT_M:
        warnings.append(f"the obstacles span only {_extent_text(maxx - minx, maxy - miny)} m read in {_long(unit_name)}; "
                        f"check the drawing units{_unit_hint(obstacles, unit_name)} if this is not a tiny model")
    return minx, miny, maxx, maxy


_LONG_UNITS = LONG_UNITS  # the one table of unit names for sentences


def _long(unit_name: str) -> str:
    return _LONG_UNITS.get(unit_name, unit_name)


def _unit_hint(obstacles: Polygon | MultiPolygon, unit_name: str) -> str:
    """`` (pass --units m: 19.02 x 7.468 m)`` for the unit that makes the drawing building-sized, or ``""``."""
    from basis.units import unit_metres

    try:
        factor = unit_metres(unit_name)[1]
    except ConfigError:
        return " (pass --units)"
    minx, miny, maxx, maxy = (float(v) / factor for v in obstacles.bounds)
    unit, size = _plausible_unit(maxx - minx, maxy - miny)
    return " (pass --units)" if unit == unit_name else f" (pass --units {unit}: {size})"


def _warn_far_markers(markers: Markers, bounds: tuple[float, float, float, float], warnings: list[str]) -> None:
    minx, miny, maxx, maxy = bounds
    placed = [(f"probe {a}", p) for a, p in markers.probes.items()] + [(f"dock {n}", d[:2])
                                                                        for n, d in markers.docks.items()]
    far = [f"{one_line(what)} ({one_line(markers.handles.get(what, '?'))}) at ({x:.4g}, {y:.4g})"
           for what, (x, y) in placed if max(minx - x, x - maxx, miny - y, y - maxy) > MARKER_MARGIN_M]
    if far:
        warnings.append(f"{len(far)} probe(s)/dock(s) lie more than {MARKER_MARGIN_M:g} m outside the obstacle "
                        f"bounds: {blocks.handles_text(far)}")


# ---- modelspace --------------------------------------------------------------------------------------------------
_NO_EXTRUSION = (0.0, 0.0, 1.0)
_ORIGIN = (0.0, 0.0, 0.0)


def _plain_insert_row(attribs: dict[str, Any]) -> tuple[float, ...] | None:
    """``(x, y, z, xscale, yscale, zscale, rotation)`` of a plain INSERT (one copy, WCS extrusion), else None."""
    if attribs.get("row_count", 1) != 1 or attribs.get("column_count", 1) != 1:
        return None
    extrusion = attribs.get("extrusion", _NO_EXTRUSION)
    if not (extrusion[0] == 0.0 and extrusion[1] == 0.0 and extrusion[2] > 0.0):
        return None
    x, y, z = attribs.get("insert", _ORIGIN)
    return (x, y, z, attribs.get("xscale", 1.0), attribs.get("yscale", 1.0), attribs.get("zscale", 1.0),
            attribs.get("rotation", 0.0))


def _collect(conv: Converter, msp: "Modelspace") -> _Collected:
    """Count the modelspace entities per layer and type, and convert those on layers that matter.

    Plain INSERTs on obstacle layers are gathered per block and layer and placed in one vectorised batch.
    """
    found = _Collected()
    pieces: list[Piece] = []
    batches: dict[tuple[str, str], tuple[list[str], list[tuple[float, ...]]]] = {}
    role_of = conv.role
    for entity in msp:
        try:
            dxftype = entity.dxftype()
            layer = entity.dxf.layer
        except Exception as error:
            conv.failed.append(f"entity without type or layer: unreadable ({type(error).__name__}: "
                               f"{one_line(error, limit=120)})")
            continue
        layer_counts = found.counts.get(layer)
        if layer_counts is None:
            layer_counts = found.counts[layer] = Counter()
        layer_counts[dxftype] += 1
        role = role_of(layer)
        if dxftype != "INSERT" and (role is LayerRole.IGNORED or role is LayerRole.UNASSIGNED):
            continue  # an INSERT on an ignored layer still places its blocks' entities on their own layers
        if dxftype == "INSERT" and (role is LayerRole.PROBE or role is LayerRole.DOCK):
            attribs = entity.dxf.all_existing_dxf_attribs()
            row = _plain_insert_row(attribs)
            if row is not None and "name" in attribs and blocks.plain_marker(conv, entity, layer, attribs, row, pieces):
                continue
        elif dxftype == "INSERT" and role is LayerRole.OBSTACLE:
            attribs = entity.dxf.all_existing_dxf_attribs()
            row = _plain_insert_row(attribs)
            if row is not None and "name" in attribs:
                batch = batches.get((attribs["name"], layer))
                if batch is None:
                    batch = batches[(attribs["name"], layer)] = ([], [])
                batch[0].append(str(attribs.get("handle", "?")))
                batch[1].append(row)
                continue
        conv.convert(entity, layer, conv.tolerance, pieces, 0)
    for (name, layer), (handles, rows) in batches.items():
        try:
            blocks.insert_batch(conv, name, layer, handles, np.array(rows, dtype=float), conv.tolerance, pieces)
        except CadImportError:
            raise
        except Exception as error:
            conv.failed.append(f"{len(handles)} INSERTs of block '{one_line(name)}' on layer {one_line(layer)}: "
                               f"unreadable ({type(error).__name__}: {one_line(error, limit=120)})")
    for piece in pieces:
        found.by_layer.setdefault(piece.layer or "0", []).append(piece)
    return found


# ---- messages ----------------------------------------------------------------------------------------------------
def fold_repeats(lines: Iterable[str]) -> tuple[str, ...]:
    """Identical lines once, in first-seen order, a repeated one as ``"63 x LINE"``.

    Examples
    --------
    >>> fold_repeats(["recover: Removed undefined text style ROMANS"] * 3 + ["other"])
    ('3 x recover: Removed undefined text style ROMANS', 'other')
    """
    counts = Counter(lines)
    return tuple(line if count == 1 else f"{count} x {line}" for line, count in counts.items())


def _extent_text(width: float, height: float) -> str:
    return f"{width:.4g} x {height:.4g}"


def _piece_points(piece: Piece) -> list[np.ndarray[Any, Any]]:
    if piece.kind is PieceKind.POLY:
        return [ring[:, :2] for ring in piece.rings]
    if piece.kind is PieceKind.MARK and piece.mark is not None:
        return [piece.mark.point[None, :2]]
    if piece.kind is PieceKind.POINT:
        return [piece.data[None, :2]]
    return [piece.data.reshape(-1, 3)[:, :2]]


def _unitless_message(source: str, code: int, doc: "Drawing", rules: RoleRules) -> str:
    """The error text for a drawing without units, with the extent of everything drawn (in drawing units)."""
    extent, unit = "no geometry found to measure", "cm"
    try:
        measure = RoleRules(obstacle=("*",), ignore=rules.ignore)
        conv = Converter(doc=doc, rules=measure, tolerance=max(_header_extent(doc) / 1000.0, 1e-6), source=source)
        collected = _collect(conv, doc.modelspace())
        arrays = [a for pieces in collected.by_layer.values() for piece in pieces for a in _piece_points(piece)
                  if len(a)]
        if arrays:
            stacked = np.concatenate(arrays)
            finite = stacked[np.all(np.isfinite(stacked), axis=1)]
            if len(finite):
                span = finite.max(axis=0) - finite.min(axis=0)
                extent = f"extent {_extent_text(float(span[0]), float(span[1]))} drawing units"
                unit, size = _plausible_unit(float(span[0]), float(span[1]))
                extent += f"; pass --units {unit} ({size}"
                return (f"{source}: drawing has no units ($INSUNITS={code}), {extent}; other units: mm, cm, m, in, "
                        f"ft), or run firetwin setup on the drawing to store them")
    except Exception:  # the extent is a courtesy; the message stands without it
        pass
    return (f"{source}: drawing has no units ($INSUNITS={code}), {extent}; pass --units {unit} (or mm, m, in, ft), "
            f"or run firetwin setup on the drawing to store them")


def _plausible_unit(width: float, height: float) -> tuple[str, str]:
    """The unit that makes a ``width x height`` (drawing units) drawing building-sized, and its size in metres."""
    from basis.units import LENGTH_UNITS_M
    from cad_import.unit_guess import guess_units

    unit = guess_units(None, max(width, height)).units
    factor = LENGTH_UNITS_M[unit]
    return unit, f"{_extent_text(width * factor, height * factor)} m"


def _header_extent(doc: "Drawing") -> float:
    try:
        low, high = doc.header.get("$EXTMIN"), doc.header.get("$EXTMAX")
        span = max(float(high[0]) - float(low[0]), float(high[1]) - float(low[1]))
        return span if math.isfinite(span) and 0 < span < 1e12 else 1.0
    except Exception:
        return 1.0


def read_layers(
    path: str | os.PathLike[str],
    *,
    obstacle_layers: Patterns = None,
    ignore_layers: Patterns = None,
    probe_layers: Patterns = None,
    dock_layers: Patterns = None,
    layer_map: LayerMap | str | os.PathLike[str] | None = None,
    budgets: ImportBudgets | Mapping[str, float] | None = None,
) -> DrawingLayers:
    """List a drawing's layers, their top-level entity counts per type and the role each would get.

    Unlike :func:`load_layout` this needs no units and no obstacle geometry and applies no integrity gate: it is
    the tool for finding out which layers to pass as ``obstacle_layers`` (or to write into a layer map).

    Raises
    ------
    CadImportError
        For a missing, unreadable or non-DXF file, or bad role arguments. The message starts with the file path.
    """
    file_path = check_path(path)
    source = one_line(file_path, limit=300)
    try:
        limits = resolve_budgets(budgets)
        the_map = _layer_map(layer_map, limits)
    except CadImportError as error:
        raise CadImportError(f"{source}: {error}") from None
    rules = _rules(source, obstacle_layers=obstacle_layers, ignore_layers=ignore_layers, probe_layers=probe_layers,
                   dock_layers=dock_layers, layer_map=the_map, unassigned=Unassigned.ERROR)
    warnings: list[str] = []
    try:
        with captured_ezdxf_log(warnings) as log:
            read = read_document(file_path, max_bytes=limits.file_mb * 1e6, max_objects=limits.entities)
            read_log = log.drain()
            warnings.extend(read.damage + log_damage(read_log) + read_log + read.warnings)
            unit_name, _factor, _code = drawing_units(read.doc, None)
            layers = _listed_layers(read.doc, rules)
        unassigned = unassigned_layers(layers, {})
        if unassigned:
            warnings.append("layers without a role: " + ", ".join(unassigned)
                            + "; include them with --obstacle-layers NAME (obstacle_layers=[...])")
    except CadImportError:
        raise
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as error:  # no other exception type leaves the importer
        raise CadImportError(f"{source}: cannot read the drawing's layers ({type(error).__name__}: "
                             f"{one_line(error)})") from None
    return DrawingLayers(layers=layers, units=unit_name, warnings=fold_repeats(warnings), source=source)


def _listed_layers(doc: "Drawing", rules: RoleRules) -> dict[str, LayerInfo]:
    conv = Converter(doc=doc, rules=rules, tolerance=1.0, source="")
    counts: dict[str, Counter[str]] = {}
    for entity in doc.modelspace():
        try:
            layer = str(entity.dxf.get("layer", "0") or "0")
            kind = entity.dxftype()
        except Exception:  # a damaged entity: counted under its type only when readable
            continue
        counts.setdefault(layer, Counter())[kind] += 1
    layers: dict[str, LayerInfo] = {}
    for layer in sorted(counts, key=str.upper):
        conv.role(layer)
        role, reason = conv.roles[layer]
        layers[layer] = LayerInfo(layer, role, dict(sorted(counts[layer].items())), reason,
                                  rules.kind_of(layer, reason) or obstacle_kind(layer))
    return layers
