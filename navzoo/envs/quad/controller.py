"""Cascaded flight controller of the QuadDepthAvoid quadrotor.

velocity -> attitude -> body rates -> motor thrusts, the usual structure of PX4-style
multicopter control: the outer loop turns the commanded forward speed, climb rate and
altitude hold into a desired acceleration; the acceleration sets the desired tilt
(small-angle inversion in the yaw frame, tilt limited) and collective thrust; a P loop
on attitude sets desired body rates; a P loop on rates (with the gyroscopic term) sets
body torques; an X-configuration mixer turns thrust and torques into per-motor thrusts,
saturated to [0, f_max].

Written in plain Python floats on purpose: it runs at up to 240 Hz on 3-vectors, where
numpy's per-call overhead would cost more than the arithmetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navzoo.core.angles import wrap_angle_float
from navzoo.core.rotations import quat_to_euler, quat_to_matrix

__all__ = ["ControllerGains", "CascadedController", "mixer_matrix"]

GRAVITY = 9.81


@dataclass(frozen=True)
class ControllerGains:
    """Loop gains (1/s unless noted); tuned for the default 1 kg vehicle."""

    velocity_p: float = 2.5
    velocity_i: float = 0.6
    climb_p: float = 4.0
    climb_i: float = 1.0
    altitude_p: float = 1.5  # climb rate (m/s) per m of altitude error
    attitude_p: float = 8.0  # body rate (rad/s) per rad of attitude error
    yaw_p: float = 3.0
    rate_p: float = 25.0  # angular acceleration (rad/s^2) per rad/s of rate error
    max_rate: float = 4.0  # rad/s
    max_climb: float = 1.5  # m/s
    integral_limit: float = 2.0  # m/s^2


def mixer_matrix(arm_length: float, drag_torque_ratio: float) -> np.ndarray:
    """(4, 4) map from motor thrusts to (thrust, torque x, torque y, torque z), X layout.

    Motors 0-3 sit at 45, 135, 225, 315 deg; 0 and 2 spin counter-clockwise (their drag
    torque acts clockwise, -z), 1 and 3 clockwise.
    """
    a = arm_length / math.sqrt(2.0)
    pos = np.array([[a, a], [-a, a], [-a, -a], [a, -a]])
    spin = np.array([-1.0, 1.0, -1.0, 1.0])
    return np.stack([np.ones(4), pos[:, 1], -pos[:, 0], spin * drag_torque_ratio])


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


class CascadedController:
    """Tracks forward speed, yaw rate and climb rate (altitude hold at zero climb)."""

    def __init__(self, mass, inertia, arm_length, drag_torque_ratio, max_motor_thrust, max_tilt,
                 linear_drag=(0.0, 0.0, 0.0), gains: ControllerGains | None = None):
        self.mass = float(mass)
        self.inertia = tuple(float(v) for v in inertia)
        self.max_motor_thrust = float(max_motor_thrust)
        self.max_tilt = float(max_tilt)
        self.linear_drag = tuple(float(v) for v in linear_drag)
        self.gains = gains or ControllerGains()
        self._unmix = np.linalg.inv(mixer_matrix(arm_length, drag_torque_ratio)).tolist()
        self.reset(0.0, 0.0)

    def reset(self, altitude: float, yaw: float) -> None:
        """Hold ``altitude`` and ``yaw``; clears the integrators."""
        self.altitude_ref = float(altitude)
        self.yaw_ref = float(yaw)
        self.integral = [0.0, 0.0, 0.0]

    def get_state(self) -> tuple:
        return self.altitude_ref, self.yaw_ref, tuple(self.integral)

    def set_state(self, state: tuple) -> None:
        self.altitude_ref, self.yaw_ref, integral = state
        self.integral = list(integral)

    def update(self, dt, position, quaternion, velocity, omega_world, speed_cmd, yaw_rate_cmd, climb_cmd=0.0,
               altitude_bounds=(0.3, 4.0)) -> list[float]:
        """One controller tick: the state (world frame) in, four motor thrusts (N) out."""
        g = self.gains
        R = quat_to_matrix(quaternion)
        roll, pitch, yaw = quat_to_euler(quaternion)
        # references
        self.yaw_ref = wrap_angle_float(self.yaw_ref + yaw_rate_cmd * dt)
        self.altitude_ref = _clip(self.altitude_ref + climb_cmd * dt, *altitude_bounds)
        cy, sy = math.cos(self.yaw_ref), math.sin(self.yaw_ref)
        vx_des, vy_des = speed_cmd * cy, speed_cmd * sy
        vz_des = _clip(climb_cmd + g.altitude_p * (self.altitude_ref - position[2]), -g.max_climb, g.max_climb)
        # velocity loop (world frame) with drag feed-forward
        ev = (vx_des - velocity[0], vy_des - velocity[1], vz_des - velocity[2])
        lim = g.integral_limit
        integral = self.integral
        ki = (g.velocity_i, g.velocity_i, g.climb_i)
        for i in range(3):
            integral[i] = _clip(integral[i] + ki[i] * ev[i] * dt, -lim, lim)
        cd = self.linear_drag
        m = self.mass
        ax = g.velocity_p * ev[0] + integral[0] + cd[0] * vx_des / m
        ay = g.velocity_p * ev[1] + integral[1] + cd[1] * vy_des / m
        az = g.climb_p * ev[2] + integral[2] + cd[2] * vz_des / m
        # desired tilt in the yaw frame (pitch > 0 noses down and accelerates forward)
        cyaw, syaw = math.cos(yaw), math.sin(yaw)
        a_fwd = ax * cyaw + ay * syaw
        a_left = -ax * syaw + ay * cyaw
        lift = max(GRAVITY + az, 0.1 * GRAVITY)
        pitch_des = _clip(math.atan2(a_fwd, lift), -self.max_tilt, self.max_tilt)
        roll_des = _clip(-math.atan2(a_left * math.cos(pitch_des), lift), -self.max_tilt, self.max_tilt)
        thrust = m * lift / max(math.cos(roll) * math.cos(pitch), 0.3)
        # attitude -> body rates (small-angle: Euler-angle rates ~ body rates)
        p_des = _clip(g.attitude_p * (roll_des - roll), -g.max_rate, g.max_rate)
        q_des = _clip(g.attitude_p * (pitch_des - pitch), -g.max_rate, g.max_rate)
        r_des = _clip(yaw_rate_cmd + g.yaw_p * wrap_angle_float(self.yaw_ref - yaw), -g.max_rate, g.max_rate)
        # body rates from the world-frame angular velocity (omega_b = R^T omega_w)
        wx, wy, wz = omega_world
        p = R[0] * wx + R[3] * wy + R[6] * wz
        q = R[1] * wx + R[4] * wy + R[7] * wz
        r = R[2] * wx + R[5] * wy + R[8] * wz
        jx, jy, jz = self.inertia
        tx = jx * g.rate_p * (p_des - p) + (jz - jy) * q * r
        ty = jy * g.rate_p * (q_des - q) + (jx - jz) * p * r
        tz = jz * g.rate_p * (r_des - r) + (jy - jx) * p * q
        fmax = self.max_motor_thrust
        u = self._unmix
        return [_clip(row[0] * thrust + row[1] * tx + row[2] * ty + row[3] * tz, 0.0, fmax) for row in u]
