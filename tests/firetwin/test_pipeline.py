"""Pipeline helpers: the expanded-cells rectangles cover exactly the mask."""
from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import planner
from cad_import import Layout
from firetwin.pipeline import mask_rectangles


@settings(max_examples=60, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 12), st.integers(1, 12))))
def test_mask_rectangles_cover_exactly_the_true_cells(mask):
    rows, cols = mask.shape
    ring = shapely.box(0, 0, cols * 0.1 + 0.2, rows * 0.1 + 0.2).difference(shapely.box(0.1, 0.1, cols * 0.1 + 0.1, rows * 0.1 + 0.1))
    grid = planner.OccupancyGrid.from_layout(Layout.from_polygons({"WALLS": ring}), 0.1)
    full = np.zeros(grid.shape, dtype=bool)
    full[1:1 + rows, 1:1 + cols] = mask
    rects = mask_rectangles(full, grid)
    union = shapely.union_all([shapely.box(x, y, x + w, y + h) for x, y, w, h in rects]) if rects else shapely.Polygon()
    expected_cells = [grid.cell_box((r, c)) for r, c in np.argwhere(full)]
    expected = shapely.union_all([shapely.box(*b) for b in expected_cells]) if expected_cells else shapely.Polygon()
    assert abs(union.area - expected.area) < 1e-9
    assert union.symmetric_difference(expected).area < 1e-9
    # the rectangles do not overlap: their areas add up to the cell count
    assert abs(sum(w * h for _, _, w, h in rects) - full.sum() * 0.01) < 1e-9
