"""Attitude fusion: the EKF driven by a gyro with gravity updates from the CNN, DGSphere or the accelerometer.

This is the method of docs/papers/attitude.md ("EKF") assembled from its parts, one object per
row of the dynamic table: ``AttitudeFusion(gravity_sources=...)`` with any subset of
``"acc"`` (Gyro+Acc), ``"cnn"`` (Gyro+MLE, or Gyro+Regression with a regression net) and
``"dgsphere"`` (Gyro+DGSphere); ``()`` is Gyro-only integration (the EKF's predict).

Timing: sample k carries the gyro reading ``w_k`` (the rate from k to k+1) and whatever
measurements were taken at time k. ``step`` first predicts from k-1 to k with the
previous gyro reading, then fuses time k's measurements, so ``roll`` / ``pitch`` are the
estimate at time k.

Measurement noise:
- CNN, MLE head: ``R = cov_scale * S`` (cov_scale calibrated on validation data by NIS,
  stored in the checkpoint) plus a small isotropic floor (S is nearly singular in the
  radial direction); predictions with ``sqrt(S00 S11 S22) > reject_threshold`` are
  dropped before the EKF (spec: rejection; paper 1.2e-4 in flight vs 1e-4 offline, so the
  default flight threshold is 1.2 x the checkpoint's offline one).
- CNN, regression head: a fixed isotropic R, the validation residual variance.
- DGSphere: a fixed R (``dgsphere_sigma_deg``), prior = the filter's current estimate;
  only two-or-more-wall estimates are fused (a single wall's estimate is the prior
  projected onto the wall plane, which would shrink P along the unobserved direction).
- Accelerometer: ``GyroAccEKF``'s fixed R from the accelerometer noise and a dynamic
  acceleration allowance, or an isotropic ``acc_sigma_deg`` (e.g. measured on a flight).
Every update is gated by the EKF's NIS test.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.dgsphere import DGSphere
from navzoo.estimators.attitude.ekf import AttitudeEKF, accel_gravity_cov

__all__ = ["AttitudeFusion", "SOURCES"]

SOURCES = ("acc", "cnn", "dgsphere")
R_FLOOR = 1e-6  # isotropic floor added to the CNN covariance (unit-vector variance, ~0.06 deg)


class AttitudeFusion:
    """Gyro EKF plus gravity updates from the chosen sources (module docstring).

    Parameters: ``gravity_sources`` (subset of SOURCES); ``cnn`` a GravityNet and its
    checkpoint ``cnn_extra`` (cov_scale, reject_threshold, residual_var); ``gyro_noise``
    (rad/s per sample) and ``accel_noise`` (m/s^2) of the IMU, ``dyn_accel`` or
    ``acc_sigma_deg`` for the accelerometer's R; ``dgsphere_sigma_deg``; the
    initial attitude and its std; ``flight_reject_factor`` (threshold multiplier).
    """

    def __init__(self, gravity_sources=(), cnn=None, cnn_extra: dict | None = None, gyro_noise: float = 0.1,
                 accel_noise: float = 0.1, dyn_accel: float = 0.5, acc_sigma_deg: float | None = None,
                 dgsphere_sigma_deg: float = 1.0,
                 roll0: float = 0.0, pitch0: float = 0.0, init_std_deg: float = 2.0,
                 flight_reject_factor: float = 1.2, iterations: int = 2):
        unknown = set(gravity_sources) - set(SOURCES)
        if unknown:
            raise ValueError(f"gravity_sources={sorted(unknown)!r} are not among {SOURCES}")
        if "cnn" in gravity_sources and cnn is None:
            raise ValueError("gravity_sources includes 'cnn' but no cnn model was given")
        if dgsphere_sigma_deg <= 0 or flight_reject_factor <= 0:
            raise ValueError(f"dgsphere_sigma_deg={dgsphere_sigma_deg!r} and flight_reject_factor="
                             f"{flight_reject_factor!r} must be positive")
        self.sources = tuple(gravity_sources)
        self.ekf = AttitudeEKF(roll0, pitch0, P0=math.radians(init_std_deg) ** 2, gyro_noise=gyro_noise,
                               iterations=iterations)
        self.cnn = cnn
        extra = dict(cnn_extra or {})
        self.cnn_head = getattr(cnn, "head", None)
        self.cov_scale = float(extra.get("cov_scale", 1.0))
        threshold = extra.get("reject_threshold")
        self.reject_threshold = None if threshold is None else float(threshold) * flight_reject_factor
        self.residual_var = float(extra.get("residual_var", math.radians(3.0) ** 2))
        if acc_sigma_deg is not None and acc_sigma_deg <= 0:
            raise ValueError(f"acc_sigma_deg={acc_sigma_deg!r} must be positive")
        self.R_acc = (accel_gravity_cov(accel_noise, dyn_accel) if acc_sigma_deg is None
                      else math.radians(acc_sigma_deg) ** 2)
        self.R_dgs = math.radians(dgsphere_sigma_deg) ** 2
        self.dgsphere = DGSphere() if "dgsphere" in self.sources else None
        self._last_gyro = None
        self.counts = {s: [0, 0] for s in self.sources}  # accepted, offered

    @property
    def roll(self) -> float:
        return self.ekf.roll

    @property
    def pitch(self) -> float:
        return self.ekf.pitch

    @property
    def variance(self) -> tuple[float, float]:
        """Variances of roll and pitch (rad^2)."""
        P = self.ekf.P
        return float(P[0, 0]), float(P[1, 1])

    def _offer(self, source: str, g, R) -> None:
        self.counts[source][1] += 1
        if self.ekf.update_gravity(g, R):
            self.counts[source][0] += 1

    def step(self, gyro, dt: float, accel=None, image=None, points=None) -> tuple[float, float]:
        """Advance to this sample's time and fuse its measurements; returns (roll, pitch) in rad."""
        if self._last_gyro is not None:
            self.ekf.predict(self._last_gyro, dt)
        self._last_gyro = np.asarray(gyro, dtype=float)
        if accel is not None and "acc" in self.sources:
            f = np.asarray(accel, dtype=float)
            if np.linalg.norm(f) > 0:
                self._offer("acc", -f, self.R_acc)
        if image is not None and "cnn" in self.sources:
            self._cnn_update(image)
        if points is not None and "dgsphere" in self.sources:
            self._dgsphere_update(points)
        return self.roll, self.pitch

    def _cnn_update(self, image) -> None:
        from navzoo.estimators.attitude.gravity_net import predict, rejection_score_cov

        g, cov = predict(self.cnn, np.asarray(image)[None])
        if cov is None:  # regression head: fixed isotropic R
            self._offer("cnn", g[0], self.residual_var)
            return
        if self.reject_threshold is not None and rejection_score_cov(cov)[0] > self.reject_threshold:
            self.counts["cnn"][1] += 1  # offered, rejected by the covariance test
            return
        self._offer("cnn", g[0], self.cov_scale * cov[0] + R_FLOOR * np.eye(3))

    def _dgsphere_update(self, points) -> None:
        pts = np.asarray(points, dtype=float)
        pts = pts[np.linalg.norm(pts, axis=1) > 0]  # zero = no return
        if len(pts) < 10:
            return
        prior = gravity_from_attitude(self.roll, self.pitch)
        result = self.dgsphere.estimate(pts, prior)
        if result.status == "ok":  # two or more wall directions; one wall only re-states the prior
            self._offer("dgsphere", result.gravity, self.R_dgs)
