"""The planner kernels' shared vocabulary: the typed njit wrapper, move-set codes, the eight directions, the
per-cell neighbour mask and THE move table (the 8-safe corner rule), and the same rule for value fields.

Conventions of every kernel module (:mod:`planner._search_kernels`, :mod:`planner._costfield_kernels`, ...):

* Search grids are *padded*: a one-cell blocked border around the grid, flattened, so neighbour offsets never
  leave the array (no bounds checks in the inner loop). A padded flat index is ``(row + 1) * (W + 2) + col + 1``.
* Moves are encoded as ints: 0 = "4", 1 = "8", 2 = "8-safe". Every search over free/blocked cells (A*, JPS, the
  cost field, the flood fill) reads a per-cell neighbour mask (:func:`neighbour_mask`, bit k = neighbour
  ``(DIR_DR[k], DIR_DC[k])`` free) through the 256-entry table of its move set (:func:`move_table`), so the corner
  rule is written once and costs one table look-up per expanded cell; searches over values (the bottleneck
  searches) use :func:`step_value`, the same rule for a value field.
* All kernels use ``cache=True`` so a second process loads the machine code from ``__pycache__``.
"""
from __future__ import annotations

import math
from typing import Any, Callable, TypeVar, cast

import numpy as np
import numba
from numpy.typing import NDArray

_F = TypeVar("_F", bound=Callable[..., Any])


def njit(**options: Any) -> Callable[[_F], _F]:
    """``numba.njit(**options)`` typed for mypy (numba ships no stubs): the decorated kernel keeps its signature."""
    return cast(Callable[[_F], _F], numba.njit(**options))


SQRT2 = math.sqrt(2.0)

MOVES_4 = 0
MOVES_8 = 1
MOVES_8_SAFE = 2



#: direction k of the move mask: padded-flat offset is DIR_DR[k] * wp + DIR_DC[k]. 0-3 orthogonal, 4-7 diagonal.
DIR_DR = (0, 0, 1, -1, 1, 1, -1, -1)
DIR_DC = (1, -1, 0, 0, 1, -1, 1, -1)


@njit(cache=True, nogil=True)
def neighbour_mask(free: NDArray[np.uint8], wp: int) -> NDArray[np.uint8]:
    """Per-cell neighbour mask of a padded flat grid: bit k set when the cell and its neighbour k are free.

    One mask serves every move set: :func:`move_table` turns it into the allowed moves (``table[mask[n]]``), which
    adds the 8-safe corner rule from the cell's own orthogonal bits. Blocked and border cells get 0.
    """
    n_cells = free.shape[0]
    hp = n_cells // wp
    out = np.zeros(n_cells, np.uint8)
    for r in range(1, hp - 1):
        base = r * wp
        for c in range(1, wp - 1):
            n = base + c
            if free[n] == 0:
                continue
            bits = free[n + 1] | (free[n - 1] << 1) | (free[n + wp] << 2) | (free[n - wp] << 3)
            bits |= (free[n + wp + 1] << 4) | (free[n + wp - 1] << 5) | (free[n - wp + 1] << 6) | (free[n - wp - 1] << 7)
            out[n] = bits
    return out


def move_table(moves: int) -> NDArray[np.uint8]:
    """(256,) uint8 lookup, read-only: ``table[neighbour_mask]`` has bit k set when move k is allowed under ``moves``.

    "8": every free neighbour; "4": the orthogonal ones; "8-safe": a diagonal also needs both orthogonal neighbours
    free (bits 0-3 of the same mask), so the path never passes a blocked corner.

    Examples
    --------
    >>> int(move_table(MOVES_8_SAFE)[0b00010101]), int(move_table(MOVES_8_SAFE)[0b00010001])
    (21, 1)
    """
    bits = np.arange(256, dtype=np.int64)
    if moves == MOVES_4:
        table = bits & 0x0F
    elif moves == MOVES_8:
        table = bits
    else:
        e, w, s, nn = bits & 1, (bits >> 1) & 1, (bits >> 2) & 1, (bits >> 3) & 1
        corner = ((s & e) << 4) | ((s & w) << 5) | ((nn & e) << 6) | ((nn & w) << 7)
        table = bits & (0x0F | corner)
    out = table.astype(np.uint8)
    out.setflags(write=False)
    return out


#: direction index k of a unit step (dr, dc): DIR_OF[(dr + 1) * 3 + dc + 1] (-1 for (0, 0))
DIR_OF = (7, 3, 6, 1, -1, 0, 5, 2, 4)


@njit(cache=True, nogil=True)
def offsets(wp: int) -> NDArray[np.int64]:
    """(8,) int64 padded-flat offset of each direction k."""
    return np.array(DIR_DR, np.int64) * wp + np.array(DIR_DC, np.int64)


@njit(cache=True, nogil=True, inline="always")
def step_value(value: NDArray[np.float64], n: int, k: int, wp: int, moves: int) -> tuple[float, int]:
    """Value of the step from ``n`` in direction ``k`` and the padded index of the cell that sets it: the target,
    or under "8-safe" one of a diagonal's two orthogonal neighbours when that is smaller."""
    dr = (0, 0, 1, -1, 1, 1, -1, -1)[k]
    dc = (1, -1, 0, 0, 1, -1, 1, -1)[k]
    cell = n + dr * wp + dc
    v = value[cell]
    if k >= 4 and moves == MOVES_8_SAFE:
        side = n + dc
        if value[side] < v:
            v = value[side]
            cell = side
        side = n + dr * wp
        if value[side] < v:
            v = value[side]
            cell = side
    return v, cell
