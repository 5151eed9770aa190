"""The one mask-to-rectangles routine: cover the True cells of a ``[row, col]`` mask with few rectangles."""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def mask_rectangles(mask: NDArray[np.bool_]) -> NDArray[np.intp]:
    """Rectangles ``(k, 4)`` of ``(row0, row1, col0, col1)`` (half-open) that cover exactly the True cells.

    Runs along each row are found at once; runs with the same columns on consecutive rows merge into one
    rectangle. Used for the raster importer's polygons and for the report's cell layers.

    Examples
    --------
    >>> m = np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool)
    >>> mask_rectangles(m).tolist()
    [[0, 2, 0, 2], [2, 3, 2, 3]]
    """
    array = np.asarray(mask, dtype=bool)
    if array.ndim != 2:
        raise ValueError(f"mask must be a 2-D [row, col] array, got shape {array.shape}")
    rows, cols = array.shape
    padded = np.zeros((rows, cols + 2), dtype=np.int8)
    padded[:, 1:-1] = array
    change = np.diff(padded, axis=1)
    row, start = np.nonzero(change == 1)
    _, stop = np.nonzero(change == -1)
    if not len(row):
        return np.empty((0, 4), dtype=np.intp)
    order = np.lexsort((row, stop, start))  # group equal (start, stop), rows ascending
    row, start, stop = row[order], start[order], stop[order]
    new = np.ones(len(row), dtype=bool)
    new[1:] = (start[1:] != start[:-1]) | (stop[1:] != stop[:-1]) | (row[1:] != row[:-1] + 1)
    group = np.cumsum(new) - 1
    first = np.flatnonzero(new)
    last_row = np.zeros(len(first), dtype=np.intp)
    np.maximum.at(last_row, group, row)
    out = np.column_stack((row[first], last_row + 1, start[first], stop[first])).astype(np.intp)
    ordered: NDArray[np.intp] = out[np.lexsort((out[:, 2], out[:, 0]))]
    return ordered
