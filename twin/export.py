"""Export the extruded scene for a look: :func:`export_scene` writes ``.glb`` or ``.obj`` with trimesh."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import trimesh

from cad_import.layout import Layout
from basis.atomic import write_atomic
from basis.errors import ConfigError
from twin.scene import extrude_layer, resolve_heights

_COLOURS = {
    "shelf": (200, 140, 40, 255),
    "wall": (150, 150, 150, 255),
    "column": (90, 90, 110, 255),
    "nogo": (220, 40, 40, 255),
    "other": (60, 140, 200, 255),
}
_FORMATS = {".glb": "glb", ".obj": "obj"}


def export_scene(layout: Layout, path: str | Path, *, heights: Mapping[str, float] | None = None) -> Path:
    """Write the layout's obstacles, extruded as in the twin, plus a floor slab, to a ``.glb`` or ``.obj`` file.

    Parameters
    ----------
    layout : Layout
        The warehouse, metres.
    path : str or Path
        Output file; the suffix (``.glb`` or ``.obj``) chooses the format.
    heights : Mapping[str, float], optional
        Extrusion height per obstacle kind, metres.

    Returns
    -------
    Path
        The written file. Each layer is one named node (``.glb``) or object (``.obj``).

    Raises
    ------
    ConfigError
        For an unsupported suffix or a bad height.
    OSError
        When the file cannot be written (named by ``filename``); an existing file is then left as it was and no
        partial or temporary file remains.
    """
    target = Path(path)
    file_type = _FORMATS.get(target.suffix.lower())
    if file_type is None:
        raise ConfigError(f"export path {str(target)!r}: suffix must be one of {sorted(_FORMATS)}")
    merged = resolve_heights(heights)
    scene = trimesh.Scene()
    minx, miny, maxx, maxy = layout.bounds
    floor = trimesh.creation.box(extents=(maxx - minx + 2, maxy - miny + 2, 0.02))
    floor.apply_translation(((minx + maxx) / 2, (miny + maxy) / 2, -0.01))
    floor.visual.face_colors = (230, 230, 230, 255)
    scene.add_geometry(floor, node_name="FLOOR", geom_name="FLOOR")
    for layer in sorted(layout.obstacles_by_layer):
        kind = layout.kind_of(layer).value
        extruded = extrude_layer(layout.obstacles_by_layer[layer], merged[kind])
        mesh = trimesh.Trimesh(vertices=extruded.vertices, faces=extruded.faces, process=False)
        if len(mesh.faces) == 0:
            continue
        mesh.visual.face_colors = _COLOURS[kind]  # type: ignore[union-attr]
        scene.add_geometry(mesh, node_name=layer, geom_name=layer)
    target.parent.mkdir(parents=True, exist_ok=True)
    data = scene.export(file_type=file_type)  # type: ignore[no-untyped-call]
    write_atomic(target, data if isinstance(data, bytes) else data.encode("utf-8"))
    return target
