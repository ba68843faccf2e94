"""Sensor and motion-noise models of PHD-SLAM (paper 002; ``spec/phd_slam.md``).

``RangeBearingSensor``: point landmarks seen as ``z = (range, bearing)`` from a planar pose
(``navzoo.estimators.filters.range_bearing``, the seed's measurement model, eq 35), with
additive Gaussian noise ``R = diag(sigma_r^2, sigma_b^2)``, a detection probability
``P_D`` inside a field of view and Poisson clutter. Our reading of the model:

- Field of view: a landmark is *in view* when its bearing lies in ``[-fov/2, fov/2]`` and
  its range is at most ``max_range``; ``P_D(m) = p_d`` in view and 0 outside
  (``p_detect``). The simulator (``measure``) detects exactly those landmarks.
- Buffer band (``in_buffer_band``): bearing in view and ``max_range - range_buffer <
  range <= max_range + range_buffer``. A map component there may or may not be seen (its
  estimate, or the noise, straddles the limit), so the GM-PHD update (``gmphd``) lets a miss
  there cost no weight; see ``gmphd`` for the exact rule (Leung's rfsslam rule).
- Clutter: Poisson with mean ``clutter_rate`` per scan, uniform in (range, bearing) over
  ``[0, max_range] x [-fov/2, fov/2]``. Its intensity in the space where the likelihood
  ``q(z)`` of eqs 30-32 is a density is ``kappa = clutter_rate / (max_range * fov)``
  (per metre per radian; ``clutter_intensity``).

``OdometryModel``: the odometry twist ``(v, w)`` is the true one plus Gaussian noise
``diag(sigma_v, sigma_w)`` (the square root ``noise_sqrt`` enters the SR cubature of the
pose, eqs 16-19).

Numbers: the seed gives only ``p_d = 0.95``. Every other default (FoV 180 deg, range 30 m,
sigma 0.3 m / 1 deg, clutter 5 per scan, buffer 1 m, odometry 0.1 m/s and 2 deg/s) is ours,
from issue 56.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.config import bounded, validate_fields
from navzoo.estimators.filters import range_bearing

__all__ = ["RangeBearingSensor", "OdometryModel"]


@dataclass(frozen=True)
class RangeBearingSensor:
    """A range-bearing point-landmark sensor with field of view, P_D and Poisson clutter.

    Defaults are ours (issue 56) except ``p_d`` (the seed's 0.95). Invalid values raise
    ``ValueError`` naming the field.
    """

    max_range: float = bounded(30.0, 1e-3, 1e6, "maximum detection range (m); ours")
    fov: float = bounded(math.pi, 1e-6, 2.0 * math.pi, "field of view centred on the heading (rad); ours, 180 deg")
    sigma_r: float = bounded(0.3, 1e-9, 1e6, "range noise standard deviation (m); ours")
    sigma_b: float = bounded(math.radians(1.0), 1e-9, math.pi, "bearing noise standard deviation (rad); ours")
    p_d: float = bounded(0.95, 0.0, 1.0, "detection probability in the field of view; the seed's 0.95")
    clutter_rate: float = bounded(5.0, 0.0, 1e5, "mean clutter measurements per scan (Poisson); ours")
    range_buffer: float = bounded(1.0, 0.0, 1e6, "half-width of the band at the range limit (m); ours")

    def __post_init__(self) -> None:
        validate_fields(self)

    # -- geometry --------------------------------------------------------------------
    def _range_bearing(self, pose, landmarks) -> np.ndarray:
        """``(range, bearing)`` (..., L, 2) of ``landmarks`` (..., L, 2) from ``pose`` (..., 3)."""
        pose = _checked(pose, "pose", 3)
        landmarks = _checked(landmarks, "landmarks", 2)
        return range_bearing(pose[..., None, :], landmarks)

    def _bearing_in_view(self, bearing: np.ndarray) -> np.ndarray:
        return np.abs(bearing) <= 0.5 * self.fov

    def in_view(self, pose, landmarks, range_margin: float = 0.0) -> np.ndarray:
        """Boolean (..., L): bearing within ``fov / 2`` and range <= ``max_range + range_margin``."""
        rb = self._range_bearing(pose, landmarks)
        return self._bearing_in_view(rb[..., 1]) & (rb[..., 0] <= self.max_range + range_margin)

    def p_detect(self, pose, landmarks) -> np.ndarray:
        """``P_D`` (..., L) of ``landmarks`` (..., L, 2) from ``pose`` (..., 3): ``p_d`` in view, else 0."""
        return np.where(self.in_view(pose, landmarks), self.p_d, 0.0)

    def in_buffer_band(self, pose, landmarks) -> np.ndarray:
        """Boolean (..., L): bearing in view and ``max_range - range_buffer < range <= max_range +
        range_buffer`` (where the GM-PHD update lets a miss cost no weight)."""
        rb = self._range_bearing(pose, landmarks)
        near = np.abs(rb[..., 0] - self.max_range) <= self.range_buffer
        near &= rb[..., 0] > self.max_range - self.range_buffer
        return self._bearing_in_view(rb[..., 1]) & near

    # -- noise and clutter -----------------------------------------------------------
    @property
    def clutter_intensity(self) -> float:
        """``kappa = clutter_rate / (max_range * fov)``, per metre per radian: the clutter
        intensity in (range, bearing), where ``q(z)`` of eqs 30-32 is a density."""
        return self.clutter_rate / (self.max_range * self.fov)

    @property
    def S_R(self) -> np.ndarray:
        """The measurement-noise square root ``diag(sigma_r, sigma_b)`` (2, 2)."""
        return np.diag([self.sigma_r, self.sigma_b])

    # -- simulation ------------------------------------------------------------------
    def measure(self, pose, landmarks, rng: np.random.Generator) -> np.ndarray:
        """One scan (M, 2) of ``(range, bearing)`` rows from ``pose`` (3,) of ``landmarks`` (L, 2).

        Each landmark in view is detected with probability ``p_d``, with Gaussian noise
        (bearing wrapped to [-pi, pi); a range the noise drives below 0 is reflected,
        ``|r|``, so no scan row has a negative range); then Poisson(``clutter_rate``)
        clutter rows uniform in ``[0, max_range] x [-fov/2, fov/2]``. The rows are shuffled
        so the order says nothing about which are clutter. All randomness from ``rng``.
        """
        pose = _checked(pose, "pose", 3)
        landmarks = _checked(landmarks, "landmarks", 2)
        if pose.ndim != 1 or landmarks.ndim != 2:
            raise ValueError(f"measure takes one pose (3,) and landmarks (L, 2), got {pose.shape} and "
                             f"{landmarks.shape}")
        rb = range_bearing(pose[None, :], landmarks)
        in_view = self._bearing_in_view(rb[:, 1]) & (rb[:, 0] <= self.max_range)
        return self.measure_visible(pose, landmarks, in_view, rng)[0]

    def measure_visible(self, pose, landmarks, visible, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``measure``'s model for landmarks whose visibility the caller decides (e.g. with
        occlusion): ``(scan (M, 2), detected (L,))``, each ``visible`` landmark detected with
        probability ``p_d``; the same random draws, in the same order, as ``measure``."""
        pose = np.asarray(pose, dtype=np.float64)
        landmarks = np.asarray(landmarks, dtype=np.float64).reshape(-1, 2)
        visible = np.asarray(visible, dtype=bool)
        if visible.shape != (len(landmarks),):
            raise ValueError(f"visible must have shape ({len(landmarks)},), got {visible.shape}")
        detected = visible & (rng.random(len(landmarks)) < self.p_d)
        rb = range_bearing(pose[None, :], landmarks[detected])
        z = rb + rng.standard_normal(rb.shape) * np.array([self.sigma_r, self.sigma_b])
        z[:, 0] = np.abs(z[:, 0])
        z[:, 1] = wrap_angle(z[:, 1])
        n_clutter = int(rng.poisson(self.clutter_rate))
        clutter = np.column_stack([rng.uniform(0.0, self.max_range, n_clutter),
                                   rng.uniform(-0.5 * self.fov, 0.5 * self.fov, n_clutter)])
        scan = np.concatenate([z, clutter], axis=0)
        return scan[rng.permutation(len(scan))], detected


@dataclass(frozen=True)
class OdometryModel:
    """Odometry noise: the measured twist is ``(v + e_v, w + e_w)``, ``e ~ N(0, diag(sigma_v^2,
    sigma_w^2))``. Defaults 0.1 m/s and 2 deg/s are ours (issue 56); zero noise is allowed
    (exact odometry), negative or non-finite values raise ``ValueError`` naming the field."""

    sigma_v: float = bounded(0.1, 0.0, 1e3, "linear-speed noise standard deviation (m/s); ours")
    sigma_w: float = bounded(math.radians(2.0), 0.0, 1e3, "angular-speed noise standard deviation (rad/s); ours")

    def __post_init__(self) -> None:
        validate_fields(self)

    @property
    def noise_sqrt(self) -> np.ndarray:
        """The square root ``diag(sigma_v, sigma_w)`` (2, 2) of the twist noise covariance."""
        return np.diag([self.sigma_v, self.sigma_w])

    def sample(self, v, w, rng: np.random.Generator, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Noisy twists ``(v_samples, w_samples)``: ``n`` draws each (shape (n,) broadcast with
        ``v``, ``w``), or one draw of the shape of ``v``, ``w`` when ``n`` is None."""
        v = np.asarray(v, dtype=np.float64)
        w = np.asarray(w, dtype=np.float64)
        if not (np.isfinite(v).all() and np.isfinite(w).all()):
            raise ValueError("odometry v and w must be finite")
        if n is not None and (isinstance(n, bool) or int(n) != n or n < 0):
            raise ValueError(f"n={n!r} must be a non-negative integer or None")
        shape = np.broadcast_shapes(v.shape, w.shape) if n is None else np.broadcast_shapes((int(n),), v.shape,
                                                                                             w.shape)
        noise = rng.standard_normal((2,) + shape)
        return v + self.sigma_v * noise[0], w + self.sigma_w * noise[1]


def _checked(value, name: str, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim < 1 or arr.shape[-1] != size:
        raise ValueError(f"{name} must have shape (..., {size}), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} holds NaN or inf")
    return arr
