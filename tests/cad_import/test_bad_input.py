"""Bad input never escapes as anything but CadImportError (or a warning): missing, garbage, binary, damaged files,
drawings without usable geometry, absurd extents, invalid and zero-area polygons."""
from __future__ import annotations


import ezdxf
import pytest
from shapely.geometry import box

from cad_import import CadImportError, InputIntegrityError, load_layout
from tests.cad_import._helpers import assert_same_area


def _walls_doc():
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_lwpolyline([(0, 0), (4, 0), (4, 3), (0, 3)], close=True, dxfattribs={"layer": "WALLS"})
    return doc


def test_missing_file(tmp_path):
    path = tmp_path / "nothing.dxf"
    with pytest.raises(CadImportError, match=rf"^{path}: no such file"):
        load_layout(path)


def test_directory(tmp_path):
    with pytest.raises(CadImportError, match="is a directory"):
        load_layout(tmp_path)


@pytest.mark.parametrize("content", [b"", b"hello, this is not a drawing\n" * 20, bytes(range(256)) * 8,
                                     b"\x89PNG\r\n\x1a\n" + b"\0" * 100])
def test_not_a_dxf(tmp_path, content):
    path = tmp_path / "junk.dxf"
    path.write_bytes(content)
    with pytest.raises(CadImportError) as info:
        load_layout(path)
    assert str(info.value).startswith(str(path))


@pytest.mark.parametrize(("suffix", "pillow_format", "kind"),
                         [(".png", "PNG", "PNG"), (".jpg", "JPEG", "JPEG"), (".bmp", "BMP", "BMP"), (".gif", "GIF", "GIF")])
def test_an_image_says_how_to_import_it_as_a_raster(tmp_path, suffix, pillow_format, kind):
    from PIL import Image

    from cad_import import load_image

    path = tmp_path / f"plan{suffix}"
    picture = Image.new("L", (40, 20), 255)
    picture.paste(0, (10, 5, 20, 15))  # one black 10 x 10 px obstacle
    picture.save(path, format=pillow_format)
    with pytest.raises(CadImportError) as info:
        load_layout(path)
    message = str(info.value)
    assert message.startswith(f"{path}: this is not a DXF file (looks like a {kind} image)")
    assert "load_image(path, width_m=...)" in message
    assert "`firetwin import FILE --image-width LEN`" in message
    assert "\n" not in message
    assert not load_image(path, width_m=4.0).obstacles.is_empty  # the suggested way does read it


def test_a_pdf_is_not_called_an_image(tmp_path):
    path = tmp_path / "plan.pdf"
    path.write_bytes(b"%PDF-1.7\n" + b"\0" * 100)
    with pytest.raises(CadImportError, match=r"looks like a PDF or archive\)$"):
        load_layout(path)


def test_binary_dxf_loads_like_the_text_one(tmp_path):
    doc = _walls_doc()
    doc.saveas(tmp_path / "text.dxf")
    doc.saveas(tmp_path / "binary.dxf", fmt="bin")
    assert (tmp_path / "binary.dxf").read_bytes().startswith(b"AutoCAD Binary DXF")
    text, binary = load_layout(tmp_path / "text.dxf"), load_layout(tmp_path / "binary.dxf")
    assert_same_area(binary.obstacles, text.obstacles, tolerance=1e-12)
    assert binary.obstacles.area == pytest.approx(12.0)


def test_damaged_dxf_is_recovered_with_warnings(tmp_path):
    path = tmp_path / "damaged.dxf"
    _walls_doc().saveas(path)
    text = path.read_text()
    # remove the SECTION tag of the HEADER: readfile fails with a structure error, recover repairs it
    damaged = text.replace("  0\nSECTION\n  2\nHEADER\n", "  2\nHEADER\n", 1)
    assert damaged != text
    path.write_text(damaged)
    with pytest.raises(ezdxf.DXFStructureError):
        ezdxf.readfile(path)
    with pytest.raises(CadImportError, match=rf"^{path}: the file is damaged \(DXFStructureError: .*--accept-damaged"):
        load_layout(path, units="m")
    layout = load_layout(path, units="m", accept_damaged=True)
    assert layout.obstacles.area == pytest.approx(12.0)
    assert layout.integrity.damage[0].startswith("the file is damaged (DXFStructureError")
    assert "ezdxf.recover" in layout.integrity.damage[0]


def test_truncated_dxf(tmp_path):
    path = tmp_path / "truncated.dxf"
    _walls_doc().saveas(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])
    with pytest.raises(CadImportError) as info:  # never a silent layout
        load_layout(path, units="m")
    assert str(info.value).startswith(f"{path}: the file is truncated after line ")


def test_no_usable_geometry(tmp_path):
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_text("just a title", dxfattribs={"layer": "TEXT"})
    doc.modelspace().add_line((0, 0), (1, 1), dxfattribs={"layer": "MISC"})
    doc.saveas(tmp_path / "empty.dxf")
    with pytest.raises(InputIntegrityError, match=r"no role: 'MISC' \(1 LINE\)\. To proceed: .*--obstacle-layers"):
        load_layout(tmp_path / "empty.dxf")
    with pytest.raises(CadImportError, match="no usable obstacle geometry.*--obstacle-layers"):
        load_layout(tmp_path / "empty.dxf", unassigned="ignore")


def test_absurd_extent_is_an_error_and_tiny_extent_a_warning(tmp_path):
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_line((0, 0), (50_000, 0), dxfattribs={"layer": "WALLS"})
    doc.saveas(tmp_path / "huge.dxf")
    with pytest.raises(CadImportError, match=r"span 5e\+04 x .* m .*check the drawing units"):
        load_layout(tmp_path / "huge.dxf")
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 4
    doc.modelspace().add_lwpolyline([(0, 0), (40, 0), (40, 30), (0, 30)], close=True, dxfattribs={"layer": "WALLS"})
    doc.saveas(tmp_path / "tiny.dxf")
    layout = load_layout(tmp_path / "tiny.dxf")
    assert layout.obstacles.area == pytest.approx(0.04 * 0.03)
    assert any("check the drawing units" in w for w in layout.warnings)


def test_self_intersecting_polygon_is_repaired_with_a_warning(tmp_path):
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    bow_tie = msp.add_lwpolyline([(0, 0), (2, 2), (2, 0), (0, 2)], close=True, dxfattribs={"layer": "WALLS"})
    doc.saveas(tmp_path / "bowtie.dxf")
    layout = load_layout(tmp_path / "bowtie.dxf")
    assert layout.obstacles.is_valid
    assert layout.obstacles.area == pytest.approx(2.0)  # two triangles of area 1
    assert any("make_valid" in w and bow_tie.dxf.handle in w and "WALLS" in w for w in layout.warnings)


def test_closed_shapes_without_area_are_walls_along_their_outlines_with_a_warning(tmp_path):
    """A collinear closed polyline, a two-vertex closed polyline and a vertical 3-D face (a fence in a 3-D model)
    block the way as a LINE there would: walls of the default width, named in a warning (they were dropped, and a
    route passed through the fence)."""
    import shapely

    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (4, 0), (4, 3), (0, 3)], close=True, dxfattribs={"layer": "WALLS"})
    flat = msp.add_lwpolyline([(10, 0), (12, 0), (14, 0)], close=True, dxfattribs={"layer": "WALLS"})
    two = msp.add_lwpolyline([(10, 5), (14, 5)], close=True, dxfattribs={"layer": "WALLS"})
    msp.add_3dface([(20, 0, 0), (20, 0, 1), (21, 0, 1), (21, 0, 0)], dxfattribs={"layer": "WALLS"})  # vertical
    doc.saveas(tmp_path / "flat.dxf")
    layout = load_layout(tmp_path / "flat.dxf")
    half = 0.05 / 2  # load_layout's default line_width_m
    walls = [box(10 - half, -half, 14 + half, half), box(10 - half, 5 - half, 14 + half, 5 + half),
             box(20 - half, -half, 21 + half, half)]
    assert_same_area(layout.obstacles, shapely.union_all([box(0, 0, 4, 3), *walls]), tolerance=1e-9)
    assert any("without area" in w and flat.dxf.handle in w and two.dxf.handle in w for w in layout.warnings)


def test_undefined_block_is_skipped_with_a_warning_and_bad_arguments_are_rejected(tmp_path):
    doc = _walls_doc()
    insert = doc.modelspace().add_blockref("GHOST", (0, 0), dxfattribs={"layer": "SHELVES"})  # no such block
    doc.saveas(tmp_path / "ghost.dxf")
    with pytest.raises(InputIntegrityError, match=rf"INSERT {insert.dxf.handle} on layer SHELVES: block 'GHOST' is "
                                                  rf"not defined"):
        load_layout(tmp_path / "ghost.dxf")
    layout = load_layout(tmp_path / "ghost.dxf", accept_damaged=True)
    assert layout.obstacles.area == pytest.approx(12.0)
    assert any("GHOST" in w and insert.dxf.handle in w for w in layout.warnings)
    with pytest.raises(CadImportError, match="line_width_m"):
        load_layout(tmp_path / "ghost.dxf", line_width_m=0)
    with pytest.raises(CadImportError, match="obstacle_layers"):
        load_layout(tmp_path / "ghost.dxf", obstacle_layers=[""])


def test_blocks_dxf_only_fragment(tmp_path):
    path = tmp_path / "fragment.dxf"
    path.write_text("  0\nSECTION\n  2\nBLOCKS\n  0\nENDSEC\n  0\nEOF\n")
    with pytest.raises(CadImportError) as info:
        load_layout(path, units="m")
    assert str(info.value).startswith(str(path))
