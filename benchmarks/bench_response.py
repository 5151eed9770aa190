"""Response time against its physical lower bound, per probe: the paper's route and the timed route side by side.

For every probe of the reference warehouse (DOCK-A -> the approach point that ``alarm`` / ``coverage`` choose), at
each cell size:

* **paper**: the smoothed route (improved 8-way A* + inflection-first Floyd) driven by the twin's path follower
  (rotations in place above 30 deg) plus the final rotation to face the probe, exactly as ``alarm`` drives it
  (:func:`firetwin.dispatch.run_twin_task`);
* **timed**: the same planned polyline as :func:`planner.timed.timed_route` makes it (arcs whose swept footprint
  keeps safety + tracking margin, rotations only where no arc fits, the time-optimal speed profile) driven by
  :class:`twin.controller.TimedFollower` in the twin, the final rotation included in the physics run;
* **bound**: the exact any-angle shortest path of the centre at clearance ``width / 2 + safety`` (0.45 m) from the
  same start to the same approach point (:func:`planner.timed_graph.response_lower_bound`: visibility graph on the
  shapely geometry, Dijkstra), with the rest-to-rest trapezoid at ``v_max`` / ``a_max``: no body-safe route is
  shorter and none faster (turns and rotations cost nothing in it).

Printed per probe: bound length/time, paper and timed twin time, their ratios to the bound, the timed route's
kinematic estimate and its error against the twin, body clearances, collisions; then medians / maxima against the
issue-19 targets (twin time / bound <= 1.10 median over all probes, <= 1.25 worst over routes of 5 m or more,
body clearance >= safety, no collision, estimate within 3 %) and the planning time of the timed route (warm).

With ``--tiling 4``: the timed route of every probe of the reference warehouse tiled 4 x 4 (672 probes, from
``benchmarks/bench_scale.py``), planning time per probe and in total, no twin (the cost per probe must not grow with
the floor).

Exit code 1 (naming them on stderr) when a twin run did not reach its probe, touched an obstacle or let the body
come closer than the safety distance: the check of every probe's twin run that the test suite makes on a sample
(``tests/firetwin/_sample.py``).

Usage: ``python benchmarks/bench_response.py [--cells 0.1,0.05] [--jobs 2] [--probes P-001,P-030] [--tiling 4]``.
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

_STATE: dict[str, Any] = {}


def _setup(cell_m: float) -> None:
    from firetwin.config import RunConfig
    from firetwin.dispatch import source_field, sources_for
    from firetwin.stages import ensure_warm, grid_stage, load_stage, prepare_body
    from planner.body import ObstacleIndex

    config = RunConfig(simulate=False, cell_m=cell_m)
    layout = load_stage(config)
    grid = grid_stage(layout, config).grid
    ensure_warm()
    sources = sources_for(layout)
    _STATE.update(config=config, layout=layout, grid=grid, sources=sources, index=ObstacleIndex(layout.obstacles),
                  field=source_field(grid, sources, config), prepared=prepare_body(layout, grid, config))


def _plan(address: str) -> tuple[Any, Any, float]:
    """The probe's route (as ``alarm`` plans it), its timed route and the timed route's planning time (s)."""
    import numpy as np

    from firetwin.dispatch import respond
    from firetwin.stages import body_for
    from planner.timed import timed_route
    from twin.types import RobotSpec

    config, layout = _STATE["config"], _STATE["layout"]
    _response, route = respond(address, layout=layout, grid=_STATE["grid"], config=config, sources=_STATE["sources"],
                               field=_STATE["field"], prepared=_STATE["prepared"])
    if route is None:
        raise SystemExit(f"probe {address} is unreachable: {_response}")
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    margin = body_for(config).tracking_margin_m
    planned = np.asarray(route.planned_xy, dtype=float)
    args = (layout, planned, route.start.heading_rad, route.goal.facing_rad, robot, config.safety_m)
    if not _STATE.get("warm"):  # the first call of a process loads the compiled kernels and indexes the edges
        timed_route(*args, tracking_margin_m=margin, index=_STATE["index"])
        _STATE["warm"] = True
    t0, c0 = time.perf_counter(), time.process_time()
    timed = timed_route(*args, tracking_margin_m=margin, index=_STATE["index"])
    plan_s = time.perf_counter() - t0
    _STATE["plan_cpu_s"] = time.process_time() - c0  # the process's own CPU time: what a loaded machine hides
    t0 = time.perf_counter()  # the same with the route's own driven polyline (what a caller holding it passes)
    given = timed_route(*args, tracking_margin_m=margin, index=_STATE["index"], driven_xy=route.driven_xy)
    _STATE["plan_given_s"] = time.perf_counter() - t0
    if abs(given.profile_time_s - timed.profile_time_s) > 1e-9:
        raise SystemExit(f"probe {address}: the route's driven polyline gives another timed route "
                         f"({given.profile_time_s:.3f} s against {timed.profile_time_s:.3f} s)")
    return route, timed, plan_s


def _probe(address: str) -> dict[str, Any]:
    import numpy as np

    from firetwin.route import drive_as_given, face_the_probe
    from firetwin.stages import drive_stage, follower_for
    from planner.timed_graph import response_lower_bound
    from twin.scene import Scene
    from twin.sim import simulate
    from twin.types import RobotSpec

    config, layout = _STATE["config"], _STATE["layout"]
    route, timed, plan_s = _plan(address)
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    planned = np.asarray(route.planned_xy, dtype=float)
    heading = route.start.heading_rad
    length, bound = response_lower_bound(layout.obstacles, layout.bounds, planned[0], route.goal.xy,
                                         clearance_m=robot.width_m / 2 + config.safety_m, v_max=robot.v_max,
                                         a_max=robot.a_max)
    with Scene(layout, dt=config.dt) as scene:
        # the paper's route with the paper's follower, then the rotation to face the probe (firetwin.route's
        # drive_route as it drives the paper's route; written out so that it stays the paper's whatever alarm drives)
        paper = drive_stage(layout, np.asarray(route.driven_xy, dtype=float), config, heading_rad=heading,
                            scene=scene, follower=drive_as_given(follower_for(config)))
        if route.goal.probe_xy is not None:
            paper = face_the_probe(layout, paper, route.goal.probe_xy, config)
    with Scene(layout, dt=config.dt) as scene:
        sim = simulate(layout, planned, robot, dt=config.dt, max_time_s=config.max_time_s, start_heading_rad=heading,
                       scene=scene, timed=timed)
    return dict(address=address, bound_length=length, bound=bound, paper=paper.time_s,
                paper_clearance=paper.min_clearance_m, paper_collisions=len(paper.collisions),
                paper_reached=paper.reached, timed=sim.time_s, timed_clearance=sim.min_clearance_m,
                timed_collisions=len(sim.collisions), timed_reached=sim.reached, estimate=timed.estimate_s,
                rotations=timed.rotations, plan_s=plan_s, plan_cpu_s=_STATE["plan_cpu_s"],
                plan_given_s=_STATE["plan_given_s"],
                cross_track=sim.max_cross_track_m,
                paper_estimate=route.estimate_s)


def _summary(rows: list[dict[str, Any]], safety_m: float) -> list[str]:
    def ratio(key: str, subset: list[dict[str, Any]]) -> list[float]:
        return [r[key] / r["bound"] for r in subset if math.isfinite(r["bound"]) and r["bound"] > 0]

    long = [r for r in rows if r["bound_length"] >= 5.0]
    est = [abs(r["estimate"] / r["timed"] - 1) for r in rows if r["timed"] > 0]
    lines = []
    for key in ("paper", "timed"):
        all_r, long_r = ratio(key, rows), ratio(key, long)
        lines.append(f"  {key:5s} twin/bound: median {statistics.median(all_r):.3f} (target <= 1.10), max "
                     f"{max(all_r):.3f}; routes >= 5 m: max {max(long_r):.3f} (target <= 1.25)")
    lines.append(f"  timed estimate vs twin: median |error| {100 * statistics.median(est):.2f} %, max "
                 f"{100 * max(est):.2f} % (target <= 3 %)")
    for key in ("paper", "timed"):
        clearance = min(r[f"{key}_clearance"] for r in rows)
        collisions = sum(r[f"{key}_collisions"] for r in rows)
        reached = sum(bool(r[f"{key}_reached"]) for r in rows)
        lines.append(f"  {key:5s} body clearance min {clearance:.3f} m (safety {safety_m:g} m: "
                     f"{'ok' if clearance >= safety_m - 1e-3 else 'BELOW'} at the verdict's 1 mm tolerance), "
                     f"collisions {collisions}, reached "
                     f"{reached}/{len(rows)}")
    plan = [r["plan_s"] for r in rows]
    cpu = [r["plan_cpu_s"] for r in rows]
    given = [r["plan_given_s"] for r in rows]
    lines.append(f"  timed-route planning per probe (planner.timed.timed_route, warm, after the alarm's plan): median "
                 f"{1000 * statistics.median(plan):.1f} ms, max {1000 * max(plan):.1f} ms wall (CPU time median "
                 f"{1000 * statistics.median(cpu):.1f} ms, max {1000 * max(cpu):.1f} ms; target median <= 6 ms, "
                 f"max <= 20 ms idle); given the route's driven polyline (driven_xy=): median "
                 f"{1000 * statistics.median(given):.1f} ms, max {1000 * max(given):.1f} ms wall")
    lines.append(f"  rotations in place per timed route: median {statistics.median(r['rotations'] for r in rows):g}, "
                 f"max {max(r['rotations'] for r in rows)}")
    return lines


def _row(r: dict[str, Any]) -> str:
    return (f"{r['address']:6s} {r['bound_length']:8.2f} {r['bound']:8.2f} {r['paper']:8.2f} "
            f"{r['paper'] / r['bound']:6.3f} {r['timed']:8.2f} {r['timed'] / r['bound']:6.3f} {r['estimate']:7.2f} "
            f"{100 * (r['estimate'] / r['timed'] - 1):6.2f} {r['paper_clearance']:6.3f} {r['timed_clearance']:6.3f} "
            f"{r['paper_collisions'] + r['timed_collisions']:4d} {r['rotations']:5d}")


def _tiling(tiles: int, cell_m: float) -> list[str]:
    """The timed route of every probe of the reference warehouse tiled ``tiles x tiles``
    (:func:`bench_scale.build_tiling`): planning time per probe (warm) and in total, with and without the route's
    driven polyline; no twin."""
    import tempfile
    from pathlib import Path

    import numpy as np

    import firetwin
    from bench_scale import build_tiling
    from firetwin.stages import body_for
    from planner.body import ObstacleIndex
    from planner.timed import timed_route
    from twin.types import RobotSpec

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"warehouse-{tiles}x{tiles}.dxf"
        probes, _docks = build_tiling(path, tiles)
        t0 = time.perf_counter()
        planner = firetwin.RoutePlanner(path, simulate=False, cell_m=cell_m)
        routes = []
        for address in sorted(planner.layout.probes):
            try:
                routes.append(planner.route(address))
            except Exception as error:  # noqa: BLE001 - a benchmark: count it and go on
                print(f"  {address}: no route ({error})")
        plan_s = time.perf_counter() - t0
    config, layout = planner.config, planner.layout
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    margin = body_for(config).tracking_margin_m
    index = ObstacleIndex(layout.obstacles)
    times: dict[str, list[float]] = {"planned": [], "driven": [], "planned cpu": [], "driven cpu": []}
    for k, route in enumerate([routes[0], *routes]):  # the first call warms the kernels and the edge index
        args = (layout, np.asarray(route.planned_xy, dtype=float), route.start.heading_rad, route.goal.facing_rad,
                robot, config.safety_m)
        for key, extra in (("planned", {}), ("driven", {"driven_xy": route.driven_xy})):
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                timed_route(*args, tracking_margin_m=margin, index=index, **extra)
            except ValueError:
                pass
            if k:
                times[key].append(time.perf_counter() - t0)
                times[key + " cpu"].append(time.process_time() - c0)
    lines = [f"\ntiling {tiles}x{tiles} at {cell_m * 100:g} cm: {probes} probes, {len(routes)} routes planned "
             f"({plan_s:.1f} s for the grids, fields and routes)"]
    for key, label in (("planned", "from the planned polyline"), ("driven", "given the driven polyline")):
        t, c = times[key], times[key + " cpu"]
        lines.append(f"  timed routes {label}: median {1000 * statistics.median(t):.1f} ms, max {1000 * max(t):.1f} ms,"
                     f" total {sum(t):.2f} s wall (CPU time: median {1000 * statistics.median(c):.1f} ms, max "
                     f"{1000 * max(c):.1f} ms, total {sum(c):.2f} s; target <= 3 s for all probes)")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cells", default="0.1,0.05")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--probes", default="")
    parser.add_argument("--tiling", type=int, default=0, help="also time the timed routes of every probe of the "
                        "reference warehouse tiled N x N (benchmarks/bench_scale.py), at the first cell size")
    opts = parser.parse_args()
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}, jobs {opts.jobs}")
    failed: list[str] = []
    for cell in (float(c) for c in opts.cells.split(",")):
        _setup(cell)
        addresses = [a.strip() for a in opts.probes.split(",") if a.strip()] or sorted(_STATE["layout"].probes)
        t0 = time.perf_counter()
        print(f"\ncell {cell * 100:g} cm ({len(addresses)} probes)")
        print(f"{'probe':6s} {'bound m':>8s} {'bound s':>8s} {'paper s':>8s} {'ratio':>6s} {'timed s':>8s} {'ratio':>6s} "
              f"{'est s':>7s} {'err %':>6s} {'clr p':>6s} {'clr t':>6s} {'coll':>4s} {'spins':>5s}")
        rows = []
        with ProcessPoolExecutor(max_workers=opts.jobs, initializer=_setup, initargs=(cell,)) as pool:
            for r in pool.map(_probe, addresses):  # printed as they come (in probe order)
                rows.append(r)
                print(_row(r), flush=True)
        print(f"  ({time.perf_counter() - t0:.0f} s wall)")
        for line in _summary(rows, _STATE["config"].safety_m):
            print(line)
        sys.stdout.flush()
        failed += _failed(rows, _STATE["config"].safety_m)
    if opts.tiling:
        for line in _tiling(opts.tiling, float(opts.cells.split(",")[0])):
            print(line, flush=True)
    if failed:
        print(f"FAILED: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


def _failed(rows: list[dict[str, Any]], safety_m: float) -> list[str]:
    """``probe (route)`` of every twin run that did not reach its probe, touched an obstacle or let the body come
    closer than the safety distance (the verdict's 1 mm tolerance): the exit code's reason."""
    return [f"{r['address']} ({key})" for r in rows for key in ("paper", "timed")
            if not (r[f"{key}_reached"] and r[f"{key}_collisions"] == 0 and r[f"{key}_clearance"] >= safety_m - 1e-3)]


if __name__ == "__main__":
    raise SystemExit(main())
