"""The first ``firetwin run`` after an install against a warm run: wall and CPU time, and the first line on stderr.

A "cold" run gets an empty numba cache (``NUMBA_CACHE_DIR`` set to a new folder: what a fresh install has); a warm
run reuses the cache a cold run filled. Each mode runs ``--repeat`` times, interleaved (cold, serial, warm, ...) so
that a change in the machine's load hits every mode alike; the medians are printed. CPU is user + system time of
the run and every process it started (the compile workers included).

    python benchmarks/bench_first_run.py [--repeat 3] [--out-dir /tmp/bench-first-run]

Last, one more cold run with stderr on a pseudo-terminal says when its first line and the compile's progress line
came.

Modes: ``cold`` (the parallel first-run compile of :mod:`firetwin.warmup`), ``cold-serial`` (the same with
``FIRETWIN_SERIAL_WARMUP=1``: the kernels compile one after the other in the run's process, as before), ``warm``.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one_run(cache: Path, out: Path, *, serial: bool) -> tuple[float, float, float, str]:
    """(wall s, CPU s, seconds to the first stderr line, that line) of one ``firetwin run`` (no terminal)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    env.pop("FIRETWIN_SERIAL_WARMUP", None)
    if serial:
        env["FIRETWIN_SERIAL_WARMUP"] = "1"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "firetwin.cli", "run", "--out", str(out)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    first: list[tuple[float, str]] = []

    def read() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            if not first:
                first.append((time.perf_counter() - t0, line.strip()))

    reader = threading.Thread(target=read)
    reader.start()
    code = proc.wait()
    reader.join()
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if code != 0:
        raise SystemExit(f"firetwin run exited {code}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    seen = first[0] if first else (float("nan"), "")
    return wall, cpu, seen[0], seen[1]


def terminal_run(cache: Path, out: Path) -> tuple[float, float, int]:
    """A cold ``firetwin run`` with stderr on a pseudo-terminal (100 columns): (seconds to the first line, seconds to
    the first progress line of the kernel compile (nan: none drawn), exit code)."""
    import fcntl
    import pty
    import re
    import struct
    import termios

    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    env.pop("FIRETWIN_SERIAL_WARMUP", None)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 100, 0, 0))
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "firetwin.cli", "run", "--out", str(out)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    first = progress = float("nan")
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        now = time.perf_counter() - t0
        if first != first and data.strip():
            first = now
        if progress != progress and re.search(rb"compiling kernels: +\d+%", data):
            progress = now
    os.close(master)
    return first, progress, proc.wait()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out-dir", type=Path, default=None)
    args = parser.parse_args()
    base = args.out_dir or Path(tempfile.mkdtemp(prefix="bench-first-run-"))
    base.mkdir(parents=True, exist_ok=True)
    rows: dict[str, list[tuple[float, float, float, str]]] = {"cold": [], "cold-serial": [], "warm": []}
    warm_cache = None
    for i in range(args.repeat):
        for mode in rows:
            if mode == "warm":
                assert warm_cache is not None
                cache = warm_cache
            else:
                cache = Path(tempfile.mkdtemp(prefix=f"numba-{mode}-", dir=base))
            result = one_run(cache, base / f"out-{mode}-{i}", serial=mode == "cold-serial")
            if mode == "cold":
                warm_cache = cache
            rows[mode].append(result)
            print(f"{mode:<12} run {i + 1}: wall {result[0]:7.1f} s  cpu {result[1]:6.1f} s  first stderr line after "
                  f"{result[2]:5.1f} s: {result[3][:90]}", flush=True)
    first, progress, code = terminal_run(Path(tempfile.mkdtemp(prefix="numba-tty-", dir=base)), base / "out-tty")
    print(f"cold run on a terminal: first line after {first:.1f} s, the compile's progress line after {progress:.1f} s "
          f"(exit {code})")
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end")
    warm_wall = statistics.median(r[0] for r in rows["warm"])
    warm_cpu = statistics.median(r[1] for r in rows["warm"])
    for mode, results in rows.items():
        wall = statistics.median(r[0] for r in results)
        cpu = statistics.median(r[1] for r in results)
        print(f"median {mode:<12} wall {wall:7.1f} s ({wall / warm_wall:4.2f}x warm)  cpu {cpu:6.1f} s "
              f"({cpu / warm_cpu:4.2f}x warm)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
