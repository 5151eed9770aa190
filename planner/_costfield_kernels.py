"""Compiled kernels of :mod:`planner.costfield`: multi-source Dijkstra, bottleneck field and path read-back.

Grids are padded with a blocked one-cell border and flattened (:mod:`planner._moves`' conventions); the moves are
read through the grid's neighbour mask and THE move table (:func:`planner._moves.move_table`), the heap is THE heap
(:mod:`planner._heap`). Every array is allocated per call: no scratch memory is shared between calls or threads.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from planner._heap import pop as _pop
from planner._heap import push as _push
from planner._heap import room as _room
from planner._moves import MOVES_4, MOVES_8, MOVES_8_SAFE, SQRT2, njit, offsets, step_value
from planner._search_kernels import reconstruct

__all__ = ["MOVES_4", "MOVES_8", "MOVES_8_SAFE", "dijkstra_multi", "read_back", "widest_field"]


# long function: over 80 lines only through its docstring (61 lines of code)
@njit(cache=True, nogil=True)
def dijkstra_multi(
    neighbours: Any, table: Any, wp: int, sources: Any, source_costs: Any, stop_cost: float, targets: Any
) -> Any:
    """Cost (cells) from the nearest source to every cell, with parents and the serving source.

    Parameters
    ----------
    neighbours : (Hp*Wp,) uint8, :func:`planner._moves.neighbour_mask` of the padded grid (0 on blocked cells).
    table : (256,) uint8, :func:`planner._moves.move_table` of the move set.
    wp : int, padded width.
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
    Canonical parents: the costs are the fixpoint ``cost[m] = min over neighbours n of cost[n] + step`` whatever
    the order equal keys pop in, and a cell's parent is its FIRST neighbour in direction order (``DIR_DR`` /
    ``DIR_DC``) that gives its cost exactly (a source keeps none while its own start cost is its cost); the owner
    is the parent's. So the path read back to a cell depends only on the costs, not on the heap: a cell whose
    parent chain leads to source ``i`` has the same chain (costs, parents) as in a search from source ``i`` alone
    (:mod:`planner.body_route` relies on it: batched routes are identical to single ones).
    """
    n = neighbours.shape[0]
    dist = np.full(n, np.inf)
    parent = np.full(n, -1, np.int32)
    owner = np.full(n, -1, np.int32)
    done = np.zeros(n, np.uint8)
    off = offsets(wp)
    use_targets = targets.shape[0] == n
    heap = np.empty(2 * max(1024, n // 16), np.float64)
    size = 0
    for i in range(sources.shape[0]):
        s = sources[i]
        if source_costs[i] < dist[s]:
            dist[s] = source_costs[i]
            owner[s] = i
            heap = _room(heap, size, 1)
            size = _push(heap, size, source_costs[i], s)
    settled = 0
    hit = -1
    while size > 0:
        if heap[0] > stop_cost:
            break
        node = int(heap[1])
        size = _pop(heap, size)
        if done[node] == 1:
            continue  # a stale copy of an improved node
        done[node] = 1
        settled += 1
        dn = dist[node]
        bits = table[neighbours[node]]
        if parent[node] != -1:  # canonical parent: the first neighbour that gives the cost (all of them settled)
            for k in range(8):
                if (bits >> k) & 1 == 1:
                    nb = node + off[k]
                    if done[nb] == 1 and dist[nb] + (1.0 if k < 4 else SQRT2) == dn:
                        parent[node] = nb
                        owner[node] = owner[nb]
                        break
        if use_targets and targets[node] == 1:
            hit = node
            break
        heap = _room(heap, size, 8)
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
                size = _push(heap, size, dm, m)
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
    off = offsets(wp)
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
            v, _cell = step_value(value, node, k, wp, moves)
            b = min(bn, v)
            if b > best[m]:
                best[m] = b
                size = _push(heap, size, -b, m)
    return best


#: ``(k, 2)`` int64 ``(row, col)`` cells of the parent chain from its source to a padded index (the A* read-back)
read_back = reconstruct
