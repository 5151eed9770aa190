"""planner.timed: the speed profile's limits, the arcs' swept-footprint check, rotations where no arc fits; and
planner.timed_graph: the exact lower bound on maps where it is known."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from planner.timed import Limits, Piece, SweptCheck, fillet, simplify, spin_time, speed_profile, timed_route
from planner.timed_graph import VisibilityGraph, response_lower_bound, trapezoid_time

SPEC = Limits(v_max=1.2, a_max=0.5, omega_max=1.0, alpha_max=1.5, length_m=0.7, width_m=0.6)
FAR = box(50, 50, 51, 51)  # an obstacle far away from every test path


def _footprint_clearance(pieces, obstacles, step_rad=math.radians(0.1), step_m=0.005) -> float:
    """Independent, dense check: the footprint at fine samples of every piece, exact shapely distance."""
    best = math.inf
    hl, hw = SPEC.length_m / 2, SPEC.width_m / 2
    for piece in pieces:
        count = max(2, int(max(abs(piece.turn_rad) / step_rad, piece.length_m / step_m)) + 1)
        s = np.linspace(0.0, piece.length_m, count)
        x, y, h = piece.pose_at(s)
        if piece.kind == "spin":
            h = piece.heading0 + np.linspace(0.0, piece.turn_rad, count)
        for xi, yi, hi in zip(x, y, h):
            c, sn = math.cos(hi), math.sin(hi)
            rect = shapely.Polygon([(xi + c * a - sn * b, yi + sn * a + c * b)
                                    for a, b in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))])
            best = min(best, rect.distance(obstacles))
    return best


def _check_limits(profile) -> None:
    v, s = profile.speed, profile.samples[:, 0]
    assert v[0] == 0.0 and v[-1] == 0.0  # rest to rest
    assert np.all(v <= SPEC.v_max + 1e-12)
    accel = np.diff(v**2) / (2 * np.diff(s))  # dv/dt = d(v^2)/ds / 2
    assert np.all(np.abs(accel) <= SPEC.a_max + 1e-9)
    omega = v * np.abs(profile.samples[:, 4])
    assert np.all(omega <= SPEC.omega_max + 1e-9)


def test_straight_profile_is_the_trapezoid():
    line = Piece("line", 0.0, 0.0, 0.0, 10.0, 0.0, 0.0)
    profile = speed_profile([line], SPEC)
    _check_limits(profile)
    assert profile.total_time_s == pytest.approx(trapezoid_time(10.0, SPEC.v_max, SPEC.a_max), rel=2e-3)
    short = speed_profile([Piece("line", 0.0, 0.0, 0.0, 0.5, 0.0, 0.0)], SPEC)
    assert short.total_time_s == pytest.approx(2 * math.sqrt(0.5 / SPEC.a_max), rel=5e-3)  # triangular


def test_arc_speed_is_limited_by_the_yaw_rate_and_spins_stop_the_robot():
    radius = 0.5
    pieces = [Piece("line", 0.0, 0.0, 0.0, 6.0, 0.0, 0.0),
              Piece("arc", 6.0, 0.0, 0.0, radius * math.pi / 2, 1 / radius, math.pi / 2)]
    x, y, h = pieces[1].end
    pieces += [Piece("line", x, y, h, 6.0, 0.0, 0.0)]
    x, y, h = pieces[2].end
    pieces += [Piece("spin", x, y, h, 0.0, 0.0, math.pi / 2)]
    profile = speed_profile(pieces, SPEC)
    _check_limits(profile)
    on_arc = profile.samples[:, 5] == 1
    assert profile.speed[on_arc].max() <= SPEC.omega_max * radius + 1e-9
    # the arc is driven at its limit for most of it: far faster than stopping twice
    assert profile.speed[on_arc].max() == pytest.approx(SPEC.omega_max * radius, rel=1e-6)
    turn = spin_time(math.pi / 2, SPEC.omega_max, SPEC.alpha_max)
    assert profile.total_time_s == pytest.approx(float(profile.time[-1]) + turn)
    arc_length = radius * math.pi / 2
    # slower than the straight trapezoid over the length, faster than stopping on the vertex and rotating there
    assert trapezoid_time(12.0 + arc_length, SPEC.v_max, SPEC.a_max) + turn < profile.total_time_s
    assert profile.total_time_s < 2 * trapezoid_time(6.0, SPEC.v_max, SPEC.a_max) + 2 * turn


def test_rotations_before_and_after_the_drive_add_their_time():
    line = Piece("line", 0.0, 0.0, 0.0, 5.0, 0.0, 0.0)
    plain = speed_profile([line], SPEC).total_time_s
    first = Piece("spin", 0.0, 0.0, -math.pi / 2, 0.0, 0.0, math.pi / 2)
    last = Piece("spin", 5.0, 0.0, 0.0, 0.0, 0.0, math.pi)
    both = speed_profile([first, line, last], SPEC)
    turns = spin_time(math.pi / 2, SPEC.omega_max, SPEC.alpha_max) + spin_time(math.pi, SPEC.omega_max, SPEC.alpha_max)
    assert both.total_time_s == pytest.approx(plain + turns)
    assert both.time[0] == pytest.approx(spin_time(math.pi / 2, SPEC.omega_max, SPEC.alpha_max))


def test_simplify_drops_zigzags_only_where_the_chord_keeps_the_clearance():
    check = SweptCheck(FAR, SPEC)
    zigzag = [(0, 0), (3, 0), (3.3, 0.2), (7, 0.2), (10, 0.2)]
    assert simplify(zigzag, check, 0.19).tolist() == [[0, 0], [10, 0.2]]
    block = box(4.0, -1.0, 6.0, 0.2).union(FAR)  # the chord (0, 0)-(10, 0.2) would pass through it
    kept = simplify([(0, 0), (3, -1.5), (7, -1.5), (10, 0.2)], SweptCheck(block, SPEC), 0.19)
    assert len(kept) >= 3 and kept[0].tolist() == [0, 0] and kept[-1].tolist() == [10, 0.2]


def _corner_layout(gap: float):
    """An L-shaped route (0,0) -> (6,0) -> (6,6) around an inner block whose corner is ``gap`` m from the vertex
    on the inside of the turn (diagonally, up-left)."""
    return box(0.0, 0.6, 6.0 - gap, 8.0).union(FAR)


def test_arc_fits_where_the_inner_corner_leaves_room_and_keeps_the_clearance():
    obstacles = _corner_layout(1.5)
    check = SweptCheck(obstacles, SPEC)
    pieces = fillet([(0, 0), (6, 0), (6, 6)], check, SPEC, 0.19)
    assert pieces is not None and [p.kind for p in pieces] == ["line", "arc", "line"]
    assert _footprint_clearance(pieces, obstacles) >= 0.19 - 1e-6


def test_a_tight_inner_corner_shrinks_the_arc_or_falls_back_to_a_rotation():
    # the block's corner (5.3, 0.6): the full-speed arc (radius 1.2 m about (4.8, 1.2)) passes 0.42 m from it, the
    # body 0.12 m: too close; a smaller arc fits
    obstacles = _corner_layout(0.7)
    check = SweptCheck(obstacles, SPEC)
    pieces = fillet([(0, 0), (6, 0), (6, 6)], check, SPEC, 0.19)
    assert pieces is not None
    corner = pieces[1]
    assert corner.kind == "spin" or (corner.kind == "arc" and 1 / abs(corner.curvature) < 1.2)
    assert _footprint_clearance(pieces, obstacles) >= 0.19 - 1e-6


def test_no_arc_and_no_rotation_fits_gives_none():
    # an L-shaped corridor 1.0 m wide: the body drives straight along it (0.2 m each side) but cannot turn at its
    # corner with 0.19 m to keep (an arc swings the outer corners into the outer walls, a rotation its half diagonal)
    inner = box(-1.0, 0.5, 5.5, 8.0)
    outer = box(-1.0, -2.0, 8.0, -0.5).union(box(6.5, -2.0, 8.0, 8.0))
    obstacles = inner.union(outer).union(FAR)
    check = SweptCheck(obstacles, SPEC)
    assert fillet([(0, 0), (6, 0), (6, 6)], check, SPEC, 0.19) is None


def test_timed_route_keeps_the_clearance_and_turns_to_face_the_probe():
    layout = SimpleNamespace(obstacles=_corner_layout(1.5))
    route = timed_route(layout, [(0, 0), (6, 0), (6, 6)], -0.3, math.pi, SPEC, 0.15)
    kinds = [p.kind for p in route.pieces]
    assert "arc" in kinds  # the 90 deg corner is taken on the move
    # it ends facing west: by a rotation on the goal or, where it fits, an arc into a last straight heading west
    assert abs(math.remainder(route.pieces[-1].end[2] - math.pi, 2 * math.pi)) < 1e-9
    assert _footprint_clearance([p for p in route.pieces if p.kind != "spin"], layout.obstacles) >= 0.19 - 1e-6
    # the estimate is the profile with the follower's event lags, leg ends (at rest on the goal) and rotations
    # ending within their tolerance: a few tenths of a second at most
    assert route.profile_time_s > 0 and abs(route.profile_time_s - route.estimate_s) <= 0.3
    assert route.path_xy[0] == pytest.approx((0, 0)) and route.path_xy[-1] == pytest.approx((6, 6), abs=1e-6)


def test_bound_around_a_square_is_the_known_length():
    bounds = (-5.0, -5.0, 15.0, 5.0)
    assert VisibilityGraph(box(4, -1, 6, 1), bounds, 0.0).shortest_length((0, 0), (10, 0)) == pytest.approx(
        2 * math.hypot(4, 1) + 2, rel=1e-9)
    c = 0.45  # with clearance: tangents to circles of radius c about the two corners, arcs, the top at y = 1 + c
    d = math.hypot(4, 1)
    theta = math.atan2(1, 4) + math.asin(c / d)
    exact = 2 * (math.sqrt(d * d - c * c) + c * theta) + 2
    length = VisibilityGraph(box(4, -1, 6, 1), bounds, c).shortest_length((0, 0), (10, 0))
    assert length <= exact + 1e-9  # never longer than the true shortest path: a lower bound
    assert length == pytest.approx(exact, rel=2e-3)


def test_bound_is_the_straight_line_in_the_open_and_infinite_when_cut():
    bounds = (-5.0, -5.0, 15.0, 5.0)
    length, time_s = response_lower_bound(box(20, 20, 21, 21), bounds, (0, 0), (10, 0), clearance_m=0.45,
                                          v_max=1.2, a_max=0.5)
    assert length == pytest.approx(10.0) and time_s == pytest.approx(10.0 / 1.2 + 1.2 / 0.5)
    wall = box(4.0, -6.0, 4.2, 6.0)
    assert VisibilityGraph(wall, bounds, 0.45).shortest_length((0, 0), (10, 0)) == math.inf
    # a gap of 1.0 m: open for a point (clearance 0.45 -> 0.1 m left), closed at 0.55
    gapped = box(4.0, -6.0, 4.2, -0.5).union(box(4.0, 0.5, 4.2, 6.0))
    assert VisibilityGraph(gapped, bounds, 0.45).shortest_length((0, 0), (10, 0)) == pytest.approx(10.0)
    assert VisibilityGraph(gapped, bounds, 0.55).shortest_length((0, 0), (10, 0)) == math.inf


def test_trapezoid_time():
    assert trapezoid_time(0.0, 1.2, 0.5) == 0.0
    assert trapezoid_time(2.88, 1.2, 0.5) == pytest.approx(4.8)  # exactly reaching v_max
    assert trapezoid_time(10.0, 1.2, 0.5) == pytest.approx(10.0 / 1.2 + 2.4)


@pytest.mark.parametrize("module", ["planner.timed", "planner.timed_graph", "planner.methods"])
def test_docstring_examples(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0 and result.attempted > 0


def test_the_profile_passes_in_closed_form_are_the_scalar_recurrences():
    from planner.timed import _passes

    rng = np.random.default_rng(3)
    for n in (2, 3, 40, 400):
        cap = rng.uniform(0.0, 1.5, n) ** 2
        cap[[0, -1]] = 0.0
        cap[rng.integers(0, n, 3)] = 0.0  # stops inside
        gain = rng.uniform(0.0, 0.06, n - 1)
        w = cap.tolist()
        for i in range(n - 1):
            w[i + 1] = min(w[i + 1], w[i] + gain[i])
        for i in range(n - 2, -1, -1):
            w[i] = min(w[i], w[i + 1] + gain[i])
        assert np.allclose(_passes(cap, gain), w, rtol=0, atol=1e-12)


def test_timed_route_given_the_driven_polyline_is_the_same_route():
    from planner.body import driven_route

    layout = SimpleNamespace(obstacles=_corner_layout(1.5))
    path = [(0, 0), (3, 0.1), (6, 0), (6, 6)]
    route = timed_route(layout, path, -0.3, math.pi, SPEC, 0.15)
    driven = driven_route(np.asarray(path, dtype=float), layout.obstacles, length_m=SPEC.length_m,
                          width_m=SPEC.width_m, room_m=0.19, start_heading_rad=-0.3)
    given = timed_route(layout, path, -0.3, math.pi, SPEC, 0.15, driven_xy=driven)
    assert given.pieces == route.pieces and given.estimate_s == route.estimate_s


def _arc(start: tuple[float, float, float], radius: float, turn: float) -> Piece:
    x, y, h = start
    return Piece("arc", x, y, h, radius * abs(turn), math.copysign(1 / radius, turn), turn)


def _line(start: tuple[float, float, float], length: float) -> Piece:
    return Piece("line", *start, length, 0.0, 0.0)


def _route(pieces: list[Piece]):  # type: ignore[no-untyped-def]
    from planner.timed import TimedRoute

    profile = speed_profile(pieces, SPEC)
    return TimedRoute(tuple(pieces), np.zeros((0, 2)), profile, profile.total_time_s, math.inf)


def test_the_yaw_rate_swing_is_one_change_for_an_arc_and_two_for_an_s_turn_or_a_short_arc():
    """An arc entered from a line asks one change of the yaw rate, at most omega_max (the profile's design); an S-turn
    (an arc straight into the opposite arc) asks both arcs' change at once, and a short arc between two lines asks it
    up and down again within a third of a second."""
    from planner.timed import YAW_SWING_WINDOW_S, yaw_rate_swing

    first = _line((0.0, 0.0, 0.0), 4.0)
    corner = _arc(first.end, 0.5, math.pi / 2)
    turn = _route([first, corner, _line(corner.end, 4.0)])
    assert yaw_rate_swing(turn) == pytest.approx(SPEC.omega_max, rel=1e-6)  # 0.5 m/s on the arc, omega 1 rad/s
    left = _arc(first.end, 0.5, math.pi / 2)
    right = _arc(left.end, 0.5, -math.pi / 2)
    s_turn = _route([first, left, right, _line(right.end, 4.0)])
    # at the arc-to-arc change the yaw rate jumps by v * 2 kappa at once (the profile slows there for the whole
    # change: test_an_s_turn_is_taken_at_the_speed_its_whole_change_of_curvature_allows)
    at = int(np.flatnonzero(np.diff(s_turn.profile.samples[:, 5]) != 0)[1])
    jump = float(s_turn.profile.speed[at]) * 2 * 2.0
    assert yaw_rate_swing(s_turn) >= jump - 1e-9 and yaw_rate_swing(s_turn) > 1.05
    short = _arc(first.end, 1.0, math.radians(10))  # 0.17 m at 1 m/s: on and off within the window
    blip = _route([first, short, _line(short.end, 4.0)])
    peak = float(np.max(blip.profile.speed * np.abs(blip.profile.samples[:, 4])))
    assert short.length_m / peak < YAW_SWING_WINDOW_S
    assert yaw_rate_swing(blip) == pytest.approx(2 * peak, rel=1e-6)
    assert yaw_rate_swing(blip, window_s=0.05) < 2 * peak  # a shorter window holds one of the two changes only
    assert yaw_rate_swing(_route([_line((0.0, 0.0, 0.0), 3.0)])) == 0.0
    spin = Piece("spin", 0.0, 0.0, 0.0, 0.0, 0.0, math.pi)
    assert yaw_rate_swing(_route([spin])) == 0.0


def test_an_s_turn_is_taken_at_the_speed_its_whole_change_of_curvature_allows():
    """An arc straight into the opposite arc changes the curvature by both at once, and an arc, a short line and the
    opposite arc do so within the follower's ramps: the profile caps the speed there at the ramp's limit for the
    whole change (v^4 dk^3 / (24 alpha^2) within RAMP_SHIFT_M), below what either arc allows entered from a line.
    An ordinary corner keeps its speed, and two turns the same way with a line between are not joined."""
    from planner.timed import RAMP_SHIFT_M, _arc_speed_limit, _jump_speed_limit

    def boundary_speeds(pieces):  # type: ignore[no-untyped-def]
        profile = speed_profile(pieces, SPEC)
        index = profile.samples[:, 5]
        changes = np.flatnonzero(np.diff(index) != 0)
        return profile, profile.speed[changes]

    first = _line((0.0, 0.0, 0.0), 4.0)
    kappa = 1 / 1.2
    whole = _jump_speed_limit(2 * kappa, SPEC)
    assert whole == pytest.approx((RAMP_SHIFT_M * 24 * SPEC.alpha_max**2 / (2 * kappa) ** 3) ** 0.25)
    assert whole < 0.6 * _arc_speed_limit(kappa, SPEC)
    left = _arc(first.end, 1.2, math.radians(60))
    right = _arc(left.end, 1.2, -math.radians(60))
    _profile, speeds = boundary_speeds([first, left, right, _line(right.end, 4.0)])
    assert speeds[1] <= whole + 1e-9  # at the arc-to-arc change
    gap = _line(left.end, 0.3)
    right = _arc(gap.end, 1.2, -math.radians(60))
    profile, speeds = boundary_speeds([first, left, gap, right, _line(right.end, 4.0)])
    assert speeds[1] <= whole + 1e-9 and speeds[2] <= whole + 1e-9  # both ends of the short line
    assert profile.speed.max() == pytest.approx(SPEC.v_max)  # full speed on the long lines
    again = _arc(gap.end, 1.2, math.radians(60))  # the same way again: an arc's entry each, not joined
    _profile, speeds = boundary_speeds([first, left, gap, again, _line(again.end, 4.0)])
    assert min(speeds[1:3]) > whole + 0.05
    corner = _arc(first.end, 0.5, math.pi / 2)
    ordinary = [first, corner, _line(corner.end, 4.0)]
    _profile, speeds = boundary_speeds(ordinary)
    assert speeds[0] == pytest.approx(_arc_speed_limit(2.0, SPEC))
