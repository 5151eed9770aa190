"""Maps for other tools: a Nav2 ``map_server`` occupancy map (PGM + YAML) and GeoJSON of the imported layout.

Both write in metres, in the drawing's world frame, atomically (:func:`basis.atomic.write_atomic`).

Nav2 map format (``nav2_map_server``): ``map.pgm`` is a binary 8-bit greyscale image (``P5``) whose first row is the
*top* of the map (the highest y), ``map.yaml`` gives ``resolution`` (m per pixel) and ``origin`` (the world pose
``[x, y, yaw]`` of the lower-left pixel's lower-left corner). With ``mode: trinary`` and ``negate: 0`` a pixel
value ``v`` has occupancy ``p = (255 - v) / 255``: occupied above ``occupied_thresh``, free below ``free_thresh``.
We write occupied cells as 0 (black) and free cells as 254 (white).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from basis.atomic import write_atomic
from basis.checks import check_finite
from basis.errors import ConfigError
from cad_import import Layout, obstacle_kind
from reports.writer import ReportError

#: PGM value of an occupied cell (p = 1.0)
OCCUPIED_VALUE = 0
#: PGM value of a free cell (p = 1/255, below free_thresh)
FREE_VALUE = 254
#: Nav2 thresholds written into the YAML
OCCUPIED_THRESH = 0.65
FREE_THRESH = 0.25


def pgm_bytes(blocked: ArrayLike) -> bytes:
    """The binary PGM (``P5``, maxval 255) of a ``[row, col]`` grid, rows flipped so that image row 0 is the top.

    Examples
    --------
    >>> data = pgm_bytes(np.array([[True, False], [False, False]]))  # cell [0, 0] is at the bottom left
    >>> data[:11], list(data[11:])
    (b'P5\\n2 2\\n255\\n', [254, 254, 0, 254])
    """
    grid = np.asarray(blocked, dtype=bool)
    height, width = grid.shape
    pixels = np.where(grid[::-1, :], OCCUPIED_VALUE, FREE_VALUE).astype(np.uint8)
    return f"P5\n{width} {height}\n255\n".encode("ascii") + pixels.tobytes()


def ros_yaml_text(image: str, *, cell_m: float, origin_xy: tuple[float, float]) -> str:
    """The ``map.yaml`` text (one ``key: value`` per line, flow list for the origin).

    Examples
    --------
    >>> print(ros_yaml_text("map.pgm", cell_m=0.05, origin_xy=(-1.5, 2.0)), end="")
    image: map.pgm
    mode: trinary
    resolution: 0.05
    origin: [-1.5, 2.0, 0.0]
    negate: 0
    occupied_thresh: 0.65
    free_thresh: 0.25
    """
    return (
        f"image: {image}\n"
        "mode: trinary\n"
        f"resolution: {float(cell_m)!r}\n"
        f"origin: [{float(origin_xy[0])!r}, {float(origin_xy[1])!r}, 0.0]\n"
        "negate: 0\n"
        f"occupied_thresh: {OCCUPIED_THRESH}\n"
        f"free_thresh: {FREE_THRESH}\n"
    )


def write_ros_map(
    blocked: ArrayLike,
    *,
    cell_m: float,
    origin_xy: tuple[float, float],
    out_dir: str | os.PathLike[str],
    name: str = "map",
) -> tuple[Path, Path]:
    """Write ``out_dir/name.pgm`` and ``out_dir/name.yaml`` for Nav2's ``map_server``.

    Parameters
    ----------
    blocked : (H, W) bool array
        Occupancy indexed ``[row, col]``, row along +y, col along +x (True = occupied), as
        :attr:`planner.OccupancyGrid.blocked`.
    cell_m : float
        Cell edge (m), the map's ``resolution``.
    origin_xy : (float, float)
        World ``(x, y)`` (m) of the lower-left corner of cell ``[0, 0]`` (:attr:`planner.OccupancyGrid.origin_xy`).
    out_dir : path
        Folder to write into (created).
    name : str
        File stem; the YAML's ``image`` names the PGM relative to the YAML.

    Returns
    -------
    (Path, Path)
        The PGM and the YAML file.

    Raises
    ------
    ConfigError
        For a grid that is not 2-D or empty, a non-positive cell size, a non-finite origin or an unusable name.
    ReportError
        If the folder cannot be written.
    """
    grid = np.asarray(blocked)
    if grid.ndim != 2 or grid.size == 0:
        raise ConfigError(f"blocked: expected a non-empty 2-D [row, col] array, got shape {grid.shape}")
    if grid.dtype != np.bool_:
        raise ConfigError(f"blocked: expected a bool array, got dtype {grid.dtype}")
    cell = check_finite(cell_m, "cell_m", positive=True)
    try:
        x0, y0 = (check_finite(v, "origin_xy") for v in origin_xy)
    except (TypeError, ValueError) as error:
        if isinstance(error, ConfigError):
            raise
        raise ConfigError(f"origin_xy: expected (x, y) in metres, got {origin_xy!r}") from None
    if not name or "/" in name or "\\" in name or name.startswith(".") or any(ord(c) < 32 for c in name):
        raise ConfigError(f"name: {name!r} is not a plain file name")
    out = Path(out_dir)
    pgm_path, yaml_path = out / f"{name}.pgm", out / f"{name}.yaml"
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(pgm_path, pgm_bytes(grid))
        write_atomic(yaml_path, ros_yaml_text(pgm_path.name, cell_m=cell, origin_xy=(x0, y0)))
    except OSError as exc:
        raise ReportError(f"{out}: cannot write the map: {exc.strerror or exc}") from exc
    return pgm_path, yaml_path


def _coords(coords: Any) -> list[list[float]]:
    return [[round(float(x), 6), round(float(y), 6)] for x, y, *_ in coords]


def _polygons(geometry: Any) -> list[Any]:
    if geometry is None or getattr(geometry, "is_empty", True):
        return []
    kind = getattr(geometry, "geom_type", "")
    if kind == "Polygon":
        return [geometry]
    if kind in ("MultiPolygon", "GeometryCollection"):
        return [polygon for part in geometry.geoms for polygon in _polygons(part)]
    return []


def obstacle_polygons(layout: Layout) -> list[tuple[str, Any]]:
    """Every obstacle polygon with its layer, as ``layout.geojson`` writes them (one count for ``import``, the report
    and the GeoJSON: polygons of different layers that touch are counted apart)."""
    by_layer = dict(layout.obstacles_by_layer) or {"obstacles": layout.obstacles}
    return [(layer, polygon) for layer, geometry in sorted(by_layer.items()) for polygon in _polygons(geometry)]


def geojson_dict(layout: Layout) -> dict[str, Any]:
    """The layout as a GeoJSON ``FeatureCollection`` in the drawing's world metres (not WGS84 longitude/latitude).

    Features: one ``Polygon`` per obstacle polygon (properties ``role: "obstacle"``, ``layer``, ``kind``), one
    ``Point`` per probe (``role: "probe"``, ``address``) and per dock (``role: "dock"``, ``name``, ``heading_rad``).
    The collection carries ``"units": "m"`` and the drawing's ``source`` as foreign members.
    """
    features: list[dict[str, Any]] = []
    for layer, polygon in obstacle_polygons(layout):
        rings = [_coords(polygon.exterior.coords), *(_coords(r.coords) for r in polygon.interiors)]
        features.append({
            "type": "Feature",
            "geometry": {"type": "Polygon", "coordinates": rings},
            "properties": {"role": "obstacle", "layer": layer, "kind": obstacle_kind(layer).value},
        })
    for address, (x, y) in sorted(layout.probes.items()):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [round(float(x), 6), round(float(y), 6)]},
            "properties": {"role": "probe", "address": address},
        })
    for dock, (x, y, heading) in sorted(layout.docks.items()):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [round(float(x), 6), round(float(y), 6)]},
            "properties": {"role": "dock", "name": dock, "heading_rad": round(float(heading), 6)},
        })
    for feature in features:  # JSON has no NaN: refuse rather than write an unreadable file
        if any(not math.isfinite(v) for v in _flatten(feature["geometry"]["coordinates"])):
            raise ConfigError(f"layout: non-finite coordinate in {feature['properties']}")
    return {"type": "FeatureCollection", "units": "m", "source": layout.source, "features": features}


def _flatten(value: Any) -> list[float]:
    if isinstance(value, (int, float)):
        return [float(value)]
    return [v for item in value for v in _flatten(item)]


def write_geojson(layout: Layout, path: str | os.PathLike[str]) -> Path:
    """Write :func:`geojson_dict` of ``layout`` to ``path`` atomically and return the path.

    Raises
    ------
    ReportError
        If the file cannot be written.
    """
    target = Path(path)
    text = json.dumps(geojson_dict(layout), indent=1, allow_nan=False) + "\n"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(target, text)
    except OSError as exc:
        raise ReportError(f"{target}: cannot write the GeoJSON: {exc.strerror or exc}") from exc
    return target
