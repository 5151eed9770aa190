"""The reference warehouse: the committed files equal a fresh regeneration, and the drawing has the promised features.

Geometry checks read the DXF with ezdxf and build shapely polygons here, independently of the generator's own
primitive list, so a drift between ``warehouse.dxf`` and ``reference_figures()`` fails.
"""
from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import ezdxf
import numpy as np
import pytest
import shapely
from ezdxf.math import Vec2, Vec3
from PIL import Image
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union

from warehouse_cad import generate

PACKAGE_DIR = Path(generate.__file__).resolve().parent
COMMITTED_DXF = PACKAGE_DIR / "warehouse.dxf"
COMMITTED_PNG = PACKAGE_DIR / "warehouse.png"
COMMITTED_PLAN = PACKAGE_DIR / "plan_view.png"
OBSTACLE_LAYERS = ("WALLS", "SHELVES", "COLUMNS", "NOGO")
TOL = 1e-9  # cm, for comparing coordinates of two DXF files


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("warehouse")
    generate.write_all(out)
    return out


@pytest.fixture(scope="module")
def doc() -> ezdxf.document.Drawing:
    return ezdxf.readfile(COMMITTED_DXF)


@pytest.fixture(scope="module")
def figures() -> dict[str, Any]:
    return generate.reference_figures()


# ---------------------------------------------------------------------------------------------------------------
# committed == regenerated
def _same_value(a: Any, b: Any) -> bool:
    if isinstance(a, (Vec2, Vec3)) or isinstance(b, (Vec2, Vec3)):
        return Vec3(a).isclose(Vec3(b), abs_tol=TOL)
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(float(a), float(b), abs_tol=TOL)
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(_same_value(x, y) for x, y in zip(a, b))
    return a == b


def _entity_record(entity: Any) -> dict[str, Any]:
    """dxftype, layer and every DXF attribute except the bookkeeping ones, plus vertices/paths/attribs."""
    attribs = {k: v for k, v in entity.dxfattribs().items() if k not in {"handle", "owner"}}
    record: dict[str, Any] = {"dxftype": entity.dxftype(), "attribs": attribs}
    kind = entity.dxftype()
    if kind == "LWPOLYLINE":
        record["points"] = [tuple(p) for p in entity.get_points("xyseb")]
        record["closed"] = entity.closed
    elif kind == "HATCH":
        record["paths"] = [(path.path_type_flags, [tuple(v) for v in path.vertices]) for path in entity.paths]
    elif kind == "INSERT":
        record["insert_attribs"] = [(a.dxf.tag, a.dxf.text, a.dxf.insert) for a in entity.attribs]
    elif kind in {"MTEXT"}:
        record["text"] = entity.text
    return record


def _assert_same_entities(expected: list[Any], actual: list[Any], where: str) -> None:
    assert len(actual) == len(expected), f"{where}: {len(actual)} entities, committed file has {len(expected)}"
    for index, (e, a) in enumerate(zip(expected, actual)):
        rec_e, rec_a = _entity_record(e), _entity_record(a)
        assert rec_a["dxftype"] == rec_e["dxftype"], f"{where}[{index}]"
        assert rec_a["attribs"].keys() == rec_e["attribs"].keys(), f"{where}[{index}] {rec_e['dxftype']}"
        for key in rec_e["attribs"]:
            assert _same_value(rec_e["attribs"][key], rec_a["attribs"][key]), (
                f"{where}[{index}] {rec_e['dxftype']}.{key}: {rec_a['attribs'][key]!r} != {rec_e['attribs'][key]!r}")
        for key in rec_e.keys() - {"dxftype", "attribs"}:
            assert _same_value(rec_e[key], rec_a[key]), f"{where}[{index}] {rec_e['dxftype']} {key}"


def test_committed_dxf_equals_regenerated_entity_by_entity(regenerated: Path, doc: ezdxf.document.Drawing) -> None:
    fresh = ezdxf.readfile(regenerated / "warehouse.dxf")
    _assert_same_entities(list(doc.modelspace()), list(fresh.modelspace()), "modelspace")
    committed_blocks = {b.name: b for b in doc.blocks}
    fresh_blocks = {b.name: b for b in fresh.blocks}
    assert fresh_blocks.keys() == committed_blocks.keys()
    for name, block in committed_blocks.items():
        assert _same_value(fresh_blocks[name].block.dxf.base_point, block.block.dxf.base_point), name
        _assert_same_entities(list(block), list(fresh_blocks[name]), f"block {name}")
    assert {layer.dxf.name for layer in fresh.layers} == {layer.dxf.name for layer in doc.layers}


def test_committed_raster_equals_regenerated(regenerated: Path) -> None:
    committed = np.asarray(Image.open(COMMITTED_PNG).convert("L"))
    fresh = np.asarray(Image.open(regenerated / "warehouse.png").convert("L"))
    assert committed.shape == fresh.shape
    assert np.array_equal(committed, fresh)


def test_plan_view_is_a_colour_image_of_the_committed_size(regenerated: Path) -> None:
    fresh = Image.open(regenerated / "plan_view.png")
    assert fresh.mode == "RGB"
    assert fresh.size == Image.open(COMMITTED_PLAN).size
    rgb = np.asarray(fresh).astype(np.uint32)
    colours = len(np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]))
    assert colours > 8  # layers in their own colours, not a binary picture


def test_build_document_is_deterministic() -> None:
    first, second = generate.build_document(), generate.build_document()
    handles_first = [e.dxf.handle for e in first.modelspace()]
    assert handles_first == [e.dxf.handle for e in second.modelspace()]
    _assert_same_entities(list(first.modelspace()), list(second.modelspace()), "modelspace")


# ---------------------------------------------------------------------------------------------------------------
# sanity of the drawing
def test_drawing_is_in_centimetres(doc: ezdxf.document.Drawing) -> None:
    assert doc.header["$INSUNITS"] == 5


def test_perimeter_wall_is_two_nested_rings_24cm_apart(doc: ezdxf.document.Drawing) -> None:
    rings = [Polygon(e.get_points("xy")) for e in doc.modelspace().query("LWPOLYLINE[layer=='WALLS']") if e.closed]
    assert len(rings) == 2
    inner, outer = sorted(rings, key=lambda r: r.area)
    assert outer.contains(inner)
    assert inner.bounds == pytest.approx((0.0, 0.0, 4476.0, 4000.0))
    assert [o - i for o, i in zip(outer.bounds, inner.bounds)] == pytest.approx([-24.0, -24.0, 24.0, 24.0])


def test_every_shelf_is_an_insert_of_block_shelf(doc: ezdxf.document.Drawing, figures: dict[str, Any]) -> None:
    on_layer = list(doc.modelspace().query("*[layer=='SHELVES']"))
    assert all(e.dxftype() == "INSERT" and e.dxf.name == "SHELF" for e in on_layer)
    assert len(on_layer) == figures["shelf_count"]
    block = list(doc.blocks.get("SHELF"))
    assert [e.dxftype() for e in block] == ["LWPOLYLINE"] and block[0].closed
    x0, y0, x1, y1 = Polygon(block[0].get_points("xy")).bounds
    assert sorted((x1 - x0, y1 - y0)) == pytest.approx([60.0, 200.0])
    rotations = {round(e.dxf.rotation % 180.0) for e in on_layer}
    assert rotations == {0, 90}


def test_room_walls_are_lines_with_doors_of_at_least_one_metre(doc: ezdxf.document.Drawing) -> None:
    lines = list(doc.modelspace().query("LINE[layer=='WALLS']"))
    assert len(lines) >= 4
    arcs = list(doc.modelspace().query("ARC[layer=='DOORS']"))
    assert len(arcs) == 2
    segments = [LineString([ln.dxf.start.vec2, ln.dxf.end.vec2]) for ln in lines]
    for arc in arcs:
        hinge = Point(arc.dxf.center.vec2)
        # the opening runs from the hinge (end of one wall segment) to the end of the next segment on that line
        ends = [Point(c) for seg in segments for c in seg.coords]
        assert any(hinge.distance(p) < 1e-9 for p in ends), "door hinge must sit on a wall end"
        others = [p for p in ends if 1e-9 < hinge.distance(p) <= arc.dxf.radius + 1e-9]
        assert others, "no wall end across the door opening"
        opening = min(hinge.distance(p) for p in others)
        assert opening == pytest.approx(arc.dxf.radius)
        assert opening >= 120.0  # robot-passable at 0.45 m clearance: 150 - 5 cm caps - 90 cm leaves 55 cm


def test_nogo_hatch_is_solid_with_a_hole(doc: ezdxf.document.Drawing) -> None:
    hatches = list(doc.modelspace().query("HATCH[layer=='NOGO']"))
    assert len(hatches) == 1
    hatch = hatches[0]
    assert hatch.dxf.solid_fill == 1
    rings = [Polygon([v[:2] for v in path.vertices]) for path in hatch.paths]
    assert len(rings) == 2
    outer, hole = sorted(rings, key=lambda r: -r.area)
    assert outer.contains(hole)
    assert hatch.paths[0].path_type_flags & ezdxf.const.BOUNDARY_PATH_EXTERNAL


def test_probes_have_unique_addresses(doc: ezdxf.document.Drawing, figures: dict[str, Any]) -> None:
    probes = list(doc.modelspace().query("INSERT[layer=='PROBES']"))
    assert len(probes) >= 24
    assert all(p.dxf.name == "FLAME_PROBE" for p in probes)
    addresses = [p.get_attrib_text("ADDRESS") for p in probes]
    assert len(set(addresses)) == len(addresses)
    assert all(a and a.startswith("P-") for a in addresses)
    read = {p.get_attrib_text("ADDRESS"): (p.dxf.insert.x / 100.0, p.dxf.insert.y / 100.0) for p in probes}
    assert read.keys() == figures["probes"].keys()
    for address, xy in read.items():
        assert xy == pytest.approx(figures["probes"][address])


def test_some_probes_sit_above_shelves(doc: ezdxf.document.Drawing) -> None:
    shelves = _dxf_obstacles_cm(doc)["SHELVES"]
    probes = [Point(p.dxf.insert.vec2) for p in doc.modelspace().query("INSERT[layer=='PROBES']")]
    assert sum(shelves.contains(p) for p in probes) >= 3


def test_one_dock_with_a_name_and_heading(doc: ezdxf.document.Drawing, figures: dict[str, Any]) -> None:
    docks = list(doc.modelspace().query("INSERT[layer=='DOCK']"))
    assert len(docks) == 1 and docks[0].dxf.name == "DOCK"
    name = docks[0].get_attrib_text("NAME")
    assert name in figures["docks"]
    x, y, heading = figures["docks"][name]
    assert (docks[0].dxf.insert.x / 100.0, docks[0].dxf.insert.y / 100.0) == pytest.approx((x, y))
    rotation = math.radians(docks[0].dxf.rotation)
    assert math.cos(rotation) == pytest.approx(math.cos(heading), abs=1e-12)
    assert math.sin(rotation) == pytest.approx(math.sin(heading), abs=1e-12)
    # a 70 x 60 cm robot fits with at least 0.5 m of clearance around its centre
    obstacles = unary_union(list(_dxf_obstacles_cm(doc).values()))
    assert obstacles.distance(Point(x * 100.0, y * 100.0)) >= 50.0


def test_annotation_is_on_text_and_dimension_layers(doc: ezdxf.document.Drawing) -> None:
    msp = doc.modelspace()
    assert len(msp.query("TEXT[layer=='TEXT']")) >= 1
    assert len(msp.query("MTEXT[layer=='TEXT']")) >= 1
    assert len(msp.query("DIMENSION[layer=='DIMENSIONS']")) >= 1
    for entity in msp.query("TEXT MTEXT DIMENSION"):
        assert entity.dxf.layer in {"TEXT", "DIMENSIONS"}


# ---------------------------------------------------------------------------------------------------------------
# geometry read back from the DXF (independent of the generator's primitives)
def _even_odd(rings: list[Any]) -> Any:
    return functools.reduce(shapely.symmetric_difference, rings)


def _dxf_obstacles_cm(doc: ezdxf.document.Drawing) -> dict[str, Any]:
    """Obstacle polygons per layer in cm, from the DXF: closed rings with even-odd nesting, LINEs buffered 2.5 cm."""
    by_layer: dict[str, list[Any]] = {name: [] for name in OBSTACLE_LAYERS}
    for layer in OBSTACLE_LAYERS:
        rings = []
        for entity in doc.modelspace().query(f"*[layer=='{layer}']"):
            kind = entity.dxftype()
            if kind == "INSERT":
                for sub in entity.virtual_entities():
                    assert sub.dxftype() == "LWPOLYLINE" and sub.closed
                    by_layer[layer].append(Polygon(sub.get_points("xy")))
            elif kind == "LWPOLYLINE" and entity.closed:
                rings.append(Polygon(entity.get_points("xy")))
            elif kind == "LINE":
                by_layer[layer].append(LineString([entity.dxf.start.vec2, entity.dxf.end.vec2]).buffer(
                    2.5, cap_style="square", join_style="mitre"))
            elif kind == "CIRCLE":
                by_layer[layer].append(Point(entity.dxf.center.vec2).buffer(entity.dxf.radius, quad_segs=256))
            elif kind == "HATCH":
                paths = [Polygon([v[:2] for v in path.vertices]) for path in entity.paths]
                by_layer[layer].append(_even_odd(paths))
            else:  # pragma: no cover - the test would need extending
                raise AssertionError(f"unexpected {kind} on {layer}")
        if rings:
            by_layer[layer].append(_even_odd(rings))  # even-odd nesting
    # snap: rotated inserts carry cos(90 deg) ~ 6e-17 noise, which would leave hairline slivers between touching shelves
    return {layer: shapely.set_precision(unary_union(parts), 1e-6) for layer, parts in by_layer.items()}


@pytest.fixture(scope="module")
def dxf_union_m(doc: ezdxf.document.Drawing) -> Any:
    union_cm = unary_union(list(_dxf_obstacles_cm(doc).values()))
    return shapely.transform(union_cm, lambda c: c / 100.0)


def test_reference_figures_match_the_drawn_geometry(dxf_union_m: Any, figures: dict[str, Any]) -> None:
    assert dxf_union_m.area == pytest.approx(figures["obstacle_area_m2"], rel=1e-6)
    assert dxf_union_m.bounds == pytest.approx(figures["bounds_m"], abs=1e-9)
    assert figures["bounds_m"] == pytest.approx((-0.24, -0.24, 45.0, 40.24))
    assert figures["probe_count"] == len(figures["probes"]) and figures["dock_count"] == len(figures["docks"])


def _components(geometry: Any) -> list[Any]:
    return list(geometry.geoms) if geometry.geom_type == "MultiPolygon" else [geometry]


def test_narrow_passage_is_exactly_60_cm(dxf_union_m: Any, figures: dict[str, Any]) -> None:
    passage = figures["narrow_passage"]
    centre = Point(passage["centre"])
    assert not dxf_union_m.contains(centre)
    nearest = sorted(_components(dxf_union_m), key=lambda part: part.distance(centre))[:2]
    assert nearest[0].distance(centre) == pytest.approx(0.30, abs=1e-9)
    assert nearest[0].distance(nearest[1]) == pytest.approx(0.60, abs=1e-9)
    assert passage["width_m"] == pytest.approx(0.60)


def test_no_other_gap_between_obstacles_is_narrower_than_150_cm(dxf_union_m: Any) -> None:
    parts = _components(dxf_union_m)
    tree = shapely.STRtree(parts)
    gaps = []
    for i, part in enumerate(parts):
        for j in tree.query(part, predicate="dwithin", distance=1.5):
            if j > i:
                gaps.append(part.distance(parts[j]))
    narrow = [g for g in gaps if g < 1.5 - 1e-9]
    assert narrow == pytest.approx([0.60])


# ---------------------------------------------------------------------------------------------------------------
# the figure-11 situation, checked with a plain 8-connected Dijkstra on a 10 cm grid
CELL_M = 0.10


def _free_cells(obstacles: Any, bounds: tuple[float, ...], clearance_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    minx, miny, maxx, maxy = bounds
    nx, ny = int(round((maxx - minx) / CELL_M)), int(round((maxy - miny) / CELL_M))
    xs, ys = np.meshgrid(minx + (np.arange(nx) + 0.5) * CELL_M, miny + (np.arange(ny) + 0.5) * CELL_M)
    blocked_geometry = obstacles.buffer(clearance_m, quad_segs=8) if clearance_m > 0 else obstacles
    shapely.prepare(blocked_geometry)
    return ~shapely.intersects_xy(blocked_geometry, xs, ys), xs, ys


def _distances_from(free: np.ndarray, xs: np.ndarray, ys: np.ndarray, start: tuple[float, float]) -> np.ndarray:
    ny, nx = free.shape
    index = np.arange(nx * ny).reshape(ny, nx)
    rows, cols, weights = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        x0, x1 = max(0, -dx), nx - max(0, dx)
        ok = free[0:ny - dy, x0:x1] & free[dy:ny, x0 + dx:x1 + dx]
        if dx and dy:  # a diagonal step needs both orthogonal neighbours free
            ok &= free[dy:ny, x0:x1] & free[0:ny - dy, x0 + dx:x1 + dx]
        rows.append(index[0:ny - dy, x0:x1][ok])
        cols.append(index[dy:ny, x0 + dx:x1 + dx][ok])
        weights.append(np.full(rows[-1].size, CELL_M * math.hypot(dx, dy)))
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(nx * ny, nx * ny)).tocsr()
    distance_to_start = np.hypot(xs - start[0], ys - start[1])
    assert free.flat[np.argmin(distance_to_start)], "the start cell is blocked"
    return dijkstra(graph, directed=False, indices=int(np.argmin(distance_to_start))).reshape(ny, nx)


def _probe_distance(distances: np.ndarray, xs: np.ndarray, ys: np.ndarray, xy: tuple[float, float],
                    radius_m: float) -> float:
    return float(np.min(distances[np.hypot(xs - xy[0], ys - xy[1]) <= radius_m]))


def test_the_narrow_passage_is_a_shortcut_only_for_a_point_robot(dxf_union_m: Any, figures: dict[str, Any]) -> None:
    bounds = figures["bounds_m"]
    dock_xy = figures["docks"][next(iter(figures["docks"]))][:2]
    passage = figures["narrow_passage"]
    goal = figures["probes"][passage["shortcut_probe"]]
    plug = Point(passage["centre"]).buffer(passage["width_m"])  # closes the passage

    free_point, xs, ys = _free_cells(dxf_union_m, bounds, 0.0)
    via_passage = _probe_distance(_distances_from(free_point, xs, ys, dock_xy), xs, ys, goal, CELL_M)
    free_plugged, _, _ = _free_cells(dxf_union_m.union(plug), bounds, 0.0)
    without_passage = _probe_distance(_distances_from(free_plugged, xs, ys, dock_xy), xs, ys, goal, CELL_M)
    free_robot, _, _ = _free_cells(dxf_union_m, bounds, 0.45)
    robot = _probe_distance(_distances_from(free_robot, xs, ys, dock_xy), xs, ys, goal, 1.5)

    assert via_passage < 0.5 * without_passage  # the point robot's shortest path uses the passage
    assert math.isfinite(robot)  # the detour exists at 0.45 m clearance ...
    assert robot > 0.9 * without_passage  # ... and the real robot must take it


def test_every_probe_is_reachable_at_robot_clearance(dxf_union_m: Any, figures: dict[str, Any]) -> None:
    free, xs, ys = _free_cells(dxf_union_m, figures["bounds_m"], 0.45)
    dock_xy = figures["docks"][next(iter(figures["docks"]))][:2]
    distances = _distances_from(free, xs, ys, dock_xy)
    unreachable = [a for a, xy in figures["probes"].items()
                   if not math.isfinite(_probe_distance(distances, xs, ys, xy, 1.5))]
    assert unreachable == []
