"""Compiled distances of the twin's run loop and its result (numba; :mod:`planner._route_kernels`' arithmetic).

* :func:`footprint_distance`: the distance of one footprint rectangle at a pose to the obstacles, for the run loop's
  contact guard (:class:`twin.sim.ContactGuard`), which only needs a distance that is not too large.
* :func:`points_to_polyline`: the distance of every point to one polyline, GEOS's ``pointToSegment`` minimised over
  the segments in their order: what ``shapely.distance(points, LineString)`` gives (the run's cross-track error).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from planner._moves import njit
from planner._route_kernels import point_to_segment, query_distances


@njit(cache=True, nogil=True)
def footprint_distance(x: float, y: float, yaw: float, half_length: float, half_width: float,
                       edges: NDArray[np.float64], grid: NDArray[np.float64], edge_start: NDArray[np.int64],
                       edge_ids: NDArray[np.int64], poly_start: NDArray[np.int64], poly_ids: NDArray[np.int64],
                       poly_ring: NDArray[np.int64], ring_start: NDArray[np.int64], ring_xy: NDArray[np.float64],
                       poly_box: NDArray[np.float64]) -> float:
    """Distance (m) of the footprint rectangle ``2 half_length x 2 half_width`` centred on ``(x, y)`` with heading
    ``yaw`` to the obstacles of the index arrays (:meth:`planner.body_turns.ObstacleIndex._kernel_arrays`); 0 when
    it overlaps one, ``inf`` without obstacles."""
    c = math.cos(yaw)
    s = math.sin(yaw)
    q = np.empty((1, 5, 2))
    for k in range(5):
        a = half_length if k in (0, 3, 4) else -half_length
        b = half_width if k in (0, 1, 4) else -half_width
        q[0, k, 0] = x + c * a - s * b
        q[0, k, 1] = y + s * a + c * b
    counts = np.full(1, 5, dtype=np.int64)
    return float(query_distances(q, counts, True, edges, grid, edge_start, edge_ids, poly_start, poly_ids, poly_ring,
                                 ring_start, ring_xy, poly_box)[0])


@njit(cache=True, nogil=True)
def points_to_polyline(points: NDArray[np.float64], line: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance (m) of each point ``(n, 2)`` to the polyline ``(k, 2)``, ``k >= 2``: the least GEOS
    ``pointToSegment`` over its segments (a one-point polyline: the distance to that point)."""
    out = np.empty(len(points))
    for i in range(len(points)):
        px = points[i, 0]
        py = points[i, 1]
        best = np.inf
        if len(line) == 1:
            best = point_to_segment(px, py, line[0, 0], line[0, 1], line[0, 0], line[0, 1])
        for k in range(len(line) - 1):
            d = point_to_segment(px, py, line[k, 0], line[k, 1], line[k + 1, 0], line[k + 1, 1])
            if d < best:
                best = d
        out[i] = best
    return out
