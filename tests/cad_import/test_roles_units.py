"""Layer roles (defaults, overrides, frozen/off layers, the unassigned-layer warning) and drawing units."""
from __future__ import annotations

import pytest
import shapely
from shapely.geometry import box

from cad_import import InputIntegrityError, CadImportError, LayerRole
from tests.cad_import._helpers import assert_same_area


def _square(msp, x, layer, size=1.0):
    msp.add_lwpolyline([(x, 0), (x + size, 0), (x + size, size), (x, size)], close=True, dxfattribs={"layer": layer})


def test_default_roles_by_layer_name(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    for index, layer in enumerate(["A-WALLS", "Shelving", "RACKS", "Columns", "pillar", "OBSTACLES", "NOGO",
                                   "no-go-zone", "KEEPOUT", "CHARGING_ROOM_WALLS"]):
        _square(msp, 2 * index, layer)
    for layer in ["DIMENSIONS", "TEXT", "ANNOTATION", "NOTES", "DOORS", "Defpoints", "MISC", "0"]:
        _square(msp, 100, layer)
    msp.add_point((5, 5), dxfattribs={"layer": "SENSORS"})
    with pytest.raises(InputIntegrityError, match=r"layers with geometry but no role: '0' \(1 LWPOLYLINE\), 'MISC' "
                                                  r"\(1 LWPOLYLINE\)\. To proceed: .*--unassigned ignore\|obstacle"):
        load(doc)
    layout = load(doc, unassigned="ignore")
    assert layout.integrity.unassigned == ("'0' (1 LWPOLYLINE)", "'MISC' (1 LWPOLYLINE)")
    assert layout.integrity.repairs[0].startswith("input repaired: layers without a role left out")
    roles = {name: info.role for name, info in layout.layers.items()}
    obstacle_layers = {"A-WALLS", "Shelving", "RACKS", "Columns", "pillar", "OBSTACLES", "NOGO", "no-go-zone",
                       "KEEPOUT", "CHARGING_ROOM_WALLS"}
    assert {n for n, r in roles.items() if r is LayerRole.OBSTACLE} == obstacle_layers
    assert {n for n, r in roles.items() if r is LayerRole.IGNORED} == {"DIMENSIONS", "TEXT", "ANNOTATION", "NOTES",
                                                                       "DOORS", "Defpoints"}
    assert roles["SENSORS"] is LayerRole.PROBE
    assert {n for n, r in roles.items() if r is LayerRole.UNASSIGNED} == {"MISC", "0"}
    assert layout.obstacles.area == pytest.approx(10.0)
    assert layout.layers["RACKS"].entity_counts == {"LWPOLYLINE": 1}
    assert "*RACK*" in layout.layers["RACKS"].reason
    unassigned = [w for w in layout.warnings if "without a role" in w]
    assert len(unassigned) == 1
    assert "'MISC'" in unassigned[0] and "'0'" in unassigned[0] and "--obstacle-layers" in unassigned[0]


def test_hidden_layers_keep_their_obstacles_and_any_other_hidden_geometry_needs_a_decision(new_doc, load):
    """Frozen and off layers are hidden in the CAD view, not removed from the floor: obstacles by name stay
    obstacles (saying so), a hidden ignore-word layer stays ignored, and a hidden layer no pattern matched stops
    the import until the user decides (it was silently ignored: shelves on a layer left off after plotting
    vanished)."""
    from cad_import import InputIntegrityError

    doc = new_doc()
    doc.layers.add("WALLS_OLD").freeze()
    doc.layers.add("SHELVES").off()
    doc.layers.add("TEXT").off()
    msp = doc.modelspace()
    _square(msp, 0, "WALLS")
    _square(msp, 5, "WALLS_OLD")
    _square(msp, 10, "SHELVES")
    _square(msp, 15, "TEXT")
    layout = load(doc)
    assert_same_area(layout.obstacles, shapely.union_all([box(0, 0, 1, 1), box(5, 0, 6, 1), box(10, 0, 11, 1)]),
                     tolerance=1e-9)
    assert layout.layers["WALLS_OLD"].role is LayerRole.OBSTACLE and "frozen" in layout.layers["WALLS_OLD"].reason
    assert "off" in layout.layers["SHELVES"].reason and layout.layers["TEXT"].role is LayerRole.IGNORED
    doc.layers.add("STORAGE").off()
    _square(msp, 20, "STORAGE")
    with pytest.raises(InputIntegrityError, match=r"'STORAGE'.*off in the drawing"):
        load(doc)
    assert load(doc, ignore_layers=["STORAGE"]).layers["STORAGE"].role is LayerRole.IGNORED


def test_obstacle_layers_argument_replaces_the_defaults(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    _square(msp, 0, "WALLS")
    _square(msp, 5, "Pocket")
    _square(msp, 10, "Through Hole")
    layout = load(doc, obstacle_layers=["pocket", "THROUGH*"])
    assert_same_area(layout.obstacles, box(5, 0, 6, 1).union(box(10, 0, 11, 1)), tolerance=1e-9)
    assert layout.layers["WALLS"].role is LayerRole.UNASSIGNED


def test_ignore_layers_wins(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    _square(msp, 0, "WALLS")
    _square(msp, 5, "SHELVES")
    layout = load(doc, ignore_layers=["shelves"])
    assert set(layout.obstacles_by_layer) == {"WALLS"}
    assert layout.layers["SHELVES"].role is LayerRole.IGNORED


@pytest.mark.parametrize(("code", "name", "metres"), [(1, "in", 0.0254), (2, "ft", 0.3048), (4, "mm", 0.001),
                                                      (5, "cm", 0.01), (6, "m", 1.0)])
def test_insunits_scale_the_drawing(new_doc, load, code, name, metres):
    doc = new_doc(units=code)
    size = 100.0
    _square(doc.modelspace(), 0, "WALLS", size=size)
    layout = load(doc)
    assert layout.units == name
    assert layout.bounds == pytest.approx((0, 0, size * metres, size * metres))


def test_units_argument_overrides_insunits(new_doc, load):
    doc = new_doc(units=4)
    _square(doc.modelspace(), 0, "WALLS", size=300)
    layout = load(doc, units="cm")
    assert layout.units == "cm"
    assert layout.bounds == pytest.approx((0, 0, 3, 3))


def test_unitless_drawing_asks_for_units_and_shows_the_extent(new_doc, load):
    doc = new_doc(units=0)
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (4524, 0), (4524, 4048), (0, 4048)], close=True, dxfattribs={"layer": "WALLS"})
    with pytest.raises(CadImportError, match=r"no units \(\$INSUNITS=0\), extent 4524 x 4048 drawing units; "
                                             r"pass --units"):
        load(doc)
    assert load(doc, units="cm").bounds == pytest.approx((0, 0, 45.24, 40.48))


def test_bad_unit_name_is_rejected_naming_the_parameter(new_doc, load):
    doc = new_doc()
    _square(doc.modelspace(), 0, "WALLS")
    with pytest.raises(CadImportError, match="units: unknown unit 'furlong'"):
        load(doc, units="furlong")


def test_unassigned_obstacle_takes_a_hidden_probe_or_dock_layer_as_an_obstacle_as_it_reports(new_doc, load):
    doc = new_doc()
    doc.layers.add("PROBES").off()
    _square(doc.modelspace(), 0, "WALLS")
    _square(doc.modelspace(), 5, "PROBES", size=2.0)
    layout = load(doc, unassigned="obstacle")
    assert layout.layers["PROBES"].role is LayerRole.OBSTACLE
    assert_same_area(layout.obstacles, shapely.union_all([box(0, 0, 1, 1), box(5, 0, 7, 2)]), tolerance=1e-9)
    assert any("PROBES" in r for r in layout.integrity.repairs)
