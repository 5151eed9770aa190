"""The integrity record of an import and its gate: no geometry lost without the user's explicit decision.

:func:`damage_reasons` names every loss the conversion recorded (damaged file first, then unusable entities, block
definitions that lost entities with the number of INSERTs that lost them, undefined blocks, unsupported entity types,
shapes and markers dropped as non-finite or absurd). :func:`gate` turns the record into a
:class:`InputIntegrityError` unless the user decided (``accept_damaged``, ``unassigned="ignore"|"obstacle"``, an
explicit ``obstacle_layers``), and otherwise into the ``repairs`` that say what was accepted.
"""
from __future__ import annotations

import enum
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from basis.text import one_line
from cad_import.errors import CadImportError
from cad_import.layout import Integrity, LayerInfo, LayerRole
from cad_import.records import ANNOTATION
from cad_import.roles import UNASSIGNED_OBSTACLE_REASON

if TYPE_CHECKING:
    from cad_import.converter import Converter

#: most reasons an error message shows (the rest are counted; all are in ``InputIntegrityError.reasons``)
_SHOWN_REASONS = 6


class Unassigned(str, enum.Enum):
    """What to do with layers that have geometry and no role."""

    ERROR = "error"  # stop (InputIntegrityError)
    IGNORE = "ignore"  # leave them out, recorded as a repair
    OBSTACLE = "obstacle"  # make them obstacles of kind other, recorded as a repair


class InputIntegrityError(CadImportError):
    """The import lost geometry or found layers without a role, and the user has not decided what to do.

    The message (one line) gives the reasons first, then the command-line options that decide; ``reasons`` holds
    every reason.
    """

    def __init__(self, message: str, reasons: Sequence[str]) -> None:
        super().__init__(message)
        self.reasons: tuple[str, ...] = tuple(reasons)


def parse_unassigned(value: object) -> Unassigned:
    """``unassigned=`` as an :class:`Unassigned` (``CadImportError`` naming the accepted values otherwise)."""
    try:
        return Unassigned(value.strip().lower() if isinstance(value, str) else value)
    except ValueError:
        accepted = ", ".join(repr(item.value) for item in Unassigned)
        raise CadImportError(f"unassigned: {one_line(repr(value))} is not one of {accepted}") from None


def _block_uses(conv: "Converter") -> dict[str, int]:
    """Copies of each block placed in the drawing in all (nested placements multiplied out)."""
    parents: dict[str, list[tuple[str, int]]] = {}
    for parent, children in conv.block_children.items():
        for child, count in children.items():
            parents.setdefault(child, []).append((parent, count))
    memo: dict[str, int] = {}

    def uses(name: str, active: frozenset[str]) -> int:
        if name in memo:
            return memo[name]
        total = conv.top_inserts.get(name, 0)
        for parent, count in parents.get(name, []):
            if parent not in active:
                total += count * uses(parent, active | {name})
        memo[name] = total
        return total

    return {name: uses(name, frozenset()) for name in set(conv.block_failures) | set(conv.top_inserts)}


def damage_reasons(document_damage: Sequence[str], conv: "Converter", losses: Sequence[str]) -> list[str]:
    """Every loss of geometry, worded for the user, the damaged file first (its consequences follow)."""
    reasons = list(document_damage)
    if conv.failed:
        count = len(conv.failed)
        reasons.append(f"{count} entit{'y could not be used and was' if count == 1 else 'ies could not be used and were'} dropped: "
                       + "; ".join(conv.failed[:5]) + (f"; and {count - 5} more" if count > 5 else ""))
    uses = _block_uses(conv)
    for name, failures in sorted(conv.block_failures.items()):
        if not failures:
            continue
        placed = uses.get(name, 0)
        reasons.append(
            f"block '{one_line(name)}' lost {len(failures)} of its entities ({'; '.join(failures[:3])}"
            f"{f'; and {len(failures) - 3} more' if len(failures) > 3 else ''}); that removed them from {placed} "
            f"INSERT{'' if placed == 1 else 's'} of the block"
        )
    if conv.skipped:
        kinds = ", ".join(f"{count} {one_line(kind)} on {one_line(layer)}"
                          for (layer, kind), count in sorted(conv.skipped.items()))
        reasons.append(f"unsupported entity types on obstacle layers were not imported: {kinds}")
    reasons.extend(losses)
    return reasons


def unassigned_layers(layers: Mapping[str, LayerInfo], block_layers: Mapping[str, Counter[str]],
                      unassigned_inserts: Mapping[str, int] | None = None) -> list[str]:
    """Layers with geometry and no role, as ``"'NAME' (3 LINE, 2 INSERT; 1 LWPOLYLINE inside blocks)"``.

    ``block_layers``: unassigned layers used inside block definitions (layer -> entity type counts). With
    ``unassigned_inserts`` (layer -> INSERTs whose block has layer-0 geometry), an INSERT counts as geometry only
    when its block has such geometry; without it every INSERT does.
    """
    names = [name for name, info in layers.items()
             if info.role is LayerRole.UNASSIGNED or info.reason.startswith(UNASSIGNED_OBSTACLE_REASON)]
    names += sorted(name for name in set(block_layers) | set(unassigned_inserts or {})
                    if name not in layers and (unassigned_inserts or {}).get(name, 1))
    found = []
    for name in names:
        info = layers.get(name)
        top = {kind: n for kind, n in (info.entity_counts if info else {}).items() if kind not in ANNOTATION}
        if unassigned_inserts is not None and info is not None and info.role is LayerRole.UNASSIGNED:
            top.pop("INSERT", None)
            if unassigned_inserts.get(name, 0):
                top["INSERT"] = unassigned_inserts[name]
        elif unassigned_inserts is not None and info is None and unassigned_inserts.get(name, 0):
            top["INSERT"] = unassigned_inserts[name]
        nested = dict(sorted(block_layers.get(name, {}).items()))
        if not (top or nested):
            continue
        what = ", ".join(f"{n} {one_line(kind)}" for kind, n in top.items())
        if nested:
            inside = ", ".join(f"{n} {one_line(kind)}" for kind, n in nested.items())
            what = f"{what}; " if what else ""
            what += f"{inside} inside block definitions"
        note = "" if info is None or info.reason == "no pattern matched" else f"; {one_line(info.reason)}"
        found.append(f"'{one_line(name)}' ({what}{note})")
    return found


def _fixes(damage: bool, unassigned: bool, source: str = "DRAWING") -> str:
    fixes = []
    if unassigned:
        fixes.append("name the layers with --obstacle-layers NAME or --ignore-layers NAME, or decide for all of them "
                     "with --unassigned ignore|obstacle (or let firetwin setup "
                     f"{source} propose a role for every layer, stored beside the drawing; or pass a layer map with "
                     "--layer-map)")
    if damage:
        fixes.append("to run on what could be read, pass --accept-damaged (the verdict and the report then say "
                     "'input repaired')")
    return "; ".join(fixes)


def gate(source: str, damage: Sequence[str], unassigned: Sequence[str], *, policy: Unassigned,
         accept_damaged: bool, explicit_obstacles: bool) -> Integrity:
    """The integrity record of an import, or :class:`InputIntegrityError` when the user must decide.

    ``explicit_obstacles`` (the caller named the obstacle layers) counts as the decision for unassigned layers.
    """
    blocking_unassigned = bool(unassigned) and policy is Unassigned.ERROR and not explicit_obstacles
    blocking_damage = bool(damage) and not accept_damaged
    if blocking_unassigned or blocking_damage:
        reasons = (list(damage) if blocking_damage else []) + (
            [f"layers with geometry but no role: {', '.join(unassigned)}"] if blocking_unassigned else [])
        shown = "; ".join(one_line(reason, limit=400) for reason in reasons[:_SHOWN_REASONS])
        more = f"; and {len(reasons) - _SHOWN_REASONS} more" if len(reasons) > _SHOWN_REASONS else ""
        raise InputIntegrityError(f"{source}: {shown}{more}. To proceed: "
                                  f"{_fixes(blocking_damage, blocking_unassigned, source)}", reasons)
    repairs = [f"input repaired: accepted a damaged input: {reason}" for reason in damage]
    if unassigned and policy is Unassigned.IGNORE:
        repairs.append(f"input repaired: layers without a role left out (--unassigned ignore): {', '.join(unassigned)}")
    elif unassigned and policy is Unassigned.OBSTACLE:
        repairs.append(f"input repaired: layers without a role imported as obstacles of kind other (--unassigned "
                       f"obstacle): {', '.join(unassigned)}")
    return Integrity(damage=tuple(damage), unassigned=tuple(unassigned), repairs=tuple(repairs))
