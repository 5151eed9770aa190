"""Suite-wide rules.

The planner's numba kernels are compiled (or loaded from numba's cache) once per test process before the first test
(:func:`firetwin.stages.ensure_warm`; with pytest-xdist the workers take turns through a lock in the cache folder,
so one compiles and the others load), so that no test's timing or stderr depends on being the first to compile.

With ``FIRETWIN_NO_SKIPS=1`` (set by ``.ci/run``) a skipped test fails the session, except a browser test on a
machine without Chromium: the test data is vendored under ``tests/data/``, so on a fresh clone nothing else has a
reason to skip, and a silent skip would hide a test that no longer runs.
"""
from __future__ import annotations

import os

import pytest

_ALLOWED = ("chromium",)
_SKIPPED: list[str] = []


def _bytecode_written() -> None:
    """With ``PYTHONDONTWRITEBYTECODE=1`` (set on some machines) every Python process of the session, the xdist
    workers and the CLI runs that tests start (about a hundred), compiled a clone's modules from source again: 0.3-0.4
    s of CPU each, measured. The session lets them write their bytecode to ``__pycache__`` beside the sources, as
    Python does by default (ignored by git), so that the first process compiles and the others load it. (A
    ``PYTHONPYCACHEPREFIX`` folder instead made every process of the session compile the standard library and
    the dependencies too: slower, measured.)"""
    import sys

    if os.environ.pop("PYTHONDONTWRITEBYTECODE", None):  # inherited by the workers (started after this)
        sys.dont_write_bytecode = False


_bytecode_written()


def _adopt_installed_kernels() -> None:
    """On a clone with Firetwin installed from it (``.ci/run``: ``pip install ".[test]"``), the tests import the
    clone's sources (``pythonpath``), whose ``__pycache__`` folders have no compiled kernels yet, while the installed
    package's have them, compiled by the wheel build (``setup.py``). Copy those that are missing: numba itself
    checks every index against the source's hash, its version and the CPU, so a kernel whose source differs from the
    installed one is compiled as before."""
    import importlib
    import importlib.metadata
    import shutil
    from pathlib import Path

    from firetwin.warmup import KERNEL_MODULES

    if os.environ.get("NUMBA_CACHE_DIR"):  # numba uses that folder only
        return
    for package in sorted({name.split(".")[0] for name in KERNEL_MODULES}):
        here = Path(str(importlib.import_module(package).__file__)).resolve().parent / "__pycache__"
        # the clone's own build metadata (firetwin.egg-info, left by pip install .) is a distribution too: skip it
        found = [Path(str(dist.locate_file(package))) / "__pycache__"
                 for dist in importlib.metadata.distributions(name="firetwin")]
        installed = next((folder for folder in found if folder.is_dir() and folder.resolve() != here), None)
        if installed is None:
            continue
        here.mkdir(exist_ok=True)
        for source in installed.iterdir():
            target = here / source.name
            if source.suffix in (".nbi", ".nbc") or source.name.startswith("firetwin-warm-"):
                if not target.exists():
                    partial = target.with_name(f".{target.name}.{os.getpid()}")
                    shutil.copyfile(source, partial)
                    os.replace(partial, target)  # xdist workers may copy at once: each file appears whole


@pytest.fixture(scope="session", autouse=True)
def _kernels_compiled() -> None:
    from firetwin.stages import ensure_warm

    _adopt_installed_kernels()  # a clean clone's tests load the kernels the install compiled
    ensure_warm()
    ensure_warm("jps", "all-nodes")  # tests plan with Jump Point Search and all-nodes smoothing too


#: the session's Dask cluster while it runs (closed after its last test: :func:`pytest_runtest_teardown`)
_DASK_CLUSTERS: list[object] = []


@pytest.fixture(scope="session")
def dask_scheduler():  # type: ignore[no-untyped-def]
    """The address of one local Dask cluster for the session's Dask tests (two single-threaded worker processes on
    127.0.0.1, no dashboard): each test started its own before, and its workers loaded Firetwin and its kernels
    again (about 3 s of CPU a cluster, measured). The tests that use it share one xdist worker (the groups below),
    and it is closed after the last of them (not at the session's end)."""
    distributed = pytest.importorskip("distributed")
    import dask

    # the cluster lives from the first Dask test to the last, idle between them: Dask's own sampling (the
    # workers' profiler every 10 ms, the event-loop tick every 20 ms, the memory and system monitors) cost 3.8 s
    # of CPU per idle 30 s on 2 cores; at these intervals 0.6 s (measured). The tasks run as before.
    with dask.config.set({"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                          "distributed.admin.system-monitor.interval": "2s",
                          "distributed.worker.memory.monitor-interval": "1s",
                          "distributed.scheduler.work-stealing-interval": "1s"}), \
            distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                     dashboard_address=None) as cluster:
        _DASK_CLUSTERS.append(cluster)
        yield cluster.scheduler_address
        if cluster in _DASK_CLUSTERS:
            _DASK_CLUSTERS.remove(cluster)


@pytest.hookimpl(trylast=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None) -> None:
    """Close the Dask cluster after the last test (in collection order) that uses it: the session fixture above
    otherwise kept it, idle, to the session's end (its workers sampling, about 0.6 s of CPU per 30 s) and closed
    it there (2 s) while the other xdist worker had nothing left to run. The tests that use it run one after the
    other in one worker (one group, sent as one block in collection order), so no test uses it after that one."""
    if not _DASK_CLUSTERS or "dask_scheduler" not in getattr(item, "fixturenames", ()):
        return
    users = [other for other in item.session.items if "dask_scheduler" in getattr(other, "fixturenames", ())]
    if users and item is users[-1]:
        _DASK_CLUSTERS.pop().close()  # type: ignore[attr-defined]


_SHARED_SCOPES = ("module", "package", "session")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests that share a module-, package- or session-scoped fixture of the test suite (not pytest's own, not the
    autouse warm-up) run in one xdist worker (``--dist loadgroup``, pyproject.toml): with the tests spread over the
    workers, each worker built the fixture again (the reference warehouse's twin runs: 60-120 s twice, measured).

    A group is the set of shared fixtures that tests use together (a test using two of them joins their groups), so
    that every shared fixture is built in one worker only, and fixtures no test shares (two conftest fixtures, or
    two fixtures of one module) stay in separate groups that the workers can take in parallel."""
    parent: dict[str, str] = {}

    def root(key: str) -> str:
        while parent[key] != key:
            parent[key] = parent[parent[key]]
            key = parent[key]
        return key

    uses: list[tuple[pytest.Item, list[str]]] = []
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        keys = []
        for name in sorted(item.fixturenames):
            defs = info.name2fixturedefs.get(name)
            if not defs or name in _AUTOUSE:
                continue
            fixture = defs[-1]
            if fixture.scope in _SHARED_SCOPES and str(fixture.baseid).startswith("tests"):
                key = f"{fixture.baseid}::{name}"
                parent.setdefault(key, key)
                keys.append(key)
        for other in keys[1:]:
            a, b = sorted((root(keys[0]), root(other)))
            parent[b] = a  # the smaller name represents the group: the same groups in every worker
        if keys:
            uses.append((item, keys))
    sizes: dict[str, int] = {}
    for item, keys in uses:
        group = root(keys[0])
        item.add_marker(pytest.mark.xdist_group(group))
        sizes[group] = sizes.get(group, 0) + 1
    if hasattr(config, "workerinput"):  # an xdist worker: the controller schedules in the order collected here
        alone = {item for item, keys in uses if sizes[root(keys[0])] == 1}
        _slow_singles_first(items, {item for item, _ in uses} - alone)


def _slow_singles_first(items: list[pytest.Item], grouped: set[pytest.Item]) -> None:
    """Move the tests marked ``slow`` that are not in a group of several tests before the other tests (each part in
    collection order).

    ``--dist loadgroup`` hands out the groups of several tests first (the largest first), then the single tests (and
    groups of one) in collection order, so that tests/twin's 4-10 s tests, collected late, ran in the last minutes
    and one worker could still be in one when the other had run out of tests (the session waits for it). Sent
    before the short ones, they leave the short tests to even out the end. Every test still runs, each in the same
    process as the tests it shares a fixture with (a group of one shares nothing with another test), so its place
    in the order changes nothing it computes."""
    slow = [item for item in items if item not in grouped and item.get_closest_marker("slow") is not None]
    if slow:
        moved = set(slow)
        items[:] = slow + [item for item in items if item not in moved]


#: the session's own autouse fixtures (every test uses them: they group nothing)
_AUTOUSE = ("_kernels_compiled",)


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    if report.skipped and os.environ.get("FIRETWIN_NO_SKIPS") == "1":
        reason = str(report.longrepr[-1]) if isinstance(report.longrepr, tuple) else str(report.longrepr)
        if not any(word in reason.lower() for word in _ALLOWED):
            _SKIPPED.append(f"{report.nodeid}: {reason}")


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if _SKIPPED:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if _SKIPPED:
        terminalreporter.section("skipped tests are not allowed (FIRETWIN_NO_SKIPS=1)")
        for line in _SKIPPED:
            terminalreporter.write_line(line)
