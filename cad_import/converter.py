"""The conversion stage: ezdxf entities -> :class:`~cad_import.records.Piece` records, with one dispatch table.

:class:`Converter` holds what the conversion of one drawing shares: the layer roles, the block caches, the losses
(entities that could not be used, named with handle and layer) and the notes. Entity kinds are converted by the
functions of :data:`HANDLERS` (:mod:`cad_import.entities`; INSERT in :mod:`cad_import.blocks`). Nothing of ezdxf
leaves this stage.
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from basis.text import one_line
from cad_import import blocks, entities
from cad_import.budgets import ImportBudgets, budget_error
from cad_import.errors import CadImportError
from cad_import.layout import LayerRole
from cad_import.records import (
    ANNOTATION,
    MAX_COORDINATE_M,
    OUTSET_REFINEMENT,
    RELATIVE_TOLERANCE,
    Coords,
    EntitySkip,
    Piece,
    PieceKind,
    piece_vertices,
)
from cad_import.roles import RoleRules

if TYPE_CHECKING:
    from ezdxf.document import Drawing
    from ezdxf.entities.dxfgfx import DXFGraphic
    from ezdxf.layouts.blocklayout import BlockLayout
    from ezdxf.path import Path as EzPath

#: a description for a message, or a function that makes it (called only when the message is needed)
Described = Callable[[], str] | str


def _text(what: Described) -> str:
    return what if isinstance(what, str) else what()


#: a converter of one entity kind: (converter, entity, layer or None, chord tolerance, output) -> None
Handler = Callable[["Converter", "DXFGraphic", "str | None", float, list[Piece], int], None]

#: entity type -> converter (types not listed and not annotation are counted as unsupported)
HANDLERS: dict[str, Handler] = {
    "LINE": entities.line,
    "LWPOLYLINE": entities.lwpolyline,
    "CIRCLE": entities.circle_or_arc,
    "ARC": entities.circle_or_arc,
    "ELLIPSE": entities.ellipse,
    "SPLINE": entities.spline,
    "POLYLINE": entities.polyline,
    "SOLID": entities.face,
    "TRACE": entities.face,
    "3DFACE": entities.face,
    "HATCH": entities.hatch,
    "MPOLYGON": entities.hatch,
    "POINT": entities.point,
    "INSERT": blocks.insert,
}


@dataclass(slots=True)
class Converter:
    """The shared state of converting one drawing (drawing units throughout).

    Attributes
    ----------
    doc : ezdxf Drawing
    rules : RoleRules
    tolerance : float
        Chord tolerance in drawing units.
    source : str
        The file name for messages.
    factor : float
        Metres per drawing unit (1 when unknown).
    failed : list[str]
        Top-level entities that could not be used (``"LINE 2A on layer WALLS: why"``).
    block_failures : dict[str, list[str]]
        Per block name, its entities that could not be used.
    block_children : dict[str, Counter]
        Per block name, how many copies of each other block its definition places.
    top_inserts : Counter
        Copies of each block placed by modelspace references.
    skipped : Counter
        ``(layer, dxftype)`` -> count of unsupported entities on layers that matter.
    notes : list[str]
        Warnings found while converting.
    block_layers : dict[str, Counter]
        Unassigned layers used inside block definitions: layer -> entity type counts.
    unassigned_inserts : Counter
        Per unassigned layer, the INSERTs on it whose block has layer-0 geometry (which would inherit the role).
    """

    doc: "Drawing"
    rules: RoleRules
    tolerance: float
    source: str
    factor: float = 1.0
    failed: list[str] = field(default_factory=list)
    block_failures: dict[str, list[str]] = field(default_factory=dict)
    block_children: dict[str, Counter[str]] = field(default_factory=dict)
    top_inserts: Counter[str] = field(default_factory=Counter)
    skipped: Counter[tuple[str, str]] = field(default_factory=Counter)
    notes: list[str] = field(default_factory=list)
    block_layers: dict[str, Counter[str]] = field(default_factory=dict)
    unassigned_inserts: Counter[str] = field(default_factory=Counter)
    roles: dict[str, tuple[LayerRole, str]] = field(default_factory=dict)
    block_cache: dict[tuple[str, float], list[Piece]] = field(default_factory=dict)
    block_sizes: dict[tuple[str, float], int] = field(default_factory=dict)
    block_stack: list[str] = field(default_factory=list)
    blocks_read: set[str] = field(default_factory=set)
    block_needs: dict[tuple[str, str], bool] = field(default_factory=dict)
    blocks: dict[str, "BlockLayout | None"] = field(default_factory=dict)
    base_points: dict[str, Coords] = field(default_factory=dict)
    budgets: ImportBudgets = field(default_factory=ImportBudgets)
    expanded: int = 0
    vertices: int = 0
    markers: int = 0
    block_vertices: dict[tuple[str, float, str | None], int] = field(default_factory=dict)
    block_marks: dict[tuple[str, float, str | None], int] = field(default_factory=dict)

    # ---- values ------------------------------------------------------------------------------------------------
    def bounded(self, points: ArrayLike) -> float:
        """Raise :class:`EntitySkip` unless all coordinates are finite and within :data:`MAX_COORDINATE_M`; the span."""
        array = np.asarray(points, dtype=float)
        if array.size == 0:
            return 0.0
        limit = MAX_COORDINATE_M / self.factor
        if not bool(np.all(np.abs(array) <= limit)):  # NaN compares False
            if not bool(np.all(np.isfinite(array))):
                raise EntitySkip("non-finite coordinates")
            raise EntitySkip(f"coordinates beyond {MAX_COORDINATE_M:g} m from the origin")
        flat = array.reshape(-1, array.shape[-1])
        return float((flat.max(axis=0) - flat.min(axis=0)).max())

    def flatten(self, path: "EzPath", tol: float) -> tuple[Coords, float]:
        """An ezdxf path flattened, after checking its control vertices (huge curves get a coarser tolerance), and
        how far its chords may lie inside the curve (the distance used, a quarter of the tolerance: ezdxf splits a
        curve until each chord's midpoint is that close to it; 0 for a path of straight segments only)."""
        vertices = path.control_vertices()
        self.check_entity_vertices(len(vertices), "a curve's control vertices")
        span = self.bounded([tuple(v) for v in vertices])
        distance = max(tol, span * RELATIVE_TOLERANCE) / OUTSET_REFINEMENT
        points = list(path.flattening(distance, segments=4))
        if not points:
            return np.empty((0, 3)), 0.0
        from ezdxf.path import Command

        curved = any(command.type in (Command.CURVE3_TO, Command.CURVE4_TO) for command in path.commands())
        return np.array(points, dtype=float).reshape(-1, 3), distance if curved else 0.0

    def count_pieces(self, count: int, handle: str, name: str) -> None:
        """Add ``count`` expanded pieces (before making them); raise past the ``pieces`` budget."""
        self.expanded += count
        if self.expanded > self.budgets.pieces:
            raise budget_error(self.source, f"INSERT {one_line(handle)} of block '{one_line(name)}' expands to "
                               f"{count:,} pieces, {self.expanded:,} in all (block references nest too many "
                               f"copies)", self.expanded, "pieces", self.budgets.pieces)

    def count_vertices(self, count: int, what: Described) -> None:
        """Add ``count`` obstacle vertices about to be made by ``what``; raise past the ``vertices`` budget."""
        self.vertices += count
        if self.vertices > self.budgets.vertices:
            raise budget_error(self.source, f"{_text(what)} brings the obstacle vertices to {self.vertices:,} (about "
                               f"{self.vertices * 200 / 1e6:,.0f} MB to assemble)", self.vertices, "vertices",
                               self.budgets.vertices)

    def check_entity_vertices(self, count: int, what: Described) -> None:
        """Raise when one entity's shape has more vertices than the ``entity_vertices`` budget."""
        if count > self.budgets.entity_vertices:
            raise budget_error(self.source, f"{_text(what)} has {count:,} vertices", count, "entity_vertices",
                               self.budgets.entity_vertices)

    def count_markers(self, count: int, what: Described) -> None:
        """Add ``count`` probe/dock markers about to be made; raise past the ``probes`` budget."""
        self.markers += count
        if self.markers > self.budgets.probes:
            raise budget_error(self.source, f"{_text(what)} brings the probe/dock markers to {self.markers:,}",
                               self.markers, "probes", self.budgets.probes)

    def block(self, name: str) -> "BlockLayout | None":
        """The block definition called ``name`` (looked up once), or ``None`` when the drawing lacks it."""
        if name not in self.blocks:
            self.blocks[name] = self.doc.blocks.get(name)
        return self.blocks[name]

    # ---- layers ------------------------------------------------------------------------------------------------
    def role(self, layer: str) -> LayerRole:
        """The role of ``layer`` (decided once per layer)."""
        cached = self.roles.get(layer)
        if cached is None:
            frozen = off = False
            try:
                entry = self.doc.layers.get(layer)
                if entry is not None:
                    frozen, off = bool(entry.is_frozen()), bool(entry.is_off())
            except Exception:  # a damaged layer table entry: treat the layer as visible
                pass
            cached = self.roles[layer] = self.rules.role_of(layer, frozen=frozen, off=off)
        return cached[0]

    def needed(self, kind: PieceKind, layer: str | None) -> bool:
        """Whether a piece of this kind on this layer (None: inherits) contributes anything."""
        if layer is None:
            return True
        role = self.role(layer)
        if kind is PieceKind.MARK:
            return role is LayerRole.PROBE or role is LayerRole.DOCK
        if kind is PieceKind.POINT:
            return role is LayerRole.PROBE
        return role is LayerRole.OBSTACLE

    def wanted(self, layer: str | None) -> bool:
        """Whether pieces on this (explicit) layer can matter; None (inherits) always can."""
        return layer is None or self.role(layer) in (LayerRole.OBSTACLE, LayerRole.PROBE, LayerRole.DOCK)

    # ---- losses ------------------------------------------------------------------------------------------------
    def lose(self, text: str) -> None:
        """Record an entity that could not be used (inside the block being read, if any)."""
        if self.block_stack:
            self.block_failures.setdefault(self.block_stack[-1], []).append(text)
        else:
            self.failed.append(text)

    # ---- entities ----------------------------------------------------------------------------------------------
    def convert(self, entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece], depth: int) -> None:
        """Append the pieces of one entity (in its container's coordinates) to ``out``; only CadImportError escapes."""
        try:
            dxftype = entity.dxftype()
            if dxftype in ANNOTATION:
                return
            if dxftype != "INSERT" and dxftype != "POINT" and layer is not None \
                    and self.role(layer) is not LayerRole.OBSTACLE:
                return  # only obstacle layers (and layer "0" inside blocks) need geometry
            handler = HANDLERS.get(dxftype)
            if handler is None:
                self.skipped[(layer or "0", dxftype)] += 1
                return
            before = len(out)
            handler(self, entity, layer, tol, out, depth)
            if dxftype != "INSERT" and len(out) > before:
                self._count_made(out, before, entity, layer)
        except CadImportError:
            raise
        except EntitySkip as skip:
            self.lose(f"{_describe(entity)} on layer {one_line(layer or '0')}: {skip}")
        except Exception as error:  # an ezdxf or geometry failure on one entity: lose it, say so
            self.lose(f"{_describe(entity)} on layer {one_line(layer or '0')}: unreadable "
                      f"({type(error).__name__}: {one_line(error, limit=120)})")


    def _count_made(self, out: list[Piece], before: int, entity: "DXFGraphic", layer: str | None) -> None:
        """Budget the vertices one (non-INSERT) entity just made: per entity, and in all at the top level."""
        made = sum(piece_vertices(piece) for piece in out[before:])
        what = lambda: f"{_describe(entity)} on layer {one_line(layer or '0')}"  # noqa: E731 - built on failure only
        self.check_entity_vertices(made, what)
        if not self.block_stack:  # block contents are counted when they are placed
            self.count_vertices(made, what)


def _describe(entity: "DXFGraphic") -> str:
    try:
        return f"{one_line(entity.dxftype())} {one_line(entity.dxf.handle)}"
    except Exception:
        return "entity ?"
