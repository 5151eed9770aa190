"""The verdict: one module decides PASSED / FAILED for every command (run, plan, alarm, coverage, sweep, simulate).

A driven run fails on a collision, on not reaching its goal and on the body coming closer than the safety distance
(:func:`sim_failures`); ``--fail-on`` conditions add theirs (:func:`check_fail_on`); a whole-warehouse gate
(:func:`coverage_verdict`) names each failing probe and never passes a probe the twin would fail: not on a time the
estimate cannot decide (:func:`undecided`), nor on a plan whose body clearance the twin's tracking could use up
(:func:`clearance_undecided`, :func:`tracking_allowance_m`); a run without the twin the same
(:func:`undriven_failures`).
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from firetwin.config import FailCondition, RunConfig
from reports.model import Verdict

if TYPE_CHECKING:
    from reports.coverage import ProbeResponse
    from reports.model import PathReport, SimReport

__all__ = ["TIMED_TWIN_OVER_ESTIMATE", "TWIN_OVER_ESTIMATE", "check_fail_on", "estimate_band", "coverage_verdict", "folded", "run_verdict", "sim_failures",
           "undecided", "undecided_by", "BAND_DT_S", "COARSE_TWIN_OVER_ESTIMATE", "clearance_undecided",
           "clearance_undecided_by", "needed_clearance_m", "tracking_allowance_m", "undriven_failures", "TRACKING_M", "TRACKING_SWING_RPS",
           "SWUNG_TRACKING_M", "TRACKING_MAX_SWING_RPS", "PAPER_TRACKING_M", "PAPER_CORNER_RAD", "CUT_PAPER_TRACKING_M",
           "MEASURED_LENGTH_M", "MEASURED_WIDTH_M", "coarse_step", "measured_robot", "unmeasured"]

#: failures named one by one on the command line before the rest are counted (all are in the report and JSON)
SHOWN_FAILURES = 8

#: bounds of the twin's response time over the kinematic estimate of the paper's route (driven by the paper's
#: follower) that the gate relies on: the 0.86-1.12 range measured for the earlier estimate (issue 16: 0.89-1.16
#: estimate/twin, reference warehouse, defaults), widened by a margin. A probe whose estimate puts the limit inside
#: its band is driven (or, without the twin, undecided); tests/firetwin/test_agreement.py checks the gate against
#: driving every probe
TWIN_OVER_ESTIMATE = (0.75, 1.35)
#: the same for the timed route (the one dispatched, issue 19), whose estimate is its speed profile and the
#: follower's leg ends: measured 0.9996-1.0056 over all 42 probes at 10 cm for the default robot (``python
#: benchmarks/bench_coverage.py --only-band``), 0.913-1.107 over the 1833 dispatched routes whose plan the gate
#: passes without the twin, for the six robots of ``benchmarks/bench_tracking.py`` (a short route of a long, narrow robot rings longest on its
#: rotations: 1.107 for a 1.0 x 0.3 m robot's 3.4 s route), widened to -15 / +20 %
TIMED_TWIN_OVER_ESTIMATE = (0.85, 1.20)


#: the physics step (s) the bands above were measured at (the default ``--dt``). At a coarser step the twin's time
#: leaves them (it creeps onto the goal: 1.29x and 2.22x the timed estimate measured at 0.05 s), so there no
#: estimate decides a time limit: only the twin does
BAND_DT_S = 1.0 / 240.0
#: at a coarser step, the twin's time over the estimate that ``--max-time`` allows for: the worst measured over the
#: 42 probes of the reference warehouse at the coarsest ``--dt`` (0.05 s) was 2.22 (1.10 at 0.02 s), doubled
COARSE_TWIN_OVER_ESTIMATE = 4.0


#: The twin's tracking loss: the planned body clearance of the route it drives (:func:`firetwin.route.dispatch_clearance`,
#: :func:`firetwin.route.paper_clearance`) minus the body clearance the twin measures. A route the twin does not drive
#: passes only when its plan keeps the safety distance plus :func:`tracking_allowance_m`: the worst loss that
#: ``python benchmarks/bench_tracking.py`` measured at the default ``--dt`` (first over 2254 routes, then again over
#: 2233 on the code with the S-turn speed cap: the reference warehouse and the review's aisles, zigzags and doors;
#: robots 0.5x0.45 to 1.2x1.0 m, cells 5-30 cm, safety 0-15 cm), times 1.3. The timed route within the yaw-rate
#: swing its speed profile is made for (:data:`TRACKING_SWING_RPS`): 0.0269 m worst over 1798 routes (median -0.0039:
#: the plan's swept-footprint bound is a little below the exact distance)
TRACKING_M = 0.035
#: the yaw-rate swing (rad/s within :data:`planner.timed.YAW_SWING_WINDOW_S`, :func:`planner.timed.yaw_rate_swing`)
#: the profile is made for: one change of up to ``omega_max`` (1 rad/s) at a time, an arc entered from a line
TRACKING_SWING_RPS = 1.05
#: a timed route that swings more (S-turns, short arcs at speed): 0.155 m worst over 336 routes, two of which touched
#: a wall; with the S-turn speed cap 0.105 m worst over 338, none touching (kept at the first figure's allowance)
SWUNG_TRACKING_M = 0.20
#: the largest swing measured (3.20 rad/s); above it only the twin decides (the allowance is infinite)
TRACKING_MAX_SWING_RPS = 3.2
#: the paper's route (it stops to rotate above 30 deg) whose corners on the move stay within :data:`PAPER_CORNER_RAD`
#: (and a route of no length): 0.0199 m worst over 1888 routes
PAPER_TRACKING_M = 0.026
#: the largest corner the paper's follower is made to take on the move (its rotate-in-place angle): its corner
#: speed keeps the cut within 2 cm up to there
PAPER_CORNER_RAD = math.radians(30.0)
#: the paper's route with a larger corner on the move (neighbouring small turns summed): 0.054 m worst over 272
CUT_PAPER_TRACKING_M = 0.07


def tracking_allowance_m(config: RunConfig, yaw_rate_swing_rps: float = 0.0, *, route_method: str = "timed",
                         corner_rad: float = 0.0) -> float:
    """The body clearance (m) the twin may lose against the plan of a route it would drive under ``config``:
    ``route_method`` ``"timed"`` (the timed route, whose yaw-rate swing is ``yaw_rate_swing_rps``,
    :func:`planner.timed.yaw_rate_swing`) or ``"smoothed"`` (the paper's route, whose largest corner on the move is
    ``corner_rad``, :func:`firetwin.route.paper_corner_rad`); see the constants above for the figures.

    ``inf`` (only the twin decides) above the largest swing measured, and where nothing was measured
    (:func:`unmeasured`: a robot outside :data:`MEASURED_LENGTH_M` x :data:`MEASURED_WIDTH_M`, a step other than the
    default, :func:`coarse_step`): at ``--dt`` 0.02 and 0.05 s the twin lost up to 0.27 and 0.60 m against the plan (1078
    timed routes each), and 27 and 424 of those runs touched an obstacle or did not arrive."""
    if unmeasured(config) is not None:
        return math.inf
    if route_method == "timed":
        if yaw_rate_swing_rps > TRACKING_MAX_SWING_RPS:
            return math.inf
        return TRACKING_M if yaw_rate_swing_rps <= TRACKING_SWING_RPS else SWUNG_TRACKING_M
    return PAPER_TRACKING_M if corner_rad <= PAPER_CORNER_RAD + 1e-9 else CUT_PAPER_TRACKING_M


def estimate_band(route_method: str) -> tuple[float, float]:
    """The band of twin time / estimate the gate relies on for a route of this method."""
    return TIMED_TWIN_OVER_ESTIMATE if route_method == "timed" else TWIN_OVER_ESTIMATE


def sim_failures(sim: SimReport, config: RunConfig) -> list[str]:
    """Collisions, not reaching the goal and the body coming closer than the safety distance always fail."""
    failures: list[str] = []
    if not sim.reached:
        failures.append(f"the robot did not reach the goal ({sim.reason}) within {config.max_time_s:g} s")
    if sim.collisions:
        first = sim.collisions[0]
        failures.append(
            f"{len(sim.collisions)} collision(s); first with {first.layer} at t = {first.t_s:.2f} s, "
            f"({first.x_m:.2f}, {first.y_m:.2f}) m"
        )
    tolerance = 1e-3
    if sim.min_clearance_m < config.safety_m - tolerance:
        at = getattr(sim, "min_clearance_at", None)
        where = (f" at t = {at.t_s:.2f} s, ({at.x_m:.2f}, {at.y_m:.2f}) m, from {at.layer}" if at is not None else "")
        failures.append(
            f"the robot's body came within {sim.min_clearance_m:.3f} m of an obstacle{where}: below the safety "
            f"distance {config.safety_m:g} m"
        )
    return failures


def run_verdict(best: PathReport, config: RunConfig, snap_m: float,
                dispatched: PathReport | None = None) -> Verdict:
    """Validation of the smoothed route: collisions, not reaching the goal, a body closer than the safety distance
    always fail; then ``--fail-on``, whose ``time`` is that of the route the robot is dispatched on (``dispatched``:
    the timed route, when it was driven), as ``alarm`` and ``coverage`` judge it (:func:`coverage_verdict`), and
    whose ``clearance`` is the least of the planned one and of both driven routes (a limit the smoothed route
    crosses in the twin fails too). The other routes' figures are shown beside it."""
    sim = best.sim
    failures = sim_failures(sim, config) if sim is not None else []
    driven = [s.min_clearance_m for s in (sim, dispatched.sim if dispatched is not None else None) if s is not None]
    if dispatched is not None and dispatched.sim is not None:
        sim = dispatched.sim
    values: dict[str, float | None] = {
        "time": sim.time_s if sim is not None else None,
        "clearance": min([best.min_clearance_m, *driven]),  # the closest any route run drove comes (never less)
        "length": best.length_m,
        "turns": float(best.inflection_points),
        "turn": best.cumulative_turn_deg,
        "snap": snap_m,
    }
    failures += check_fail_on(config.fail_on, values, missing="not measured (the twin did not run)")
    return Verdict(passed=not failures, failures=tuple(failures))


def check_fail_on(conditions: Sequence[FailCondition], values: Mapping[str, float | None], *,
                  prefix: str = "", missing: str = "not measured") -> list[str]:
    """The ``--fail-on`` conditions the measured ``values`` cross (metric -> value; None = not measured)."""
    failures: list[str] = []
    for cond in conditions:
        value = values.get(cond.metric)
        if value is None:
            failures.append(f"{prefix}--fail-on {cond.text}: {missing}")
            continue
        if (value > cond.limit) if cond.op == ">" else (value < cond.limit):
            failures.append(f"{prefix}--fail-on {cond.text}: {cond.metric} is {value:.3f}")
    return failures


def _time_limits(max_response_s: float | None, config: RunConfig | None) -> list[tuple[float, str]]:
    """``(limit s, text)`` of every limit the user set on a probe's response time: ``--max-response`` and the
    ``--fail-on time`` conditions (``--max-time``, the twin's own limit, is :func:`undecided_by`'s last)."""
    limits = [] if max_response_s is None else [(float(max_response_s), f"the limit {max_response_s:g} s")]
    if config is not None:
        limits += [(c.limit, f"--fail-on {c.text}") for c in config.fail_on if c.metric == "time"]
    return limits


#: the robots the twin's tracking loss (:func:`tracking_allowance_m`) and its time against the estimate (the bands
#: above) were measured for, ``benchmarks/bench_tracking.py``: footprint length and width, metres. Outside them a
#: long body swings its ends on every overshoot of a rotation (a 2.0 x 0.4 m robot lost 0.068 m against its plan on
#: a final turn, and took 1.65x its estimate ringing on a rotation in place: review 31): only the twin decides
MEASURED_LENGTH_M = (0.5, 1.2)
MEASURED_WIDTH_M = (0.3, 1.0)


def coarse_step(config: RunConfig | None) -> bool:
    """Whether the twin's step is another than the one the estimate bands and the tracking allowance were measured
    at (:data:`BAND_DT_S`): coarser, or finer (nothing was measured there either, and the twin's step budget may not
    allow the run)."""
    return config is not None and abs(float(config.dt) - BAND_DT_S) > BAND_DT_S * 0.01  # 1 %: result.json's 0.004167


def measured_robot(config: RunConfig | None) -> bool:
    """Whether the robot's footprint is within the robots the twin's tracking and time were measured for
    (:data:`MEASURED_LENGTH_M`, :data:`MEASURED_WIDTH_M`)."""
    if config is None:
        return True
    length, width = float(config.robot_length_m), float(config.robot_width_m)
    return (MEASURED_LENGTH_M[0] - 1e-9 <= length <= MEASURED_LENGTH_M[1] + 1e-9
            and MEASURED_WIDTH_M[0] - 1e-9 <= width <= MEASURED_WIDTH_M[1] + 1e-9)


def unmeasured(config: RunConfig | None) -> str | None:
    """Why neither a plan nor an estimate decides a route under ``config`` (only the twin does), or None: a step
    other than the measured one (:func:`coarse_step`), a robot outside the measured ones (:func:`measured_robot`)."""
    if config is None:
        return None
    if coarse_step(config):
        return (f"at --dt {config.dt:g} s the twin's time and body clearance were not measured against the plan "
                f"(measured at --dt {BAND_DT_S:.6g} s)")
    if not measured_robot(config):
        return (f"the twin's time and body clearance were not measured against the plan for a "
                f"{config.robot_length_m:g} x {config.robot_width_m:g} m robot (measured for "
                f"{MEASURED_LENGTH_M[0]:g}-{MEASURED_LENGTH_M[1]:g} m long, {MEASURED_WIDTH_M[0]:g}-"
                f"{MEASURED_WIDTH_M[1]:g} m wide: a longer body swings its ends on every overshoot of a rotation)")
    return None


def undecided_by(response: ProbeResponse, max_response_s: float | None,
                 config: RunConfig | None = None) -> tuple[float, str] | None:
    """The first time limit (``(limit s, text)``) the estimate cannot decide for this probe: the twin's time could
    lie on either side of it. Where nothing was measured (:func:`unmeasured`: another step than :data:`BAND_DT_S`,
    a robot outside the measured ones): every limit the user set, and ``--max-time`` within
    :data:`COARSE_TWIN_OVER_ESTIMATE` of the estimate. None when it decides all."""
    estimate = response.estimated_response_s
    if not response.reachable or estimate is None:
        return None
    low, high = estimate_band(response.route_method)
    coarse = unmeasured(config) is not None
    for limit, text in _time_limits(max_response_s, config):
        if coarse or estimate * low <= limit <= estimate * high:
            return limit, text
    if config is not None:  # a twin run over --max-time stops before the probe
        limit = float(config.max_time_s)
        if estimate * (0.0 if coarse else low) <= limit <= estimate * (COARSE_TWIN_OVER_ESTIMATE if coarse else high):
            return limit, f"--max-time {limit:g} s"
    return None


def undecided(response: ProbeResponse, max_response_s: float | None, config: RunConfig | None = None) -> bool:
    """Whether the estimate cannot decide the probe under the limit (and, given ``config``, under ``--max-time`` and
    the ``--fail-on time`` conditions): the twin's time could lie on either side (:func:`undecided_by`)."""
    return undecided_by(response, max_response_s, config) is not None


def clearance_undecided_by(response: ProbeResponse, config: RunConfig) -> tuple[float | None, float] | None:
    """``(planned body clearance m or None, the clearance it needs m)`` when the planned route cannot decide the
    safety distance for a probe the twin did not drive: its dispatched route's planned body clearance
    (:attr:`reports.coverage.ProbeResponse.planned_body_clearance_m`; None: not measured) is below the safety
    distance plus :func:`tracking_allowance_m`, so the twin's body could come closer than the safety distance.
    None when it decides (or the probe was driven, or is unreachable)."""
    if not response.reachable or response.sim is not None:
        return None
    needed = needed_clearance_m(config, response.route_method, response.yaw_rate_swing_rps,
                                math.radians(response.paper_corner_deg))
    planned = response.planned_body_clearance_m
    return None if planned is not None and planned >= needed else (planned, needed)


def needed_clearance_m(config: RunConfig, route_method: str, swing_rps: float = 0.0, corner_rad: float = 0.0) -> float:
    """The planned body clearance (m) a route the twin does not drive must keep to pass: the safety distance plus
    :func:`tracking_allowance_m` (inf where only the twin decides)."""
    return float(config.safety_m) + tracking_allowance_m(config, swing_rps, route_method=route_method,
                                                         corner_rad=corner_rad)


def clearance_undecided(response: ProbeResponse, config: RunConfig) -> bool:
    """Whether the planned body clearance cannot decide the safety distance for this undriven probe
    (:func:`clearance_undecided_by`)."""
    return clearance_undecided_by(response, config) is not None


def clearance_undecided_text(planned: float | None, needed: float, config: RunConfig, swing_rps: float = 0.0,
                             corner_rad: float = 0.0) -> str:
    """Why a planned body clearance cannot decide the safety distance (a gate's failure, before the fix):
    ``needed`` is the safety distance plus the tracking allowance of a route whose yaw-rate swing is ``swing_rps``
    (a timed route) or whose largest corner on the move is ``corner_rad`` (the paper's route)."""
    from planner.timed import YAW_SWING_WINDOW_S

    if planned is None:
        return "the planned route's body clearance was not measured"
    reason = unmeasured(config)
    if reason is not None:
        return f"{reason}; the plan keeps {planned:.3f} m"
    swings = f"swings its yaw rate by {swing_rps:.2f} rad/s within {YAW_SWING_WINDOW_S:.2f} s"
    design = f"S-turns or short arcs at speed; its speed profile is made for {TRACKING_SWING_RPS:g} rad/s"
    if not math.isfinite(needed):
        return (f"the timed route {swings} ({design}), more than the {TRACKING_MAX_SWING_RPS:g} rad/s the twin's "
                f"tracking loss was measured for: only the twin can tell how close its body comes (the plan keeps "
                f"{planned:.3f} m)")
    why = (f" on a route that {swings} ({design})" if swing_rps > TRACKING_SWING_RPS else
           f" on a {math.degrees(corner_rad):.0f} deg corner it takes on the move (its follower is made for "
           f"{math.degrees(PAPER_CORNER_RAD):.0f} deg)" if corner_rad > PAPER_CORNER_RAD + 1e-9 else "")
    return (f"the planned route keeps the body {planned:.3f} m from the obstacles, less than the safety distance "
            f"{config.safety_m:g} m plus the twin's tracking allowance {needed - config.safety_m:.3f} m, as close "
            f"as its follower can come{why}")


def undriven_failures(config: RunConfig, routes: Sequence[tuple[str, float | None, float, float]],
                      drive_hint: str) -> list[str]:
    """The failures of routes the twin did not drive (``plan``, ``run --no-sim``), each ``(route method, planned
    body clearance m or None, yaw-rate swing rad/s, corner on the move rad)``: a route whose planned body clearance
    is below :func:`needed_clearance_m` is undecided (:func:`clearance_undecided_by`'s rule), naming the fix
    ``drive_hint``."""
    failures: list[str] = []
    for name, planned, swing, corner in routes:
        needed = needed_clearance_m(config, name, swing, corner)
        if planned is None or planned < needed:
            failures.append(f"{name} route: undecided: "
                            f"{clearance_undecided_text(planned, needed, config, swing, corner)}; "
                            f"drive it: {drive_hint}")
    return failures


def _metric_values(response: ProbeResponse, snap_m: float) -> dict[str, float | None]:
    sim = response.sim
    planned = response.planned_clearance_m
    clearance = planned if sim is None else (sim.min_clearance_m if planned is None else min(planned, sim.min_clearance_m))
    return {
        "time": response.response_s,
        "clearance": clearance,
        "length": response.length_m,
        "turns": None if response.inflection_points is None else float(response.inflection_points),
        "turn": response.cumulative_turn_deg,
        "snap": snap_m,
    }


def coverage_verdict(
    responses: Sequence[ProbeResponse],
    config: RunConfig,
    *,
    max_response_s: float | None = None,
    dock_snap_m: float = 0.0,
    drive_hint: str = "--sim all or --sim worst:N",
) -> Verdict:
    """Failures naming the probes (each starts with ``ADDRESS:``): unreachable, the twin's failures (not reached,
    collision, body below the safety distance), ``max_response_s`` (simulated time where simulated, estimated
    otherwise) and ``config.fail_on`` per probe (``time`` likewise; ``snap`` is the dock's snap distance); a probe
    the twin did not drive is undecided where its estimate cannot decide a time limit (:func:`undecided_by`) or its
    plan the safety distance (:func:`clearance_undecided_by`).
    ``drive_hint``: how the caller's user drives an undecided probe (``alarm``: without ``--no-sim``)."""
    failures: list[str] = []
    for r in responses:
        if not r.reachable:
            failures.append(f"{r.address}: unreachable: {r.reason}")
            continue
        if r.sim is not None:
            failures.extend(f"{r.address}: {text}" for text in r.sim.failures)
        time_s = r.response_s
        source = "simulated" if r.sim is not None else "estimated"
        open_limit = undecided_by(r, max_response_s, config) if r.sim is None else None
        if open_limit is not None:
            low, high = estimate_band(r.route_method)
            _limit, name = open_limit
            why = unmeasured(config) or (f"the estimate {time_s:.1f} s cannot decide {name} (the twin takes "
                                         f"{low:g}-{high:g}x the estimate)")
            failures.append(f"{r.address}: undecided: {why}; drive it: {drive_hint}")
        elif max_response_s is not None and time_s is not None and time_s > max_response_s:
            failures.append(f"{r.address}: response {time_s:.1f} s ({source}) is over {max_response_s:g} s")
        elif r.sim is None and time_s is not None and time_s > config.max_time_s:
            failures.append(f"{r.address}: the estimate {time_s:.1f} s is over --max-time {config.max_time_s:g} s: "
                            f"the twin would stop before the probe")
        open_clearance = clearance_undecided_by(r, config)
        if open_clearance is not None:
            why = clearance_undecided_text(*open_clearance, config, r.yaw_rate_swing_rps,
                                           math.radians(r.paper_corner_deg))
            failures.append(f"{r.address}: undecided: {why}; drive it: {drive_hint}")
        failures += check_fail_on(config.fail_on, _metric_values(r, dock_snap_m), prefix=f"{r.address}: ")
    return Verdict(passed=not failures, failures=tuple(failures))


def folded(failures: Sequence[str], where: str) -> str:
    """The failures as one line: the first :data:`SHOWN_FAILURES`, then how many more and where they all are.

    >>> folded([f"P-{i}: unreachable" for i in range(10)], "coverage.html").endswith("and 2 more (every one in coverage.html)")
    True
    """
    if len(failures) <= SHOWN_FAILURES:
        return "; ".join(failures)
    rest = len(failures) - SHOWN_FAILURES
    return "; ".join(failures[:SHOWN_FAILURES]) + f"; ... and {rest} more (every one in {where})"
