"""The 360 deg planar laser: beam layout, noisy scans and sector pooling.

Beam k of n points at ``-pi + (k + 0.5) 2 pi / n`` in the robot frame (counter-clockwise
from behind the robot, so the robot's front lies between beams n/2 - 1 and n/2). A beam
that hits something within range reads the true range plus N(0, sigma^2) noise, clipped to
[0, range]; a beam that hits nothing reads exactly the maximum range.
"""

from __future__ import annotations

import numpy as np

from navzoo.core.raycast import cast_rays

__all__ = ["beam_offsets", "noisy_scan", "pool_sectors"]


def beam_offsets(n_beams: int) -> np.ndarray:
    """Beam angles (n,) in the robot frame."""
    return -np.pi + (np.arange(n_beams) + 0.5) * (2.0 * np.pi / n_beams)


def noisy_scan(pos, theta, offsets, discs, segments, noise, cfg) -> np.ndarray:
    """Ranges (B, n) from robot poses; ``noise`` is a (B, n) standard-normal block."""
    ranges = cast_rays(pos, theta, offsets, discs, segments, cfg.laser_range, cfg.backend)
    if cfg.laser_noise > 0:
        noisy = np.minimum(np.maximum(ranges + cfg.laser_noise * noise, 0.0), cfg.laser_range)
        ranges = np.where(ranges < cfg.laser_range, noisy, ranges)
    return ranges


def pool_sectors(ranges, num_sectors: int) -> np.ndarray:
    """Min-pool (B, n) ranges into (B, num_sectors) contiguous sectors."""
    b, n = ranges.shape
    per = ranges.reshape(b, num_sectors, n // num_sectors)
    # an explicit fold over the few beams per sector is ~10x faster than .min(-1) here
    return np.minimum.reduce([per[..., k] for k in range(per.shape[2])]) if per.shape[2] > 1 else per[..., 0].copy()
