"""Coverage and dispatch speed on the reference warehouse (medians of repeated runs, comparisons in the same run).

Figures printed:

1. all probes without the twin, after the grid (``firetwin.coverage.coverage(..., sim="none")``): target < 0.5 s;
2. one alarm in a warm process with the grid built (``firetwin.dispatch.dispatch``, no twin): target <= 20 ms;
   with and without a kept cost field of the docks; and from a warm ``firetwin.RoutePlanner`` (its fields kept):
   the route, its timed route (the dispatched one) and the lower bound, target <= 50 ms (issue 19);
3. ``firetwin coverage --sim none`` wall time against a one-route ``firetwin plan`` of the same drawing
   (separate processes, same interpreter start-up): target ratio < 1.5;
4. the twin for the N slowest probes at ``--jobs 1`` and ``--jobs 2``: the speed-up;
5. with ``--band``: every probe driven (``sim="all"``, ``--jobs 2``): the twin's time over the dispatched route's
   estimate (min / median / max, per route method), which the gate's band ``firetwin.verdict.TWIN_OVER_ESTIMATE``
   must contain, and the response over its lower bound.

Usage: ``python benchmarks/bench_coverage.py [--repeat 5] [--cell 0.1] [--twin-probes 10] [--skip-twin] [--band]
[--only-band]``.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable



def median_time(fn: Callable[[], object], repeat: int) -> tuple[float, list[float]]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def cli_wall(args: list[str], repeat: int) -> float:
    def once() -> None:
        done = subprocess.run([sys.executable, "-m", "firetwin.cli", *args], capture_output=True, text=True)
        if done.returncode not in (0, 1):  # 1 is a verdict (coverage --sim none leaves probes to the twin), not an error
            raise RuntimeError(f"firetwin {' '.join(args)}: exit {done.returncode}: {done.stderr.strip()}")

    once()  # numba's disk cache and the OS file cache are warm for every measured run
    return median_time(once, repeat)[0]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--cell", type=float, default=0.10)
    parser.add_argument("--twin-probes", type=int, default=10)
    parser.add_argument("--skip-twin", action="store_true")
    parser.add_argument("--band", action="store_true", help="also drive every probe: twin / estimate range")
    parser.add_argument("--only-band", action="store_true", help="only figure 5")
    opts = parser.parse_args()
    repeat = max(5, opts.repeat)

    from firetwin.config import RunConfig
    from firetwin.coverage import coverage
    from firetwin.dispatch import dispatch, source_field, sources_for
    from firetwin.stages import ensure_warm, grid_stage, load_stage, prepare_body

    config = RunConfig(simulate=False, cell_m=opts.cell)
    layout = load_stage(config)
    built = grid_stage(layout, config)
    grid = built.grid
    ensure_warm()
    coverage(layout, config, grid=grid, sim="none")  # compile/load the kernels
    print(f"reference warehouse: {len(layout.probes)} probes, grid {grid.shape[1]} x {grid.shape[0]} cells of "
          f"{opts.cell * 100:g} cm (grid built in {built.time_s:.3f} s), {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}")
    if opts.only_band:
        return band(layout, config, grid)

    med, _ = median_time(lambda: coverage(layout, config, grid=grid, sim="none"), repeat)
    print(f"1. all probes, no twin, after the grid: median {med:.3f} s (target < 0.5 s)")

    addresses = sorted(layout.probes)
    sources = sources_for(layout)
    field = source_field(grid, sources, config)
    prepared = prepare_body(layout, grid, config)  # what a warm dispatcher keeps beside its grid
    per_alarm, per_alarm_field, per_alarm_cold = [], [], []
    for _ in range(repeat):
        for address in addresses:
            t0 = time.perf_counter()
            dispatch(address, layout=layout, grid=grid, config=config, prepared=prepared)
            per_alarm.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            dispatch(address, layout=layout, grid=grid, config=config, field=field, prepared=prepared)
            per_alarm_field.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            dispatch(address, layout=layout, grid=grid, config=config)
            per_alarm_cold.append(time.perf_counter() - t0)
    print(f"2. one alarm, warm, grid and body grids built, no twin: median {statistics.median(per_alarm) * 1000:.1f} "
          f"ms (max {max(per_alarm) * 1000:.1f} ms) over {len(per_alarm)} alarms; with the docks' cost field kept: "
          f"median {statistics.median(per_alarm_field) * 1000:.1f} ms (max {max(per_alarm_field) * 1000:.1f} ms) "
          f"(target <= 20 ms); with only the grid kept: median {statistics.median(per_alarm_cold) * 1000:.1f} ms")

    import firetwin

    planner = firetwin.RoutePlanner(layout=layout, simulate=False, cell_m=opts.cell)
    for address in addresses:  # its fields and the lower bound's visibility graph are kept after the first alarms
        planner.alarm(address)
    kept, kept_cpu = [], []
    for _ in range(repeat):
        for address in addresses:
            t0, c0 = time.perf_counter(), time.process_time()
            planner.alarm(address)
            kept.append(time.perf_counter() - t0)
            kept_cpu.append(time.process_time() - c0)
    print(f"   firetwin.RoutePlanner.alarm (route, its timed route and the lower bound; no twin): median "
          f"{statistics.median(kept) * 1000:.1f} ms (max {max(kept) * 1000:.1f} ms) wall, median "
          f"{statistics.median(kept_cpu) * 1000:.1f} ms CPU over {len(kept)} alarms (issue 19 target <= 50 ms)")

    with tempfile.TemporaryDirectory() as tmp:
        plan_s = cli_wall(["plan", "--quiet", "--out", str(Path(tmp) / "plan"), "--cell", str(opts.cell)], repeat)
        cov_s = cli_wall(["coverage", "--sim", "none", "--quiet", "--out", str(Path(tmp) / "cov"),
                          "--cell", str(opts.cell)], repeat)
    print(f"3. wall time: firetwin plan (one route) {plan_s:.2f} s, firetwin coverage --sim none (all "
          f"{len(layout.probes)} probes) {cov_s:.2f} s: ratio {cov_s / plan_s:.2f} (target < 1.5)")

    if not opts.skip_twin:
        twin = dataclasses.replace(config, simulate=True)
        selection = f"worst:{opts.twin_probes}"
        cpu: dict[int, float] = {}

        def timed(jobs: int) -> float:
            before = os.times()
            wall = median_time(lambda: coverage(layout, twin, grid=grid, sim=selection, jobs=jobs), repeat)[0]
            after = os.times()
            used = (after.user + after.system + after.children_user + after.children_system
                    - before.user - before.system - before.children_user - before.children_system)
            cpu[jobs] = used / repeat
            return wall

        one, two = timed(1), timed(2)
        print(f"4. the twin for the {opts.twin_probes} slowest probes: --jobs 1 {one:.2f} s, --jobs 2 {two:.2f} s: "
              f"speed-up {one / two:.2f}x (CPU per run {cpu[1]:.1f} s and {cpu[2]:.1f} s; load average now "
              f"{os.getloadavg()[0]:.2f}: with the cores busy elsewhere the pool cannot be faster)")
    if opts.band:
        band(layout, config, grid)
    return 0


def band(layout: object, config: object, grid: object) -> int:
    """Figure 5: every probe driven; twin / estimate per route method and response / bound."""
    from firetwin.coverage import coverage
    from firetwin.verdict import estimate_band

    twin = dataclasses.replace(config, simulate=True)  # type: ignore[type-var]
    result = coverage(layout, twin, grid=grid, sim="all", jobs=2)  # type: ignore[arg-type]
    by_method: dict[str, list[float]] = {}
    bounds: list[float] = []
    for p in result.probes:
        if p.sim is None or not p.estimated_response_s:
            continue
        by_method.setdefault(p.route_method, []).append(p.sim.time_s / p.estimated_response_s)
        if p.bound_ratio is not None and (p.length_m or 0.0) >= 5.0:
            bounds.append(p.bound_ratio)
    for method, ratios in sorted(by_method.items()):
        low, high = estimate_band(method)
        print(f"5. twin / estimate, {len(ratios)} probes on the {method} route: min {min(ratios):.4f}, median "
              f"{statistics.median(ratios):.4f}, max {max(ratios):.4f} (the gate's band {low:g}-{high:g})")
    if bounds:
        print(f"   twin / lower bound over the {len(bounds)} routes of 5 m or more: median {statistics.median(bounds):.3f}, "
              f"max {max(bounds):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
