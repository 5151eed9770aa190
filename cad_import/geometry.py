"""Pure geometry helpers of the importer: curve flattening, ring nesting and polygon assembly.

Nothing here imports ezdxf; coordinates are numpy arrays (``(n, 2)`` or ``(n, 3)`` floats, drawing units or metres
as stated per function).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from cad_import.records import Coords

def arc_segments(radius: float, span_rad: float, tolerance: float, *, max_segments: int = 4096) -> int:
    """Number of chords so that a circular arc deviates at most ``tolerance`` (same units as ``radius``).

    At most ``max_segments`` (a huge radius against a small tolerance would need millions of chords).

    Raises
    ------
    ValueError
        For a non-finite radius, span or tolerance.

    Examples
    --------
    >>> arc_segments(1.0, 2 * math.pi, 0.01) >= 22
    True
    >>> arc_segments(1e20, 2 * math.pi, 0.01)
    4096
    """
    if not (math.isfinite(radius) and math.isfinite(span_rad) and math.isfinite(tolerance)):
        raise ValueError(f"arc_segments needs finite values, got radius={radius!r}, span={span_rad!r}, "
                         f"tolerance={tolerance!r}")
    quarter = max(1, int(math.ceil(abs(span_rad) / (math.pi / 2))))
    if abs(radius) <= tolerance or tolerance <= 0:
        return min(max_segments, max(4, int(math.ceil(abs(span_rad) / (math.pi / 4)))))
    step = 2.0 * math.acos(1.0 - tolerance / abs(radius))
    if step <= 0.0:  # tolerance below the float resolution of the radius
        return max_segments
    return min(max_segments, max(quarter, int(math.ceil(abs(span_rad) / step))))


def _ragged(arrays: Sequence[Coords]) -> tuple[Coords, NDArray[np.intp]]:
    lengths = np.fromiter((len(a) for a in arrays), dtype=np.intp, count=len(arrays))
    coords = np.concatenate([a[:, :2] for a in arrays]) if arrays else np.empty((0, 2))
    return coords, np.repeat(np.arange(len(arrays)), lengths)


def ring_polygons(rings: Sequence[Coords]) -> NDArray[np.object_]:
    """Polygons from closed rings (each ``(n, >=2)``, n >= 3 distinct points; closing point optional), vectorised."""
    if not rings:
        return np.empty(0, dtype=object)
    coords, index = _ragged(rings)
    polygons: NDArray[np.object_] = shapely.polygons(shapely.linearrings(coords, indices=index))
    return polygons


def line_strings(lines: Sequence[Coords]) -> NDArray[np.object_]:
    """Line strings from open polylines (each ``(n, >=2)``, n >= 2), vectorised."""
    if not lines:
        return np.empty(0, dtype=object)
    coords, index = _ragged(lines)
    strings: NDArray[np.object_] = shapely.linestrings(coords, indices=index)
    return strings


def polygonal(geometry: BaseGeometry) -> Polygon | MultiPolygon:
    """The polygonal part (area > 0) of any geometry, as a Polygon or MultiPolygon (possibly empty).

    Collections are opened all the way down: ``make_valid`` of a self-intersecting ring can return a
    GeometryCollection holding a MultiPolygon, whose polygons must not be lost.
    """
    parts = shapely.get_parts(geometry)
    while len(parts) and bool(np.any(shapely.get_type_id(parts) >= 4)):  # multi-part or collection: open it
        parts = shapely.get_parts(parts)
    parts = [g for g in parts if isinstance(g, Polygon) and g.area > 0]
    if not parts:
        return Polygon()
    if len(parts) == 1:
        return parts[0]
    return shapely.union_all(parts)


def nesting_depths(polygons: NDArray[np.object_]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """How deep each polygon is nested inside the others, and the (container, contained) pairs.

    Returns
    -------
    depth : ndarray of int, shape (n,)
        Number of other, larger polygons that contain polygon ``i`` (boundaries may touch).
    pairs : ndarray of int, shape (2, k)
        ``pairs[0][m]`` contains ``pairs[1][m]``.
    """
    count = len(polygons)
    if count < 2:
        return np.zeros(count, dtype=np.intp), np.empty((2, 0), dtype=np.intp)
    tree = shapely.STRtree(polygons)
    outer, inner = tree.query(polygons)  # envelopes that intersect; the predicate only where envelopes nest
    box = shapely.bounds(polygons)
    nested = ((outer != inner) & (box[outer, 0] <= box[inner, 0]) & (box[outer, 1] <= box[inner, 1])
              & (box[outer, 2] >= box[inner, 2]) & (box[outer, 3] >= box[inner, 3]))
    outer, inner = outer[nested], inner[nested]
    # a ring drawn against the inside of another (a partition wall touching the room's outline) is inside it:
    # ``contains`` (boundaries may touch) with a strictly larger area, so that equal rings do not nest
    area = shapely.area(polygons)
    keep = shapely.contains(polygons[outer], polygons[inner]) & (area[outer] > area[inner] * (1 + 1e-12))
    pairs = np.vstack((outer[keep], inner[keep])).astype(np.intp)
    depth = np.bincount(pairs[1], minlength=count).astype(np.intp)
    return depth, pairs


def even_odd(polygons: NDArray[np.object_], *, max_depth: int | None = None,
             outsets: NDArray[np.float64] | None = None, made_solid: list[int] | None = None) -> list[BaseGeometry]:
    """Resolve nested closed rings by even-odd parity: a ring inside an odd number of others is a hole, unless its
    boundary touches the ring it lies in.

    Each ring at an even depth becomes a polygon minus its direct children (the rings one level deeper inside it);
    overlapping rings that do not contain each other stay separate (the caller unions them). A ring at an odd depth
    that touches its container's boundary (a rack's bays drawn against its outline, a partition against a room's
    wall) is solid, not a hole: parity there would cut the shape open onto its outside (a rack whose bays tile its
    outline would vanish), and an obstacle drawn on an obstacle is still one. A hole strictly inside its ring (the
    inner outline of a perimeter wall), or touching it at points only, stays a hole.

    Parameters
    ----------
    polygons : ndarray of Polygon
        Valid polygons, one per closed ring (coordinates in any one unit).
    max_depth : int, optional
        Rings nested deeper than this are dropped (hatch styles "outermost" = 1 and "ignore" = 0).
    outsets : ndarray of float, optional
        Per ring, how far its chords may lie inside the true curve: a solid ring grows by it, a hole ring shrinks
        by it (mitred), so that the solid area is never smaller than drawn.
    made_solid : list of int, optional
        Receives the indices of the odd rings kept solid because they lie along their container's boundary and
        cover most of it (the caller names them in a warning: a wall drawn as two outlines with an opening, not a
        rack's bay).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> parts = even_odd(np.array([box(0, 0, 10, 10), box(1, 1, 9, 9), box(4, 4, 6, 6)]))
    >>> round(sum(p.area for p in parts), 6)
    40.0
    >>> round(shapely.union_all(even_odd(np.array([box(0, 0, 10, 1), box(0, 0, 5, 1), box(5, 0, 10, 1)]))).area, 6)
    10.0
    """
    depth, pairs = nesting_depths(polygons)
    direct = pairs[:, depth[pairs[1]] == depth[pairs[0]] + 1] if pairs.shape[1] else pairs
    solid = depth % 2 == 0
    odd = direct[:, ~solid[direct[1]]] if direct.shape[1] else direct
    if odd.shape[1]:  # an odd ring along its container's boundary (a shared edge, not a point) is solid
        containers, which = np.unique(odd[0], return_inverse=True)  # each container's boundary buffered once
        box = shapely.bounds(polygons[containers])
        size = np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1])
        eps = 1e-9 * size + 1e-12 * np.maximum(1.0, np.abs(box).max(axis=1))  # a rotated block's rounding
        bands = shapely.buffer(shapely.boundary(polygons[containers]), eps)
        inner = polygons[odd[1]]
        near = shapely.intersection(shapely.boundary(inner), bands[which])
        along = shapely.length(near) > 1e-4 * size[which]  # a shared edge, not the sliver by a point where edges meet
        solid[odd[1][along]] = True
        if made_solid is not None:  # named when it covers most of its container: a wall with an opening, not a bay
            large = along & (shapely.area(inner) >= 0.8 * shapely.area(polygons[odd[0]]))
            made_solid.extend(sorted(set(odd[1][large].tolist())))
    if outsets is not None and bool(np.any(outsets > 0)):
        grown = np.flatnonzero(outsets > 0)
        polygons = polygons.copy()
        signs = np.where(solid[grown], 1.0, -1.0)
        polygons[grown] = shapely.buffer(polygons[grown], outsets[grown] * signs, join_style="mitre")
    if not pairs.shape[1]:
        return list(polygons)
    children: dict[int, list[int]] = {}
    for outer, inner in zip(direct[0].tolist(), direct[1].tolist()):
        if not solid[inner]:
            children.setdefault(outer, []).append(inner)
    result: list[BaseGeometry] = []
    for index, polygon in enumerate(polygons):
        level = int(depth[index])
        if not solid[index] or (max_depth is not None and level > max_depth):
            continue
        inner = children.get(index)
        if inner and (max_depth is None or level + 1 <= max_depth):
            polygon = shapely.difference(polygon, shapely.union_all(polygons[inner]))
        result.append(polygon)
    return result


def nest_rings_2d(rings: Sequence[Coords], *, max_depth: int | None = None) -> list[list[int]]:
    """Group closed 2-D rings into polygons by even-odd nesting: a list of ``[shell, hole, hole, ...]`` ring indices.

    Used for hatch boundary paths, where the result is transformed further as coordinates. Rings with fewer than
    three points are skipped.
    """
    usable = [i for i, ring in enumerate(rings) if len(ring) >= 3]
    if not usable:
        return []
    polygons = shapely.make_valid(ring_polygons([rings[i] for i in usable]))
    depth, pairs = nesting_depths(polygons)
    groups: dict[int, list[int]] = {}
    for local, level in enumerate(depth.tolist()):
        if level % 2 == 0 and (max_depth is None or level <= max_depth):
            groups[local] = [usable[local]]
    for outer, inner in zip(pairs[0].tolist(), pairs[1].tolist()):
        if depth[inner] == depth[outer] + 1 and outer in groups and (max_depth is None or depth[inner] <= max_depth):
            groups[outer].append(usable[inner])
    return list(groups.values())


def _coverage_union(parts: NDArray[np.object_]) -> Polygon | MultiPolygon | None:
    """The union of polygons that only touch (a coverage, e.g. shelves side by side), or None when they do not.

    ``shapely.coverage_union_all`` is several times faster than an overlay union but defined only for a coverage
    (no overlaps, matching shared edges); its result is accepted only when it is valid and has the summed area and
    the joint envelope of the parts, which an overlap or a mismatched edge breaks. None: use the general union.
    """
    areas = shapely.area(parts)
    total = float(areas.sum())
    try:
        merged = shapely.coverage_union_all(parts)
    except shapely.errors.GEOSException:
        return None
    if not (merged.is_valid and abs(merged.area - total) <= 1e-9 * max(total, 1e-300)):
        return None
    box = shapely.bounds(parts)
    envelope = (box[:, 0].min(), box[:, 1].min(), box[:, 2].max(), box[:, 3].max())
    if not np.allclose(merged.bounds, envelope, rtol=0.0, atol=1e-9 * max(1.0, float(np.abs(box).max()))):
        return None
    pieces = [g for g in shapely.get_parts(merged) if isinstance(g, Polygon) and g.area > 0]
    if len(pieces) == 1:
        return pieces[0]
    return MultiPolygon(pieces)


def fast_union(geometries: Sequence[BaseGeometry] | NDArray[np.object_], *,
               try_coverage: bool = True) -> Polygon | MultiPolygon:
    """Union of many polygons, done per cluster of mutually touching pieces (much faster than one big union).

    The result is valid when the parts are (disjoint clusters; each cluster unioned by GEOS or checked as a
    coverage). The polygonal parts are grouped into connected components of the "intersects" relation (STRtree); a part that
    touches nothing is kept as it is, each larger component is unioned on its own, and the disjoint results form
    the MultiPolygon.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> round(fast_union([box(0, 0, 2, 1), box(1, 0, 3, 1), box(5, 5, 6, 6)]).area, 6)
    4.0
    """
    parts = shapely.get_parts(np.asarray(list(geometries), dtype=object))
    parts = parts[(shapely.get_type_id(parts) == 3) & (shapely.area(parts) > 0)]
    if len(parts) == 0:
        return Polygon()
    if len(parts) == 1:
        return parts[0]
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    covered = _coverage_union(parts) if try_coverage else None
    if covered is not None:
        return covered
    tree = shapely.STRtree(parts)
    pairs = tree.query(parts, predicate="intersects")
    count = len(parts)
    graph = coo_matrix((np.ones(pairs.shape[1], dtype=np.int8), (pairs[0], pairs[1])), shape=(count, count))
    _, labels = connected_components(graph, directed=False)
    order = np.argsort(labels, kind="stable")
    groups = np.split(order, np.flatnonzero(np.diff(labels[order])) + 1)
    result: list[BaseGeometry] = []
    for group in groups:
        if len(group) == 1:
            result.append(parts[group[0]])
        else:
            merged = shapely.union_all(parts[group])
            result.extend(g for g in shapely.get_parts(merged) if isinstance(g, Polygon) and g.area > 0)
    if len(result) == 1:
        return result[0]
    return MultiPolygon(result)
