"""JUnit XML of a verdict, for CI systems: one ``<testcase>`` per route or probe, the verdict's reasons as failures.

Built from the result objects the other reports render (:class:`reports.model.RunResult`,
:class:`reports.coverage.CoverageResult`, :class:`reports.sweep.SweepResult`, or plain :class:`JUnitCase` values for
a command that has its own result object); nothing is recomputed. The document follows the widely used Ant/JUnit
schema (Windy Road's ``JUnit.xsd``, accepted by Jenkins, GitLab, GitHub test-report actions and Azure DevOps):
``<testsuites>`` with one ``<testsuite>``, its ``<properties>`` (the parameters of the run), the test cases and
``<system-out>`` (the notes of the run).

What the numbers mean (also in ``docs/ci.md``):

- a test case's ``time`` is the robot's **response time** in seconds, the figure a ``--max-response`` gate judges
  (simulated where the twin drove the route, the kinematic estimate otherwise), so a CI's test list shows how long
  each fire response takes; 0 where there is no route;
- the suite's ``time`` is the wall time of the computation (seconds), as the command measured it;
- the failure ``message`` is the verdict's reason (one line), the element's text adds the route's figures.

A verdict that failed always yields at least one ``<failure>``: a reason that names no route or probe becomes a
test case of its own (``verdict``), so a CI can never show green for a run that Firetwin failed.

>>> from reports.junit import JUnitCase, junit_xml
>>> xml = junit_xml("demo", [JUnitCase("probe P-1", "coverage.demo", 12.5)], time_s=0.2,
...                 timestamp="2026-12-17T09:00:00")
>>> b'tests="1" failures="0"' in xml
True
"""
from __future__ import annotations

import math
import re
import socket
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING

from basis.atomic import write_atomic
from planner.methods import MAIN_METHOD

if TYPE_CHECKING:
    from reports.coverage import CoverageResult, ProbeResponse
    from reports.model import RunResult
    from reports.sweep import SweepResult, SweepRow

__all__ = ["JUnitCase", "coverage_junit", "junit_xml", "resilience_junit", "run_junit", "sweep_junit", "write_junit"]

#: ``type`` attribute of a failure that is a verdict's reason
FAILURE_TYPE = "firetwin.verdict"
#: a verdict's reason that names no route or probe becomes a test case of this name
VERDICT_CASE = "verdict"
#: the ``<skipped>`` message of a sweep row the twin did not drive
UNDRIVEN_ROW = "not driven in the twin: a path, not a verdict on the body's clearance (sweep --sim drives it)"
#: the twin's body may come this close below the safety distance before a sweep row fails (the run's tolerance)
BODY_TOLERANCE_M = 1e-3

# characters XML 1.0 cannot carry (control characters other than tab, newline, carriage return)
_INVALID_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


@dataclass(frozen=True, slots=True)
class JUnitCase:
    """One test case: a route or a probe and its verdict.

    Attributes
    ----------
    name : str
        What was tested, stable between runs (a CI tracks a test by ``classname`` + ``name``), e.g. ``probe P-017``.
    classname : str
        The group, e.g. ``coverage.warehouse``.
    time_s : float
        The ``time`` attribute, seconds (the response time; 0 when unknown or not finite).
    failures : tuple[str, ...]
        The verdict's reasons; empty when the case passed.
    detail : str
        Text of the ``<failure>`` or ``<skipped>`` element (the figures of the route), optional.
    skipped : str
        Non-empty: the case was not judged, and why (e.g. a comparison route the verdict does not judge).
    """

    name: str
    classname: str
    time_s: float = 0.0
    failures: tuple[str, ...] = ()
    detail: str = ""
    skipped: str = ""


def _clean(text: object) -> str:
    return _INVALID_XML.sub("\ufffd", str(text))


def _seconds(value: float | None) -> str:
    number = 0.0 if value is None else float(value)
    return f"{number:.3f}" if math.isfinite(number) and number >= 0 else "0.000"


def _timestamp(text: str | None) -> str:
    """ISO 8601 ``YYYY-MM-DDTHH:MM:SS`` in UTC without an offset (the schema's pattern); now when not given."""
    moment = datetime.now(timezone.utc)
    if text:
        try:
            parsed = datetime.fromisoformat(text)
        except ValueError:
            parsed = moment
        moment = parsed.astimezone(timezone.utc) if parsed.tzinfo is not None else parsed
    return moment.strftime("%Y-%m-%dT%H:%M:%S")


def _hostname() -> str:
    try:
        name = socket.gethostname().strip()
    except OSError:
        name = ""
    return name or "localhost"


def _value(value: object) -> str:
    if isinstance(value, float) and not isinstance(value, bool):
        return f"{value:.10g}"
    return _clean(value)


def _token(text: str, fallback: str) -> str:
    return " ".join(_clean(text).split()) or fallback


def junit_xml(
    suite: str,
    cases: Sequence[JUnitCase],
    *,
    time_s: float | None = None,
    timestamp: str | None = None,
    properties: Mapping[str, object] | None = None,
    system_out: str = "",
    hostname: str | None = None,
) -> bytes:
    """The JUnit XML document (UTF-8 bytes) of one suite of ``cases``.

    Parameters
    ----------
    suite : str
        The ``<testsuite>`` name (e.g. ``firetwin coverage warehouse.dxf``).
    cases : sequence of JUnitCase
    time_s : float, optional
        The suite's wall time, seconds (default: the sum of the cases' times).
    timestamp : str, optional
        ISO 8601 start time (an offset is converted to UTC); default now.
    properties : mapping, optional
        Name -> value (``None`` values are left out; the rest written with ``str``).
    system_out : str
        Text of ``<system-out>`` (notes of the run).
    hostname : str, optional
        Default: this machine's name.
    """
    failed = sum(1 for case in cases if case.failures and not case.skipped)
    skipped = sum(1 for case in cases if case.skipped)
    total = time_s if time_s is not None else sum(c.time_s for c in cases if math.isfinite(c.time_s))
    root = ET.Element("testsuites")  # the schema gives the aggregate no attributes; readers sum the suites
    node = ET.SubElement(root, "testsuite", {
        "name": _token(suite, "firetwin"), "package": "firetwin", "id": "0", "tests": str(len(cases)),
        "failures": str(failed), "errors": "0", "skipped": str(skipped), "time": _seconds(total),
        "timestamp": _timestamp(timestamp), "hostname": _token(hostname or _hostname(), "localhost"),
    })
    props = ET.SubElement(node, "properties")
    for key, value in (properties or {}).items():
        if value is not None and str(key).strip():
            ET.SubElement(props, "property", {"name": _token(str(key), "property"), "value": _value(value)})
    for case in cases:
        item = ET.SubElement(node, "testcase", {"name": _token(case.name, "case"),
                                                "classname": _token(case.classname, "firetwin"),
                                                "time": _seconds(case.time_s)})
        if case.skipped:
            ET.SubElement(item, "skipped", {"message": _clean(case.skipped)}).text = _clean(case.detail) or None
        elif case.failures:
            message = "; ".join(" ".join(_clean(text).split()) for text in case.failures)
            body = "\n".join(_clean(text) for text in case.failures)
            if case.detail:
                body += "\n\n" + _clean(case.detail)
            ET.SubElement(item, "failure", {"message": message, "type": FAILURE_TYPE}).text = body
    ET.SubElement(node, "system-out").text = _clean(system_out)
    ET.SubElement(node, "system-err").text = ""
    ET.indent(root)
    return bytes(ET.tostring(root, encoding="utf-8", xml_declaration=True)) + b"\n"


def write_junit(path: str | Path, xml: bytes) -> Path:
    """Write the document atomically (:func:`basis.atomic.write_atomic`) and return its path."""
    return write_atomic(path, xml)


# ----------------------------------------------------------------------------------------------- per command
def _stem(drawing: object) -> str:
    name = Path(str(drawing)).stem if drawing else ""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "drawing"


def _params(params: Mapping[str, object], keys: Iterable[str]) -> dict[str, object]:
    return {key: params[key] for key in keys if key in params and params[key] is not None}


_RUN_KEYS = ("cell_m", "safety_m", "clearance_m", "robot_length_m", "robot_width_m", "moves", "smoothing",
             "rasterisation", "grid_rows", "grid_cols")


def run_junit(run: RunResult) -> bytes:
    """``firetwin run`` / ``plan``: the judged route (the main method) carries the verdict; the other methods'
    routes are listed as skipped (shown for comparison, the verdict does not judge them)."""
    classname = f"run.{_stem(run.input.file)}"
    route = f"{run.start_label} -> {run.goal_label}"
    cases: list[JUnitCase] = []
    main = run.paths.get(MAIN_METHOD.key)
    for key, path in run.paths.items():
        sim = path.sim
        figures = (f"length {path.length_m:.2f} m, {path.inflection_points} turns "
                   f"({path.cumulative_turn_deg:.1f} deg), "
                   f"planned clearance {path.min_clearance_m:.3f} m")
        if sim is not None:
            figures += (f"; twin: {'reached' if sim.reached else 'not reached (' + sim.reason + ')'} in "
                        f"{sim.time_s:.1f} s, body clearance {sim.min_clearance_m:.3f} m, "
                        f"{len(sim.collisions)} collision(s)")
        time_s = sim.time_s if sim is not None else 0.0
        if key == MAIN_METHOD.key:
            cases.append(JUnitCase(f"{route}: {path.label}", classname, time_s, tuple(run.verdict.failures), figures))
        else:
            cases.append(JUnitCase(f"{route}: {path.label}", classname, time_s, detail=figures,
                                   skipped=f"comparison route; the verdict judges {MAIN_METHOD.label}"))
    if main is None and not run.verdict.passed:  # no path: the judged route failed without figures
        cases.insert(0, JUnitCase(f"{route}: {MAIN_METHOD.label}", classname, 0.0, tuple(run.verdict.failures)))
    elif main is None:
        cases.insert(0, JUnitCase(f"{route}: {MAIN_METHOD.label}", classname, 0.0, ("no route was judged",)))
    props = {"drawing": run.input.file, "start": run.start_label, "goal": run.goal_label,
             "verdict": "PASSED" if run.verdict.passed else "FAILED", **_params(run.params, _RUN_KEYS),
             **{f"version.{k}": v for k, v in run.versions.items()}}
    wall = run.grid_time_s + sum(p.plan_time_s + (p.sim.wall_time_s if p.sim else 0.0) for p in run.paths.values())
    return junit_xml(f"firetwin run {Path(run.input.file).name}", cases, time_s=wall, timestamp=run.timestamp,
                     properties=props, system_out="\n".join((*run.input.warnings, *run.notes)))


def _probe_case(probe: ProbeResponse, classname: str, failures: tuple[str, ...]) -> JUnitCase:
    if not probe.reachable:
        return JUnitCase(f"probe {probe.address}", classname, 0.0, failures or (f"unreachable: {probe.reason}",))
    source = "simulated" if probe.sim is not None else "estimated"
    detail = (f"dock {probe.dock or '-'}; response {probe.response_s or 0.0:.1f} s ({source}); length "
              f"{probe.length_m or 0.0:.2f} m, {probe.inflection_points} turns")
    if probe.sim is not None:
        detail += f"; twin: body clearance {probe.sim.min_clearance_m:.3f} m, {probe.sim.collisions} collision(s)"
    return JUnitCase(f"probe {probe.address}", classname, probe.response_s or 0.0, failures, detail)


def coverage_junit(result: CoverageResult, *, timestamp: str | None = None) -> bytes:
    """``firetwin coverage``: one test case per probe (its failures are the verdict's reasons that name it), plus a
    ``verdict`` case for any reason that names no probe."""
    classname = f"coverage.{_stem(result.drawing)}"
    remaining = list(result.verdict.failures)
    cases: list[JUnitCase] = []
    for probe in result.probes:
        prefix = f"{probe.address}: "
        mine = tuple(text.removeprefix(prefix) for text in remaining if text.startswith(prefix))
        remaining = [text for text in remaining if not text.startswith(prefix)]
        cases.append(_probe_case(probe, classname, mine))
    if remaining or (not result.verdict.passed and not any(c.failures for c in cases)):
        cases.append(JUnitCase(VERDICT_CASE, classname, 0.0, tuple(remaining) or ("the coverage verdict failed",)))
    props = {"drawing": result.drawing, "verdict": "PASSED" if result.verdict.passed else "FAILED",
             **{str(k): v for k, v in result.params.items() if isinstance(v, (str, int, float, bool))},
             **{f"timings_s.{k}": f"{v:.4f}" for k, v in result.timings_s.items()}}
    return junit_xml(f"firetwin coverage {Path(result.drawing).name}", cases, time_s=sum(result.timings_s.values()),
                     timestamp=timestamp, properties=props, system_out="\n".join(result.notes))


def _row_failures(row: SweepRow) -> tuple[str, ...]:
    if row.status != "ok":
        return (row.message or f"no path ({row.status})",)
    failures: list[str] = []
    if row.sim_reached is False:
        failures.append(f"the robot did not reach the goal ({row.sim_reason})")
    if row.sim_collisions:
        failures.append(f"{row.sim_collisions} collision(s)")
    if row.sim_min_clearance_m is not None and row.sim_min_clearance_m < row.safety_m - BODY_TOLERANCE_M:
        failures.append(f"the robot's body came within {row.sim_min_clearance_m:.3f} m of an obstacle: below the "
                        f"safety distance {row.safety_m:g} m")
    return tuple(failures)


def sweep_junit(result: SweepResult, *, timestamp: str | None = None) -> bytes:
    """``firetwin sweep``: one test case per combination (cell, safety, method, goal); a combination without a path,
    or whose driven route failed in the twin, fails with the row's reason; a path the twin did not drive is skipped
    (a path is no verdict on the body's clearance: only the twin's run, ``sweep --sim``, passes it)."""
    classname = f"sweep.{_stem(result.drawing)}"
    labels = dict(result.method_labels)
    cases = []
    for row in result.rows:
        name = (f"cell {row.cell_m * 100:g} cm, safety {row.safety_m * 100:g} cm, {row.start} -> {row.goal}: "
                f"{labels.get(row.method, row.method)}")
        detail = "" if row.length_m is None else (
            f"length {row.length_m:.2f} m, {row.inflection_points} turns, "
            f"planned in {(row.plan_time_s or 0) * 1000:.2f} ms")
        failures = _row_failures(row)
        undriven = row.status == "ok" and row.sim_reached is None and not failures
        cases.append(JUnitCase(name, classname, row.sim_time_s or 0.0, failures, detail,
                               skipped=UNDRIVEN_ROW if undriven else ""))
    props = {"drawing": result.drawing, "jobs": result.jobs, "machine": result.machine, "simulated": result.simulated}
    return junit_xml(f"firetwin sweep {Path(result.drawing).name}", cases, time_s=result.wall_time_s,
                     timestamp=timestamp, properties=props)


def resilience_junit(suite: str, cases: Sequence[JUnitCase], *, passed: bool, time_s: float | None = None,
                     properties: Mapping[str, object] | None = None, timestamp: str | None = None) -> bytes:
    """For a command with its own result (e.g. a future ``resilience``): its cases as given, plus a failing
    ``verdict`` case when the command failed but no case does (a CI never shows green for a failed verdict)."""
    listed = list(cases)
    if not passed and not any(c.failures and not c.skipped for c in listed):
        listed.append(JUnitCase(VERDICT_CASE, suite, 0.0, ("the verdict failed",)))
    return junit_xml(suite, listed, time_s=time_s, timestamp=timestamp, properties=properties)
