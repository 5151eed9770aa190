"""THE heap of the planner's kernels: a 4-ary min-heap of interleaved ``(key, node)`` pairs in one float64 array.

A* and JPS (key ``g + h``), the cost field (key: cost) and the bottleneck searches (key: minus the bottleneck) all
use it.
Capacity is the caller's job: :func:`grow` / :func:`room`.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from planner._moves import njit


@njit(cache=True, nogil=True, inline="always")
def push(heap: NDArray[np.float64], size: int, key: float, n: int) -> int:
    """4-ary min-heap push (hole sift-up); returns the new size. Capacity is the caller's job.

    ``heap`` is one float64 array of interleaved ``(key, node)`` pairs (``heap[2 i]`` key, ``heap[2 i + 1]`` node;
    flat indices are exact in float64): a sift step touches one array, the four children share a cache line.
    """
    i = size
    while i > 0:
        parent = (i - 1) >> 2
        pk = heap[2 * parent]
        if key < pk:
            heap[2 * i] = pk
            heap[2 * i + 1] = heap[2 * parent + 1]
            i = parent
        else:
            break
    heap[2 * i] = key
    heap[2 * i + 1] = n
    return size + 1


@njit(cache=True, nogil=True, inline="always")
def pop(heap: NDArray[np.float64], size: int) -> int:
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
        bk = heap[2 * first]
        last = first + 4
        if last > size:
            last = size
        for j in range(first + 1, last):
            kj = heap[2 * j]
            if kj < bk:
                bk = kj
                best = j
        if bk < key:
            heap[2 * i] = bk
            heap[2 * i + 1] = heap[2 * best + 1]
            i = best
        else:
            break
    heap[2 * i] = key
    heap[2 * i + 1] = n
    return size


@njit(cache=True, nogil=True, inline="always")
def _copy_into(out: NDArray[np.float64], heap: NDArray[np.float64], count: int) -> None:
    """``out[:count] = heap[:count]`` as a loop: numba's slice assignment compiles a shape-mismatch error message
    (string formatting, about 3 s of the first compile in a process) that a copy of a known length never needs."""
    for i in range(count):
        out[i] = heap[i]


@njit(cache=True, nogil=True)
def grow(heap: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """A heap array of twice the capacity holding the first ``size`` entries."""
    out = np.empty(2 * heap.shape[0], np.float64)
    _copy_into(out, heap, 2 * size)
    return out


@njit(cache=True, nogil=True, inline="always")  # inlined: called with constants, it compiled once per constant
def room(heap: NDArray[np.float64], size: int, extra: int) -> NDArray[np.float64]:
    """``heap``, or a copy of twice the capacity when ``extra`` more entries would not fit."""
    if 2 * (size + extra) <= heap.shape[0]:
        return heap
    out = np.empty(2 * heap.shape[0] + 2 * extra, np.float64)
    _copy_into(out, heap, 2 * size)
    return out
