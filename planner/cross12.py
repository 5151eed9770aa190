"""The 12-neighbourhood cross search of the paper's ref. [29], as far as the paper describes it (table 3).

The paper (section 2.3.1) says only this about [29]: the robot's size is handled by an obstacle *search matrix*
("cross-obstacle search" and "m-shaped obstacle search") checked while the search runs instead of inflating the
obstacles first; the safety distance changes with the size of that matrix; the search uses a 12-neighbourhood,
"improves the search efficiency" and "leads to the increase of the path length". Neither the matrix, the move
costs, the tie-breaking nor the map of its figure 5(a) is given, so the paper's 224 / 18 / 7957 cannot be
reproduced exactly. This module implements the reading that the text supports, and says where it guesses:

* **12-neighbourhood moves**: the 8 neighbours plus the 4 axial jumps of two cells, i.e. every cell within
  Manhattan distance 2 (4 + 4 + 4 = 12). A jump costs 2 and needs its middle cell feasible (guess: [29]'s costs
  are not given).
* **Cross search matrix** of ``arm_cells``: a cell is feasible when it is free and so are the ``arm_cells`` cells
  on each of its four axes (cells off the grid count as obstacles). It is checked lazily, during the search, for
  each cell the search reaches (``obstacle_lookups`` counts the cells read). A cross sees no obstacle on the
  diagonals, so the clearance it guarantees is anisotropic: ``arm_cells + 0.5`` cells along the axes but only
  ``sqrt(2) / 2`` of a cell past a diagonal corner, whatever the arm (the reason [29] also has an "m-shaped"
  matrix). A diagonal step needs both orthogonal cells feasible (no corner crossing, as in the paper's 8-safe rule).
* A* with the octile heuristic (consistent for these costs), ties toward larger g; ``expanded`` counts closed
  cells, the paper's "ergodic grid number".

Pure Python + numpy (the table-3 maps are small); never imports the twin, reports or ``firetwin``.

>>> import numpy as np
>>> free = np.zeros((5, 7), bool)
>>> res = cross12_search(free, (2, 0), (2, 6), arm_cells=0)
>>> res.cost, res.cells.tolist()
(6.0, [[2, 0], [2, 2], [2, 4], [2, 6]])
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from basis.checks import check_int
from basis.errors import ConfigError
from planner.errors import GoalOccupiedError, NoPathError, OutOfBoundsError, StartOccupiedError
from planner.types import CellArray

#: the 12-neighbourhood: ``(d_row, d_col, cost in cells)``; the last four are the two-cell axial jumps
MOVES_12: tuple[tuple[int, int, float], ...] = (
    (0, 1, 1.0), (1, 0, 1.0), (0, -1, 1.0), (-1, 0, 1.0),
    (1, 1, math.sqrt(2.0)), (1, -1, math.sqrt(2.0)), (-1, 1, math.sqrt(2.0)), (-1, -1, math.sqrt(2.0)),
    (0, 2, 2.0), (2, 0, 2.0), (0, -2, 2.0), (-2, 0, 2.0),
)


@dataclass(frozen=True, slots=True, eq=False)
class CrossSearchResult:
    """Result of :func:`cross12_search`.

    Attributes
    ----------
    cells : (k, 2) int ndarray
        ``(row, col)`` of the path's nodes, start first; consecutive nodes are 12-neighbours (a two-cell jump
        skips its middle cell).
    cost : float
        Path length in cells (1 orthogonal, sqrt(2) diagonal, 2 per jump).
    expanded : int
        Cells closed by the search (the paper's "ergodic grid number").
    reached : int
        Cells whose feasibility was decided (each one once).
    obstacle_lookups : int
        Grid cells read by the cross checks.
    arm_cells : int
        Arm length of the cross search matrix, cells.
    """

    cells: CellArray
    cost: float
    expanded: int
    reached: int
    obstacle_lookups: int
    arm_cells: int


def cross_feasible(blocked: ArrayLike, arm_cells: int) -> NDArray[np.bool_]:
    """Every cell's cross check at once: free, with ``arm_cells`` free cells on each axis (off-grid = blocked).

    Equivalent to eroding the free space with a plus-shaped structuring element; the search itself decides cells
    lazily with the same rule (this whole-grid version is for tests and figures).

    >>> import numpy as np
    >>> g = np.zeros((3, 3), bool); g[0, 0] = True
    >>> cross_feasible(g, 1).astype(int).tolist()
    [[0, 0, 0], [0, 1, 0], [0, 0, 0]]
    """
    arr = np.asarray(blocked, dtype=bool)
    arm = check_int(arm_cells, "arm_cells", minimum=0)
    rows, cols = arr.shape
    padded = np.ones((rows + 2 * arm, cols + 2 * arm), bool)
    padded[arm:arm + rows, arm:arm + cols] = arr
    bad = arr.copy()
    for k in range(1, arm + 1):
        bad |= padded[arm - k:arm - k + rows, arm:arm + cols]
        bad |= padded[arm + k:arm + k + rows, arm:arm + cols]
        bad |= padded[arm:arm + rows, arm - k:arm - k + cols]
        bad |= padded[arm:arm + rows, arm + k:arm + k + cols]
    out: NDArray[np.bool_] = ~bad
    return out


class _CrossCheck:
    """The cross obstacle check of a cell (memoised): free, and ``arm`` free cells up, down, left and right; counts
    the obstacle look-ups (the paper's cost measure)."""

    def __init__(self, grid: NDArray[np.bool_], arm: int) -> None:
        self.cells = grid.tolist()
        self.rows, self.cols = int(grid.shape[0]), int(grid.shape[1])
        self.arm = arm
        self.known: dict[int, bool] = {}
        self.lookups = 0

    def __call__(self, r: int, c: int) -> bool:
        if not (0 <= r < self.rows and 0 <= c < self.cols):
            return False
        key = r * self.cols + c
        known = self.known.get(key)
        if known is not None:
            return known
        self.lookups += 1
        ok = not self.cells[r][c]
        for k in range(1, self.arm + 1):
            if not ok:
                break
            for rr, cc in ((r - k, c), (r + k, c), (r, c - k), (r, c + k)):
                self.lookups += 1
                if not (0 <= rr < self.rows and 0 <= cc < self.cols) or self.cells[rr][cc]:
                    ok = False
                    break
        self.known[key] = ok
        return ok


def cross12_search(blocked: ArrayLike, start: tuple[int, int], goal: tuple[int, int], *, arm_cells: int = 1) -> CrossSearchResult:
    """A* over the 12-neighbourhood with the cross obstacle check of ``arm_cells`` (see the module docstring).

    Parameters
    ----------
    blocked : (H, W) bool array_like
        True = obstacle (not inflated), indexed ``[row, col]``.
    start, goal : (row, col)
        Cells; both must pass the cross check.
    arm_cells : int
        Arm length of the cross search matrix, cells (>= 0; 0 = point robot).

    Returns
    -------
    CrossSearchResult

    Raises
    ------
    OutOfBoundsError
        An endpoint off the grid.
    StartOccupiedError, GoalOccupiedError
        An endpoint fails the cross check.
    NoPathError
        Start and goal are not connected through feasible cells.
    ConfigError
        ``blocked`` not 2-D, or a bad ``arm_cells``.
    """
    grid = np.asarray(blocked, dtype=bool)
    if grid.ndim != 2:
        raise ConfigError(f"blocked must be a 2-D (H, W) bool array, got shape {grid.shape}")
    arm = check_int(arm_cells, "arm_cells", minimum=0)
    rows, cols = int(grid.shape[0]), int(grid.shape[1])
    is_feasible = _CrossCheck(grid, arm)
    for name, cell, error in (("start", start, StartOccupiedError), ("goal", goal, GoalOccupiedError)):
        r, c = int(cell[0]), int(cell[1])
        if not (0 <= r < rows and 0 <= c < cols):
            raise OutOfBoundsError(f"{name} cell (row {r}, col {c}) is outside the {rows} x {cols} grid")
        if not is_feasible(r, c):
            raise error(f"{name} cell (row {r}, col {c}) fails the cross check of arm {arm} cell(s)")
    s = int(start[0]) * cols + int(start[1])
    t = int(goal[0]) * cols + int(goal[1])
    gr, gc = int(goal[0]), int(goal[1])
    sqrt2m2 = math.sqrt(2.0) - 2.0

    def heuristic(r: int, c: int) -> float:
        dr, dc = abs(r - gr), abs(c - gc)
        return float(dr + dc) + sqrt2m2 * float(min(dr, dc))

    g: dict[int, float] = {s: 0.0}
    parent: dict[int, int] = {s: -1}
    closed: set[int] = set()
    heap: list[tuple[float, float, int]] = [(heuristic(int(start[0]), int(start[1])), -0.0, s)]
    while heap:
        _, neg_g, node = heapq.heappop(heap)
        if node in closed or -neg_g > g[node] + 1e-12:
            continue
        closed.add(node)
        if node == t:
            break
        r, c = divmod(node, cols)
        base = g[node]
        for dr, dc, step in MOVES_12:
            nr, nc = r + dr, c + dc
            if not is_feasible(nr, nc):
                continue
            if dr != 0 and dc != 0 and not (is_feasible(r + dr, c) and is_feasible(r, c + dc)):
                continue
            if (abs(dr) == 2 or abs(dc) == 2) and not is_feasible(r + dr // 2, c + dc // 2):
                continue
            child = nr * cols + nc
            if child in closed:
                continue
            cost = base + step
            if cost < g.get(child, math.inf) - 1e-12:
                g[child] = cost
                parent[child] = node
                heapq.heappush(heap, (cost + heuristic(nr, nc), -cost, child))
    if t not in closed:
        raise NoPathError(
            f"no path from cell (row {start[0]}, col {start[1]}) to cell (row {goal[0]}, col {goal[1]}) "
            f"through cells passing the cross check of arm {arm} cell(s)"
        )
    order = [t]
    while parent[order[-1]] != -1:
        order.append(parent[order[-1]])
    order.reverse()
    path = np.array([divmod(n, cols) for n in order], dtype=np.int64).reshape(-1, 2)
    path.setflags(write=False)
    return CrossSearchResult(
        cells=path, cost=float(g[t]), expanded=len(closed), reached=len(is_feasible.known),
        obstacle_lookups=is_feasible.lookups, arm_cells=arm,
    )
