"""``firetwin sweep``: one row per combination, no-path rows that say so, consistent CSV and HTML."""
from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import pytest

from basis.errors import ConfigError
from firetwin.config import RunConfig
from firetwin.stages import largest_safety_m
from firetwin.sweep import resolve_probes, sweep
from reports.sweep import CSV_COLUMNS, STATUS_NO_PATH, STATUS_OK, render_sweep, xy_chart


def _cli_sweep(argv: list[str]) -> int:
    """Run ``firetwin sweep`` through the CLI (the registered command once the lead lists it, else its module)."""
    from firetwin import cli
    from firetwin.commands import COMMANDS

    if "sweep" in COMMANDS:
        return cli.main(["sweep", *argv])
    from firetwin.commands import sweep as command

    parser = argparse.ArgumentParser()
    command.register(parser.add_subparsers())
    args = parser.parse_args(["sweep", *argv])
    return int(args.handler(args))


def test_every_combination_is_a_row_in_nesting_order() -> None:
    result = sweep(cells_m=(0.30,), safeties_m=(0.0, 0.15), methods="astar8safe,smoothed", probes="P-001,P-002",
                   jobs=1)
    keys = [(r.safety_m, r.goal, r.method) for r in result.rows]
    assert keys == [(s, f"probe {p}", m) for s in (0.0, 0.15) for p in ("P-001", "P-002")
                    for m in ("astar8safe", "smoothed")]
    for raw, smooth in zip(result.rows[0::2], result.rows[1::2]):
        assert raw.status == smooth.status == STATUS_OK
        # smoothing never lengthens the route nor adds turns; both share one search
        assert smooth.length_m <= raw.length_m + 1e-9
        assert smooth.inflection_points <= raw.inflection_points
        assert smooth.expanded_cells == raw.expanded_cells
        assert smooth.plan_time_s >= raw.plan_time_s
    # more safety keeps the route farther from the obstacles
    assert min(r.min_clearance_m for r in result.select(safety_m=0.15)) >= 0.15 + 0.30 - 1e-6


def test_a_combination_without_a_path_says_so_with_the_largest_safety_that_connects() -> None:
    # the reference warehouse's narrowest way out of the dock is 2 x 0.30 m + ~0.46 m: 1 m of safety closes it
    result = sweep(cells_m=(0.10,), safeties_m=(0.0, 1.0), methods="smoothed", probes="P-001", jobs=1)
    ok, missing = result.rows
    assert ok.status == STATUS_OK and missing.status == STATUS_NO_PATH
    assert missing.length_m is None and missing.plan_time_s is None and missing.message
    assert missing.max_safety_m is not None and 0.0 < missing.max_safety_m < 1.0
    # that safety does connect, and a little more does not
    again = sweep(cells_m=(0.10,), safeties_m=(missing.max_safety_m, missing.max_safety_m + 0.01),
                  methods="smoothed", probes="P-001", jobs=1)
    assert [r.status for r in again.rows] == [STATUS_OK, STATUS_NO_PATH]


def test_largest_safety_inverts_the_planning_clearance() -> None:
    config = RunConfig(cell_m=0.10)
    target = RunConfig(cell_m=0.10, safety_m=0.2).clearance_m
    assert largest_safety_m(config, target) == pytest.approx(0.2, abs=2e-4)
    assert largest_safety_m(config, RunConfig(cell_m=0.10, safety_m=0.0).clearance_m - 0.01) is None
    assert largest_safety_m(config, None) is None


def test_bad_probe_and_values_are_one_line_config_errors() -> None:
    with pytest.raises(ConfigError, match="P-999"):
        sweep(cells_m=(0.3,), safeties_m=(0.0,), probes="P-999", jobs=1)
    with pytest.raises(ConfigError, match="--cell"):
        sweep(cells_m=(0.0,), safeties_m=(0.0,), jobs=1)
    with pytest.raises(ConfigError, match="--safety"):
        sweep(cells_m=(0.3,), safeties_m=(-0.1,), jobs=1)
    with pytest.raises(ConfigError, match="DOCK-Z"):
        sweep(cells_m=(0.3,), safeties_m=(0.0,), base=RunConfig(dock="DOCK-Z"), jobs=1)
    from cad_import import load_layout
    from firetwin.config import reference_drawing

    layout = load_layout(reference_drawing())
    assert resolve_probes(layout, None) == (None,)
    assert len(resolve_probes(layout, "all")) == len(layout.probes)


@pytest.mark.slow
def test_cli_sweep_writes_a_consistent_csv_and_html(tmp_path: Path) -> None:
    out = tmp_path / "sw"
    # --jobs 1: the files are the same from any executor (the pool's and Dask's rows are the in-process ones:
    # test_a_dask_scheduler_and_local_processes_give_the_rows_of_one_process; the CLI's --jobs reaches a pool in
    # test_hostile_cli's coverage --jobs 2); a pool here started two workers that each imported Firetwin, read the
    # drawing and loaded the kernels for four small tasks (4 s of CPU beside the other xdist worker)
    code = _cli_sweep(["--cell", "60cm,30cm", "--safety", "0,15cm", "--methods", "astar4,smoothed",
                       "--probes", "P-001", "--jobs", "1", "--out", str(out), "--quiet"])
    assert code == 0
    with open(out / "sweep.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert len(rows) == 2 * 2 * 2  # cells x safeties x methods (one probe)
    assert {(r["cell_m"], r["safety_m"]) for r in rows} == {("0.6", "0"), ("0.6", "0.15"), ("0.3", "0"), ("0.3", "0.15")}
    html = (out / "sweep.html").read_text(encoding="utf-8")
    assert "<script" not in html and "http://" not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")
    for row in rows:
        if row["status"] == STATUS_OK:
            assert float(row["length_m"]) > 0 and int(row["expanded_cells"]) > 0
        else:  # a no-path row: no route measures, and the page lists it
            assert row["status"] == STATUS_NO_PATH and row["length_m"] == "" and row["message"]
            assert row["message"].split(";")[0].replace("'", "&#39;") in html
    # the 60 cm conservative grid cannot leave the dock (the paper's 60 cm grid used cell centres)
    assert any(r["status"] == STATUS_NO_PATH and r["cell_m"] == "0.6" for r in rows)
    assert 'id="time-vs-cells"' in html and 'id="length-vs-safety"' in html


def test_render_is_atomic_and_repeatable(tmp_path: Path) -> None:
    result = sweep(cells_m=(0.30,), safeties_m=(0.0,), methods="smoothed", jobs=1)
    first = render_sweep(result, tmp_path).read_text(encoding="utf-8")
    second = render_sweep(result, tmp_path).read_text(encoding="utf-8")
    assert first == second
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.csv", "sweep.html"]


def test_log_chart_places_decades_evenly() -> None:
    svg = xy_chart([("a", "#000", "", [(10.0, 0.01), (1000.0, 1.0)])], x_label="cells", y_label="s",
                   chart_id="c", log_x=True, log_y=True, markers=True)
    import re

    cx = [float(v) for v in re.findall(r'<circle cx="([0-9.]+)"', svg)]
    assert len(cx) == 2 and math.isclose(cx[1] - cx[0], 640 - 62 - 16, rel_tol=1e-3)  # 10..1000 spans the axis


def _measures(rows):  # type: ignore[no-untyped-def]
    return [(r.cell_m, r.safety_m, r.goal, r.method, r.status, r.length_m, r.expanded_cells, r.max_safety_m) for r in rows]


@pytest.mark.slow
def test_a_dask_scheduler_and_local_processes_give_the_rows_of_one_process(dask_scheduler: str) -> None:
    kwargs = dict(cells_m=(0.30, 0.20), safeties_m=(0.0, 0.15), methods="smoothed", probes="P-001,P-040")
    inline = sweep(**kwargs, jobs=1)  # type: ignore[arg-type]
    pool = sweep(**kwargs, jobs=2)  # type: ignore[arg-type]
    dask = sweep(**kwargs, scheduler=dask_scheduler)  # type: ignore[arg-type]
    assert _measures(pool.rows) == _measures(inline.rows) == _measures(dask.rows)
    assert dask.jobs.startswith("Dask scheduler")


def test_sim_drives_only_the_driven_methods_and_records_the_response_time(tmp_path: Path) -> None:
    code = _cli_sweep(["--cell", "30cm", "--safety", "15cm", "--methods", "astar4,smoothed", "--probes", "P-001",
                       "--sim", "--jobs", "1", "--out", str(tmp_path), "--quiet"])
    assert code == 0
    with open(tmp_path / "sweep.csv", newline="", encoding="utf-8") as handle:
        rows = {r["method"]: r for r in csv.DictReader(handle)}
    assert rows["astar4"]["sim_time_s"] == ""  # the conventional baselines are never driven
    smoothed = rows["smoothed"]
    assert smoothed["sim_reached"] == "true" and smoothed["sim_reason"] == "reached"
    assert float(smoothed["sim_time_s"]) > float(smoothed["length_m"]) / 2.0  # no faster than 2 m/s
    assert int(smoothed["sim_collisions"]) == 0
    assert 'id="response-vs-safety"' in (tmp_path / "sweep.html").read_text(encoding="utf-8")


def test_the_timed_route_is_a_sweep_method_with_run_s_numbers() -> None:
    """``--methods smoothed,timed``: the timed row is the route alarm and coverage dispatch (the same planned route,
    faster), with the numbers of ``run``'s timed row."""
    import dataclasses

    from firetwin.pipeline import run_pipeline

    result = sweep(cells_m=(0.30,), safeties_m=(0.15,), methods="smoothed,timed", probes="P-001", jobs=1)
    smoothed, timed = result.rows
    assert (smoothed.method, timed.method) == ("smoothed", "timed")
    assert smoothed.status == timed.status == STATUS_OK
    assert timed.inflection_points == smoothed.inflection_points and timed.expanded_cells == smoothed.expanded_cells
    assert timed.estimate_s < smoothed.estimate_s
    run = run_pipeline(dataclasses.replace(RunConfig(simulate=False, cell_m=0.30, safety_m=0.15), probe="P-001"))
    assert timed.estimate_s == pytest.approx(run.paths["timed"].estimate_s, abs=1e-9)
    assert timed.length_m == pytest.approx(run.paths["timed"].length_m, abs=1e-9)


def _without_timings(rows):  # type: ignore[no-untyped-def]
    import dataclasses

    return [{k: v for k, v in dataclasses.asdict(r).items() if "time" not in k} for r in rows]


def test_a_grid_task_of_many_probes_gives_the_rows_of_one_task_per_probe() -> None:
    """A task of several goals reads every route from its start's shared fields (sweep.StartFields); each row must
    be the one a task of that goal alone gives (searches stopped at its goal): lengths, turns, cells expanded,
    clearances, estimates, every field but the timings."""
    from dataclasses import replace

    from firetwin.stages import load_stage
    from firetwin.sweep import GridTask, run_grid_task
    from planner.methods import METHODS

    probes = ("P-001", "P-007", "P-019", "P-030", "P-038", "P-042")
    keys = tuple(m.key for m in METHODS)
    for show_expanded in (True, False):  # without the plain search, expanded cells are the searches' settled cells
        config = replace(RunConfig(simulate=False, show_expanded=show_expanded), cell_m=0.20, safety_m=0.15)
        layout = load_stage(config)
        together = run_grid_task(GridTask(config, keys, probes, False, layout=layout))
        alone = [row for p in probes for row in run_grid_task(GridTask(config, keys, (p,), False, layout=layout))]
        assert len(together) == len(probes) * len(keys)
        assert sum(r.status == STATUS_OK for r in together) >= len(probes) * 3
        assert _without_timings(together) == _without_timings(alone), show_expanded


def test_drive_limits_the_twin_to_the_methods_it_names() -> None:
    """``GridTask.drive``: with ``simulate`` only the named driven methods go through the twin; the others are
    planned as before (the same rows without twin columns)."""
    from dataclasses import replace

    from firetwin.stages import load_stage
    from firetwin.sweep import GridTask, run_grid_task

    config = replace(RunConfig(simulate=True), cell_m=0.30, safety_m=0.15)
    layout = load_stage(config)
    methods = ("astar8safe", "smoothed")
    planned = run_grid_task(GridTask(config, methods, ("P-001",), False, layout=layout))
    driven = run_grid_task(GridTask(config, methods, ("P-001",), True, layout=layout, drive=("smoothed",)))
    raw, smoothed = driven
    assert (raw.method, smoothed.method) == methods
    assert raw.sim_reached is None and raw.sim_time_s is None
    assert smoothed.sim_reached is True and smoothed.sim_time_s is not None and smoothed.sim_collisions == 0

    def strip(rows):  # type: ignore[no-untyped-def]
        return [{k: v for k, v in row.items() if not k.startswith("sim_")} for row in _without_timings(rows)]

    assert strip(driven) == strip(planned)
    with pytest.raises(ConfigError, match="GridTask.drive: astar4 is not a driven method"):
        run_grid_task(GridTask(config, methods, ("P-001",), True, layout=layout, drive=("astar4",)))


def _sweep_json(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict:  # type: ignore[type-arg]
    import json

    capsys.readouterr()
    assert _cli_sweep([*argv, "--json", "--quiet"]) == 0
    return json.loads(capsys.readouterr().out)  # type: ignore[no-any-return]


def test_sweep_plans_with_the_runs_approach_radius_and_blockages(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """``sweep --approach-radius --block``: each row is the route ``run`` plans with the same flags (a blockage on
    the unblocked route's way moves it), and the page and the JSON say what every row was planned with."""
    import dataclasses

    from firetwin.pipeline import run_pipeline

    config = RunConfig(simulate=False, cell_m=0.30, safety_m=0.15, probe="P-017")
    free = run_pipeline(config).paths["smoothed"]
    (x0, y0), (x1, y1) = free.driven_m[2], free.driven_m[3]  # the middle of its longest leg
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    block = (mx - 0.5, my - 0.5, mx + 0.5, my + 0.5)
    text = ",".join(f"{v:.2f}" for v in block)
    out = _sweep_json(["--cell", "30cm", "--safety", "15cm", "--methods", "smoothed,timed", "--probes", "P-017",
                       "--block", text, "--approach-radius", "2m", "--out", str(tmp_path)], capsys)
    rows = {r["method"]: r for r in out["rows"]}
    run = run_pipeline(dataclasses.replace(config, blocks=(tuple(round(v, 2) for v in block),),
                                           approach_radius_m=2.0)).paths
    for key in ("smoothed", "timed"):
        assert rows[key]["status"] == STATUS_OK
        assert rows[key]["length_m"] == pytest.approx(run[key].length_m, abs=1e-4), key
        assert rows[key]["inflection_points"] == run[key].inflection_points, key
        assert rows[key]["estimate_s"] == pytest.approx(run[key].estimate_s, abs=1e-5), key
    assert rows["smoothed"]["length_m"] > free.length_m + 0.1  # the blockage did move the route
    assert out["settings"]["approach radius"] == "2 m" and text.split(",")[0] in out["settings"]["what-if blockages"]
    page = (tmp_path / "sweep.html").read_text(encoding="utf-8")
    assert "approach radius 2 m" in page and "what-if blockages" in page


def test_sweep_drives_with_the_runs_step_and_time_limit(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``sweep --sim --dt --max-time``: the twin stops at the limit as ``run``'s does, at the same step."""
    from firetwin.pipeline import run_pipeline

    out = _sweep_json(["--cell", "30cm", "--safety", "15cm", "--methods", "timed", "--probes", "P-017", "--sim",
                       "--dt", "0.01", "--max-time", "5", "--out", str(tmp_path)], capsys)
    (row,) = out["rows"]
    assert (row["sim_reached"], row["sim_reason"]) == (False, "timeout") and row["sim_time_s"] == pytest.approx(5.0)
    assert out["settings"]["twin step"] == "0.01 s" and out["settings"]["twin limit"] == "5 s"
    run = run_pipeline(RunConfig(cell_m=0.30, safety_m=0.15, probe="P-017", dt=0.01, max_time_s=5.0))
    timed = run.paths["timed"].sim
    assert not run.verdict.passed and timed is not None  # run fails the same route the same way
    assert (timed.reached, timed.reason) == (False, "timeout") and timed.time_s == pytest.approx(row["sim_time_s"])
