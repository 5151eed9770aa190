"""kinematic_time_estimate against hand-derived profile formulas."""
from __future__ import annotations

import doctest
import math

import pytest

import twin.controller
import twin.estimate
from twin import RobotSpec, SimulationError, kinematic_time_estimate
from twin.controller import FollowerParams

SPEC = RobotSpec()
V, A, W, ALPHA = SPEC.v_max, SPEC.a_max, SPEC.omega_max, SPEC.alpha_max


def _rest_to_rest(length: float) -> float:
    """Trapezoid if the segment is long enough to reach v_max, else triangle (derived here, not imported)."""
    if length >= V * V / A:
        return length / V + V / A
    return 2 * math.sqrt(length / A)


def _rotate(angle: float) -> float:
    angle = abs(angle)
    if angle >= W * W / ALPHA:
        return angle / W + W / ALPHA
    return 2 * math.sqrt(angle / ALPHA)


@pytest.mark.parametrize("length", [0.5, 2.88, 10.0, 40.0])
def test_straight_segment_is_a_trapezoid_or_triangle(length):
    assert kinematic_time_estimate([(0, 0), (length, 0)]) == pytest.approx(_rest_to_rest(length), rel=1e-9)


def test_large_turns_stop_and_rotate_in_place():
    path = [(0, 0), (5, 0), (5, 3), (1, 3)]  # +90 deg, then +90 deg
    expected = _rest_to_rest(5) + _rest_to_rest(3) + _rest_to_rest(4) + 2 * _rotate(math.pi / 2)
    assert kinematic_time_estimate(path) == pytest.approx(expected, rel=1e-9)


def test_start_heading_adds_the_initial_rotation():
    path = [(0, 0), (5, 0)]
    assert kinematic_time_estimate(path, start_heading_rad=-math.pi / 2) == pytest.approx(
        _rest_to_rest(5) + _rotate(math.pi / 2), rel=1e-9
    )
    assert kinematic_time_estimate(path, start_heading_rad=0.0) == pytest.approx(_rest_to_rest(5), rel=1e-9)


def test_a_gentle_turn_is_cheaper_than_stopping_but_dearer_than_straight():
    gentle = [(0, 0), (10, 0), (20, 1)]  # 5.7 deg, driven as given (no straightening)
    straight_length = 10 + math.hypot(10, 1)
    t = kinematic_time_estimate(gentle, follower=FollowerParams(straighten_tolerance_m=0.0))
    assert _rest_to_rest(straight_length) <= t < _rest_to_rest(10) + _rest_to_rest(math.hypot(10, 1))


def test_corner_speed_policy_is_monotone_in_the_turn_angle():
    speeds = [twin.controller.corner_speed(math.radians(d), SPEC, FollowerParams()) for d in (1, 5, 10, 20, 29)]
    assert speeds == sorted(speeds, reverse=True) and speeds[0] == pytest.approx(V)


def test_a_staircase_is_driven_as_its_chord_but_cost_more_with_the_legacy_follower():
    stairs = [(0, 0), (1, 0), (2, 1), (3, 1), (4, 2), (5, 2), (6, 3)]  # alternating 45 deg turns, 0.45 m off the chord
    chord = kinematic_time_estimate([(0, 0), (6, 3)])
    assert kinematic_time_estimate(stairs) == pytest.approx(chord, rel=1e-9)
    assert kinematic_time_estimate(stairs, follower=FollowerParams.legacy()) > chord * 2


def test_limits_scale_the_estimate():
    slow = RobotSpec(v_max=0.6, a_max=0.125)
    # time scales by k when speeds scale by 1/k and accelerations by 1/k^2 (lengths fixed)
    assert kinematic_time_estimate([(0, 0), (8, 0)], robot=slow) == pytest.approx(
        2 * kinematic_time_estimate([(0, 0), (8, 0)]), rel=1e-9
    )


def test_bad_input_raises():
    with pytest.raises(SimulationError):
        kinematic_time_estimate([(0, 0)])


@pytest.mark.parametrize("module", [twin.estimate, twin.controller])
def test_docstring_examples(module):
    assert doctest.testmod(module).failed == 0


def test_neighbouring_turns_on_the_move_add_up_to_the_corner_the_follower_drives():
    """Two 20 deg turns 0.3 m apart are one 40 deg corner on the move (within the corner window); a turn over the
    rotate-in-place angle is made at rest and is no corner; the speed plan slows for the summed corner."""
    import numpy as np

    params = FollowerParams()
    h1, h2 = math.radians(20), math.radians(40)
    a = np.array([3.0, 0.0])
    b = a + 0.3 * np.array([math.cos(h1), math.sin(h1)])
    c = b + 3.0 * np.array([math.cos(h2), math.sin(h2)])
    points = np.array([[0.0, 0.0], a, b, c])
    turns, rotate, summed = twin.controller.on_the_move_turns(points, params)
    assert not rotate.any() and summed[1] == pytest.approx(math.radians(40)) == pytest.approx(summed[2])
    plan = twin.controller.plan_speeds(points, SPEC, params)
    assert plan.vertex_speed[1] <= twin.controller.corner_speed(math.radians(40), SPEC, params) + 1e-12
    sharp = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]])
    turns, rotate, summed = twin.controller.on_the_move_turns(sharp, params)
    assert rotate[1] and summed[1] == 0.0 and turns[1] == pytest.approx(math.pi / 2)
    far = np.array([[0.0, 0.0], a, a + 3.0 * np.array([math.cos(h1), math.sin(h1)]),
                    a + 3.0 * np.array([math.cos(h1), math.sin(h1)]) + 3.0 * np.array([math.cos(h2), math.sin(h2)])])
    assert twin.controller.on_the_move_turns(far, params)[2].max() == pytest.approx(math.radians(20))
