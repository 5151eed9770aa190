"""Drawings built in code for the CLI tests, one shared default run of the reference warehouse, and one shared
`coverage --sim all` of a sample of its probes (the twin drives each once for the whole session)."""
from __future__ import annotations

import json
from pathlib import Path

import ezdxf
import pytest

from tests.firetwin._sample import driven_sample


def _room(doc: ezdxf.document.Drawing, width: float, height: float) -> None:
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (width, 0), (width, height), (0, height)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_lwpolyline([(-20, -20), (width + 20, -20), (width + 20, height + 20), (-20, height + 20)], close=True,
                       dxfattribs={"layer": "WALLS"})


def _blocks(doc: ezdxf.document.Drawing) -> None:
    probe = doc.blocks.new("FLAME_PROBE")
    probe.add_circle((0, 0), 10)
    probe.add_attdef("ADDRESS", (0, 0))
    dock = doc.blocks.new("DOCK")
    dock.add_lwpolyline([(-30, -30), (30, -30), (30, 30), (-30, 30)], close=True)
    dock.add_attdef("NAME", (0, 0))


def write_sealed_probe_drawing(path: Path) -> Path:
    """A 10 x 6 m room (cm) with a dock, and probe P-001 inside a closed 2 x 2 m box of walls: no path."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 5
    _blocks(doc)
    _room(doc, 1000, 600)
    msp = doc.modelspace()
    msp.add_lwpolyline([(650, 200), (850, 200), (850, 400), (650, 400)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_lwpolyline([(640, 190), (860, 190), (860, 410), (640, 410)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_blockref("DOCK", (150, 300), dxfattribs={"layer": "DOCK"}).add_auto_attribs({"NAME": "D1"})
    msp.add_blockref("FLAME_PROBE", (750, 300), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": "P-001"})
    msp.add_blockref("FLAME_PROBE", (450, 450), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": "P-002"})
    doc.saveas(path)
    return path


@pytest.fixture
def sealed_drawing(tmp_path: Path) -> Path:
    return write_sealed_probe_drawing(tmp_path / "sealed.dxf")


@pytest.fixture(scope="session")
def default_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, Path, dict]:
    """``firetwin run --quiet`` with no other arguments, run once: (exit code, out dir, result.json)."""
    from firetwin.cli import main

    out = tmp_path_factory.mktemp("default-run") / "firetwin-report"
    code = main(["run", "--quiet", "--out", str(out)])
    data = json.loads((out / "result.json").read_text()) if (out / "result.json").exists() else {}
    return code, out, data


@pytest.fixture(scope="session")
def reference_warehouse():  # type: ignore[no-untyped-def]
    """The reference warehouse from DOCK-A without the twin: (config, layout, planning grid)."""
    from firetwin.config import RunConfig
    from firetwin.stages import grid_stage, load_stage

    config = RunConfig(simulate=False, dock="DOCK-A")
    layout = load_stage(config)
    return config, layout, grid_stage(layout, config).grid


@pytest.fixture(scope="session")
def reference_planned(reference_warehouse):  # type: ignore[no-untyped-def]
    """``coverage --dock DOCK-A --sim none`` of the reference warehouse (every probe planned, none driven), once for
    the tests that read it (the driven sample below, test_coverage, test_agreement): 0.5 s each time."""
    from firetwin.coverage import coverage

    config, layout, grid = reference_warehouse
    return coverage(layout, config, docks="DOCK-A", grid=grid, sim="none")


#: the twin runs of ``reference_driven``: run_twin_task's result by its task (the route, the config and the drawing's
#: fields, pickled: every value the run depends on)
_REFERENCE_TWIN_RUNS: dict[tuple[bytes, ...], object] = {}


def _task_key(task) -> tuple[bytes, ...]:  # type: ignore[no-untyped-def]
    """A twin task's fields, each pickled on its own (one pickle of the whole task also records which of its values
    are the same object, which differs between equal tasks)."""
    import dataclasses
    import pickle

    return tuple(pickle.dumps(getattr(task, field.name)) for field in dataclasses.fields(task))


@pytest.fixture(scope="session")
def reference_driven(reference_warehouse, reference_planned):  # type: ignore[no-untyped-def]
    """``coverage --dock DOCK-A --sim all --probes SAMPLE`` of the reference warehouse (:func:`driven_sample` of its
    planned routes: about 18 of its 42 probes), run once for the tests that need the twin's time of its probes
    (test_coverage, test_agreement). Each twin run is kept by its task (:func:`reference_twin_runs`)."""
    import dataclasses

    import firetwin.coverage
    from firetwin.coverage import coverage

    real = firetwin.coverage.run_twin_task

    def recorded(task):  # type: ignore[no-untyped-def]
        sim = real(task)
        _REFERENCE_TWIN_RUNS[_task_key(task)] = sim
        return sim

    config, layout, grid = reference_warehouse
    planned = reference_planned
    driven = dataclasses.replace(config, simulate=True)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(firetwin.coverage, "run_twin_task", recorded)
        return coverage(layout, driven, docks="DOCK-A", grid=grid, sim="all", probes=driven_sample(planned.probes),
                        jobs=1)  # in this worker: xdist has the cores


@pytest.fixture
def reference_twin_runs(reference_driven, monkeypatch):  # type: ignore[no-untyped-def]
    """In this test, an in-process coverage's twin task equal in every field to one of ``reference_driven``'s (the
    same route, config and drawing) gets that run's result instead of driving it again (the twin is deterministic:
    a task's result depends on the task alone, test_coverage's scene tests; about 0.7 s a run on the reference
    warehouse); any other task is driven. Returns the addresses of the runs so given, in order."""
    import firetwin.coverage

    real = firetwin.coverage.run_twin_task
    given: list[str] = []

    def known_or_driven(task):  # type: ignore[no-untyped-def]
        sim = _REFERENCE_TWIN_RUNS.get(_task_key(task))
        if sim is None:
            return real(task)
        given.append(task.address)
        return sim

    monkeypatch.setattr(firetwin.coverage, "run_twin_task", known_or_driven)
    return given


def _on_terminal(argv: list[str], *, stdout_too: bool = False, cwd: Path | None = None) -> tuple[int, str]:
    """Run ``python -m firetwin.cli ARGV`` with stderr (and with ``stdout_too`` stdout) on a pseudo-terminal of 100
    columns; (exit code, everything drawn there)."""
    import fcntl
    import os
    import pty
    import struct
    import subprocess
    import sys
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 100, 0, 0))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    proc = subprocess.Popen([sys.executable, "-m", "firetwin.cli", *argv], cwd=cwd, env=env, stderr=slave,
                            stdout=slave if stdout_too else subprocess.DEVNULL)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the terminal closed: the process ended
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.wait(timeout=300), b"".join(chunks).decode("utf-8", "replace")


@pytest.fixture
def on_terminal():  # type: ignore[no-untyped-def]
    """:func:`_on_terminal`: the CLI on a pseudo-terminal."""
    return _on_terminal
