"""Batched Gaussian filters in square-root form: the layer under the GM-PHD map and PHD-SLAM.

Functions over arrays whose leading axes are a batch (particles x components x ...), no
per-state objects:

- ``tria`` (``triangular``): the QR triangularisation ``S S^T = A A^T`` with a lower-
  triangular ``S``, diagonal >= 0 (numpy reference and a numba kernel); triangular solves.
- ``cubature_points``, ``srckf_measurement``, ``srckf_update`` (``cubature``): the
  square-root cubature Kalman filter of SRCKF-PHD-SLAM (``spec/phd_slam.md``; the seed's
  eqs 16-19 for the pose cubature, 28-32 for the GM-PHD update with the Gaussian
  likelihood q(z), 33-45 for the component update).
- ``ekf_measurement``, ``ekf_update`` (``ekf``): the linearised filter of RB-PHD-SLAM with
  the same signatures and analytic Jacobians from the caller.
- ``sqrt_kalman_update``, ``kalman_gain``, ``MeasurementPrediction`` (``sqrt_update``): the
  update both share.
- ``range_bearing``, ``range_bearing_jacobians`` (``range_bearing``): the sensor model.

A measurement step returns ``MeasurementPrediction(z_hat, S_zz, P_xz, Z_dev)``; the update
takes those and returns ``(mean, S, log_likelihood)``::

    pred = srckf_measurement(h, mean, S, S_R, angle_dims=(1,))
    mean, S, loglik = srckf_update(mean, S, z, pred.z_hat, pred.S_zz, pred.P_xz, S_R, pred.Z_dev,
                                   angle_dims=(1,))

Where the paper is silent (angle handling, the circular mean, validation, the shape of
the batched results) every choice is ours and is stated in the module docstrings. We write
our own rather than use Stone Soup (whose Kalman and cubature updaters are the tests'
oracles) because its updaters are per-state objects forming full covariances, not batched
over particles x components x measurements, which a PHD-SLAM scan needs.

Bad input (wrong shapes, NaN/inf, a factor that is not lower-triangular or has a negative
diagonal, a singular noise factor) raises ``ValueError`` naming the argument.
"""

from .cubature import cubature_points, srckf_measurement, srckf_update
from .ekf import ekf_measurement, ekf_update
from .range_bearing import range_bearing, range_bearing_jacobians
from .sqrt_update import MeasurementPrediction, kalman_gain, sqrt_kalman_update
from .triangular import solve_lower, solve_lower_transposed, tria, tria_numpy

__all__ = [
    "MeasurementPrediction",
    "cubature_points",
    "ekf_measurement",
    "ekf_update",
    "kalman_gain",
    "range_bearing",
    "range_bearing_jacobians",
    "solve_lower",
    "solve_lower_transposed",
    "sqrt_kalman_update",
    "srckf_measurement",
    "srckf_update",
    "tria",
    "tria_numpy",
]
