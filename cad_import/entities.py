"""Converters of single entities into pieces (one function per entity kind, registered in
:data:`cad_import.converter.HANDLERS`).

Each converter appends the entity's pieces, in its container's coordinates (block or world, drawing units, 3-D),
to ``out``; it raises :class:`~cad_import.records.EntitySkip` for unusable values (the converter names the entity).
Obstacles are never smaller than drawn: circles are flattened into chords that touch the curve from outside, every
other flattened curve (bulges, ellipses, splines, hatch edges, arcs drawn as walls) carries the chord error as its
``outset``, which the assembly adds; polylines keep their drawn widths (constant, or per segment: the larger of a
segment's start and end width).
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, cast

import numpy as np

from basis.text import one_line
from cad_import.geometry import arc_segments, nest_rings_2d
from cad_import.layout import LayerRole
from cad_import.records import (
    MAX_ANGLE_DEG,
    MAX_CURVE_SEGMENTS,
    OUTSET_REFINEMENT,
    RELATIVE_TOLERANCE,
    Coords,
    EntitySkip,
    Piece,
    PieceKind,
    polygon_piece,
)

if TYPE_CHECKING:
    from ezdxf.entities.arc import Arc
    from ezdxf.entities.circle import Circle
    from ezdxf.entities.dxfgfx import DXFGraphic
    from ezdxf.entities.ellipse import Ellipse
    from ezdxf.entities.hatch import Hatch
    from ezdxf.entities.line import Line
    from ezdxf.entities.lwpolyline import LWPolyline
    from ezdxf.entities.point import Point
    from ezdxf.entities.polyline import Polyline
    from ezdxf.entities.solid import Face3d, Solid
    from ezdxf.entities.spline import Spline

    from cad_import.converter import Converter

RING, LINE = PieceKind.RING, PieceKind.LINE


def ocs_axes(extrusion: Iterable[float]) -> Coords | None:
    """The 3x3 OCS->WCS matrix (rows ux, uy, uz) for an extrusion, or None for the WCS z axis."""
    ex = tuple(extrusion)
    if abs(ex[0]) < 1e-12 and abs(ex[1]) < 1e-12 and ex[2] > 0:
        return None
    from ezdxf.math import OCS

    ocs = OCS(extrusion)
    return np.array([tuple(ocs.ux), tuple(ocs.uy), tuple(ocs.uz)], dtype=float)


def to_wcs(points: Coords, axes: Coords | None) -> Coords:
    """OCS points ``(n, 3)`` in world coordinates (``axes`` from :func:`ocs_axes`)."""
    return points if axes is None else points @ axes


def _with_z(xy: Coords, z: float) -> Coords:
    return np.column_stack((xy[:, 0], xy[:, 1], np.full(len(xy), z)))


def is_closed_chain(points: Coords, scale: float) -> bool:
    """Whether an open point chain ends where it starts (at least 4 points)."""
    return len(points) >= 4 and bool(np.allclose(points[0], points[-1], rtol=0.0, atol=1e-9 * max(1.0, scale)))


def _curve(layer: str | None, points: Coords, closed: bool, handle: str, dxftype: str, out: list[Piece],
           width: float = 0.0, outset: float = 0.0) -> None:
    if len(points) < 2:
        return
    if closed or is_closed_chain(points, float(np.abs(points).max())):
        out.append(Piece(layer, RING, points, handle, dxftype, outset=outset))
    else:
        out.append(Piece(layer, LINE, points, handle, dxftype, width=width, outset=outset))


def line(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
         depth: int) -> None:
    """LINE: an open two-point curve."""
    dxf = cast("Line", entity).dxf
    points = np.array((tuple(dxf.start), tuple(dxf.end)), dtype=float)
    conv.bounded(points)
    out.append(Piece(layer, LINE, points, dxf.handle, "LINE"))


def _segment_widths(widths: Coords, const: float, closed: bool) -> Coords:
    """Per segment the drawn width: the larger of the constant width and the segment's start and end widths."""
    if not bool(np.all(np.isfinite(widths)) and np.all(widths >= 0.0)):
        raise EntitySkip("a start or end width is not a finite length >= 0")
    if not (math.isfinite(const) and const >= 0.0):
        raise EntitySkip(f"constant width {const!r} is not a finite length >= 0")
    segment = np.maximum(np.maximum(widths[:, 0], widths[:, 1]), const)
    return segment if closed else segment[:-1]


def _wide_polyline(layer: str | None, points: Coords, closed: bool, widths: Coords | None, handle: str,
                   dxftype: str, out: list[Piece], outset: float = 0.0) -> None:
    """The pieces of a polyline with drawn widths: a ring (closed) and its outline walls of the segment widths.

    ``widths`` holds one width per segment (vertex ``i`` to ``i + 1``, the closing segment last) when ``points``
    are the vertices; a flattened (bulged) polyline passes one width, its widest, for all its chords. Consecutive
    segments of one width make one wall; a segment of width 0 gets the default line width.
    """
    if len(points) < 2 or widths is None or not len(widths):
        return
    ring = closed or is_closed_chain(points, float(np.abs(points).max()))
    if not bool(np.any(widths > 0.0)):
        _curve(layer, points, closed, handle, dxftype, out, 0.0, outset)
        return
    if ring:
        out.append(Piece(layer, RING, points, handle, dxftype, outset=outset))
        if not is_closed_chain(points, 1.0):
            points = np.vstack((points, points[:1]))
    if len(widths) == 1 or bool(np.all(widths == widths[0])):
        out.append(Piece(layer, LINE, points, handle, dxftype, width=float(widths.max()), outset=outset))
        return
    widths = widths[: len(points) - 1]
    starts = np.flatnonzero(np.r_[True, widths[1:] != widths[:-1]])  # runs of segments of one width
    for first, stop in zip(starts.tolist(), np.r_[starts[1:], len(widths)].tolist()):
        out.append(Piece(layer, LINE, points[first: stop + 1], handle, dxftype, width=float(widths[first]),
                         outset=outset))


def lwpolyline(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
               depth: int) -> None:
    """LWPOLYLINE: bulges flattened (chord error as outset), drawn widths kept (constant or per segment)."""
    poly = cast("LWPolyline", entity)
    dxf = poly.dxf
    values = np.asarray(poly.lwpoints.values, dtype=float).reshape(-1, 5)
    if len(values) == 0:
        return
    conv.check_entity_vertices(len(values), lambda: f"LWPOLYLINE {one_line(dxf.handle)} on layer "
                                                    f"{one_line(layer or '0')}")
    closed = bool(poly.closed) and len(values) >= 2
    conv.bounded(values[:, :2])
    widths = _segment_widths(values[:, 2:4], float(dxf.get("const_width", 0.0) or 0.0), closed)
    outset = 0.0
    if np.any(values[:, 4] != 0.0):
        from ezdxf import path as ezpath

        points, outset = conv.flatten(ezpath.make_path(poly), tol)
        widths = widths.max(initial=0.0, keepdims=True)  # the chords lose the vertices: the widest for all
    else:
        points = to_wcs(_with_z(values[:, :2], float(dxf.elevation)), ocs_axes(dxf.extrusion))
    _wide_polyline(layer, points, closed, widths, dxf.handle, "LWPOLYLINE", out, outset)


def circle_or_arc(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
                  depth: int) -> None:
    """CIRCLE (a ring) and ARC (an open curve), chords on a slightly larger circle."""
    dxftype = entity.dxftype()
    dxf = cast("Circle | Arc", entity).dxf
    center = tuple(dxf.center)
    radius = float(dxf.radius)
    if not (math.isfinite(radius) and radius > 0.0):
        raise EntitySkip(f"radius {radius!r} is not a positive finite length")
    conv.bounded([(center[0] - radius, center[1] - radius, center[2]),
                  (center[0] + radius, center[1] + radius, center[2])])
    if dxftype == "CIRCLE":
        start, span = 0.0, 2.0 * math.pi
    else:
        if not (abs(float(dxf.start_angle)) <= MAX_ANGLE_DEG and abs(float(dxf.end_angle)) <= MAX_ANGLE_DEG):
            raise EntitySkip("non-finite or unusable start or end angle")
        start = math.radians(float(dxf.start_angle))
        span = math.radians((float(dxf.end_angle) - float(dxf.start_angle)) % 360.0) or 2.0 * math.pi
    # an arc is a wall buffered from its chords, which lie up to ``outer - radius`` off it: flattened finer
    count = arc_segments(radius, span, tol if dxftype == "CIRCLE" else tol / OUTSET_REFINEMENT,
                         max_segments=MAX_CURVE_SEGMENTS)
    angles = start + np.linspace(0.0, span, count + 1)
    # vertices on a slightly larger circle so that the chords touch the true curve from outside
    outer = radius / math.cos(span / count / 2.0)
    xy = np.column_stack((center[0] + outer * np.cos(angles), center[1] + outer * np.sin(angles)))
    points = to_wcs(_with_z(xy, center[2]), ocs_axes(dxf.extrusion))
    # a circle's ring holds the disc; an arc's wall is buffered from chords up to ``outer - radius`` off the arc
    outset = 0.0 if dxftype == "CIRCLE" else outer - radius
    out.append(Piece(layer, RING if dxftype == "CIRCLE" else LINE, points, dxf.handle, dxftype, outset=outset))


def ellipse(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
            depth: int) -> None:
    """ELLIPSE: closed when it spans the full turn."""
    from ezdxf import path as ezpath

    shape = cast("Ellipse", entity)
    points, outset = conv.flatten(ezpath.make_path(shape), tol)
    span = (float(shape.dxf.end_param) - float(shape.dxf.start_param)) % (2.0 * math.pi)
    closed = span < 1e-9 or abs(span - 2.0 * math.pi) < 1e-9
    _curve(layer, points, closed, shape.dxf.handle, "ELLIPSE", out, outset=outset)


def spline(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
           depth: int) -> None:
    """SPLINE: the B-spline itself evaluated (ezdxf's cubic path of low degrees wobbles)."""
    curve = cast("Spline", entity)
    tool = curve.construction_tool()
    conv.check_entity_vertices(len(tool.control_points), f"SPLINE {one_line(curve.dxf.handle)} control points")
    span = conv.bounded([tuple(v) for v in tool.control_points])
    distance = max(tol, span * RELATIVE_TOLERANCE) / OUTSET_REFINEMENT
    points = np.array([tuple(v) for v in tool.flattening(distance, segments=4)], dtype=float).reshape(-1, 3)
    outset = distance if int(tool.degree) > 1 else 0.0  # degree 1: straight segments through the control points
    _curve(layer, points, bool(curve.closed), curve.dxf.handle, "SPLINE", out, outset=outset)


def polyline(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
             depth: int) -> None:
    """POLYLINE: 2-D/3-D polylines as curves, polyface and polygon meshes as their faces."""
    poly = cast("Polyline", entity)
    handle = poly.dxf.handle
    if poly.is_2d_polyline or poly.is_3d_polyline:
        conv.check_entity_vertices(len(poly.vertices), lambda: f"POLYLINE {one_line(handle)} on layer "
                                                               f"{one_line(layer or '0')}")
        if poly.is_2d_polyline and _plain_2d(poly):
            _polyline_2d(conv, poly, layer, out)
            return
        from ezdxf import path as ezpath

        points, outset = conv.flatten(ezpath.make_path(poly), tol)
        widths = _polyline_widths(poly) if poly.is_2d_polyline else np.zeros(1)
        closed = bool(poly.is_closed) and len(points) >= 3
        _wide_polyline(layer, points, closed, widths.max(initial=0.0, keepdims=True), handle, "POLYLINE", out, outset)
        return
    for sub in poly.virtual_entities():
        face(conv, sub, layer, tol, out, depth, handle=handle, dxftype="POLYLINE")


def _plain_2d(poly: "Polyline") -> bool:
    """A 2-D polyline of straight segments only (no bulge, no curve- or spline-fit vertices)."""
    return not (int(poly.dxf.flags) & 6) and all(
        not v.dxf.get("bulge", 0.0) and not (int(v.dxf.get("flags", 0)) & 25) for v in poly.vertices)


def _polyline_widths(poly: "Polyline") -> Coords:
    """Per segment drawn width of a 2-D POLYLINE (vertex widths, else the polyline's default widths)."""
    start = float(poly.dxf.get("default_start_width", 0.0) or 0.0)
    end = float(poly.dxf.get("default_end_width", 0.0) or 0.0)
    widths = np.array([(float(v.dxf.get("start_width", start)), float(v.dxf.get("end_width", end)))
                       for v in poly.vertices], dtype=float).reshape(-1, 2)
    return _segment_widths(widths, 0.0, bool(poly.is_closed))


def _polyline_2d(conv: "Converter", poly: "Polyline", layer: str | None, out: list[Piece]) -> None:
    """A straight 2-D POLYLINE: its vertices (OCS at the polyline's elevation) with their segment widths."""
    xy = np.array([tuple(v.dxf.location)[:2] for v in poly.vertices], dtype=float).reshape(-1, 2)
    if len(xy) == 0:
        return
    conv.bounded(xy)
    closed = bool(poly.is_closed) and len(xy) >= 3
    elevation = float(tuple(poly.dxf.elevation)[2]) if poly.dxf.hasattr("elevation") else 0.0
    points = to_wcs(_with_z(xy, elevation), ocs_axes(poly.dxf.extrusion))
    _wide_polyline(layer, points, closed, _polyline_widths(poly), poly.dxf.handle, "POLYLINE", out)


def face(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece], depth: int,
         *, handle: str | None = None, dxftype: str | None = None) -> None:
    """SOLID, TRACE, 3DFACE: a ready polygon (a 3DFACE's repeated last vertex dropped)."""
    kind = entity.dxftype()
    if kind == "3DFACE":
        dxf = cast("Face3d", entity).dxf
        vertices = [tuple(dxf.vtx0), tuple(dxf.vtx1), tuple(dxf.vtx2), tuple(dxf.vtx3)]
        if vertices[3] == vertices[2]:
            vertices.pop()
    else:
        vertices = [tuple(v) for v in cast("Solid", entity).wcs_vertices()]
    array = np.array(vertices, dtype=float)
    conv.bounded(array)
    out.append(polygon_piece(layer, [array], handle or entity.dxf.handle, dxftype or kind))


def hatch(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
          depth: int) -> None:
    """HATCH, MPOLYGON: boundary paths nested by even-odd parity (hatch style outermost/ignore respected)."""
    from ezdxf import path as ezpath

    fill = cast("Hatch", entity)
    dxf = fill.dxf
    elevation = tuple(dxf.elevation)[2] if dxf.hasattr("elevation") else 0.0
    rings = []
    outset = 0.0
    for boundary in fill.paths:
        points, error = conv.flatten(ezpath.from_hatch_boundary_path(boundary), tol)
        outset = max(outset, error)
        rings.append(points[:, :2] if len(points) else np.empty((0, 2)))
    style = int(dxf.get("hatch_style", 0)) if dxf.hasattr("hatch_style") else 0
    max_depth = {1: 1, 2: 0}.get(style)
    axes = ocs_axes(dxf.extrusion)
    for group in nest_rings_2d(rings, max_depth=max_depth):
        out.append(polygon_piece(layer, [to_wcs(_with_z(rings[i], elevation), axes) for i in group], dxf.handle,
                                 fill.dxftype(), outset))


def point(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
          depth: int) -> None:
    """POINT: a probe position (on a probe layer, or on layer "0" inside a block)."""
    if layer is None or conv.role(layer) is LayerRole.PROBE:
        dxf = cast("Point", entity).dxf
        if layer is not None:  # inside a block it is counted when the block is placed
            conv.count_markers(1, lambda: f"POINT {one_line(dxf.handle)} on layer {one_line(layer or '0')}")
        out.append(Piece(layer, PieceKind.POINT, np.array(tuple(dxf.location), dtype=float), dxf.handle, "POINT"))
