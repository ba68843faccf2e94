"""Multi-channel spinning LiDAR of GravityFromImage-v0's flight mode (pybullet ray casts).

Spec/attitude.md: 32 channels over +10 / -30 deg elevation. The sensor sits at the body
origin and is fixed to the body, so a rolled or pitched vehicle sees tilted walls; the
points come back in the body frame, which is what DGSphere consumes. A ray that hits
nothing within ``lidar_range`` returns the zero vector (``hits`` marks the returns).
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from navzoo.envs.gravity.config import GravityConfig

__all__ = ["lidar_directions", "lidar_scan"]

_BATCH = 16384  # pybullet's limit on rays per rayTestBatch call


def lidar_directions(config: GravityConfig) -> np.ndarray:
    """(channels * azimuths, 3) unit ray directions in the body frame, channel-major."""
    lo, hi = np.radians(config.lidar_vertical_fov)
    elevation = np.linspace(lo, hi, config.lidar_channels) if config.lidar_channels > 1 else np.array([lo])
    azimuth = np.radians(np.arange(0.0, 360.0, config.lidar_azimuth_step))[: config.lidar_rays // len(elevation)]
    el, az = np.meshgrid(elevation, azimuth, indexing="ij")
    return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)


def lidar_scan(client: int, position, rotation: np.ndarray, directions: np.ndarray, max_range: float,
               noise: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame points (N, 3) float32 (zero where no return) and the hit mask (N,) of one sweep."""
    origin = np.asarray(position, dtype=float)
    ends = origin + (directions @ rotation.T) * max_range
    starts = np.broadcast_to(origin, ends.shape)
    fractions = np.ones(len(directions))
    for i in range(0, len(directions), _BATCH):
        results = p.rayTestBatch(starts[i:i + _BATCH].tolist(), ends[i:i + _BATCH].tolist(), numThreads=1,
                                 physicsClientId=client)
        fractions[i:i + _BATCH] = [r[2] if r[0] >= 0 else 1.0 for r in results]
    hits = fractions < 1.0
    ranges = fractions * max_range
    if noise > 0:
        ranges = ranges + rng.normal(0.0, noise, len(ranges))
    points = directions * ranges[:, None]
    points[~hits] = 0.0
    return points.astype(np.float32), hits
