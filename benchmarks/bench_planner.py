"""Planner benchmark: grid build, A*, smoothing and memory on the reference warehouse at 30/10/5/2.5 cm.

Run from the repository root::

    /work/venv/bin/python benchmarks/bench_planner.py            # all cell sizes, with python-pathfinding
    /work/venv/bin/python benchmarks/bench_planner.py --quick    # 30 and 10 cm only

Every figure is the median of ``--runs`` (default 5) runs after a warm-up. Each cell size runs in its own
subprocess so its peak RSS is its own. The JIT compile time is measured in a fresh process with an empty numba
cache (cold) and again in a fresh process with that cache filled (cached). python-pathfinding (AStarFinder,
``DiagonalMovement.only_when_no_obstacle`` = the same "8-safe" move set) is timed on the same grid in the same run.

The layout is ``warehouse_cad/warehouse.dxf`` read by ``cad_import.load_layout`` when both exist, otherwise a
synthetic stand-in of the same size (45 x 40 m, 0.6 x 2 m shelves in double rows, 1.5 m aisles).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CLEARANCE_M = 0.45
CELL_SIZES_M = (0.30, 0.10, 0.05, 0.025)


def synthetic_warehouse():
    """45 x 40 m hall (0.2 m walls), double shelf rows (2 x 0.6 x 2 m) along y, 1.5 m aisles, a cross aisle."""
    from shapely.geometry import box
    from shapely.ops import unary_union

    from cad_import.layout import Layout

    width, height, wall = 45.0, 40.0, 0.2
    walls = box(0, 0, width, height).difference(box(wall, wall, width - wall, height - wall))
    shelves = []
    pitch = 2 * 0.6 + 1.5
    x = 3.0
    n_rows = 0
    while x + 1.2 < width - 3.0:
        for y0 in [3.0 + 2.0 * i for i in range(8)] + [21.0 + 2.0 * i for i in range(8)]:
            shelves.append(box(x, y0, x + 1.2, y0 + 2.0))
        x += pitch
        n_rows += 1
    probes = {}
    for i in range(n_rows):
        px = 3.0 + i * pitch + 1.2 + 0.75
        probes[f"P{i:02d}-S"] = (px, 10.0)
        probes[f"P{i:02d}-N"] = (px, 30.0)
    return Layout.from_polygons(
        {"WALLS": walls, "SHELVES": unary_union(shelves)}, probes=probes, docks={"DOCK-1": (1.5, 1.5, 0.0)}
    )


def load_layout():
    """(layout, description)."""
    dxf = ROOT / "warehouse_cad" / "warehouse.dxf"
    if dxf.exists():
        try:
            from cad_import import load_layout as load

            return load(str(dxf)), f"{dxf.relative_to(ROOT)}"
        except Exception as exc:  # the importer may not exist yet
            print(f"note: could not import {dxf.name} ({type(exc).__name__}: {exc}); using the synthetic warehouse")
    return synthetic_warehouse(), "synthetic 45 x 40 m warehouse (warehouse_cad/warehouse.dxf not available)"


def choose_route(layout):
    """First dock, and the probe farthest from it by path length among the reachable ones (10 cm grid)."""
    import planner

    dock_name = sorted(layout.docks)[0]
    dock = tuple(layout.docks[dock_name][:2])
    grid = planner.OccupancyGrid.from_layout(layout, 0.10, clearance_m=CLEARANCE_M)
    best = None
    for name, xy in sorted(layout.probes.items()):
        try:
            res = planner.plan(grid, dock, xy, smoothing="none", snap=True)
        except planner.PlanningError:
            continue
        if best is None or res.raw_metrics.length > best[2]:
            best = (name, tuple(xy), res.raw_metrics.length)
    if best is None:
        raise SystemExit("no probe is reachable from the dock")
    return dock_name, dock, best[0], best[1]


def _median_time(fn, runs):
    fn()  # warm-up
    times = []
    out = None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def measure_one(cell_m: float, runs: int, pathfinding_limit_s: float) -> dict:
    """Runs in a subprocess: all figures for one cell size."""
    import resource

    import numpy as np

    import planner

    layout, _ = load_layout()
    _, dock, _, probe = choose_route(layout)
    planner.release_buffers()
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    build_s, grid = _median_time(lambda: planner.OccupancyGrid.from_layout(layout, cell_m, clearance_m=CLEARANCE_M), runs)
    start, _ = planner.nearest_free_cell(grid, dock)
    goal, _ = planner.nearest_free_cell(grid, probe)
    free_padded = grid._free_padded
    from planner.astar import astar_on_padded

    astar_s, res = _median_time(lambda: astar_on_padded(free_padded, grid.shape, start, goal, "8-safe"), runs)
    out = {
        "cell_m": cell_m,
        "shape": grid.shape,
        "cells": grid.shape[0] * grid.shape[1],
        "build_s": build_s,
        "astar_s": astar_s,
        "expanded": res.expanded,
        "cost_m": res.cost * cell_m,
        "raw_inflections": planner.path_metrics(res.cells).inflection_points,
    }
    for method in ("inflection-floyd", "all-nodes"):
        t, sm = _median_time(lambda: planner.smooth_with_stats(grid.blocked, res.cells, method=method), runs)
        xy = grid.cell_to_world(sm.cells)
        m = planner.path_metrics(xy)
        out[method] = {
            "smooth_s": t,
            "los_checks": sm.los_checks,
            "waypoints": len(sm.cells),
            "length_m": m.length,
            "inflections": m.inflection_points,
            "turn_deg": m.cumulative_turn_deg,
            "min_clearance_m": planner.polyline_clearance(grid.obstacles, xy),
        }
    plan_s, pr = _median_time(lambda: planner.plan(grid, dock, probe, snap=True), runs)
    out["plan_s"] = plan_s  # whole plan() on a prepared grid, including the exact shapely clearance measurement
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out["rss_before_mb"] = rss_before / 1024

    # python-pathfinding on the same grid and endpoints
    if pathfinding_limit_s > 0:
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid
        from pathfinding.finder.a_star import AStarFinder

        matrix = (~grid.blocked).astype(np.int8).tolist()  # 1 = walkable; x = column, y = row

        def run_pathfinding():
            pf_grid = Grid(matrix=matrix)
            finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)
            path, _runs = finder.find_path(pf_grid.node(start[1], start[0]), pf_grid.node(goal[1], goal[0]), pf_grid)
            return path

        t0 = time.perf_counter()
        path = run_pathfinding()
        first = time.perf_counter() - t0
        times = [first]
        while first < 2.0 and len(times) < runs:  # repeat only when cheap
            t0 = time.perf_counter()
            path = run_pathfinding()
            times.append(time.perf_counter() - t0)
        pf_len = sum(
            (2**0.5 if (a.x != b.x and a.y != b.y) else 1.0) for a, b in zip(path[:-1], path[1:])
        ) * cell_m
        out["pathfinding"] = {"s": statistics.median(times), "runs": len(times), "cost_m": pf_len}
    return out


def jit_timing() -> dict:
    """Seconds of the first plan() call in a fresh process: cold (empty numba cache) and cached."""
    code = (
        "import time, sys; sys.path.insert(0, %r); t0 = time.perf_counter(); import planner;"
        "from shapely.geometry import box; from cad_import.layout import Layout;"
        "lay = Layout.from_polygons({'W': box(0, 0, 4, 0.2), 'S': box(1, 1, 2, 4)}); t1 = time.perf_counter();"
        "planner.plan(lay, (0.5, 3.0), (3.5, 3.0), cell_m=0.1, clearance_m=0.1);"
        "planner.plan(lay, (0.5, 3.0), (3.5, 3.0), cell_m=0.1, clearance_m=0.1, smoothing='all-nodes', moves='4');"
        "t2 = time.perf_counter(); print(t2 - t1)"
    ) % str(ROOT)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
        cached = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
    return {"cold_s": cold, "cached_s": cached}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="30 and 10 cm only")
    parser.add_argument("--no-pathfinding", action="store_true")
    parser.add_argument("--one", type=float, help=argparse.SUPPRESS)  # internal: one cell size, JSON out
    parser.add_argument("--pf", type=float, default=0.0, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(measure_one(args.one, args.runs, args.pf)))
        return 0

    layout, description = load_layout()
    dock_name, dock, probe_name, probe = choose_route(layout)
    print(f"layout: {description}")
    print(f"route: dock {dock_name} {dock} -> farthest reachable probe {probe_name} {probe}; clearance {CLEARANCE_M} m, "
          f"moves 8-safe, conservative rasterisation; medians of {args.runs} runs after a warm-up")
    jit = jit_timing()
    print(f"JIT: first plan() in a fresh process {jit['cold_s']:.2f} s with an empty numba cache, "
          f"{jit['cached_s']:.2f} s with the on-disk cache")

    sizes = CELL_SIZES_M[:2] if args.quick else CELL_SIZES_M
    rows = []
    pf_budget = 0.0 if args.no_pathfinding else 1.0
    for cell in sizes:
        pf = pf_budget if cell >= 0.1 - 1e-9 else (pf_budget if pf_budget and rows and rows[-1].get("pathfinding", {}).get("s", 1e9) * 4.5 < 60 else 0.0)
        proc = subprocess.run(
            [sys.executable, __file__, "--one", str(cell), "--runs", str(args.runs), "--pf", str(pf)],
            capture_output=True, text=True,
        )
        if proc.returncode != 0:
            print(proc.stderr)
            return 1
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))

    print()
    head = (f"{'cell':>6} {'grid':>11} {'build':>8} {'A*':>8} {'expanded':>9} {'ns/exp':>7} "
            f"{'floyd':>8} {'LOS':>5} {'nodes':>8} {'LOS':>5} {'A*+floyd':>9} {'plan()':>8} {'peakRSS':>8} "
            f"{'pathfinding':>12} {'ratio':>7}")
    print(head)
    print("-" * len(head))
    for r in rows:
        f, a = r["inflection-floyd"], r["all-nodes"]
        pf = r.get("pathfinding")
        pf_s = f"{pf['s']:.3f} s" if pf else "skipped"
        ratio = f"{pf['s'] / r['astar_s']:.0f}x" if pf else "-"
        print(
            f"{r['cell_m'] * 100:>4g}cm {r['shape'][0]:>5}x{r['shape'][1]:<5} {r['build_s'] * 1e3:>6.1f}ms "
            f"{r['astar_s'] * 1e3:>6.2f}ms {r['expanded']:>9} {r['astar_s'] / r['expanded'] * 1e9:>7.0f} "
            f"{f['smooth_s'] * 1e3:>6.3f}ms {f['los_checks']:>5} {a['smooth_s'] * 1e3:>6.3f}ms {a['los_checks']:>5} "
            f"{(r['astar_s'] + f['smooth_s']) * 1e3:>7.2f}ms {r['plan_s'] * 1e3:>6.1f}ms {r['peak_rss_mb']:>6.0f}MB "
            f"{pf_s:>12} {ratio:>7}"
        )
    print()
    print("path (smoothed, inflection-floyd vs all-nodes):")
    for r in rows:
        f, a = r["inflection-floyd"], r["all-nodes"]
        pf = r.get("pathfinding")
        same = f"; pathfinding cost {pf['cost_m']:.3f} m" if pf else ""
        print(
            f"  {r['cell_m'] * 100:>4g} cm: raw {r['cost_m']:.3f} m / {r['raw_inflections']} turns -> floyd {f['length_m']:.3f} m, "
            f"{f['inflections']} turns, {f['turn_deg']:.0f} deg, clearance {f['min_clearance_m']:.3f} m | all-nodes "
            f"{a['length_m']:.3f} m, {a['inflections']} turns, {a['turn_deg']:.0f} deg{same}"
        )
    print("\ncolumns: build = rasterise + exact inflation; A* = search only; floyd/nodes = smoothing time and LOS checks;"
          " plan() = whole call on a prepared grid incl. the exact shapely clearance; peakRSS = max RSS of the"
          " per-size subprocess (python + numpy + shapely + numba ~ "
          f"{rows[0]['rss_before_mb']:.0f} MB before the grid)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
