"""Every DXF of ../shared/corpus/dxf (written by real CAD programs) loads with the expected content or fails with
a readable CadImportError. Skipped when the corpus folder is absent."""
from __future__ import annotations

import ezdxf
import pytest
import shapely
from ezdxf import bbox

from cad_import import CadImportError, LayerRole, load_layout
from tests.cad_import._helpers import SHARED

CORPUS = SHARED / "corpus" / "dxf"
pytestmark = pytest.mark.skipif(not CORPUS.is_dir(), reason=f"DXF corpus not found at {CORPUS}")


def _readable(error: CadImportError, path) -> None:
    message = str(error)
    assert message.startswith(str(path))
    assert "\n" not in message and len(message) < 600


def test_every_corpus_file_loads_or_fails_cleanly():
    files = sorted(CORPUS.glob("*.dxf"))
    assert files
    for path in files:
        for kwargs in ({}, {"units": "mm", "obstacle_layers": ["*"]}):
            try:
                layout = load_layout(path, **kwargs)
            except CadImportError as error:
                _readable(error, path)
            else:
                assert layout.obstacles.is_valid and layout.obstacles.area > 0


def test_issue39_closed_polylines_in_inches():
    path = CORPUS / "issue39.dxf"
    with pytest.raises(CadImportError, match="no usable obstacle geometry.*Pocket") as info:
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
    assert layout.bounds == pytest.approx(expected, abs=0.0254 * 0.01)
    assert any("'Cutout'" in w for w in layout.warnings)  # the INSERT layer has no role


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


def test_recover01_needs_ezdxf_recover():
    path = CORPUS / "recover01.dxf"
    layout = load_layout(path, units="mm", obstacle_layers=["*"])
    counts = {}
    for info in layout.layers.values():
        for kind, n in info.entity_counts.items():
            counts[kind] = counts.get(kind, 0) + n
    assert counts["LINE"] == 1441 and counts["TEXT"] == 63
    assert any("ezdxf.recover" in w for w in layout.warnings)
    assert any(w.startswith("recover:") for w in layout.warnings)


def test_blocks_fragment_is_a_clear_error():
    path = CORPUS / "blocks.dxf"
    with pytest.raises(CadImportError, match="not a readable DXF file") as info:
        load_layout(path, units="mm")
    _readable(info.value, path)


@pytest.mark.parametrize("name", ["issue39.dxf", "supported_entities.dxf", "blocks2.dxf"])
def test_fast_reader_matches_ezdxf_on_real_files(name, monkeypatch):
    import cad_import.fast_dxf as fast_dxf

    path = CORPUS / name
    assert fast_dxf.read_fast(path) is not None  # these plain files take the fast path
    fast = load_layout(path, units="mm", obstacle_layers=["*"])
    monkeypatch.setattr(fast_dxf, "read_fast", lambda _path: None)  # force the full ezdxf reader
    full = load_layout(path, units="mm", obstacle_layers=["*"])
    assert shapely.symmetric_difference(fast.obstacles, full.obstacles).area <= 1e-12
    assert {k: dict(v.entity_counts) for k, v in fast.layers.items()} == {
        k: dict(v.entity_counts) for k, v in full.layers.items()
    }
