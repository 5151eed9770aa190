"""The planner's compiled numba kernels, one import for the sibling modules; each concept has its own module:

* :mod:`planner._moves` — the njit wrapper, move-set codes, directions, neighbour mask and THE move table;
* :mod:`planner._heap` — THE heap (4-ary, interleaved ``(key, node)`` pairs);
* :mod:`planner._search_kernels` — A*, Jump Point Search, read-backs, bottleneck search and pinch, flood fill;
* :mod:`planner._costfield_kernels` — the multi-source Dijkstra (cost fields) and the bottleneck field;
* :mod:`planner._smooth_kernels` — line of sight, path check, the smoothings;
* :mod:`planner._raster_kernels` — rasterisation (distance band, even-odd fill).

Everything works on plain arrays; the public wrappers in the sibling modules validate inputs and convert units.
"""
from __future__ import annotations

from planner._heap import grow as _grow
from planner._heap import pop as _hpop
from planner._heap import push as _hpush
from planner._moves import (
    DIR_DC,
    DIR_DR,
    DIR_OF,
    MOVES_4,
    MOVES_8,
    MOVES_8_SAFE,
    SQRT2,
    move_table,
    neighbour_mask,
    njit,
    step_value,
)
from planner._raster_kernels import centres_inside, distance_band
from planner._search_kernels import (
    TIE_WEIGHT,
    astar_padded,
    flood_fill,
    jps_padded,
    path_pinch,
    reconstruct,
    reconstruct_jumps,
    widest_path_tree,
)
from planner._smooth_kernels import (
    _inflection_flags,
    check_path,
    line_of_sight_kernel,
    smooth_all_nodes,
    smooth_inflection_floyd,
)

__all__ = [
    "DIR_DC", "DIR_DR", "DIR_OF", "_inflection_flags", "MOVES_4", "MOVES_8", "MOVES_8_SAFE", "SQRT2", "TIE_WEIGHT", "_grow", "_hpop",
    "_hpush", "astar_padded", "centres_inside", "check_path", "distance_band", "flood_fill", "jps_padded",
    "line_of_sight_kernel", "move_table", "neighbour_mask", "njit", "path_pinch", "reconstruct", "reconstruct_jumps",
    "smooth_all_nodes", "smooth_inflection_floyd", "step_value", "widest_path_tree",
]
