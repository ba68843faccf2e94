"""Gaussian-mixture PHD map of static point landmarks, in square-root form (paper 002).

The map's intensity (PHD) is a mixture ``v(m) = sum_j w_j N(m; mu_j, S_j S_j^T)`` held as
arrays: ``weights`` (J,), ``means`` (J, 2), lower-triangular ``sqrt_covs`` (J, 2, 2)
(``GaussianMixture``). Landmarks are static, so the prediction is the identity plus births
(the seed's eqs 28-29). The update for a scan ``Z`` from a known pose (eqs 30-32)::

    v+(m) = v_miss(m) + sum_{z in Z} sum_j w_j(z) N(m; mu_j(z), P_j)        eq 30
    v_miss: w_j <- (1 - P_D,j) w_j                                          eq 31
    w_j(z) = P_D,j w_j q_j(z) / (kappa + sum_i P_D,i w_i q_i(z))            eq 32
    q_j(z) = N(z; z_hat_j, S_zz,j S_zz,j^T)

``z_hat_j``, ``S_zz,j``, the gain and the updated factor do not depend on ``z`` (static
landmarks), so they are computed once per component (``filters.srckf_measurement`` or
``ekf_measurement``, then one batched ``*_update`` against all M measurements), and only
for components in the field of view widened by the buffer band: bearing within ``fov / 2``
and predicted range <= ``max_range + range_buffer`` (from the component mean). Those get
``P_D,j = p_d`` in eq 32; every other component keeps its weight and is not updated. The
weights of eq 32 are formed in the log domain (a max-shifted log-sum-exp with ``log
kappa``), so no underflow of ``q`` makes a 0/0.

Buffer band (Leung's rfsslam rule; the seed is silent): for a landmark already in the map
(weight >= ``extract_threshold``) whose predicted range lies in ``(max_range -
range_buffer, max_range + range_buffer]``, "a miss costs no weight": its missed-detection
weight is ``(1 - p_d) w + max(0, p_d w - sum_z w_j(z))``, i.e. the part of ``p_d w`` that
no detection claimed stays on the component. A pure miss leaves ``w`` unchanged (the
missed-detection P_D is 0 there), while a detected component is not counted twice (with a
plain P_D = 0 a detected one would keep ``w`` *and* gain ~1 from its detection, so its
merged mass would grow by ~1 each scan). Two restrictions are ours: the rule protects
mapped landmarks from the P_D mismatch at the limit, not tentative components (a clutter
birth that drifts into the band would otherwise never lose mass and, from a standing
robot, collect every clutter hit near it); and no birth comes from a measurement with
range > ``max_range - range_buffer`` (such a birth would be exempt from the miss cost as
soon as it is confirmed; the landmark is born once it is nearer than the band).

Births (ours; the seed only says "from the measurements"): each measurement of the
previous scan that no in-view component explains (squared Mahalanobis distance of the
innovation > ``birth_gate`` = 9.21, chi-square 2 dof at 99 %, for every component) gives a
component at the inverse measurement ``pose_xy + r (cos(theta + b), sin(theta + b))`` with
weight ``birth_weight`` = 0.1 and square-root covariance ``tria(G S_R) * birth_sqrt_scale``
(``G`` the Jacobian of the inverse model, scale 1), i.e. the first-order image of the
measurement noise.

Reduction (Vo and Ma 2006): prune ``w < 1e-5`` (the seed's order of magnitude; no
renormalisation); merge greedily from the heaviest component ``c`` every ``i`` with
``(mu_i - mu_c)^T P_i^-1 (mu_i - mu_c) <= U`` (squared distance, ``U = 4``), into
``w = sum w_i``, ``mu = sum w_i mu_i / w`` and the factor ``tria([sqrt(w_i / w) [S_i,
mu_i - mu]]_i)`` of the merged covariance ``sum w_i (P_i + d_i d_i^T) / w``; cap at 200
components, keeping the heaviest. Extraction (``extract``): the means of components with
weight > 0.6 (the seed's threshold, read as a per-component weight; the alternative,
``round(w)`` copies of each mean, is not used: after merging, a weight above 1.5 means an
unresolved duplicate more often than two landmarks within ``U``). The expected number of
landmarks is the total mass ``sum_j w_j``. Numbers other than 1e-5 and 0.6 are ours.

What PHD-SLAM's particle weight needs (``PHDUpdate``): ``log_normaliser`` (M,) is
``log(kappa + sum_j P_D,j w_j q_j(z))`` for each measurement, ``detected_mass`` is
``sum_j P_D,j w_j`` of the prior (its expected number of detections), and the prior and
posterior masses. The PHD pseudo-likelihood of the scan is then
``sum_z log_normaliser - detected_mass - clutter_rate``; RB-PHD-SLAM's empty-set and
single-feature strategies use the masses and the per-component ``q`` from the same
measurement prediction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.config import bounded, choice, validate_fields
from navzoo.estimators.filters import (
    ekf_measurement,
    ekf_update,
    range_bearing,
    range_bearing_jacobians,
    srckf_measurement,
    srckf_update,
    tria,
)

from .models import RangeBearingSensor
from .reduction import cap_numpy, merge_numpy, prune_numpy, reduce_segments

__all__ = ["GaussianMixture", "GaussianMixturePHD", "PHDUpdate"]

_LOG_2PI = math.log(2.0 * math.pi)


class GaussianMixture(NamedTuple):
    """A GM-PHD map: ``weights`` (J,) >= 0, ``means`` (J, 2), ``sqrt_covs`` (J, 2, 2) lower-triangular."""

    weights: np.ndarray
    means: np.ndarray
    sqrt_covs: np.ndarray

    @classmethod
    def empty(cls) -> GaussianMixture:
        """The mixture with no components."""
        return cls(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2, 2)))

    @classmethod
    def checked(cls, weights, means, sqrt_covs) -> GaussianMixture:
        """A validated mixture: ``ValueError`` naming the array on a bad shape, NaN/inf, a
        negative weight, or a factor that is not lower-triangular with a diagonal >= 0."""
        w = _finite(weights, "weights")
        m = _finite(means, "means")
        S = _finite(sqrt_covs, "sqrt_covs")
        if w.ndim != 1 or m.shape != (len(w), 2) or S.shape != (len(w), 2, 2):
            raise ValueError(f"weights (J,), means (J, 2), sqrt_covs (J, 2, 2) disagree: {w.shape}, {m.shape}, "
                             f"{S.shape}")
        if (w < 0.0).any():
            raise ValueError("weights must be >= 0")
        if (S[:, 0, 1] != 0.0).any() or (S[:, 0, 0] < 0.0).any() or (S[:, 1, 1] < 0.0).any():
            raise ValueError("sqrt_covs must be lower-triangular with a non-negative diagonal")
        return cls(w, m, S)

    def __len__(self) -> int:  # the component count, not the tuple's three fields
        return len(self.weights)

    def concatenate(self, other: GaussianMixture) -> GaussianMixture:
        """This mixture's components followed by ``other``'s."""
        return GaussianMixture(*(np.concatenate([a, b]) for a, b in zip(tuple(self), tuple(other))))

    def select(self, index) -> GaussianMixture:
        """The components at ``index`` (a boolean mask or integer indices)."""
        return GaussianMixture(self.weights[index], self.means[index], self.sqrt_covs[index])

    def expected_count(self) -> float:
        """The expected number of landmarks, ``sum_j w_j``."""
        return float(self.weights.sum())


class PHDUpdate(NamedTuple):
    """The result of ``GaussianMixturePHD.update``.

    ``mixture``: the updated map before pruning: the J missed-detection components (in the
    prior's order) then, for each measurement in scan order, the K in-view components it
    updated. ``log_normaliser`` (M,): ``log(kappa + sum_j P_D,j w_j q_j(z))`` (eq 32's
    denominator; ``-inf`` only where ``kappa = 0`` and nothing explains ``z``).
    ``detected_mass``: ``sum_j P_D,j w_j`` over the prior. ``prior_count``,
    ``posterior_count``: the masses before and after. ``unexplained`` (M,): measurements no
    in-view component gates (the next scan's births). ``in_view`` (J,): the prior
    components that were updated (FoV + buffer). ``log_q`` (M, K): ``log q_j(z)`` of those.
    """

    mixture: GaussianMixture
    log_normaliser: np.ndarray
    detected_mass: float
    prior_count: float
    posterior_count: float
    unexplained: np.ndarray
    in_view: np.ndarray
    log_q: np.ndarray


@dataclass(frozen=True)
class GaussianMixturePHD:
    """GM-PHD map updates from a known pose (eqs 28-32; see the module docstring).

    Numbers other than ``prune_threshold`` and ``extract_threshold`` (the seed's) are ours.
    """

    sensor: RangeBearingSensor = field(default_factory=RangeBearingSensor)
    transform: str = choice("srckf", ("srckf", "ekf"), "measurement prediction: cubature (SRCKF) or linearised (EKF)")
    birth_weight: float = bounded(0.1, 1e-12, 1.0, "weight of a birth component; ours")
    birth_sqrt_scale: float = bounded(1.0, 1e-6, 1e3, "scale of the birth square-root covariance; ours")
    birth_gate: float = bounded(9.21, 0.0, 1e6, "squared Mahalanobis distance above which z is unexplained; ours")
    prune_threshold: float = bounded(1e-5, 0.0, 1.0, "drop components lighter than this; the seed's 1e-5")
    merge_threshold: float = bounded(4.0, 0.0, 1e6, "squared Mahalanobis merge distance U; Vo and Ma's 4")
    max_components: int = bounded(200, 1, 1_000_000, "keep at most this many (the heaviest); ours")
    extract_threshold: float = bounded(0.6, 0.0, 1e6, "extract components heavier than this; the seed's 0.6")

    def __post_init__(self) -> None:
        if not isinstance(self.sensor, RangeBearingSensor):
            raise ValueError(f"sensor={self.sensor!r} must be a RangeBearingSensor")
        validate_fields(self)

    # -- births ----------------------------------------------------------------------
    def birth(self, pose, measurements) -> GaussianMixture:
        """Birth components (M,) from ``measurements`` (M, 2) taken at ``pose`` (3,): the
        inverse measurement model, weight ``birth_weight``, factor ``tria(G S_R)`` scaled."""
        pose = _pose(pose)
        z = _scan(measurements, "measurements")
        return self.birth_batch(np.broadcast_to(pose, (len(z), 3)), z)

    def birth_batch(self, poses: np.ndarray, z: np.ndarray) -> GaussianMixture:
        """``birth`` of checked measurements ``z`` (B, 2), each taken at its own pose (B, 3)."""
        r, heading = z[:, 0], poses[:, 2] + z[:, 1]
        c, s = np.cos(heading), np.sin(heading)
        means = poses[:, :2] + r[:, None] * np.column_stack([c, s])
        G = np.empty((len(z), 2, 2))
        G[:, 0, 0], G[:, 0, 1], G[:, 1, 0], G[:, 1, 1] = c, -r * s, s, r * c
        S = tria(G @ (self.birth_sqrt_scale * self.sensor.S_R))
        return GaussianMixture(np.full(len(z), self.birth_weight), means, S)

    # -- update (eqs 30-32) ----------------------------------------------------------
    def update(self, mixture: GaussianMixture, pose, scan) -> PHDUpdate:
        """The GM-PHD update of ``mixture`` with ``scan`` (M, 2) of (range, bearing) from ``pose`` (3,)."""
        mix = GaussianMixture.checked(*mixture)
        pose = _pose(pose)
        Z = _scan(scan, "scan")
        sensor = self.sensor
        M = len(Z)
        rb = range_bearing(pose[None, :], mix.means)
        in_view = (np.abs(rb[:, 1]) <= 0.5 * sensor.fov) & (rb[:, 0] <= sensor.max_range + sensor.range_buffer)
        band = in_view & (rb[:, 0] > sensor.max_range - sensor.range_buffer) & (mix.weights >= self.extract_threshold)
        view = mix.select(in_view)
        K = len(view)
        p_d = sensor.p_d
        if K:
            new_means, new_S, log_q, S_zz = self._kalman(view, pose, Z)
        else:
            new_means, new_S, log_q, S_zz = np.zeros((M, 0, 2)), np.zeros((0, 2, 2)), np.zeros((M, 0)), None
        with np.errstate(divide="ignore"):
            log_num = np.log(p_d * view.weights) + log_q  # (M, K)
            log_kappa = math.log(sensor.clutter_intensity) if sensor.clutter_intensity > 0 else -math.inf
        log_den = _log_add_kappa(log_num, log_kappa)
        finite = np.isfinite(log_den)
        w_det = np.zeros((M, K))
        w_det[finite] = np.exp(log_num[finite] - log_den[finite, None])
        w_miss = mix.weights.copy()
        w_miss[in_view] *= 1.0 - p_d
        if band.any():  # a miss in the band costs no weight: the unclaimed part of p_d w stays
            unclaimed = p_d * view.weights - w_det.sum(axis=0)
            w_miss[in_view] += np.where(band[in_view], np.maximum(unclaimed, 0.0), 0.0)
        detected = GaussianMixture(w_det.reshape(-1), new_means.reshape(-1, 2),
                                   np.broadcast_to(new_S, (M, K, 2, 2)).reshape(-1, 2, 2))
        out = GaussianMixture(w_miss, mix.means, mix.sqrt_covs).concatenate(detected)
        if K:  # squared Mahalanobis distance from the log-likelihood: -2 log q - log det(2 pi S_zz S_zz^T)
            log_det = 2.0 * np.log(np.diagonal(S_zz, axis1=-2, axis2=-1)).sum(axis=-1)
            d2 = -2.0 * log_q - log_det - 2.0 * _LOG_2PI
            unexplained = ~(d2 <= self.birth_gate).any(axis=1)
        else:
            unexplained = np.ones(M, dtype=bool)
        unexplained &= Z[:, 0] <= sensor.max_range - sensor.range_buffer  # no births in the band: see above
        return PHDUpdate(out, log_den, float(p_d * view.weights.sum()), mix.expected_count(),
                         float(w_miss.sum() + w_det.sum()), unexplained, in_view, log_q)

    def _kalman(self, view: GaussianMixture, pose: np.ndarray, Z: np.ndarray):
        """Per-component prediction once, then the batched update against all M measurements:
        updated means (M, K, 2), the shared factors (K, 2, 2), ``log q`` (M, K), ``S_zz`` (K, 2, 2)."""
        K = len(view)
        poses = np.broadcast_to(pose, (K, 3))
        S_R = self.sensor.S_R
        if self.transform == "srckf":
            pred = srckf_measurement(lambda X: range_bearing(poses[:, None, :], X), view.means, view.sqrt_covs, S_R,
                                     angle_dims=(1,))
            update = srckf_update
        else:
            pred = ekf_measurement(lambda x: range_bearing(poses, x), lambda x: range_bearing_jacobians(poses, x)[0],
                                   view.means, view.sqrt_covs, S_R, angle_dims=(1,))
            update = ekf_update
        means, S, log_q = update(view.means, view.sqrt_covs, Z[:, None, :], pred.z_hat, pred.S_zz, pred.P_xz, S_R,
                                 pred.Z_dev, angle_dims=(1,))
        return means, S, log_q, pred.S_zz

    # -- reduction and read-out --------------------------------------------------------
    def prune(self, mixture: GaussianMixture) -> GaussianMixture:
        """Drop components with weight < ``prune_threshold`` (no renormalisation)."""
        return GaussianMixture(*prune_numpy(*mixture, self.prune_threshold))

    def merge(self, mixture: GaussianMixture) -> GaussianMixture:
        """Greedy Mahalanobis merging (Vo and Ma), heaviest first; merged factors by ``tria``.

        Components are returned in order of their cluster's heaviest member (``reduction``)."""
        return GaussianMixture(*merge_numpy(*mixture, self.merge_threshold))

    def cap(self, mixture: GaussianMixture) -> GaussianMixture:
        """At most ``max_components`` components, the heaviest, in order of decreasing weight."""
        return GaussianMixture(*cap_numpy(*mixture, self.max_components))

    def reduce(self, mixture: GaussianMixture) -> GaussianMixture:
        """``cap(merge(prune(mixture)))``, by ``reduction.reduce_segments`` (numba)."""
        return self.reduce_batch(mixture, np.array([0, len(mixture)]))[0]

    def reduce_batch(self, mixture: GaussianMixture, offsets) -> tuple[GaussianMixture, np.ndarray]:
        """``reduce`` of each mixture ``offsets[p]:offsets[p + 1]`` of the back-to-back
        ``mixture``; returns the reduced mixtures back to back and their offsets."""
        w, mu, S, off = reduce_segments(*mixture, offsets, self.prune_threshold, self.merge_threshold,
                                        self.max_components)
        return GaussianMixture(w, mu, S), off

    def extract(self, mixture: GaussianMixture) -> np.ndarray:
        """Landmark estimates (K, 2): the means of components with weight > ``extract_threshold``."""
        return mixture.means[mixture.weights > self.extract_threshold]

    @staticmethod
    def expected_count(mixture: GaussianMixture) -> float:
        """The expected number of landmarks, the total mass ``sum_j w_j``."""
        return mixture.expected_count()

    def step(self, mixture: GaussianMixture, pose, scan, birth_pose=None, birth_scan=None):
        """One map cycle: add births from ``birth_scan`` (the previous scan's unexplained rows,
        taken at ``birth_pose``), update with ``scan`` at ``pose``, reduce. Returns
        ``(reduced mixture, PHDUpdate)``; ``scan[update.unexplained]`` is the next ``birth_scan``."""
        if birth_scan is not None:
            mixture = GaussianMixture.checked(*mixture).concatenate(self.birth(birth_pose, birth_scan))
        upd = self.update(mixture, pose, scan)
        return self.reduce(upd.mixture), upd


def _log_add_kappa(log_num: np.ndarray, log_kappa: float) -> np.ndarray:
    """``log(kappa + sum_j exp(log_num[:, j]))`` per row, max-shifted (``-inf`` when all terms are 0)."""
    top = np.maximum(log_num.max(axis=1, initial=-np.inf), log_kappa)
    out = np.full(len(log_num), -np.inf)
    ok = np.isfinite(top)
    if ok.any():
        t = top[ok]
        with np.errstate(under="ignore"):
            total = np.exp(log_kappa - t) + np.exp(log_num[ok] - t[:, None]).sum(axis=1)
        out[ok] = t + np.log(total)
    return out


def _finite(value, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real-valued array: {exc}") from None
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} holds NaN or inf")
    return arr


def _pose(pose) -> np.ndarray:
    arr = _finite(pose, "pose")
    if arr.shape != (3,):
        raise ValueError(f"pose must have shape (3,), got {arr.shape}")
    return arr


def _scan(scan, name: str) -> np.ndarray:
    """A checked scan (M, 2) of (range, bearing): finite, ranges >= 0, bearings wrapped."""
    arr = _finite(scan, name)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name} must have shape (M, 2) of (range, bearing), got {arr.shape}")
    if (arr[:, 0] < 0.0).any():
        raise ValueError(f"{name} holds a negative range")
    out = arr.copy()
    out[:, 1] = wrap_angle(out[:, 1])
    return out
