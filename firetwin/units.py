"""Parsing of user-given lengths: ``30cm``, ``0.3m``, ``300mm``, ``2ft``, ``12in``; a bare number is metres."""
from __future__ import annotations

import math
import re

from firetwin.errors import ConfigError

#: metres per unit, for the unit names accepted in lengths
LENGTH_UNITS_M: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "km": 1000.0,
    "in": 0.0254,
    "ft": 0.3048,
}

_LENGTH_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-zA-Z]*)\s*$")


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
        unit = match.group(2).lower() or "m"
        if unit not in LENGTH_UNITS_M:
            raise ConfigError(
                f"{name}: unknown unit {match.group(2)!r} in {text!r} (use one of {', '.join(LENGTH_UNITS_M)})"
            )
        value = round(float(match.group(1)) * LENGTH_UNITS_M[unit], 12)
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        bound = "non-negative" if allow_zero else "positive"
        raise ConfigError(f"{name}: {text!r} must be a finite {bound} length")
    return value
