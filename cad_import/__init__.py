"""DXF drawings and raster images to a :class:`Layout` of polygon obstacles in world metres.

>>> from cad_import import load_layout, CadImportError   # doctest: +SKIP
>>> layout = load_layout("warehouse_cad/warehouse.dxf")   # doctest: +SKIP
"""
from __future__ import annotations

from cad_import.dxf_reader import DrawingLayers, load_layout, read_layers
from cad_import.errors import CadImportError
from cad_import.layout import LayerInfo, LayerRole, Layout, ObstacleKind, obstacle_kind
from cad_import.raster import load_image

__all__ = [
    "CadImportError",
    "DrawingLayers",
    "LayerInfo",
    "LayerRole",
    "Layout",
    "ObstacleKind",
    "obstacle_kind",
    "load_layout",
    "load_image",
    "read_layers",
]

