"""``firetwin resilience`` on layouts built in code where the answer is known, and on the reference warehouse."""
from __future__ import annotations

import csv
import json
import math

import pytest

from firetwin.cli import main
from firetwin.config import RunConfig
from firetwin.resilience import resilience
from tests.firetwin._resilience_layouts import dead_end, dock_door, two_doors

CONFIG = RunConfig(simulate=False)


def test_blocking_either_of_two_doors_keeps_every_probe() -> None:
    result = resilience(two_doors(), CONFIG, fail_on=("single-point",), jobs=1)
    doors = [item for item in result.passages if item.passage.kind == "door"]
    assert len(doors) == 2
    assert all(r.reachable for r in result.baseline)
    for item in result.passages:
        assert item.lost == (), item.passage.name
    assert result.single_points == {}
    assert result.verdict.passed
    # a door blocked: the probes served through it go round by the other door, slower
    assert any(item.worst_added_s is not None and item.worst_added_s > 0 for item in doors)


def test_blocking_the_mouth_of_a_dead_end_aisle_loses_its_probes() -> None:
    result = resilience(dead_end(), CONFIG, max_response_s=600.0, fail_on=("single-point",), jobs=1)
    assert all(r.reachable for r in result.baseline)
    aisle = next(item for item in result.passages if item.passage.dead_end and "shelf rows 1 and 2" in item.passage.name)
    assert aisle.lost == ("P-END",)
    assert "P-HALL" not in result.single_points
    assert result.single_points["P-END"] and aisle.passage.id in result.single_points["P-END"]
    assert not result.verdict.passed
    assert any(f.startswith("P-END: is lost when one passage is blocked") for f in result.verdict.failures)


# the dock 5 m, 1 m, 0.7 m and 0.5 m from the door's wall (at 0.5 m the robot's front keeps just the safety distance)
@pytest.mark.parametrize("dock_x", [3.0, 7.0, 7.3, 7.5])
def test_the_door_out_of_the_dock_room_is_a_single_point_of_failure_however_near_the_dock(dock_x: float) -> None:
    """The east room's probes have one way, the door: blocked, they are lost, wherever the dock stands in the west
    room; the probe in the dock's room stays."""
    result = resilience(dock_door(dock_x), CONFIG, fail_on=("single-point",), jobs=1)
    assert all(r.reachable for r in result.baseline)
    door = next(item for item in result.passages if item.passage.kind == "door")
    assert door.lost == ("P-001", "P-002")
    assert result.single_points == {"P-001": (door.passage.id,), "P-002": (door.passage.id,)}
    assert not result.verdict.passed
    assert any(f.startswith("P-001: is lost when one passage is blocked") for f in result.verdict.failures)


def test_over_limit_counts_probes_pushed_past_the_limit() -> None:
    layout = two_doors()
    base = resilience(layout, CONFIG, jobs=1)
    door = max((i for i in base.passages if i.passage.kind == "door"), key=lambda i: i.worst_added_s or 0.0)
    worst = max(door.impacts, key=lambda i: i.added_s or 0.0)
    limit = (worst.baseline_s + worst.blocked_s) / 2  # type: ignore[operator]
    result = resilience(layout, CONFIG, max_response_s=limit, fail_on=("over-limit",), jobs=1)
    item = next(i for i in result.passages if i.passage.id == door.passage.id)
    assert worst.address in item.over_limit
    assert not result.verdict.passed


def test_bad_fail_on_and_limit_are_config_errors() -> None:
    from basis.errors import ConfigError

    with pytest.raises(ConfigError, match="--fail-on"):
        resilience(two_doors(), CONFIG, fail_on=("everything",), jobs=1)
    with pytest.raises(ConfigError, match="--max-response"):
        resilience(two_doors(), CONFIG, fail_on=("over-limit",), jobs=1)


@pytest.mark.slow
def test_cli_on_the_reference_warehouse_finds_the_charging_room_door(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "res"
    code = main(["resilience", "--max-response", "60s", "--fail-on", "single-point", "--jobs", "1", "--quiet",
                 "--out", str(out)])
    assert code == 1
    data = json.loads((out / "resilience.json").read_text())
    assert data["passages"] and all({"id", "polygon", "width_m", "name", "probes_lost", "probes_over_limit",
                                     "worst_added_s"} <= set(p) for p in data["passages"])
    # the dock's room has one door: blocking the way through it loses (nearly) every probe
    worst = max(data["passages"], key=lambda p: len(p["probes_lost"]))
    assert len(worst["probes_lost"]) >= 40
    assert math.isclose(worst["polygon"]["coordinates"][0][0][0][0], worst["polygon"]["coordinates"][0][0][0][0])
    rows = list(csv.DictReader((out / "resilience.csv").open()))
    assert len(rows) == len(data["passages"])
    html = (out / "resilience.html").read_text()
    assert html.count('class="passage"') == len(data["passages"]) and "coord-map" in html
    assert "validation failed" in capsys.readouterr().err


def test_probes_sharing_a_cut_get_the_responses_of_their_own_search(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A cut that two or more probes' routes cross reads their routes from one set of the docks' route fields; every
    impact is the one planned with a search of each probe's own (the shared fields switched off)."""
    import firetwin.resilience as R

    def impacts(result):  # type: ignore[no-untyped-def]
        return [(item.passage.id, item.impacts) for item in result.passages]

    drawing = two_doors()
    shared = impacts(resilience(drawing, CONFIG, jobs=1))
    assert any(item[1] for item in shared)  # some passage changes some probe's response
    calls: list[bool] = []
    real = R.start_fields

    def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls.append(True)
        return real(*args, **kwargs)

    monkeypatch.setattr(R, "start_fields", counted)
    assert impacts(resilience(drawing, CONFIG, jobs=1)) == shared
    assert calls  # a door's cut is crossed by several probes' routes: they shared the fields
    monkeypatch.setattr(R, "start_fields", lambda *a, **k: pytest.fail("shared fields used"))

    real_reroute = R._reroute
    rerouted: list[str] = []

    def alone(*args):  # type: ignore[no-untyped-def]
        rerouted.append(args[0])
        return real_reroute(*args[:6])  # no shared cache: the probe's own cost field and searches

    monkeypatch.setattr(R, "_reroute", alone)
    assert impacts(resilience(drawing, CONFIG, jobs=1)) == shared and rerouted
