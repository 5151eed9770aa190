"""firetwin.executor.run_tasks: same results in task order in-process, in a spawn pool and on a Dask cluster."""
from __future__ import annotations

import math
from pathlib import Path
import operator

import pytest

from basis.errors import ConfigError
from firetwin.executor import resolve_jobs, run_tasks

# stdlib functions: picklable by reference in any worker, whatever the test import mode
TASKS = [(3, 4), (5, 12), (8, 15), (7, 24), (20, 21)]


def _hypot(pair: tuple[int, int]) -> float:  # only for jobs=1 (a test-module function)
    return math.hypot(*pair)


def test_inline_runs_in_order_and_reports_progress() -> None:
    calls: list[tuple[int, int]] = []
    assert run_tasks(_hypot, TASKS, jobs=1, progress=lambda d, t: calls.append((d, t))) == [5.0, 13.0, 17.0, 25.0, 29.0]
    assert calls == [(0, 5), (1, 5), (2, 5), (3, 5), (4, 5), (5, 5)]


def test_pool_gives_the_inline_results_in_task_order() -> None:
    values = list(range(40, 0, -1))
    calls: list[tuple[int, int]] = []
    pooled = run_tasks(math.factorial, values, jobs=2, progress=lambda d, t: calls.append((d, t)))
    assert pooled == [math.factorial(v) for v in values]
    assert calls[0] == (0, 40) and calls[-1] == (40, 40) and [d for d, _ in calls] == list(range(41))


def test_a_failing_task_re_raises_its_error() -> None:
    with pytest.raises(ValueError, match="math domain error"):
        run_tasks(math.sqrt, [4.0, -1.0, 9.0], jobs=2)
    with pytest.raises(ValueError, match="math domain error"):
        run_tasks(math.sqrt, [4.0, -1.0], jobs=1)


def test_empty_and_single_task() -> None:
    assert run_tasks(math.sqrt, [], jobs=4) == []
    assert run_tasks(math.sqrt, [9.0], jobs=4) == [3.0]


@pytest.mark.parametrize("jobs", [0, -2, True, 1.5, "2"])
def test_bad_jobs_are_config_errors(jobs: object) -> None:
    with pytest.raises(ConfigError, match="jobs"):
        run_tasks(math.sqrt, [1.0], jobs=jobs)  # type: ignore[arg-type]


def test_default_jobs_is_every_core() -> None:
    assert resolve_jobs(None) >= 1 and resolve_jobs(3) == 3


def test_unreachable_scheduler_is_a_config_error(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("distributed")
    monkeypatch.setattr("firetwin.executor.SCHEDULER_TIMEOUT_S", 1.0)  # nothing listens there: give up sooner
    with pytest.raises(ConfigError, match="cannot connect to tcp://127.0.0.1:9"):
        run_tasks(math.sqrt, [1.0], scheduler="tcp://127.0.0.1:9")


def test_dask_local_cluster_gives_the_local_results(dask_scheduler: str) -> None:
    local = run_tasks(operator.index, list(range(10)), jobs=1)
    calls: list[tuple[int, int]] = []
    remote = run_tasks(operator.index, list(range(10)), scheduler=dask_scheduler,
                       progress=lambda d, t: calls.append((d, t)))
    assert remote == local
    assert calls[-1] == (10, 10)
    with pytest.raises(ValueError, match="math domain error"):
        run_tasks(math.sqrt, [1.0, -1.0], scheduler=dask_scheduler)


def _wait_until_sleeping(pid: int, *, workers: int, at_most_s: float) -> None:
    """Wait until ``workers`` spawned worker processes of ``pid`` sleep in ``time.sleep`` (their kernel wait channel,
    ``/proc/PID/wchan``, is a nanosleep: they are in their tasks, about 0.3 s after the pool starts), or
    ``at_most_s`` (where /proc or the wait channel cannot be read: the fixed wait this replaces)."""
    import time

    end = time.monotonic() + at_most_s
    while time.monotonic() < end:
        asleep = 0
        for entry in Path("/proc").iterdir() if Path("/proc").is_dir() else ():
            try:
                if entry.name.isdigit() and (entry / "stat").read_text().split(")")[-1].split()[1] == str(pid) \
                        and b"spawn_main" in (entry / "cmdline").read_bytes() \
                        and "nanosleep" in (entry / "wchan").read_text():
                    asleep += 1
            except OSError:
                continue
        if asleep >= workers:
            return
        time.sleep(0.02)


def test_ctrl_c_stops_the_pool_at_once() -> None:
    import signal
    import subprocess
    import sys
    import time

    script = ("import time; from firetwin.executor import run_tasks\n"
              "try:\n"
              "    run_tasks(time.sleep, [60.0] * 4, jobs=2, progress=lambda d, t: print('started', flush=True))\n"
              "except KeyboardInterrupt:\n"
              "    print('interrupted', flush=True)\n")
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "started"
    _wait_until_sleeping(child.pid, workers=2, at_most_s=3.0)  # the spawned workers are sleeping in their tasks
    t0 = time.perf_counter()
    child.send_signal(signal.SIGINT)  # only the caller: its handler must stop the workers
    out, _ = child.communicate(timeout=30)
    assert "interrupted" in out and time.perf_counter() - t0 < 15, "the pool did not wait for the 60 s tasks"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the worker processes from /proc")
def test_the_workers_die_with_a_killed_parent() -> None:
    """A parent killed outright (SIGKILL: no handler of it runs) leaves no worker running its task: each worker
    dies with its parent (PR_SET_PDEATHSIG)."""
    import subprocess
    import sys
    import time

    script = ("import time; from firetwin.executor import run_tasks\n"
              "run_tasks(time.sleep, [60.0] * 2, jobs=2, progress=lambda d, t: print('started', flush=True))\n")
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert child.stdout is not None and child.stdout.readline().strip() == "started"

    def workers() -> list[int]:
        found = []
        for entry in Path("/proc").iterdir():
            try:
                if entry.name.isdigit() and (entry / "stat").read_text().split(")")[-1].split()[1] == str(child.pid) \
                        and b"spawn_main" in (entry / "cmdline").read_bytes():
                    found.append(int(entry.name))
            except OSError:
                continue
        return found

    deadline = time.monotonic() + 60
    while len(started := workers()) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(started) == 2, "the pool never started"
    child.kill()
    child.wait(timeout=30)
    def running(pid: int) -> bool:  # a zombie (ended, not yet reaped by init) is not running
        try:
            return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
        except OSError:
            return False

    deadline = time.monotonic() + 15
    while any(running(w) for w in started) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [w for w in started if running(w)], "a worker outlived its killed parent"
