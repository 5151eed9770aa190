"""Where the robot goes for a ceiling probe: the approach pose (one rule for ``run --probe``, ``alarm``, ``coverage``).

A flame probe hangs on the ceiling, often above a shelf. The robot drives to the **approach cell**: the free cell
whose centre lies within ``radius_m`` of the probe's floor position and that gives the shortest estimated response
time, then turns in place to face the probe (the monitor nozzle points at the fire).

The estimate ranks the candidates in two steps, both deterministic:

1. every candidate: travel cost from the cost field (:mod:`planner.costfield`) at ``speed_mps``, plus the time of
   the final rotation from the arrival heading (the direction of the optimal path over its last metre) to the
   probe;
2. the best few: their read-back paths are smoothed (:func:`planner.smooth`, the paper's method) and timed segment
   by segment (straight runs at ``speed_mps``, turns above ``rotate_above_rad`` in place, the final rotation), and
   the fastest wins; ties go to the candidate nearer the probe, then to the lower ``(row, col)``.

The timing model is a ranking model (the twin's :func:`twin.kinematic_time_estimate` gives the reported figure);
it uses the paper robot's limits by default (:class:`TravelModel`). With a footprint in the model, every candidate
is checked in rank order: one whose final rotation would bring the body closer than ``safety_m`` to an obstacle is
never taken. When no candidate can turn to face the probe safely, the probe is unreachable, with the reason (a
probe the twin does not drive is never judged by a turn nobody checked).

When no candidate is reachable the result says why: no free cell within the radius (with the distance of the
nearest free cell), or none connected to the start (with the largest clearance that would connect, from a
bottleneck search on the grid's obstacle-distance field).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Callable, Collection, Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from basis.checks import check_finite
from basis.errors import ConfigError
from planner import _costfield_kernels as _k
from planner._route_kernels import approach_rows, ranking_time
from planner.costfield import MOVE_CODE, CostField, cost_field
from planner.errors import NoPathError
from planner.grid import OccupancyGrid
from planner.smooth import smooth_valid_path
from planner.types import CellArray, Moves

#: default search radius around the probe's floor position, metres
DEFAULT_RADIUS_M = 3.0
#: candidates re-ranked with their smoothed paths
REFINE_CANDIDATES = 4
#: a path follower counts the goal reached within this distance (the twin's position tolerance), metres
ARRIVE_WITHIN_M = 0.10
#: a final rotation may come this much closer to an obstacle than the arrival pose before it counts as unsafe, m
TURN_TOLERANCE_M = 0.01
#: how far back along the optimal path the arrival heading is measured, metres
ARRIVAL_LOOKBACK_M = 1.0


@dataclass(frozen=True, slots=True)
class TravelModel:
    """Limits of the ranking estimate (the paper's robot by default).

    Attributes
    ----------
    speed_mps : float
        Cruise speed, m/s.
    omega_max : float
        Yaw-rate limit of a rotation in place, rad/s.
    alpha_max : float
        Yaw acceleration limit, rad/s^2.
    rotate_above_rad : float
        Turns larger than this are made in place (as the twin's controller does), radians.
    body_length_m, body_width_m : float
        The footprint (along and across the heading), metres; 0 = do not check the final rotation.
    safety_m : float
        The distance the footprint keeps from every obstacle while it turns on the spot to face the probe, metres.
        A candidate whose final rotation would come closer than this (and closer than the arrival pose itself, by
        more than ``TURN_TOLERANCE_M``) is skipped, as long as another candidate is left.
    """

    speed_mps: float = 1.2
    omega_max: float = 1.0
    alpha_max: float = 1.5
    rotate_above_rad: float = math.radians(30.0)
    body_length_m: float = 0.0
    body_width_m: float = 0.0
    safety_m: float = 0.0

    def __post_init__(self) -> None:
        for name in ("speed_mps", "omega_max", "alpha_max", "rotate_above_rad"):
            check_finite(getattr(self, name), f"TravelModel.{name}", positive=True)
        for name in ("body_length_m", "body_width_m", "safety_m"):
            check_finite(getattr(self, name), f"TravelModel.{name}", non_negative=True)

    @property
    def turn_radius_m(self) -> float:
        """Radius of the circle the footprint sweeps turning on the spot (half its diagonal), metres."""
        return math.hypot(self.body_length_m, self.body_width_m) / 2

    @property
    def checks_turns(self) -> bool:
        """Whether the final rotation's body clearance is checked (a footprint is given)."""
        return self.body_length_m > 0 and self.body_width_m > 0

    def turn_clearance_m(self, obstacles: object, xy: Sequence[float], yaw_rad: float, turn_rad: float) -> float:
        """Lower bound of the footprint's distance to ``obstacles`` while turning on the spot at ``xy`` from
        ``yaw_rad`` by ``turn_rad`` (radians), metres: exact distances at samples every 2 degrees minus the
        largest distance a corner moves between samples."""
        import shapely

        half_diagonal = math.hypot(self.body_length_m, self.body_width_m) / 2
        rings = self.turn_rings(xy, yaw_rad, turn_rad)
        footprints = shapely.polygons(rings)
        step = abs(turn_rad) / (len(rings) - 1)
        return float(np.min(shapely.distance(footprints, obstacles))) - half_diagonal * step / 2

    def turn_rings(self, xy: Sequence[float] | NDArray[np.float64], yaw_rad: float,
                   turn_rad: float) -> NDArray[np.float64]:
        """The footprint's closed corner rings ``(count, 5, 2)`` at the samples of :meth:`turn_clearance_m`."""
        count = max(2, int(math.ceil(abs(turn_rad) / math.radians(2.0))) + 1)
        yaws = yaw_rad + np.linspace(0.0, turn_rad, count)
        hl, hw = self.body_length_m / 2, self.body_width_m / 2
        corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw], [hl, hw]])
        c, s = np.cos(yaws)[:, None], np.sin(yaws)[:, None]
        xs = float(xy[0]) + c * corners[:, 0] - s * corners[:, 1]
        ys = float(xy[1]) + s * corners[:, 0] + c * corners[:, 1]
        return np.stack([xs, ys], axis=-1)

    def rotation_s(self, angle_rad: float) -> float:
        """Time (s) of a rotation in place by ``|angle_rad|`` from rest to rest (trapezoidal yaw-rate profile).

        >>> round(TravelModel().rotation_s(math.pi), 4)
        3.8083
        """
        angle = abs(float(angle_rad))
        if angle <= self.omega_max**2 / self.alpha_max:
            return 2.0 * math.sqrt(angle / self.alpha_max)
        return angle / self.omega_max + self.omega_max / self.alpha_max

    def rotation_times(self, angles_rad: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`rotation_s` of each angle (same shape), seconds."""
        angle = np.abs(np.asarray(angles_rad, dtype=np.float64))
        short = 2.0 * np.sqrt(angle / self.alpha_max)
        long = angle / self.omega_max + self.omega_max / self.alpha_max
        return np.asarray(np.where(angle <= self.omega_max**2 / self.alpha_max, short, long), dtype=np.float64)

    def path_s(self, xy: NDArray[np.float64]) -> float:
        """Ranking time (s) of a polyline ``(k, 2)`` in metres: length at ``speed_mps`` plus turns made in place."""
        if len(xy) < 2:
            return 0.0
        steps = np.diff(xy, axis=0)
        total = float(np.hypot(steps[:, 0], steps[:, 1]).sum()) / self.speed_mps
        headings = np.arctan2(steps[:, 1], steps[:, 0])
        for turn in wrap_angle(np.diff(headings)):
            if abs(turn) > self.rotate_above_rad:
                total += self.rotation_s(float(turn))
        return total


def arrival_heading(xy: NDArray[np.float64], default: float, *, skip_below_m: float = ARRIVE_WITHIN_M) -> float:
    """Heading (rad) in which a robot arrives at the end of polyline ``xy`` ``(k, 2)``: that of the last segment
    longer than ``skip_below_m`` (a follower that stops within that distance of the goal never turns into a
    shorter final hop), the first segment otherwise; ``default`` for a single point."""
    points = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(points) < 2:
        return float(default)
    steps = np.diff(points, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    long = np.flatnonzero(lengths > skip_below_m + 1e-6)
    k = int(long[-1]) if len(long) else int(np.argmax(lengths))
    if lengths[k] <= 0:
        return float(default)
    return float(math.atan2(steps[k, 1], steps[k, 0]))


def _wrap_scalar(angle: float) -> float:
    """:func:`wrap_angle` of one float (Python's float remainder is numpy's: fmod, then the divisor's sign)."""
    return (float(angle) + math.pi) % (2 * math.pi) - math.pi


def wrap_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """Angles wrapped to ``[-pi, pi)`` radians (same shape)."""
    return np.asarray((np.asarray(angle, dtype=np.float64) + math.pi) % (2 * math.pi) - math.pi, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Approach:
    """The approach pose for one probe, or why there is none.

    Attributes
    ----------
    probe_xy : tuple[float, float]
        The probe's floor position, metres.
    radius_m : float
        The search radius used, metres.
    reachable : bool
        Whether an approach cell was found.
    reason : str
        Why not (empty when reachable): no free cell within the radius, or not connected to the start.
    cell : tuple[int, int] or None
        The approach cell ``(row, col)``.
    xy : tuple[float, float] or None
        The approach point (the cell's centre), metres.
    distance_m : float
        From the approach point to the probe, metres (nan when unreachable).
    source : int
        Index of the serving source of the cost field (-1 when unreachable).
    travel_cost_m : float
        Cost-field value at the approach cell (the optimal grid path length from the serving source), metres.
    path_cells : (k, 2) int ndarray
        The optimal cell path from the serving source to the approach cell (empty when unreachable).
    smoothed_cells : (m, 2) int ndarray
        ``path_cells`` smoothed (inflection-first Floyd).
    facing_rad : float or None
        Heading from the approach point to the probe, radians (None when unreachable; the arrival heading when the
        approach point is under the probe).
    estimate_s : float
        The ranking estimate of the winner, seconds (inf when unreachable).
    candidates : int
        Free cells within the radius.
    nearest_free_m : float or None
        When no cell is free within the radius: distance from the probe to the nearest free cell, metres.
    max_clearance_m : float or None
        When none is connected: the largest clearance (robot half-width + margin) at which the start connects to a
        cell within the radius on this grid, metres; None when not even a point robot connects.
    """

    probe_xy: tuple[float, float]
    radius_m: float
    reachable: bool
    reason: str
    cell: tuple[int, int] | None
    xy: tuple[float, float] | None
    distance_m: float
    source: int
    travel_cost_m: float
    path_cells: CellArray
    smoothed_cells: CellArray
    facing_rad: float | None
    estimate_s: float
    candidates: int
    nearest_free_m: float | None = None
    max_clearance_m: float | None = None


class ProbeUnreachableError(NoPathError):
    """No approach cell of a probe can be reached: names the probe and the reason (exit code 1 in the CLI)."""


def candidate_cells(grid: OccupancyGrid, probe_xy: Sequence[float], radius_m: float) -> CellArray:
    """Free cells whose centre lies within ``radius_m`` of ``probe_xy`` (metres), ``(k, 2)`` ``(row, col)`` in row order."""
    return _disk_cells(grid, probe_xy, radius_m, free_only=True)


def _disk_cells(grid: OccupancyGrid, probe_xy: Sequence[float], radius_m: float, *, free_only: bool) -> CellArray:
    px, py = float(probe_xy[0]), float(probe_xy[1])
    x0, y0 = grid.origin_xy
    rows, cols = grid.shape
    span = radius_m / grid.cell_m
    c0 = max(0, int(math.floor((px - x0) / grid.cell_m - span)) - 1)
    c1 = min(cols, int(math.ceil((px - x0) / grid.cell_m + span)) + 1)
    r0 = max(0, int(math.floor((py - y0) / grid.cell_m - span)) - 1)
    r1 = min(rows, int(math.ceil((py - y0) / grid.cell_m + span)) + 1)
    if c0 >= c1 or r0 >= r1:
        return np.zeros((0, 2), np.int64)
    cx = x0 + (np.arange(c0, c1)[None, :] + 0.5) * grid.cell_m  # the window's centres, broadcast (row-major)
    cy = y0 + (np.arange(r0, r1)[:, None] + 0.5) * grid.cell_m
    inside = np.hypot(cx - px, cy - py) <= radius_m + 1e-9
    if free_only:
        inside &= ~grid.blocked[r0:r1, c0:c1]
    hit_r, hit_c = np.nonzero(inside)
    cells: CellArray = np.stack([hit_r + r0, hit_c + c0], axis=1).astype(np.int64)
    return cells


def _source_heads(count: int, source_headings: Sequence[float | None] | None,
                  ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``(headings, known)`` of the ``count`` sources: a source without a heading is not known (0 in ``headings``)."""
    heads = np.zeros(count)
    known = np.zeros(count, dtype=bool)
    for index, heading in enumerate(source_headings or ()):
        if heading is not None and index < count:
            heads[index], known[index] = float(heading), True
    return heads, known


def choose_approach(
    grid: OccupancyGrid,
    field: CostField,
    probe_xy: Sequence[float],
    *,
    radius_m: float = DEFAULT_RADIUS_M,
    model: TravelModel | None = None,
    source_headings: Sequence[float | None] | None = None,
    exclude: Collection[tuple[int, int]] = (),
    sees: Callable[[NDArray[np.float64]], NDArray[np.bool_]] | None = None,
) -> Approach:
    """The approach cell of a probe on a cost field (the one rule; see the module docstring).

    Parameters
    ----------
    grid : OccupancyGrid
        The grid the field was computed on.
    field : CostField
        Cost from the source(s) (docks or the robot's pose) to every cell, :func:`planner.costfield.cost_field`.
    probe_xy : (x, y)
        The probe's floor position, metres.
    radius_m : float
        Search radius, metres (> 0).
    model : TravelModel, optional
        The ranking model's limits.
    source_headings : sequence of float or None, optional
        Heading of each source (a dock's), radians: the arrival heading when the approach cell is the source cell.
    exclude : collection of (row, col)
        Cells not to choose (the caller found that the route it drives into them cannot turn to face the probe).
    sees : callable, optional
        ``sees(centres)`` of candidate cell centres ``(k, 2)`` (metres): True where the probe is in sight from there
        (no wall between); the others are not chosen (a cell behind a wall is in another room, however near).

    Returns
    -------
    Approach
        Never raises for an unreachable probe: ``reachable`` is False and ``reason`` says why.

    Raises
    ------
    ConfigError
        For a non-finite probe position or a bad radius, or a field of another grid shape.
    """
    radius = check_finite(radius_m, "approach_radius_m", positive=True)
    spec = model or TravelModel()
    probe = (check_finite(probe_xy[0], "probe x"), check_finite(probe_xy[1], "probe y"))
    if field.shape != grid.shape:
        raise ConfigError(f"the cost field ({field.shape}) was not computed on this grid ({grid.shape})")
    empty = np.zeros((0, 2), np.int64)
    candidates = candidate_cells(grid, probe, radius)
    if len(candidates) == 0:
        return _no_free_cell(grid, probe, radius, empty)
    if exclude:
        banned = np.array(sorted(exclude), dtype=np.int64).reshape(-1, 2)
        keep = ~(candidates[:, None, :] == banned[None, :, :]).all(axis=2).any(axis=1)
        candidates = candidates[keep]
        if len(candidates) == 0:
            return _no_safe_turn(probe, radius, empty, 0, len(banned), spec, None)
    costs = field.cost[candidates[:, 0], candidates[:, 1]]
    reached = np.isfinite(costs)
    if not reached.any():
        return _not_connected(grid, field, probe, radius, empty, len(candidates))
    cells = candidates[reached]
    costs = costs[reached]
    # per candidate (compiled, one pass): its centre, distance to the probe, the heading it faces the probe in
    # (the arrival heading right under the probe: no final turn), the arrival heading (ARRIVAL_LOOKBACK_M back
    # along its optimal path, or its source's heading at a source) and the rough estimate
    heads, known = _source_heads(len(field.source_cells), source_headings)
    centres, distance, facing, arrival, under, rough = approach_rows(
        np.ascontiguousarray(cells, dtype=np.int64), np.ascontiguousarray(costs, dtype=np.float64), field._parent,
        field.source, field.shape[1] + 2, max(1, int(math.ceil(ARRIVAL_LOOKBACK_M / grid.cell_m))),
        float(probe[0]), float(probe[1]), float(grid.origin_xy[0]), float(grid.origin_xy[1]), float(grid.cell_m),
        heads, known, float(spec.speed_mps), float(spec.omega_max), float(spec.alpha_max),
        spec.omega_max**2 / spec.alpha_max)
    order = _ranked(cells, distance, rough)
    # the obstacles near the probe are clipped when a candidate first needs them; without any (None) no turn is
    # checked and the first candidates are taken, as when there is nothing to check at all
    near = _Lazy(lambda: _near_obstacles(grid, spec, probe, radius))
    screen = _TurnScreen(grid, spec)
    check = spec.checks_turns and grid.obstacles is not None
    best_key: tuple[float, float, int, int] | None = None
    chosen: tuple[int, CellArray, CellArray, float] | None = None
    unsafe: tuple[float, tuple[float, float]] | None = None  # the best turn clearance among the refused, and where
    accepted = 0
    x0, y0 = (float(v) for v in grid.origin_xy)
    short = spec.omega_max**2 / spec.alpha_max  # rotation_s's threshold, as Python computes it
    # with ``sees``: every candidate in rank order until enough are accepted, the hidden ones skipped (their sight
    # lines measured in batches of the next ones in order: most probes need only the first batch; the order is
    # sorted in full only when its first candidates run out)
    visit = iter(order) if (sees is not None or check) else iter(order[:REFINE_CANDIDATES])
    in_sight = np.zeros(len(cells), dtype=bool)
    pending: list[int] = []
    hidden = 0
    while accepted < REFINE_CANDIDATES:
        if not pending:
            pending = list(itertools.islice(visit, SIGHT_BATCH))[::-1]  # popped from the end: in rank order
            if not pending:
                break
            if sees is not None:
                batch = np.asarray(pending, dtype=np.int64)
                in_sight[batch] = np.asarray(sees(centres[batch]), dtype=bool)
        i = pending.pop()
        if sees is not None and not in_sight[i]:
            hidden += 1
            continue
        path = field.path_to(cells[i])
        smoothed = smooth_valid_path(grid.blocked, path)
        # spec.path_s and arrival_heading of the smoothed route's centres (compiled, the same arithmetic)
        moving_s, last = ranking_time(smoothed, x0, y0, grid.cell_m, float(arrival[i]), ARRIVE_WITHIN_M,
                                      spec.speed_mps, spec.rotate_above_rad, spec.omega_max, spec.alpha_max, short)
        face = last if under[i] else float(facing[i])
        turn = _wrap_scalar(face - last)
        total = moving_s + spec.rotation_s(turn)
        key = (round(total, 9), round(float(distance[i]), 9), int(cells[i, 0]), int(cells[i, 1]))
        if check and abs(turn) > 1e-9 and screen.near(centres[i]) and \
                (nearby := near.value) is not None and \
                _point_clearance(nearby, centres[i]) < spec.turn_radius_m + spec.safety_m:
            turning = math.inf if screen.clear(centres[i], last, turn) else \
                spec.turn_clearance_m(nearby, centres[i], last, turn)
            if turning < spec.safety_m - TURN_TOLERANCE_M:
                if unsafe is None or turning > unsafe[0]:
                    unsafe = (turning, (float(centres[i, 0]), float(centres[i, 1])))
                continue  # turning on the spot here would come too close: the next candidate
        accepted += 1
        if best_key is None or key < best_key:
            best_key, chosen = key, (i, path, smoothed, face)
    if chosen is None or best_key is None:
        if hidden and unsafe is None:  # every cell the start reaches is behind a wall from the probe
            return Approach(probe, radius, False, f"within {radius:g} m of the probe: every free cell the start "
                            f"reaches ({hidden}) is behind a wall from the probe: the probe's room has no way in at "
                            f"clearance {grid.clearance_m:.2f} m", None, None, math.nan, -1, math.inf, empty, empty,
                            None, math.inf, len(candidates))
        # no candidate can turn to face the probe keeping the safety distance
        return _no_safe_turn(probe, radius, empty, len(candidates), len(exclude), spec, unsafe)
    i, path, smoothed, face_rad = chosen
    cell = (int(cells[i, 0]), int(cells[i, 1]))
    xy_cell = (float(centres[i, 0]), float(centres[i, 1]))
    return Approach(probe, radius, True, "", cell, xy_cell, float(distance[i]), int(field.source[cell]),
                    float(costs[i]), path, smoothed, face_rad, float(best_key[0]), len(candidates))


def _not_connected(grid: OccupancyGrid, field: CostField, probe: tuple[float, float], radius: float,
                   empty: CellArray, count: int) -> Approach:
    """No candidate is connected to the start: why, with the largest clearance that would connect."""
    best = _widest_to_disk(grid, field, probe, radius)
    if best is None:
        why = "no free cell within it is connected to the start, not even for a point robot"
    else:
        why = (f"no free cell within it is connected to the start at clearance {grid.clearance_m:.2f} m; "
               f"the largest clearance that connects is {math.floor(best * 100 + 1e-9) / 100:.2f} m")
    return Approach(probe, radius, False, f"within {radius:g} m of the probe: {why}", None, None, math.nan, -1,
                    math.inf, empty, empty, None, math.inf, count, None, best)


#: candidates whose sight lines to the probe are measured at once (``choose_approach``'s ``sees``)
SIGHT_BATCH = 32
#: candidates ranked at first (with every candidate of the same rough estimate as the last of them); the ranking
#: goes on through all of them only when these are used up
RANKED_FIRST = 48
#: how far the screens of :class:`_TurnScreen` stay from their thresholds (far above the rounding of a distance), m
SCREEN_MARGIN_M = 1e-9


def _ranked(cells: CellArray, distance: NDArray[np.float64], rough: NDArray[np.float64]) -> "_Order":
    """The candidates in rank order (rough estimate, distance to the probe, row, col): a total order, so the
    candidates of the smallest rough estimates sorted alone are the start of it (the rest is sorted when
    reached)."""
    return _Order(cells, distance, rough)


class _Order:
    """Iterates the candidate indices in rank order, sorting all of them only when the first ones run out."""

    def __init__(self, cells: CellArray, distance: NDArray[np.float64], rough: NDArray[np.float64]) -> None:
        self.keys = (cells[:, 1], cells[:, 0], distance, rough)
        self.rough = rough

    def _first(self) -> NDArray[np.int64]:
        if len(self.rough) <= RANKED_FIRST:
            return np.lexsort(self.keys)
        cut = np.partition(self.rough, RANKED_FIRST - 1)[RANKED_FIRST - 1]
        head = np.flatnonzero(self.rough <= cut)
        return head[np.lexsort(tuple(k[head] for k in self.keys))]

    def __iter__(self) -> Iterator[int]:
        head = self._first()
        yield from head.tolist()
        if len(head) < len(self.rough):
            yield from np.lexsort(self.keys)[len(head):].tolist()

    def __getitem__(self, part: slice) -> list[int]:
        head = self._first()
        if part.stop is not None and 0 <= part.stop <= len(head) and part.start is None and part.step is None:
            return list(head[: part.stop].tolist())
        return list(self)[part]


class _Lazy:
    """A value computed on first use."""

    def __init__(self, make: "Callable[[], object | None]") -> None:
        self._make: "Callable[[], object | None] | None" = make
        self._value: object | None = None

    @property
    def value(self) -> object | None:
        if self._make is not None:
            self._value, self._make = self._make(), None
        return self._value


class _TurnScreen:
    """Exact lower bounds of the final turn's clearances from the whole drawing's obstacles (compiled, local):
    the turn check measures against the obstacles clipped to the probe's window (a part of them, so never nearer),
    and only a candidate whose bound does not already decide is measured against them."""

    def __init__(self, grid: OccupancyGrid, spec: TravelModel) -> None:
        from planner.body_turns import ObstacleIndex

        self.spec = spec
        self.index = ObstacleIndex.of(grid.obstacles) if spec.checks_turns and grid.obstacles is not None else None
        if self.index is not None and self.index.empty:
            self.index = None

    def near(self, xy: NDArray[np.float64]) -> bool:
        """Whether the point may lie within the turn radius + safety distance of the obstacles (else it does not)."""
        if self.index is None:
            return True
        reach = self.spec.turn_radius_m + self.spec.safety_m
        return bool(self.index.polyline_distances(np.asarray(xy, dtype=np.float64).reshape(1, 1, 2))[0]
                    < reach + SCREEN_MARGIN_M)

    def clear(self, xy: NDArray[np.float64], yaw_rad: float, turn_rad: float) -> bool:
        """Whether the turn keeps the safety distance (less the tolerance) by the bound already."""
        if self.index is None:
            return False
        rings = self.spec.turn_rings(xy, yaw_rad, turn_rad)
        half_diagonal = math.hypot(self.spec.body_length_m, self.spec.body_width_m) / 2
        step = abs(turn_rad) / (len(rings) - 1)
        bound = float(np.min(self.index.polyline_distances(rings, closed=True))) - half_diagonal * step / 2
        return bound >= self.spec.safety_m - TURN_TOLERANCE_M + SCREEN_MARGIN_M


def _point_clearance(nearby: object, xy: NDArray[np.float64]) -> float:
    """Distance of the point ``xy`` to the obstacles near the probe (:func:`_near_obstacles`), metres: measured
    only for the candidates the ranking visits."""
    import shapely

    return float(shapely.distance(shapely.Point(float(xy[0]), float(xy[1])), nearby))


def _near_obstacles(grid: OccupancyGrid, spec: TravelModel, probe: tuple[float, float],
                    radius: float) -> object | None:
    """The obstacles near the probe, clipped to a window (a footprint within the radius is never farther from
    them); None when the final turns are not checked (no footprint, no obstacles near)."""
    if not spec.checks_turns or grid.obstacles is None:
        return None
    import shapely

    from planner.body_turns import ObstacleIndex

    reach = radius + spec.turn_radius_m + spec.safety_m + grid.cell_m
    rect = (probe[0] - reach, probe[1] - reach, probe[0] + reach, probe[1] + reach)
    index = ObstacleIndex.of(grid.obstacles)
    local = grid.obstacles if index.empty else index.near_rect(*rect)  # the clip of the whole floor, locally
    nearby = shapely.clip_by_rect(local, *rect)
    return None if nearby.is_empty else nearby


def _no_safe_turn(probe: tuple[float, float], radius: float, empty: CellArray, count: int, excluded: int,
                  spec: TravelModel, unsafe: tuple[float, tuple[float, float]] | None) -> Approach:
    best = "" if unsafe is None else (
        f"; the best comes within {max(0.0, unsafe[0]):.3f} m at ({unsafe[1][0]:.2f}, {unsafe[1][1]:.2f}) m")
    also = f" ({excluded} more refused after planning the route into them)" if excluded else ""
    reason = (f"no approach point within {radius:g} m of the probe lets the {spec.body_length_m:g} x "
              f"{spec.body_width_m:g} m body turn to face it keeping {spec.safety_m:g} m from every obstacle: "
              f"{count} reachable free cells checked{also}{best}")
    return Approach(probe, radius, False, reason, None, None, math.nan, -1, math.inf, empty, empty, None, math.inf,
                    count, None, None)


def _no_free_cell(grid: OccupancyGrid, probe: tuple[float, float], radius: float, empty: CellArray) -> Approach:
    free = np.argwhere(~grid.blocked)
    if len(free):
        centres = np.asarray(grid.cell_to_world(free), dtype=np.float64).reshape(-1, 2)
        nearest: float | None = float(np.hypot(centres[:, 0] - probe[0], centres[:, 1] - probe[1]).min())
        tail = f"; the nearest free cell is {nearest:.2f} m away"
    else:
        nearest, tail = None, ""
    reason = f"no free cell within {radius:g} m of the probe at clearance {grid.clearance_m:.2f} m{tail}"
    return Approach(probe, radius, False, reason, None, None, math.nan, -1, math.inf, empty, empty, None, math.inf,
                    0, nearest, None)


def _widest_to_disk(grid: OccupancyGrid, field: CostField, probe: tuple[float, float], radius: float) -> float | None:
    """Largest clearance at which a source connects to a cell within the radius (None: not even a point robot)."""
    value = np.asarray(grid.obstacle_distance_m, dtype=np.float64)
    value = np.where(value > 0, value, -1.0)  # touching/inside an obstacle: not even a point robot passes
    rows, cols = grid.shape
    padded = np.full((rows + 2, cols + 2), -np.inf)
    padded[1:-1, 1:-1] = value
    flat = padded.reshape(-1)
    disk = _disk_cells(grid, probe, radius, free_only=False)
    if len(disk) == 0:
        return None
    best = -math.inf
    code = MOVE_CODE[Moves(field.moves)]
    for r, c in field.source_cells.tolist():
        reach = _k.widest_field(flat, cols + 2, code, (r + 1) * (cols + 2) + c + 1).reshape(rows + 2, cols + 2)
        best = max(best, float(reach[disk[:, 0] + 1, disk[:, 1] + 1].max()))
    return best if best > 0 else None


def approach_cell(
    grid: OccupancyGrid,
    probe_xy: Sequence[float],
    start_xy: Sequence[float],
    *,
    radius_m: float = DEFAULT_RADIUS_M,
    label: str = "probe",
    moves: str = "8-safe",
    heading_rad: float | None = None,
    model: TravelModel | None = None,
) -> tuple[tuple[float, float], float]:
    """The approach point of a probe from one start point, for ``run --probe`` (same rule as coverage and alarm).

    Parameters
    ----------
    grid : OccupancyGrid
    probe_xy : (x, y)
        The probe's floor position, metres.
    start_xy : (x, y)
        Where the route starts (the centre of the dock's free cell), metres.
    radius_m : float
        Search radius, metres.
    label : str
        Names the probe in the error message (``"probe P-017"``).
    moves : {"4", "8", "8-safe"}
    heading_rad : float, optional
        The robot's heading at the start (a dock's), radians: the same value ``coverage`` and ``alarm`` use.
    model : TravelModel, optional
        The ranking model (``coverage`` and ``alarm`` pass the robot's limits, equal to the defaults for every
        ``--robot`` size since :meth:`twin.RobotSpec.for_footprint` keeps the limits).

    Returns
    -------
    ((x, y), distance_m)
        The approach point (cell centre) and its distance to the probe, metres.

    Raises
    ------
    ProbeUnreachableError
        No free cell within the radius, or none connected to the start (the message gives the largest clearance
        that connects; ``max_clearance_m`` holds it).
    """
    field = cost_field(grid, [tuple(start_xy)], moves=moves)
    found = choose_approach(grid, field, probe_xy, radius_m=radius_m, model=model, source_headings=[heading_rad])
    if not found.reachable or found.xy is None:
        raise ProbeUnreachableError(f"{label}: {found.reason}", clearance_m=grid.clearance_m,
                                    max_clearance_m=found.max_clearance_m,
                                    point_robot_connected=found.max_clearance_m is not None)
    return found.xy, found.distance_m
