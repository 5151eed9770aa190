"""Layouts built in code where the resilience answer is known (shared by the passage and resilience tests)."""
from __future__ import annotations

import math

from shapely.geometry import box

from cad_import import Layout


def outer_walls(width: float, height: float, thickness: float = 0.2):  # type: ignore[no-untyped-def]
    return box(-thickness, -thickness, width + thickness, height + thickness).difference(box(0, 0, width, height))


def two_doors() -> Layout:
    """Two 10 x 10 m rooms; the partition at x 10 has two 1.6 m doors (y 2.0-3.6 and 6.4-8.0). Dock in the west
    room, three probes in the east room: blocking either door keeps every probe."""
    partition = box(9.9, 0, 10.1, 2.0).union(box(9.9, 3.6, 10.1, 6.4)).union(box(9.9, 8.0, 10.1, 10))
    return Layout.from_polygons(
        {"WALLS": outer_walls(20, 10).union(partition)},
        probes={"P-001": (16.0, 2.0), "P-002": (16.0, 8.0), "P-003": (17.0, 5.0)},
        docks={"DOCK-A": (3.0, 5.0, 0.0)},
    )


def dead_end() -> Layout:
    """A hall (y 0-3 and x 0-5) with a dead-end aisle 1.6 m wide (y 6.0-7.6, x 5-20) between two shelf rows,
    closed by the east wall. P-END is at the aisle's end (15 m in, over 3 m from the hall), P-HALL in the hall near the dock (no blockage can cut it off)."""
    shelves = box(5, 3, 20, 6).union(box(5, 7.6, 20, 10))
    return Layout.from_polygons(
        {"WALLS": outer_walls(20, 10), "SHELVES": shelves},
        probes={"P-END": (18.5, 6.8), "P-HALL": (4.0, 1.0)},
        docks={"DOCK-A": (2.0, 2.0, math.pi / 2)},
    )


def dock_door(dock_x: float) -> Layout:
    """Two 8 x 8 m rooms joined by one 1.2 m door (y 3.4-4.6) in a 0.25 m wall at x 8.0-8.25; the dock at
    (``dock_x``, 4.0) facing the door, in the west room. P-001 and P-002 are in the east room (the door is their
    only way: a single point of failure wherever the dock stands), P-003 in the dock's own room."""
    wall = box(8.0, 0, 8.25, 3.4).union(box(8.0, 4.6, 8.25, 8.0))
    return Layout.from_polygons(
        {"WALLS": outer_walls(16.25, 8.0).union(wall)},
        probes={"P-001": (13.25, 4.0), "P-002": (14.25, 1.5), "P-003": (2.0, 2.0)},
        docks={"DOCK-A": (dock_x, 4.0, 0.0)},
    )
