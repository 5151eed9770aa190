"""Issue 17, careless invocations: no user file deleted, signals end in one line, no formula in a CSV, no terminal
escape from the drawing on stdout, every length/time flag bounded at parse time, a bad --scheduler refused at once."""
from __future__ import annotations

import csv
import io
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import ezdxf
import pytest

from basis.text import csv_safe, terminal_safe
from firetwin.cli import OUT_COMMANDS, build_parser, main
from firetwin.outdir import MANIFEST_NAME, OutDir, clear_stale, owned_by_firetwin

PROCESS = [sys.executable, "-m", "firetwin.cli"]
EVIL = "P-\x1b]52;c;ZWNobw==\x07\x1b[2J"


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def _users_report(folder: Path) -> dict[str, bytes]:
    """A report.html/result.json the user keeps in a folder (not written by Firetwin)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "report.html").write_text("<p>my notes</p>")
    (folder / "result.json").write_text('{"mine": true}')
    return _files(folder)


def _firetwin_report(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    with OutDir(folder, ("report.html", "result.json")):
        (folder / "report.html").write_text("<p>PASSED</p>")
        (folder / "result.json").write_text('{"verdict": {"passed": true}}')


# ----------------------------------------------------------------------------------------------- data loss
@pytest.mark.parametrize("argv", [
    ["layers", "D.dxf", "--out", "{out}"],  # layers has no --out
    ["run", "--cell", "-1", "--out", "{out}"],
    ["run", "--cell", "-inf", "--out", "{out}"],
    ["coverage", "--scheduler", "garbage", "--out", "{out}"],
    ["run", "--fail-on", "speed>3", "--out", "{out}"],
])
def test_a_usage_error_touches_no_file(tmp_path, capsys, argv):
    out = tmp_path / "user3"
    _firetwin_report(out)  # even Firetwin's own report stays: a usage error touches nothing
    before = _files(out)
    assert main([a.replace("{out}", str(out)) for a in argv]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert _files(out) == before


def test_simulate_never_deletes_its_input(tmp_path, capsys):
    out = tmp_path / "user4"
    _firetwin_report(out)  # result.json is Firetwin's, and the input of simulate
    assert main(["simulate", str(out / "result.json"), "--out", str(out)]) == 2
    assert (out / "result.json").exists() and (out / "report.html").exists()


def test_a_failed_run_keeps_the_users_files_and_removes_only_firetwins(tmp_path, capsys):
    mine = tmp_path / "mine"
    before = _users_report(mine)
    assert main(["plan", str(tmp_path / "missing.dxf"), "--out", str(mine)]) == 2
    assert {k: v for k, v in _files(mine).items() if not k.startswith(".")} == before
    ours = tmp_path / "ours"
    _firetwin_report(ours)
    assert main(["plan", str(tmp_path / "missing.dxf"), "--out", str(ours)]) == 2
    assert not (ours / "report.html").exists() and not (ours / "result.json").exists()


def test_export_map_failure_keeps_an_existing_slam_map(tmp_path, capsys):
    maps = tmp_path / "rosmaps"
    maps.mkdir()
    (maps / "map.yaml").write_text("image: map.pgm\nresolution: 0.05\n")
    (maps / "map.pgm").write_bytes(b"P5\n1 1\n255\n\x00")
    before = _files(maps)
    assert main(["export-map", str(tmp_path / "nosuch.dxf"), "--format", "ros", "--out", str(maps)]) == 2
    assert {k: v for k, v in _files(maps).items() if not k.startswith(".")} == before


def test_a_file_changed_after_firetwin_wrote_it_is_no_longer_firetwins(tmp_path):
    out = tmp_path / "out"
    _firetwin_report(out)
    assert owned_by_firetwin(out, "report.html")
    (out / "report.html").write_text("<p>PASSED, with my annotations</p>")
    assert not owned_by_firetwin(out, "report.html")
    clear_stale(out, ("report.html", "result.json"))
    assert (out / "report.html").read_text().endswith("annotations</p>")
    assert not (out / "result.json").exists()  # unchanged since Firetwin wrote it: removed
    manifest = json.loads((out / MANIFEST_NAME).read_text())
    assert "result.json" not in manifest["files"]


def test_a_failed_invocation_keeps_a_report_written_after_it_started(tmp_path):
    out = tmp_path / "out"
    started = time.time_ns()
    # a concurrent run (another process) that finished while this invocation waited for the lock
    script = ("import sys; from pathlib import Path; from firetwin.outdir import OutDir\n"
              "out = Path(sys.argv[1]); out.mkdir()\n"
              "with OutDir(out, ('report.html', 'result.json')):\n"
              "    (out / 'report.html').write_text('PASSED'); (out / 'result.json').write_text('{}')\n")
    subprocess.run([sys.executable, "-c", script, str(out)], check=True, timeout=60)
    clear_stale(out, ("report.html", "result.json"), written_before_ns=started)
    assert (out / "report.html").exists()
    clear_stale(out, ("report.html", "result.json"), written_before_ns=time.time_ns())
    assert not (out / "report.html").exists()


def test_the_out_commands_table_matches_the_parser():
    parser = build_parser()
    for command, (default, files) in OUT_COMMANDS.items():
        argv = [command, "P-1"] if command == "alarm" else [command]
        args = parser.parse_args(argv)
        assert (None if args.out is None else str(args.out)) == default, command
        assert set(files) >= set(args.out_files), command


# ----------------------------------------------------------------------------------------------- signals
def wait_for_handlers(pid: int, timeout_s: float = 30.0) -> None:
    """Wait until process ``pid`` catches SIGINT and SIGTERM (Firetwin's first line has run): before that the
    interpreter itself is starting, which no program can handle (on a loaded machine that can take seconds), so the
    delays count from there. Without /proc the delays count from the start."""
    status = Path(f"/proc/{pid}/status")
    wanted = (1 << (signal.SIGINT - 1)) | (1 << (signal.SIGTERM - 1))
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            caught = next(int(line.split()[1], 16) for line in status.read_text().splitlines()
                          if line.startswith("SigCgt:"))
        except (OSError, StopIteration, ValueError):
            return
        if caught & wanted == wanted:
            return
        time.sleep(0.005)


def _signal_run(tmp_path: Path, argv: list[str], delay_s: float, signum: int, *, group: bool = False):
    out = tmp_path / "out"
    _firetwin_report(out)
    child = subprocess.Popen([*PROCESS, *argv, "--quiet", "--out", str(out)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    wait_for_handlers(child.pid)
    time.sleep(delay_s)
    if child.poll() is not None:  # over before the signal: an ordinary run
        assert child.wait() == 0
        return None
    sent = time.perf_counter()
    os.killpg(child.pid, signum) if group else child.send_signal(signum)
    _, err = child.communicate(timeout=60)
    if child.returncode == -signum and not err.strip():
        # the signal came as the interpreter shut down after the run had finished (CPython's finalisation gives the
        # signals back their default action; seen under load): an ordinary run, whose report must then be the new,
        # complete one (the placeholder above has no "params")
        assert "params" in json.loads((out / "result.json").read_text(encoding="utf-8"))
        return None
    return child.returncode, err, time.perf_counter() - sent, out


@pytest.mark.slow
# 0.4 s: while the process starts (imports, kernels); 1.5 s: in the middle of the work (`plan --cell 5cm` of the
# reference warehouse imports at about 0.6 s, grids until 1.1 s, plans until 1.6 s and writes its report until
# 2.6 s on an idle 2-core machine). A later signal (it was 6 s) came after the run had ended: an ordinary run that
# tested nothing of the signal, after 6 s of waiting.
@pytest.mark.parametrize("delay_s", [0.4, 1.5])
def test_sigterm_ends_with_143_one_line_and_no_report(tmp_path, delay_s):
    outcome = _signal_run(tmp_path, ["plan", "--cell", "5cm"], delay_s, signal.SIGTERM)
    if outcome is None:
        return
    code, err, latency, out = outcome
    assert code == 143 and err.splitlines() == ["firetwin: interrupted"], err
    assert not (out / "report.html").exists() and not (out / "result.json").exists()
    assert latency < 5.0  # it takes well under 1 s on an idle machine; this only catches a hang


def _workers(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and (entry / "stat").read_text().split(")")[-1].split()[1] == str(pid):
                if b"spawn_main" in (entry / "cmdline").read_bytes():
                    found.append(int(entry.name))
        except OSError:
            continue
    return found


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the worker processes from /proc")
def test_ctrl_c_to_the_process_group_stops_a_coverage_pool_cleanly(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with OutDir(out, ("coverage.html",)):  # an earlier PASSED coverage report
        (out / "coverage.html").write_text("<p>PASSED</p>")
    # the reference warehouse's five slowest probes by estimate: the pool drives the same five routes as a coverage
    # of all 42 (--sim worst:5), without the parent planning the other 37 first (0.9 s before the pool starts)
    slowest = "P-007,P-037,P-038,P-039,P-040"
    child = subprocess.Popen([*PROCESS, "coverage", "--probes", slowest, "--jobs", "2", "--quiet", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 240
    while len(_workers(child.pid)) < 2 and child.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    workers = _workers(child.pid)
    assert len(workers) == 2, "the pool never started"
    time.sleep(1.0)  # the workers are in their tasks
    os.killpg(child.pid, signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 130 and err.splitlines() == ["firetwin: interrupted"], err
    time.sleep(0.5)
    assert not [w for w in workers if Path(f"/proc/{w}").exists()], "a worker outlived the parent"
    assert not (out / "coverage.html").exists()


def test_a_signal_recorded_before_main_runs_ends_it_at_once(tmp_path):
    script = ("import os, signal, sys\n"
              "sys.argv[0] = 'firetwin'\n"
              "import firetwin.cli\n"  # installs the early handler (argv[0] is the console script's)
              "os.kill(os.getpid(), signal.SIGINT)\n"
              "sys.exit(firetwin.cli.main(['plan', '--out', sys.argv[1]]))\n")
    out = tmp_path / "out"
    _firetwin_report(out)
    done = subprocess.run([sys.executable, "-c", script, str(out)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 130 and done.stderr.splitlines() == ["firetwin: interrupted"], done.stderr
    assert not (out / "report.html").exists()


# ----------------------------------------------------------------------------------------------- CSV
@pytest.mark.parametrize(("cell", "expected"), [
    ("=HYPERLINK(\"http://evil\")", "'=HYPERLINK(\"http://evil\")"),
    ("+cmd|' /C calc'!A0", "'+cmd|' /C calc'!A0"),
    ("-2+3", "'-2+3"), ("@SUM(A1)", "'@SUM(A1)"), ("\tx", "'\tx"), ("\rx", "'\rx"), ("-inf", "'-inf"),
    ("-1.5", "-1.5"), ("+2e-3", "+2e-3"), ("P-001", "P-001"), ("", ""),
])
def test_csv_safe_escapes_formulas_and_keeps_numbers(cell, expected):
    assert csv_safe(cell) == expected


def test_coverage_and_sweep_csv_escape_text_cells_only():
    from reports.coverage import _cell
    from reports.sweep import _csv_value

    for fmt in (_cell, _csv_value):
        assert fmt("=1+1") == "'=1+1" and fmt(-0.25) == "-0.25" and fmt(-3) == "-3" and fmt(True) == "true"
    rows = list(csv.reader(io.StringIO("\n".join(",".join([_cell("=cmd()"), _cell(-1.5)]) for _ in range(1)))))
    assert rows == [["'=cmd()", "-1.5"]]


# ----------------------------------------------------------------------------------------------- terminal
def _evil_drawing(path: Path) -> Path:
    sys.path.insert(0, str(Path(__file__).parent))
    from conftest import _blocks, _room

    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 5
    _blocks(doc)
    _room(doc, 1000, 600)
    msp = doc.modelspace()
    doc.layers.add("SHELF\x1b[2J")
    msp.add_lwpolyline([(300, 200), (400, 200), (400, 300), (300, 300)], close=True,
                       dxfattribs={"layer": "SHELF\x1b[2J"})
    msp.add_blockref("DOCK", (150, 300), dxfattribs={"layer": "DOCK"}).add_auto_attribs({"NAME": "D\x1b[31m1"})
    msp.add_blockref("FLAME_PROBE", (750, 300), dxfattribs={"layer": "PROBES"}).add_auto_attribs({"ADDRESS": EVIL})
    doc.saveas(path)
    return path


def test_terminal_safe_keeps_newlines_and_escapes_the_rest():
    assert terminal_safe("a\x1b[2J\tb\r\n\x9b") == "a\\x1b[2J\tb\\r\n\\x9b"


@pytest.mark.parametrize("argv", [
    ["import", "{dxf}"],
    ["layers", "{dxf}"],
    ["coverage", "{dxf}", "--unassigned", "obstacle", "--sim", "none", "--out", "{tmp}/cov"],
])
def test_no_control_character_from_the_drawing_reaches_stdout(tmp_path, capfd, argv):
    dxf = _evil_drawing(tmp_path / "evil.dxf")
    main([a.replace("{dxf}", str(dxf)).replace("{tmp}", str(tmp_path)) for a in argv])
    out = capfd.readouterr().out
    assert out and "\x1b" not in out and "\x07" not in out
    assert "\\x1b" in out  # shown, escaped


def test_json_output_of_a_hostile_drawing_stays_valid_and_exact(tmp_path, capfd):
    dxf = _evil_drawing(tmp_path / "evil.dxf")
    main(["coverage", str(dxf), "--unassigned", "obstacle", "--sim", "none", "--json", "--out", str(tmp_path / "c")])
    data = json.loads(capfd.readouterr().out)
    assert EVIL in [p["address"] for p in data["probes"]]


# ----------------------------------------------------------------------------------------------- flags
@pytest.mark.parametrize(("argv", "needle"), [
    (["--approach-radius", "1e308"], "--approach-radius"),
    (["--safety", "1e39"], "--safety"),
    (["--cell", "1e-9"], "--cell"),
    (["--cell", "6m"], "--cell"),
    (["--cell", "-inf"], "positive length"),
    (["--cell", "nan"], "finite"),
    (["--robot", "-1x1"], "must be positive"),
    (["--start", "1e308,0"], "out of range"),
    (["--max-time", "1e9"], "--max-time"),
    (["--image-width", "1e9"], "--image-width"),
])
def test_out_of_range_flags_are_one_line_naming_the_flag(argv, needle, capsys):
    started = time.perf_counter()
    assert main(["plan", *argv, "--out", "unused-out"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and "internal error" not in err and "expected one argument" not in err
    assert time.perf_counter() - started < 30  # refused at parse time, not after a hang
    assert not Path("unused-out").exists()


@pytest.mark.parametrize("address", ["garbage", "http://x:1", "tcp://host-without-port"])
def test_a_malformed_scheduler_is_refused_at_parse_time(address, capsys):
    assert main(["coverage", "--scheduler", address]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--scheduler" in err and "tcp://" in err


def test_a_scheduler_that_does_not_answer_is_refused_quickly(capsys):
    with socket.socket() as listener:  # a port that accepts but says nothing (not a Dask scheduler)
        listener.bind(("127.0.0.1", 0))
        listener.listen(1)
        port = listener.getsockname()[1]
        started = time.perf_counter()
        assert main(["sweep", "--scheduler", f"tcp://127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler" in err and err.count("\n") == 1 and "Traceback" not in err
    assert time.perf_counter() - started < 30
