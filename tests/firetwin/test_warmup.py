"""firetwin.warmup: the first run's kernel signatures are found without compiling, and compiled in worker processes
into numba's cache."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

import planner._kernels as kernels
from firetwin import warmup


@dataclass(frozen=True)
class Recorded:
    """One recording of the run's workload and what the modules held just before it."""

    items: list[Any]
    kernels: dict[str, Any]  #: planner._kernels' numba dispatchers
    by_name: dict[str, Any]  #: the route kernels planner.body_turns imports by name


@pytest.fixture(scope="module")
def recorded() -> Recorded:
    """``record_signatures(workload)`` once for the tests that read it (it runs every kernel of a run as Python:
    about 1 s each time; three tests recorded it), with the module state taken just before the call."""
    import planner.body_turns as body_turns

    kernels_before = dict(warmup._dispatchers(kernels))
    by_name_before = {name: value for name, value in vars(body_turns).items() if hasattr(value, "py_func")}
    items = warmup.record_signatures(warmup.workload)
    return Recorded(items, kernels_before, by_name_before)


def test_recording_runs_the_workload_as_python_and_restores_the_kernels(recorded: Recorded) -> None:
    items = recorded.items
    names = {name for _, name, _ in items}
    assert {"astar_padded", "smooth_inflection_floyd", "distance_band"} <= names
    assert len({(m, n, str(s)) for m, n, s in items}) == len(items)  # each signature once
    assert warmup._dispatchers(kernels) == recorded.kernels  # the numba dispatchers are back in place


@pytest.mark.slow
def test_recording_reaches_kernels_imported_by_name_and_leaves_no_wrapper(recorded: Recorded) -> None:
    """The route kernels are imported by name (``from planner._route_kernels import ...``): the recording replaces
    them there too (else calling one would compile it against the Python helpers: a cold run failed so), records
    them, and afterwards every module holds the kernels again, none a recording wrapper."""
    import sys

    import planner._route_kernels as route_kernels
    import planner.body_turns as body_turns
    import planner.timed as timed

    before = recorded.by_name
    assert before, "planner.body_turns imports route kernels by name"
    modules = {module for module, _name, _types in recorded.items}
    assert {"planner._route_kernels", "planner.timed_sweep"} <= modules
    assert {name: value for name, value in vars(body_turns).items() if hasattr(value, "py_func")} == before
    for name, module in list(sys.modules.items()):
        if module is None or name.split(".")[0] not in ("planner", "firetwin", "twin"):
            continue
        for attr, value in vars(module).items():
            assert "_as_python.<locals>" not in getattr(value, "__qualname__", ""), f"{name}.{attr}: a wrapper"
    assert hasattr(route_kernels, "__name__") and hasattr(timed, "timed_route")


def test_recording_compiles_nothing_on_an_empty_cache(tmp_path: Path) -> None:
    """With an empty numba cache (a fresh install) the recording runs every kernel as Python: no kernel, not even one
    imported by name, is compiled against the Python helpers (a cold ``firetwin run`` failed with numba's
    "Untyped global name" so)."""
    import os
    import subprocess
    import sys

    code = ("from firetwin import warmup; items = warmup.record_signatures(warmup.workload); "
            "import planner._route_kernels as k; "
            "print(len(items), sum(len(getattr(k, n).signatures) for n in warmup._dispatchers(k)))")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    items, compiled = (int(v) for v in done.stdout.split())
    assert items > 0 and compiled == 0


def test_workers_compile_into_numbas_cache(recorded: Recorded, tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """A worker process compiles a recorded signature and numba writes it to the cache folder of this run."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))  # the worker's cache (the recording compiles nothing)
    items = [item for item in recorded.items if item[1] == "reconstruct"][:1]
    seen: list[tuple[int, int]] = []
    warmup.compile_parallel(items, workers=1, on_done=lambda done, total: seen.append((done, total)))
    assert seen == [(1, 1)]
    assert any(".reconstruct-" in path.name for path in tmp_path.rglob("*.nbi"))


def test_a_failing_worker_is_reported_with_its_error() -> None:
    with pytest.raises(RuntimeError, match="no_such_kernel"):
        warmup.compile_parallel([("planner._kernels", "no_such_kernel", ())], workers=1)


def test_a_first_run_says_so_before_anything_loads(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """With nothing compiled in numba's cache folder a planning command announces the compile at once (one line on
    stderr, also without a terminal); not with --quiet, not for a command that does not plan, not once warm."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    for argv in (["run", "--quiet"], ["layers", "x.dxf"], ["coverage", "-q"]):
        monkeypatch.setattr(warmup, "_ANNOUNCED", False)
        warmup.early_notice(argv)
        assert capsys.readouterr().err == "", argv
    warmup.early_notice(["run"])
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "first run after an install" in err and "compiling" in err
    monkeypatch.setattr(warmup, "_ANNOUNCED", False)
    (tmp_path / "planner_0" / "firetwin-warm-0").parent.mkdir()
    (tmp_path / "planner_0" / "firetwin-warm-0").write_text("")
    warmup.early_notice(["coverage"])
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_kernels_compiled_beside_their_source_load_after_the_folder_moves(tmp_path: Path) -> None:
    """What the wheel's compiled kernels rest on (setup.py): a kernel compiled into the planner's own ``__pycache__``
    (no ``NUMBA_CACHE_DIR``, as the wheel build does it) loads from there after the whole folder moved (as pip
    installs the built tree elsewhere), without compiling; and the warm-up's stamp, written by file name, still says
    warm there, so the first run neither records nor compiles."""
    import os
    import shutil
    import subprocess
    import sys

    root = Path(warmup.__file__).resolve().parents[1]
    built = tmp_path / "build" / "lib"
    for package in ("basis", "planner", "firetwin", "cad_import", "twin", "reports"):
        shutil.copytree(root / package, built / package, ignore=shutil.ignore_patterns("__pycache__"))
    env = {key: value for key, value in os.environ.items() if key not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    code = ("import numpy as np; import planner._moves as m; import twin._tracking as t; from firetwin import warmup; "
            "xp = np.array([0.0, 1.0]); {body}")
    compile_here = code.format(body="m.offsets(12); t.interp_at(0.5, xp, xp, 0, 2); stamp = warmup._stamp_path('moved'); "
                                    "warmup._write_stamp(stamp); print(m.__file__); print(stamp)")

    def run(folder: Path, script: str) -> list[str]:
        done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env={**env, "PYTHONPATH": str(folder)},
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
        return done.stdout.split()

    module_file, stamp_file = run(built, compile_here)
    assert Path(module_file).is_relative_to(built) and Path(stamp_file).is_relative_to(built / "planner")
    assert str(tmp_path) not in Path(stamp_file).read_text(encoding="utf-8")  # names, not the build's paths
    installed = tmp_path / "site-packages"
    shutil.move(str(built), str(installed))
    load_there = code.format(body="stamp = warmup._stamp_path('moved'); print(m.__file__); "
                                  "print(warmup._is_warm(stamp)); m.offsets(12); t.interp_at(0.5, xp, xp, 0, 2); "
                                  "print(sum(m.offsets.stats.cache_hits.values()) + "
                                  "sum(t.interp_at.stats.cache_hits.values()), "
                                  "sum(m.offsets.stats.cache_misses.values()) + "
                                  "sum(t.interp_at.stats.cache_misses.values()))")
    module_file, warm, hits, misses = run(installed, load_there)
    assert Path(module_file).is_relative_to(installed)
    assert (warm, hits, misses) == ("True", "2", "0")  # a kernel of twin/ too: its index is beside another package


def test_the_wheel_ships_the_default_runs_kernels() -> None:
    """The variants compiled into the wheel include the search and smoothing of a run with default options (what
    ``firetwin run`` warms first), so a changed default cannot silently leave the first run compiling again."""
    from firetwin.config import RunConfig

    default = RunConfig()
    assert (default.algorithm, default.smoothing) in warmup.PREBUILT_VARIANTS


def test_the_wheel_ships_the_kernels_of_the_other_commands_too() -> None:
    """The extras workload (compiled into the wheel beside the run's, not waited for by a run) reaches the kernels
    that only the diagnosis of a blocked route, ``resilience`` and the timed route's pose checks call."""
    names = {name for _, name, _ in warmup.record_signatures(warmup.extras_workload)}
    assert {"widest_path_tree", "path_pinch", "flood_fill", "widest_field", "_box_distances"} <= names
