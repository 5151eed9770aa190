"""Exact rasterisation and Euclidean inflation of polygon obstacles.

For every cell the distance from its closed square ("conservative") or its centre ("centre") to the obstacle
geometry is computed exactly, within a band of ``clearance + one cell`` around every polygon edge (segment-to-box
distance in a numba kernel), and cells inside a polygon get 0 (even-odd scanline fill of the cell centres). A cell
is blocked when that distance is 0 (it touches or overlaps an obstacle) or below the clearance. So under
"conservative" every free cell's whole square is at least ``clearance_m`` from every obstacle, and any segment that
only touches free cells (line of sight) keeps that clearance everywhere, not just at its vertices.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from basis.checks import check_finite
from planner import _kernels
from planner.cells import world_to_cell_units
from planner.types import Rasterisation


def guaranteed_clearance(clearance_m: float, cell_m: float, rasterisation: str) -> float:
    """The clearance a line-of-sight path on such a grid is guaranteed to have, metres.

    "conservative": every point of the path lies in a free cell's square, which is ``>= clearance_m`` from every
    obstacle, so the guarantee is ``clearance_m``. "centre": a point of the path lies in the closed square of a
    free cell whose centre is ``>= clearance_m`` away, and the point is at most half a diagonal (``cell_m / sqrt(2)``)
    from that centre, so the guarantee is ``clearance_m - cell_m / sqrt(2)`` (negative: the path may enter an obstacle
    by up to that depth). Both bounds are tight up to the discretisation.
    """
    mode = Rasterisation.parse(rasterisation, "rasterisation")
    if mode is Rasterisation.CONSERVATIVE:
        return float(clearance_m)
    return float(clearance_m) - float(cell_m) / math.sqrt(2.0)


def _edges_in_cell_units(geometry: Any, origin_xy: tuple[float, float], cell_m: float) -> NDArray[np.float64]:
    """All ring edges of the geometry as an (E, 4) array ``x0, y0, x1, y1`` in cell units."""
    boundary = shapely.boundary(geometry)
    parts = shapely.get_parts(boundary)
    if len(parts) == 0:
        return np.zeros((0, 4), np.float64)
    coords, index = shapely.get_coordinates(parts, return_index=True)
    coords = world_to_cell_units(coords, origin_xy, cell_m)
    same = index[1:] == index[:-1]
    edges = np.concatenate([coords[:-1][same], coords[1:][same]], axis=1)
    return np.ascontiguousarray(edges, dtype=np.float64)


def distance_field(
    geometry: Any,
    origin_xy: tuple[float, float],
    shape: tuple[int, int],
    cell_m: float,
    clip_m: float,
    *,
    square: bool = True,
) -> NDArray[np.float32]:
    """Exact distance from each cell (its square, or its centre when ``square`` is False) to ``geometry``, metres.

    Returns an ``(H, W)`` float32 array clipped at ``clip_m``; 0 where the cell touches/overlaps (square) or lies
    inside (centre) the geometry.
    """
    rows, cols = shape
    edges = _edges_in_cell_units(geometry, origin_xy, cell_m)
    clip_cells = clip_m / cell_m
    field = np.full((rows, cols), clip_cells, dtype=np.float64)
    _kernels.distance_band(edges, rows, cols, clip_cells, square, field)
    inside = _kernels.centres_inside(edges, rows, cols)
    field[inside] = 0.0
    field *= cell_m
    return field.astype(np.float32)


def _blocked_from_field(field: NDArray[np.float32], clearance_m: float) -> NDArray[np.bool_]:
    return (field <= 0.0) | (field < np.float32(clearance_m))


def _validate(cell_m: object, clearance_m: object) -> tuple[float, float]:
    """``(cell_m, clearance_m)`` as floats; ConfigError unless a positive and a non-negative length in metres."""
    return check_finite(cell_m, "cell_m", positive=True), check_finite(clearance_m, "clearance_m", non_negative=True)
