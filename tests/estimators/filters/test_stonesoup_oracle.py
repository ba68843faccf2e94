"""SRCKF and EKF landmark updates equal Stone Soup's CubatureKalmanUpdater / ExtendedKalmanUpdater
on range-bearing cases (Stone Soup measures (bearing, range); we measure (range, bearing)).

Stone Soup 1.9.1's cubature covariance is ``E[y y^T] - mu mu^T`` computed in its wrapping
``Bearing`` arithmetic with a circular ``mu``, which is not a centred covariance: on these
cases its range-bearing cross term differs from the plain cubature sums by more than the term itself. So
the SRCKF comparison uses the same model returning plain floats (arithmetic means on both
sides, our ``angle_dims=()``; the cases sit far from +-180 deg) and is exact; our circular
handling is checked by the rotation test in ``test_range_bearing``. The EKF comparison uses
Stone Soup's model as it is (its innovation wraps the bearing, as ours does)."""

from __future__ import annotations

import datetime

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from navzoo.estimators.filters import (
    ekf_measurement,
    ekf_update,
    range_bearing,
    range_bearing_jacobians,
    srckf_measurement,
    srckf_update,
)

pytest.importorskip("stonesoup")
from stonesoup.models.measurement.nonlinear import CartesianToBearingRange  # noqa: E402
from stonesoup.types.array import StateVector  # noqa: E402
from stonesoup.types.detection import Detection  # noqa: E402
from stonesoup.types.hypothesis import SingleHypothesis  # noqa: E402
from stonesoup.types.prediction import GaussianStatePrediction  # noqa: E402
from stonesoup.updater.kalman import CubatureKalmanUpdater, ExtendedKalmanUpdater  # noqa: E402

SWAP = [1, 0]  # (range, bearing) <-> (bearing, range)
CASES = [  # pose, landmark mean, landmark covariance, measurement (range, bearing)
    ([1.0, -2.0, 0.3], [12.0, 4.0], [[1.0, 0.3], [0.3, 0.5]], [13.5, 0.15]),
    ([-5.0, 3.0, -2.0], [-9.0, -6.0], [[4.0, -1.0], [-1.0, 2.0]], [9.0, 0.9]),
    ([0.0, 0.0, 1.0], [2.0, 5.0], [[0.2, 0.0], [0.0, 0.2]], [5.6, 0.2]),
]
SIGMA = np.array([0.3, np.deg2rad(1.0)])  # range, bearing


class _PlainBearingRange(CartesianToBearingRange):
    """Stone Soup's model with float bearings: no circular mean inside its cubature transform."""

    def function(self, state, noise=False, **kwargs):
        return StateVector(np.asarray(super().function(state, noise, **kwargs), dtype=float))


def _stonesoup(updater_cls, pose, mean, P, z, model_cls=CartesianToBearingRange):
    model = model_cls(ndim_state=2, mapping=(0, 1), noise_covar=np.diag(SIGMA[SWAP] ** 2),
                                    translation_offset=np.array([[pose[0]], [pose[1]]]),
                                    rotation_offset=np.array([[0.0], [0.0], [pose[2]]]))
    t = datetime.datetime(2026, 1, 1)
    prediction = GaussianStatePrediction(np.array(mean, dtype=float).reshape(2, 1), np.array(P, dtype=float),
                                         timestamp=t)
    updater = updater_cls(measurement_model=model)
    meas = updater.predict_measurement(prediction)
    detection = Detection(np.array(z, dtype=float)[SWAP].reshape(2, 1), timestamp=t, measurement_model=model)
    post = updater.update(SingleHypothesis(prediction, detection))
    z_hat = np.asarray(meas.state_vector, dtype=float).ravel()[SWAP]
    S_zz = np.asarray(meas.covar, dtype=float)[np.ix_(SWAP, SWAP)]
    P_xz = np.asarray(meas.cross_covar, dtype=float)[:, SWAP]
    loglik = multivariate_normal(z_hat, S_zz).logpdf(z)
    return z_hat, S_zz, P_xz, np.asarray(post.state_vector, dtype=float).ravel(), np.asarray(post.covar), loglik


@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("kind", ["srckf", "ekf"])
def test_measurement_update_equals_stonesoup(kind, case):
    pose, mean, P, z = (np.array(v, dtype=float) for v in CASES[case])
    S = np.linalg.cholesky(P)
    S_R = np.diag(SIGMA)
    if kind == "srckf":
        pred = srckf_measurement(lambda X: range_bearing(pose, X), mean, S, S_R)
        got = srckf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev)
        want = _stonesoup(CubatureKalmanUpdater, pose, mean, P, z, _PlainBearingRange)
        tol = 1e-10
    else:
        pred = ekf_measurement(lambda x: range_bearing(pose, x), lambda x: range_bearing_jacobians(pose, x)[0],
                               mean, S, S_R, angle_dims=(1,))
        got = ekf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev, angle_dims=(1,))
        want = _stonesoup(ExtendedKalmanUpdater, pose, mean, P, z)
        tol = 1e-6  # Stone Soup differentiates this model numerically
    z_hat, S_zz, P_xz, post_mean, post_P, loglik = want
    np.testing.assert_allclose(pred.z_hat, z_hat, rtol=0, atol=tol)
    np.testing.assert_allclose(pred.S_zz @ pred.S_zz.T, S_zz, rtol=tol, atol=tol)
    np.testing.assert_allclose(pred.P_xz, P_xz, rtol=tol, atol=tol)
    np.testing.assert_allclose(got[0], post_mean, rtol=0, atol=tol)
    np.testing.assert_allclose(got[1] @ got[1].T, post_P, rtol=tol, atol=tol)
    np.testing.assert_allclose(got[2], loglik, rtol=0, atol=tol)
