"""Block references: INSERT and MINSERT expanded with their full transform.

A block definition is converted once per chord tolerance (cached, in block coordinates, layer ``None`` for entities
on layer "0" that inherit the reference's layer); each reference places transformed copies of those pieces. Plain
modelspace references of one block on one obstacle layer are placed in one vectorised batch
(:func:`insert_batch`). What a block definition lost (unusable entities) and how many copies of each block were
placed is recorded on the :class:`~cad_import.converter.Converter` for the integrity record.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import replace
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import shapely

from basis.text import one_line
from cad_import.budgets import budget_error
from cad_import.entities import ocs_axes, to_wcs
from cad_import.layout import LayerRole
from cad_import.records import (
    ANNOTATION,
    MAX_ANGLE_DEG,
    MAX_BLOCK_DEPTH,
    Coords,
    Mark,
    Piece,
    PieceKind,
    mark_piece,
    piece_vertices,
    polygon_piece,
)

if TYPE_CHECKING:
    from ezdxf.entities.dxfgfx import DXFGraphic
    from ezdxf.entities.dxfns import DXFNamespace
    from ezdxf.entities.insert import Insert
    from ezdxf.layouts.blocklayout import BlockLayout

    from cad_import.converter import Converter


def handles_text(handles: list[str], limit: int = 5) -> str:
    """The first ``limit`` names, then how many more."""
    shown = ", ".join(one_line(h, limit=80) for h in handles[:limit])
    return shown + (f" and {len(handles) - limit} more" if len(handles) > limit else "")


def transform(piece: Piece, rot: Coords, shift: Coords, layer: str | None, handle: str) -> Piece:
    """``piece`` moved by a row-vector transform ``p @ rot + shift`` onto ``layer``, its handle prefixed.

    A drawn width scales with a similarity's scale; under any other map the wide polyline becomes the polygon of
    its band's image (:func:`_band_image`). A curve's outset scales with the largest stretch (so that it still
    covers the chord error).
    """
    outset = piece.outset
    if outset:
        outset = outset * float(np.linalg.norm(rot[:2, :2], 2))
    if piece.handles is not None:  # a batch: (k, n, 3)
        return replace(piece, layer=layer, data=piece.data @ rot + shift,
                       handles=tuple(f"{handle}/{h}" for h in piece.handles), outset=outset)
    name = f"{handle}/{piece.handle}"
    if piece.kind is PieceKind.POLY:
        return replace(piece, layer=layer, handle=name, rings=tuple(ring @ rot + shift for ring in piece.rings),
                       outset=outset)
    if piece.kind is PieceKind.MARK:
        mark = cast(Mark, piece.mark)
        moved = Mark(mark.point @ rot + shift, mark.xdir @ rot, mark.attribs, mark.block)
        return replace(piece, layer=layer, handle=name, mark=moved)
    width = piece.width
    if width:
        stretch = np.linalg.svd(rot[:2, :2], compute_uv=False)
        if float(stretch[0] - stretch[1]) > 1e-9 * float(stretch[0]):
            band = _band_image(piece, rot, shift, layer, name, outset)
            if band is not None:
                return band
        width = width * float(stretch[0])  # a rotation, mirror and uniform scale: the band stays a band
    return replace(piece, layer=layer, handle=name, data=piece.data @ rot + shift, width=width, outset=outset)


def _band_image(piece: Piece, rot: Coords, shift: Coords, layer: str | None, name: str, outset: float) -> Piece | None:
    """A wide polyline under a map that is not a similarity (a block scaled differently along x and y): its band
    (drawn width, square ends and mitred corners, as the walls are built) made in block coordinates, then mapped,
    as a polygon piece: the exact image, whose ends lean and whose widths differ by direction (a band made after
    the map, of one width, came out narrower along some directions and left the leaning ends' corners out)."""
    data = np.asarray(piece.data, dtype=float)
    if data.shape[1] > 2 and float(np.ptp(data[:, 2])) > 1e-9 * max(1.0, float(np.abs(data).max())):
        return None  # not in one horizontal plane (a tilted OCS): its band is not a band of these x, y
    band = shapely.buffer(shapely.linestrings(data[:, :2]), piece.width / 2.0, cap_style="square",
                          join_style="mitre")
    if not isinstance(band, shapely.Polygon) or band.is_empty:
        return None
    z = float(data[0, 2]) if data.shape[1] > 2 else 0.0
    rings = [np.asarray(band.exterior.coords)] + [np.asarray(r.coords) for r in band.interiors]
    mapped = tuple(np.column_stack([r[:, :2], np.full(len(r), z)]) @ rot + shift for r in rings)
    return polygon_piece(layer, mapped, name, piece.dxftype, outset)


def insert_matrix(dxf: "DXFNamespace", base_point: Coords) -> Coords:
    """The 4x4 row-vector matrix block coordinates -> container coordinates of a single INSERT."""
    extrusion = dxf.extrusion
    sx, sy, sz = float(dxf.xscale), float(dxf.yscale), float(dxf.zscale)
    if not (abs(extrusion[0]) < 1e-12 and abs(extrusion[1]) < 1e-12 and extrusion[2] > 0):
        from ezdxf.math import OCS, Matrix44

        ocs = OCS(extrusion)
        matrix = Matrix44.chain(
            Matrix44.translate(-base_point[0], -base_point[1], -base_point[2]),
            Matrix44.scale(sx, sy, sz),
            Matrix44.z_rotate(math.radians(float(dxf.rotation))),
            Matrix44.ucs(ocs.ux, ocs.uy, ocs.uz),
            Matrix44.translate(*ocs.to_wcs(dxf.insert)),
        )
        return np.array(list(matrix.rows()), dtype=float)
    angle = math.radians(float(dxf.rotation))
    cos, sin = math.cos(angle), math.sin(angle)
    rot = np.array(((cos * sx, sin * sx, 0.0), (-sin * sy, cos * sy, 0.0), (0.0, 0.0, sz)))
    matrix = np.zeros((4, 4))
    matrix[:3, :3] = rot
    matrix[3, :3] = np.array(tuple(dxf.insert), dtype=float) - base_point @ rot
    matrix[3, 3] = 1.0
    return matrix


def _base_point(conv: "Converter", name: str, block: "BlockLayout") -> Coords:
    base = conv.base_points.get(name)
    if base is None:
        definition = block.block
        point = tuple(definition.dxf.base_point) if definition is not None else (0.0, 0.0, 0.0)
        base = conv.base_points[name] = np.array(point, dtype=np.float64)
    return base


def _placed(conv: "Converter", name: str, copies: int) -> None:
    """Count ``copies`` placements of block ``name`` (by modelspace or by the block being read)."""
    if conv.block_stack:
        conv.block_children.setdefault(conv.block_stack[-1], Counter())[name] += copies
    else:
        conv.top_inserts[name] += copies


def insert(conv: "Converter", entity: "DXFGraphic", layer: str | None, tol: float, out: list[Piece],
           depth: int) -> None:
    """INSERT/MINSERT: markers for probe/dock layers, transformed block pieces for the rest.

    A reference on an ignored, off or frozen layer still places the entities of its block that are drawn on their
    own layers (a WALLS entity inside a door block stays a wall): only the block's layer-0 part takes the
    reference's layer and role (AutoCAD hides just that part of a block on an off layer; a frozen one is kept the
    same way here, since the walls it holds are built). The copies are budgeted before they are made.
    """
    ref = cast("Insert", entity)
    dxf = ref.dxf
    name, handle = str(dxf.name), str(dxf.handle)
    block = conv.block(name)
    if block is None:
        conv.lose(f"INSERT {one_line(handle)} on layer {one_line(layer or '0')}: block '{one_line(name)}' is not "
                  f"defined")
        return
    if _external(conv, name, block, f"INSERT {one_line(handle)} on layer {one_line(layer or '0')}"):
        return
    needs_mark = layer is None or conv.role(layer) in (LayerRole.PROBE, LayerRole.DOCK)
    base_point = _base_point(conv, name, block)
    rows, cols = copy_grid(conv, dxf, handle, layer)
    scale = max(abs(float(dxf.xscale)), abs(float(dxf.yscale)), 1e-12)
    if not math.isfinite(scale):
        copy_matrices(conv, dxf, base_point, handle, layer, rows, cols)  # names the loss
        return
    block_tol = tol if scale <= 1.0 else tol / 2.0 ** math.ceil(math.log2(scale))
    pieces = block_pieces(conv, name, block, block_tol, depth + 1)
    copies = rows * cols
    conv.count_pieces(copies * max(1, _size(conv, name, block_tol, pieces)), handle, name)
    vertices, marks = needed_size(conv, name, block_tol, pieces, layer)
    def what() -> str:
        return f"INSERT {one_line(handle)} of block '{one_line(name)}' on layer {one_line(layer or '0')}"

    conv.count_vertices(copies * vertices, lambda: f"{what()} ({copies:,} cop{'y' if copies == 1 else 'ies'})")
    if layer is not None:
        conv.count_markers(copies * (marks + int(needs_mark)), what)
    matrices = copy_matrices(conv, dxf, base_point, handle, layer, rows, cols)
    if matrices is None:
        return
    attribs = tuple((str(a.dxf.tag), str(a.dxf.text)) for a in ref.attribs) if needs_mark else ()
    _placed(conv, name, len(matrices))
    if layer is not None and conv.role(layer) is LayerRole.UNASSIGNED and _inherits_geometry(pieces):
        conv.unassigned_inserts[layer] += len(matrices)  # its layer-0 geometry would take the layer's (missing) role
    wanted = [(piece, layer if piece.layer is None else piece.layer) for piece in pieces]
    wanted = [(piece, effective) for piece, effective in wanted if conv.needed(piece.kind, effective)]
    for matrix in matrices:
        rot, shift = matrix[:3, :3], matrix[3, :3]
        if needs_mark:
            out.append(mark_piece(layer, Mark(base_point @ rot + shift, rot[0].copy(), attribs, name), handle))
        for piece, effective in wanted:
            out.append(transform(piece, rot, shift, effective, handle))


def needed_size(conv: "Converter", name: str, tol: float, pieces: list[Piece], layer: str | None) -> tuple[int, int]:
    """Vertices and markers one copy of block ``name`` places on ``layer`` (only pieces that matter; cached)."""
    key = (name, tol, layer)
    vertices = conv.block_vertices.get(key)
    marks = conv.block_marks.get(key)
    if vertices is None or marks is None:
        vertices = marks = 0
        for piece in pieces:
            effective = layer if piece.layer is None else piece.layer
            if conv.needed(piece.kind, effective):
                if piece.kind is PieceKind.MARK or piece.kind is PieceKind.POINT:
                    marks += piece.copies
                vertices += piece_vertices(piece)
        conv.block_vertices[key], conv.block_marks[key] = vertices, marks
    return vertices, marks


def _inherits_geometry(pieces: list[Piece]) -> bool:
    return any(p.layer is None and p.kind in (PieceKind.RING, PieceKind.LINE, PieceKind.POLY) for p in pieces)


def _size(conv: "Converter", name: str, tol: float, pieces: list[Piece]) -> int:
    size = conv.block_sizes.get((name, tol))
    if size is None:
        size = conv.block_sizes[(name, tol)] = sum(p.copies for p in pieces)
    return size


def copy_grid(conv: "Converter", dxf: "DXFNamespace", handle: str, layer: str | None) -> tuple[int, int]:
    """Rows and columns of copies of an INSERT (a MINSERT grid), checked against the ``pieces`` budget.

    MINSERT follows ezdxf: a zero spacing collapses its direction to one copy; a row or column count below 1
    is taken as 1 (with a warning).
    """
    rows, cols = int(dxf.get("row_count", 1)), int(dxf.get("column_count", 1))
    if rows == 1 and cols == 1:
        return 1, 1
    row_spacing, col_spacing = float(dxf.get("row_spacing", 0.0)), float(dxf.get("column_spacing", 0.0))
    if rows < 1 or cols < 1:
        conv.notes.append(f"MINSERT {one_line(handle)} on layer {one_line(layer or '0')}: {rows} row(s) x {cols} "
                          f"column(s) read as {max(1, rows)} x {max(1, cols)} (counts below 1 are taken as 1)")
    rows = max(1, rows) if row_spacing != 0.0 else 1
    cols = max(1, cols) if col_spacing != 0.0 else 1
    if rows * cols > conv.budgets.pieces:
        raise budget_error(conv.source, f"MINSERT {one_line(handle)} has {rows} x {cols} = {rows * cols} copies",
                           rows * cols, "pieces", conv.budgets.pieces)
    return rows, cols


def copy_matrices(conv: "Converter", dxf: "DXFNamespace", base_point: Coords, handle: str, layer: str | None,
                  rows: int = 1, cols: int = 1) -> list[Coords] | None:
    """The 4x4 matrices of the ``rows x cols`` copies of an INSERT (from :func:`copy_grid`); None when unusable."""
    def where() -> str:
        return f"{one_line(handle)} on layer {one_line(layer or '0')}"

    matrix = insert_matrix(dxf, base_point)
    if not abs(float(dxf.rotation)) <= MAX_ANGLE_DEG:
        conv.lose(f"INSERT {where()}: rotation {float(dxf.rotation)!r} is not a usable angle")
        return None
    if not bool(np.all(np.isfinite(matrix))):
        conv.lose(f"INSERT {where()}: non-finite insertion point, scale or rotation")
        return None
    if rows * cols == 1:
        return [matrix]
    row_spacing, col_spacing = float(dxf.get("row_spacing", 0.0)), float(dxf.get("column_spacing", 0.0))
    angle = math.radians(float(dxf.rotation))
    grid_x = (np.arange(cols, dtype=float) * col_spacing)[None, :].repeat(rows, 0).ravel()
    grid_y = (np.arange(rows, dtype=float) * row_spacing)[:, None].repeat(cols, 1).ravel()
    offsets = np.column_stack((grid_x * math.cos(angle) - grid_y * math.sin(angle),
                               grid_x * math.sin(angle) + grid_y * math.cos(angle), np.zeros(len(grid_x))))
    offsets = to_wcs(offsets, ocs_axes(dxf.extrusion))  # the grid lies in the INSERT's OCS
    if not bool(np.all(np.isfinite(offsets))):
        conv.lose(f"MINSERT {where()}: non-finite row or column spacing")
        return None
    matrices = np.repeat(matrix[None], len(offsets), axis=0)
    matrices[:, 3, :3] += offsets
    return list(matrices)


def plain_marker(conv: "Converter", entity: "DXFGraphic", layer: str, attribs: dict[str, Any],
                 row: tuple[float, ...], out: list[Piece]) -> bool:
    """Place a plain INSERT on a probe/dock layer as just its marker, when its block adds nothing else there.

    ``row`` is ``(x, y, z, xscale, yscale, zscale, rotation_deg)``. False (nothing done): use :func:`insert`.
    """
    name = str(attribs.get("name", ""))
    if not (all(math.isfinite(v) for v in row) and abs(row[6]) <= MAX_ANGLE_DEG):
        return False
    needs = conv.block_needs.get((name, layer))
    if needs is None:
        block = conv.block(name)
        if block is None:
            return False
        pieces = block_pieces(conv, name, block, conv.tolerance, 1)
        needs = conv.block_needs[(name, layer)] = any(
            conv.needed(p.kind, layer if p.layer is None else p.layer) for p in pieces)
        conv.block_sizes.setdefault((name, -1.0), max(1, sum(p.copies for p in pieces)))
    if needs:
        return False
    handle = str(attribs.get("handle", "?"))
    conv.count_pieces(conv.block_sizes[(name, -1.0)], handle, name)
    conv.count_markers(1, lambda: f"INSERT {one_line(handle)} on layer {one_line(layer)}")
    _placed(conv, name, 1)
    angle = math.radians(row[6])
    xdir = np.array((math.cos(angle) * row[3], math.sin(angle) * row[3], 0.0))
    texts = tuple((str(a.dxf.tag), str(a.dxf.text)) for a in cast("Insert", entity).attribs)
    out.append(mark_piece(layer, Mark(np.array(row[:3], dtype=float), xdir, texts, name), handle))
    return True


def _external(conv: "Converter", name: str, block: "BlockLayout", where: str) -> bool:
    """Whether block ``name`` is an external reference (XREF, or an overlay), which names a drawing Firetwin does
    not read: then its content (shelves, walls kept in a separate file, as CAD offices do) is lost, said so."""
    header = block.block
    if header is None or not (header.is_xref or header.is_xref_overlay):
        return False
    path = str(header.dxf.get("xref_path", "") or "")
    conv.lose(f"{where}: block '{one_line(name)}' is an external reference"
              + (f" to {one_line(path)!r}" if path else "")
              + ", which Firetwin does not read: bind it into the drawing in the CAD program (XREF, Bind) and export "
                "again")
    return True


def insert_batch(conv: "Converter", name: str, layer: str, handles: list[str], values: Coords, tol: float,
                 out: list[Piece]) -> None:
    """Place many plain modelspace INSERTs of one block at once (WCS extrusion, one copy, no attributes needed).

    ``values`` is ``(k, 7)``: insert x, y, z, xscale, yscale, zscale, rotation in degrees.
    """
    block = conv.block(name)
    if block is None:
        conv.lose(f"INSERT {handles_text(handles)} on layer {one_line(layer)}: block '{one_line(name)}' is not defined")
        return
    if _external(conv, name, block, f"INSERT {handles_text(handles)} on layer {one_line(layer)}"):
        return
    base_point = _base_point(conv, name, block)
    finite = np.all(np.isfinite(values), axis=1) & (np.abs(values[:, 6]) <= MAX_ANGLE_DEG)
    if not bool(np.all(finite)):
        for index in np.flatnonzero(~finite).tolist():
            conv.lose(f"INSERT {one_line(handles[index])} on layer {one_line(layer)}: non-finite insertion point, "
                      f"scale or rotation (or a rotation beyond {MAX_ANGLE_DEG:g} degrees)")
        handles = [h for h, ok in zip(handles, finite.tolist()) if ok]
        values = values[finite]
        if not len(values):
            return
    _placed(conv, name, len(values))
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
        pieces = block_pieces(conv, name, block, block_tol, 1)
        conv.count_pieces(len(chosen) * max(1, _size(conv, name, block_tol, pieces)), group_handles[0], name)
        vertices, _marks = needed_size(conv, name, block_tol, pieces, layer)
        conv.count_vertices(len(chosen) * vertices, lambda: f"{len(chosen):,} INSERTs of block '{one_line(name)}' "
                                                            f"on layer {one_line(layer)}")
        for piece in pieces:
            effective = layer if piece.layer is None else piece.layer
            if not conv.needed(piece.kind, effective):
                continue
            if piece.kind in (PieceKind.RING, PieceKind.LINE) and piece.handles is None and not piece.width \
                    and not piece.outset:
                data = np.einsum("nj,kji->kni", piece.data, group_rot) + group_shift[:, None, :]
                out.append(Piece(effective, piece.kind, data, "", piece.dxftype,
                                 tuple(f"{h}/{piece.handle}" for h in group_handles)))
            else:
                for index, handle in enumerate(group_handles):
                    out.append(transform(piece, group_rot[index], group_shift[index], effective, handle))


def block_pieces(conv: "Converter", name: str, block: "BlockLayout", tol: float, depth: int) -> list[Piece]:
    """The pieces of block ``name`` in block coordinates (layer None = inherits), flattened to ``tol``; cached."""
    key = (name, tol)
    cached = conv.block_cache.get(key)
    if cached is not None:
        return cached
    if name in conv.block_stack or depth > MAX_BLOCK_DEPTH:
        conv.lose(f"block '{one_line(name)}' references itself (or nests deeper than {MAX_BLOCK_DEPTH})")
        return []
    # a block read again at another tolerance must not count its losses and children twice
    seen_before = name in conv.blocks_read
    children = Counter(conv.block_children.get(name, Counter()))
    failures = list(conv.block_failures.get(name, []))
    conv.block_stack.append(name)
    pieces: list[Piece] = []
    try:
        for entity in block:
            try:
                raw_layer = str(entity.dxf.layer)
                dxftype = entity.dxftype()
            except Exception:
                raw_layer, dxftype = "0", "?"
            inner = None if raw_layer == "0" else raw_layer
            if inner is not None and dxftype != "INSERT" and not conv.wanted(inner):
                if dxftype not in ANNOTATION and conv.role(inner) is LayerRole.UNASSIGNED:
                    conv.block_layers.setdefault(inner, Counter())[dxftype] += 1
                continue
            conv.convert(entity, inner, tol, pieces, depth)
    finally:
        conv.block_stack.pop()
        if seen_before:
            conv.block_children[name], conv.block_failures[name] = children, failures
        conv.blocks_read.add(name)
    conv.block_cache[key] = pieces
    return pieces
