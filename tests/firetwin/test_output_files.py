"""The files an invocation writes besides reading: --junit-xml, --write-map, setup's file and the --out folder's
report files. None is ever written over when it is not Firetwin's (the drawing, the user's own file, a link, a
device), an invocation that fails after writing them leaves none of them, and every refusal is one line naming
the flag before any work."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from firetwin.cli import main
from firetwin.junit_file import written_by_firetwin
from firetwin.outdir import OutDir, owned_by_firetwin

ROOT = Path(__file__).resolve().parents[2]
DRAWING = ROOT / "warehouse_cad" / "warehouse.dxf"
QUICK = ["--cell", "30cm", "--quiet"]  # a plan of a second or two


@pytest.fixture
def drawing(tmp_path: Path) -> Path:
    copy = tmp_path / "w.dxf"
    shutil.copyfile(DRAWING, copy)
    return copy


def _one_line_naming(err: str, flag: str) -> None:
    assert err.count("\n") == 1 and flag in err and "Traceback" not in err, err


# ------------------------------------------------------------------------------------------------ --junit-xml
@pytest.mark.parametrize("target", ["drawing", "notes.txt", "link.xml", "notes.txt/j.xml", "/dev/null"])
def test_junit_xml_is_never_written_over_a_file_firetwin_did_not_write(tmp_path, drawing, capsys, target):
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\n")
    (tmp_path / "link.xml").symlink_to(notes)
    path = str(drawing) if target == "drawing" else target if target.startswith("/") else str(tmp_path / target)
    before = drawing.read_bytes()
    assert main(["plan", str(drawing), "--out", str(tmp_path / "out"), *QUICK, "--junit-xml", path]) == 2
    _one_line_naming(capsys.readouterr().err, "--junit-xml")
    assert drawing.read_bytes() == before and notes.read_text() == "my notes\n"
    assert (tmp_path / "link.xml").is_symlink()
    assert not (tmp_path / "out").exists()  # refused before any work


def test_a_merged_ci_report_holding_a_firetwin_suite_is_not_firetwins(tmp_path, capsys):
    merged = tmp_path / "merged.xml"
    merged.write_text('<?xml version="1.0"?>\n<testsuites><testsuite name="pytest" tests="1"><testcase name="t"/>'
                      '</testsuite><testsuite name="firetwin run" package="firetwin" tests="1"><testcase name="r"/>'
                      '</testsuite></testsuites>\n')
    before = merged.read_text()
    assert not written_by_firetwin(merged)
    assert main(["coverage", str(tmp_path / "missing.dxf"), "--sim", "none", "--quiet", "--out",
                 str(tmp_path / "out"), "--junit-xml", str(merged)]) == 2
    assert merged.read_text() == before  # neither removed by the failed invocation nor written over
    assert "--junit-xml" in capsys.readouterr().err


def test_a_run_interrupted_after_writing_its_junit_file_leaves_no_report_and_no_junit(tmp_path, drawing,
                                                                                      monkeypatch, capsys):
    import firetwin.commands.run as run_module

    target, out = tmp_path / "ci" / "junit.xml", tmp_path / "out"
    assert main(["plan", str(drawing), "--out", str(out), *QUICK, "--junit-xml", str(target)]) == 0
    assert written_by_firetwin(target) and (out / "report.html").exists()  # Firetwin's: the next run may replace it

    def interrupted(*_args: object, **_kwargs: object) -> None:
        raise KeyboardInterrupt  # e.g. Ctrl-C while the summary is printed, after the JUnit file was written

    monkeypatch.setattr(run_module, "print_summary", interrupted)
    assert main(["plan", str(drawing), "--out", str(out), "--cell", "30cm", "--junit-xml", str(target)]) == 130
    assert not target.exists()
    assert not (out / "report.html").exists() and not (out / "result.json").exists()


def test_a_full_stdout_fails_the_run_and_leaves_no_passed_report(tmp_path, drawing):
    out, target = tmp_path / "out", tmp_path / "junit.xml"
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "firetwin.cli", "plan", str(drawing), "--out", str(out),
                               "--cell", "30cm", "--json", "--junit-xml", str(target)], stdout=full,
                              stderr=subprocess.PIPE, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 2
    assert done.stderr.strip() == "firetwin: standard output: No space left on device"
    assert not (out / "report.html").exists() and not (out / "result.json").exists() and not target.exists()


def test_a_closed_stdout_is_one_line_not_an_internal_error(tmp_path, drawing):
    done = subprocess.run([sys.executable, "-m", "firetwin.cli", "layers", str(drawing)], stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, cwd=ROOT, timeout=120,
                          preexec_fn=lambda: os.close(1))
    assert done.returncode == 2
    assert done.stderr.strip() == "firetwin: standard output: standard output is closed"


# ----------------------------------------------------------------------------------------------- --out folder
def test_a_failed_run_never_writes_its_failure_report_over_the_users_report(tmp_path, drawing, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "report.html").write_text("<p>my notes</p>")
    (out / "result.json").write_text('{"mine": true}')
    assert main(["plan", str(drawing), "--out", str(out), *QUICK, "--block", "-1e6,-1e6,1e6,1e6"]) == 1
    assert "not written" in capsys.readouterr().err
    assert (out / "report.html").read_text() == "<p>my notes</p>" and (out / "result.json").read_text() == '{"mine": true}'
    # a report folder written through the API (no manifest) is replaced by a successful run, as before
    assert main(["plan", str(drawing), "--out", str(out), *QUICK]) == 0
    assert "PASSED" in (out / "report.html").read_text()


def test_an_input_or_a_link_where_the_report_goes_is_refused_before_any_work(tmp_path, drawing, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.html").symlink_to(drawing)
    assert main(["plan", str(drawing), "--out", str(out), *QUICK]) == 2
    _one_line_naming(capsys.readouterr().err, "--out")
    assert (out / "report.html").is_symlink()
    odd = tmp_path / "odd"
    odd.mkdir()
    shutil.copyfile(drawing, odd / "report.html")  # the drawing itself, oddly named, where the report would go
    assert main(["plan", str(odd / "report.html"), "--out", str(odd), *QUICK]) == 2
    assert "input" in capsys.readouterr().err
    assert (odd / "report.html").read_bytes() == drawing.read_bytes()


def test_an_over_long_out_name_is_one_line_naming_the_flag(tmp_path, drawing, capsys):
    assert main(["plan", str(drawing), "--out", str(tmp_path / ("d" * 300)), *QUICK]) == 2
    _one_line_naming(capsys.readouterr().err, "--out")


def _other_run(out: Path, names: tuple[str, ...]) -> None:
    """Another process writes Firetwin files into ``out`` (a run that ended while this one waited)."""
    script = ("import sys; from pathlib import Path; from firetwin.outdir import OutDir\n"
              "out = Path(sys.argv[1]); out.mkdir(exist_ok=True); names = sys.argv[2:]\n"
              "with OutDir(out, names):\n"
              "    [(out / n).write_text('PASSED ' + n) for n in names]\n")
    subprocess.run([sys.executable, "-c", script, str(out), *names], check=True, timeout=60, cwd=ROOT)


def test_a_folder_holds_one_runs_set_and_a_failure_keeps_a_report_written_while_it_waited(tmp_path):
    files = ("report.html", "result.json", "replanning.html")
    out = tmp_path / "out"
    started = time.time_ns()
    _other_run(out, files)  # ended after this invocation started (it waited for the lock)
    with pytest.raises(RuntimeError):
        with OutDir(out, files, written_before_ns=started):
            raise RuntimeError("the drawing did not load")  # failed before writing anything
    assert all(owned_by_firetwin(out, name) for name in files)  # the other run's report stands
    with OutDir(out, files, written_before_ns=started):
        (out / "report.html").write_text("this run")
        (out / "result.json").write_text("{}")
    assert (out / "report.html").read_text() == "this run"
    assert not (out / "replanning.html").exists()  # the other run's file does not stay beside this run's set


# ------------------------------------------------------------------------------------- --write-map and setup
def test_write_map_never_writes_over_the_drawing_and_asks_force_for_an_existing_file(tmp_path, drawing, capsys):
    before = drawing.read_bytes()
    assert main(["layers", str(drawing), "--write-map", str(drawing), "--force"]) == 2
    _one_line_naming(capsys.readouterr().err, "--write-map")
    assert drawing.read_bytes() == before
    edited = tmp_path / "roles.toml"
    edited.write_text("# my edits\n")
    assert main(["layers", str(drawing), "--write-map", str(edited), "--quiet"]) == 2
    assert "--force" in capsys.readouterr().err and edited.read_text() == "# my edits\n"
    assert main(["layers", str(drawing), "--write-map", str(edited), "--quiet", "--force"]) == 0
    assert "[layers." in edited.read_text()


def test_setup_never_writes_over_the_drawing_or_a_link(tmp_path, drawing, capsys):
    before = drawing.read_bytes()
    assert main(["setup", str(drawing), "--out", str(drawing), "--force"]) == 2
    _one_line_naming(capsys.readouterr().err, "--out")
    assert drawing.read_bytes() == before
    dangling = tmp_path / "dangling.toml"
    dangling.symlink_to(tmp_path / "nowhere.toml")
    assert main(["setup", str(drawing), "--out", str(dangling)]) == 2
    _one_line_naming(capsys.readouterr().err, "--out")
    assert dangling.is_symlink() and not (tmp_path / "nowhere.toml").exists()


def test_a_report_of_a_run_killed_right_after_writing_it_is_firetwins_and_goes_with_the_next_failure(tmp_path):
    """A run killed outright (no clean-up: os._exit) just after writing report.html: the file was listed as
    Firetwin's before it took its name, so the next failed invocation into the folder removes it instead of
    leaving a stale PASSED report that counts as the user's forever."""
    out = tmp_path / "out"
    script = ("import os, sys; from pathlib import Path; from basis.atomic import write_atomic\n"
              "from firetwin.outdir import OutDir\n"
              "out = Path(sys.argv[1])\n"
              "hold = OutDir(out, ('report.html', 'result.json')).__enter__()\n"
              "write_atomic(out / 'report.html', '<p>PASSED</p>')\n"
              "os._exit(9)\n")
    done = subprocess.run([sys.executable, "-c", script, str(out)], timeout=60, cwd=ROOT)
    assert done.returncode == 9 and (out / "report.html").exists()
    assert owned_by_firetwin(out, "report.html")
    assert main(["plan", str(tmp_path / "missing.dxf"), "--out", str(out)]) == 2
    assert not (out / "report.html").exists()
