"""The route, the goal move, the final turn and the verdict on layouts built in code (no CLI)."""
from __future__ import annotations

import math

import pytest
from shapely.geometry import LineString, box

import planner
from cad_import import Layout
from firetwin.config import RunConfig
from firetwin.route import build_route, make_route, rotation_clearance, sources_for
from firetwin.stages import body_for, grid_stage
from firetwin.verdict import (
    TIMED_TWIN_OVER_ESTIMATE,
    TWIN_OVER_ESTIMATE,
    coverage_verdict,
    run_verdict,
    sim_failures,
    undecided,
)
from planner.approach import ProbeUnreachableError
from reports.coverage import ProbeResponse, ProbeSim
from reports.model import CollisionReport, PathReport, SimReport
from twin.types import RobotSpec


def _room(width: float = 12.0, height: float = 8.0) -> object:
    outer = box(-0.2, -0.2, width + 0.2, height + 0.2)
    return outer.difference(box(0.0, 0.0, width, height))


def _layout(probes: dict[str, tuple[float, float]], extra: dict[str, object] | None = None) -> Layout:
    layers: dict[str, object] = {"WALLS": _room()}
    layers.update(extra or {})
    return Layout.from_polygons(layers, probes=probes, docks={"D1": (1.5, 4.0, 0.0)})  # type: ignore[arg-type]


def _plan(layout: Layout, probe: str, **options: object) -> tuple[RunConfig, object]:
    config = RunConfig(simulate=False, **options)  # type: ignore[arg-type]
    grid = grid_stage(layout, config).grid
    return config, make_route(layout, grid, config, sources=sources_for(layout, dock="D1"), probe=probe)


def test_route_counts_both_rotations_and_ends_within_the_radius() -> None:
    layout = _layout({"P-UP": (9.0, 7.0)}, {"SHELVES": box(7.5, 5.5, 10.5, 8.0)})
    config, route = _plan(layout, "P-UP")
    metrics = planner.path_metrics(route.planned_xy)
    assert route.turning_deg == pytest.approx(metrics.cumulative_turn_deg + abs(math.degrees(route.initial_rotation_rad))
                                              + abs(math.degrees(route.final_turn_rad)), abs=1e-9)
    assert route.goal.distance_m <= config.approach_radius_m + 1e-9
    assert route.driven_xy[0] == route.planned_xy[0] == (1.5, 4.0) and route.driven_xy[-1] == route.goal.xy
    # the final turn keeps the safety distance plus the tracking margin, measured on the footprint
    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    arrival = math.atan2(route.driven_xy[-1][1] - route.driven_xy[-2][1], route.driven_xy[-1][0] - route.driven_xy[-2][0])
    measured = rotation_clearance(layout.obstacles, robot, route.goal.xy, arrival, route.final_turn_rad)
    assert measured == pytest.approx(route.final_turn_clearance_m, abs=1e-9)
    assert measured >= body_for(config).fan_required_m - 1e-3


def test_a_start_heading_away_from_the_route_is_a_counted_rotation() -> None:
    layout = Layout.from_polygons({"WALLS": _room()}, probes={"P-1": (10.0, 4.0)}, docks={"D1": (1.5, 4.0, math.pi)})
    config = RunConfig(simulate=False)
    grid = grid_stage(layout, config).grid
    route = make_route(layout, grid, config, sources=sources_for(layout, dock="d1"), probe="p-1")  # case-insensitive
    assert abs(route.initial_rotation_rad) == pytest.approx(math.pi, abs=0.05)
    assert route.turning_deg >= 175.0
    still = make_route(layout, grid, config, sources=sources_for(layout, from_pose=(1.5, 4.0)), probe="P-1")
    assert still.initial_rotation_rad == 0.0 and still.estimate_s < route.estimate_s


def test_a_probe_beside_a_dead_end_without_turning_room_is_unreachable_with_the_reason() -> None:
    # a 1.2 m corridor running 6 m east from the room: the 70 x 60 cm body drives it (travel clearance 0.49 m) but
    # turning sweeps its corners to 0.46 m from the centre, and needs 0.19 m more (safety + tracking margin); the
    # probe hangs on the corridor's side wall by its end, so every approach point in it needs a quarter turn it has
    # no room for (a probe on a wall is in sight from anywhere: the wall it is on hides nothing)
    corridor = box(12.0, 3.4, 18.2, 4.6)
    walls = _room().union(box(12.0, 3.2, 18.4, 4.8)).difference(corridor).union(box(18.2, 3.2, 18.4, 4.8))
    layout = Layout.from_polygons({"WALLS": walls}, probes={"P-END": (17.6, 4.7)}, docks={"D1": (1.5, 4.0, 0.0)})
    config = RunConfig(simulate=False, approach_radius_m=1.5)
    grid = grid_stage(layout, config).grid
    with pytest.raises(ProbeUnreachableError, match="turn to face") as caught:
        build_route(layout, grid, config, sources=sources_for(layout, dock="D1"), probe="P-END")
    assert "P-END" in str(caught.value)
    # with room to turn (a wider radius reaches the room), the probe is served, and never from beyond the radius
    wide = RunConfig(simulate=False, approach_radius_m=6.0)
    route = make_route(layout, grid_stage(layout, wide).grid, wide, sources=sources_for(layout, dock="D1"),
                       probe="P-END")
    assert route.goal.distance_m <= 6.0 + 1e-9 and route.final_turn_clearance_m >= body_for(wide).fan_required_m - 1e-3


def _sim(**changes: object) -> SimReport:
    base = dict(reached=True, reason="reached", time_s=20.0, distance_m=10.0, min_clearance_m=0.3,
                max_cross_track_m=0.01, collisions=(), kinematic_estimate_s=20.0, trajectory=(), wall_time_s=0.1)
    base.update(changes)
    return SimReport(**base)  # type: ignore[arg-type]


def test_the_verdict_fails_on_collision_not_reached_and_body_clearance() -> None:
    config = RunConfig()
    assert sim_failures(_sim(), config) == []
    assert "collision" in sim_failures(_sim(collisions=(CollisionReport(1.0, 2.0, 3.0, "SHELVES"),)), config)[0]
    assert "did not reach" in sim_failures(_sim(reached=False, reason="stuck"), config)[0]
    assert "safety distance" in sim_failures(_sim(min_clearance_m=0.14), config)[0]
    path = PathReport("smoothed", "smoothed", ((0.0, 0.0), (1.0, 0.0)), 1.0, 0, 0.0, 0, 0.0, 0.5, sim=_sim())
    assert run_verdict(path, config, 0.0).passed


def test_run_judges_fail_on_time_and_clearance_on_the_dispatched_route_as_alarm_does() -> None:
    """``run``'s --fail-on time is the timed route's (the one alarm and coverage dispatch and judge), its clearance
    the least of both driven routes; the smoothed route's own twin failures still fail it."""
    from firetwin.config import parse_fail_on

    smoothed = PathReport("smoothed", "smoothed", ((0.0, 0.0), (1.0, 0.0)), 1.0, 0, 0.0, 0, 0.0, 0.5,
                          sim=_sim(time_s=27.6, min_clearance_m=0.28))
    timed = PathReport("timed", "timed", ((0.0, 0.0), (1.0, 0.0)), 1.0, 0, 0.0, 0, 0.0, 0.5,
                       sim=_sim(time_s=20.5, min_clearance_m=0.26))
    slow = RunConfig(fail_on=parse_fail_on(["time>25"])[0])
    assert not run_verdict(smoothed, slow, 0.0).passed and run_verdict(smoothed, slow, 0.0, dispatched=timed).passed
    close = RunConfig(fail_on=parse_fail_on(["clearance<27cm"])[0])
    assert run_verdict(smoothed, close, 0.0).passed and not run_verdict(smoothed, close, 0.0, dispatched=timed).passed
    nearer = PathReport("smoothed", "smoothed", ((0.0, 0.0), (1.0, 0.0)), 1.0, 0, 0.0, 0, 0.0, 0.5,
                        sim=_sim(time_s=27.6, min_clearance_m=0.25))
    assert not run_verdict(nearer, close, 0.0, dispatched=timed).passed  # the smoothed run came closer still
    crashed = PathReport("smoothed", "smoothed", ((0.0, 0.0), (1.0, 0.0)), 1.0, 0, 0.0, 0, 0.0, 0.5,
                         sim=_sim(collisions=(CollisionReport(1.0, 2.0, 3.0, "SHELVES"),)))
    assert not run_verdict(crashed, RunConfig(), 0.0, dispatched=timed).passed


def test_a_comparison_route_that_fails_in_the_twin_is_noted_beside_a_passed_verdict() -> None:
    """The paper's improved 8-way route is driven for the comparison only (never dispatched): its collision does not
    fail the verdict, and is not left unexplained either (a large robot catches a shelf on its staircase)."""
    from firetwin.pipeline import comparison_notes

    def path(key: str, label: str, sim: SimReport) -> PathReport:
        return PathReport(key, label, ((0.0, 0.0), (1.0, 0.0)), 1.0, 0, 0.0, 0, 0.0, 0.5, sim=sim)

    config = RunConfig()
    crashed = _sim(reached=False, reason="stuck", collisions=(CollisionReport(41.2, 24.2, 36.0, "SHELVES"),))
    paths = {"astar8safe": path("astar8safe", "Improved 8-way A*", crashed),
             "smoothed": path("smoothed", "smoothed", _sim()), "timed": path("timed", "timed", _sim())}
    (note,) = comparison_notes(paths, config)
    assert note.startswith("comparison only: Improved 8-way A*") and "SHELVES at t = 41.20 s" in note
    assert run_verdict(paths["smoothed"], config, 0.0, dispatched=paths["timed"]).passed
    paths["astar8safe"] = path("astar8safe", "Improved 8-way A*", _sim())
    assert comparison_notes(paths, config) == ()
    paths["smoothed"] = path("smoothed", "smoothed", crashed)  # the judged routes' failures are the verdict's
    assert comparison_notes(paths, config) == ()


def _row(address: str, estimate: float, sim_time: float | None = None) -> ProbeResponse:
    """A made-up reachable row whose plan keeps the body 0.5 m from the obstacles (its clearance decided: these
    tests are about time; tests/firetwin/test_gate_clearance.py about the clearance)."""
    sim = None if sim_time is None else ProbeSim(True, sim_time, 0, 0.3)
    return ProbeResponse(address, (0.0, 0.0), True, "", "D1", (1.0, 1.0), 1.0, 10.0, 2, 90.0, 0.0, estimate, (),
                         0.5, sim, planned_body_clearance_m=0.5)


def test_the_gate_never_decides_a_probe_the_estimate_cannot_decide() -> None:
    config = RunConfig()
    low, high = TWIN_OVER_ESTIMATE
    limit = 60.0
    clear_pass, clear_fail, close = _row("P-A", limit / high - 1), _row("P-B", limit / low + 1), _row("P-C", limit)
    assert not undecided(clear_pass, limit) and not undecided(clear_fail, limit) and undecided(close, limit)
    verdict = coverage_verdict([clear_pass, clear_fail, close], config, max_response_s=limit)
    named = {f.split(":")[0]: f for f in verdict.failures}
    assert set(named) == {"P-B", "P-C"} and "undecided" in named["P-C"]
    # driven, the twin's time decides
    driven = coverage_verdict([_row("P-C", limit, sim_time=limit - 1)], config, max_response_s=limit)
    assert driven.passed


def test_the_timed_route_s_band_is_its_own() -> None:
    """The timed route's estimate is its speed profile: its narrower band decides probes the paper's route's
    estimate could not, and still leaves the close ones undecided."""
    import dataclasses

    low, high = TIMED_TWIN_OVER_ESTIMATE
    assert TWIN_OVER_ESTIMATE[0] < low < 1.0 < high < TWIN_OVER_ESTIMATE[1]
    limit = 60.0
    decided = dataclasses.replace(_row("P-D", limit / high - 0.5), route_method="timed")
    assert not undecided(decided, limit)
    assert undecided(dataclasses.replace(decided, route_method="smoothed"), limit)
    assert undecided(dataclasses.replace(_row("P-E", limit), route_method="timed"), limit)
    verdict = coverage_verdict([decided], RunConfig(), max_response_s=limit)
    assert verdict.passed


def test_every_time_limit_of_the_gate_is_decided_by_the_band_or_left_to_the_twin() -> None:
    """--max-time and --fail-on time are limits like --max-response: an estimate over the twin's time limit fails
    (the twin would stop first), one whose band holds the limit is undecided; at a coarser --dt than the bands were
    measured at, no estimate decides a time limit."""
    from firetwin.config import parse_fail_on
    from firetwin.coverage import parse_sim, select_simulated
    from firetwin.verdict import BAND_DT_S

    low, high = TWIN_OVER_ESTIMATE
    slow, close, quick = _row("P-A", 35.0), _row("P-B", 30.0), _row("P-C", 30.0 / high - 1)
    timed_out = coverage_verdict([slow, quick], RunConfig(max_time_s=30.0 / low - 0.5))
    assert [f.split(":")[0] for f in timed_out.failures] == ["P-A"] and "--max-time" in timed_out.failures[0]
    bounded = RunConfig(max_time_s=30.0)
    assert undecided(close, None, bounded) and not undecided(close, None) and not undecided(quick, None, bounded)
    gate = RunConfig(fail_on=parse_fail_on(["time>30"])[0])
    verdict = coverage_verdict([close, quick], gate)
    assert [f.split(":")[0] for f in verdict.failures] == ["P-B"] and "--fail-on time>30" in verdict.failures[0]
    over = _row("P-D", 30.0 / low + 5)  # the slowest, decided (over the limit)
    assert select_simulated([close, quick, over], parse_sim("worst:1"), None, gate) == [0, 2]  # and the undecided
    coarse = RunConfig(dt=4 * BAND_DT_S)
    assert undecided(quick, 60.0, coarse) and not undecided(quick, 60.0, RunConfig())
    assert not undecided(quick, None, coarse)  # --max-time 600 s is far from any coarse step's twin time
    assert undecided(quick, None, RunConfig(dt=4 * BAND_DT_S, max_time_s=3 * (quick.estimated_response_s or 0.0)))
    assert not undecided(quick, 60.0, RunConfig(dt=0.004167))  # the default step as a result.json keeps it
    assert all("undecided" in f for f in coverage_verdict([quick], coarse, max_response_s=60.0).failures)
    assert coverage_verdict([_row("P-C", quick.estimated_response_s or 0.0, sim_time=20.0)], coarse,
                            max_response_s=60.0).passed  # driven, the twin decides


def test_the_grid_margin_lets_the_robot_round_the_end_of_a_line_at_the_drawings_edge() -> None:
    """Two walls of open lines that end at the drawing's extent and a divider between them: the only way from the
    west half to the east half goes round the walls' ends, outside the drawn extent (the grid's margin)."""
    walls = {"WALLS": box(0.0, -0.025, 10.0, 0.025).union(box(0.0, 3.975, 10.0, 4.025)),
             "SHELVES": box(4.975, 0.0, 5.025, 4.0)}
    layout = Layout.from_polygons(walls, probes={"P-E": (7.5, 2.0)})  # type: ignore[arg-type]
    config = RunConfig(simulate=False)
    grid = grid_stage(layout, config).grid
    route = make_route(layout, grid, config, sources=sources_for(layout, from_pose=(2.5, 2.0)), goal_xy=(7.5, 2.0))
    xs = [x for x, _ in route.planned_xy]
    assert min(xs) < 0.0 or max(xs) > 10.0  # it went round an end
    assert route.planned_clearance_m >= config.half_width_clearance_m - 1e-6


@pytest.mark.parametrize("door", [False, True])
def test_a_probe_behind_a_wall_is_not_served_from_the_other_room(door: bool) -> None:
    """A probe 1 m inside a closed 2.4 x 2.4 m room: its nearest free cells lie outside, behind the room's wall,
    where the route used to stop and pass. No cell behind a wall serves a probe: without a door the probe is
    unreachable, saying so; with a door the robot stops where it sees the probe through it. A rack between the approach point and the probe (as
    over every rack) hides nothing."""
    walls = box(6.0, 2.0, 8.6, 4.6).difference(box(6.1, 2.1, 8.5, 4.5))
    if door:  # a 1.4 m opening in the room's west wall
        walls = walls.difference(box(5.9, 2.6, 6.2, 4.0))
    layout = _layout({"P-IN": (7.1, 3.3), "P-RACK": (3.0, 6.5)},
                     {"ROOM WALLS": walls, "SHELVES": box(2.0, 6.0, 4.0, 7.0)})
    assert layout.kind_of("ROOM WALLS").value == "wall"
    if not door:
        with pytest.raises(ProbeUnreachableError, match="behind a wall from the probe"):
            _plan(layout, "P-IN")
    else:
        _config, route = _plan(layout, "P-IN")  # in sight of the probe through the door, or in the room
        assert not LineString([route.goal.xy, (7.1, 3.3)]).intersects(walls)
    _config, over_rack = _plan(layout, "P-RACK")  # served from the aisle, across the rack below it
    assert math.dist(over_rack.goal.xy, (3.0, 6.5)) <= 3.0
