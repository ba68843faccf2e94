"""Square-root cubature Kalman filter (SRCKF) measurement step, batched over leading axes.

The third-degree spherical-radial cubature rule (Arasaratnam and Haykin 2009) integrates
a function against N(x; mean, S S^T) with 2n equally weighted points (the seed's eqs
16-18, 21 and 34; ``spec/phd_slam.md``, "SRCKF recipe")::

    xi_i = sqrt(n) [+-1]_i,  X_i = mean + S xi_i,  w_i = 1 / (2n),  i = 1..2n
    Z_i = h(X_i)
    z_hat = sum_i w_i Z_i                                   eqs 22, 36
    Z_dev = [Z_1 - z_hat, ..., Z_2n - z_hat] / sqrt(2n)     eq 37
    X_dev = [X_1 - mean, ..., X_2n - mean] / sqrt(2n) = [S, -S] / sqrt(2)   eq 40
    S_zz = tria([Z_dev, S_R])                               eq 38
    P_xz = X_dev Z_dev^T                                    eq 41

and the update (gain, mean, factor, log-likelihood; eqs 42-45 and the Gaussian q(z) of
eqs 30-32) is ``sqrt_update``'s. ``srckf_measurement`` returns ``Z_dev`` beside
``(z_hat, S_zz, P_xz)``, and ``srckf_update`` takes it, because the exact square-root
update ``S+ = tria([X_dev - K Z_dev, K S_R])`` needs the deviations, not only their
products; ``X_dev`` is rebuilt from ``S`` (exact, since the points are symmetric about the
mean) unless the caller passes the rows of a larger cubature (e.g. the landmark rows of a
joint [pose; landmark] cubature, eqs 33-45).

Angles (our choices; the paper is silent). Measurement components listed in
``angle_dims`` (bearings) get the circular mean ``atan2(sum w sin Z, sum w cos Z)`` and
wrapped residuals (``navzoo.core.angles.wrap_angle``), so a bearing near +-180 deg behaves
like one near 0 deg; the circular mean of points spread evenly over the circle is
undefined and returns ``atan2(0, 0) = 0``. The state's angle components (a pose heading)
need nothing in the measurement step: the points are not wrapped (``h`` sees
``mean + S xi`` and must wrap its own bearing outputs or leave them to ``angle_dims``),
and their deviations are ``S xi`` exactly; ``srckf_update`` wraps the updated mean's
``state_angle_dims``. Every default here (none of the above is in the paper) is ours.

Why our own and not Stone Soup's ``CubatureKalmanUpdater``: its updaters take one
``Prediction`` object per state and form full covariances; a PHD-SLAM scan updates
particles x components x measurements at once, which must be array arithmetic over
leading axes. Stone Soup is the test oracle (``tests/estimators/filters``).
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.angles import wrap_angle

from . import _checks
from .sqrt_update import MeasurementPrediction, checked_update, innovation_factor

__all__ = ["cubature_points", "srckf_measurement", "srckf_update"]


def cubature_points(mean, S) -> np.ndarray:
    """The 2n cubature points (..., 2n, n) of N(mean, S S^T): ``mean + sqrt(n) S[:, i]`` for
    i < n, then ``mean - sqrt(n) S[:, i - n]``; each has weight 1 / (2n).

    ``mean`` (..., n); ``S`` (..., n, n) lower-triangular with a non-negative diagonal.
    """
    mean = _checks.vector(mean, "mean")
    S = _checks.lower_factor(S, "S", mean.shape[-1])
    _checks.batch_shape("S", mean.shape[:-1], S.shape[:-2])
    return _points(mean, S)


def _points(mean: np.ndarray, S: np.ndarray) -> np.ndarray:
    n = mean.shape[-1]
    St = math.sqrt(n) * np.swapaxes(S, -1, -2)  # row i = sqrt(n) S[:, i]
    return mean[..., None, :] + np.concatenate([St, -St], axis=-2)


def srckf_measurement(h, mean, S, S_R, angle_dims=()) -> MeasurementPrediction:
    """Predicted measurement of N(mean, S S^T) through ``h`` by the cubature rule.

    ``h`` maps points (..., 2n, n) to measurements (..., 2n, m), vectorised over the
    leading axes (the batch, then the point axis; a closure over batched parameters such
    as a sensor pose broadcasts them with ``pose[..., None, :]``). ``S_R`` (..., m, m) is
    the lower-triangular measurement-noise factor, positive diagonal. ``angle_dims``:
    measurement components taken as angles (circular mean, wrapped residuals).

    Returns ``MeasurementPrediction(z_hat, S_zz, P_xz, Z_dev)``; pass ``Z_dev`` to
    ``srckf_update``.
    """
    mean = _checks.vector(mean, "mean")
    n = mean.shape[-1]
    S = _checks.lower_factor(S, "S", n)
    _checks.batch_shape("S", mean.shape[:-1], S.shape[:-2])
    points = _points(mean, S)
    Z = _measure(h, points)
    m = Z.shape[-1]
    S_R = _checks.lower_factor(S_R, "S_R", m, positive=True)
    angle_dims = _checks.angle_dims(angle_dims, m, "angle_dims")
    _checks.batch_shape("S_R", Z.shape[:-2], S_R.shape[:-2])
    z_hat = Z.mean(axis=-2)
    dZ = Z - z_hat[..., None, :]
    if angle_dims:
        idx = list(angle_dims)
        z_hat[..., idx] = np.arctan2(np.sin(Z[..., idx]).mean(axis=-2), np.cos(Z[..., idx]).mean(axis=-2))
        dZ[..., idx] = wrap_angle(Z[..., idx] - z_hat[..., None, idx])
    Z_dev = np.swapaxes(dZ, -1, -2) / math.sqrt(2 * n)
    X_dev = _x_dev(S)
    P_xz = X_dev @ np.swapaxes(Z_dev, -1, -2)
    return MeasurementPrediction(z_hat, innovation_factor(Z_dev, S_R), P_xz, Z_dev)


def _measure(h, points: np.ndarray) -> np.ndarray:
    """``h(points)`` checked: (..., 2n, m), finite."""
    try:
        Z = np.asarray(h(points), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"h failed on points of shape {points.shape}: {exc}") from None
    if Z.ndim < 2 or Z.shape[-2] != points.shape[-2]:
        raise ValueError(f"h must map points (..., {points.shape[-2]}, n) to (..., {points.shape[-2]}, m), "
                         f"got {Z.shape} from {points.shape}")
    if not np.all(np.isfinite(Z)):
        raise ValueError("h returned NaN or inf")
    return Z


def _x_dev(S: np.ndarray) -> np.ndarray:
    """``[S, -S] / sqrt(2)``: the cubature deviations ``(X_i - mean) / sqrt(2n)``."""
    half = S / math.sqrt(2.0)
    return np.concatenate([half, -half], axis=-1)


def srckf_update(mean, S, z, z_hat, S_zz, P_xz, S_R, Z_dev, *, X_dev=None, angle_dims=(), state_angle_dims=()):
    """SRCKF update: returns ``(mean, S, log_likelihood)``.

    ``mean`` (..., n) and ``S`` (..., n, n) are the prior (as given to
    ``srckf_measurement``); ``z`` (..., m) the measurement, possibly with extra leading axes
    (see ``sqrt_update``); ``z_hat, S_zz, P_xz, Z_dev`` from ``srckf_measurement``; ``S_R``
    the noise factor. ``X_dev`` (..., n, 2n) defaults to ``[S, -S] / sqrt(2)``.
    ``angle_dims``: measurement components whose innovation is wrapped (pass the same as to
    ``srckf_measurement``); ``state_angle_dims``: state components wrapped after the update.
    The log-likelihood is ``log N(z; z_hat, S_zz S_zz^T)``.
    """
    mean = _checks.vector(mean, "mean")
    S = _checks.lower_factor(S, "S", mean.shape[-1])
    if X_dev is None:
        X_dev = _x_dev(S)
    return checked_update(mean, z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims, state_angle_dims)

