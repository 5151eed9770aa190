"""The PyBullet world built from a :class:`~cad_import.layout.Layout`: a floor plane and static obstacle bodies.

Every obstacle polygon is extruded to a height chosen by its layer's kind (shelves 2.0 m, walls 3.0 m, columns 3.0 m,
no-go zones a 0.05 m curb, anything else 1.0 m; override with ``heights={"shelf": 2.5}``). Two static representations:

``"trimesh"`` (default)
    One static body per layer whose collision shape is one concave triangle mesh
    (``GEOM_MESH`` + ``GEOM_FORCE_CONCAVE_TRIMESH``) of all the layer's polygons extruded (:func:`extrude_layer`:
    holes and concave outlines are triangulated exactly, so they collide correctly).
``"convex"``
    Convex pieces: every rectangle becomes a box in one compound shape per layer; every other convex polygon (a round
    column) is one static convex-hull body; a concave polygon or one with holes is triangulated and each triangle
    prism is its own static convex-hull body.

Measured on the reference warehouse (``benchmarks/bench_twin.py``, dock to the farthest probe, 2-core machine):
``trimesh`` 115x real time (5 bodies, 2408 triangles, build 0.035 s) against ``convex`` 50x (215 bodies: the
perimeter-wall ring and the holed no-go zone become ~200 triangle-prism bodies; build 0.039 s). Bullet walks a
layer mesh's BVH only near the robot, while every extra static body adds broad-phase pairs and per-body work each
step. The trimesh is also the only one that keeps one body per layer for any input. Hence the default.

A :class:`Scene` owns its physics client (``p.connect(p.DIRECT)``), passes ``physicsClientId`` on every call, and
disconnects when closed (it is a context manager; :meth:`Scene.close` is idempotent and also runs on garbage
collection as a last resort).
"""
from __future__ import annotations

import enum
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray
from twin._bullet import connect_direct, p
import shapely
from shapely.errors import GEOSException
from shapely.geometry import MultiPolygon, Polygon

from cad_import.layout import Layout, ObstacleKind
from basis.checks import check_finite
from basis.errors import ConfigError
from basis.text import one_line
from twin.robot import URDF_FLAGS, default_urdf_path, urdf_from_spec
from twin.types import RobotSpec

#: extrusion height per obstacle kind, metres
DEFAULT_HEIGHTS_M: Mapping[str, float] = MappingProxyType(
    {
        ObstacleKind.SHELF.value: 2.0,
        ObstacleKind.WALL.value: 3.0,
        ObstacleKind.COLUMN.value: 3.0,
        ObstacleKind.NOGO.value: 0.05,
        ObstacleKind.OTHER.value: 1.0,
        ObstacleKind.BLOCKED.value: 1.5,
    }
)
FLOOR_LAYER = "FLOOR"


class SceneRepresentation(str, enum.Enum):
    """How obstacles become static collision bodies (see the module docstring for the measured trade-off)."""

    TRIMESH = "trimesh"
    CONVEX = "convex"

    @classmethod
    def parse(cls, value: "SceneRepresentation | str") -> "SceneRepresentation":
        try:
            return cls(value)
        except ValueError:
            options = ", ".join(repr(m.value) for m in cls)
            raise ConfigError(f"representation={value!r} is not one of {options}") from None


def resolve_heights(heights: Mapping[str, float] | None) -> dict[str, float]:
    """Merge a user ``heights`` mapping (keys: obstacle kinds or their enum members) into the defaults.

    Raises
    ------
    ConfigError
        For an unknown kind or a non-positive height.
    """
    merged = dict(DEFAULT_HEIGHTS_M)
    for key, value in (heights or {}).items():
        name = key.value if isinstance(key, ObstacleKind) else str(key).lower()
        if name not in merged:
            raise ConfigError(f"heights: unknown obstacle kind {key!r} (expected one of {sorted(merged)})")
        check_finite(value, f"heights[{key!r}]", positive=True, unit="m")
        merged[name] = float(value)
    return merged


def _polygons(geometry: Polygon | MultiPolygon) -> list[Polygon]:
    parts = [g for g in getattr(geometry, "geoms", [geometry]) if isinstance(g, Polygon) and g.area > 0]
    return [shapely.orient_polygons(g) for g in parts]


@dataclass(frozen=True)
class LayerMesh:
    """A layer's obstacles extruded: ``vertices`` (n, 3) metres and ``faces`` (m, 3) vertex indices, every face
    wound counter-clockwise seen from outside the solid."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]


def _ring_xy(coords: Any) -> NDArray[np.float64]:
    """A ring's vertices without the closing one and without repeated consecutive points, counter-clockwise."""
    xy = np.asarray(coords, dtype=float)[:, :2]
    if len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]
    keep = np.any(xy != np.roll(xy, 1, axis=0), axis=1) if len(xy) > 1 else np.ones(len(xy), dtype=bool)
    xy = xy[keep]
    area2 = float(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))
    return xy if area2 >= 0 else xy[::-1]


def _cap_triangles(poly: Polygon, rings: list[NDArray[np.float64]]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The polygon's triangles, counter-clockwise: earcut on the rings' vertices (as :mod:`trimesh` did); when they
    do not cover the polygon's area (a degenerate outline), GEOS's constrained Delaunay triangles instead."""
    from mapbox_earcut import triangulate_float64

    xy = np.vstack(rings)
    ends = np.cumsum([len(r) for r in rings]).astype(np.uint32)
    tri = np.asarray(triangulate_float64(xy, ends), dtype=np.int64).reshape(-1, 3)
    if abs(_area(xy, tri) - poly.area) > 1e-9 * max(poly.area, 1.0):  # shapely >= 2.1 (pyproject.toml)
        try:
            parts = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
        except GEOSException as exc:  # an invalid polygon (self-crossing): no triangles cover it
            x, y = poly.representative_point().coords[0] if poly.is_valid else poly.exterior.coords[0]
            raise ConfigError(f"the obstacle polygon at ({x:.3f}, {y:.3f}) m is not valid geometry "
                              f"({one_line(str(exc))}): the twin cannot extrude it; repair the drawing, or build the "
                              f"Layout with valid polygons (shapely.make_valid)") from None
        xy = np.asarray([np.asarray(t.exterior.coords)[:3] for t in parts], dtype=float).reshape(-1, 2)
        tri = np.arange(len(xy), dtype=np.int64).reshape(-1, 3)
    a, b, c = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    clockwise = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    tri[clockwise] = tri[clockwise][:, ::-1]
    return xy, tri


def _area(xy: NDArray[np.float64], tri: NDArray[np.int64]) -> float:
    a, b, c = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    return float(np.sum(np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])))
                 / 2.0)


def _prism(poly: Polygon, height_m: float) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """One polygon (holes included) extruded from z=0 to ``height_m``: (vertices, faces). The caps cover the polygon
    exactly; the walls stand on the caps' boundary edges (an edge of one cap triangle only), as
    :func:`trimesh.creation.extrude_triangulation` builds them (earcut leaves out collinear ring vertices). A hole
    that touches the outline gives the right solid whose mesh is not closed there, as with trimesh."""
    outer = _ring_xy(poly.exterior.coords)
    if len(outer) < 3:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    holes = [h[::-1] for h in (_ring_xy(r.coords) for r in poly.interiors) if len(h) >= 3]  # holes clockwise
    cap_xy, cap = _cap_triangles(poly, [outer, *holes])
    xy, index = np.unique(cap_xy, axis=0, return_inverse=True)
    cap = index.reshape(-1)[cap]
    edges = cap[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)  # directed, the solid on the left (counter-clockwise caps)
    _, first, count = np.unique(np.sort(edges, axis=1), axis=0, return_index=True, return_counts=True)
    boundary = edges[np.sort(first[count == 1])]
    n = len(xy)
    i, j = boundary[:, 0], boundary[:, 1]
    walls = np.concatenate([np.c_[i, j, n + j], np.c_[i, n + j, n + i]])
    vertices = np.vstack([np.c_[xy, np.zeros(n)], np.c_[xy, np.full(n, height_m)]])
    return vertices, np.vstack([cap[:, ::-1], cap + n, walls]).astype(np.int64)


def extrude_layer(geometry: Polygon | MultiPolygon, height_m: float) -> LayerMesh:
    """Extrude every polygon of a layer (holes included) from z=0 to ``height_m`` as one triangle mesh.

    The caps are triangulated by earcut (``mapbox_earcut``, as :func:`trimesh.creation.extrude_polygon` does), the
    walls come from the rings; no :mod:`trimesh` import (0.6-0.9 s of every twin process's start).

    Parameters
    ----------
    geometry : Polygon or MultiPolygon
        The layer's obstacle geometry, metres.
    height_m : float
        Extrusion height, metres.

    Returns
    -------
    LayerMesh
        The merged (not unioned) prisms; vertices in metres.
    """
    pieces = [_prism(poly, height_m) for poly in _polygons(geometry)]
    vertices, faces, offset = [], [], 0
    for v, f in pieces:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    if not vertices:
        return LayerMesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return LayerMesh(np.vstack(vertices), np.vstack(faces))


def _is_rectangle(poly: Polygon) -> bool:
    if poly.interiors:
        return False
    rect = poly.minimum_rotated_rectangle
    return bool(rect.area > 0 and abs(rect.area - poly.area) <= 1e-6 * max(rect.area, 1e-9))


def _box_of(poly: Polygon) -> tuple[tuple[float, float], float, tuple[float, float]]:
    """Centre (m), yaw (rad) and half extents (m) of a rectangular polygon."""
    coords = np.asarray(poly.minimum_rotated_rectangle.exterior.coords)[:4]
    edge0 = coords[1] - coords[0]
    edge1 = coords[2] - coords[1]
    centre = coords.mean(axis=0)
    yaw = math.atan2(edge0[1], edge0[0])
    return (float(centre[0]), float(centre[1])), yaw, (float(np.hypot(*edge0)) / 2, float(np.hypot(*edge1)) / 2)


@dataclass(frozen=True, slots=True)
class SceneStats:
    """What :class:`Scene` built: body and triangle counts, build time in seconds."""

    bodies: int
    triangles: int
    build_time_s: float


class Scene:
    """A headless PyBullet world of one layout; owns its physics client.

    Parameters
    ----------
    layout : Layout
        The warehouse, metres.
    heights : Mapping[str, float], optional
        Extrusion height per obstacle kind (``"shelf"``, ``"wall"``, ``"column"``, ``"nogo"``, ``"other"``), metres.
    dt : float
        Physics time step, seconds (default 1/240).
    representation : {"trimesh", "convex"}
        Static-body representation (see module docstring).
    solver_iterations : int
        Bullet's constraint-solver iterations per step (default 10; Bullet's own default is 50). Measured with
        ``benchmarks/bench_twin.py``: 10 runs 115x real time against 73x with 50, and the arrival time on the
        reference run differs by 0.1 s of 72 s.

    Attributes
    ----------
    client : int
        The physics client id (valid until :meth:`close`).
    body_layer : Mapping[int, str]
        Static body id -> obstacle layer name (the floor maps to ``"FLOOR"``).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from cad_import.layout import Layout
    >>> with Scene(Layout.from_polygons({"SHELVES": box(0, 0, 1, 2)})) as scene:
    ...     sorted(scene.body_layer.values())
    ['FLOOR', 'SHELVES']
    """

    def __init__(
        self,
        layout: Layout,
        *,
        heights: Mapping[str, float] | None = None,
        dt: float = 1 / 240,
        representation: SceneRepresentation | str = SceneRepresentation.TRIMESH,
        solver_iterations: int = 10,
    ) -> None:
        import time

        check_finite(dt, "dt", minimum=1e-4, maximum=0.05, unit="s")
        if not (isinstance(solver_iterations, int) and solver_iterations >= 1):
            raise ConfigError(f"solver_iterations must be a positive integer, got {solver_iterations!r}")
        self.layout = layout
        self.heights_m = resolve_heights(heights)
        self.dt = float(dt)
        self.representation = SceneRepresentation.parse(representation)
        self.client = -1
        self._body_layer: dict[int, str] = {}
        self._tmpdir: tempfile.TemporaryDirectory[str] | None = None
        self.robot_id: int | None = None
        self._substeps = 1
        started = time.perf_counter()
        self.client = connect_direct()
        if self.client < 0:  # pragma: no cover - pybullet failure
            raise RuntimeError("pybullet could not start a DIRECT physics client")
        try:
            self._configure(solver_iterations)
            triangles = self._build()
        except BaseException:
            self.close()
            raise
        self.stats = SceneStats(len(self._body_layer), triangles, time.perf_counter() - started)

    # ------------------------------------------------------------------ lifecycle
    def __enter__(self) -> "Scene":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        client, self.client = self.client, -1
        if client >= 0:
            try:
                p.disconnect(physicsClientId=client)
            except p.error:  # pragma: no cover - already gone
                pass
        if self._tmpdir is not None:
            self._tmpdir.cleanup()
            self._tmpdir = None

    @property
    def closed(self) -> bool:
        return self.client < 0

    def __del__(self) -> None:  # last resort; the context manager is the normal path
        try:
            self.close()
        except Exception:
            pass

    def _require_open(self) -> int:
        if self.client < 0:
            raise RuntimeError("the Scene is closed")
        return self.client

    # ------------------------------------------------------------------ building
    def _configure(self, solver_iterations: int) -> None:
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setRealTimeSimulation(0, physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.dt,
            numSubSteps=0,
            numSolverIterations=solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        self._substeps = 1

    def _build(self) -> int:
        c = self.client
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        floor = p.createMultiBody(0, plane, physicsClientId=c)
        p.changeDynamics(floor, -1, lateralFriction=1.0, physicsClientId=c)
        self._body_layer[floor] = FLOOR_LAYER
        triangles = 0
        for layer in sorted(self.layout.obstacles_by_layer):
            geometry = self.layout.obstacles_by_layer[layer]
            height = self.heights_m[self.layout.kind_of(layer).value]
            if self.representation is SceneRepresentation.TRIMESH:
                triangles += self._add_trimesh_layer(layer, geometry, height)
            else:
                triangles += self._add_convex_layer(layer, geometry, height)
        return triangles

    def _add_trimesh_layer(self, layer: str, geometry: Polygon | MultiPolygon, height: float) -> int:
        try:
            mesh = extrude_layer(geometry, height)
        except ConfigError as exc:
            raise ConfigError(f"layer {layer!r}: {exc}") from None
        if len(mesh.faces) == 0:
            return 0
        c = self.client
        shape = p.createCollisionShape(
            p.GEOM_MESH,
            vertices=np.asarray(mesh.vertices, dtype=float).tolist(),
            indices=np.asarray(mesh.faces, dtype=int).ravel().tolist(),
            flags=p.GEOM_FORCE_CONCAVE_TRIMESH,
            physicsClientId=c,
        )
        body = p.createMultiBody(0, shape, physicsClientId=c)
        self._body_layer[body] = layer
        return len(mesh.faces)

    def _add_convex_layer(self, layer: str, geometry: Polygon | MultiPolygon, height: float) -> int:
        c = self.client
        boxes: list[tuple[tuple[float, float], float, tuple[float, float]]] = []
        prisms: list[np.ndarray[Any, Any]] = []
        for poly in _polygons(geometry):
            if _is_rectangle(poly):
                boxes.append(_box_of(poly))
                continue
            if not poly.interiors and poly.convex_hull.area - poly.area <= 1e-9 * max(poly.area, 1.0):
                xy = np.asarray(poly.exterior.coords)[:-1]
                prisms.append(np.vstack([np.c_[xy, np.zeros(len(xy))], np.c_[xy, np.full(len(xy), height)]]))
                continue
            for tri in shapely.get_parts(shapely.constrained_delaunay_triangles(poly)):
                xy = np.asarray(tri.exterior.coords)[:3]
                prisms.append(np.vstack([np.c_[xy, np.zeros(3)], np.c_[xy, np.full(3, height)]]))
        # Bullet's compound shapes are capped per call in practice; chunk them
        for start in range(0, len(boxes), 512):
            chunk = boxes[start : start + 512]
            shape = p.createCollisionShapeArray(
                shapeTypes=[p.GEOM_BOX] * len(chunk),
                halfExtents=[[hx, hy, height / 2] for (_, _, (hx, hy)) in chunk],
                collisionFramePositions=[[cx, cy, height / 2] for ((cx, cy), _, _) in chunk],
                collisionFrameOrientations=[p.getQuaternionFromEuler([0, 0, yaw]) for (_, yaw, _) in chunk],
                physicsClientId=c,
            )
            self._body_layer[p.createMultiBody(0, shape, physicsClientId=c)] = layer
        for prism in prisms:
            shape = p.createCollisionShape(p.GEOM_MESH, vertices=prism.tolist(), physicsClientId=c)
            self._body_layer[p.createMultiBody(0, shape, physicsClientId=c)] = layer
        return 12 * len(boxes) + 8 * len(prisms)

    # ------------------------------------------------------------------ robot
    @property
    def body_layer(self) -> Mapping[int, str]:
        return MappingProxyType(self._body_layer)

    def set_control_substeps(self, substeps: int) -> None:
        """Make one ``stepSimulation`` call advance ``substeps`` physics steps of ``dt`` each.

        The controller then runs at ``1 / (substeps * dt)`` Hz while the physics still integrates at ``dt`` (Bullet's
        own sub-stepping: ``fixedTimeStep = substeps * dt``, ``numSubSteps = substeps``). This removes the Python
        round trip per physics step, which dominates the run time with a single small robot.
        """
        c = self._require_open()
        if not (isinstance(substeps, int) and substeps >= 1):
            raise ConfigError(f"substeps must be a positive integer, got {substeps!r}")
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.dt * substeps, numSubSteps=substeps if substeps > 1 else 0, physicsClientId=c
        )
        self._substeps = substeps

    def spawn_robot(self, spec: RobotSpec, x: float, y: float, yaw: float) -> int:
        """Load (or reload) the robot URDF at ``(x, y)`` metres with heading ``yaw`` radians; return its body id."""
        c = self._require_open()
        self.remove_robot()
        if spec == RobotSpec():
            urdf = default_urdf_path()
        else:
            if self._tmpdir is None:
                self._tmpdir = tempfile.TemporaryDirectory(prefix="firetwin-robot-")
            urdf = Path(self._tmpdir.name) / f"robot_{abs(hash(spec))}.urdf"
            urdf.write_text(urdf_from_spec(spec), encoding="utf-8")
        orientation = p.getQuaternionFromEuler([0.0, 0.0, yaw])
        robot = p.loadURDF(
            str(urdf), [x, y, spec.wheel_radius_m], orientation, flags=URDF_FLAGS, physicsClientId=c
        )
        self.robot_id = int(robot)
        return self.robot_id

    def remove_robot(self) -> None:
        """Remove the robot body if one is loaded."""
        if self.robot_id is not None and self.client >= 0:
            p.removeBody(self.robot_id, physicsClientId=self.client)
        self.robot_id = None
