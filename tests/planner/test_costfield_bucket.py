"""planner._costfield_kernels: the bucket-queue Dijkstra gives exactly the heap's costs, parents, owners and count."""
from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

from planner import _costfield_kernels as K
from planner._moves import DIR_DC, DIR_DR
from planner.grid import search_view_of

NO_TARGETS = np.zeros(0, np.uint8)


def _case(seed: int, shape: tuple[int, int], sources: int, density: float, moves: str,
          fractional: bool) -> tuple[np.ndarray, str, np.ndarray, np.ndarray, np.ndarray]:
    """A random grid, its padded flat source cells (repeats allowed) and their start costs (cells)."""
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < density
    blocked[rng.integers(0, shape[0]), :] = True  # a wall with a gap: detours
    blocked[:, rng.integers(0, shape[1])][:: max(1, shape[0] // 3)] = False
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    cells = free[rng.integers(0, len(free), sources)]
    wp = shape[1] + 2
    flat = ((cells[:, 0] + 1) * wp + cells[:, 1] + 1).astype(np.int64)
    if fractional:
        costs = np.where(rng.random(sources) < 0.4, 0.0, rng.random(sources) * 12.0)
    else:  # costs on the bucket boundaries and sums of steps (ties)
        costs = rng.choice(np.array([0.0, 1.0, 2.0, math.sqrt(2.0), 1.0 + math.sqrt(2.0), 3 * math.sqrt(2.0)]), sources)
    return blocked, moves, flat, costs, cells


def _both(blocked: np.ndarray, moves: str, flat: np.ndarray, costs: np.ndarray, stop: float) -> tuple:
    view = search_view_of(blocked, moves)
    wp = blocked.shape[1] + 2
    heap = K.dijkstra_heap(view.neighbours, view.move_table, wp, flat, costs, stop, NO_TARGETS)
    bucket = K.dijkstra_buckets(view.neighbours, view.move_table, wp, flat, costs, stop)
    return heap, bucket


def _assert_same(heap: tuple, bucket: tuple) -> None:
    np.testing.assert_array_equal(bucket[0], heap[0])  # costs, bit for bit (inf where unreached)
    np.testing.assert_array_equal(bucket[1], heap[1])  # parents
    np.testing.assert_array_equal(bucket[2], heap[2])  # owners
    assert bucket[3] == heap[3] and bucket[4] == heap[4] == -1  # cells settled, no target hit


@pytest.mark.parametrize("moves", ["4", "8", "8-safe"])
@pytest.mark.parametrize("fractional", [False, True])
def test_bucket_queue_equals_the_heap_on_random_grids(moves: str, fractional: bool) -> None:
    for seed in range(25):
        rng = np.random.default_rng(seed)
        shape = (int(rng.integers(1, 45)), int(rng.integers(1, 45)))
        blocked, moves_, flat, costs, _cells = _case(seed, shape, int(rng.integers(1, 6)), float(rng.uniform(0, 0.45)),
                                                     moves, fractional)
        stop = math.inf if seed % 3 else float(rng.uniform(0.0, 25.0))
        heap, bucket = _both(blocked, moves_, flat, costs, stop)
        _assert_same(heap, bucket)


@pytest.mark.parametrize("moves", ["8", "8-safe"])
def test_bucket_queue_equals_the_heap_with_many_sources(moves: str) -> None:
    """Thousands of sources on a small grid: the buckets outgrow their first capacity (the growth path)."""
    for seed, stop in ((1, math.inf), (2, math.inf), (3, 9.5)):
        blocked, _m, flat, costs, _cells = _case(seed, (110, 140), 2500, 0.15, moves, fractional=seed == 2)
        heap, bucket = _both(blocked, moves, flat, costs, stop)
        _assert_same(heap, bucket)


def _reference(blocked: np.ndarray, moves: str, cells: np.ndarray, costs: np.ndarray) -> tuple:
    """Pure Python: Dijkstra's costs (heapq), then the canonical parent of every reached cell (its first allowed
    neighbour in direction order whose cost plus the step equals its own) and the owner along the parents."""
    rows, cols = blocked.shape

    def moves_from(r: int, c: int) -> list[tuple[int, int, int, float]]:
        out = []
        for k in range(8 if moves != "4" else 4):
            dr, dc = DIR_DR[k], DIR_DC[k]
            rr, cc = r + dr, c + dc
            if not (0 <= rr < rows and 0 <= cc < cols) or blocked[rr, cc]:
                continue
            if k >= 4 and moves == "8-safe" and (blocked[r + dr, c] or blocked[r, c + dc]):
                continue
            out.append((k, rr, cc, 1.0 if k < 4 else math.sqrt(2.0)))
        return out

    cost = np.full((rows, cols), math.inf)
    first = {}
    for i, (r, c) in enumerate(cells.tolist()):
        if costs[i] < cost[r, c]:
            cost[r, c], first[(r, c)] = costs[i], i
    queue = [(cost[r, c], r, c) for (r, c) in first]
    heapq.heapify(queue)
    done = np.zeros((rows, cols), bool)
    while queue:
        d, r, c = heapq.heappop(queue)
        if done[r, c]:
            continue
        done[r, c] = True
        for _k, rr, cc, step in moves_from(r, c):
            if not done[rr, cc] and d + step < cost[rr, cc]:
                cost[rr, cc] = d + step
                heapq.heappush(queue, (cost[rr, cc], rr, cc))
    parent = np.full((rows, cols), -1, np.int64)
    owner = np.full((rows, cols), -1, np.int64)
    for (r, c), i in first.items():
        owner[r, c] = i
    for d, r, c in sorted((cost[r, c], r, c) for r, c in zip(*np.nonzero(np.isfinite(cost)))):
        if (r, c) in first and cost[r, c] == costs[first[(r, c)]]:
            continue  # a source at its own start cost keeps no parent
        for _k, rr, cc, step in moves_from(r, c):
            if cost[rr, cc] + step == d:  # moves are symmetric: a neighbour reaching it reaches from it
                parent[r, c] = (rr + 1) * (cols + 2) + cc + 1
                owner[r, c] = owner[rr, cc]
                break
    return cost, parent, owner


@pytest.mark.parametrize("moves", ["4", "8", "8-safe"])
def test_bucket_queue_equals_a_pure_python_dijkstra(moves: str) -> None:
    for seed in range(6):
        blocked, _m, flat, costs, cells = _case(40 + seed, (23, 31), 3, 0.3, moves, fractional=seed % 2 == 1)
        cost, parent, owner = _reference(blocked, moves, cells, costs)
        _heap, bucket = _both(blocked, moves, flat, costs, math.inf)
        wp = blocked.shape[1] + 2
        inner = (slice(1, -1), slice(1, -1))
        np.testing.assert_array_equal(bucket[0].reshape(-1, wp)[inner], cost)
        np.testing.assert_array_equal(bucket[1].reshape(-1, wp)[inner], parent)
        np.testing.assert_array_equal(bucket[2].reshape(-1, wp)[inner], owner)


def test_dijkstra_multi_takes_the_buckets_without_targets_and_the_heap_with_them() -> None:
    blocked, moves, flat, costs, _cells = _case(5, (30, 40), 4, 0.2, "8-safe", fractional=True)
    view = search_view_of(blocked, moves)
    wp = blocked.shape[1] + 2
    args = (view.neighbours, view.move_table, wp, flat, costs)
    _assert_same(K.dijkstra_heap(*args, math.inf, NO_TARGETS), K.dijkstra_multi(*args, math.inf, NO_TARGETS))
    targets = np.zeros(view.neighbours.shape[0], np.uint8)
    targets[np.flatnonzero(view.neighbours)[::17]] = 1
    got = K.dijkstra_multi(*args, math.inf, targets)
    want = K.dijkstra_heap(*args, math.inf, targets)
    for a, b in zip(got[:3], want[:3]):
        np.testing.assert_array_equal(a, b)
    assert got[3:] == want[3:] and got[4] >= 0
    huge = costs + 2.0**60  # beyond the buckets' exact range: the heap
    _assert_same(K.dijkstra_heap(*args[:4], huge, math.inf, NO_TARGETS),
                 K.dijkstra_multi(*args[:4], huge, math.inf, NO_TARGETS))


def test_the_kernels_as_python_give_the_compiled_result() -> None:
    """The warm-up records signatures by running the kernels as Python (firetwin.warmup): same answer there."""
    blocked, moves, flat, costs, _cells = _case(9, (20, 25), 3, 0.2, "8-safe", fractional=True)
    view = search_view_of(blocked, moves)
    args = (view.neighbours, view.move_table, blocked.shape[1] + 2, flat, costs, math.inf)
    _assert_same(K.dijkstra_buckets(*args), K.dijkstra_buckets.py_func(*args))


def test_no_source_reaches_nothing_on_both_queues() -> None:
    """A room field whose starts have no reachable room has no seeds: nothing settled, everything unreached."""
    blocked = np.zeros((5, 6), bool)
    heap, bucket = _both(blocked, "8-safe", np.zeros(0, np.int64), np.zeros(0), math.inf)
    _assert_same(heap, bucket)
    assert bucket[3] == 0 and np.all(np.isinf(bucket[0])) and np.all(bucket[1] == -1)
