"""DXF drawings and raster images to a :class:`Layout` of polygon obstacles in world metres.

>>> from cad_import import load_layout, CadImportError   # doctest: +SKIP
>>> layout = load_layout("warehouse_cad/warehouse.dxf")   # doctest: +SKIP
"""
from __future__ import annotations

from cad_import.errors import CadImportError
from cad_import.layout import LayerInfo, LayerRole, Layout, ObstacleKind, obstacle_kind

__all__ = [
    "CadImportError",
    "LayerInfo",
    "LayerRole",
    "Layout",
    "ObstacleKind",
    "obstacle_kind",
    "load_layout",
    "load_image",
]

try:  # the readers are added by the importer work; keep the value types importable meanwhile
    from cad_import.dxf_reader import load_layout  # noqa: F401
    from cad_import.raster import load_image  # noqa: F401
except ImportError:  # pragma: no cover - removed once the readers land
    pass
