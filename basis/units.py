"""The one unit table: length units by name, parsing of user-given lengths (``30cm``, ``0.3m``, ``2ft``).

A bare number is metres. The drawing-unit codes of DXF ``$INSUNITS`` stay in the importer (they are a DXF fact);
their names resolve through :data:`LENGTH_UNITS_M`.
"""
from __future__ import annotations

import math
import re

from basis.errors import ConfigError

#: metres per unit, by canonical short name
LENGTH_UNITS_M: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "dm": 0.1,
    "km": 1000.0,
    "in": 0.0254,
    "ft": 0.3048,
    "yd": 0.9144,
}

#: long and plural spellings accepted for the canonical names
UNIT_ALIASES: dict[str, str] = {
    "meter": "m", "meters": "m", "metre": "m", "metres": "m",
    "centimeter": "cm", "centimeters": "cm", "centimetre": "cm", "centimetres": "cm",
    "millimeter": "mm", "millimeters": "mm", "millimetre": "mm", "millimetres": "mm",
    "inch": "in", "inches": "in", "foot": "ft", "feet": "ft", "yard": "yd", "yards": "yd",
}

_LENGTH_RE = re.compile(
    r"^\s*([-+]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|(?i:inf(?:inity)?|nan)(?![a-zA-Z])))\s*([a-zA-Z]*)\s*$"
)


def split_length(text: str) -> tuple[str, str]:
    """``"6e-1m"`` -> ``("6e-1", "m")``: the number and the unit of a length (``("", "")`` if it is not one).

    Examples
    --------
    >>> split_length("70cm"), split_length("1e1"), split_length("x")
    (('70', 'cm'), ('1e1', ''), ('', ''))
    """
    match = _LENGTH_RE.match(str(text))
    return (match.group(1), match.group(2)) if match else ("", "")


def unit_metres(name: object, *, parameter: str = "units") -> tuple[str, float]:
    """Canonical unit name and metres per unit for a unit name (case-insensitive, long names accepted).

    Raises
    ------
    ConfigError
        For an unknown unit (names ``parameter`` and lists the accepted names).

    Examples
    --------
    >>> unit_metres("Inches")
    ('in', 0.0254)
    """
    key = str(name).strip().lower()
    key = UNIT_ALIASES.get(key, key)
    if key not in LENGTH_UNITS_M:
        raise ConfigError(f"{parameter}: unknown unit {name!r} (use one of {', '.join(LENGTH_UNITS_M)})")
    return key, LENGTH_UNITS_M[key]


def parse_length(text: str | float | int, *, name: str = "length", allow_zero: bool = True) -> float:
    """Parse a length with an optional unit suffix and return it in metres.

    Parameters
    ----------
    text : str or number
        ``"30cm"``, ``"0.3m"``, ``"300mm"``, ``"0.3"`` (bare numbers are metres).
    name : str
        The parameter's name, used in the error message (e.g. ``"--cell"``).
    allow_zero : bool
        Whether 0 is accepted; negative values never are.

    Raises
    ------
    ConfigError
        For text that is not a finite non-negative length with a known unit.

    Examples
    --------
    >>> parse_length("30cm")
    0.3
    >>> parse_length("2.5 mm")
    0.0025
    """
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value = float(text)
    else:
        match = _LENGTH_RE.match(str(text))
        if not match:
            raise ConfigError(f"{name}: {text!r} is not a length (use e.g. 30cm, 0.3m, 300mm)")
        unit_text = match.group(2) or "m"
        key = UNIT_ALIASES.get(unit_text.lower(), unit_text.lower())
        if key not in LENGTH_UNITS_M:
            raise ConfigError(
                f"{name}: unknown unit {match.group(2)!r} in {text!r} (use one of {', '.join(LENGTH_UNITS_M)})"
            )
        value = round(float(match.group(1)) * LENGTH_UNITS_M[key], 12)
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        bound = "non-negative" if allow_zero else "positive"
        raise ConfigError(f"{name}: {text!r} must be a finite {bound} length")
    return value
