"""``--junit-xml FILE`` of ``run``, ``plan``, ``coverage`` and ``sweep``: the option, and writing the file.

A command adds the option with :func:`add_junit_option`, calls :func:`clear_junit` when it starts (a JUnit file a
previous Firetwin run wrote there is removed, so a failed or interrupted invocation never leaves an old, green
result for the CI to publish; a file Firetwin did not write is never removed, nor written over: the option refuses it) and :func:`write_junit` once its result
is known (:mod:`reports.junit` builds the document from the result object; the file is written atomically).
"""
from __future__ import annotations

import argparse
import contextlib
from pathlib import Path
from typing import Any

#: the largest file :func:`written_by_firetwin` parses (a Firetwin JUnit file is a few hundred kB at most)
_MAX_BYTES = 64 << 20


def written_by_firetwin(path: Path) -> bool:
    """Whether ``path`` is a JUnit file as Firetwin writes it: a regular file (not a link), well-formed XML whose
    root ``<testsuites>`` holds ``<testsuite package="firetwin">`` elements only (a CI's merged report that holds
    a Firetwin suite beside others is the CI's, not Firetwin's)."""
    import xml.etree.ElementTree as ET

    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > _MAX_BYTES:
            return False
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError, ValueError):
        return False
    suites = list(root)
    return root.tag == "testsuites" and bool(suites) and all(
        s.tag == "testsuite" and s.get("package") == "firetwin" for s in suites)


def junit_path(text: str) -> Path:
    """The ``--junit-xml`` value: a file Firetwin may write (:func:`firetwin.outdir.check_out_file`: not a folder,
    a link, a device or an input; an existing file only when Firetwin wrote it), checked before any work."""
    from basis.errors import ConfigError
    from firetwin.outdir import check_out_file

    if not text.strip():
        raise argparse.ArgumentTypeError("give a file name, e.g. --junit-xml firetwin-junit.xml")
    try:
        return check_out_file(Path(text), flag="--junit-xml", replaceable=written_by_firetwin,
                              fix="give another file name, e.g. --junit-xml firetwin-junit.xml")
    except ConfigError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("--junit-xml: ")) from None


def add_junit_option(p: argparse.ArgumentParser) -> None:
    """Add ``--junit-xml FILE``."""
    p.add_argument("--junit-xml", metavar="FILE", type=junit_path, default=None,
                   help="also write the verdict as JUnit XML for CI: one test case per route or probe, the "
                        "verdict's reason as the failure message (see docs/ci.md); an existing file only when "
                        "Firetwin wrote it")


def remove_firetwins(path: Path) -> None:
    """Remove the file at ``path`` if it is a JUnit file Firetwin wrote (:func:`written_by_firetwin`), else nothing."""
    with contextlib.suppress(OSError):
        if written_by_firetwin(path):
            path.unlink()


def clear_junit(args: argparse.Namespace) -> None:
    """Remove the Firetwin JUnit file at ``--junit-xml`` (nothing else; no-op without the option): when a command
    starts, and when an invocation failed or was interrupted after writing it (no result for the CI to publish)."""
    path = getattr(args, "junit_xml", None)
    if path is not None:
        remove_firetwins(path)


def write_junit(args: argparse.Namespace, result: Any) -> Path | None:
    """Write ``result`` (a RunResult, CoverageResult or SweepResult) to ``--junit-xml``; None without the option.

    Raises
    ------
    ConfigError
        Naming ``--junit-xml`` and the file, when it cannot be written or is no longer one Firetwin may write.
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
    from basis.errors import ConfigError
    from firetwin.outdir import check_out_file

    check_out_file(path, flag="--junit-xml", replaceable=written_by_firetwin)  # again: made during the run?
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return write_file(path, xml)
    except OSError as error:
        raise ConfigError(f"--junit-xml: cannot write {path} ({error.strerror or error})") from None
