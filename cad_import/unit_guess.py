"""The unit of a drawing without trustworthy ``$INSUNITS``: the one that makes it building-sized (metric first).

Used by the importer's no-units message and by ``firetwin setup`` (:mod:`cad_import.propose`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from basis.units import LENGTH_UNITS_M

__all__ = ["LONG_UNITS", "PLAUSIBLE_M", "UnitGuess", "guess_units"]

#: the size of a plausible building (m): a warehouse is 10 to 500 m across
PLAUSIBLE_M = (10.0, 500.0)
_TYPICAL_M = math.sqrt(PLAUSIBLE_M[0] * PLAUSIBLE_M[1])
#: the units tried for an extent, metric first (DXF $INSUNITS names)
_CANDIDATE_UNITS = ("m", "cm", "mm", "ft", "in")
#: unit names for sentences
LONG_UNITS = {"m": "metres", "cm": "centimetres", "mm": "millimetres", "dm": "decimetres", "km": "kilometres",
              "in": "inches", "ft": "feet", "yd": "yards"}


@dataclass(frozen=True, slots=True)
class UnitGuess:
    """The proposed drawing unit and why (``reason`` is one sentence for the user)."""

    units: str
    reason: str
    extent_units: float | None = None
    #: the unit is a guess (not ``$INSUNITS``, not the caller's)
    guessed: bool = True


def _size(extent: float, unit: str) -> str:
    return f"{extent * LENGTH_UNITS_M[unit]:.3g} m"


def guess_units(header_units: str | None, extent_units: float | None) -> UnitGuess:
    """The drawing unit: ``$INSUNITS`` when it makes a plausible building, else the unit that does (metric first,
    the one nearest a typical 70 m warehouse), else ``$INSUNITS`` or ``m``.

    ``extent_units`` is the larger side of the drawing's extent in drawing units (None: unknown).

    Examples
    --------
    >>> guess_units(None, 270.0).units, guess_units(None, 1100.0).units, guess_units("in", 20.0).units
    ('m', 'cm', 'm')
    >>> guess_units("cm", 4524.0).reason
    '$INSUNITS says cm: the drawing is 45.2 m across'
    """
    def plausible(unit: str) -> bool:
        return extent_units is not None and PLAUSIBLE_M[0] <= extent_units * LENGTH_UNITS_M[unit] <= PLAUSIBLE_M[1]

    if header_units is not None and (extent_units is None or plausible(header_units)):
        across = f": the drawing is {_size(extent_units, header_units)} across" if extent_units else ""
        return UnitGuess(header_units, f"$INSUNITS says {header_units}{across}", extent_units, guessed=False)
    if extent_units is None or extent_units <= 0:
        return UnitGuess(header_units or "m", "no $INSUNITS and nothing drawn to measure: metres assumed")
    metric = [u for u in _CANDIDATE_UNITS[:3] if plausible(u)]
    fits = metric or [u for u in _CANDIDATE_UNITS[3:] if plausible(u)]
    span = f"{extent_units:.4g} drawing units across"
    if not fits:
        unit = header_units or min(_CANDIDATE_UNITS[:3], key=lambda u: abs(math.log(extent_units * LENGTH_UNITS_M[u]
                                                                                      / _TYPICAL_M)))
        return UnitGuess(unit, f"{span}: no unit makes it {PLAUSIBLE_M[0]:g} to {PLAUSIBLE_M[1]:g} m; {unit} "
                               f"({_size(extent_units, unit)}) is the nearest", extent_units)
    unit = min(fits, key=lambda u: abs(math.log(extent_units * LENGTH_UNITS_M[u] / _TYPICAL_M)))
    header = (f"$INSUNITS says {header_units} ({_size(extent_units, header_units)} across, not a building); "
              if header_units is not None else "no $INSUNITS; ")
    return UnitGuess(unit, f"{header}{span}: a {_size(extent_units, unit)} building if they are {LONG_UNITS[unit]}",
                     extent_units)
