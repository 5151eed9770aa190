"""Kinematic time estimate of a path from its geometry and the robot's limits (no physics).

The estimate follows the controller's policy (:mod:`twin.controller`): the same vertex speeds (rotate in place above
``rotate_above_rad``, corner speed below), trapezoidal or triangular speed profiles on each segment with ``a_max`` and
``v_max``, and trapezoidal/triangular yaw-rate profiles with ``alpha_max`` and ``omega_max`` for each rotation in place.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from planner.body import driven_route
from twin.controller import FollowerParams, clean_waypoints, plan_speeds, rotation_time, wrap_angle
from twin.types import RobotSpec


def segment_time(length_m: float, v_in: float, v_out: float, v_max: float, a_max: float) -> float:
    """Time (s) to drive ``length_m`` metres from ``v_in`` to ``v_out`` m/s, accelerating/braking at ``a_max``.

    Assumes ``v_in``/``v_out`` are reachable from each other over the length (as :func:`plan_speeds` ensures).

    Examples
    --------
    >>> round(segment_time(2.0, 0.0, 0.0, 10.0, 0.5), 6)  # triangular: 2 * sqrt(L / a)
    4.0
    """
    if length_m <= 0:
        return 0.0
    peak_sq = (2 * a_max * length_m + v_in**2 + v_out**2) / 2
    peak = math.sqrt(peak_sq)
    if peak <= v_max:
        return (2 * peak - v_in - v_out) / a_max
    d_acc = (v_max**2 - v_in**2) / (2 * a_max)
    d_dec = (v_max**2 - v_out**2) / (2 * a_max)
    return (v_max - v_in) / a_max + (v_max - v_out) / a_max + (length_m - d_acc - d_dec) / v_max


def kinematic_time_estimate(
    waypoints_xy: object,
    robot: RobotSpec | None = None,
    *,
    start_heading_rad: float | None = None,
    follower: FollowerParams | None = None,
    obstacles: Any = None,
) -> float:
    """Estimated travel time of a path, seconds, from its length, turns and the robot's limits.

    Parameters
    ----------
    waypoints_xy : array-like, shape (n, 2)
        The path, metres.
    robot : RobotSpec, optional
        Limits ``v_max``, ``a_max``, ``omega_max``, ``alpha_max`` (default ``RobotSpec()``).
    start_heading_rad : float, optional
        The robot's initial heading, radians; ``None`` means it already faces the first segment (no initial turn).
    follower : FollowerParams, optional
        The controller policy (which turns are made in place, corner speeds, staircase straightening).
    obstacles : shapely geometry, optional
        The layout's obstacles (``layout.obstacles``): the path is driven as the twin drives it
        (:func:`planner.body.driven_route`); without them staircases are straightened without an obstacle check and
        no turn is moved.

    Returns
    -------
    float
        Seconds from rest at the first waypoint to rest at the last.

    Examples
    --------
    >>> round(kinematic_time_estimate([(0, 0), (10, 0)]), 3)  # 2.4 s up, 2.4 s down, 7.12 m at 1.2 m/s
    10.733
    """
    spec = robot or RobotSpec()
    params = follower or FollowerParams()
    points = clean_waypoints(waypoints_xy)
    if params.straighten_tolerance_m > 0 or (params.turn_room_m > 0 and obstacles is not None):
        points = clean_waypoints(driven_route(
            points, obstacles, length_m=spec.length_m, width_m=spec.width_m,
            room_m=params.turn_room_m if obstacles is not None else 0.0, start_heading_rad=start_heading_rad,
            tolerance_m=params.straighten_tolerance_m, slack_m=params.straighten_slack_m))
    plan = plan_speeds(points, spec, params)
    total = 0.0
    if start_heading_rad is not None:
        error = wrap_angle(float(plan.headings[0]) - float(start_heading_rad))
        if abs(error) > params.heading_tolerance_rad:
            total += rotation_time(error, spec.omega_max, spec.alpha_max)
    for i, length in enumerate(plan.lengths):
        total += segment_time(
            float(length), float(plan.vertex_speed[i]), float(plan.vertex_speed[i + 1]), spec.v_max, spec.a_max
        )
    for turn in np.asarray(plan.turns)[plan.rotate]:
        total += rotation_time(float(turn), spec.omega_max, spec.alpha_max)
    return float(total)



def timed_time_estimate(route: Any, robot: RobotSpec | None = None) -> float:
    """Kinematic estimate (s) of a :class:`planner.timed.TimedRoute` as :class:`twin.controller.TimedFollower`
    drives it: the profile's rest-to-rest time (arcs, speed profile, rotations in place) plus
    :data:`planner.timed.FOLLOWER_EVENT_LAG_S` per leg and rotation, each rotation ending within the follower's
    tolerance and each leg ending as the follower ends it, below :data:`planner.timed.LEG_END_SPEED_MPS` before a
    rotation and below :data:`planner.timed.ARRIVE_SPEED_MPS` on the goal (:func:`planner.timed.estimate_s`;
    without ``robot`` the route's own ``estimate_s``)."""
    from planner.timed import estimate_s

    return estimate_s(route, robot) if robot is not None else float(route.estimate_s)
