"""Compiled line of sight (exact supercover) and the path smoothings (paper section 2.2.2, and node by node)."""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from planner._moves import njit


# ------------------------------------------------------------------------------------------------ line of sight
@njit(cache=True, nogil=True)
def line_of_sight_kernel(blocked: NDArray[np.bool_], r0: int, c0: int, r1: int, c1: int) -> bool:
    """Exact supercover walk between the centres of cells (r0, c0) and (r1, c1) of a 2-D bool grid.

    Every cell whose closed square the closed segment touches is checked; when the segment passes exactly through a
    cell corner all four cells around it are checked (the two "side" cells plus the diagonal one).
    """
    dc = c1 - c0
    dr = r1 - r0
    nc = abs(dc)
    nr = abs(dr)
    sc = 1 if dc > 0 else -1
    sr = 1 if dr > 0 else -1
    r = r0
    c = c0
    if blocked[r, c]:
        return False
    ic = 0
    ir = 0
    while ic < nc or ir < nr:
        # compare the parameter of the next vertical boundary (ic + 0.5) / nc with the next horizontal one
        decision = (1 + 2 * ic) * nr - (1 + 2 * ir) * nc
        if decision == 0:  # exactly through a corner: the two side cells are touched too
            if blocked[r, c + sc] or blocked[r + sr, c]:
                return False
            c += sc
            r += sr
            ic += 1
            ir += 1
        elif decision < 0:
            c += sc
            ic += 1
        else:
            r += sr
            ir += 1
        if blocked[r, c]:
            return False
    return True


# -------------------------------------------------------------------------------------------------- smoothing
@njit(cache=True, nogil=True)
def check_path(blocked: NDArray[np.bool_], cells: NDArray[np.int64]) -> tuple[int, int]:
    """Validate a grid path in one pass: returns ``(code, index)`` of the first problem in path order.

    code 0 = valid (index -1); 1 = ``cells[index]`` is outside the grid; 2 = ``cells[index]`` is blocked;
    3 = ``cells[index]`` and ``cells[index + 1]`` are not 8-neighbours (Chebyshev distance != 1).
    """
    rows, cols = blocked.shape
    k = cells.shape[0]
    for i in range(k):
        r = cells[i, 0]
        c = cells[i, 1]
        if r < 0 or r >= rows or c < 0 or c >= cols:
            return 1, i
        if blocked[r, c]:
            return 2, i
        if i > 0:
            dr = abs(r - cells[i - 1, 0])
            dc = abs(c - cells[i - 1, 1])
            if max(dr, dc) != 1:
                return 3, i - 1
    return 0, -1


@njit(cache=True, nogil=True)
def _inflection_flags(cells: NDArray[np.int64], criterion: int) -> NDArray[np.bool_]:
    """Flag interior nodes that are inflection points. criterion 0 = direction change, 1 = paper eq. (2)."""
    k = cells.shape[0]
    flags = np.zeros(k, np.bool_)
    for i in range(1, k - 1):
        ar = cells[i, 0] - cells[i - 1, 0]
        ac = cells[i, 1] - cells[i - 1, 1]
        br = cells[i + 1, 0] - cells[i, 0]
        bc = cells[i + 1, 1] - cells[i, 1]
        if criterion == 0:
            flags[i] = ar != br or ac != bc
        else:
            flags[i] = (ar * ar + ac * ac) != (br * br + bc * bc)
    return flags


@njit(cache=True, nogil=True)
def smooth_inflection_floyd(
    blocked: NDArray[np.bool_], cells: NDArray[np.int64], criterion: int
) -> tuple[NDArray[np.int64], int]:
    """The paper's inflection-first Floyd smoothing (section 2.2.2), backtracking from the goal.

    Returns (indices into cells, start first; number of line-of-sight checks).
    """
    k = cells.shape[0]
    flags = _inflection_flags(cells, criterion)
    flags[0] = True  # the origin closes the list; the termination is the first anchor
    keep = np.empty(k, np.int64)
    nkeep = 0
    checks = 0
    anchor = k - 1
    keep[nkeep] = anchor
    nkeep += 1
    while anchor > 0:
        last = anchor  # last visible inflection point (or the anchor itself)
        cand = anchor - 1
        fixed = -1
        while True:
            while cand > 0 and not flags[cand]:
                cand -= 1
            checks += 1
            if line_of_sight_kernel(blocked, cells[anchor, 0], cells[anchor, 1], cells[cand, 0], cells[cand, 1]):
                last = cand
                if cand == 0:
                    fixed = 0
                    break
                cand -= 1
                continue
            # blocked at inflection point `cand`: walk back node by node toward `last`
            node = cand + 1
            while node < last:
                checks += 1
                if line_of_sight_kernel(blocked, cells[anchor, 0], cells[anchor, 1], cells[node, 0], cells[node, 1]):
                    break
                node += 1
            if node == anchor:  # nothing visible (only for "8" corner cuts): keep the raw step
                node = anchor - 1
            fixed = node
            break
        anchor = fixed
        keep[nkeep] = anchor
        nkeep += 1
    out = np.empty(nkeep, np.int64)
    for i in range(nkeep):
        out[i] = keep[nkeep - 1 - i]
    return out, checks


@njit(cache=True, nogil=True)
def smooth_all_nodes(blocked: NDArray[np.bool_], cells: NDArray[np.int64]) -> tuple[NDArray[np.int64], int]:
    """Node-by-node greedy backtracking from the goal (the paper's references [30, 32]), for comparison."""
    k = cells.shape[0]
    keep = np.empty(k, np.int64)
    nkeep = 0
    checks = 0
    anchor = k - 1
    keep[nkeep] = anchor
    nkeep += 1
    while anchor > 0:
        node = anchor - 1
        while node > 0:
            checks += 1
            if line_of_sight_kernel(blocked, cells[anchor, 0], cells[anchor, 1], cells[node - 1, 0], cells[node - 1, 1]):
                node -= 1
            else:
                break
        anchor = node
        keep[nkeep] = anchor
        nkeep += 1
    out = np.empty(nkeep, np.int64)
    for i in range(nkeep):
        out[i] = keep[nkeep - 1 - i]
    return out, checks
