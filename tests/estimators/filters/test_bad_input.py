"""Bad input raises ValueError naming the argument, never a silent wrong answer."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.filters import (
    cubature_points,
    ekf_measurement,
    ekf_update,
    range_bearing,
    sqrt_kalman_update,
    srckf_measurement,
    srckf_update,
)

from .cases import MEAN, POSE, S_R, S, Z, h


def _pred():
    return srckf_measurement(h, MEAN, S, S_R, angle_dims=(1,))


def _update_args(**override):
    pred = _pred()
    args = dict(mean=MEAN, S=S, z=Z, z_hat=pred.z_hat, S_zz=pred.S_zz, P_xz=pred.P_xz, S_R=S_R, Z_dev=pred.Z_dev)
    args.update(override)
    return args


@pytest.mark.parametrize("name, value, message", [
    ("mean", np.array([np.nan, 2.0]), "mean holds NaN or inf"),
    ("mean", np.array([10.0, np.inf]), "mean holds NaN or inf"),
    ("mean", np.float64(3.0), "mean must have at least 1 axes"),
    ("S", S.T, "S must be lower-triangular"),
    ("S", np.array([[-0.5, 0.0], [0.1, 0.4]]), "S must have a non-negative diagonal"),
    ("S", np.eye(3), r"S must have shape \(\.\.\., 2, 2\)"),
    ("S", np.array([[0.5, 0.0], [np.nan, 0.4]]), "S holds NaN or inf"),
    ("S_R", np.diag([0.3, 0.0]), "S_R must have a positive diagonal"),
    ("S_R", np.eye(3), r"S_R must have shape \(\.\.\., 2, 2\)"),
    ("S_R", np.array([[0.3, 0.1], [0.0, 0.02]]), "S_R must be lower-triangular"),
    ("angle_dims", (2,), "angle_dims"),
    ("angle_dims", (1, -1), "angle_dims.*repeats"),
    ("angle_dims", 1, "angle_dims must be a sequence"),
])
def test_srckf_measurement_rejects(name, value, message):
    args = dict(h=h, mean=MEAN, S=S, S_R=S_R, angle_dims=(1,))
    args[name] = value
    with pytest.raises(ValueError, match=message):
        srckf_measurement(**args)


def test_measurement_functions_reject_a_bad_model():
    with pytest.raises(ValueError, match="h must map points"):
        srckf_measurement(lambda X: X[..., 0], MEAN, S, S_R)  # drops the measurement axis
    with pytest.raises(ValueError, match="h returned NaN or inf"):
        srckf_measurement(lambda X: np.where(X > 10.5, np.nan, X), MEAN, S, S_R)
    with pytest.raises(ValueError, match="jacobian must return"):
        ekf_measurement(h, lambda x: np.zeros((2, 3)), MEAN, S, S_R)
    with pytest.raises(ValueError, match="jacobian returned NaN or inf"):
        ekf_measurement(h, lambda x: np.full((2, 2), np.nan), MEAN, S, S_R)
    with pytest.raises(ValueError, match="S: batch shapes"):
        cubature_points(np.zeros((3, 2)), np.broadcast_to(np.eye(2), (4, 2, 2)))


@pytest.mark.parametrize("name, value, message", [
    ("z", np.array([10.0, np.nan]), "z holds NaN or inf"),
    ("z", np.array([10.0, 0.1, 0.0]), r"z must have shape \(\.\.\., 2\)"),
    ("z_hat", np.array([np.inf, 0.0]), "z_hat holds NaN or inf"),
    ("S_zz", np.array([[0.5, 0.1], [0.0, 0.4]]), "S_zz must be lower-triangular"),
    ("S_zz", np.array([[0.5, 0.0], [0.1, 0.0]]), "S_zz must have a positive diagonal"),
    ("P_xz", np.zeros((3, 2)), r"P_xz must have shape \(\.\.\., 2, 2\)"),
    ("Z_dev", np.zeros((2, 2)), r"Z_dev must have shape \(\.\.\., 2, 4\)"),  # an EKF Z_dev in the SRCKF update
    ("Z_dev", np.full((2, 4), np.nan), "Z_dev holds NaN or inf"),
    ("S", np.array([[0.5, 0.2], [0.1, 0.4]]), "S must be lower-triangular"),
    ("S_R", np.array([[0.3, 0.0], [0.0, -0.02]]), "S_R must have a positive diagonal"),
    ("mean", np.zeros(3), r"S must have shape \(\.\.\., 3, 3\)"),
])
def test_srckf_update_rejects(name, value, message):
    with pytest.raises(ValueError, match=message):
        srckf_update(**_update_args(**{name: value}), angle_dims=(1,))


def test_updates_reject_bad_angle_dims_and_mismatched_batches():
    with pytest.raises(ValueError, match="state_angle_dims"):
        srckf_update(**_update_args(), state_angle_dims=(5,))
    with pytest.raises(ValueError, match="angle_dims"):
        srckf_update(**_update_args(), angle_dims=(0, 0))
    with pytest.raises(ValueError, match=r"Z_dev must have shape \(\.\.\., 2, 2\) to match X_dev"):
        ekf_update(**_update_args())  # an SRCKF prediction handed to the EKF update
    with pytest.raises(ValueError, match="z: batch shapes"):
        srckf_update(**_update_args(z=np.zeros((3, 2)), mean=np.zeros((4, 2)), S=np.broadcast_to(S, (4, 2, 2))))
    pred = _pred()
    with pytest.raises(ValueError, match=r"X_dev must have shape \(\.\.\., 2, p\)"):
        sqrt_kalman_update(MEAN, Z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, np.zeros((3, 4)), pred.Z_dev)
    with pytest.raises(ValueError, match="X_dev holds NaN or inf"):
        srckf_update(**_update_args(), X_dev=np.full((2, 4), np.inf))


def test_range_bearing_rejects_bad_poses_and_landmarks():
    with pytest.raises(ValueError, match=r"pose must have shape \(\.\.\., 3\)"):
        range_bearing(np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="landmark holds NaN or inf"):
        range_bearing(POSE, np.array([np.inf, 0.0]))
    with pytest.raises(ValueError, match="landmark: batch shapes"):
        range_bearing(np.zeros((3, 3)), np.ones((4, 2)))
    with pytest.raises(ValueError, match="landmark must be a real-valued array"):
        range_bearing(POSE, ["a", "b"])
