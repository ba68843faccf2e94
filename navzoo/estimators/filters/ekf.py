"""Extended Kalman filter measurement step in square-root form, batched over leading axes.

The linearisation that RB-PHD-SLAM (Mullane et al. 2011) uses in the GM-PHD update, with
the same signatures as the SRCKF (``cubature``) so the two are interchangeable::

    z_hat = h(mean),  H = dh/dx (mean)                 (analytic, from the caller)
    Z_dev = H S,  X_dev = S
    S_zz = tria([H S, S_R])                            S_zz S_zz^T = H P H^T + R
    P_xz = S (H S)^T = P H^T

and the update is ``sqrt_update``'s, where ``S+ = tria([S - K H S, K S_R])`` is the
square root of the Joseph form. Bearings: ``z_hat``'s ``angle_dims`` are wrapped to
[-pi, pi) and innovations wrapped in the update (our choice, as for the SRCKF).

Why our own and not Stone Soup's ``ExtendedKalmanUpdater``: see ``cubature`` (per-state
objects, not arrays over particles x components); Stone Soup is the test oracle.
"""

from __future__ import annotations

import numpy as np

from navzoo.core.angles import wrap_angle

from . import _checks
from .sqrt_update import MeasurementPrediction, checked_update, innovation_factor

__all__ = ["ekf_measurement", "ekf_update"]


def ekf_measurement(h, jacobian, mean, S, S_R, angle_dims=()) -> MeasurementPrediction:
    """Linearised predicted measurement of N(mean, S S^T) through ``h``.

    ``h`` maps states (..., n) to measurements (..., m); ``jacobian`` maps states (..., n)
    to ``dh/dx`` (..., m, n). ``S`` (..., n, n) lower-triangular, diagonal >= 0; ``S_R``
    (..., m, m) lower-triangular, positive diagonal. Returns
    ``MeasurementPrediction(z_hat, S_zz, P_xz, Z_dev)`` with ``Z_dev = H S``.
    """
    mean = _checks.vector(mean, "mean")
    n = mean.shape[-1]
    S = _checks.lower_factor(S, "S", n)
    _checks.batch_shape("S", mean.shape[:-1], S.shape[:-2])
    z_hat = _call(h, mean, "h", 1)
    m = z_hat.shape[-1]
    H = _call(jacobian, mean, "jacobian", 2)
    if H.shape[-2:] != (m, n):
        raise ValueError(f"jacobian must return (..., {m}, {n}) for h's (..., {m}), got {H.shape}")
    S_R = _checks.lower_factor(S_R, "S_R", m, positive=True)
    angle_dims = _checks.angle_dims(angle_dims, m, "angle_dims")
    _checks.batch_shape("S_R", z_hat.shape[:-1], H.shape[:-2], S.shape[:-2], S_R.shape[:-2])
    if angle_dims:
        idx = list(angle_dims)
        z_hat[..., idx] = wrap_angle(z_hat[..., idx])
    Z_dev = H @ S
    P_xz = S @ np.swapaxes(Z_dev, -1, -2)
    return MeasurementPrediction(z_hat, innovation_factor(Z_dev, S_R), P_xz, Z_dev)


def _call(fn, mean: np.ndarray, name: str, ndim: int) -> np.ndarray:
    try:
        out = np.array(fn(mean), dtype=np.float64)  # a copy: z_hat is wrapped in place
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} failed on a state of shape {mean.shape}: {exc}") from None
    if out.ndim < ndim:
        raise ValueError(f"{name} must return at least {ndim} axes, got shape {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} returned NaN or inf")
    return out


def ekf_update(mean, S, z, z_hat, S_zz, P_xz, S_R, Z_dev, *, X_dev=None, angle_dims=(), state_angle_dims=()):
    """EKF update: returns ``(mean, S, log_likelihood)``; the arguments are those of
    ``srckf_update``, with ``Z_dev = H S`` from ``ekf_measurement`` and ``X_dev`` (..., n, n)
    defaulting to ``S``."""
    mean = _checks.vector(mean, "mean")
    S = _checks.lower_factor(S, "S", mean.shape[-1])
    if X_dev is None:
        X_dev = S
    return checked_update(mean, z, z_hat, S_zz, P_xz, S_R, X_dev, Z_dev, angle_dims, state_angle_dims)
