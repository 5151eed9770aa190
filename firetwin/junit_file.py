"""``--junit-xml FILE`` of ``run``, ``plan``, ``coverage`` and ``sweep``: the option, and writing the file.

A command adds the option with :func:`add_junit_option`, calls :func:`clear_junit` when it starts (a JUnit file a
previous Firetwin run wrote there is removed, so a failed or interrupted invocation never leaves an old, green
result for the CI to publish; a file Firetwin did not write is left alone) and :func:`write_junit` once its result
is known (:mod:`reports.junit` builds the document from the result object; the file is written atomically).
"""
from __future__ import annotations

import argparse
import contextlib
from pathlib import Path
from typing import Any

#: how a file Firetwin wrote is recognised (the ``package`` attribute of its ``<testsuite>``)
_MARK = b'package="firetwin"'


def junit_path(text: str) -> Path:
    """The ``--junit-xml`` value: a file path (not empty, not an existing folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("give a file name, e.g. --junit-xml firetwin-junit.xml")
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a folder; give a file name, e.g. {path / 'junit.xml'}")
    return path


def add_junit_option(p: argparse.ArgumentParser) -> None:
    """Add ``--junit-xml FILE``."""
    p.add_argument("--junit-xml", metavar="FILE", type=junit_path, default=None,
                   help="also write the verdict as JUnit XML for CI: one test case per route or probe, the "
                        "verdict's reason as the failure message (see docs/ci.md)")


def written_by_firetwin(path: Path) -> bool:
    """Whether ``path`` is a JUnit file Firetwin wrote (its ``<testsuite package="firetwin">``)."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(4096)
    except OSError:
        return False
    return head.lstrip().startswith(b"<?xml") and b"<testsuites" in head and _MARK in head


def clear_junit(args: argparse.Namespace) -> None:
    """Remove the previous Firetwin JUnit file at ``--junit-xml`` (nothing else; no-op without the option)."""
    path = getattr(args, "junit_xml", None)
    if path is not None and written_by_firetwin(path):
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def write_junit(args: argparse.Namespace, result: Any) -> Path | None:
    """Write ``result`` (a RunResult, CoverageResult or SweepResult) to ``--junit-xml``; None without the option.

    Raises
    ------
    OSError
        Naming the file, when it cannot be written.
    TypeError
        For a result type without a JUnit form (a bug).
    """
    path = getattr(args, "junit_xml", None)
    if path is None:
        return None
    from reports.coverage import CoverageResult
    from reports.junit import coverage_junit, run_junit, sweep_junit
    from reports.junit import write_junit as write_file
    from reports.model import RunResult
    from reports.sweep import SweepResult

    if isinstance(result, RunResult):
        xml = run_junit(result)
    elif isinstance(result, CoverageResult):
        xml = coverage_junit(result)
    elif isinstance(result, SweepResult):
        xml = sweep_junit(result)
    else:
        raise TypeError(f"no JUnit form for {type(result).__name__}")
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_file(path, xml)
