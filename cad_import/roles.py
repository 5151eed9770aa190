"""Layer roles: which layers of a drawing hold obstacles, probes, docks, and which are ignored.

Roles come from case-insensitive glob patterns on the layer name (:data:`DEFAULT_PATTERNS`), from the layer state
(frozen and off layers are ignored) and from the caller's ``obstacle_layers`` / ``ignore_layers`` /
``probe_layers`` / ``dock_layers`` arguments, which override the defaults.
"""
from __future__ import annotations

import fnmatch
from collections.abc import Iterable
from dataclasses import dataclass

from cad_import.errors import CadImportError
from cad_import.layout import LayerRole

#: default name patterns per role, tried in this order (the first match wins)
DEFAULT_PATTERNS: tuple[tuple[LayerRole, tuple[str, ...]], ...] = (
    (LayerRole.IGNORED, ("*DIM*", "*TEXT*", "*ANNO*", "*NOTE*", "*DOOR*", "DEFPOINTS")),
    (
        LayerRole.OBSTACLE,
        ("*WALL*", "*SHELF*", "*SHELV*", "*RACK*", "*COLUMN*", "*PILLAR*", "*OBST*", "*NOGO*", "*NO-GO*", "*KEEPOUT*"),
    ),
    (LayerRole.PROBE, ("*PROBE*", "*DETECT*", "*SENSOR*")),
    (LayerRole.DOCK, ("*DOCK*", "*CHARG*")),
)


def _normalise_patterns(value: Iterable[str] | str | None, *, name: str) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, str):
        value = [value]
    try:
        patterns = tuple(str(item).strip().upper() for item in value)
    except TypeError:
        raise CadImportError(f"{name}: expected layer names or glob patterns, got {value!r}") from None
    if any(not pattern for pattern in patterns):
        raise CadImportError(f"{name}: empty layer name in {list(value)!r}")
    return patterns


def _first_match(upper_name: str, patterns: tuple[str, ...]) -> str | None:
    for pattern in patterns:
        if fnmatch.fnmatchcase(upper_name, pattern):
            return pattern
    return None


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
        if frozen:
            return LayerRole.IGNORED, "frozen"
        if off:
            return LayerRole.IGNORED, "off"
        overrides = {LayerRole.OBSTACLE: self.obstacle, LayerRole.PROBE: self.probe, LayerRole.DOCK: self.dock}
        argument_names = {LayerRole.OBSTACLE: "obstacle_layers", LayerRole.PROBE: "probe_layers", LayerRole.DOCK: "dock_layers"}
        for role, patterns in overrides.items():
            if patterns is not None:
                pattern = _first_match(upper, patterns)
                if pattern is not None:
                    return role, f"{argument_names[role]} {pattern}"
        for role, patterns in DEFAULT_PATTERNS:
            if overrides.get(role) is not None:
                continue  # an explicit list replaces the defaults of that role
            pattern = _first_match(upper, patterns)
            if pattern is not None:
                return role, f"default pattern {pattern}"
        if self.obstacle is not None and _first_match(upper, dict(DEFAULT_PATTERNS)[LayerRole.OBSTACLE]):
            return LayerRole.UNASSIGNED, "not in obstacle_layers"
        return LayerRole.UNASSIGNED, "no pattern matched"
