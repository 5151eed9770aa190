"""Compiled searches over free/blocked cells and over value fields: A*, Jump Point Search, the path read-backs,
the bottleneck (maximin) search and its pinch, the flood fill.

Moves, directions and the corner rule come from :mod:`planner._moves`; the one heap from :mod:`planner._heap`.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from planner._heap import grow as _grow_heap
from planner._heap import pop as _pop
from planner._heap import push as _push
from planner._moves import DIR_DC, DIR_DR, DIR_OF, MOVES_4, SQRT2, njit, step_value

# ------------------------------------------------------------------------------------------------------------ A*
#: tie-breaking weight on h: key = g + h * (1 + TIE_WEIGHT), so among equal f the node nearer the goal (larger g)
#: pops first. This is weighted A* with weight 1 + 1e-9: the cost found is at most C* * (1 + 1e-9), i.e. within
#: 1e-5 cells for paths under 10^4 cells, far below the smallest gap between two distinct grid path costs
#: a + b*sqrt(2) of that size, so the cost is exactly optimal (checked on MovingAI in the tests).
TIE_WEIGHT = 1e-9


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
    size = _push(heap, 0, h0 * hw, start)
    expanded = 0
    while size > 0:
        n = int(heap[1])
        size = _pop(heap, size)
        if state[n] == 2:
            continue  # stale duplicate
        state[n] = 2
        expanded += 1
        if n == goal:
            return True, expanded, g[n]
        if 2 * (size + 8) > heap.shape[0]:
            heap = _grow_heap(heap, size)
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
            size = _push(heap, size, gm + h * hw, m)
    return False, expanded, np.inf


# ------------------------------------------------------------------------------------------ jump point search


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
@njit(cache=True, nogil=True, inline="always")
def _pruned_dirs(free: NDArray[np.uint8], allowed: int, n: int, r: int, c: int, p: int, wp: int,
                 dir_of: NDArray[np.int64], off: NDArray[np.int64]) -> int:
    """The directions JPS expands at ``n`` (bit k = direction k): all ``allowed`` moves at the start, else the
    natural successors of the move from its parent ``p`` plus the forced ones (see :func:`jps_padded`)."""
    if p < 0:
        return allowed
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
    out: int = dirs & allowed
    return out


@njit(cache=True, nogil=True)
def jps_padded(  # numba kernel: one search loop; the pruning rule is inlined (_pruned_dirs, inline="always")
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
    size = _push(heap, 0, _octile(abs(r0 - goal_r), abs(start - r0 * wp - goal_c)) * hw, start)
    expanded = 0
    while size > 0:
        n = int(heap[1])
        size = _pop(heap, size)
        if state[n] == 2:
            continue
        state[n] = 2
        expanded += 1
        if n == goal:
            return True, expanded, g[n]
        if 2 * (size + 8) > heap.shape[0]:
            heap = _grow_heap(heap, size)
        r = n // wp
        c = n - r * wp
        dirs = _pruned_dirs(free, int(table[neighbours[n]]), n, r, c, int(parent[n]), wp, dir_of, off)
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
            size = _push(heap, size, gm + _octile(abs(rm - goal_r), abs(cm - goal_c)) * hw, m)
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
def widest_path_tree(value: NDArray[np.float64], wp: int, start: int, goal: int, moves: int) -> tuple[float, NDArray[np.int64]]:
    """Bottleneck (maximin) search: the largest b such that start and goal connect through cells with value >= b.

    ``value`` is a padded flat float64 field (border = -inf, never entered). A diagonal step under "8-safe" is limited
    by its target and both orthogonal neighbours (:func:`step_value`). Returns ``(bottleneck, parent)``: ``parent`` is a padded flat int64 array, -1 at the start and at unreached
    cells; the bottleneck is -inf when the goal is not reached.
    """
    n_cells = value.shape[0]
    best = np.full(n_cells, -np.inf)
    parent = np.full(n_cells, -1, np.int64)
    done = np.zeros(n_cells, np.uint8)
    heap = np.empty(2048, np.float64)  # the one heap, keyed by minus the bottleneck
    n_dirs = 4 if moves == MOVES_4 else 8
    best[start] = value[start]
    size = _push(heap, 0, -value[start], start)
    while size > 0:
        n = int(heap[1])
        b = -heap[0]
        size = _pop(heap, size)
        if done[n] == 1 or b < best[n]:
            continue
        done[n] = 1
        if n == goal:
            return b, parent
        if 2 * (size + 8) > heap.shape[0]:
            heap = _grow_heap(heap, size)
        for k in range(n_dirs):
            v, _ = step_value(value, n, k, wp, moves)
            m = n + DIR_DR[k] * wp + DIR_DC[k]
            if v == -np.inf or done[m] == 1:
                continue
            nb = min(b, v)
            if nb > best[m]:
                best[m] = nb
                parent[m] = n
                size = _push(heap, size, -nb, m)
    return -np.inf, parent


@njit(cache=True, nogil=True)
def path_pinch(value: NDArray[np.float64], parent: NDArray[np.int64], wp: int, goal: int, bottleneck: float, moves: int) -> int:
    """Padded index of the cell that limits the widest path of :func:`widest_path_tree` to ``bottleneck``.

    The path is walked from the start; each step's value and limiting cell are those of :func:`step_value` (the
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
                if DIR_DR[j] * wp + DIR_DC[j] == d:
                    k = j
            v, limiters[i] = step_value(value, cells[i - 1], k, wp, moves)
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
