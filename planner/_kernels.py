"""Compiled numba kernels: neighbour mask, A*, Jump Point Search, bottleneck search, supercover line of sight, smoothing,
rasterisation.

Everything here works on plain arrays; the public wrappers in the sibling modules validate inputs and convert units.
All kernels use ``cache=True`` so a second process loads the machine code from ``__pycache__`` instead of compiling.

Conventions
-----------
* Search grids are *padded*: a one-cell blocked border around the grid, flattened, so neighbour offsets never
  leave the array (no bounds checks in the inner loop). A padded flat index is ``(row + 1) * (W + 2) + col + 1``.
* Moves are encoded as ints: 0 = "4", 1 = "8", 2 = "8-safe". The searches read a per-cell neighbour mask
  (:func:`neighbour_mask`, bit k = neighbour ``(DIR_DR[k], DIR_DC[k])`` free) through a 256-entry table per move set
  (:func:`move_table`), so the corner rule costs one table look-up per expanded cell.
* Rasterisation works in *cell units* relative to the grid origin: cell ``[r, c]`` is the square
  ``[c, c + 1] x [r, r + 1]`` and its centre is ``(c + 0.5, r + 0.5)``.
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


# ------------------------------------------------------------------------------------------------------------ A*
#: tie-breaking weight on h: key = g + h * (1 + TIE_WEIGHT), so among equal f the node nearer the goal (larger g)
#: pops first. This is weighted A* with weight 1 + 1e-9: the cost found is at most C* * (1 + 1e-9), i.e. within
#: 1e-5 cells for paths under 10^4 cells, far below the smallest gap between two distinct grid path costs
#: a + b*sqrt(2) of that size, so the cost is exactly optimal (checked on MovingAI in the tests).
TIE_WEIGHT = 1e-9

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


@njit(cache=True, nogil=True, inline="always")
def _before(heap: NDArray[np.float64], key: float, n: float, j: int, lex: bool) -> bool:
    """Whether ``(key, n)`` orders before entry ``j``: by key, and with ``lex`` by node among equal keys."""
    kj = heap[2 * j]
    return key < kj or (lex and key == kj and n < heap[2 * j + 1])


@njit(cache=True, nogil=True, inline="always")
def _hpush(heap: NDArray[np.float64], size: int, key: float, n: int, lex: bool = False) -> int:
    """4-ary min-heap push (hole sift-up); returns the new size. Capacity is the caller's job.

    ``heap`` is one float64 array of interleaved ``(key, node)`` pairs (``heap[2 i]`` key, ``heap[2 i + 1]`` node;
    flat indices are exact in float64): a sift step touches one array, the four children share a cache line.
    With ``lex`` (a literal at the call site: inlined, no cost without it) entries of equal keys pop in node order,
    so the pop order is a total order of ``(key, node)`` that does not depend on what else is in the heap.
    """
    i = size
    fn = float(n)
    while i > 0:
        parent = (i - 1) >> 2
        if _before(heap, key, fn, parent, lex):
            heap[2 * i] = heap[2 * parent]
            heap[2 * i + 1] = heap[2 * parent + 1]
            i = parent
        else:
            break
    heap[2 * i] = key
    heap[2 * i + 1] = fn
    return size + 1


@njit(cache=True, nogil=True, inline="always")
def _hpop(heap: NDArray[np.float64], size: int, lex: bool = False) -> int:
    """4-ary min-heap: remove the top (read ``heap[1]`` before calling); returns the new size."""
    size -= 1
    if size == 0:
        return 0
    key = heap[2 * size]
    n = heap[2 * size + 1]
    i = 0
    while True:
        first = 4 * i + 1
        if first >= size:
            break
        best = first
        last = first + 4
        if last > size:
            last = size
        for j in range(first + 1, last):
            if _before(heap, heap[2 * j], heap[2 * j + 1], best, lex):
                best = j
        bk = heap[2 * best]
        if bk < key or (lex and bk == key and heap[2 * best + 1] < n):
            heap[2 * i] = heap[2 * best]
            heap[2 * i + 1] = heap[2 * best + 1]
            i = best
        else:
            break
    heap[2 * i] = key
    heap[2 * i + 1] = n
    return size


@njit(cache=True, nogil=True)
def _grow(heap: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """A heap array of twice the capacity holding the first ``size`` entries."""
    out = np.empty(2 * heap.shape[0], np.float64)
    out[: 2 * size] = heap[: 2 * size]
    return out


@njit(cache=True, nogil=True, inline="always")
def _octile(dr: int, dc: int) -> float:
    if dr < dc:
        return dc + (SQRT2 - 1.0) * dr
    return dr + (SQRT2 - 1.0) * dc


# long function: over 80 lines only through its docstring (63 lines of code)
@njit(cache=True, nogil=True)
def astar_padded(  # numba kernel: one loop, splitting it would cost a call per expansion
    neighbours: NDArray[np.uint8],
    table: NDArray[np.uint8],
    wp: int,
    start: int,
    goal: int,
    four: bool,
    g: NDArray[np.float64],
    parent: NDArray[np.int32],
    state: NDArray[np.uint8],
    heap_capacity: int,
) -> tuple[bool, int, float]:
    """A* on a padded flat grid with a per-cell neighbour mask.

    Parameters
    ----------
    neighbours : (Hp*Wp,) uint8, :func:`neighbour_mask` of the grid; border cells are 0.
    table : (256,) uint8, :func:`move_table` of the move set.
    wp : int, padded width.
    start, goal : int, padded flat indices.
    four : bool, True for "4" (Manhattan heuristic), else octile.
    g : (N,) float64 scratch; parent : (N,) int32 scratch; state : (N,) uint8 all zero on entry
        (0 = new, 1 = open, 2 = closed).
    heap_capacity : int, initial heap entries (grows by doubling, checked once per expansion).

    Returns
    -------
    (found, expanded, cost)

    Notes
    -----
    Lazy deletion: an improved open node is pushed again. With a consistent heuristic the better copy always pops
    first, so a popped node that is already closed is a stale copy and is skipped. The heuristic of a neighbour is
    computed from the expanded node's (row, col) plus the direction's deltas (no division per neighbour).
    """
    heap = np.empty(2 * max(heap_capacity, 16), np.float64)
    goal_r = goal // wp
    goal_c = goal - goal_r * wp
    dr_k = np.array(DIR_DR, np.int64)
    dc_k = np.array(DIR_DC, np.int64)
    off = dr_k * wp + dc_k
    step = np.array([1.0, 1.0, 1.0, 1.0, SQRT2, SQRT2, SQRT2, SQRT2])
    hw = 1.0 + TIE_WEIGHT

    g[start] = 0.0
    parent[start] = -1
    state[start] = 1
    r0 = start // wp
    dr0 = abs(r0 - goal_r)
    dc0 = abs(start - r0 * wp - goal_c)
    h0 = float(dr0 + dc0) if four else _octile(dr0, dc0)
    size = _hpush(heap, 0, h0 * hw, start)
    expanded = 0
    while size > 0:
        n = int(heap[1])
        size = _hpop(heap, size)
        if state[n] == 2:
            continue  # stale duplicate
        state[n] = 2
        expanded += 1
        if n == goal:
            return True, expanded, g[n]
        if 2 * (size + 8) > heap.shape[0]:
            heap = _grow(heap, size)
        gn = g[n]
        r = n // wp
        c = n - r * wp
        bits = table[neighbours[n]]
        for k in range(8):
            if (bits >> k) & 1 == 0:
                continue
            m = n + off[k]
            sm = state[m]
            if sm == 2:
                continue
            gm = gn + step[k]
            if sm == 1 and gm >= g[m]:
                continue
            g[m] = gm
            parent[m] = n
            state[m] = 1
            dr = abs(r + dr_k[k] - goal_r)
            dc = abs(c + dc_k[k] - goal_c)
            h = float(dr + dc) if four else _octile(dr, dc)
            size = _hpush(heap, size, gm + h * hw, m)
    return False, expanded, np.inf


# ------------------------------------------------------------------------------------------ jump point search
#: direction index k of a unit step (dr, dc): DIR_OF[(dr + 1) * 3 + dc + 1] (-1 for (0, 0))
DIR_OF = (7, 3, 6, 1, -1, 0, 5, 2, 4)


@njit(cache=True, nogil=True, inline="always")
def _sign(v: int) -> int:
    if v > 0:
        return 1
    if v < 0:
        return -1
    return 0


@njit(cache=True, nogil=True, inline="always")
def _jump_straight(free: NDArray[np.uint8], n: int, d: int, side: int, goal: int) -> int:
    """Walk from ``n`` by flat step ``d`` (orthogonal); ``side`` is the perpendicular flat step.

    Returns the first cell that is the goal or has a forced neighbour (a free side cell whose predecessor's side cell
    is blocked: an obstacle beside the line ends there), or -1 when the walk hits a blocked cell.
    """
    while True:
        m = n + d
        if free[m] == 0:
            return -1
        if m == goal:
            return m
        if (free[m + side] != 0 and free[n + side] == 0) or (free[m - side] != 0 and free[n - side] == 0):
            return m
        n = m


@njit(cache=True, nogil=True)
def _jump_diagonal(
    free: NDArray[np.uint8], neighbours: NDArray[np.uint8], table: NDArray[np.uint8], n: int, k: int, dh: int, dv: int, goal: int
) -> int:
    """Walk from ``n`` diagonally (direction k = dh + dv, each step allowed by the 8-safe mask) until a cell that is
    the goal or from which a straight jump along ``dh`` or ``dv`` finds a jump point; -1 when blocked."""
    d = dh + dv
    while True:
        if (table[neighbours[n]] >> k) & 1 == 0:
            return -1
        m = n + d
        if m == goal:
            return m
        if _jump_straight(free, m, dh, dv, goal) >= 0 or _jump_straight(free, m, dv, dh, goal) >= 0:
            return m
        n = m


# long function: a numba kernel: the jump loop and its heap must stay in one compiled function for speed
@njit(cache=True, nogil=True)
def jps_padded(  # numba kernel: one search loop (pruning rules inline), a call per expansion would cost
    free: NDArray[np.uint8],
    neighbours: NDArray[np.uint8],
    table: NDArray[np.uint8],
    wp: int,
    start: int,
    goal: int,
    g: NDArray[np.float64],
    parent: NDArray[np.int32],
    state: NDArray[np.uint8],
    heap_capacity: int,
) -> tuple[bool, int, float]:
    """Jump Point Search (8-safe, no corner cutting) on a padded flat grid.

    Parameters
    ----------
    free : (Hp*Wp,) uint8, 1 = free; border cells are 0.
    neighbours, table : the :func:`neighbour_mask` of ``free`` and the "8-safe" :func:`move_table`.
    wp, start, goal, g, parent, state, heap_capacity : as :func:`astar_padded`; ``parent`` links jump points.

    Returns
    -------
    (found, expanded, cost); ``expanded`` counts closed jump points.

    Notes
    -----
    Pruning without corner cutting: a diagonal step needs both orthogonal neighbours free, so diagonal moves have no
    forced neighbours (successors: the two straight components and the diagonal itself) and a straight move at ``n``
    has a forced side neighbour ``s`` when ``n + s`` is free and ``n - d + s`` is blocked (then the diagonal
    ``d + s`` is a successor too). Straight jumps stop at such cells; diagonal jumps stop where a straight jump along
    either component finds a jump point. Every jump is a straight or diagonal run of legal 8-safe steps.
    """
    heap = np.empty(2 * max(heap_capacity, 16), np.float64)
    goal_r = goal // wp
    goal_c = goal - goal_r * wp
    dr_k = np.array(DIR_DR, np.int64)
    dc_k = np.array(DIR_DC, np.int64)
    dir_of = np.array(DIR_OF, np.int64)
    off = dr_k * wp + dc_k
    hw = 1.0 + TIE_WEIGHT

    g[start] = 0.0
    parent[start] = -1
    state[start] = 1
    r0 = start // wp
    size = _hpush(heap, 0, _octile(abs(r0 - goal_r), abs(start - r0 * wp - goal_c)) * hw, start)
    expanded = 0
    while size > 0:
        n = int(heap[1])
        size = _hpop(heap, size)
        if state[n] == 2:
            continue
        state[n] = 2
        expanded += 1
        if n == goal:
            return True, expanded, g[n]
        if 2 * (size + 8) > heap.shape[0]:
            heap = _grow(heap, size)
        r = n // wp
        c = n - r * wp
        allowed = table[neighbours[n]]
        p = parent[n]
        if p < 0:
            dirs = allowed
        else:
            pr = p // wp
            pc = p - pr * wp
            dr = _sign(r - pr)
            dc = _sign(c - pc)
            k = dir_of[(dr + 1) * 3 + dc + 1]
            dirs = 1 << k
            if dr != 0 and dc != 0:
                dirs |= (1 << dir_of[4 + dc]) | (1 << dir_of[(dr + 1) * 3 + 1])
            else:
                d = off[k]
                for sgn in (-1, 1):
                    sr = sgn if dr == 0 else 0
                    sc = sgn if dc == 0 else 0
                    sflat = sr * wp + sc
                    if free[n + sflat] != 0 and free[n - d + sflat] == 0:
                        dirs |= (1 << dir_of[(sr + 1) * 3 + sc + 1]) | (1 << dir_of[(dr + sr + 1) * 3 + dc + sc + 1])
            dirs &= allowed
        gn = g[n]
        for k in range(8):
            if (dirs >> k) & 1 == 0:
                continue
            if k < 4:
                side = 1 if dc_k[k] == 0 else wp
                m = _jump_straight(free, n, off[k], side, goal)
            else:
                m = _jump_diagonal(free, neighbours, table, n, k, dc_k[k], dr_k[k] * wp, goal)
            if m < 0 or state[m] == 2:
                continue
            rm = m // wp
            cm = m - rm * wp
            steps = max(abs(rm - r), abs(cm - c))
            gm = gn + (steps * SQRT2 if k >= 4 else float(steps))
            if state[m] == 1 and gm >= g[m]:
                continue
            g[m] = gm
            parent[m] = n
            state[m] = 1
            size = _hpush(heap, size, gm + _octile(abs(rm - goal_r), abs(cm - goal_c)) * hw, m)
    return False, expanded, np.inf


@njit(cache=True, nogil=True)
def reconstruct_jumps(parent: NDArray[np.int32], goal: int, wp: int) -> NDArray[np.int64]:
    """Walk jump-point parents from the goal and expand every straight/diagonal segment into its cells.

    Returns (k, 2) int64 (row, col) in *unpadded* coordinates, start first.
    """
    total = 1
    n = goal
    while parent[n] != -1:
        p = parent[n]
        rn = n // wp
        rp = p // wp
        total += max(abs(rn - rp), abs((n - rn * wp) - (p - rp * wp)))
        n = p
    out = np.empty((total, 2), np.int64)
    i = total - 1
    n = goal
    rn = n // wp
    cn = n - rn * wp
    out[i, 0] = rn - 1
    out[i, 1] = cn - 1
    while parent[n] != -1:
        p = parent[n]
        rp = p // wp
        cp = p - rp * wp
        sr = _sign(rp - rn)
        sc = _sign(cp - cn)
        r = rn
        c = cn
        while r != rp or c != cp:
            r += sr
            c += sc
            i -= 1
            out[i, 0] = r - 1
            out[i, 1] = c - 1
        n = p
        rn = rp
        cn = cp
    return out


@njit(cache=True, nogil=True)
def reconstruct(parent: NDArray[np.int32], goal: int, wp: int) -> NDArray[np.int64]:
    """Walk parents from the goal; returns (k, 2) int64 (row, col) in *unpadded* coordinates, start first."""
    k = 0
    n = goal
    while n != -1:
        k += 1
        n = parent[n]
    out = np.empty((k, 2), np.int64)
    n = goal
    i = k - 1
    while n != -1:
        r = n // wp
        out[i, 0] = r - 1
        out[i, 1] = n - r * wp - 1
        n = parent[n]
        i -= 1
    return out


# ------------------------------------------------------------------------------------------- bottleneck (maximin)
@njit(cache=True, nogil=True)
def _mpush(hv: NDArray[np.float64], hn: NDArray[np.int64], size: int, v: float, n: int) -> int:
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if v > hv[p]:
            hv[i] = hv[p]
            hn[i] = hn[p]
            i = p
        else:
            break
    hv[i] = v
    hn[i] = n
    return size + 1


@njit(cache=True, nogil=True)
def _mpop(hv: NDArray[np.float64], hn: NDArray[np.int64], size: int) -> int:
    size -= 1
    if size == 0:
        return 0
    v = hv[size]
    n = hn[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and hv[left + 1] > hv[left]:
            child = left + 1
        if hv[child] > v:
            hv[i] = hv[child]
            hn[i] = hn[child]
            i = child
        else:
            break
    hv[i] = v
    hn[i] = n
    return size


@njit(cache=True, nogil=True, inline="always")
def _step_value(value: NDArray[np.float64], n: int, k: int, wp: int, moves: int) -> tuple[float, int]:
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


@njit(cache=True, nogil=True)
def _mgrow(hv: NDArray[np.float64], hn: NDArray[np.int64], size: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Max-heap arrays of twice the capacity holding the first ``size`` entries."""
    nv = np.empty(2 * size, np.float64)
    nn = np.empty(2 * size, np.int64)
    nv[:size] = hv[:size]
    nn[:size] = hn[:size]
    return nv, nn


@njit(cache=True, nogil=True)
def widest_path_tree(value: NDArray[np.float64], wp: int, start: int, goal: int, moves: int) -> tuple[float, NDArray[np.int64]]:
    """Bottleneck (maximin) search: the largest b such that start and goal connect through cells with value >= b.

    ``value`` is a padded flat float64 field (border = -inf, never entered). A diagonal step under "8-safe" is limited
    by its target and both orthogonal neighbours (:func:`_step_value`). Returns ``(bottleneck, parent)``: ``parent`` is a padded flat int64 array, -1 at the start and at unreached
    cells; the bottleneck is -inf when the goal is not reached.
    """
    n_cells = value.shape[0]
    best = np.full(n_cells, -np.inf)
    parent = np.full(n_cells, -1, np.int64)
    done = np.zeros(n_cells, np.uint8)
    hv = np.empty(1024, np.float64)
    hn = np.empty(1024, np.int64)
    n_dirs = 4 if moves == MOVES_4 else 8
    best[start] = value[start]
    size = _mpush(hv, hn, 0, value[start], start)
    while size > 0:
        n = hn[0]
        b = hv[0]
        size = _mpop(hv, hn, size)
        if done[n] == 1 or b < best[n]:
            continue
        done[n] = 1
        if n == goal:
            return b, parent
        for k in range(n_dirs):
            v, _ = _step_value(value, n, k, wp, moves)
            m = n + (0, 0, 1, -1, 1, 1, -1, -1)[k] * wp + (1, -1, 0, 0, 1, -1, 1, -1)[k]
            if v == -np.inf or done[m] == 1:
                continue
            nb = min(b, v)
            if nb > best[m]:
                best[m] = nb
                parent[m] = n
                if size == hv.shape[0]:
                    hv, hn = _mgrow(hv, hn, size)
                size = _mpush(hv, hn, size, nb, m)
    return -np.inf, parent


@njit(cache=True, nogil=True)
def path_pinch(value: NDArray[np.float64], parent: NDArray[np.int64], wp: int, goal: int, bottleneck: float, moves: int) -> int:
    """Padded index of the cell that limits the widest path of :func:`widest_path_tree` to ``bottleneck``.

    The path is walked from the start; each step's value and limiting cell are those of :func:`_step_value` (the
    start cell itself is step 0). The pinch is the limiting cell in the middle of the first run of consecutive steps
    whose value is the bottleneck.
    """
    length = 1
    n = goal
    while parent[n] != -1:
        length += 1
        n = parent[n]
    cells = np.empty(length, np.int64)
    n = goal
    for i in range(length - 1, -1, -1):
        cells[i] = n
        n = parent[n]
    limiters = np.empty(length, np.int64)
    first = -1
    last = -1
    for i in range(length):
        if i == 0:
            v = value[cells[0]]
            limiters[0] = cells[0]
        else:
            d = cells[i] - cells[i - 1]
            k = 0
            for j in range(8):
                if (0, 0, 1, -1, 1, 1, -1, -1)[j] * wp + (1, -1, 0, 0, 1, -1, 1, -1)[j] == d:
                    k = j
            v, limiters[i] = _step_value(value, cells[i - 1], k, wp, moves)
        if v <= bottleneck:
            if first < 0:
                first = i
            last = i
        elif first >= 0:
            break
    return int(limiters[(first + last) // 2])


@njit(cache=True, nogil=True)
def flood_fill(neighbours: NDArray[np.uint8], table: NDArray[np.uint8], wp: int, start: int) -> NDArray[np.uint8]:
    """1 for every padded cell reachable from ``start`` by the moves of ``table`` (see :func:`astar_padded`), else 0."""
    n_cells = neighbours.shape[0]
    off = np.array(DIR_DR, np.int64) * wp + np.array(DIR_DC, np.int64)
    seen = np.zeros(n_cells, np.uint8)
    queue = np.empty(n_cells, np.int64)
    seen[start] = 1
    queue[0] = start
    head = 0
    tail = 1
    while head < tail:
        n = queue[head]
        head += 1
        bits = table[neighbours[n]]
        for k in range(8):
            if (bits >> k) & 1 == 0:
                continue
            m = n + off[k]
            if seen[m] == 0:
                seen[m] = 1
                queue[tail] = m
                tail += 1
    return seen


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


# --------------------------------------------------------------------------------------------- rasterisation
@njit(cache=True, nogil=True, inline="always")
def _point_segment_dist2(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    dx = x1 - x0
    dy = y1 - y0
    den = dx * dx + dy * dy
    t = 0.0
    if den > 0.0:
        t = ((px - x0) * dx + (py - y0) * dy) / den
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex = x0 + t * dx - px
    ey = y0 + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True, nogil=True, inline="always")
def _segment_hits_box(
    x0: float, y0: float, x1: float, y1: float, bx0: float, by0: float, bx1: float, by1: float
) -> bool:
    """Liang-Barsky: does the closed segment meet the closed box?"""
    t0 = 0.0
    t1 = 1.0
    dx = x1 - x0
    dy = y1 - y0
    for i in range(4):
        if i == 0:
            p = -dx
            q = x0 - bx0
        elif i == 1:
            p = dx
            q = bx1 - x0
        elif i == 2:
            p = -dy
            q = y0 - by0
        else:
            p = dy
            q = by1 - y0
        if p == 0.0:
            if q < 0.0:
                return False
        else:
            t = q / p
            if p < 0.0:
                if t > t1:
                    return False
                if t > t0:
                    t0 = t
            else:
                if t < t0:
                    return False
                if t < t1:
                    t1 = t
    return True


@njit(cache=True, nogil=True, inline="always")
def _segment_box_dist(
    x0: float, y0: float, x1: float, y1: float, bx0: float, by0: float, bx1: float, by1: float
) -> float:
    if _segment_hits_box(x0, y0, x1, y1, bx0, by0, bx1, by1):
        return 0.0
    d2 = _point_segment_dist2(bx0, by0, x0, y0, x1, y1)
    d2 = min(d2, _point_segment_dist2(bx1, by0, x0, y0, x1, y1))
    d2 = min(d2, _point_segment_dist2(bx0, by1, x0, y0, x1, y1))
    d2 = min(d2, _point_segment_dist2(bx1, by1, x0, y0, x1, y1))
    for j in range(2):
        px = x0 if j == 0 else x1
        py = y0 if j == 0 else y1
        ex = max(bx0 - px, 0.0, px - bx1)
        ey = max(by0 - py, 0.0, py - by1)
        d2 = min(d2, ex * ex + ey * ey)
    return math.sqrt(d2)


@njit(cache=True, nogil=True)
def distance_band(edges: NDArray[np.float64], h: int, w: int, clip: float, square: bool, out: NDArray[np.float64]) -> None:
    """Lower ``out`` (h, w float64, pre-filled with ``clip``) to the exact distance from each cell to the edges.

    ``edges`` is (E, 4) ``x0, y0, x1, y1`` in cell units. ``square`` True: distance from the cell's closed square;
    False: from its centre. Only cells within ``clip`` of an edge are visited (per row, the segment's x-range).
    """
    for e in range(edges.shape[0]):
        x0 = edges[e, 0]
        y0 = edges[e, 1]
        x1 = edges[e, 2]
        y1 = edges[e, 3]
        ymin = min(y0, y1)
        ymax = max(y0, y1)
        rlo = max(0, int(math.floor(ymin - clip - 1.0)))
        rhi = min(h - 1, int(math.floor(ymax + clip + 1.0)))
        for r in range(rlo, rhi + 1):
            # x-range of the part of the segment with y in [r - clip - 1, r + 1 + clip + 1]
            ya = r - clip - 1.0
            yb = r + 2.0 + clip
            if y1 != y0:
                ta = (ya - y0) / (y1 - y0)
                tb = (yb - y0) / (y1 - y0)
                if ta > tb:
                    ta, tb = tb, ta
                ta = max(ta, 0.0)
                tb = min(tb, 1.0)
                if ta > tb:
                    continue
                xa = x0 + ta * (x1 - x0)
                xb = x0 + tb * (x1 - x0)
                if xa > xb:
                    xa, xb = xb, xa
            else:
                xa = min(x0, x1)
                xb = max(x0, x1)
            clo = max(0, int(math.floor(xa - clip - 1.0)))
            chi = min(w - 1, int(math.floor(xb + clip + 1.0)))
            for c in range(clo, chi + 1):
                if square:
                    d = _segment_box_dist(x0, y0, x1, y1, float(c), float(r), c + 1.0, r + 1.0)
                else:
                    d = math.sqrt(_point_segment_dist2(c + 0.5, r + 0.5, x0, y0, x1, y1))
                if d < out[r, c]:
                    out[r, c] = d


@njit(cache=True, nogil=True)
def centres_inside(edges: NDArray[np.float64], h: int, w: int) -> NDArray[np.bool_]:
    """Even-odd rule over all ring edges: (h, w) bool, True where the cell centre lies inside the geometry."""
    toggles = np.zeros((h, w + 1), np.uint8)
    for e in range(edges.shape[0]):
        x0 = edges[e, 0]
        y0 = edges[e, 1]
        x1 = edges[e, 2]
        y1 = edges[e, 3]
        if y0 == y1:
            continue
        ymin = min(y0, y1)
        ymax = max(y0, y1)
        # rows whose centre y = r + 0.5 satisfies ymin <= y < ymax (half-open rule)
        rlo = max(0, int(math.ceil(ymin - 0.5)))
        rhi = min(h - 1, int(math.ceil(ymax - 0.5)) - 1)
        for r in range(rlo, rhi + 1):
            yc = r + 0.5
            x = x0 + (yc - y0) * (x1 - x0) / (y1 - y0)
            k = int(math.ceil(x - 0.5))
            if k < 0:
                k = 0
            elif k > w:
                k = w
            toggles[r, k] ^= 1
    inside = np.zeros((h, w), np.bool_)
    for r in range(h):
        acc = 0
        for c in range(w):
            acc ^= toggles[r, c]
            inside[r, c] = acc == 1
    return inside
