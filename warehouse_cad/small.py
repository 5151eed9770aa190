"""Small drawings built in code (metres): the review's rows of racks with aisles, a corridor of baffles (a zigzag of
S-turns) and two rooms joined by a door, as ``benchmarks/bench_tracking.py`` and the tests build them; and the
pieces to draw others (a document with the ``DOCK`` and ``PROBE`` blocks, rectangles, walls, a dock, a probe)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import ezdxf

__all__ = ["aisles", "build_drawing", "dock", "door", "new_drawing", "probe", "rect", "walls", "zigzag"]


def new_drawing() -> Any:
    """A drawing in metres with the layers ``WALLS``, ``RACKS``, ``DOCK`` and ``PROBES`` and the blocks ``DOCK``
    (attribute ``NAME``) and ``PROBE`` (attribute ``ADDRESS``)."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    for name in ("WALLS", "RACKS", "DOCK", "PROBES"):
        doc.layers.add(name)
    block = doc.blocks.new("DOCK")
    block.add_lwpolyline([(-0.3, -0.3), (0.3, -0.3), (0.3, 0.3), (-0.3, 0.3)], close=True)
    block.add_attdef("NAME", (0, 0))
    block = doc.blocks.new("PROBE")
    block.add_circle((0, 0), 0.1)
    block.add_attdef("ADDRESS", (0, 0))
    return doc


def rect(msp: Any, x0: float, y0: float, x1: float, y1: float, layer: str) -> None:
    """A closed rectangle on ``layer``."""
    msp.add_lwpolyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], close=True, dxfattribs={"layer": layer})


def walls(msp: Any, w: float, h: float, t: float = 0.2) -> None:
    """The outer walls of a ``w`` x ``h`` floor from the origin, ``t`` thick outside it."""
    rect(msp, -t, -t, w + t, h + t, "WALLS")
    rect(msp, 0, 0, w, h, "WALLS")


def dock(msp: Any, x: float, y: float, deg: float, name: str = "DOCK-A") -> None:
    """A dock at ``(x, y)`` facing ``deg`` degrees."""
    msp.add_blockref("DOCK", (x, y), dxfattribs={"layer": "DOCK", "rotation": deg}).add_attrib("NAME", name, (x, y))


def probe(msp: Any, x: float, y: float, address: str) -> None:
    """A probe at ``(x, y)``."""
    msp.add_blockref("PROBE", (x, y), dxfattribs={"layer": "PROBES"}).add_attrib("ADDRESS", address, (x, y))


def aisles(path: Path, aisle: float, cross: float, n_rows: int = 3, rack_len: float = 10.0,
           rack_depth: float = 1.2) -> Path:
    """Rows of racks separated by aisles ``aisle`` wide, cross aisles ``cross`` wide at both ends; the dock in the
    lower-left cross aisle facing +y, probes in each aisle's middle and far end."""
    doc = new_drawing()
    msp = doc.modelspace()
    w, h = rack_len + 2 * cross, aisle + n_rows * (rack_depth + aisle)
    walls(msp, w, h)
    y = aisle
    for _ in range(n_rows):
        rect(msp, cross, y, cross + rack_len, y + rack_depth, "RACKS")
        y += rack_depth + aisle
    dock(msp, cross / 2, aisle / 2 + 0.3, 90)
    y, k = aisle / 2, 1
    for _ in range(n_rows + 1):
        probe(msp, cross + rack_len / 2, y, f"P-{k:03d}")
        probe(msp, cross + rack_len - 0.5, y, f"P-{k + 1:03d}")
        k, y = k + 2, y + rack_depth + aisle
    doc.saveas(path)
    return path


def zigzag(path: Path, gap: float, corridor: float, baffles: int = 4, pitch: float = 2.5) -> Path:
    """A corridor ``corridor`` wide with baffles from the bottom and the top wall in turn, each leaving a gap of
    ``gap``: an S-turn at every baffle. Probes after the 1st, 3rd and last baffle."""
    doc = new_drawing()
    msp = doc.modelspace()
    w, h, t = pitch * (baffles + 1), corridor, 0.3
    walls(msp, w, h)
    for i in range(baffles):
        x = pitch * (i + 1)
        rect(msp, x - t / 2, 0 if i % 2 == 0 else gap, x + t / 2, h - gap if i % 2 == 0 else h, "RACKS")
    dock(msp, pitch / 2, h / 2, 0)
    for j, i in enumerate((1, 3, baffles)):
        probe(msp, pitch * (i + 0.5), h / 2, f"P-{j + 1:03d}")
    doc.saveas(path)
    return path


def door(path: Path, door_w: float, room: float = 8.0, wall_t: float = 0.25) -> Path:
    """Two rooms side by side joined by a door ``door_w`` wide near the top, a rack right behind it (a turn after the
    door); the dock in room 1, probes in room 2."""
    doc = new_drawing()
    msp = doc.modelspace()
    w, h = 2 * room + wall_t, room
    walls(msp, w, h)
    dy0 = h - 1.0 - door_w
    rect(msp, room, 0, room + wall_t, dy0, "WALLS")
    rect(msp, room, dy0 + door_w, room + wall_t, h, "WALLS")
    rect(msp, room + wall_t + 1.4, 1.0, room + wall_t + 2.4, h - 0.3, "RACKS")
    dock(msp, 1.5, 1.5, 0)
    for address, (x, y) in (("P-001", (0.7, 1.0)), ("P-002", (5.0, 1.0)), ("P-003", (5.0, h - 1.0))):
        probe(msp, room + wall_t + x, y, address)
    doc.saveas(path)
    return path


def build_drawing(kind: str, width: float, length_m: float, path: Path) -> Path:
    """One of the small drawings, ``width`` the aisle, gap or door width (metres)."""
    if kind == "aisles":
        aisles(path, width, width + 0.6 * length_m)
    elif kind == "zigzag":
        zigzag(path, width, 2 * width + 0.4, pitch=max(2.0, length_m + 1.2))
    else:
        door(path, width)
    return path
