"""The reference warehouse's probes the test session drives in the twin (tests/firetwin/conftest.py,
``reference_driven``): a spread of its floor and the routes likeliest to fail.

Every probe's twin run (42, about 20 s of CPU more than the sample) is outside the suite: ``firetwin coverage
--dock DOCK-A --sim all`` on the reference warehouse (the product's own gate: exit 1 on any probe not reached, in
contact or closer than the safety distance) and ``python benchmarks/bench_response.py`` (both routes of every probe
at 10 and 5 cm; exit 1 on the same failures)."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

#: the reference warehouse's probes spread over its floor (every third in address order): the gate tests' probes
SPREAD_PROBES = tuple(f"P-{i:03d}" for i in range(2, 43, 3))
#: the probe whose twin time test_agreement follows through every command (21 m, 5 inflection points)
AGREEMENT_PROBE = "P-024"


def driven_sample(planned: Sequence[Any]) -> list[str]:
    """The probes the session drives (address order): :data:`SPREAD_PROBES`, :data:`AGREEMENT_PROBE`, and of the
    planned rows ``planned`` (``coverage --sim none``) the routes the twin is likeliest to fail: the tightest
    planned clearance, the longest and the one with the most inflection points (ties go by address)."""
    rows = [p for p in planned if p.reachable]
    worst = {min(rows, key=lambda p: (p.planned_clearance_m, p.address)).address,
             max(rows, key=lambda p: (p.length_m, p.address)).address,
             max(rows, key=lambda p: (p.inflection_points, p.address)).address}
    return sorted({*SPREAD_PROBES, AGREEMENT_PROBE, *worst})
