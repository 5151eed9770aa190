"""Raster floor plans (PNG/BMP/JPG) to a :class:`Layout`: dark pixels are obstacles (the paper's MATLAB tool).

The image is read greyscale with Pillow; a pixel whose brightness (0 = black .. 1 = white) is below ``threshold``
is an obstacle (``invert=True`` flips this). Pixels are squares of ``width_m / image_width`` metres; the top row of
the image is the largest y. Obstacle pixels become horizontal runs, runs repeated on consecutive rows merge into
rectangles, and the rectangles are unioned into polygons on one layer, ``OBSTACLES``.
"""
from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import shapely
from numpy.typing import NDArray

from basis.checks import check_finite
from basis.errors import ConfigError
from basis.text import one_line
from basis.rects import mask_rectangles
from cad_import.budgets import ImportBudgets, budget_error, check_regular_file, resolve_budgets
from cad_import.document import check_path
from cad_import.errors import CadImportError
from cad_import.geometry import fast_union, polygonal
from cad_import.layout import LayerInfo, LayerRole, Layout

__all__ = ["LAYER_NAME", "MAX_IMAGE_PIXELS", "load_image"]

#: the layer name of an image's obstacles
LAYER_NAME = "OBSTACLES"


#: most pixels an image may have (a floor plan of 7000 x 7000 px; more is a mistake or a decompression bomb)
MAX_IMAGE_PIXELS = 50_000_000
#: working bytes per pixel while decoding and tracing (the decoded image, brightness, mask, run search)
_BYTES_PER_PIXEL = 16
#: row runs allowed per rectangle of the ``image_rectangles`` budget (runs on consecutive rows merge)
_RUNS_PER_RECTANGLE = 16


def _grey_pixels(file_path: Path, source: str, budgets: ImportBudgets) -> NDArray[np.float32]:
    """The image as brightness 0..1, ``(rows, cols)``; its declared size (pixels and the memory they need) is
    checked before any pixel is decoded."""
    import warnings

    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(file_path) as image:
                cols, rows = image.size
                if cols * rows > MAX_IMAGE_PIXELS:
                    raise CadImportError(_too_big(source, cols, rows))
                needed_mb = cols * rows * _BYTES_PER_PIXEL / 1e6
                if needed_mb > budgets.memory_mb:
                    raise budget_error(source, f"the {cols} x {rows} px image needs about {needed_mb:,.0f} MB to "
                                       f"decode and trace", needed_mb, "memory_mb", budgets.memory_mb)
                image.load()
                return np.asarray(image.convert("L"), dtype=np.float32) / 255.0
    except CadImportError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as error:
        size = re.search(r"(\d+) pixels", str(error))
        detail = f" ({size.group(1)} pixels)" if size else ""
        raise CadImportError(f"{source}: the image is too large to decode{detail}, more than "
                             f"{MAX_IMAGE_PIXELS // 1_000_000} million pixels; scale it down") from None
    except UnidentifiedImageError:
        raise CadImportError(f"{source}: not an image Pillow can read (use PNG, BMP or JPEG)") from None
    except MemoryError:
        raise CadImportError(f"{source}: the image does not fit in memory; scale it down") from None
    except (OSError, ValueError, SyntaxError, EOFError) as error:  # truncated or damaged image data
        raise CadImportError(f"{source}: the image cannot be decoded ({one_line(error)})") from None


def _rectangles(mask: NDArray[np.bool_], source: str, budget: int) -> NDArray[np.intp]:
    """The rectangles of the obstacle pixels, refused before the work when the row runs or rectangles are too many
    (a checkerboard of single pixels would make millions of polygons)."""
    runs = int(np.count_nonzero(mask[:, 0])) + int(np.count_nonzero(mask[:, 1:] & ~mask[:, :-1]))
    if runs > budget * _RUNS_PER_RECTANGLE:
        raise budget_error(source, f"the obstacle pixels form {runs:,} row runs (at most {_RUNS_PER_RECTANGLE} per "
                           f"rectangle of the budget); a noisy or dithered image? clean it or raise the threshold",
                           runs / _RUNS_PER_RECTANGLE, "image_rectangles", budget)
    rects = mask_rectangles(mask)
    if len(rects) > budget:
        raise budget_error(source, f"the obstacle pixels form {len(rects):,} rectangles; a noisy or dithered image? "
                           f"clean it or raise the threshold", len(rects), "image_rectangles", budget)
    return rects


def _too_big(source: str, cols: int, rows: int) -> str:
    return (f"{source}: the image is {cols} x {rows} px ({cols * rows / 1e6:.0f} million pixels), more than "
            f"{MAX_IMAGE_PIXELS // 1_000_000} million; scale it down")


def load_image(
    path: str | os.PathLike[str],
    *,
    width_m: float,
    threshold: float = 0.5,
    invert: bool = False,
    budgets: ImportBudgets | Mapping[str, float] | None = None,
) -> Layout:
    """Read a floor-plan image into a :class:`Layout` of obstacle polygons in metres.

    Parameters
    ----------
    path : str or path-like
        PNG, BMP or JPEG file (any format Pillow reads).
    width_m : float
        Real width in metres of the whole image; the pixel size is ``width_m / image width`` (square pixels).
    threshold : float
        Brightness in 0..1 below which a pixel is an obstacle.
    invert : bool
        Bright pixels (at or above ``threshold``) are obstacles instead.
    budgets : ImportBudgets or mapping, optional
        Raised resource budgets (``file_mb``, ``memory_mb``, ``image_rectangles``; :mod:`cad_import.budgets`).

    Returns
    -------
    Layout
        ``units="px"``, one obstacle layer ``OBSTACLES``; the image's lower-left corner is the origin.

    Raises
    ------
    CadImportError
        For a path that is not a file path, a missing, unreadable or damaged image, one of more than
        :data:`MAX_IMAGE_PIXELS` pixels (checked from its header, before decoding), one over a resource budget
        (file size, decoding memory, rectangles; checked before the work), a bad ``width_m`` or ``threshold``, or
        an image without obstacle pixels.
    """
    file_path = check_path(path)
    source = one_line(file_path, limit=300)
    try:
        width = check_finite(width_m, "width_m", positive=True, unit="m")
        level = check_finite(threshold, "threshold", minimum=0.0, maximum=1.0)
        limits = resolve_budgets(budgets)
    except (ConfigError, CadImportError) as error:
        raise CadImportError(f"{source}: {one_line(error)}") from None
    if not file_path.exists():
        raise CadImportError(f"{source}: no such image file")
    check_regular_file(file_path, source, what="image file", limit_bytes=limits.file_mb * 1e6, budget="file_mb")
    grey = _grey_pixels(file_path, source, limits)
    if grey.ndim != 2 or grey.size == 0:
        raise CadImportError(f"{source}: the image has no pixels")
    rows, cols = grey.shape
    mask = grey >= level if invert else grey < level
    count = int(mask.sum())
    if count == 0:
        raise CadImportError(
            f"{source}: no obstacle pixels ({'brightness >= ' if invert else 'brightness < '}{level:g}); "
            f"check threshold / invert"
        )
    pixel = width / cols
    rects = _rectangles(mask, source, limits.image_rectangles)
    # row r spans y from (rows - r - 1) * pixel to (rows - r) * pixel: the top row is the largest y
    boxes = shapely.box(rects[:, 2] * pixel, (rows - rects[:, 1]) * pixel, rects[:, 3] * pixel, (rows - rects[:, 0]) * pixel)
    obstacles = polygonal(fast_union(boxes))  # the rectangles tile the mask: a coverage union when it holds
    info = LayerInfo(LAYER_NAME, LayerRole.OBSTACLE, {"PIXEL": count},
                     f"pixels {'at or above' if invert else 'below'} brightness {level:g}")
    return Layout(
        obstacles=obstacles,
        bounds=obstacles.bounds,
        units="px",
        warnings=(),
        layers={LAYER_NAME: info},
        obstacles_by_layer={LAYER_NAME: obstacles},
        source=source,
    )
