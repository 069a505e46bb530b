"""The Pioneer-like differential-drive robot and its four wheel controls.

The action is the paper's four controls ``[F_left, F_right, D_left, D_right]``
in ``[-1, 1]``: a force ``F = (a + 1) / 2 * F_max`` and a direction
``D = +1 if a >= 0 else -1`` per wheel.  Each wheel motor is driven at the
target velocity ``D * F / F_max * wheel_speed_max`` with motor force
``F_max`` (DESIGN.md 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources

import numpy as np

from gim.envs.sim import FLOOR, ROBOT, SOLID, Simulation, pybullet

LEFT, RIGHT = 0, 1
WHEEL_JOINTS = (0, 1)  # left_wheel_joint, right_wheel_joint in pioneer.urdf
CASTER_LINK = 2
BODY_LENGTH = 0.455
BODY_WIDTH = 0.381
WHEEL_RADIUS = 0.0975


def urdf_path() -> str:
    """Path of the robot's URDF, shipped inside the package."""
    return str(resources.files("gim.envs") / "assets" / "pioneer.urdf")


@dataclass(frozen=True)
class WheelControls:
    """The decoded action: force in [0, 1] of F_max and direction +-1 per wheel."""

    force_left: float
    force_right: float
    dir_left: int
    dir_right: int


def decode_action(action: np.ndarray) -> WheelControls:
    """Map ``[F_left, F_right, D_left, D_right]`` in [-1, 1] to wheel controls.

    Forces are returned as fractions of ``F_max``.
    """
    a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
    return WheelControls(
        force_left=float((a[0] + 1.0) / 2.0),
        force_right=float((a[1] + 1.0) / 2.0),
        dir_left=1 if a[2] >= 0 else -1,
        dir_right=1 if a[3] >= 0 else -1,
    )


def wheel_target_velocities(controls: WheelControls, wheel_speed_max: float) -> tuple[float, float]:
    """Target angular velocity (rad/s) of the left and right wheel."""
    return (
        controls.dir_left * controls.force_left * wheel_speed_max,
        controls.dir_right * controls.force_right * wheel_speed_max,
    )


class Robot:
    """The robot body in a :class:`Simulation`: pose, wheel motors, wheel speeds."""

    def __init__(self, sim: Simulation, f_max: float, wheel_speed_max: float) -> None:
        self.sim = sim
        self.f_max = float(f_max)
        self.wheel_speed_max = float(wheel_speed_max)
        self.body = -1
        self.reload()
        self.controls = decode_action(np.array([-1.0, -1.0, 1.0, 1.0]))

    def reload(self) -> None:
        """(Re)create the robot body, dropping every contact the old one had."""
        c = self.sim.client
        if self.body >= 0:
            c.removeBody(self.body)
        self.body = self.sim.load_urdf(urdf_path(), [0.0, 0.0, 0.16])
        for link in range(-1, c.getNumJoints(self.body)):
            c.setCollisionFilterGroupMask(self.body, link, ROBOT, SOLID | FLOOR)
        for j in WHEEL_JOINTS:
            c.changeDynamics(self.body, j, lateralFriction=1.0, rollingFriction=0.0)
        c.changeDynamics(self.body, CASTER_LINK, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0)

    def reset_pose(self, x: float, y: float, yaw: float) -> None:
        """Place the robot on the floor at (x, y) facing ``yaw``, wheels at rest."""
        c = self.sim.client
        quat = c.getQuaternionFromEuler([0.0, 0.0, yaw])
        c.resetBasePositionAndOrientation(self.body, [x, y, 0.16], quat)
        c.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0])
        for j in WHEEL_JOINTS:
            c.resetJointState(self.body, j, 0.0, 0.0)
        self.apply(np.array([-1.0, -1.0, 1.0, 1.0]))

    def apply(self, action: np.ndarray) -> WheelControls:
        """Set both wheel motors from a four-control action; returns the decoded controls."""
        self.controls = decode_action(action)
        targets = wheel_target_velocities(self.controls, self.wheel_speed_max)
        self.sim.client.setJointMotorControlArray(
            self.body,
            list(WHEEL_JOINTS),
            pybullet.VELOCITY_CONTROL,
            targetVelocities=list(targets),
            forces=[self.f_max, self.f_max],
        )
        return self.controls

    def pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the body on the floor."""
        pos, quat = self.sim.client.getBasePositionAndOrientation(self.body)
        x, y, z, w = quat
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        return pos[0], pos[1], yaw

    def wheel_speeds(self) -> np.ndarray:
        """Measured angular velocity (rad/s) of the left and right wheel."""
        states = self.sim.client.getJointStates(self.body, list(WHEEL_JOINTS))
        return np.array([states[0][1], states[1][1]], dtype=np.float64)

    def rpm(self) -> float:
        """Mean absolute wheel speed normalised to [0, 1] by the maximum."""
        w = self.wheel_speeds()
        return float(np.clip(np.mean(np.abs(w)) / self.wheel_speed_max, 0.0, 1.0))
