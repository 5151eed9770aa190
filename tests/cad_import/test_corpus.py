"""Every DXF of tests/data/dxf (written by real CAD programs, vendored with their sources and licences) loads with
the expected content, or fails with a readable CadImportError that names the decision to take."""
from __future__ import annotations

import ezdxf
import numpy as np
import pytest
import shapely
from ezdxf import bbox

from cad_import import CadImportError, InputIntegrityError, LayerRole, load_layout, read_layers
from tests.cad_import._helpers import CORPUS


def _readable(error: CadImportError, path) -> None:
    message = str(error)
    assert message.startswith(str(path))
    assert "\n" not in message and len(message) < 1200


def test_the_corpus_is_vendored():
    assert sorted(p.name for p in CORPUS.glob("*.dxf")) == [
        "bin_dxf_r14.dxf", "blocks2.dxf", "issue39.dxf", "recover01.dxf", "supported_entities.dxf"]
    assert (CORPUS / "README.md").is_file()


@pytest.mark.slow  # every corpus drawing, read and its layout built: 12 s at a load of 6 on 2 cores
def test_every_corpus_file_loads_or_fails_cleanly():
    files = sorted(CORPUS.glob("*.dxf"))
    for path in files:
        for kwargs in ({}, {"units": "mm", "obstacle_layers": ["*"]},
                       {"units": "mm", "unassigned": "obstacle", "accept_damaged": True}):
            try:
                layout = load_layout(path, **kwargs)
            except CadImportError as error:
                _readable(error, path)
            else:
                assert layout.obstacles.is_valid and layout.obstacles.area > 0
                if layout.integrity.damage or (layout.integrity.unassigned and "obstacle_layers" not in kwargs):
                    assert layout.integrity.repairs, (path, layout.integrity)


def test_issue39_closed_polylines_in_inches():
    path = CORPUS / "issue39.dxf"
    with pytest.raises(InputIntegrityError, match=r"no role: 'Cutout' \(1 LWPOLYLINE inside block definitions\), "
                                                  r"'Pocket' \(12 LWPOLYLINE\).*--obstacle-layers") as info:
        load_layout(path)  # the layer names match no default pattern
    _readable(info.value, path)
    layout = load_layout(path, obstacle_layers=["Pocket", "Through Hole"])
    assert layout.units == "in"
    doc = ezdxf.readfile(path)
    polylines = [e for e in doc.modelspace().query("LWPOLYLINE") if e.closed]
    per_layer = {name: sum(1 for e in polylines if e.dxf.layer == name) for name in ("Pocket", "Through Hole")}
    assert sum(per_layer.values()) == 14
    for name, count in per_layer.items():
        assert layout.layers[name].role is LayerRole.OBSTACLE
        assert len(shapely.get_parts(layout.obstacles_by_layer[name])) == count
    extent = bbox.extents(polylines, fast=False)
    expected = (extent.extmin.x * 0.0254, extent.extmin.y * 0.0254, extent.extmax.x * 0.0254,
                extent.extmax.y * 0.0254)
    # the bulged outlines grow by their chord error (a quarter of the 1 cm chord tolerance): never inside the extent
    grown = np.array(layout.bounds) - np.array(expected)
    assert np.all(grown[:2] <= 0.0254 * 0.01) and np.all(grown[2:] >= -0.0254 * 0.01)
    assert np.all(np.abs(grown) <= 0.01 / 4 + 0.0254 * 0.01)
    assert layout.integrity.unassigned == ("'Cutout' (1 LWPOLYLINE inside block definitions)",)
    assert layout.integrity.repairs == ()  # naming the obstacle layers is the decision
    assert any("'Cutout'" in w for w in layout.warnings)  # the INSERT layer has no role: said, not hidden


@pytest.mark.parametrize("name", ["supported_entities.dxf", "blocks2.dxf"])
def test_unitless_block_drawings(name):
    path = CORPUS / name
    with pytest.raises(CadImportError, match=r"no units \(\$INSUNITS=0\), extent [\d.]+ x [\d.]+ drawing units; "
                                             r"pass --units") as info:
        load_layout(path)
    _readable(info.value, path)
    layout = load_layout(path, units="mm", obstacle_layers=["*"])
    doc = ezdxf.readfile(path)
    inserts = doc.modelspace().query("INSERT")
    assert layout.layers["entities"].entity_counts["INSERT"] == len(inserts)
    assert not layout.obstacles_by_layer["entities"].is_empty  # the block contents (arcs, ellipses, splines...)


def test_binary_r14():
    path = CORPUS / "bin_dxf_r14.dxf"
    layout = load_layout(path, units="mm", obstacle_layers=["0"], line_width_m=0.01)
    lines = list(ezdxf.readfile(path).modelspace().query("LINE"))
    assert layout.layers["0"].entity_counts == {"LINE": len(lines)} == {"LINE": 3}
    xs = [p.x for e in lines for p in (e.dxf.start, e.dxf.end)]
    ys = [p.y for e in lines for p in (e.dxf.start, e.dxf.end)]
    minx, miny, maxx, maxy = layout.bounds
    reach = 0.005 * 2**0.5  # a square cap corner of a 1 cm wall lies at most 0.5 cm * sqrt(2) beyond an end point
    assert min(xs) * 0.001 - reach - 1e-9 <= minx <= min(xs) * 0.001 + 1e-9
    assert max(ys) * 0.001 - 1e-9 <= maxy <= max(ys) * 0.001 + reach + 1e-9
    assert layout.integrity.damage == ()


def test_recover01_is_named_damaged_first_and_loads_when_accepted():
    path = CORPUS / "recover01.dxf"
    with pytest.raises(InputIntegrityError, match=rf"^{path}: the file is truncated after line \d+ \(no EOF\)") as info:
        load_layout(path, units="mm", obstacle_layers=["*"])
    _readable(info.value, path)
    assert info.value.reasons[0].startswith("the file is truncated")
    layout = load_layout(path, units="mm", obstacle_layers=["*"], accept_damaged=True)
    counts: dict[str, int] = {}
    for info_ in layout.layers.values():
        for kind, n in info_.entity_counts.items():
            counts[kind] = counts.get(kind, 0) + n
    assert counts["LINE"] == 1441 and counts["TEXT"] == 63
    assert layout.integrity.repairs[0].startswith("input repaired: accepted a damaged input: the file is truncated")
    assert any(w.startswith("recover:") for w in layout.warnings)


def test_read_layers_needs_no_decision_on_the_corpus():
    for path in sorted(CORPUS.glob("*.dxf")):
        found = read_layers(path)  # no gate: this is how users find the layer names
        assert found.layers
