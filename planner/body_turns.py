"""The robot body's geometry on a route: exact obstacle distances, straightened chords, turn fans, turn repair.

Part of :mod:`planner.body` (its public names are re-exported there). :func:`driven_route` is the polyline the
twin's follower drives (``twin.FollowerParams(turn_room_m=...)`` applies the same function), and
:func:`turn_clearances` measures the turn fan of every vertex of it exactly (shapely).
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from planner._route_kernels import compress_indices, query_distances, straighten_keep
from planner.body_margins import (
    DEFAULT_STRAIGHTEN_SLACK_M,
    DEFAULT_STRAIGHTEN_TOLERANCE_M,
    FAN_STEP_RAD,
    BodyClearance,
    Points,
)

#: how many obstacle geometries :meth:`ObstacleIndex.of` keeps an index of (their ids, the geometry held)
_INDEX_CACHE_SIZE = 4
_INDEX_CACHE: dict[int, "ObstacleIndex"] = {}
_INDEX_LOCK = threading.Lock()


class ObstacleIndex:
    """Obstacle boundaries split into single edges in an STRtree, for fast exact distances (metres).

    Parameters
    ----------
    obstacles : shapely geometry
        The obstacle polygons, metres.
    """

    __slots__ = ("geometry", "_polygons", "_poly_tree", "_edge_tree", "_edge_polygon", "_arrays")

    def __init__(self, obstacles: Any) -> None:
        self.geometry = obstacles
        parts = [g for g in shapely.get_parts(obstacles) if not g.is_empty] if obstacles is not None else []
        self._polygons = np.asarray(parts, dtype=object)
        self._poly_tree = shapely.STRtree(self._polygons)
        edges: list[NDArray[np.float64]] = []
        owner: list[NDArray[np.int64]] = []
        for index, polygon in enumerate(parts):
            for ring in shapely.get_rings(polygon):
                coords = shapely.get_coordinates(ring)
                if len(coords) >= 2:
                    edges.append(np.stack([coords[:-1], coords[1:]], axis=1))
                    owner.append(np.full(len(coords) - 1, index, dtype=np.int64))
        lines = shapely.linestrings(np.concatenate(edges)) if edges else np.zeros(0, dtype=object)
        self._edge_polygon = np.concatenate(owner) if owner else np.zeros(0, dtype=np.int64)
        self._edge_tree = shapely.STRtree(lines)
        self._arrays: Optional[tuple[Any, ...]] = None

    def _kernel_arrays(self) -> tuple[Any, ...]:
        """The edges, rings and buckets of :func:`planner._route_kernels.query_distances` (built on first use)."""
        if self._arrays is None:
            self._arrays = _bucket_arrays(list(self._polygons))
        return self._arrays

    def polyline_distances(self, polylines: ArrayLike, *, closed: bool = False) -> NDArray[np.float64]:
        """Exact distance (m) of each polyline ``(n, k, 2)`` (``k == 1``: points; ``closed``: closed polygon rings,
        e.g. footprints) to the obstacles: what ``shapely.distance`` of the LineString (Point, Polygon) gives, and
        what :meth:`nearest` gives, measured only against the edges near it (compiled; ``inf`` without
        obstacles)."""
        queries = np.ascontiguousarray(polylines, dtype=np.float64)
        if queries.ndim == 2:
            queries = queries[None]
        counts = np.full(len(queries), queries.shape[1], dtype=np.int64)
        if self.empty or len(queries) == 0:
            return np.full(len(queries), np.inf)
        return np.asarray(query_distances(queries, counts, closed, *self._kernel_arrays()), dtype=np.float64)

    def segment_distances(self, starts: ArrayLike, ends: ArrayLike) -> NDArray[np.float64]:
        """Exact distance (m) of each segment ``starts[i] -> ends[i]`` to the obstacles (:meth:`polyline_distances`)."""
        a = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
        b = np.asarray(ends, dtype=np.float64).reshape(-1, 2)
        return self.polyline_distances(np.stack([a, b], axis=1))

    @property
    def empty(self) -> bool:
        return len(self._polygons) == 0

    def nearest(self, geometries: Any) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Exact distance (m) of each geometry to the obstacles (0 when touching/overlapping) and the index of the
        nearest obstacle polygon (``-1`` without obstacles)."""
        geoms = np.asarray(geometries, dtype=object).reshape(-1)
        n = len(geoms)
        dist = np.full(n, np.inf)
        which = np.full(n, -1, dtype=np.int64)
        if n == 0 or self.empty:
            return dist, which
        (src, dst), d = self._edge_tree.query_nearest(geoms, return_distance=True, all_matches=False)
        dist[src] = d
        which[src] = self._edge_polygon[dst]
        hit_src, hit_poly = self._poly_tree.query(geoms, predicate="intersects")
        dist[hit_src] = 0.0
        which[hit_src] = hit_poly
        return dist, which

    @classmethod
    def of(cls, obstacles: Any) -> "ObstacleIndex":
        """The index of ``obstacles``, built once per geometry object (a few recent ones are kept): the planner's
        per-route distance checks of one drawing share it instead of measuring against the whole floor."""
        key = id(obstacles)
        with _INDEX_LOCK:
            hit = _INDEX_CACHE.get(key)
            if hit is not None and hit.geometry is obstacles:
                return hit
        index = cls(obstacles)
        with _INDEX_LOCK:  # planning threads share the cache
            while len(_INDEX_CACHE) >= _INDEX_CACHE_SIZE:
                _INDEX_CACHE.pop(next(iter(_INDEX_CACHE)))
            _INDEX_CACHE[key] = index
        return index

    def nearest_to(self, start_xy: ArrayLike, end_xy: ArrayLike) -> Any:
        """The obstacle polygon nearest the segment ``start_xy -> end_xy`` (the obstacles themselves when there are
        none): the segment's distance to it is its distance to all of them."""
        if self.empty:
            return self.geometry
        segment = shapely.linestrings(np.stack([np.asarray(start_xy, dtype=np.float64).reshape(2),
                                                np.asarray(end_xy, dtype=np.float64).reshape(2)]))
        return self._polygons[int(self._poly_tree.query_nearest(segment, all_matches=False)[0])]

    def near_rect(self, minx: float, miny: float, maxx: float, maxy: float) -> Any:
        """The obstacles as one geometry of only the polygons whose bounding box meets the rectangle (original
        order): clipping it to the rectangle gives what clipping the whole floor gives."""
        hits = np.sort(self._poly_tree.query(shapely.box(minx, miny, maxx, maxy)))
        return shapely.multipolygons(self._polygons[hits]) if len(hits) else shapely.MultiPolygon()

    def distance_within(self, geometry: Any, bound_m: float) -> float:
        """Exact distance (m) of one geometry to the obstacles, given an upper bound of it: only the polygons
        within ``bound_m`` are measured (``inf`` without obstacles)."""
        if self.empty:
            return math.inf
        near = self._poly_tree.query(geometry, predicate="dwithin", distance=float(bound_m) + 1e-9)
        if len(near) == 0:  # not a bound after all: the nearest polygon
            near = self._poly_tree.query_nearest(geometry, all_matches=False)
        return float(np.min(shapely.distance(geometry, self._polygons[near])))

    def polygon(self, index: int) -> Any:
        """The obstacle polygon of ``index`` (from :meth:`nearest`)."""
        return self._polygons[index]


def _bucket_arrays(polygons: list[Any]) -> tuple[Any, ...]:
    """The arrays of :mod:`planner._route_kernels` for ``polygons``: edges in ring order, rings, boxes, buckets."""
    ring_xy: list[NDArray[np.float64]] = []
    ring_start, poly_ring = [0], [0]
    for polygon in polygons:
        for ring in shapely.get_rings(polygon):
            coords = shapely.get_coordinates(ring)
            ring_xy.append(coords)
            ring_start.append(ring_start[-1] + len(coords))
        poly_ring.append(len(ring_start) - 1)
    xy = np.concatenate(ring_xy) if ring_xy else np.zeros((0, 2))
    starts = np.asarray(ring_start, dtype=np.int64)
    seg_lo = np.concatenate([np.arange(a, b - 1) for a, b in zip(starts[:-1], starts[1:])]) if ring_xy else \
        np.zeros(0, np.int64)
    edges = np.ascontiguousarray(np.concatenate([xy[seg_lo], xy[seg_lo + 1]], axis=1))
    boxes = np.asarray(shapely.bounds(np.asarray(polygons, dtype=object)), dtype=np.float64).reshape(-1, 4)
    x0, y0 = float(xy[:, 0].min()), float(xy[:, 1].min())
    width, height = float(xy[:, 0].max()) - x0, float(xy[:, 1].max()) - y0
    size = max(0.5, math.sqrt(max(width * height, 1e-9) / 40000.0))
    nx, ny = int(width // size) + 1, int(height // size) + 1
    grid = np.array([x0, y0, size, nx, ny], dtype=np.float64)
    edge_box = np.stack([np.minimum(edges[:, 0], edges[:, 2]), np.minimum(edges[:, 1], edges[:, 3]),
                         np.maximum(edges[:, 0], edges[:, 2]), np.maximum(edges[:, 1], edges[:, 3])], axis=1)
    edge_start, edge_ids = _register(edge_box, x0, y0, size, nx, ny)
    first = np.stack([np.clip(np.floor((edge_box[:, 0] - x0) / size), 0, nx - 1),
                      np.clip(np.floor((edge_box[:, 1] - y0) / size), 0, ny - 1)], axis=1)
    edges = np.ascontiguousarray(np.concatenate([edges, first], axis=1))
    poly_start, poly_ids = _register(boxes, x0, y0, size, nx, ny)
    return (edges, grid, edge_start, edge_ids, poly_start, poly_ids, np.asarray(poly_ring, dtype=np.int64), starts,
            np.ascontiguousarray(xy), np.ascontiguousarray(boxes))


def _register(box: NDArray[np.float64], x0: float, y0: float, size: float, nx: int,
              ny: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """CSR lists (``start``, ``ids``) of the items whose box ``(n, 4)`` meets each bucket (row-major)."""
    ix0 = np.clip(np.floor((box[:, 0] - x0) / size).astype(np.int64), 0, nx - 1)
    ix1 = np.clip(np.floor((box[:, 2] - x0) / size).astype(np.int64), 0, nx - 1)
    iy0 = np.clip(np.floor((box[:, 1] - y0) / size).astype(np.int64), 0, ny - 1)
    iy1 = np.clip(np.floor((box[:, 3] - y0) / size).astype(np.int64), 0, ny - 1)
    wide = ix1 - ix0 + 1
    per = wide * (iy1 - iy0 + 1)
    who = np.repeat(np.arange(len(box), dtype=np.int64), per)
    local = np.arange(int(per.sum()), dtype=np.int64) - np.repeat(np.cumsum(per) - per, per)
    flat = (iy0[who] + local // wide[who]) * nx + ix0[who] + local % wide[who]
    order = np.argsort(flat, kind="stable")
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    np.add.at(start, flat + 1, 1)
    return np.cumsum(start), np.ascontiguousarray(who[order])


def footprint_rings(xy: ArrayLike, yaw: ArrayLike, length_m: float, width_m: float) -> NDArray[np.float64]:
    """The closed corner rings ``(n, 5, 2)`` of :func:`footprints` (the same coordinates), metres."""
    pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    heading = np.asarray(yaw, dtype=np.float64).reshape(-1)
    hl, hw = length_m / 2, width_m / 2
    corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw], [hl, hw]])
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    xs = pts[:, 0:1] + c * corners[:, 0] - s * corners[:, 1]
    ys = pts[:, 1:2] + s * corners[:, 0] + c * corners[:, 1]
    return np.stack([xs, ys], axis=-1)


def footprints(xy: ArrayLike, yaw: ArrayLike, length_m: float, width_m: float) -> NDArray[Any]:
    """Footprint rectangles (shapely polygons) centred on ``xy`` ``(n, 2)`` metres with headings ``yaw`` ``(n,)``."""
    return np.asarray(shapely.polygons(footprint_rings(xy, yaw, length_m, width_m)), dtype=object)


#: the index arrays of no obstacles (every distance inf), for :func:`planner._route_kernels.straighten_keep`
_NO_EDGES = (np.zeros((0, 6)), np.zeros(5), np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(1, np.int64),
             np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros((0, 2)), np.zeros((0, 4)))


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def _compress(points: Points) -> Points:
    """Drop repeated points and interior vertices on a straight line (exactly collinear, same direction)."""
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    kept: Points = pts[compress_indices(pts)]
    return kept


def straighten(
    points: ArrayLike,
    obstacles: Any,
    *,
    tolerance_m: float = DEFAULT_STRAIGHTEN_TOLERANCE_M,
    slack_m: float = DEFAULT_STRAIGHTEN_SLACK_M,
    index: Optional[ObstacleIndex] = None,
) -> Points:
    """The polyline the follower drives: grid staircases replaced by straight chords where that costs no clearance.

    Douglas-Peucker with a clearance test: the chord from vertex ``i`` to vertex ``j`` replaces the vertices between
    them when all of them lie within ``tolerance_m`` of the chord and the chord is at least as far from the
    obstacles as the closest of the segments it replaces, minus ``slack_m``. The result is a subsequence of the
    input vertices (first and last kept) whose clearance is >= the input's clearance - ``slack_m``.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Path vertices, metres (e.g. every cell centre of a grid route).
    obstacles : shapely geometry or None
        Obstacle polygons, metres.
    tolerance_m, slack_m : float
        See above, metres.
    index : ObstacleIndex, optional
        A prepared index of ``obstacles`` (reused across calls).

    Returns
    -------
    ndarray, shape (k, 2)

    Examples
    --------
    >>> stairs = [(0, 0), (1, 0), (2, 1), (3, 1), (4, 2)]
    >>> straighten(stairs, None, tolerance_m=1.0).tolist()
    [[0.0, 0.0], [4.0, 2.0]]
    """
    pts = _compress(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    n = len(pts)
    if n <= 2:
        return pts
    tree = index if index is not None else ObstacleIndex(obstacles)
    seg_clear = tree.segment_distances(pts[:-1], pts[1:])
    keep = straighten_keep(pts, np.ascontiguousarray(seg_clear, dtype=np.float64), float(tolerance_m), float(slack_m),
                           *(_NO_EDGES if tree.empty else tree._kernel_arrays()))
    return pts[keep]


@dataclass(frozen=True, slots=True)
class TurnClearance:
    """Clearance of the body where it turns on a driven polyline.

    Attributes
    ----------
    index : int
        Vertex index in the polyline (0 = start pose, last = goal pose).
    x_m, y_m : float
        The vertex, metres.
    turn_rad : float
        Signed heading change there, radians (start: from the start heading to the first segment; goal: 0).
    clearance_m : float
        Exact distance from the turn fan (footprint rotated about the vertex through the turn) to the obstacles,
        metres.
    """

    index: int
    x_m: float
    y_m: float
    turn_rad: float
    clearance_m: float


def _fan_clearances(
    pts: Points, length_m: float, width_m: float, tree: ObstacleIndex, start_heading_rad: Optional[float],
    enough_m: Optional[float] = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-vertex turn-fan clearance (m) and signed turn (rad) of a compressed polyline ``pts`` (k >= 2).

    With ``enough_m``, a vertex whose distance to the obstacles minus the half-diagonal (a lower bound of any fan's
    clearance there: the footprint stays within that circle) is already ``>= enough_m`` gets that lower bound, and
    only the other vertices have their fans measured exactly.
    """
    d = np.diff(pts, axis=0)
    headings = np.arctan2(d[:, 1], d[:, 0])
    incoming = np.concatenate([[headings[0] if start_heading_rad is None else float(start_heading_rad)], headings])
    outgoing = np.concatenate([headings, [headings[-1]]])
    turns = _wrap(outgoing - incoming)
    per_vertex = np.full(len(pts), np.inf)
    exact = np.ones(len(pts), dtype=bool)
    if enough_m is not None:
        bound = tree.polyline_distances(pts[:, None, :]) - math.hypot(length_m, width_m) / 2.0
        exact = bound < enough_m
        per_vertex[~exact] = bound[~exact]
    chosen = np.flatnonzero(exact)
    if len(chosen):
        steps = np.maximum(1, np.ceil(np.abs(turns[chosen]) / FAN_STEP_RAD).astype(np.int64))
        owner = np.repeat(chosen, steps + 1)
        # np.linspace(0, 1, k + 1) of every fan at once (its arithmetic: i * (1 / k) + 0, the last exactly 1)
        fan = np.repeat(np.arange(len(steps)), steps + 1)
        ends = np.cumsum(steps + 1)
        local = np.arange(len(owner), dtype=np.float64) - np.repeat(ends - (steps + 1), steps + 1)
        offsets = local * (1.0 / steps.astype(np.float64))[fan] + 0.0
        offsets[ends - 1] = 1.0
        yaws = incoming[owner] + offsets * turns[owner]
        dist = tree.polyline_distances(footprint_rings(pts[owner], yaws, length_m, width_m), closed=True)
        np.minimum.at(per_vertex, owner, dist)
    return per_vertex, turns


def turn_clearances(
    route_xy: ArrayLike,
    body: BodyClearance,
    obstacles: Any,
    *,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
    enough_m: Optional[float] = None,
) -> tuple[TurnClearance, ...]:
    """The turn fan clearance at every vertex of a driven polyline (the start and goal poses included), metres.

    The fan at a vertex is the footprint at the vertex, rotated from the incoming segment's heading to the outgoing
    one (sampled every :data:`FAN_STEP_RAD`); at the start from ``start_heading_rad`` (None: no initial turn) to the
    first segment, at the goal the footprint at the last heading. The promise needs every value
    >= ``body.fan_required_m``. With ``enough_m``, a vertex so far from every obstacle that no fan there can come
    within ``enough_m`` gets that lower bound (its distance minus the half-diagonal) instead of the exact fan
    distance (a check against a threshold needs no more, and costs one distance query for such a vertex).
    """
    pts = _compress(np.asarray(route_xy, dtype=np.float64).reshape(-1, 2))
    if len(pts) < 2:
        return ()
    tree = index if index is not None else ObstacleIndex(obstacles)
    per_vertex, turns = _fan_clearances(pts, body.length_m, body.width_m, tree, start_heading_rad, enough_m=enough_m)
    return tuple(
        TurnClearance(i, float(pts[i, 0]), float(pts[i, 1]), float(turns[i]), float(per_vertex[i]))
        for i in range(len(pts))
    )


def _key(point: NDArray[np.float64]) -> tuple[float, float]:
    return (round(float(point[0]), 6), round(float(point[1]), 6))


def _arc(v: NDArray[np.float64], u_in: NDArray[np.float64], u_out: NDArray[np.float64], t: float,
         pieces: int) -> list[NDArray[np.float64]]:
    """Vertices of ``pieces`` chords of the circular arc tangent to the incoming line ``t`` before ``v`` and to the
    outgoing line ``t`` after it (its end points included: ``pieces + 1`` vertices)."""
    a, b = v - t * u_in, v + t * u_out
    turn = math.atan2(u_in[0] * u_out[1] - u_in[1] * u_out[0], float(u_in @ u_out))
    if abs(turn) < 1e-9 or pieces == 1:
        return [a, b]
    radius = t / math.tan(abs(turn) / 2)
    side = math.copysign(1.0, turn)
    normal = np.array([-u_in[1], u_in[0]]) * side
    centre = a + radius * normal
    start = math.atan2(a[1] - centre[1], a[0] - centre[0])
    angles = start + side * np.linspace(0.0, abs(turn), pieces + 1)
    return [centre + radius * np.array([math.cos(x), math.sin(x)]) for x in angles]


def _move_turn(
    pts: Points, fans: NDArray[np.float64], i: int, length_m: float, width_m: float, room_m: float,
    tree: ObstacleIndex, start_heading_rad: Optional[float], shifts: NDArray[np.float64], slack_m: float,
) -> Optional[Points]:
    """``pts`` with the turn at interior vertex ``i`` moved or split where the body has room (None: nowhere)."""
    p_, v, q = pts[i - 1], pts[i], pts[i + 1]
    len_in, len_out = float(np.hypot(*(v - p_))), float(np.hypot(*(q - v)))
    u_in = (v - p_) / max(len_in, 1e-12)
    u_out = (q - v) / max(len_out, 1e-12)
    bar = float(tree.segment_distances([p_, v], [v, q]).min()) - slack_m
    for t in shifts:
        options: list[list[NDArray[np.float64]]] = [[v - t * u_out], [v + t * u_in]]
        if t < min(len_in, len_out):  # spread the turn over an arc tangent to both lines t before and after
            options.extend(_arc(v, u_in, u_out, t, pieces) for pieces in (1, 2, 4))
        for moved in options:
            chain = [p_, *moved, q]
            if float(tree.segment_distances(chain[:-1], chain[1:]).min()) < bar:
                continue
            candidate = np.vstack([pts[:i], np.asarray(moved), pts[i + 1 :]])
            lo, hi = max(0, i - 2), min(len(candidate), i + len(moved) + 2)
            heading = start_heading_rad if lo == 0 else float(np.arctan2(*(candidate[lo] - candidate[lo - 1])[::-1]))
            # a vertex whose lower bound already keeps room_m passes every test below as its exact fan would
            window_fans, _ = _fan_clearances(candidate[lo:hi], length_m, width_m, tree, heading, enough_m=room_m)
            if hi < len(candidate):
                window_fans[-1] = np.inf  # not the goal: its outgoing heading lies outside the window
            new = window_fans[i - lo : i - lo + len(moved)]
            before = window_fans[i - 1 - lo] if i - 1 >= lo else np.inf
            after = window_fans[i + len(moved) - lo] if i + len(moved) - lo < len(window_fans) else np.inf
            if (new.min() >= room_m and before >= min(room_m, fans[i - 1]) - 1e-9
                    and after >= min(room_m, fans[i + 1]) - 1e-9):
                return candidate
    return None


def _move_goal(
    pts: Points, fans: NDArray[np.float64], i: int, length_m: float, width_m: float, room_m: float,
    tree: ObstacleIndex, start_heading_rad: Optional[float], shifts: NDArray[np.float64],
) -> Optional[Points]:
    """``pts`` with the goal moved back along the last segment until the footprint there keeps ``room_m``."""
    p_, g = pts[i - 1], pts[i]
    length = float(np.hypot(*(g - p_)))
    u = (g - p_) / max(length, 1e-12)
    for t in shifts:
        if t > length - 0.05:
            break
        candidate = np.vstack([pts[:i], (g - t * u)[None, :]])
        clear = tree.polyline_distances(footprint_rings(candidate[-1:], [math.atan2(u[1], u[0])], length_m, width_m),
                                        closed=True)
        if clear[0] >= room_m:
            return candidate
    return None


def repair_turns(
    points: ArrayLike,
    obstacles: Any,
    *,
    length_m: float,
    width_m: float,
    room_m: float,
    start_heading_rad: Optional[float] = None,
    slack_m: float = DEFAULT_STRAIGHTEN_SLACK_M,
    max_shift_m: float = 3.0,
    step_m: float = 0.05,
    move_goal: bool = False,
    index: Optional[ObstacleIndex] = None,
) -> Points:
    """Move turns the body has no room for to where it has: align before entering a narrow passage, leave it first.

    For an interior vertex ``V`` (between ``P`` and ``Q``) whose turn fan is closer than ``room_m`` to an obstacle,
    the turn is moved by ``t = step_m, 2 step_m, ... max_shift_m`` metres either back along the outgoing line
    (``V' = V - t u_out``: the robot lines up with the passage before it enters) or on along the incoming line
    (``V' = V + t u_in``: it leaves the passage straight before it turns), or split into two half turns ``t`` before
    and after it. The first change is taken whose fans keep ``room_m``, whose new segments are no closer to the
    obstacles than the segments they replace (minus ``slack_m``), and that does not make a neighbouring turn worse.
    With ``move_goal`` a goal pose without room is moved back along the last segment (the robot stops short; the
    twin never does this: its goal is the goal). Turns that cannot be moved stay (the caller's check reports them);
    the start pose is never moved.

    Returns
    -------
    ndarray, shape (k, 2)
        The polyline, metres (the input, compressed, when no turn needed moving).
    """
    pts = _compress(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    if len(pts) < 2:
        return pts
    tree = index if index is not None else ObstacleIndex(obstacles)
    shifts = np.arange(step_m, max_shift_m + 1e-9, step_m)
    tried: set[tuple[float, float]] = set()
    for _ in range(4 * len(pts)):
        fans, _turns = _fan_clearances(pts, length_m, width_m, tree, start_heading_rad, enough_m=room_m + 0.05)
        last = len(pts) if move_goal else len(pts) - 1
        bad = [i for i in range(1, last) if fans[i] < room_m and _key(pts[i]) not in tried]
        if not bad:
            break
        i = min(bad, key=lambda k: fans[k])
        tried.add(_key(pts[i]))
        candidate = _move_goal(pts, fans, i, length_m, width_m, room_m, tree, start_heading_rad, shifts) \
            if i == len(pts) - 1 else \
            _move_turn(pts, fans, i, length_m, width_m, room_m, tree, start_heading_rad, shifts, slack_m)
        if candidate is not None:
            pts = _compress(candidate)
    return pts


def tight_turns(
    route_xy: ArrayLike,
    body: BodyClearance,
    obstacles: Any,
    *,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
) -> tuple[TurnClearance, ...]:
    """The turns of ``route_xy`` whose fan is closer to an obstacle than ``body.fan_required_m`` (worst first)."""
    found = [t for t in turn_clearances(route_xy, body, obstacles, start_heading_rad=start_heading_rad, index=index,
                                        enough_m=body.fan_required_m + 0.05)
             if t.clearance_m < body.fan_required_m - 1e-9]
    return tuple(sorted(found, key=lambda t: t.clearance_m))


def driven_route(
    points: ArrayLike,
    obstacles: Any,
    *,
    length_m: float = 0.0,
    width_m: float = 0.0,
    room_m: float = 0.0,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
    tolerance_m: float = DEFAULT_STRAIGHTEN_TOLERANCE_M,
    slack_m: float = DEFAULT_STRAIGHTEN_SLACK_M,
) -> Points:
    """The polyline the twin's follower drives for ``points``: :func:`straighten`, then (with a footprint and
    ``room_m > 0``) :func:`repair_turns` (the twin's :class:`twin.controller.FollowerParams` defaults)."""
    tree = index if index is not None else ObstacleIndex(obstacles)
    route = straighten(points, None, tolerance_m=tolerance_m, slack_m=slack_m, index=tree) if tolerance_m > 0 else \
        _compress(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    if room_m > 0 and length_m > 0 and width_m > 0:
        route = repair_turns(route, None, length_m=length_m, width_m=width_m, room_m=room_m,
                             start_heading_rad=start_heading_rad, slack_m=slack_m, index=tree)
    return route


def route_tight_turns(
    route_xy: ArrayLike,
    body: BodyClearance,
    obstacles: Any,
    *,
    start_heading_rad: Optional[float] = None,
    index: Optional[ObstacleIndex] = None,
) -> tuple[TurnClearance, ...]:
    """The turns the body has no room for on ``route_xy`` as the twin's follower will drive it (worst first).

    The route is made into the driven polyline exactly as :func:`twin.simulate` does with
    ``FollowerParams(turn_room_m=body.fan_required_m)`` (:func:`driven_route`); an empty tuple means every turn fan,
    the start rotation (from ``start_heading_rad``) and the goal pose keep ``body.fan_required_m``. Use it on the
    final route (e.g. after prepending a dock pose) before driving it.
    """
    tree = index if index is not None else ObstacleIndex(obstacles)
    driven = driven_route(route_xy, None, length_m=body.length_m, width_m=body.width_m, room_m=body.fan_required_m,
                          start_heading_rad=start_heading_rad, index=tree)
    return tight_turns(driven, body, None, start_heading_rad=start_heading_rad, index=tree)
