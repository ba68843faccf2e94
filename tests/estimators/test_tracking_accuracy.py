"""Laser-tracker accuracy with bounds at ~1.5-2x the errors measured on these fixed seeds.

The older bounds (tests/estimators/test_tracking.py, tests/experiments/test_tracker_accuracy.py)
allow 6-40x the measured errors, so a tracker several times worse still passes them. Everything
here is deterministic (fixed seeds); the measured values are in the comments. If a deliberate
change of the tracker moves them, re-measure and keep the same margin rather than widening it.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.tracking.laser_tracker import LaserObstacleTracker

from ..zoo_helpers import load_script
from .test_tracking import OFFSETS, run, scan

DT = 0.1


def straight_line_errors(seed):
    """(velocity error, position error) after 4 s of a disc moving at (0.6, -0.3) m/s, 1 cm range noise."""
    v = np.array([0.6, -0.3])
    traj = [[[*(np.array([1.0, 1.0]) + v * DT * k), 0.3]] for k in range(40)]
    rng = np.random.default_rng(seed)
    tracker = LaserObstacleTracker(OFFSETS, 3.5, DT)
    for discs in traj:
        tracks = tracker.step(scan(discs, walls=False, noise=0.01, rng=rng), (0.0, 0.0, 0.0))
    assert len(tracks.ids) == 1
    return np.linalg.norm(tracks.velocities[0] - v), np.linalg.norm(tracks.positions[0] - traj[-1][0][:2])


def test_straight_line_errors_over_ten_noise_seeds():
    err = np.array([straight_line_errors(s) for s in range(10)])
    # measured: velocity mean 0.056 m/s (max 0.120, seed 1), position mean 0.0138 m (max 0.033, seed 7)
    assert err[:, 0].mean() < 0.085 and err[:, 0].max() < 0.18
    assert err[:, 1].mean() < 0.021 and err[:, 1].max() < 0.05


@pytest.mark.parametrize("lane_gap, radius", [(0.9, 0.25), (0.5, 0.15)])
def test_noise_free_crossing_is_tracked_almost_exactly(lane_gap, radius):
    a0, va = np.array([-1.5, 1.0]), np.array([1.0, 0.0])
    b0, vb = np.array([1.5, 1.0 + lane_gap]), np.array([-1.0, 0.0])
    traj = [[[*(a0 + va * DT * k), radius], [*(b0 + vb * DT * k), radius]] for k in range(30)]
    last = run(LaserObstacleTracker(OFFSETS, 3.5, DT), traj, drop=(12,))[-1]
    assert len(last.ids) == 2
    ia = int(np.argmin(last.positions[:, 1]))
    for i, p, v in ((ia, traj[-1][0][:2], va), (1 - ia, traj[-1][1][:2], vb)):
        # measured: velocity errors <= 8.7e-4 m/s, position errors <= 1.3e-4 m (the 0.5 m lane's b)
        assert np.linalg.norm(last.velocities[i] - v) < 2e-3
        assert np.linalg.norm(last.positions[i] - np.asarray(p)) < 3e-4


# measured on DynamicObstacleNav-v0 defaults, 1 episode of 120 random-action steps per seed:
#   seed  tracks  false_share  recall  pos_median  vel_median  vel_p90
#   0     416     0.0072       1.0     0.0124      0.0489      0.163
#   1     314     0.242        1.0     0.0098      0.0464      0.122
#   2     457     0.0503       0.925   0.0148      0.0549      0.270
MEASURED = {0: (0.0124, 0.0489, 0.163), 1: (0.0098, 0.0464, 0.122), 2: (0.0148, 0.0549, 0.270)}


@pytest.mark.parametrize("seed", sorted(MEASURED))
def test_env_tracking_errors_per_seed(seed):
    ta = load_script("experiments/nav_risk/tracker_accuracy.py")
    m = ta.measure(episodes=1, steps=120, seed=seed, progress=False)
    pos, vel, p90 = MEASURED[seed]
    assert m["position_error_median"] < 1.6 * pos
    assert m["velocity_error_median"] < 1.6 * vel
    assert m["velocity_error_p90"] < 1.6 * p90
    assert m["recall"] > 0.9
    assert m["false_share"] < 0.3
    assert m["tracks"] > 250
