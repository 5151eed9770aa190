"""The paper's six tables, reproduced, beside the paper's numbers: writes ``docs/paper-comparison.md`` and its SVGs.

Regenerate the document and its figures (the twin runs at 10 cm are most of it: the smoothed and the timed route
to all 42 probes, the raw route and safety 0 to a sample of 8 (every 6th probe and the passage probe); a twin run
costs about a second of CPU; the timings per part of the page, CPU and wall, are printed on stderr at the end)::

    python benchmarks/paper_tables.py --out docs [--jobs 2] [--response-cells 0.1,0.05] [--twin-stride 1]

Time the full table 5/6 sweep as a user runs it (medians of 5 fresh ``firetwin sweep`` processes; not part of the
page, which must regenerate quickly)::

    python benchmarks/paper_tables.py --bench-sweep

``--quick`` runs reduced experiments (for a smoke test; the document then says so). Every number in the document
comes from the run that wrote it, and every sentence that states a direction (agrees, differs, faster, longer) is
computed from those numbers by the ``*_text`` functions below: a timing is a :class:`Spread` (median and range of
several runs), and a direction is only claimed when the two ranges do not overlap. Tables 1-4 run on small maps
built in code (the paper's maps are not published); tables 5, 6, the twin claim and the response-time section (the
paper's route and the timed route against the physical lower bound) run on the reference warehouse
(``warehouse_cad/warehouse.dxf``) through the public stages (:mod:`firetwin.stages`, :mod:`firetwin.sweep`).

Every experiment is a task (:func:`_task`) run through :func:`firetwin.executor.run_tasks` with ``--jobs``
worker processes, longest first (chunks of probes, so that the workers finish together); each worker loads the
drawing once. Nothing is computed twice: the 15 cm twin tasks plan every method (they are also the sweep's 10 cm /
15 cm rows) and the response section takes their smoothed runs (:func:`response_rows`), driving only the timed route
(the route's own :attr:`firetwin.route.Route.timed`, the one ``alarm`` dispatches). A grid task's routes share their
start's fields (:class:`firetwin.sweep.StartFields`), as ``coverage`` does.

The experiment functions (``table1`` ... ``table4``, ``corner_cuts``, the maps) and the sentence functions
(``t1_text`` ... ``twin_text``) are imported by ``tests/benchmarks/test_paper_tables.py``.
"""
from __future__ import annotations

import argparse
import functools
import math
import os
import statistics
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray

import planner
from cad_import import Layout

ROOT = Path(__file__).resolve().parents[1]
#: timing samples per measurement (each a batch of calls lasting >= BATCH_S); medians and ranges of these
RUNS = 7
BATCH_S = 2e-3

# ---------------------------------------------------------------------------------------------------- the paper
#: table 1: (method, length in cells, time s); the paper's table has no improved row
PAPER_T1 = (("Four-way A*", 28.00, 0.0678), ("Eight-way A*", 22.14, 0.0196))
#: table 1's text: the improved eight-way A* against four-way: path length -12.53 %, operation time -46.9 %
PAPER_T1_IMPROVED_LENGTH_PCT, PAPER_T1_IMPROVED_TIME_PCT = -12.53, -46.9
#: table 2: (method, length cells, inflection points, cumulative turn deg)
PAPER_T2 = (("Improved eight-way A*", 23.31, 7, 360.00), ("Algorithm of [25]", 21.4852, 6, 213.84),
            ("Smoothing of the paper", 21.4809, 2, 90.00))
#: table 3: (method, length cells, inflection points, visited cells); the second row is the paper's smoothed method
PAPER_T3 = (("12-neighbourhood cross search [29]", 224.0, 18, 7957),
            ("Extended obstacle boundary (inflation + smoothing)", 169.81, 10, 3739))
#: table 4: (safety in cells, length cells, inflection points, visited cells, time s); None = no path
PAPER_T4: tuple[tuple[float, float | None, int | None, int | None, float | None], ...] = (
    (0.0, 37.17, 4, 361, 0.4424), (0.6, 37.62, 2, 135, 0.2749), (1.0, 39.98, 5, 135, 0.2272),
    (2.0, None, None, None, None))
#: the paper's "table 5" (captioned "planning time at different grid resolutions", holds the safety data):
#: (safety, time s, length cells, inflection points, visited cells)
PAPER_T5 = (("Body width (no inflation, figure 11(a))", 0.4976, 194.445, 7, 7807), ("15 cm", 0.2711, 205.5228, 4, 6034))
#: the paper's "table 6" (captioned "effects of different safety distances", holds planning time vs resolution):
#: grid number -> (cell cm, safety, MATLAB time s)
PAPER_T6 = ((66, 60.0, "body width", 0.0975), (132, 30.0, "10 cm", 0.3421), (200, 20.0, "10 cm", 0.6429),
            (400, 10.0, "10 cm", 8.1772), (800, 5.0, "10 cm", 103.3154))
#: table 3: two minimum clearances count as equal within this fraction of a cell (route vertices are cell centres,
#: so a difference below a tenth of a cell says which centres the routes pass, not how the safety was applied)
T3_CLEARANCE_TOL_CELLS = 0.1
#: the twin at 10 cm: (safety m, methods planned, methods driven to every probe, methods driven to the sample). At
#: 15 cm every method is planned (these rows are also the sweep's 10 cm / 15 cm rows), the smoothed route is driven
#: to every probe (the response section compares it with the timed route, which the same task drives) and the raw
#: route to the sample; at safety 0 only the smoothed route, to the sample (each claim needs one pair of runs per
#: probe, and the page must regenerate quickly: a twin run costs about a second).
TWIN_SETS: tuple[tuple[float, tuple[str, ...], tuple[str, ...], tuple[str, ...]], ...] = (
    (0.15, ("astar4", "astar8", "astar8safe", "smoothed"), ("smoothed",), ("astar8safe",)),
    (0.0, ("smoothed",), (), ("smoothed",)))
#: the twin claims' sample: every TWIN_STRIDE-th probe in address order (a spread over the floor)
TWIN_STRIDE = 6
#: estimated CPU seconds of one twin task's probes (the chunks' target size)
TWIN_CHUNK_COST = 9.0
#: the safety (m) and cell sizes of the response-time section; 10 cm reuses the twin section's runs, any other cell
#: size (``--response-cells``) drives both routes in tasks of its own
RESPONSE_SAFETY = 0.15
RESPONSE_CELLS: tuple[float, ...] = (0.10,)
SWEEP_CELLS = (0.60, 0.30, 0.20, 0.10, 0.05)
SWEEP_SAFETIES = (0.0, 0.15)

# ---------------------------------------------------------------------------------------------------- maps
#: table 1 and 2 map ('#' obstacle), row 0 at the top as drawn. Start (row 1, col 2), goal (row 11, col 20): 18
#: columns and 10 rows apart, like the paper's (2,1) example (4-way 28 = 18 + 10, 8-way 8 + 10 sqrt 2 = 22.14).
#: Two anti-diagonal walls: cells touching only at corners, which the conventional 8-way slips through.
MAP_T1 = (
    "......................",
    "......................",
    "..........#...........",
    ".........#.....##.....",
    "........#......##.....",
    ".......#..............",
    "......#......#........",
    ".....#......#.....#...",
    "....#......#.....#....",
    "...........#....#.....",
    "...............#......",
    "......................",
    "......................",
)
T1_START, T1_GOAL = (1, 2), (11, 20)

#: table 4 map, 25 x 25 cells of 1 m, row 0 at the top as drawn. Every way from the upper to the lower half crosses
#: the one-cell wall in row 12: a 1-cell gap (col 5) and a 3-cell gap (cols 15-17). With cell-centre inflation a
#: 3-cell gap still lets a centre through at 1.0 cell of safety (1.5 cells from each side) but not at 2.0.
MAP_T4 = (
    "#########################",
    "#.......................#",
    "#.......................#",
    "#.......................#",
    "#.......####............#",
    "#.......####............#",
    "#.......####.......##...#",
    "#..................##...#",
    "#.....##................#",
    "#.....##............#...#",
    "#...................#...#",
    "#.......................#",
    "#####.#########...#######",
    "#.......................#",
    "#.....#.................#",
    "#.....#...###...........#",
    "#.....#...###...........#",
    "#.....#.................#",
    "#..........#......#.....#",
    "#..........#......#.....#",
    "#..........#............#",
    "#.......................#",
    "#.......................#",
    "#.......................#",
    "#########################",
)
#: start (x, y) and goal in metres (cells of 1 m; y up): upper-left room to lower-right room
T4_START_XY, T4_GOAL_XY = (2.5, 22.5), (22.5, 2.5)
T4_SAFETIES = (0.0, 0.6, 1.0, 2.0)


def parse_map(rows: Sequence[str]) -> NDArray[np.bool_]:
    """A map drawn as text ('#' = obstacle) -> blocked ``[row, col]`` array, row 0 = the first line."""
    return np.array([[ch == "#" for ch in row] for row in rows], dtype=bool)


def layout_of_cells(blocked: NDArray[np.bool_], cell_m: float = 1.0) -> Layout:
    """A Layout whose obstacles are the blocked cells as squares; grid row r is y in [r, r + 1] * cell_m.

    The text maps are drawn with row 0 at the top, so callers flip them (``blocked[::-1]``) to put y up.
    """
    rows, cols = np.nonzero(blocked)
    boxes = [shapely.box(c * cell_m, r * cell_m, (c + 1) * cell_m, (r + 1) * cell_m) for r, c in zip(rows, cols)]
    return Layout.from_polygons({"WALLS": shapely.union_all(boxes)})


def corner_cuts(blocked: NDArray[np.bool_], cells: NDArray[np.int64]) -> int:
    """Diagonal steps of a grid path that pass a blocked corner (either orthogonal neighbour of the step blocked)."""
    count = 0
    for (r0, c0), (r1, c1) in zip(cells[:-1].tolist(), cells[1:].tolist()):
        if r0 != r1 and c0 != c1 and (blocked[r0, c1] or blocked[r1, c0]):
            count += 1
    return count


# ---------------------------------------------------------------------------------------------------- timings
@dataclass(frozen=True, slots=True)
class Spread:
    """A timing: ``samples`` seconds from separate runs; the median and the range (min..max) of the runs."""

    samples: tuple[float, ...]

    @property
    def median(self) -> float:
        return float(statistics.median(self.samples))

    @property
    def lo(self) -> float:
        return float(min(self.samples))

    @property
    def hi(self) -> float:
        return float(max(self.samples))

    def text(self, scale: float = 1e3, digits: int | None = None) -> str:
        """``"0.43 (0.41-0.47)"`` in the unit ``scale`` gives (1e3: ms, 1e6: µs; the unit goes in the header), with
        ``digits`` decimals (default: three significant digits of the median)."""
        if digits is None:
            size = abs(self.median * scale)
            digits = 0 if size >= 100 else 1 if size >= 10 else 2
        m, lo, hi = (f"{v * scale:.{digits}f}" for v in (self.median, self.lo, self.hi))
        return m if len(self.samples) == 1 else f"{m} ({lo}-{hi})"


def measure(fn: Callable[[], Any], runs: int = RUNS, *, batch_s: float = BATCH_S) -> Spread:
    """Time ``fn`` after a warm-up: ``runs`` samples, each the mean call time of a batch lasting ``>= batch_s``."""
    fn()  # warm-up (compiled kernels, caches)
    t0 = time.perf_counter()
    fn()
    batch = max(1, min(10_000, int(batch_s / max(time.perf_counter() - t0, 1e-9))))
    samples = []
    for _ in range(runs):
        t0 = time.perf_counter()
        for _ in range(batch):
            fn()
        samples.append((time.perf_counter() - t0) / batch)
    return Spread(tuple(samples))


def direction(a: Spread, b: Spread) -> int:
    """+1 when every run of ``a`` is slower than every run of ``b``, -1 when faster, 0 when the ranges overlap."""
    if a.lo > b.hi:
        return 1
    if a.hi < b.lo:
        return -1
    return 0


def ratio_range(a: Spread, b: Spread) -> tuple[float, float]:
    """The range of ``a / b`` the two ranges allow."""
    return a.lo / b.hi, a.hi / b.lo


def _change_pct(new: float, old: float) -> float:
    return (new - old) / old * 100.0


def _pct(new: float, old: float) -> str:
    return f"{_change_pct(new, old):+.1f} %"


# ---------------------------------------------------------------------------------------------------- table 1
@dataclass(frozen=True, slots=True)
class T1Row:
    method: str
    length_cells: float
    time: Spread
    expanded: int
    corner_cuts: int
    cells: NDArray[np.int64]


def table1(runs: int = RUNS) -> list[T1Row]:
    """4-way, conventional 8-way and improved 8-way A* on :data:`MAP_T1`: length, time spread, corner cuts."""
    blocked = parse_map(MAP_T1)
    out = []
    for label, moves in (("Four-way A*", "4"), ("Eight-way A* (conventional)", "8"), ("Improved eight-way A*", "8-safe")):
        result = planner.astar(blocked, T1_START, T1_GOAL, moves=moves)
        seconds = measure(lambda: planner.astar(blocked, T1_START, T1_GOAL, moves=moves), runs)
        out.append(T1Row(label, float(result.cost), seconds, int(result.expanded), corner_cuts(blocked, result.cells),
                         np.asarray(result.cells)))
    return out


# ---------------------------------------------------------------------------------------------------- table 2
@dataclass(frozen=True, slots=True)
class T2Row:
    method: str
    length_cells: float
    inflections: int
    inflections_paper: int
    turn_deg: float
    los_checks: int
    time: Spread | None
    cells: NDArray[np.int64]


def _metrics_row(label: str, cells: NDArray[np.int64], checks: int, seconds: Spread | None) -> T2Row:
    pts = np.asarray(cells, dtype=float)
    m = planner.path_metrics(pts)
    paper = planner.path_metrics(pts, criterion="paper")
    return T2Row(label, float(m.length), int(m.inflection_points), int(paper.inflection_points),
                 float(m.cumulative_turn_deg), checks, seconds, np.asarray(cells))


def table2(runs: int = RUNS) -> list[T2Row]:
    """The improved 8-way path of :data:`MAP_T1` raw, smoothed node by node (all-nodes Floyd) and inflection-first."""
    blocked = parse_map(MAP_T1)
    raw = planner.astar(blocked, T1_START, T1_GOAL, moves="8-safe").cells
    rows = [_metrics_row("Improved eight-way A* (raw)", raw, 0, None)]
    for label, method in (("All-nodes Floyd backtracking (baseline)", "all-nodes"),
                          ("Inflection-first Floyd (the paper's)", "inflection-floyd")):
        res = planner.smooth_with_stats(blocked, raw, method=method)
        seconds = measure(lambda: planner.smooth_with_stats(blocked, raw, method=method), runs)
        rows.append(_metrics_row(label, res.cells, int(res.los_checks), seconds))
    return rows


@dataclass(frozen=True, slots=True)
class SmoothingScale:
    cell_m: float
    routes: int
    los_all_nodes: int
    los_inflection: int
    time_all_nodes_s: float
    time_inflection_s: float
    search_s: float
    same_length: int
    longer_inflection: int


def _snapped(grid: planner.OccupancyGrid, xy: tuple[float, float]) -> tuple[float, float]:
    centre = grid.cell_to_world(np.asarray([planner.nearest_free_cell(grid, xy)[0]]))[0]
    return float(centre[0]), float(centre[1])


def raw_routes(grid: planner.OccupancyGrid, dock_xy: tuple[float, float], probes: Sequence[tuple[float, float]],
               moves: str = "8-safe") -> list[planner.PlanResult]:
    """The raw (unsmoothed) route from the dock to every probe that has one (cell centres snapped to free cells)."""
    start = _snapped(grid, dock_xy)
    out = []
    for probe in probes:
        try:
            out.append(planner.plan(grid, start, _snapped(grid, probe), moves=moves, smoothing="none"))
        except planner.PlanningError:
            continue
    return out


def smoothing_at_scale(grid: planner.OccupancyGrid, routes: Sequence[planner.PlanResult], runs: int = 3) -> SmoothingScale:
    """Both smoothers on the improved 8-way path of every route: total LOS checks and summed median times."""
    totals = {"all-nodes": [0, 0.0], "inflection-floyd": [0, 0.0]}
    same = longer = 0
    for route in routes:
        raw = route.raw_cells
        lengths = {}
        for method in totals:
            res = planner.smooth_with_stats(grid.blocked, raw, method=method)
            totals[method][0] += int(res.los_checks)
            totals[method][1] += measure(lambda: planner.smooth_with_stats(grid.blocked, raw, method=method), runs,
                                         batch_s=0.0).median
            lengths[method] = planner.path_metrics(np.asarray(res.cells, float)).length
        same += math.isclose(lengths["all-nodes"], lengths["inflection-floyd"], rel_tol=1e-9)
        longer += lengths["inflection-floyd"] > lengths["all-nodes"] + 1e-9
    return SmoothingScale(grid.cell_m, len(routes), int(totals["all-nodes"][0]), int(totals["inflection-floyd"][0]),
                          float(totals["all-nodes"][1]), float(totals["inflection-floyd"][1]),
                          float(sum(r.search_time_s for r in routes)), same, longer)


def criterion_counts(routes: Sequence[planner.PlanResult]) -> tuple[int, int, int, int]:
    """(routes, direction changes, criterion (2) count, right-angle turns between like steps) of raw routes."""
    totals = [0, 0, 0, 0]
    for route in routes:
        cells = np.asarray(route.raw_cells)
        pts = cells.astype(float)
        st = np.diff(cells, axis=0)
        like = np.abs(st).sum(axis=1)[:-1] == np.abs(st).sum(axis=1)[1:]
        turn = np.any(st[:-1] != st[1:], axis=1)
        totals[0] += 1
        totals[1] += planner.path_metrics(pts).inflection_points
        totals[2] += planner.path_metrics(pts, criterion="paper").inflection_points
        totals[3] += int(np.count_nonzero(like & turn))
    return totals[0], totals[1], totals[2], totals[3]


# ---------------------------------------------------------------------------------------------------- table 3
@dataclass(frozen=True, slots=True)
class T3Row:
    method: str
    length_m: float
    length_cells: float
    inflections: int
    visited: int
    min_clearance_m: float
    xy: NDArray[np.float64]


def table3(layout: Any, start_xy: tuple[float, float], goal_xy: tuple[float, float], *, cell_m: float = 0.30,
           arm_cells: int = 1, rasterisation: str = "conservative") -> list[T3Row]:
    """[29]'s cross search (:mod:`planner.cross12`) against obstacle inflation by the same ``arm_cells * cell_m``.

    Both on the same point-robot raster of ``layout``; the inflation method is the paper's: inflate, improved
    8-way A*, inflection-first smoothing (rows: cross, inflation raw, inflation smoothed). ``rasterisation="centre"``
    suits maps drawn in whole cells (a conservative raster also blocks the cells that only touch an obstacle's edge).
    """
    from planner.cross12 import cross12_search, cross_feasible

    bare = planner.OccupancyGrid.from_layout(layout, cell_m, clearance_m=0.0, rasterisation=rasterisation)
    feasible = cross_feasible(bare.blocked, arm_cells)
    cells_free = np.argwhere(feasible)
    centres = bare.cell_to_world(cells_free)

    def snap(xy: tuple[float, float]) -> tuple[int, int]:
        best = int(np.argmin(np.hypot(centres[:, 0] - xy[0], centres[:, 1] - xy[1])))
        return int(cells_free[best, 0]), int(cells_free[best, 1])

    s, t = snap(start_xy), snap(goal_xy)
    cross = cross12_search(bare.blocked, s, t, arm_cells=arm_cells)
    cross_xy = bare.cell_to_world(cross.cells)
    rows = []
    m = planner.path_metrics(cross_xy)
    rows.append(T3Row(f"12-neighbourhood cross search, arm {arm_cells} (our reading of [29])", m.length,
                      m.length / cell_m, m.inflection_points, cross.expanded,
                      planner.polyline_clearance(bare.obstacles, cross_xy), cross_xy))
    inflated = planner.OccupancyGrid.from_layout(layout, cell_m, clearance_m=arm_cells * cell_m,
                                                 rasterisation=rasterisation)
    plan = planner.plan(inflated, tuple(bare.cell_to_world(np.asarray(s))), tuple(bare.cell_to_world(np.asarray(t))),
                        snap=True)
    for label, xy, metrics in (("Extended obstacle boundary, improved 8-way (raw)", plan.raw_xy, plan.raw_metrics),
                               ("Extended obstacle boundary + inflection-first smoothing (the paper's method)",
                                plan.smoothed_xy, plan.smoothed_metrics)):
        rows.append(T3Row(label, metrics.length, metrics.length / cell_m, metrics.inflection_points, plan.expanded,
                          planner.polyline_clearance(bare.obstacles, xy), np.asarray(xy)))
    return rows


# ---------------------------------------------------------------------------------------------------- table 4
@dataclass(frozen=True, slots=True)
class T4Row:
    safety_cells: float
    length_cells: float | None
    inflections: int | None
    raw_inflections: int | None
    visited: int | None
    time: Spread | None
    max_safety_cells: float | None
    xy: NDArray[np.float64] | None


def table4(runs: int = RUNS, safeties: Sequence[float] = T4_SAFETIES) -> list[T4Row]:
    """:data:`MAP_T4` at each safety distance (cells, cell-centre inflation as in the paper), smoothed improved A*."""
    layout = layout_of_cells(parse_map(MAP_T4)[::-1])
    out = []
    for safety in safeties:
        grid = planner.OccupancyGrid.from_layout(layout, 1.0, clearance_m=safety, rasterisation="centre")
        try:
            plan = planner.plan(grid, T4_START_XY, T4_GOAL_XY, snap=True)
        except planner.NoPathError as error:
            out.append(T4Row(safety, None, None, None, None, None, error.max_clearance_m, None))
            continue
        seconds = measure(lambda: planner.plan(grid, T4_START_XY, T4_GOAL_XY, snap=True), runs)
        out.append(T4Row(safety, plan.smoothed_metrics.length, plan.smoothed_metrics.inflection_points,
                         plan.raw_metrics.inflection_points, plan.expanded, seconds, None, np.asarray(plan.smoothed_xy)))
    return out


# ---------------------------------------------------------------------------------------------------- table 5
@dataclass(frozen=True, slots=True)
class T5Route:
    """One route of table 5: the probe behind the narrow passage at one grid clearance."""

    label: str
    clearance_m: float
    length_m: float | None
    inflections: int | None
    visited: int | None
    time: Spread | None
    min_clearance_m: float | None
    passage_m: float | None  # distance of the route from the narrow passage's centre
    xy: NDArray[np.float64] | None = None


@dataclass(frozen=True, slots=True)
class T5Timing:
    """Planning time (search + smoothing) of the smoothed route at one safety distance, repeated passes."""

    safety_m: float
    clearance_m: float
    median_over_probes: Spread  # one sample per pass: the median over the probes
    probes: int
    narrow: T5Route


def _passage_distance(xy: NDArray[np.float64] | None, centre: tuple[float, float]) -> float | None:
    if xy is None or len(xy) == 0:
        return None
    geom = shapely.Point(xy[0]) if len(xy) == 1 else shapely.LineString(xy)
    return float(shapely.distance(geom, shapely.Point(centre)))


def table5_timing(layout: Layout, safety_m: float, narrow: str, passage_xy: tuple[float, float], *,
                  cell_m: float = 0.30, runs: int = RUNS) -> T5Timing:
    """The smoothed route to every probe at ``cell_m``, ``runs`` passes, planned as the paper plans (to the probe's
    floor position, the goal point; ``firetwin run`` ends at an approach point within the approach radius) with the
    body planner ``firetwin run`` uses: the median over the probes of each pass, and the route to ``narrow`` (its
    planning time from every pass)."""
    from firetwin.config import RunConfig
    from firetwin.stages import endpoints_stage, grid_stage, plan_stage, prepare_body
    from planner.methods import SMOOTHED

    config = RunConfig(cell_m=cell_m, safety_m=safety_m)
    grid = grid_stage(layout, config).grid
    prepared = prepare_body(layout, grid, config)  # the body grids, once for every route and pass
    ends = {}
    for address in sorted(layout.probes):
        try:
            ends[address] = endpoints_stage(layout, grid, replace(config, probe=address))
        except (planner.PlanningError, ValueError):
            continue
    medians, narrow_times = [], []
    narrow_plan: planner.PlanResult | None = None
    for _ in range(max(1, runs)):
        times = []
        for address, end in ends.items():
            try:
                plan = plan_stage(grid, end.start_xy, end.goal_xy, replace(config, probe=address), (SMOOTHED,),
                                  layout=layout, heading_rad=end.heading_rad, prepared=prepared)[SMOOTHED.key]
            except planner.PlanningError:
                continue
            seconds = plan.search_time_s + plan.smooth_time_s
            times.append(seconds)
            if address == narrow:
                narrow_times.append(seconds)
                narrow_plan = plan
        medians.append(statistics.median(times))
    label = f"safety {safety_m * 100:g} cm (grid clearance {grid.clearance_m:.2f} m)"
    if narrow_plan is None:
        route = T5Route(label, grid.clearance_m, None, None, None, None, None, None)
    else:
        xy = np.asarray(narrow_plan.smoothed_xy)
        route = T5Route(label, grid.clearance_m, narrow_plan.smoothed_metrics.length,
                        narrow_plan.smoothed_metrics.inflection_points, narrow_plan.expanded, Spread(tuple(narrow_times)),
                        planner.polyline_clearance(layout.obstacles, xy), _passage_distance(xy, passage_xy), xy)
    return T5Timing(safety_m, grid.clearance_m, Spread(tuple(medians)), len(ends), route)


def table5_point_robot(layout: Layout, narrow: str, passage_xy: tuple[float, float], *, cell_m: float = 0.30,
                       runs: int = RUNS) -> T5Route:
    """The paper's figure 11(a) route: no body inflation (grid clearance 0, a point robot), dock to ``narrow``,
    improved eight-way A* + inflection-first smoothing."""
    grid = planner.OccupancyGrid.from_layout(layout, cell_m, clearance_m=0.0)
    dock = tuple(layout.docks[sorted(layout.docks)[0]][:2])
    goal = tuple(layout.probes[narrow])
    label = "no body inflation (grid clearance 0: the paper's figure 11(a))"
    try:
        plan = planner.plan(grid, dock, goal, snap=True)
    except planner.PlanningError:
        return T5Route(label, 0.0, None, None, None, None, None, None)
    samples = []
    for _ in range(max(1, runs)):
        again = planner.plan(grid, dock, goal, snap=True)
        samples.append(again.search_time_s + again.smooth_time_s)
    xy = np.asarray(plan.smoothed_xy)
    return T5Route(label, 0.0, plan.smoothed_metrics.length, plan.smoothed_metrics.inflection_points, plan.expanded,
                   Spread(tuple(samples)), planner.polyline_clearance(layout.obstacles, xy),
                   _passage_distance(xy, passage_xy), xy)


# ---------------------------------------------------------------------------------------------------- table 6
def table6_timing(layout: Layout, cells_m: Sequence[float], safety_m: float, runs: int = RUNS,
                  rasterisation: str = "conservative") -> list[dict[str, Any]]:
    """Planning time (search + smoothing of the smoothed method, ``runs`` runs) per cell size, dock to the default
    probe, and the grid build time."""
    from firetwin.config import RunConfig
    from firetwin.stages import endpoints_stage, grid_stage, plan_stage
    from planner.methods import SMOOTHED

    base = RunConfig(safety_m=safety_m, rasterisation=rasterisation)
    out = []
    for cell in cells_m:
        config = replace(base, cell_m=cell)
        built = grid_stage(layout, config)
        row: dict[str, Any] = {"cell_m": cell, "rows": built.grid.shape[0], "cols": built.grid.shape[1],
                               "grid_s": built.time_s, "clearance_m": built.grid.clearance_m,
                               "guaranteed_m": built.grid.guaranteed_clearance_m}
        try:
            ends = endpoints_stage(layout, built.grid, config)

            def once() -> planner.PlanResult:
                return plan_stage(built.grid, ends.start_xy, ends.goal_xy, config, (SMOOTHED,))[SMOOTHED.key]

            plan = once()
            times = []
            for _ in range(runs):
                p = once()
                times.append(p.search_time_s + p.smooth_time_s)
            row.update(time=Spread(tuple(times)), expanded=plan.expanded, goal=ends.goal_label,
                       length_m=plan.smoothed_metrics.length)
        except planner.PlanningError as error:
            row.update(time=None, error=" ".join(str(error).split()))
        out.append(row)
    return out


# ---------------------------------------------------------------------------------------------------- figures
def grid_svg(blocked: NDArray[np.bool_], paths: Sequence[tuple[str, str, NDArray[np.float64]]], *, title: str,
             px: int = 18, flip: bool = False, marks: Sequence[tuple[float, float]] = ()) -> str:
    """A small map: blocked cells grey, each path a polyline through (x, y) = (col + 0.5, row + 0.5) cell units.

    ``flip`` draws row 0 at the bottom (maps whose row index is y up).
    """
    rows, cols = blocked.shape
    legend_h = 16 * len(paths) + 22
    w, h = max(cols * px + 2, 8 * len(title) + 10), rows * px + legend_h

    def Y(row_units: float) -> float:
        return legend_h + ((rows - row_units) if flip else row_units) * px

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" '
           f'font-family="sans-serif">', f'<rect width="{w}" height="{h}" fill="#fff"/>',
           f'<text x="2" y="13" font-size="12" font-weight="bold">{title}</text>',
           f'<rect x="1" y="{legend_h}" width="{cols * px}" height="{rows * px}" fill="#fafafa" stroke="#999"/>']
    for r, c in zip(*np.nonzero(blocked)):
        y = Y(r + 1) if flip else Y(r)
        out.append(f'<rect x="{1 + c * px}" y="{y:.1f}" width="{px}" height="{px}" fill="#555"/>')
    for i, (name, colour, xy) in enumerate(paths):
        pts = " ".join(f"{1 + x * px:.1f},{Y(y):.1f}" for x, y in np.asarray(xy))
        out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="2.2" stroke-opacity="0.85"/>')
        out.append(f'<line x1="4" y1="{26 + 16 * i}" x2="24" y2="{26 + 16 * i}" stroke="{colour}" stroke-width="3"/>'
                   f'<text x="30" y="{30 + 16 * i}" font-size="11">{name}</text>')
    for x, y in marks:
        out.append(f'<circle cx="{1 + x * px:.1f}" cy="{Y(y):.1f}" r="{px * 0.45:.1f}" fill="none" stroke="#d62728" '
                   f'stroke-width="2"/>')
    out.append("</svg>")
    return "".join(out) + "\n"


def _cells_xy(cells: NDArray[np.int64]) -> NDArray[np.float64]:
    """(row, col) cells -> (x, y) = (col + 0.5, row + 0.5) drawing units."""
    arr = np.asarray(cells, dtype=float)
    return np.stack([arr[:, 1] + 0.5, arr[:, 0] + 0.5], axis=1)




# ---------------------------------------------------------------------------------------------------- sentences
# Each *_text function turns measured values into the page's sentences; every direction it states is computed here
# (tests/benchmarks/test_paper_tables.py flips the data and checks that the sentence flips).

def _verdict(agrees: bool) -> str:
    return "**Agrees:**" if agrees else "**Differs:**"


#: a paired direction (this many of n probes one way) is only claimed when a two-sided sign test gives p below this
SIGN_TEST_P = 0.05


def sign_test_p(wins: int, losses: int) -> float:
    """Two-sided exact sign test (scipy's binomial test at p = 1/2): the chance of a split at least this uneven
    when either way is equally likely; 1 without pairs."""
    from scipy.stats import binomtest

    return float(binomtest(wins, wins + losses).pvalue) if wins + losses else 1.0


def _paired_verdict(wins: int, losses: int) -> str:
    """Agrees (wins clearly more), Differs (losses clearly more) or no clear direction, by :func:`sign_test_p`."""
    if sign_test_p(wins, losses) >= SIGN_TEST_P:
        return "**No clear direction:**"
    return _verdict(wins > losses)


def _time_direction_text(new: Spread, old: Spread, *, scale: float, unit: str, what: str) -> str:
    """``what`` (new against old) as a direction when the run-to-run ranges do not overlap, else as noise."""
    d = direction(new, old)
    spread = f"{new.text(scale)} against {old.text(scale)} {unit}, median (range) of {len(new.samples)} runs"
    if d == 0:
        return f"{what}: the ranges overlap ({spread}), so no direction is claimed (run-to-run noise)"
    return f"{what} {'rises' if d > 0 else 'falls'} ({_pct(new.median, old.median)}; {spread}, ranges apart)"


def t1_text(four: T1Row, eight: T1Row, safe: T1Row, cells: int) -> str:
    """Table 1: shortest path, corner cuts, the paper's -12.53 % length and -46.9 % time claims, the work done."""
    shortest = eight.length_cells < min(four.length_cells, safe.length_cells) - 1e-9
    paper_len = round(PAPER_T1[1][1], 2) == round(eight.length_cells, 2)
    parts = [
        f"{_verdict(shortest)} the conventional eight-way path is {'the' if shortest else 'not the'} shortest "
        f"({eight.length_cells:.2f} cells{', the paper' + chr(39) + 's 22.14 exactly' if paper_len else ''})"
        + (f" and it cuts {eight.corner_cuts} blocked corner(s): it squeezes diagonally between cells that touch at "
           "a vertex, which a robot cannot do." if eight.corner_cuts else " and it cuts no blocked corner on this map.")
    ]
    change = _change_pct(safe.length_cells, four.length_cells)
    parts.append(
        f"{_verdict(change < 0)} the improved eight-way A* (a diagonal step needs both orthogonal neighbours free) cuts "
        f"{safe.corner_cuts} and is {abs(change):.1f} % {'shorter' if change < 0 else 'longer'} than four-way "
        f"({safe.length_cells:.2f} against {four.length_cells:.2f} cells); the paper's text gives "
        f"{PAPER_T1_IMPROVED_LENGTH_PCT:+.2f} %, an improved row of about "
        f"{PAPER_T1[0][1] * (1 + PAPER_T1_IMPROVED_LENGTH_PCT / 100):.2f} cells (its table 2 starts from another "
        f"improved route, 23.31 cells, which would be {_change_pct(23.31, PAPER_T1[0][1]):+.2f} %).")
    d = direction(safe.time, four.time)
    if d == 0:
        time_part = ("**Not measurable here:** the paper's other table-1 claim, the improved search's operation "
                     f"time {PAPER_T1_IMPROVED_TIME_PCT:+.1f} % against four-way: our two times overlap in their "
                     f"run-to-run ranges ({safe.time.text(1e6)} against {four.time.text(1e6)} µs), so no direction.")
    else:
        time_part = (f"{_verdict(d < 0)} the paper's other table-1 claim, the improved search's operation time "
                     f"{PAPER_T1_IMPROVED_TIME_PCT:+.1f} % against four-way: ours is "
                     f"{_pct(safe.time.median, four.time.median)} ({safe.time.text(1e6)} against "
                     f"{four.time.text(1e6)} µs, ranges apart).")
    parts.append(time_part + f" Our times are a compiled A* on {cells} cells, the paper's "
                 f"{PAPER_T1[0][2]:.4f} and {PAPER_T1[1][2]:.4f} s (MATLAB).")
    work = {"four-way": four.expanded, "conventional eight-way": eight.expanded, "improved eight-way": safe.expanded}
    most = max(work, key=lambda k: work[k])
    parts.append(
        "At this size a call costs mostly its fixed overhead, so the expanded cells are the better measure of the "
        f"work: {four.expanded} / {eight.expanded} / {safe.expanded} (4-way / 8-way / improved). "
        + ("**Agrees:** four-way does the most work, the paper's ranking."
           if most == "four-way" else
           f"**Differs:** the {most} search does the most work here, not four-way (the paper's ranking)"
           + (": the anti-diagonal walls that the conventional eight-way slips through make it search around them."
              if most == "improved eight-way" and safe.expanded > eight.expanded else "."))
    )
    return " ".join(parts)


def t2_text(raw: T2Row, alln: T2Row, infl: T2Row) -> str:
    """Table 2 on the small map: length and turns removed, LOS checks of the two smoothers."""
    change = _change_pct(infl.length_cells, raw.length_cells)
    fewer = infl.inflections < raw.inflections
    most = fewer and infl.inflections * 2 <= raw.inflections
    text = (f"{_verdict(change < 0 and fewer)} smoothing {'shortens' if change < 0 else 'does not shorten'} the path "
            f"({change:+.1f} %; the paper -7.85 %) and {'removes most' if most else 'removes' if fewer else 'keeps'} "
            f"turns ({raw.inflections} -> {infl.inflections} inflection points, {raw.turn_deg:.1f} -> "
            f"{infl.turn_deg:.1f} deg; the paper 7 -> 2, 360 -> 90 deg). ")
    text += ("Both smoothers give the same path here. " if math.isclose(alln.length_cells, infl.length_cells) else
             f"The all-nodes baseline ends at {alln.length_cells:.4f} cells. ")
    saving = _change_pct(infl.los_checks, alln.los_checks) if alln.los_checks else 0.0
    if saving <= -25:
        text += (f"**Agrees:** the paper's speed argument: inflection-first needed {infl.los_checks} line-of-sight "
                 f"checks and the all-nodes baseline {alln.los_checks} ({saving:+.1f} %).")
    elif saving < 0:
        text += (f"**Differs in degree:** the paper's speed argument. Inflection-first needed {infl.los_checks} "
                 f"line-of-sight checks and the all-nodes baseline {alln.los_checks} ({saving:+.1f} %): on a short "
                 "path with turns every few cells, skipping the straight nodes saves little, and each blocked "
                 "inflection point is followed by a node-by-node walk back.")
    else:
        text += (f"**Differs:** the paper's speed argument. Inflection-first needed {infl.los_checks} line-of-sight "
                 f"checks and the all-nodes baseline {alln.los_checks} ({saving:+.1f} %): no saving on this path.")
    return text


def t2_scale_text(rows: Sequence[SmoothingScale], small_saving_pct: float) -> str:
    """Table 2 at warehouse scale: does the inflection-first order save checks on long routes?"""
    savings = [_change_pct(s.los_inflection, s.los_all_nodes) for s in rows if s.los_all_nodes]
    if not savings:
        return ""
    text = ("**Agrees:** on long aisles the inflection-first order saves checks"
            if max(savings) < 0 else "**Differs:** on long aisles the inflection-first order does not save checks")
    text += f" ({', '.join(f'{v:+.1f} %' for v in savings)} at {', '.join(f'{s.cell_m * 100:g} cm' for s in rows)}"
    if max(savings) < 0:
        text += (", more than on the small map, " if max(savings) < small_saving_pct else ", ") + "the paper's argument)"
    else:
        text += ")"
    per_route = "; ".join(
        f"{s.cell_m * 100:g} cm: all-nodes {s.time_all_nodes_s / s.routes * 1e3:.3f} ms, inflection-first "
        f"{s.time_inflection_s / s.routes * 1e3:.3f} ms, the search {s.search_s / s.routes * 1e3:.2f} ms"
        for s in rows if s.routes)
    return (text + ". In time, per route (means of per-route medians of 3 runs): " + per_route
            + "; the smoothing time is not compared further here (single medians, no range).")


def _split_text(what: str, cross: float, raw: float, smooth: float, digits: int = 0) -> str:
    """Where a difference between [29] and our smoothed route comes from: the inflation method's raw route (search,
    move set) and then the smoother, each step with its own sign."""
    def step(a: float, b: float) -> str:
        return "no change" if math.isclose(a, b) else f"{b - a:+.{digits}f}"

    return (f"[29] -> our raw route {cross:.{digits}f} -> {raw:.{digits}f} {what} ({step(cross, raw)}: the search "
            f"and the way the safety is applied), then the smoother -> {smooth:.{digits}f} ({step(raw, smooth)})")


def t3_text(cross: T3Row, infl_raw: T3Row, infl_smooth: T3Row, cell_m: float,
            tol_cells: float = T3_CLEARANCE_TOL_CELLS) -> str:
    """Table 3: visited cells, inflection points, length like for like ([29] against the paper's smoothed method)
    and the clearance argument, decided with a tolerance of ``tol_cells`` cells."""
    fewer = infl_raw.visited < cross.visited
    text = (("**Agrees:** the inflation method visits fewer cells" if fewer else
             "**Differs:** the inflation method does not visit fewer cells here")
            + f" ({infl_raw.visited} vs {cross.visited}, {_pct(infl_raw.visited, cross.visited)}; the paper "
            f"{_pct(3739, 7957)}): both search the feasible cells with the same heuristic, so the visited count "
            "follows the move set, not the way the safety distance is applied. ")
    text += (f"{_verdict(infl_smooth.inflections < cross.inflections)} with smoothing the inflation method has "
             f"{infl_smooth.inflections} inflection points against {cross.inflections} (the paper 10 vs 18): "
             + _split_text("inflection points", cross.inflections, infl_raw.inflections, infl_smooth.inflections)
             + ". ")
    ours = _change_pct(cross.length_cells, infl_smooth.length_cells)
    paper = _change_pct(PAPER_T3[0][1], PAPER_T3[1][1])
    text += (f"{_verdict((ours > 0) == (paper > 0))} path length, like for like (the paper's 169.81 row is its "
             f"smoothed method): [29] is {ours:+.1f} % {'longer' if ours > 0 else 'shorter'} than our smoothed route "
             f"({cross.length_cells:.2f} against {infl_smooth.length_cells:.2f} cells; the paper {paper:+.1f} %). "
             f"Against our raw inflated route it is {_pct(cross.length_cells, infl_raw.length_cells)} (with these "
             "costs a two-cell jump costs the same as two single steps, so the cross search's optimum is the 8-way "
             "optimum on its feasible cells): "
             + _split_text("cells of length", cross.length_cells, infl_raw.length_cells, infl_smooth.length_cells,
                           digits=2) + ". ")
    tol_m = tol_cells * cell_m
    diff = cross.min_clearance_m - infl_raw.min_clearance_m
    diag = math.sqrt(0.5)
    text += ("The clearance: the cross check guarantees arm + 0.5 cells along the axes but only "
             f"{diag:.2f} cell ({diag * cell_m:.2f} m at {cell_m * 100:g} cm) past a diagonal corner, where inflation "
             "guarantees its radius in every direction; that anisotropy is the paper's argument for inflating "
             "instead. Measured exactly on these routes (tolerance "
             f"{tol_cells:g} cell = {tol_m:.3f} m): {cross.min_clearance_m:.3f} m (cross) against "
             f"{infl_raw.min_clearance_m:.3f} m (inflation), ")
    if diff < -tol_m:
        text += (f"the cross route comes {-diff:.3f} m closer, beyond the tolerance: **agrees**, the anisotropy shows "
                 "on this route.")
    elif diff > tol_m:
        text += (f"the cross route keeps {diff:.3f} m more, beyond the tolerance: **differs**, the anisotropy costs "
                 "no clearance on this route.")
    else:
        text += (f"a difference of {diff:+.3f} m, within the tolerance: **not shown** by this route; the argument "
                 "rests on the guarantee above, not on this measurement.")
    return text


def t4_text(rows: Sequence[T4Row]) -> str:
    """Table 4: length against safety, the no-path limit, the paper's 0.6-cell headline, visited cells and times."""
    ok = [r for r in rows if r.length_cells is not None]
    none = [r for r in rows if r.length_cells is None]
    longer = all(a.length_cells <= b.length_cells + 1e-9 for a, b in zip(ok, ok[1:]))  # type: ignore[operator]
    text = (f"{_verdict(longer)} the path gets {'longer' if longer else 'not monotonically longer'} as the safety "
            f"distance grows (" + " -> ".join(f"{r.length_cells:.2f}" for r in ok) + " cells; the paper 37.17 -> "
            "37.62 -> 39.98)")
    if none:
        limit = none[0]
        text += (f" and at {limit.safety_cells:g} cells there is no path (the largest safety that connects: "
                 f"{limit.max_safety_cells:.2f} cells; the paper: no path at 2.0)" if limit.max_safety_cells is not None
                 else f" and at {limit.safety_cells:g} cells there is no path")
    text += ". "
    by = {r.safety_cells: r for r in ok}
    if 0.0 in by and 0.6 in by:
        a, b = by[0.0], by[0.6]
        assert a.inflections is not None and b.inflections is not None
        ours = _change_pct(b.inflections, a.inflections) if a.inflections else float("inf") if b.inflections else 0.0
        text += (f"{_verdict(b.inflections < a.inflections)} the paper's headline for 0.6 cell of safety: inflection "
                 f"points {_pct(2, 4)} (4 -> 2); ours {a.inflections} -> {b.inflections}"
                 + (f" ({ours:+.0f} %)" if math.isfinite(ours) else "") + ". ")
        assert a.visited is not None and b.visited is not None
        text += (f"{_verdict(b.visited < a.visited)} its visited cells {_pct(135, 361)} (361 -> 135); ours "
                 f"{a.visited} -> {b.visited} ({_pct(b.visited, a.visited)}). ")
    visited = [r.visited for r in ok]
    rising = all(x <= y for x, y in zip(visited, visited[1:]))  # type: ignore[operator]
    falling = all(x >= y for x, y in zip(visited, visited[1:]))  # type: ignore[operator]
    trend = (" stays the same" if rising and falling else " grows with safety, as the search is forced around" if rising
             else " falls with safety, as the paper's does" if falling else " neither only grows nor only falls")
    text += ("Over all rows the visited count " + " -> ".join(str(v) for v in visited) + trend
             + " (the paper: it falls, 361 -> 135 -> 135). ")
    timed = [r for r in ok if r.time is not None]
    steps = []
    for a, b in zip(timed, timed[1:]):
        assert a.time is not None and b.time is not None
        steps.append(_time_direction_text(b.time, a.time, scale=1e6, unit="µs",
                                          what=f"from {a.safety_cells:g} to {b.safety_cells:g} cell the planning time"))
    if steps:
        text += ("Times (the paper: 0.4424 -> 0.2749 -> 0.2272 s, falling): " + "; ".join(steps) + ".")
    return text


@dataclass(frozen=True, slots=True)
class Medians:
    """Medians over the probes of one (cell, safety, method) of the sweep (see ``reports.sweep.summarise``)."""

    length_m: float
    inflections: float
    visited: float


def t5_text(s0: Medians, s15: Medians, t0: T5Timing, t15: T5Timing, n_probes: int) -> str:
    """Table 5 over all probes: length, turns, visited cells and planning time, safety 0 -> 15 cm."""
    longer = s15.length_m > s0.length_m
    text = (f"Over all {n_probes} probes at 30 cm (medians, smoothed route), safety 0 -> 15 cm: "
            f"{_verdict(longer)} the length {'grows' if longer else 'does not grow'} ({s0.length_m:.2f} -> "
            f"{s15.length_m:.2f} m, {_pct(s15.length_m, s0.length_m)}; the paper {_pct(205.5228, 194.445)}). ")
    fewer_turns = s15.inflections < s0.inflections
    verb = "fall" if fewer_turns else "rise" if s15.inflections > s0.inflections else "stay"
    text += (f"{_verdict(fewer_turns)} the inflection points {verb} ({s0.inflections:.1f} -> {s15.inflections:.1f}; "
             "the paper 7 -> 4, fewer with safety, its main argument). ")
    fewer = s15.visited < s0.visited
    text += (("**Agrees:** it visits fewer cells" if fewer else "**Differs:** the search does not visit fewer cells")
             + f" ({s0.visited:.0f} -> {s15.visited:.0f}; the paper 7807 -> 6034)"
             + ("" if fewer else ": inflation removes cells from the floor, but the search visits what lies between "
                "start and goal, and a detour can visit more") + ". ")
    d = direction(t15.median_over_probes, t0.median_over_probes)
    what = (f"against the paper's {_pct(0.2711, 0.4976)} (from its table, 0.4976 -> 0.2711 s; its text says "
            "-44.91 %), our planning time (median over the probes, one sample per pass)")
    timing = _time_direction_text(t15.median_over_probes, t0.median_over_probes, scale=1e3, unit="ms", what=what)
    text += ("**Noise:** " if d == 0 else _verdict(d < 0) + " ") + timing[0].upper() + timing[1:] + "."
    return text


def t5_passage_text(point: T5Route, body0: T5Route, body15: T5Route, *, narrow: str, width_m: float,
                    half_width_m: float) -> str:
    """Table 5's figure-11 effect: the route through the narrow passage without inflation, and with the body."""
    def passes(r: T5Route) -> bool:
        return r.passage_m is not None and r.passage_m < width_m / 2

    text = (f"The paper's fewer turns with safety (7 -> 4) is its figure-11 route: without inflation it passes a "
            f"narrow section \"only 2 grids, 60 cm\" wide, with safety it takes a longer way. {narrow}, the probe "
            f"behind the drawing's {width_m * 100:.0f} cm passage, is our analogue (rows above). ")
    if point.length_m is None:
        return text + "Without inflation our grid finds no route to it."
    text += (f"Without inflation (a point robot, as the paper planned) our route "
             f"{'passes' if passes(point) else 'does not pass'} the passage ({point.length_m:.2f} m, "
             f"{point.inflections} inflection points)")
    if point.min_clearance_m is not None:
        text += (f"; its minimum clearance, {point.min_clearance_m:.3f} m, is "
                 + (f"less than the body's half width ({half_width_m:.2f} m): the robot cannot drive it (the paper: "
                    "\"very difficult to pass or even unable to pass\")" if point.min_clearance_m < half_width_m else
                    f"at least the body's half width ({half_width_m:.2f} m)"))
    text += ". "
    if body15.length_m is not None and point.length_m is not None:
        fewer = body15.inflections is not None and point.inflections is not None and body15.inflections < point.inflections
        text += (f"Against it, the body at safety 15 cm {'passes' if passes(body15) else 'takes the detour'} "
                 f"({point.length_m:.2f} -> {body15.length_m:.2f} m, {_pct(body15.length_m, point.length_m)}), "
                 f"inflection points {point.inflections} -> {body15.inflections}: {_verdict(fewer)} "
                 + ("fewer turns with safety, the paper's effect. " if fewer else "not fewer turns with safety. "))
        if point.visited is not None and body15.visited is not None:
            fewer_cells = body15.visited < point.visited
            text += (f"{_verdict(fewer_cells)} the paper's fewer visited cells with safety (7807 -> 6034, "
                     f"{_pct(6034, 7807)}): ours {point.visited} -> {body15.visited} "
                     f"({_pct(body15.visited, point.visited)}). ")
        if point.time is not None and body15.time is not None:
            text += (_time_direction_text(body15.time, point.time, scale=1e3, unit="ms",
                                          what="Like for like, the planning time without inflation -> safety 15 cm")
                     + " (the paper's table: 0.4976 -> 0.2711 s, falling). ")
    if body0.length_m is not None:
        text += (f"With the body inflation Firetwin always plans with (grid clearance {body0.clearance_m:.2f} m at "
                 f"safety 0), the route {'passes' if passes(body0) else 'cannot pass'} the passage"
                 + (f" ({width_m:.2f} m < 2 x {body0.clearance_m:.2f} m)" if width_m < 2 * body0.clearance_m and
                    not passes(body0) else "") + ".")
    return text


def t6_text(timed: Sequence[dict[str, Any]]) -> str:
    """Table 6: how planning time grows with the cell count, ours against the paper's, with the timing ranges."""
    if len(timed) < 2:
        return ""
    first, last = timed[0], timed[-1]
    cells_ratio = (last["rows"] * last["cols"]) / (first["rows"] * first["cols"])
    lo, hi = ratio_range(last["time"], first["time"])
    ratio = last["time"].median / first["time"].median
    c0, c1 = round(first["cell_m"] * 100, 6), round(last["cell_m"] * 100, 6)
    paper_by_cell = {round(cell, 6): (n, t) for n, cell, _, t in PAPER_T6}
    (n0, p0), (n1, p1) = paper_by_cell[c0], paper_by_cell[c1]
    paper_cells, paper_time = (n1 / n0) ** 2, p1 / p0
    grows = lo > 1
    text = (f"{_verdict(grows)} planning time {'grows' if grows else 'does not clearly grow'} with the cell count: "
            f"{c0:g} -> {c1:g} cm is {cells_ratio:.0f}x the cells and {ratio:.0f}x our median time (the runs' "
            f"ranges allow {lo:.0f}x-{hi:.0f}x). ")
    if lo > cells_ratio:
        ours = f"faster than linear ({lo / cells_ratio:.1f}x-{hi / cells_ratio:.1f}x the cells' ratio)"
    elif hi < cells_ratio:
        ours = f"slower than linear ({lo / cells_ratio:.1f}x-{hi / cells_ratio:.1f}x the cells' ratio)"
    else:
        ours = (f"in proportion to the cells within the run-to-run range ({lo / cells_ratio:.1f}x-"
                f"{hi / cells_ratio:.1f}x the cells' ratio), so neither faster nor slower than linear is claimed")
    text += (f"Ours grows {ours}; the paper's over the same range: {paper_cells:.0f}x the cells and "
             f"{paper_time:.0f}x its time ({paper_time / paper_cells:.1f}x the cells' ratio, "
             f"{'faster' if paper_time > paper_cells else 'slower'} than linear). ")
    if paper_time > hi:
        text += "The paper's time grows faster than ours. "
    elif paper_time < lo:
        text += "Ours grows faster than the paper's. "
    else:
        text += "Within our range, the paper's growth and ours are not told apart. "
    ten = next((r for r in timed if math.isclose(r["cell_m"], 0.10)), None)
    if ten is not None:
        text += (f"At 10 cm, Firetwin's default cell, planning takes {ten['time'].text(1e3)} ms here against the "
                 "paper's 8.18 s: the resolution the paper had to trade away (\"the grid size is determined by the "
                 "path planning time\") is no constraint here.")
    return text


@dataclass(frozen=True, slots=True)
class TwinSet:
    """The driven routes of one (safety, method): response times by goal, clearance and contacts."""

    safety_m: float
    method: str
    planned: int
    times: dict[str, float]
    lengths: dict[str, float]
    min_clearance_m: float | None
    contact_runs: int
    contact_events: int


def twin_text(raw15: TwinSet, smooth15: TwinSet, smooth0: TwinSet) -> list[str]:
    """The twin's bullets: smoothed against raw at 15 cm, and the smoothed route at 15 cm against 0."""
    out = []
    common = sorted(g for g in raw15.times if g in smooth15.times)
    if common:
        faster = sum(1 for g in common if smooth15.times[g] < raw15.times[g])
        slower = sum(1 for g in common if smooth15.times[g] > raw15.times[g])
        saving = statistics.median((raw15.times[g] - smooth15.times[g]) / raw15.times[g] * 100 for g in common)
        out.append(f"{_paired_verdict(faster, slower)} the paper's claim that fewer turns make the robot "
                   f"faster: at safety {smooth15.safety_m * 100:g} cm the smoothed route is faster than the raw one for "
                   f"{faster} of {len(common)} probes (sign test p = {sign_test_p(faster, slower):.2g}), "
                   f"median saving {saving:.1f} % of the raw route's response time.")
    both = sorted(g for g in smooth0.times if g in smooth15.times)
    if both:
        change = {g: _change_pct(smooth15.times[g], smooth0.times[g]) for g in both}
        quicker = sum(1 for c in change.values() if c < 0)
        worst = max(both, key=lambda g: change[g])
        detour = smooth15.lengths[worst] > 1.2 * smooth0.lengths[worst]
        slower = sum(1 for c in change.values() if c > 0)
        text = (f"{_paired_verdict(quicker, slower)} the paper's claim that the safety distance makes the robot "
                f"faster: the smoothed route at 15 cm against 0 (the {len(both)} probes both reached) is faster for "
                f"{quicker}, slower for {slower} (sign test p = {sign_test_p(quicker, slower):.2g}); median change "
                f"{statistics.median(change.values()):+.1f} %, range {min(change.values()):+.1f} % to "
                f"{max(change.values()):+.1f} %. The largest change is {worst}: {smooth0.lengths[worst]:.1f} m in "
                f"{smooth0.times[worst]:.1f} s at safety 0 against {smooth15.lengths[worst]:.1f} m in "
                f"{smooth15.times[worst]:.1f} s at 15 cm"
                + (" (more than 1.2 times as long: the safety distance closes its short way to the probe's approach "
                   "point, a detour; these routes end at an approach point within the approach radius, table 5's at "
                   "the probe itself). " if detour else
                   " (a route of similar length: the time goes in the twin, at the turns). "))
        text += _safety_benefit_text(smooth0, smooth15)
        out.append(text)
    return out


def _safety_benefit_text(s0: TwinSet, s15: TwinSet) -> str:
    """What the safety distance buys in the twin: fewer contacts, or (when neither touches) more body clearance."""
    if s0.contact_runs > s15.contact_runs:
        return (f"What the safety distance shows here is fewer contacts: {s0.contact_runs} -> {s15.contact_runs} runs "
                "with contact.")
    if s0.contact_runs < s15.contact_runs:
        return (f"The safety distance does not reduce contacts here: {s0.contact_runs} -> {s15.contact_runs} runs "
                "with contact.")
    text = (f"Both safety distances ran with the same number of contacts ({s0.contact_runs} runs)"
            if s0.contact_runs else "Both safety distances ran without contact")
    if s0.min_clearance_m is None or s15.min_clearance_m is None:
        return text + "."
    change = f"{s0.min_clearance_m:.3f} -> {s15.min_clearance_m:.3f} m"
    if s15.min_clearance_m > s0.min_clearance_m:
        return text + f"; the benefit shown is in the minimum body clearance, which rises: {change}."
    return text + f", and the minimum body clearance does not rise either ({change}): no benefit is shown here."


def twin_set(rows: Sequence[Any], safety_m: float, method: str) -> TwinSet:
    """A :class:`TwinSet` from the sweep rows (``reports.sweep.SweepRow``) of one (safety, method)."""
    mine = [r for r in rows if math.isclose(r.safety_m, safety_m) and r.method == method]
    done = [r for r in mine if r.status == "ok" and r.sim_reached and r.sim_time_s is not None]
    clear = [r.sim_min_clearance_m for r in done if r.sim_min_clearance_m is not None]
    return TwinSet(safety_m, method, sum(1 for r in mine if r.status == "ok"),
                   {r.goal: float(r.sim_time_s) for r in done}, {r.goal: float(r.length_m) for r in done},
                   min(clear) if clear else None, sum(1 for r in mine if r.sim_collisions),
                   sum(r.sim_collisions or 0 for r in mine))


# ---------------------------------------------------------------------------------------------------- response
@dataclass(frozen=True, slots=True)
class ResponseRow:
    """One probe of the response-time section: the paper's smoothed route and the timed route in the twin, and the
    physical lower bound from the same start to the same approach point (seconds, metres)."""

    cell_m: float
    probe: str
    length_m: float  # the planned (smoothed) route
    inflections: int
    bound_length_m: float
    bound_s: float
    paper_s: float | None  # None: the twin did not reach the goal
    timed_s: float | None
    timed_estimate_s: float | None
    paper_clearance_m: float | None
    timed_clearance_m: float | None
    paper_collisions: int
    timed_collisions: int


def response_rows(layout: Layout, config: Any, probes: Sequence[str],
                  paper_rows: Sequence[Any] | None = None) -> list[ResponseRow]:
    """Per probe: the route ``firetwin run`` plans (:func:`firetwin.route.build_route`), its ``smoothed`` row in
    the twin (:func:`firetwin.route.drive_route`, the paper-style follower) and its ``timed`` row
    (:func:`firetwin.route.drive_dispatch`: the route ``alarm`` dispatches, its timed route where it has one), and
    the bound of :func:`firetwin.route.bound_of`, as ``run`` and ``alarm`` report it (the exact shortest path from
    the route's first to its last point at clearance ``width / 2 + safety``, rest-to-rest trapezoid at ``v_max`` /
    ``a_max``; inf where the drawing is too large for it or the ends do not connect).

    ``paper_rows``: the sweep rows of the same grid with the smoothed route already driven (the twin section's
    runs): their twin times are used instead of driving the route again (each route is driven once); the route's
    length must agree, or this raises.
    """
    from basis.errors import ConfigError
    from firetwin.route import bound_of, build_route, drive_dispatch, drive_route, endpoint_sources
    from firetwin.stages import endpoints_stage, grid_stage, prepare_body
    from firetwin.sweep import StartFields
    from twin.scene import Scene

    grid = grid_stage(layout, config).grid
    starts = StartFields(grid, config, prepare_body(layout, grid, config), shared=len(probes) > 1)
    driven = {r.goal: r for r in paper_rows or () if r.method == "smoothed" and r.status == "ok"}
    out = []
    with Scene(layout, dt=config.dt) as scene:
        for probe in probes:
            pair = replace(config, probe=probe)
            try:
                ends = endpoints_stage(layout, grid, pair)
                sources = endpoint_sources(ends)
                field, prepared = starts.of(sources)
                route = build_route(layout, grid, pair, sources=sources, probe=ends.probe, field=field,
                                    prepared=prepared, expanded=False).route
            except (planner.PlanningError, ConfigError):
                continue
            if len(route.planned_xy) < 2:
                continue
            if paper_rows is None:
                sim = drive_route(layout, route, pair, scene=scene)
                paper = (sim.time_s if sim.reached else None, sim.min_clearance_m, len(sim.collisions))
            else:
                row = driven[route.goal.label]
                if not math.isclose(row.length_m, route.length_m, rel_tol=1e-9):
                    raise RuntimeError(f"{probe}: the twin section's smoothed route ({row.length_m} m) is not this "
                                       f"route ({route.length_m} m)")
                paper = (row.sim_time_s if row.sim_reached else None, row.sim_min_clearance_m, row.sim_collisions or 0)
            timed = drive_dispatch(layout, route, pair, scene=scene)  # the route alarm dispatches
            length, bound = bound_of(layout, route, pair) or (math.inf, math.inf)  # the bound run and alarm report
            out.append(ResponseRow(config.cell_m, probe, float(route.length_m), int(route.inflection_points),
                                   float(length), float(bound), paper[0], timed.time_s if timed.reached else None,
                                   timed.kinematic_estimate_s, paper[1], timed.min_clearance_m, int(paper[2]),
                                   len(timed.collisions)))
    return out


# ---------------------------------------------------------------------------------------------------- response text
#: issue 19's targets: twin time / bound, median over all probes and worst over routes of LONG_ROUTE_M or more
RESPONSE_MEDIAN_TARGET, RESPONSE_WORST_TARGET, LONG_ROUTE_M = 1.10, 1.25, 5.0
#: a rank correlation is called a relation only beyond this (in either direction)
RHO_CLAIM = 0.3


def spearman(a: Sequence[float], b: Sequence[float]) -> float:
    """Spearman's rank correlation of two equally long samples (ties share their mean rank); nan when either is
    constant or shorter than 3."""
    def ranks(values: Sequence[float]) -> NDArray[np.float64]:
        v = np.asarray(values, dtype=float)
        out = np.empty(len(v))
        out[np.argsort(v, kind="mergesort")] = np.arange(len(v), dtype=float)
        for value in np.unique(v):
            tied = v == value
            out[tied] = out[tied].mean()
        return out

    if len(a) < 3 or len(a) != len(b):
        return math.nan
    ra, rb = ranks(a), ranks(b)
    if ra.std() == 0 or rb.std() == 0:
        return math.nan
    return float(np.corrcoef(ra, rb)[0, 1])


@dataclass(frozen=True, slots=True)
class ResponseStats:
    """One method's time / bound over the probes it reached: median, worst (and where), worst over long routes."""

    reached: int
    median_s: float
    median_ratio: float
    worst_ratio: float
    worst_probe: str
    long_worst_ratio: float | None
    long_worst_probe: str | None
    min_clearance_m: float | None
    collisions: int


def response_stats(rows: Sequence[ResponseRow], key: str) -> ResponseStats | None:
    """:class:`ResponseStats` of ``key`` ("paper" or "timed") over ``rows`` (routes with a finite bound)."""
    done = [(r, getattr(r, f"{key}_s")) for r in rows if getattr(r, f"{key}_s") is not None
            and math.isfinite(r.bound_s) and r.bound_s > 0]
    if not done:
        return None
    ratio = {r.probe: t / r.bound_s for r, t in done}
    worst = max(ratio, key=lambda p: ratio[p])
    long = {r.probe: ratio[r.probe] for r, _ in done if r.bound_length_m >= LONG_ROUTE_M}
    long_worst = max(long, key=lambda p: long[p]) if long else None
    clear = [getattr(r, f"{key}_clearance_m") for r, _ in done if getattr(r, f"{key}_clearance_m") is not None]
    return ResponseStats(len(done), float(statistics.median(t for _, t in done)), float(statistics.median(ratio.values())),
                         ratio[worst], worst, long[long_worst] if long_worst else None, long_worst,
                         min(clear) if clear else None, sum(getattr(r, f"{key}_collisions") for r in rows))


def _target_text(name: str, s: ResponseStats) -> str:
    median_ok = s.median_ratio <= RESPONSE_MEDIAN_TARGET
    text = (f"{name} {'meets' if median_ok else 'misses'} the median target ({s.median_ratio:.3f} "
            f"{'<=' if median_ok else '>'} {RESPONSE_MEDIAN_TARGET:.2f})")
    if s.long_worst_ratio is None:
        return text + f" and has no route of {LONG_ROUTE_M:g} m or more"
    long_ok = s.long_worst_ratio <= RESPONSE_WORST_TARGET
    return text + (f" and {'meets' if long_ok else 'misses'} the worst-case one ({s.long_worst_ratio:.3f} at "
                   f"{s.long_worst_probe})")


def response_text(rows: Sequence[ResponseRow], safety_m: float) -> list[str]:
    """The response section's bullets for one cell size: ours against the paper's, the targets, where the paper's
    time goes, the paper's fewer-turns claim, body clearance and the timed estimate. Every direction is computed."""
    paper, timed = response_stats(rows, "paper"), response_stats(rows, "timed")
    if paper is None or timed is None:
        return ["Too few probes were reached by both routes to compare."]
    both = [r for r in rows if r.paper_s is not None and r.timed_s is not None]
    faster = sum(1 for r in both if r.timed_s < r.paper_s)  # type: ignore[operator]
    saving = statistics.median((r.paper_s - r.timed_s) / r.paper_s * 100 for r in both)  # type: ignore[operator]
    closed = [(r.paper_s - r.timed_s) / (r.paper_s - r.bound_s) * 100 for r in both  # type: ignore[operator]
              if r.paper_s - r.bound_s > 1e-9]  # type: ignore[operator]
    slower = sum(1 for r in both if r.timed_s > r.paper_s)  # type: ignore[operator]
    p_value = sign_test_p(faster, slower)
    word = ("No clear difference" if p_value >= SIGN_TEST_P else "Ours is faster" if faster > slower else
            "Ours is slower")
    out = [f"{word}: the timed route beats the paper's for {faster} of the {len(both)} probes both reached (sign "
           f"test p = {p_value:.2g}; median saving {saving:.1f} % of the paper "
           f"route's time; median {paper.median_s:.1f} -> {timed.median_s:.1f} s). Against the bound the median "
           f"ratio goes {paper.median_ratio:.3f} -> {timed.median_ratio:.3f} and the worst {paper.worst_ratio:.3f} "
           f"({_probe_note(rows, paper.worst_probe)}) -> {timed.worst_ratio:.3f} ("
           + ("the same probe" if timed.worst_probe == paper.worst_probe else _probe_note(rows, timed.worst_probe))
           + ")"
           + (f"; the timed route closes a median {statistics.median(closed):.0f} % of the paper route's gap to the "
              "bound." if closed else ".")]
    out.append(f"Issue 19's targets (twin time / bound <= {RESPONSE_MEDIAN_TARGET:.2f} median over all probes, <= "
               f"{RESPONSE_WORST_TARGET:.2f} worst over the routes whose shortest path is {LONG_ROUTE_M:g} m or more): "
               + _target_text("the timed route", timed) + "; " + _target_text("the paper's route", paper) + ".")
    length_excess = statistics.median(r.length_m / r.bound_length_m for r in rows if r.bound_length_m > 0)
    out.append(f"Where the paper's time goes: its route is a median {length_excess:.3f}x the bound's shortest path "
               f"in length but {paper.median_ratio:.3f}x the bound in time, so "
               + (f"most of the excess ({(paper.median_ratio - length_excess) / (paper.median_ratio - 1) * 100:.0f} "
                  "% of it, from the medians) is not length but driving: its follower stops and rotates in place at the "
                  "sharper turns and accelerates again from rest."
                  if paper.median_ratio - length_excess > length_excess - 1 else
                  "the length accounts for most of the excess.") if paper.median_ratio > 1 else
               f"it is at the bound ({paper.median_ratio:.3f}x).")
    out.append(_turns_text(rows))
    out.append(_clearance_text(paper, timed, safety_m))
    errors = [abs(r.timed_estimate_s / r.timed_s - 1) * 100 for r in rows
              if r.timed_s and r.timed_estimate_s is not None]
    if errors:
        worst = max(errors)
        out.append(f"The timed route's kinematic estimate (what `alarm` and the coverage estimate report) is within "
                   f"{statistics.median(errors):.2f} % of its twin time at the median and {worst:.2f} % at worst "
                   f"({'within' if worst <= 3.0 else 'outside'} issue 19's 3 %).")
    return out


def _probe_note(rows: Sequence[ResponseRow], probe: str) -> str:
    """``"P-036, shortest path 3.1 m"``, with a note when it is below the worst-case target's route length."""
    row = next(r for r in rows if r.probe == probe)
    return f"{probe}, shortest path {row.bound_length_m:.1f} m" + (
        f": under {LONG_ROUTE_M:g} m, where the rotations in place from the dock's heading and to face the probe "
        "weigh most against a bound that has none" if row.bound_length_m < LONG_ROUTE_M else "")


def _turns_text(rows: Sequence[ResponseRow]) -> str:
    """The paper's claim, fewer turns -> faster arrival, against the per-probe data: does the twin time over the
    bound (a ratio: long routes have more turns and more seconds lost on their straights too, so the seconds lost
    would rise with the turns through the length alone) rise with the route's turns, for the paper's follower and
    for the timed route?"""
    done = [r for r in rows if r.paper_s is not None and r.timed_s is not None and math.isfinite(r.bound_s)
            and r.bound_s > 0]
    turns = [float(r.inflections) for r in done]
    rho_p = spearman(turns, [r.paper_s / r.bound_s for r in done])  # type: ignore[operator]
    rho_t = spearman(turns, [r.timed_s / r.bound_s for r in done])  # type: ignore[operator]

    def relation(rho: float) -> str:
        if not math.isfinite(rho):
            return "cannot be related to the number of turns (too few probes, or a constant sample)"
        word = ("rises with" if rho >= RHO_CLAIM else "falls with" if rho <= -RHO_CLAIM else
                "shows no clear relation to")
        return f"{word} the route's number of turns (Spearman rho {rho:+.2f} over {len(done)} probes)"

    verdict = ("**Agrees:**" if rho_p >= RHO_CLAIM else "**Differs:**" if rho_p <= -RHO_CLAIM else "**Not shown:**"
               ) if math.isfinite(rho_p) else "**Not shown:**"
    text = ("The paper's premise is that fewer turns make the robot arrive sooner (sections 1 and 2.3.2: \"the time "
            "spent in path planning can be ignored compared with the time saved by robot turning and fast passing\"; "
            "section 3.2.2: the 7 turns of figure 11(a) \"greatly affect the traveling time\"), but it reports no "
            "travel time: its tables and time figures give planning time only. "
            f"{verdict} with the paper-style follower the twin time over the bound (a ratio, so that the route's "
            f"length does not count) {relation(rho_p)}; |rho| >= {RHO_CLAIM:g} counts as a relation. The timed route "
            f"drives the same polyline, with the same turns, and its ratio {relation(rho_t)}")
    if math.isfinite(rho_p) and rho_p >= RHO_CLAIM and not rho_t >= RHO_CLAIM:  # nan: constant, no relation
        text += (": what a turn costs is how it is driven (a stop and a rotation in place, or an arc at speed), so "
                 "fewer turns is one way to arrive sooner and driving the turns for time another.")
    else:
        text += "."
    return text


def _clearance_text(paper: ResponseStats, timed: ResponseStats, safety_m: float) -> str:
    def one(name: str, s: ResponseStats) -> str:
        if s.min_clearance_m is None:
            return f"{name}: no clearance measured"
        ok = s.min_clearance_m >= safety_m - 1e-3
        return (f"{name} {s.min_clearance_m:.3f} m ({'>=' if ok else 'BELOW'} the safety distance {safety_m:g} m at "
                f"the verdict's 1 mm tolerance), {s.collisions} contact event(s)")

    return "Body clearance, least over all driven routes: " + one("the paper's route", paper) + "; " + one(
        "the timed route", timed) + "."


def ratio_bars_svg(rows: Sequence[ResponseRow], *, title: str, target: float = RESPONSE_MEDIAN_TARGET) -> str:
    """Per-probe bars of twin time / bound for the paper's route and the timed route (1 = the bound)."""
    data = [(r.probe, r.paper_s / r.bound_s if r.paper_s else None, r.timed_s / r.bound_s if r.timed_s else None)
            for r in rows if r.bound_s > 0 and math.isfinite(r.bound_s)]
    top = max([v for _, a, b in data for v in (a, b) if v is not None] + [target])
    top = math.ceil(top * 10) / 10
    left, right, head, foot, bar = 46, 10, 46, 46, 6
    width = left + right + len(data) * (2 * bar + 4)
    height, plot_h = 300, 300 - head - foot

    def Y(v: float) -> float:
        return head + plot_h * (1 - v / top)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" width="{width}" '
           f'height="{height}" font-family="sans-serif" id="response-bars">', f'<rect width="{width}" height="{height}" '
           'fill="#fff"/>', f'<text x="4" y="14" font-size="12" font-weight="bold">{title}</text>']
    for i, (name, colour) in enumerate((("paper: smoothed route, paper-style follower", "#2ca02c"),
                                        ("ours: timed route, TimedFollower", "#9467bd"))):
        out.append(f'<rect x="{8 + 300 * i}" y="22" width="12" height="10" fill="{colour}"/><text x="{24 + 300 * i}" '
                   f'y="31" font-size="11">{name}</text>')
    tick = 0.0
    while tick <= top + 1e-9:
        out.append(f'<line x1="{left}" x2="{width - right}" y1="{Y(tick):.1f}" y2="{Y(tick):.1f}" stroke="#eee"/>'
                   f'<text x="{left - 4}" y="{Y(tick) + 4:.1f}" font-size="10" text-anchor="end">{tick:.1f}</text>')
        tick = round(tick + (0.5 if top > 2.5 else 0.2), 6)
    for i, (probe, a, b) in enumerate(data):
        x = left + 2 + i * (2 * bar + 4)
        for j, (value, colour) in enumerate(((a, "#2ca02c"), (b, "#9467bd"))):
            if value is not None:
                out.append(f'<rect x="{x + j * bar}" y="{Y(value):.1f}" width="{bar}" height="{Y(0) - Y(value):.1f}" '
                           f'fill="{colour}"><title>{probe}: {value:.3f}</title></rect>')
        out.append(f'<text font-size="8" transform="translate({x + bar + 3},{Y(0) + 4:.1f}) rotate(90)">{probe}</text>')
    for value, dash, label in ((1.0, "", "bound"), (target, "5 3", f"target {target:.2f}")):
        out.append(f'<line x1="{left}" x2="{width - right}" y1="{Y(value):.1f}" y2="{Y(value):.1f}" stroke="#d62728" '
                   f'stroke-dasharray="{dash}"/><text x="{width - right - 2}" y="{Y(value) - 3:.1f}" font-size="10" '
                   f'text-anchor="end" fill="#d62728">{label}</text>')
    out.append(f'<text x="12" y="{head + plot_h / 2:.0f}" font-size="11" transform="rotate(-90 12 '
               f'{head + plot_h / 2:.0f})" text-anchor="middle">twin time / lower bound</text></svg>')
    return "".join(out) + "\n"


# ---------------------------------------------------------------------------------------------------- tasks
@functools.cache
def _warehouse() -> Layout:
    """The reference drawing, loaded once per process (a Layout does not pickle, so each worker loads its own)."""
    from firetwin.config import RunConfig
    from firetwin.stages import load_stage

    return load_stage(RunConfig())


def _dock_xy(layout: Layout) -> tuple[float, float]:
    x, y = layout.docks["DOCK-A"][:2]
    return float(x), float(y)


def _far_probe(layout: Layout) -> str:
    dock = _dock_xy(layout)
    return max(sorted(layout.probes), key=lambda k: math.dist(layout.probes[k], dock))


def _passage() -> dict[str, Any]:
    from warehouse_cad.generate import reference_figures

    return dict(reference_figures()["narrow_passage"])


def _small_task(runs: int) -> dict[str, Any]:
    layout = _warehouse()
    gx, gy = layout.probes[_far_probe(layout)][:2]
    return {"t1": table1(runs), "t2": table2(runs), "t4": table4(runs),
            "t3": table3(layout, _dock_xy(layout), (float(gx), float(gy)), cell_m=0.30, arm_cells=1)}


def _scale_task(arg: tuple[float, bool, tuple[str, ...]]) -> dict[str, Any]:
    """Table 2 at warehouse scale on one cell size (one grid for both experiments), and criterion (2) at 10 cm."""
    cell, with_criterion, probes = arg
    layout = _warehouse()
    grid = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=0.45)
    xy = [(float(layout.probes[p][0]), float(layout.probes[p][1])) for p in probes]
    safe = raw_routes(grid, _dock_xy(layout), xy, moves="8-safe")
    out: dict[str, Any] = {"scale": smoothing_at_scale(grid, safe)}
    if with_criterion:
        four = raw_routes(grid, _dock_xy(layout), xy, moves="4")
        out["criterion"] = [("conventional 4-way", criterion_counts(four)), ("improved 8-way", criterion_counts(safe))]
    return out


def _t5_task(arg: tuple[float | None, int]) -> Any:
    safety, runs = arg
    passage = _passage()
    if safety is None:
        return table5_point_robot(_warehouse(), passage["shortcut_probe"], passage["centre"], runs=runs)
    return table5_timing(_warehouse(), safety, passage["shortcut_probe"], passage["centre"], runs=runs)


def _t6_task(runs: int) -> dict[str, Any]:
    layout = _warehouse()
    return {"t6": table6_timing(layout, [c / 100 for _, c, _, _ in PAPER_T6], 0.10, runs),
            "t6c": table6_timing(layout, [0.60], 0.0, runs, rasterisation="centre")}


def _grid_task(task: Any) -> Any:
    from firetwin.sweep import run_grid_task

    return run_grid_task(replace(task, layout=_warehouse()))


def _twin_task(arg: tuple[Any, bool]) -> dict[str, Any]:
    """A twin grid task (:func:`firetwin.sweep.run_grid_task`: plans, drives the driven methods) and, with
    ``response``, the response section's rows of the same probes, reusing its smoothed runs."""
    task, response = arg
    rows = _grid_task(task)
    probes = [p for p in task.probes if p is not None]
    return {"rows": rows, "drive": task.drive,
            "response": response_rows(_warehouse(), task.config, probes, rows) if response else []}


def _response_task(arg: tuple[Any, tuple[str, ...]]) -> dict[str, Any]:
    """The response section's rows at a cell size without twin runs of its own: drives both routes."""
    config, probes = arg
    return {"rows": (), "response": response_rows(_warehouse(), config, probes)}


_TASKS: dict[str, Callable[[Any], Any]] = {"small": _small_task, "scale": _scale_task, "t5": _t5_task,
                                           "t6": _t6_task, "grid": _grid_task, "twin": _twin_task,
                                           "response": _response_task}


def _task(job: tuple[str, Any]) -> tuple[Any, float, float]:
    """One experiment in a worker (module level, for :func:`firetwin.executor.run_tasks`): its result, CPU time
    and wall time (seconds, in the worker)."""
    kind, arg = job
    c0, w0 = time.process_time(), time.perf_counter()
    result = _TASKS[kind](arg)
    return result, time.process_time() - c0, time.perf_counter() - w0


@dataclass
class Results:
    """Everything the page shows, by task name, and the CPU and wall seconds of each task (in its worker)."""

    values: dict[str, Any] = field(default_factory=dict)
    cpu_s: dict[str, float] = field(default_factory=dict)
    wall_s: dict[str, float] = field(default_factory=dict)
    #: wall seconds of the whole pool (start-up of the workers and their imports included)
    pool_wall_s: float = 0.0
    #: the twin claims' sample: every twin_stride-th probe (:func:`twin_sample`)
    twin_stride: int = TWIN_STRIDE


#: estimated CPU seconds per probe of each kind of task (measured: benchmarks/paper_tables.py's stderr timings), for
#: the longest-first order; grid tasks per (cell, driven): plan every method, and drive
_COST_PER_PROBE = {"twin": 0.8, "sweep 0.05": 0.21, "sweep 0.1": 0.08, "response": 0.7, "response task": 2.6}


def twin_sample(probes: Sequence[str], quick: bool, stride: int = TWIN_STRIDE,
                extra: Sequence[str] = ()) -> frozenset[str]:
    """The probes of the twin claims' sample: every ``stride``-th in address order, and ``extra`` (the probe behind
    the drawing's narrow passage, the case of table 5 and figure 11); a quick run's probes are already a sample."""
    ordered = sorted(probes)
    return frozenset(ordered if quick else [*ordered[::stride], *(p for p in extra if p in ordered)])


def _chunks(items: tuple[str, ...], n: int) -> list[tuple[str, ...]]:
    """``n`` interleaved slices (every n-th item: each chunk a spread of the probes, about equal work)."""
    return [part for part in (items[i::n] for i in range(n)) if part]


def _jobs(quick: bool, runs: int, probes: tuple[str, ...], response_cells: Sequence[float] = RESPONSE_CELLS,
          twin_stride: int = TWIN_STRIDE) -> list[tuple[str, tuple[str, Any]]]:
    """The experiments as (name, task), longest first (so that the workers finish together)."""
    from dataclasses import replace as _replace

    from firetwin.config import RunConfig
    from firetwin.sweep import GridTask
    from planner.methods import METHODS

    base = RunConfig()
    keys = tuple(m.key for m in METHODS)
    costed: list[tuple[float, str, tuple[str, Any]]] = []
    twin_cell = 0.10
    sample = twin_sample(probes, quick, twin_stride, (_passage()["shortcut_probe"],))
    for safety, methods, every, sampled in TWIN_SETS:
        response = math.isclose(safety, RESPONSE_SAFETY) and any(math.isclose(c, twin_cell) for c in response_cells)
        config = _replace(base, cell_m=twin_cell, safety_m=safety, simulate=True)
        groups = ((every + sampled, tuple(p for p in probes if p in sample)),
                  (every, tuple(p for p in probes if p not in sample)))
        for g, (drive, group) in enumerate(groups):
            if not drive or not group:
                continue
            per_probe = _COST_PER_PROBE["twin"] * len(drive) + (_COST_PER_PROBE["response"] if response else 0.0)
            n = 1 if quick else max(1, round(per_probe * len(group) / TWIN_CHUNK_COST))
            for i, part in enumerate(_chunks(group, n)):
                costed.append((per_probe * len(part), f"twin {safety} {g}.{i}",
                               ("twin", (GridTask(config, methods, part, True, drive=drive), response))))
    for cell in response_cells:
        if math.isclose(cell, twin_cell):
            continue
        config = _replace(base, cell_m=cell, safety_m=RESPONSE_SAFETY, simulate=True)
        for i, part in enumerate(_chunks(probes, 1 if quick else 4)):
            costed.append((_COST_PER_PROBE["response task"] * len(part), f"response {cell} {i}",
                           ("response", (config, part))))
    for cell in SWEEP_CELLS:
        for safety in SWEEP_SAFETIES:
            if math.isclose(cell, twin_cell) and any(math.isclose(safety, s) and len(m) == len(keys)
                                                     for s, m, _e, _s in TWIN_SETS):
                continue  # the twin tasks plan every method on this grid
            config = _replace(base, cell_m=cell, safety_m=safety, simulate=False)
            per_probe = _COST_PER_PROBE.get(f"sweep {cell:g}", 0.05)
            n = 1 if quick or per_probe * len(probes) < 15 else 2
            for i, part in enumerate(_chunks(probes, n)):
                costed.append((per_probe * len(part), f"sweep {cell} {safety} {i}",
                               ("grid", GridTask(config, keys, part, False))))
    costed += [(1.5, f"t5 {s}", ("t5", (s, runs))) for s in SWEEP_SAFETIES] + [(0.2, "t5 point", ("t5", (None, runs)))]
    costed += [(1.0, "scale 0.05", ("scale", (0.05, False, probes)))] if not quick else []
    costed += [(0.6, "scale 0.1", ("scale", (0.10, True, probes))), (3.0, "t6", ("t6", runs)),
               (2.5, "small", ("small", runs))]
    costed.sort(key=lambda c: -c[0])  # stable: equal costs keep their order
    return [(name, job) for _, name, job in costed]


def run_experiments(*, quick: bool, jobs: int, runs: int, response_cells: Sequence[float] = RESPONSE_CELLS,
                    twin_stride: int = TWIN_STRIDE) -> Results:
    """Every experiment of the page through :func:`firetwin.executor.run_tasks` with ``jobs`` workers."""
    from firetwin.executor import run_tasks

    layout = _warehouse()
    probes = tuple(sorted(layout.probes))
    if quick:
        probes = probes[::14]  # three probes: a smoke test of the page, not its figures
    named = _jobs(quick, runs, probes, response_cells, twin_stride)

    def progress(done: int, total: int) -> None:
        print(f"\rexperiments: {done}/{total}", end="" if done < total else "\n", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    done = run_tasks(_task, [job for _, job in named], jobs=jobs, progress=progress)
    results = Results(pool_wall_s=time.perf_counter() - t0, twin_stride=twin_stride)
    for (name, _job), (value, cpu, wall) in zip(named, done):
        results.values[name] = value
        results.cpu_s[name] = cpu
        results.wall_s[name] = wall
    return results


def grid_rows(res: Results, cell_m: float, safety_m: float) -> tuple[Any, ...]:
    """The sweep rows of one grid, in sweep order (goal by goal, methods in table order), gathered from its chunked
    tasks: the sweep's own (``sweep {cell} {safety} i``) or the twin's (``twin {safety} i``, 10 cm)."""
    rows = []
    for name, value in res.values.items():
        parts = name.split()
        if parts[0] == "sweep" and math.isclose(float(parts[1]), cell_m) and math.isclose(float(parts[2]), safety_m):
            rows += list(value)
        elif (parts[0] == "twin" and math.isclose(cell_m, 0.10) and math.isclose(float(parts[1]), safety_m)
              and len({r.method for r in value["rows"]}) > 1):
            rows += list(value["rows"])
    order = {g: i for i, g in enumerate(sorted({r.goal for r in rows}))}
    return tuple(sorted(rows, key=lambda r: order[r.goal]))  # stable: the methods keep their order


def twin_rows(res: Results) -> list[Any]:
    """The rows of the twin tasks that they drive (a route, or a planning failure of a method they would drive)."""
    from planner.methods import route_method

    return [r for name, value in res.values.items() if name.startswith("twin ") for r in value["rows"]
            if route_method(r.method).driven and (value["drive"] is None or r.method in value["drive"])]


def response_results(res: Results) -> dict[float, list[ResponseRow]]:
    """The response section's rows by cell size, in probe order."""
    out: dict[float, list[ResponseRow]] = {}
    for name, value in res.values.items():
        if name.startswith(("twin ", "response ")):
            for row in value["response"]:
                out.setdefault(row.cell_m, []).append(row)
    return {cell: sorted(rows, key=lambda r: r.probe) for cell, rows in sorted(out.items(), reverse=True)}


#: the page's parts and the tasks each one reads (for the timings on stderr); a task counts for the first that
#: names it
_PARTS = (("tables 1-4 (small maps)", ("small",)), ("table 2 at warehouse scale", ("scale ",)),
          ("table 5 (timings)", ("t5 ",)), ("table 6 (timings)", ("t6",)),
          ("twin 10 cm + response (15 cm)", ("twin 0.15",)), ("twin 10 cm, safety 0", ("twin 0.0",)),
          ("response (other cells)", ("response ",)), ("tables 5/6 sweep", ("sweep ",)))


def timing_lines(res: Results, phases: dict[str, tuple[float, float]]) -> list[str]:
    """Per part of the page: CPU and wall seconds summed over its tasks (in the workers), then the main process's
    phases (wall, CPU) and the pool's wall time."""
    lines = ["timings (s; tasks: CPU / wall summed in the workers, which share the cores):"]
    seen: set[str] = set()
    for part, prefixes in _PARTS:
        names = [n for n in res.cpu_s if n not in seen and n.startswith(prefixes)]
        seen.update(names)
        if names:
            lines.append(f"  {part:32s} CPU {sum(res.cpu_s[n] for n in names):7.1f}  wall "
                         f"{sum(res.wall_s[n] for n in names):7.1f}  ({len(names)} task(s))")
    lines.append(f"  {'all tasks':32s} CPU {sum(res.cpu_s.values()):7.1f}  wall {sum(res.wall_s.values()):7.1f}; the "
                 f"pool ran {res.pool_wall_s:.1f} s wall")
    for phase, (wall, cpu) in phases.items():
        lines.append(f"  main process, {phase:18s} wall {wall:7.1f}  CPU {cpu:7.1f}")
    return lines


# ---------------------------------------------------------------------------------------------------- document
def _f(value: float | int | None, digits: int = 2) -> str:
    if value is None:
        return "–"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.{digits}f}"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


#: the files the generator writes (left out of the "dirty" check: regenerating over them changes no input)
OUTPUTS = ("paper-comparison.md", "table1-map.svg", "table4-map.svg", "table6-time-vs-cells.svg",
           "sweep-time-vs-cells.svg", "twin-response.svg", "response-vs-bound.svg")
#: written only with ``--response-cells`` including 5 cm
OPTIONAL_OUTPUTS = ("response-vs-bound-5cm.svg",)


def revision(root: Path = ROOT, outputs: Sequence[str] = ()) -> str:
    """The commit the page is generated from: ``git rev-parse HEAD``, plus ``(dirty: N changed files)`` when the
    tree has changes other than ``outputs`` (repository paths), or ``no git commit`` outside a git checkout."""
    import subprocess

    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                              check=True).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True, text=True,
                                check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "no git commit (not a git checkout)"
    changed = [line[3:].strip() for line in status.splitlines() if line.strip()]
    changed = [p for p in changed if p not in set(outputs)]
    return f"commit {head}" + (f" (dirty: {len(changed)} changed file(s))" if changed else "")


@dataclass
class Page:
    """The markdown paragraphs and the SVG figures being written."""

    md: list[str] = field(default_factory=list)
    figures: dict[str, str] = field(default_factory=dict)

    def add(self, *paragraphs: str) -> None:
        self.md.extend(p for p in paragraphs if p)


def _intro(page: Page, *, machine: str, runs: int, quick: bool, n_probes: int) -> None:
    page.add("# The paper's six tables, reproduced\n",
             "<!-- GENERATED by `python benchmarks/paper_tables.py --out docs`: do not edit by hand. -->\n")
    page.add(
        "Regenerate this page and its figures with one command: **`python benchmarks/paper_tables.py --out docs`**.\n\n"
        "The paper is *Warehouse-Oriented Optimal Path Planning for Autonomous Mobile Fire-Fighting Robots* "
        "(sections 2.1-2.3, tables 1-6). Its maps and code are not published, so tables 1-4 run on small maps built "
        "in code that reproduce the *situation* of each experiment, and tables 5, 6 and the twin claim run on "
        "Firetwin's reference warehouse (`warehouse_cad/warehouse.dxf`, modelled on the paper's section 3: 44.76 x "
        "40 m, 60 x 200 cm shelves, 150 cm aisles, robot 70 x 60 cm; the paper gives no probe layout, so the "
        f"drawing's {n_probes} probes are Firetwin's own). Every number on this page comes from the run that wrote "
        "it, and every sentence that states a direction is computed from those numbers. Timings: "
        f"**{machine}**, median and (range) of {runs} runs after a warm-up unless said otherwise; a timing direction "
        "(faster, slower) is only claimed when the ranges do not overlap. The paper's timings are MATLAB R2017a on an "
        "unnamed machine, so only ratios and trends compare.\n")
    if quick:
        page.add("> **Quick run** (`--quick`): reduced experiments (fewer probes, fewer repetitions). Run without "
                 "`--quick` for the published figures.\n")


def _table1(page: Page, res: Results) -> None:
    small = res.values["small"]
    t1 = small["t1"]
    blocked1 = parse_map(MAP_T1)
    page.add("## Table 1: four-way, eight-way and improved eight-way A*\n")
    page.add(f"Map: {blocked1.shape[1]} x {blocked1.shape[0]} cells (figure `table1-map.svg`), start (row "
             f"{T1_START[0]}, col {T1_START[1]}), goal (row {T1_GOAL[0]}, col {T1_GOAL[1]}): 18 columns and 10 rows "
             "apart like the paper's example, so the obstacle-free optimum is the paper's 28.00 (4-way) and "
             "22.14 (8-way). The two anti-diagonal walls are made of cells that touch only at their corners. The "
             "paper's table has no improved row; its text gives the improved search against four-way "
             f"({PAPER_T1_IMPROVED_LENGTH_PCT:+.2f} % length, {PAPER_T1_IMPROVED_TIME_PCT:+.1f} % time), and the row "
             "below is derived from those percentages.\n")
    four_p = PAPER_T1[0]
    paper = {"Four-way A*": (_f(four_p[1]), _f(four_p[2], 4)), "Eight-way A* (conventional)": (_f(PAPER_T1[1][1]),
                                                                                              _f(PAPER_T1[1][2], 4)),
             "Improved eight-way A*": (f"≈ {four_p[1] * (1 + PAPER_T1_IMPROVED_LENGTH_PCT / 100):.2f} (text: "
                                       f"{PAPER_T1_IMPROVED_LENGTH_PCT:+.2f} %)",
                                       f"≈ {four_p[2] * (1 + PAPER_T1_IMPROVED_TIME_PCT / 100):.4f} (text: "
                                       f"{PAPER_T1_IMPROVED_TIME_PCT:+.1f} %)")}
    rows = [[r.method, *paper[r.method], _f(r.length_cells), r.time.text(1e6), str(r.expanded), str(r.corner_cuts)]
            for r in t1]
    page.add(_table(["method", "paper length (cells)", "paper time (s)", "our length (cells)", "our time (µs)",
                     "expanded cells", "corner cuts"], rows) + "\n")
    four, eight, safe = t1
    page.add(t1_text(four, eight, safe, blocked1.size) + "\n")
    paths = [(f"{r.method}: {_f(r.length_cells)}", c, _cells_xy(r.cells))
             for r, c in zip(t1, ("#7f7f7f", "#d62728", "#1f77b4"))]
    marks = [(0.5 * (c0 + c1) + 0.5, 0.5 * (r0 + r1) + 0.5)
             for (r0, c0), (r1, c1) in zip(eight.cells[:-1].tolist(), eight.cells[1:].tolist())
             if r0 != r1 and c0 != c1 and (blocked1[r0, c1] or blocked1[r1, c0])]
    page.figures["table1-map.svg"] = grid_svg(blocked1, paths, title="Table 1 map (red circles: corner cuts of the "
                                              "conventional 8-way path)", marks=marks)
    page.add("![table 1 map](table1-map.svg)\n")


def _table2(page: Page, res: Results, n_probes: int) -> None:
    raw2, alln, infl = res.values["small"]["t2"]
    page.add("## Table 2: smoothing (inflection-first Floyd against node-by-node backtracking)\n")
    page.add("The improved eight-way path of the table-1 map, smoothed by our all-nodes Floyd baseline (from the "
             "goal, try every node in turn, keep the last one in line of sight: the node-by-node backtracking of "
             "the paper's refs. [30, 32]) and by the paper's inflection-first Floyd (section 2.2.2). The smoother "
             "of the paper's ref. [25]/[34] is not described enough to implement; its row is the paper's only. "
             "Inflection points use the direction criterion (the heading changes); the paper's criterion (2) is "
             "in its own column.\n")
    rows = [["Paper: " + m, _f(l, 4), str(i), "–", _f(a), "–", "–"] for m, l, i, a in PAPER_T2]
    rows += [[r.method, _f(r.length_cells, 4), str(r.inflections), str(r.inflections_paper), _f(r.turn_deg),
              str(r.los_checks) if r.los_checks else "–", r.time.text(1e6) if r.time else "–"] for r in (raw2, alln, infl)]
    page.add(_table(["method", "length (cells)", "inflection points", "criterion (2) count", "cumulative turn (deg)",
                     "LOS checks", "smoothing time (µs)"], rows) + "\n")
    page.add(t2_text(raw2, alln, infl) + "\n")
    scale = [res.values[k]["scale"] for k in ("scale 0.1", "scale 0.05") if k in res.values]
    rows = [[f"{s.cell_m * 100:g} cm", str(s.routes), str(s.los_all_nodes), str(s.los_inflection),
             _pct(s.los_inflection, s.los_all_nodes), f"{s.time_all_nodes_s * 1e3:.2f}",
             f"{s.time_inflection_s * 1e3:.2f}", f"{s.same_length}/{s.routes}"] for s in scale]
    page.add(f"At warehouse scale (DOCK-A to {n_probes} probes, improved eight-way paths at clearance 0.45 m; sums "
             "over the routes):\n")
    page.add(_table(["cell", "routes", "LOS checks all-nodes", "LOS checks inflection-first", "change",
                     "time all-nodes (ms, sum)", "time inflection-first (ms, sum)", "same length"], rows) + "\n")
    small_saving = _change_pct(infl.los_checks, alln.los_checks) if alln.los_checks else 0.0
    page.add(t2_scale_text(scale, small_saving) + "\n")
    four_cells = res.values["small"]["t1"][0].cells.astype(float)
    four_dir = planner.path_metrics(four_cells).inflection_points
    four_paper = planner.path_metrics(four_cells, criterion="paper").inflection_points
    page.add("### The paper's inflection criterion (2) misses 90-degree turns\n")
    page.add(
        "Criterion (2) calls node n an inflection point when L(n-1, n) != L(n, n+1): an orthogonal step next to a "
        "diagonal one. Two orthogonal (or two diagonal) steps at right angles have equal lengths, so the criterion "
        "does not see a 90-degree turn. The smallest example: (0,0) -> (0,1) -> (1,1) turns 90 degrees and "
        "criterion (2) counts "
        f"{planner.path_metrics([(0, 0), (0, 1), (1, 1)], criterion='paper').inflection_points} "
        "(`planner.path_metrics(..., criterion='paper')`). The four-way path of table 1 turns "
        f"{four_dir} time(s) and criterion (2) counts {four_paper}: every four-way path has zero inflection points "
        "by (2). On the warehouse (10 cm, clearance 0.45 m, DOCK-A to each probe, raw paths, totals):\n")
    rows = [[label, *(str(v) for v in counts)] for label, counts in res.values["scale 0.1"]["criterion"]]
    page.add(_table(["raw path", "routes", "direction changes", "criterion (2) count",
                     "90-degree turns between like steps (missed by (2))"], rows) + "\n")
    missed = sum(c[3] for _, c in res.values["scale 0.1"]["criterion"])
    page.add(("So the paper's criterion misses " + f"{missed} right-angle turns between like steps on these routes"
              if missed else "On these routes the criterion misses no turn")
             + ". Firetwin counts direction changes by default (`criterion='direction'`), in the metrics and in the "
             "smoother; with criterion (2) the inflection-first smoother would treat such a corner as a straight "
             "node and only find it by its node-by-node walk back.\n\n")


def _table3(page: Page, res: Results) -> None:
    t3 = res.values["small"]["t3"]
    far = _far_probe(_warehouse())
    page.add("## Table 3: 12-neighbourhood cross search of [29] against obstacle inflation\n")
    page.add(
        "The paper describes [29] in two sentences: a *search matrix* around each node (cross-shaped or m-shaped) "
        "replaces inflating the obstacles, its size sets the safety distance, and the search uses a "
        "12-neighbourhood. That is not enough to reproduce [29] exactly (the matrix, the move costs and the map of "
        "figure 5(a) are not given), so `planner/cross12.py` implements the reading the text supports and says "
        "where it guesses: moves to every cell within Manhattan distance 2 (8 neighbours + 4 two-cell axial "
        "jumps = 12), a node feasible when it and `arm` cells along each axis are free (checked during the search), "
        f"A* with the octile heuristic. Here: reference warehouse at 30 cm, DOCK-A to {far} (the probe "
        "farthest from the dock), arm 1 cell against inflation by 1 cell (0.30 m) on the same point-robot raster. "
        "The paper's second row is its smoothed method (\"the improved A* smoothing algorithm adopts ... expanding "
        "obstacle boundary\"), so it compares with our last row.\n")
    rows = [["Paper: " + m, _f(l), "–", str(i), str(v), "–"] for m, l, i, v in PAPER_T3]
    rows += [[r.method, _f(r.length_cells), _f(r.length_m), str(r.inflections), str(r.visited), _f(r.min_clearance_m, 3)]
             for r in t3]
    page.add(_table(["method", "length (cells)", "length (m)", "inflection points", "visited cells",
                     "min clearance (m, exact)"], rows) + "\n")
    cross, inflated_raw, inflated_smooth = t3
    page.add(t3_text(cross, inflated_raw, inflated_smooth, cell_m=0.30) + "\n")


def _table4(page: Page, res: Results) -> None:
    t4 = res.values["small"]["t4"]
    page.add("## Table 4: safety distance on a 25 x 25 map\n")
    page.add("Map: `MAP_T4` (figure `table4-map.svg`), cells of 1 m, the paper's cell-centre inflation "
             "(`rasterisation='centre'`: a cell is blocked when its centre is nearer than the safety distance to an "
             "obstacle), improved eight-way A* + inflection-first smoothing, start and goal in the two rooms the "
             "one-cell wall separates (its gaps: 1 cell and 3 cells wide).\n")
    rows = []
    for (sd, pl, pi, pv, pt), r in zip(PAPER_T4, t4):
        ours = ([_f(r.length_cells), str(r.inflections), str(r.visited), r.time.text(1e6) if r.time else "–"]
                if r.length_cells is not None else
                [f"no path (largest safety that connects: {_f(r.max_safety_cells)} cells)", "–", "–", "–"])
        paper = [_f(pl), _f(pi), _f(pv), _f(pt, 4)] if pl is not None else ["no path", "–", "–", "–"]
        rows.append([f"{sd:g} cell" + ("s" if sd != 1 else ""), *paper, *ours])
    page.add(_table(["safety", "paper length (cells)", "paper turns", "paper visited", "paper time (s)",
                     "our length (cells)", "our turns", "our visited", "our time (µs)"], rows) + "\n")
    page.add(t4_text(t4) + "\n")
    ok4 = [r for r in t4 if r.length_cells is not None]
    colours = ("#7f7f7f", "#1f77b4", "#2ca02c")
    page.figures["table4-map.svg"] = grid_svg(
        parse_map(MAP_T4)[::-1], [(f"safety {r.safety_cells:g} cell: {_f(r.length_cells)}", c, r.xy)
                                  for r, c in zip(ok4, colours)],
        title="Table 4 map (" + ", ".join(f"{r.safety_cells:g} cells: no path" for r in t4 if r.length_cells is None)
        + ")", flip=True)
    page.add("![table 4 map](table4-map.svg)\n")


def _sweep_result(res: Results, quick: bool) -> Any:
    """The table 5/6 sweep's rows as a :class:`reports.sweep.SweepResult` (in sweep order)."""
    from firetwin.sweep import machine_description
    from planner.methods import METHODS
    from reports.sweep import SweepResult

    rows = tuple(row for cell in SWEEP_CELLS for safety in SWEEP_SAFETIES for row in grid_rows(res, cell, safety))
    return SweepResult(drawing=str(ROOT / "warehouse_cad" / "warehouse.dxf"), cells_m=SWEEP_CELLS,
                       safeties_m=SWEEP_SAFETIES, methods=tuple(m.key for m in METHODS),
                       goals=tuple(dict.fromkeys(r.goal for r in rows)), rows=rows, simulated=False,
                       jobs="the generator's workers", wall_time_s=0.0, machine=machine_description(),
                       method_labels=tuple((m.key, m.label) for m in METHODS))


def _table5(page: Page, res: Results, swept: Any) -> None:
    from reports.sweep import summarise

    passage = _passage()
    narrow = passage["shortcut_probe"]
    n_goals = len(swept.goals)
    page.add("## Table 5 (the paper's caption says table 6): safety distance on the warehouse\n")
    page.add("**The paper's captions of tables 5 and 6 are swapped**: the table captioned \"path planning time at "
             "different grid resolutions\" (its table 5) holds the safety-distance data of section 3.2.2, and the one "
             "captioned \"effects of different safety distances\" (its table 6) holds planning time against "
             "resolution. This page keeps the paper's numbers with their content.\n")
    page.add(f"Ours: the full sweep `firetwin sweep --cell 60cm,30cm,20cm,10cm,5cm --safety 0,15cm --probes all` "
             f"(5 resolutions x 2 safety distances x 4 methods x {n_goals} probes from DOCK-A = {len(swept.rows)} rows, "
             "no twin), run as the same grid tasks (`firetwin.sweep.run_grid_task`). \"Body width\" in the paper is "
             "its route planned without inflating the obstacles (figure 11(a) passes a 60 cm section, \"exactly the "
             "same as the width of the robot body\"); Firetwin always inflates by the body (the grid's clearance "
             "comes from the robot's footprint and the safety distance, `firetwin.stages.grid_stage`), so the rows "
             "below add the same route without inflation. Planning time = search + smoothing, median (range) of "
             "the passes; lengths in 30 cm cells and in metres.\n")
    point, t0, t15 = res.values["t5 point"], res.values["t5 0.0"], res.values["t5 0.15"]
    rows = [["Paper: " + s, _f(t * 1e3, 1), _f(l, 2), "–", str(i), str(v)] for s, t, l, i, v in PAPER_T5]
    for route in (point, t0.narrow, t15.narrow):
        if route.length_m is None:
            rows.append([f"Ours, {narrow}, {route.label}", "no path", "–", "–", "–", "–"])
        else:
            rows.append([f"Ours, {narrow}, {route.label}", route.time.text(1e3) if route.time else "–",
                         _f(route.length_m / 0.30), _f(route.length_m), str(route.inflections), str(route.visited)])
    page.add(_table(["route", "planning time (ms)", "length (cells)", "length (m)", "inflection points",
                     "visited cells"], rows) + "\n")
    from firetwin.config import RunConfig

    half = RunConfig().robot_width_m / 2
    page.add(t5_passage_text(point, t0.narrow, t15.narrow, narrow=narrow, width_m=passage["width_m"],
                             half_width_m=half) + "\n")
    summary = {(s.cell_m, s.safety_m, s.method): s for s in summarise(swept)}
    s0, s15 = summary.get((0.30, 0.0, "smoothed")), summary.get((0.30, 0.15, "smoothed"))
    if s0 and s15 and s0.length_m and s15.length_m:
        page.add(t5_text(Medians(s0.length_m, s0.inflection_points or 0.0, s0.expanded_cells or 0.0),
                         Medians(s15.length_m, s15.inflection_points or 0.0, s15.expanded_cells or 0.0),
                         t0, t15, n_goals) + "\n")
    missing = [r for r in swept.rows if r.status != "ok"]
    if missing:
        by_grid: dict[tuple[float, float, str], int] = {}
        for r in missing:
            by_grid[(r.cell_m, r.safety_m, r.method)] = by_grid.get((r.cell_m, r.safety_m, r.method), 0) + 1
        coarse = any(math.isclose(c, 0.60) for c, _, _ in by_grid)
        page.add("Combinations without a path (the sweep says why in each row): " + "; ".join(
            f"{c * 100:g} cm / safety {s * 100:g} cm / {m}: {n} of {n_goals} probes" for (c, s, m), n in sorted(by_grid.items()))
            + "." + (" At 60 cm the conservative grid (a cell is free only when its whole square keeps the clearance) "
                     "cuts the dock's free cells off from most of the floor: a 60 cm cell is as large as the robot, "
                     "the paper's own remark about its resolution method (1); table 6 below also shows the "
                     "cell-centre grid the paper used." if coarse else "") + "\n")


def _table6(page: Page, res: Results, swept: Any) -> None:
    from reports.sweep import METHOD_COLOURS, summarise, xy_chart

    t6, t6c = res.values["t6"]["t6"], res.values["t6"]["t6c"]
    page.add("## Table 6 (the paper's caption says table 5): planning time against resolution\n")
    rows = []
    for (grid_n, cell_cm, safety_text, paper_s), r in zip(PAPER_T6, t6):
        t = r.get("time")
        rows.append([str(grid_n), f"{cell_cm:g}", safety_text, "10 cm", _f(paper_s, 4), f"{r['cols']} x {r['rows']}",
                     f"{r['clearance_m']:.2f}", t.text(1e3) if t else "no path (conservative)",
                     str(r.get("expanded", "–")), f"{paper_s / t.median:,.0f}x" if t else "–"])
    c = t6c[0]
    if c.get("time") is not None:
        rows.append(["66", "60", PAPER_T6[0][2], "0 (the body only), cell-centre grid", _f(PAPER_T6[0][3], 4),
                     f"{c['cols']} x {c['rows']}",
                     f"{c['clearance_m']:.2f} (guarantees {c['guaranteed_m']:.2f})", c["time"].text(1e3),
                     str(c["expanded"]), f"{PAPER_T6[0][3] / c['time'].median:,.0f}x"])
    page.add(f"DOCK-A to {t6[-1].get('goal', 'the default probe')} (the probe farthest from the dock, `firetwin "
             "run`'s default), safety 10 cm as in the paper, improved eight-way A* + inflection-first smoothing; "
             f"planning time = search + smoothing, median (range) of {len(t6[-1]['time'].samples) if t6[-1].get('time') else 0} "
             "runs; the grid build is separate (below).\n")
    page.add(_table(["paper grid number", "cell (cm)", "paper's safety", "our safety", "paper time (s)",
                     "our grid (cols x rows)",
                     "clearance (m)", "our time (ms)", "expanded cells", "speed-up (paper / our median)"], rows) + "\n")
    page.add("Grid build (rasterise + inflate, one run each) for the same grids: " + ", ".join(
        f"{r['cell_m'] * 100:g} cm {r['grid_s'] * 1e3:.1f} ms" for r in t6) + ".\n")
    page.add(t6_text([r for r in t6 if r.get("time")]) + " The speed-up column compares implementations across "
             "machines and languages, not algorithms.\n")
    series = [("paper (MATLAB)", "#d62728", "6 3", [(float(n * n * 44.76 / 40), s) for n, _, _, s in PAPER_T6]),
              ("ours (safety 10 cm)", "#2ca02c", "",
               [(float(r["rows"] * r["cols"]), r["time"].median) for r in t6 if r.get("time")])]
    page.figures["table6-time-vs-cells.svg"] = xy_chart(
        series, x_label="grid cells (rows x columns; paper: grid number n on the 40 m side, n x 1.119 n)",
        y_label="planning time (s)", chart_id="table6", title="Planning time against cell count (log-log)",
        log_x=True, log_y=True) + "\n"
    page.add("![planning time against cell count](table6-time-vs-cells.svg)\n")
    sweep_series = []
    for si, safety in enumerate(SWEEP_SAFETIES):
        for method in ("astar4", "astar8", "astar8safe", "smoothed"):
            pts = []
            for s in summarise(swept):
                if s.method == method and math.isclose(s.safety_m, safety) and s.plan_time_s:
                    row0 = swept.select(cell_m=s.cell_m, safety_m=safety, method=method)[0]
                    pts.append((float(row0.cell_count), s.plan_time_s))
            if pts:
                sweep_series.append((f"{method}, safety {safety * 100:g} cm", METHOD_COLOURS[method],
                                     "" if si == 0 else "6 3", sorted(pts)))
    page.figures["sweep-time-vs-cells.svg"] = xy_chart(
        sweep_series, x_label="grid cells (rows x columns)", y_label="planning time, median over probes (s)",
        chart_id="sweep-time", title="The sweep: every method, median over the probes (one run)", log_x=True,
        log_y=True) + "\n"
    page.add("![sweep planning time](sweep-time-vs-cells.svg)\n")
    rows = [[f"{s.cell_m * 100:g}", f"{s.safety_m * 100:g}", s.method, s.grid, f"{s.planned}/{s.planned + s.no_path}",
             _f(s.length_m), _f(s.inflection_points, 1), _f(s.cumulative_turn_deg, 0), _f(s.expanded_cells, 0),
             f"{s.plan_time_s * 1e3:.2f}" if s.plan_time_s else "–"] for s in summarise(swept)]
    page.add("<details><summary>The whole sweep, medians over the probes (planning times: one run)</summary>\n\n"
             + _table(["cell (cm)", "safety (cm)", "method", "grid", "planned", "length (m)", "turns", "turn (deg)",
                       "expanded", "plan (ms)"], rows) + "\n\n</details>\n")


def _every_nth(n: int) -> str:
    return {1: "every", 2: "every second", 3: "every third"}.get(n, f"every {n}th")


def twin_intro(rows: Sequence[Any], quick: bool, stride: int = TWIN_STRIDE) -> str:
    """The twin section's opening: which routes were driven to which probes (from the rows)."""
    def goals(safety: float, method: str) -> list[str]:
        return sorted({r.goal for r in rows if math.isclose(r.safety_m, safety) and r.method == method})

    every, raw, zero = goals(0.15, "smoothed"), goals(0.15, "astar8safe"), goals(0.0, "smoothed")
    sample = sorted(set(raw) | set(zero))
    if quick:
        where = f"to {len(every)} probes (quick run)"
    elif sample == every:
        where = f"to all {len(every)} probes"
    else:
        strided = set(every[::stride])
        names = ", ".join(g.removeprefix("probe ") for g in sample if g in strided)
        extra = [g.removeprefix("probe ") for g in sample if g not in strided]
        where = (f"to all {len(every)} probes for the smoothed route at 15 cm (Firetwin's default safety; the "
                 f"response section below compares these runs with the timed route), and to a sample of "
                 f"{len(sample)} for the other two routes ({_every_nth(stride)} probe in address order: {names}"
                 + (f"; and {', '.join(extra)}, the probe behind the narrow passage of table 5" if extra else "")
                 + "; `--twin-stride 1` drives them to every probe)")
    return ("The paper argues that fewer turns and a safety margin make the robot faster, but measures only the "
            f"planner. Here the routes from DOCK-A at 10 cm are driven in the PyBullet twin (diff-drive 70 x 60 cm "
            f"robot, 240 Hz, the routes `firetwin run` drives) {where}: the raw improved eight-way route against the "
            "smoothed one at 15 cm, and the smoothed route at safety 0 against 15 cm "
            f"({len(rows)} runs). The raw route is not driven at safety 0: each claim needs one pair of runs per "
            "probe, and each claim below is made over the probes both of its routes reached.\n")


def _twin(page: Page, res: Results, quick: bool) -> None:
    from reports.sweep import METHOD_COLOURS, xy_chart

    rows = twin_rows(res)
    page.add("## The claim behind it all: response time in the twin\n")
    page.add(twin_intro(rows, quick, res.twin_stride))
    # the claims compare the routes over the sample (the probes the raw route or safety 0 was driven to)
    sample = {r.goal for r in rows if not (math.isclose(r.safety_m, 0.15) and r.method == "smoothed")}
    in_sample = [r for r in rows if r.goal in sample]
    sets = {(r.safety_m, r.method): twin_set(in_sample, r.safety_m, r.method) for r in in_sample}
    every = twin_set(rows, 0.15, "smoothed")
    sampled = sample != {r.goal for r in rows if math.isclose(r.safety_m, 0.15) and r.method == "smoothed"}
    table_rows = []
    for (safety, method), got in [*sorted(sets.items()), *([((0.15, "smoothed (every probe)"), every)] if sampled
                                                            else [])]:
        times = list(got.times.values())
        table_rows.append([f"{safety * 100:g} cm", method, f"{len(times)}/{got.planned}",
                           _f(statistics.median(times), 1) if times else "–",
                           _f(statistics.mean(times), 1) if times else "–", _f(got.min_clearance_m, 3),
                           str(got.contact_runs), str(got.contact_events)])
    page.add(f"The first three rows are the {len(sample)} probes of the sample, the last every probe the smoothed "
             "route was driven to.\n\n" if sampled else "")
    page.add(_table(["safety", "route", "reached", "median response (s)", "mean response (s)",
                     "min body clearance (m)", "runs with contact", "contact events"], table_rows) + "\n")
    failed = [r for r in rows if r.status == "ok" and not r.sim_reached]
    if failed:
        page.add("Routes the twin did not complete (reason from the twin; the response times above leave them "
                 "out): " + "; ".join(f"{r.goal} {r.method} at safety {r.safety_m * 100:g} cm: {r.sim_reason} "
                                      f"after {r.sim_time_s:.1f} s" for r in failed) + ".\n")
    unplanned = [r for r in rows if r.status != "ok"]
    if unplanned:
        page.add(f"Routes without a path: {len(unplanned)} (" + "; ".join(
            f"{r.goal} {r.method} safety {r.safety_m * 100:g} cm" for r in unplanned) + ").\n")
    raw15, smooth15, smooth0 = sets[(0.15, "astar8safe")], sets[(0.15, "smoothed")], sets[(0.0, "smoothed")]
    for bullet in twin_text(raw15, smooth15, smooth0):
        page.add(f"- {bullet}\n")
    order = sorted(set(raw15.times) & set(smooth15.times) & set(smooth0.times))
    series = [(f"{label}", colour, dash, [(float(i), float(s.times[g])) for i, g in enumerate(order)])
              for label, colour, dash, s in (("raw, safety 15 cm", METHOD_COLOURS["astar8safe"], "6 3", raw15),
                                             ("smoothed, safety 15 cm", METHOD_COLOURS["smoothed"], "6 3", smooth15),
                                             ("smoothed, safety 0 cm", METHOD_COLOURS["smoothed"], "", smooth0))]
    page.figures["twin-response.svg"] = xy_chart(series, x_label=f"probe (the {len(order)} every run reached, by address)",
                                                 y_label="response time in the twin (s)", chart_id="twin",
                                                 title="Response time per probe") + "\n"
    page.add("![response time per probe](twin-response.svg)\n")


def _response(page: Page, res: Results, quick: bool) -> None:
    from firetwin.config import RunConfig
    from twin.types import RobotSpec

    by_cell = response_results(res)
    config = RunConfig()
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    follower = _follower_threshold_deg(config)
    clearance = robot.width_m / 2 + RESPONSE_SAFETY
    page.add("## Response time: the paper's method vs ours, with the bound\n")
    cells = ", ".join(f"{c * 100:g} cm" for c in by_cell) or "no cell size"
    n = max((len(rows) for rows in by_cell.values()), default=0)
    page.add(
        f"The paper's objective is the arrival time; here it is measured against what physics allows. From DOCK-A to "
        f"{n} probes{' (quick run)' if quick else ' (every probe the route reaches)'} at {cells}, safety "
        f"{RESPONSE_SAFETY * 100:g} cm, the route `firetwin run` plans is driven in the twin in two ways, and both "
        "are set against a lower bound:\n\n"
        "- **paper**: the smoothed route (improved eight-way A* + inflection-first Floyd) as `firetwin run`'s "
        f"`smoothed` row drives it: the paper-style path follower, which stops and rotates in place at every turn "
        f"above {follower:g} degrees and accelerates again from rest, then the rotation in place to face the probe. "
        "At 10 cm these are the runs of the section above (the smoothed route at 15 cm), not driven again.\n"
        "- **ours**: `firetwin run`'s `timed` row, the route `alarm` and `coverage` dispatch: the same planned "
        "polyline with arcs at the vertices where the swept footprint keeps safety + tracking margin, rotations in "
        "place only where no arc fits, and a time-optimal speed profile (`planner.timed.timed_route`), driven by the "
        "twin's `TimedFollower`, the final turn to face the probe included.\n"
        f"- **bound**: the exact any-angle shortest path of the robot's centre in the free floor eroded by "
        f"width / 2 + safety = {robot.width_m / 2:.2f} + {RESPONSE_SAFETY:.2f} = {clearance:.2f} m, from the route's "
        "start (the dock) to its end (the approach point): a visibility graph over the eroded floor's corners on "
        "the drawing's own geometry, searched with Dijkstra (`planner.timed_graph.response_lower_bound`, as "
        "`firetwin run` reports it), driven from rest to rest with the trapezoid at the twin's limits "
        f"(v_max {robot.v_max:g} m/s, a_max {robot.a_max:g} m/s^2: t = L / v_max + v_max / a_max, or "
        "2 sqrt(L / a_max) when the route is too short to reach v_max). No body-safe route is shorter and no drive "
        "of that length is faster; turns and rotations in place (from the dock's heading, to face the probe) cost "
        "nothing in it, so time / bound is the time lost to turning and following.\n")
    for cell, rows in by_cell.items():
        paper, timed = response_stats(rows, "paper"), response_stats(rows, "timed")
        bound = [r.bound_s for r in rows if math.isfinite(r.bound_s)]
        table = []
        for name, s in (("paper: smoothed, paper-style follower", paper), ("ours: timed route", timed)):
            if s is None:
                table.append([name, "0", "–", "–", "–", "–", "–", "–"])
                continue
            table.append([name, f"{s.reached}/{len(rows)}", _f(s.median_s, 1), f"{s.median_ratio:.3f}",
                          f"{s.worst_ratio:.3f} ({s.worst_probe})",
                          f"{s.long_worst_ratio:.3f} ({s.long_worst_probe})" if s.long_worst_ratio else "–",
                          _f(s.min_clearance_m, 3), str(s.collisions)])
        table.append(["bound", f"{len(bound)}/{len(rows)}", _f(statistics.median(bound), 1) if bound else "–", "1",
                      "1", "1", "–", "–"])
        page.add(f"### {cell * 100:g} cm\n")
        page.add(_table(["route", "reached", "median time (s)", "median time / bound",
                         "worst time / bound (probe)", f"worst, routes >= {LONG_ROUTE_M:g} m (probe)",
                         "min body clearance (m)", "contact events"], table) + "\n")
        for bullet in response_text(rows, RESPONSE_SAFETY):
            page.add(f"- {bullet}\n")
        name = "response-vs-bound.svg" if math.isclose(cell, 0.10) else f"response-vs-bound-{cell * 100:g}cm.svg"
        page.figures[name] = ratio_bars_svg(rows, title=f"Twin time / lower bound per probe, {cell * 100:g} cm, "
                                                        f"safety {RESPONSE_SAFETY * 100:g} cm")
        page.add(f"![twin time over the lower bound per probe, {cell * 100:g} cm]({name})\n")
    if not any(math.isclose(c, 0.05) for c in by_cell):
        page.add("The same comparison at 5 cm (two more twin runs per probe; not run for this page, to keep its "
                 "regeneration short) is `python benchmarks/paper_tables.py --response-cells 0.1,0.05` or "
                 "`python benchmarks/bench_response.py --cells 0.05` (which drives the route `alarm` dispatches).\n")


def _follower_threshold_deg(config: Any) -> float:
    from firetwin.stages import follower_for

    return round(math.degrees(follower_for(config).rotate_above_rad), 1)


def _closing(page: Page) -> None:
    page.add("## Benchmark: the full table 5/6 sweep as a user runs it\n",
             "`python benchmarks/paper_tables.py --bench-sweep` times `firetwin sweep --cell 60cm,30cm,20cm,10cm,5cm "
             "--safety 0,15cm --methods astar4,astar8,astar8safe,smoothed --jobs 2` as fresh processes (imports, "
             "worker start-up and compiled kernels from numba's cache included): the median and range of 5 runs, "
             "for the default probe and for every probe, against its 30 s target, with the load average. It is "
             "not run for this page (ten fresh processes would triple the time to regenerate it).\n")
    page.add("## What is not reproduced\n")
    page.add("- The paper's maps (figures 1, 4, 5, 6, 9) are not published: tables 1-4 use maps built in code "
             "(`benchmarks/paper_tables.py`: `MAP_T1`, `MAP_T4`) and reproduce the qualitative results, not the "
             "paper's exact numbers.\n- The paper gives no probe layout: the warehouse's probes are Firetwin's.\n"
             "- The smoother of ref. [25]/[34] (table 2, second row) is not described; our all-nodes Floyd baseline "
             "stands in as the conventional smoother.\n- [29]'s cross search is our reading of two sentences "
             "(`planner/cross12.py` says where it guesses).\n- The paper's times are MATLAB on an unnamed machine; the "
             "speed-up factors compare implementations, not algorithms.\n")


def _cpu_with_children() -> float:
    """CPU seconds (user + system) of this process and of its finished child processes (the pool's workers)."""
    import resource

    return sum(u.ru_utime + u.ru_stime for u in (resource.getrusage(resource.RUSAGE_SELF),
                                                  resource.getrusage(resource.RUSAGE_CHILDREN)))


def build(out: Path, *, quick: bool = False, jobs: int = 2, response_cells: Sequence[float] = RESPONSE_CELLS,
          twin_stride: int = TWIN_STRIDE) -> str:
    """Run every experiment, write the SVGs into ``out`` and return the markdown (also written to ``out``); print
    the timings per part of the page and per phase to stderr."""
    from basis.atomic import write_atomic
    from firetwin.sweep import machine_description

    phases: dict[str, tuple[float, float]] = {}
    started, load_before = time.perf_counter(), os.getloadavg()
    mark = (time.perf_counter(), time.process_time())

    def phase(name: str) -> None:
        nonlocal mark
        now = (time.perf_counter(), time.process_time())
        phases[name] = (now[0] - mark[0], now[1] - mark[1])
        mark = now

    outputs = [str((out / name).resolve().relative_to(ROOT)) for name in (*OUTPUTS, *OPTIONAL_OUTPUTS)
               if (out / name).resolve().is_relative_to(ROOT)]
    source = revision(ROOT, outputs)  # before anything is written
    runs = 3 if quick else RUNS
    _warehouse()
    phase("set-up (drawing)")
    res = run_experiments(quick=quick, jobs=jobs, runs=runs, response_cells=response_cells, twin_stride=twin_stride)
    phase("experiments")
    machine = machine_description()
    page = Page()
    swept = _sweep_result(res, quick)
    _intro(page, machine=machine, runs=runs, quick=quick, n_probes=len(_warehouse().probes))
    _table1(page, res)
    _table2(page, res, len(swept.goals))
    _table3(page, res)
    _table4(page, res)
    _table5(page, res, swept)
    _table6(page, res, swept)
    _twin(page, res, quick)
    _response(page, res, quick)
    _closing(page)
    phase("page and figures")
    load_after = os.getloadavg()
    cpu = _cpu_with_children()
    page.add(f"\n*Generated in {time.perf_counter() - started:.0f} s wall ({cpu:.0f} s of CPU: the experiments' "
             f"workers and this process) with --jobs {jobs} on {machine}; 1-minute load average {load_before[0]:.1f} "
             f"before and {load_after[0]:.1f} after, on {os.cpu_count()} cores (above {os.cpu_count()}, other work "
             f"competed for the cores). Source: {source}.*\n")
    text = "\n".join(page.md)
    out.mkdir(parents=True, exist_ok=True)
    for name, svg in page.figures.items():
        write_atomic(out / name, svg)
    write_atomic(out / "paper-comparison.md", text)
    phase("writing")
    for line in timing_lines(res, phases):
        print(line, file=sys.stderr)
    print(f"total: {time.perf_counter() - started:.1f} s wall, {_cpu_with_children():.1f} s CPU (this process and "
          f"its finished workers, their start-up and imports included); load average {load_before[0]:.1f} -> {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores", file=sys.stderr)
    return text


_SWEEP_CLI = """
import argparse, sys
from firetwin import cli
from firetwin.commands import COMMANDS
argv = sys.argv[1:]
if "sweep" in COMMANDS:
    sys.exit(cli.main(["sweep", *argv]))
from firetwin.commands import sweep as command
parser = argparse.ArgumentParser()
command.register(parser.add_subparsers())
args = parser.parse_args(["sweep", *argv])
sys.exit(args.handler(args))
"""


def bench_sweep(runs: int = RUNS, jobs: int = 2, target_s: float = 30.0) -> list[tuple[str, float]]:
    """Wall time of the full table 5/6 sweep as a user runs it (a fresh ``firetwin sweep`` process: imports, worker
    start, kernels from numba's cache, all included): 5 resolutions x 2 safety distances x 4 methods, no twin, for
    the default probe and for every probe. Prints the medians of ``runs`` runs against ``target_s``."""
    import subprocess
    import tempfile

    out = []
    print(f"load average before: {', '.join(f'{v:.1f}' for v in os.getloadavg())} on {os.cpu_count()} cores")
    for label, probes in (("default probe", []), ("all 42 probes", ["--probes", "all"])):
        times = []
        for _ in range(runs):
            with tempfile.TemporaryDirectory() as tmp:
                argv = [sys.executable, "-c", _SWEEP_CLI, "--cell", "60cm,30cm,20cm,10cm,5cm", "--safety", "0,15cm",
                        "--methods", "astar4,astar8,astar8safe,smoothed", *probes, "--jobs", str(jobs),
                        "--out", tmp, "--quiet"]
                t0 = time.perf_counter()
                subprocess.run(argv, check=True, cwd=ROOT)
                times.append(time.perf_counter() - t0)
        median = statistics.median(times)
        out.append((label, median))
        verdict = "OK" if median < target_s else "OVER"
        print(f"firetwin sweep, 5 cells x 2 safeties x 4 methods, {label}, --jobs {jobs}: median {median:.1f} s of "
              f"{runs} runs (min {min(times):.1f}, max {max(times):.1f}); target < {target_s:g} s: {verdict}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Reproduce the paper's six tables; write paper-comparison.md + SVGs.")
    parser.add_argument("--out", type=Path, default=ROOT / "docs", help="output folder (default docs/)")
    parser.add_argument("--quick", action="store_true", help="reduced experiments (smoke test)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes for the warehouse sweeps (default 2)")
    parser.add_argument("--response-cells", default=",".join(f"{c:g}" for c in RESPONSE_CELLS),
                        help="cell sizes (m) of the response-time section, e.g. 0.1,0.05 (default 0.1: the twin "
                             "section's runs; each other size drives 84 more routes)")
    parser.add_argument("--twin-stride", type=int, default=TWIN_STRIDE,
                        help=f"the twin claims' sample: every N-th probe (default {TWIN_STRIDE}; 1: every probe, "
                             "about 68 more twin runs)")
    parser.add_argument("--bench-sweep", action="store_true",
                        help="only time the full table 5/6 sweep (median of 5 fresh `firetwin sweep` runs vs 30 s)")
    args = parser.parse_args(argv)
    if args.bench_sweep:
        bench_sweep(jobs=args.jobs)
        return 0
    try:
        cells = tuple(float(c) for c in args.response_cells.split(",") if c.strip())
    except ValueError:
        parser.error(f"--response-cells: {args.response_cells!r} is not a list of cell sizes in metres")
    if not cells or not all(0 < c <= 1 for c in cells):
        parser.error(f"--response-cells: {args.response_cells!r}: give cell sizes in metres, each in (0, 1]")
    if args.twin_stride < 1:
        parser.error(f"--twin-stride: {args.twin_stride} must be a positive whole number")
    build(args.out, quick=args.quick, jobs=args.jobs, response_cells=cells, twin_stride=args.twin_stride)
    print(f"wrote {args.out / 'paper-comparison.md'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
