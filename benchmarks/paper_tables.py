"""The paper's experiments on the reference warehouse, next to the paper's own figures.

Run from the repository root::

    python benchmarks/paper_tables.py

Table 6 (planning time against grid resolution, 10 cm safety distance): the paper's MATLAB planner against
Firetwin's improved 8-way A* + inflection-first Floyd smoothing, dock DOCK-A to the probe farthest from it by
straight line, clearance = robot half-width 0.30 m + 0.10 m. Times are medians of 5 runs after a warm-up (grid
build reported separately; the paper's figure is its planning time).

Figure 11 / table 5 (safety distance): dock to the probe behind the drawing's 60 cm passage, for a point robot,
the robot's half-width alone, and half-width + 15 cm: whether the planned path squeezes through the passage, its
length, inflection points, cumulative turning angle and expanded cells, raw and smoothed.
"""
from __future__ import annotations

import math
import statistics
import time
from pathlib import Path

import numpy as np
import shapely

import planner
from cad_import import load_layout
from warehouse_cad.generate import reference_figures

DRAWING = Path(__file__).resolve().parents[1] / "warehouse_cad" / "warehouse.dxf"
#: the paper's table 6: grid size (cm) -> MATLAB planning time (s), 10 cm safety distance
PAPER_TABLE_6 = {60.0: 0.0975, 30.0: 0.3421, 20.0: 0.6429, 10.0: 8.1772, 5.0: 103.3154}
RUNS = 5


def _endpoints(grid: planner.OccupancyGrid, a: tuple[float, float], b: tuple[float, float]):
    cells = [planner.nearest_free_cell(grid, p)[0] for p in (a, b)]
    start, goal = grid.cell_to_world(np.asarray(cells))
    return tuple(start), tuple(goal)


def table_6(layout, dock) -> None:
    goal_name = max(sorted(layout.probes), key=lambda k: math.dist(layout.probes[k], dock))
    print(f"Table 6 analogue: DOCK-A -> {goal_name}, clearance 0.40 m (half-width 0.30 + safety 0.10), 8-safe + "
          f"inflection-floyd, conservative rasterisation")
    print(f"{'cell':>6} {'grid':>11} {'build ms':>9} {'plan ms':>9} {'expanded':>9} {'length m':>9} {'turns':>5} "
          f"{'paper s':>9} {'speed-up':>10}")
    for cell_cm, paper_s in PAPER_TABLE_6.items():
        for rasterisation in ("conservative", "centre"):
            t0 = time.perf_counter()
            grid = planner.OccupancyGrid.from_layout(layout, cell_cm / 100, clearance_m=0.40, rasterisation=rasterisation)
            build = time.perf_counter() - t0
            shape = f"{grid.shape[1]}x{grid.shape[0]}"
            tag = "" if rasterisation == "conservative" else f" (centre rasterisation, guarantees {grid.guaranteed_clearance_m:.2f} m)"
            try:
                start, goal = _endpoints(grid, dock, layout.probes[goal_name])
                planner.plan(grid, start, goal)  # warm-up (kernels, move mask)
                times, result = [], None
                for _ in range(RUNS):
                    result = planner.plan(grid, start, goal)
                    times.append(result.search_time_s + result.smooth_time_s)
            except planner.PlanningError as error:
                print(f"{cell_cm:>4g}cm {shape:>11} {build * 1e3:>9.1f}  no path{tag}: {error}")
                continue
            median = statistics.median(times)
            print(f"{cell_cm:>4g}cm {shape:>11} {build * 1e3:>9.1f} {median * 1e3:>9.2f} {result.expanded:>9d} "
                  f"{result.smoothed_metrics.length:>9.2f} {result.smoothed_metrics.inflection_points:>5d} "
                  f"{paper_s:>9.4f} {paper_s / median:>9.0f}x{tag}")
            break  # the conservative grid worked: the centre one is only the fallback the paper used


def figure_11(layout, dock, passage: dict) -> None:
    probe = passage["shortcut_probe"]
    centre = shapely.Point(passage["centre"])
    print(f"\nFigure 11 analogue: DOCK-A -> {probe} (behind the {passage['width_m'] * 100:.0f} cm passage at "
          f"({passage['centre'][0]:.2f}, {passage['centre'][1]:.2f}) m), 10 cm grid, 8-safe")
    print(f"{'clearance':>10} {'through gap':>11} {'raw m':>8} {'raw turns':>9} {'raw deg':>8} {'smooth m':>9} "
          f"{'turns':>5} {'deg':>7} {'expanded':>9} {'LOS':>5}")
    for clearance, label in ((0.0, "0 (point)"), (0.30, "0.30"), (0.45, "0.45")):
        grid = planner.OccupancyGrid.from_layout(layout, 0.10, clearance_m=clearance)
        start, goal = _endpoints(grid, dock, layout.probes[probe])
        result = planner.plan(grid, start, goal)
        through = shapely.LineString(result.smoothed_xy).distance(centre) < passage["width_m"]
        raw, smooth = result.raw_metrics, result.smoothed_metrics
        print(f"{label:>10} {'yes' if through else 'no':>11} {raw.length:>8.2f} {raw.inflection_points:>9d} "
              f"{raw.cumulative_turn_deg:>8.1f} {smooth.length:>9.2f} {smooth.inflection_points:>5d} "
              f"{smooth.cumulative_turn_deg:>7.1f} {result.expanded:>9d} {result.los_checks:>5d}")


def main() -> None:
    layout = load_layout(DRAWING)
    dock = layout.docks["DOCK-A"][:2]
    table_6(layout, dock)
    figure_11(layout, dock, reference_figures()["narrow_passage"])


if __name__ == "__main__":
    main()
