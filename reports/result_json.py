"""``result.json``: the run's numbers, machine-readable (schema documented in the README)."""
from __future__ import annotations

import math
from typing import Any

from reports.model import ClearancePoint, PathReport, PinchReport, RunResult, SimReport

#: version of the result.json layout; bump on incompatible changes
SCHEMA_VERSION = 1
#: the largest time step between two samples of ``paths.<method>.sim.trajectory`` (s)
TRAJECTORY_STEP_S = 0.1


def _num(value: float, digits: int = 6) -> float | None:
    """A JSON-safe float: rounded, and ``None`` for NaN/inf (JSON has neither)."""
    value = float(value)
    if not math.isfinite(value):
        return None
    return round(value, digits)


def _points(points: tuple[tuple[float, float], ...]) -> list[list[float | None]]:
    return [[_num(x, 4), _num(y, 4)] for x, y in points]


def sample_trajectory(
    trajectory: tuple[tuple[float, ...], ...], *, step_s: float = TRAJECTORY_STEP_S, keep_t_s: float | None = None
) -> list[tuple[float, float, float, float]]:
    """The ``(t, x, y, yaw)`` rows of a trajectory thinned so that consecutive rows are at most ``step_s`` apart.

    Deterministic and greedy: the first and the last row are kept, and a row is kept whenever skipping it would
    leave a gap larger than ``step_s`` to the next row (rows already farther apart than ``step_s`` are all kept).
    ``keep_t_s`` (the time of the minimum body clearance) keeps the row nearest to that time as well.

    Parameters
    ----------
    trajectory : tuple of rows
        Rows ``(t_s, x_m, y_m, yaw_rad, ...)`` in increasing time; extra columns are dropped.
    step_s : float
        Largest gap between kept rows (s).
    keep_t_s : float or None
        A time (s) whose nearest row is always kept.

    Examples
    --------
    >>> rows = tuple((i / 240, i / 240, 0.0, 0.0) for i in range(241))
    >>> kept = sample_trajectory(rows)
    >>> kept[0][0], kept[-1][0], max(b[0] - a[0] for a, b in zip(kept, kept[1:])) <= 0.1
    (0.0, 1.0, True)
    """
    count = len(trajectory)
    if count == 0:
        return []
    times = [float(row[0]) for row in trajectory]
    keep = {0, count - 1}
    last = times[0]
    for index in range(1, count - 1):
        if times[index + 1] - last > step_s:
            keep.add(index)
            last = times[index]
    if keep_t_s is not None:
        keep.add(min(range(count), key=lambda i: (abs(times[i] - keep_t_s), i)))
    rows = (trajectory[i] for i in sorted(keep))
    return [(float(row[0]), float(row[1]), float(row[2]), float(row[3])) for row in rows]


def _clearance_point(point: ClearancePoint | None) -> dict[str, Any] | None:
    if point is None:
        return None
    return {
        "t_s": _num(point.t_s, 3),
        "x_m": _num(point.x_m, 4),
        "y_m": _num(point.y_m, 4),
        "layer": point.layer,
        "clearance_m": _num(point.clearance_m, 4),
    }


def _pinch(pinch: PinchReport | None) -> dict[str, Any] | None:
    if pinch is None:
        return None
    return {
        "x_m": _num(pinch.x_m, 4),
        "y_m": _num(pinch.y_m, 4),
        "clearance_m": _num(pinch.clearance_m, 4),
        "layers": list(pinch.layers),
        "fix": pinch.fix,
    }


def _sim_dict(sim: SimReport) -> dict[str, Any]:
    keep_t = sim.min_clearance_at.t_s if sim.min_clearance_at is not None else None
    return {
        "reached": sim.reached,
        "reason": sim.reason,
        "time_s": _num(sim.time_s, 3),
        "collisions": [
            {"t_s": _num(c.t_s, 3), "x_m": _num(c.x_m, 3), "y_m": _num(c.y_m, 3), "layer": c.layer}
            for c in sim.collisions
        ],
        "distance_m": _num(sim.distance_m, 3),
        "min_clearance_m": _num(sim.min_clearance_m, 4),
        "max_cross_track_m": _num(sim.max_cross_track_m, 4),
        "kinematic_estimate_s": _num(sim.kinematic_estimate_s, 3),
        "wall_time_s": _num(sim.wall_time_s, 3),
        "min_clearance_at": _clearance_point(sim.min_clearance_at),
        "trajectory": [
            [_num(t, 4), _num(x, 4), _num(y, 4), _num(yaw, 4)]
            for t, x, y, yaw in sample_trajectory(sim.trajectory, keep_t_s=keep_t)
        ],
    }


def _path_dict(path: PathReport) -> dict[str, Any]:
    out: dict[str, Any] = {
        "label": path.label,
        "waypoints_m": _points(path.waypoints_m),
        "length_m": _num(path.length_m, 4),
        "inflection_points": int(path.inflection_points),
        "cumulative_turn_deg": _num(path.cumulative_turn_deg, 3),
        "expanded_cells": int(path.expanded_cells),
        "plan_time_s": _num(path.plan_time_s, 6),
        "min_clearance_m": _num(path.min_clearance_m, 4),
        "los_checks": int(path.los_checks),
        "driven_m": _points(path.driven_m),
        "estimate_s": None if path.estimate_s is None else _num(path.estimate_s, 6),
        "initial_rotation_deg": _num(path.initial_rotation_deg, 6),
        "final_turn_deg": _num(path.final_turn_deg, 6),
    }
    if path.sim is not None:
        out["sim"] = _sim_dict(path.sim)
    return out


def to_dict(run: RunResult) -> dict[str, Any]:
    """The result as plain JSON-able data (see the README's "result.json" section for every key)."""
    inp = run.input
    return {
        "schema": SCHEMA_VERSION,
        "verdict": {"passed": run.verdict.passed, "failures": list(run.verdict.failures)},
        "input": {
            "file": inp.file,
            "units": inp.units,
            "bounds_m": [_num(v, 4) for v in inp.bounds_m],
            "obstacle_area_m2": _num(inp.obstacle_area_m2, 4),
            "polygons": inp.polygon_count,
            "layers": {
                row.name: {"role": row.role, "kind": row.kind, "entities": dict(row.entity_counts)}
                for row in inp.layers
            },
            "warnings": list(inp.warnings),
            "repairs": list(inp.repairs),
        },
        "params": {key: (_num(v) if isinstance(v, float) else v) for key, v in run.params.items()},
        "start_m": [_num(v, 4) for v in run.start_m],
        "goal_m": [_num(v, 4) for v in run.goal_m],
        "start": {"label": run.start_label, "snap_m": _num(run.start_snap_m, 4),
                  "heading_rad": None if run.start_heading_rad is None else _num(run.start_heading_rad, 9)},
        "goal": {"label": run.goal_label, "snap_m": _num(run.goal_snap_m, 4), "probe": run.probe,
                 "probe_m": None if run.probe_m is None else [_num(v, 6) for v in run.probe_m]},
        "paths": {method: _path_dict(path) for method, path in run.paths.items()},
        "safety_m": _num(run.safety_distance_m, 4) if run.safety_distance_m is not None else None,
        "error": run.error or None,
        "pinch": _pinch(run.pinch),
        "response_bound": None if run.response_bound is None else {  # issue 19: the physical lower bound
            "length_m": _num(run.response_bound.length_m, 4), "time_s": _num(run.response_bound.time_s, 4),
            "clearance_m": _num(run.response_bound.clearance_m, 4)},
        "grid_time_s": _num(run.grid_time_s, 6),
        "replanning": None if run.replanning is None else dict(run.replanning),
        "notes": list(run.notes),
        "versions": dict(run.versions),
        "timestamp": run.timestamp,
    }
