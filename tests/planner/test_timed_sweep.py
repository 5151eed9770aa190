"""planner.timed_sweep: the fast footprint clearances are exact below their reach and never above the true distance
(shapely's, of the footprint polygon to the obstacles) on random poses of a map built in code."""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon, box

from planner.body import ObstacleIndex, footprints
from planner.timed import Limits, Piece, SweptCheck
from planner.timed_sweep import EdgeIndex, box_clearances

SPEC = Limits(v_max=1.2, a_max=0.5, omega_max=1.0, alpha_max=1.5, length_m=0.7, width_m=0.6)


@pytest.fixture(scope="module")
def floor():
    """Shelves, a rotated block, a round column, a small post and a wall ring with a hole (the floor inside it)."""
    wall = box(-1.0, -1.0, 21.0, 13.0).difference(box(-0.8, -0.8, 20.8, 12.8))
    parts = [wall, box(2.0, 2.0, 8.0, 3.0), box(2.0, 5.0, 8.0, 6.0),
             shapely.affinity.rotate(box(11.0, 3.0, 14.0, 4.5), 33.0),
             Point(16.0, 9.0).buffer(0.6, quad_segs=6), box(5.0, 9.0, 5.1, 9.1),
             Polygon([(10, 8), (13, 8.5), (11, 11.5)])]
    return shapely.union_all(parts)


def _rectangles(xy, yaw, length, width):
    """Rectangles (shapely) of per-pose lengths, written out here independently of the code under test."""
    length = np.broadcast_to(np.asarray(length, dtype=float), len(xy))
    hl, hw = length[:, None] / 2, width / 2
    u = np.array([1.0, -1.0, -1.0, 1.0])[None, :] * hl
    v = np.array([1.0, 1.0, -1.0, -1.0])[None, :] * hw
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    xs = xy[:, :1] + c * u - s * v
    ys = xy[:, 1:] + s * u + c * v
    return shapely.polygons(np.stack([xs, ys], axis=-1))


def _exact(obstacles, xy, yaw, length, width):
    return shapely.distance(_rectangles(xy, yaw, length, width), obstacles)


def test_box_clearances_are_exact_below_the_reach_and_never_above_the_truth(floor):
    rng = np.random.default_rng(19)
    n = 3000
    xy = rng.uniform([-2.0, -2.0], [22.0, 14.0], size=(n, 2))
    yaw = rng.uniform(-math.pi, math.pi, n)
    length = rng.uniform(0.0, 2.0, n) + 0.7  # lines are long boxes
    exact = _exact(floor, xy, yaw, length, 0.6)
    edges = EdgeIndex(floor)
    for reach in (0.05, 0.3, 2.0):
        fast = box_clearances(edges, np.column_stack([xy, yaw, length / 2]), np.arange(n), 0.3, np.full(n, reach))
        assert np.all(fast <= exact + 1e-9)  # a lower bound everywhere: never more clearance than the footprint has
        below = exact < reach
        assert np.allclose(fast[below], exact[below], atol=1e-8)  # and exact where it matters
        assert np.all(fast[~below] >= reach - 1e-8)
    # the inside cases are there: footprints wholly inside an obstacle, and the small post wholly inside a footprint
    assert np.any((exact == 0) & ~shapely.intersects(shapely.boundary(floor), _rectangles(xy, yaw, length, 0.6)))


def test_small_obstacle_inside_the_footprint_and_footprint_inside_an_obstacle(floor):
    edges = EdgeIndex(floor)
    boxes = np.array([[5.05, 9.05, 0.4, 0.35],  # the 10 cm post under the robot
                      [5.0, 2.5, 0.0, 0.35],  # inside a shelf, away from its edges
                      [5.0, 4.0, 0.0, 0.35]])  # the aisle between two shelves: 1.0 m from each, 0.7 m minus 0.3
    fast = box_clearances(edges, boxes, np.arange(3), 0.3, np.full(3, 5.0))
    assert fast[0] == 0.0 and fast[1] == 0.0
    assert fast[2] == pytest.approx(0.7, abs=1e-9)


def test_swept_check_of_pieces_is_a_lower_bound_of_the_dense_footprint_distance(floor):
    rng = np.random.default_rng(7)
    check = SweptCheck(floor, SPEC)
    check.enough_m = 0.4
    for _ in range(60):
        x, y, h = rng.uniform(1.0, 19.0), rng.uniform(1.0, 11.0), rng.uniform(-math.pi, math.pi)
        kind = rng.choice(["line", "arc", "spin"])
        if kind == "line":
            piece = Piece("line", x, y, h, rng.uniform(0.1, 5.0), 0.0, 0.0)
        elif kind == "arc":
            radius, turn = rng.uniform(0.4, 1.5), rng.uniform(-2.0, 2.0)
            piece = Piece("arc", x, y, h, radius * abs(turn), math.copysign(1 / radius, turn), turn)
        else:
            piece = Piece("spin", x, y, h, 0.0, 0.0, rng.uniform(-3.0, 3.0))
        count = 400
        s = np.linspace(0.0, piece.length_m, count)
        px, py, ph = piece.pose_at(s)
        if kind == "spin":
            ph = h + np.linspace(0.0, piece.turn_rad, count)
        dense = float(_exact(floor, np.column_stack([px, py]), ph, SPEC.length_m, SPEC.width_m).min())
        fast = check.piece(piece)
        assert fast <= dense + 1e-9
        if dense < 0.3:  # exact up to the sampling slack (at most a couple of cm) where it matters
            assert fast >= dense - 0.03


def test_edge_index_matches_obstacle_index(floor):
    """The same obstacle geometry as planner.body's ObstacleIndex (its nearest distance of a footprint)."""
    index = ObstacleIndex(floor)
    edges = EdgeIndex(index.geometry)
    xy = np.array([[4.0, 4.0], [9.0, 7.0], [15.0, 9.0]])
    yaw = np.array([0.0, 0.7, -1.2])
    want, _ = index.nearest(footprints(xy, yaw, 0.7, 0.6))
    got = box_clearances(edges, np.column_stack([xy, yaw, np.full(3, 0.35)]), np.arange(3), 0.3, np.full(3, 9.0))
    assert np.allclose(got, want, atol=1e-8)


def test_inside_by_crossings_is_shapely_s(floor):
    rng = np.random.default_rng(11)
    xy = rng.uniform([-3.0, -3.0], [23.0, 15.0], size=(4000, 2))
    xy = np.vstack([xy, [[5.05, 9.05], [16.0, 9.0], [11.0, 9.0], [0.0, 0.0], [-0.9, 5.0]]])  # post, column, ...
    edges = EdgeIndex(floor)
    assert edges.parity_ok
    want = shapely.intersects_xy(floor, xy[:, 0], xy[:, 1])
    on_boundary = shapely.distance(shapely.boundary(floor), shapely.points(xy)) < 1e-9
    got = edges.inside(xy)
    assert np.array_equal(got[~on_boundary], want[~on_boundary])
    assert want.sum() > 100  # the test has points inside (the wall ring, the shelves) and outside
