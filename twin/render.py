"""A picture of the twin: :func:`render_view` renders an oblique view of the PyBullet scene with the driven path.

The scene is rebuilt with visual shapes only (the physics scene has collision shapes only) in its own headless
``DIRECT`` client: every obstacle layer extruded as in the twin (coloured by kind), a floor slab, the driven
trajectory as a thin blue ribbon of flat boxes, and the robot body at its last pose. ``getCameraImage`` with
``ER_TINY_RENDERER`` (software, no display) renders it; Pillow encodes the PNG.
"""
from __future__ import annotations

import io
import math
from typing import Any, Mapping

import numpy as np
from numpy.typing import ArrayLike

from basis.checks import check_int
from basis.errors import ConfigError
from cad_import.layout import Layout
from twin._bullet import connect_direct, p
from twin.scene import extrude_layer, resolve_heights
from twin.types import RobotSpec

_RGBA = {
    "shelf": (0.78, 0.55, 0.16, 1.0),
    "wall": (0.6, 0.6, 0.6, 1.0),
    "column": (0.35, 0.35, 0.45, 1.0),
    "nogo": (0.86, 0.16, 0.16, 1.0),
    "other": (0.24, 0.55, 0.78, 1.0),
    "blocked": (1.0, 0.5, 0.05, 1.0),  # what-if blockages (--block), orange as on the maps
}
#: the ribbon of the trajectory: at most this many segments (the trajectory is thinned evenly)
MAX_RIBBON_SEGMENTS = 400


def _mesh_body(client: int, vertices: np.ndarray[Any, Any], faces: np.ndarray[Any, Any], rgba: tuple[float, ...]) -> None:
    shape = p.createVisualShape(p.GEOM_MESH, vertices=vertices.tolist(), indices=faces.ravel().tolist(),
                                rgbaColor=list(rgba), physicsClientId=client)
    p.createMultiBody(0, baseVisualShapeIndex=shape, physicsClientId=client)


def _box(client: int, centre: tuple[float, float, float], half: tuple[float, float, float], yaw: float,
         rgba: tuple[float, ...]) -> None:
    shape = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half), rgbaColor=list(rgba), physicsClientId=client)
    p.createMultiBody(0, baseVisualShapeIndex=shape, basePosition=list(centre),
                      baseOrientation=p.getQuaternionFromEuler([0.0, 0.0, yaw]), physicsClientId=client)


# long function: one camera set-up and scene pass in pybullet's call order
def render_view(
    layout: Layout,
    trajectory_xy_yaw: ArrayLike,
    *,
    robot: RobotSpec | None = None,
    width_px: int = 960,
    height_px: int = 540,
    heights: Mapping[str, float] | None = None,
) -> bytes:
    """PNG bytes of an oblique headless-camera view of the twin's scene with the driven trajectory.

    Parameters
    ----------
    layout : Layout
        The warehouse, metres.
    trajectory_xy_yaw : array_like, shape (n, 3) or (n, >= 4)
        Robot poses ``x, y, yaw`` (metres, radians); with four or more columns the first is taken as time and
        ``[:, 1:4]`` are the poses (e.g. :attr:`twin.SimResult.trajectory` or ``trajectory_samples()``).
    robot : RobotSpec, optional
        The robot drawn at the last pose (default ``RobotSpec()``).
    width_px, height_px : int
        Image size, pixels (16..4096).
    heights : Mapping[str, float], optional
        Extrusion height per obstacle kind, metres.

    Returns
    -------
    bytes
        A PNG image of ``width_px x height_px`` pixels (RGB).

    Raises
    ------
    ConfigError
        For a bad image size or trajectory shape.
    """
    from PIL import Image

    width = check_int(width_px, "width_px", minimum=16, maximum=4096)
    height = check_int(height_px, "height_px", minimum=16, maximum=4096)
    poses = np.asarray(trajectory_xy_yaw, dtype=float)
    if poses.ndim != 2 or poses.shape[1] < 3 or len(poses) == 0:
        raise ConfigError(f"trajectory_xy_yaw must have shape (n, 3) or (n, >= 4), got {poses.shape}")
    if poses.shape[1] >= 4:
        poses = poses[:, 1:4]
    if not np.all(np.isfinite(poses)):
        raise ConfigError("trajectory_xy_yaw must be finite")
    spec = robot or RobotSpec()
    merged = resolve_heights(heights)
    minx, miny, maxx, maxy = layout.bounds
    if not all(math.isfinite(v) for v in (minx, miny, maxx, maxy)):
        minx, miny = float(poses[:, 0].min()) - 2, float(poses[:, 1].min()) - 2
        maxx, maxy = float(poses[:, 0].max()) + 2, float(poses[:, 1].max()) + 2
    client = connect_direct()
    try:
        cx, cy = (minx + maxx) / 2, (miny + maxy) / 2
        span = max(maxx - minx, maxy - miny, 1.0)
        _box(client, (cx, cy, -0.02), ((maxx - minx) / 2 + 1, (maxy - miny) / 2 + 1, 0.02), 0.0, (0.92, 0.92, 0.9, 1))
        for layer in sorted(layout.obstacles_by_layer):
            kind = layout.kind_of(layer).value
            mesh = extrude_layer(layout.obstacles_by_layer[layer], merged[kind])
            if len(mesh.faces):
                _mesh_body(client, np.asarray(mesh.vertices), np.asarray(mesh.faces), _RGBA[kind])
        xy = poses[:, :2]
        step = max(1, int(math.ceil((len(xy) - 1) / MAX_RIBBON_SEGMENTS)))
        thinned = np.vstack([xy[::step], xy[-1:]])
        ribbon = max(0.06, span / 250)
        for a, b in zip(thinned[:-1], thinned[1:]):
            length = float(np.hypot(*(b - a)))
            if length < 1e-6:
                continue
            mid = (a + b) / 2
            _box(client, (float(mid[0]), float(mid[1]), 0.01), (length / 2 + ribbon / 2, ribbon / 2, 0.01),
                 math.atan2(b[1] - a[1], b[0] - a[0]), (0.1, 0.35, 0.9, 1))
        x, y, yaw = (float(v) for v in poses[-1])
        body_h = spec.body_height_m
        _box(client, (x, y, spec.ground_clearance_m + body_h / 2), (spec.length_m / 2, spec.width_m / 2, body_h / 2),
             yaw, (0.85, 0.1, 0.1, 1))
        target = [cx, cy, 0.0]
        tallest = max(merged.values())
        eye = [cx - 0.1 * span, cy - 0.6 * span, 0.9 * span + 2.0 * tallest]  # about 55 deg down onto the floor
        view = p.computeViewMatrix(cameraEyePosition=eye, cameraTargetPosition=target, cameraUpVector=[0, 0, 1],
                                   physicsClientId=client)
        projection = p.computeProjectionMatrixFOV(fov=50.0, aspect=width / height, nearVal=0.1,
                                                  farVal=4.0 * span + 10.0, physicsClientId=client)
        p.configureDebugVisualizer(p.COV_ENABLE_SHADOWS, 0, physicsClientId=client)
        image: Any = p.getCameraImage(width, height, viewMatrix=view, projectionMatrix=projection,
                                      renderer=p.ER_TINY_RENDERER, lightDirection=[0.3, -0.5, 1.0],
                                      physicsClientId=client)
        rgba = np.asarray(image[2], dtype=np.uint8).reshape(height, width, 4)
    finally:
        p.disconnect(physicsClientId=client)
    buffer = io.BytesIO()
    Image.fromarray(rgba[:, :, :3], mode="RGB").save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()
