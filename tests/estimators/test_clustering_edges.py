"""Laser clustering edges: empty scans, missing beams, single returns and near clusters, on both backends."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.tracking.clustering import cluster_scan, cluster_scan_numpy

N = 180
ANGLES = np.arange(N) * 2 * np.pi / N
MAX = 3.5


def both(ranges, **kw):
    return cluster_scan(ranges, ANGLES, MAX, **kw), cluster_scan_numpy(ranges, ANGLES, MAX, **kw)


def assert_same(a, b):
    np.testing.assert_array_equal(a.sizes, b.sizes)
    np.testing.assert_array_equal(a.static, b.static)
    np.testing.assert_allclose(a.centres, b.centres, atol=1e-9)
    np.testing.assert_allclose(a.radii, b.radii, atol=1e-9)


@pytest.mark.parametrize("ranges", [np.full(N, MAX), np.where(np.arange(N) == 7, 1.0, MAX)])
def test_no_cluster_has_empty_arrays_of_the_documented_shapes(ranges):
    for c in both(ranges):  # no return at all; one return below min_points = 2
        assert c.centres.shape == (0, 2) and c.radii.shape == (0,)
        assert c.sizes.shape == (0,) and c.sizes.dtype.kind == "i"
        assert c.static.shape == (0,) and c.static.dtype == np.bool_
        assert c.movable.centres.shape == (0, 2)


def test_a_beam_without_return_splits_a_cluster():
    # returns near the maximum range on beams 10-12 and 14-16: beam 13 returned nothing, so two clusters,
    # although the points on both sides are closer than the adaptive gap
    ranges = np.full(N, MAX)
    ranges[[10, 11, 12, 14, 15, 16]] = 3.45
    for c in both(ranges):
        assert c.sizes.tolist() == [3, 3]
        np.testing.assert_allclose(np.degrees(np.arctan2(c.centres[:, 1], c.centres[:, 0])), [22.0, 30.0],
                                   atol=0.5)
    ranges[13] = 3.45  # with the return: one cluster of 7
    for c in both(ranges):
        assert c.sizes.tolist() == [7]


def test_single_returns_and_near_small_clusters_agree_with_the_compiled_kernel():
    rng = np.random.default_rng(5)
    for _ in range(10):
        ranges = np.full(N, MAX)
        for start in rng.choice(np.arange(0, N - 6, 6), 12, replace=False):
            size = int(rng.integers(1, 5))  # 1 to 4 returns: below the circle fit's 4, or just at it
            ranges[start:start + size] = rng.uniform(0.3, 1.2) + rng.normal(0, 0.005, size)
        for min_points in (1, 2):
            a, b = both(ranges, min_points=min_points)
            assert_same(a, b)
            assert (a.sizes == 1).any() == (min_points == 1)
    # a single return: its centre is the return pushed away by zero spread, i.e. the return itself
    ranges = np.full(N, MAX)
    ranges[40] = 0.7
    for c in both(ranges, min_points=1):
        np.testing.assert_allclose(c.centres, [[0.7 * np.cos(ANGLES[40]), 0.7 * np.sin(ANGLES[40])]], atol=1e-12)
        assert c.radii.tolist() == [0.0] and c.sizes.tolist() == [1]


def test_fallback_centre_is_pushed_away_by_the_spread_for_near_clusters():
    # three returns at 0.5 m (fewer than 4: no circle fit): centre = mean + spread * mean / |mean|
    ranges = np.full(N, MAX)
    ranges[[0, 1, 2]] = 0.5
    pts = 0.5 * np.stack([np.cos(ANGLES[:3]), np.sin(ANGLES[:3])], 1)
    mean = pts.mean(0)
    spread = np.sqrt(((pts - mean) ** 2).sum(1)).max()
    for c in both(ranges):
        np.testing.assert_allclose(c.centres, [mean + spread * mean / np.linalg.norm(mean)], atol=1e-12)
        np.testing.assert_allclose(c.radii, [spread], atol=1e-12)
