"""Compiled rasterisation: exact segment-to-cell distances in a band around the edges, even-odd fill of centres.

Works in *cell units* relative to the grid origin: cell ``[r, c]`` is the square ``[c, c + 1] x [r, r + 1]`` and
its centre is ``(c + 0.5, r + 0.5)``.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from planner._moves import njit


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
