"""Passages: the free floor at the travel clearance split into the ways a blockage can close.

The free cells of the travel grid (obstacles inflated by the body's planning clearance, so the free cells are where
the robot's centre may be) are thinned to a one-cell skeleton (:func:`thin`, Zhang-Suen), the skeleton's short spurs
into corners are pruned, and the skeleton is cut at its branch points. Each remaining branch is one passage: an aisle
between two shelf rows, a door, a cross aisle, a narrow place, a dead-end aisle. Every free cell belongs to the
passage (or branch point) of its nearest skeleton cell, which gives the passage its polygon.

A blockage of a passage is a *cut*: the free cells of a disk centred on the passage's skeleton, with a radius one
margin larger than the free half-width there, so that it spans the passage from side to side (a fallen pallet, a
parked forklift). A dead-end passage is cut at its mouth; a passage between two branch points near each end (each end
blocked in turn: through traffic is cut by either, a probe inside is then served from the other end); a passage
shorter than two cuts once at its narrowest place. Cuts keep off the branch points (they would close the crossing
passages too). A cut always spans its passage: one that would reach into the open floor around a dock
(:data:`DOCK_FLOOR_M`, where the robot turns out of its dock) moves along its passage to the nearest place out of
it; a passage that lies within that floor (a door the robot goes through right after leaving its dock) is cut there
whole, as any passage is, only never over a dock's own start cell (the robot stands on it: a search on a grid with
it blocked would start from the nearest free cell, beyond the blockage). Floor wider than
:data:`MAX_BLOCKABLE_WIDTH_M` is open floor, not a passage.

Pure numpy/scipy/shapely: the planner's layer (no twin, no reports).

>>> import numpy as np
>>> from shapely.geometry import box
>>> from cad_import import Layout
>>> from planner.grid import OccupancyGrid
>>> walls = box(0, 0, 12, 5).difference(box(0.2, 0.2, 11.8, 4.8)).union(box(5.9, 0, 6.1, 3.8))
>>> layout = Layout.from_polygons({"WALLS": walls})
>>> grid = OccupancyGrid.from_layout(layout, 0.1, clearance_m=0.3)
>>> [(p.id, p.kind, p.width_m) for p in find_passages(grid, layout)]
[('PS-001', 'door', 1.0)]
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy import ndimage

from basis.rects import mask_rectangles
from planner.grid import OccupancyGrid

__all__ = ["DOCK_FLOOR_M", "MAX_BLOCKABLE_WIDTH_M", "Passage", "find_passages", "thin"]

#: radius of the open floor around a dock, metres (the robot turns out of its dock there): a cut that reaches into it
#: is moved along its passage out of it where the passage reaches beyond it; a passage within it is cut there (whole,
#: never over the dock's start cell), so that a door right beside a dock is tested as any other passage
DOCK_FLOOR_M = 1.5
#: clear width (between the obstacles) above which floor is open floor rather than a passage, metres
MAX_BLOCKABLE_WIDTH_M = 6.0
#: how far a cut reaches past the free half-width of the passage, cells (so that it spans it from side to side)
CUT_MARGIN_CELLS = 2
#: a skeleton run this many times wider (free half-width, plus a cell) than the narrowest place of its branch is
#: wide floor around a narrow passage (a hall around the mouth of an aisle)
WIDE_FACTOR = 1.5
#: a dead-end branch shorter than this many times the fall of its free half-width along it is a spur into a corner
SPUR_FACTOR = 1.5

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True, slots=True, eq=False)
class Passage:
    """One way through the floor that a blockage can close.

    Attributes
    ----------
    id : str
        ``"PS-001"`` ..., numbered from the south-west (by the centre of the skeleton, rows of 1 m).
    polygon : shapely Polygon or MultiPolygon
        The free floor (robot-centre positions at the travel clearance) that belongs to the passage, metres.
    width_m : float
        The narrowest clear width between the obstacles along the passage, metres (free width + 2 x clearance).
    length_m : float
        Length of the passage's skeleton, metres.
    kind : str
        ``"aisle"``, ``"dead-end aisle"``, ``"door"``, ``"narrow place"`` or ``"passage"``.
    name : str
        Where it is, from the obstacles on either side ("aisle between shelf rows 3 and 4, x 12.3-30.1 m").
    dead_end : bool
        One end leads nowhere (the other meets a branch point).
    cuts : tuple of (k, 2) int64 ndarrays
        The ``(row, col)`` cells of each cut (a blockage of the passage is one cut; the worst counts).
    skeleton_xy : (n, 2) float64 ndarray
        The skeleton cells' centres, metres, in order along the passage.
    """

    id: str
    polygon: Any
    width_m: float
    length_m: float
    kind: str
    name: str
    dead_end: bool
    cuts: tuple[NDArray[np.int64], ...]
    skeleton_xy: NDArray[np.float64]

    def cut_mask(self, shape: tuple[int, int], index: int) -> NDArray[np.bool_]:
        """The cells of cut ``index`` as an ``(H, W)`` bool mask."""
        mask = np.zeros(shape, dtype=bool)
        cells = self.cuts[index]
        mask[cells[:, 0], cells[:, 1]] = True
        return mask


# ----------------------------------------------------------------------------------------------- skeleton
def _ring(img: NDArray[np.uint8]) -> list[NDArray[np.uint8]]:
    """The 8 neighbours P2..P9 (clockwise from north = row - 1) of every inner cell of a padded image."""
    return [img[:-2, 1:-1], img[:-2, 2:], img[1:-1, 2:], img[2:, 2:], img[2:, 1:-1], img[2:, :-2], img[1:-1, :-2],
            img[:-2, :-2]]


def _crossings(ring: list[NDArray[np.uint8]]) -> NDArray[np.int_]:
    """Number of 0 -> 1 transitions around the ring (1 at a line's end, 2 along it, >= 3 at a branch point)."""
    count = np.zeros(ring[0].shape, dtype=np.int_)
    for a, b in zip(ring, ring[1:] + ring[:1]):
        count += (a == 0) & (b == 1)
    return count


def thin(mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Zhang-Suen thinning of a ``[row, col]`` bool mask to a skeleton one cell wide (8-connected, same topology).

    >>> m = np.zeros((7, 12), bool); m[2:5, 1:11] = True
    >>> thin(m).sum(axis=0).tolist()
    [0, 0, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0]
    """
    img = np.pad(np.asarray(mask, dtype=bool), 1).astype(np.uint8)
    inner = img[1:-1, 1:-1]
    while True:
        changed = False
        for step in (0, 1):
            ring = _ring(img)
            p2, _p3, p4, _p5, p6, _p7, p8, _p9 = ring
            count = sum(r.astype(np.int_) for r in ring)
            if step == 0:
                side = (p2 * p4 * p6 == 0) & (p4 * p6 * p8 == 0)
            else:
                side = (p2 * p4 * p8 == 0) & (p2 * p6 * p8 == 0)
            delete = (inner == 1) & (count >= 2) & (count <= 6) & (_crossings(ring) == 1) & side
            if delete.any():
                inner[delete] = 0
                changed = True
        if not changed:
            return inner.astype(bool)


def _skeleton_graph(skel: NDArray[np.bool_]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """(branch points, line ends) of a skeleton."""
    img = np.pad(skel, 1).astype(np.uint8)
    ring = _ring(img)
    count = sum(r.astype(np.int_) for r in ring)
    junction = skel & ((_crossings(ring) >= 3) | (count >= 4))
    ends = skel & (count == 1)
    return junction, ends


# ----------------------------------------------------------------------------------------------- branches
@dataclass(frozen=True, slots=True)
class _Branch:
    cells: NDArray[np.int64]  # (n, 2) in order along the branch
    ends: tuple[bool, bool]  # whether each end meets a branch point
    label: int


def _order(cells: NDArray[np.int64], start: int) -> NDArray[np.int64]:
    """The cells of one branch in order from ``cells[start]`` (a breadth-first walk, farthest-first ties)."""
    index = {(int(r), int(c)): i for i, (r, c) in enumerate(cells)}
    dist = np.full(len(cells), -1, dtype=np.int64)
    dist[start] = 0
    queue = deque([start])
    while queue:
        i = queue.popleft()
        r, c = int(cells[i, 0]), int(cells[i, 1])
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                j = index.get((r + dr, c + dc))
                if j is not None and dist[j] < 0:
                    dist[j] = dist[i] + 1
                    queue.append(j)
    reached = dist >= 0
    return cells[reached][np.argsort(dist[reached], kind="stable")]


def _branches(skel: NDArray[np.bool_]) -> tuple[list[_Branch], NDArray[np.int32], NDArray[np.bool_]]:
    """The branches of a skeleton (in order), their label image, and the branch points."""
    junction, ends = _skeleton_graph(skel)
    labels, count = ndimage.label(skel & ~junction, structure=_EIGHT)
    near_junction = ndimage.binary_dilation(junction, structure=_EIGHT)
    out: list[_Branch] = []
    for label, where in enumerate(ndimage.find_objects(labels), start=1):
        if where is None:
            continue
        local = labels[where] == label
        cells = (np.argwhere(local) + [where[0].start, where[1].start]).astype(np.int64)
        at_junction = near_junction[cells[:, 0], cells[:, 1]]
        at_end = ends[cells[:, 0], cells[:, 1]]
        first = int(np.flatnonzero(at_junction)[0]) if at_junction.any() else (
            int(np.flatnonzero(at_end)[0]) if at_end.any() else 0)
        ordered = _order(cells, first)
        head = bool(near_junction[ordered[0, 0], ordered[0, 1]])
        tail = bool(near_junction[ordered[-1, 0], ordered[-1, 1]]) and len(ordered) > 1
        out.append(_Branch(ordered, (head, tail), label))
    return out, labels.astype(np.int32), junction


def _split_by_width(branch: _Branch, half: NDArray[np.float64]) -> list[tuple[_Branch, bool]]:
    """A branch that runs from wide floor into a narrow place (a hall into an aisle) split at the change:
    ``(segment, is narrow)``; the narrow runs are the passages, their ends at the wide floor count as crossings."""
    cells = branch.cells
    h = half[cells[:, 0], cells[:, 1]]
    narrow = h <= WIDE_FACTOR * float(np.min(h)) + 1
    if narrow.all() or not (h > 2 * WIDE_FACTOR * float(np.min(h)) + 2).any():
        return [(branch, True)]
    out: list[tuple[_Branch, bool]] = []
    edges = np.flatnonzero(np.diff(narrow.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [len(cells)]])
    for a, b in zip(starts.tolist(), stops.tolist()):
        head = branch.ends[0] if a == 0 else True
        tail = branch.ends[1] if b == len(cells) else True
        out.append((_Branch(cells[a:b], (head, tail), 0), bool(narrow[a]) and b - a >= 3))
    return out


def _prune(skel: NDArray[np.bool_], half: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Remove the spurs thinning leaves into corners: a dead-end branch whose free half-width falls along it by
    about as much as it is long (it runs into a corner) is a spur; a dead-end aisle keeps its width to its end."""
    skel = skel.copy()
    for _ in range(3):
        branches, _labels, _junction = _branches(skel)
        drop = []
        for branch in branches:
            h = half[branch.cells[:, 0], branch.cells[:, 1]]
            if branch.ends[0] != branch.ends[1]:
                end = h[-1] if branch.ends[0] else h[0]
                if len(h) < SPUR_FACTOR * (float(np.max(h)) - float(end)) + 3:
                    drop.append(branch)
            elif not any(branch.ends) and len(h) < 3:
                drop.append(branch)
        if not drop:
            break
        for branch in drop:
            skel[branch.cells[:, 0], branch.cells[:, 1]] = False
        skel = thin(skel)
    return skel


# ----------------------------------------------------------------------------------------------- cuts
def _disk_cut(free: NDArray[np.bool_], centre: tuple[int, int], radius: float) -> NDArray[np.int64]:
    """The free cells of the disk around ``centre`` that connect to it inside the disk, ``(k, 2)``."""
    r0, c0 = centre
    k = int(math.ceil(radius))
    rows, cols = free.shape
    top, left = max(0, r0 - k), max(0, c0 - k)
    window = free[top: min(rows, r0 + k + 1), left: min(cols, c0 + k + 1)]
    rr, cc = np.mgrid[top: top + window.shape[0], left: left + window.shape[1]]
    inside = window & ((rr - r0) ** 2 + (cc - c0) ** 2 <= radius * radius)
    labels, _count = ndimage.label(inside, structure=_EIGHT)
    own = labels[r0 - top, c0 - left]
    keep = labels == own if own > 0 else inside
    out: NDArray[np.int64] = (np.argwhere(keep) + [top, left]).astype(np.int64)
    return out


def _cut_positions(branch: _Branch, half: NDArray[np.float64],
                   junction_cells: NDArray[np.int64]) -> tuple[list[int], NDArray[np.int64]]:
    """Indices along the branch where its cuts are centred: at the narrowest place of each end's third that keeps a
    cut radius off the branch points (a dead end: its mouth only; a short branch such as a door: once, at its
    narrowest place, wherever that is); and the indices a cut may be centred on at all (where a cut keeps that
    rule: off the branch points, or inside a line's ends), where :func:`_placed_cut` may move one to."""
    cells = branch.cells
    radius = half[cells[:, 0], cells[:, 1]] + CUT_MARGIN_CELLS
    if not any(branch.ends):  # a floor whose skeleton is one line (two rooms and a door): at its narrowest inside
        inner = np.arange(len(cells))
        inner = inner[(inner >= radius) & (len(cells) - 1 - inner >= radius)]
        return ([int(inner[np.argmin(radius[inner])])] if len(inner) else []), inner.astype(np.int64)
    if len(junction_cells):
        gap = np.min(np.hypot(*(cells[:, None, :] - junction_cells[None, :, :]).transpose(2, 0, 1)), axis=1)
        allowed = gap > radius + 1
    else:
        allowed = np.ones(len(cells), dtype=bool)
    span = np.flatnonzero(allowed).astype(np.int64)
    if len(span) == 0 and branch.ends[0] != branch.ends[1]:
        return [], span  # a nook off a crossing, no passage
    if len(span) == 0 or (all(branch.ends) and span[-1] - span[0] < 2 * float(np.max(radius[span])) + 2):
        span = span if len(span) else np.arange(len(cells), dtype=np.int64)
        return [int(span[np.argmin(radius[span] + 1e-6 * np.abs(span - len(cells) / 2))])], span
    third = max(1, len(cells) // 3)
    out = []
    for at_end, window, end in ((branch.ends[0], span[span < span[0] + third], span[0]),
                                (branch.ends[1], span[span > span[-1] - third], span[-1])):
        if at_end and len(window):  # the narrowest place near this end (to 0.1 cell), the one nearest the end
            order = np.lexsort((np.abs(window - end), np.round(radius[window], 1)))
            out.append(int(window[order[0]]))
    return out, span


def _placed_cut(free: NDArray[np.bool_], branch: _Branch, half: NDArray[np.float64], at: int,
                candidates: NDArray[np.int64], dock_floor: NDArray[np.bool_],
                standing: NDArray[np.bool_]) -> NDArray[np.int64] | None:
    """The cells of the cut centred at ``at`` along the branch, whole (a cut spans its passage), never over a dock's
    start cell (``standing``). One that reaches into a dock's floor moves to the nearest of ``candidates`` whose
    cut does not; where every one does (the passage lies within the floor), it stays at the nearest place whose cut
    keeps off the start cells; None where none does (the passage is where a robot stands at its dock)."""
    order = np.concatenate([[at], candidates[np.argsort(np.abs(candidates - at), kind="stable")]])
    kept: NDArray[np.int64] | None = None
    for i in order.tolist():
        centre = (int(branch.cells[i, 0]), int(branch.cells[i, 1]))
        cells = _disk_cut(free, centre, float(half[centre]) + CUT_MARGIN_CELLS)
        if not len(cells):
            continue
        if standing[cells[:, 0], cells[:, 1]].any():
            continue
        if not dock_floor[cells[:, 0], cells[:, 1]].any():
            return cells
        if kept is None:
            kept = cells
    return kept


def _start_cells(grid: OccupancyGrid, docks_xy: Sequence[tuple[float, float]]) -> NDArray[np.bool_]:
    """The cells the routes from the docks start on, ``(H, W)``: a dock's own cell, or the free cell nearest it when
    its own is blocked (as :func:`planner.costfield.cost_field` starts a dock)."""
    from planner.errors import PlanningError
    from planner.plan import nearest_free_cell

    mask = np.zeros(grid.shape, dtype=bool)
    for xy in docks_xy:
        if not grid.in_bounds(np.asarray(xy, dtype=np.float64)):
            continue
        cell = grid.world_to_cell(xy)
        if grid.blocked[cell]:
            try:
                cell, _distance = nearest_free_cell(grid, xy)
            except PlanningError:
                continue
        mask[cell] = True
    return mask


# ----------------------------------------------------------------------------------------------- naming
def _pieces(layout: Any) -> list[tuple[str, str, Any]]:
    """(kind, label, polygon) of every obstacle piece; shelves numbered as rows from the south-west."""
    pieces: list[tuple[str, Any]] = []
    by_layer = getattr(layout, "obstacles_by_layer", None) or {"": getattr(layout, "obstacles", None)}
    for layer, geometry in by_layer.items():
        kind = layout.kind_of(layer).value if hasattr(layout, "kind_of") and layer else "other"
        for poly in getattr(geometry, "geoms", [geometry]):
            if poly is not None and not poly.is_empty:
                pieces.append((kind if kind != "other" else (layer or "obstacle"), poly))
    shelves = sorted((p for k, p in pieces if k == "shelf"),
                     key=lambda p: (round(p.centroid.y), round(p.centroid.x)))
    out: list[tuple[str, str, Any]] = [("shelf", f"shelf row {i}", p) for i, p in enumerate(shelves, start=1)]
    words = {"wall": "the wall", "column": "a column", "nogo": "the no-go zone"}
    for kind, poly in pieces:
        if kind != "shelf":
            out.append((kind, words.get(kind, f"{kind.lower()}"), poly))
    return out


def _side_label(pieces: list[tuple[str, str, Any]], tree: Any, x: float, y: float) -> tuple[str, str]:
    index = int(tree.nearest(shapely.points(x, y)))
    return pieces[index][0], pieces[index][1]


def _name(kind: str, sides: tuple[tuple[str, str], tuple[str, str]], skeleton: NDArray[np.float64]) -> str:
    (_ka, a), (_kb, b) = sides
    lo, hi = skeleton.min(axis=0), skeleton.max(axis=0)
    along = 0 if hi[0] - lo[0] >= hi[1] - lo[1] else 1
    axis = "xy"[along]
    where = f"{axis} {lo[along]:.1f}-{hi[along]:.1f} m" if hi[along] - lo[along] >= 0.5 else \
        f"at ({skeleton[len(skeleton) // 2, 0]:.1f}, {skeleton[len(skeleton) // 2, 1]:.1f}) m"
    if a == b and kind == "door":
        mid = skeleton[len(skeleton) // 2]
        return f"door in {a.removeprefix('the ')}, at ({mid[0]:.1f}, {mid[1]:.1f}) m"
    if a == b:
        between = f"along {a}"
    elif a.startswith("shelf row") and b.startswith("shelf row"):
        first, second = sorted((int(a.split()[-1]), int(b.split()[-1])))
        between = f"between shelf rows {first} and {second}"
    else:
        between = f"between {a} and {b}"
    return f"{kind} {between}, {where}"


def _kind(length_m: float, width_m: float, dead_end: bool, sides: tuple[tuple[str, str], tuple[str, str]]) -> str:
    kinds = (sides[0][0], sides[1][0])
    if dead_end:
        return "dead-end aisle"
    if width_m >= 2.5:
        return "cross aisle" if "shelf" in kinds else "passage"
    if length_m <= 1.5 * width_m + 0.5:
        return "door" if kinds == ("wall", "wall") else "narrow place"
    return "aisle" if kinds == ("shelf", "shelf") else "passage"


# ----------------------------------------------------------------------------------------------- passages
def _polygon(mask: NDArray[np.bool_], grid: OccupancyGrid) -> Any:
    rects = mask_rectangles(mask)
    if not len(rects):
        return shapely.Polygon()
    r0, r1, c0, c1 = rects.T.astype(np.float64)
    ox, oy = grid.origin_xy
    boxes = shapely.box(ox + c0 * grid.cell_m, oy + r0 * grid.cell_m, ox + c1 * grid.cell_m, oy + r1 * grid.cell_m)
    return shapely.union_all(boxes).simplify(grid.cell_m / 4)


def _describe(branch: _Branch, grid: OccupancyGrid, half: NDArray[np.float64],
              pieces: list[tuple[str, str, Any]]) -> tuple[float, float, str, str]:
    """(width m, length m, kind, name) of a branch; the sides are read at its narrowest place."""
    xy = np.asarray(grid.cell_to_world(branch.cells), dtype=np.float64).reshape(-1, 2)
    length = float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) + grid.cell_m
    free_half = half[branch.cells[:, 0], branch.cells[:, 1]] * grid.cell_m
    width = 2.0 * (float(np.min(free_half)) + grid.clearance_m)
    narrow = free_half <= float(np.min(free_half)) + grid.cell_m  # the narrow part (a door's length)
    sides: tuple[tuple[str, str], tuple[str, str]] = (("other", "open floor"), ("other", "open floor"))
    if pieces:
        tree = shapely.STRtree([p for _k, _l, p in pieces])
        at = int(np.flatnonzero(narrow)[int(np.sum(narrow)) // 2])
        step = xy[min(len(xy) - 1, at + 2)] - xy[max(0, at - 2)]
        normal = np.array([-step[1], step[0]]) / max(1e-9, float(np.hypot(*step)))
        reach = free_half[at] + grid.clearance_m + 0.05
        found = sorted((_side_label(pieces, tree, *(xy[at] + s * reach * normal)) for s in (1.0, -1.0)),
                       key=lambda side: side[1])
        sides = (found[0], found[1])
    kind = _kind(float(np.sum(narrow)) * grid.cell_m, width, branch.ends[0] != branch.ends[1], sides)
    return width, length, kind, _name(kind, sides, xy)


def find_passages(
    grid: OccupancyGrid,
    layout: Any = None,
    *,
    docks_xy: Sequence[tuple[float, float]] = (),
    dock_floor_m: float = DOCK_FLOOR_M,
    max_width_m: float = MAX_BLOCKABLE_WIDTH_M,
) -> tuple[Passage, ...]:
    """The passages of the travel grid's free floor, each with the cuts that close it.

    Parameters
    ----------
    grid : OccupancyGrid
        The travel grid (obstacles inflated by the planning clearance): its free cells are the robot-centre floor.
    layout : Layout, optional
        The drawing, for the names (the obstacle pieces on either side; shelf pieces numbered as rows from the
        south-west). Without it, names say "open floor".
    docks_xy : sequence of (x, y)
        The docks, metres: a cut that reaches within ``dock_floor_m`` of one moves along its passage out of that
        floor where it can; a dock's start cell is never cut.
    dock_floor_m, max_width_m : float
        Metres; see :data:`DOCK_FLOOR_M` and :data:`MAX_BLOCKABLE_WIDTH_M`.

    Returns
    -------
    tuple of Passage
        Numbered ``PS-001`` ... from the south-west; only passages with at least one cut.
    """
    free = ~np.asarray(grid.blocked, dtype=bool)
    half = np.asarray(ndimage.distance_transform_edt(free), dtype=np.float64)  # cells to the nearest blocked cell
    skel = _prune(thin(free), half)
    branches, _labels, junction = _branches(skel)
    segments = [seg for branch in branches for seg in _split_by_width(branch, half)]
    labels = np.zeros(grid.shape, dtype=np.int32)
    for number, (segment, _narrow) in enumerate(segments, start=1):
        labels[segment.cells[:, 0], segment.cells[:, 1]] = number
    _dist, (near_r, near_c) = ndimage.distance_transform_edt(labels == 0, return_indices=True)
    owner = np.where(free, labels[near_r, near_c], 0)
    junction_cells = np.argwhere(junction).astype(np.int64)
    dock_floor = np.zeros(grid.shape, dtype=bool)
    rows, cols = np.indices(grid.shape)
    centres_x = grid.origin_xy[0] + (cols + 0.5) * grid.cell_m
    centres_y = grid.origin_xy[1] + (rows + 0.5) * grid.cell_m
    for dx, dy in docks_xy:
        dock_floor |= np.hypot(centres_x - dx, centres_y - dy) <= dock_floor_m
    standing = _start_cells(grid, docks_xy)
    pieces = _pieces(layout) if layout is not None else []
    found: list[tuple[tuple[float, float], Passage]] = []
    for number, (branch, is_narrow) in enumerate(segments, start=1):
        if not is_narrow:
            continue
        width, length, kind, name = _describe(branch, grid, half, pieces)
        if width > max_width_m:
            continue
        cuts: list[NDArray[np.int64]] = []
        positions, candidates = _cut_positions(branch, half, junction_cells)
        for at in positions:
            cells = _placed_cut(free, branch, half, at, candidates, dock_floor, standing)
            if cells is not None and not any(np.array_equal(cells, other) for other in cuts):
                cuts.append(cells)
        if not cuts:
            continue
        xy = np.asarray(grid.cell_to_world(branch.cells), dtype=np.float64).reshape(-1, 2)
        centre_xy = xy[len(xy) // 2]
        passage = Passage("", _polygon(owner == number, grid), round(width, 3), round(length, 3), kind, name,
                          branch.ends[0] != branch.ends[1], tuple(cuts), xy)
        found.append(((round(float(centre_xy[1])), float(centre_xy[0])), passage))
    found.sort(key=lambda item: item[0])
    return tuple(_numbered(p, i) for i, (_key, p) in enumerate(found, start=1))


def _numbered(passage: Passage, number: int) -> Passage:
    return Passage(f"PS-{number:03d}", passage.polygon, passage.width_m, passage.length_m, passage.kind,
                   passage.name, passage.dead_end, passage.cuts, passage.skeleton_xy)
