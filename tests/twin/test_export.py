"""export_scene writes a glb/obj that trimesh reads back with the extruded heights."""
from __future__ import annotations

import pytest
import trimesh
from shapely.geometry import box

from cad_import.layout import Layout
from firetwin.errors import ConfigError
from twin import export_scene


@pytest.fixture()
def layout() -> Layout:
    return Layout.from_polygons(
        {"SHELVES": box(0, 0, 1, 2), "WALLS": box(-2, -2, 4, 4).difference(box(-1.8, -1.8, 3.8, 3.8)), "NOGO": box(2, 2, 3, 3)}
    )


@pytest.mark.parametrize("suffix", [".glb", ".obj"])
def test_export_round_trips_through_trimesh(layout, tmp_path, suffix):
    path = export_scene(layout, tmp_path / f"scene{suffix}")
    assert path.exists() and path.stat().st_size > 0
    loaded = trimesh.load(path, force="scene")
    lo, hi = loaded.bounds
    assert hi[2] == pytest.approx(3.0, abs=1e-6)  # the walls are the tallest
    assert lo[0] <= -2.0 and hi[0] >= 4.0
    if suffix == ".glb":
        assert {"SHELVES", "WALLS", "NOGO", "FLOOR"} <= set(loaded.geometry)
        shelf = loaded.geometry["SHELVES"]
        assert shelf.bounds[1][2] == pytest.approx(2.0) and shelf.volume == pytest.approx(2.0 * 2.0, rel=1e-6)
        ring = loaded.geometry["WALLS"]
        assert ring.volume == pytest.approx(layout.obstacles_by_layer["WALLS"].area * 3.0, rel=1e-6)  # hole kept


def test_export_rejects_unknown_suffix(layout, tmp_path):
    with pytest.raises(ConfigError, match="suffix"):
        export_scene(layout, tmp_path / "scene.stl")
