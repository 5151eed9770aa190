"""Exact any-angle shortest paths of the robot's centre among polygon obstacles (a visibility graph), and the
physical lower bound of a response time.

The centre of a body-safe robot keeps ``width / 2 + safety`` from every obstacle (the footprint rectangle contains
the disk of radius ``width / 2`` about its centre, since it is longer than wide). The free floor for the centre is
the drawing's floor minus the obstacles grown by that clearance (:meth:`VisibilityGraph.blocked`). Its shortest
path between two points is a polyline whose interior vertices are convex vertices of the grown obstacles, and whose
segments are tangent to them at both ends (the classic visibility-graph result). The graph holds those bitangent
segments, checked against the grown obstacles with shapely; a query adds the start and the goal and runs Dijkstra
(scipy).

Exactness: shapely's round buffer is a polygon whose vertices lie on the true offset circles and whose edges are
chords inside them, so the grown obstacles are a subset of the true ones and the computed length is never longer
than the true shortest length: a valid lower bound (``quad_segs = 8`` makes the difference about 0.1 % of the arcs wrapped).

>>> from shapely.geometry import box
>>> g = VisibilityGraph(box(4, -1, 6, 1), (0, -5, 10, 5), 0.0)
>>> round(g.shortest_length((0, 0), (10, 0)), 6)  # around the square: 2 * hypot(4, 1) + 2
10.246211
"""
from __future__ import annotations

import hashlib
import math
from typing import Any, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import box

#: segments per quarter circle of the grown obstacles' rounded corners
QUAD_SEGS = 8
#: the grown obstacles are shrunk by this much for the segment test, so that segments along a boundary pass, metres
TOUCH_M = 1e-6


def trapezoid_time(length_m: float, v_max: float, a_max: float) -> float:
    """The least time (s) to drive ``length_m`` from rest to rest within ``v_max`` and ``a_max``.

    >>> round(trapezoid_time(10.0, 1.2, 0.5), 6)  # 2.4 s up, 2.4 s down, 7.12 m at 1.2 m/s
    10.733333
    >>> trapezoid_time(0.5, 1.2, 0.5)  # triangular: 2 * sqrt(L / a)
    2.0
    """
    if length_m <= 0:
        return 0.0
    if length_m <= v_max**2 / a_max:
        return 2.0 * math.sqrt(length_m / a_max)
    return length_m / v_max + v_max / a_max


def _convex_vertices(blocked: Any) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Convex vertices of the blocked region (reflex corners of the free floor) with their ring neighbours."""
    nodes, prevs, nexts = [], [], []
    for polygon in shapely.get_parts(blocked):
        oriented = shapely.geometry.polygon.orient(polygon, sign=1.0)  # exterior CCW, holes CW: blocked on the left
        for ring in shapely.get_rings(oriented):
            xy = shapely.get_coordinates(ring)[:-1]
            if len(xy) < 3:
                continue
            prev, nxt = np.roll(xy, 1, axis=0), np.roll(xy, -1, axis=0)
            a, b = xy - prev, nxt - xy
            convex = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] > 1e-12
            nodes.append(xy[convex])
            prevs.append(prev[convex])
            nexts.append(nxt[convex])
    if not nodes:
        empty = np.zeros((0, 2))
        return empty, empty, empty
    return np.concatenate(nodes), np.concatenate(prevs), np.concatenate(nexts)


def _tangent(at: NDArray[np.float64], prev: NDArray[np.float64], nxt: NDArray[np.float64],
             direction: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether lines through ``at`` along ``direction`` leave both ring neighbours on one side (tangent there)."""
    s1 = direction[:, 0] * (prev[:, 1] - at[:, 1]) - direction[:, 1] * (prev[:, 0] - at[:, 0])
    s2 = direction[:, 0] * (nxt[:, 1] - at[:, 1]) - direction[:, 1] * (nxt[:, 0] - at[:, 0])
    result: NDArray[np.bool_] = s1 * s2 >= -1e-12
    return result


class VisibilityGraph:
    """The bitangent visibility graph of the free floor for a centre that keeps ``clearance_m`` from obstacles.

    Parameters
    ----------
    obstacles : shapely geometry
        Obstacle polygons, metres.
    bounds : (minx, miny, maxx, maxy)
        The drawing's extent: the floor ends ``clearance_m`` inside it.
    clearance_m : float
        Clearance of the centre, metres (``width / 2 + safety`` for the lower bound).
    """

    def __init__(self, obstacles: Any, bounds: Sequence[float], clearance_m: float, *, quad_segs: int = QUAD_SEGS) -> None:
        minx, miny, maxx, maxy = (float(v) for v in bounds)
        outer = box(minx - 1.0, miny - 1.0, maxx + 1.0, maxy + 1.0)
        inner = box(minx, miny, maxx, maxy).buffer(-clearance_m, join_style="mitre") if clearance_m > 0 else box(
            minx, miny, maxx, maxy)
        frame = outer.difference(inner)
        grown = obstacles.buffer(clearance_m, quad_segs=quad_segs) if (
            obstacles is not None and not obstacles.is_empty and clearance_m > 0) else obstacles
        self.clearance_m = float(clearance_m)
        self.blocked = shapely.union(frame, grown) if grown is not None and not grown.is_empty else frame
        self._test = self.blocked.buffer(-TOUCH_M, quad_segs=2)
        shapely.prepare(self._test)
        self.nodes, self._prev, self._next = _convex_vertices(self.blocked)
        self._edges = self._bitangent_edges()

    def _bitangent_edges(self) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        n = len(self.nodes)
        i, j = np.triu_indices(n, k=1)
        d = self.nodes[j] - self.nodes[i]
        keep = _tangent(self.nodes[i], self._prev[i], self._next[i], d)
        keep &= _tangent(self.nodes[j], self._prev[j], self._next[j], d)
        i, j = i[keep], j[keep]
        lines = shapely.linestrings(np.stack([self.nodes[i], self.nodes[j]], axis=1))
        free = ~shapely.intersects(self._test, lines)
        i, j = i[free], j[free]
        return i, j, np.hypot(*(self.nodes[j] - self.nodes[i]).T)

    def is_free(self, xy: Sequence[float]) -> bool:
        """Whether a centre at ``xy`` keeps the clearance (within the shapely approximation)."""
        return not bool(shapely.intersects(self._test, shapely.points(float(xy[0]), float(xy[1]))))

    def _visible_from(self, xy: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        d = self.nodes - xy
        tangent = _tangent(self.nodes, self._prev, self._next, d)
        idx = np.flatnonzero(tangent)
        lines = shapely.linestrings(np.stack([np.broadcast_to(xy, (len(idx), 2)), self.nodes[idx]], axis=1))
        idx = idx[~shapely.intersects(self._test, lines)]
        return idx, np.hypot(*(self.nodes[idx] - xy).T)

    def shortest_path(self, start_xy: Sequence[float], goal_xy: Sequence[float]) -> NDArray[np.float64] | None:
        """The shortest polyline ``(k, 2)`` from start to goal in the free floor, or ``None`` when not connected.

        An endpoint closer to the obstacles than the clearance joins the graph as it is (its segments must stay
        clear of the grown obstacles except at itself); pass :meth:`is_free` endpoints for the exact statement.
        """
        s = np.asarray(start_xy, dtype=np.float64).reshape(2)
        g = np.asarray(goal_xy, dtype=np.float64).reshape(2)
        direct = shapely.linestrings([s, g])
        if float(np.hypot(*(g - s))) < 1e-12 or not shapely.intersects(self._test, direct):
            return np.stack([s, g])
        n = len(self.nodes)
        si, sd = self._visible_from(s)
        gi, gd = self._visible_from(g)
        i0, j0, w0 = self._edges
        rows = np.concatenate([i0, j0, np.full(len(si), n), si, np.full(len(gi), n + 1), gi])
        cols = np.concatenate([j0, i0, si, np.full(len(si), n), gi, np.full(len(gi), n + 1)])
        weights = np.concatenate([w0, w0, sd, sd, gd, gd])
        matrix = coo_matrix((weights, (rows, cols)), shape=(n + 2, n + 2)).tocsr()
        dist, pred = dijkstra(matrix, directed=True, indices=n, return_predecessors=True)
        if not math.isfinite(float(dist[n + 1])):
            return None
        chain = [n + 1]
        while chain[-1] != n:
            chain.append(int(pred[chain[-1]]))
        every = np.vstack([self.nodes, s[None, :], g[None, :]])
        path: NDArray[np.float64] = every[chain[::-1]]
        return path

    def shortest_length(self, start_xy: Sequence[float], goal_xy: Sequence[float]) -> float:
        """Length (m) of :meth:`shortest_path` (``inf`` when not connected)."""
        path = self.shortest_path(start_xy, goal_xy)
        if path is None:
            return math.inf
        return float(np.hypot(*np.diff(path, axis=0).T).sum())


_CACHE: dict[tuple[str, float, int], VisibilityGraph] = {}


def graph_for(obstacles: Any, bounds: Sequence[float], clearance_m: float, *, quad_segs: int = QUAD_SEGS) -> VisibilityGraph:
    """A :class:`VisibilityGraph`, kept per obstacle geometry, bounds and clearance (building one for the reference
    warehouse takes about a second; every query on it a few milliseconds)."""
    digest = hashlib.blake2b(shapely.to_wkb(obstacles) if obstacles is not None else b"", digest_size=16)
    digest.update(np.asarray(bounds, dtype=np.float64).tobytes())
    key = (digest.hexdigest(), round(float(clearance_m), 9), int(quad_segs))
    graph = _CACHE.get(key)
    if graph is None:
        if len(_CACHE) >= 8:
            _CACHE.pop(next(iter(_CACHE)))
        graph = _CACHE[key] = VisibilityGraph(obstacles, bounds, clearance_m, quad_segs=quad_segs)
    return graph


def response_lower_bound(obstacles: Any, bounds: Sequence[float], start_xy: Sequence[float], goal_xy: Sequence[float],
                         *, clearance_m: float, v_max: float, a_max: float) -> tuple[float, float]:
    """The physical lower bound of a response: ``(shortest length m, its rest-to-rest trapezoid time s)``.

    ``clearance_m`` is the centre's clearance ``width / 2 + safety``; no route of a body-safe robot is shorter
    than the returned length, and none is faster than the trapezoid at ``v_max`` / ``a_max`` over it (turns and
    rotations cost nothing here). ``(inf, inf)`` when start and goal are not connected at this clearance.
    """
    length = graph_for(obstacles, bounds, clearance_m).shortest_length(start_xy, goal_xy)
    if not math.isfinite(length):
        return math.inf, math.inf
    return length, trapezoid_time(length, v_max, a_max)
