"""Damaged copies of a valid drawing (bytes flipped, lines dropped, cut short) give a Layout or CadImportError,
never another exception type."""
from __future__ import annotations

import ezdxf
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cad_import import CadImportError, load_layout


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


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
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
    try:
        layout = load_layout(path)
    except CadImportError as error:
        assert str(error).startswith(str(path))
    else:
        assert layout.obstacles.is_valid
