"""One route, one set of numbers: run --probe, alarm, the coverage row, the sweep row and simulate of the run's
result.json agree on every probe of the reference warehouse (length, inflection points, turning angle, the
dispatched (timed) route's and the paper's route's estimates to 1e-6); the twin's time under every command on one
probe, and the gate's verdict against the twin's on a spread of probes (tests/firetwin/_sample.py)."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

import firetwin
from firetwin.cli import main
from firetwin.config import RunConfig
from firetwin.coverage import coverage
from firetwin.dispatch import dispatch
from firetwin.pipeline import run_pipeline
from firetwin.sweep import sweep
from planner.methods import MAIN_METHOD, TIMED
from tests.firetwin._sample import AGREEMENT_PROBE, SPREAD_PROBES

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def reference(reference_warehouse):  # type: ignore[no-untyped-def]
    """(config, layout, grid) of the reference warehouse from DOCK-A (tests/firetwin/conftest.py)."""
    config, layout, grid = reference_warehouse
    assert config == RunConfig(simulate=False, dock="DOCK-A")
    return config, layout, grid


def _numbers(length: float, turns: int, angle: float, estimate: float) -> tuple[float, int, float, float]:
    return (float(length), int(turns), float(angle), float(estimate))


def _read_once(monkeypatch: pytest.MonkeyPatch) -> None:
    """``run_pipeline`` reads the drawing with ``load_stage`` and builds its grid with ``grid_stage``: for the 42
    runs of one drawing that differ only in the probe, the first run's Layout and grid (the real import and the real
    grid, frozen values; 0.3 s of ezdxf and 0.1 s of inflation each) are handed to the others; every other stage of
    the run runs as ``firetwin run --probe`` does."""
    import firetwin.pipeline

    real_load, real_grid = firetwin.pipeline.load_stage, firetwin.pipeline.grid_stage
    read: dict[RunConfig, object] = {}
    built: dict[tuple[int, RunConfig], object] = {}

    def load_stage(config: RunConfig, *, on_warning=None, on_note=None):  # type: ignore[no-untyped-def]
        if on_warning is not None or on_note is not None:
            return real_load(config, on_warning=on_warning, on_note=on_note)
        key = dataclasses.replace(config, probe=None)
        if key not in read:
            read[key] = real_load(config)
        return read[key]

    def grid_stage(layout, config: RunConfig):  # type: ignore[no-untyped-def]
        key = (id(layout), dataclasses.replace(config, probe=None))
        if key not in built:
            built[key] = real_grid(layout, config)
        return built[key]

    monkeypatch.setattr(firetwin.pipeline, "load_stage", load_stage)
    monkeypatch.setattr(firetwin.pipeline, "grid_stage", grid_stage)


def test_every_command_gives_the_same_numbers_for_every_probe(reference, reference_planned, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """The planned route's length, inflection points and turning angle, the dispatched route's estimate (the timed
    route's) and the paper's route's estimate are one set of numbers under coverage, alarm, run, sweep and the API."""
    config, layout, grid = reference
    _read_once(monkeypatch)
    table = reference_planned  # coverage(layout, config, docks="DOCK-A", grid=grid, sim="none"): the session's
    assert table.params["docks"] == "DOCK-A" and table.params["sim"] == "none"
    rows = sweep(None, cells_m=(config.cell_m,), safeties_m=(config.safety_m,), methods=(MAIN_METHOD, TIMED),
                 probes="all", base=dataclasses.replace(config, dock="DOCK-A"), layout=layout).rows
    by_goal = {(row.goal, row.method): row for row in rows}
    planner = firetwin.RoutePlanner(layout=layout, simulate=False, dock="DOCK-A")
    assert len(table.probes) == len(layout.probes) == 42
    assert {row.route_method for row in table.probes} == {TIMED.key}  # every probe is dispatched on its timed route
    for row in table.probes:
        assert row.reachable, row.address
        expected = _numbers(row.length_m, row.inflection_points, row.cumulative_turn_deg,
                            row.paper_estimated_response_s)
        alarm = dispatch(row.address, layout=layout, grid=grid, config=config, dock="DOCK-A")
        paths = run_pipeline(dataclasses.replace(config, probe=row.address)).paths
        run = paths[MAIN_METHOD.key]
        swept = by_goal[(f"probe {row.address}", MAIN_METHOD.key)]
        route = planner.route(row.address, dock="DOCK-A")
        for name, got in (
            ("alarm", _numbers(alarm.length_m, alarm.inflection_points, alarm.cumulative_turn_deg,
                               alarm.paper_estimated_response_s)),
            ("run", _numbers(run.length_m, run.inflection_points, run.cumulative_turn_deg, run.estimate_s)),
            ("sweep", _numbers(swept.length_m, swept.inflection_points, swept.cumulative_turn_deg, swept.estimate_s)),
            ("api", _numbers(route.length_m, route.inflection_points, route.turning_deg, route.estimate_s)),
        ):
            assert got[1] == expected[1], (row.address, name)
            assert got[::2] == pytest.approx(expected[::2], abs=1e-6), (row.address, name)
            assert got[3] == pytest.approx(expected[3], abs=1e-6), (row.address, name)
        assert run.waypoints_m == row.waypoints_m and run.driven_m == row.driven_m, row.address
        # the dispatched route: the timed one, the same estimate and length under every command
        timed_row, timed_sweep = paths[TIMED.key], by_goal[(f"probe {row.address}", TIMED.key)]
        assert alarm.route_method == route.dispatch_method == TIMED.key, row.address
        for name, estimate in (("alarm", alarm.estimated_response_s), ("run", timed_row.estimate_s),
                               ("sweep", timed_sweep.estimate_s), ("api", route.dispatch_estimate_s)):
            assert estimate == pytest.approx(row.estimated_response_s, abs=1e-6), (row.address, name)
        assert timed_sweep.length_m == pytest.approx(timed_row.length_m, abs=1e-6), row.address
        assert row.estimated_response_s < row.paper_estimated_response_s, row.address  # faster than the paper's


def test_the_twin_gives_the_same_time_under_every_command(reference, reference_driven, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """The dispatched (timed) route's twin time is the same under coverage (the session's ``--sim all`` run), alarm
    and run; the paper's route's under run and simulate of the run's result.json (one probe: five twin runs)."""
    config, layout, grid = reference
    driven = dataclasses.replace(config, simulate=True)
    probes = [AGREEMENT_PROBE]  # 21 m, 5 turns (the twin's time of the long routes: test_coverage)
    rows = [row for row in reference_driven.probes if row.address in probes]
    assert [row.address for row in rows] == probes
    for row in rows:
        assert row.sim is not None and row.route_method == TIMED.key
        alarm = dispatch(row.address, layout=layout, grid=grid, config=driven, dock="DOCK-A")
        assert alarm.sim is not None and alarm.sim.time_s == pytest.approx(row.sim.time_s, abs=1e-9)
        out = tmp_path / row.address
        assert main(["run", "--probe", row.address, "--dock", "DOCK-A", "--quiet", "--out", str(out)]) == 0
        result = json.loads((out / "result.json").read_text())
        timed, smoothed = result["paths"][TIMED.key], result["paths"][MAIN_METHOD.key]
        assert timed["sim"]["time_s"] == pytest.approx(row.sim.time_s, abs=1e-3)
        assert timed["estimate_s"] == pytest.approx(row.estimated_response_s, abs=1e-6)
        assert smoothed["estimate_s"] == pytest.approx(row.paper_estimated_response_s, abs=1e-6)
        summary = tmp_path / f"{row.address}.json"
        import contextlib
        import io

        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer):
            assert main(["simulate", str(out / "result.json"), "--json"]) == 0
        simulated = json.loads(buffer.getvalue())
        summary.write_text(buffer.getvalue())
        assert simulated["time_s"] == pytest.approx(smoothed["sim"]["time_s"], abs=1e-3)
        assert simulated["kinematic_estimate_s"] == pytest.approx(row.paper_estimated_response_s, abs=1e-6)
        assert simulated["length_m"] == pytest.approx(row.length_m, abs=1e-6)
        assert simulated["cumulative_turn_deg"] == pytest.approx(row.cumulative_turn_deg, abs=1e-6)
        assert simulated["inflection_points"] == row.inflection_points
        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer):  # the dispatched route, made again from the file: the same run
            assert main(["simulate", str(out / "result.json"), "--method", TIMED.key, "--json"]) == 0
        again = json.loads(buffer.getvalue())
        assert again["time_s"] == pytest.approx(row.sim.time_s, abs=1e-9)
        assert again["kinematic_estimate_s"] == pytest.approx(row.estimated_response_s, abs=1e-6)
        assert again["length_m"] == pytest.approx(timed["length_m"], abs=1e-4)  # result.json keeps 0.1 mm


#: probes spread over the warehouse (every third), for the gate test: its twin runs stay within a CI budget
GATE_PROBES = list(SPREAD_PROBES)


def test_the_gate_passes_what_the_twin_passes(reference, reference_driven, reference_twin_runs) -> None:  # type: ignore[no-untyped-def]
    """The default selection (worst:5 plus every probe the estimate cannot decide) gives the pass/fail set of
    driving every probe (the session's ``--sim all`` run), at a limit amid the twin's times (between the two middle
    ones, so that it splits the probes): it fails exactly the probes the twin is slower on, and passes the others.

    The gate's twin tasks are the session run's tasks of the same probes (route, config and drawing equal in every
    field): they get those runs' results (``reference_twin_runs``) instead of the twin driving the eight routes a
    second time; the selection, the tasks and the verdict are the gate's own."""
    config, layout, grid = reference
    driven = dataclasses.replace(config, simulate=True)
    simulated = {p.address: p.sim.time_s for p in reference_driven.probes if p.sim is not None and
                 p.address in GATE_PROBES}
    assert len(simulated) == len(GATE_PROBES)
    times = sorted(simulated.values())
    middle = len(times) // 2
    limit_s = 0.5 * (times[middle - 1] + times[middle])
    default = coverage(layout, driven, docks="DOCK-A", grid=grid, max_response_s=limit_s, jobs=1, probes=GATE_PROBES)
    over = {a for a, t in simulated.items() if t > limit_s}
    assert 0 < len(over) < len(GATE_PROBES)
    assert {f.split(":")[0] for f in default.verdict.failures} == over
    assert not default.verdict.passed


def test_a_path_file_is_driven_as_given_or_fails(tmp_path: Path) -> None:
    """A back-and-forth path in an open room is driven as given (every waypoint passed in order), or the run fails
    saying which waypoint was missed: the follower may not skip its loop and report "reached"."""
    import contextlib
    import io

    from tests.firetwin.test_coverage import write_test_drawing

    drawing = write_test_drawing(tmp_path / "room.dxf")
    path = tmp_path / "back_forth.json"
    legs = [[1.0, 6.5], [4.0, 6.5], [1.5, 6.5], [4.5, 6.5]]
    path.write_text(json.dumps(legs))
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["simulate", str(path), "--drawing", str(drawing), "--json", "--unassigned", "ignore"])
    summary = json.loads(buffer.getvalue())
    if code == 0:
        assert summary["distance_m"] >= 0.95 * (3.0 + 2.5 + 3.0), summary
    else:
        assert any("not driven as given" in f for f in summary["failures"]), summary
