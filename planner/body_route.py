"""The body's route: from cost fields on the travel grid and on one turning-room grid, for one route or many.

Part of :mod:`planner.body` (its public names are re-exported there). Every route of the body planner is read back
from two cost fields of its start (multi-source Dijkstra, :mod:`planner.costfield`'s kernel), so that a whole
warehouse's routes cost two searches, not two per route, and a single route is the same route:

* the **travel field** on the travel grid (clearance ``body.grid_clearance_m``) decides whether the body can reach
  the goal at all, and gives the travel route ``T`` (the improved 8-way route of the field's parent tree);
* the **room field** on :func:`turning_room_grid` (cells with room for a full rotation plus the travel corridors
  the drawing needs: narrow aisles, doors; defined by the drawing, not by a route) gives the route that keeps
  turning room wherever the drawing has it. It starts at the start's **entry**: the start itself when it has
  room, else the first cell with room that the travel field settles (the robot drives the travel route to it);
* the route is the room route to the goal; when the goal is not in the start's room region (e.g. in a corner
  without turning room), the room route to the last cell of ``T`` that is, then ``T`` from there.

A field's parents are canonical (the first neighbour in direction order that gives a cell's cost,
:func:`planner._costfield_kernels.dijkstra_multi`), so the route read back from a field of several starts to a goal
whose parent chain leads to start ``i`` is the route a field of start ``i`` alone gives: :func:`body_plans` (one field pair for many starts and goals, with the rare
goal whose chains lead elsewhere planned alone) gives exactly the route of :func:`body_plan` for every goal.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any, Optional, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from planner import _costfield_kernels as _k
from planner._route_kernels import ridge_mask
from planner.body_margins import BodyClearance, BodyNoPathError, body_no_path_error
from planner.body_turns import ObstacleIndex, TurnClearance, driven_route, route_tight_turns
from planner.costfield import NO_TARGETS, CostField, cost_field
from planner.errors import NoPathError, PlanningError
from planner.grid import OccupancyGrid
from planner.metrics import path_metrics
from planner.plan import no_path_error, nearest_free_cell, plan, resolve_endpoint
from planner.smooth import smooth_with_stats
from planner.types import CellArray, Moves, PlanResult

Cells = NDArray[np.int64]


# ------------------------------------------------------------------------------------------- the room grid
def _ridge(distance: NDArray[Any], cell_m: float) -> NDArray[np.bool_]:
    """Cells where the obstacle distance is a ridge across some axis: >= both neighbours along it and above their
    mean by at least a quarter cell (the centre line of a corridor; not a wall's band, where it rises or is flat).
    Compiled (:func:`planner._route_kernels.ridge_mask`: one pass, no full-grid temporaries)."""
    d = np.asarray(distance)
    if d.dtype not in (np.float32, np.float64):
        d = d.astype(np.float64)
    ridge: NDArray[np.bool_] = ridge_mask(np.ascontiguousarray(d), float(cell_m))
    return ridge


def _widen(mask: NDArray[np.bool_], cells: NDArray[np.int64], radius: int) -> None:
    """Set ``mask`` True within ``radius`` cells (a disc) of every ``(row, col)`` of ``cells``, in place."""
    if len(cells) == 0:
        return
    mask[_disc_cells(cells, radius, mask.shape)] = True


def _disc_cells(cells: NDArray[np.int64], radius: int,
                shape: tuple[int, ...]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(rows, cols)`` of the cells within ``radius`` cells (a disc) of every ``(row, col)`` of ``cells``, clipped
    to ``shape`` (repeats included)."""
    dy, dx = np.mgrid[-radius : radius + 1, -radius : radius + 1]
    inside = (dy * dy + dx * dx) <= radius * radius
    rr = np.clip(cells[:, 0:1] + dy[inside][None, :], 0, shape[0] - 1)
    cc = np.clip(cells[:, 1:2] + dx[inside][None, :], 0, shape[1] - 1)
    return rr.ravel(), cc.ravel()


def corridor_radius_cells(grid: OccupancyGrid, body: BodyClearance) -> int:
    """How far (cells) a travel corridor reaches from its centre line: ``turning_m - travel clearance`` + 1 cell."""
    return int(math.ceil((body.turning_m - grid.clearance_m) / grid.cell_m)) + 1


def turning_room_grid(grid: OccupancyGrid, body: BodyClearance, *,
                      turning: Optional[OccupancyGrid] = None) -> OccupancyGrid:
    """The body's planning grid: turning clearance everywhere, travel clearance only in the drawing's corridors.

    A cell is free when it keeps ``body.turning_m`` (the footprint can rotate fully there), or when it keeps the
    travel clearance ``grid.clearance_m`` and lies within :func:`corridor_radius_cells` of a **corridor cell**: a
    travel cell without turning room on the centre line of the free space (a ridge of the obstacle distance: the
    middle of a narrow aisle, of a door, of the way into a dead end). The bands along the walls of wide areas are
    not corridors (the distance rises across them), so routes on this grid keep turning room wherever the drawing
    has it, and keep the travel clearance everywhere (the travel grid's guarantee). One grid for every route.
    """
    from planner.grid import inflate

    if turning is None:
        turning = inflate(grid, body.turning_m)
    narrow = ~grid.blocked & turning.blocked
    centre = _ridge(turning.obstacle_distance_m, grid.cell_m) & narrow
    corridors = np.zeros(grid.shape, dtype=bool)
    _widen(corridors, np.argwhere(centre), corridor_radius_cells(grid, body))
    free = ~turning.blocked | (corridors & ~grid.blocked)
    return replace(grid, blocked=~free)


# -------------------------------------------------------------------------------------------- the fields
@dataclass(frozen=True, slots=True, eq=False)
class RouteFields:
    """The travel and room fields of a set of starts (padded flat arrays of :mod:`planner.costfield`'s layout).

    Attributes
    ----------
    moves : str
        The move set of both searches.
    source_cells : (s, 2) int64
        The ``(row, col)`` travel cell of each start.
    heads : tuple of (k, 2) int64
        Per start, the travel route from the start to its entry (start first, entry last; one cell when the start
        has turning room; empty when no cell with room is reachable).
    travel_parent, travel_owner, room_parent, room_owner : (N,) int32
        Parent chains and serving start of the two fields (-1: unreached).
    settled : int
        Cells settled by the searches.
    wp : int
        Padded grid width (the flat index of ``(row, col)`` is ``(row + 1) * wp + col + 1``).
    """

    moves: str
    source_cells: Cells
    heads: tuple[Cells, ...]
    travel_parent: NDArray[np.int32]
    travel_owner: NDArray[np.int32]
    room_parent: NDArray[np.int32]
    room_owner: NDArray[np.int32]
    settled: int
    wp: int

    def source_index(self, cell: tuple[int, int]) -> int:
        """Index of the start at travel cell ``cell`` (-1: not one of them)."""
        hits = np.flatnonzero((self.source_cells[:, 0] == cell[0]) & (self.source_cells[:, 1] == cell[1]))
        return int(hits[0]) if len(hits) else -1


def _flat(cells: ArrayLike, wp: int) -> NDArray[np.int64]:
    arr = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    flat: NDArray[np.int64] = (arr[:, 0] + 1) * wp + arr[:, 1] + 1
    return flat


def _search(grid: OccupancyGrid, moves: str, seeds: NDArray[np.int64], costs: NDArray[np.float64],
            targets: NDArray[np.uint8] = NO_TARGETS) -> tuple[Any, Any, int, int]:
    """``(parent, owner, settled, hit)`` of one multi-source Dijkstra on ``grid`` (padded flat)."""
    view = grid.search_view(moves)
    _dist, parent, owner, settled, hit = _k.dijkstra_multi(
        view.neighbours, view.move_table, grid.shape[1] + 2, seeds, costs, np.inf, targets)
    return parent, owner, int(settled), int(hit)


def _entry(ready: "BodyGrids", cell: tuple[int, int], moves: str) -> tuple[Cells, float]:
    """The travel route from ``cell`` to the first cell with room it settles (its ``heads`` entry) and its cost."""
    room = ready.room.blocked
    if not room[cell]:
        return np.asarray([cell], dtype=np.int64), 0.0
    wp = room.shape[1] + 2
    targets = ready.room.search_view(moves).free_padded
    parent, _owner, _settled, hit = _search(ready.grid, moves, _flat([cell], wp), np.zeros(1), targets)
    if hit < 0:
        return np.zeros((0, 2), dtype=np.int64), 0.0
    head: Cells = _k.read_back(parent, hit, wp)
    steps = np.abs(np.diff(head, axis=0)).sum(axis=1)
    return head, float(np.sum(np.where(steps == 2, math.sqrt(2.0), 1.0)))


def route_fields(ready: "BodyGrids", source_cells: ArrayLike, moves: str = "8-safe", *,
                 travel: Optional[CostField] = None, goal_cell: Optional[tuple[int, int]] = None) -> RouteFields:
    """The travel and room fields of the starts ``source_cells`` (free travel cells) on ``ready``'s grids.

    ``travel``: the travel grid's cost field of exactly these starts (e.g. coverage's heat map), reused. With
    ``goal_cell`` both searches stop once that cell is settled (a single route: the cells settled until then have
    the values of a full search).
    """
    cells = np.asarray(source_cells, dtype=np.int64).reshape(-1, 2)
    wp = ready.grid.shape[1] + 2
    goal_targets = NO_TARGETS
    if goal_cell is not None:
        goal_targets = np.zeros((ready.grid.shape[0] + 2) * wp, np.uint8)
        goal_targets[_flat([goal_cell], wp)] = 1
    if travel is not None:
        if travel.moves != Moves.parse(moves, "moves").value or not np.array_equal(travel.source_cells, cells):
            raise PlanningError("route_fields: the travel field was made for other starts or moves")
        t_parent, t_owner, settled = travel._parent, _pad_owner(travel.source, wp), travel.settled
    else:
        t_parent, t_owner, settled, _hit = _search(ready.grid, moves, _flat(cells, wp),
                                                   np.zeros(len(cells)), goal_targets)
    heads, seeds, costs, owners = [], [], [], []
    for i, cell in enumerate(cells.tolist()):
        head, cost = _entry(ready, (cell[0], cell[1]), moves)
        heads.append(head)
        if len(head):
            seeds.append(int(_flat(head[-1:], wp)[0]))
            costs.append(cost)
            owners.append(i)
    r_parent, r_owner_seed, r_settled, _hit = _search(ready.room, moves, np.asarray(seeds, np.int64),
                                                      np.asarray(costs, np.float64), goal_targets)
    lookup = np.asarray(owners + [-1], dtype=np.int32)  # seed index -> start index (-1 stays -1)
    r_owner = lookup[r_owner_seed]
    return RouteFields(Moves.parse(moves, "moves").value, cells, tuple(heads), t_parent, t_owner, r_parent,
                       r_owner.astype(np.int32), settled + r_settled, wp)


def _pad_owner(owner: NDArray[np.int32], wp: int) -> NDArray[np.int32]:
    out = np.full((owner.shape[0] + 2, wp), -1, np.int32)
    out[1:-1, 1:-1] = owner
    return out.reshape(-1)


def route_cells(fields: RouteFields, index: int, goal_cell: tuple[int, int]) -> Optional[Cells]:
    """The body's route (cells, start first) from start ``index`` to ``goal_cell`` read back from ``fields``.

    Returns None when the fields cannot tell it alone (the goal's chains lead to another start: plan it from a
    field of this start alone). Raises :class:`NoPathError` (no detail) when the travel field does not reach it.
    """
    rows_w = fields.wp
    goal = int(_flat([goal_cell], rows_w)[0])
    owner = int(fields.travel_owner[goal])
    if owner < 0:
        raise NoPathError("not reached", clearance_m=None, max_clearance_m=None)
    if owner != index:
        return None
    head = fields.heads[index]
    room_owner = int(fields.room_owner[goal])
    if room_owner == index:
        return _join(head, _k.read_back(fields.room_parent, goal, rows_w))
    if room_owner >= 0:
        return None
    travel: Cells = _k.read_back(fields.travel_parent, goal, rows_w)
    reached = fields.room_owner[_flat(travel, rows_w)]
    hits = np.flatnonzero(reached >= 0)
    if len(hits) == 0:
        return travel
    j = int(hits[-1])
    if int(reached[j]) != index:
        return None
    room_part = _k.read_back(fields.room_parent, int(_flat(travel[j : j + 1], rows_w)[0]), rows_w)
    return _join(_join(head, room_part), travel[j:])


def _join(first: Cells, second: Cells) -> Cells:
    """``first`` then ``second`` (which starts at ``first``'s last cell)."""
    if len(first) == 0:
        return second
    out: Cells = np.concatenate([first, second[1:]]) if len(second) else first
    return out


# ------------------------------------------------------------------------------------------ prepared grids
@dataclass(frozen=True, slots=True, eq=False)
class BodyGrids:
    """What :func:`body_plan` derives from the travel grid and the drawing, made once for many routes on one grid.

    Attributes
    ----------
    grid : OccupancyGrid
        The travel grid (clearance ``body.grid_clearance_m``).
    turning : OccupancyGrid
        The grid inflated to the turning clearance (``body.turning_m``): where the body can rotate fully.
    room : OccupancyGrid
        :func:`turning_room_grid` of ``grid``: the grid the routes keep to.
    index : ObstacleIndex
        The drawing's obstacles for the exact turn-fan distances.
    body : BodyClearance
    fields : RouteFields or None
        The fields of the starts many routes share (:func:`with_sources`); routes from other starts are planned
        from fields of their own.
    """

    grid: OccupancyGrid
    turning: OccupancyGrid
    room: OccupancyGrid
    index: ObstacleIndex
    body: BodyClearance
    fields: Optional[RouteFields] = None


def body_grids(layout: Any, grid: OccupancyGrid, body: BodyClearance) -> BodyGrids:
    """Prepare :class:`BodyGrids` for ``body_plan(..., prepared=...)`` (coverage, alarm and sweep plan many routes
    on one grid; each would otherwise inflate the turning grid and index the obstacles again)."""
    from planner.grid import inflate

    turning = inflate(grid, body.turning_m)
    room = turning_room_grid(grid, body, turning=turning)
    return BodyGrids(grid, turning, room, ObstacleIndex.of(getattr(layout, "obstacles", grid.obstacles)), body)


def with_sources(prepared: BodyGrids, sources_xy: ArrayLike, *, moves: str = "8-safe",
                 travel: Optional[CostField] = None) -> BodyGrids:
    """``prepared`` with the fields of the starts ``sources_xy`` (a start on a blocked cell starts from the nearest
    free cell, as :func:`planner.costfield.cost_field` does): every later :func:`body_plan` from one of them (its
    cell) reads its route from these fields instead of searching. ``travel``: that cost field, when the caller has
    it (coverage's heat map)."""
    field = travel if travel is not None else cost_field(prepared.grid, sources_xy, moves=moves)
    fields = route_fields(prepared, field.source_cells, moves, travel=field)
    return replace(prepared, fields=fields)


# -------------------------------------------------------------------------------------------- the result
def _smoothing_grid(ready: BodyGrids, cells: Cells) -> tuple[NDArray[np.bool_], tuple[int, int]]:
    """The room grid around ``cells`` (their bounding box; a line of sight between two of them stays inside it)
    with the route's runs through travel-only cells freed as wide as a corridor (``(blocked, (row0, col0))``)."""
    r0, c0 = (int(v) for v in cells.min(axis=0))
    r1, c1 = (int(v) + 1 for v in cells.max(axis=0))
    window = np.array(ready.room.blocked[r0:r1, c0:c1])
    local = cells - np.array([r0, c0])
    runs = local[window[local[:, 0], local[:, 1]]]
    if len(runs):  # the discs around the runs keep only the travel grid's blocked cells (no window temporaries)
        rr, cc = _disc_cells(runs, corridor_radius_cells(ready.grid, ready.body), window.shape)
        window[rr, cc] &= ready.grid.blocked[rr + r0, cc + c0]
    return window, (r0, c0)


def _clearance(index: ObstacleIndex, xy: NDArray[np.float64], grid: OccupancyGrid, cells: Cells) -> float:
    """Exact distance of the polyline ``xy`` (centres of the grid cells ``cells``) to the obstacles, metres: only
    the edges near it are measured (:meth:`ObstacleIndex.polyline_distances`)."""
    if index.empty:
        return math.inf
    return float(index.polyline_distances(np.asarray(xy, dtype=np.float64).reshape(1, -1, 2))[0])


def _result(ready: BodyGrids, cells: Cells, ends: tuple[Any, Any], moves: str, smoothing: str, settled: int,
            search_s: float) -> PlanResult:
    """The :class:`PlanResult` of the route ``cells`` (smoothed on the room grid, corridors of the route freed)."""
    (start_pt, start_cell, start_snap), (goal_pt, goal_cell, goal_snap) = ends
    grid = ready.room
    t0 = time.perf_counter()
    window, (r0, c0) = _smoothing_grid(ready, cells)
    smooth = smooth_with_stats(window, cells - np.array([r0, c0]), method=smoothing)
    smoothed: CellArray = smooth.cells + np.array([r0, c0])
    smooth_s = time.perf_counter() - t0
    raw_xy = grid.cell_to_world(cells).reshape(-1, 2)
    smoothed_xy = grid.cell_to_world(smoothed).reshape(-1, 2)
    steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    return PlanResult(
        grid=grid, moves=moves, smoothing=smoothing,
        start_xy=start_pt, goal_xy=goal_pt, start_cell=start_cell, goal_cell=goal_cell, start_snap_m=start_snap,
        goal_snap_m=goal_snap, raw_cells=cells, raw_xy=raw_xy, smoothed_cells=smoothed, smoothed_xy=smoothed_xy,
        raw_metrics=path_metrics(raw_xy), smoothed_metrics=path_metrics(smoothed_xy),
        cost_cells=float(np.sum(np.where(steps == 2, math.sqrt(2.0), 1.0))), expanded=settled, expanded_mask=None,
        search_time_s=search_s, smooth_time_s=smooth_s, los_checks=smooth.los_checks,
        min_clearance_m=_clearance(ready.index, smoothed_xy, ready.grid, smoothed),
        raw_min_clearance_m=_clearance(ready.index, raw_xy, ready.grid, cells),
    )


def _tight_routes(
    result: PlanResult, body: BodyClearance, index: ObstacleIndex, start_heading_rad: Optional[float],
    driven: tuple[str, ...] = ("smoothed", "raw"),
) -> list[tuple[str, TurnClearance, int]]:
    """``(route name, worst tight turn, vertex count)`` of the driven routes (``driven``: ``"smoothed"``,
    ``"raw"``) of ``result``."""
    found = []
    routes = {"smoothed": result.smoothed_xy, "raw": result.raw_xy}
    for name, xy in ((name, routes[name]) for name in driven):
        bad = route_tight_turns(xy, body, None, start_heading_rad=start_heading_rad, index=index)
        if bad:
            count = len(driven_route(xy, None, length_m=body.length_m, width_m=body.width_m,
                                     room_m=body.fan_required_m, start_heading_rad=start_heading_rad, index=index))
            found.append((name, bad[0], count))
    return found


# ---------------------------------------------------------------------------------------------- planning
Endpoint = tuple[tuple[float, float], tuple[int, int], float]


def _route(ready: BodyGrids, start: Endpoint, goal: Endpoint, moves: str, smoothing: str) -> PlanResult:
    """The body's route between two travel cells, from the prepared fields when they hold the start, else from
    fields of the start alone (searches stopped at the goal)."""
    t0 = time.perf_counter()
    fields = ready.fields
    cells = None
    index = fields.source_index(start[1]) if fields is not None and fields.moves == moves else -1
    try:
        if fields is not None and index >= 0:
            cells = route_cells(fields, index, goal[1])
        if cells is None:
            fields = route_fields(ready, [start[1]], moves, goal_cell=goal[1])
            cells = route_cells(fields, 0, goal[1])
    except NoPathError:
        raise body_no_path_error(no_path_error(ready.grid, start[1], goal[1], moves), ready.body) from None
    assert cells is not None and fields is not None  # a field of the start alone always tells
    search_s = time.perf_counter() - t0
    return _result(ready, cells, (start, goal), moves, smoothing, fields.settled, search_s)


def _turn_error(body: BodyClearance, grid: OccupancyGrid, name: str, worst: TurnClearance) -> BodyNoPathError:
    return BodyNoPathError(
        f"no path at safety distance {body.safety_m:.2f} m for the {body.length_m:g} x {body.width_m:g} m "
        f"body: the {name} route turns by {math.degrees(worst.turn_rad):.0f} deg at ({worst.x_m:.2f}, "
        f"{worst.y_m:.2f}) m where the turning body comes within {worst.clearance_m:.3f} m of an obstacle "
        f"(needs {body.fan_required_m:.3f} m; a full rotation needs {body.turning_m:.3f} m of room)",
        safety_m=body.safety_m, max_safety_m=None, where_xy=(worst.x_m, worst.y_m), clearance_m=grid.clearance_m)


def _checked(ready: BodyGrids, start: Endpoint, goal: Endpoint, moves: str, smoothing: str,
             start_heading_rad: Optional[float], driven: tuple[str, ...]) -> PlanResult:
    """The route with every turn fan of the driven routes checked; the goal moved to the nearest cell with
    turning room when the way into it leaves none."""
    body, index = ready.body, ready.index
    result = _route(ready, start, goal, moves, smoothing)
    bad = _tight_routes(result, body, index, start_heading_rad, driven)
    if bad and any(t.index >= count - 2 for _, t, count in bad):
        # the body cannot turn into the goal: stop where it can turn (the nearest cell with turning room)
        try:
            cell, _dist = nearest_free_cell(ready.turning, goal[0])
            retry: Optional[PlanResult] = _route(ready, start, (ready.turning.cell_to_world(cell), cell, 0.0),
                                                 moves, smoothing)
        except PlanningError:
            retry = None
        if retry is not None and not _tight_routes(retry, body, index, start_heading_rad, driven):
            return retry
    if bad:
        name, worst, _count = bad[0]
        raise _turn_error(body, ready.grid, name, worst)
    return result


# long function: over 80 lines only through its docstring (26 lines of code)
def body_plan(
    layout: Any,
    start_xy: Any,
    goal_xy: Any,
    *,
    body: BodyClearance,
    cell_m: float,
    moves: str = "8-safe",
    smoothing: str = "inflection-floyd",
    algorithm: str = "astar",
    rasterisation: str = "conservative",
    keep_expanded: bool = False,
    grid: Optional[OccupancyGrid] = None,
    start_heading_rad: Optional[float] = None,
    snap: bool = False,
    prepared: Optional[BodyGrids] = None,
    driven: tuple[str, ...] = ("smoothed", "raw"),
) -> PlanResult:
    """Plan a route the body can drive: travel clearance where the drawing is narrow, turning room elsewhere.

    1. The travel field (on ``grid``, built with ``body.grid_clearance_m``; built here when None) decides whether
       the drawing gives the body room at all (else :class:`BodyNoPathError` in safety terms).
    2. The route is read back from the room field (:func:`turning_room_grid`; see the module's description) and
       smoothed on the room grid (the route's runs through travel-only cells freed as wide as a corridor).
    3. Every turn fan of the driven routes (``driven``; made into the polyline the twin drives by
       :func:`driven_route`: straightened, turns without room moved; with the start heading) is checked against
       ``body.fan_required_m``. When the failing turn is the way into the goal, the goal is moved to the nearest
       cell with room for a full rotation and the route read again (``result.goal_xy`` says where; the caller
       reports the extra distance to the probe).

    Parameters
    ----------
    layout : Layout
        The drawing (its ``obstacles`` are used for the exact turn checks), metres.
    start_xy, goal_xy : (x, y)
        Metres; with ``snap`` a blocked point moves to the nearest free cell of the travel grid. The route runs
        between the centres of the two cells (``result.start_xy`` and ``goal_xy``).
    body : BodyClearance
        From :func:`body_clearance`.
    cell_m, moves, smoothing, rasterisation
        As :func:`planner.plan`.
    algorithm : {"astar", "jps"}
        Validated as :func:`planner.plan` does; the route itself is read from the fields, and with
        ``keep_expanded`` this search (plain, on the travel grid, between the route's ends) gives ``expanded``,
        ``expanded_mask`` and ``search_time_s`` (the figures of ``firetwin run``'s method table).
    grid : OccupancyGrid, optional
        The travel grid (``OccupancyGrid.from_layout(layout, cell_m, clearance_m=body.grid_clearance_m)``), reused.
    start_heading_rad : float, optional
        The robot's heading at the start (a dock's), radians: the initial rotation is checked too.
    prepared : BodyGrids, optional
        :func:`body_grids` of ``layout``, ``grid`` and ``body`` (with :func:`with_sources`: the fields of the
        starts of many routes), when the caller plans many routes on one grid.
    driven : tuple of {"smoothed", "raw"}
        The routes the caller will drive, whose turns are checked (``coverage`` and ``alarm`` drive only the
        smoothed one).

    Returns
    -------
    PlanResult
        Its ``grid`` is the room grid (the route's clearance guarantee is the travel clearance). Drive ``raw_xy``
        and ``smoothed_xy`` with ``twin.FollowerParams(turn_room_m=body.fan_required_m)``.

    Raises
    ------
    BodyNoPathError
        When the corridor is too narrow for the body (message in safety-distance terms with the largest safety
        distance that connects), or when a turn of a route does not fit the body (names the place, the fan's
        clearance and the room it needs).
    PlanningError, ConfigError
        As :func:`planner.plan`.
    """
    from planner.astar import parse_algorithm
    from planner.types import Smoothing

    mode = Moves.parse(moves, "moves").value
    smooth = Smoothing.parse(smoothing, "smoothing").value
    parse_algorithm(algorithm, mode)
    if grid is None:
        grid = OccupancyGrid.from_layout(layout, cell_m, clearance_m=body.grid_clearance_m, rasterisation=rasterisation)
    elif not math.isclose(grid.clearance_m, body.grid_clearance_m, rel_tol=1e-9, abs_tol=1e-12):
        raise PlanningError(
            f"body_plan: the grid was built with clearance {grid.clearance_m:g} m, the body needs "
            f"{body.grid_clearance_m:g} m (BodyClearance.grid_clearance_m)")
    if prepared is not None and (prepared.grid is not grid or prepared.body != body):
        raise PlanningError("body_plan: prepared was made for another grid or body (body_grids(layout, grid, body))")
    ready = prepared if prepared is not None else body_grids(layout, grid, body)
    ends = []
    for name, xy in (("start", start_xy), ("goal", goal_xy)):
        _point, cell, _snap = resolve_endpoint(grid, name, xy, snap)
        ends.append((grid.cell_to_world(cell), cell, 0.0))
    result = _checked(ready, ends[0], ends[1], mode, smooth, start_heading_rad, driven)
    if not keep_expanded:
        return result
    table = plan(grid, result.start_xy, result.goal_xy, moves=mode, smoothing="none", keep_expanded=True,
                 algorithm=algorithm)
    return replace(result, expanded=table.expanded, expanded_mask=table.expanded_mask,
                   search_time_s=table.search_time_s)


def body_plans(
    layout: Any,
    grid: OccupancyGrid,
    sources_xy: ArrayLike,
    goals_xy: ArrayLike,
    *,
    body: BodyClearance,
    prepared: Optional[BodyGrids] = None,
    moves: str = "8-safe",
    smoothing: str = "inflection-floyd",
    start_headings_rad: Optional[Sequence[Optional[float]]] = None,
    driven: tuple[str, ...] = ("smoothed", "raw"),
    serving: Optional[Sequence[int]] = None,
    snap: bool = False,
) -> list[PlanResult | PlanningError]:
    """The body's routes to many goals from their serving starts, from one pair of fields (no search per goal).

    For goal ``k`` served by start ``i`` (``serving[k]``; default the start whose travel field reaches the goal
    first) the entry is exactly ``body_plan(layout, c_i, goals_xy[k], body=body, cell_m=grid.cell_m,
    moves=moves, smoothing=smoothing, grid=grid, start_heading_rad=start_headings_rad[i], driven=driven,
    snap=snap)`` with ``c_i`` the centre of start ``i``'s cell (a start on a blocked cell starts from the nearest
    free cell, as in :func:`planner.costfield.cost_field`): the same cells, length and turns; or the error that
    call raises (:class:`BodyNoPathError`, or another :class:`PlanningError` for a goal off the grid or blocked).

    Raises
    ------
    ConfigError, PlanningError
        Bad sources (as :func:`planner.costfield.cost_field`), ``serving`` or headings of the wrong length.
    """
    from basis.errors import ConfigError

    goals = np.asarray(goals_xy, dtype=np.float64).reshape(-1, 2)
    ready = prepared if prepared is not None else body_grids(layout, grid, body)
    travel = cost_field(grid, sources_xy, moves=moves)
    ready = with_sources(ready, sources_xy, moves=moves, travel=travel)
    count = len(travel.source_cells)
    headings = list(start_headings_rad) if start_headings_rad is not None else [None] * count
    if len(headings) != count or (serving is not None and len(serving) != len(goals)):
        raise ConfigError(f"body_plans: {count} sources need {count} start headings and one serving index per goal")
    out: list[PlanResult | PlanningError] = []
    for k, goal in enumerate(goals):
        try:
            i = int(serving[k]) if serving is not None else int(travel.source[resolve_endpoint(grid, "goal", goal,
                                                                                             snap)[1]])
            start = grid.cell_to_world(tuple(int(v) for v in travel.source_cells[max(i, 0)]))
            out.append(body_plan(layout, start, goal, body=body, cell_m=grid.cell_m, moves=moves, smoothing=smoothing,
                                 grid=grid, start_heading_rad=headings[max(i, 0)], prepared=ready, driven=driven,
                                 snap=snap))
        except PlanningError as error:
            out.append(error)
    return out
