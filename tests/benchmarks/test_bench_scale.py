"""The tiled warehouse of benchmarks/bench_scale.py: issue 21's tiling (a dock per 2 x 2 block of tiles) and the one
with a dock in every tile, read back through the importer."""
from __future__ import annotations

import pytest

from tests._benchmarks import load_benchmark


@pytest.fixture(scope="module")
def scale():  # type: ignore[no-untyped-def]
    return load_benchmark("bench_scale")


@pytest.mark.parametrize(("dock_every", "docks"), [(2, 1), (1, 4)])
def test_a_2x2_tiling_has_every_probe_once_and_its_docks(scale, tmp_path, dock_every, docks) -> None:  # type: ignore[no-untyped-def]
    from cad_import import load_layout

    path = tmp_path / "tiled.dxf"
    assert scale.build_tiling(path, 2, dock_every) == (4 * 42, docks)
    layout = load_layout(path)
    assert len(layout.probes) == 4 * 42 and len(layout.docks) == docks
    assert {a.split("-", 1)[0] for a in layout.probes} == {"T00", "T01", "T10", "T11"}
    minx, miny, maxx, maxy = layout.bounds
    assert maxx - minx > 2 * 44.7 and maxy - miny > 2 * 39.9
