"""twin.render_view: a PNG picture of the twin's scene with the driven trajectory (issue 13)."""
from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image
from shapely.geometry import box

from basis.errors import ConfigError
from cad_import.layout import Layout
from twin import render_view


@pytest.fixture(scope="module")
def layout() -> Layout:
    return Layout.from_polygons({"SHELVES": box(2, 2, 8, 3), "WALLS": box(0, 0, 10, 6).difference(box(0.2, 0.2, 9.8, 5.8))})


def test_render_view_returns_a_png_of_the_requested_size_with_a_picture(layout):
    trajectory = np.array([[0.0, 1.0, 1.0, 0.0], [5.0, 5.0, 1.0, 0.0], [9.0, 9.0, 4.0, 1.2]])
    png = render_view(layout, trajectory, width_px=320, height_px=200)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    image = Image.open(io.BytesIO(png))
    assert image.size == (320, 200) and image.mode == "RGB"
    pixels = np.asarray(image).reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 20  # not a single colour: floor, shelves, walls, path, robot
    # the robot (red) and the trajectory ribbon (blue) are in the picture
    red = (pixels[:, 0] > 150) & (pixels[:, 1] < 60) & (pixels[:, 2] < 60)
    blue = (pixels[:, 2] > 150) & (pixels[:, 0] < 80)
    assert red.sum() > 10 and blue.sum() > 10


def test_render_view_accepts_xy_yaw_rows_and_refuses_bad_sizes(layout):
    png = render_view(layout, [(1.0, 1.0, 0.0), (9.0, 1.0, 0.0)], width_px=64, height_px=48)
    assert Image.open(io.BytesIO(png)).size == (64, 48)
    with pytest.raises(ConfigError, match="width_px"):
        render_view(layout, [(1.0, 1.0, 0.0)], width_px=0)
    with pytest.raises(ConfigError, match="trajectory_xy_yaw"):
        render_view(layout, [1.0, 2.0])


@pytest.mark.parametrize("layer", ["BLOCKED (what-if)", "NOGO", "COLUMNS", "MISC"])
def test_every_obstacle_kind_is_drawn_in_its_colour(layer: str) -> None:
    """A what-if blockage (``run --block``) and every other kind of obstacle is drawn (``run --block`` with the
    twin stopped on a KeyError for the blockage's kind)."""
    from twin.render import _RGBA

    scene = Layout.from_polygons({layer: box(4, 2, 6, 4), "WALLS": box(0, 0, 10, 6).difference(box(0.2, 0.2, 9.8, 5.8))})
    kind = scene.kind_of(layer).value
    png = render_view(scene, np.array([[0.0, 1.0, 1.0, 0.0], [5.0, 8.0, 1.0, 0.0]]), width_px=240, height_px=160)
    pixels = np.asarray(Image.open(io.BytesIO(png))).reshape(-1, 3).astype(int)
    colour = np.array(_RGBA[kind][:3]) * 255
    # lit and shaded faces differ from the flat colour: the obstacle's hue, within the lighting's spread
    hue = colour / max(colour.max(), 1.0)
    seen = pixels[(pixels.max(axis=1) > 40)]
    share = np.abs(seen / seen.max(axis=1, keepdims=True) - hue).max(axis=1) < 0.08
    assert share.sum() > 50, kind
