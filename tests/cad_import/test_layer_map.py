"""The layer map file: written from read_layers, read back to the same roles and kinds, applied by load_layout
(map over name patterns, explicit options over the map), found beside the drawing, and bad files named."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from cad_import import (
    LAYER_MAP_NAME,
    CadImportError,
    InputIntegrityError,
    LayerMap,
    LayerMapEntry,
    LayerRole,
    ObstacleKind,
    find_layer_map,
    load_layout,
    read_layer_map,
    read_layers,
    write_layer_map,
)

from cad_import.layer_map import layer_map_for

WAREHOUSE = Path(__file__).resolve().parents[2] / "warehouse_cad" / "warehouse.dxf"


@pytest.fixture
def regale(tmp_path) -> Path:
    """The reference warehouse with its SHELVES layer renamed REGALE (no default pattern matches)."""
    path = tmp_path / "regale.dxf"
    path.write_text(re.sub(r"(?m)^SHELVES$", "REGALE", WAREHOUSE.read_text()))
    return path


def test_write_then_read_gives_every_layer_with_its_role_and_kind(tmp_path):
    found = read_layers(WAREHOUSE)
    target = write_layer_map(found, tmp_path / "layers.toml")
    assert target == tmp_path / "layers.toml"
    assert [p.name for p in tmp_path.iterdir()] == ["layers.toml"]  # no temporary file left
    text = target.read_text()
    assert text.startswith("# Firetwin layer map: ")
    assert '[layers."SHELVES"]\nrole = "obstacle"\nkind = "shelf"\n' in text
    back = read_layer_map(target)
    assert back.source == str(target)
    assert set(back.entries) == set(found.layers)
    for name, info in found.layers.items():
        entry = back.entries[name]
        assert entry.role is info.role
        assert entry.kind == (info.kind if info.role is LayerRole.OBSTACLE else None)


def test_a_layer_name_with_quotes_and_control_characters_round_trips(tmp_path):
    from cad_import import DrawingLayers, LayerInfo

    name = 'Odd "layer" \\ \x1b[31m\x7f'
    layers = DrawingLayers({name: LayerInfo(name, LayerRole.OBSTACLE, {"LINE": 1}, "test", ObstacleKind.WALL)},
                           "m", ())
    back = read_layer_map(write_layer_map(layers, tmp_path / "odd.toml"))
    assert back.entries == {name: LayerMapEntry(LayerRole.OBSTACLE, ObstacleKind.WALL)}


def test_the_map_decides_an_unknown_layer_and_its_kind(regale, tmp_path):
    with pytest.raises(InputIntegrityError, match="'REGALE'"):
        load_layout(regale)
    found = read_layers(regale)
    assert found.layers["REGALE"].role is LayerRole.UNASSIGNED
    path = write_layer_map(found, tmp_path / "map.toml")
    text = path.read_text()
    assert '[layers."REGALE"]\nrole = "unassigned"\n' in text
    path.write_text(text.replace('[layers."REGALE"]\nrole = "unassigned"\n',
                                 '[layers."REGALE"]\nrole = "obstacle"\nkind = "shelf"\n'))
    reference = load_layout(WAREHOUSE)
    for layer_map in (path, read_layer_map(path)):  # a path or a LayerMap
        layout = load_layout(regale, layer_map=layer_map)
        assert layout.obstacles.area == pytest.approx(reference.obstacles.area, rel=1e-9)
        assert layout.layers["REGALE"].role is LayerRole.OBSTACLE
        assert layout.layers["REGALE"].kind is ObstacleKind.SHELF
        assert layout.layers["REGALE"].reason == f"layer map {path}"
        assert layout.integrity.clean
    assert read_layers(regale, layer_map=path).layers["REGALE"].kind is ObstacleKind.SHELF


def test_map_entries_win_over_name_patterns_and_explicit_options_over_the_map(tmp_path):
    mapping = LayerMap({"walls": LayerMapEntry(LayerRole.IGNORED), "DOORS": LayerMapEntry(LayerRole.OBSTACLE,
                                                                                           ObstacleKind.WALL)})
    layout = load_layout(WAREHOUSE, layer_map=mapping)  # names match case-insensitively
    assert layout.layers["WALLS"].role is LayerRole.IGNORED
    assert layout.layers["DOORS"].role is LayerRole.OBSTACLE and layout.layers["DOORS"].kind is ObstacleKind.WALL
    explicit = load_layout(WAREHOUSE, layer_map=mapping, ignore_layers=["DOORS"])
    assert explicit.layers["DOORS"].role is LayerRole.IGNORED
    assert explicit.layers["WALLS"].role is LayerRole.IGNORED
    chosen = load_layout(WAREHOUSE, layer_map=mapping, obstacle_layers=["WALLS", "SHELVES"])
    assert chosen.layers["WALLS"].role is LayerRole.OBSTACLE  # obstacle_layers replaces the map's obstacles
    assert chosen.layers["DOORS"].role is LayerRole.IGNORED  # default pattern *DOOR*
    assert chosen.layers["COLUMNS"].role is LayerRole.UNASSIGNED


def test_find_layer_map_takes_the_drawings_own_map_and_a_folder_map_only_when_it_names_the_drawing(tmp_path):
    drawing = tmp_path / "plan.dxf"
    drawing.write_bytes(WAREHOUSE.read_bytes())
    assert find_layer_map(drawing) is None
    shared = tmp_path / LAYER_MAP_NAME
    shared.write_text('[layers."WALLS"]\nrole = "obstacle"\n')  # an older folder-wide map: names no drawing
    assert find_layer_map(drawing) is None
    path, said = layer_map_for(drawing)
    assert path is None and "not using" in said and "it names no drawing" in said and "--layer-map" in said
    shared.write_text('[drawing]\nfile = "other.dxf"\n[layers."WALLS"]\nrole = "obstacle"\n')
    assert find_layer_map(drawing) is None and "it is for other.dxf" in layer_map_for(drawing)[1]
    shared.write_text('[drawing]\nfile = "PLAN.dxf"\n[layers."WALLS"]\nrole = "obstacle"\n')
    assert find_layer_map(drawing) == shared.resolve()
    own = tmp_path / "plan.firetwin.toml"
    own.write_text('[drawing]\nfile = "plan.dxf"\nunits = "cm"\n[layers."WALLS"]\nrole = "obstacle"\n')
    assert find_layer_map(drawing) == own
    assert read_layer_map(find_layer_map(drawing)).entries["WALLS"].role is LayerRole.OBSTACLE
    other = tmp_path / "other.dxf"
    other.write_bytes(WAREHOUSE.read_bytes())
    assert find_layer_map(other) is None  # plan.firetwin.toml is never applied to another drawing


def test_the_written_map_stores_drawing_and_units_and_the_map_units_win_over_insunits(tmp_path):
    found = read_layers(WAREHOUSE)
    target = write_layer_map(found, tmp_path / "warehouse.firetwin.toml")
    back = read_layer_map(target)
    assert back.drawing == "warehouse.dxf" and back.units == "cm"
    text = target.read_text().replace('units = "cm"', 'units = "mm"')
    target.write_text(text)
    layout = load_layout(WAREHOUSE, layer_map=target)
    assert layout.units == "mm"
    assert layout.bounds[2] == pytest.approx(load_layout(WAREHOUSE).bounds[2] / 10, rel=1e-6)
    assert load_layout(WAREHOUSE, layer_map=target, units="cm").units == "cm"  # the caller wins over the map


def test_map_docks_and_probes_are_added_and_a_clash_is_named(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[docks."HOME"]\nx = 1.0\ny = 2.0\nheading_deg = 90\n[probes."X-1"]\nx = 3\ny = 4\n')
    layout = load_layout(WAREHOUSE, layer_map=path)
    assert layout.docks["HOME"] == pytest.approx((1.0, 2.0, 1.5707963))
    assert layout.probes["X-1"] == (3.0, 4.0) and len(layout.probes) == 43
    taken = next(iter(load_layout(WAREHOUSE).probes))
    path.write_text(f'[probes."{taken}"]\nx = 3\ny = 4\n')
    with pytest.raises(CadImportError, match=f"probe {taken} is also in the drawing"):
        load_layout(WAREHOUSE, layer_map=path)


def test_a_map_that_ignores_a_layer_with_geometry_is_listed_as_a_repair(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[layers."COLUMNS"]\nrole = "ignored"\n[layers."DOORS"]\nrole = "ignored"\n')
    layout = load_layout(WAREHOUSE, layer_map=path)
    (repair,) = layout.integrity.repairs
    assert repair.startswith("input repaired: the layer map ") and "'COLUMNS' (" in repair
    assert "DOORS" not in repair  # the name pattern leaves doors out with or without the map


def test_closed_outline_makes_closed_shapes_walls_not_solid_blocks(tmp_path):
    import ezdxf

    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_lwpolyline([(0, 0), (40, 0), (40, 30), (0, 30)], close=True, dxfattribs={"layer": "HALL"})
    drawing = tmp_path / "hall.dxf"
    doc.saveas(drawing)
    path = tmp_path / "m.toml"
    path.write_text('[layers."HALL"]\nrole = "obstacle"\n')
    assert load_layout(drawing, layer_map=path).obstacles.area == pytest.approx(1200, rel=0.01)
    path.write_text('[layers."HALL"]\nrole = "obstacle"\nkind = "wall"\nclosed = "outline"\n')
    layout = load_layout(drawing, layer_map=path, line_width_m=0.2)
    assert layout.obstacles.area == pytest.approx(140 * 0.2, rel=0.02)  # a wall along the outline
    assert layout.layers["HALL"].kind is ObstacleKind.WALL


@pytest.mark.parametrize(("text", "match"), [
    ("not toml [", r"not a valid TOML layer map"),
    ('[layers."A"]\nrole = "shelf"\n', r'layers\."A": role = \'shelf\' is not one of obstacle, probe, dock'),
    ('[layers."A"]\nrole = "probe"\nkind = "wall"\n', r'layers\."A": kind is only for obstacle layers'),
    ('[layers."A"]\nrole = "obstacle"\nkind = "tree"\n', r'layers\."A": kind = \'tree\' is not one of wall'),
    ('[layers."A"]\nkind = "wall"\n', r'layers\."A": role is missing'),
    ('[layers."A"]\nrole = "obstacle"\nheight = 3\n', r"layers\.\"A\": unknown key 'height'"),
    ('[layers."A"]\nrole = "obstacle"\nclosed = "hollow"\n', r"closed = 'hollow' is not one of solid, outline"),
    ('[drawing]\nunits = "furlong"\n', r"drawing\.units: unknown unit"),
    ('[probes."P"]\nx = 1\n', r'probes\."P": y must be a finite number'),
    ('[docks."D"]\nx = 1\ny = 2\nz = 3\n', r"docks\.\"D\": unknown key 'z'"),
    ('[layer."A"]\nrole = "obstacle"\n', r"unknown key 'layer'"),
    ('[layers."A"]\nrole = 1\n', r'layers\."A": role must be a string'),
    ('[layers."A"]\nrole = "obstacle"\n[layers."a"]\nrole = "ignored"\n', r'layers\."a": the layer is listed twice'),
])
def test_a_bad_layer_map_is_a_one_line_error_naming_file_and_key(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(CadImportError, match=match) as info:
        read_layer_map(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)
    with pytest.raises(CadImportError, match=match):
        load_layout(WAREHOUSE, layer_map=path)


def test_a_missing_layer_map_is_named(tmp_path):
    with pytest.raises(CadImportError, match=r"nope\.toml: no such layer map file"):
        read_layer_map(tmp_path / "nope.toml")
    with pytest.raises(CadImportError, match=r"the layer map cannot be written"):
        write_layer_map(read_layers(WAREHOUSE), tmp_path / "no" / "such" / "dir" / "m.toml")


def test_a_map_for_another_drawing_passed_explicitly_is_used_with_a_warning(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[drawing]\nfile = "other.dxf"\n[layers."WALLS"]\nrole = "obstacle"\n')
    layout = load_layout(WAREHOUSE, layer_map=path)
    assert any("was written for other.dxf, not warehouse.dxf" in w for w in layout.warnings)
