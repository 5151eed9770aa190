"""The robot's body in planning: the clearances a footprint needs, the polyline the follower drives, turn checks.

The promise (issue 10): the safety distance is the distance from the robot's FOOTPRINT (its ``length x width``
rectangle, not its centre) to every obstacle polygon, at every instant of the driven run, for every route the twin
drives (the raw improved 8-way route and the smoothed route), at every cell size. The planner keeps it by

* ONE occupancy grid built with the **travel clearance** ``width / 2 + safety + tracking margin``
  (``BodyClearance.grid_clearance_m``; conservative rasterisation guarantees it for every point of a line-of-sight
  path at any cell size): along every segment the body's sides keep the safety distance. It decides whether the
  drawing has room for the body at all (:class:`BodyNoPathError` in safety terms otherwise), and coverage, alarm and
  sweep can reuse it;
* :func:`body_plan`: the route is read back from cost fields of its start on that grid and on
  :func:`turning_room_grid` (cells with room for a full rotation, plus the travel corridors of the drawing: narrow
  aisles, doors), so that it keeps turning room wherever the drawing has it; :func:`body_plans` gives the same
  routes for many goals from one pair of fields (:mod:`planner.body_route`);
* the **turn fan** of every vertex of the polyline the follower drives (the footprint rotated about the vertex from
  the incoming to the outgoing heading; the start rotation and the goal pose too) must keep
  ``safety + tracking margin`` (:func:`turn_clearances`, exact with shapely); turns without that room are moved back
  or on along their lines or spread over an arc (:func:`repair_turns`), and a turn that cannot be placed is refused
  with the place named;
* the follower drives a grid staircase as a straight chord (:func:`straighten`: only where the chord is no closer to
  the obstacles than the steps it replaces), so that it neither stops nor weaves at every cell.

The twin's follower applies the same :func:`driven_route` (``twin.FollowerParams(turn_room_m=...)``), so that the
polyline checked here is the one driven. Pure numpy/shapely/scipy; never imports the twin.
"""
from __future__ import annotations

from planner.body_margins import (
    DEFAULT_STRAIGHTEN_SLACK_M,
    DEFAULT_STRAIGHTEN_TOLERANCE_M,
    DEFAULT_TRACKING_MARGIN_M,
    FAN_STEP_RAD,
    BodyClearance,
    BodyNoPathError,
    body_clearance,
    body_no_path_error,
    largest_safety_m,
)
from planner.body_route import (
    BodyGrids,
    RouteFields,
    body_grids,
    body_plan,
    body_plans,
    route_fields,
    turning_room_grid,
    with_sources,
)
from planner.body_turns import (
    ObstacleIndex,
    TurnClearance,
    driven_route,
    footprints,
    repair_turns,
    route_tight_turns,
    straighten,
    tight_turns,
    turn_clearances,
)

__all__ = [
    "DEFAULT_STRAIGHTEN_SLACK_M", "DEFAULT_STRAIGHTEN_TOLERANCE_M", "DEFAULT_TRACKING_MARGIN_M", "FAN_STEP_RAD",
    "BodyClearance", "BodyGrids", "BodyNoPathError", "ObstacleIndex", "RouteFields", "TurnClearance",
    "body_clearance", "body_grids", "body_no_path_error", "body_plan", "body_plans", "driven_route", "footprints",
    "largest_safety_m", "repair_turns", "route_fields", "route_tight_turns", "straighten", "tight_turns",
    "turn_clearances", "turning_room_grid", "with_sources",
]
