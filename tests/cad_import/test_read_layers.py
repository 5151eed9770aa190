"""read_layers: the layer list works without units and without obstacle geometry (it is how users find them)."""
from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest

from cad_import import CadImportError, LayerRole, load_layout, read_layers


def _unitless_drawing(path: Path) -> Path:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 0
    msp = doc.modelspace()
    for i in range(3):
        msp.add_lwpolyline([(i * 10, 0), (i * 10 + 5, 0), (i * 10 + 5, 5)], close=True, dxfattribs={"layer": "Racks-A"})
    msp.add_line((0, 0), (30, 0), dxfattribs={"layer": "Outline"})
    msp.add_text("hello", dxfattribs={"layer": "Notes"})
    doc.saveas(path)
    return path


def test_unitless_drawing_without_obstacle_layers_still_lists_its_layers(tmp_path):
    path = _unitless_drawing(tmp_path / "plan.dxf")
    with pytest.raises(CadImportError):
        load_layout(path)
    found = read_layers(path)
    assert found.units is None
    assert set(found.layers) == {"Racks-A", "Outline", "Notes"}
    assert found.layers["Racks-A"].role is LayerRole.OBSTACLE and found.layers["Racks-A"].entity_counts == {"LWPOLYLINE": 3}
    assert found.layers["Outline"].role is LayerRole.UNASSIGNED
    assert found.layers["Notes"].role is LayerRole.IGNORED
    assert any("Outline" in w and "--obstacle-layers" in w for w in found.warnings)


def test_role_arguments_apply(tmp_path):
    path = _unitless_drawing(tmp_path / "plan.dxf")
    found = read_layers(path, obstacle_layers=["outline"], ignore_layers=["racks*"])
    assert found.layers["Outline"].role is LayerRole.OBSTACLE
    assert found.layers["Racks-A"].role is LayerRole.IGNORED


def test_reference_warehouse_layers_match_load_layout():
    path = Path(__file__).resolve().parents[2] / "warehouse_cad" / "warehouse.dxf"
    found = read_layers(path)
    layout = load_layout(path)
    assert found.units == "cm"
    for name, info in found.layers.items():
        assert layout.layers[name].role is info.role
        assert dict(layout.layers[name].entity_counts) == dict(info.entity_counts)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(CadImportError, match="nope.dxf"):
        read_layers(tmp_path / "nope.dxf")
