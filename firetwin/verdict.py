"""The verdict: one module decides PASSED / FAILED for every command (run, plan, alarm, coverage, sweep, simulate).

A driven run fails on a collision, on not reaching its goal and on the body coming closer than the safety distance
(:func:`sim_failures`); ``--fail-on`` conditions add theirs (:func:`check_fail_on`); a whole-warehouse gate
(:func:`coverage_verdict`) names each failing probe and never passes a probe the twin would fail (:func:`undecided`).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from firetwin.config import FailCondition, RunConfig
from reports.model import Verdict

if TYPE_CHECKING:
    from reports.coverage import ProbeResponse
    from reports.model import PathReport, SimReport

__all__ = ["TIMED_TWIN_OVER_ESTIMATE", "TWIN_OVER_ESTIMATE", "check_fail_on", "estimate_band", "coverage_verdict", "folded", "run_verdict", "sim_failures",
           "undecided", "undecided_by", "BAND_DT_S", "COARSE_TWIN_OVER_ESTIMATE"]

#: failures named one by one on the command line before the rest are counted (all are in the report and JSON)
SHOWN_FAILURES = 8

#: bounds of the twin's response time over the kinematic estimate of the paper's route (driven by the paper's
#: follower) that the gate relies on: the 0.86-1.12 range measured for the earlier estimate (issue 16: 0.89-1.16
#: estimate/twin, reference warehouse, defaults), widened by a margin. A probe whose estimate puts the limit inside
#: its band is driven (or, without the twin, undecided); tests/firetwin/test_agreement.py checks the gate against
#: driving every probe
TWIN_OVER_ESTIMATE = (0.75, 1.35)
#: the same for the timed route (the one dispatched, issue 19), whose estimate is its speed profile and the
#: follower's leg ends: measured 0.9996-1.0056 over all 42 probes at 10 cm (``python benchmarks/bench_coverage.py
#: --only-band``; 0.966-0.999 with the earlier estimate without the leg ends), widened to +-10 %
TIMED_TWIN_OVER_ESTIMATE = (0.90, 1.10)


#: the physics step (s) the bands above were measured at (the default ``--dt``). At a coarser step the twin's time
#: leaves them (it creeps onto the goal: 1.29x and 2.22x the timed estimate measured at 0.05 s), so there no
#: estimate decides a time limit: only the twin does
BAND_DT_S = 1.0 / 240.0
#: at a coarser step, the twin's time over the estimate that ``--max-time`` allows for: the worst measured over the
#: 42 probes of the reference warehouse at the coarsest ``--dt`` (0.05 s) was 2.22 (1.10 at 0.02 s), doubled
COARSE_TWIN_OVER_ESTIMATE = 4.0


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


def coarse_step(config: RunConfig | None) -> bool:
    """Whether the twin's step is coarser than the one the estimate bands were measured at (:data:`BAND_DT_S`)."""
    return config is not None and float(config.dt) > BAND_DT_S * 1.01  # 1 %: the 0.004167 a result.json keeps


def undecided_by(response: ProbeResponse, max_response_s: float | None,
                 config: RunConfig | None = None) -> tuple[float, str] | None:
    """The first time limit (``(limit s, text)``) the estimate cannot decide for this probe: the twin's time could
    lie on either side of it. At a step coarser than :data:`BAND_DT_S`: every limit the user set, and ``--max-time``
    within :data:`COARSE_TWIN_OVER_ESTIMATE` of the estimate. None when it decides all."""
    estimate = response.estimated_response_s
    if not response.reachable or estimate is None:
        return None
    low, high = estimate_band(response.route_method)
    coarse = coarse_step(config)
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
    otherwise) and ``config.fail_on`` per probe (``time`` likewise; ``snap`` is the dock's snap distance).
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
            why = (f"at --dt {config.dt:g} s the twin's time is not within the estimate's band (measured at --dt "
                   f"{BAND_DT_S:.6g} s)" if coarse_step(config) else
                   f"the estimate {time_s:.1f} s cannot decide {name} (the twin takes {low:g}-{high:g}x "
                   f"the estimate)")
            failures.append(f"{r.address}: undecided: {why}; drive it: {drive_hint}")
        elif max_response_s is not None and time_s is not None and time_s > max_response_s:
            failures.append(f"{r.address}: response {time_s:.1f} s ({source}) is over {max_response_s:g} s")
        elif r.sim is None and time_s is not None and time_s > config.max_time_s:
            failures.append(f"{r.address}: the estimate {time_s:.1f} s is over --max-time {config.max_time_s:g} s: "
                            f"the twin would stop before the probe")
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
