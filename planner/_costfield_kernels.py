"""Compiled kernels of :mod:`planner.costfield`: multi-source Dijkstra, bottleneck field and path read-back.

Grids are padded with a blocked one-cell border and flattened (:mod:`planner._moves`' conventions); the moves are
read through the grid's neighbour mask and THE move table (:func:`planner._moves.move_table`), the heap is THE heap
(:mod:`planner._heap`); a whole-grid cost field runs on a bucket queue instead (:func:`dijkstra_buckets`: the same
field, bit for bit, in linear time). Every array is allocated per call: no scratch memory is shared between calls
or threads.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from planner._heap import pop as _pop
from planner._heap import push as _push
from planner._heap import room as _room
from planner._moves import MOVES_4, MOVES_8, MOVES_8_SAFE, SQRT2, njit, offsets, step_value
from planner._search_kernels import reconstruct

__all__ = ["MOVES_4", "MOVES_8", "MOVES_8_SAFE", "dijkstra_buckets", "dijkstra_heap", "dijkstra_multi", "read_back",
           "widest_field"]


#: the largest source cost (cells) the bucket queue takes: its bucket index ``floor(cost)`` and the
#: ``floor(cost + 1) = floor(cost) + 1`` argument below stay exact far beyond this (float64: 2**53)
BUCKET_MAX_COST = 2.0**50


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

    A search without targets runs on a bucket queue (:func:`dijkstra_buckets`: the same costs, parents, owners
    and settled count, in linear time); one with targets on THE heap (:func:`dijkstra_heap`), whose order of
    equal keys decides which target stops it first.
    """
    n = neighbours.shape[0]
    small = n < 2**31 - 16
    for i in range(source_costs.shape[0]):
        if not source_costs[i] < BUCKET_MAX_COST:
            small = False
    if targets.shape[0] != n and small:
        return dijkstra_buckets(neighbours, table, wp, sources, source_costs, stop_cost)
    return dijkstra_heap(neighbours, table, wp, sources, source_costs, stop_cost, targets)


@njit(cache=True, nogil=True, inline="always")
def _canonical(node: int, bits: int, off: Any, dist: Any, done: Any, parent: Any, owner: Any) -> None:
    """Set a settled cell's canonical parent (its first neighbour in direction order that gives its cost; every
    such neighbour costs at least one step less, so it is settled) and the parent's owner."""
    if parent[node] == -1:
        return  # a source at its own start cost
    dn = dist[node]
    for k in range(8):
        if (bits >> k) & 1 == 1:
            nb = node + off[k]
            if done[nb] == 1 and dist[nb] + (1.0 if k < 4 else SQRT2) == dn:
                parent[node] = nb
                owner[node] = owner[nb]
                return


@njit(cache=True, nogil=True)
def _forget_unsettled(dist: Any, parent: Any, owner: Any, done: Any) -> None:
    """After a stop: the cells not settled are not final (``inf`` / -1)."""
    for m in range(dist.shape[0]):
        if done[m] == 0:
            dist[m] = np.inf
            parent[m] = -1
            owner[m] = -1


@njit(cache=True, nogil=True)
def dijkstra_heap(
    neighbours: Any, table: Any, wp: int, sources: Any, source_costs: Any, stop_cost: float, targets: Any
) -> Any:
    """:func:`dijkstra_multi` on THE heap (:mod:`planner._heap`): the searches with targets (and the reference
    of :func:`dijkstra_buckets`)."""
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
        _canonical(node, bits, off, dist, done, parent, owner)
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
        _forget_unsettled(dist, parent, owner, done)
    return dist, parent, owner, settled, hit


@njit(cache=True, nogil=True)
def _grown(bucket: Any, count: int, need: int) -> Any:
    """A bucket holding its first ``count`` entries with room for ``need`` more (at least twice the capacity)."""
    out = np.empty(max(2 * bucket.shape[0], count + need), np.int32)
    for i in range(count):
        out[i] = bucket[i]
    return out


@njit(cache=True, nogil=True)
def _settle_bucket(
    neighbours: Any, table: Any, off: Any, dist: Any, parent: Any, owner: Any, done: Any, k: int, stop_cost: float,
    here: Any, j: int, count: int, next1: Any, count1: int, next2: Any, count2: int,
) -> Any:
    """Settle the cells of bucket ``k`` (``here[j:count]``), relaxing their neighbours into bucket ``k + 1``
    (``next1``) or ``k + 2`` (``next2``); stop early, before a cell, when one of those may lack room for its eight
    relaxations (the caller grows it: no array is rebound in this loop, which keeps numba's reference counting out
    of it, several times faster).

    No ``done`` test on a relaxed neighbour: a settled one is never improved (its cost is below bucket ``k + 1``,
    every relaxation's is not). A neighbour that gives a cell's cost costs a step less, so lies in an earlier
    bucket and is settled: :func:`_canonical` picks the same parent as on the heap.

    Returns ``(next entry, count1, count2, cells settled, whether a cell was left for costing more than
    stop_cost)``.
    """
    settled = 0
    over = False
    limit = k + 2.0  # a cost below it is in bucket k + 1
    end = min(count, j + min(next1.shape[0] - count1, next2.shape[0] - count2) // 8)  # 8 relaxations a cell
    while j < end:
        node = here[j]
        j += 1
        if done[node] == 1:
            continue  # a stale copy of an improved node
        dn = dist[node]
        if dn > stop_cost:
            over = True
            continue
        done[node] = 1
        settled += 1
        bits = table[neighbours[node]]
        _canonical(node, bits, off, dist, done, parent, owner)
        who = owner[node]
        for d in range(8):
            if (bits >> d) & 1 == 0:
                continue
            m = node + off[d]
            dm = dn + (1.0 if d < 4 else SQRT2)
            if dm < dist[m]:
                dist[m] = dm
                parent[m] = node
                owner[m] = who
                if dm < limit:
                    next1[count1] = m
                    count1 += 1
                else:
                    next2[count2] = m
                    count2 += 1
    return j, count1, count2, settled, over


@njit(cache=True, nogil=True)
def dijkstra_buckets(
    neighbours: Any, table: Any, wp: int, sources: Any, source_costs: Any, stop_cost: float
) -> Any:
    """:func:`dijkstra_multi` without targets on a bucket queue: the same costs, parents, owners and settled count
    as :func:`dijkstra_heap`, in time linear in the cells.

    Bucket ``k`` holds the cells of cost in ``[k, k + 1)`` (one unit: the smallest step). Every step costs at
    least one, so no cell of bucket ``k`` improves another one of it: a bucket's cells are final when it is
    reached, in any order, and each relaxes its neighbours into bucket ``k + 1`` or ``k + 2`` (a step costs less
    than two): three buckets in turn. Floating point keeps this: ``x >= k`` gives ``x + 1.0 >= k + 1`` (rounding
    is monotone, ``k + 1`` exact). The costs are the same fixpoint as the heap's (each ``min`` over the same final
    neighbour costs) and a cell's canonical parent costs at least one step less, so lies in an earlier bucket:
    settled, as on the heap. The sources enter their bucket ``floor(start cost)`` in order of cost.
    """
    n = neighbours.shape[0]
    dist = np.full(n, np.inf)
    parent = np.full(n, -1, np.int32)
    owner = np.full(n, -1, np.int32)
    done = np.zeros(n, np.uint8)
    off = offsets(wp)
    for i in range(sources.shape[0]):  # as the heap seeds them: the first of the cheapest sources owns a cell
        s = sources[i]
        if source_costs[i] < dist[s]:
            dist[s] = source_costs[i]
            owner[s] = i
    order = np.argsort(source_costs, kind="mergesort")
    cap = max(1024, n // 64)
    here, next1, next2 = np.empty(cap, np.int32), np.empty(cap, np.int32), np.empty(cap, np.int32)
    count, count1, count2 = 0, 0, 0
    settled = 0
    stopped = False
    nxt = 0  # the next source (in order of cost) not yet in a bucket
    k = int(source_costs[order[0]]) if order.shape[0] > 0 else 0
    while True:
        if count + count1 + count2 == 0:
            if nxt == order.shape[0]:
                break
            k = max(k, int(source_costs[order[nxt]]))  # nothing queued: on to the next source's bucket
        if k > stop_cost:
            stopped = True
            break
        while nxt < order.shape[0] and int(source_costs[order[nxt]]) <= k:
            if count == here.shape[0]:
                here = _grown(here, count, 1)
            here[count] = sources[order[nxt]]
            count += 1
            nxt += 1
        j = 0
        while j < count:
            j, count1, count2, done_now, over = _settle_bucket(
                neighbours, table, off, dist, parent, owner, done, k, stop_cost, here, j, count, next1, count1,
                next2, count2)
            settled += done_now
            stopped = stopped or over
            need = 8 * (count - j)  # stopped early: room for the rest of bucket k
            if next1.shape[0] - count1 < need:
                next1 = _grown(next1, count1, need)
            if next2.shape[0] - count2 < need:
                next2 = _grown(next2, count2, need)
        here, next1, next2 = next1, next2, here  # bucket k is empty: k + 1 is next, k + 3 reuses its array
        count, count1, count2 = count1, count2, 0
        k += 1
    if stopped:  # stopped early: unsettled cells are not final
        _forget_unsettled(dist, parent, owner, done)
    return dist, parent, owner, settled, -1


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
