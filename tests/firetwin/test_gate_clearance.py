"""A probe the twin does not drive passes only when its planned route keeps the body the safety distance plus the
twin's tracking allowance from the obstacles (review helper-28 F3: a long narrow robot's S-turns passed
``coverage --sim none`` with a plan of 0.118 m while the twin came within 0.015 m of a wall, safety 0.05 m).

The rule is :func:`firetwin.verdict.clearance_undecided_by` (the allowance :func:`firetwin.verdict.tracking_allowance_m`,
measured by ``benchmarks/bench_tracking.py``); ``coverage --sim worst:N`` drives such probes, ``--sim none``,
``alarm --no-sim`` and ``plan`` fail them as undecided, naming the fix."""
from __future__ import annotations

import contextlib
import dataclasses
import io
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from firetwin.cli import main
from firetwin.config import RunConfig
from firetwin.coverage import coverage, parse_sim, select_simulated
from firetwin.verdict import (
    BAND_DT_S,
    CUT_PAPER_TRACKING_M,
    PAPER_CORNER_RAD,
    PAPER_TRACKING_M,
    SWUNG_TRACKING_M,
    TRACKING_M,
    TRACKING_MAX_SWING_RPS,
    TRACKING_SWING_RPS,
    MEASURED_LENGTH_M,
    MEASURED_WIDTH_M,
    clearance_undecided,
    coverage_verdict,
    tracking_allowance_m,
    undecided,
)
from reports.coverage import ProbeResponse, ProbeSim
from warehouse_cad.small import zigzag as zigzag_drawing

#: the review's drawing b3_zigzag_0.98_1.0x0.4_0.2.dxf (its gen_dxf.zigzag(path, 0.98, 2 * 0.98 + 0.4, baffles=4,
#: pitch=2.2), :func:`warehouse_cad.small.zigzag`) and the flags it was found with
ZIGZAG = dict(gap=0.98, corridor=2 * 0.98 + 0.4, baffles=4, pitch=2.2)
ZIGZAG_FLAGS = ["--robot", "100x40cm", "--safety", "5cm", "--cell", "20cm"]
ZIGZAG_CONFIG = dict(robot_length_m=1.0, robot_width_m=0.4, safety_m=0.05, cell_m=0.2)


@pytest.fixture(scope="module")
def zigzag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return zigzag_drawing(tmp_path_factory.mktemp("zigzag") / "zigzag.dxf", **ZIGZAG)  # type: ignore[arg-type]


def _row(address: str, body_m: float | None, *, swing: float = 0.5, sim: ProbeSim | None = None,
         method: str = "timed", estimate: float = 20.0) -> ProbeResponse:
    return ProbeResponse(address, (0.0, 0.0), True, "", "D1", (1.0, 1.0), 1.0, 10.0, 2, 90.0, 0.0, estimate, (), 0.5,
                         sim, route_method=method, planned_body_clearance_m=body_m, yaw_rate_swing_rps=swing)


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


# ----------------------------------------------------------------------------------------------- the rule
def test_an_undriven_probe_passes_only_when_its_plan_keeps_the_safety_distance_plus_the_allowance() -> None:
    config = RunConfig()
    needed = config.safety_m + tracking_allowance_m(config, 0.5)
    clear, close, unknown = _row("P-A", needed + 1e-3), _row("P-B", needed - 1e-3), _row("P-C", None)
    assert not clearance_undecided(clear, config) and clearance_undecided(close, config)
    assert clearance_undecided(unknown, config)  # not measured: only the twin can pass it
    verdict = coverage_verdict([clear, close, unknown], config)
    named = {f.split(":")[0]: f for f in verdict.failures}
    assert set(named) == {"P-B", "P-C"} and not verdict.passed
    assert all("undecided" in f and "drive it: --sim all or --sim worst:N" in f for f in named.values())
    assert f"{needed - 1e-3:.3f} m" in named["P-B"] and "not measured" in named["P-C"]
    # driven, the twin decides, whatever the plan kept
    kept = _row("P-B", needed - 1e-3, sim=ProbeSim(True, 20.0, 0, config.safety_m + 0.01))
    assert coverage_verdict([kept], config).passed
    lost = ProbeSim(True, 20.0, 0, config.safety_m - 0.01, failures=("the robot's body came within ...",))
    assert not coverage_verdict([_row("P-B", 1.0, sim=lost)], config).passed
    assert "run the alarm without --no-sim" in coverage_verdict([close], config,
                                                                drive_hint="run the alarm without --no-sim").failures[0]


def test_the_allowance_is_the_measured_one_for_the_route_and_only_the_twin_decides_beyond() -> None:
    """Within the yaw-rate swing the timed route's speed profile is made for the allowance is the small one; above it
    (S-turns, short arcs at speed) the large one; above the largest swing measured, and at a coarser step than the
    default, only the twin decides, however much room the plan keeps. The paper's route has its own, by its
    corners on the move."""
    config = RunConfig()
    assert tracking_allowance_m(config, TRACKING_SWING_RPS) == TRACKING_M < SWUNG_TRACKING_M
    assert tracking_allowance_m(config, TRACKING_SWING_RPS + 0.01) == SWUNG_TRACKING_M
    assert math.isinf(tracking_allowance_m(config, TRACKING_MAX_SWING_RPS + 0.01))
    swinging = _row("P-A", config.safety_m + SWUNG_TRACKING_M - 1e-3, swing=2.0)
    failure = coverage_verdict([swinging], config).failures[0]
    assert "undecided" in failure and "swings its yaw rate by 2.00 rad/s" in failure
    assert not clearance_undecided(dataclasses.replace(swinging, planned_body_clearance_m=1.0), config)
    beyond = _row("P-A", 5.0, swing=TRACKING_MAX_SWING_RPS + 0.01)
    assert clearance_undecided(beyond, config) and "only the twin can tell" in coverage_verdict([beyond], config).failures[0]
    coarse = RunConfig(dt=4 * BAND_DT_S)
    assert math.isinf(tracking_allowance_m(coarse, 0.5))
    assert clearance_undecided(_row("P-A", 5.0), coarse)
    assert "at --dt 0.0166667 s" in coverage_verdict([_row("P-A", 5.0)], coarse).failures[0]
    assert tracking_allowance_m(RunConfig(dt=0.004167), 0.5) == TRACKING_M  # the default step as result.json keeps it
    assert tracking_allowance_m(config, route_method="smoothed", corner_rad=PAPER_CORNER_RAD) == PAPER_TRACKING_M
    assert tracking_allowance_m(config, route_method="smoothed",
                                corner_rad=PAPER_CORNER_RAD + 0.01) == CUT_PAPER_TRACKING_M
    paper = _row("P-A", config.safety_m + PAPER_TRACKING_M + 1e-3, swing=0.0, method="smoothed")
    assert not clearance_undecided(paper, config)
    cut = dataclasses.replace(paper, paper_corner_deg=45.0)
    assert clearance_undecided(cut, config) and "45 deg corner it takes on the move" in coverage_verdict([cut], config).failures[0]


def test_nothing_decides_without_the_twin_where_nothing_was_measured() -> None:
    """Review 31: the allowance and the estimate's band were measured for robots 0.5-1.2 m long and 0.3-1.0 m wide
    at the default step. A 2.0 x 0.4 m robot lost 0.068 m against its plan (its final turn overshot by 5 deg) and
    took 1.65x its estimate; a step finer than the default was never measured either. There neither the plan nor
    the estimate decides, however much room and time they leave: the probe is undecided, saying why."""
    far = _row("P-A", 5.0, estimate=10.0)
    for config in (RunConfig(robot_length_m=2.0, robot_width_m=0.4), RunConfig(robot_length_m=0.4, robot_width_m=0.2),
                   RunConfig(dt=BAND_DT_S / 4)):
        assert math.isinf(tracking_allowance_m(config, 0.5)) and clearance_undecided(far, config)
        assert undecided(far, 60.0, config)
        failures = coverage_verdict([far], config, max_response_s=60.0).failures
        assert len(failures) == 2 and all("undecided" in f and "not measured" in f for f in failures)
    text = coverage_verdict([far], RunConfig(robot_length_m=2.0, robot_width_m=0.4)).failures[0]
    assert "for a 2 x 0.4 m robot (measured for 0.5-1.2 m long, 0.3-1 m wide" in text
    assert "at --dt 0.00104167 s" in coverage_verdict([far], RunConfig(dt=BAND_DT_S / 4)).failures[0]
    for length, width in ((MEASURED_LENGTH_M[1], MEASURED_WIDTH_M[1]), (MEASURED_LENGTH_M[0], MEASURED_WIDTH_M[0])):
        edge = RunConfig(robot_length_m=length, robot_width_m=width)  # the measured robots' extremes
        assert tracking_allowance_m(edge, 0.5) == TRACKING_M and not undecided(far, 60.0, edge)


def test_a_long_robot_from_a_pose_is_undecided_without_the_twin(tmp_path: Path) -> None:
    """The review's case: a 2.0 x 0.4 m robot sent from (1.8, 2.0) facing east on a zigzag. Its plan keeps 0.110 m
    (the safety distance 0.05 m plus the small allowance would have passed it) while the twin came within 0.042 m
    of a wall: ``alarm --no-sim`` now leaves it to the twin, naming the robot and the fix."""
    from warehouse_cad.small import build_drawing

    drawing = build_drawing("zigzag", 1.18, 2.0, tmp_path / "zigzag.dxf")
    code, _out, err = _run(["alarm", "P-001", str(drawing), "--robot", "200x40cm", "--safety", "5cm", "--cell", "20cm",
                            "--from", "1.8,2.0,0", "--no-sim"])
    assert code == 1 and "undecided" in err and "for a 2 x 0.4 m robot" in err
    assert "drive it: run the alarm without --no-sim" in err


def test_worst_n_drives_the_probes_whose_clearance_the_plan_cannot_decide() -> None:
    config = RunConfig()
    needed = config.safety_m + tracking_allowance_m(config, 0.5)
    slow, close, clear = _row("P-A", 1.0, estimate=30.0), _row("P-B", needed - 0.01), _row("P-C", needed + 0.01)
    rows = [slow, close, clear]
    assert select_simulated(rows, parse_sim("worst:1"), None, config) == [0, 1]
    assert select_simulated(rows, parse_sim("worst:1")) == [0]  # without the settings: the slowest only
    assert select_simulated(rows, parse_sim("none"), None, config) == []


# ----------------------------------------------------------------------------------------------- the plan's figure
def _swept_footprint_clearance(pieces, obstacles, length_m: float, width_m: float) -> float:  # type: ignore[no-untyped-def]
    """Independent, dense check: the footprint every 0.2 degree and 5 mm of every piece, exact shapely distance."""
    hl, hw = length_m / 2, width_m / 2
    best = math.inf
    for piece in pieces:
        count = max(2, int(max(abs(piece.turn_rad) / math.radians(0.2), piece.length_m / 0.005)) + 1)
        x, y, h = piece.pose_at(np.linspace(0.0, piece.length_m, count))
        if piece.kind == "spin":
            h = piece.heading0 + np.linspace(0.0, piece.turn_rad, count)
        c, s = np.cos(h)[:, None], np.sin(h)[:, None]
        corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        xs = x[:, None] + c * corners[:, 0] - s * corners[:, 1]
        ys = y[:, None] + s * corners[:, 0] + c * corners[:, 1]
        rings = shapely.polygons(np.stack([xs, ys], axis=-1))
        best = min(best, float(np.min(shapely.distance(rings, obstacles))))
    return best


def test_the_planned_body_clearance_is_the_dispatched_routes_swept_footprint(zigzag: Path) -> None:
    """coverage's ``planned_body_clearance_m`` is the footprint swept along the timed route's pieces (rotations
    included): a lower bound within a centimetre and a half of a dense independent check, never below the timed
    route's own figure (which it only has to keep up to the safety distance plus the tracking margin)."""
    import firetwin
    from firetwin.route import dispatch_clearance

    planner_ = firetwin.RoutePlanner(zigzag, simulate=False, **ZIGZAG_CONFIG)
    table = coverage(planner_.layout, planner_.config, grid=planner_.grid, sim="none")
    rows = {p.address: p for p in table.probes}
    for address in ("P-002", "P-003"):
        route = planner_.route(address)
        assert route.timed is not None and rows[address].route_method == "timed"
        planned = dispatch_clearance(planner_.layout, route, planner_.config)
        dense = _swept_footprint_clearance(route.timed.pieces, planner_.layout.obstacles, 1.0, 0.4)
        assert dense - 0.015 <= planned <= dense + 1e-9  # its footprints every degree and 2 cm, less their travel
        assert planned >= route.timed.min_clearance_m - 1e-9
        assert rows[address].planned_body_clearance_m == pytest.approx(planned, abs=1e-12)
    still = planner_.route("P-001")  # the dock is the approach point: the robot only turns, where it stands
    assert not still.moving
    assert rows["P-001"].planned_body_clearance_m == pytest.approx(
        min(still.start_clearance_m, still.final_turn_clearance_m))


# ----------------------------------------------------------------------------------------------- the finding
@pytest.mark.slow
def test_the_reviews_zigzag_is_undecided_without_the_twin(zigzag: Path) -> None:
    """F3: ``coverage --sim none`` passed P-002 and P-003 of the zigzag; their S-turns swing the yaw rate past what
    the allowance holds for, so without the twin they are undecided (exit 1, the reason and the fix), as are
    ``alarm --no-sim`` and ``plan``; the dock's probe, where the robot only turns, passes on its plan."""
    code, _out, err = _run(["coverage", str(zigzag), *ZIGZAG_FLAGS, "--sim", "none", "--max-response", "60s",
                            "--quiet", "--out", str(zigzag.parent / "coverage")])
    assert code == 1
    assert ("P-002: undecided: the planned route keeps the body 0.118 m from the obstacles, less than the safety "
            f"distance 0.05 m plus the twin's tracking allowance {SWUNG_TRACKING_M:.3f} m") in err
    assert "on a route that swings its yaw rate by 2.87 rad/s within 0.33 s" in err
    assert "P-003: undecided:" in err and "P-001" not in err and "drive it: --sim all or --sim worst:N" in err
    code, _out, err = _run(["alarm", "P-002", str(zigzag), *ZIGZAG_FLAGS, "--no-sim"])
    assert code == 1 and "undecided" in err and "drive it: run the alarm without --no-sim" in err
    code, _out, err = _run(["plan", str(zigzag), *ZIGZAG_FLAGS, "--probe", "P-002", "--quiet", "--out",
                            str(zigzag.parent / "plan")])
    assert code == 1 and "timed route: undecided" in err and "firetwin run (without --no-sim)" in err
    # the paper's route, which run drives and judges too, takes two small turns as one 63 deg corner on the move
    assert "smoothed route: undecided" in err and "on a 63 deg corner it takes on the move" in err
    code, _out, err = _run(["run", str(zigzag), *ZIGZAG_FLAGS, "--probe", "P-002", "--no-sim", "--quiet", "--out",
                            str(zigzag.parent / "run")])
    assert code == 1 and "timed route: undecided" in err


@pytest.mark.slow
def test_the_default_selection_drives_the_zigzags_undecided_probes_and_the_twin_fails_them(zigzag: Path) -> None:
    """With the twin, ``--sim worst:1`` drives both undecided probes (not only the slowest), and the gate fails
    exactly what driving every probe fails: the body 0.015 m from a wall, under the safety distance 0.05 m."""
    import firetwin

    planner_ = firetwin.RoutePlanner(zigzag, **ZIGZAG_CONFIG)
    worst = coverage(planner_.layout, planner_.config, grid=planner_.grid, sim="worst:1", max_response_s=60.0, jobs=1)
    driven = {p.address for p in worst.probes if p.sim is not None}
    assert driven == {"P-002", "P-003"}
    every = coverage(planner_.layout, planner_.config, grid=planner_.grid, sim="all", max_response_s=60.0, jobs=1)
    assert worst.verdict.failures == every.verdict.failures
    assert {f.split(":")[0] for f in every.verdict.failures} == {"P-002", "P-003"}
    assert all("body came within" in f for f in every.verdict.failures)
    assert all(p.sim.min_clearance_m < planner_.config.safety_m for p in every.probes if p.address != "P-001")


def test_a_plan_with_room_passes(tmp_path: Path) -> None:
    """``plan`` still passes a route whose plan keeps the allowance (the 20 x 8 m room of test_coverage)."""
    from tests.firetwin.test_coverage import write_test_drawing

    drawing = write_test_drawing(tmp_path / "room.dxf")
    code, out, err = _run(["plan", str(drawing), "--probe", "P-WEST", "--out", str(tmp_path / "out"),
                           "--unassigned", "ignore"])
    assert code == 0 and "PASSED" in out, err


@pytest.mark.slow
def test_the_reference_warehouse_at_the_defaults_is_undecided_only_where_its_routes_swing(  # type: ignore[no-untyped-def]
        reference_warehouse) -> None:
    """At the defaults every probe of the reference warehouse whose timed route stays within the yaw-rate swing its
    speed profile is made for keeps the allowance on its plan (the least by 9 mm); the probes left to the twin are
    those whose route swings more (a short arc at speed, 1.64 rad/s), each named as undecided."""
    config, layout, grid = reference_warehouse
    table = coverage(layout, config, grid=grid, sim="none")
    inside = [p for p in table.probes if p.yaw_rate_swing_rps <= TRACKING_SWING_RPS]
    assert len(inside) >= 37 and all(not clearance_undecided(p, config) for p in inside)
    margins = [p.planned_body_clearance_m - config.safety_m - TRACKING_M for p in inside
               if p.planned_body_clearance_m is not None]
    assert len(margins) == len(inside) and min(margins) >= 0.005
    undecided = {f.split(":")[0] for f in table.verdict.failures if "undecided" in f}
    assert undecided <= {p.address for p in table.probes if p.yaw_rate_swing_rps > TRACKING_SWING_RPS}
    assert all("swings its yaw rate" in f for f in table.verdict.failures if "undecided" in f)


def test_the_twin_drives_a_tight_zigzags_s_turns_without_contact(tmp_path: Path) -> None:
    """A 50 x 45 cm robot through baffles 1.23 m apart at 30 cm cells: the timed route turns from one 0.45 m arc
    straight into the opposite one. Taken at the speed each arc allows alone, the follower's ramps lagged and the
    body touched a wall (0.000 m, a collision, bench_tracking); at the speed the whole change of curvature allows,
    every probe is reached without contact and the body keeps the safety distance."""
    import firetwin
    from warehouse_cad.small import build_drawing

    drawing = build_drawing("zigzag", 1.23, 0.5, tmp_path / "zigzag.dxf")
    planner_ = firetwin.RoutePlanner(drawing, robot_length_m=0.5, robot_width_m=0.45, safety_m=0.05, cell_m=0.3)
    result = coverage(planner_.layout, planner_.config, grid=planner_.grid, sim="all", jobs=1)
    assert [p.address for p in result.probes] == ["P-001", "P-002", "P-003"]
    for p in result.probes:
        assert p.sim is not None and p.sim.reached and p.sim.collisions == 0, p.address
        assert p.sim.min_clearance_m >= planner_.config.safety_m, p.address
