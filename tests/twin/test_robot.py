"""The generated URDF: pybullet loads it, and its shapes, masses, joints and friction are what RobotSpec says."""
from __future__ import annotations

import math

import pybullet as p
import pytest

from firetwin.errors import ConfigError
from twin.robot import URDF_FLAGS, WHEEL_JOINTS, default_urdf_path, urdf_from_spec, write_urdf
from twin.types import RobotSpec


@pytest.fixture()
def client():
    c = p.connect(p.DIRECT)
    yield c
    p.disconnect(physicsClientId=c)


def _load(client: int, path, spec: RobotSpec) -> int:
    return p.loadURDF(str(path), [0, 0, spec.wheel_radius_m], flags=URDF_FLAGS, physicsClientId=client)


def test_shipped_urdf_equals_generator_output():
    assert default_urdf_path().read_text(encoding="utf-8") == urdf_from_spec(RobotSpec())


def test_generator_is_deterministic():
    assert urdf_from_spec(RobotSpec(length_m=0.9)) == urdf_from_spec(RobotSpec(length_m=0.9))
    assert urdf_from_spec(RobotSpec(length_m=0.9)) != urdf_from_spec(RobotSpec())


@pytest.mark.parametrize(
    "spec",
    [RobotSpec(), RobotSpec(length_m=1.0, width_m=0.8, track_m=0.6, body_height_m=0.7, mass_kg=80, wheel_radius_m=0.15)],
    ids=["default", "large"],
)
def test_links_shapes_and_masses_match_spec(client, tmp_path, spec):
    path = default_urdf_path() if spec == RobotSpec() else write_urdf(tmp_path / "r.urdf", spec)
    body = _load(client, path, spec)
    names = [p.getJointInfo(body, j, physicsClientId=client)[12].decode() for j in range(4)]
    assert names == ["left_wheel", "right_wheel", "caster_front", "caster_rear"]

    # body box: footprint and height from the collision shape, and where it sits (AABB)
    (shape,) = p.getCollisionShapeData(body, -1, physicsClientId=client)
    assert shape[2] == p.GEOM_BOX
    assert shape[3] == pytest.approx((spec.length_m, spec.width_m, spec.body_height_m))
    lo, hi = p.getAABB(body, -1, physicsClientId=client)
    assert hi[0] - lo[0] == pytest.approx(spec.length_m, abs=1e-6)
    assert hi[1] - lo[1] == pytest.approx(spec.width_m, abs=1e-6)
    assert lo[2] == pytest.approx(spec.ground_clearance_m, abs=1e-6)
    assert hi[2] - lo[2] == pytest.approx(spec.body_height_m, abs=1e-6)

    for j, side in zip(WHEEL_JOINTS, (1, -1)):
        (wheel,) = p.getCollisionShapeData(body, j, physicsClientId=client)
        assert wheel[2] == p.GEOM_CYLINDER
        length, radius = wheel[3][0], wheel[3][1]
        assert radius == pytest.approx(spec.wheel_radius_m) and length == pytest.approx(spec.wheel_width_m)
        wlo, whi = p.getAABB(body, j, physicsClientId=client)
        assert (wlo[2] + whi[2]) / 2 == pytest.approx(spec.wheel_radius_m, abs=1e-4)  # axle height
        assert whi[2] - wlo[2] == pytest.approx(2 * spec.wheel_radius_m, abs=0.01)
        assert (wlo[1] + whi[1]) / 2 == pytest.approx(side * spec.track_m / 2, abs=1e-4)
    for j in (2, 3):
        (caster,) = p.getCollisionShapeData(body, j, physicsClientId=client)
        assert caster[2] == p.GEOM_SPHERE and caster[3][0] == pytest.approx(spec.caster_radius_m)
        clo, _ = p.getAABB(body, j, physicsClientId=client)
        assert clo[2] == pytest.approx(0.0, abs=1e-4)  # casters touch the floor plane too

    masses = [p.getDynamicsInfo(body, link, physicsClientId=client)[0] for link in range(-1, 4)]
    assert masses == pytest.approx([spec.body_mass_kg, spec.wheel_mass_kg, spec.wheel_mass_kg,
                                    spec.caster_mass_kg, spec.caster_mass_kg])
    assert sum(masses) == pytest.approx(spec.mass_kg)


def test_joint_types_axes_and_friction(client):
    spec = RobotSpec()
    body = _load(client, default_urdf_path(), spec)
    assert p.getNumJoints(body, physicsClientId=client) == 4
    for j in WHEEL_JOINTS:
        info = p.getJointInfo(body, j, physicsClientId=client)
        assert info[2] == p.JOINT_REVOLUTE
        assert info[8] > info[9]  # continuous: lower limit above upper limit means "no limit" in pybullet
        assert info[13] == pytest.approx((0.0, 1.0, 0.0))
        assert info[10] == pytest.approx(spec.wheel_torque_limit_nm)
        assert p.getDynamicsInfo(body, j, physicsClientId=client)[1] == pytest.approx(spec.wheel_friction)
    for j in (2, 3):
        assert p.getJointInfo(body, j, physicsClientId=client)[2] == p.JOINT_FIXED
        assert p.getDynamicsInfo(body, j, physicsClientId=client)[1] == pytest.approx(spec.caster_friction)


def test_wheels_drive_forward_carry_the_weight_and_turn_left_differentially(client):
    spec = RobotSpec()
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    floor = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client), physicsClientId=client)
    p.changeDynamics(floor, -1, lateralFriction=1.0, physicsClientId=client)
    body = _load(client, default_urdf_path(), spec)
    joints, forces = list(WHEEL_JOINTS), [spec.wheel_torque_limit_nm] * 2

    def drive(left: float, right: float) -> None:
        p.setJointMotorControlArray(body, joints, p.VELOCITY_CONTROL, targetVelocities=[left, right], forces=forces,
                                    physicsClientId=client)
        p.stepSimulation(physicsClientId=client)

    for k in range(480):  # ramp the rim speed to 0.5 m/s over 1 s, then hold it for 1 s
        rim = min(0.5, 0.5 * k / 240)
        drive(rim / spec.wheel_radius_m, rim / spec.wheel_radius_m)
    (x, y, _), _ = p.getBasePositionAndOrientation(body, physicsClientId=client)
    (vx, _, _), _ = p.getBaseVelocity(body, physicsClientId=client)
    assert vx == pytest.approx(0.5, abs=0.02)
    assert x == pytest.approx(0.25 + 0.5, abs=0.03) and abs(y) < 0.01  # ramp distance + 1 s at 0.5 m/s

    contacts = p.getContactPoints(bodyA=body, bodyB=floor, physicsClientId=client)
    on_wheels = sum(c[9] for c in contacts if c[3] in WHEEL_JOINTS)
    assert on_wheels > 0.8 * spec.mass_kg * 9.81  # the sprung casters leave the traction to the wheels

    for _ in range(240):
        drive(-0.5 / spec.wheel_radius_m, 0.5 / spec.wheel_radius_m)
    _, (_, _, wz) = p.getBaseVelocity(body, physicsClientId=client)
    assert wz == pytest.approx(2 * 0.5 / spec.track_m, rel=0.1)  # (v_r - v_l) / track, counter-clockwise


@pytest.mark.parametrize(
    "kwargs",
    [{"length_m": 0}, {"mass_kg": float("nan")}, {"track_m": 0.7}, {"mass_kg": 4.0}, {"caster_friction": -1}],
)
def test_bad_spec_is_rejected_naming_the_field(kwargs):
    with pytest.raises(ConfigError, match="RobotSpec"):
        RobotSpec(**kwargs)


def test_spec_is_frozen():
    spec = RobotSpec()
    with pytest.raises(AttributeError):
        spec.v_max = 3.0  # type: ignore[misc]
    assert spec.half_diagonal_m == pytest.approx(math.hypot(0.35, 0.30))
