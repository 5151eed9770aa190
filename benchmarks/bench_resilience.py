"""Resilience and re-planning figures on the reference warehouse (issue 20).

Figures printed:

1. passages found (``planner.passages.find_passages`` on the travel grid) and the time to find them;
2. a full N-1 run (``firetwin.resilience.resilience``, every passage blocked in turn) at the cell size: wall time
   (median of ``--repeat`` runs) at ``--jobs 1`` and ``--jobs 2``, routes planned again, single points of failure
   found (probes a single passage cuts off, and the passages doing it);
3. the re-plan delay: the planner call of each re-plan (wall clock) and the sim time from detection to standstill,
   for a box dropped on the route of ``--probe`` (``firetwin.replanning.replan_run``).

Usage: ``python benchmarks/bench_resilience.py [--cell 0.1] [--repeat 1] [--probe P-017]
[--obstacle 3:5.3,28.2,6.6,29.2] [--skip-twin]``.
"""
from __future__ import annotations

import argparse
import dataclasses
import statistics
import time


def main() -> None:
    from firetwin.config import RunConfig
    from firetwin.dispatch import sources_for
    from firetwin.resilience import resilience
    from firetwin.stages import grid_stage, load_stage
    from planner.passages import find_passages

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cell", type=float, default=0.1)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--probe", default="P-017")
    parser.add_argument("--obstacle", default="3:5.3,28.2,6.6,29.2")
    parser.add_argument("--skip-twin", action="store_true")
    args = parser.parse_args()
    config = dataclasses.replace(RunConfig(simulate=False), cell_m=args.cell)
    layout = load_stage(config)
    grid = grid_stage(layout, config).grid
    t0 = time.perf_counter()
    passages = find_passages(grid, layout, docks_xy=list(sources_for(layout).xy))
    print(f"passages at {args.cell * 100:g} cm: {len(passages)} ({time.perf_counter() - t0:.2f} s to find them)")
    for jobs in (1, 2):
        times, result = [], None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            result = resilience(layout, config, grid=grid, max_response_s=60.0, fail_on=("single-point",), jobs=jobs)
            times.append(time.perf_counter() - t0)
        assert result is not None
        single = result.single_points
        cutting = sorted({pid for ids in single.values() for pid in ids})
        print(f"N-1 at --jobs {jobs}: median {statistics.median(times):.1f} s over {args.repeat} run(s); "
              f"{sum(i.rerouted for i in result.passages)} routes planned again; {len(single)} probes with a single "
              f"point of failure, in {len(cutting)} passage(s): "
              + "; ".join(f"{i.passage.id} {i.passage.name} ({len(i.lost)} lost)" for i in result.passages
                          if i.passage.id in cutting))
    if args.skip_twin:
        return
    from firetwin.replanning import replan_run
    from twin.replan import parse_obstacle_at

    report = replan_run(layout, config, args.probe, [parse_obstacle_at(args.obstacle)])
    run = report.run
    print(f"re-plan {args.probe} with a box {args.obstacle}: {len(run.replans)} re-plan(s); planner call "
          + ", ".join(f"{r.planning_s * 1000:.0f} ms" for r in run.replans)
          + "; detection to standstill " + ", ".join(f"{r.braking_s:.2f} s" for r in run.replans)
          + f"; arrival {run.time_s:.1f} s vs {report.baseline_time_s:.1f} s without (lost "
          + ("-" if report.time_lost_s is None else f"{report.time_lost_s:.1f} s")
          + f"); body clearance {run.min_clearance_m:.3f} m; {'PASSED' if report.passed else 'FAILED'}")


if __name__ == "__main__":
    main()
