"""Compiled exact distances from polylines and footprints to the obstacle edges, for the per-route body checks.

The obstacles' edges (in their rings' order) are kept in a uniform bucket grid, so that a query measures only the
edges near it: the cost of a route's checks does not grow with the floor. The arithmetic is GEOS's
(``algorithm::Distance::pointToSegment`` and ``segmentToSegment``, the same operations in the same order, so the
values are those ``shapely.distance`` gives), and a geometry inside an obstacle, or an obstacle inside a footprint,
is at distance 0 (GEOS's containment test: the first vertex of one inside the other).

Layout of the index arrays (built by :class:`planner.body_turns.ObstacleIndex`):

* ``edges`` ``(m, 6)``: ``ax, ay, bx, by`` of every ring segment and the column and row of the first bucket its
  bounding box meets;
* ``ring_start`` ``(r + 1,)`` offsets into ``ring_xy`` ``(v, 2)`` (closed rings), ``poly_ring`` ``(p + 1,)`` offsets
  into the rings of each polygon (exterior first); ``poly_box`` ``(p, 4)`` bounding boxes;
* ``grid`` ``(x0, y0, size, nx, ny)`` and CSR lists ``edge_start``/``edge_ids`` and ``poly_start``/``poly_ids`` of the
  edges and polygons whose bounding box meets each bucket (row-major, ``iy * nx + ix``).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any, cast

import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic, overload
from numpy.typing import NDArray

from planner._moves import njit


@njit(cache=True, nogil=True)
def point_to_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """GEOS ``Distance::pointToSegment``, operation for operation."""
    if ax == bx and ay == by:
        dx = px - ax
        dy = py - ay
        return math.sqrt(dx * dx + dy * dy)
    r = ((px - ax) * (bx - ax) + (py - ay) * (by - ay)) / ((bx - ax) * (bx - ax) + (by - ay) * (by - ay))
    if r <= 0.0:
        dx = px - ax
        dy = py - ay
        return math.sqrt(dx * dx + dy * dy)
    if r >= 1.0:
        dx = px - bx
        dy = py - by
        return math.sqrt(dx * dx + dy * dy)
    s = ((ay - py) * (bx - ax) - (ax - px) * (by - ay)) / ((bx - ax) * (bx - ax) + (by - ay) * (by - ay))
    return abs(s) * math.sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay))


@njit(cache=True, nogil=True)
def segment_to_segment(ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float,
                       dy: float) -> float:
    """GEOS ``Distance::segmentToSegment``, operation for operation."""
    if ax == bx and ay == by:
        return point_to_segment(ax, ay, cx, cy, dx, dy)
    if cx == dx and cy == dy:
        return point_to_segment(dx, dy, ax, ay, bx, by)
    no_intersection = False
    if (max(cx, dx) < min(ax, bx) or min(cx, dx) > max(ax, bx) or max(cy, dy) < min(ay, by)
            or min(cy, dy) > max(ay, by)):
        no_intersection = True
    else:
        denom = (bx - ax) * (dy - cy) - (by - ay) * (dx - cx)
        if denom == 0:
            no_intersection = True
        else:
            r_num = (ay - cy) * (dx - cx) - (ax - cx) * (dy - cy)
            s_num = (ay - cy) * (bx - ax) - (ax - cx) * (by - ay)
            s = s_num / denom
            r = r_num / denom
            if r < 0 or r > 1 or s < 0 or s > 1:
                no_intersection = True
    if no_intersection:
        return min(point_to_segment(ax, ay, cx, cy, dx, dy),
                   min(point_to_segment(bx, by, cx, cy, dx, dy),
                       min(point_to_segment(cx, cy, ax, ay, bx, by), point_to_segment(dx, dy, ax, ay, bx, by))))
    return 0.0


@njit(cache=True, nogil=True)
def _in_ring(px: float, py: float, xy: NDArray[np.float64], lo: int, hi: int) -> int:
    """1 inside, 0 outside, 2 on the boundary of the closed ring ``xy[lo:hi]`` (crossing number)."""
    crossings = 0
    for k in range(lo, hi - 1):
        x1 = xy[k, 0]
        y1 = xy[k, 1]
        x2 = xy[k + 1, 0]
        y2 = xy[k + 1, 1]
        if point_to_segment(px, py, x1, y1, x2, y2) == 0.0:
            return 2
        if (y1 > py) != (y2 > py):
            t = (py - y1) / (y2 - y1)
            if px < x1 + t * (x2 - x1):
                crossings += 1
    return crossings & 1


@njit(cache=True, nogil=True)
def _not_exterior(px: float, py: float, poly: int, poly_ring: NDArray[np.int64], ring_start: NDArray[np.int64],
                  ring_xy: NDArray[np.float64], poly_box: NDArray[np.float64]) -> bool:
    """Whether the point lies in the polygon or on its boundary (holes excluded)."""
    if px < poly_box[poly, 0] or px > poly_box[poly, 2] or py < poly_box[poly, 1] or py > poly_box[poly, 3]:
        return False
    first = poly_ring[poly]
    where = _in_ring(px, py, ring_xy, ring_start[first], ring_start[first + 1])
    if where != 1:
        return where == 2
    for ring in range(first + 1, poly_ring[poly + 1]):
        hole = _in_ring(px, py, ring_xy, ring_start[ring], ring_start[ring + 1])
        if hole == 2:
            return True
        if hole == 1:
            return False
    return True


@njit(cache=True, nogil=True)
def _bucket_range(lo: float, hi: float, origin: float, size: float, count: int) -> tuple[int, int]:
    a = int(math.floor((lo - origin) / size))
    b = int(math.floor((hi - origin) / size))
    return max(0, min(count - 1, a)), max(0, min(count - 1, b))


@njit(cache=True, nogil=True)
def _edges_min(q: NDArray[np.float64], n: int, edges: NDArray[np.float64], grid: NDArray[np.float64],
               edge_start: NDArray[np.int64], edge_ids: NDArray[np.int64], box: NDArray[np.float64],
               reach: float, best: float) -> float:
    """Smallest segment distance between the query polyline ``q[:n]`` and the edges of the buckets meeting its box
    grown by ``reach`` (and below ``best``); an edge listed in several of them is measured in the first only."""
    x0, y0, size = grid[0], grid[1], grid[2]
    nx, ny = int(grid[3]), int(grid[4])
    ix0, ix1 = _bucket_range(box[0] - reach, box[2] + reach, x0, size, nx)
    iy0, iy1 = _bucket_range(box[1] - reach, box[3] + reach, y0, size, ny)
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            b = iy * nx + ix
            for k in range(edge_start[b], edge_start[b + 1]):
                e = edge_ids[k]
                if ix != max(ix0, int(edges[e, 4])) or iy != max(iy0, int(edges[e, 5])):
                    continue  # measured in the first bucket of the window that lists it
                cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                if n == 1:
                    d = point_to_segment(q[0, 0], q[0, 1], cx, cy, dx, dy)
                    if d < best:
                        best = d
                    continue
                for i in range(n - 1):
                    d = segment_to_segment(q[i, 0], q[i, 1], q[i + 1, 0], q[i + 1, 1], cx, cy, dx, dy)
                    if d < best:
                        best = d
    return best


@njit(cache=True, nogil=True)
def _contained(q: NDArray[np.float64], n: int, closed: bool, box: NDArray[np.float64], grid: NDArray[np.float64],
               poly_start: NDArray[np.int64], poly_ids: NDArray[np.int64], poly_ring: NDArray[np.int64],
               ring_start: NDArray[np.int64], ring_xy: NDArray[np.float64], poly_box: NDArray[np.float64]) -> bool:
    """GEOS's containment test: the query's first vertex in an obstacle, or (for a closed query ring) an
    obstacle's first vertex in the query."""
    x0, y0, size = grid[0], grid[1], grid[2]
    nx, ny = int(grid[3]), int(grid[4])
    ix, _ = _bucket_range(q[0, 0], q[0, 0], x0, size, nx)
    iy, _ = _bucket_range(q[0, 1], q[0, 1], y0, size, ny)
    b = iy * nx + ix
    for k in range(poly_start[b], poly_start[b + 1]):
        if _not_exterior(q[0, 0], q[0, 1], poly_ids[k], poly_ring, ring_start, ring_xy, poly_box):
            return True
    if not closed:
        return False
    ix0, ix1 = _bucket_range(box[0], box[2], x0, size, nx)
    iy0, iy1 = _bucket_range(box[1], box[3], y0, size, ny)
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            b = iy * nx + ix
            for k in range(poly_start[b], poly_start[b + 1]):
                p = poly_ids[k]
                v = ring_start[poly_ring[p]]
                px, py = ring_xy[v, 0], ring_xy[v, 1]
                if px < box[0] or px > box[2] or py < box[1] or py > box[3]:
                    continue
                if _in_ring(px, py, q, 0, n) != 0:
                    return True
    return False


@njit(cache=True, nogil=True)
def query_distances(queries: NDArray[np.float64], counts: NDArray[np.int64], closed: bool,
                    edges: NDArray[np.float64], grid: NDArray[np.float64], edge_start: NDArray[np.int64],
                    edge_ids: NDArray[np.int64], poly_start: NDArray[np.int64], poly_ids: NDArray[np.int64],
                    poly_ring: NDArray[np.int64], ring_start: NDArray[np.int64], ring_xy: NDArray[np.float64],
                    poly_box: NDArray[np.float64]) -> NDArray[np.float64]:
    """Exact distance of each query geometry ``queries[i, :counts[i]]`` (a point, a polyline, or with ``closed``
    a polygon's closed ring) to the obstacles (``inf`` without edges)."""
    out = np.full(len(counts), np.inf)
    if len(edges) == 0:
        return out
    box = np.empty(4)
    span = max(grid[2] * grid[3], grid[2] * grid[4])
    for i in range(len(counts)):
        n = counts[i]
        q = queries[i]
        box[0] = q[0, 0]
        box[1] = q[0, 1]
        box[2] = q[0, 0]
        box[3] = q[0, 1]
        for k in range(1, n):
            box[0] = min(box[0], q[k, 0])
            box[1] = min(box[1], q[k, 1])
            box[2] = max(box[2], q[k, 0])
            box[3] = max(box[3], q[k, 1])
        if _contained(q, n, closed, box, grid, poly_start, poly_ids, poly_ring, ring_start, ring_xy, poly_box):
            out[i] = 0.0
            continue
        best = np.inf
        for k in range(max(1, n - 1)):  # segment by segment, each against the edges near it
            piece = q[k : k + 2] if n > 1 else q[0:1]
            m = 2 if n > 1 else 1
            # a long segment is looked up in stretches of about a bucket (their boxes, not the segment's box);
            # it is measured whole, so the values do not depend on the stretches
            ax, ay, bx, by = piece[0, 0], piece[0, 1], piece[m - 1, 0], piece[m - 1, 1]
            parts = max(1, int(math.ceil(max(abs(bx - ax), abs(by - ay)) / grid[2])))
            slack = 1e-9 * (abs(bx - ax) + abs(by - ay)) + 1e-12  # the stretches' rounding: no gap between them
            # every edge within ``reach`` of the piece meets a bucket of a stretch's box grown by ``reach``: with
            # the best distance so far as the reach no nearer edge is missed; without one, grow until one is seen
            reach = best if best < np.inf else 0.0
            while True:
                for s in range(parts):
                    f0 = s / parts
                    f1 = (s + 1) / parts
                    x0 = ax + (bx - ax) * f0
                    y0 = ay + (by - ay) * f0
                    x1 = ax + (bx - ax) * f1
                    y1 = ay + (by - ay) * f1
                    box[0] = min(x0, x1) - slack
                    box[1] = min(y0, y1) - slack
                    box[2] = max(x0, x1) + slack
                    box[3] = max(y0, y1) + slack
                    best = _edges_min(piece, m, edges, grid, edge_start, edge_ids, box, reach, best)
                if best <= reach or reach > 2 * span:
                    break
                reach = best if best < np.inf else max(2.0 * reach, grid[2])
            if best == 0.0:
                break
        out[i] = best
    return out


@njit(cache=True, nogil=True)
def cell_turns(cells: NDArray[np.int64], span: int) -> int:
    """Interior vertices of an integer cell path ``(k, 2)`` where the direction changes (repeated cells skipped): a
    vertex turns unless the steps into and out of it are parallel and point the same way; -1 when a coordinate
    spans more than ``span`` cells."""
    lo = cells[0, 0]
    hi = cells[0, 0]
    for k in range(len(cells)):
        for j in range(2):
            lo = min(lo, cells[k, j])
            hi = max(hi, cells[k, j])
    if hi - lo > span:
        return -1
    count = 0
    pr = 0
    pc = 0
    have = False
    for k in range(1, len(cells)):
        dr = cells[k, 0] - cells[k - 1, 0]
        dc = cells[k, 1] - cells[k - 1, 1]
        if dr == 0 and dc == 0:
            continue
        if have:
            cross = pr * dc - pc * dr
            dot = pr * dr + pc * dc
            if cross != 0 or dot <= 0:
                count += 1
        pr = dr
        pc = dc
        have = True
    return count


@njit(cache=True, nogil=True)
def look_back(parent: NDArray[np.int32], cells: NDArray[np.int64], wp: int, steps: int) -> NDArray[np.int64]:
    """For each cell ``(row, col)``, the cell ``steps`` parents back along the padded parent chain (or the source,
    where the chain ends), ``(k, 2)``."""
    out = np.empty_like(cells)
    for i in range(len(cells)):
        node = (cells[i, 0] + 1) * wp + cells[i, 1] + 1
        for _ in range(steps):
            up = parent[node]
            if up < 0:
                break
            node = up
        row = node // wp
        out[i, 0] = row - 1
        out[i, 1] = node - row * wp - 1
    return out


def _fma_intrinsic(typingctx: object, a: object, b: object, c: object) -> object:
    """``a * b + c`` rounded once (LLVM's ``fma``): what numpy's ``(k, 2) @ (2,)`` gives row by row (BLAS)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: object, builder: object, signature: object, args: object) -> object:
        double = ir.DoubleType()
        fn = builder.module.declare_intrinsic(  # type: ignore[attr-defined]
            "llvm.fma", [double], ir.FunctionType(double, [double, double, double]))
        return builder.call(fn, args)  # type: ignore[attr-defined]

    return sig, codegen


#: LLVM's ``fma`` as a numba intrinsic (usable in kernels only; typed for mypy: numba ships no stubs)
_fma_llvm = cast(Callable[[float, float, float], float], intrinsic(_fma_intrinsic))


def _fma(a: float, b: float, c: float) -> float:
    """``a * b + c`` rounded once: in a kernel LLVM's ``fma`` (the overload below); run as Python (the warm-up
    records the kernels so) the exact value through fractions, rounded once by the correctly rounded division."""
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        return a * b + c
    return float(Fraction(a) * Fraction(b) + Fraction(c))


@overload(_fma)
def _fma_overload(a, b, c):  # type: ignore[no-untyped-def]  # numba matches the parameters by name, untyped
    def impl(a, b, c):  # type: ignore[no-untyped-def]
        return _fma_llvm(a, b, c)

    return impl


@njit(cache=True, nogil=True)
def _two_product(x: float, y: float) -> tuple[float, float]:
    """``(hi, lo)`` with ``hi + lo == x * y`` exactly (Dekker's split, as CPython's ``dl_mul``)."""
    split = 134217729.0  # 2**27 + 1
    xx = x * split
    yy = y * split
    px = xx - (xx - x)
    py = yy - (yy - y)
    qx = x - px
    qy = y - py
    hi = x * y
    lo = ((px * py - hi) + px * qy + qx * py) + qx * qy
    return hi, lo


@njit(cache=True, nogil=True)
def py_hypot(x: float, y: float) -> float:
    """CPython's ``math.hypot(x, y)`` of finite values, operation for operation (``vector_norm``: scaled, squared
    losslessly, one differential correction), which libm's ``hypot`` differs from in the last bit at times."""
    ax = abs(x)
    ay = abs(y)
    top = max(ax, ay)
    if top == 0.0 or math.isinf(top):
        return top
    _m, max_e = math.frexp(top)
    if max_e < -1023:  # subnormal: as CPython, brought into the normal range first
        return 2.2250738585072014e-308 * py_hypot(ax / 2.2250738585072014e-308, ay / 2.2250738585072014e-308)
    scale = math.ldexp(1.0, -max_e)
    csum = 1.0
    frac1 = 0.0
    frac2 = 0.0
    for v in (ax, ay):
        v = v * scale
        hi, lo = _two_product(v, v)
        s = csum + hi
        frac2 += (csum - s) + hi
        csum = s
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi, lo = _two_product(-h, h)
    s = csum + hi
    frac2 += (csum - s) + hi
    csum = s
    frac1 += lo
    v = csum - 1.0 + (frac1 + frac2)
    h += v / (2.0 * h)
    return h / scale


@njit(cache=True, nogil=True)
def straighten_keep(pts: NDArray[np.float64], seg_clear: NDArray[np.float64], tolerance: float, slack: float,
                    edges: NDArray[np.float64], grid: NDArray[np.float64], edge_start: NDArray[np.int64],
                    edge_ids: NDArray[np.int64], poly_start: NDArray[np.int64], poly_ids: NDArray[np.int64],
                    poly_ring: NDArray[np.int64], ring_start: NDArray[np.int64], ring_xy: NDArray[np.float64],
                    poly_box: NDArray[np.float64]) -> NDArray[np.bool_]:
    """The vertices :func:`planner.body_turns.straighten` keeps of ``pts`` ``(n, 2)`` (n >= 3; ``seg_clear`` the
    distances of its segments): Douglas-Peucker with the clearance test, the arithmetic of the numpy version
    (``@`` as numpy's: one row plain, more rows BLAS's fused multiply-add, ``math.hypot`` as CPython's, ``np.hypot`` as libm's, the first maximum)."""
    n = len(pts)
    keep = np.zeros(n, dtype=np.bool_)
    keep[0] = True
    keep[n - 1] = True
    chord = np.empty((1, 2, 2))
    count = np.full(1, 2, dtype=np.int64)
    stack = np.empty((2 * n + 2, 2), dtype=np.int64)
    top = 0
    stack[0, 0] = 0
    stack[0, 1] = n - 1
    top = 1
    while top > 0:
        top -= 1
        i = stack[top, 0]
        j = stack[top, 1]
        if j - i < 2:
            continue
        ax, ay, bx, by = pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]
        abx = bx - ax
        aby = by - ay
        length = py_hypot(abx, aby)
        worst = -1.0
        k = i + 1
        for m in range(i + 1, j):
            dx = pts[m, 0] - ax
            dy = pts[m, 1] - ay
            if length < 1e-12:
                dev = np.hypot(dx, dy)
            else:
                dot = dx * abx + dy * aby if j - i == 2 else _fma(dx, abx, dy * aby)  # numpy: one row plain
                t = dot / (length * length)
                t = min(max(t, 0.0), 1.0)
                dev = np.hypot(pts[m, 0] - (ax + t * abx), pts[m, 1] - (ay + t * aby))
            if dev > worst or m == i + 1:
                worst = dev
                k = m
        if worst <= tolerance:
            chord[0, 0, 0] = ax
            chord[0, 0, 1] = ay
            chord[0, 1, 0] = bx
            chord[0, 1, 1] = by
            clear = query_distances(chord, count, False, edges, grid, edge_start, edge_ids, poly_start, poly_ids,
                                    poly_ring, ring_start, ring_xy, poly_box)[0]
            lowest = seg_clear[i]
            for m in range(i + 1, j):
                lowest = min(lowest, seg_clear[m])
            if clear >= lowest - slack:
                continue
        keep[k] = True
        stack[top, 0] = i
        stack[top, 1] = k
        stack[top + 1, 0] = k
        stack[top + 1, 1] = j
        top += 2
    return keep


@njit(cache=True, nogil=True)
def compress_indices(points: NDArray[np.float64]) -> NDArray[np.int64]:
    """The vertices :func:`planner.body_turns._compress` keeps of ``points`` ``(n, 2)``: repeated points dropped
    (steps of at most 1e-12 m), then interior vertices on a straight line (exactly collinear, same direction); the
    arithmetic of the numpy version."""
    n = len(points)
    kept = np.empty(n, dtype=np.int64)
    m = 0
    for i in range(n):
        if i == 0 or np.hypot(points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1]) > 1e-12:
            kept[m] = i
            m += 1
    if m <= 2:
        return kept[:m]
    out = np.empty(m, dtype=np.int64)
    out[0] = kept[0]
    count = 1
    for v in range(1, m - 1):
        p, q, r = kept[v - 1], kept[v], kept[v + 1]
        ax = points[q, 0] - points[p, 0]
        ay = points[q, 1] - points[p, 1]
        bx = points[r, 0] - points[q, 0]
        by = points[r, 1] - points[q, 1]
        cross = ax * by - ay * bx
        dot = ax * bx + ay * by
        scale = np.hypot(ax, ay) * np.hypot(bx, by)
        if not (abs(cross) <= 1e-9 * scale and dot > 0):
            out[count] = q
            count += 1
    out[count] = kept[m - 1]
    return out[: count + 1]


@njit(cache=True, nogil=True)
def _block_sum(a: NDArray[np.float64], lo: int, n: int) -> float:
    """numpy's pairwise summation of ``a[lo:lo + n]`` for ``n <= 128`` (its unrolled block)."""
    if n < 8:
        res = -0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r = a[lo : lo + 8].copy()
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[lo + i]
        i += 1
    return float(res)


@njit(cache=True, nogil=True)
def _pairwise_sum(a: NDArray[np.float64], lo: int, n: int) -> float:
    """numpy's ``a[lo:lo + n].sum()`` of float64, operation for operation: blocks of at most 128 summed as
    :func:`_block_sum`, longer runs split in halves (a multiple of 8 first) and the halves' sums added (the
    recursion unrolled on a stack: a cached recursive kernel does not load)."""
    if n <= 128:
        return _block_sum(a, lo, n)
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    stage = np.zeros(64, dtype=np.int64)
    left = np.zeros(64)
    right = np.zeros(64)
    los[0], ns[0], stage[0] = lo, n, 0
    top = 1
    result = 0.0
    while top > 0:
        t = top - 1
        half = ns[t] // 2
        half -= half % 8
        if ns[t] > 128 and stage[t] < 2:
            stage[t] += 1
            los[top] = los[t] if stage[t] == 1 else los[t] + half
            ns[top] = half if stage[t] == 1 else ns[t] - half
            stage[top] = 0
            top += 1
            continue
        value = _block_sum(a, los[t], ns[t]) if ns[t] <= 128 else left[t] + right[t]
        top -= 1
        if top == 0:
            result = value
        elif stage[top - 1] == 1:
            left[top - 1] = value
        else:
            right[top - 1] = value
    return result


@njit(cache=True, nogil=True)
def _wrap(angle: float) -> float:
    """``(angle + pi) % (2 pi) - pi`` as numpy's float remainder computes it (fmod, then the divisor's sign)."""
    x = angle + math.pi
    mod = np.fmod(x, 2 * math.pi)  # exact
    if mod != 0.0:
        if mod < 0.0:
            mod += 2 * math.pi
    else:
        mod = 0.0
    return float(mod - math.pi)


@njit(cache=True, nogil=True)
def ranking_time(cells: NDArray[np.int64], x0: float, y0: float, cell_m: float, default: float, skip_m: float,
                 speed: float, rotate_above: float, omega: float, alpha: float,
                 short_below: float) -> tuple[float, float]:
    """``(path s, arrival heading)`` of the polyline of the centres of ``cells`` ``(k, 2)``: what
    :meth:`planner.approach.TravelModel.path_s` and :func:`planner.approach.arrival_heading` (``skip_m``,
    ``default``) give for ``grid.cell_to_world(cells)``, the same arithmetic (``short_below``: ``omega**2 /
    alpha``, as Python computes it)."""
    k = len(cells)
    if k < 2:
        return 0.0, default
    lengths = np.empty(k - 1)
    sx = np.empty(k - 1)
    sy = np.empty(k - 1)
    px = x0 + (cells[0, 1] + 0.5) * cell_m
    py = y0 + (cells[0, 0] + 0.5) * cell_m
    for i in range(1, k):
        qx = x0 + (cells[i, 1] + 0.5) * cell_m
        qy = y0 + (cells[i, 0] + 0.5) * cell_m
        sx[i - 1] = qx - px
        sy[i - 1] = qy - py
        lengths[i - 1] = np.hypot(sx[i - 1], sy[i - 1])
        px = qx
        py = qy
    total = _pairwise_sum(lengths, 0, k - 1) / speed
    previous = np.arctan2(sy[0], sx[0])
    for i in range(1, k - 1):
        heading = np.arctan2(sy[i], sx[i])
        turn = _wrap(heading - previous)
        previous = heading
        if abs(turn) > rotate_above:
            angle = abs(turn)
            total += 2.0 * math.sqrt(angle / alpha) if angle <= short_below else angle / omega + omega / alpha
    last = -1
    for i in range(k - 1):
        if lengths[i] > skip_m + 1e-6:
            last = i
    if last < 0:
        last = 0
        for i in range(1, k - 1):
            if lengths[i] > lengths[last]:
                last = i
    if lengths[last] <= 0:
        return total, default
    return total, math.atan2(sy[last], sx[last])


@njit(cache=True, nogil=True)
def polyline_metrics(points: NDArray[np.float64]) -> tuple[float, int, float]:
    """``(length, inflection points, cumulative turn in degrees)`` of the finite polyline ``points`` ``(n, 2)``
    (repeated consecutive points ignored; an inflection where the heading changes by more than 1e-9 rad): what
    :func:`planner.metrics.path_metrics` ("direction") gives, the same arithmetic (numpy's pairwise sums, its float
    remainder, ``np.degrees``)."""
    n = len(points)
    kept = np.empty(n, dtype=np.int64)
    m = 0
    for i in range(n):
        if i == 0 or points[i, 0] != points[i - 1, 0] or points[i, 1] != points[i - 1, 1]:
            kept[m] = i
            m += 1
    if m < 2:
        return 0.0, 0, 0.0
    lengths = np.empty(m - 1)
    turns = np.empty(max(0, m - 2))
    previous = 0.0
    count = 0
    for s in range(m - 1):
        p, q = kept[s], kept[s + 1]
        dx = points[q, 0] - points[p, 0]
        dy = points[q, 1] - points[p, 1]
        lengths[s] = np.hypot(dx, dy)
        heading = np.arctan2(dy, dx)
        if s > 0:
            turn = abs(_wrap(heading - previous))
            turns[s - 1] = turn
            count += turn > 1e-9
        previous = heading
    turned = _pairwise_sum(turns, 0, m - 2) if m > 2 else 0.0  # numpy's empty sum is +0.0
    return _pairwise_sum(lengths, 0, m - 1), count, turned * (180.0 / math.pi)


@njit(cache=True, nogil=True)
def ridge_mask(distance: NDArray[np.float32], cell_m: float) -> NDArray[np.bool_]:
    """:func:`planner.body_route._ridge` in one pass (the same float64 arithmetic, 0 beyond the border): cells whose
    distance is >= both neighbours along some axis (row, column, both diagonals) and above their mean by at least
    a quarter cell."""
    rows, cols = distance.shape
    out = np.zeros((rows, cols), dtype=np.bool_)
    quarter = 0.5 * cell_m
    for r in range(rows):
        for c in range(cols):
            d = np.float64(distance[r, c])
            for k in range(4):
                dr = 0 if k == 0 else 1
                dc = 1 if k == 0 else (0 if k == 1 else (1 if k == 2 else -1))
                ra, ca, rb, cb = r + dr, c + dc, r - dr, c - dc
                a = np.float64(distance[ra, ca]) if 0 <= ra < rows and 0 <= ca < cols else 0.0
                b = np.float64(distance[rb, cb]) if 0 <= rb < rows and 0 <= cb < cols else 0.0
                if d >= a and d >= b and 2 * d - a - b >= quarter:
                    out[r, c] = True
                    break
    return out


@njit(cache=True, nogil=True)
def approach_rows(cells: NDArray[np.int64], costs: NDArray[np.float64], parent: NDArray[np.int32],
                  source: NDArray[np.int32], wp: int, steps: int, px: float, py: float, x0: float, y0: float,
                  cell_m: float, headings: NDArray[np.float64], has_heading: NDArray[np.bool_], speed: float,
                  omega: float, alpha: float, short_below: float) -> tuple[Any, Any, Any, Any, Any, Any]:
    """The per-candidate arrays of :func:`planner.approach.choose_approach` in one pass over its reached candidate
    cells ``(k, 2)`` (``costs`` theirs): ``(centres, distance, facing, arrival, under, rough)``, the same
    arithmetic as the numpy version (``cell_to_world``, ``np.hypot``/``np.arctan2``, the parent ``steps`` back,
    a source's own heading where the chain ends at it (``headings[owner]`` where ``has_heading``), the
    rotation time of :meth:`TravelModel.rotation_times` with ``short_below = omega**2 / alpha``)."""
    k = len(cells)
    centres = np.empty((k, 2))
    distance = np.empty(k)
    facing = np.empty(k)
    arrival = np.empty(k)
    under = np.empty(k, dtype=np.bool_)
    rough = np.empty(k)
    back = look_back(parent, cells, wp, steps)
    for i in range(k):
        r, c = cells[i, 0], cells[i, 1]
        cx = x0 + (c + 0.5) * cell_m
        cy = y0 + (r + 0.5) * cell_m
        centres[i, 0] = cx
        centres[i, 1] = cy
        dx = px - cx
        dy = py - cy
        distance[i] = np.hypot(dx, dy)
        face = np.arctan2(dy, dx)
        if back[i, 0] == r and back[i, 1] == c:  # at a source: its heading (else facing the probe)
            owner = source[r, c]
            arrive = headings[owner] if has_heading[owner] else face
        else:
            arrive = np.arctan2(np.float64(r - back[i, 0]), np.float64(c - back[i, 1]))
        arrival[i] = arrive
        under[i] = distance[i] < 0.5 * cell_m
        if under[i]:
            face = arrive
        facing[i] = face
        angle = abs(_wrap(face - arrive))
        turn_s = 2.0 * np.sqrt(angle / alpha) if angle <= short_below else angle / omega + omega / alpha
        rough[i] = costs[i] / speed + turn_s
    return centres, distance, facing, arrival, under, rough
