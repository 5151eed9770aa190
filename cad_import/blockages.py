"""What-if blockages: rectangles added to a :class:`Layout` as obstacles of kind ``blocked``.

``--block x1,y1,x2,y2`` (metres, repeatable) on ``run``, ``alarm``, ``coverage`` and the other planning commands, and
layers with the role ``blocked`` in a layer map, put a blockage on the floor (a fallen pallet, a parked forklift, a
fire). They become obstacles of kind ``blocked`` on the layer :data:`BLOCKED_LAYER` (or their own layer), so that the
grid, the planner, the twin and every map see them like any other obstacle.

>>> from shapely.geometry import box
>>> from cad_import import Layout
>>> lay = Layout.from_polygons({"WALLS": box(0, 0, 10, 0.2).union(box(0, 5, 10, 5.2))})
>>> blocked = with_blockages(lay, [parse_block("2,1,3,2")])
>>> sorted(blocked.obstacles_by_layer), blocked.kind_of(BLOCKED_LAYER).value, round(blocked.obstacles.area, 2)
(['BLOCKED (what-if)', 'WALLS'], 'blocked', 5.0)
"""
from __future__ import annotations

import math
from collections.abc import Sequence

from shapely import union_all
from shapely.geometry import box

from basis.errors import ConfigError
from cad_import.layout import LayerInfo, LayerRole, Layout, ObstacleKind

__all__ = ["BLOCKED_LAYER", "Rect", "parse_block", "with_blockages"]

#: the layer the ``--block`` rectangles are put on
BLOCKED_LAYER = "BLOCKED (what-if)"

#: ``(x1, y1, x2, y2)`` metres, x1 < x2 and y1 < y2
Rect = tuple[float, float, float, float]


def parse_block(text: str, *, flag: str = "--block") -> Rect:
    """``"x1,y1,x2,y2"`` (metres, any two opposite corners) -> ``(minx, miny, maxx, maxy)``.

    >>> parse_block("5, 4, 3, 2")
    (3.0, 2.0, 5.0, 4.0)

    Raises
    ------
    ConfigError
        Naming ``flag``: not four finite numbers, or a rectangle without area.
    """
    parts = [p.strip().removesuffix("m") for p in str(text).split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 4 or not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{flag}: {text!r} is not a rectangle x1,y1,x2,y2 in metres (e.g. 12,20.5,14,21)")
    x1, y1, x2, y2 = values
    rect = (min(x1, x2), min(y1, y2), max(x1, x2), max(y1, y2))
    if rect[2] - rect[0] <= 0 or rect[3] - rect[1] <= 0:
        raise ConfigError(f"{flag}: {text!r} has no area (x1 must differ from x2 and y1 from y2)")
    return rect


def with_blockages(layout: Layout, rects: Sequence[Rect], *, flag: str = "--block", layer: str = BLOCKED_LAYER) -> Layout:
    """``layout`` with the rectangles added as obstacles of kind ``blocked`` on ``layer`` (:data:`BLOCKED_LAYER`).

    The bounds stay the drawing's (a blockage lies on its floor). No rectangles: ``layout`` itself.

    Raises
    ------
    ConfigError
        A rectangle that does not overlap the drawing's bounds (names it and the bounds).
    """
    if not rects:
        return layout
    minx, miny, maxx, maxy = layout.bounds
    boxes = []
    for rect in rects:
        x1, y1, x2, y2 = rect
        if x2 <= minx or x1 >= maxx or y2 <= miny or y1 >= maxy:
            raise ConfigError(f"{flag}: {x1:g},{y1:g},{x2:g},{y2:g} lies outside the drawing (x {minx:.2f} to "
                              f"{maxx:.2f} m, y {miny:.2f} to {maxy:.2f} m)")
        boxes.append(box(max(x1, minx), max(y1, miny), min(x2, maxx), min(y2, maxy)))
    blocked = union_all(boxes)
    existing = layout.obstacles_by_layer.get(layer)
    if existing is not None:
        blocked = union_all([existing, blocked])
    by_layer = {**layout.obstacles_by_layer, layer: blocked}
    layers = {**layout.layers, layer: LayerInfo(layer, LayerRole.OBSTACLE, {},
                                                        f"what-if blockage ({flag})", ObstacleKind.BLOCKED)}
    text = "; ".join(f"{r[0]:g},{r[1]:g},{r[2]:g},{r[3]:g}" for r in rects)
    return Layout(
        obstacles=union_all([layout.obstacles, blocked]),
        bounds=layout.bounds,
        probes=layout.probes,
        docks=layout.docks,
        units=layout.units,
        warnings=(*layout.warnings, f"what-if blockage{'s' if len(rects) > 1 else ''} {text} m added ({flag})"),
        layers=layers,
        obstacles_by_layer=by_layer,
        source=layout.source,
        integrity=layout.integrity,
    )
