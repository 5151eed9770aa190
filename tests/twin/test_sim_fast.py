"""The twin's fast paths give the same numbers as the computations they replace: the contact guard (contacts read
only where the robot may touch an obstacle), the compiled clearance and cross-track kernels, the compiled steps of
the timed follower."""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, box

from cad_import.layout import Layout
from planner.body import ObstacleIndex
from twin import RobotSpec, Scene, simulate
from twin import sim as sim_module
from twin._clearance import footprint_distance, points_to_polyline
from twin._tracking import feed_forward_index, interp_at, nearest_sample
from twin.sim import ContactGuard, LayeredObstacles, footprint_polygons


def _same(a, b) -> None:
    """Two SimResults are the same run: every number bit for bit."""
    assert a.reached == b.reached and a.reason == b.reason and a.time_s == b.time_s
    assert a.collisions == b.collisions
    for name in ("trajectory", "clearance_trace", "waypoints"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert (a.min_clearance_m, a.max_cross_track_m, a.distance_m) == (b.min_clearance_m, b.max_cross_track_m,
                                                                       b.distance_m)
    assert a.min_clearance_at == b.min_clearance_at


@pytest.fixture(scope="module")
def gap_wall() -> Layout:
    """A wall with a 0.50 m gap (the robot is 0.60 m wide) and a shelf the path grazes."""
    wall = box(-0.1, -5, 0.1, 5).difference(box(-0.2, -0.25, 0.2, 0.25))
    return Layout.from_polygons({"WALLS": wall, "SHELVES": box(-2.5, 0.36, -1.5, 1.0)})


@pytest.mark.parametrize("path", [[(-3.0, 0.0), (3.0, 0.0)],  # into the gap: collisions, stuck
                                  [(-3.0, 0.0), (-0.8, 0.0), (-0.8, 3.0)]])  # past the shelf, then along the wall
def test_guarded_run_equals_a_run_that_reads_every_contact(gap_wall, path, monkeypatch):
    with Scene(gap_wall) as scene:
        guarded = simulate(gap_wall, path, scene=scene, max_time_s=40, bounds_margin_m=3.0)
        monkeypatch.setattr(ContactGuard, "far", lambda self, *args: False)
        every = simulate(gap_wall, path, scene=scene, max_time_s=40, bounds_margin_m=3.0)
    _same(guarded, every)
    if path[-1] == (3.0, 0.0):
        assert guarded.collisions and {c.layer for c in guarded.collisions} == {"WALLS"}


def test_guard_reads_contacts_near_obstacles_and_skips_them_in_the_open():
    layout = Layout.from_polygons({"WALLS": box(1.0, -5, 1.2, 5)})  # the robot's front is at x + 0.35
    robot = RobotSpec()
    upright, still = (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0)

    def far(x: float, quaternion=upright, velocity=still, spin=still) -> bool:
        return ContactGuard(LayeredObstacles(layout).index, robot, 1 / 60).far(x, 0.0, 0.0, quaternion, velocity, spin)

    assert far(-3.0) and far(0.59)  # 3.65 m and 6 cm from the wall, at rest
    assert not far(0.62)  # 3 cm
    assert not far(0.59, velocity=(1.2, 0.0, 0.0))  # 6 cm at 1.2 m/s: 2 cm in one tick, within the 5 cm spare
    assert far(0.58) and not far(0.58, spin=(0.0, 0.0, 3.0))  # 7 cm, spinning at 3 rad/s: the corners sweep 4 cm
    assert far(0.45) and not far(0.45, quaternion=(math.sin(0.05), 0.0, 0.0, math.cos(0.05)))  # rolled by 0.1 rad
    assert ContactGuard(ObstacleIndex(None), robot, 1 / 60).far(0.62, 0.0, 0.0, upright, still, still)  # no obstacle
    guard = ContactGuard(LayeredObstacles(layout).index, robot, 1 / 60)
    assert guard.far(-3.0, 0.0, 0.0, upright, still, still)
    assert not guard.far(0.62, 0.0, 0.0, upright, still, still)  # the bound from the last measured pose moves along


def test_footprint_distance_is_shapely_distance():
    layout = Layout.from_polygons({"SHELVES": box(0, 0, 2, 1).union(box(3, -2, 3.5, 4)),
                                   "COLUMNS": shapely.Point(6, 1).buffer(0.3)})
    obstacles = LayeredObstacles(layout)
    robot = RobotSpec()
    rng = np.random.default_rng(7)
    poses = np.c_[np.zeros(400), rng.uniform(-2, 8, 400), rng.uniform(-3, 5, 400), rng.uniform(-4, 4, 400)]
    exact, _ = obstacles.clearance(poses, robot)
    trace, _ = obstacles.least_clearance(poses, robot)
    assert trace.tobytes() == exact.tobytes()  # the compiled trace: bit for bit
    arrays = obstacles.index._kernel_arrays()
    quick = np.array([footprint_distance(x, y, yaw, 0.35, 0.30, *arrays) for _, x, y, yaw in poses])
    assert np.allclose(quick, exact, rtol=0, atol=1e-12)  # the guard's: its own rounding of the corners
    assert (quick == 0).sum() == (exact == 0).sum() > 0


def test_least_clearance_names_the_layer_of_the_nearest_polygon():
    layout = Layout.from_polygons({"SHELVES": box(0, 1, 4, 2), "WALLS": box(0, -3, 4, -2.9)})
    trajectory = np.array([[0.0, 2.0, 0.0, 0.0], [0.1, 2.0, 0.2, 0.0], [0.2, 2.0, -2.2, 0.0]])
    distances, layer = LayeredObstacles(layout).least_clearance(trajectory, RobotSpec())
    expected = shapely.distance(footprint_polygons(trajectory, RobotSpec()), layout.obstacles)
    assert distances.tobytes() == np.asarray(expected, dtype=float).tobytes()
    obstacles = LayeredObstacles(layout)
    _, nearest = obstacles.clearance(trajectory, RobotSpec())
    assert layer == obstacles.layers[int(nearest[int(np.argmin(distances))])] == "WALLS"  # 0.4 m, the shelf 0.5 m


def test_cross_track_is_shapely_distance_to_the_polyline():
    rng = np.random.default_rng(3)
    line = np.cumsum(rng.uniform(-1, 1, (12, 2)), axis=0)
    line[4] = line[3]  # a repeated vertex
    points = rng.uniform(-6, 6, (2000, 2))
    points[:12] = line  # on the vertices
    expected = shapely.distance(shapely.points(points), LineString(line))
    assert points_to_polyline(points, line).tobytes() == expected.tobytes()
    trajectory = np.c_[np.zeros(len(points)), points]
    assert sim_module.max_cross_track(line, trajectory) == float(expected.max())


def test_interp_at_is_numpy_interp():
    rng = np.random.default_rng(11)
    xp = np.sort(np.round(rng.uniform(0, 10, 60), 1))  # with repeated values
    fp = rng.uniform(0, 2, 60)
    for lo, hi in ((0, 60), (5, 9), (17, 18), (20, 23)):
        keys = np.concatenate([rng.uniform(-1, 11, 300), xp[lo:hi], [xp[lo] - 1e-12, xp[hi - 1] + 1e-12]])
        got = np.array([interp_at(float(k), xp, fp, lo, hi) for k in keys])
        assert got.tobytes() == np.interp(keys, xp[lo:hi], fp[lo:hi]).tobytes(), (lo, hi)


def test_nearest_and_feed_forward_samples_are_the_numpy_expressions():
    rng = np.random.default_rng(5)
    s = np.cumsum(rng.uniform(0, 0.02, 500))
    s[100:104] = s[100]  # a stop: repeated arc lengths
    xs, ys, kappa = rng.uniform(0, 3, 500), rng.uniform(0, 3, 500), rng.uniform(-2, 2, 500)
    leads = np.arange(0.3833, 0.05 - 1e-9, -0.02)
    for _ in range(300):
        lo = int(rng.integers(0, 400))
        hi = lo + int(rng.integers(0, 99))
        x, y = rng.uniform(0, 3, 2)
        assert nearest_sample(xs, ys, x, y, lo, hi) == lo + int(np.argmin((xs[lo:hi + 1] - x) ** 2
                                                                            + (ys[lo:hi + 1] - y) ** 2))
        i, last = lo, hi
        s_now, speed, omega = float(s[i]), float(rng.uniform(0, 1.2)), float(rng.uniform(-1, 1))
        window = s[i:last + 1]
        js = i + np.minimum(len(window) - 1, np.searchsorted(window, s_now + speed * leads))
        holds = np.abs(speed * kappa[js] - omega) / (2 * 1.5) >= leads - 0.05
        expected = int(js[int(np.argmax(holds))]) if holds.any() else \
            i + min(len(window) - 1, int(np.searchsorted(window, s_now + speed * 0.05)))
        assert feed_forward_index(s, kappa, i, last, s_now, speed, omega, 2 * 1.5, leads, leads - 0.05,
                                  0.05) == expected
