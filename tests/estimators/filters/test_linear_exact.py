"""On a linear-Gaussian model the SRCKF and the EKF are exact: they equal the textbook Kalman filter."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from navzoo.estimators.filters import (
    cubature_points,
    ekf_measurement,
    ekf_update,
    srckf_measurement,
    srckf_update,
)

N, M, BATCH = 4, 3, 5


def _case(seed=0):
    rng = np.random.default_rng(seed)
    mean = rng.normal(size=(BATCH, N))
    G = rng.normal(size=(BATCH, N, 3 * N))
    S = np.linalg.cholesky(G @ np.swapaxes(G, -1, -2) / (3 * N) + 0.1 * np.eye(N))
    H = rng.normal(size=(M, N))
    S_R = np.linalg.cholesky(np.diag(rng.uniform(0.1, 1.0, M)) + 0.05)
    z = rng.normal(size=(BATCH, M)) * 2.0
    return mean, S, H, S_R, z


def _kalman(mean, S, H, S_R, z):
    """Covariance-form Kalman update, one case at a time, as the oracle."""
    out = []
    for x, L, zz in zip(mean, S, z):
        P = L @ L.T
        Szz = H @ P @ H.T + S_R @ S_R.T
        K = P @ H.T @ np.linalg.inv(Szz)
        out.append((x + K @ (zz - H @ x), (np.eye(N) - K @ H) @ P, multivariate_normal(H @ x, Szz).logpdf(zz)))
    return [np.array(v) for v in zip(*out)]


def test_cubature_points_have_the_mean_and_covariance_of_the_gaussian():
    mean, S, *_ = _case()
    X = cubature_points(mean, S)
    assert X.shape == (BATCH, 2 * N, N)
    np.testing.assert_allclose(X.mean(axis=1), mean, atol=1e-13)
    d = X - mean[:, None, :]
    np.testing.assert_allclose(np.einsum("bpi,bpj->bij", d, d) / (2 * N), S @ np.swapaxes(S, -1, -2), atol=1e-12)
    np.testing.assert_allclose(X[:, 0], mean + np.sqrt(N) * S[:, :, 0], atol=1e-14)
    np.testing.assert_allclose(X[:, N], mean - np.sqrt(N) * S[:, :, 0], atol=1e-14)


@pytest.mark.parametrize("kind", ["srckf", "ekf"])
def test_square_root_filters_equal_the_exact_kalman_filter_on_a_linear_model(kind):
    mean, S, H, S_R, z = _case()
    want_mean, want_P, want_ll = _kalman(mean, S, H, S_R, z)
    if kind == "srckf":
        pred = srckf_measurement(lambda X: X @ H.T, mean, S, S_R)
        got_mean, got_S, got_ll = srckf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev)
    else:
        pred = ekf_measurement(lambda x: x @ H.T, lambda x: np.broadcast_to(H, x.shape[:-1] + H.shape), mean, S, S_R)
        got_mean, got_S, got_ll = ekf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev)
    P = S @ np.swapaxes(S, -1, -2)
    np.testing.assert_allclose(pred.z_hat, mean @ H.T, atol=1e-12)
    np.testing.assert_allclose(pred.S_zz @ np.swapaxes(pred.S_zz, -1, -2), H @ P @ H.T + S_R @ S_R.T, atol=1e-10)
    np.testing.assert_allclose(pred.P_xz, P @ H.T, atol=1e-10)
    np.testing.assert_allclose(got_mean, want_mean, atol=1e-10)
    np.testing.assert_allclose(got_S @ np.swapaxes(got_S, -1, -2), want_P, atol=1e-10)
    np.testing.assert_allclose(got_ll, want_ll, atol=1e-10)
    assert np.all(np.triu(got_S, 1) == 0.0) and np.all(np.diagonal(got_S, axis1=-2, axis2=-1) >= 0.0)


def test_measurements_on_an_extra_leading_axis_share_one_gain_per_component():
    mean, S, H, S_R, z = _case(1)
    zs = np.stack([z, z + 1.0, z - 0.5])  # (3, BATCH, M): three measurements against each component
    pred = srckf_measurement(lambda X: X @ H.T, mean, S, S_R)
    got_mean, got_S, got_ll = srckf_update(mean, S, zs, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev)
    assert got_mean.shape == (3, BATCH, N) and got_ll.shape == (3, BATCH)
    assert got_S.shape == (BATCH, N, N)  # the posterior factor does not depend on z
    for k in range(3):
        want_mean, want_P, want_ll = _kalman(mean, S, H, S_R, zs[k])
        np.testing.assert_allclose(got_mean[k], want_mean, atol=1e-10)
        np.testing.assert_allclose(got_ll[k], want_ll, atol=1e-10)
        np.testing.assert_allclose(got_S @ np.swapaxes(got_S, -1, -2), want_P, atol=1e-10)


def test_a_zero_prior_factor_leaves_the_state_unchanged():
    mean, S, H, S_R, z = _case(2)
    S0 = np.zeros_like(S)  # a known state: rank-deficient factors are allowed
    pred = srckf_measurement(lambda X: X @ H.T, mean, S0, S_R)
    got_mean, got_S, got_ll = srckf_update(mean, S0, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev)
    np.testing.assert_allclose(got_mean, mean, atol=1e-14)
    assert np.all(got_S == 0.0)
    want = [multivariate_normal(H @ x, S_R @ S_R.T).logpdf(zz) for x, zz in zip(mean, z)]
    np.testing.assert_allclose(got_ll, want, atol=1e-10)


def test_the_update_does_not_modify_its_inputs():
    mean, S, H, S_R, z = _case(3)
    pred = srckf_measurement(lambda X: X @ H.T, mean, S, S_R, angle_dims=(1,))
    args = [mean, S, z, *pred[:3], S_R, pred.Z_dev]
    before = [a.copy() for a in args]
    srckf_update(*args, angle_dims=(1,), state_angle_dims=(0,))
    for a, b in zip(args, before):
        np.testing.assert_array_equal(a, b)


def test_srckf_equals_filterpy_kalman_filter_over_a_sequence():
    filterpy = pytest.importorskip("filterpy.kalman")
    mean, S, H, S_R, _ = _case(4)
    x, L = mean[0], S[0]
    kf = filterpy.KalmanFilter(dim_x=N, dim_z=M)
    kf.x, kf.P, kf.H, kf.R = x.copy(), L @ L.T, H, S_R @ S_R.T
    rng = np.random.default_rng(5)
    for _ in range(20):
        z = H @ rng.normal(size=N) + rng.normal(size=M)
        pred = srckf_measurement(lambda X: X @ H.T, x, L, S_R)
        x, L, ll = srckf_update(x, L, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev)
        kf.update(z)
        np.testing.assert_allclose(x, kf.x, atol=1e-10)
        np.testing.assert_allclose(L @ L.T, kf.P, atol=1e-10)
        np.testing.assert_allclose(ll, kf.log_likelihood, atol=1e-10)
