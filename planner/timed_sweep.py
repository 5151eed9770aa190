"""Fast exact clearances of footprint rectangles against the obstacles' edges, many at once (numpy/numba).

:class:`planner.timed.SweptCheck` asks, for every arc, rotation and straight piece of a timed route, whether the
robot's footprint keeps a clearance. Asking shapely one footprint polygon at a time (an STRtree nearest query per
polygon) costs tens of microseconds each, and a route has thousands of sampled footprints. Here every footprint is a
**box**: a centre, a heading, a half-length and a half-width (a straight piece driven along its heading sweeps
exactly the box from the start footprint's back to the end footprint's front, so a line is one box). Per box
(:func:`box_clearances`):

1. the obstacles' edges are bucketed once per obstacle set in square cells of :data:`CELL_M` (:class:`EdgeIndex`);
   a box looks only at the cells its envelope grown by ``reach`` (the distance up to which exact values matter)
   meets: an edge elsewhere is farther than ``reach`` from it;
2. an edge whose distance from the box centre minus the box's circumradius is already beyond the best so far is
   skipped; the others get the exact box-to-segment distance (in the box's frame: 0 when they intersect by the
   separating-axis test, else the least of the segment ends' distances to the box and the box corners' distances
   to the segment, exact for a convex polygon and a segment that do not meet);
3. a group of boxes (the samples of one continuous motion) whose first centre lies inside an obstacle gets 0: a box
   inside an obstacle meets no edge.

The result per box is ``min(exact distance, reach)``: exact below ``reach``, a lower bound above it, never more than
the true distance of the box to the obstacles (the body-safety promise needs a lower bound;
``tests/planner/test_timed_sweep.py`` compares it with shapely's distance on random poses). The cost per box does not
depend on the size of the floor, only on the edges nearby.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from planner._moves import njit

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: the exact distances are reduced by this much (floating-point round-off of the box frame), metres
ROUND_OFF_M = 1e-9


#: edge buckets: square cells of this size (m), or larger so that the floor has at most :data:`MAX_CELLS` of them
CELL_M = 1.0
MAX_CELLS = 4_000_000


class EdgeIndex:
    """The obstacles' boundary edges as arrays, bucketed in square cells (every cell lists the edges whose
    envelope meets it), and an STRtree of the polygons for the inside test.

    Parameters
    ----------
    obstacles : shapely geometry or None
        Obstacle polygons, metres.
    """

    def __init__(self, obstacles: Any) -> None:
        parts = [g for g in shapely.get_parts(obstacles) if not g.is_empty] if obstacles is not None else []
        segments: list[FloatArray] = []
        for polygon in parts:
            for ring in shapely.get_rings(polygon):
                xy = shapely.get_coordinates(ring)
                if len(xy) >= 2:
                    segments.append(np.concatenate([xy[:-1], xy[1:]], axis=1))
        whole = np.concatenate(segments) if segments else np.zeros((0, 4))
        # long edges in pieces of at most a cell: each piece is listed in at most 2 x 2 cells
        count = np.maximum(1, np.ceil(np.hypot(whole[:, 2] - whole[:, 0], whole[:, 3] - whole[:, 1]) / CELL_M)).astype(
            np.int64)
        owner = np.repeat(np.arange(len(whole)), count)
        k = (np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)).astype(np.float64)
        t0, t1 = k / count[owner], (k + 1) / count[owner]
        a, d = whole[owner, :2], whole[owner, 2:] - whole[owner, :2]
        self.edges: FloatArray = np.ascontiguousarray(np.concatenate([a + t0[:, None] * d, a + t1[:, None] * d],
                                                                     axis=1))
        self._polygons = np.asarray(parts, dtype=object)
        self._poly_tree = shapely.STRtree(self._polygons)
        # the crossing-number test counts every boundary once: right for a valid (Multi)Polygon, whose parts do not
        # overlap; anything else is tested with shapely
        self.parity_ok = obstacles is not None and obstacles.geom_type in ("Polygon", "MultiPolygon") and bool(
            shapely.is_valid(obstacles))
        self._bucket()

    def _bucket(self) -> None:
        e = self.edges
        if len(e) == 0:
            self.origin, self.cell_m, self.shape = (0.0, 0.0), CELL_M, (1, 1)
            self.cell_start, self.cell_edges = np.zeros(2, dtype=np.int64), np.zeros(0, dtype=np.int64)
            return
        lo = np.minimum(e[:, :2], e[:, 2:])
        hi = np.maximum(e[:, :2], e[:, 2:])
        x0, y0 = float(lo[:, 0].min()), float(lo[:, 1].min())
        width, height = float(hi[:, 0].max()) - x0, float(hi[:, 1].max()) - y0
        cell = max(CELL_M, math.sqrt(max(width, 1e-9) * max(height, 1e-9) / MAX_CELLS))
        nx, ny = int(width // cell) + 1, int(height // cell) + 1
        i0 = np.clip(((lo[:, 0] - x0) // cell).astype(np.int64), 0, nx - 1)
        i1 = np.clip(((hi[:, 0] - x0) // cell).astype(np.int64), 0, nx - 1)
        j0 = np.clip(((lo[:, 1] - y0) // cell).astype(np.int64), 0, ny - 1)
        j1 = np.clip(((hi[:, 1] - y0) // cell).astype(np.int64), 0, ny - 1)
        wide, tall = i1 - i0 + 1, j1 - j0 + 1
        count = wide * tall
        edge = np.repeat(np.arange(len(e), dtype=np.int64), count)
        k = np.arange(int(count.sum()), dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
        cells = (np.repeat(j0, count) + k // np.repeat(wide, count)) * nx + np.repeat(i0, count) + k % np.repeat(
            wide, count)
        order = np.argsort(cells, kind="stable")
        self.origin, self.cell_m, self.shape = (x0, y0), cell, (nx, ny)
        self.cell_edges = np.ascontiguousarray(edge[order])
        self.cell_start = np.concatenate([[0], np.cumsum(np.bincount(cells, minlength=nx * ny))]).astype(np.int64)

    @property
    def empty(self) -> bool:
        return len(self.edges) == 0

    def inside(self, xy: FloatArray) -> NDArray[np.bool_]:
        """Whether each point ``(n, 2)`` lies in an obstacle polygon (a point on a boundary may count either
        way: its distance to the edges is 0). A horizontal ray to the nearer side of the bucket grid, its crossings
        counted (:func:`_inside`); with shapely where the obstacles are not one valid (Multi)Polygon."""
        pts = np.ascontiguousarray(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
        out = np.zeros(len(pts), dtype=bool)
        if len(pts) == 0 or len(self._polygons) == 0:
            return out
        if not self.parity_ok:
            hit, _ = self._poly_tree.query(shapely.points(pts), predicate="intersects")
            out[hit] = True
            return out
        nx, ny = self.shape
        result: NDArray[np.bool_] = _inside(self.edges, self.cell_start, self.cell_edges, self.origin[0],
                                            self.origin[1], self.cell_m, nx, ny, pts)
        return result

    def swept(self, table: FloatArray, kinds: IntArray, shape: FloatArray, reach: float) -> FloatArray:
        """Lower bounds (m) of the clearances of swept footprints, see :func:`swept_clearances`."""
        table = np.ascontiguousarray(table, dtype=np.float64)
        if len(table) == 0:
            return np.zeros(0)
        if self.empty:
            return np.full(len(table), float(reach))
        nx, ny = self.shape
        out, start = _swept(self.edges, self.cell_start, self.cell_edges, self.origin[0], self.origin[1],
                            self.cell_m, nx, ny, table, np.ascontiguousarray(kinds, dtype=np.int64),
                            np.ascontiguousarray(shape, dtype=np.float64), float(reach), ROUND_OFF_M)
        out[self.inside(start)] = 0.0
        result: FloatArray = out
        return result

    def distances(self, boxes: FloatArray, half_width: float, reach: FloatArray) -> FloatArray:
        """Per box ``(cx, cy, heading, half-length)``: its exact distance to the nearest edge (less
        :data:`ROUND_OFF_M`) where below its ``reach``, else ``reach`` itself (the inside test is :meth:`inside`)."""
        boxes = np.ascontiguousarray(boxes, dtype=np.float64)
        reach = np.ascontiguousarray(reach, dtype=np.float64)
        if self.empty or len(boxes) == 0:
            return reach.copy()
        nx, ny = self.shape
        out: FloatArray = _box_distances(self.edges, self.cell_start, self.cell_edges, self.origin[0],
                                         self.origin[1], self.cell_m, nx, ny, boxes, float(half_width), reach,
                                         ROUND_OFF_M)
        return out


@njit(cache=True, nogil=True)
def _segment_point(px: float, py: float, x0: float, y0: float, dx: float, dy: float) -> float:
    length_sq = dx * dx + dy * dy
    t = 0.0
    if length_sq > 0.0:
        t = min(1.0, max(0.0, ((px - x0) * dx + (py - y0) * dy) / length_sq))
    return math.hypot(x0 + t * dx - px, y0 + t * dy - py)


@njit(cache=True, nogil=True)
def _box_segment(c: float, s: float, cx: float, cy: float, a: float, b: float, x0: float, y0: float, x1: float,
                 y1: float) -> float:
    """Exact distance of the box (centre, heading cos/sin, half-length a, half-width b) to a segment (0 when they
    meet): the separating-axis test, else the least end-to-box and corner-to-segment distance."""
    ex0, ey0, ex1, ey1 = x0 - cx, y0 - cy, x1 - cx, y1 - cy
    u0, v0 = c * ex0 + s * ey0, -s * ex0 + c * ey0
    u1, v1 = c * ex1 + s * ey1, -s * ex1 + c * ey1
    du, dv = u1 - u0, v1 - v0
    if not (min(u0, u1) > a or max(u0, u1) < -a or min(v0, v1) > b or max(v0, v1) < -b
            or abs(du * v0 - dv * u0) > a * abs(dv) + b * abs(du)):
        return 0.0
    best = min(math.hypot(max(abs(u0) - a, 0.0), max(abs(v0) - b, 0.0)),
               math.hypot(max(abs(u1) - a, 0.0), max(abs(v1) - b, 0.0)))
    best = min(best, _segment_point(a, b, u0, v0, du, dv), _segment_point(-a, b, u0, v0, du, dv),
               _segment_point(-a, -b, u0, v0, du, dv), _segment_point(a, -b, u0, v0, du, dv))
    return best


@njit(cache=True, nogil=True)
def _inside(edges: FloatArray, cell_start: IntArray, cell_edges: IntArray, ox: float, oy: float, cell: float,
            nx: int, ny: int, pts: FloatArray) -> NDArray[np.bool_]:
    """Crossing number of a horizontal ray from each point to the nearer side of the grid (odd: inside). An edge
    piece crosses the ray where ``y0 > py`` differs from ``y1 > py`` (each boundary point counted once); it is
    counted in the cell column of its crossing only (a piece is listed in up to two columns)."""
    n = pts.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for k in range(n):
        px, py = pts[k, 0], pts[k, 1]
        j = int(math.floor((py - oy) / cell))
        i = int(math.floor((px - ox) / cell))
        if j < 0 or j >= ny or i >= nx or i < 0:
            continue  # outside the grid: outside every obstacle
        right = nx - 1 - i <= i
        lo, hi = (i, nx - 1) if right else (0, i)
        crossings = 0
        for col in range(lo, hi + 1):
            q = j * nx + col
            for m in range(cell_start[q], cell_start[q + 1]):
                e = cell_edges[m]
                x0, y0, x1, y1 = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                if (y0 > py) == (y1 > py):
                    continue
                xc = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
                if (right and xc <= px) or (not right and xc >= px):
                    continue
                if min(max(int(math.floor((xc - ox) / cell)), 0), nx - 1) != col:
                    continue
                crossings += 1
        out[k] = crossings % 2 == 1
    return out


@njit(cache=True, nogil=True)
def _box_distance(edges: FloatArray, cell_start: IntArray, cell_edges: IntArray, ox: float, oy: float, cell: float,
                  nx: int, ny: int, cx: float, cy: float, heading: float, a: float, b: float, best: float,
                  round_off: float) -> float:
    """``min(best, distance of the box to the nearest edge - round_off)``, looking only at the cells the box's
    envelope grown by ``best`` meets."""
    c, s = math.cos(heading), math.sin(heading)
    ex = abs(c) * a + abs(s) * b + best
    ey = abs(s) * a + abs(c) * b + best
    radius = math.hypot(a, b)
    i0 = int(math.floor((cx - ex - ox) / cell))
    i1 = int(math.floor((cx + ex - ox) / cell))
    j0 = int(math.floor((cy - ey - oy) / cell))
    j1 = int(math.floor((cy + ey - oy) / cell))
    if i1 < 0 or j1 < 0 or i0 >= nx or j0 >= ny:
        return best
    for j in range(max(j0, 0), min(j1, ny - 1) + 1):
        for i in range(max(i0, 0), min(i1, nx - 1) + 1):
            q = j * nx + i
            for m in range(cell_start[q], cell_start[q + 1]):
                e = cell_edges[m]
                x0, y0, x1, y1 = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                if _segment_point(cx, cy, x0, y0, x1 - x0, y1 - y0) - radius >= best:
                    continue  # the box lies within its circumcircle
                d = _box_segment(c, s, cx, cy, a, b, x0, y0, x1, y1) - round_off
                if d < best:
                    best = d
    return best


@njit(cache=True, nogil=True)
def _box_distances(edges: FloatArray, cell_start: IntArray, cell_edges: IntArray, ox: float, oy: float,
                   cell: float, nx: int, ny: int, boxes: FloatArray, b: float, reach: FloatArray,
                   round_off: float) -> FloatArray:
    n = boxes.shape[0]
    out = np.empty(n)
    for k in range(n):
        out[k] = _box_distance(edges, cell_start, cell_edges, ox, oy, cell, nx, ny, boxes[k, 0], boxes[k, 1],
                               boxes[k, 2], boxes[k, 3], b, reach[k], round_off)
    return out


@njit(cache=True, nogil=True)
def _swept(edges: FloatArray, cell_start: IntArray, cell_edges: IntArray, ox: float, oy: float, cell: float,
           nx: int, ny: int, table: FloatArray, kinds: IntArray, shape: FloatArray, reach: float,
           round_off: float) -> tuple[FloatArray, FloatArray]:
    """Per piece (``table`` rows ``x0, y0, heading0, length, curvature, turn``; ``kinds`` 0 line, 1 arc, 2 spin;
    ``shape`` = half-length, half-width, half-diagonal, heading step, arc-length step, line box length): the least
    distance of its boxes to the edges, less its slack (``reach`` where it keeps ``reach``), and its start point."""
    n = table.shape[0]
    out = np.empty(n)
    start = np.empty((n, 2))
    hl, hw, half_diag, step_rad, step_m, line_box = shape[0], shape[1], shape[2], shape[3], shape[4], shape[5]
    for p in range(n):
        x0, y0, h0, length, k, turn = table[p, 0], table[p, 1], table[p, 2], table[p, 3], table[p, 4], table[p, 5]
        start[p, 0], start[p, 1] = x0, y0
        c0, s0 = math.cos(h0), math.sin(h0)
        if kinds[p] == 0:  # a line: its swept box as boxes of at most line_box end to end
            count = max(1, int(math.ceil(length / line_box)))
            step = length / count
            best = reach
            for i in range(count):
                mid = (i + 0.5) * step
                best = _box_distance(edges, cell_start, cell_edges, ox, oy, cell, nx, ny, x0 + mid * c0,
                                     y0 + mid * s0, h0, hl + step / 2, hw, best, round_off)
            out[p] = best
            continue
        count = max(2, int(math.ceil(max(abs(turn) / step_rad, length / step_m))) + 1)
        slack = (length + half_diag * abs(turn)) / (count - 1) / 2
        cap = reach + slack
        best = cap
        for i in range(count):
            f = i / (count - 1)
            if kinds[p] == 2:
                x, y, h = x0, y0, h0 + f * turn
            elif abs(k) < 1e-12:
                x, y, h = x0 + f * length * c0, y0 + f * length * s0, h0
            else:
                h = h0 + k * f * length
                x, y = x0 + (math.sin(h) - s0) / k, y0 - (math.cos(h) - c0) / k
            best = _box_distance(edges, cell_start, cell_edges, ox, oy, cell, nx, ny, x, y, h, hl, hw, best,
                                 round_off)
        out[p] = reach if best >= cap else best - slack
    return out, start


@njit(cache=True, nogil=True)
def piece_poses(table: FloatArray, kinds: IntArray, counts: IntArray) -> FloatArray:
    """Poses ``(sum(counts), 4)`` (arc length from the piece's start, x, y, heading) at ``counts[p] >= 2`` evenly
    spaced arc lengths of every piece (rows of ``table`` and ``kinds`` as in :func:`_swept`), both ends included;
    a rotation's heading turns through its angle."""
    out = np.empty((int(counts.sum()), 4))
    row = 0
    for p in range(table.shape[0]):
        x0, y0, h0, length, k, turn = table[p, 0], table[p, 1], table[p, 2], table[p, 3], table[p, 4], table[p, 5]
        c0, s0 = math.cos(h0), math.sin(h0)
        n = counts[p]
        for i in range(n):
            f = i / (n - 1)
            s = length if i == n - 1 else f * length
            if kinds[p] == 2:
                x, y, h = x0, y0, h0 + f * turn
            elif abs(k) < 1e-12:
                x, y, h = x0 + s * c0, y0 + s * s0, h0
            else:
                h = h0 + k * s
                x, y = x0 + (math.sin(h) - s0) / k, y0 - (math.cos(h) - c0) / k
            out[row, 0], out[row, 1], out[row, 2], out[row, 3] = s, x, y, h
            row += 1
    return out


def box_clearances(index: EdgeIndex, boxes: FloatArray, group: IntArray, half_width: float,
                   reach: FloatArray) -> FloatArray:
    """Lower bounds (m) of the distances of boxes to the obstacles: exact where below their group's ``reach``.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        ``cx, cy, heading, half_length`` per box, metres and radians.
    group : ndarray of int, shape (n,)
        The group of each box, ``0 .. k-1`` in order, with each group's boxes contiguous and connected (the
        samples of one continuous motion: a group whose first centre is inside an obstacle is inside it as a whole,
        or meets an edge, which the distances show).
    half_width : float
        The boxes' half-width, metres.
    reach : ndarray, shape (k,)
        Per group, the distance up to which exact values are needed, metres.
    """
    n = len(boxes)
    if n == 0:
        return np.full(0, np.inf)
    g_reach = np.asarray(reach, dtype=np.float64)
    out = index.distances(boxes, half_width, g_reach[group])
    first = np.searchsorted(group, np.arange(len(g_reach)))
    inside = index.inside(boxes[first, :2])
    out[inside[group]] = 0.0
    result: FloatArray = np.maximum(out, 0.0)
    return result
