"""Layer assembly: the obstacle pieces of one layer -> one valid polygonal geometry in metres.

Closed rings are nested by even-odd parity, open curves are buffered into walls (of the default width or their
drawn width), ready polygons are taken as they are; shapes flattened from curves grow by their chord error (the
piece's ``outset``), so that no obstacle is smaller than drawn; invalid shapes are repaired with ``make_valid`` and
named, zero-area shapes are dropped and named, exact duplicates count once, and everything is unioned once per
layer (:func:`cad_import.geometry.fast_union`). Shapes whose coordinates became non-finite or absurd through their
block transform are *lost* geometry: they go to ``losses`` (the integrity record), not only to the warnings.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import MultiPolygon, Polygon

from basis.text import one_line
from cad_import.blocks import handles_text
from cad_import.geometry import even_odd, fast_union, line_strings, polygonal, ring_polygons
from cad_import.records import MAX_COORDINATE_M, Coords, Piece, PieceKind

RING, LINE, POLY = PieceKind.RING, PieceKind.LINE, PieceKind.POLY


@dataclass(slots=True)
class _Shapes:
    """The usable shapes of one layer in metres, sorted by kind, with their names (``"LWPOLYLINE 2A"``)."""

    rings: list[Coords] = field(default_factory=list)
    ring_names: list[str] = field(default_factory=list)
    ring_outsets: list[float] = field(default_factory=list)
    ring_batches: list[tuple[NDArray[np.float64], list[str], float]] = field(default_factory=list)
    lines: list[Coords] = field(default_factory=list)
    line_names: list[str] = field(default_factory=list)
    line_widths: list[float] = field(default_factory=list)
    line_outsets: list[float] = field(default_factory=list)
    line_batches: list[tuple[NDArray[np.float64], list[str], float]] = field(default_factory=list)
    polys: list[Polygon] = field(default_factory=list)
    poly_names: list[str] = field(default_factory=list)
    poly_outsets: list[float] = field(default_factory=list)
    zero_area: list[str] = field(default_factory=list)
    outlined: list[str] = field(default_factory=list)
    absurd: list[str] = field(default_factory=list)
    duplicates: int = 0
    seen: set[tuple[int, bytes, float, float]] = field(default_factory=set)

    def fresh(self, kind: PieceKind, coords: Coords, width: float = 0.0, outset: float = 0.0) -> bool:
        """False for an exact copy of a shape already taken (same kind, coordinates, width and outset)."""
        key = (int(kind), coords.tobytes(), width, outset)
        if key in self.seen:
            self.duplicates += 1
            return False
        self.seen.add(key)
        return True

    def outline_wall(self, coords: Coords, name: str) -> None:
        """A closed shape without area (a 3-D face seen edge-on, a two-vertex closed polyline) is a wall of the
        default width along its outline, as a LINE there would be (it is drawn, and it blocks the way); a shape of
        one point is dropped (named in a warning)."""
        points = np.asarray(coords, dtype=np.float64).reshape(-1, 2)
        if len(np.unique(points, axis=0)) < 2:
            self.zero_area.append(name)
            return
        self.outlined.append(name)
        ring = np.vstack([points, points[:1]])
        for segment in np.stack([ring[:-1], ring[1:]], axis=1):  # each edge its own wall: square ends, as a LINE
            if np.any(segment[0] != segment[1]):
                self.add_line(segment, name)

    def add_line(self, coords: Coords, name: str, width: float = 0.0, outset: float = 0.0) -> None:
        """An open curve (a wall of its drawn width, or the default one), unless an exact copy was taken."""
        if self.fresh(LINE, coords, width, outset):
            self.lines.append(coords)
            self.line_names.append(name)
            self.line_widths.append(width)
            self.line_outsets.append(outset)

    def add_single(self, kind: PieceKind, coords: Coords, name: str, width: float = 0.0, outset: float = 0.0) -> None:
        if not (math.isfinite(width) and math.isfinite(outset)):
            self.absurd.append(name)
        elif kind is RING:
            if len(coords) < 3:
                self.outline_wall(coords, name)
            elif self.fresh(RING, coords, 0.0, outset):
                self.rings.append(coords)
                self.ring_names.append(name)
                self.ring_outsets.append(outset)
        else:
            self.add_line(coords, name, width, outset)


def _sane(coords: NDArray[np.float64]) -> bool:
    return bool(np.all(np.abs(coords) <= MAX_COORDINATE_M))  # NaN compares False


def _add_batch(shapes: _Shapes, piece: Piece, factor: float) -> None:
    """A batch of copies ``(k, n, 3)``: checked and de-duplicated in one go."""
    handles = piece.handles or ()
    names = [f"{piece.dxftype} {h}" for h in handles]
    if piece.data.shape[1] < (3 if piece.kind is RING else 2):
        for copy, name in zip(piece.data, names):
            if piece.kind is RING and _sane(copy[:, :2] * factor):
                shapes.outline_wall(copy[:, :2] * factor, name)
            else:
                shapes.zero_area.append(name)
        return
    data = piece.data[:, :, :2] * factor
    sane = np.all(np.abs(data) <= MAX_COORDINATE_M, axis=(1, 2))
    if not bool(np.all(sane)):
        shapes.absurd.extend(name for name, ok in zip(names, sane.tolist()) if not ok)
        data, names = data[sane], [name for name, ok in zip(names, sane.tolist()) if ok]
    if len(data) > 1:  # exact copies (coincident block references) only once
        _, first = np.unique(data.reshape(len(data), -1), axis=0, return_index=True)
        if len(first) < len(data):
            first.sort()
            shapes.duplicates += len(data) - len(first)
            data, names = data[first], [names[i] for i in first.tolist()]
    outset = float(piece.outset) * factor
    if len(data) == 1:  # a lone copy joins the single pieces (and their duplicate check)
        shapes.add_single(piece.kind, data[0], names[0], 0.0, outset)
    elif len(data):
        (shapes.ring_batches if piece.kind is RING else shapes.line_batches).append((data, names, outset))


def _add_poly(shapes: _Shapes, piece: Piece, factor: float) -> None:
    name = f"{piece.dxftype} {piece.handle}"
    scaled = [ring[:, :2] * factor for ring in piece.rings]
    if not all(_sane(ring) for ring in scaled):
        shapes.absurd.append(name)
        return
    shell, *holes = scaled
    if len(shell) < 3:
        shapes.outline_wall(shell, name)
    elif shapes.fresh(POLY, np.concatenate(scaled), 0.0, float(piece.outset) * factor):
        shapes.polys.append(Polygon(shell, [h for h in holes if len(h) >= 3]))
        shapes.poly_names.append(name)
        shapes.poly_outsets.append(float(piece.outset) * factor)


def _sort(pieces: list[Piece], factor: float) -> _Shapes:
    shapes = _Shapes()
    for piece in pieces:
        if piece.handles is not None:
            _add_batch(shapes, piece, factor)
        elif piece.kind is POLY:
            _add_poly(shapes, piece, factor)
        elif piece.kind is RING or piece.kind is LINE:
            coords = piece.data[:, :2] * factor
            name = f"{piece.dxftype} {piece.handle}"
            if not _sane(coords):
                shapes.absurd.append(name)
            else:
                shapes.add_single(piece.kind, coords, name, float(piece.width) * factor, float(piece.outset) * factor)
    return shapes


def _repaired(geoms: NDArray[np.object_], names: list[str], layer: str, shapes: _Shapes, warnings: list[str],
              outsets: NDArray[np.float64]) -> tuple[NDArray[np.object_], NDArray[np.float64], list[str]]:
    """Invalid polygons made valid (named in a warning), zero-area ones made walls along their outlines; the
    polygons kept, their outsets and their names."""
    originals = geoms
    invalid = np.flatnonzero(~shapely.is_valid(geoms))
    if len(invalid):
        geoms = geoms.copy()
        for index in invalid.tolist():
            geoms[index] = polygonal(shapely.make_valid(geoms[index]))
    areas = shapely.area(geoms)
    positive = areas > 0
    repaired = [i for i in invalid.tolist() if positive[i]]  # the ones without area become walls (said there)
    if repaired:
        warnings.append(f"layer {one_line(layer)}: repaired {len(repaired)} self-intersecting or invalid shape(s) "
                        f"with make_valid ({handles_text([names[i] for i in repaired])})")
    if not bool(np.all(positive)):
        for i in np.flatnonzero(~positive).tolist():  # walls along their outlines, as drawn
            shapes.outline_wall(shapely.get_coordinates(originals[i]), names[i])
        geoms, outsets = geoms[positive], outsets[positive]
        names = [name for name, keep in zip(names, positive.tolist()) if keep]
    return geoms, outsets, names


def _ring_parts(shapes: _Shapes, layer: str, warnings: list[str]) -> list[shapely.Geometry]:
    if not (shapes.rings or shapes.ring_batches):
        return []
    arrays = [ring_polygons(shapes.rings)] + [shapely.polygons(batch) for batch, _, _ in shapes.ring_batches]
    names = shapes.ring_names + [name for _, batch_names, _ in shapes.ring_batches for name in batch_names]
    outsets = np.concatenate([np.asarray(shapes.ring_outsets, dtype=float)]
                             + [np.full(len(batch), outset) for batch, _, outset in shapes.ring_batches])
    polygons, outsets, names = _repaired(np.concatenate(arrays), names, layer, shapes, warnings, outsets)
    kept: list[int] = []
    parts = list(even_odd(polygons, outsets=outsets, made_solid=kept))
    if kept:
        solid_names = [names[i] for i in kept]
        warnings.append(f"layer {one_line(layer)}: {len(kept)} closed ring(s) along the outline of the ring around "
                        f"them kept solid, not cut out as holes ({handles_text(solid_names)}); if one is an opening "
                        f"in a wall drawn as two outlines, draw that wall as one closed outline")
    return parts


def _wall_parts(shapes: _Shapes, line_width_m: float) -> list[shapely.Geometry]:
    """Each open curve becomes a wall of the default width, or of its drawn width when wider (plus its outset)."""
    if not (shapes.lines or shapes.line_batches):
        return []
    arrays = [line_strings(shapes.lines)] + [shapely.linestrings(batch) for batch, _, _ in shapes.line_batches]
    names = shapes.line_names + [name for _, batch_names, _ in shapes.line_batches for name in batch_names]
    widths = np.concatenate([np.asarray(shapes.line_widths, dtype=float)]
                            + [np.zeros(len(batch)) for batch, _, _ in shapes.line_batches])
    outsets = np.concatenate([np.asarray(shapes.line_outsets, dtype=float)]
                             + [np.full(len(batch), outset) for batch, _, outset in shapes.line_batches])
    walls = shapely.buffer(np.concatenate(arrays), np.maximum(widths, line_width_m) / 2.0 + outsets,
                           cap_style="square", join_style="mitre")
    areas = shapely.area(walls)
    shapes.zero_area.extend(names[i] for i in np.flatnonzero(~(areas > 0)).tolist())
    return list(walls[areas > 0])


def assemble_layer(layer: str, pieces: list[Piece], factor: float, line_width_m: float, warnings: list[str],
                   losses: list[str]) -> Polygon | MultiPolygon:
    """The union of one obstacle layer's pieces, valid, in metres (``factor``: metres per drawing unit).

    Shapes with non-finite or absurd coordinates go to ``losses`` (and a warning); zero-area and repaired shapes
    to ``warnings``.
    """
    shapes = _sort(pieces, factor)
    if shapes.absurd:
        text = (f"layer {one_line(layer)}: dropped {len(shapes.absurd)} shape(s) with non-finite coordinates or "
                f"coordinates beyond {MAX_COORDINATE_M:g} m ({handles_text(shapes.absurd)})")
        warnings.append(text)
        losses.append(text)
    parts = _ring_parts(shapes, layer, warnings)
    if shapes.polys:
        polys, outsets, _names = _repaired(np.array(shapes.polys, dtype=object), shapes.poly_names, layer, shapes,
                                           warnings, np.asarray(shapes.poly_outsets, dtype=float))
        grow = outsets > 0
        if bool(np.any(grow)):  # a solid polygon grows by its chord error, its holes shrink by it
            polys = polys.copy()
            polys[grow] = shapely.buffer(polys[grow], outsets[grow], join_style="mitre")
        parts.extend(polys)
    parts += _wall_parts(shapes, line_width_m)  # last: the shapes without area above became walls
    if shapes.outlined:
        warnings.append(f"layer {one_line(layer)}: {len(shapes.outlined)} closed shape(s) without area (drawn "
                        f"edge-on or with two vertices) became walls along their outlines "
                        f"({handles_text(shapes.outlined)})")
    if shapes.zero_area:
        warnings.append(f"layer {one_line(layer)}: dropped {len(shapes.zero_area)} zero-area shape(s) "
                        f"({handles_text(shapes.zero_area)})")
    if not parts:
        return Polygon()
    return fast_union(parts)  # valid by construction: valid parts, clusters unioned, disjoint clusters
