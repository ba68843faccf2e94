"""The flight of GravityFromImage-v0's ``mode="flight"``: a square route flown by a multirotor.

The paper flies a square route at constant altitude (docs/papers/attitude.md, "Reported
results"). We plan it kinematically and derive everything else from the motion so the
sensors are consistent with each other:

1. Path: a square of side ``route_blocks * block_pitch`` on the town's street centre
   lines, corners rounded with ``corner_radius``; on the straights the vehicle weaves
   (lateral sine of ``weave_amplitude`` and ``weave_wavelength``) so that it keeps
   accelerating, as a pilot flying a survey route does.
2. Speed: cruise speed limited in the corners to keep the lateral acceleration under
   ``LATERAL_ACCEL`` and ramped with ``LONG_ACCEL`` (a forward-backward pass over the
   path), then the positions are smoothed in time (Gaussian, ``SMOOTHING`` s) so the
   acceleration, and with it the attitude, is continuous.
3. Attitude follows the acceleration: a multirotor points its thrust along
   ``a - g + drag * v`` (linear drag per unit mass), yaw follows the velocity heading;
   a gust disturbance (Ornstein-Uhlenbeck roll/pitch, ``gust_tilt_deg``) is added in the
   body frame.
4. Sensors' truth: body rates from consecutive rotations (``omega_k = log(R_k^T R_{k+1})
   / dt``, so integrating them reproduces the attitude exactly), and the specific force
   ``f = R^T (a - g)`` (spec: the accelerometer must read the motion's specific force,
   not gravity, or Gyro+Acc would be trivially good).

Everything is vectorised over the whole flight and computed once per episode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import lfilter
from scipy.spatial.transform import Rotation

from navzoo.core.rotations import attitude_from_gravity
from navzoo.envs.gravity.config import GravityConfig

__all__ = ["Flight", "plan_flight", "square_route"]

GRAVITY = 9.81
LATERAL_ACCEL = 3.0  # m/s^2 in the corners
LONG_ACCEL = 1.5  # m/s^2 speeding up and slowing down
SMOOTHING = 0.3  # s, Gaussian smoothing of the planned positions


@dataclass
class Flight:
    """Ground truth of one flight sampled at the IMU rate (N samples, dt apart)."""

    dt: float
    position: np.ndarray  # (N, 3) world
    velocity: np.ndarray  # (N, 3) world
    acceleration: np.ndarray  # (N, 3) world
    rotation: np.ndarray  # (N, 3, 3) body to world
    omega: np.ndarray  # (N, 3) body rates applying from sample k to k + 1 (rad/s)
    specific_force: np.ndarray  # (N, 3) body frame, R^T (a - g) (m/s^2)
    roll: np.ndarray  # (N,) rad
    pitch: np.ndarray  # (N,) rad
    gravity: np.ndarray  # (N, 3) body-frame down unit vector (the label)

    def __len__(self) -> int:
        return len(self.roll)


def square_route(origin: float, side: float, corner_radius: float, ds: float = 0.05) -> np.ndarray:
    """(M, 2) points every ~``ds`` m along a closed square with rounded corners, counter-clockwise."""
    r = corner_radius
    pieces = []
    corners = [(origin + side - r, origin + r, -np.pi / 2), (origin + side - r, origin + side - r, 0.0),
               (origin + r, origin + side - r, np.pi / 2), (origin + r, origin + r, np.pi)]
    starts = [(origin + r, origin), (origin + side, origin + r), (origin + side - r, origin + side),
              (origin, origin + side - r)]
    for (sx, sy), (cx, cy, a0) in zip(starts, corners):
        ex, ey = cx + r * np.cos(a0), cy + r * np.sin(a0)
        n = max(int(np.hypot(ex - sx, ey - sy) / ds), 1)
        t = np.arange(n) / n
        pieces.append(np.c_[sx + (ex - sx) * t, sy + (ey - sy) * t])
        m = max(int(r * np.pi / 2 / ds), 1)
        a = a0 + np.arange(m) / m * np.pi / 2
        pieces.append(np.c_[cx + r * np.cos(a), cy + r * np.sin(a)])
    return np.concatenate(pieces)


def _speed_profile(path: np.ndarray, cruise: float, closed_laps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arc length, speed and points along ``closed_laps`` laps of a closed path, starting and ending at rest."""
    pts = np.concatenate([path] * closed_laps + [path[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    heading = np.unwrap(np.arctan2(np.diff(pts[:, 1]), np.diff(pts[:, 0])))
    curvature = np.abs(np.gradient(np.r_[heading, heading[-1]], s))
    v = np.minimum(cruise, np.sqrt(LATERAL_ACCEL / np.maximum(curvature, 1e-9)))
    v[0] = 0.0
    for k in range(1, len(v)):  # speeding up
        v[k] = min(v[k], np.sqrt(v[k - 1] ** 2 + 2 * LONG_ACCEL * seg[k - 1]))
    for k in range(len(v) - 2, -1, -1):  # slowing down ahead of corners
        v[k] = min(v[k], np.sqrt(v[k + 1] ** 2 + 2 * LONG_ACCEL * seg[k]))
    return s, np.maximum(v, 0.05), pts


def _straightness(pts: np.ndarray, s: np.ndarray, corner_radius: float) -> np.ndarray:
    """1 on the straights, 0 in the corners, ramped over one corner radius (weaving stays off the corners)."""
    heading = np.unwrap(np.arctan2(np.diff(pts[:, 1]), np.diff(pts[:, 0])))
    curving = np.abs(np.gradient(np.r_[heading, heading[-1]], s)) > 0.5 / corner_radius
    ds = max(float(np.median(np.diff(s))), 1e-6)
    window = max(int(corner_radius / ds), 1)
    near_corner = np.convolve(curving.astype(float), np.ones(2 * window + 1), mode="same") > 0
    return gaussian_filter1d((~near_corner).astype(float), window / 2.0, mode="nearest")


def _ou(rng: np.random.Generator, n: int, dt: float, sigma: float, tau: float) -> np.ndarray:
    """(n, 2) stationary Ornstein-Uhlenbeck samples with std ``sigma`` and correlation time ``tau``."""
    a = np.exp(-dt / tau)
    w = rng.normal(0.0, sigma * np.sqrt(1 - a * a), (n, 2))
    w[0] = rng.normal(0.0, sigma, 2)
    # x_k = a x_{k-1} + w_k as a linear filter
    return lfilter([1.0], [1.0, -a], w, axis=0)


def plan_flight(config: GravityConfig, rng: np.random.Generator, origin: float) -> Flight:
    """The ground truth of one flight around the square route starting at (origin, origin)."""
    dt = 1.0 / config.imu_rate
    n = config.flight_steps
    side = config.route_blocks * config.block_pitch
    path = square_route(origin, side, config.corner_radius)
    perimeter = float(np.sum(np.linalg.norm(np.diff(np.r_[path, path[:1]], axis=0), axis=1)))
    laps = int(np.ceil(config.cruise_speed * config.flight_duration / perimeter)) + 1
    s, v, pts = _speed_profile(path, config.cruise_speed, laps)
    t_path = np.r_[0.0, np.cumsum(np.diff(s) / (0.5 * (v[1:] + v[:-1])))]
    # samples planned beyond each end and trimmed: the smoothing and the finite differences
    # would otherwise see a vehicle that stops dead at the end of the flight
    pad = int(np.ceil(4.0 * SMOOTHING / dt)) + 2
    t = (np.arange(n + 2 * pad) - pad) * dt
    xy = np.c_[np.interp(t, t_path, pts[:, 0]), np.interp(t, t_path, pts[:, 1])]
    if config.weave_amplitude > 0:  # slalom on the straights: lateral offset along the path normal
        s_t = np.interp(t, t_path, s)
        normal = np.c_[-np.gradient(xy[:, 1]), np.gradient(xy[:, 0])]
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
        straight = np.interp(s_t, s, _straightness(pts, s, config.corner_radius))
        offset = config.weave_amplitude * np.sin(2 * np.pi * s_t / config.weave_wavelength) * straight
        xy = xy + normal * offset[:, None]
    xy = gaussian_filter1d(xy, SMOOTHING / dt, axis=0, mode="nearest")
    pos = np.c_[xy, np.full(len(t), config.flight_altitude)]
    vel = np.gradient(pos, dt, axis=0)
    acc = np.gradient(vel, dt, axis=0)
    pos, vel, acc = pos[pad:-pad], vel[pad:-pad], acc[pad:-pad]
    g_w = np.array([0.0, 0.0, -GRAVITY])
    thrust = acc - g_w + config.drag * vel
    z_b = thrust / np.linalg.norm(thrust, axis=1, keepdims=True)
    speed = np.linalg.norm(vel[:, :2], axis=1)
    yaw = np.arctan2(vel[:, 1], vel[:, 0])
    first = np.argmax(speed > 0.2) if np.any(speed > 0.2) else 0
    yaw[speed < 0.2] = yaw[first]  # hovering: keep the heading the vehicle will leave with
    yaw = np.unwrap(yaw)
    x_c = np.c_[np.cos(yaw), np.sin(yaw), np.zeros(n)]
    y_b = np.cross(z_b, x_c)
    y_b /= np.linalg.norm(y_b, axis=1, keepdims=True)
    x_b = np.cross(y_b, z_b)
    R = np.stack([x_b, y_b, z_b], axis=2)
    if config.gust_tilt_deg > 0:
        gust = _ou(rng, n, dt, np.radians(config.gust_tilt_deg), config.gust_time)
        R = R @ Rotation.from_euler("YX", gust[:, ::-1]).as_matrix()  # body-frame pitch then roll disturbance
    rot = Rotation.from_matrix(R)
    omega = np.zeros((n, 3))
    omega[:-1] = (rot[:-1].inv() * rot[1:]).as_rotvec() / dt
    omega[-1] = omega[-2] if n > 1 else 0.0
    f_body = np.einsum("nji,nj->ni", R, acc - g_w)
    gravity = R[:, 2, :] * -1.0  # R^T (0, 0, -1) is minus the third row of R
    roll, pitch = attitude_from_gravity(gravity)
    return Flight(dt=dt, position=pos, velocity=vel, acceleration=acc, rotation=R, omega=omega,
                  specific_force=f_body, roll=roll, pitch=pitch, gravity=gravity)
