"""Layer roles: which layers of a drawing hold obstacles, probes, docks, and which are ignored.

Roles come, in this order of precedence, from the caller's ``ignore_layers``, the caller's ``obstacle_layers`` /
``probe_layers`` / ``dock_layers`` (an explicit list replaces that role's defaults and map entries), a layer map file
(:mod:`cad_import.layer_map`), and the layer name's default patterns (:data:`DEFAULT_PATTERNS`). A layer nothing
matched is unassigned, or an obstacle of kind ``other`` with ``unassigned="obstacle"``.

The ignore patterns match whole words of the name (``DOORS``, ``A-DOOR-SWING``, ``TEXT_NOTES``, ``DIM1``:
:func:`name_words`), never a part of a word: ``INDOOR-STORAGE``, ``TEXTILE-STOCK`` and ``PALLETS-DIMPLEX`` are not ignored (they are unassigned, and stop
the run until the user decides). A role pattern (obstacle, probe, dock) matches anywhere in the name and wins over
an ignore word (``DOOR-WALLS`` is a wall). A wall wrongly kept is a detour; a wall wrongly dropped is a route
through it.

A layer frozen or off in the drawing (hidden in the CAD view) is not a decision about the floor: its obstacles by
name stay obstacles (a rack layer switched off after plotting still blocks the floor), a hidden ignore-word layer
stays ignored, and any other hidden layer (a probe or dock layer, one no pattern matched) is unassigned: the run
stops on its geometry until the user decides (``ignore_layers`` and the explicit lists and a layer map decide it).
"""
from __future__ import annotations

import fnmatch
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from basis.text import one_line
from cad_import.errors import CadImportError
from cad_import.layout import LayerRole, ObstacleKind

#: default name patterns per role; the role patterns are tried in this order (the first match wins) and win over
#: the ignore patterns (an ignore pattern decides only a layer no role pattern matches)
DEFAULT_PATTERNS: tuple[tuple[LayerRole, tuple[str, ...]], ...] = (
    (LayerRole.IGNORED, ("DIM", "TEXT", "ANNO", "NOTE", "DOOR", "DEFPOINTS")),  # whole words (:data:`IGNORE_WORDS`)
    (
        LayerRole.OBSTACLE,
        ("*WALL*", "*SHELF*", "*SHELV*", "*RACK*", "*COLUMN*", "*PILLAR*", "*OBST*", "*NOGO*", "*NO-GO*", "*KEEPOUT*"),
    ),
    (LayerRole.PROBE, ("*PROBE*", "*DETECT*", "*SENSOR*")),
    (LayerRole.DOCK, ("*DOCK*", "*CHARG*")),
)

#: the words of a layer name each ignore pattern matches (the name split at anything but letters and digits)
IGNORE_WORDS: Mapping[str, frozenset[str]] = MappingProxyType({
    "DIM": frozenset({"DIM", "DIMS", "DIMENSION", "DIMENSIONS", "DIMENSIONING"}),
    "TEXT": frozenset({"TEXT", "TEXTS", "MTEXT", "TEXTE"}),
    "ANNO": frozenset({"ANNO", "ANNOS", "ANNOTATION", "ANNOTATIONS"}),
    "NOTE": frozenset({"NOTE", "NOTES"}),
    "DOOR": frozenset({"DOOR", "DOORS"}),
    "DEFPOINTS": frozenset({"DEFPOINTS"}),
})

#: the reason text of a layer made an obstacle by ``unassigned="obstacle"``
UNASSIGNED_OBSTACLE_REASON = "no pattern matched; obstacle of kind other (unassigned='obstacle')"


def _normalise_patterns(value: Iterable[str] | str | None, *, name: str) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, str):
        value = [value]
    try:
        patterns = tuple(str(item).strip().upper() for item in value)
    except TypeError:
        raise CadImportError(f"{name}: expected layer names or glob patterns, got {one_line(repr(value))}") from None
    if any(not pattern for pattern in patterns):
        raise CadImportError(f"{name}: empty layer name in {one_line(repr(list(value)))}")
    return patterns


def _first_match(upper_name: str, patterns: tuple[str, ...]) -> str | None:
    for pattern in patterns:
        if fnmatch.fnmatchcase(upper_name, pattern):
            return pattern
    return None


def name_words(name: str) -> set[str]:
    """The words of a layer name, upper-case: split at anything but letters and digits and between letters and
    digits (``A-DOOR-SWING`` -> A, DOOR, SWING; ``DIM1`` -> DIM, 1). Not at a case step: ``InDoorStorage`` is one
    word, as ``INDOOR`` is (a layer wrongly ignored is a route through its shelves; one not ignored only asks)."""
    return set(re.findall(r"[A-Z]+|[0-9]+", name.upper()))


def _ignore_word(name: str) -> str | None:
    """The default ignore pattern a word of the name matches (:data:`IGNORE_WORDS`), else None."""
    words = name_words(name)
    return next((pattern for pattern, forms in IGNORE_WORDS.items() if words & forms), None)


@dataclass(frozen=True, slots=True)
class RoleRules:
    """The caller's role overrides, normalised to upper-case glob patterns (``None``: use the defaults).

    Examples
    --------
    >>> rules = RoleRules.from_arguments(obstacle_layers=["Pocket"])
    >>> rules.role_of("pocket", frozen=False, off=False)[0].value
    'obstacle'
    >>> rules.role_of("WALLS", frozen=False, off=False)[0].value
    'unassigned'
    """

    obstacle: tuple[str, ...] | None = None
    ignore: tuple[str, ...] | None = None
    probe: tuple[str, ...] | None = None
    dock: tuple[str, ...] | None = None
    #: layer map entries: upper-case layer name -> (role, kind or None)
    mapped: Mapping[str, tuple[LayerRole, ObstacleKind | None]] = field(default_factory=lambda: MappingProxyType({}))
    #: where the map came from (for reasons)
    map_source: str = ""
    #: layers nothing matched become obstacles of kind other
    unassigned_obstacle: bool = False
    #: upper-case names of layers whose closed shapes are walls along their outline (a layer map's closed="outline")
    outlines: frozenset[str] = frozenset()

    @classmethod
    def from_arguments(
        cls,
        *,
        obstacle_layers: Iterable[str] | str | None = None,
        ignore_layers: Iterable[str] | str | None = None,
        probe_layers: Iterable[str] | str | None = None,
        dock_layers: Iterable[str] | str | None = None,
    ) -> "RoleRules":
        return cls(
            obstacle=_normalise_patterns(obstacle_layers, name="obstacle_layers"),
            ignore=_normalise_patterns(ignore_layers, name="ignore_layers"),
            probe=_normalise_patterns(probe_layers, name="probe_layers"),
            dock=_normalise_patterns(dock_layers, name="dock_layers"),
        )

    def role_of(self, name: str, *, frozen: bool, off: bool) -> tuple[LayerRole, str]:
        """The role of layer ``name`` and the reason for it (the pattern or state that decided)."""
        upper = name.upper()
        if self.ignore is not None:
            pattern = _first_match(upper, self.ignore)
            if pattern is not None:
                return LayerRole.IGNORED, f"ignore_layers {pattern}"
        overrides = {LayerRole.OBSTACLE: self.obstacle, LayerRole.PROBE: self.probe, LayerRole.DOCK: self.dock}
        argument_names = {LayerRole.OBSTACLE: "obstacle_layers", LayerRole.PROBE: "probe_layers", LayerRole.DOCK: "dock_layers"}
        for role, patterns in overrides.items():
            if patterns is not None:
                pattern = _first_match(upper, patterns)
                if pattern is not None:
                    return role, f"{argument_names[role]} {pattern}"
        entry = self.mapped.get(upper)
        if entry is not None and entry[0] is not LayerRole.UNASSIGNED and overrides.get(entry[0]) is None:
            return entry[0], f"layer map {self.map_source}".rstrip()
        role, reason = self._default_role(name, overrides)
        if not (frozen or off):
            return role, reason
        state = "frozen" if frozen else "off"
        if role is LayerRole.OBSTACLE or role is LayerRole.IGNORED:  # by its name; hidden in the CAD view only
            return role, f"{reason}; {state} in the drawing"
        if self.unassigned_obstacle:  # the user's decision for every layer without a role
            return LayerRole.OBSTACLE, f"{UNASSIGNED_OBSTACLE_REASON}; {state} in the drawing"
        named = "" if role is LayerRole.UNASSIGNED else f", named like a {role.value} layer"
        return LayerRole.UNASSIGNED, f"{state} in the drawing{named}: a hidden layer's role is yours to decide"

    def _default_role(self, name: str, overrides: Mapping[LayerRole, tuple[str, ...] | None]) -> tuple[LayerRole, str]:
        upper = name.upper()
        ignored: str | None = None
        found: tuple[LayerRole, str] | None = None
        for role, patterns in DEFAULT_PATTERNS:
            if overrides.get(role) is not None:
                continue  # an explicit list replaces the defaults of that role
            pattern = _ignore_word(name) if role is LayerRole.IGNORED else _first_match(upper, patterns)
            if pattern is None:
                continue
            if role is LayerRole.IGNORED:
                ignored = pattern
            elif found is None:
                found = role, pattern
        if found is not None:
            role, pattern = found
            also = f" (wins over the ignore word {ignored})" if ignored else ""
            return role, f"default pattern {pattern}{also}"
        if ignored is not None:
            return LayerRole.IGNORED, f"default ignore word {ignored}"
        if self.unassigned_obstacle:
            return LayerRole.OBSTACLE, UNASSIGNED_OBSTACLE_REASON
        if self.obstacle is not None and _first_match(upper, dict(DEFAULT_PATTERNS)[LayerRole.OBSTACLE]):
            return LayerRole.UNASSIGNED, "not in obstacle_layers"
        return LayerRole.UNASSIGNED, "no pattern matched"

    def kind_of(self, name: str, reason: str) -> ObstacleKind | None:
        """The obstacle kind the rules fix for a layer (map entry, unassigned-as-obstacle), else None (by name)."""
        if reason.startswith(UNASSIGNED_OBSTACLE_REASON):
            return ObstacleKind.OTHER
        entry = self.mapped.get(name.upper())
        if entry is not None and reason.startswith("layer map"):
            return entry[1]
        return None
