"""Compiled steps of :class:`twin.controller.TimedFollower`'s command (numba): the same arithmetic, in the same
order, as the numpy expressions they replace, so the commands are the same numbers.

* :func:`nearest_sample`: ``lo + argmin((xs[lo:hi+1] - x) ** 2 + (ys[lo:hi+1] - y) ** 2)`` (numpy squares by one
  multiplication; the first of equal minima wins, as ``argmin``);
* :func:`feed_forward_index`: the feed-forward sample of :meth:`twin.controller.TimedFollower._feed_forward_sample`
  (``np.searchsorted`` on the leg's arc lengths, side ``"left"``: the first index whose value is not below the key).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from planner._moves import njit


@njit(cache=True, nogil=True)
def nearest_sample(xs: NDArray[np.float64], ys: NDArray[np.float64], x: float, y: float, lo: int, hi: int) -> int:
    """The index in ``lo..hi`` of the sample nearest ``(x, y)`` (the first of equal ones)."""
    best = np.inf
    k = lo
    for j in range(lo, hi + 1):
        dx = xs[j] - x
        dy = ys[j] - y
        d = dx * dx + dy * dy
        if d < best:
            best = d
            k = j
    return k


@njit(cache=True, nogil=True)
def _search_left(s: NDArray[np.float64], lo: int, hi: int, key: float) -> int:
    """``np.searchsorted(s[lo:hi], key)`` (side ``"left"``) for finite sorted values, relative to ``lo``."""
    a = lo
    b = hi
    while a < b:
        mid = (a + b) >> 1
        if s[mid] < key:
            a = mid + 1
        else:
            b = mid
    return a - lo


@njit(cache=True, nogil=True)
def feed_forward_index(s: NDArray[np.float64], kappa: NDArray[np.float64], i: int, last: int, s_now: float,
                       speed: float, omega_cmd: float, two_alpha: float, leads: NDArray[np.float64],
                       lead_slack: NDArray[np.float64], latency: float) -> int:
    """The first lead (longest first) whose sample's yaw-rate change ``|speed kappa - omega_cmd| / two_alpha`` is at
    least its slack, that sample's index; else the sample ``latency`` ahead (indices clipped to the leg's last)."""
    n = last + 1 - i
    for m in range(len(leads)):
        j = i + min(n - 1, _search_left(s, i, last + 1, s_now + speed * leads[m]))
        if abs(speed * kappa[j] - omega_cmd) / two_alpha >= lead_slack[m]:
            return j
    return i + min(n - 1, _search_left(s, i, last + 1, s_now + speed * latency))


@njit(cache=True, nogil=True)
def interp_at(x: float, xp: NDArray[np.float64], fp: NDArray[np.float64], lo: int, hi: int) -> float:
    """``np.interp(x, xp[lo:hi], fp[lo:hi])`` for increasing ``xp`` (numpy's algorithm, case for case: the ends,
    an exact sample, ``slope * (x - xp[j]) + fp[j]`` with ``xp[j] <= x < xp[j + 1]``, and its nan fall-backs)."""
    if hi - lo == 1:
        return float(fp[lo])
    if x != x:
        return x
    if x > xp[hi - 1]:
        return float(fp[hi - 1])
    if x < xp[lo]:
        return float(fp[lo])
    a = lo
    b = hi
    while a < b:  # the first index whose value is above x
        mid = (a + b) >> 1
        if x >= xp[mid]:
            a = mid + 1
        else:
            b = mid
    j = a - 1
    if j == hi - 1 or xp[j] == x:
        return float(fp[j])
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    value = slope * (x - xp[j]) + fp[j]
    if value != value:
        value = slope * (x - xp[j + 1]) + fp[j + 1]
        if value != value and fp[j] == fp[j + 1]:
            value = fp[j]
    return float(value)
