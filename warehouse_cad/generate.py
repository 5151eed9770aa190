"""Generate the Firetwin reference warehouse drawing (``warehouse.dxf``) and its two images.

The warehouse is modelled on the warehouse centre of the paper's section 3: a clear floor of 4476 x 4000 cm inside a
24 cm perimeter wall, drawn in centimetres (``$INSUNITS`` = 5) with the origin at the inner lower-left corner.

Everything the drawing holds is first laid out as a plain list of primitives (:func:`warehouse_plan`, centimetres).
The DXF (:func:`build_document`), the binary raster, the colour plan view and the reference figures
(:func:`reference_figures`, metres, computed with shapely from the primitives, never from a DXF reading) are all
derived from that one list, so they cannot disagree.

Run ``python -m warehouse_cad.generate [--out DIR]`` to rewrite ``warehouse.dxf``, ``warehouse.png`` and
``plan_view.png`` (default: this package's folder).
"""
from __future__ import annotations

import argparse
import math
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import ezdxf
import ezdxf.document
import numpy as np
import shapely
from ezdxf.enums import TextEntityAlignment
from PIL import Image, ImageDraw, ImageFont
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

__all__ = [
    "CM_TO_M",
    "RASTER_CELL_CM",
    "Column",
    "Dock",
    "Door",
    "NarrowPassage",
    "Probe",
    "Shelf",
    "WarehousePlan",
    "build_document",
    "main",
    "obstacle_geometry",
    "raster_array",
    "reference_figures",
    "warehouse_plan",
    "write_all",
]

#: drawing unit -> metres
CM_TO_M = 0.01
#: size of one pixel of ``warehouse.png`` in cm (4 cm: the 4524 x 4048 cm obstacle bounds are a whole number of pixels)
RASTER_CELL_CM = 4.0

# ---------------------------------------------------------------------------------------------------------------
# dimensions of the building (cm)
FLOOR_W = 4476.0
FLOOR_H = 4000.0
WALL_T = 24.0
LINE_WALL_W = 5.0  # width the importer gives open curves (line_width_m = 0.05)

SHELF_LEN = 200.0  # block SHELF: 200 x 60 cm, long axis along the block's x, base point at the centre
SHELF_DEPTH = 60.0
AISLE = 150.0
ROW_PITCH = 2 * SHELF_DEPTH + AISLE  # 270: double row + aisle

COLUMN_PITCH = 3 * ROW_PITCH  # 810: the structural grid spacing in x and y
COLUMN_SQUARE = 50.0
COLUMN_DIAMETER = 60.0
# column grid: every column sits 20 cm off a double row's centre line, in place of the shelf on that side
COLUMN_XS = tuple(940.0 + COLUMN_PITCH * k for k in range(5))  # 940 ... 4180
COLUMN_YS = tuple(2290.0 + COLUMN_PITCH * k for k in range(-2, 2))  # 670, 1480, 2290, 3100

# rooms drawn with single LINE walls (centre lines)
OFFICE = (0.0, 0.0, 600.0, 700.0)  # x0, y0, x1, y1
OFFICE_DOOR = (250.0, 400.0)  # opening in the east wall x = 600, from y to y
CHARGING = (0.0, 3450.0, 600.0, 4000.0)
CHARGING_DOOR = (250.0, 400.0)  # opening in the south wall y = 3450, from x to x

# lower block: double rows running north-south (shelves rotated 90 degrees)
LOWER_ROW_X0 = 900.0
LOWER_ROW_COUNT = 10
LOWER_Y0 = 300.0
LOWER_SLOTS = 7  # shelves per row side: y 300 ... 1700

# upper block: double rows running east-west
UPPER_ROW_Y0S = (2250.0, 2520.0, 2790.0, 3060.0, 3330.0)
UPPER_LEFT = (900.0, 6)  # x start, shelves per side; then a 400 cm cross aisle
UPPER_RIGHT = (2500.0, 9)
# the top double row closes the north perimeter aisle; it starts at the charging room wall and has the 60 cm gap
TOP_ROW_Y0 = 3600.0
TOP_ROW_LEFT = (600.0, 5)  # 600 ... 1600
PASSAGE_WIDTH = 60.0
TOP_ROW_RIGHT = (1600.0 + PASSAGE_WIDTH, 13)  # 1660 ... 4260

NOGO_OUTER = (3650.0, 800.0, 3950.0, 1250.0)
NOGO_HOLE = (3750.0, 900.0, 3850.0, 1150.0)

PROBE_XS = tuple(348.0 + 630.0 * i for i in range(7))
PROBE_YS = tuple(250.0 + 720.0 * j for j in range(6))

DOCK_NAME = "DOCK-A"
DOCK_POS = (520.0, 3920.0)  # 80 cm from the north wall and from the east wall of the charging room
DOCK_ROTATION_DEG = 270.0  # facing south, into the room and towards its door
ROBOT_FOOTPRINT = (70.0, 60.0)  # length along the heading, width

LAYERS: dict[str, int] = {  # name -> ACI colour
    "WALLS": 8,
    "DOORS": 3,
    "SHELVES": 30,
    "COLUMNS": 5,
    "NOGO": 1,
    "PROBES": 6,
    "DOCK": 4,
    "TEXT": 7,
    "DIMENSIONS": 2,
}


# ---------------------------------------------------------------------------------------------------------------
# primitives (centimetres, degrees)
@dataclass(frozen=True, slots=True)
class Shelf:
    """One INSERT of block ``SHELF``: centre ``(x, y)`` in cm, ``rotation`` in degrees (0: long axis along x)."""

    x: float
    y: float
    rotation: float


@dataclass(frozen=True, slots=True)
class Column:
    """A structural column centred at ``(x, y)`` cm; ``shape`` is ``"circle"`` (diameter 60) or ``"square"`` (50)."""

    x: float
    y: float
    shape: str


@dataclass(frozen=True, slots=True)
class Door:
    """A door in a LINE wall: hinge point and opening width (cm), swing ARC angles (deg), the open leaf's end (cm)."""

    hinge: tuple[float, float]
    width: float
    start_angle: float
    end_angle: float
    open_end: tuple[float, float]
    robot_passable: bool
    name: str


@dataclass(frozen=True, slots=True)
class Probe:
    """A flame-detector probe: INSERT of ``FLAME_PROBE`` at ``(x, y)`` cm with ATTRIB ``ADDRESS``."""

    address: str
    x: float
    y: float


@dataclass(frozen=True, slots=True)
class Dock:
    """The robot's home: INSERT of ``DOCK`` at ``(x, y)`` cm (robot centre), rotation = home heading in degrees."""

    name: str
    x: float
    y: float
    rotation: float


@dataclass(frozen=True, slots=True)
class NarrowPassage:
    """The 60 cm gap in the top double row: its centre, width (cm) and the probe it is a shortcut to."""

    x: float
    y: float
    width: float
    shortcut_probe: str


@dataclass(frozen=True, slots=True)
class WarehousePlan:
    """Everything the drawing holds, in drawing units (cm) and degrees."""

    wall_rings: tuple[tuple[tuple[float, float], ...], ...]  # closed rings, outer first
    wall_lines: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    doors: tuple[Door, ...]
    shelves: tuple[Shelf, ...]
    columns: tuple[Column, ...]
    nogo_outer: tuple[tuple[float, float], ...]
    nogo_hole: tuple[tuple[float, float], ...]
    probes: tuple[Probe, ...]
    docks: tuple[Dock, ...]
    passage: NarrowPassage
    labels: tuple[tuple[str, float, float, float], ...]  # text, x, y, height


def _rect(x0: float, y0: float, x1: float, y1: float) -> tuple[tuple[float, float], ...]:
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _shelf_blocked(shelf_rect: tuple[float, float, float, float], columns: list[Column]) -> bool:
    """True when a column centre lies in the shelf's footprint (the column replaces that shelf)."""
    x0, y0, x1, y1 = shelf_rect
    return any(x0 <= c.x <= x1 and y0 <= c.y <= y1 for c in columns)


def warehouse_plan() -> WarehousePlan:
    """Lay out the reference warehouse as primitives in centimetres.

    Returns
    -------
    WarehousePlan
        Walls, doors, shelves, columns, no-go zone, probes, dock, the narrow passage and the labels, in drawing
        units (cm) with the origin at the inner lower-left corner of the clear floor.
    """
    inner = _rect(0.0, 0.0, FLOOR_W, FLOOR_H)
    outer = _rect(-WALL_T, -WALL_T, FLOOR_W + WALL_T, FLOOR_H + WALL_T)

    ox0, oy0, ox1, oy1 = OFFICE
    cx0, cy0, cx1, cy1 = CHARGING
    wall_lines = (
        # office: east wall with its door, north wall
        ((ox1, oy0), (ox1, OFFICE_DOOR[0])),
        ((ox1, OFFICE_DOOR[1]), (ox1, oy1)),
        ((ox0, oy1), (ox1, oy1)),
        # battery / charging room: south wall with its door, east wall
        ((cx0, cy0), (CHARGING_DOOR[0], cy0)),
        ((CHARGING_DOOR[1], cy0), (cx1, cy0)),
        ((cx1, cy0), (cx1, cy1)),
    )
    office_w = OFFICE_DOOR[1] - OFFICE_DOOR[0]
    charging_w = CHARGING_DOOR[1] - CHARGING_DOOR[0]
    doors = (
        # office door: hinge at the north end of the opening, swings into the office (west)
        Door(hinge=(ox1, OFFICE_DOOR[1]), width=office_w, start_angle=180.0, end_angle=270.0,
             open_end=(ox1 - office_w, OFFICE_DOOR[1]), robot_passable=True, name="office"),
        # charging room door: hinge at the east end of the opening, swings into the room (north)
        Door(hinge=(CHARGING_DOOR[1], cy0), width=charging_w, start_angle=90.0, end_angle=180.0,
             open_end=(CHARGING_DOOR[1], cy0 + charging_w), robot_passable=True, name="charging room"),
    )

    column_list: list[Column] = []
    for y in COLUMN_YS:
        for x in COLUMN_XS:
            column_list.append(Column(x, y, "square" if y > 2000.0 else "circle"))

    shelves: list[Shelf] = []
    # lower block: north-south double rows, shelves rotated 90 degrees
    for k in range(LOWER_ROW_COUNT):
        xr = LOWER_ROW_X0 + ROW_PITCH * k
        for side in (0, 1):
            sx0 = xr + SHELF_DEPTH * side
            for s in range(LOWER_SLOTS):
                sy0 = LOWER_Y0 + SHELF_LEN * s
                rect = (sx0, sy0, sx0 + SHELF_DEPTH, sy0 + SHELF_LEN)
                if not _shelf_blocked(rect, column_list):
                    shelves.append(Shelf(sx0 + SHELF_DEPTH / 2, sy0 + SHELF_LEN / 2, 90.0))
    # upper block: east-west double rows, then the top row with the narrow passage
    runs = [(y0, x0, n) for y0 in UPPER_ROW_Y0S for (x0, n) in (UPPER_LEFT, UPPER_RIGHT)]
    runs += [(TOP_ROW_Y0, x0, n) for (x0, n) in (TOP_ROW_LEFT, TOP_ROW_RIGHT)]
    for y0, x0, n in runs:
        for side in (0, 1):
            sy0 = y0 + SHELF_DEPTH * side
            for s in range(n):
                sx0 = x0 + SHELF_LEN * s
                rect = (sx0, sy0, sx0 + SHELF_LEN, sy0 + SHELF_DEPTH)
                if not _shelf_blocked(rect, column_list):
                    shelves.append(Shelf(sx0 + SHELF_LEN / 2, sy0 + SHELF_DEPTH / 2, 0.0))

    probes = []
    for j, y in enumerate(PROBE_YS):
        for i, x in enumerate(PROBE_XS):
            probes.append(Probe(f"P-{j * len(PROBE_XS) + i + 1:03d}", x, y))

    gap_x = TOP_ROW_LEFT[0] + SHELF_LEN * TOP_ROW_LEFT[1] + PASSAGE_WIDTH / 2
    gap_y = TOP_ROW_Y0 + SHELF_DEPTH
    # the probe of the north perimeter aisle nearest to the gap
    north_probes = [p for p in probes if p.y > TOP_ROW_Y0 + 2 * SHELF_DEPTH]
    shortcut = min(north_probes, key=lambda p: abs(p.x - gap_x))
    passage = NarrowPassage(gap_x, gap_y, PASSAGE_WIDTH, shortcut.address)

    labels = (
        ("OFFICE", 150.0, 550.0, 40.0),
        ("CHARGING ROOM", 40.0, 3740.0, 30.0),
        ("KEEP OUT", 3660.0, 1290.0, 30.0),
        ("MAIN CROSS AISLE", 1500.0, 1950.0, 50.0),
    )
    return WarehousePlan(
        wall_rings=(outer, inner),
        wall_lines=wall_lines,
        doors=doors,
        shelves=tuple(shelves),
        columns=tuple(column_list),
        nogo_outer=_rect(*NOGO_OUTER),
        nogo_hole=_rect(*NOGO_HOLE),
        probes=tuple(probes),
        docks=(Dock(DOCK_NAME, DOCK_POS[0], DOCK_POS[1], DOCK_ROTATION_DEG),),
        passage=passage,
        labels=labels,
    )


# ---------------------------------------------------------------------------------------------------------------
# DXF
def _define_blocks(doc: ezdxf.document.Drawing) -> None:
    shelf = doc.blocks.new("SHELF", base_point=(0, 0))
    half_l, half_d = SHELF_LEN / 2, SHELF_DEPTH / 2
    shelf.add_lwpolyline(_rect(-half_l, -half_d, half_l, half_d), close=True, dxfattribs={"layer": "0"})

    probe = doc.blocks.new("FLAME_PROBE", base_point=(0, 0))
    probe.add_circle((0, 0), radius=15.0, dxfattribs={"layer": "0"})
    probe.add_line((-10, 0), (10, 0), dxfattribs={"layer": "0"})
    probe.add_line((0, -10), (0, 10), dxfattribs={"layer": "0"})
    probe.add_attdef("ADDRESS", insert=(18, 5), text="P-000", dxfattribs={"layer": "0", "height": 15.0})

    dock = doc.blocks.new("DOCK", base_point=(0, 0))
    length, width = ROBOT_FOOTPRINT
    dock.add_lwpolyline(_rect(-length / 2, -width / 2, length / 2, width / 2), close=True,
                        dxfattribs={"layer": "0"})
    # arrow along the block's +x: the home heading
    dock.add_lwpolyline([(-20, 0), (25, 0)], dxfattribs={"layer": "0"})
    dock.add_lwpolyline([(12, 10), (25, 0), (12, -10)], dxfattribs={"layer": "0"})
    dock.add_attdef("NAME", insert=(-length / 2, width / 2 + 5), text="DOCK", dxfattribs={"layer": "0", "height": 15.0})


def build_document() -> ezdxf.document.Drawing:
    """Build the reference warehouse as an ezdxf document (in memory; nothing is written).

    Returns
    -------
    ezdxf.document.Drawing
        A DXF R2010 document in centimetres (``$INSUNITS`` = 5). The same entities, in the same order and with the
        same handles, on every call.
    """
    plan = warehouse_plan()
    doc = ezdxf.new("R2010", setup=True)
    doc.header["$INSUNITS"] = 5
    doc.header["$MEASUREMENT"] = 1
    for name, colour in LAYERS.items():
        doc.layers.add(name, color=colour)
    _define_blocks(doc)
    msp = doc.modelspace()

    for ring in plan.wall_rings:
        msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": "WALLS"})
    for start, end in plan.wall_lines:
        msp.add_line(start, end, dxfattribs={"layer": "WALLS"})
    for door in plan.doors:
        msp.add_arc(door.hinge, radius=door.width, start_angle=door.start_angle, end_angle=door.end_angle,
                    dxfattribs={"layer": "DOORS"})
        msp.add_line(door.hinge, door.open_end, dxfattribs={"layer": "DOORS"})

    for shelf in plan.shelves:
        msp.add_blockref("SHELF", (shelf.x, shelf.y), dxfattribs={"layer": "SHELVES", "rotation": shelf.rotation})

    half = COLUMN_SQUARE / 2
    for column in plan.columns:
        if column.shape == "circle":
            msp.add_circle((column.x, column.y), radius=COLUMN_DIAMETER / 2, dxfattribs={"layer": "COLUMNS"})
        else:
            msp.add_lwpolyline(_rect(column.x - half, column.y - half, column.x + half, column.y + half), close=True,
                               dxfattribs={"layer": "COLUMNS"})

    hatch = msp.add_hatch(color=1, dxfattribs={"layer": "NOGO", "hatch_style": 0})
    hatch.set_solid_fill(color=1)
    hatch.paths.add_polyline_path(plan.nogo_outer, is_closed=True,
                                  flags=ezdxf.const.BOUNDARY_PATH_EXTERNAL | ezdxf.const.BOUNDARY_PATH_POLYLINE)
    hatch.paths.add_polyline_path(plan.nogo_hole, is_closed=True,
                                  flags=ezdxf.const.BOUNDARY_PATH_OUTERMOST | ezdxf.const.BOUNDARY_PATH_POLYLINE)

    for probe in plan.probes:
        ref = msp.add_blockref("FLAME_PROBE", (probe.x, probe.y), dxfattribs={"layer": "PROBES"})
        ref.add_auto_attribs({"ADDRESS": probe.address})
    for dock in plan.docks:
        ref = msp.add_blockref("DOCK", (dock.x, dock.y), dxfattribs={"layer": "DOCK", "rotation": dock.rotation})
        ref.add_auto_attribs({"NAME": dock.name})

    for text, x, y, height in plan.labels:
        msp.add_text(text, height=height, dxfattribs={"layer": "TEXT"}).set_placement(
            (x, y), align=TextEntityAlignment.LEFT)
    msp.add_mtext(
        "FIRETWIN REFERENCE WAREHOUSE\\PClear floor 4476 x 4000 cm, 24 cm perimeter wall\\P"
        f"Narrow passage {PASSAGE_WIDTH:.0f} cm in the north double row",
        dxfattribs={"layer": "TEXT", "char_height": 40.0, "insert": (0.0, FLOOR_H + WALL_T + 160.0), "width": 2500.0},
    )
    dim_attribs = {"layer": "DIMENSIONS"}
    msp.add_linear_dim(base=(0, -150), p1=(0, 0), p2=(FLOOR_W, 0), dimstyle="EZDXF",
                       dxfattribs=dim_attribs).render()
    msp.add_linear_dim(base=(FLOOR_W + 150, 0), p1=(FLOOR_W, 0), p2=(FLOOR_W, FLOOR_H), angle=90,
                       dimstyle="EZDXF", dxfattribs=dim_attribs).render()
    gap_x0 = plan.passage.x - plan.passage.width / 2
    msp.add_linear_dim(base=(gap_x0, TOP_ROW_Y0 + 2 * SHELF_DEPTH + 60), p1=(gap_x0, TOP_ROW_Y0 + 2 * SHELF_DEPTH),
                       p2=(gap_x0 + plan.passage.width, TOP_ROW_Y0 + 2 * SHELF_DEPTH), dimstyle="EZDXF",
                       dxfattribs=dim_attribs).render()
    msp.add_linear_dim(base=(LOWER_ROW_X0, 200), p1=(LOWER_ROW_X0 + 2 * SHELF_DEPTH, LOWER_Y0),
                       p2=(LOWER_ROW_X0 + ROW_PITCH, LOWER_Y0), dimstyle="EZDXF", dxfattribs=dim_attribs).render()
    return doc


# ---------------------------------------------------------------------------------------------------------------
# geometry in metres (independent of any DXF reading)
def _shelf_polygon_cm(shelf: Shelf) -> Polygon:
    half_l, half_d = SHELF_LEN / 2, SHELF_DEPTH / 2
    if shelf.rotation % 180.0 == 90.0:
        half_l, half_d = half_d, half_l
    elif shelf.rotation % 180.0 != 0.0:  # pragma: no cover - the plan only uses 0 and 90 degrees
        raise ValueError(f"shelf rotation {shelf.rotation} is not a multiple of 90 degrees")
    return shapely.box(shelf.x - half_l, shelf.y - half_d, shelf.x + half_l, shelf.y + half_d)


def _obstacle_geometry_cm() -> dict[str, BaseGeometry]:
    """Per-layer obstacle geometry in drawing units (cm).

    Built in centimetres, where every corner is an exact binary fraction, so shelves that touch back to back share
    their edge exactly and merge in the union (in metres, ``22.8 + 0.3 != 23.4 - 0.3`` leaves hairline slivers).
    """
    plan = warehouse_plan()
    outer, inner = plan.wall_rings
    walls = [Polygon(outer, [inner])]
    for start, end in plan.wall_lines:
        walls.append(LineString((start, end)).buffer(LINE_WALL_W / 2, cap_style="square", join_style="mitre"))
    columns: list[Polygon] = []
    half_sq = COLUMN_SQUARE / 2
    for c in plan.columns:
        if c.shape == "circle":
            columns.append(Point(c.x, c.y).buffer(COLUMN_DIAMETER / 2, quad_segs=256))
        else:
            columns.append(shapely.box(c.x - half_sq, c.y - half_sq, c.x + half_sq, c.y + half_sq))
    return {
        "WALLS": unary_union(walls),
        "SHELVES": unary_union([_shelf_polygon_cm(s) for s in plan.shelves]),
        "COLUMNS": unary_union(columns),
        "NOGO": Polygon(plan.nogo_outer, [plan.nogo_hole]),
    }


def _to_metres(geometry: BaseGeometry) -> BaseGeometry:
    return shapely.transform(geometry, lambda coords: coords * CM_TO_M)


def obstacle_geometry() -> dict[str, BaseGeometry]:
    """The obstacle geometry of each obstacle layer, in metres, each valid and unioned within the layer.

    LINE walls are buffered to the importer's default 5 cm width with square caps and mitre joins; circles are
    polygons of 1024 vertices. The geometry is built and unioned in centimetres and scaled to metres afterwards.

    Returns
    -------
    dict[str, shapely Polygon or MultiPolygon]
        ``{"WALLS": ..., "SHELVES": ..., "COLUMNS": ..., "NOGO": ...}`` in metres.
    """
    return {layer: _to_metres(geometry) for layer, geometry in _obstacle_geometry_cm().items()}


def _obstacle_union_cm() -> BaseGeometry:
    return unary_union(list(_obstacle_geometry_cm().values()))


def reference_figures() -> dict[str, Any]:
    """Figures of the reference warehouse, computed with shapely from the generator's own primitives (metres).

    Returns
    -------
    dict
        ``shelf_count`` (int), ``obstacle_area_m2`` (float, m^2, area of the union of all obstacles),
        ``probe_count``, ``dock_count`` (int), ``bounds_m`` ((minx, miny, maxx, maxy) of the obstacles, m),
        ``probes`` ({address: (x_m, y_m)}), ``docks`` ({name: (x_m, y_m, heading_rad)}, heading in (-pi, pi]),
        ``narrow_passage`` ({"centre": (x_m, y_m), "width_m": float, "shortcut_probe": address}).
    """
    plan = warehouse_plan()
    union_cm = _obstacle_union_cm()
    minx, miny, maxx, maxy = (v * CM_TO_M for v in union_cm.bounds)
    docks = {}
    for d in plan.docks:
        heading = math.atan2(math.sin(math.radians(d.rotation)), math.cos(math.radians(d.rotation)))
        docks[d.name] = (d.x * CM_TO_M, d.y * CM_TO_M, heading)
    return {
        "shelf_count": len(plan.shelves),
        "obstacle_area_m2": float(union_cm.area) * CM_TO_M**2,
        "probe_count": len(plan.probes),
        "dock_count": len(plan.docks),
        "bounds_m": (float(minx), float(miny), float(maxx), float(maxy)),
        "probes": {p.address: (p.x * CM_TO_M, p.y * CM_TO_M) for p in plan.probes},
        "docks": docks,
        "narrow_passage": {
            "centre": (plan.passage.x * CM_TO_M, plan.passage.y * CM_TO_M),
            "width_m": plan.passage.width * CM_TO_M,
            "shortcut_probe": plan.passage.shortcut_probe,
        },
    }


# ---------------------------------------------------------------------------------------------------------------
# images
def raster_array() -> np.ndarray:
    """The binary raster of the obstacles: ``True`` = obstacle.

    The image covers exactly the obstacle bounds (the outer faces of the perimeter wall) with square pixels of
    :data:`RASTER_CELL_CM` cm; a pixel is an obstacle when its centre lies in (or on) an obstacle.

    Returns
    -------
    numpy.ndarray of bool, shape (height_px, width_px)
        Image order: row 0 is the top (north) edge, column 0 the west edge.
    """
    union = _obstacle_union_cm()
    minx, miny, maxx, maxy = union.bounds
    cell = RASTER_CELL_CM
    width_px = int(round((maxx - minx) / cell))
    height_px = int(round((maxy - miny) / cell))
    xs = minx + (np.arange(width_px) + 0.5) * cell
    ys = maxy - (np.arange(height_px) + 0.5) * cell
    grid_x, grid_y = np.meshgrid(xs, ys)
    shapely.prepare(union)
    return np.asarray(shapely.intersects_xy(union, grid_x, grid_y), dtype=bool)


def _write_raster(path: Path) -> None:
    occupied = raster_array()
    pixels = np.where(occupied, 0, 255).astype(np.uint8)
    Image.fromarray(pixels).convert("1").save(path, optimize=False)


_PLAN_SCALE = 30.0  # pixels per metre of the plan view
_PLAN_MARGIN = 60  # pixels


def _plan_view(path: Path) -> None:
    plan = warehouse_plan()
    layers = obstacle_geometry()
    minx, miny = -WALL_T * CM_TO_M, -WALL_T * CM_TO_M
    maxx, maxy = (FLOOR_W + WALL_T) * CM_TO_M, (FLOOR_H + WALL_T) * CM_TO_M
    width = int(math.ceil((maxx - minx) * _PLAN_SCALE)) + 2 * _PLAN_MARGIN
    height = int(math.ceil((maxy - miny) * _PLAN_SCALE)) + 2 * _PLAN_MARGIN + 40
    image = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=12)
    font_big = ImageFont.load_default(size=18)

    def px(x_m: float, y_m: float) -> tuple[float, float]:
        return (_PLAN_MARGIN + (x_m - minx) * _PLAN_SCALE, height - _PLAN_MARGIN - (y_m - miny) * _PLAN_SCALE)

    def fill_geometry(geom: BaseGeometry, fill: tuple[int, int, int], outline: tuple[int, int, int] | None) -> None:
        polygons = list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]
        for polygon in polygons:
            draw.polygon([px(x, y) for x, y in polygon.exterior.coords], fill=fill, outline=outline)
            for interior in polygon.interiors:
                draw.polygon([px(x, y) for x, y in interior.coords], fill=(255, 255, 255), outline=outline)

    # walls first: their hole (the floor) is painted white, everything else goes on top
    fill_geometry(layers["WALLS"], (70, 70, 70), None)
    fill_geometry(layers["NOGO"], (240, 110, 110), (170, 0, 0))
    fill_geometry(layers["SHELVES"], (236, 178, 92), (150, 95, 20))
    fill_geometry(layers["COLUMNS"], (40, 70, 170), None)
    for start, end in plan.wall_lines:  # 5 cm walls are thinner than two pixels: draw them as lines
        draw.line([px(start[0] * CM_TO_M, start[1] * CM_TO_M), px(end[0] * CM_TO_M, end[1] * CM_TO_M)],
                  fill=(70, 70, 70), width=4)

    for door in plan.doors:
        hx, hy = door.hinge
        r = door.width * CM_TO_M * _PLAN_SCALE
        cx, cy = px(hx * CM_TO_M, hy * CM_TO_M)
        # PIL angles run clockwise in image space: negate the CAD angles
        draw.arc((cx - r, cy - r, cx + r, cy + r), start=-door.end_angle, end=-door.start_angle, fill=(0, 150, 0),
                 width=2)
        draw.line([px(hx * CM_TO_M, hy * CM_TO_M), px(door.open_end[0] * CM_TO_M, door.open_end[1] * CM_TO_M)],
                  fill=(0, 150, 0), width=2)

    gap = plan.passage
    gx, gy = px(gap.x * CM_TO_M, gap.y * CM_TO_M)
    half = gap.width / 2 * CM_TO_M * _PLAN_SCALE + 6
    draw.rectangle((gx - half, gy - 30, gx + half, gy + 30), outline=(220, 0, 160), width=3)
    draw.text((gx + half + 4, gy - 8), f"{gap.width:.0f} cm passage", fill=(220, 0, 160), font=font_big)

    for probe in plan.probes:
        x, y = px(probe.x * CM_TO_M, probe.y * CM_TO_M)
        colour = (220, 0, 160) if probe.address == gap.shortcut_probe else (200, 0, 0)
        draw.ellipse((x - 6, y - 6, x + 6, y + 6), fill=colour, outline=(90, 0, 0))
        draw.text((x + 8, y - 16), probe.address, fill=(120, 0, 0), font=font)

    for dock in plan.docks:
        x, y = dock.x * CM_TO_M, dock.y * CM_TO_M
        heading = math.radians(dock.rotation)
        length, width_r = ROBOT_FOOTPRINT[0] * CM_TO_M, ROBOT_FOOTPRINT[1] * CM_TO_M
        c, s = math.cos(heading), math.sin(heading)
        corners = [(x + c * a - s * b, y + s * a + c * b) for a, b in
                   ((-length / 2, -width_r / 2), (length / 2, -width_r / 2), (length / 2, width_r / 2),
                    (-length / 2, width_r / 2))]
        draw.polygon([px(*p) for p in corners], fill=(0, 160, 200), outline=(0, 70, 110))
        tip = (x + c * 0.7, y + s * 0.7)
        draw.line([px(x, y), px(*tip)], fill=(0, 70, 110), width=3)
        draw.text((px(x, y)[0] - 60, px(x, y)[1] + 26), dock.name, fill=(0, 70, 110), font=font_big)

    for text, x, y, _height in plan.labels:
        draw.text(px(x * CM_TO_M, y * CM_TO_M), text, fill=(0, 0, 0), font=font_big)

    legend = [("walls", (70, 70, 70)), ("shelves", (236, 178, 92)), ("columns", (40, 70, 170)),
              ("no-go", (240, 110, 110)), ("doors", (0, 150, 0)), ("probes", (200, 0, 0)), ("dock", (0, 160, 200)),
              ("60 cm passage / its shortcut probe", (220, 0, 160))]
    lx = _PLAN_MARGIN
    for name, colour in legend:
        draw.rectangle((lx, 14, lx + 16, 30), fill=colour)
        draw.text((lx + 22, 13), name, fill=(0, 0, 0), font=font_big)
        lx += 40 + int(draw.textlength(name, font=font_big))
    scale_y = height - 25
    draw.line([(_PLAN_MARGIN, scale_y), (_PLAN_MARGIN + 10 * _PLAN_SCALE, scale_y)], fill=(0, 0, 0), width=3)
    draw.text((_PLAN_MARGIN + 10 * _PLAN_SCALE + 8, scale_y - 10), "10 m", fill=(0, 0, 0), font=font_big)
    image.save(path, optimize=False)


def write_all(out_dir: Path) -> None:
    """Write ``warehouse.dxf``, ``warehouse.png`` and ``plan_view.png`` into ``out_dir`` (created if missing).

    Parameters
    ----------
    out_dir : pathlib.Path
        Target folder.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # fixed $TDCREATE/$TDUPDATE, GUIDs and writer stamp: regenerating an unchanged drawing gives the same bytes
    previous = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        doc = build_document()
        # ezdxf adds a CLASS per entity type in use while saving, iterating a set (order varies with the hash seed):
        # register them now, in a sorted order, so the save finds them all present and keeps that order
        doc.classes.add_required_classes(doc.dxfversion)
        doc.classes.classes = OrderedDict(sorted(doc.classes.classes.items()))
        doc.saveas(out_dir / "warehouse.dxf")
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = previous
    _write_raster(out_dir / "warehouse.png")
    _plan_view(out_dir / "plan_view.png")


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m warehouse_cad.generate [--out DIR]``."""
    parser = argparse.ArgumentParser(prog="python -m warehouse_cad.generate", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent,
                        help="output folder (default: the warehouse_cad package folder)")
    args = parser.parse_args(argv)
    write_all(args.out)
    figures = reference_figures()
    print(f"wrote {args.out / 'warehouse.dxf'}: {figures['shelf_count']} shelves, "
          f"{figures['obstacle_area_m2']:.3f} m^2 of obstacles, {figures['probe_count']} probes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
