"""Proposals for foreign drawings: roles from layer names in seven languages and from the geometry, units from
$INSUNITS or the extent, a start and a probe grid on the free floor; nothing left out silently."""
from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest
from shapely.geometry import Point

from cad_import import LayerRole, ObstacleKind, load_layout
from cad_import.propose import guess_units, propose, role_from_name

WALL, SHELF, COLUMN = ObstacleKind.WALL, ObstacleKind.SHELF, ObstacleKind.COLUMN
IGNORED = LayerRole.IGNORED


@pytest.mark.parametrize(("name", "role", "kind"), [
    # walls
    ("A-WALL", LayerRole.OBSTACLE, WALL), ("Wände", LayerRole.OBSTACLE, WALL), ("MURS", LayerRole.OBSTACLE, WALL),
    ("Paredes", LayerRole.OBSTACLE, WALL), ("Pareti", LayerRole.OBSTACLE, WALL), ("muur", LayerRole.OBSTACLE, WALL),
    ("qiang", LayerRole.OBSTACLE, WALL), ("墙体", LayerRole.OBSTACLE, WALL),
    # shelves and racks
    ("Lagerregal", LayerRole.OBSTACLE, SHELF), ("Rayonnage", LayerRole.OBSTACLE, SHELF),
    ("Estanterías", LayerRole.OBSTACLE, SHELF), ("Scaffalature", LayerRole.OBSTACLE, SHELF),
    ("Stellingen", LayerRole.OBSTACLE, SHELF), ("huojia", LayerRole.OBSTACLE, SHELF), ("货架", LayerRole.OBSTACLE, SHELF),
    ("PALLET_RACKS", LayerRole.OBSTACLE, SHELF),
    # columns
    ("Stützen", LayerRole.OBSTACLE, COLUMN), ("Poteaux", LayerRole.OBSTACLE, COLUMN),
    ("Pilares", LayerRole.OBSTACLE, COLUMN), ("Colonne", LayerRole.OBSTACLE, COLUMN),
    ("Kolommen", LayerRole.OBSTACLE, COLUMN), ("柱子", LayerRole.OBSTACLE, COLUMN),
    # doors, text, dimensions: left out
    ("Türen", IGNORED, None), ("Portes", IGNORED, None), ("Puertas", IGNORED, None), ("Deuren", IGNORED, None),
    ("门", IGNORED, None), ("Beschriftung", IGNORED, None), ("Texte", IGNORED, None), ("Testo", IGNORED, None),
    ("文字", IGNORED, None), ("Bemaßung", IGNORED, None), ("Cotation", IGNORED, None), ("Acotación", IGNORED, None),
    ("Quote", IGNORED, None), ("Maatvoering", IGNORED, None), ("尺寸标注", IGNORED, None), ("WALL-DIM", IGNORED, None),
    # probes and docks
    ("Brandmelder", LayerRole.PROBE, None), ("Détecteurs", LayerRole.PROBE, None), ("探测器", LayerRole.PROBE, None),
    ("Ladestation", LayerRole.DOCK, None), ("充电桩", LayerRole.DOCK, None),
])
def test_layer_names_in_several_languages(name, role, kind):
    found = role_from_name(name)
    assert found is not None, name
    assert found[0] is role and found[1] is kind, (name, found)
    assert found[2].startswith("the name says ")


@pytest.mark.parametrize("name", ["Pocket", "Through Hole", "0", "MENU", "TORQUE", "boxes", "Tormenta"])
def test_words_inside_other_words_do_not_match(name):
    assert role_from_name(name) is None


def test_units_from_insunits_unless_implausible_then_from_the_extent():
    assert guess_units("cm", 4524.0).units == "cm" and not guess_units("cm", 4524.0).guessed
    assert guess_units(None, 60_000.0).units == "mm"  # 60 m in mm, 600 m in cm, 60 km in m
    assert guess_units(None, 140.0).units == "m"
    inch = guess_units("in", 19.0)  # an ArchiCAD part in inches: 0.48 m is not a building
    assert inch.units == "m" and "$INSUNITS says in" in inch.reason and inch.guessed
    assert guess_units(None, None).units == "m"


def _block(doc, name, points, *, attdef=False):
    block = doc.blocks.new(name)
    block.add_lwpolyline(points, close=True)
    if attdef:
        block.add_attdef("ADDRESS", (0, 0))
    return block


@pytest.fixture
def foreign(tmp_path) -> Path:
    """A 60 x 40 m hall in millimetres without $INSUNITS, named in German: outline, racks as blocks, detectors
    with addresses, a dimension layer with lines, no dock."""
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 0
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (60_000, 0), (60_000, 40_000), (0, 40_000)], close=True,
                       dxfattribs={"layer": "Umriss"})
    _block(doc, "R1", [(0, 0), (1_000, 0), (1_000, 20_000), (0, 20_000)])
    for i in range(6):
        msp.add_blockref("R1", (10_000 + i * 6_000, 10_000), dxfattribs={"layer": "Lager"})
    _block(doc, "SYM", [(-100, -100), (100, -100), (100, 100), (-100, 100)], attdef=True)
    for i, x in enumerate((5_000, 30_000, 55_000)):
        ref = msp.add_blockref("SYM", (x, 35_000), dxfattribs={"layer": "Symbole"})
        ref.add_attrib("ADDRESS", f"M-{i + 1}", (x, 35_000))
    msp.add_line((0, -2_000), (60_000, -2_000), dxfattribs={"layer": "Bemaßung"})
    msp.add_text("Halle 3", dxfattribs={"layer": "Schrift", "insert": (1_000, 1_000)})
    path = tmp_path / "halle.dxf"
    doc.saveas(path)
    return path


def test_a_foreign_drawing_gets_units_roles_and_a_start(foreign):
    proposal = propose(foreign, clearance_m=0.75)
    assert proposal.units.units == "mm" and proposal.units.guessed
    roles = {name: (p.role, p.kind, p.closed_outline) for name, p in proposal.layers.items()}
    assert roles["Umriss"] == (LayerRole.OBSTACLE, WALL, True)  # the outline: walls, the inside is floor
    assert roles["Lager"][:2] == (LayerRole.OBSTACLE, SHELF)  # a block placed 6 times with a closed shape
    assert roles["Symbole"][0] is LayerRole.PROBE  # block references with address attributes
    assert roles["Bemaßung"][0] is IGNORED and roles["Schrift"][0] is IGNORED
    assert set(proposal.layers) == {"Umriss", "Lager", "Symbole", "Bemaßung", "Schrift"}  # every layer listed
    assert proposal.unassigned == ()
    layout = proposal.layout
    assert layout is not None and sorted(layout.probes) == ["M-1", "M-2", "M-3"]
    assert layout.obstacles.area < 0.5 * 60 * 40  # not one solid block: the hall's inside is floor
    assert proposal.markers.probes == ()  # the drawing has its probes
    name, x, y, _heading = proposal.markers.dock
    assert name == "START" and layout.obstacles.distance(Point(x, y)) >= 0.75 - 1e-6
    assert 0 < x < 60 and 0 < y < 40


def test_the_written_proposal_imports_the_same_and_lists_the_left_out_dimension_lines(foreign, tmp_path):
    from firetwin.commands.setup import setup_text

    proposal = propose(foreign, clearance_m=0.75)
    target = foreign.with_name("halle.firetwin.toml")
    target.write_text(setup_text(proposal, foreign))
    layout = load_layout(foreign, layer_map=target)
    assert layout.units == "mm" and "START" in layout.docks and len(layout.probes) == 3
    assert layout.obstacles.area == pytest.approx(proposal.layout.obstacles.area, rel=1e-9)
    (repair,) = layout.integrity.repairs  # the map leaves out a layer with geometry: said, not silent
    assert "'Bemaßung' (1 LINE)" in repair
    text = target.read_text()
    assert "# guess: obstacle (shelf), because block 'R1' placed 6 times with closed shapes" in text
    assert 'closed = "outline"' in text and "# guess: no $INSUNITS" in text


def test_a_probe_grid_covers_the_free_floor_at_the_spacing_asked(foreign, tmp_path):
    doc = ezdxf.readfile(foreign)
    for ref in doc.modelspace().query('INSERT[layer=="Symbole"]'):
        ref.destroy()
    path = tmp_path / "no_probes.dxf"
    doc.saveas(path)
    proposal = propose(path, clearance_m=0.75, probe_spacing_m=10.0)
    probes = proposal.markers.probes
    assert 20 <= len(probes) <= 24  # 6 x 4 squares of 10 m, a few taken by racks
    assert [p[0] for p in probes[:2]] == ["P-001", "P-002"]
    obstacles = proposal.layout.obstacles
    assert all(obstacles.distance(Point(x, y)) >= 0.75 - 1e-6 for _, x, y in probes)
    assert all(0 < x < 60 and 0 < y < 40 for _, x, y in probes)
    coarse = propose(path, clearance_m=0.75, probe_spacing_m=20.0).markers.probes
    assert len(coarse) < len(probes)


def test_a_block_with_a_heading_is_a_dock(tmp_path):
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (30, 0), (30, 20), (0, 20)], close=True, dxfattribs={"layer": "Hall"})
    _block(doc, "HOME_BASE", [(0, -0.3), (0.8, 0), (0, 0.3)])
    msp.add_blockref("HOME_BASE", (5, 5), dxfattribs={"layer": "Robot", "rotation": 90})
    block = doc.blocks.new("ARROW")
    block.add_line((0, 0), (1, 0))
    block.add_attdef("HEADING", (0, 0))
    ref = msp.add_blockref("ARROW", (8, 5), dxfattribs={"layer": "Misc"})
    ref.add_attrib("HEADING", "90", (8, 5))
    path = tmp_path / "dock.dxf"
    doc.saveas(path)
    proposal = propose(path, clearance_m=0.75)
    assert proposal.layers["Misc"].role is LayerRole.DOCK  # a block with a heading attribute
    assert proposal.layers["Hall"].closed_outline
    assert proposal.layout is not None and set(proposal.layout.docks) == {"90"}
    assert proposal.markers.dock is None and proposal.markers.probes  # no start guessed over the drawing's dock


def test_the_reference_warehouse_gets_the_roles_it_has_and_the_same_layout():
    from cad_import import read_layers

    warehouse = Path(__file__).resolve().parents[2] / "warehouse_cad" / "warehouse.dxf"
    proposal = propose(warehouse, clearance_m=0.75)
    assert proposal.units.units == "cm" and not proposal.units.guessed
    found = read_layers(warehouse)
    assert {n: p.role for n, p in proposal.layers.items()} == {n: i.role for n, i in found.layers.items()}
    assert not any(p.closed_outline for p in proposal.layers.values())  # the wall band is not an outline
    assert proposal.markers.dock is None and proposal.markers.probes == ()  # it has its dock and 42 probes
    reference = load_layout(warehouse)
    assert proposal.layout.obstacles.area == pytest.approx(reference.obstacles.area, rel=1e-9)
    assert dict(proposal.layout.probes) == dict(reference.probes)


def test_a_hidden_rack_layer_is_proposed_as_racks_not_left_out(foreign, tmp_path):
    """The rack layer switched off in the CAD view: setup proposes it by its name and geometry, as if visible (it
    proposed every frozen or off layer as ignored, and its map then dropped the racks the import keeps)."""
    doc = ezdxf.readfile(foreign)
    (doc.layers.get("Lager") if doc.layers.has_entry("Lager") else doc.layers.add("Lager")).off()
    hidden = tmp_path / "hidden.dxf"
    doc.saveas(hidden)
    proposal = propose(hidden, clearance_m=0.75)
    lager = proposal.layers["Lager"]
    assert (lager.role, lager.kind) == (LayerRole.OBSTACLE, SHELF) and "frozen or off" in lager.reason
