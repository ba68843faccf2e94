"""MultiObstacleTracker's Kalman recursion against a textbook filter written out here, step by step.

A sign flip in the covariance update (``P + K H P``) still tracks a clean straight line well enough
for the accuracy tests, but its covariance grows at every update; these tests compare the state
and P of every track with an independent constant-velocity KF, and check that an update shrinks P.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.tracking.tracker import MultiObstacleTracker

DT, ACCEL, MEAS, INIT_SPEED = 0.1, 2.0, 0.05, 1.5


def textbook(detections):
    """One constant-velocity KF (x = [p, v]) over a list of 2-d detections, born at the first one."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = DT
    G = np.array([[DT**2 / 2, 0], [0, DT**2 / 2], [DT, 0], [0, DT]])
    Q = ACCEL**2 * G @ G.T
    H = np.hstack([np.eye(2), np.zeros((2, 2))])
    R = MEAS**2 * np.eye(2)
    x = np.array([*detections[0], 0.0, 0.0])
    P = np.diag([MEAS**2, MEAS**2, INIT_SPEED**2, INIT_SPEED**2])
    out = [(x.copy(), P.copy())]
    for z in detections[1:]:
        x, P = F @ x, F @ P @ F.T + Q
        S = H @ P @ H.T + R
        K = P @ H.T @ np.linalg.inv(S)
        x = x + K @ (np.asarray(z) - H @ x)
        P = (np.eye(4) - K @ H) @ P
        out.append((x.copy(), P.copy()))
    return out


def test_state_and_covariance_equal_the_textbook_filter():
    rng = np.random.default_rng(2)
    truth = np.array([1.0, -0.5]) + np.outer(np.arange(30) * DT, [0.4, 0.7])
    dets = truth + rng.normal(0.0, MEAS, truth.shape)
    t = MultiObstacleTracker(DT, accel_std=ACCEL, meas_std=MEAS, init_speed_std=INIT_SPEED)
    for k, (x_ref, P_ref) in enumerate(textbook(list(dets))):
        t.update(dets[k : k + 1])
        assert len(t.x) == 1
        np.testing.assert_allclose(t.x[0], x_ref, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.P[0], P_ref, rtol=1e-9, atol=1e-15)


def test_two_tracks_are_filtered_independently():
    rng = np.random.default_rng(4)
    a = np.array([-1.0, 0.0]) + np.outer(np.arange(15) * DT, [0.5, 0.0])
    b = np.array([1.5, 2.0]) + np.outer(np.arange(15) * DT, [0.0, -0.6])
    da, db = a + rng.normal(0, MEAS, a.shape), b + rng.normal(0, MEAS, b.shape)
    t = MultiObstacleTracker(DT, accel_std=ACCEL, meas_std=MEAS, init_speed_std=INIT_SPEED)
    for k in range(15):
        t.update(np.stack([db[k], da[k]]) if k % 2 else np.stack([da[k], db[k]]))  # detection order varies
    for track, dets in ((0, da), (1, db)):
        x_ref, P_ref = textbook(list(dets))[-1]
        np.testing.assert_allclose(t.x[track], x_ref, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.P[track], P_ref, rtol=1e-9, atol=1e-15)


def test_an_update_shrinks_the_covariance_and_a_miss_grows_it():
    t = MultiObstacleTracker(DT, accel_std=ACCEL, meas_std=MEAS, init_speed_std=INIT_SPEED)
    t.update([[0.0, 0.0]])
    prior = t.F @ t.P[0] @ t.F.T + t.Q
    t.update([[0.0, 0.0]])
    post = t.P[0]
    assert np.all(np.linalg.eigvalsh(prior - post) >= -1e-15)  # P+ <= P- (Loewner order)
    assert np.trace(post) < np.trace(prior)
    assert post[0, 0] < MEAS**2 and post[1, 1] < MEAS**2  # two fused looks beat one
    np.testing.assert_allclose(post, post.T, atol=0)
    assert np.all(np.linalg.eigvalsh(post) > 0)
    t.update(np.zeros((0, 2)))  # a missed frame: prediction only
    np.testing.assert_allclose(t.P[0], t.F @ post @ t.F.T + t.Q, rtol=1e-12)


def test_steady_state_position_variance_is_below_the_measurement_variance():
    t = MultiObstacleTracker(DT, accel_std=ACCEL, meas_std=MEAS, init_speed_std=INIT_SPEED)
    for k in range(200):
        t.update([[0.05 * k, 0.0]])
    P = t.P[0]
    assert P[0, 0] == pytest.approx(P[1, 1])
    assert 0.2 * MEAS**2 < P[0, 0] < MEAS**2
    assert P[2, 2] < INIT_SPEED**2 / 10  # the velocity has been learned
