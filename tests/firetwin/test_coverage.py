"""firetwin.coverage: every probe on one cost field; agrees with A*, dispatch and run --probe's rule; the gate."""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest

import planner
from firetwin.config import RunConfig
from firetwin.pipeline import run_pipeline
from firetwin.coverage import coverage, parse_sim, select_simulated
from firetwin.dispatch import approach_model, dispatch
from firetwin.stages import grid_stage, load_stage
from planner.approach import approach_cell
from reports.coverage import render_coverage
from tests.firetwin._sample import AGREEMENT_PROBE, SPREAD_PROBES, driven_sample

SHELF = (550.0, 200.0, 610.0, 600.0)  # cm: a 0.6 x 4 m shelf in the middle of the room
DIVIDER = (1200.0, 0.0, 1220.0, 800.0)  # cm: a full-height shelf row that closes off the east compartment (8 x 8 m)


def write_test_drawing(path: Path, *, second_dock: bool = True, door_cm: float | None = None) -> Path:
    """A 20 x 8 m room (cm) split by a wall at x = 12 m: in the west part a shelf with probe P-SHELF above it,
    probes near each dock, docks D1 (west, facing east) and D2 (east, facing west); probe P-SEALED in the middle
    of the closed-off east compartment, farther than the approach radius from any cell the docks reach.
    ``door_cm``: a gap of that width in the dividing row (at y = 3 m)."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 5
    probe = doc.blocks.new("FLAME_PROBE")
    probe.add_circle((0, 0), 10)
    probe.add_attdef("ADDRESS", (0, 0))
    dock = doc.blocks.new("DOCK")
    dock.add_lwpolyline([(-30, -30), (30, -30), (30, 30), (-30, 30)], close=True)
    dock.add_attdef("NAME", (0, 0))
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (2000, 0), (2000, 800), (0, 800)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_lwpolyline([(-20, -20), (2020, -20), (2020, 820), (-20, 820)], close=True, dxfattribs={"layer": "WALLS"})
    x0, y0, x1, y1 = SHELF
    msp.add_lwpolyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], close=True, dxfattribs={"layer": "SHELVES"})
    x0, y0, x1, y1 = DIVIDER  # its own layer: nested closed rings on one layer alternate obstacle and hole
    parts = [(y0, y1)] if door_cm is None else [(y0, 300.0), (300.0 + door_cm, y1)]
    for low, high in parts:
        msp.add_lwpolyline([(x0, low), (x1, low), (x1, high), (x0, high)], close=True, dxfattribs={"layer": "SHELVES"})
    msp.add_blockref("DOCK", (100, 400), dxfattribs={"layer": "DOCK"}).add_auto_attribs({"NAME": "D1"})
    if second_dock:
        msp.add_blockref("DOCK", (1100, 200), dxfattribs={"layer": "DOCK", "rotation": 180}).add_auto_attribs(
            {"NAME": "D2"})
    for address, (x, y) in {"P-SHELF": (580, 400), "P-WEST": (250, 650), "P-EAST": (1000, 150),
                            "P-SEALED": (1700, 400)}.items():
        msp.add_blockref("FLAME_PROBE", (x, y), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": address})
    doc.saveas(path)
    return path


@pytest.fixture(scope="module")
def room(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunConfig, object, planner.OccupancyGrid]:
    path = write_test_drawing(tmp_path_factory.mktemp("room") / "room.dxf")
    config = RunConfig(drawing=path, simulate=False)
    layout = load_stage(config)
    return config, layout, grid_stage(layout, config).grid


@pytest.fixture(scope="module")
def warehouse() -> tuple[RunConfig, object, planner.OccupancyGrid]:
    config = RunConfig(simulate=False)
    layout = load_stage(config)
    return config, layout, grid_stage(layout, config).grid


@pytest.fixture(scope="module")
def warehouse_planned(warehouse):  # type: ignore[no-untyped-def]
    """``coverage --sim none`` of the reference warehouse from every dock, once for the tests that read it."""
    config, layout, grid = warehouse
    return coverage(layout, config, grid=grid, sim="none")


def test_heat_map_at_approach_cells_equals_astar(warehouse, warehouse_planned) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = warehouse
    result = warehouse_planned
    assert len(result.probes) == len(layout.probes) == 42
    dock_cell, _ = planner.nearest_free_cell(grid, layout.docks["DOCK-A"][:2])
    for probe in [p for p in result.probes if p.reachable][::6]:
        cell = grid.world_to_cell(probe.approach_m)
        expected = planner.astar(grid.blocked, dock_cell, cell, moves="8-safe").cost * grid.cell_m
        assert result.heat.cost_m[cell] == pytest.approx(expected, rel=1e-9), probe.address
        assert probe.approach_distance_m is not None and probe.approach_distance_m <= config.approach_radius_m + 1e-9


@pytest.mark.slow
def test_coverage_dispatch_and_run_probe_rule_agree(warehouse, warehouse_planned) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = warehouse
    result = warehouse_planned
    start_xy = grid.cell_to_world(planner.nearest_free_cell(grid, layout.docks["DOCK-A"][:2])[0])
    for probe in result.probes[::5]:
        alone = dispatch(probe.address, layout=layout, grid=grid, config=config)
        assert alone == probe  # same approach point, route, length, turns and estimate
        xy, distance = approach_cell(grid, layout.probes[probe.address], start_xy, radius_m=config.approach_radius_m,
                                     heading_rad=layout.docks["DOCK-A"][2], model=approach_model(config))
        assert probe.approach_m == pytest.approx(xy, abs=1e-4) and distance == pytest.approx(probe.approach_distance_m)
    for probe in result.probes[::14]:
        # `firetwin run --probe P` (the pipeline itself, without the twin): the same goal, length, turns and angle
        run = run_pipeline(dataclasses.replace(config, probe=probe.address, simulate=False))
        smoothed = run.paths["smoothed"]
        assert run.goal_m == pytest.approx(probe.approach_m, abs=1e-4), probe.address
        assert smoothed.length_m == pytest.approx(probe.length_m, abs=1e-9), probe.address
        assert smoothed.inflection_points == probe.inflection_points, probe.address
        assert smoothed.cumulative_turn_deg == pytest.approx(probe.cumulative_turn_deg, abs=1e-6), probe.address


def test_all_probes_reachable_and_routes_end_facing_the_probe(warehouse, warehouse_planned) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = warehouse
    result = warehouse_planned
    assert all(p.reachable for p in result.probes)
    # without the twin the verdict fails only the probes whose plan cannot decide the clearance (their timed route
    # swings its yaw rate more than the tracking allowance holds for: tests/firetwin/test_gate_clearance.py)
    assert all(": undecided: " in f and "swings its yaw rate" in f for f in result.verdict.failures)
    for p in result.probes:
        assert p.waypoints_m[0] == pytest.approx(layout.docks["DOCK-A"][:2])
        assert p.waypoints_m[-1] == pytest.approx(p.approach_m)
        metrics = planner.path_metrics(np.asarray(p.waypoints_m))
        assert p.length_m == pytest.approx(metrics.length)
        # both rotations in place (from the dock heading, and to face the probe) are counted in the turning angle
        assert p.cumulative_turn_deg == pytest.approx(
            metrics.cumulative_turn_deg + abs(p.initial_rotation_deg) + abs(p.final_turn_deg), abs=1e-6)
        if len(p.driven_m) >= 2 and p.approach_distance_m > grid.cell_m:  # the turn from the driven arrival
            (ax, ay), (bx, by) = p.driven_m[-2], p.driven_m[-1]
            heading = math.atan2(by - ay, bx - ax) + math.radians(p.final_turn_deg)
            facing = math.atan2(p.probe_m[1] - by, p.probe_m[0] - bx)
            assert math.cos(heading - facing) == pytest.approx(1.0, abs=1e-9)


def test_sealed_probe_is_unreachable_and_the_gate_names_it(room) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    result = coverage(layout, config, grid=grid, sim="none", max_response_s=600)
    sealed = next(p for p in result.probes if p.address == "P-SEALED")
    assert not sealed.reachable and "connected to the start" in sealed.reason and "point robot" in sealed.reason
    assert not result.verdict.passed
    assert [f.split(":")[0] for f in result.verdict.failures] == ["P-SEALED"]
    assert all(p.reachable for p in result.probes if p.address != "P-SEALED")


def test_a_narrow_door_gives_the_largest_safety_distance_that_connects(tmp_path: Path) -> None:
    config = RunConfig(drawing=write_test_drawing(tmp_path / "door.dxf", door_cm=100.0), simulate=False)
    layout = load_stage(config)
    grid = grid_stage(layout, config).grid
    response = dispatch("P-SEALED", layout=layout, grid=grid, config=config)
    assert not response.reachable and "largest safety distance that would connect" in response.reason
    allowed = float(response.reason.rsplit("connect: ", 1)[1].split(" m")[0])
    # the 1 m door passes a body of half-width up to 0.5 m: the safety distance the grid's inflation leaves
    body = grid.clearance_m - config.safety_m
    assert 0.0 <= allowed <= 0.50 - body + 1e-9 and allowed < config.safety_m
    wider = dataclasses.replace(config, safety_m=max(0.0, allowed - 0.02))
    assert dispatch("P-SEALED", layout=layout, grid=grid_stage(layout, wider).grid, config=wider).reachable


def test_gate_names_slow_probes(room) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    result = coverage(layout, config, grid=grid, sim="none", probes="P-SHELF,P-WEST,P-EAST", max_response_s=0.5)
    named = {f.split(":")[0] for f in result.verdict.failures}
    slow = {p.address for p in result.probes if p.estimated_response_s > 0.5}
    assert named == slow and slow
    assert all("estimated" in f for f in result.verdict.failures)


def test_probe_above_a_shelf_gets_an_aisle_point_within_the_radius(room) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    response = dispatch("P-SHELF", layout=layout, grid=grid, config=config)
    assert response.reachable
    x, y = response.approach_m
    assert response.approach_distance_m <= config.approach_radius_m
    x0, y0, x1, y1 = (v / 100 for v in SHELF)
    outside = x < x0 - grid.clearance_m + 1e-9 or x > x1 + grid.clearance_m - 1e-9
    assert outside and y0 - 0.1 <= y <= y1 + 0.1, "beside the shelf, in the aisle"
    assert not grid.blocked[grid.world_to_cell((x, y))]


def test_second_dock_serves_the_probes_it_reaches_first(room) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    result = coverage(layout, config, grid=grid, sim="none")
    served = {p.address: p.dock for p in result.probes if p.reachable}
    assert served["P-WEST"] == "D1" and served["P-EAST"] == "D2"
    only_d1 = coverage(layout, config, grid=grid, sim="none", docks=["D1"])
    east = next(p for p in only_d1.probes if p.address == "P-EAST")
    east_both = next(p for p in result.probes if p.address == "P-EAST")
    assert east.dock == "D1" and east.length_m > east_both.length_m


def test_sim_selection() -> None:
    assert parse_sim("none").mode == "none" and parse_sim("ALL").mode == "all" and parse_sim("worst:3").count == 3
    for bad in ("worst:0", "some", "worst:x"):
        with pytest.raises(Exception, match="--sim"):
            parse_sim(bad)


def test_worst_selection_picks_the_slowest_reachable(room) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    result = coverage(layout, config, grid=grid, sim="none")
    chosen = select_simulated(result.probes, parse_sim("worst:2"))
    times = sorted((p.estimated_response_s, p.address) for p in result.probes if p.reachable)
    assert {result.probes[i].address for i in chosen} == {a for _, a in times[-2:]}


def test_unknown_probe_or_dock_names_the_closest(room) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    with pytest.raises(Exception, match="closest known: P-SHELF"):
        coverage(layout, config, grid=grid, sim="none", probes="P-SHELV")
    with pytest.raises(Exception, match="no dock named 'D9'"):
        coverage(layout, config, grid=grid, sim="none", docks=["D9"])


def test_report_files(room, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    result = coverage(layout, config, grid=grid, sim="none", max_response_s=600)
    html = render_coverage(result, tmp_path)
    data = json.loads((tmp_path / "coverage.json").read_text())
    assert data["verdict"] == {"passed": False, "failures": list(result.verdict.failures)}
    assert data["params"]["cell_m"] == config.cell_m and "clearance_m" in data["params"]
    keys = ["address", "probe_m", "reachable", "reason", "dock", "approach_m", "length_m", "inflection_points",
            "cumulative_turn_deg", "estimated_response_s", "waypoints_m", "sim"]
    assert all(list(p)[:len(keys)] == keys for p in data["probes"])
    sealed = next(p for p in data["probes"] if p["address"] == "P-SEALED")
    assert sealed["reachable"] is False and sealed["approach_m"] is None and sealed["sim"] is None
    rows = (tmp_path / "coverage.csv").read_text().splitlines()
    assert len(rows) == 1 + len(result.probes) and rows[0].startswith("address,")
    text = html.read_text()
    assert "data:image/png;base64," in text and "P-SEALED" in text and "<script" in text
    assert "http://" not in text.replace("http://www.w3.org/2000/svg", "")


def _twin_config(config: RunConfig) -> RunConfig:
    return dataclasses.replace(config, simulate=True)


#: the room's reachable probes, driven in the twin
ROOM_DRIVEN = "P-WEST,P-EAST,P-SHELF"


@pytest.fixture(scope="module")
def room_driven(room):  # type: ignore[no-untyped-def]
    """``coverage --sim all`` of the room's reachable probes in this process (``--jobs 1``)."""
    config, layout, grid = room
    return coverage(layout, _twin_config(config), grid=grid, sim="all", probes=ROOM_DRIVEN, jobs=1)


@pytest.mark.slow
def test_twin_results_identical_inline_pool_and_dask(room, room_driven, dask_scheduler) -> None:  # type: ignore[no-untyped-def]
    config, layout, grid = room
    kwargs = dict(grid=grid, sim="all", probes=ROOM_DRIVEN)
    inline = room_driven
    pooled = coverage(layout, config, jobs=2, **kwargs)  # type: ignore[arg-type]
    assert [p.sim for p in inline.probes] == [p.sim for p in pooled.probes]
    assert all(p.sim is not None and p.sim.reached and p.sim.collisions == 0 for p in inline.probes)
    remote = coverage(layout, config, scheduler=dask_scheduler, **kwargs)  # type: ignore[arg-type]
    assert [p.sim for p in remote.probes] == [p.sim for p in inline.probes]


def test_a_twin_task_keeps_the_obstacle_kinds_of_the_layout(room) -> None:  # type: ignore[no-untyped-def]
    """A twin task's layout gives every layer the kind the drawing's does (a layer map's kinds set the scene's
    extrusion heights, as in ``run``'s twin, where the whole layout is driven)."""
    import pickle

    import firetwin.dispatch as D
    from cad_import import Layout, LayerInfo, LayerRole, ObstacleKind

    config, layout, grid = room
    name = sorted(layout.obstacles_by_layer)[0]
    kind = ObstacleKind.NOGO if layout.kind_of(name) is not ObstacleKind.NOGO else ObstacleKind.SHELF
    mapped = dataclasses.replace(layout, layers={**layout.layers, name: LayerInfo(name, LayerRole.OBSTACLE, {}, "map",
                                                                                  kind)})
    route = D.respond("P-WEST", layout=mapped, grid=grid, config=config, sources=D.sources_for(mapped),
                      field=D.source_field(grid, D.sources_for(mapped), config), bound=False)[1]
    task = Layout(**D.twin_task(mapped, config, route).layout_fields)
    assert task.kind_of(name) is kind
    assert {n: task.kind_of(n) for n in task.obstacles_by_layer} == {n: mapped.kind_of(n) for n in mapped.obstacles_by_layer}
    assert task == Layout(**D.twin_task(mapped, config, route).layout_fields)  # tasks of one drawing: equal layouts
    sent = pickle.loads(pickle.dumps(D.twin_task(mapped, config, route)))  # to a pool or Dask worker
    assert Layout(**sent.layout_fields) == task and Layout(**sent.layout_fields).kind_of(name) is kind


def test_twin_tasks_of_one_drawing_share_its_scene_and_drive_as_in_a_fresh_one(room, room_driven, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A thread's twin tasks of one drawing build its scene once; each task's run is the run of the session's
    coverage and of a fresh scene; a drawing that differs in anything (here only its file name) gets a scene of its
    own, the previous one closed; tasks in threads (a Dask worker's) never share a scene."""
    from concurrent.futures import ThreadPoolExecutor

    import firetwin.dispatch as D
    import twin.scene
    from firetwin.dispatch import run_twin_task, twin_task

    config, layout, grid = room
    driven = _twin_config(config)
    rows = {p.address: p for p in room_driven.probes}
    sources = D.sources_for(layout)
    field = D.source_field(grid, sources, driven)
    names = ROOM_DRIVEN.split(",")
    routes = [D.respond(a, layout=layout, grid=grid, config=driven, sources=sources, field=field, bound=False)[1]
              for a in names]
    built: list[object] = []
    real = twin.scene.Scene

    class Counted(real):  # type: ignore[misc, valid-type]
        def __init__(self, *args, **kwargs):  # type: ignore[no-untyped-def]
            built.append(self)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(twin.scene, "Scene", Counted)
    monkeypatch.setattr(D, "_SCENES", D._Scenes())
    sims = [run_twin_task(twin_task(layout, driven, route)) for route in routes]
    assert len(built) == 1 and sims == [rows[a].sim for a in names]
    monkeypatch.setattr(D, "_SCENES", D._Scenes())  # a fresh scene for the last route: the same run
    assert run_twin_task(twin_task(layout, driven, routes[-1])) == sims[-1] and len(built) == 2
    first = D._SCENES.scene
    copy = dataclasses.replace(layout, source=str(layout.source) + ".copy.dxf")  # the same geometry, another file
    assert run_twin_task(twin_task(copy, driven, routes[0])) == sims[0]
    assert len(built) == 3 and first.closed
    with ThreadPoolExecutor(3) as pool:  # three at once, twice: each thread drives in a scene of its own
        threaded = list(pool.map(run_twin_task, [twin_task(layout, driven, r) for r in routes] * 2))
    assert threaded == sims * 2


@pytest.mark.slow
def test_sim_all_on_the_reference_warehouse(reference_warehouse, reference_planned, reference_driven) -> None:  # type: ignore[no-untyped-def]
    """``--sim all --probes SAMPLE`` drives every probe it is given (the session's one run of the reference
    warehouse's spread and its likeliest failures, tests/firetwin/_sample.py, which test_agreement reads as well):
    every run reaches the probe without contact, the body keeping the safety distance, and the gate passes."""
    config, layout, grid = reference_warehouse
    result = reference_driven
    planned = reference_planned  # coverage(layout, config, docks="DOCK-A", grid=grid, sim="none")
    sample = driven_sample(planned.probes)
    assert set(layout.docks) == {"DOCK-A"} and len(layout.probes) == 42
    assert [p.address for p in result.probes] == sample and set(SPREAD_PROBES) <= set(sample) and len(sample) <= 18
    assert all(p.sim is not None for p in result.probes)
    bad = [(p.address, p.sim.reached, p.sim.collisions, round(p.sim.min_clearance_m, 3)) for p in result.probes
           if p.sim is not None and not (p.sim.reached and p.sim.collisions == 0
                                         and p.sim.min_clearance_m >= config.safety_m - 1e-3)]
    assert not bad, f"probes failing in the twin (address, reached, collisions, body clearance): {bad}"
    assert result.verdict.passed, result.verdict.failures


def test_the_driven_sample_holds_the_spread_and_the_likeliest_failures() -> None:
    """The session's twin sample: the spread, the agreement probe, and the tightest, longest and most-turning
    routes of the rows it is given (an unreachable row is never chosen)."""
    from types import SimpleNamespace

    def row(address: str, clearance: float, length: float, turns: int, reachable: bool = True) -> SimpleNamespace:
        return SimpleNamespace(address=address, planned_clearance_m=clearance, length_m=length,
                               inflection_points=turns, reachable=reachable)

    rows = [row("P-001", 0.50, 10.0, 2), row("P-007", 0.30, 12.0, 2), row("P-009", 0.60, 40.0, 1),
            row("P-010", 0.60, 20.0, 9), row("P-013", 0.01, 99.0, 99, reachable=False)]
    sample = driven_sample(rows)
    assert sample == sorted({*SPREAD_PROBES, AGREEMENT_PROBE, "P-007", "P-009", "P-010"})
    assert "P-001" not in sample and "P-013" not in sample


@pytest.mark.slow
def test_the_dispatched_route_is_the_timed_one_beside_the_paper_route_and_the_bound(room_driven) -> None:  # type: ignore[no-untyped-def]
    """Every reachable probe is dispatched on its timed route: its estimate is below the paper's route's, the lower
    bound is below both, and the twin drives the timed route safely in about its estimate's time."""
    result = room_driven
    assert sorted(p.address for p in result.probes) == sorted(ROOM_DRIVEN.split(","))
    for p in result.probes:
        assert p.route_method == "timed", p.address
        assert p.estimated_response_s is not None and p.paper_estimated_response_s is not None
        assert p.bound_s is not None and p.bound_length_m is not None
        assert p.bound_s <= p.estimated_response_s < p.paper_estimated_response_s, p.address
        assert p.bound_length_m <= p.length_m + 1e-9, p.address
        assert p.sim is not None and p.sim.reached and p.sim.collisions == 0 and not p.sim.failures, p.address
        # (the twin's run is not held to the bound: it ends within the follower's position tolerance, still slowing)
        assert p.sim.time_s == pytest.approx(p.estimated_response_s, rel=0.05), p.address
        assert p.bound_ratio == pytest.approx(p.sim.time_s / p.bound_s)


def test_run_and_alarm_report_one_lower_bound(room) -> None:  # type: ignore[no-untyped-def]
    """``run --probe``'s ``response_bound`` is the alarm's bound for the same route (one computation)."""
    config, layout, grid = room
    alarm = dispatch("P-WEST", layout=layout, grid=grid, config=config, dock="D1")
    run = run_pipeline(dataclasses.replace(config, probe="P-WEST", dock="D1"))
    assert alarm.bound_s is not None and run.response_bound is not None
    assert run.response_bound.time_s == pytest.approx(alarm.bound_s, abs=1e-9)
    assert run.response_bound.length_m == pytest.approx(alarm.bound_length_m, abs=1e-9)
