"""Planner benchmark: grid build, A* and JPS, smoothing and memory on the reference warehouse at 30/10/5/2.5 cm.

Run from the repository root::

    /work/venv/bin/python benchmarks/bench_planner.py            # all cell sizes, with python-pathfinding
    /work/venv/bin/python benchmarks/bench_planner.py --quick    # 30 and 10 cm only
    /work/venv/bin/python benchmarks/bench_planner.py --against af8c4fe --runs 15  # kernels: old vs this tree

Two routes from the first dock, both chosen here on a 10 cm grid among the probes the dock reaches: the probe
farthest by path length (the worst case for A*: its heuristic is worst where the straight line is short and the
path long) and the probe farthest by straight-line distance. Clearance 0.45 m, moves "8-safe", conservative
rasterisation.

Every figure is the median of ``--runs`` (default 5) runs after a warm-up. Each cell size runs in its own
subprocess so its peak RSS is its own (measured before python-pathfinding builds its object grid). The JIT compile
time is measured in a fresh process with an empty numba cache (cold) and again with that cache filled (cached).
python-pathfinding (AStarFinder, ``DiagonalMovement.only_when_no_obstacle`` = the same "8-safe" move set) is timed
on the same grid and endpoints in the same run (``find_path`` only; its grid is built once and reset with
``cleanup()`` between runs, untimed).

Engines: "A*" is the plain cell A* (``algorithm="astar"``, the default; ``expanded`` = cells closed, the paper's
"ergodic grid number"); "JPS" is Jump Point Search (``algorithm="jps"``; ``expanded`` = jump points closed, not
comparable with A*'s count). Both return the full cell path of the same optimal cost; the smoothing runs on it.
"mask" is the grid's per-cell neighbour mask (one for every move set; part of building the grid, timed apart).
The searches run on the grid's public :meth:`OccupancyGrid.search_view` with one caller-owned
:class:`planner.SearchWorkspace` (as a sweep would), which ``plan()`` is given too. Search times are printed as wall-clock
and as thread CPU time (steadier when other work loads the machine).

The layout is ``warehouse_cad/warehouse.dxf`` read by ``cad_import.load_layout`` when both exist, otherwise a
synthetic stand-in of the same size (45 x 40 m, 0.6 x 2 m shelves in double rows, 1.5 m aisles).
"""
from __future__ import annotations

import argparse
import json
import math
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
PATHFINDING_MAX_CELL_M = 0.05  # python-pathfinding at 30/10/5 cm (2.5 cm: ~3 M Python node objects)
#: targets of issue 3: (cell size, A* + smoothing budget in seconds); peak RSS budget at 2.5 cm
TIME_TARGETS_S = {0.05: 0.030, 0.025: 0.150}
MEMORY_TARGET = (0.025, 300.0)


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


def choose_routes(layout) -> dict:
    """First dock; among the probes it reaches on a 10 cm grid, the farthest by path length and by straight line."""
    import planner

    dock_name = sorted(layout.docks)[0]
    dock = tuple(float(v) for v in layout.docks[dock_name][:2])
    grid = planner.OccupancyGrid.from_layout(layout, 0.10, clearance_m=CLEARANCE_M)
    reachable = []
    for name, xy in sorted(layout.probes.items()):
        try:
            res = planner.plan(grid, dock, xy, smoothing="none", snap=True)
        except planner.PlanningError:
            continue
        reachable.append((name, (float(xy[0]), float(xy[1])), res.raw_metrics.length, math.dist(dock, xy)))
    if not reachable:
        raise SystemExit("no probe is reachable from the dock")
    by_path = max(reachable, key=lambda p: p[2])
    by_line = max(reachable, key=lambda p: p[3])
    routes = {}
    for label, (name, xy, path_m, line_m) in (("farthest by path", by_path), ("farthest by line", by_line)):
        routes[name] = {"label": label, "probe": name, "goal_xy": xy, "path_m_10cm": path_m, "line_m": line_m}
    return {"dock_name": dock_name, "dock_xy": dock, "routes": list(routes.values()), "n_reachable": len(reachable),
            "n_probes": len(layout.probes)}


def _median_time(fn, runs):
    """(median wall-clock seconds, result) of ``runs`` calls after a warm-up."""
    wall, _, out = _median_times(fn, runs)
    return wall, out


def _median_times(fn, runs):
    """(median wall-clock seconds, median thread CPU seconds, result): CPU time is steadier on a loaded machine."""
    fn()  # warm-up
    walls, cpus = [], []
    out = None
    for _ in range(runs):
        c0 = time.thread_time()
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.thread_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out


def measure_one(cell_m: float, runs: int, routes: dict, with_pathfinding: bool) -> dict:
    """Runs in a subprocess: all figures for one cell size and every route."""
    import resource

    import numpy as np

    import planner
    from planner import _kernels

    layout, _ = load_layout()
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    build_s, grid = _median_time(lambda: planner.OccupancyGrid.from_layout(layout, cell_m, clearance_m=CLEARANCE_M), runs)
    view = grid.search_view("8-safe")  # the arrays plan() searches (computed when the grid was built)
    mask_s, _ = _median_time(lambda: _kernels.neighbour_mask(view.free_padded, view.padded_width), runs)
    workspace = planner.SearchWorkspace()
    dock = routes["dock_xy"]
    start, _ = planner.nearest_free_cell(grid, dock)
    out = {"cell_m": cell_m, "shape": grid.shape, "cells": grid.shape[0] * grid.shape[1], "build_s": build_s,
           "mask_s": mask_s, "routes": []}
    goals = []
    for route in routes["routes"]:
        goal, _ = planner.nearest_free_cell(grid, route["goal_xy"])
        goals.append(goal)
        row = {"probe": route["probe"], "label": route["label"]}
        for algo in ("astar", "jps"):
            t, cpu, res = _median_times(
                lambda: planner.search(view, start, goal, algorithm=algo, workspace=workspace),
                runs,
            )
            entry = {"s": t, "cpu_s": cpu, "expanded": res.expanded, "cost_m": res.cost * cell_m, "cells": len(res.cells),
                     "raw_inflections": planner.path_metrics(res.cells).inflection_points}
            for method in ("inflection-floyd", "all-nodes"):
                ts, sm = _median_time(lambda: planner.smooth_with_stats(grid.blocked, res.cells, method=method), runs)
                xy = grid.cell_to_world(sm.cells)
                m = planner.path_metrics(xy)
                entry[method] = {"s": ts, "los_checks": sm.los_checks, "waypoints": len(sm.cells), "length_m": m.length,
                                 "inflections": m.inflection_points, "turn_deg": m.cumulative_turn_deg,
                                 "min_clearance_m": planner.polyline_clearance(grid.obstacles, xy)}
            plan_s, _ = _median_time(
                lambda: planner.plan(grid, dock, route["goal_xy"], snap=True, algorithm=algo, workspace=workspace), runs
            )
            entry["plan_s"] = plan_s  # whole plan() on a prepared grid, incl. the exact shapely clearance
            row[algo] = entry
        out["routes"].append(row)
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out["rss_before_mb"] = rss_before / 1024

    if with_pathfinding:
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid
        from pathfinding.finder.a_star import AStarFinder

        pf_grid = Grid(matrix=(~grid.blocked).astype(np.int8).tolist())  # 1 = walkable; x = column, y = row
        for row, goal in zip(out["routes"], goals):
            times = []
            path = []
            for i in range(runs + 1):  # the first is the warm-up
                pf_grid.cleanup()
                finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)
                t0 = time.perf_counter()
                path, _ = finder.find_path(pf_grid.node(start[1], start[0]), pf_grid.node(goal[1], goal[0]), pf_grid)
                if i:
                    times.append(time.perf_counter() - t0)
            cost = sum(math.sqrt(2.0) if (a.x != b.x and a.y != b.y) else 1.0 for a, b in zip(path[:-1], path[1:]))
            row["pathfinding"] = {"s": statistics.median(times), "runs": len(times), "cost_m": cost * cell_m}
    return out


def jit_timing() -> dict:
    """Seconds of the first plan() calls in a fresh process: cold (empty numba cache) and cached."""
    code = (
        "import time, sys; sys.path.insert(0, %r); t0 = time.perf_counter(); import planner;"
        "from shapely.geometry import box; from cad_import.layout import Layout;"
        "lay = Layout.from_polygons({'W': box(0, 0, 4, 0.2), 'S': box(1, 1, 2, 4)}); t1 = time.perf_counter();"
        "planner.plan(lay, (0.5, 3.0), (3.5, 3.0), cell_m=0.1, clearance_m=0.1);"
        "planner.plan(lay, (0.5, 3.0), (3.5, 3.0), cell_m=0.1, clearance_m=0.1, algorithm='jps');"
        "planner.plan(lay, (0.5, 3.0), (3.5, 3.0), cell_m=0.1, clearance_m=0.1, smoothing='all-nodes', moves='4');"
        "t2 = time.perf_counter(); print(t2 - t1)"
    ) % str(ROOT)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
        cached = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
    return {"cold_s": cold, "cached_s": cached}


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.2f}"


def _old_kernels(rev: str, where: Path):
    """The kernel modules of git revision ``rev`` (``planner/_kernels.py`` and ``planner/_costfield_kernels.py``,
    self-contained then) imported from ``where`` as ``old_kernels`` / ``old_costfield_kernels`` (own numba cache)."""
    import importlib

    for name, target in (("_kernels", "old_kernels"), ("_costfield_kernels", "old_costfield_kernels")):
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:planner/{name}.py"], check=True,
                              capture_output=True, text=True).stdout
        (where / f"{target}.py").write_text(text.replace("from planner import _kernels", "import old_kernels as _kernels"))
    sys.path.insert(0, str(where))
    return importlib.import_module("old_kernels"), importlib.import_module("old_costfield_kernels")


def compare_kernels(rev: str, runs: int) -> int:
    """A*, JPS and the cost field's Dijkstra of revision ``rev`` against this tree's, alternated in one process
    (ABAB...; thread CPU time, steadier on a loaded machine), on the reference warehouse at 10 and 5 cm."""
    import inspect

    import numpy as np

    import planner
    from planner import _costfield_kernels as new_cf
    from planner import _kernels as new

    layout, _ = load_layout()
    routes = choose_routes(layout)
    with tempfile.TemporaryDirectory() as tmp:
        old, old_cf = _old_kernels(rev, Path(tmp))
        old_dijkstra_free = "free" in inspect.signature(old_cf.dijkstra_multi).parameters
        print(f"kernels of {rev} (A) against this tree (B), alternated, median thread CPU ms of {runs} pairs:")
        for cell in (0.10, 0.05):
            grid = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=CLEARANCE_M)
            view = grid.search_view("8-safe")
            wp, n = view.padded_width, view.neighbours.shape[0]
            start = view.padded_index(planner.nearest_free_cell(grid, routes["dock_xy"])[0])
            goal = view.padded_index(planner.nearest_free_cell(grid, routes["routes"][0]["goal_xy"])[0])

            def astar(k):
                return lambda: k.astar_padded(view.neighbours, view.move_table, wp, start, goal, False, np.empty(n),
                                              np.empty(n, np.int32), np.zeros(n, np.uint8), max(1024, n // 16))

            def jps(k):
                return lambda: k.jps_padded(view.free_padded, view.neighbours, view.move_table, wp, start, goal,
                                            np.empty(n), np.empty(n, np.int32), np.zeros(n, np.uint8), 1024)

            sources, costs = np.array([start], np.int64), np.zeros(1)
            old_args = (view.free_padded, wp, 2) if old_dijkstra_free else (view.neighbours, view.move_table, wp)
            old_tail = (np.zeros(0, np.uint8),) if "targets" in inspect.signature(old_cf.dijkstra_multi).parameters else ()
            field_old = lambda: old_cf.dijkstra_multi(*old_args, sources, costs, np.inf, *old_tail)
            field_new = lambda: new_cf.dijkstra_multi(view.neighbours, view.move_table, wp, sources, costs, np.inf,
                                                      np.zeros(0, np.uint8))
            for name, a, b in (("A*", astar(old), astar(new)), ("JPS", jps(old), jps(new)),
                               ("cost field", field_old, field_new)):
                a(), b()  # compiled (A: into the temporary cache) and warm
                ta, tb = [], []
                for _ in range(runs):
                    for fn, out in ((a, ta), (b, tb)):
                        t0 = time.thread_time()
                        fn()
                        out.append(time.thread_time() - t0)
                ma, mb = statistics.median(ta), statistics.median(tb)
                print(f"  {cell * 100:4g} cm {name:<10} A {ma * 1e3:8.2f}  B {mb * 1e3:8.2f}  B/A {mb / ma:5.3f}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="30 and 10 cm only")
    parser.add_argument("--no-pathfinding", action="store_true")
    parser.add_argument("--one", type=float, help=argparse.SUPPRESS)  # internal: one cell size, JSON out
    parser.add_argument("--routes", help=argparse.SUPPRESS)  # internal: JSON of choose_routes()
    parser.add_argument("--pf", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--against", metavar="REV",
                        help="only compare the A*, JPS and cost-field kernels with git revision REV's, alternated")
    args = parser.parse_args(argv)
    if args.against:
        return compare_kernels(args.against, max(args.runs, 5))
    if args.runs < 5:
        parser.error("--runs must be at least 5 (the targets are medians of >= 5 runs)")
    if args.one:
        print(json.dumps(measure_one(args.one, args.runs, json.loads(args.routes), args.pf)))
        return 0

    layout, description = load_layout()
    routes = choose_routes(layout)
    load = os.getloadavg()
    print(f"layout: {description}; load average at start {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"({os.cpu_count()} CPUs)")
    print(f"clearance {CLEARANCE_M} m, moves 8-safe, conservative rasterisation; medians of {args.runs} runs after a "
          f"warm-up; routes from dock {routes['dock_name']} {routes['dock_xy']} ({routes['n_reachable']} of "
          f"{routes['n_probes']} probes reachable at 10 cm):")
    for r in routes["routes"]:
        print(f"  {r['probe']:>6} {r['goal_xy']}: {r['label']} (path {r['path_m_10cm']:.1f} m at 10 cm, "
              f"straight line {r['line_m']:.1f} m)")
    jit = jit_timing()
    print(f"JIT: first plan() calls (astar, jps, 4-way) in a fresh process {jit['cold_s']:.2f} s with an empty numba "
          f"cache, {jit['cached_s']:.2f} s with the on-disk cache")

    sizes = CELL_SIZES_M[:2] if args.quick else CELL_SIZES_M
    rows = []
    for cell in sizes:
        cmd = [sys.executable, __file__, "--one", str(cell), "--runs", str(args.runs), "--routes", json.dumps(routes)]
        if not args.no_pathfinding and cell >= PATHFINDING_MAX_CELL_M - 1e-9:
            cmd.append("--pf")
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            print(proc.stderr)
            return 1
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))

    print()
    head = (f"{'cell':>6} {'grid':>10} {'build':>7} {'mask':>6} {'probe':>6} | {'A* ms':>7} {'expanded':>8} {'ns/exp':>6} "
            f"{'floyd':>6} {'LOS':>4} {'A*+fl':>7} | {'JPS ms':>6} {'jumps':>5} {'floyd':>6} {'LOS':>4} {'JPS+fl':>7} | "
            f"{'nodes':>6} {'LOS':>5} | {'peakRSS':>7} | {'pathfinding':>11} {'/A*':>5} {'/JPS':>5}")
    print(head)
    print("-" * len(head))
    for r in rows:
        for i, route in enumerate(r["routes"]):
            a, j = route["astar"], route["jps"]
            fa, fj, na = a["inflection-floyd"], j["inflection-floyd"], a["all-nodes"]
            pf = route.get("pathfinding")
            lead = (f"{r['cell_m'] * 100:>4g}cm {r['shape'][0]:>4}x{r['shape'][1]:<5} {_ms(r['build_s']):>7} "
                    f"{_ms(r['mask_s']):>6}") if i == 0 else " " * 32
            print(
                f"{lead} {route['probe']:>6} | {_ms(a['s']):>7} {a['expanded']:>8} {a['s'] / a['expanded'] * 1e9:>6.0f} "
                f"{_ms(fa['s']):>6} {fa['los_checks']:>4} {_ms(a['s'] + fa['s']):>7} | {_ms(j['s']):>6} {j['expanded']:>5} "
                f"{_ms(fj['s']):>6} {fj['los_checks']:>4} {_ms(j['s'] + fj['s']):>7} | {_ms(na['s']):>6} {na['los_checks']:>5} | "
                + (f"{r['peak_rss_mb']:>5.0f}MB" if i == 0 else " " * 7)
                + " | "
                + (f"{pf['s']:>9.3f} s {pf['s'] / a['s']:>4.0f}x {pf['s'] / j['s']:>4.0f}x" if pf else f"{'skipped':>11} {'-':>5} {'-':>5}")
            )
    print("\ncolumns (ms unless marked): build = rasterise + exact inflation, incl. the search arrays; mask = the "
          "neighbour mask alone (part of build); A*/JPS = search only; expanded = cells closed by A*; jumps = jump points closed by JPS (not "
          "comparable); floyd = inflection-floyd smoothing of that engine's path and its LOS checks; A*+fl / JPS+fl = "
          "search + smoothing; nodes = all-nodes smoothing of the A* path; peakRSS = max RSS of the per-size "
          f"subprocess before python-pathfinding (python + numpy + shapely + numba ~ {rows[0]['rss_before_mb']:.0f} MB "
          "before the grid); pathfinding = python-pathfinding find_path, /A* and /JPS its time over ours.")

    print("\nsearch CPU time (median thread time, ms; the wall-clock figures above include waiting when the machine "
          "is loaded):")
    for r in rows:
        print(f"  {r['cell_m'] * 100:>4g} cm: " + "; ".join(
            f"{route['probe']} A* {_ms(route['astar']['cpu_s'])} JPS {_ms(route['jps']['cpu_s'])}" for route in r["routes"]))
    print("\npaths (cost of A* and JPS, smoothed by inflection-floyd; all-nodes for comparison):")
    for r in rows:
        for route in r["routes"]:
            a, j = route["astar"], route["jps"]
            fa, fj, na = a["inflection-floyd"], j["inflection-floyd"], a["all-nodes"]
            pf = route.get("pathfinding")
            same = f"; pathfinding {pf['cost_m']:.3f} m" if pf else ""
            print(
                f"  {r['cell_m'] * 100:>4g} cm {route['probe']}: A* {a['cost_m']:.3f} m ({a['raw_inflections']} turns) -> "
                f"{fa['length_m']:.3f} m, {fa['inflections']} turns, {fa['turn_deg']:.0f} deg, clearance "
                f"{fa['min_clearance_m']:.3f} m | JPS {j['cost_m']:.3f} m ({j['raw_inflections']} turns) -> "
                f"{fj['length_m']:.3f} m, {fj['inflections']} turns | all-nodes {na['length_m']:.3f} m, "
                f"{na['inflections']} turns{same}; plan() {_ms(a['plan_s'])} / {_ms(j['plan_s'])} ms (A* / JPS)"
            )

    print("\ntargets (worst route per cell size; search + inflection-floyd smoothing):")
    by_cell = {round(r["cell_m"], 6): r for r in rows}
    for cell, budget in TIME_TARGETS_S.items():
        r = by_cell.get(round(cell, 6))
        if r is None:
            print(f"  {cell * 100:g} cm < {budget * 1e3:.0f} ms: not measured (--quick)")
            continue
        verdicts = []
        for algo, name in (("astar", "A*"), ("jps", "JPS")):
            worst = max(rt[algo]["s"] + rt[algo]["inflection-floyd"]["s"] for rt in r["routes"])
            cpu = max(rt[algo]["cpu_s"] for rt in r["routes"])
            verdicts.append(f"{name} {worst * 1e3:.1f} ms {'met' if worst < budget else 'MISSED'} "
                            f"(search CPU time {cpu * 1e3:.1f} ms)")
        print(f"  {cell * 100:g} cm < {budget * 1e3:.0f} ms: " + "; ".join(verdicts))
    r = by_cell.get(round(MEMORY_TARGET[0], 6))
    if r is not None:
        ok = r["peak_rss_mb"] < MEMORY_TARGET[1]
        print(f"  peak memory at {MEMORY_TARGET[0] * 100:g} cm < {MEMORY_TARGET[1]:.0f} MB: {r['peak_rss_mb']:.0f} MB "
              f"{'met' if ok else 'MISSED'} (both engines in one process)")
    load = os.getloadavg()
    print(f"load average at end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
