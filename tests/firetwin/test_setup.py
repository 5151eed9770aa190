"""``firetwin setup``: a foreign drawing to a verdict in three commands (preview, setup, coverage); the setup file
is named after its drawing and used for that drawing only."""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from firetwin.cli import main

DATA = Path(__file__).resolve().parents[1] / "data" / "dxf"
CORPUS = Path("/work/shared/corpus/dxf")


def _copy(tmp_path: Path, name: str) -> Path:
    target = tmp_path / name
    shutil.copyfile(DATA / name, target)
    return target


def test_setup_writes_the_drawings_own_file_and_says_what_it_guessed(tmp_path, capsys):
    drawing = _copy(tmp_path, "blocks2.dxf")
    assert main(["setup", str(drawing)]) == 0
    captured = capsys.readouterr()
    written = tmp_path / "blocks2.firetwin.toml"
    assert written.is_file() and sorted(p.name for p in tmp_path.iterdir()) == ["blocks2.dxf", "blocks2.firetwin.toml"]
    out = captured.out
    assert "units: m (no $INSUNITS; 140 drawing units across: a 140 m building if they are metres)" in out
    assert "layer 'boxes': obstacle wall, closed shapes as walls" in out
    assert "start: dock START at" in out and "probes: " in out and "without a role: none" in out
    assert f"Next: firetwin preview {drawing}" in out and f"firetwin coverage {drawing}" in out
    assert "used by every command for blocks2.dxf (and no other drawing)" in captured.err
    text = written.read_text()
    assert 'file = "blocks2.dxf"' in text and 'units = "m"' in text and "# guess: " in text


def test_setup_never_writes_over_an_existing_file_without_force(tmp_path, capsys):
    drawing = _copy(tmp_path, "blocks2.dxf")
    own = tmp_path / "blocks2.firetwin.toml"
    own.write_text("# my edits\n")
    assert main(["setup", str(drawing)]) == 2
    assert "--force" in capsys.readouterr().err and own.read_text() == "# my edits\n"
    elsewhere = tmp_path / "elsewhere.toml"
    assert main(["setup", str(drawing), "--out", str(elsewhere), "--quiet", "--probe-spacing", "20m"]) == 0
    assert own.read_text() == "# my edits\n" and "[probes." in elsewhere.read_text()
    capsys.readouterr()
    assert main(["setup", str(drawing), "--force", "--json"]) == 0 and "[layers." in own.read_text()
    proposal = json.loads(capsys.readouterr().out)
    assert proposal["layers"]["boxes"] == {"role": "obstacle", "kind": "wall", "closed": "outline",
                                           "reason": proposal["layers"]["boxes"]["reason"]}
    assert proposal["dock"][0] == "START" and proposal["units"]["units"] == "m" and proposal["unassigned"] == []


def test_the_setup_is_used_for_its_drawing_and_never_for_another(tmp_path, capsys):
    drawing = _copy(tmp_path, "blocks2.dxf")
    other = tmp_path / "other.dxf"
    shutil.copyfile(drawing, other)
    assert main(["setup", str(drawing), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["import", str(drawing), "--json"]) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert summary["units"] == "m" and "blocks2.firetwin.toml (named after the drawing)" in captured.err
    assert main(["import", str(other)]) == 2  # no units, layers without roles: the map of blocks2 is not used
    assert "no units" in capsys.readouterr().err


def test_an_old_folder_wide_map_is_not_applied_to_a_drawing_it_does_not_name(tmp_path, capsys):
    drawing = _copy(tmp_path, "blocks2.dxf")
    (tmp_path / "firetwin-layers.toml").write_text('[layers."boxes"]\nrole = "obstacle"\n')
    assert main(["import", str(drawing), "--units", "m"]) == 2
    err = capsys.readouterr().err
    assert "not using" in err and "it names no drawing" in err and "firetwin setup" in err


@pytest.mark.parametrize("name", ["issue39.dxf", "blocks2.dxf", "bin_dxf_r14.dxf", "supported_entities.dxf",
                                  pytest.param("recover01.dxf", marks=pytest.mark.slow)])
def test_preview_draws_every_corpus_drawing_whatever_its_roles(tmp_path, capsys, name):
    drawing = _copy(tmp_path, name)
    out = tmp_path / "pv"
    assert main(["preview", str(drawing), "--out", str(out), "--quiet"]) == 0
    svg = (out / "preview.svg").read_text()
    html = (out / "preview.html").read_text()
    assert svg.count('class="layer') >= 1 and 'vector-effect="non-scaling-stroke"' in svg
    assert 'id="layer-table"' in html and "closed" in html.lower()
    if name in ("blocks2.dxf", "bin_dxf_r14.dxf", "supported_entities.dxf", "recover01.dxf"):
        assert "the drawing states no units: drawn in " in html  # the guess is said, not hidden
    assert not re.search(r"\bin in\b", capsys.readouterr().err)  # one unit word ("read in inches")


def _verdict(tmp_path: Path, name: str, *extra: str) -> tuple[int, dict]:
    drawing = _copy(tmp_path, name)
    assert main(["preview", str(drawing), "--out", str(tmp_path / "pv"), "--quiet"]) == 0
    assert main(["setup", str(drawing), "--quiet"]) == 0
    out = tmp_path / "cov"
    # the default selection, as docs/your-drawing.md runs it: without the twin a probe whose plan cannot decide its
    # clearance would be undecided (issue39's P-003 takes a short arc at speed), the twin decides it
    code = main(["coverage", str(drawing), "--out", str(out), "--quiet", "--jobs", "1", *extra])
    return code, json.loads((out / "coverage.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize(("name", "extra", "passed"), [
    # recover01's proposed probes lie in rooms its one layer of lines (walls, by setup's guess) closes: no way in,
    # and a robot behind a wall does not serve a probe
    ("issue39.dxf", (), True), ("supported_entities.dxf", (), True), ("recover01.dxf", ("--accept-damaged",), False),
])
def test_a_small_corpus_drawing_reaches_a_verdict_in_three_commands(tmp_path, name, extra, passed):
    code, result = _verdict(tmp_path, name, *extra)
    assert code == (0 if passed else 1) and result["verdict"]["passed"] is passed
    probes = result["probes"]
    assert probes and all(p["reachable"] or p["reason"] for p in probes)
    if not passed:  # FAILED names the probes and why
        failures = result["verdict"]["failures"]
        assert failures and all(re.match(r"P-\d{3}: unreachable: ", text) for text in failures)


@pytest.mark.slow
def test_blocks_dxf_fragment_stops_with_one_clear_line(capsys):
    fragment = CORPUS / "blocks.dxf"
    if not fragment.is_file():
        pytest.skip("the public DXF corpus is absent")
    for command in ("preview", "setup"):
        assert main([command, str(fragment), "--out", "/nonexistent/never-written"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and "blocks.dxf: not a readable DXF file" in err


@pytest.mark.parametrize(("name", "area_below"), [
    ("issue39.dxf", None), ("blocks2.dxf", 0.1), ("bin_dxf_r14.dxf", None), ("supported_entities.dxf", None),
    pytest.param("recover01.dxf", None, marks=pytest.mark.slow),
])
def test_after_setup_every_corpus_drawing_imports_with_units_a_start_and_probes(tmp_path, capsys, name, area_below):
    drawing = _copy(tmp_path, name)
    assert main(["setup", str(drawing), "--quiet"]) == 0
    if name == "recover01.dxf":
        assert main(["import", str(drawing)]) == 2  # damaged: setup does not decide that for you
        assert "--accept-damaged" in capsys.readouterr().err
    extra = ["--accept-damaged"] if name == "recover01.dxf" else []
    assert main(["import", str(drawing), "--json", *extra]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["probes"] and "START" in summary["docks"] and summary["units"] in ("m", "cm", "mm", "in", "ft")
    width, height = summary["size_m"]
    assert 5 <= max(width, height) <= 500  # building-sized, whatever the drawing says
    if area_below is not None:  # the outline is walls, not one solid block
        assert summary["obstacle_area_m2"] < area_below * width * height
