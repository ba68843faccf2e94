"""The laser obstacle tracker: scan -> clusters -> world-frame detections -> Kalman tracks.

``step(ranges, pose)`` clusters the scan (``clustering.cluster_scan``), drops static
structure, moves cluster centres into the world frame with the robot pose (odometry) so
that the robot's own motion does not look like obstacle motion, and updates the
``MultiObstacleTracker``. Its output (world frame) is turned into robot-frame relative
states by ``tracker.relative_states``.
"""

from __future__ import annotations

import numpy as np

from navzoo.estimators.tracking.clustering import cluster_scan
from navzoo.estimators.tracking.tracker import MultiObstacleTracker, TrackSet, to_world

__all__ = ["LaserObstacleTracker"]


class LaserObstacleTracker:
    """Track small moving obstacles from successive laser scans."""

    def __init__(self, beam_angles, max_range: float, dt: float, max_extent: float = 0.9, gap: float = 0.15,
                 gap_factor: float = 3.0, min_points: int = 2, **tracker_kwargs):
        """Clustering keywords as ``cluster_scan``; the rest (gate, noise levels, hits, misses) go to
        ``MultiObstacleTracker``. All reach it from a wrapper as ``perception_kwargs``."""
        self.beam_angles = np.asarray(beam_angles, dtype=np.float64)
        self.max_range, self.max_extent, self.gap = float(max_range), float(max_extent), float(gap)
        self.gap_factor, self.min_points = float(gap_factor), int(min_points)
        self.tracker = MultiObstacleTracker(dt, **tracker_kwargs)

    def reset(self) -> None:
        """Forget every track (call at episode start)."""
        self.tracker.reset()

    def step(self, ranges, pose) -> TrackSet:
        """Update with one scan taken at robot pose (x, y, theta); returns confirmed tracks."""
        clusters = cluster_scan(ranges, self.beam_angles, self.max_range, gap=self.gap, gap_factor=self.gap_factor,
                                min_points=self.min_points, max_extent=self.max_extent).movable
        return self.tracker.update(to_world(clusters.centres, pose), clusters.radii)
