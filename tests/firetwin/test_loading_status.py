"""firetwin.console.loading_status: a planning command on a terminal says what it waits for while its libraries
load, and erases the line before anything else is printed."""
from __future__ import annotations

import io
import sys
from pathlib import Path

import pytest

from firetwin import console


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("argv", [["run"], ["coverage", "x.dxf", "--dock", "all"], ["alarm", "P-017"]])
def test_a_planning_command_on_a_terminal_shows_the_loading_line_then_erases_it(
        argv: list[str], monkeypatch: pytest.MonkeyPatch) -> None:
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with console.loading_status(argv):
        assert terminal.getvalue() == console.LOADING  # shown while the block runs, no newline
    assert terminal.getvalue() == console.LOADING + "\r\x1b[K"


@pytest.mark.parametrize("argv", [["run", "--quiet"], ["run", "-q"], ["run", "--help"], ["layers", "x.dxf"], []])
def test_nothing_for_quiet_help_or_a_command_that_does_not_plan(argv: list[str],
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with console.loading_status(argv):
        pass
    assert terminal.getvalue() == ""


def test_nothing_without_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    with console.loading_status(["run"]):
        pass
    assert stream.getvalue() == ""


def test_a_bad_option_on_a_terminal_prints_its_error_on_a_clean_line(tmp_path: Path, on_terminal) -> None:  # type: ignore[no-untyped-def]
    """The real CLI on a pseudo-terminal: the loading line comes first and is erased before argparse's error."""
    code, text = on_terminal(["run", "--cell", "nonsense"], stdout_too=True, cwd=tmp_path)
    assert code == 2
    assert text.startswith(console.LOADING + "\r\x1b[K"), text[:300]
    assert "--cell" in text[len(console.LOADING):]
