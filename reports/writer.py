"""The one writer: ``report.html`` and ``result.json`` into a folder, atomically."""
from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

from basis.atomic import write_atomic
from basis.errors import TwinError
from reports.html import render_html
from reports.model import RunResult
from reports.result_json import to_dict


class ReportError(TwinError, OSError):
    """The report cannot be written (names the folder)."""


def result_json_text(run: RunResult) -> str:
    """``result.json`` as text (sorted keys are not used: the order is the documented one)."""
    return json.dumps(to_dict(run), indent=2, allow_nan=False) + "\n"


def write_set(out_dir: str | os.PathLike[str], files: Sequence[tuple[str, str]], what: str) -> Path:
    """Write ``files`` (name, text) into ``out_dir``, each atomically; the last one (the JSON whose presence says
    the set is complete) is removed first and written last. Returns the first file's path.

    Raises
    ------
    ReportError
        If the folder cannot be created or written (names ``what``).
    """
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / files[-1][0]).unlink(missing_ok=True)
        for name, text in files:
            write_atomic(out / name, text)
    except OSError as exc:
        raise ReportError(f"{out}: cannot write {what}: {exc.strerror or exc}") from exc
    return out / files[0][0]


def render(run: RunResult, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``out_dir/report.html`` and ``out_dir/result.json``; return the report's path.

    Both texts are rendered in memory first, then each is written to a temporary file in ``out_dir`` and renamed
    into place, so an interrupted or failed run never leaves a half-written report. ``result.json`` is renamed
    last: its presence means the report beside it is complete. The same writer serves a run that found no path
    (``run.paths`` empty, ``run.pinch`` and ``run.error`` set): its report shows the FAILED banner, the map with the
    region reachable from the start and the pinch point, and the sentence of what would fix it.

    Raises
    ------
    ReportError
        If the folder cannot be created or written.
    """
    return write_set(out_dir, [("report.html", render_html(run)), ("result.json", result_json_text(run))],
                     "the report")


#: the files a run writes into its output folder
REPORT_FILES = ("report.html", "result.json")


def clear_previous(out_dir: str | os.PathLike[str]) -> None:
    """Remove the report files of an earlier run from ``out_dir`` (only those two files, nothing else).

    Called before a run starts, so that a run that fails leaves no earlier, complete-looking report behind.

    Raises
    ------
    ReportError
        If a file exists but cannot be removed.
    """
    out = Path(out_dir)
    if not out.is_dir():
        return
    for name in REPORT_FILES:
        try:
            (out / name).unlink(missing_ok=True)
        except OSError as exc:
            raise ReportError(f"{out / name}: cannot remove the previous report: {exc.strerror or exc}") from exc


def write_failure(out_dir: str | os.PathLike[str], message: str, *, drawing: str = "") -> Path:
    """Write a ``result.json`` that records a run that could not produce a route (e.g. no path), atomically.

    The file has the same ``schema``, ``verdict`` and ``input.file`` keys as a full result, with
    ``verdict.passed = false`` and the reason in ``verdict.failures`` and ``error``; there is no ``report.html``.
    For a run that got as far as a grid, prefer :func:`render` of a :class:`RunResult` with ``paths`` empty, which
    also writes the report with the map and the pinch point.
    """
    from reports.result_json import SCHEMA_VERSION

    out = Path(out_dir)
    data = {
        "schema": SCHEMA_VERSION,
        "verdict": {"passed": False, "failures": [message]},
        "error": message,
        "input": {"file": drawing},
        "paths": {},
    }
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / "result.json", json.dumps(data, indent=2) + "\n")
    except OSError as exc:
        raise ReportError(f"{out}: cannot write the report: {exc.strerror or exc}") from exc
    return out / "result.json"
