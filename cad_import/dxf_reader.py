"""Read a DXF drawing (text or binary, damaged ones through ``ezdxf.recover``) into a :class:`Layout`.

Pipeline: read the file (plain ASCII DXF with common entities through :mod:`cad_import.fast_dxf`, everything else
through ``ezdxf.readfile``, damaged files through ``ezdxf.recover``) -> give every layer a role (:mod:`cad_import.roles`) -> walk modelspace, expanding INSERT
and MINSERT block references with their full transform (blocks are flattened once per block and cached) -> turn
entities into closed rings, open polylines, ready polygons, probe and dock markers (3-D coordinates in drawing
units) -> per layer: nest closed rings by even-odd parity, buffer open curves into walls, repair and union ->
scale to metres. No ezdxf object leaves this module.
"""
from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from cad_import.errors import CadImportError
from cad_import.geometry import (
    INSUNITS,
    Coords,
    arc_segments,
    even_odd,
    fast_union,
    line_strings,
    nest_rings_2d,
    parse_unit,
    polygonal,
    ring_polygons,
)
from cad_import.layout import LayerInfo, LayerRole, Layout
from cad_import.roles import RoleRules

__all__ = ["load_layout"]

#: entity types that are never geometry (silently not drawn as obstacles)
_ANNOTATION = frozenset({
    "TEXT", "MTEXT", "ATTRIB", "ATTDEF", "DIMENSION", "ARC_DIMENSION", "LARGE_RADIAL_DIMENSION", "LEADER",
    "MLEADER", "MULTILEADER", "TOLERANCE", "VIEWPORT", "XLINE", "RAY", "IMAGE", "WIPEOUT", "UNDERLAY",
    "PDFUNDERLAY", "DWFUNDERLAY", "DGNUNDERLAY", "OLE2FRAME", "SEQEND", "VERTEX", "ACAD_TABLE", "HELIX",
})
#: extent limits in metres: above the maximum is an error, below the minimum a warning
MAX_EXTENT_M = 10_000.0
MIN_EXTENT_M = 1.0
#: coordinates farther than this from the origin (metres) are absurd: the entity is dropped with a warning
#: (10^4 times the largest accepted extent; georeferenced drawings stay far below it)
MAX_COORDINATE_M = 1e4 * MAX_EXTENT_M
#: most chords one circle or arc is flattened into
MAX_CURVE_SEGMENTS = 4096
#: most pieces (entity copies) block expansion may produce; a drawing above it is rejected
MAX_PIECES = 1_000_000
#: probes and docks farther than this (metres) outside the obstacle bounds get a warning
MARKER_MARGIN_M = 10.0
#: curves are flattened to at least this fraction of their own size (bounds the chord count of huge curves)
_RELATIVE_TOLERANCE = 1e-6
_ADDRESS_TAGS = ("ADDRESS", "ADDR", "CODE", "ID", "NAME")


def _real(entity: Any) -> Any:
    """The ezdxf entity behind a fast-reader entity (ezdxf helpers such as make_path need the real one)."""
    build = getattr(type(entity), "real", None)
    return build(entity) if build is not None else entity
_MAX_BLOCK_DEPTH = 64


# --------------------------------------------------------------------------------------------------------------
# pieces: what one entity contributes, in local (block or world) coordinates, drawing units, 3-D
# --------------------------------------------------------------------------------------------------------------
RING, LINE, POLY, MARK, POINT = range(5)


@dataclass(slots=True)
class _Piece:
    layer: str | None  # None: drawn on layer "0" inside a block, inherits the INSERT's layer
    kind: int
    data: Any  # RING/LINE: (n, 3) array; POLY: list of (n, 3) arrays [shell, holes...]; MARK: _Mark; POINT: (3,)
    handle: str  # for a batch: "" (the handles are in ``handles``)
    dxftype: str
    handles: list[str] | None = None  # a batch of RING/LINE pieces: data is (k, n, 3), one handle per copy
    width: float = 0.0  # LINE: the drawn width (LWPOLYLINE constant width), drawing units; 0: the default wall width


class _Skip(Exception):
    """One entity cannot be used (non-finite or absurd values); the message says why."""


@dataclass(slots=True)
class _Mark:
    point: Coords  # (3,) insertion point
    xdir: Coords  # (3,) the block's +x axis after the transform
    attribs: list[tuple[str, str]]
    block: str


def _transform(piece: _Piece, rot: Coords, shift: Coords, layer: str | None, handle: str) -> _Piece:
    kind = piece.kind
    if piece.handles is not None:  # a batch: (k, n, 3)
        return _Piece(layer, kind, piece.data @ rot + shift, "", piece.dxftype,
                      [f"{handle}/{h}" for h in piece.handles])
    if kind == RING or kind == LINE:
        data: Any = piece.data @ rot + shift
        if piece.width:
            width = piece.width * math.sqrt(abs(float(np.linalg.det(rot[:2, :2]))))
            return _Piece(layer, kind, data, f"{handle}/{piece.handle}", piece.dxftype, None, width)
    elif kind == POLY:
        data = [ring @ rot + shift for ring in piece.data]
    elif kind == POINT:
        data = piece.data @ rot + shift
    else:
        mark = piece.data
        data = _Mark(mark.point @ rot + shift, mark.xdir @ rot, mark.attribs, mark.block)
    return _Piece(layer, kind, data, f"{handle}/{piece.handle}", piece.dxftype)


def _insert_matrix(dxf: Any, base_point: Coords) -> Coords:
    """The 4x4 row-vector matrix block coordinates -> container coordinates of a single INSERT."""
    extrusion = dxf.extrusion
    if not (abs(extrusion[0]) < 1e-12 and abs(extrusion[1]) < 1e-12 and extrusion[2] > 0):
        from ezdxf.math import Matrix44, OCS

        sx, sy, sz = float(dxf.xscale), float(dxf.yscale), float(dxf.zscale)
        ocs = OCS(extrusion)
        matrix = Matrix44.chain(
            Matrix44.translate(-base_point[0], -base_point[1], -base_point[2]),
            Matrix44.scale(sx, sy, sz),
            Matrix44.z_rotate(math.radians(float(dxf.rotation))),
            Matrix44.ucs(ocs.ux, ocs.uy, ocs.uz),
            Matrix44.translate(*ocs.to_wcs(dxf.insert)),
        )
        return np.array(list(matrix.rows()), dtype=float)
    sx, sy, sz = float(dxf.xscale), float(dxf.yscale), float(dxf.zscale)
    angle = math.radians(float(dxf.rotation))
    cos, sin = math.cos(angle), math.sin(angle)
    rot = np.array(((cos * sx, sin * sx, 0.0), (-sin * sy, cos * sy, 0.0), (0.0, 0.0, sz)))
    insert = np.array(tuple(dxf.insert), dtype=float)
    matrix = np.zeros((4, 4))
    matrix[:3, :3] = rot
    matrix[3, :3] = insert - base_point @ rot
    matrix[3, 3] = 1.0
    return matrix


def _ocs_axes(extrusion: Any) -> Coords | None:
    """The 3x3 OCS->WCS matrix (rows ux, uy, uz) for an extrusion, or None for the WCS z axis."""
    ex = tuple(extrusion)
    if abs(ex[0]) < 1e-12 and abs(ex[1]) < 1e-12 and ex[2] > 0:
        return None
    from ezdxf.math import OCS

    ocs = OCS(extrusion)
    return np.array([tuple(ocs.ux), tuple(ocs.uy), tuple(ocs.uz)], dtype=float)


def _to_wcs(points: Coords, axes: Coords | None) -> Coords:
    return points if axes is None else points @ axes


def _with_z(xy: Coords, z: float) -> Coords:
    return np.column_stack((xy[:, 0], xy[:, 1], np.full(len(xy), z)))


def _path_points(path: Any, tolerance: float) -> Coords:
    points = list(path.flattening(tolerance, segments=4))
    if not points:
        return np.empty((0, 3))
    return np.array(points, dtype=float).reshape(-1, 3)


def _is_closed_chain(points: Coords, scale: float) -> bool:
    return len(points) >= 4 and bool(np.allclose(points[0], points[-1], rtol=0.0, atol=1e-9 * max(1.0, scale)))


def _curve_piece(points: Coords, closed: bool) -> tuple[int, Coords] | None:
    if len(points) < 2:
        return None
    if closed or _is_closed_chain(points, float(np.abs(points).max())):
        return RING, points
    return LINE, points


# --------------------------------------------------------------------------------------------------------------
# the reader
# --------------------------------------------------------------------------------------------------------------
@dataclass
class _Reader:
    doc: Any
    rules: RoleRules
    tolerance: float  # chord tolerance, drawing units
    source: str
    warnings: list[str] = field(default_factory=list)
    roles: dict[str, tuple[LayerRole, str]] = field(default_factory=dict)
    block_cache: dict[tuple[str, float], list[_Piece]] = field(default_factory=dict)
    skipped: Counter = field(default_factory=Counter)  # (layer, dxftype) -> count of unsupported entities
    failed: list[str] = field(default_factory=list)
    active_blocks: set[str] = field(default_factory=set)
    blocks: dict[str, Any] = field(default_factory=dict)
    base_points: dict[str, Coords] = field(default_factory=dict)
    factor: float = 1.0  # metres per drawing unit (1 when unknown)
    notes: list[str] = field(default_factory=list)  # warnings found while converting
    expanded: int = 0  # pieces produced by block expansion so far
    block_sizes: dict[tuple[str, float], int] = field(default_factory=dict)

    # ---- sanity of values ---------------------------------------------------------------------------------------
    def bounded(self, points: Any) -> float:
        """Raise :class:`_Skip` unless all coordinates are finite and within :data:`MAX_COORDINATE_M`; the span."""
        array = np.asarray(points, dtype=float)
        if array.size == 0:
            return 0.0
        limit = MAX_COORDINATE_M / self.factor
        magnitude = np.abs(array)
        if not bool(np.all(magnitude <= limit)):  # NaN compares False
            if not bool(np.all(np.isfinite(array))):
                raise _Skip("non-finite coordinates; skipped")
            raise _Skip(f"coordinates beyond {MAX_COORDINATE_M:g} m from the origin; skipped")
        flat = array.reshape(-1, array.shape[-1])
        return float((flat.max(axis=0) - flat.min(axis=0)).max())

    def flatten(self, path: Any, tol: float) -> Coords:
        """An ezdxf path flattened, after checking its control vertices (huge curves get a coarser tolerance)."""
        vertices = path.control_vertices()
        span = self.bounded([tuple(v) for v in vertices])
        return _path_points(path, max(tol, span * _RELATIVE_TOLERANCE))

    def count_pieces(self, count: int, handle: str, name: str) -> None:
        self.expanded += count
        if self.expanded > MAX_PIECES:
            raise CadImportError(
                f"{self.source}: INSERT {handle} of block {name!r} expands to {count} pieces, more than "
                f"{MAX_PIECES} pieces in all ({self.expanded}); the drawing's block references nest too many copies"
            )

    def block(self, name: str) -> Any:
        """The block definition called ``name`` (looked up once), or ``None`` when the drawing lacks it."""
        block = self.blocks.get(name, False)
        if block is False:
            block = self.doc.blocks.get(name)
            self.blocks[name] = block
        return block

    # ---- layers -----------------------------------------------------------------------------------------------
    def role(self, layer: str) -> LayerRole:
        cached = self.roles.get(layer)
        if cached is None:
            frozen = off = False
            try:
                table_entry = self.doc.layers.get(layer)
                if table_entry is not None:
                    frozen, off = bool(table_entry.is_frozen()), bool(table_entry.is_off())
            except Exception:  # a damaged layer table entry: treat the layer as visible
                pass
            cached = self.rules.role_of(layer, frozen=frozen, off=off)
            self.roles[layer] = cached
        return cached[0]

    def needed(self, kind: int, layer: str | None) -> bool:
        """Whether a piece of this kind on this layer (None: inherits) contributes anything."""
        if layer is None:
            return True
        role = self.role(layer)
        if kind == MARK:
            return role is LayerRole.PROBE or role is LayerRole.DOCK
        if kind == POINT:
            return role is LayerRole.PROBE
        return role is LayerRole.OBSTACLE

    def wanted(self, layer: str | None) -> bool:
        """Whether pieces on this (explicit) layer can matter; None (inherits) always can."""
        return layer is None or self.role(layer) in (LayerRole.OBSTACLE, LayerRole.PROBE, LayerRole.DOCK)

    # ---- entities ---------------------------------------------------------------------------------------------
    def convert(self, entity: Any, layer: str | None, tolerance: float, out: list[_Piece], depth: int) -> None:
        """Append the pieces of one entity (in its container's coordinates) to ``out``; never raises."""
        try:
            self._convert(entity, layer, tolerance, out, depth)
        except CadImportError:
            raise
        except _Skip as skip:
            try:
                handle, dxftype = entity.dxf.handle, entity.dxftype()
            except Exception:
                handle, dxftype = "?", "?"
            self.failed.append(f"{dxftype} {handle} on layer {layer or '0'}: {skip}")
        except Exception as error:  # an ezdxf or geometry failure on one entity: skip it, say so
            try:
                handle, dxftype = entity.dxf.handle, entity.dxftype()
            except Exception:
                handle, dxftype = "?", "?"
            self.failed.append(f"{dxftype} {handle} on layer {layer or '0'}: {type(error).__name__}: {error}")

    def _convert(self, entity: Any, layer: str | None, tol: float, out: list[_Piece], depth: int) -> None:
        dxftype = entity.dxftype()
        if dxftype in _ANNOTATION:
            return
        if dxftype == "INSERT":
            self._insert(entity, layer, tol, out, depth)
            return
        role = LayerRole.OBSTACLE if layer is None else self.role(layer)
        if dxftype == "POINT":
            if layer is None or role is LayerRole.PROBE:
                loc = np.array(tuple(entity.dxf.location), dtype=float)
                out.append(_Piece(layer, POINT, loc, entity.dxf.handle, dxftype))
            return
        if layer is not None and role is not LayerRole.OBSTACLE:
            return
        handle = entity.dxf.handle
        dxf = entity.dxf
        if dxftype == "LINE":
            points = np.array((tuple(dxf.start), tuple(dxf.end)), dtype=float)
            out.append(_Piece(layer, LINE, points, handle, dxftype))
        elif dxftype == "LWPOLYLINE":
            values = entity.lwpoints.values.reshape(-1, 5)
            if len(values) == 0:
                return
            closed = bool(entity.closed)
            self.bounded(values[:, :2])
            if np.any(values[:, 4] != 0.0):
                from ezdxf import path as ezpath

                points = self.flatten(ezpath.make_path(_real(entity)), tol)
            else:
                points = _to_wcs(_with_z(values[:, :2], float(dxf.elevation)), _ocs_axes(dxf.extrusion))
            width = float(dxf.get("const_width", 0.0) or 0.0)
            if not (math.isfinite(width) and width >= 0.0):
                raise _Skip(f"constant width {width!r} is not a finite length >= 0; skipped")
            piece = _curve_piece(points, closed and len(values) >= 2)
            if piece is not None:
                if piece[0] == LINE or not width:
                    out.append(_Piece(layer, piece[0], piece[1], handle, dxftype, None, width))
                else:  # a closed wide polyline: the polygon and its outline drawn with the width
                    out.append(_Piece(layer, RING, piece[1], handle, dxftype))
                    outline = piece[1] if _is_closed_chain(piece[1], 1.0) else np.vstack((piece[1], piece[1][:1]))
                    out.append(_Piece(layer, LINE, outline, handle, dxftype, None, width))
        elif dxftype == "CIRCLE" or dxftype == "ARC":
            center = tuple(dxf.center)
            radius = float(dxf.radius)
            if not (math.isfinite(radius) and radius > 0.0):
                raise _Skip(f"radius {radius!r} is not a positive finite length; skipped")
            self.bounded([(center[0] - radius, center[1] - radius, center[2]),
                          (center[0] + radius, center[1] + radius, center[2])])
            if dxftype == "CIRCLE":
                start, span = 0.0, 2.0 * math.pi
            else:
                start = math.radians(float(dxf.start_angle))
                span = math.radians((float(dxf.end_angle) - float(dxf.start_angle)) % 360.0) or 2.0 * math.pi
                if not math.isfinite(start + span):
                    raise _Skip("non-finite start or end angle; skipped")
            count = arc_segments(radius, span, tol, max_segments=MAX_CURVE_SEGMENTS)
            angles = start + np.linspace(0.0, span, count + 1)
            # vertices on a slightly larger circle so that the chords touch the true curve from outside: the
            # flattened obstacle covers the drawn one (never smaller than drawn)
            outer = radius / math.cos(span / count / 2.0)
            xy = np.column_stack((center[0] + outer * np.cos(angles), center[1] + outer * np.sin(angles)))
            points = _to_wcs(_with_z(xy, center[2]), _ocs_axes(dxf.extrusion))
            out.append(_Piece(layer, RING if dxftype == "CIRCLE" else LINE, points, handle, dxftype))
        elif dxftype in ("ELLIPSE", "SPLINE"):
            if dxftype == "SPLINE":  # evaluate the B-spline itself (ezdxf's cubic path of low degrees wobbles)
                tool = _real(entity).construction_tool()
                span = self.bounded([tuple(v) for v in tool.control_points])
                points = np.array([tuple(v) for v in tool.flattening(max(tol, span * _RELATIVE_TOLERANCE),
                                                                     segments=4)],
                                  dtype=float).reshape(-1, 3)
            else:
                from ezdxf import path as ezpath

                points = self.flatten(ezpath.make_path(_real(entity)), tol)
            if dxftype == "ELLIPSE":
                span = (float(dxf.end_param) - float(dxf.start_param)) % (2.0 * math.pi)
                closed = span < 1e-9 or abs(span - 2.0 * math.pi) < 1e-9
            else:
                closed = bool(entity.closed)
            piece = _curve_piece(points, closed)
            if piece is not None:
                out.append(_Piece(layer, piece[0], piece[1], handle, dxftype))
        elif dxftype == "POLYLINE":
            if entity.is_2d_polyline or entity.is_3d_polyline:
                from ezdxf import path as ezpath

                points = self.flatten(ezpath.make_path(_real(entity)), tol)
                piece = _curve_piece(points, bool(entity.is_closed) and len(points) >= 3)
                if piece is not None:
                    out.append(_Piece(layer, piece[0], piece[1], handle, dxftype))
            else:  # polyface or polygon mesh: its faces
                for face in entity.virtual_entities():
                    self._face(face, layer, f"{handle}", out)
        elif dxftype in ("SOLID", "TRACE", "3DFACE"):
            self._face(entity, layer, handle, out)
        elif dxftype in ("HATCH", "MPOLYGON"):
            self._hatch(entity, layer, tol, out)
        else:
            self.skipped[(layer or "0", dxftype)] += 1

    def _face(self, entity: Any, layer: str | None, handle: str, out: list[_Piece]) -> None:
        dxftype = entity.dxftype()
        if dxftype == "3DFACE":
            dxf = entity.dxf
            vertices = [tuple(dxf.vtx0), tuple(dxf.vtx1), tuple(dxf.vtx2), tuple(dxf.vtx3)]
            if vertices[3] == vertices[2]:
                vertices.pop()
        else:
            vertices = [tuple(v) for v in entity.wcs_vertices()]
        array = np.array(vertices, dtype=float)
        self.bounded(array)
        out.append(_Piece(layer, POLY, [array], handle, dxftype))

    def _hatch(self, entity: Any, layer: str | None, tol: float, out: list[_Piece]) -> None:
        from ezdxf import path as ezpath

        dxf = entity.dxf
        elevation = tuple(dxf.elevation)[2] if dxf.hasattr("elevation") else 0.0
        rings = []
        for boundary in entity.paths:
            points = self.flatten(ezpath.from_hatch_boundary_path(boundary), tol)
            rings.append(points[:, :2] if len(points) else np.empty((0, 2)))
        style = int(dxf.get("hatch_style", 0)) if dxf.hasattr("hatch_style") else 0
        max_depth = {1: 1, 2: 0}.get(style)
        axes = _ocs_axes(dxf.extrusion)
        for group in nest_rings_2d(rings, max_depth=max_depth):
            out.append(_Piece(layer, POLY, [_to_wcs(_with_z(rings[i], elevation), axes) for i in group],
                              dxf.handle, entity.dxftype()))

    def _insert(self, entity: Any, layer: str | None, tol: float, out: list[_Piece], depth: int) -> None:
        if layer is not None and self.role(layer) is LayerRole.IGNORED:
            return  # a frozen/off/ignored block reference hides the whole block
        dxf = entity.dxf
        name = dxf.name
        handle = dxf.handle
        block = self.block(name)
        if block is None:
            self.failed.append(f"INSERT {handle} on layer {layer or '0'}: block {name!r} is not defined")
            return
        needs_mark = layer is None or self.role(layer) in (LayerRole.PROBE, LayerRole.DOCK)
        attribs = [(str(a.dxf.tag), str(a.dxf.text)) for a in entity.attribs] if needs_mark else []
        base_point = self.base_points.get(name)
        if base_point is None:
            base_point = np.array(tuple(block.block.dxf.base_point), dtype=float)
            self.base_points[name] = base_point
        matrices = self.copy_matrices(dxf, base_point, handle, layer)
        if matrices is None:
            return
        for matrix in matrices:
            rot, shift = matrix[:3, :3], matrix[3, :3]
            if needs_mark:
                mark = _Mark(base_point @ rot + shift, rot[0].copy(), attribs, name)
                out.append(_Piece(layer, MARK, mark, handle, "INSERT"))
            scale = max(math.sqrt(float(rot[0] @ rot[0])), math.sqrt(float(rot[1] @ rot[1])), 1e-12)
            block_tol = tol if scale <= 1.0 else tol / 2.0 ** math.ceil(math.log2(scale))
            block_pieces = self.block_pieces(name, block, block_tol, depth + 1)
            size = self.block_sizes.get((name, block_tol))
            if size is None:
                size = self.block_sizes[(name, block_tol)] = sum(1 if p.handles is None else len(p.handles)
                                                                 for p in block_pieces)
            self.count_pieces(max(1, size), handle, name)
            for piece in block_pieces:
                effective = layer if piece.layer is None else piece.layer
                if self.needed(piece.kind, effective):
                    out.append(_transform(piece, rot, shift, effective, handle))

    def copy_matrices(self, dxf: Any, base_point: Coords, handle: str, layer: str | None) -> list[Coords] | None:
        """The 4x4 matrices of the copies of an INSERT (several for a MINSERT grid); None when unusable.

        MINSERT follows ezdxf: a zero spacing collapses its direction to one copy; a row or column count below 1
        is taken as 1 (with a warning).
        """
        rows, cols = int(dxf.get("row_count", 1)), int(dxf.get("column_count", 1))
        row_spacing, col_spacing = float(dxf.get("row_spacing", 0.0)), float(dxf.get("column_spacing", 0.0))
        if rows < 1 or cols < 1:
            self.notes.append(f"MINSERT {handle} on layer {layer or '0'}: {rows} row(s) x {cols} column(s) read as "
                              f"{max(1, rows)} x {max(1, cols)} (counts below 1 are taken as 1)")
        rows = max(1, rows) if row_spacing != 0.0 else 1
        cols = max(1, cols) if col_spacing != 0.0 else 1
        if rows * cols > MAX_PIECES:
            raise CadImportError(f"{self.source}: MINSERT {handle} has {rows} x {cols} = {rows * cols} copies, more "
                                 f"than {MAX_PIECES}")
        matrix = _insert_matrix(dxf, base_point)
        if not bool(np.all(np.isfinite(matrix))):
            self.failed.append(f"INSERT {handle} on layer {layer or '0'}: non-finite insertion point, scale or "
                               f"rotation; skipped")
            return None
        if rows * cols == 1:
            return [matrix]
        angle = math.radians(float(dxf.rotation))
        grid_x = (np.arange(cols, dtype=float) * col_spacing)[None, :].repeat(rows, 0).ravel()
        grid_y = (np.arange(rows, dtype=float) * row_spacing)[:, None].repeat(cols, 1).ravel()
        offsets = np.column_stack((grid_x * math.cos(angle) - grid_y * math.sin(angle),
                                   grid_x * math.sin(angle) + grid_y * math.cos(angle), np.zeros(len(grid_x))))
        offsets = _to_wcs(offsets, _ocs_axes(dxf.extrusion))  # the grid lies in the INSERT's OCS
        if not bool(np.all(np.isfinite(offsets))):
            self.failed.append(f"MINSERT {handle} on layer {layer or '0'}: non-finite row or column spacing; skipped")
            return None
        matrices = np.repeat(matrix[None], len(offsets), axis=0)
        matrices[:, 3, :3] += offsets
        return list(matrices)

    def insert_batch(self, name: str, layer: str, handles: list[str], values: Coords, tol: float,
                     out: list[_Piece]) -> None:
        """Expand many plain top-level INSERTs of one block at once (no extrusion, single insert, no attribs needed).

        ``values`` is ``(k, 7)``: insert x, y, z, xscale, yscale, zscale, rotation in degrees.
        """
        block = self.block(name)
        if block is None:
            self.failed.append(f"INSERT {_handles_text(handles)} on layer {layer}: block {name!r} is not defined")
            return
        base_point = self.base_points.get(name)
        if base_point is None:
            base_point = np.array(tuple(block.block.dxf.base_point), dtype=float)
            self.base_points[name] = base_point
        finite = np.all(np.isfinite(values), axis=1)
        if not bool(np.all(finite)):
            for index in np.flatnonzero(~finite).tolist():
                self.failed.append(f"INSERT {handles[index]} on layer {layer}: non-finite insertion point, scale or "
                                   f"rotation; skipped")
            handles = [h for h, ok in zip(handles, finite.tolist()) if ok]
            values = values[finite]
            if not len(values):
                return
        angle = np.radians(values[:, 6])
        cos, sin = np.cos(angle), np.sin(angle)
        sx, sy, sz = values[:, 3], values[:, 4], values[:, 5]
        rot = np.zeros((len(values), 3, 3))
        rot[:, 0, 0], rot[:, 0, 1] = cos * sx, sin * sx
        rot[:, 1, 0], rot[:, 1, 1] = -sin * sy, cos * sy
        rot[:, 2, 2] = sz
        shift = values[:, :3] - np.einsum("j,kji->ki", base_point, rot)
        scale = np.maximum(np.maximum(np.abs(sx), np.abs(sy)), 1e-12)
        level = np.where(scale <= 1.0, 0, np.ceil(np.log2(scale))).astype(int)
        for group_level in np.unique(level).tolist():
            chosen = np.flatnonzero(level == group_level)
            block_tol = tol / 2.0 ** group_level
            group_rot, group_shift = rot[chosen], shift[chosen]
            group_handles = [handles[i] for i in chosen.tolist()]
            block_pieces = self.block_pieces(name, block, block_tol, 1)
            self.count_pieces(len(chosen) * max(1, sum(1 if p.handles is None else len(p.handles)
                                                       for p in block_pieces)), group_handles[0], name)
            for piece in block_pieces:
                effective = layer if piece.layer is None else piece.layer
                if not self.needed(piece.kind, effective):
                    continue
                if piece.kind in (RING, LINE) and piece.handles is None and not piece.width:
                    data = np.einsum("nj,kji->kni", piece.data, group_rot) + group_shift[:, None, :]
                    out.append(_Piece(effective, piece.kind, data, "", piece.dxftype,
                                      [f"{h}/{piece.handle}" for h in group_handles]))
                else:
                    for index, handle in enumerate(group_handles):
                        out.append(_transform(piece, group_rot[index], group_shift[index], effective, handle))

    def block_pieces(self, name: str, block: Any, tol: float, depth: int) -> list[_Piece]:
        """The pieces of block ``name`` in block coordinates (layer None = inherits), flattened to ``tol``; cached."""
        key = (name, tol)
        cached = self.block_cache.get(key)
        if cached is not None:
            return cached
        if name in self.active_blocks or depth > _MAX_BLOCK_DEPTH:
            self.failed.append(f"block {name!r} references itself (or nests deeper than {_MAX_BLOCK_DEPTH}); skipped")
            return []
        self.active_blocks.add(name)
        pieces: list[_Piece] = []
        try:
            for entity in block:
                try:
                    raw_layer = str(entity.dxf.layer)
                except Exception:
                    raw_layer = "0"
                inner_layer = None if raw_layer == "0" else raw_layer
                if inner_layer is not None and not self.wanted(inner_layer) and entity.dxftype() != "INSERT":
                    continue
                self.convert(entity, inner_layer, tol, pieces, depth)
        finally:
            self.active_blocks.discard(name)
        self.block_cache[key] = pieces
        return pieces


# --------------------------------------------------------------------------------------------------------------
# reading the file
# --------------------------------------------------------------------------------------------------------------
#: file signatures of raster images (read them with ``cad_import.load_image`` instead)
_IMAGE_MAGIC = ((b"\x89PNG", "PNG"), (b"\xff\xd8\xff", "JPEG"), (b"BM", "BMP"), (b"GIF8", "GIF"))


def _salvage_truncated(data: bytes) -> tuple[bytes, int] | None:
    """An ASCII DXF cut short, closed again: the text up to the last complete entity plus ENDBLK/ENDSEC/EOF.

    Returns the repaired bytes and the number of complete ENTITIES-section entities kept, or None when the file
    is not a truncated ASCII DXF (it has an EOF, is binary, or its tags are garbage before the cut).
    """
    if data.startswith(b"AutoCAD Binary DXF"):
        return None
    lines = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").split(b"\n")
    last_zero = None  # line index of the last structure tag (group code 0)
    section = block = None
    section_at_zero = block_at_zero = None
    entities = 0
    entities_at_zero = 0
    for index in range(0, len(lines) - 1, 2):
        try:
            code = int(lines[index])
        except ValueError:
            break
        if code != 0:
            continue
        value = lines[index + 1].strip()
        if value == b"EOF":
            return None  # complete: not truncated
        last_zero, section_at_zero, block_at_zero, entities_at_zero = index, section, block, entities
        if value == b"SECTION":
            section = "?"
            if index + 3 < len(lines):
                section = lines[index + 3].strip().decode("ascii", "replace")
        elif value == b"ENDSEC":
            section = None
        elif value == b"BLOCK":
            block = True
        elif value == b"ENDBLK":
            block = None
        elif section == "ENTITIES":
            entities += 1
    if last_zero is None or section_at_zero is None:
        return None
    # the entity starting at the last structure tag may be cut: drop it; close what is open
    entities_kept = max(0, entities_at_zero)
    tail = []
    if block_at_zero and section_at_zero == "BLOCKS":
        tail.append(b"0\nENDBLK")
    tail.append(b"0\nENDSEC\n0\nEOF\n")
    return b"\n".join(lines[:last_zero] + tail), entities_kept


def _read_document(path: Path, warnings: list[str]) -> tuple[Any, str | None]:
    """The document and, when it had to be repaired (ezdxf.recover, truncation), a note saying so."""
    import ezdxf
    from ezdxf import recover

    if not path.exists():
        raise CadImportError(f"{path}: no such file")
    if path.is_dir():
        raise CadImportError(f"{path}: is a directory, not a DXF file")
    try:
        size = path.stat().st_size
        with path.open("rb") as handle:
            head = handle.read(64)
    except OSError as error:
        raise CadImportError(f"{path}: cannot be read ({error.strerror or error})") from None
    if size == 0:
        raise CadImportError(f"{path}: the file is empty, not a DXF drawing")
    image = next((kind for magic, kind in _IMAGE_MAGIC if head.startswith(magic)), None)
    if image is not None:
        raise CadImportError(f"{path}: this is not a DXF file (looks like a {image} image); to import it as a raster "
                             f"floor plan use load_image(path, width_m=...) or `firetwin import FILE --image-width LEN`")
    if head.startswith((b"%PDF", b"PK\x03\x04")):
        raise CadImportError(f"{path}: this is not a DXF file (looks like a PDF or archive)")
    if head.startswith(b"AC10") and b"\n" not in head[:8]:
        raise CadImportError(f"{path}: this is a DWG file; export it as DXF from your CAD program first")
    from cad_import.fast_dxf import read_fast

    fast = read_fast(path)  # plain, well-formed ASCII DXF with common entities only; else None
    if fast is not None:
        return fast, None
    try:
        return ezdxf.readfile(str(path)), None
    except Exception as error:  # damaged: try the recover loader before giving up
        first_error = f"{type(error).__name__}: {error}"
    salvage = None
    try:
        salvage = _salvage_truncated(path.read_bytes())
    except (OSError, MemoryError):
        pass
    doc = auditor = None
    note = f"damaged DXF ({first_error}); loaded with ezdxf.recover"
    if salvage is not None:  # cut short: read what is there, closed again
        import io

        try:
            doc, auditor = recover.read(io.BytesIO(salvage[0]))
            note = (f"damaged DXF ({first_error}); file truncated: read {salvage[1]} entities before the cut, "
                    f"loaded with ezdxf.recover")
        except Exception:
            doc = None
    if doc is None:
        try:
            doc, auditor = recover.readfile(str(path))
        except Exception as error:
            raise CadImportError(
                f"{path}: not a readable DXF file ({first_error}; ezdxf.recover also failed: {type(error).__name__}: "
                f"{error})"
            ) from None
    warnings.append(note)
    for entry in list(getattr(auditor, "fixes", [])) + list(getattr(auditor, "errors", [])):
        message = getattr(entry, "message", str(entry))
        warnings.append(f"recover: {message}")
    return doc, note


def _drawing_units(doc: Any, units: str | None) -> tuple[str | None, float | None, int]:
    """Unit name, metres per drawing unit (None when unknown) and the $INSUNITS code."""
    try:
        code = int(doc.header.get("$INSUNITS", 0) or 0)
    except (TypeError, ValueError):
        code = 0
    if units is not None:
        name, factor = parse_unit(units)
        return name, factor, code
    if code in INSUNITS:
        name, factor = INSUNITS[code]
        return name, factor, code
    return None, None, code


def _extent_text(width: float, height: float) -> str:
    return f"{width:.4g} x {height:.4g}"


# --------------------------------------------------------------------------------------------------------------
# assembly: pieces -> per-layer polygons
# --------------------------------------------------------------------------------------------------------------
def _handles_text(handles: list[str], limit: int = 5) -> str:
    shown = ", ".join(handles[:limit])
    return shown + (f" and {len(handles) - limit} more" if len(handles) > limit else "")


def _assemble_layer(
    layer: str, pieces: list[_Piece], factor: float, line_width_m: float, warnings: list[str]
) -> Polygon | MultiPolygon:
    rings, ring_handles, lines, line_handles, polys, poly_handles = [], [], [], [], [], []
    line_widths: list[float] = []
    zero_area: list[str] = []
    absurd: list[str] = []  # non-finite or beyond MAX_COORDINATE_M
    duplicates = 0  # exact copies (e.g. coincident block references) are taken once
    seen: set[tuple[int, bytes, float]] = set()
    ring_batches: list[tuple[Any, list[str]]] = []
    line_batches: list[tuple[Any, list[str]]] = []

    def fresh(kind: int, coords: Coords, width: float = 0.0) -> bool:
        """False for an exact copy of a shape already taken (same kind, coordinates and width)."""
        nonlocal duplicates
        key = (kind, coords.tobytes(), width)
        if key in seen:
            duplicates += 1
            return False
        seen.add(key)
        return True

    for piece in pieces:
        if piece.handles is not None:
            names = [f"{piece.dxftype} {h}" for h in piece.handles]
            if piece.data.shape[1] < (3 if piece.kind == RING else 2):
                zero_area.extend(names)
                continue
            data = piece.data[:, :, :2] * factor
            sane = np.all(np.abs(data) <= MAX_COORDINATE_M, axis=(1, 2))
            if not bool(np.all(sane)):
                absurd.extend(name for name, ok in zip(names, sane.tolist()) if not ok)
                data, names = data[sane], [name for name, ok in zip(names, sane.tolist()) if ok]
            if len(data) > 1:  # exact copies (coincident block references) only once
                _, first = np.unique(data.reshape(len(data), -1), axis=0, return_index=True)
                if len(first) < len(data):
                    first.sort()
                    duplicates += len(data) - len(first)
                    data, names = data[first], [names[i] for i in first.tolist()]
            if len(data) == 1:  # a lone copy joins the single pieces (and their duplicate check)
                if piece.kind == RING and fresh(RING, data[0]):
                    rings.append(data[0])
                    ring_handles.append(names[0])
                elif piece.kind == LINE and fresh(LINE, data[0]):
                    lines.append(data[0])
                    line_handles.append(names[0])
                    line_widths.append(0.0)
            elif len(data):
                target = ring_batches if piece.kind == RING else line_batches
                target.append((data, names))
            continue
        name = f"{piece.dxftype} {piece.handle}"
        if piece.kind == POLY:
            scaled = [ring[:, :2] * factor for ring in piece.data]
            if not all(bool(np.all(np.abs(ring) <= MAX_COORDINATE_M)) for ring in scaled):
                absurd.append(name)
                continue
            shell, *holes = scaled
            if len(shell) < 3:
                zero_area.append(name)
                continue
            if not fresh(POLY, np.concatenate(scaled)):
                continue
            polys.append(Polygon(shell, [h for h in holes if len(h) >= 3]))
            poly_handles.append(name)
            continue
        if piece.kind not in (RING, LINE):
            continue
        coords = piece.data[:, :2] * factor
        if not bool(np.all(np.abs(coords) <= MAX_COORDINATE_M)):  # NaN compares False
            absurd.append(name)
            continue
        if piece.kind == RING:
            if len(coords) < 3:
                zero_area.append(name)
            elif fresh(RING, coords):
                rings.append(coords)
                ring_handles.append(name)
        else:
            width = float(piece.width) * factor
            if not math.isfinite(width):
                absurd.append(name)
            elif fresh(LINE, coords, width):
                lines.append(coords)
                line_handles.append(name)
                line_widths.append(width)
    if absurd:
        warnings.append(f"layer {layer}: dropped {len(absurd)} shape(s) with non-finite coordinates or coordinates "
                        f"beyond {MAX_COORDINATE_M:g} m ({_handles_text(absurd)})")
    parts: list[Any] = []

    def repaired(geoms: np.ndarray, handles: list[str]) -> np.ndarray:
        invalid = np.flatnonzero(~shapely.is_valid(geoms))
        if len(invalid):
            geoms = geoms.copy()
            for index in invalid.tolist():
                geoms[index] = polygonal(shapely.make_valid(geoms[index]))
            warnings.append(
                f"layer {layer}: repaired {len(invalid)} self-intersecting or invalid shape(s) with make_valid "
                f"({_handles_text([handles[i] for i in invalid.tolist()])})"
            )
        areas = shapely.area(geoms)
        tiny = np.flatnonzero(~(areas > 0))
        if len(tiny):
            zero_area.extend(handles[i] for i in tiny.tolist())
            geoms = geoms[areas > 0]
        return geoms

    if rings or ring_batches:
        ring_arrays = [ring_polygons(rings)] + [shapely.polygons(batch) for batch, _ in ring_batches]
        for _, handles in ring_batches:
            ring_handles.extend(handles)
        ring_geoms = repaired(np.concatenate(ring_arrays), ring_handles)
        parts.extend(even_odd(ring_geoms))
    if lines or line_batches:
        line_arrays = [line_strings(lines)] + [shapely.linestrings(batch) for batch, _ in line_batches]
        for _, handles in line_batches:
            line_handles.extend(handles)
        # each open curve becomes a wall of the default width, or of its drawn (constant) width when wider
        half_widths = np.maximum(np.concatenate([np.asarray(line_widths, dtype=float)]
                                                + [np.zeros(len(batch)) for batch, _ in line_batches]),
                                 line_width_m) / 2.0
        walls = shapely.buffer(np.concatenate(line_arrays), half_widths, cap_style="square", join_style="mitre")
        areas = shapely.area(walls)
        zero_area.extend(line_handles[i] for i in np.flatnonzero(~(areas > 0)).tolist())
        parts.extend(walls[areas > 0])
    if polys:
        parts.extend(repaired(np.array(polys, dtype=object), poly_handles))
    if zero_area:
        warnings.append(f"layer {layer}: dropped {len(zero_area)} zero-area shape(s) ({_handles_text(zero_area)})")
    if not parts:
        return Polygon()
    merged = fast_union(parts)
    if not merged.is_valid:
        merged = polygonal(shapely.make_valid(merged))
    return merged


def _unique(name: str, taken: dict[str, Any], duplicates: list[str]) -> str:
    if name not in taken:
        return name
    suffix = 2
    while f"{name}-{suffix}" in taken:
        suffix += 1
    duplicates.append(f"{name} -> {name}-{suffix}")
    return f"{name}-{suffix}"


def _probe_address(attribs: list[tuple[str, str]]) -> str | None:
    by_tag = {tag.upper(): text for tag, text in attribs if text.strip()}
    for tag in _ADDRESS_TAGS:
        if tag in by_tag:
            return by_tag[tag].strip()
    for _, text in attribs:
        if text.strip():
            return text.strip()
    return None


def _markers(pieces_by_layer: dict[str, list[_Piece]], roles: dict[str, LayerRole], factor: float,
             warnings: list[str], handles: dict[str, str] | None = None,
             ) -> tuple[dict[str, tuple[float, float]], dict[str, tuple[float, float, float]]]:
    """Probes and docks in metres; ``handles`` (when given) receives "probe ADDRESS"/"dock NAME" -> entity handle.

    Markers with non-finite or absurd positions (or a non-finite heading) are dropped with a warning.
    """
    probes: dict[str, tuple[float, float]] = {}
    unusable: list[str] = []
    docks: dict[str, tuple[float, float, float]] = {}
    generated: list[str] = []
    duplicate_probes: list[str] = []
    duplicate_docks: list[str] = []
    counters: Counter = Counter()
    for layer, pieces in pieces_by_layer.items():
        role = roles.get(layer)
        for piece in pieces:
            if role is LayerRole.PROBE and piece.kind in (MARK, POINT):
                point = piece.data.point if piece.kind == MARK else piece.data
                if not all(abs(float(v) * factor) <= MAX_COORDINATE_M for v in point[:2]):
                    unusable.append(f"probe {piece.dxftype} {piece.handle} on layer {layer}")
                    continue
                address = _probe_address(piece.data.attribs) if piece.kind == MARK else None
                if address is None:
                    counters[layer] += 1
                    address = f"{layer}-{counters[layer]}"
                    generated.append(address)
                address = _unique(address, probes, duplicate_probes)
                probes[address] = (float(point[0] * factor), float(point[1] * factor))
                if handles is not None:
                    handles[f"probe {address}"] = piece.handle
            elif role is LayerRole.DOCK and piece.kind == MARK:
                mark = piece.data
                if not (all(abs(float(v) * factor) <= MAX_COORDINATE_M for v in mark.point[:2])
                        and bool(np.all(np.isfinite(mark.xdir[:2])))):
                    unusable.append(f"dock INSERT {piece.handle} on layer {layer}")
                    continue
                named = {tag.upper(): text.strip() for tag, text in mark.attribs if text.strip()}
                name = named.get("NAME") or next(iter(named.values()), None) or mark.block
                name = _unique(name, docks, duplicate_docks)
                heading = math.atan2(float(mark.xdir[1]), float(mark.xdir[0]))
                docks[name] = (float(mark.point[0] * factor), float(mark.point[1] * factor), heading)
                if handles is not None:
                    handles[f"dock {name}"] = piece.handle
    if unusable:
        warnings.append(f"dropped {len(unusable)} probe(s)/dock(s) with non-finite positions or positions beyond "
                        f"{MAX_COORDINATE_M:g} m: {_handles_text(unusable)}")
    if generated:
        warnings.append(f"{len(generated)} probe(s) without an ADDRESS attribute got generated addresses "
                        f"({_handles_text(generated)})")
    if duplicate_probes:
        warnings.append(f"duplicate probe addresses renamed: {_handles_text(duplicate_probes)}")
    if duplicate_docks:
        warnings.append(f"duplicate dock names renamed: {_handles_text(duplicate_docks)}")
    return probes, docks


# --------------------------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------------------------
def load_layout(
    path: str | os.PathLike[str],
    *,
    units: str | None = None,
    obstacle_layers: Iterable[str] | str | None = None,
    ignore_layers: Iterable[str] | str | None = None,
    line_width_m: float = 0.05,
    probe_layers: Iterable[str] | str | None = None,
    dock_layers: Iterable[str] | str | None = None,
    chord_tolerance_m: float = 0.01,
) -> Layout:
    """Read a DXF drawing into a :class:`Layout` in world metres.

    Parameters
    ----------
    path : str or path-like
        A text or binary DXF file; damaged files are loaded with ``ezdxf.recover`` (its fixes go to ``warnings``).
    units : str, optional
        Drawing unit (``"m"``, ``"cm"``, ``"mm"``, ``"in"``, ``"ft"``, ...); overrides ``$INSUNITS``. Required when
        the drawing has no units.
    obstacle_layers, ignore_layers, probe_layers, dock_layers : iterable of str, optional
        Layer names or case-insensitive glob patterns. When ``obstacle_layers`` (``probe_layers``, ``dock_layers``)
        is given, exactly those layers get that role; ``ignore_layers`` wins over everything.
    line_width_m : float
        Width in metres of the wall made from each open curve (LINE, ARC, open polyline, ...). A polyline drawn
        with a larger constant width (group 43) keeps its drawn width; a closed one also gets its wide outline.
    chord_tolerance_m : float
        Maximum distance in metres between a curve and its flattened chords.

    Returns
    -------
    Layout
        Obstacles (valid, unioned), per-layer obstacles, probes, docks, layer roles and warnings.

    Notes
    -----
    Entities with non-finite coordinates, coordinates beyond :data:`MAX_COORDINATE_M`, or a radius that is not a
    positive finite length are skipped with a warning naming them; so are probes and docks with such positions
    (those more than :data:`MARKER_MARGIN_M` outside the obstacle bounds are kept, with a warning). Circles and
    arcs are flattened into chords that touch the curve from outside (obstacles are never smaller than drawn).
    Exact duplicate shapes count once. A file cut short is read up to the last complete entity.

    Raises
    ------
    CadImportError
        For a missing, unreadable or non-DXF file, a drawing without units (and no ``units=``), no usable obstacle
        geometry, an absurd extent, block expansion beyond :data:`MAX_PIECES` pieces, or bad arguments. The
        message starts with the file path; for a damaged or truncated file it says so.
    """
    source = str(path)
    file_path = Path(source)
    try:
        width = float(line_width_m)
        tolerance_m = float(chord_tolerance_m)
    except (TypeError, ValueError):
        raise CadImportError(f"{source}: line_width_m and chord_tolerance_m must be numbers (metres)") from None
    if not math.isfinite(width) or width <= 0:
        raise CadImportError(f"{source}: line_width_m must be a positive length in metres, got {line_width_m!r}")
    if not math.isfinite(tolerance_m) or tolerance_m <= 0:
        raise CadImportError(f"{source}: chord_tolerance_m must be a positive length in metres, got {chord_tolerance_m!r}")
    try:
        rules = RoleRules.from_arguments(
            obstacle_layers=obstacle_layers, ignore_layers=ignore_layers, probe_layers=probe_layers,
            dock_layers=dock_layers,
        )
        if units is not None:
            parse_unit(units)
    except CadImportError as error:
        raise CadImportError(f"{source}: {error}") from None
    try:
        return _load(file_path, source, units, rules, width, tolerance_m)
    except CadImportError:
        raise
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as error:  # last line of defence: no other exception type leaves the importer
        raise CadImportError(f"{source}: cannot import the drawing ({type(error).__name__}: {error})") from None


def _load(file_path: Path, source: str, units: str | None, rules: RoleRules, line_width_m: float,
          tolerance_m: float) -> Layout:
    warnings: list[str] = []
    doc, damage = _read_document(file_path, warnings)
    try:
        return _build_layout(doc, source, units, rules, line_width_m, tolerance_m, warnings)
    except CadImportError as error:
        if damage is None:
            raise
        message = str(error)
        if message.startswith(f"{source}: "):
            message = message[len(source) + 2:]
        raise CadImportError(f"{source}: the file looks damaged or truncated ({damage}); {message}") from None


def _build_layout(doc: Any, source: str, units: str | None, rules: RoleRules, line_width_m: float,
                  tolerance_m: float, warnings: list[str]) -> Layout:
    unit_name, factor, code = _drawing_units(doc, units)
    msp = doc.modelspace()
    if factor is None:
        raise CadImportError(_unitless_message(source, code, doc, rules))
    tolerance = tolerance_m / factor
    reader = _Reader(doc=doc, rules=rules, tolerance=tolerance, source=source, factor=factor)
    counts, pieces = _collect(reader, msp)
    warnings.extend(reader.notes)

    by_layer: dict[str, list[_Piece]] = {}
    for piece in pieces:
        by_layer.setdefault(piece.layer or "0", []).append(piece)

    if reader.failed:
        warnings.append(f"skipped {len(reader.failed)} entit{'y' if len(reader.failed) == 1 else 'ies'} that could "
                        f"not be converted: " + "; ".join(reader.failed[:5])
                        + (f"; and {len(reader.failed) - 5} more" if len(reader.failed) > 5 else ""))
    if reader.skipped:
        kinds = ", ".join(f"{count} {kind} on {layer}" for (layer, kind), count in sorted(reader.skipped.items()))
        warnings.append(f"unsupported entity types on obstacle layers were skipped: {kinds}")

    obstacles_by_layer: dict[str, Polygon | MultiPolygon] = {}
    for layer, layer_pieces in by_layer.items():
        if reader.role(layer) is not LayerRole.OBSTACLE:
            continue
        geometry = _assemble_layer(layer, layer_pieces, factor, line_width_m, warnings)
        if not geometry.is_empty:
            obstacles_by_layer[layer] = geometry
    roles = {layer: reader.role(layer) for layer in set(counts) | set(by_layer)}
    marker_handles: dict[str, str] = {}
    probes, docks = _markers(by_layer, roles, factor, warnings, marker_handles)

    layers: dict[str, LayerInfo] = {}
    for layer in sorted(set(counts) | set(obstacles_by_layer), key=str.upper):
        role, reason = reader.roles[layer]
        entity_counts = dict(sorted(counts.get(layer, {}).items()))
        if layer not in counts:
            reason += " (entities only inside blocks)"
        layers[layer] = LayerInfo(layer, role, entity_counts, reason)
    _warn_unassigned(layers, warnings)

    if not obstacles_by_layer:
        summary = ", ".join(f"{info.name} ({info.role.value})" for info in layers.values()) or "none"
        dropped = [w for w in warnings if w.startswith("skipped ") or "non-finite" in w or " beyond " in w]
        raise CadImportError(
            f"{source}: no usable obstacle geometry (layers: {summary}); name the obstacle layers with "
            f"--obstacle-layers NAME (obstacle_layers=[...])" + (f"; note: {dropped[0]}" if dropped else "")
        )
    obstacles = fast_union(list(obstacles_by_layer.values()))
    if not obstacles.is_valid:
        obstacles = polygonal(shapely.make_valid(obstacles))
    minx, miny, maxx, maxy = obstacles.bounds
    extent = max(maxx - minx, maxy - miny)
    if not math.isfinite(extent) or extent > MAX_EXTENT_M:
        raise CadImportError(
            f"{source}: the obstacles span {_extent_text(maxx - minx, maxy - miny)} m in {unit_name} "
            f"(more than {MAX_EXTENT_M / 1000:g} km); check the drawing units (pass --units)"
        )
    if extent < MIN_EXTENT_M:
        warnings.append(
            f"the obstacles span only {_extent_text(maxx - minx, maxy - miny)} m in {unit_name}; check the drawing "
            f"units (pass --units) if this is not a tiny model"
        )
    far = [f"{what} ({marker_handles.get(what, '?')}) at ({x:.4g}, {y:.4g})"
           for what, (x, y) in [(f"probe {a}", p) for a, p in probes.items()]
           + [(f"dock {n}", d[:2]) for n, d in docks.items()]
           if max(minx - x, x - maxx, miny - y, y - maxy) > MARKER_MARGIN_M]
    if far:
        warnings.append(f"{len(far)} probe(s)/dock(s) lie more than {MARKER_MARGIN_M:g} m outside the obstacle "
                        f"bounds: {_handles_text(far)}")
    return Layout(
        obstacles=obstacles,
        bounds=(minx, miny, maxx, maxy),
        probes=probes,
        docks=docks,
        units=unit_name,
        warnings=tuple(warnings),
        layers=layers,
        obstacles_by_layer=obstacles_by_layer,
        source=source,
    )


def _warn_unassigned(layers: dict[str, LayerInfo], warnings: list[str]) -> None:
    unassigned = []
    for info in layers.values():
        if info.role is not LayerRole.UNASSIGNED:
            continue
        geometric = {kind: n for kind, n in info.entity_counts.items() if kind not in _ANNOTATION}
        if not geometric:
            continue
        what = ", ".join(f"{n} {kind}" for kind, n in geometric.items())
        unassigned.append(f"{info.name!r} ({what}{'; ' + info.reason if info.reason != 'no pattern matched' else ''})")
    if unassigned:
        warnings.append(
            "layers without a role were skipped: " + ", ".join(unassigned)
            + "; include them with --obstacle-layers NAME (obstacle_layers=[...])"
        )


def _collect(reader: _Reader, msp: Any) -> tuple[dict[str, Counter], list[_Piece]]:
    """Count the modelspace entities per layer and type, and convert those on layers that matter.

    Plain INSERTs (one copy, WCS extrusion) whose layer needs no probe/dock attributes are collected per block and
    layer and expanded in one vectorised batch.
    """
    counts: dict[str, Counter] = {}
    pieces: list[_Piece] = []
    batches: dict[tuple[str, str], tuple[list[str], list[tuple[float, ...]]]] = {}
    for entity in msp:
        try:
            dxftype = entity.dxftype()
            layer = entity.dxf.layer
        except Exception as error:
            reader.failed.append(f"entity without type or layer: {type(error).__name__}: {error}")
            continue
        layer_counts = counts.get(layer)
        if layer_counts is None:
            layer_counts = counts[layer] = Counter()
        layer_counts[dxftype] += 1
        role = reader.role(layer)
        if role is LayerRole.IGNORED or (role is LayerRole.UNASSIGNED and dxftype != "INSERT"):
            continue
        if dxftype == "INSERT" and role is LayerRole.OBSTACLE:
            try:
                dxf = entity.dxf
                extrusion = dxf.extrusion
                if (dxf.get("row_count", 1) == 1 and dxf.get("column_count", 1) == 1 and extrusion[0] == 0.0 and extrusion[1] == 0.0 and extrusion[2] > 0.0):
                    x, y, z = dxf.insert
                    row = (x, y, z, dxf.xscale, dxf.yscale, dxf.zscale, dxf.rotation)
                    batch = batches.get((dxf.name, layer))
                    if batch is None:
                        batch = batches[(dxf.name, layer)] = ([], [])
                    batch[0].append(dxf.handle)
                    batch[1].append(row)
                    continue
            except Exception:  # fall back to the one-by-one path, which reports the failure
                pass
        reader.convert(entity, layer, reader.tolerance, pieces, 0)
    for (name, layer), (handles, rows) in batches.items():
        try:
            reader.insert_batch(name, layer, handles, np.array(rows, dtype=float), reader.tolerance, pieces)
        except CadImportError:
            raise
        except Exception as error:
            reader.failed.append(f"{len(handles)} INSERTs of block {name!r} on layer {layer}: "
                                 f"{type(error).__name__}: {error}")
    return counts, pieces


def _unitless_message(source: str, code: int, doc: Any, rules: RoleRules) -> str:
    """The error text for a drawing without units, with the extent of everything drawn (in drawing units)."""
    measure_rules = RoleRules(obstacle=("*",), ignore=rules.ignore)
    extent = "no geometry found to measure"
    try:
        header_extent = _header_extent(doc)
        reader = _Reader(doc=doc, rules=measure_rules, tolerance=max(header_extent / 1000.0, 1e-6),
                         source=source)
        _, pieces = _collect(reader, doc.modelspace())
        arrays = []
        for piece in pieces:
            if piece.kind in (RING, LINE):
                arrays.append(piece.data.reshape(-1, 3)[:, :2])
            elif piece.kind == POLY:
                arrays.extend(ring[:, :2] for ring in piece.data)
            elif piece.kind == MARK:
                arrays.append(piece.data.point[None, :2])
            elif piece.kind == POINT:
                arrays.append(piece.data[None, :2])
        arrays = [a for a in arrays if len(a)]
        if arrays:
            stacked = np.concatenate(arrays)
            span = stacked.max(axis=0) - stacked.min(axis=0)
            extent = f"extent {_extent_text(float(span[0]), float(span[1]))} drawing units"
    except Exception:  # the extent is a courtesy; the message stands without it
        pass
    return (f"{source}: drawing has no units ($INSUNITS={code}), {extent}; pass --units cm "
            f"(or mm, m, in, ft) / units=\"cm\"")


def _header_extent(doc: Any) -> float:
    try:
        low, high = doc.header.get("$EXTMIN"), doc.header.get("$EXTMAX")
        span = max(float(high[0]) - float(low[0]), float(high[1]) - float(low[1]))
        return span if math.isfinite(span) and 0 < span < 1e12 else 1.0
    except Exception:
        return 1.0


@dataclass(frozen=True, slots=True)
class DrawingLayers:
    """What :func:`read_layers` found: every modelspace layer with its role, the drawing units and warnings.

    ``units`` is the unit name from ``$INSUNITS`` (``None`` for a unitless drawing).
    """

    layers: Mapping[str, LayerInfo]
    units: str | None
    warnings: tuple[str, ...]


def read_layers(
    path: str | os.PathLike[str],
    *,
    obstacle_layers: Iterable[str] | str | None = None,
    ignore_layers: Iterable[str] | str | None = None,
    probe_layers: Iterable[str] | str | None = None,
    dock_layers: Iterable[str] | str | None = None,
) -> DrawingLayers:
    """List a drawing's layers, their top-level entity counts per type and the role each would get.

    Unlike :func:`load_layout` this needs no units and no obstacle geometry: it is the tool for finding out which
    layers to pass as ``obstacle_layers``.

    Raises
    ------
    CadImportError
        For a missing, unreadable or non-DXF file, or bad role arguments. The message starts with the file path.
    """
    source = str(path)
    try:
        rules = RoleRules.from_arguments(
            obstacle_layers=obstacle_layers, ignore_layers=ignore_layers, probe_layers=probe_layers,
            dock_layers=dock_layers,
        )
    except CadImportError as error:
        raise CadImportError(f"{source}: {error}") from None
    try:
        warnings: list[str] = []
        doc, _damage = _read_document(Path(source), warnings)
        unit_name, _factor, _code = _drawing_units(doc, None)
        reader = _Reader(doc=doc, rules=rules, tolerance=1.0, source=source)
        counts: dict[str, Counter] = {}
        for entity in doc.modelspace():
            try:
                layer = str(entity.dxf.get("layer", "0") or "0")
                kind = entity.dxftype()
            except Exception:  # a damaged entity: counted under its type only when readable
                continue
            counts.setdefault(layer, Counter())[kind] += 1
        layers: dict[str, LayerInfo] = {}
        for layer in sorted(counts, key=str.upper):
            reader.role(layer)
            role, reason = reader.roles[layer]
            layers[layer] = LayerInfo(layer, role, dict(sorted(counts[layer].items())), reason)
        _warn_unassigned(layers, warnings)
    except CadImportError:
        raise
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as error:  # no other exception type leaves the importer
        raise CadImportError(f"{source}: cannot read the drawing's layers ({type(error).__name__}: {error})") from None
    return DrawingLayers(layers=layers, units=unit_name, warnings=tuple(warnings))
