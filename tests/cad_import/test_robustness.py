"""Hostile values and damaged files: non-finite and absurd coordinates, bad radii, runaway block expansion,
truncated files, application data groups, MINSERT counts below 1, wide polylines, curves never smaller than drawn.

Drawings built in code go through ``load`` (saved as ASCII and as binary DXF, both readings must agree); raw DXF
text is written to a file and read with ``load_layout``. Every loss of geometry must be in ``integrity.damage``
(and stop the import unless ``accept_damaged=True``)."""
from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

import cad_import.converter as converter
from cad_import import CadImportError, InputIntegrityError, load_layout
from cad_import.geometry import arc_segments
from tests.cad_import._helpers import assert_same_area

WALL = box(0, 0, 10, 10).difference(box(0.2, 0.2, 9.8, 9.8))


def _walled(new_doc):
    doc = new_doc()
    doc.modelspace().add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True, dxfattribs={"layer": "WALLS"})
    doc.modelspace().add_lwpolyline([(0.2, 0.2), (9.8, 0.2), (9.8, 9.8), (0.2, 9.8)], close=True,
                                    dxfattribs={"layer": "WALLS"})
    return doc


def _both(path: Path, monkeypatch, **kwargs):
    """``path`` read with ``load_layout`` (ezdxf is the one reader)."""
    return load_layout(path, **kwargs)


def _text(doc) -> str:
    import io

    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue()


# ---- 1. non-finite and absurd coordinates ---------------------------------------------------------------------
@pytest.mark.parametrize("bad", [1e300, float("nan"), float("inf")])
@pytest.mark.parametrize("kind", ["closed LWPOLYLINE", "open LWPOLYLINE", "LINE"])
def test_an_entity_with_non_finite_or_absurd_coordinates_is_dropped_with_a_warning(new_doc, load, kind, bad):
    doc = _walled(new_doc)
    msp = doc.modelspace()
    if kind == "LINE":
        entity = msp.add_line((2, 2), (bad, 3), dxfattribs={"layer": "SHELVES"})
    else:
        entity = msp.add_lwpolyline([(2, 2), (4, 2), (bad, 4), (2, 4)], close=kind.startswith("closed"),
                                    dxfattribs={"layer": "SHELVES"})
    dxftype, handle = entity.dxftype(), entity.dxf.handle
    with pytest.raises(InputIntegrityError) as info:
        load(doc)
    assert f"{dxftype} {handle} on layer SHELVES" in str(info.value) and "--accept-damaged" in str(info.value)
    layout = load(doc, accept_damaged=True)
    assert_same_area(layout.obstacles, WALL, tolerance=1e-9)
    assert layout.bounds == pytest.approx((0, 0, 10, 10))
    assert any(f"{dxftype} {handle}" in d and ("non-finite" in d or "beyond" in d) for d in layout.integrity.damage)
    assert any(r.startswith("input repaired: ") and f"{dxftype} {handle}" in r for r in layout.integrity.repairs)
    assert any(f"{dxftype} {handle}" in w and ("non-finite" in w or "beyond" in w) for w in layout.warnings), \
        layout.warnings


def test_when_every_obstacle_is_absurd_the_error_says_why(new_doc, load):
    doc = new_doc()
    line = doc.modelspace().add_line((1e9, 0), (1e9 + 5, 0), dxfattribs={"layer": "WALLS"})
    with pytest.raises(InputIntegrityError, match=rf"^\S+: 1 entity could not be used and was dropped: LINE "
                                                  rf"{line.dxf.handle} on layer WALLS: coordinates beyond"):
        load(doc)
    with pytest.raises(CadImportError, match=rf"no usable obstacle geometry .*; note: .*LINE {line.dxf.handle}"):
        load(doc, accept_damaged=True)


# ---- 2. closed SPLINE through the fast reader -----------------------------------------------------------------
def test_a_closed_spline_is_a_closed_obstacle_in_both_readers(new_doc, load):
    doc = _walled(new_doc)
    spline = doc.modelspace().add_spline(fit_points=[(3, 3), (5, 3), (5, 5), (3, 5)], dxfattribs={"layer": "COLUMNS"})
    spline.closed = True
    layout = load(doc)
    outline = np.array([tuple(v)[:2] for v in spline.construction_tool().flattening(0.001)])
    expected = Polygon(outline)
    assert expected.area > 3.0  # a real area, not a 5 cm wall
    assert_same_area(layout.obstacles_by_layer["COLUMNS"], expected, tolerance=0.01 * expected.area)


# ---- 3. application-defined 102 groups ------------------------------------------------------------------------
def test_application_data_groups_do_not_move_entities(new_doc, tmp_path, monkeypatch):
    doc = _walled(new_doc)
    circle = doc.modelspace().add_circle((5, 5), 1, dxfattribs={"layer": "COLUMNS"})
    poly = doc.modelspace().add_lwpolyline([(2, 2), (3, 2), (3, 3), (2, 3)], close=True,
                                           dxfattribs={"layer": "SHELVES"})
    group = "102\n{MYAPP\n10\n99\n20\n99\n30\n0\n102\n}\n"
    text = _text(doc)
    for handle in (circle.dxf.handle, poly.dxf.handle):
        marker = f"\n  5\n{handle}\n"
        assert text.count(marker) == 1
        text = text.replace(marker, marker + group)
    path = tmp_path / "appdata.dxf"
    path.write_text(text)
    layout = _both(path, monkeypatch)
    assert_same_area(layout.obstacles_by_layer["SHELVES"], box(2, 2, 3, 3), tolerance=1e-9)
    assert layout.obstacles_by_layer["COLUMNS"].covers(Point(5, 5).buffer(0.99))
    assert layout.bounds == pytest.approx((0, 0, 10, 10))


# ---- 4. truncated files ---------------------------------------------------------------------------------------
def _shelves_doc(new_doc, count=40):
    doc = _walled(new_doc)
    for index in range(count):
        x = 1 + (index % 8)
        y = 1 + (index // 8)
        doc.modelspace().add_lwpolyline([(x, y), (x + 0.5, y), (x + 0.5, y + 0.5), (x, y + 0.5)], close=True,
                                        dxfattribs={"layer": "SHELVES"})
    return doc


def test_a_file_cut_inside_entities_keeps_what_was_read_and_says_so(new_doc, tmp_path):
    text = _text(_shelves_doc(new_doc))
    start = text.index("ENTITIES")
    end = text.index("ENDSEC", start)
    path = tmp_path / "cut.dxf"
    cut = text[: start + (end - start) * 3 // 4 + 7]  # inside a tag, three quarters through ENTITIES
    path.write_text(cut)
    lines = len(cut.splitlines())
    with pytest.raises(InputIntegrityError, match=rf"^{path}: the file is truncated after line {lines} \(no EOF\)"):
        load_layout(path)
    layout = load_layout(path, accept_damaged=True)
    assert layout.integrity.damage[0].startswith(f"the file is truncated after line {lines} (no EOF)")
    assert layout.integrity.repairs[0].startswith("input repaired: ")
    assert layout.obstacles.covers(WALL.buffer(-1e-6))  # the walls come first and survive
    assert 0 < len(layout.obstacles_by_layer["SHELVES"].geoms) < 40


def test_a_file_cut_before_its_entities_says_it_is_damaged(new_doc, tmp_path):
    text = _text(_shelves_doc(new_doc))
    path = tmp_path / "cut.dxf"
    path.write_text(text[: text.index("ENTITIES") - 40])
    with pytest.raises(InputIntegrityError, match=rf"^{path}: the file is truncated after line \d+ \(no EOF\)"):
        load_layout(path)
    with pytest.raises(CadImportError, match=rf"^{path}: the file is truncated after line \d+ \(no EOF\).*; because "
                                             rf"of that: no usable obstacle geometry"):
        load_layout(path, accept_damaged=True)


# ---- 5./6. MINSERT counts and expansion limits ----------------------------------------------------------------
@pytest.mark.parametrize(("rows", "cols"), [(0, 3), (-2, 3), (0, 0)])
def test_minsert_counts_below_one_count_as_one(new_doc, tmp_path, monkeypatch, rows, cols):
    doc = _walled(new_doc)
    block = doc.blocks.new("B")
    block.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    insert = doc.modelspace().add_blockref("B", (1, 1), dxfattribs={"layer": "SHELVES"})
    insert.grid(size=(2, 2), spacing=(2, 2))
    text = _text(doc)
    assert text.count("\n 70\n2\n 71\n2\n") == 1  # ezdxf never writes counts below 1 itself
    path = tmp_path / "minsert.dxf"
    path.write_text(text.replace("\n 70\n2\n 71\n2\n", f"\n 70\n{cols}\n 71\n{rows}\n"))
    layout = _both(path, monkeypatch)
    expected = shapely.union_all([box(1 + 2 * c, 1, 2 + 2 * c, 2) for c in range(max(1, cols))])
    assert_same_area(layout.obstacles_by_layer["SHELVES"], expected, tolerance=1e-9)
    assert any(f"MINSERT {insert.dxf.handle}" in w and "taken as 1" in w for w in layout.warnings)


def test_a_huge_minsert_is_rejected_naming_it(new_doc, load):
    doc = _walled(new_doc)
    doc.blocks.new("B").add_circle((0, 0), 0.1)
    insert = doc.modelspace().add_blockref("B", (1, 1), dxfattribs={"layer": "SHELVES"})
    insert.grid(size=(20000, 20000), spacing=(1, 1))
    with pytest.raises(CadImportError, match=rf"MINSERT {insert.dxf.handle} has 20000 x 20000 = 400000000 copies"):
        load(doc)


def _doubling_tree(doc, depth, spread):
    previous = None
    for level in range(depth):
        block = doc.blocks.new(f"D{level}")
        if previous is None:
            block.add_circle((0, 0), 0.05)
        else:
            block.add_blockref(previous, (0, 0))
            block.add_blockref(previous, (spread * 2 ** level, 0))
        previous = f"D{level}"
    return doc.modelspace().add_blockref(previous, (5, 5), dxfattribs={"layer": "SHELVES"})


def test_coincident_block_copies_count_once(new_doc, load):
    doc = _walled(new_doc)
    _doubling_tree(doc, 13, 0.0)  # 4096 copies of one circle, all at the same place
    layout = load(doc)
    single = load(_single_circle(new_doc))
    assert_same_area(layout.obstacles_by_layer["SHELVES"], single.obstacles_by_layer["SHELVES"], tolerance=1e-12)


def _single_circle(new_doc):
    doc = _walled(new_doc)
    doc.modelspace().add_circle((5, 5), 0.05, dxfattribs={"layer": "SHELVES"})
    return doc


def test_block_expansion_beyond_the_piece_limit_is_rejected(new_doc, load):
    doc = _walled(new_doc)
    _doubling_tree(doc, 11, 0.2)  # 1024 distinct copies
    with pytest.raises(CadImportError, match=r"INSERT [0-9A-F/]+ of block 'D\d+' expands to [\d,]+ pieces, [\d,]+ in "
                                             r"all .*more than the import budget pieces=1,000"):
        load(doc, budgets={"pieces": 1000})


# ---- 7. radii and huge curves ---------------------------------------------------------------------------------
@pytest.mark.parametrize("radius", [1e13, 1e20, float("nan"), float("inf"), -1.0, 0.0])
def test_a_circle_with_an_unusable_radius_is_skipped_naming_it(new_doc, load, radius):
    doc = _walled(new_doc)
    circle = doc.modelspace().add_circle((5, 5), 1.0, dxfattribs={"layer": "COLUMNS"})
    circle.dxf.radius = radius
    arc = doc.modelspace().add_arc((5, 5), 1.0, 0, 90, dxfattribs={"layer": "COLUMNS"})
    arc.dxf.radius = radius
    with pytest.raises(InputIntegrityError, match="2 entities could not be used and were dropped: CIRCLE"):
        load(doc)
    layout = load(doc, accept_damaged=True)
    assert_same_area(layout.obstacles, WALL, tolerance=1e-9)
    for entity in (circle, arc):
        reason = "coordinates beyond" if math.isfinite(radius) and radius > 1e12 else "is not a positive finite length"
        assert any(f"{entity.dxftype()} {entity.dxf.handle} on layer COLUMNS: " in w and reason in w
                   for w in layout.warnings), layout.warnings


def test_arc_segments_is_capped():
    assert arc_segments(1e20, 2 * math.pi, 0.01) == 4096
    assert arc_segments(1e4, 2 * math.pi, 1e-9, max_segments=100) == 100
    with pytest.raises(ValueError):
        arc_segments(float("nan"), 1.0, 0.01)


# ---- 8. probes and docks --------------------------------------------------------------------------------------
def test_non_finite_probes_and_docks_are_dropped_and_far_ones_warned(new_doc, load):
    doc = _walled(new_doc)
    msp = doc.modelspace()
    nan_probe = msp.add_point((float("nan"), 1), dxfattribs={"layer": "PROBES"})
    msp.add_point((2, 2), dxfattribs={"layer": "PROBES"})
    far_probe = msp.add_point((60, 2), dxfattribs={"layer": "PROBES"})
    doc.blocks.new("DOCK").add_point((0, 0))
    bad_dock = msp.add_blockref("DOCK", (3, 3), dxfattribs={"layer": "DOCKS", "xscale": float("nan")})
    with pytest.raises(InputIntegrityError) as info:
        load(doc)
    assert f"POINT {nan_probe.dxf.handle}" in str(info.value) and f"INSERT {bad_dock.dxf.handle}" in str(info.value)
    layout = load(doc, accept_damaged=True)
    assert sorted(layout.probes.values()) == [(2.0, 2.0), (60.0, 2.0)]
    assert layout.docks == {}
    text = " | ".join(layout.warnings)
    assert f"POINT {nan_probe.dxf.handle}" in text
    assert f"INSERT {bad_dock.dxf.handle}" in text and "non-finite" in text
    assert "more than 10 m outside the obstacle bounds" in text and f"({far_probe.dxf.handle})" in text


# ---- 11. layer names keep their spaces ------------------------------------------------------------------------
def test_layer_names_keep_spaces_like_ezdxf(new_doc, tmp_path, monkeypatch):
    doc = _walled(new_doc)
    doc.modelspace().add_lwpolyline([(2, 2), (3, 2), (3, 3), (2, 3)], close=True, dxfattribs={"layer": "SHELFXX"})
    path = tmp_path / "spaces.dxf"
    path.write_text(_text(doc).replace("\nSHELFXX\n", "\n SHELF  space \n"))
    layout = _both(path, monkeypatch, obstacle_layers=["WALLS", "*SHELF*"])
    assert " SHELF  space " in layout.layers
    assert_same_area(layout.obstacles_by_layer[" SHELF  space "], box(2, 2, 3, 3), tolerance=1e-9)


# ---- 14. constant width and curves that are never smaller than drawn ------------------------------------------
def test_an_open_polyline_with_constant_width_is_that_wide(new_doc, load):
    doc = _walled(new_doc)
    doc.modelspace().add_lwpolyline([(2, 5), (8, 5)], dxfattribs={"layer": "SHELVES", "const_width": 0.5})
    layout = load(doc)
    expected = LineString([(2, 5), (8, 5)]).buffer(0.25, cap_style="square", join_style="mitre")
    assert_same_area(layout.obstacles_by_layer["SHELVES"], expected, tolerance=1e-9)


def test_a_closed_polyline_with_constant_width_includes_its_outline(new_doc, load):
    doc = _walled(new_doc)
    square = [(3, 3), (5, 3), (5, 5), (3, 5)]
    doc.modelspace().add_lwpolyline(square, close=True, dxfattribs={"layer": "SHELVES", "const_width": 0.2})
    layout = load(doc)
    expected = Polygon(square).union(Polygon(square).exterior.buffer(0.1, join_style="mitre"))
    assert_same_area(layout.obstacles_by_layer["SHELVES"], expected, tolerance=1e-9)


def test_a_flattened_circle_covers_the_drawn_circle(new_doc, load):
    doc = _walled(new_doc)
    doc.modelspace().add_circle((5, 5), 1.0, dxfattribs={"layer": "COLUMNS"})
    layout = load(doc, chord_tolerance_m=0.05)
    angles = np.linspace(0.0, 2 * math.pi, 20001)
    on_circle = shapely.points(5 + np.cos(angles), 5 + np.sin(angles))
    column = layout.obstacles_by_layer["COLUMNS"]
    assert bool(np.all(shapely.covers(column.buffer(1e-9), on_circle)))
    assert column.area <= math.pi * (1.0 + 0.05) ** 2  # still within the chord tolerance


# ---- 15. angles without precision ---------------------------------------------------------------------------
@pytest.mark.parametrize("rotation", [1e300, -1e300, 1e12])
def test_an_insert_rotated_by_an_absurd_angle_is_damage_not_a_random_turn(new_doc, load, rotation):
    doc = _walled(new_doc)
    doc.blocks.new("B").add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True)
    shelf = doc.modelspace().add_blockref("B", (3, 3), dxfattribs={"layer": "SHELVES", "rotation": rotation})
    probe = doc.modelspace().add_blockref("B", (5, 5), dxfattribs={"layer": "PROBES", "rotation": rotation})
    with pytest.raises(InputIntegrityError) as info:
        load(doc)
    assert f"INSERT {shelf.dxf.handle} on layer SHELVES" in str(info.value)
    assert f"INSERT {probe.dxf.handle} on layer PROBES" in str(info.value)
    layout = load(doc, accept_damaged=True)
    assert_same_area(layout.obstacles, WALL, tolerance=1e-9)
    assert layout.probes == {}
