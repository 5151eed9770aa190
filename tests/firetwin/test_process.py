"""Issue 8's process promises: Ctrl-C never ends in success, the output folder is checked first, locked while
written and cleared by a failed invocation (of the files Firetwin wrote; issue 17), and ``--dt`` is bounded so that
no run can hang."""
from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from firetwin.cli import main
from tests.firetwin.test_hostile_cli import wait_for_handlers
from firetwin.outdir import OutDir

SCRIPT = "import sys; from firetwin.cli import main; sys.exit(main(sys.argv[1:]))"
#: the firetwin process as the console script runs it (signal handlers from its first line; os._exit on Ctrl-C)
PROCESS = [sys.executable, "-m", "firetwin.cli"]


def _stale(folder: Path) -> None:
    """An earlier run's PASSED report, written by Firetwin (recorded in the folder's manifest)."""
    folder.mkdir(parents=True, exist_ok=True)
    with OutDir(folder, ("report.html", "result.json")):
        (folder / "report.html").write_text("<p>PASSED (an earlier run)</p>")
        (folder / "result.json").write_text('{"verdict": {"passed": true}}')


@pytest.mark.parametrize("argv", [
    ["--cell", "0"],
    ["--fail-on", "garbage"],
    ["--start", "nan,nan"],
    ["--dt", "1e-7"],
    ["--no-such-flag"],
])
def test_an_argument_error_exits_2_and_touches_no_file(tmp_path, capsys, argv):
    out = tmp_path / "out"
    _stale(out)
    before = sorted((p.name, p.read_bytes()) for p in out.iterdir())
    assert main(["run", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("firetwin: ") and "firetwin: firetwin" not in err
    assert sorted((p.name, p.read_bytes()) for p in out.iterdir()) == before


def test_dt_outside_its_range_is_refused_at_once(tmp_path, capsys):
    started = time.perf_counter()
    assert main(["run", "--dt", "1e-7", "--out", str(tmp_path / "o")]) == 2
    assert time.perf_counter() - started < 5.0
    assert "--dt" in capsys.readouterr().err
    assert main(["simulate", "path.csv", "--dt", "0.2"]) == 2
    assert "0.0001..0.05" in capsys.readouterr().err


def test_out_must_not_be_empty_a_file_or_unwritable(tmp_path, capsys):
    assert main(["plan", "--out", ""]) == 2
    assert "must not be empty" in capsys.readouterr().err
    target = tmp_path / "a-file"
    target.write_text("keep me")
    started = time.perf_counter()
    assert main(["plan", "--out", str(target)]) == 2
    assert "is not a folder" in capsys.readouterr().err
    assert target.read_text() == "keep me"
    assert time.perf_counter() - started < 5.0  # found before any work, not after the whole run
    assert main(["plan", "--out", str(target / "sub")]) == 2
    assert "cannot write into" in capsys.readouterr().err


def test_a_bad_drawing_removes_the_previous_report_of_the_named_out(tmp_path, capsys):
    out = tmp_path / "out"
    _stale(out)
    assert main(["plan", str(tmp_path / "missing.dxf"), "--out", str(out)]) == 2
    assert not (out / "report.html").exists()


def _cells_in_report(folder: Path) -> tuple[float, float]:
    result = json.loads((folder / "result.json").read_text())
    html = (folder / "report.html").read_text()
    rows = re.search(r"grid_rows\D+(\d+)", html)
    assert rows, "the report states the grid size"
    return float(result["params"]["grid_rows"]), float(rows.group(1))


@pytest.mark.slow
def test_two_concurrent_runs_into_one_folder_leave_a_consistent_pair(sealed_drawing, tmp_path):
    out = tmp_path / "shared"
    runs = [subprocess.Popen([sys.executable, "-c", SCRIPT, "plan", str(sealed_drawing), "--probe", "P-002",
                              "--cell", cell, "--quiet", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for cell in ("10cm", "20cm")]
    codes = [run.wait(timeout=300) for run in runs]
    assert codes == [0, 0], [run.stderr.read() for run in runs]
    json_rows, html_rows = _cells_in_report(out)
    assert json_rows == html_rows  # report.html and result.json come from the same run


def _interrupt_after(delay_s: float, out: Path, signum: int = signal.SIGINT) -> tuple[int | None, str, float]:
    """(exit code, stderr, seconds from the signal to the exit) of a run signalled after ``delay_s``."""
    child = subprocess.Popen(
        [*PROCESS, "run", "--cell", "5cm", "--quiet", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    wait_for_handlers(child.pid)  # the interpreter's own start-up is before any program's first line
    time.sleep(delay_s)
    if child.poll() is not None:  # finished before the signal: an ordinary, uninterrupted run
        _, err = child.communicate()
        assert child.returncode == 0, err
        return None, "", 0.0
    sent = time.perf_counter()
    child.send_signal(signum)
    _, err = child.communicate(timeout=120)
    return child.returncode, err, time.perf_counter() - sent


@pytest.mark.slow
@pytest.mark.parametrize(("delay_s", "signum"), [(0.3, signal.SIGINT), (0.6, signal.SIGTERM), (0.9, signal.SIGINT),
                                                 (1.15, signal.SIGINT), (2.0, signal.SIGTERM), (3.5, signal.SIGINT)])
def test_a_signal_at_any_moment_exits_130_or_143_without_a_report(tmp_path, delay_s, signum):
    out = tmp_path / "out"
    _stale(out)
    code, err, _latency = _interrupt_after(delay_s, out, signum)
    if code is None:  # the run was over before the signal (a fast machine): it must have been a normal run
        return
    assert code == (130 if signum == signal.SIGINT else 143), err
    assert err.strip().splitlines() == ["firetwin: interrupted"]
    assert not (out / "report.html").exists() and not (out / "result.json").exists()
