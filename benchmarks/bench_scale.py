"""Distribution-centre scale: coverage on the reference warehouse tiled 1x, 2x2 and 4x4 (issue 21).

The tiling is generated in code from ``warehouse_cad/warehouse.dxf`` (nothing large is committed): the modelspace
entities of the drawing are copied ``n x n`` times at the floor's pitch (44.76 x 40.00 m) with ezdxf, leaving out
the inner walls (each copy's perimeter wall rings; one perimeter wall encloses the whole floor) and the
dimensions; every probe address and dock name is made unique per tile (``T<col><row>-P-001``); one dock (the
reference drawing's, renamed) in every 2 x 2 block of tiles, so the 4x4 tiling has 179.5 x 160.5 m, 672 probes and
4 docks.

Figures printed (medians over ``--repeat`` interleaved rounds, with as many runs of a smaller tiling in a round as
it has fewer probes; every ratio measured in this one run):

1. per tiling: grid size, grid build time, cost-field time, routes time (``coverage.json`` ``timings_s.routes``
   of ``firetwin.coverage.coverage(..., sim="none")``), routes / routes(1x), and the CPU time of the whole call
   (field + routes, the lower bounds left out as on the tilings; less sensitive to the machine's load than the
   wall-clock figures) and its ratio; peak RSS;
2. the same route on both floors: the 1x probes whose twins in the first tile of the largest tiling get routes of
   the same length, the per-probe CPU time of each (least of 3) and the mean route length of each floor (the
   docks of a tiling serve more floor each: longer routes, whose smoothing, checks and timed route cost more), and
   the route metres per probe counted once per segment however many routes share it (a lower bound of the growth
   of any per-probe work along the route, even with every shared segment done once);
3. the same-routes check: on a sample of probes, the per-probe single plan (``planner.body.body_plan``) against
   the batch (``planner.body.body_plans``): length, inflection points and cells identical;
4. with ``--sim-probes N``: ``coverage --sim all`` of N probes of the 2x2 tiling at ``--jobs 1`` and ``--jobs K``,
   and on a local Dask cluster started as an operator would (``dask scheduler`` + ``dask worker`` processes on
   127.0.0.1, torn down at the end): times, speed-up and identical results.

With ``--dock-every 1`` every tile keeps its dock (16 docks at 4x4): a tile's routes are the 1x floor's, so the
routes ratio measures the floor's growth alone.

Usage: ``python benchmarks/bench_scale.py [--tiles 1,2,4] [--repeat 3] [--cell 0.1] [--sample 40]
[--sim-probes 8] [--jobs 2] [--skip-dask] [--dock-every 2]``.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import os
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: the reference floor's pitch (its inner ring), drawing units (cm)
PITCH_X, PITCH_Y = 4476.0, 4000.0
WALL = 24.0


def build_tiling(path: Path, tiles: int, dock_every: int = 2) -> tuple[int, int]:
    """Write the reference warehouse tiled ``tiles x tiles`` to ``path``, a dock in every ``dock_every x dock_every``
    block of tiles (2: issue 21's tiling; 1: a dock in every tile); return (probes, docks)."""
    import ezdxf

    doc = ezdxf.readfile(ROOT / "warehouse_cad" / "warehouse.dxf")
    msp = doc.modelspace()
    originals = list(msp)
    kept = [e for e in originals
            if e.dxftype() not in ("DIMENSION", "MTEXT")
            and not (e.dxftype() == "LWPOLYLINE" and e.dxf.layer == "WALLS")]
    probes = docks = 0
    for col in range(tiles):
        for row in range(tiles):
            dx, dy = col * PITCH_X, row * PITCH_Y
            tag = f"T{col}{row}-" if tiles > 1 else ""
            for entity in kept:
                if entity.dxf.layer == "DOCK" and (col % dock_every or row % dock_every):
                    continue  # one dock per dock_every x dock_every block of tiles
                clone = entity.copy()
                clone.translate(dx, dy, 0.0)
                msp.add_entity(clone)
                if clone.dxftype() == "INSERT":
                    for attrib in clone.attribs:
                        if attrib.dxf.tag in ("ADDRESS", "NAME"):
                            attrib.dxf.text = tag + attrib.dxf.text
                            probes += attrib.dxf.tag == "ADDRESS"
                            docks += attrib.dxf.tag == "NAME"
    for entity in originals:  # the tiles are made of copies; the originals go
        msp.delete_entity(entity)
    width, height = tiles * PITCH_X, tiles * PITCH_Y
    outer = [(-WALL, -WALL), (width + WALL, -WALL), (width + WALL, height + WALL), (-WALL, height + WALL)]
    inner = [(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)]
    for ring in (outer, inner):
        msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": "WALLS"})
    doc.saveas(path)
    return probes, docks


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far, MB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


@dataclasses.dataclass
class Floor:
    """One tiling: its drawing, layout and grid."""

    tiles: int
    config: Any
    layout: Any
    grid: Any
    grid_s: float


def load_floor(tmp: Path, tiles: int, cell_m: float, dock_every: int = 2) -> Floor:
    from firetwin.config import RunConfig
    from firetwin.stages import grid_stage, load_stage

    path = tmp / f"warehouse-{tiles}x{tiles}-{dock_every}.dxf"
    build_tiling(path, tiles, dock_every)
    config = RunConfig(simulate=False, cell_m=cell_m, drawing=str(path))
    layout = load_stage(config)
    t0 = time.perf_counter()
    grid = grid_stage(layout, config).grid
    return Floor(tiles, config, layout, grid, time.perf_counter() - t0)


def coverage_times(floor: Floor) -> tuple[float, float, float, Any]:
    """``(field s, routes s, CPU s, result)`` of one ``coverage(..., sim="none")`` after the grid (the CPU time of
    the whole call, field and routes: on a loaded machine the wall-clock figures grow with the load, this less).

    The responses' lower bounds are left out: coverage computes them only on drawings small enough for the exact
    visibility graph (``firetwin.route.bound_affordable``: the 1x floor, not the tilings), after the routes, so
    with them the CPU time of the 1x call would hold work the others do not, and its ratios would not compare.
    """
    from unittest import mock

    import firetwin.coverage as C

    with mock.patch.object(C, "bound_affordable", lambda layout: False):
        cpu = time.process_time()
        result = C.coverage(floor.layout, floor.config, sim="none", grid=floor.grid)
        cpu = time.process_time() - cpu
    return float(result.timings_s["field"]), float(result.timings_s["routes"]), cpu, result


def measure(floors: dict[int, Floor], repeat: int) -> tuple[dict[int, list[tuple[float, float, float]]], dict[int, int],
                                                            dict[int, Any]]:
    """``(field s, routes s, CPU s)`` of every run per tiling, the runs per round and each tiling's last coverage
    result: ``repeat`` interleaved rounds
    (every tiling sees the same machine load), in each as many runs of a smaller tiling as it has fewer probes
    than the largest (each tiling's median is over about the same time, so the short 1x runs, which one burst
    of load on a shared machine moves by tens of per cent, are not three samples against the 4x4's three)."""
    most = max(len(f.layout.probes) for f in floors.values())
    runs = {t: max(1, most // max(1, len(f.layout.probes))) for t, f in floors.items()}
    for floor in floors.values():
        coverage_times(floor)  # warm: numba, the file cache, the allocator
    times: dict[int, list[tuple[float, float, float]]] = {t: [] for t in floors}
    results: dict[int, Any] = {}
    for _ in range(max(1, repeat)):
        for t, floor in floors.items():
            for _run in range(runs[t]):
                field_s, routes_s, cpu_s, results[t] = coverage_times(floor)
                times[t].append((field_s, routes_s, cpu_s))
    return times, runs, results


def same_routes(floor: Floor, sample: int) -> tuple[int, int, float, float]:
    """On ``sample`` probes (evenly spread): ``(routes compared, differing, batch s, single s)`` of
    ``planner.body.body_plans`` (one field pair) against one ``body_plan`` per probe (fields of its dock alone)."""
    import numpy as np

    from firetwin.dispatch import approach_model, source_field, sources_for
    from firetwin.stages import body_for
    from planner import body as B
    from planner.approach import choose_approach

    layout, grid, config = floor.layout, floor.grid, floor.config
    sources = sources_for(layout)
    field = source_field(grid, sources, config)
    names = sorted(layout.probes)
    names = [names[int(i)] for i in np.linspace(0, len(names) - 1, min(sample, len(names)))]
    goals, serving = [], []
    for name in names:
        approach = choose_approach(grid, field, layout.probes[name], radius_m=config.approach_radius_m,
                                   model=approach_model(config), source_headings=list(sources.headings_rad))
        if approach.reachable and approach.xy is not None:
            goals.append(approach.xy)
            serving.append(approach.source)
    body = body_for(config)
    ready = B.body_grids(layout, grid, body)
    t0 = time.perf_counter()
    batch = B.body_plans(layout, grid, list(sources.xy), goals, body=body, prepared=ready, driven=("smoothed",),
                         start_headings_rad=list(sources.headings_rad), serving=serving)
    batch_s = time.perf_counter() - t0
    differ = 0
    t0 = time.perf_counter()
    for goal, i, got in zip(goals, serving, batch):
        start = grid.cell_to_world(tuple(int(v) for v in field.source_cells[i]))
        try:
            one: Any = B.body_plan(layout, start, goal, body=body, cell_m=grid.cell_m, grid=grid, prepared=ready,
                                   start_heading_rad=sources.headings_rad[i], driven=("smoothed",))
        except B.BodyNoPathError as error:
            one = error
        if isinstance(one, Exception) or isinstance(got, Exception):
            differ += not (type(one) is type(got) and str(one) == str(got))
        else:
            differ += not (np.array_equal(one.raw_cells, got.raw_cells)
                           and np.array_equal(one.smoothed_cells, got.smoothed_cells)
                           and one.smoothed_metrics == got.smoothed_metrics and one.goal_xy == got.goal_xy)
    return len(goals), differ, batch_s, time.perf_counter() - t0


def equal_routes(small: Floor, large: Floor, repeat: int = 3) -> tuple[int, float, float]:
    """The cost of the same route on both floors: every probe of ``small`` (the 1x floor) whose twin in the first
    tile of ``large`` (``T00-`` + its address: the same drawing, the same dock at the same place) gets a route of
    the same length, planned as coverage plans it (``firetwin.dispatch.respond`` on the floor's prepared fields);
    the least CPU time of ``repeat`` interleaved plans each. Returns ``(pairs, small ms/probe, large ms/probe)``:
    the per-probe cost on a larger floor apart from the longer routes its docks serve."""
    from firetwin.dispatch import respond, source_field, sources_for
    from firetwin.stages import prepare_body
    from planner.body import with_sources

    def planner_of(floor: Floor) -> Any:
        layout, grid, config = floor.layout, floor.grid, floor.config
        sources = sources_for(layout)
        field = source_field(grid, sources, config)
        ready = with_sources(prepare_body(layout, grid, config), sources.xy, moves=config.moves, travel=field)

        def plan(address: str) -> tuple[float, float | None]:
            t0 = time.process_time()
            row, _route = respond(address, layout=layout, grid=grid, config=config, sources=sources, field=field,
                                  prepared=ready, bound=False)
            return time.process_time() - t0, row.length_m
        return plan

    on_small, on_large = planner_of(small), planner_of(large)
    names = sorted(small.layout.probes)
    pairs = [a for a in names if (m := on_small(a)[1]) is not None and on_large("T00-" + a)[1] == m]
    best: dict[tuple[str, str], float] = {}
    for _ in range(max(1, repeat)):  # the least of each: the machine's load only adds
        for address in pairs:
            for key, plan, name in (("small", on_small, address), ("large", on_large, "T00-" + address)):
                best[(key, address)] = min(plan(name)[0], best.get((key, address), math.inf))
    if not pairs:
        return 0, math.nan, math.nan
    return (len(pairs), 1000 * statistics.mean(best[("small", a)] for a in pairs),
            1000 * statistics.mean(best[("large", a)] for a in pairs))


def mean_route_m(result: Any) -> float:
    """Mean planned route length of a coverage result's reachable probes, metres."""
    return statistics.mean(p.length_m for p in result.probes if p.reachable and p.length_m is not None)


def route_metres(result: Any) -> tuple[float, float]:
    """``(route metres, distinct route metres)`` per reachable probe: the driven polylines' segments, and those
    counted once however many probes' routes share them (to the millimetre). The distinct metres bound any
    per-probe work that grows with the route (the checks, fillets and pieces along it) from below, even if every
    segment shared by routes were done once for all of them."""
    seen: set[tuple[tuple[float, ...], tuple[float, ...]]] = set()
    total = distinct = 0.0
    routes = [p.waypoints_m for p in result.probes if p.reachable and p.length_m is not None]
    for points in routes:
        rounded = [tuple(round(float(v), 3) for v in q) for q in points]
        for a, b in zip(rounded[:-1], rounded[1:]):
            metres = math.dist(a, b)
            total += metres
            if (a, b) not in seen:
                seen.add((a, b))
                distinct += metres
    return total / len(routes), distinct / len(routes)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@contextlib.contextmanager
def dask_cluster(workers: int) -> Iterator[str]:
    """A local Dask cluster as an operator starts one: ``dask scheduler`` and ``dask worker`` processes on
    127.0.0.1 (bounded: ``workers`` single-threaded worker processes, 1.5 GB each), torn down on exit."""
    from distributed import Client

    dask = shutil.which("dask", path=str(Path(sys.executable).parent)) or "dask"
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        time.sleep(2.0)
        procs.append(subprocess.Popen(
            [dask, "worker", address, "--nworkers", str(workers), "--nthreads", "1", "--host", "127.0.0.1",
             "--no-dashboard", "--memory-limit", "1.5GB"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
        with Client(address, timeout=60) as client:
            client.wait_for_workers(workers, timeout=120)
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def sim_all(floor: Floor, probes: int, jobs: int, skip_dask: bool) -> None:
    """``coverage --sim all`` of ``probes`` probes at --jobs 1, --jobs N and on a local Dask cluster."""
    from firetwin.coverage import coverage

    names = sorted(floor.layout.probes)[:probes]

    def once(**where: Any) -> tuple[float, list[Any]]:
        result = coverage(floor.layout, floor.config, sim="all", probes=names, grid=floor.grid, **where)
        return float(result.timings_s.get("twin", 0.0)), [p.sim for p in result.probes]

    runs = {"--jobs 1": once(jobs=1), f"--jobs {jobs}": once(jobs=jobs)}
    if not skip_dask:
        with dask_cluster(jobs) as address:
            runs[f"dask ({jobs} workers)"] = once(scheduler=address)
    base_s, base = runs["--jobs 1"]
    print(f"\n--sim all, {len(names)} probes of the {floor.tiles}x{floor.tiles} tiling (twin time, one run each):")
    for name, (seconds, sims) in runs.items():
        print(f"  {name:<18} {seconds:7.1f} s  speed-up {base_s / seconds:4.2f}x  identical results: {sims == base}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tiles", default="1,2,4", help="tilings to measure, comma-separated (default 1,2,4)")
    parser.add_argument("--repeat", type=int, default=3, help="coverage runs per tiling (median; default 3)")
    parser.add_argument("--cell", type=float, default=0.10)
    parser.add_argument("--sample", type=int, default=40, help="probes of the largest tiling for the same-routes check")
    parser.add_argument("--sim-probes", type=int, default=0, help="probes driven with --sim all (0: skip)")
    parser.add_argument("--sim-tiles", type=int, default=2, help="the tiling of the --sim all runs (default 2)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--skip-dask", action="store_true")
    parser.add_argument("--dock-every", type=int, default=2, choices=(1, 2),
                        help="a dock in every N x N block of tiles (default 2: issue 21's tiling, 4 docks at 4x4; 1: "
                             "a dock in every tile, so that a tile's routes are the 1x floor's and only the floor grows)")
    opts = parser.parse_args(argv)
    tilings = sorted({int(t) for t in opts.tiles.split(",")})
    from firetwin.stages import ensure_warm

    ensure_warm()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        floors = {t: load_floor(Path(tmp), t, opts.cell, opts.dock_every) for t in tilings}
        times, runs, results = measure(floors, opts.repeat)
        for t, floor in floors.items():
            field_s = statistics.median(v[0] for v in times[t])
            routes_s = statistics.median(v[1] for v in times[t])
            cpu_s = statistics.median(v[2] for v in times[t])
            rows.append((floor, field_s, routes_s, cpu_s, len(floor.layout.probes), len(floor.layout.docks)))
        print(f"coverage --dock all --sim none, cell {opts.cell * 100:g} cm, median of {opts.repeat} interleaved rounds "
              f"(runs per round: {', '.join(f'{t}x{t} {n}' for t, n in runs.items())}; load average "
              f"{os.getloadavg()[0]:.1f} at the end):")
        print(f"{'tiling':>7} {'grid':>11} {'probes':>6} {'docks':>5} {'grid s':>7} {'field s':>7} {'routes s':>8} "
              f"{'ms/probe':>8} {'routes/1x':>9} {'cpu s':>7} {'cpu/1x':>7}")
        base = next((r[2] for r in rows if r[0].tiles == 1), rows[0][2])
        base_cpu = next((r[3] for r in rows if r[0].tiles == 1), rows[0][3])
        for floor, field_s, routes_s, cpu_s, probes, docks in rows:
            shape = f"{floor.grid.shape[0]}x{floor.grid.shape[1]}"
            print(f"{floor.tiles:>5}x{floor.tiles} {shape:>11} {probes:>6} {docks:>5} {floor.grid_s:7.2f} {field_s:7.2f} "
                  f"{routes_s:8.2f} {1000 * routes_s / probes:8.1f} {routes_s / base:9.2f} {cpu_s:7.2f} "
                  f"{cpu_s / base_cpu:7.2f}")
        print(f"peak RSS of this process: {peak_rss_mb():.0f} MB")
        largest = floors[tilings[-1]]
        if 1 in floors and largest.tiles > 1:
            pairs, small_ms, large_ms = equal_routes(floors[1], largest)
            size = f"{largest.tiles}x{largest.tiles}"
            small_m, large_m = mean_route_m(results[1]), mean_route_m(results[largest.tiles])
            print(f"\nthe same route on both floors ({pairs} probes of the 1x floor whose twins in the first tile of the "
                  f"{size} tiling get routes of the same length; least CPU of 3 each): {small_ms:.2f} ms/probe on 1x, "
                  f"{large_ms:.2f} on {size} (x{large_ms / small_ms:.3f}); mean route {small_m:.1f} m on 1x, "
                  f"{large_m:.1f} m on {size} (x{large_m / small_m:.3f}"
                  + (": each of its docks serves four tiles)" if opts.dock_every == 2 else ")"))
            (small_all, small_own), (large_all, large_own) = route_metres(results[1]), route_metres(results[largest.tiles])
            print(f"route metres per probe, and distinct (each segment shared by routes counted once): 1x "
                  f"{small_all:.1f} / {small_own:.1f} m, {size} {large_all:.1f} / {large_own:.1f} m (x{large_all / small_all:.3f} "
                  f"/ x{large_own / small_own:.3f}): per-probe work along the route grows by at least the second "
                  f"figure however much of it the routes share")
        count, differ, batch_s, single_s = same_routes(largest, opts.sample)
        print(f"\nsame routes, {count} probes of the {largest.tiles}x{largest.tiles} tiling: body_plans (one field pair) "
              f"{batch_s:.2f} s, body_plan per probe {single_s:.2f} s; routes that differ: {differ}")
        if opts.sim_probes > 0:
            floor = floors.get(opts.sim_tiles) or load_floor(Path(tmp), opts.sim_tiles, opts.cell, opts.dock_every)
            sim_all(floor, opts.sim_probes, opts.jobs, opts.skip_dask)
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main())
