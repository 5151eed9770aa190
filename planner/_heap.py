"""THE heap of the planner's kernels: a 4-ary min-heap of interleaved ``(key, node)`` pairs in one float64 array.

A* and JPS (key ``g + h``), the cost field (key: cost) and the bottleneck searches (key: minus the bottleneck) all
use it; with ``lex`` equal keys pop in node order (a total order, what the cost field's batch routes rely on).
Capacity is the caller's job: :func:`grow` / :func:`room`.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from planner._moves import njit


@njit(cache=True, nogil=True, inline="always")
def _before(heap: NDArray[np.float64], key: float, n: float, j: int, lex: bool) -> bool:
    """Whether ``(key, n)`` orders before entry ``j``: by key, and with ``lex`` by node among equal keys."""
    kj = heap[2 * j]
    return key < kj or (lex and key == kj and n < heap[2 * j + 1])


@njit(cache=True, nogil=True, inline="always")
def push(heap: NDArray[np.float64], size: int, key: float, n: int, lex: bool = False) -> int:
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
def pop(heap: NDArray[np.float64], size: int, lex: bool = False) -> int:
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
def grow(heap: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """A heap array of twice the capacity holding the first ``size`` entries."""
    out = np.empty(2 * heap.shape[0], np.float64)
    out[: 2 * size] = heap[: 2 * size]
    return out



@njit(cache=True, nogil=True)
def room(heap: NDArray[np.float64], size: int, extra: int) -> NDArray[np.float64]:
    """``heap``, or a copy of twice the capacity when ``extra`` more entries would not fit."""
    if 2 * (size + extra) <= heap.shape[0]:
        return heap
    out = np.empty(2 * heap.shape[0] + 2 * extra, np.float64)
    out[: 2 * size] = heap[: 2 * size]
    return out
