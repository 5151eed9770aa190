"""planner._route_kernels: the per-route distances are shapely's exactly, and a route sees only the obstacles near it."""
from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon, box

import planner
from cad_import.layout import Layout
from planner import body as B
from planner.approach import _ranked
from planner.body_turns import ObstacleIndex, footprint_rings
from planner.metrics import cell_inflections

BODY = B.body_clearance(0.70, 0.60, 0.10, cell_m=0.1)


def _hall(extra: list[Polygon] | None = None) -> Layout:
    """A 70 x 10 m hall: shelves, a column and a ring-shaped obstacle (with a hole) in its west part; ``extra``
    obstacles added (inside the same outline, so the grid is the same)."""
    outline = box(-10.2, -5.2, 60.2, 5.2).difference(box(-10, -5, 60, 5))
    west = [box(-6, -3, -1, -2), box(-6, 2, -1, 3), box(2, -1, 2.4, -0.6), box(5, -4, 9, 1).difference(box(6, -3, 8, 0))]
    return Layout.from_polygons({"WALLS": outline, "RACKS": shapely.union_all(west + (extra or []))})


def test_the_kernel_distances_are_shapelys_exactly():
    layout = _hall()
    obstacles = layout.obstacles
    index = ObstacleIndex(obstacles)
    rng = np.random.default_rng(7)
    a = rng.uniform([-10.5, -5.5], [12, 5.5], (400, 2))
    b = a + rng.normal(0.0, 2.0, (400, 2))
    b[::9] = a[::9]  # zero-length segments
    segments = shapely.linestrings(np.stack([a, b], axis=1))
    assert np.array_equal(index.segment_distances(a, b), shapely.distance(segments, obstacles))
    lines = np.cumsum(np.concatenate([a[:100, None, :], rng.normal(0, 1.0, (100, 5, 2))], axis=1), axis=1)
    assert np.array_equal(index.polyline_distances(lines), shapely.distance(shapely.linestrings(lines), obstacles))
    points = index.polyline_distances(a[:, None, :])
    assert np.array_equal(points, shapely.distance(shapely.points(a), obstacles))
    assert (points == 0).any()  # some points lie inside an obstacle
    centres = np.vstack([a, [[2.2, -0.8], [7.0, -1.5]]])  # a footprint around the column; one in the ring's hole
    rings = footprint_rings(centres, rng.uniform(-4, 4, len(centres)), 0.7, 0.6)
    measured = index.polyline_distances(rings, closed=True)
    assert np.array_equal(measured, shapely.distance(shapely.polygons(rings), obstacles))
    assert measured[-2] == 0.0 and measured[-1] > 0.0


def _same_plan(one: planner.PlanResult, other: planner.PlanResult) -> bool:
    return (np.array_equal(one.raw_cells, other.raw_cells) and np.array_equal(one.smoothed_cells, other.smoothed_cells)
            and one.smoothed_metrics == other.smoothed_metrics and one.raw_metrics == other.raw_metrics
            and one.goal_xy == other.goal_xy and one.min_clearance_m == other.min_clearance_m
            and one.raw_min_clearance_m == other.raw_min_clearance_m)


def test_a_route_is_the_same_with_obstacles_far_away():
    near, far = _hall(), _hall([box(x, y, x + 0.5, y + 0.5) for x in range(30, 58, 3) for y in (-3, 0, 3)])
    results = []
    for layout in (near, far):
        grid = planner.OccupancyGrid.from_layout(layout, 0.1, clearance_m=BODY.grid_clearance_m)
        plan = B.body_plan(layout, (-8.0, 0.0), (10.5, 3.5), body=BODY, cell_m=0.1, grid=grid, start_heading_rad=0.3)
        driven = B.driven_route(plan.smoothed_xy, layout.obstacles, length_m=0.7, width_m=0.6,
                                room_m=BODY.fan_required_m, start_heading_rad=0.3)
        fans = B.turn_clearances(driven, BODY, layout.obstacles, start_heading_rad=0.3)
        results.append((plan, driven, fans, planner.polyline_clearance(layout.obstacles, driven)))
    (plan_a, driven_a, fans_a, clear_a), (plan_b, driven_b, fans_b, clear_b) = results
    assert near.bounds == far.bounds
    assert _same_plan(plan_a, plan_b)
    assert np.array_equal(driven_a, driven_b) and fans_a == fans_b and clear_a == clear_b


def test_cell_inflections_count_what_path_metrics_counts():
    rng = np.random.default_rng(3)
    for _ in range(300):
        steps = rng.integers(-2, 3, size=(int(rng.integers(1, 10)), 2)) * rng.integers(1, 3, size=(1, 1))
        if len(steps) > 1 and rng.random() < 0.4:
            steps[1] = -steps[0] if rng.random() < 0.5 else 2 * steps[0]  # a reversal, or the same direction
        cells = np.cumsum(np.vstack([[[50, 50]], steps]), axis=0).astype(np.int64)
        assert cell_inflections(cells) == planner.path_metrics(cells).inflection_points


def test_the_ranking_is_the_full_sort():
    rng = np.random.default_rng(5)
    cells = rng.integers(0, 40, size=(300, 2)).astype(np.int64)
    distance = np.round(rng.uniform(0, 3, 300), 1)
    rough = np.round(rng.uniform(0, 5, 300), 1)  # many ties
    assert list(_ranked(cells, distance, rough)) == np.lexsort((cells[:, 1], cells[:, 0], distance, rough)).tolist()
    assert _ranked(cells, distance, rough)[:4] == np.lexsort((cells[:, 1], cells[:, 0], distance, rough))[:4].tolist()


def _straighten_numpy(pts: np.ndarray, index: ObstacleIndex, tolerance: float, slack: float) -> np.ndarray:
    """The numpy Douglas-Peucker with the clearance test that the compiled straighten replaced (the reference)."""
    import math

    seg_clear = index.segment_distances(pts[:-1], pts[1:])
    keep = np.zeros(len(pts), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(pts) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = pts[i], pts[j]
        ab = b - a
        length = math.hypot(ab[0], ab[1])
        inner = pts[i + 1 : j]
        if length < 1e-12:
            dev = np.hypot(inner[:, 0] - a[0], inner[:, 1] - a[1])
        else:
            t = np.clip(((inner - a) @ ab) / (length * length), 0.0, 1.0)
            proj = a + t[:, None] * ab
            dev = np.hypot(inner[:, 0] - proj[:, 0], inner[:, 1] - proj[:, 1])
        k = i + 1 + int(np.argmax(dev))
        if float(dev.max()) <= tolerance and \
                float(index.segment_distances(a, b)[0]) >= float(seg_clear[i:j].min()) - slack:
            continue
        keep[k] = True
        stack += [(i, k), (k, j)]
    return pts[keep]


def test_the_compiled_straighten_keeps_what_the_numpy_one_keeps():
    from planner._route_kernels import py_hypot
    from planner.body_turns import _compress, straighten

    rng = np.random.default_rng(11)
    values = rng.normal(size=(2000, 2)) * rng.choice([1e-3, 1.0, 40.0], size=(2000, 1))
    assert all(py_hypot(x, y) == __import__("math").hypot(x, y) for x, y in values)  # CPython's, not libm's
    index = ObstacleIndex(_hall().obstacles)
    for trial in range(150):  # grid staircases through the shelves and the ring (tie-breaking included)
        steps = rng.choice([-1, 0, 1], size=(int(rng.integers(3, 50)), 2)) * 0.1
        pts = _compress(np.array([-8.05, -4.05]) + np.cumsum(np.abs(steps) if trial % 2 else steps, axis=0))
        if len(pts) > 2:
            tolerance = (0.05, 0.2, 1.0)[trial % 3]
            assert np.array_equal(straighten(pts, None, tolerance_m=tolerance, slack_m=0.01, index=index),
                                  _straighten_numpy(pts, index, tolerance, 0.01))


def test_the_compiled_ranking_time_is_path_s_and_arrival_heading():
    from planner._route_kernels import _pairwise_sum, ranking_time
    from planner.approach import ARRIVE_WITHIN_M, TravelModel, arrival_heading

    rng = np.random.default_rng(5)
    for n in (0, 3, 7, 8, 9, 100, 129, 1000):  # numpy's pairwise summation, block and split sizes included
        values = np.abs(rng.normal(size=n))
        assert _pairwise_sum(values, 0, n) == values.sum()
    spec = TravelModel(body_length_m=0.7, body_width_m=0.6, safety_m=0.1)
    for trial in range(400):  # long jumps and one-cell staircases (turns of exactly +-pi/4, pi/2, pi)
        k = int(rng.integers(1, 12))
        steps = rng.integers(-40, 41, size=(k, 2)) if trial % 2 else rng.integers(-1, 2, size=(k, 2))
        cells = (np.cumsum(steps, axis=0) + 450).astype(np.int64)
        xy = np.stack([-0.24 + (cells[:, 1] + 0.5) * 0.1, -0.24 + (cells[:, 0] + 0.5) * 0.1], axis=1)  # cell_to_world
        default = float(rng.uniform(-3, 3))
        assert ranking_time(cells, -0.24, -0.24, 0.1, default, ARRIVE_WITHIN_M, spec.speed_mps, spec.rotate_above_rad,
                            spec.omega_max, spec.alpha_max, spec.omega_max**2 / spec.alpha_max) == \
            (spec.path_s(xy), arrival_heading(xy, default))


def test_the_compiled_path_metrics_are_numpys():
    import math

    from planner.metrics import path_metrics

    rng = np.random.default_rng(8)
    for trial in range(300):  # grid staircases (exact turns), repeated points, random polylines, long ones
        n = int(rng.integers(1, 20)) if trial % 10 else 300
        pts = 0.05 + np.cumsum(rng.integers(-1, 2, (n, 2)) * 0.1, axis=0) if trial % 2 else rng.normal(size=(n, 2))
        keep = np.concatenate([[True], np.any(pts[1:] != pts[:-1], axis=1)])
        seg = np.diff(pts[keep], axis=0)
        turn = np.abs((np.diff(np.arctan2(seg[:, 1], seg[:, 0])) + math.pi) % (2 * math.pi) - math.pi)
        got = path_metrics(pts)
        assert (got.length, got.inflection_points, got.cumulative_turn_deg) == (
            float(np.hypot(seg[:, 0], seg[:, 1]).sum()), int(np.count_nonzero(turn > 1e-9)),
            float(np.degrees(turn.sum())))
