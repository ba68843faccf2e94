"""Range-bearing: the model and its Jacobians, SRCKF vs EKF, bearings across +-180 deg, long runs."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.filters import (
    ekf_measurement,
    ekf_update,
    range_bearing,
    range_bearing_jacobians,
    srckf_measurement,
    srckf_update,
)

BEARING = (1,)


def _srckf(pose, mean, S, S_R, z):
    """One SRCKF landmark update seen from ``pose``."""
    pred = srckf_measurement(lambda X: range_bearing(pose[..., None, :], X), mean, S, S_R, angle_dims=BEARING)
    post = srckf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev, angle_dims=BEARING)
    return pred, post


def _ekf(pose, mean, S, S_R, z):
    pred = ekf_measurement(lambda x: range_bearing(pose, x), lambda x: range_bearing_jacobians(pose, x)[0],
                           mean, S, S_R, angle_dims=BEARING)
    post = ekf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev, angle_dims=BEARING)
    return pred, post


def test_range_bearing_values_and_wrapping():
    pose = np.array([[1.0, 2.0, 0.0], [1.0, 2.0, np.pi / 2], [0.0, 0.0, 0.0], [0.0, 0.0, 3.0]])
    landmark = np.array([[4.0, 6.0], [1.0, 5.0], [-3.0, -1e-9], [-1.0, 0.1]])
    z = range_bearing(pose, landmark)
    np.testing.assert_allclose(z[:, 0], [5.0, 3.0, 3.0, np.hypot(1.0, 0.1)])
    np.testing.assert_allclose(z[:, 1], [np.arctan2(4.0, 3.0), 0.0, -np.pi + 1e-9 / 3, np.arctan2(0.1, -1.0) - 3.0],
                               atol=1e-12)
    assert np.all(z[:, 1] >= -np.pi) and np.all(z[:, 1] < np.pi)


def test_jacobians_match_central_differences():
    rng = np.random.default_rng(0)
    pose = np.concatenate([rng.normal(size=(6, 2)), rng.uniform(-np.pi, np.pi, (6, 1))], axis=1)
    landmark = pose[:, :2] + rng.uniform(2.0, 20.0, (6, 1)) * np.stack([np.cos(a := rng.uniform(-3, 3, 6)),
                                                                       np.sin(a)], axis=1)
    J_l, J_p = range_bearing_jacobians(pose, landmark)
    h = 1e-6
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        d = range_bearing(pose, landmark + e) - range_bearing(pose, landmark - e)
        d[:, 1] = (d[:, 1] + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(J_l[:, :, k], d / (2 * h), atol=1e-7)
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        d = range_bearing(pose + e, landmark) - range_bearing(pose - e, landmark)
        d[:, 1] = (d[:, 1] + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(J_p[:, :, k], d / (2 * h), atol=1e-7)
    with pytest.raises(ValueError, match="range 0"):
        range_bearing_jacobians(np.zeros(3), np.zeros(2))


def test_srckf_and_ekf_agree_to_first_order_for_tiny_covariances():
    pose = np.array([1.0, -2.0, 0.4])
    landmark = np.array([9.0, 4.0])
    gaps = []
    for eps in (1e-3, 1e-4):
        S = eps * np.array([[1.0, 0.0], [0.5, 0.8]])
        S_R = eps * np.diag([1.0, 0.1])
        zz = range_bearing(pose, landmark) + eps * np.array([0.7, -0.05])
        (pc, (mc, Sc, lc)), (pe, (me, Se, le)) = _srckf(pose, landmark, S, S_R, zz), _ekf(pose, landmark, S, S_R, zz)
        scale = np.abs(pe.S_zz).max()
        gap = max(np.abs(pc.z_hat - pe.z_hat).max() / eps, np.abs(pc.S_zz - pe.S_zz).max() / scale,
                  np.abs(pc.P_xz - pe.P_xz).max() / np.abs(pe.P_xz).max(), np.abs(mc - me).max() / eps,
                  np.abs(Sc - Se).max() / eps, abs(lc - le))
        gaps.append(gap)
    assert gaps[0] < 1e-3 and gaps[1] < 1e-4  # relative gaps of order eps / range
    assert gaps[1] < 0.2 * gaps[0]  # and they shrink with eps: the two agree to first order


@pytest.mark.parametrize("kind", ["srckf", "ekf"])
def test_a_bearing_near_180_deg_gives_the_rotated_result_of_one_near_0_deg(kind):
    run = _srckf if kind == "srckf" else _ekf
    pose = np.array([0.0, 0.0, 0.0])
    mean = np.array([10.0, 0.2])
    S = np.array([[0.5, 0.0], [0.2, 1.5]])  # the cubature points straddle bearing 0 (and, rotated, +-180 deg)
    S_R = np.diag([0.3, np.deg2rad(2.0)])
    z = np.array([10.2, -0.05])
    pred0, (m0, S0, l0) = run(pose, mean, S, S_R, z)
    # the landmark rotated by 180 deg about the sensor: bearings near +-180 deg
    z_pi = np.array([z[0], z[1] + np.pi])
    pred1, (m1, S1, l1) = run(pose, -mean, S, S_R, z_pi)  # the rotated Gaussian: -S S^T -S^T = S S^T
    np.testing.assert_allclose(pred1.z_hat[0], pred0.z_hat[0], atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (pred1.z_hat[1] - pred0.z_hat[1] - np.pi))), 0.0, atol=1e-12)
    np.testing.assert_allclose(pred1.S_zz, pred0.S_zz, atol=1e-12)
    np.testing.assert_allclose(pred1.P_xz, -pred0.P_xz, atol=1e-12)
    np.testing.assert_allclose(m1, -m0, atol=1e-12)
    np.testing.assert_allclose(S1 @ S1.T, S0 @ S0.T, atol=1e-12)
    np.testing.assert_allclose(l1, l0, atol=1e-12)
    assert abs(abs(pred1.z_hat[1]) - np.pi) < 0.1  # the case really sits at the cut


def test_ten_thousand_updates_with_tiny_noise_keep_valid_factors():
    # 1e4 updates: 3 landmarks filtered side by side (one batch), 3334 sequential steps each
    rng = np.random.default_rng(7)
    poses = np.array([[0.0, 0.0, 0.0], [5.0, 5.0, 2.0], [-3.0, 1.0, -1.0]])
    truth = np.array([[10.0, 3.0], [-2.0, 12.0], [-20.0, 0.5]])  # the last one near bearing 180 deg
    S_R = np.diag([1e-6, 1e-8])
    zs = range_bearing(poses, truth) + rng.normal(size=(3334, 3, 2)) * np.diag(S_R)
    mean = truth + 1.0
    S = np.broadcast_to(np.eye(2) * 2.0, (3, 2, 2)).copy()
    px, py, pth = (poses[:, None, k] for k in range(3))

    def h(X):  # range_bearing without its input checks: this loop is about the filter
        dx, dy = X[..., 0] - px, X[..., 1] - py
        return np.stack([np.hypot(dx, dy), np.arctan2(dy, dx) - pth], axis=-1)

    for z in zs:  # each call checks its S: an invalid factor would raise ValueError on the next step
        pred = srckf_measurement(h, mean, S, S_R, angle_dims=BEARING)
        mean, S, ll = srckf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev, angle_dims=BEARING)
    assert np.all(np.isfinite(ll))
    assert np.all(np.isfinite(S)) and np.all(np.triu(S, 1) == 0.0)
    assert np.all(np.diagonal(S, axis1=-2, axis2=-1) > 0.0)
    assert np.all(np.linalg.eigvalsh(S @ np.swapaxes(S, -1, -2)) > 0.0)
    np.testing.assert_allclose(mean, truth, atol=1e-6)
