"""Laser clustering, Hungarian association and constant-velocity Kalman tracks (no gym import)."""

from navzoo.estimators.tracking.clustering import ScanClusters, cluster_scan
from navzoo.estimators.tracking.laser_tracker import LaserObstacleTracker
from navzoo.estimators.tracking.tracker import MultiObstacleTracker, TrackSet, relative_states, to_world

__all__ = ["ScanClusters", "cluster_scan", "LaserObstacleTracker", "MultiObstacleTracker", "TrackSet",
           "relative_states", "to_world"]
