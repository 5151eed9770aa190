"""Fuzzing: mutated copies of the vendored CAD corpus and the reference warehouse (the mutator and oracle of
benchmarks/fuzz_import.py, a short deterministic run here) give a Layout or a CadImportError, never hang, and lose
no geometry without a word; plus damaged copies of a small drawing drawn by hypothesis."""
from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cad_import import CadImportError, load_layout
from tests._benchmarks import load_benchmark


@pytest.fixture(scope="module")
def fuzz():  # type: ignore[no-untyped-def]
    return load_benchmark("fuzz_import")


@pytest.mark.slow
def test_thirty_mutated_drawings_keep_the_oracle(fuzz, tmp_path):
    """Six of each base drawing, every kind of mutation among them (the long campaign is
    ``python benchmarks/fuzz_import.py``); each drawing is read by ezdxf and its recover mode, about 1 s apiece."""
    results = fuzz.run_serial(30, seed=8, folder=tmp_path)
    outcomes = {outcome for _, outcome in results}
    assert outcomes <= {"layout", "layout-repaired", "integrity-error", "error"}, [
        (outcome, case.mutation) for case, outcome in results if outcome not in
        {"layout", "layout-repaired", "integrity-error", "error"}]
    kinds = {case.mutation.kind for case, _ in results}
    assert {"drop", "duplicate", "swap", "truncate", "integer", "blockref"} <= kinds
    assert "integrity-error" in outcomes and "layout" in outcomes  # the run exercised both sides of the gate


def test_the_oracle_catches_a_silent_loss_and_a_silent_truncation(fuzz, tmp_path):
    path = Path(__file__).resolve().parents[2] / "warehouse_cad" / "warehouse.dxf"
    true = fuzz.reference(path, {})
    assert true.clean
    wrong = fuzz.Reference(area=true.area + 1.0, counts=true.counts, clean=True)
    breaking = fuzz.Mutation("nonfinite", "test", True)
    assert fuzz.judge(path, {}, breaking, true) == "layout"
    assert fuzz.judge(path, {}, breaking, wrong) == "silent-loss"  # same file, the reference says more was there
    assert fuzz.judge(path, {}, fuzz.Mutation("truncate", "test"), true) == "silent-truncation"


def test_the_mutator_is_deterministic_and_structure_aware(fuzz):
    first = [(c.base, c.text, c.mutation) for c in fuzz.cases(12, seed=3)]
    again = [(c.base, c.text, c.mutation) for c in fuzz.cases(12, seed=3)]
    assert first == again
    for case in fuzz.cases(30, seed=4):
        pairs = fuzz.to_pairs(case.text)
        if case.mutation.kind in ("nonfinite", "number", "integer", "blockref", "swap"):
            assert all(fuzz._code(pair) is not None for pair in pairs[:200])  # codes stay codes


@pytest.fixture(scope="module")
def source_lines(tmp_path_factory):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (4, 0, 0, 0, 0.5), (4, 3), (0, 3)], format="xyseb", close=True,
                       dxfattribs={"layer": "WALLS"})
    msp.add_circle((2, 1), 0.4, dxfattribs={"layer": "COLUMNS"})
    block = doc.blocks.new("P")
    block.add_circle((0, 0), 0.1)
    msp.add_blockref("P", (1, 1), dxfattribs={"layer": "PROBES"}).add_attrib("ADDRESS", "P-1", (1, 1))
    hatch = msp.add_hatch(dxfattribs={"layer": "NOGO"})
    hatch.paths.add_polyline_path([(5, 0), (6, 0), (6, 1)], is_closed=True)
    path = tmp_path_factory.mktemp("fuzz") / "source.dxf"
    doc.saveas(path)
    return path.read_text().splitlines()


@pytest.mark.slow
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_damaged_files_never_raise_anything_else(source_lines, tmp_path, data):
    lines = list(source_lines)
    for _ in range(data.draw(st.integers(1, 4), label="edits")):
        index = data.draw(st.integers(0, len(lines) - 1), label="line")
        action = data.draw(st.sampled_from(["drop", "garble", "cut", "number"]), label="action")
        if action == "drop":
            del lines[index]
        elif action == "garble":
            lines[index] = data.draw(st.text(max_size=8), label="text")
        elif action == "cut":
            lines = lines[:index]
        else:
            lines[index] = data.draw(st.sampled_from(["nan", "1e308", "-0", "999999", "inf"]), label="number")
        if not lines:
            break
    path = tmp_path / "fuzzed.dxf"
    path.write_text("\n".join(lines), encoding="utf-8", errors="surrogatepass")
    for kwargs in ({}, {"accept_damaged": True, "unassigned": "obstacle"}):
        try:
            layout = load_layout(path, **kwargs)
        except CadImportError as error:
            assert str(error).startswith(str(path)) and "\n" not in str(error)
        else:
            assert layout.obstacles.is_valid
            if not kwargs:
                assert layout.integrity.clean  # without acceptance only a clean layout comes back
