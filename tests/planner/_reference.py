"""Independent references for the planner tests: a Dijkstra on the explicit move graph (scipy) and a shapely
line-of-sight oracle."""
from __future__ import annotations

import math

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, box

ORTHO = [(0, 1), (0, -1), (1, 0), (-1, 0)]
DIAG = [(1, 1), (1, -1), (-1, 1), (-1, -1)]


def move_graph(blocked: np.ndarray, moves: str):
    """Sparse adjacency of the move graph: 4 = orthogonal, 8 = plus diagonals with free target,
    8-safe = diagonals also need both orthogonal neighbours free."""
    rows, cols = blocked.shape
    src, dst, w = [], [], []
    steps = list(ORTHO) + ([] if moves == "4" else list(DIAG))
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            for dr, dc in steps:
                rr, cc = r + dr, c + dc
                if not (0 <= rr < rows and 0 <= cc < cols) or blocked[rr, cc]:
                    continue
                if dr and dc and moves == "8-safe" and (blocked[r + dr, c] or blocked[r, c + dc]):
                    continue
                src.append(r * cols + c)
                dst.append(rr * cols + cc)
                w.append(math.sqrt(2.0) if dr and dc else 1.0)
    n = rows * cols
    return coo_matrix((w, (src, dst)), shape=(n, n)).tocsr()


def dijkstra_cost(blocked: np.ndarray, start, goal, moves: str) -> float:
    cols = blocked.shape[1]
    dist = dijkstra(move_graph(blocked, moves), indices=start[0] * cols + start[1])
    return float(dist[goal[0] * cols + goal[1]])


def shapely_line_of_sight(blocked: np.ndarray, a, b) -> bool:
    """Cell [r, c] is the square [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5] (centres at integers); the segment between
    the centres must not meet (touching counts) any blocked square."""
    rs, cs = np.nonzero(blocked)
    if len(rs) == 0:
        return True
    squares = shapely.box(cs - 0.5, rs - 0.5, cs + 0.5, rs + 0.5)
    segment = LineString([(a[1], a[0]), (b[1], b[0])]) if tuple(a) != tuple(b) else shapely.Point(a[1], a[0])
    return not bool(np.any(shapely.intersects(squares, segment)))
