"""Compiled kernels of :mod:`planner.costfield`: multi-source Dijkstra, bottleneck field and path read-back.

Self-contained (its own heap and move rule) so that it does not depend on the internals of :mod:`planner._kernels`.
Grids are padded with a blocked one-cell border and flattened: the padded flat index of ``(row, col)`` is
``(row + 1) * (W + 2) + col + 1``, so neighbour offsets never leave the array. Moves are encoded 0 = "4", 1 = "8",
2 = "8-safe" (a diagonal step also needs both orthogonal neighbours free: no step past a blocked corner).
Every array is allocated per call: no scratch memory is shared between calls or threads.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from planner import _kernels

# the typed njit wrapper and the move-set codes of every planner kernel
njit = _kernels.njit
SQRT2 = _kernels.SQRT2
MOVES_4 = _kernels.MOVES_4
MOVES_8 = _kernels.MOVES_8
MOVES_8_SAFE = _kernels.MOVES_8_SAFE
#: step k: (dr, dc); 0-3 orthogonal (E, W, S, N), 4-7 diagonal (SE, SW, NE, NW)
DIR_DR = (0, 0, 1, -1, 1, 1, -1, -1)
DIR_DC = (1, -1, 0, 0, 1, -1, 1, -1)
#: the two orthogonal steps a diagonal step k (4-7) passes between
CORNER_A = (0, 0, 0, 0, 2, 2, 3, 3)
CORNER_B = (0, 0, 0, 0, 0, 1, 0, 1)


# the one 4-ary heap of the planner's kernels (interleaved (key, node) pairs in one float64 array)
_push = _kernels._hpush
_pop = _kernels._hpop


@njit(cache=True, nogil=True)
def _room(heap: Any, size: int, extra: int) -> Any:
    """``heap``, or a copy of twice the capacity when ``extra`` more entries would not fit."""
    if 2 * (size + extra) <= heap.shape[0]:
        return heap
    out = np.empty(2 * heap.shape[0] + 2 * extra, np.float64)
    out[: 2 * size] = heap[: 2 * size]
    return out


@njit(cache=True, nogil=True)
def _offsets(wp: int) -> Any:
    return np.array(DIR_DR, np.int64) * wp + np.array(DIR_DC, np.int64)


@njit(cache=True, nogil=True)
def move_bits(free: Any, wp: int, moves: int) -> Any:
    """(N,) uint8: bit k set when step k (``DIR_DR``/``DIR_DC``) is allowed from the cell (blocked and border 0)."""
    n = free.shape[0]
    out = np.zeros(n, np.uint8)
    for node in range(wp + 1, n - wp - 1):
        if free[node] == 0:
            continue
        e = free[node + 1]
        w = free[node - 1]
        s = free[node + wp]
        nn = free[node - wp]
        bits = e | (w << 1) | (s << 2) | (nn << 3)
        if moves != MOVES_4:
            se = free[node + wp + 1]
            sw = free[node + wp - 1]
            ne = free[node - wp + 1]
            nw = free[node - wp - 1]
            if moves == MOVES_8_SAFE:
                se &= s & e
                sw &= s & w
                ne &= nn & e
                nw &= nn & w
            bits |= (se << 4) | (sw << 5) | (ne << 6) | (nw << 7)
        out[node] = bits
    return out


@njit(cache=True, nogil=True)
def dijkstra_multi(
    free: Any, wp: int, moves: int, sources: Any, source_costs: Any, stop_cost: float, targets: Any
) -> Any:
    """Cost (cells) from the nearest source to every cell, with parents and the serving source.

    Parameters
    ----------
    free : (Hp*Wp,) uint8, 1 = free, padded with a blocked border.
    wp : int, padded width.
    moves : int, 0 "4", 1 "8", 2 "8-safe".
    sources : (s,) int64, padded flat indices of the (free) source cells.
    source_costs : (s,) float64, cost each source starts with, cells (>= 0).
    stop_cost : float, stop once the next cell to settle costs more than this (``inf``: the whole grid).
    targets : (N,) uint8 or empty: stop right after the first cell with ``targets[cell] == 1`` is settled.

    Cells settled before a stop have exactly the values, parents and owners of a full search; the others keep
    ``inf`` / -1.

    Returns
    -------
    (dist, parent, owner, settled, hit): float64 (N,) with inf where unreached; int32 (N,) predecessor (-1 at a
    source and unreached cells); int32 (N,) index into ``sources`` of the serving source (-1 unreached); cells
    settled; the target cell that stopped the search (-1: none).

    Notes
    -----
    Cells settle in the total order of ``(cost, flat index)`` and a cell keeps the parent of the first settled
    neighbour that gives its final cost. So the path read back to a cell depends only on the costs of the cells
    that reach it: a cell whose parent chain leads to source ``i`` has the same chain (cost, parents) as in a
    search from source ``i`` alone (what :mod:`planner.body_route` relies on to make batched routes identical to
    single ones).
    """
    n = free.shape[0]
    bits_of = move_bits(free, wp, moves)
    dist = np.full(n, np.inf)
    parent = np.full(n, -1, np.int32)
    owner = np.full(n, -1, np.int32)
    done = np.zeros(n, np.uint8)
    off = _offsets(wp)
    use_targets = targets.shape[0] == n
    heap = np.empty(2 * max(1024, n // 16), np.float64)
    size = 0
    for i in range(sources.shape[0]):
        s = sources[i]
        if source_costs[i] < dist[s]:
            dist[s] = source_costs[i]
            owner[s] = i
            heap = _room(heap, size, 1)
            size = _push(heap, size, source_costs[i], s, True)
    settled = 0
    hit = -1
    while size > 0:
        if heap[0] > stop_cost:
            break
        node = int(heap[1])
        size = _pop(heap, size, True)
        if done[node] == 1:
            continue  # a stale copy of an improved node
        done[node] = 1
        settled += 1
        if use_targets and targets[node] == 1:
            hit = node
            break
        heap = _room(heap, size, 8)
        dn = dist[node]
        bits = bits_of[node]
        who = owner[node]
        for k in range(8):
            if (bits >> k) & 1 == 0:
                continue
            m = node + off[k]
            if done[m] == 1:
                continue
            dm = dn + (1.0 if k < 4 else SQRT2)
            if dm < dist[m]:
                dist[m] = dm
                parent[m] = node
                owner[m] = who
                size = _push(heap, size, dm, m, True)
    if size > 0:  # stopped early: unsettled cells are not final
        for m in range(n):
            if done[m] == 0:
                dist[m] = np.inf
                parent[m] = -1
                owner[m] = -1
    return dist, parent, owner, settled, hit


@njit(cache=True, nogil=True)
def widest_field(value: Any, wp: int, moves: int, start: int) -> Any:
    """Bottleneck (maximin) value from ``start`` to every cell: the largest ``b`` such that a path from the start
    reaches the cell through cells with ``value >= b`` (under "8-safe" a diagonal step also counts its two
    orthogonal neighbours). ``value`` is padded with ``-inf``; cells never reached get ``-inf``.
    """
    n = value.shape[0]
    best = np.full(n, -np.inf)
    done = np.zeros(n, np.uint8)
    off = _offsets(wp)
    corner_a = np.array(CORNER_A, np.int64)
    corner_b = np.array(CORNER_B, np.int64)
    heap = np.empty(2 * max(1024, n // 16), np.float64)
    best[start] = value[start]
    size = _push(heap, 0, -value[start], start)
    while size > 0:
        node = int(heap[1])
        size = _pop(heap, size)
        if done[node] == 1:
            continue
        done[node] = 1
        heap = _room(heap, size, 8)
        bn = best[node]
        for k in range(8):
            if moves == MOVES_4 and k >= 4:
                break
            m = node + off[k]
            if done[m] == 1 or value[m] == -np.inf:
                continue
            b = min(bn, value[m])
            if k >= 4 and moves == MOVES_8_SAFE:
                b = min(b, value[node + off[corner_a[k]]], value[node + off[corner_b[k]]])
            if b > best[m]:
                best[m] = b
                size = _push(heap, size, -b, m)
    return best


#: ``(k, 2)`` int64 ``(row, col)`` cells of the parent chain from its source to a padded index (the A* read-back)
read_back = _kernels.reconstruct
