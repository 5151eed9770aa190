"""One small drawing per entity kind; each expected polygon is worked out by hand from the entity's definition."""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

from tests.cad_import._helpers import assert_same_area

LAYER = {"layer": "WALLS"}
FINE = {"chord_tolerance_m": 0.0005}


def test_line_becomes_a_square_capped_wall(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_line((0, 0), (4, 0), dxfattribs=LAYER)
    layout = load(doc, line_width_m=0.2)
    assert_same_area(layout.obstacles, box(-0.1, -0.1, 4.1, 0.1), tolerance=1e-9)
    assert layout.bounds == pytest.approx((-0.1, -0.1, 4.1, 0.1))


def test_open_polyline_walls_meet_with_mitre_joins(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_lwpolyline([(0, 0), (4, 0), (4, 3)], dxfattribs=LAYER)
    layout = load(doc, line_width_m=0.2)
    # an L of two 0.2 m bars: outer corner square (mitre), ends square-capped 0.1 m beyond the end points
    expected = box(-0.1, -0.1, 4.1, 0.1).union(box(3.9, -0.1, 4.1, 3.1))
    assert_same_area(layout.obstacles, expected, tolerance=1e-9)


def test_closed_lwpolyline_with_a_bulge_is_a_rectangle_plus_half_disk(new_doc, load):
    doc = new_doc()
    # bulge 1 on the segment (4,0)->(4,2): a counter-clockwise half circle around (4,1), bulging to +x
    doc.modelspace().add_lwpolyline([(0, 0, 0, 0, 0), (4, 0, 0, 0, 1), (4, 2, 0, 0, 0), (0, 2, 0, 0, 0)],
                                    format="xyseb", close=True, dxfattribs=LAYER)
    layout = load(doc, **FINE)
    expected = box(0, 0, 4, 2).union(Point(4, 1).buffer(1, quad_segs=512).intersection(box(4, 0, 5, 2)))
    assert layout.obstacles.area == pytest.approx(8 + math.pi / 2, abs=2e-3)
    assert_same_area(layout.obstacles, expected, tolerance=2e-3)


@pytest.mark.parametrize("kind", ["2d", "3d"])
def test_polyline_2d_and_3d(new_doc, load, kind):
    doc = new_doc()
    msp = doc.modelspace()
    if kind == "2d":
        # 2-D POLYLINE with a bulge: same shape as the LWPOLYLINE test
        poly = msp.add_polyline2d([(0, 0), (4, 0), (4, 2), (0, 2)], close=True, dxfattribs=LAYER)
        poly.vertices[1].dxf.bulge = 1.0
        expected = box(0, 0, 4, 2).union(Point(4, 1).buffer(1, quad_segs=512).intersection(box(4, 0, 5, 2)))
    else:
        # 3-D POLYLINE: a triangle whose z varies; projected to the floor
        msp.add_polyline3d([(0, 0, 0), (3, 0, 2), (0, 3, 5)], close=True, dxfattribs=LAYER)
        expected = Polygon([(0, 0), (3, 0), (0, 3)])
    layout = load(doc, **FINE)
    assert_same_area(layout.obstacles, expected, tolerance=2e-3)


def test_circle_is_a_disk(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_circle((1, 2), 0.5, dxfattribs=LAYER)
    layout = load(doc, **FINE)
    assert layout.obstacles.area == pytest.approx(math.pi * 0.25, rel=3e-3)
    assert layout.bounds == pytest.approx((0.5, 1.5, 1.5, 2.5), abs=1e-3)


def test_arc_is_a_wall_with_square_caps(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_arc((0, 0), 2.0, 0, 90, dxfattribs=LAYER)
    layout = load(doc, line_width_m=0.1, **FINE)
    # quarter annulus between r = 1.95 and 2.05 plus two 0.1 x 0.05 square caps
    expected_area = math.pi / 4 * (2.05**2 - 1.95**2) + 2 * 0.1 * 0.05
    # never smaller than drawn: at most the chord error (a quarter of the tolerance) wider on each side
    assert expected_area <= layout.obstacles.area <= expected_area + 2 * math.pi * 0.0005 / 4 * 1.2
    # mitre joins of the chords and the slightly tilted end chords may stick out by about a millimetre
    assert layout.bounds == pytest.approx((-0.05, -0.05, 2.05, 2.05), abs=2e-3)


def test_full_ellipse_is_a_polygon_and_partial_is_a_wall(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_ellipse((0, 0), major_axis=(3, 0), ratio=0.5, dxfattribs=LAYER)
    msp.add_ellipse((10, 0), major_axis=(0, 2), ratio=0.5, start_param=0, end_param=math.pi, dxfattribs=LAYER)
    layout = load(doc, line_width_m=0.1, **FINE)
    full = shapely.affinity.scale(Point(0, 0).buffer(1, quad_segs=1024), 3, 1.5)
    assert full.difference(layout.obstacles).area < 1e-7  # never smaller than drawn
    assert_same_area(layout.obstacles.intersection(box(-5, -5, 5, 5)), full, tolerance=6e-3)
    # the half ellipse from (10, 2) through (9, 0) to (10, -2) (major axis along y, minor 1): a wall, not a disk;
    # its end tangents are horizontal, so the square caps stick out 0.05 m in +x
    half = layout.obstacles.intersection(box(8, -5, 12, 5))
    assert half.area < 1.0
    assert half.bounds == pytest.approx((8.95, -2.05, 10.05, 2.05), abs=2e-3)


def test_splines_closed_polygon_and_open_wall(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    # a degree-1 spline through the corners of a rectangle, back to the start: a closed polygon
    msp.add_open_spline([(0, 0), (2, 0), (2, 1), (0, 1), (0, 0)], degree=1, dxfattribs=LAYER)
    # a quadratic Bezier (0,0)-(1,2)-(2,0) moved to x = 10: a wall along the parabola
    msp.add_open_spline([(10, 0), (11, 2), (12, 0)], degree=2, dxfattribs=LAYER)
    layout = load(doc, line_width_m=0.1, **FINE)
    assert_same_area(layout.obstacles.intersection(box(-1, -1, 5, 5)), box(0, 0, 2, 1), tolerance=1e-6)
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    curve = (1 - t) ** 2 * np.array([10, 0]) + 2 * t * (1 - t) * np.array([11, 2]) + t**2 * np.array([12, 0])
    expected = LineString(curve).buffer(0.05, cap_style="square", join_style="mitre")
    assert_same_area(layout.obstacles.intersection(box(9, -1, 13, 5)), expected, tolerance=2e-3)


def test_hatch_polyline_paths_keep_the_hole(new_doc, load):
    doc = new_doc()
    hatch = doc.modelspace().add_hatch(dxfattribs={"layer": "NOGO"})
    hatch.paths.add_polyline_path([(0, 0), (10, 0), (10, 10), (0, 10)], is_closed=True, flags=1)
    hatch.paths.add_polyline_path([(4, 4), (6, 4), (6, 6), (4, 6)], is_closed=True, flags=16)
    layout = load(doc)
    expected = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    assert_same_area(layout.obstacles, expected, tolerance=1e-9)
    assert set(layout.obstacles_by_layer) == {"NOGO"}


def test_hatch_polyline_path_with_bulge(new_doc, load):
    doc = new_doc()
    hatch = doc.modelspace().add_hatch(dxfattribs={"layer": "NOGO"})
    hatch.paths.add_polyline_path([(0, 0, 0), (4, 0, 1), (4, 2, 0), (0, 2, 0)], is_closed=True, flags=1)
    layout = load(doc, **FINE)
    assert layout.obstacles.area == pytest.approx(8 + math.pi / 2, abs=2e-3)


def test_hatch_edge_path_line_and_arc(new_doc, load):
    doc = new_doc()
    hatch = doc.modelspace().add_hatch(dxfattribs={"layer": "NOGO"})
    edges = hatch.paths.add_edge_path(flags=1)
    edges.add_line((-1, 0), (1, 0))
    edges.add_arc((0, 0), 1.0, 0, 180, ccw=True)
    layout = load(doc, **FINE)
    expected = Point(0, 0).buffer(1, quad_segs=512).intersection(box(-1, 0, 1, 1))
    assert_same_area(layout.obstacles, expected, tolerance=2e-3)


def test_hatch_edge_path_ellipse_and_spline(new_doc, load):
    doc = new_doc()
    hatch = doc.modelspace().add_hatch(dxfattribs={"layer": "NOGO"})
    edges = hatch.paths.add_edge_path(flags=1)
    edges.add_ellipse((0, 0), major_axis=(2, 0), ratio=0.5, start_angle=0, end_angle=180, ccw=True)
    # back along the x axis with a degree-1 spline from (-2, 0) to (2, 0)
    edges.add_spline(control_points=[(-2, 0), (0, 0), (2, 0)], degree=1, knot_values=[0, 0, 1, 2, 2])
    layout = load(doc, **FINE)
    half = shapely.affinity.scale(Point(0, 0).buffer(1, quad_segs=1024), 2, 1).intersection(box(-3, 0, 3, 3))
    assert_same_area(layout.obstacles, half, tolerance=3e-3)


def test_mpolygon_with_hole(new_doc, load):
    doc = new_doc()
    mpolygon = doc.modelspace().add_mpolygon(dxfattribs={"layer": "NOGO"})
    mpolygon.paths.add_polyline_path([(0, 0), (8, 0), (8, 6), (0, 6)], is_closed=True, flags=1)
    mpolygon.paths.add_polyline_path([(2, 2), (3, 2), (3, 3), (2, 3)], is_closed=True, flags=0)
    layout = load(doc)
    expected = Polygon([(0, 0), (8, 0), (8, 6), (0, 6)], [[(2, 2), (3, 2), (3, 3), (2, 3)]])
    assert_same_area(layout.obstacles, expected, tolerance=1e-9)


@pytest.mark.parametrize("kind", ["SOLID", "TRACE"])
def test_solid_and_trace_use_the_0_1_3_2_vertex_order(new_doc, load, kind):
    doc = new_doc()
    msp = doc.modelspace()
    points = [(0, 0), (2, 0), (0, 1), (2, 1)]  # in SOLID order this is the rectangle (0,0)-(2,1), not a bow tie
    (msp.add_solid if kind == "SOLID" else msp.add_trace)(points, dxfattribs=LAYER)
    layout = load(doc)
    assert_same_area(layout.obstacles, box(0, 0, 2, 1), tolerance=1e-9)


def test_solid_triangle(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_solid([(0, 0), (2, 0), (0, 2)], dxfattribs=LAYER)
    layout = load(doc)
    assert_same_area(layout.obstacles, Polygon([(0, 0), (2, 0), (0, 2)]),
                            tolerance=1e-9)


def test_3dface_is_projected_to_the_floor(new_doc, load):
    doc = new_doc()
    doc.modelspace().add_3dface([(0, 0, 0), (2, 0, 1), (2, 1, 1), (0, 1, 0)], dxfattribs=LAYER)
    layout = load(doc)
    assert_same_area(layout.obstacles, box(0, 0, 2, 1), tolerance=1e-9)


def test_nested_closed_rings_on_one_layer_make_a_hole_and_an_island(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    for size in (10, 9, 3):  # squares centred on (0, 0): outer wall face, inner wall face, a column inside
        half = size / 2
        msp.add_lwpolyline([(-half, -half), (half, -half), (half, half), (-half, half)], close=True,
                           dxfattribs=LAYER)
    layout = load(doc)
    expected = box(-5, -5, 5, 5).difference(box(-4.5, -4.5, 4.5, 4.5)).union(box(-1.5, -1.5, 1.5, 1.5))
    assert_same_area(layout.obstacles, expected, tolerance=1e-9)


def test_a_partition_touching_the_inside_of_a_room_outline_stays_an_obstacle(new_doc, load):
    """A wall drawn against the room's inner face (sharing its boundary) is inside the room, not a lost hole."""
    doc = new_doc()
    msp = doc.modelspace()
    for x0, y0, x1, y1 in ((-0.2, -0.2, 12.2, 6.2), (0, 0, 12, 6), (5.9, 0, 6.1, 2.7), (5.9, 3.3, 6.1, 6)):
        msp.add_lwpolyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], close=True, dxfattribs=LAYER)
    layout = load(doc)
    expected = (box(-0.2, -0.2, 12.2, 6.2).difference(box(0, 0, 12, 6))
                .union(box(5.9, 0, 6.1, 2.7)).union(box(5.9, 3.3, 6.1, 6)))
    assert_same_area(layout.obstacles, expected, tolerance=1e-9)


def test_overlapping_closed_rings_are_unioned_not_xored(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True, dxfattribs=LAYER)
    msp.add_lwpolyline([(1, 0), (3, 0), (3, 1), (1, 1)], close=True, dxfattribs=LAYER)
    layout = load(doc)
    assert layout.obstacles.area == pytest.approx(3.0)


def test_ocs_circle_arc_and_polyline_with_extrusion_down(new_doc, load):
    doc = new_doc()
    msp = doc.modelspace()
    down = {"layer": "WALLS", "extrusion": (0, 0, -1)}
    # OCS of (0,0,-1): x axis = -X, y axis = +Y, so OCS (x, y) is WCS (-x, y)
    msp.add_circle((3, 1), 0.5, dxfattribs=down)
    msp.add_arc((0, 10), 2.0, 0, 90, dxfattribs=down)  # WCS: centre (0, 10), from (-2, 10) to (0, 12)
    msp.add_lwpolyline([(10, 0), (11, 0), (11, 1), (10, 1)], close=True, dxfattribs=down)
    layout = load(doc, line_width_m=0.1, **FINE)
    disk = layout.obstacles.intersection(box(-5, -1, 0, 3))
    assert disk.area == pytest.approx(math.pi * 0.25, rel=3e-3)
    assert disk.centroid.x == pytest.approx(-3.0, abs=1e-6) and disk.centroid.y == pytest.approx(1.0, abs=1e-6)
    arc = layout.obstacles.intersection(box(-3, 8, 3, 13))
    assert arc.bounds == pytest.approx((-2.05, 9.95, 0.05, 12.05), abs=2e-3)
    assert arc.contains(Point(-math.sqrt(2), 10 + math.sqrt(2)))
    assert not arc.intersects(Point(math.sqrt(2), 10 + math.sqrt(2)))
    square = layout.obstacles.intersection(box(-15, -1, -5, 3))
    assert_same_area(square, box(-11, 0, -10, 1), tolerance=1e-9)


def test_polyface_mesh_faces_are_projected(new_doc, load):
    doc = new_doc()
    mesh = doc.modelspace().add_polyface(dxfattribs=LAYER)
    mesh.append_face([(0, 0, 0), (2, 0, 0), (2, 1, 1), (0, 1, 1)])
    mesh.append_face([(2, 0, 0), (3, 0, 0), (3, 1, 0), (2, 1, 1)])
    layout = load(doc)
    assert_same_area(layout.obstacles, box(0, 0, 3, 1), tolerance=1e-9)
