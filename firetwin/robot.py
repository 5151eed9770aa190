"""The robot model of a :class:`firetwin.config.RunConfig`: its body clearances and its approach model (the two
things every stage, the warm-up and the route function derive from the robot's footprint and the safety distance).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from firetwin.config import RunConfig
from planner.body import BodyClearance, body_clearance

if TYPE_CHECKING:
    from planner.approach import TravelModel

__all__ = ["approach_model", "body_for"]


def body_for(config: RunConfig) -> BodyClearance:
    """The robot-body clearances of ``config`` (:func:`planner.body.body_clearance`).

    ``grid_clearance_m`` (the travel clearance: half-width + safety + the follower's tracking margin) is the
    clearance the one planning grid is inflated by; turns are checked with their exact turn fans
    (:func:`planner.body.body_plan`), so that the driven footprint keeps ``safety_m`` from every obstacle.
    """
    return body_clearance(config.robot_length_m, config.robot_width_m, config.safety_m, cell_m=config.cell_m)



def approach_model(config: RunConfig) -> TravelModel:
    """The approach rule's model under ``config``: the robot's limits and footprint and the room its final rotation
    on the spot must keep: the safety distance plus the follower's tracking margin (the twin stops within a few
    millimetres of the approach point, and turns from there), as every turn fan of the route keeps."""
    from planner.approach import TravelModel
    from twin.types import RobotSpec

    robot = RobotSpec.for_footprint(config.robot_length_m, config.robot_width_m)
    return TravelModel(speed_mps=robot.v_max, omega_max=robot.omega_max, alpha_max=robot.alpha_max,
                       body_length_m=robot.length_m, body_width_m=robot.width_m,
                       safety_m=body_for(config).fan_required_m)
