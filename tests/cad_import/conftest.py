"""Shared helpers of the importer tests: small drawings built with ezdxf, saved into ``tmp_path``."""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import ezdxf
import pytest
import shapely

from cad_import import Layout, load_layout

SHARED = Path(__file__).resolve().parents[2].parent / "shared"


@pytest.fixture
def new_doc() -> Callable[..., ezdxf.document.Drawing]:
    """``new_doc(units=6)``: an empty R2018 drawing in metres (``$INSUNITS`` = 6) unless told otherwise."""

    def make(units: int | None = 6) -> ezdxf.document.Drawing:
        doc = ezdxf.new("R2018")
        if units is not None:
            doc.header["$INSUNITS"] = units
        return doc

    return make


@pytest.fixture
def load(tmp_path: Path) -> Callable[..., Layout]:
    """``load(doc, **kwargs)``: save ``doc`` to a file in tmp_path and read it back with ``load_layout``."""
    counter = iter(range(1000))

    def run(doc: ezdxf.document.Drawing, **kwargs: object) -> Layout:
        path = tmp_path / f"drawing_{next(counter)}.dxf"
        doc.saveas(path)
        return load_layout(path, **kwargs)

    return run


def assert_same_area(actual: shapely.Geometry, expected: shapely.Geometry, *, tolerance: float) -> None:
    """The symmetric difference of two geometries has less than ``tolerance`` area (m^2)."""
    difference = shapely.symmetric_difference(actual, expected).area
    assert difference < tolerance, f"symmetric difference {difference:.6g} m^2 >= {tolerance:g} m^2"
