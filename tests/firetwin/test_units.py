"""Length parsing for CLI flags: units, bare metres, and one-line errors naming the flag."""
from __future__ import annotations

import pytest

from firetwin.errors import ConfigError
from firetwin.units import parse_length


@pytest.mark.parametrize(
    ("text", "metres"),
    [("30cm", 0.30), ("0.3m", 0.30), ("300mm", 0.30), ("0.3", 0.30), ("2ft", 0.6096), ("12in", 0.3048), (" 5 CM ", 0.05), (".5", 0.5)],
)
def test_lengths_with_units(text, metres):
    assert parse_length(text) == pytest.approx(metres, abs=1e-12)


@pytest.mark.parametrize("text", ["abc", "30 parsecs", "-1cm", "nan", "inf", "", "1e999m"])
def test_bad_lengths_name_the_flag(text):
    with pytest.raises(ConfigError, match=r"^--cell: "):
        parse_length(text, name="--cell")


def test_zero_may_be_refused():
    assert parse_length("0") == 0.0
    with pytest.raises(ConfigError, match="positive"):
        parse_length("0cm", name="--cell", allow_zero=False)
