"""benchmarks/bench_response.py's exit code: every twin run that did not reach its probe, touched an obstacle or let
the body come closer than the safety distance is named (the check of every probe the suite makes on a sample)."""
from __future__ import annotations

from tests._benchmarks import load_benchmark


def _row(address: str, **changes: object) -> dict[str, object]:
    row: dict[str, object] = {"address": address}
    for key in ("paper", "timed"):
        row.update({f"{key}_reached": True, f"{key}_collisions": 0, f"{key}_clearance": 0.2})
    row.update(changes)
    return row


def test_every_failing_run_is_named_and_a_clean_set_names_none() -> None:
    response = load_benchmark("bench_response")
    rows = [_row("P-001"), _row("P-002", timed_reached=False), _row("P-003", paper_collisions=2),
            _row("P-004", timed_clearance=0.1489), _row("P-005", paper_clearance=0.1491)]
    assert response._failed(rows, 0.15) == ["P-002 (timed)", "P-003 (paper)", "P-004 (timed)"]
    assert response._failed(rows[:1] + rows[-1:], 0.15) == []  # 0.9 mm below: within the verdict's 1 mm
