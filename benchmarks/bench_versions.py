"""Old code against new code in one run: A*, JPS and the coverage routes, alternating the two versions.

A refactor must keep the planner's timings (issue 16: within 5 %). This script checks an older commit out into a
temporary git worktree, then times the same jobs in fresh interpreter processes, alternating old and new, each
after a warm-up (the numba kernels loaded); it prints the medians and the new/old ratio of each job.

    python benchmarks/bench_versions.py --old af8c4fe --runs 5

Jobs (reference warehouse, DOCK-A): ``astar`` and ``jps`` plan to the farthest probe on the 5 cm travel grid
(``planner.plan``, the search alone); ``coverage`` is ``coverage(..., sim="none")`` at 10 cm (``timings_s.routes``:
every probe's route after the grid and the cost field).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: the job each process runs, printing one JSON line of seconds
JOB = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
import planner
from firetwin.config import RunConfig
from firetwin.coverage import coverage
from firetwin.stages import grid_stage, load_stage
job = sys.argv[2]
if job == "coverage":
    config = RunConfig(simulate=False)
    layout = load_stage(config)
    grid = grid_stage(layout, config).grid
    coverage(layout, config, grid=grid, sim="none", probes="P-001")      # warm-up
    print(json.dumps(coverage(layout, config, grid=grid, sim="none").timings_s["routes"]))
else:
    config = RunConfig(simulate=False, cell_m=0.05)
    layout = load_stage(config)
    grid = grid_stage(layout, config).grid
    start, goal = layout.docks["DOCK-A"][:2], layout.probes["P-037"]
    start = tuple(grid.cell_to_world(planner.nearest_free_cell(grid, start)[0]))
    goal = tuple(grid.cell_to_world(planner.nearest_free_cell(grid, goal)[0]))
    algorithm = "jps" if job == "jps" else "astar"
    planner.plan(grid, start, goal, algorithm=algorithm)                   # warm-up
    times = []
    for _ in range(5):
        result = planner.plan(grid, start, goal, algorithm=algorithm)
        times.append(result.search_time_s)
    times.sort()
    print(json.dumps(times[len(times) // 2]))
"""


def _time(tree: Path, job: str) -> float:
    done = subprocess.run([sys.executable, "-c", JOB, str(tree), job], cwd=tree, capture_output=True, text=True,
                          check=True, env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"})
    return float(json.loads(done.stdout.strip().splitlines()[-1]))


def main(argv: list[str] | None = None) -> int:
    """Print the medians of old and new and their ratio per job."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--old", required=True, help="the older commit (e.g. the one before the refactor)")
    parser.add_argument("--runs", type=int, default=5, help="alternations per job (default 5)")
    parser.add_argument("--jobs", default="astar,jps,coverage", help="which jobs (default astar,jps,coverage)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="firetwin-old-") as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(old), args.old], check=True)
        try:
            for job in args.jobs.split(","):
                times: dict[str, list[float]] = {"old": [], "new": []}
                for _ in range(args.runs):
                    for name, tree in (("old", old), ("new", ROOT)):
                        times[name].append(_time(tree, job))
                o, n = statistics.median(times["old"]), statistics.median(times["new"])
                print(f"{job:<9} old {o * 1000:9.2f} ms  new {n * 1000:9.2f} ms  new/old {n / o:5.3f}  "
                      f"(median of {args.runs}, alternating)")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], check=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
