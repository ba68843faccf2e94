"""The square-root Kalman measurement update shared by the SRCKF and the EKF.

Both filters describe a predicted measurement by deviation matrices: ``X_dev`` (n, p) of
the state and ``Z_dev`` (m, p) of the measurement, taken at the same p points, with
``X_dev X_dev^T = P`` (the prior covariance ``S S^T``). Then, as in the seed's eqs 37-45
(the SRCKF recipe of ``spec/phd_slam.md``):

    S_zz = tria([Z_dev, S_R])                       innovation factor, eq 38
    P_xz = X_dev Z_dev^T                            cross covariance, eq 41
    K    = (P_xz / S_zz^T) / S_zz                   gain by two triangular solves, eq 42
    x+   = x + K (z - z_hat)                        eq 43
    S+   = tria([X_dev - K Z_dev, K S_R])           eqs 44-45

For the SRCKF the points are the 2n cubature points and ``X_dev = [S, -S] / sqrt(2)``,
``Z_dev = (Z_i - z_hat) / sqrt(2n)``. For the EKF p = n, ``X_dev = S`` and
``Z_dev = H S``: then ``S+ S+^T = (I - K H) P (I - K H)^T + K R K^T``, the Joseph form, so
the update is exact in both (no subtraction of covariances, which is what makes a
square-root filter keep a valid factor). The log-likelihood of the innovation,
``log N(z; z_hat, S_zz S_zz^T) = -|y|^2 / 2 - sum log diag(S_zz) - m log(2 pi) / 2`` with
``S_zz y = z - z_hat``, comes from the triangular factor, with no inverse formed.

Batching: every argument has leading batch axes that broadcast. The measurement ``z`` may
carry extra leading axes (e.g. ``(M, J, m)`` for the M measurements of a scan against J
components): the gain is computed once per component, the updated mean and the
log-likelihood take the broadcast shape, and the updated factor, which does not depend on
``z``, keeps the batch shape of the prediction.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from navzoo.core.angles import wrap_angle

from . import _checks
from .triangular import _tria, solve_lower, solve_lower_transposed

__all__ = ["MeasurementPrediction", "kalman_gain", "sqrt_kalman_update"]


class MeasurementPrediction(NamedTuple):
    """What ``srckf_measurement`` and ``ekf_measurement`` return.

    The first three fields are the predicted measurement ``z_hat`` (..., m), the
    lower-triangular innovation factor ``S_zz`` (..., m, m) and the cross covariance
    ``P_xz`` (..., n, m); ``Z_dev`` (..., m, p) are the measurement deviations that the
    exact square-root update needs (the ``*_update`` functions take it after ``S_R``).
    """

    z_hat: np.ndarray
    S_zz: np.ndarray
    P_xz: np.ndarray
    Z_dev: np.ndarray


def sqrt_kalman_update(mean, z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims=(), state_angle_dims=()):
    """The update above from explicit deviations: returns ``(mean, S, log_likelihood)``.

    ``mean`` (..., n); ``z``, ``z_hat`` (..., m); ``S_zz``, ``S_R`` (..., m, m)
    lower-triangular, ``S_R`` with a positive diagonal; ``P_xz`` (..., n, m); ``X_dev``
    (..., n, p) and ``Z_dev`` (..., m, p). ``angle_dims`` are the measurement components
    whose innovation is wrapped to [-pi, pi); ``state_angle_dims`` the state components of
    the updated mean that are wrapped.
    """
    return checked_update(_checks.vector(mean, "mean"), z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims,
                          state_angle_dims)


def checked_update(mean: np.ndarray, z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims, state_angle_dims):
    """``sqrt_kalman_update`` with ``mean`` already checked (by the ``*_update`` wrappers)."""
    n = mean.shape[-1]
    z_hat = _checks.vector(z_hat, "z_hat")
    m = z_hat.shape[-1]
    z = _checks.vector(z, "z", m)
    S_zz = _checks.lower_factor(S_zz, "S_zz", m, positive=True)
    S_R = _checks.lower_factor(S_R, "S_R", m, positive=True)
    P_xz = _checks.finite_array(P_xz, "P_xz", 2)
    if P_xz.shape[-2:] != (n, m):
        raise ValueError(f"P_xz must have shape (..., {n}, {m}), got {P_xz.shape}")
    X_dev = _checks.finite_array(X_dev, "X_dev", 2)
    if X_dev.shape[-2] != n:
        raise ValueError(f"X_dev must have shape (..., {n}, p), got {X_dev.shape}")
    p = X_dev.shape[-1]
    Z_dev = _checks.finite_array(Z_dev, "Z_dev", 2)
    if Z_dev.shape[-2:] != (m, p):
        raise ValueError(f"Z_dev must have shape (..., {m}, {p}) to match X_dev, got {Z_dev.shape}")
    angle_dims = _checks.angle_dims(angle_dims, m, "angle_dims")
    state_angle_dims = _checks.angle_dims(state_angle_dims, n, "state_angle_dims")
    _checks.batch_shape("z", z.shape[:-1], z_hat.shape[:-1], mean.shape[:-1], S_zz.shape[:-2],
                        P_xz.shape[:-2])
    _checks.batch_shape("X_dev", X_dev.shape[:-2], Z_dev.shape[:-2], P_xz.shape[:-2], S_R.shape[:-2],
                        S_zz.shape[:-2])
    return _update(mean, z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims, state_angle_dims)


def _update(mean, z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims, state_angle_dims):
    """The update of checked arrays."""
    K = kalman_gain(S_zz, P_xz)
    nu = z - z_hat
    if angle_dims:
        idx = list(angle_dims)
        nu[..., idx] = wrap_angle(nu[..., idx])
    new_mean = mean + np.einsum("...ij,...j->...i", K, nu, optimize=True)  # optimize: ~10x on broadcast batches
    if state_angle_dims:
        idx = list(state_angle_dims)
        new_mean[..., idx] = wrap_angle(new_mean[..., idx])
    batch = np.broadcast_shapes(X_dev.shape[:-2], K.shape[:-2], Z_dev.shape[:-2], S_R.shape[:-2])
    n, p = X_dev.shape[-2:]
    m = S_R.shape[-1]
    blocks = np.empty(batch + (n, p + m))
    blocks[..., :p] = X_dev - K @ Z_dev
    blocks[..., p:] = K @ S_R
    new_S = _tria(blocks)
    y = solve_lower(S_zz, nu[..., None])[..., 0]
    log_det = np.sum(np.log(np.diagonal(S_zz, axis1=-2, axis2=-1)), axis=-1)
    log_likelihood = -0.5 * np.sum(y * y, axis=-1) - log_det - 0.5 * m * math.log(2.0 * math.pi)
    return new_mean, new_S, log_likelihood


def kalman_gain(S_zz: np.ndarray, P_xz: np.ndarray) -> np.ndarray:
    """The gain ``K = (P_xz / S_zz^T) / S_zz`` (eq 42) of checked arrays: ``K^T = S_zz^-T
    (S_zz^-1 P_xz^T)``, two triangular solves and no inverse."""
    return np.swapaxes(solve_lower_transposed(S_zz, solve_lower(S_zz, np.swapaxes(P_xz, -1, -2))), -1, -2)


def innovation_factor(Z_dev: np.ndarray, S_R: np.ndarray) -> np.ndarray:
    """``S_zz = tria([Z_dev, S_R])`` of checked arrays (eq 38)."""
    batch = np.broadcast_shapes(Z_dev.shape[:-2], S_R.shape[:-2])
    m, p = Z_dev.shape[-2:]
    blocks = np.empty(batch + (m, p + m))
    blocks[..., :p] = Z_dev
    blocks[..., p:] = S_R
    return _tria(blocks)
