"""The one grid <-> world conversion of the planner: world metres to continuous cell units (and so to cells).

Kept apart from :mod:`planner.grid` so that the rasteriser (:mod:`planner.inflate`) and the grid share it without
importing each other.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["world_to_cell_units"]


def world_to_cell_units(coords: ArrayLike, origin_xy: tuple[float, float], cell_m: float) -> NDArray[np.float64]:
    """World ``(x, y)`` metres -> continuous cell units ``(u, v) = ((x - x0) / cell_m, (y - y0) / cell_m)``.

    The single world -> grid conversion: cell ``[row, col]`` is the unit square ``[col, col + 1] x [row, row + 1]``
    in these units (so ``u`` runs along columns and ``v`` along rows, and ``floor`` gives ``(col, row)``).

    Parameters
    ----------
    coords : (..., 2) array_like
        Points ``(x, y)`` in metres.
    origin_xy : (float, float)
        World ``(x0, y0)`` of the lower-left corner of cell ``[0, 0]``, metres.
    cell_m : float
        Cell edge length, metres.

    Returns
    -------
    (..., 2) float64 ndarray
        ``(u, v)`` in cells (column units, row units), same leading shape as ``coords``.

    Examples
    --------
    >>> world_to_cell_units([(1.25, 0.5)], (1.0, 0.0), 0.1).round(9).tolist()
    [[2.5, 5.0]]
    """
    arr = np.asarray(coords, dtype=np.float64)
    return (arr - np.asarray(origin_xy, dtype=np.float64)) / float(cell_m)
