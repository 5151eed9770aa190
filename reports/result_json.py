"""``result.json``: the run's numbers, machine-readable (schema documented in the README)."""
from __future__ import annotations

import math
from typing import Any

from reports.model import PathReport, RunResult, SimReport

#: version of the result.json layout; bump on incompatible changes
SCHEMA_VERSION = 1


def _num(value: float, digits: int = 6) -> float | None:
    """A JSON-safe float: rounded, and ``None`` for NaN/inf (JSON has neither)."""
    value = float(value)
    if not math.isfinite(value):
        return None
    return round(value, digits)


def _points(points: tuple[tuple[float, float], ...]) -> list[list[float]]:
    return [[_num(x, 4), _num(y, 4)] for x, y in points]


def _sim_dict(sim: SimReport) -> dict[str, Any]:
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
        },
        "params": {key: (_num(v) if isinstance(v, float) else v) for key, v in run.params.items()},
        "start_m": [_num(v, 4) for v in run.start_m],
        "goal_m": [_num(v, 4) for v in run.goal_m],
        "start": {"label": run.start_label, "snap_m": _num(run.start_snap_m, 4)},
        "goal": {"label": run.goal_label, "snap_m": _num(run.goal_snap_m, 4)},
        "paths": {method: _path_dict(path) for method, path in run.paths.items()},
        "grid_time_s": _num(run.grid_time_s, 6),
        "notes": list(run.notes),
        "versions": dict(run.versions),
        "timestamp": run.timestamp,
    }
