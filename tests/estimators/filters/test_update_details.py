"""Details of the shared square-root update: which components are wrapped (only the listed
measurement and state angles, at +-pi), the result against the full-covariance Kalman
formulas, and broadcasting when exactly one argument carries a batch axis."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core.angles import wrap_angle
from navzoo.estimators.filters import ekf_measurement, ekf_update, sqrt_kalman_update

H = np.array([[1.0, 0.0, 0.0], [0.0, 0.5, 1.0]])
S = np.array([[0.6, 0.0, 0.0], [0.2, 0.5, 0.0], [-0.1, 0.3, 0.4]])
S_R = np.array([[0.3, 0.0], [0.05, 0.2]])


def _linear_pred(mean, angle_dims=()):
    return ekf_measurement(lambda x: x @ H.T, lambda x: H, mean, S, S_R, angle_dims=angle_dims)


def _full_update(mean, z, z_hat, angle_dims, state_angle_dims):
    P, R = S @ S.T, S_R @ S_R.T
    Pzz = H @ P @ H.T + R
    K = P @ H.T @ np.linalg.inv(Pzz)
    nu = z - z_hat
    nu[list(angle_dims)] = wrap_angle(nu[list(angle_dims)])
    x = mean + K @ nu
    x[list(state_angle_dims)] = wrap_angle(x[list(state_angle_dims)])
    IKH = np.eye(3) - K @ H
    P_new = IKH @ P @ IKH.T + K @ R @ K.T
    ll = -0.5 * nu @ np.linalg.solve(Pzz, nu) - 0.5 * np.log(np.linalg.det(2 * np.pi * Pzz))
    return x, P_new, ll


def test_only_the_listed_measurement_components_are_wrapped():
    """A range innovation of 5 (> pi) is kept; a bearing innovation of 3.5 is wrapped to 3.5 - 2 pi."""
    mean = np.array([1.0, 0.2, 0.3])
    pred = _linear_pred(mean, angle_dims=(1,))
    z = pred.z_hat + np.array([5.0, 3.5])
    x, S_new, ll = ekf_update(mean, S, z, *pred[:3], S_R, pred.Z_dev, angle_dims=(1,))
    x_ref, P_ref, ll_ref = _full_update(mean, z, pred.z_hat, (1,), ())
    np.testing.assert_allclose(x, x_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(S_new @ S_new.T, P_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ll, ll_ref, rtol=1e-12)


def test_only_the_listed_state_components_are_wrapped():
    """State component 0 at 5 (> pi) stays; the heading, pushed past +pi, wraps to near -pi."""
    mean = np.array([5.0, 0.0, np.pi - 0.05])
    pred = _linear_pred(mean)
    z = pred.z_hat + np.array([0.4, 0.5])
    x, S_new, ll = sqrt_kalman_update(mean, z, *pred[:3], S_R, S, pred.Z_dev, state_angle_dims=(2,))
    x_ref, P_ref, ll_ref = _full_update(mean, z, pred.z_hat, (), (2,))
    assert x_ref[0] > np.pi and x_ref[2] < 0.0  # the case is the one described
    np.testing.assert_allclose(x, x_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(S_new @ S_new.T, P_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ll, ll_ref, rtol=1e-12)
    x_raw = sqrt_kalman_update(mean, z, *pred[:3], S_R, S, pred.Z_dev)[0]
    np.testing.assert_allclose(x_raw[2], x_ref[2] + 2 * np.pi, rtol=0, atol=1e-12)


def _args():
    mean = np.array([1.0, 0.2, 0.3])
    pred = _linear_pred(mean)
    return dict(mean=mean, z=pred.z_hat + np.array([0.3, -0.2]), z_hat=pred.z_hat, S_zz=pred.S_zz,
                P_xz=pred.P_xz, S_R=S_R, X_dev=S, Z_dev=pred.Z_dev)


@pytest.mark.parametrize("name", ["X_dev", "Z_dev", "S_R", "P_xz", "S_zz"])
def test_one_batched_argument_broadcasts_the_factor_like_a_loop(name):
    args = _args()
    scale = np.array([0.5, 1.0, 2.0])[:, None, None]
    batched = args[name] * scale
    mean, S_new, ll = sqrt_kalman_update(**{**args, name: batched})
    assert S_new.shape == (3, 3, 3)
    # the mean depends on z, z_hat, mean, S_zz, P_xz; the log-likelihood on z, z_hat, S_zz
    z_group = name in ("P_xz", "S_zz")
    assert mean.shape == ((3, 3) if z_group else (3,)) and ll.shape == ((3,) if name == "S_zz" else ())
    mean, ll = np.broadcast_to(mean, (3, 3)), np.broadcast_to(ll, (3,))
    for i in range(3):
        m1, S1, l1 = sqrt_kalman_update(**{**args, name: batched[i]})
        np.testing.assert_allclose(S_new[i], S1, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(mean[i], m1, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(ll[i], l1, rtol=1e-12)


def test_the_package_exports_the_shared_square_root_update_of_sqrt_update():
    from navzoo.estimators import filters
    from navzoo.estimators.filters import sqrt_update

    assert filters.sqrt_kalman_update is sqrt_update.sqrt_kalman_update
    assert filters.MeasurementPrediction is sqrt_update.MeasurementPrediction
