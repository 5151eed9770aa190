"""The value object every later stage reads: :class:`Layout` (SI metres, no ezdxf types).

A layout is what the importer made of one drawing or image: the unioned obstacle geometry, the same geometry split
by source layer (so the twin can give shelves, walls, columns and no-go zones their own heights), the flame-detector
probes with their address codes, the robot docks with their headings, and a record of what was read and skipped.
"""
from __future__ import annotations

import enum
import fnmatch
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, TypeVar, Union

from shapely.geometry import MultiPolygon, Polygon

_K = TypeVar("_K")
_V = TypeVar("_V")

#: obstacle geometry: always valid, unioned, in world metres
ObstacleGeometry = Union[Polygon, MultiPolygon]


class LayerRole(str, enum.Enum):
    """What the importer does with a layer's entities."""

    OBSTACLE = "obstacle"
    PROBE = "probe"
    DOCK = "dock"
    IGNORED = "ignored"
    UNASSIGNED = "unassigned"  # no pattern matched: skipped, listed in a warning


class ObstacleKind(str, enum.Enum):
    """The physical kind of an obstacle layer, derived from its name; it sets the twin's extrusion height."""

    WALL = "wall"
    SHELF = "shelf"
    COLUMN = "column"
    NOGO = "nogo"
    OTHER = "other"
    BLOCKED = "blocked"  # a what-if blockage (--block, or a layer map's role "blocked")


_KIND_PATTERNS: tuple[tuple[ObstacleKind, tuple[str, ...]], ...] = (
    (ObstacleKind.BLOCKED, ("BLOCKED (WHAT-IF)",)),
    (ObstacleKind.NOGO, ("*NOGO*", "*NO-GO*", "*NO_GO*", "*KEEPOUT*", "*KEEP-OUT*", "*KEEP_OUT*")),
    (ObstacleKind.SHELF, ("*SHELF*", "*SHELV*", "*RACK*")),
    (ObstacleKind.COLUMN, ("*COLUMN*", "*PILLAR*", "*COL")),
    (ObstacleKind.WALL, ("*WALL*",)),
)


def obstacle_kind(layer_name: str) -> ObstacleKind:
    """Classify an obstacle layer by its name (case-insensitive glob patterns).

    Examples
    --------
    >>> obstacle_kind("A-SHELVES").value
    'shelf'
    >>> obstacle_kind("Pocket").value
    'other'
    """
    upper = layer_name.upper()
    for kind, patterns in _KIND_PATTERNS:
        if any(fnmatch.fnmatchcase(upper, pattern) for pattern in patterns):
            return kind
    return ObstacleKind.OTHER


@dataclass(frozen=True, slots=True)
class LayerInfo:
    """What the importer found on one layer.

    Attributes
    ----------
    name : str
        The layer name as drawn.
    role : LayerRole
        What the importer did with it.
    entity_counts : Mapping[str, int]
        Number of entities per DXF type found on the layer in modelspace (top-level, before block expansion),
        e.g. ``{"INSERT": 120}``.
    reason : str
        Why the layer got its role (the pattern or argument that matched, "frozen", "off", ...).
    kind : ObstacleKind
        The physical kind (meaningful for obstacle layers): from a layer map, ``OTHER`` for layers made obstacles
        by ``unassigned="obstacle"``, else from the name (:func:`obstacle_kind`). Consumers (the twin's extrusion
        heights) should read this rather than classify the name again.
    """

    name: str
    role: LayerRole
    entity_counts: Mapping[str, int]
    reason: str = ""
    kind: ObstacleKind = None  # type: ignore[assignment]  # None: derived from the name in __post_init__

    def __post_init__(self) -> None:
        object.__setattr__(self, "entity_counts", MappingProxyType(dict(self.entity_counts)))
        if self.kind is None:
            object.__setattr__(self, "kind", obstacle_kind(self.name))
        else:
            object.__setattr__(self, "kind", ObstacleKind(self.kind))

    def __reduce__(self) -> tuple[type[LayerInfo], tuple[str, LayerRole, dict[str, int], str, ObstacleKind]]:
        """Pickled with its counts as a plain dict (a read-only mapping proxy does not pickle): a twin task carries
        the layers to a pool or Dask worker."""
        return (LayerInfo, (self.name, self.role, dict(self.entity_counts), self.reason, self.kind))


@dataclass(frozen=True, slots=True)
class Integrity:
    """What the import lost and what the user decided about it.

    Attributes
    ----------
    damage : tuple[str, ...]
        One reason per loss of geometry: a damaged or truncated file (named before its consequences), entities
        dropped as non-finite, absurd or unreadable (with handle and layer), block definitions that lost entities
        (with the number of INSERTs that lost them), undefined blocks, unsupported entity types on obstacle layers.
    unassigned : tuple[str, ...]
        Layers with geometry and no role (``"'REGALE' (308 INSERT)"``).
    repairs : tuple[str, ...]
        What the user accepted (``accept_damaged``, ``unassigned="ignore"|"obstacle"``), each starting
        ``"input repaired: "``; a verdict on this layout must carry them.

    Examples
    --------
    >>> Integrity().clean
    True
    """

    damage: tuple[str, ...] = ()
    unassigned: tuple[str, ...] = ()
    repairs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("damage", "unassigned", "repairs"):
            object.__setattr__(self, name, tuple(str(item) for item in getattr(self, name)))

    @property
    def clean(self) -> bool:
        """Nothing lost, nothing unassigned, nothing repaired."""
        return not (self.damage or self.unassigned or self.repairs)


def _frozen_mapping(value: Mapping[_K, _V] | None) -> Mapping[_K, _V]:
    return MappingProxyType(dict(value or {}))


@dataclass(frozen=True, slots=True)
class Layout:
    """A warehouse as polygons in world metres.

    Attributes
    ----------
    obstacles : Polygon or MultiPolygon
        Union of every obstacle, valid, in metres.
    bounds : tuple[float, float, float, float]
        ``(minx, miny, maxx, maxy)`` in metres of the obstacle geometry.
    probes : Mapping[str, tuple[float, float]]
        Flame-detector address code -> ``(x, y)`` in metres.
    docks : Mapping[str, tuple[float, float, float]]
        Dock name -> ``(x, y, heading_rad)``; heading in radians, counter-clockwise from +x.
    units : str
        The source unit name (``"cm"``, ``"mm"``, ``"m"``, ``"in"``, ``"ft"``, or ``"px"`` for images).
    warnings : tuple[str, ...]
        Human-readable notes: recovered errors, skipped entities, repaired polygons, layers without a role.
    layers : Mapping[str, LayerInfo]
        Per-layer entity counts and roles, keyed by layer name.
    obstacles_by_layer : Mapping[str, Polygon | MultiPolygon]
        The obstacle geometry of each obstacle layer (each valid and unioned within the layer; layers may overlap).
    source : str
        The path of the file the layout was read from ("" when built in code).
    integrity : Integrity
        What the import lost (``damage``), layers without a role (``unassigned``) and what the user accepted
        (``repairs``). :func:`cad_import.load_layout` only returns a layout with damage or unassigned layers when the
        user decided so; ``repairs`` then says what was accepted.
    """

    obstacles: ObstacleGeometry
    bounds: tuple[float, float, float, float]
    probes: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    docks: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    units: str = "m"
    warnings: tuple[str, ...] = ()
    layers: Mapping[str, LayerInfo] = field(default_factory=dict)
    obstacles_by_layer: Mapping[str, ObstacleGeometry] = field(default_factory=dict)
    source: str = ""
    integrity: Integrity = field(default_factory=Integrity)

    def __post_init__(self) -> None:
        object.__setattr__(self, "probes", _frozen_mapping(self.probes))
        object.__setattr__(self, "docks", _frozen_mapping(self.docks))
        object.__setattr__(self, "layers", _frozen_mapping(self.layers))
        object.__setattr__(self, "obstacles_by_layer", _frozen_mapping(self.obstacles_by_layer))
        object.__setattr__(self, "warnings", tuple(self.warnings))
        object.__setattr__(self, "bounds", tuple(float(v) for v in self.bounds))

    def kind_of(self, layer: str) -> ObstacleKind:
        """The obstacle kind of a layer: the importer's (a layer map's, or ``other`` for layers kept with
        ``unassigned="obstacle"``), else the one its name implies (:func:`obstacle_kind`)."""
        info = self.layers.get(layer)
        return info.kind if info is not None else obstacle_kind(layer)

    @classmethod
    def from_polygons(
        cls,
        by_layer: Mapping[str, ObstacleGeometry],
        *,
        probes: Mapping[str, tuple[float, float]] | None = None,
        docks: Mapping[str, tuple[float, float, float]] | None = None,
        units: str = "m",
        source: str = "",
        warnings: tuple[str, ...] = (),
    ) -> "Layout":
        """Build a layout in code from per-layer geometry in metres (tests, examples, the image importer).

        Examples
        --------
        >>> from shapely.geometry import box
        >>> lay = Layout.from_polygons({"WALLS": box(0, 0, 10, 0.2), "SHELVES": box(2, 2, 2.6, 4)})
        >>> round(lay.obstacles.area, 3), lay.bounds
        (3.2, (0.0, 0.0, 10.0, 4.0))
        """
        from shapely import make_valid, union_all

        clean: dict[str, ObstacleGeometry] = {}
        for name, geom in by_layer.items():
            geom = make_valid(geom)
            geom = union_all([g for g in getattr(geom, "geoms", [geom]) if g.area > 0])
            if not geom.is_empty:
                clean[name] = geom
        obstacles = union_all(list(clean.values())) if clean else Polygon()
        if obstacles.is_empty:
            raise ValueError("a layout needs at least one obstacle polygon of positive area")
        layers = {name: LayerInfo(name, LayerRole.OBSTACLE, {}, "built in code") for name in clean}
        return cls(
            obstacles=obstacles,
            bounds=tuple(obstacles.bounds),
            probes=probes or {},
            docks=docks or {},
            units=units,
            warnings=warnings,
            layers=layers,
            obstacles_by_layer=clean,
            source=source,
        )
