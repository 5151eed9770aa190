"""Route planning on warehouse grids (paper sections 2.1-2.3): safe occupancy grid, improved 8-way A*,
inflection-point-first Floyd smoothing, path metrics. Pure numpy/numba/shapely; never imports the twin or reports.

>>> import numpy as np, planner
>>> grid = np.zeros((4, 4), bool); grid[1:3, 1] = True
>>> res = planner.astar(grid, (0, 0), (3, 3), moves="8-safe")
>>> round(res.cost, 6), planner.line_of_sight(grid, (0, 0), (3, 3))
(5.414214, False)
"""
from __future__ import annotations

from planner.astar import SearchWorkspace, astar, search, widest_path_value
from planner.diagnose import pinch_point, pinch_sides, reachable_mask
from planner.errors import (
    GoalOccupiedError,
    GridTooLargeError,
    NoPathError,
    OutOfBoundsError,
    PlanningError,
    StartOccupiedError,
)
from planner.cells import world_to_cell_units
from planner.grid import BYTES_PER_CELL, DEFAULT_MEMORY_BUDGET_BYTES, OccupancyGrid, check_memory_budget, inflate, rasterise
from planner.inflate import distance_field, guaranteed_clearance
from planner.los import line_of_sight
from planner.metrics import path_metrics
from planner.plan import nearest_free_cell, plan, polyline_clearance
from planner.smooth import inflection_indices, smooth, smooth_with_stats
from planner.types import (
    Algorithm,
    AStarResult,
    InflectionCriterion,
    Moves,
    PathMetrics,
    Pinch,
    PlanResult,
    Rasterisation,
    SearchView,
    Smoothing,
    SmoothResult,
)

__all__ = [
    "Algorithm",
    "AStarResult",
    "BYTES_PER_CELL",
    "DEFAULT_MEMORY_BUDGET_BYTES",
    "GoalOccupiedError",
    "GridTooLargeError",
    "InflectionCriterion",
    "Moves",
    "NoPathError",
    "OccupancyGrid",
    "OutOfBoundsError",
    "PathMetrics",
    "Pinch",
    "PlanResult",
    "PlanningError",
    "Rasterisation",
    "SearchView",
    "SearchWorkspace",
    "SmoothResult",
    "Smoothing",
    "StartOccupiedError",
    "astar",
    "check_memory_budget",
    "distance_field",
    "guaranteed_clearance",
    "inflate",
    "inflection_indices",
    "line_of_sight",
    "nearest_free_cell",
    "path_metrics",
    "pinch_point",
    "pinch_sides",
    "plan",
    "polyline_clearance",
    "rasterise",
    "reachable_mask",
    "search",
    "smooth",
    "smooth_with_stats",
    "widest_path_value",
    "world_to_cell_units",
]
