"""The digital twin: a headless, deterministic PyBullet run of a differential-drive robot along a planned path.

Public API::

    from twin import simulate, RobotSpec, SimResult, Scene, kinematic_time_estimate, export_scene
"""
from __future__ import annotations

from twin.controller import FollowerParams
from twin.estimate import kinematic_time_estimate
from twin.export import export_scene
from twin.scene import Scene, SceneRepresentation
from twin.sim import simulate
from twin.types import Collision, RobotSpec, SimResult, SimulationError, StopReason

__all__ = [
    "Collision",
    "FollowerParams",
    "RobotSpec",
    "Scene",
    "SceneRepresentation",
    "SimResult",
    "SimulationError",
    "StopReason",
    "export_scene",
    "kinematic_time_estimate",
    "simulate",
]
