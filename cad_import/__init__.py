"""DXF drawings and raster images to a :class:`Layout` of polygon obstacles in world metres.

>>> from pathlib import Path
>>> import cad_import
>>> drawing = Path(cad_import.__file__).resolve().parents[1] / "warehouse_cad" / "warehouse.dxf"
>>> layout = cad_import.load_layout(drawing)
>>> layout.units, len(layout.probes), layout.integrity.clean
('cm', 42, True)

A drawing that lost geometry in the import (damaged file, non-finite or unreadable entities, ...) or that has layers
with geometry and no role raises :class:`InputIntegrityError` unless the caller decides (``accept_damaged=True``,
``unassigned="ignore"|"obstacle"``, explicit ``obstacle_layers``); ``Layout.integrity`` records the decision.
"""
from __future__ import annotations

from cad_import.budgets import BUDGETS_ENV, ImportBudgets
from cad_import.dxf_reader import DrawingLayers, load_layout, read_layers
from cad_import.errors import CadImportError
from cad_import.integrity import InputIntegrityError, Unassigned
from cad_import.layer_map import LAYER_MAP_NAME, LayerMap, LayerMapEntry, find_layer_map, read_layer_map, write_layer_map
from cad_import.layout import Integrity, LayerInfo, LayerRole, Layout, ObstacleKind, obstacle_kind
from cad_import.raster import load_image

__all__ = [
    "BUDGETS_ENV",
    "LAYER_MAP_NAME",
    "CadImportError",
    "DrawingLayers",
    "ImportBudgets",
    "InputIntegrityError",
    "Integrity",
    "LayerInfo",
    "LayerMap",
    "LayerMapEntry",
    "LayerRole",
    "Layout",
    "ObstacleKind",
    "Unassigned",
    "find_layer_map",
    "load_image",
    "load_layout",
    "obstacle_kind",
    "read_layer_map",
    "read_layers",
    "write_layer_map",
]
