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

    python benchmarks/bench_first_run.py --install [--repeat 3]

measures what a user gets from ``pip install . && firetwin run``: a wheel is built from this tree with the kernels
compiled into it (``setup.py``, isolated build as ``pip install .`` does it) and one with ``FIRETWIN_PREBUILD=0``;
each repeat installs each wheel into a new virtual environment (the libraries come from this interpreter's
environment through a ``.pth`` file, so no download is timed) and runs ``firetwin run`` there from a neutral folder,
with numba's default cache folders: ``installed`` (the first run after installing the wheel with the compiled
kernels), ``installed-warm`` (its second run), ``installed-no-prebuild`` (the first run of the other wheel).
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
    return timed_run([sys.executable, "-m", "firetwin.cli", "run", "--out", str(out)], env, ROOT)


def timed_run(command: list[str], env: dict[str, str], cwd: Path) -> tuple[float, float, float, str]:
    """(wall s, CPU s, seconds to the first stderr line, that line) of ``command`` (no terminal)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen(command, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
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


def terminal_run(cache: Path, out: Path, *, command: list[str] | None = None, env: dict[str, str] | None = None,
                 pattern: bytes = rb"compiling kernels: +\d+%") -> tuple[float, float, int]:
    """A cold ``firetwin run`` (or ``command`` in ``env``) with stderr on a pseudo-terminal (100 columns): (seconds
    to the first line, seconds to the first progress line matching ``pattern`` (the kernel compile's; nan: none
    drawn), exit code)."""
    import fcntl
    import pty
    import re
    import struct
    import termios

    if env is None:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
        env.pop("FIRETWIN_SERIAL_WARMUP", None)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 100, 0, 0))
    t0 = time.perf_counter()
    proc = subprocess.Popen(command or [sys.executable, "-m", "firetwin.cli", "run", "--out", str(out)], cwd=ROOT,
                            env=env, stdout=subprocess.DEVNULL, stderr=slave)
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
        if progress != progress and re.search(pattern, data):
            progress = now
    os.close(master)
    return first, progress, proc.wait()


def build_wheel(into: Path, *, prebuild: bool) -> Path:
    """A wheel of this tree, built as ``pip install .`` builds it (isolated), with or without the compiled kernels."""
    into.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "FIRETWIN_PREBUILD": "1" if prebuild else "0"}
    env.pop("NUMBA_CACHE_DIR", None)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(into), str(ROOT)], env=env,
                   check=True)
    print(f"wheel {'with' if prebuild else 'without'} the compiled kernels built in {time.perf_counter() - t0:.1f} s",
          flush=True)
    return next(into.glob("firetwin-*.whl"))


def fresh_install(wheel: Path, where: Path) -> Path:
    """A new virtual environment at ``where`` with ``wheel`` installed (its libraries: this environment's); its
    ``firetwin`` script."""
    import site
    import venv

    venv.EnvBuilder(with_pip=False).create(where)
    python = where / "bin" / "python"
    target = Path(subprocess.run([str(python), "-c", "import site; print(site.getsitepackages()[0])"],
                                 capture_output=True, text=True, check=True).stdout.strip())
    (target / "libraries.pth").write_text(site.getsitepackages()[0] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps", str(wheel)],
                   check=True)
    return where / "bin" / "firetwin"


def install_main(base: Path, repeat: int) -> int:
    wheels = {True: build_wheel(base / "wheel-prebuilt", prebuild=True),
              False: build_wheel(base / "wheel-plain", prebuild=False)}
    env = {key: value for key, value in os.environ.items()
           if key not in ("NUMBA_CACHE_DIR", "PYTHONPATH", "FIRETWIN_SERIAL_WARMUP")}
    rows: dict[str, list[tuple[float, float, float, str]]] = {"installed": [], "installed-warm": [],
                                                              "installed-no-prebuild": []}
    for i in range(repeat):
        for prebuilt in (True, False):
            script = fresh_install(wheels[prebuilt], base / f"venv-{'prebuilt' if prebuilt else 'plain'}-{i}")
            modes = ["installed", "installed-warm"] if prebuilt else ["installed-no-prebuild"]
            for mode in modes:
                result = timed_run([str(script), "run", "--out", str(base / f"out-{mode}-{i}")], env, base)
                rows[mode].append(result)
                print(f"{mode:<22} run {i + 1}: wall {result[0]:7.1f} s  cpu {result[1]:6.1f} s  first stderr "
                      f"line after {result[2]:5.1f} s: {result[3][:80]}", flush=True)
    script = fresh_install(wheels[True], base / "venv-terminal")
    first, bar, code = terminal_run(base, base / "out-terminal", command=[str(script), "run", "--out",
                                    str(base / "out-terminal")], env=env, pattern=rb"\d+/\d+ \[")
    print(f"first run after installing, on a terminal: first line after {first:.1f} s, the progress bar after "
          f"{bar:.1f} s (exit {code})")
    report(rows, "installed-warm")
    return 0


def report(rows: dict[str, list[tuple[float, float, float, str]]], warm: str) -> None:
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end")
    warm_wall = statistics.median(r[0] for r in rows[warm])
    warm_cpu = statistics.median(r[1] for r in rows[warm])
    for mode, results in rows.items():
        wall = statistics.median(r[0] for r in results)
        cpu = statistics.median(r[1] for r in results)
        print(f"median {mode:<22} wall {wall:7.1f} s ({wall / warm_wall:4.2f}x warm)  cpu {cpu:6.1f} s "
              f"({cpu / warm_cpu:4.2f}x warm)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out-dir", type=Path, default=None)
    parser.add_argument("--install", action="store_true",
                        help="time the first run after installing a wheel built from this tree (module docstring)")
    args = parser.parse_args()
    base = args.out_dir or Path(tempfile.mkdtemp(prefix="bench-first-run-"))
    base.mkdir(parents=True, exist_ok=True)
    if args.install:
        return install_main(base, args.repeat)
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
    report(rows, "warm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
