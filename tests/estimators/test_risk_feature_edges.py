"""Edges of the CP features and the box overlaps: clipping, empty inputs, strict thresholds, dtypes.

Hand-computed values; the numba kernel and the numpy reference must agree on each (the module
docstring promises the same floating-point values on both backends, whatever the input dtype).
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.risk import RiskParams, box_iou, box_overlap, collision_probability, risk_features

BACKENDS = ["numba", "numpy"]
P = RiskParams()


@pytest.mark.parametrize("backend", BACKENDS)
def test_features_are_scaled_then_clipped_to_the_unit_box(backend):
    # positions scale 3.5 m, velocities 3 m/s: far and fast obstacles saturate at +-1 on every column
    pos = np.array([[[-10.0, 7.0], [2.0, -1.0], [5.0, -8.0]]])
    vel = np.array([[[9.0, -12.0], [-1.5, 0.6], [-4.0, 30.0]]])
    feats, _, _ = risk_features(pos, vel, np.full((1, 3), 0.2), np.ones((1, 3), bool), 0.2, 3, P, backend=backend)
    cp = collision_probability(pos, vel, 0.2, 0.2, P)[0][0]
    order = np.argsort(-cp, kind="stable")
    expected = np.clip(np.concatenate([pos[0] / 3.5, vel[0] / 3.0], 1), -1.0, 1.0)[order]
    np.testing.assert_allclose(feats[0, :, :4], expected, rtol=1e-15)
    assert feats[0, :, :4].min() == -1.0 and feats[0, :, :4].max() == 1.0
    np.testing.assert_allclose(feats[0, :, 4], cp[order], rtol=1e-15)
    mid = int(np.flatnonzero(order == 1)[0])  # the obstacle inside the box keeps its scaled values
    np.testing.assert_allclose(feats[0, mid, :4], [2.0 / 3.5, -1.0 / 3.5, -0.5, 0.2], rtol=1e-15)


@pytest.mark.parametrize("backend", BACKENDS)
def test_no_obstacles_gives_zero_features(backend):
    for b in (1, 3):
        empty = np.zeros((b, 0, 2))
        feats, cp_max, danger = risk_features(empty, empty, np.zeros((b, 0)), np.zeros((b, 0), bool), 0.2, 4, P,
                                              backend=backend)
        assert feats.shape == (b, 4, 5) and not feats.any()
        assert cp_max.shape == (b,) and cp_max.dtype == np.float64 and not cp_max.any()
        assert danger.shape == (b,) and danger.dtype == np.bool_ and not danger.any()


@pytest.mark.parametrize("backend", BACKENDS)
def test_k_zero_gives_no_features_and_no_flags(backend):
    pos = np.array([[[0.6, 0.0], [1.0, 1.0]], [[3.0, 0.0], [0.0, 0.7]]])
    vel = np.zeros_like(pos)
    feats, cp_max, danger = risk_features(pos, vel, 0.2, np.ones((2, 2), bool), 0.2, 0, P, backend=backend)
    assert feats.shape == (2, 0, 5)
    assert cp_max.shape == (2,) and cp_max.dtype == np.float64 and not cp_max.any()
    assert danger.shape == (2,) and danger.dtype == np.bool_ and not danger.any()


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_single_obstacle_is_reported(backend):
    # 1.2 m ahead, radii 0.2 + 0.2: d = 0.8 m, still: P_t = 0, P_d = (2.5 - 0.8) / 2.4
    pos, vel = np.array([[[1.2, 0.0]]]), np.zeros((1, 1, 2))
    feats, cp_max, danger = risk_features(pos, vel, 0.2, np.ones((1, 1), bool), 0.2, 2, P, backend=backend)
    cp = 0.5 * (2.5 - 0.8) / 2.4
    np.testing.assert_allclose(feats[0, 0], [1.2 / 3.5, 0.0, 0.0, 0.0, cp], rtol=1e-12)
    assert not feats[0, 1].any()
    assert cp_max[0] == pytest.approx(cp, rel=1e-12) and not danger[0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_danger_needs_a_distance_strictly_below_the_safety_radius(backend):
    # |p| = 1, radius 0.25, robot 0.25: boundary distance exactly 0.5 m = d_s: not dangerous (Eq. 1: d < d_s)
    pos = np.array([[[1.0, 0.0]], [[0.0, -0.9375]]])
    vel = np.zeros_like(pos)
    _, _, danger = risk_features(pos, vel, 0.25, np.ones((2, 1), bool), 0.25, 1, P, backend=backend)
    assert collision_probability(pos, vel, 0.25, 0.25, P)[4][:, 0].tolist() == [0.5, 0.4375]
    assert danger.tolist() == [False, True]


@pytest.mark.parametrize("dtype", [np.float32, np.int64])
def test_backends_agree_for_float32_and_integer_inputs(dtype):
    rng = np.random.default_rng(1)
    pos = rng.uniform(-4, 4, (6, 5, 2)).astype(dtype)
    vel = rng.uniform(-3, 3, (6, 5, 2)).astype(dtype)
    pos[pos == 0] = 1  # integers: no obstacle at the robot's centre
    rad = np.full((6, 5), 0.2)
    valid = rng.random((6, 5)) > 0.2
    fast = risk_features(pos, vel, rad, valid, 0.2, 3, P, backend="numba")
    ref = risk_features(pos, vel, rad, valid, 0.2, 3, P, backend="numpy")
    as64 = risk_features(pos.astype(np.float64), vel.astype(np.float64), rad, valid, 0.2, 3, P, backend="numba")
    for a, r, c in zip(fast, ref, as64):
        np.testing.assert_array_equal(a, r)
        np.testing.assert_array_equal(a, c)
        assert a.dtype == r.dtype


def test_box_overlaps_of_asymmetric_boxes_hand_computed():
    # a = [1, 2] x [4, 7] (3 x 5, area 15), b = [2, 0] x [6, 3] (4 x 3, area 12): intersection [2, 4] x [2, 3] = 2
    a, b = [1.0, 2.0, 4.0, 7.0], [2.0, 0.0, 6.0, 3.0]
    assert box_iou(a, b) == pytest.approx(2.0 / 25.0, rel=1e-15)
    assert box_iou(b, a) == pytest.approx(2.0 / 25.0, rel=1e-15)
    assert box_overlap(a, b) == pytest.approx(2.0 / 15.0, rel=1e-15)
    assert box_overlap(b, a) == pytest.approx(2.0 / 12.0, rel=1e-15)
    # broadcasting: one box against several
    np.testing.assert_allclose(box_overlap(a, [b, a, [5.0, 5.0, 6.0, 6.0]]), [2.0 / 15.0, 1.0, 0.0], rtol=1e-15)


def test_box_overlaps_of_large_integer_boxes_do_not_overflow():
    # integer coordinates (e.g. a raster in micrometres) are computed in floating point: 2^32 squared overflows int64
    big = np.array([0, 0, 2**32, 2**32], dtype=np.int64)
    half = np.array([0, 0, 2**31, 2**32], dtype=np.int64)
    assert box_iou(big, big) == 1.0
    assert box_iou(big, half) == 0.5 and box_iou(half, big) == 0.5
    assert box_overlap(big, half) == 0.5 and box_overlap(half, big) == 1.0
