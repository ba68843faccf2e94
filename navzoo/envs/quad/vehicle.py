"""The QuadDepthAvoid quadrotor as a pybullet rigid body.

One base link (a flat box for collisions and a visual shape) with the configured mass
and principal inertia. Four motors produce thrust along body z with a first-order lag;
their drag torques (``drag_torque_ratio`` x thrust) act about body z; linear drag
``-diag(c) v_body`` opposes motion. The wrench is summed at the centre of mass and
applied in the world frame every 240 Hz physics step (pybullet clears external forces
after each step, and its LINK_FRAME torque on a base link is unreliable across
versions, so we rotate into the world frame ourselves).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from navzoo.core.rotations import quat_to_matrix
from navzoo.envs.quad.config import QuadConfig
from navzoo.envs.quad.controller import GRAVITY, mixer_matrix

__all__ = ["Quadrotor"]

PHYSICS_DT = 1.0 / 240.0
BODY_HALF_EXTENTS = (0.17, 0.17, 0.04)  # collision box around arms and propellers (m)


class Quadrotor:
    """Creates the vehicle in a pybullet client and applies its motor wrench."""

    def __init__(self, client: int, config: QuadConfig):
        self.client = client
        self.config = config
        self.max_motor_thrust = config.thrust_to_weight * config.mass * GRAVITY / 4.0
        self._mix = mixer_matrix(config.arm_length, config.drag_torque_ratio).tolist()
        tau = config.motor_time_constant
        self._lag = 1.0 if tau <= 0 else 1.0 - math.exp(-PHYSICS_DT / tau)
        self.body = -1
        self.thrusts = [0.0] * 4

    def spawn(self, position, yaw: float) -> None:
        """Create the body at rest at ``position`` with heading ``yaw``, motors at hover."""
        c = self.client
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=BODY_HALF_EXTENTS, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=BODY_HALF_EXTENTS, rgbaColor=[0.9, 0.2, 0.1, 1],
                                  physicsClientId=c)
        orn = p.getQuaternionFromEuler([0.0, 0.0, yaw])
        self.body = p.createMultiBody(self.config.mass, col, vis, list(position), orn, physicsClientId=c)
        p.changeDynamics(self.body, -1, localInertiaDiagonal=list(self.config.inertia), linearDamping=0.0,
                         angularDamping=0.0, physicsClientId=c)
        hover = self.config.mass * GRAVITY / 4.0
        self.thrusts = [hover] * 4

    def state(self) -> tuple:
        """Current (position, quaternion xyzw, velocity, angular velocity), world frame."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        vel, omega = p.getBaseVelocity(self.body, physicsClientId=self.client)
        return pos, orn, vel, omega

    def set_state(self, state: tuple, thrusts) -> None:
        pos, orn, vel, omega = state
        p.resetBasePositionAndOrientation(self.body, pos, orn, physicsClientId=self.client)
        p.resetBaseVelocity(self.body, vel, omega, physicsClientId=self.client)
        self.thrusts = list(thrusts)

    def apply(self, commands, position, orientation, velocity) -> None:
        """Advance the motor lag towards ``commands`` and apply the wrench for one physics step."""
        k = self._lag
        f = self.thrusts
        for i in range(4):
            f[i] += k * (commands[i] - f[i])
        m = self._mix
        thrust = f[0] + f[1] + f[2] + f[3]
        tx = m[1][0] * f[0] + m[1][1] * f[1] + m[1][2] * f[2] + m[1][3] * f[3]
        ty = m[2][0] * f[0] + m[2][1] * f[1] + m[2][2] * f[2] + m[2][3] * f[3]
        tz = m[3][0] * f[0] + m[3][1] * f[1] + m[3][2] * f[2] + m[3][3] * f[3]
        R = quat_to_matrix(orientation)
        vx, vy, vz = velocity
        # body-frame velocity, drag, back to world
        bx = R[0] * vx + R[3] * vy + R[6] * vz
        by = R[1] * vx + R[4] * vy + R[7] * vz
        bz = R[2] * vx + R[5] * vy + R[8] * vz
        cx, cy, cz = self.config.linear_drag
        fx, fy, fz = -cx * bx, -cy * by, thrust - cz * bz
        force = (R[0] * fx + R[1] * fy + R[2] * fz, R[3] * fx + R[4] * fy + R[5] * fz,
                 R[6] * fx + R[7] * fy + R[8] * fz)
        torque = (R[0] * tx + R[1] * ty + R[2] * tz, R[3] * tx + R[4] * ty + R[5] * tz,
                  R[6] * tx + R[7] * ty + R[8] * tz)
        c = self.client
        p.applyExternalForce(self.body, -1, force, position, p.WORLD_FRAME, physicsClientId=c)
        p.applyExternalTorque(self.body, -1, torque, p.WORLD_FRAME, physicsClientId=c)

    def tilt(self, orientation) -> float:
        """Angle between body z and world z (rad)."""
        return math.acos(max(-1.0, min(1.0, quat_to_matrix(orientation)[8])))

    @staticmethod
    def body_vector(orientation, v) -> np.ndarray:
        """World vector ``v`` expressed in the body frame."""
        R = np.array(quat_to_matrix(orientation)).reshape(3, 3)
        return R.T @ np.asarray(v, dtype=np.float64)
