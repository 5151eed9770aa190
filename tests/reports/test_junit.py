"""reports.junit and ``--junit-xml``: one test case per route or probe, the verdict's reasons as failures, valid
against the Ant/JUnit schema (Windy Road's JUnit.xsd, vendored under tests/data/junit/)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from lxml import etree

from reports.coverage import ProbeSim
from reports.junit import JUnitCase, coverage_junit, junit_xml, resilience_junit, run_junit, sweep_junit
from reports.model import CollisionReport, Verdict
from reports.sweep import SweepResult, SweepRow
from tests.reports.conftest import make_failed_run, make_run
from tests.reports.test_coverage_report import make_result

SCHEMA = etree.XMLSchema(etree.parse(str(Path(__file__).parents[1] / "data" / "junit" / "JUnit.xsd")))


def parse(xml: bytes) -> etree._Element:
    """The document, after checking it against the schema (the schema's error log on failure)."""
    doc = etree.fromstring(xml)
    assert SCHEMA.validate(doc), SCHEMA.error_log
    return doc


def cases(doc: etree._Element) -> dict[str, etree._Element]:
    return {case.get("name"): case for case in doc.iter("testcase")}


def test_run_judged_route_passes_and_comparison_routes_are_skipped() -> None:
    run = make_run()
    doc = parse(run_junit(run))
    suite = doc.find("testsuite")
    assert suite.get("tests") == str(len(run.paths)) and suite.get("failures") == "0"
    assert suite.get("skipped") == str(len(run.paths) - 1)
    listed = cases(doc)
    main = listed["dock D1 -> probe P-001: " + run.paths["smoothed"].label]
    assert main.find("failure") is None and main.find("skipped") is None
    assert float(main.get("time")) == pytest.approx(15.0)  # the twin's response time of the judged route
    assert suite.find("properties/property[@name='verdict']").get("value") == "PASSED"


def test_run_failure_message_is_the_verdicts_reason() -> None:
    run = make_run(collisions=(CollisionReport(3.0, 5.0, 1.5, "SHELVES"),))
    assert not run.verdict.passed
    doc = parse(run_junit(run))
    failures = list(doc.iter("failure"))
    assert len(failures) == 1 and failures[0].get("message") == "; ".join(run.verdict.failures)
    assert "1 collision(s)" in failures[0].text and doc.find("testsuite").get("failures") == "1"


def test_run_without_a_path_fails_with_the_pinch_message() -> None:
    run = make_failed_run()
    doc = parse(run_junit(run))
    (failure,) = doc.iter("failure")
    assert failure.get("message") == run.error and "0.30 m" in failure.get("message")


def test_coverage_one_case_per_probe_with_its_reasons() -> None:
    result = make_result()
    doc = parse(coverage_junit(result))
    listed = cases(doc)
    assert list(listed) == [f"probe {p.address}" for p in result.probes]
    assert listed["probe P-002"].find("failure").get("message") == "response 30.2 s (estimated) is over 20 s"
    assert listed["probe P-004"].find("failure").get("message") == "unreachable: no free cell within 3 m of the probe"
    assert listed["probe P-001"].find("failure") is None
    assert float(listed["probe P-001"].get("time")) == 14.0  # simulated where simulated
    assert float(listed["probe P-003"].get("time")) == 7.0  # estimated otherwise
    assert float(doc.find("testsuite").get("time")) == pytest.approx(0.06)  # the wall time of the stages


def test_a_failed_verdict_is_never_green() -> None:
    """A reason that names no probe gets a test case of its own; so does a failed verdict without reasons."""
    base = make_result()
    for verdict in (Verdict(False, ("dock D1 is 2.10 m from a free cell",)), Verdict(False, ())):
        passing = tuple(p for p in base.probes if p.reachable and p.address != "P-002")
        doc = parse(coverage_junit(dataclasses.replace(base, probes=passing, verdict=verdict)))
        assert doc.find("testsuite").get("failures") == "1"
        assert cases(doc)["verdict"].find("failure") is not None
    doc = parse(resilience_junit("firetwin resilience", [JUnitCase("aisle 3", "resilience.demo", 0.0)], passed=False))
    assert doc.find("testsuite").get("failures") == "1"


def _row(**kw: object) -> SweepRow:
    values: dict[str, object] = dict(cell_m=0.1, safety_m=0.15, clearance_m=0.49, grid_rows=80, grid_cols=100,
                                     method="smoothed", start="dock D1", goal="probe P-001", status="ok",
                                     length_m=9.0, inflection_points=2, plan_time_s=0.001)
    values.update(kw)
    return SweepRow(**values)  # type: ignore[arg-type]


def test_sweep_rows_fail_for_no_path_and_for_the_twin() -> None:
    rows = (
        _row(),
        _row(cell_m=0.6, status="no-path", length_m=None, message="no path with clearance 0.49 m"),
        _row(sim_reached=True, sim_time_s=21.5, sim_min_clearance_m=0.2, sim_collisions=0),
        _row(safety_m=0.3, sim_reached=True, sim_time_s=22.0, sim_min_clearance_m=0.25, sim_collisions=0),
        _row(method="astar8safe", sim_reached=False, sim_reason="stuck", sim_time_s=600.0, sim_collisions=2),
    )
    result = SweepResult("/data/room.dxf", (0.1, 0.6), (0.15, 0.3), ("astar8safe", "smoothed"), ("probe P-001",),
                         rows, True, "1 local process", 3.5, "2-core test", (("smoothed", "smoothed route"),))
    doc = parse(sweep_junit(result))
    found = [case.find("failure") for case in doc.iter("testcase")]
    assert [f is None for f in found] == [True, False, True, False, False]
    # a path the twin did not drive passes nothing: it is skipped, saying why (the driven row passes)
    skipped = [case.find("skipped") for case in doc.iter("testcase")]
    assert [s is not None for s in skipped] == [True, False, False, False, False]
    assert "not driven in the twin" in skipped[0].get("message")
    assert found[1].get("message") == "no path with clearance 0.49 m"
    assert "below the safety distance 0.3 m" in found[3].get("message")
    assert "did not reach the goal (stuck)" in found[4].get("message") and "2 collision(s)" in found[4].get("message")
    assert float(list(doc.iter("testcase"))[2].get("time")) == 21.5


def test_text_that_xml_cannot_carry_is_replaced_and_still_valid() -> None:
    case = JUnitCase("probe <P&1>", "coverage.x", float("nan"), ("bad \x00 byte \x1b[31m; \"quoted\"\nline",))
    doc = parse(junit_xml("s", [case], timestamp="2026-12-17T10:00:00+02:00", properties={"k": 0.49000000000000005}))
    assert doc.find("testsuite").get("timestamp") == "2026-12-17T08:00:00"  # UTC, no offset (the schema's pattern)
    assert next(doc.iter("testcase")).get("name") == "probe <P&1>" and next(doc.iter("testcase")).get("time") == "0.000"
    assert "\ufffd" in next(doc.iter("failure")).get("message")
    assert doc.find("testsuite/properties/property").get("value") == "0.49"


@pytest.mark.slow
def test_cli_writes_the_file_and_clears_only_its_own(tmp_path: Path) -> None:
    """``coverage --junit-xml``: the file matches coverage.json's verdict; a failed invocation removes a JUnit file
    Firetwin wrote before (no stale green result), never a file it did not write."""
    import json

    from firetwin.cli import main

    target = tmp_path / "ci" / "coverage.xml"
    code = main(["coverage", "--sim", "none", "--cell", "20cm", "--probes", "P-001,P-038", "--max-response", "30s",
                 "--quiet", "--out", str(tmp_path / "out"), "--junit-xml", str(target)])
    data = json.loads((tmp_path / "out" / "coverage.json").read_text())
    doc = parse(target.read_bytes())
    failed = {case.get("name") for case in doc.iter("testcase") if case.find("failure") is not None}
    assert code == 1 and failed  # P-001's response is over 30 s at the default settings
    assert failed == {f"probe {f.split(':')[0]}" for f in data["verdict"]["failures"]}
    again = ["coverage", str(tmp_path / "missing.dxf"), "--quiet", "--out", str(tmp_path / "out"),
             "--junit-xml", str(target)]
    assert main(again) == 2
    assert not target.exists()
    target.write_text("<testsuites/>\n")  # not Firetwin's: kept
    assert main(again) == 2
    assert target.read_text() == "<testsuites/>\n"


def test_a_junit_file_named_as_one_of_the_commands_own_reports_is_refused_before_any_work(tmp_path: Path,
                                                                                             capsys) -> None:  # type: ignore[no-untyped-def]
    """Review 31 F4: ``--junit-xml DIR/coverage.csv`` with ``--out DIR`` was refused only after the run, with a false
    reason (a file "not written by Firetwin"): now before any work, naming the collision and the fix; the folder is
    not even made."""
    from firetwin.cli import main

    out = tmp_path / "o3"
    assert main(["coverage", "--sim", "none", "--out", str(out), "--junit-xml", str(out / "coverage.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--junit-xml" in err and "is the coverage.csv this command writes in --out" in err and "junit.xml" in err
    assert not out.exists()
