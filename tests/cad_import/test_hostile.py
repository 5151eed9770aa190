"""Hostile drawings (issue 17): no wall vanishes, no obstacle shrinks, no input eats the machine.

Each class is built in code and small; the budgets are tested by lowering them through ``budgets=`` (the default
budgets are exercised by inputs that would need gigabytes only when they are not refused before the work).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

from cad_import import BUDGETS_ENV, CadImportError, ImportBudgets, LayerRole, load_image, load_layout, read_layers
from cad_import.dxf_reader import fold_repeats
from cad_import.roles import RoleRules

WALL = {"layer": "WALLS"}


def _walled(new_doc):
    doc = new_doc()
    doc.modelspace().add_line((0, 0), (10, 0), dxfattribs=WALL)
    return doc


# ---- 1. layer names: a role pattern wins over an ignore pattern ------------------------------------------------
@pytest.mark.parametrize("name, role, over", [
    ("INDOOR-WALLS", LayerRole.OBSTACLE, False), ("TEXTILE-RACKS", LayerRole.OBSTACLE, False),
    ("DOOR-DETECTORS", LayerRole.PROBE, True), ("DOORS", LayerRole.IGNORED, False),
    ("WALL-TEXT", LayerRole.OBSTACLE, True), ("A-DOOR-SWING", LayerRole.IGNORED, False),
    ("TEXT_NOTES", LayerRole.IGNORED, False), ("DIMENSIONS", LayerRole.IGNORED, False),
    # an ignore word is a whole word of the name: shelves on these layers are not dropped (unassigned: decide)
    ("INDOOR-STORAGE", LayerRole.UNASSIGNED, False), ("TEXTILE-STOCK", LayerRole.UNASSIGNED, False),
    ("PALLETS-DIMPLEX", LayerRole.UNASSIGNED, False),
])
def test_a_role_pattern_wins_over_a_default_ignore_word_and_words_are_whole(name, role, over):
    found, reason = RoleRules().role_of(name, frozen=False, off=False)
    assert found is role
    assert ("wins over the ignore word" in reason) is over


def test_a_wall_layer_named_like_a_door_layer_is_imported(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_line((0, 5), (10, 5), dxfattribs={"layer": "INDOOR-WALLS"})
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True,
                                    dxfattribs={"layer": "TEXTILE-RACKS"})
    layout = load(doc)
    assert set(layout.obstacles_by_layer) == {"INDOOR-WALLS", "TEXTILE-RACKS"}
    assert layout.obstacles.intersects(Point(5, 5))
    assert "*WALL*" in layout.layers["INDOOR-WALLS"].reason


def test_an_explicit_ignore_still_wins(new_doc, load):
    doc = _walled(new_doc)
    doc.modelspace().add_line((0, 5), (10, 5), dxfattribs={"layer": "INDOOR-WALLS"})
    layout = load(doc, ignore_layers=["INDOOR-WALLS"])
    assert set(layout.obstacles_by_layer) == {"WALLS"}


# ---- 2. blocks on ignored and off layers -------------------------------------------------------------------------
def _door_block(doc):
    block = doc.blocks.new("DOORWAY")
    block.add_line((0, 0), (0, 4), dxfattribs=WALL)  # the wall beside the door, on its own layer
    block.add_arc((0, 0), 1.0, 0, 90)  # the swing, on layer 0: takes the reference's layer
    return block


@pytest.mark.parametrize("how", ["ignored", "off", "frozen"])
def test_a_walls_entity_inside_a_block_on_a_hidden_layer_is_kept(new_doc, load, how):
    doc = _walled(new_doc)
    _door_block(doc)
    layer = "DOORS"  # ignored by its name, and hidden too (off or frozen)
    if how != "ignored":
        entry = doc.layers.add(layer)
        entry.off() if how == "off" else entry.freeze()
    doc.modelspace().add_blockref("DOORWAY", (5, 2), dxfattribs={"layer": layer})
    layout = load(doc)
    assert layout.obstacles_by_layer["WALLS"].contains(Point(5, 4))  # the wall of the block
    assert not layout.obstacles.intersects(Point(5 + math.cos(0.7), 2 + math.sin(0.7)))  # its layer-0 swing is not
    assert layout.layers[layer].role is LayerRole.IGNORED


# ---- 3. per-vertex widths ----------------------------------------------------------------------------------------
def test_lwpolyline_start_end_widths_are_the_drawn_width(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_lwpolyline([(0, 0, 0.3, 0.3), (10, 0, 0.3, 0.3)], format="xyse", dxfattribs=WALL)
    layout = load(doc)
    assert layout.obstacles.area >= 10 * 0.3
    assert layout.obstacles.contains(box(0, -0.149, 10, 0.149))


def test_lwpolyline_segments_keep_their_own_widths(new_doc, load):
    doc = new_doc()
    # 30 cm from x=0 to 10, then 0 (the default 5 cm line) from 10 to 20, then a 1 m taper from 20 to 30
    doc.modelspace().add_lwpolyline([(0, 0, 0.3, 0.3), (10, 0, 0, 0), (20, 0, 0.2, 1.0), (30, 0, 0, 0)],
                                    format="xyse", dxfattribs=WALL)
    walls = load(doc).obstacles
    assert walls.contains(box(0.1, -0.149, 9.9, 0.149))
    assert not walls.contains(Point(15, 0.1)) and walls.contains(Point(15, 0.024))
    assert walls.contains(box(20.6, -0.49, 29.4, 0.49))  # the taper as its wider end (never smaller)


def test_polyline_2d_vertex_and_default_widths(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    own = msp.add_polyline2d([(0, 0), (10, 0)], dxfattribs=WALL)
    for vertex in own.vertices:
        vertex.dxf.start_width = vertex.dxf.end_width = 0.3
    msp.add_polyline2d([(0, 5), (10, 5)], dxfattribs={"layer": "WALLS", "default_start_width": 0.4,
                                                     "default_end_width": 0.4})
    walls = load(doc).obstacles
    assert walls.contains(box(0, -0.149, 10, 0.149))
    assert walls.contains(box(0, 4.801, 10, 5.199))


def test_a_closed_wide_polyline_keeps_its_area_and_its_outline(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_lwpolyline([(0, 0, 0.3, 0.3), (4, 0, 0.3, 0.3), (4, 4, 0.3, 0.3), (0, 4, 0.3, 0.3)],
                                    format="xyse", close=True, dxfattribs=WALL)
    layout = load(doc)
    assert layout.obstacles.contains(box(-0.149, -0.149, 4.149, 4.149))


# ---- 4. curves never shrink --------------------------------------------------------------------------------------
def _never_smaller(actual, expected, *, excess):
    """``actual`` covers ``expected``; it is larger by at most ``excess`` times the outline (m: the chord error)."""
    missing = shapely.difference(expected, actual).area
    assert missing <= 1e-9 * max(1.0, expected.area), f"{missing:.3g} m^2 of the drawn shape is missing"
    assert actual.area <= expected.area + excess * expected.length, (actual.area, expected.area)


@pytest.mark.parametrize("radius", [0.05, 0.3, 2.0, 40.0])
def test_a_bulge_circle_is_never_smaller_than_drawn(new_doc, load, radius):
    doc = new_doc()
    doc.modelspace().add_lwpolyline([(-radius, 0, 0, 0, 1), (radius, 0, 0, 0, 1)], format="xyseb", close=True,
                                    dxfattribs=WALL)
    layout = load(doc)
    # ezdxf's cubic Bezier arcs lie up to 2.7e-4 radius outside the circle: more, never less
    _never_smaller(layout.obstacles, Point(0, 0).buffer(radius, quad_segs=4096), excess=0.004 + 3e-4 * radius)


def test_a_concave_bulge_never_shrinks_the_polygon(new_doc, load):
    doc = new_doc()
    # a 4 x 2 rectangle whose right side bulges inward (clockwise half circle from (4,0) to (4,2))
    doc.modelspace().add_lwpolyline([(0, 0, 0, 0, 0), (4, 0, 0, 0, -1), (4, 2, 0, 0, 0), (0, 2, 0, 0, 0)],
                                    format="xyseb", close=True, dxfattribs=WALL)
    expected = box(0, 0, 4, 2).difference(Point(4, 1).buffer(1, quad_segs=4096))
    _never_smaller(load(doc).obstacles, expected, excess=0.004)


def test_a_closed_ellipse_and_a_scaled_block_curve_are_never_smaller(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_ellipse((0, 0), major_axis=(3, 0), ratio=0.4, dxfattribs=WALL)
    block = doc.blocks.new("DISC")
    block.add_lwpolyline([(-1, 0, 0, 0, 1), (1, 0, 0, 0, 1)], format="xyseb", close=True)
    msp.add_blockref("DISC", (20, 0), dxfattribs={"layer": "COLUMNS", "xscale": 5, "yscale": 5})
    layout = load(doc)
    ellipse = shapely.affinity.scale(Point(0, 0).buffer(1, quad_segs=4096), 3, 1.2)
    _never_smaller(layout.obstacles_by_layer["WALLS"], ellipse, excess=0.004)
    _never_smaller(layout.obstacles_by_layer["COLUMNS"], Point(20, 0).buffer(5, quad_segs=4096), excess=0.004)


def test_hatch_arc_and_ellipse_edges_are_never_smaller(new_doc, load):
    doc = new_doc()
    hatch = doc.modelspace().add_hatch(dxfattribs={"layer": "NOGO"})
    edges = hatch.paths.add_edge_path(flags=1)
    edges.add_line((-1, 0), (1, 0))
    edges.add_arc((0, 0), 1.0, 0, 180, ccw=True)
    hatch2 = doc.modelspace().add_hatch(dxfattribs={"layer": "NOGO"})
    edges2 = hatch2.paths.add_edge_path(flags=1)
    edges2.add_ellipse((10, 0), major_axis=(2, 0), ratio=0.5, start_angle=0, end_angle=360, ccw=True)
    layout = load(doc)
    half_disk = Point(0, 0).buffer(1, quad_segs=4096).intersection(box(-1, 0, 1, 1))
    ellipse = shapely.affinity.scale(Point(10, 0).buffer(1, quad_segs=4096), 2, 1)
    _never_smaller(layout.obstacles, half_disk.union(ellipse), excess=0.004)


def test_an_arc_and_a_spline_wall_are_never_narrower_than_drawn(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_arc((0, 0), 3.0, 10, 170, dxfattribs=WALL)
    msp.add_open_spline([(10, 0), (11, 2), (12, 0)], degree=2, dxfattribs=WALL)
    layout = load(doc, line_width_m=0.1)
    angles = np.radians(np.linspace(10, 170, 4001))
    arc = LineString(np.column_stack((3 * np.cos(angles), 3 * np.sin(angles)))).buffer(0.05, cap_style="flat")
    t = np.linspace(0.0, 1.0, 4001)[:, None]
    curve = (1 - t) ** 2 * np.array([10, 0]) + 2 * t * (1 - t) * np.array([11, 2]) + t**2 * np.array([12, 0])
    spline = LineString(curve).buffer(0.05, cap_style="flat")
    _never_smaller(layout.obstacles, arc.union(spline), excess=0.004)


def test_a_self_intersecting_bulged_polygon_is_repaired_not_dropped(new_doc, load):
    doc = new_doc()
    # two inward bulges (top and left) cross near the corner (0, 2): make_valid gives a collection of polygons
    doc.modelspace().add_lwpolyline([(0, 0, 0, 0, 0.2965), (3, 0, 0, 0, 0.4437), (3, 2, 0, 0, -0.6892),
                                     (0, 2, 0, 0, -0.4522)], format="xyseb", close=True, dxfattribs=WALL)
    layout = load(doc)
    assert layout.obstacles.area > 4.5
    assert layout.obstacles.contains(Point(1.5, 0.5)) and layout.obstacles.contains(Point(2.9, 1.5))
    assert any("repaired 1 self-intersecting" in w for w in layout.warnings)
    assert not any("zero-area" in w for w in layout.warnings)


# ---- 5. budgets: refused before the work, naming the budget and how to raise it -----------------------------------
def _nested_circles(doc, levels: int, fan: int = 10) -> None:
    """Block L0 is a 4096-segment circle; L(k) holds ``fan`` copies of L(k-1); modelspace places the top one."""
    doc.blocks.new("L0").add_circle((0, 0), 100.0)
    for level in range(1, levels + 1):
        block = doc.blocks.new(f"L{level}")
        for index in range(fan):
            block.add_blockref(f"L{level - 1}", (index * 0.001, 0))
    doc.modelspace().add_blockref(f"L{levels}", (0, 0), dxfattribs={"layer": "COLUMNS"})


def test_nested_circle_bomb_is_refused_by_the_vertex_budget(new_doc, load):
    doc = _walled(new_doc)
    _nested_circles(doc, 5)  # 10^5 copies of a 4096-segment circle: 4 * 10^8 vertices
    with pytest.raises(CadImportError, match=r"INSERT .* of block 'L\d' .* vertices to [\d,]+ .*more than the import "
                                             r"budget vertices=4,000,000; .*FIRETWIN_IMPORT_BUDGETS=\"vertices=\d+\""):
        load(doc, chord_tolerance_m=1e-6)


def test_a_minsert_of_a_big_polyline_is_refused_before_its_copies_are_made(new_doc, load):
    doc = _walled(new_doc)
    xs = np.linspace(0, 10, 2_000)
    doc.blocks.new("ZIG").add_lwpolyline(np.column_stack((xs, np.sin(xs * 40))).tolist())
    ref = doc.modelspace().add_blockref("ZIG", (0, 0), dxfattribs={"layer": "SHELVES"})
    ref.grid(size=(999, 1000), spacing=(1, 1))
    with pytest.raises(CadImportError, match=r"INSERT .* of block 'ZIG' .*\(999,000 copies\) brings the obstacle "
                                             r"vertices to [\d,]+ .*budget vertices="):
        load(doc)


def test_one_polyline_over_the_entity_vertex_budget_is_refused(new_doc, load):
    doc = _walled(new_doc)
    doc.modelspace().add_lwpolyline([(i * 0.1, (i % 2) * 0.1) for i in range(300)], dxfattribs=WALL)
    with pytest.raises(CadImportError, match=r"LWPOLYLINE [0-9A-F]+ on layer WALLS has 300 vertices, more than the "
                                             r"import budget entity_vertices=200"):
        load(doc, budgets={"entity_vertices": 200})
    assert load(doc, budgets={"entity_vertices": 300}).obstacles.area > 0


def test_too_many_probes_are_refused(new_doc, load):
    doc = _walled(new_doc)
    for index in range(60):
        doc.modelspace().add_point((index * 0.1, 1), dxfattribs={"layer": "PROBES"})
    with pytest.raises(CadImportError, match=r"POINT .* on layer PROBES brings the probe/dock markers to 51, more than "
                                             r"the import budget probes=50"):
        load(doc, budgets={"probes": 50})
    assert len(load(doc).probes) == 60


def test_a_minsert_over_the_pieces_budget(new_doc, load):
    doc = _walled(new_doc)
    doc.blocks.new("B").add_circle((0, 0), 0.1)
    doc.modelspace().add_blockref("B", (1, 1), dxfattribs={"layer": "SHELVES"}).grid(size=(40, 30), spacing=(1, 1))
    with pytest.raises(CadImportError, match=r"MINSERT [0-9A-F]+ has 40 x 30 = 1200 copies, more than the import "
                                             r"budget pieces=1,000"):
        load(doc, budgets={"pieces": 1000})


def test_a_file_over_the_size_budget_is_refused_before_reading(new_doc, tmp_path):
    doc = _walled(new_doc)
    path = tmp_path / "big.dxf"
    doc.saveas(path)
    with pytest.raises(CadImportError, match=r"big.dxf: the DXF file is 0.0 MB \(refused before reading it\), more "
                                             r"than the import budget file_mb=1e-05"):
        load_layout(path, budgets={"file_mb": 1e-5})
    with pytest.raises(CadImportError, match="file_mb"):
        read_layers(path, budgets={"file_mb": 1e-5})


@pytest.mark.parametrize("fmt", ["asc", "bin"])
def test_a_drawing_over_the_entity_budget_is_refused_before_reading(new_doc, tmp_path, fmt):
    doc = _walled(new_doc)
    for index in range(300):
        doc.modelspace().add_line((0, index * 0.1), (1, index * 0.1), dxfattribs=WALL)
    path = tmp_path / "many.dxf"
    doc.saveas(path, fmt=fmt)
    if fmt == "asc":
        with pytest.raises(CadImportError, match=r"many.dxf: the DXF file has [\d,]+ objects .*more than the import "
                                                 r"budget entities=200;"):
            load_layout(path, budgets={"entities": 200})
    else:  # a binary DXF has no tag lines to count: only its size is budgeted
        assert load_layout(path, budgets={"entities": 200}).obstacles.area > 0
    assert load_layout(path).obstacles.area > 0


def test_the_object_count_finds_tags_across_chunks(tmp_path):
    from cad_import.budgets import count_dxf_objects

    path = tmp_path / "tags.dxf"
    path.write_bytes(b"  0\nSECTION\n" + b"  0\nLINE\n  8\nWALLS\n" * 1000 + b"0\r\nEOF\r\n")
    assert {count_dxf_objects(path, chunk=size) for size in (3, 7, 64, 1 << 20)} == {1002}


def test_budgets_from_the_environment_and_bad_budgets(new_doc, tmp_path, monkeypatch):
    path = tmp_path / "d.dxf"
    _walled(new_doc).saveas(path)
    monkeypatch.setenv(BUDGETS_ENV, "file_mb=1e-5")
    with pytest.raises(CadImportError, match="file_mb=1e-05"):
        load_layout(path)
    assert load_layout(path, budgets={"file_mb": 10}).obstacles.area > 0  # the call's budgets win
    monkeypatch.setenv(BUDGETS_ENV, "vertexes=5")
    with pytest.raises(CadImportError, match=r"FIRETWIN_IMPORT_BUDGETS: unknown import budget 'vertexes'"):
        load_layout(path)
    monkeypatch.delenv(BUDGETS_ENV)
    with pytest.raises(CadImportError, match="import budget vertices must be a positive number"):
        load_layout(path, budgets={"vertices": -1})
    assert ImportBudgets().with_overrides({"entity-vertices": "10"}, "x").entity_vertices == 10


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_as_drawing_or_layer_map_is_refused_without_blocking(new_doc, tmp_path):
    fifo = tmp_path / "pipe.dxf"
    os.mkfifo(fifo)
    with pytest.raises(CadImportError, match=r"pipe.dxf: is a FIFO \(named pipe\), not a regular file"):
        load_layout(fifo)
    path = tmp_path / "d.dxf"
    _walled(new_doc).saveas(path)
    with pytest.raises(CadImportError, match=r"is a FIFO \(named pipe\), not a regular file; firetwin reads a layer "
                                             r"map only from a regular file"):
        load_layout(path, layer_map=fifo)
    with pytest.raises(CadImportError, match="FIFO"):
        read_layers(path, layer_map=fifo)


def test_dev_zero_as_layer_map_is_refused(new_doc, tmp_path):
    path = tmp_path / "d.dxf"
    _walled(new_doc).saveas(path)
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    with pytest.raises(CadImportError, match=r"/dev/zero: is a character device, not a regular file"):
        load_layout(path, layer_map="/dev/zero")
    with pytest.raises(CadImportError, match=r"/dev/zero: is a character device"):
        load_layout("/dev/zero")


def _checkerboard(path: Path, size: int) -> Path:
    from PIL import Image

    board = (np.add.outer(np.arange(size), np.arange(size)) % 2 * 255).astype(np.uint8)
    Image.fromarray(board, mode="L").save(path)
    return path


def test_a_checkerboard_image_is_refused_by_the_rectangle_budget(tmp_path):
    image = _checkerboard(tmp_path / "board.png", 60)  # 1800 single-pixel rectangles
    with pytest.raises(CadImportError, match=r"board.png: the obstacle pixels form 1,800 rectangles; .* more than the "
                                             r"import budget image_rectangles=1,000"):
        load_image(image, width_m=10.0, budgets={"image_rectangles": 1000})
    with pytest.raises(CadImportError, match=r"1,800 row runs .*image_rectangles=100;"):
        load_image(image, width_m=10.0, budgets={"image_rectangles": 100})
    assert load_image(image, width_m=10.0).obstacles.area == pytest.approx(50.0, rel=1e-9)


def test_an_image_over_the_memory_budget_is_refused_before_decoding(tmp_path):
    image = _checkerboard(tmp_path / "board.png", 300)
    with pytest.raises(CadImportError, match=r"the 300 x 300 px image needs about 1 MB to decode and trace, more than "
                                             r"the import budget memory_mb=0.5"):
        load_image(image, width_m=10.0, budgets={"memory_mb": 0.5})


# ---- 6. and 7. warnings -------------------------------------------------------------------------------------------
def test_repeated_warnings_are_folded():
    lines = ["recover: Removed undefined text style ROMANS"] * 63 + ["other", "other", "last"]
    assert fold_repeats(lines) == ("63 x recover: Removed undefined text style ROMANS", "2 x other", "last")


def test_unassigned_obstacle_says_the_layers_were_imported(new_doc, load):
    doc = _walled(new_doc)
    doc.modelspace().add_line((0, 3), (10, 3), dxfattribs={"layer": "POCKET"})
    layout = load(doc, unassigned="obstacle")
    assert "POCKET" in layout.obstacles_by_layer
    text = " ".join(layout.warnings)
    assert "were skipped" not in text
    assert "layers without a role were imported as obstacles of kind other (--unassigned obstacle): 'POCKET'" in text
    skipped = load(doc, unassigned="ignore")
    assert any("layers without a role were skipped: 'POCKET'" in w for w in skipped.warnings)


# ---- closed rings nested on one layer: parity never cuts a shape open onto its outside ---------------------------
def test_a_rack_drawn_with_its_bays_against_its_outline_stays_solid(new_doc, load):
    """A rack block: its outline and two bays that tile it, all closed rings on one layer (common rack drafting).
    Even-odd parity would subtract the bays and leave nothing; a ring against its container's boundary is solid."""
    doc = new_doc()
    rack = doc.blocks.new("RACK")
    rack.add_lwpolyline([(0, 0), (10, 0), (10, 1), (0, 1)], close=True)
    rack.add_lwpolyline([(0, 0), (5, 0), (5, 1), (0, 1)], close=True)
    rack.add_lwpolyline([(5, 0), (10, 0), (10, 1), (5, 1)], close=True)
    msp = doc.modelspace()
    for row in range(3):
        msp.add_blockref("RACK", (2, 2 + 3 * row), dxfattribs={"layer": "SHELVES"})
    layout = load(doc)
    assert layout.obstacles.area == pytest.approx(30.0, abs=1e-6)
    assert layout.obstacles.contains(Point(4.5, 2.5)) and layout.obstacles.contains(Point(9.5, 8.5))


def test_a_perimeter_wall_drawn_as_two_rings_is_a_band_and_a_partition_against_it_is_kept(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_lwpolyline([(-1, -1), (21, -1), (21, 11), (-1, 11)], close=True, dxfattribs=WALL)
    msp.add_lwpolyline([(0, 0), (20, 0), (20, 10), (0, 10)], close=True, dxfattribs=WALL)
    msp.add_lwpolyline([(10, 0), (10.2, 0), (10.2, 6), (10, 6)], close=True, dxfattribs=WALL)  # against the inside
    layout = load(doc)
    assert layout.obstacles.area == pytest.approx(22 * 12 - 20 * 10 + 0.2 * 6, abs=1e-6)
    assert not layout.obstacles.contains(Point(5, 5)) and layout.obstacles.contains(Point(10.1, 3))


@pytest.mark.parametrize("xscale, yscale, along_y", [(20.0, 1.0, True), (20.0, 1.0, False), (1.0, 5.0, True)])
def test_a_wide_polyline_in_a_stretched_block_is_never_narrower_than_drawn(new_doc, load, xscale, yscale, along_y):
    """A 0.2 m wide polyline in a block inserted with a non-uniform scale: its band is at least as wide as the
    transformed drawing's (the band stretched across its direction), never the area scale's narrower one."""
    doc = new_doc()
    block = doc.blocks.new("BARRIER")
    end = (0, 6) if along_y else (6, 0)
    block.add_lwpolyline([(0, 0), end], dxfattribs={"const_width": 0.2})
    doc.modelspace().add_blockref("BARRIER", (10, 10), dxfattribs={"layer": "WALLS", "xscale": xscale,
                                                                    "yscale": yscale})
    width = 0.2 * (xscale if along_y else yscale)  # the affine image of the band: stretched across its direction
    layout = load(doc)
    mid_x, mid_y = (10 + 3 * xscale, 10) if not along_y else (10, 10 + 3 * yscale)
    across = (1.0, 0.0) if along_y else (0.0, 1.0)
    inside = width / 2 - 1e-3
    for sign in (-1, 1):
        assert layout.obstacles.contains(Point(mid_x + sign * inside * across[0], mid_y + sign * inside * across[1]))


def test_an_external_reference_is_a_loss_naming_its_file(new_doc, load, tmp_path):
    """Shelves kept in an XREF'd drawing: Firetwin does not read it, so their insert is a loss that stops the
    import (naming the file and the fix), not an empty block and a clean drawing."""
    from cad_import import InputIntegrityError

    doc = _walled(new_doc)
    xref = doc.blocks.new("RACKS_XREF", dxfattribs={"flags": 4, "xref_path": "racks.dxf"})
    xref.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)  # whatever a host holds of it: not the file
    doc.modelspace().add_blockref("RACKS_XREF", (2, 2), dxfattribs={"layer": "SHELVES"})
    with pytest.raises(InputIntegrityError, match=r"external reference to 'racks.dxf'.*Bind"):
        load(doc)


@pytest.mark.parametrize("xscale", [3.0, 5.0, 20.0])
def test_a_diagonal_wide_polyline_in_a_stretched_block_covers_its_true_image_with_its_leaning_ends(
        new_doc, load, xscale):
    """The band of a 45-degree 0.2 m polyline (butt ends, as drawn) mapped by a 5x stretch along x: its ends lean,
    and a band made after the map of one width left their corners out (up to 1.27 m at 20x)."""
    doc = new_doc()
    block = doc.blocks.new("DIAG")
    block.add_lwpolyline([(0, 0), (3, 3)], dxfattribs={"const_width": 0.2})
    doc.modelspace().add_blockref("DIAG", (10, 10), dxfattribs={"layer": "WALLS", "xscale": xscale})
    from shapely import affinity

    truth = affinity.affine_transform(shapely.buffer(shapely.LineString([(0, 0), (3, 3)]), 0.1, cap_style="flat"),
                                      [xscale, 0, 0, 1, 10, 10])
    layout = load(doc)
    assert shapely.difference(truth, layout.obstacles).area < 1e-9
    assert layout.obstacles.area < truth.area * 1.2  # the image, not a band of the widest width


def test_a_hole_touching_its_ring_at_a_point_stays_a_hole_and_one_along_an_edge_is_solid_with_a_warning(new_doc,
                                                                                                       load):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (20, 0), (20, 10), (0, 10)], close=True, dxfattribs=WALL)
    msp.add_lwpolyline([(0, 0), (19, 1), (19, 9), (1, 9)], close=True, dxfattribs=WALL)  # touches a corner only
    layout = load(doc)
    assert not layout.obstacles.contains(Point(10, 5)) and not layout.warnings
    doc2 = new_doc()
    msp2 = doc2.modelspace()
    msp2.add_lwpolyline([(0, 0), (20, 0), (20, 10), (0, 10)], close=True, dxfattribs=WALL)
    inner = msp2.add_lwpolyline([(1, 0), (19, 0), (19, 9), (1, 9)], close=True, dxfattribs=WALL)  # shares an edge
    layout2 = load(doc2)
    assert layout2.obstacles.contains(Point(10, 5))  # solid: never a shape cut open onto its outside
    assert any("kept solid" in w and inner.dxf.handle in w and "one closed outline" in w for w in layout2.warnings)


@pytest.mark.parametrize("name, ignored", [("DIM1", True), ("TEXT2", True), ("DOOR01", True), ("MTEXT", True),
                                           ("Dimensioning", True), ("A_ANNO_TEXT", True), ("InDoorStorage", False)])
def test_ignore_words_split_at_digits_and_separators_never_inside_a_word(name, ignored):
    role, _reason = RoleRules().role_of(name, frozen=False, off=False)
    assert (role is LayerRole.IGNORED) is ignored


@pytest.mark.parametrize("rotation, xscale, yscale", [(30.0, 1.0, 1.0), (17.0, 0.37, 1.9), (90.0, 2.0, 2.0)])
def test_a_rotated_or_stretched_rack_keeps_its_bays_solid(new_doc, load, rotation, xscale, yscale):
    """The bays share their rack's edges only up to rounding once the block is rotated or scaled: still solid (a
    test of exact shared edges cut them out as holes)."""
    doc = new_doc()
    rack = doc.blocks.new("RACK4")
    rack.add_lwpolyline([(0, 0), (8, 0), (8, 1.1), (0, 1.1)], close=True)
    for i in range(4):
        rack.add_lwpolyline([(2 * i, 0), (2 * i + 2, 0), (2 * i + 2, 1.1), (2 * i, 1.1)], close=True)
    for k in range(5):
        doc.modelspace().add_blockref("RACK4", (3 + 12 * k, 5), dxfattribs={
            "layer": "SHELVES", "rotation": rotation, "xscale": xscale, "yscale": yscale})
    layout = load(doc)
    assert layout.obstacles.area == pytest.approx(5 * 8 * 1.1 * xscale * yscale, rel=1e-9)
    assert not [w for w in layout.warnings if "kept solid" in w]  # bays are not walls with an opening: no noise
