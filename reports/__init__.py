"""HTML and JSON reports from result objects; they format, they never recompute.

>>> from reports import render            # doctest: +SKIP
>>> render(run_result, "firetwin-report")  # doctest: +SKIP
"""
from __future__ import annotations

from reports.html import render_html
from reports.model import (
    METHOD_LABELS,
    CollisionReport,
    InputInfo,
    LayerRow,
    MapData,
    PathReport,
    RunResult,
    SimReport,
    Verdict,
)
from reports.result_json import to_dict
from reports.writer import ReportError, render, result_json_text

__all__ = [
    "METHOD_LABELS",
    "CollisionReport",
    "InputInfo",
    "LayerRow",
    "MapData",
    "PathReport",
    "ReportError",
    "RunResult",
    "SimReport",
    "Verdict",
    "render",
    "render_html",
    "result_json_text",
    "to_dict",
]
