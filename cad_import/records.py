"""The typed records passed between the importer's stages, and its limits.

A *piece* is what one entity contributes (a closed ring, an open curve, a ready polygon, a probe/dock marker or a
point) in its container's coordinates (block or world), in drawing units, 3-D. The conversion stage
(:mod:`cad_import.converter`, :mod:`cad_import.entities`, :mod:`cad_import.blocks`) makes them, the assembly stage
(:mod:`cad_import.assembly`) turns obstacle pieces into polygons and :mod:`cad_import.markers` turns markers into
probes and docks. No ezdxf type appears in a record.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
import numpy as np
from numpy.typing import NDArray

#: coordinates, one point per row: ``(n, 2)`` or ``(n, 3)`` floats
Coords = NDArray[np.float64]

#: extent limits in metres: above the maximum is an error, below the minimum a warning
MAX_EXTENT_M = 10_000.0
MIN_EXTENT_M = 1.0
#: coordinates farther than this from the origin (metres) are absurd: the entity is dropped and named
#: (10^4 times the largest accepted extent; georeferenced drawings stay far below it)
MAX_COORDINATE_M = 1e4 * MAX_EXTENT_M
#: most chords one circle or arc is flattened into
MAX_CURVE_SEGMENTS = 4096
#: most pieces (entity copies) block expansion may produce; a drawing above it is rejected
MAX_PIECES = 1_000_000
#: probes and docks farther than this (metres) outside the obstacle bounds get a warning
MARKER_MARGIN_M = 10.0
#: deepest block nesting followed
MAX_BLOCK_DEPTH = 64
#: angles (degrees) beyond this magnitude have no precision left (their value modulo 360 is noise): unusable
MAX_ANGLE_DEG = 1e9
#: curves are flattened to at least this fraction of their own size (bounds the chord count of huge curves)
RELATIVE_TOLERANCE = 1e-6
#: curves grown by their chord error are flattened this much finer than the chord tolerance, so that the growth
#: (the chord error) stays a quarter of it
OUTSET_REFINEMENT = 4.0

#: entity types that are never geometry (not drawn as obstacles, never reported as lost)
ANNOTATION = frozenset({
    "TEXT", "MTEXT", "ATTRIB", "ATTDEF", "DIMENSION", "ARC_DIMENSION", "LARGE_RADIAL_DIMENSION", "LEADER",
    "MLEADER", "MULTILEADER", "TOLERANCE", "VIEWPORT", "XLINE", "RAY", "IMAGE", "WIPEOUT", "UNDERLAY",
    "PDFUNDERLAY", "DWFUNDERLAY", "DGNUNDERLAY", "OLE2FRAME", "SEQEND", "VERTEX", "ACAD_TABLE", "HELIX",
})


class PieceKind(enum.IntEnum):
    """What a piece is."""

    RING = 0  # closed ring: data (n, 3)
    LINE = 1  # open curve, becomes a wall: data (n, 3)
    POLY = 2  # ready polygon: polygon rings [shell, holes...], each (n, 3)
    MARK = 3  # block reference on a probe/dock layer: mark
    POINT = 4  # POINT entity (a probe without attributes): data (3,)


@dataclass(frozen=True, slots=True)
class Mark:
    """A block reference that may be a probe or a dock.

    Attributes
    ----------
    point : Coords
        ``(3,)`` insertion point (drawing units).
    xdir : Coords
        ``(3,)`` the block's +x axis after the transform (its heading).
    attribs : tuple[tuple[str, str], ...]
        ``(tag, text)`` of its ATTRIBs.
    block : str
        The block name.
    """

    point: Coords
    xdir: Coords
    attribs: tuple[tuple[str, str], ...]
    block: str


@dataclass(frozen=True, slots=True)
class Piece:
    """What one entity (or a batch of copies of one block entity) contributes.

    Attributes
    ----------
    layer : str or None
        The layer; ``None`` for an entity drawn on layer "0" inside a block (it inherits the INSERT's layer).
    kind : PieceKind
    data : Coords
        RING/LINE: ``(n, 3)``; a batch (``handles`` given): ``(k, n, 3)``, one copy per handle; POINT: ``(3,)``;
        empty for POLY and MARK.
    handle : str
        Entity handle, ``INSERT/inner`` for block contents; ``""`` for a batch.
    dxftype : str
    handles : tuple[str, ...] or None
        A batch's handles, one per copy.
    width : float
        LINE: the drawn width (polyline constant or segment width), drawing units; 0 for the default wall width.
    rings : tuple[Coords, ...]
        POLY: ``[shell, holes...]``, each ``(n, 3)``.
    mark : Mark or None
        MARK: the marker.
    outset : float
        RING/LINE/POLY flattened from a curve: how far (drawing units) its chords may lie inside the true curve;
        the assembly grows the shape by it (a wall's half width, a ring's or polygon's outline), so that an
        obstacle is never smaller than drawn.
    """

    layer: str | None
    kind: PieceKind
    data: Coords
    handle: str
    dxftype: str
    handles: tuple[str, ...] | None = None
    width: float = 0.0
    rings: tuple[Coords, ...] = ()
    mark: Mark | None = None
    outset: float = 0.0

    @property
    def copies(self) -> int:
        """How many shapes the piece stands for (a batch: one per handle)."""
        return 1 if self.handles is None else len(self.handles)


_EMPTY = np.empty((0, 3))
_EMPTY.setflags(write=False)  # shared by every POLY and MARK piece


def polygon_piece(layer: str | None, rings: list[Coords] | tuple[Coords, ...], handle: str, dxftype: str,
                  outset: float = 0.0) -> Piece:
    """A POLY piece of ``rings`` (shell first); ``outset``: see :class:`Piece`."""
    return Piece(layer, PieceKind.POLY, _EMPTY, handle, dxftype, rings=tuple(rings), outset=outset)


def mark_piece(layer: str | None, mark: Mark, handle: str) -> Piece:
    """A MARK piece (always from an INSERT)."""
    return Piece(layer, PieceKind.MARK, _EMPTY, handle, "INSERT", mark=mark)


class EntitySkip(Exception):
    """One entity cannot be used (non-finite or absurd values); the message says why."""


def piece_vertices(piece: Piece) -> int:
    """The vertices a piece stands for (all copies of a batch)."""
    if piece.kind is PieceKind.POLY:
        return sum(len(ring) for ring in piece.rings)
    if piece.kind is PieceKind.RING or piece.kind is PieceKind.LINE:
        return int(piece.data.shape[-2]) * piece.copies if piece.data.ndim >= 2 else 1
    return 1
