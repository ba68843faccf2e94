"""Clustering thresholds hit exactly: the break-point gap, the range limit and max_extent are strict (>, <)."""

from __future__ import annotations

import numpy as np

from navzoo.estimators.tracking.clustering import cluster_scan, cluster_scan_numpy

N = 90
ANGLES = np.arange(N) * 2 * np.pi / N


def both(ranges, **kw):
    return cluster_scan(ranges, ANGLES, 3.5, **kw), cluster_scan_numpy(ranges, ANGLES, 3.5, **kw)


def test_a_jump_equal_to_the_gap_does_not_break_a_cluster():
    ranges = np.full(N, 3.5)
    ranges[20:23] = [1.0, 1.3, 1.3]
    x, y = ranges * np.cos(ANGLES), ranges * np.sin(ANGLES)
    dx, dy = x[21] - x[20], y[21] - y[20]
    jump = float(np.sqrt(dx**2 + dy**2))  # the break-point distance between beams 20 and 21, as computed there
    for c in both(ranges, gap=jump, gap_factor=1e-9):
        assert c.sizes.tolist() == [3]
    for c in both(ranges, gap=np.nextafter(jump, 0.0), gap_factor=1e-9):
        assert sorted(c.sizes.tolist()) == [2]  # beam 20 alone is below min_points


def test_returns_at_the_range_limit_are_no_returns():
    ranges = np.full(N, 3.5)
    ranges[40:44] = 3.5 * (1.0 - 1e-6)
    for c in both(ranges):
        assert len(c.sizes) == 0
    ranges[40:44] = np.nextafter(3.5 * (1.0 - 1e-6), 0.0)
    for c in both(ranges):
        assert c.sizes.tolist() == [4]


def test_a_spread_equal_to_max_extent_is_not_static():
    ranges = np.full(N, 3.5)
    ranges[10:13] = 1.0
    spread = cluster_scan_numpy(ranges, ANGLES, 3.5).radii[0]  # 3 returns: the radius is the spread
    for c in both(ranges, max_extent=float(spread)):
        assert c.static.tolist() == [False]
    for c in both(ranges, max_extent=float(np.nextafter(spread, 0.0))):
        assert c.static.tolist() == [True]
