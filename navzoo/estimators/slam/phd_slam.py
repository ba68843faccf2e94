"""PHD-SLAM: RB-PHD-SLAM (Mullane et al. 2011) and SRCKF-PHD-SLAM (paper 002), one class.

A Rao-Blackwellised particle filter: each particle is a sampled pose with its own GM-PHD
map (``gmphd``). Per scan (``PHDSLAM.step``), in this order:

1. Sample poses: every particle's twist is the odometry plus ``OdometryModel`` noise, and
   ``core.motion.integrate_pose`` moves all particles at once.
2. Update maps: births from the previous scan's unexplained measurements (``gmphd``'s
   rule), then the GM-PHD update of eqs 30-32, batched over the in-view components of all
   particles (one measurement prediction over the concatenated components with a particle
   index; the per-particle sums of eq 32 are segment sums), then ``reduce``.
3. Weight (log domain), 4. resample (systematic) when ESS < ``ess_threshold * N``.

The two knobs (the benchmark's 2 x 2 ablation separates them):

- ``transform``: ``"ekf"`` linearises the range-bearing model (analytic Jacobians),
  ``"srckf"`` uses the square-root cubature rule (``filters``).
- ``pose_spread``: ``"none"`` treats each particle's pose as exact (the map update is the
  known-pose GM-PHD update, identical to ``GaussianMixturePHD.update``). ``"predictive"``
  (eqs 16-19): the pose square root of each particle is the SR cubature of the odometry
  noise through the motion model, ``c = [X_{k-1}; u]``, ``S_c = diag(0, S_Q)`` (the
  particle's previous pose is a sample, so its block is 0), ``n_c = 5`` points
  ``C_l = S_c xi_l + c`` through ``integrate_pose``, ``S_k|k-1 = tria(Err)`` (eq 19; the
  heading by circular mean and wrapped deviations). The measurement prediction (eqs
  20-24 for the weight, 33-39 for the map) then runs over the joint ``[pose; landmark]``
  Gaussian with ``S = diag(S_k|k-1, S_m)`` centred on the sampled pose, so ``S_zz`` holds
  the pose uncertainty; the landmark update (eqs 40-45) takes the landmark rows of the
  joint deviations (``X_dev``) and of ``P_xz``. The pose square root comes from the same
  cubature for both transforms (only the measurement step is linearised by ``"ekf"``).

RB-PHD-SLAM = ``ekf`` + ``none``; SRCKF-PHD-SLAM = ``srckf`` + ``predictive``.

Particle weight, ``weighting="single_feature"`` (the default; Mullane's single-feature
strategy, the seed's eqs 15 and 25-27). With ``m̄`` the heaviest in-view component of the
particle's predicted map (the one most likely to be a landmark, hence the best-conditioned
ratio)::

    g(Z | X) ~ [(1 - P_D) kappa^|Z| + P_D sum_z kappa^(|Z|-1) g(z | m̄, X)]
               x v_k|k-1(m̄) / v_k(m̄) x exp(m_k - m_k|k-1 - lambda)

``g(z | m̄, X) = N(z; h(m̄, X), R)`` is the likelihood of ``z`` given a landmark exactly at
``m̄`` (with ``"predictive"``, integrated over the particle's pose spread by the same
transform, eqs 20-24: ``_point_likelihood``). This is Mullane's identity ``g(Z | X) = f(Z |
M, X) f(M | Z_1:k-1, X) / f(M | Z_1:k, X)`` at ``M = {m̄}``, exact for any ``m̄``: for one
Gaussian component the PHD ratio times the point likelihood is the predictive ``q(z) = N(z;
z_hat, S_zz S_zz^T)``. (``q(z)`` in place of ``g(z | m̄, X)`` beside the ratio would give
``q^2 / g``, which rewards particles whose residual is large against the sharp ``R``.) ``v_k|k-1``
is the predicted PHD (with births), ``v_k`` the updated one before pruning, both evaluated
as mixtures at ``m̄``'s mean; ``m`` their masses. We drop the factors all particles share,
``kappa^(|Z|-1)`` (1 for an empty scan) and ``exp(-lambda)``, which also keeps the weight
defined for ``kappa = 0``. When no component is in view, the empty-set strategy ``g ~
kappa^|Z| exp(m_k - m_k|k-1 - lambda)``, on the same scale (times ``kappa`` when ``|Z| >=
1``).

Our reading of the garbled OCR (eqs 25-27). Eq 25 reads ``A = (1 - P_D) c(z)^|Z| + P_D
w^(i,j) sum_z c(z)^(|Z|-1) N(z; z_hat, P_zz)``; we read the ``w^(i,j)`` as the OCR
pulling in the component index (the single-feature likelihood is that of *one* feature
present with certainty, Mullane's eq, so a weight factor does not belong there; with it
the particle weight would favour particles by their map's mass twice), and the Gaussian as
the measurement likelihood at the feature (above). Eq 26 reads ``B = exp(m_k|k-1 - m_k +
lambda) ...`` with the rest lost; we take Mullane's ``Gamma = exp(m_k|k-1 - m_k + lambda)
v_k(m̄) / v_k|k-1(m̄)`` (the seed's eq 15 spells the same), and eq 27 as ``eta_k = A / B
eta_k-1``.

The single-feature weight carries the information of one landmark per scan. Our option
``weighting="scan"`` (not the seed's) uses the whole scan: the PHD predictive likelihood
``sum_z log(kappa + nu + sum_j P_D,j w_j q_j(z)) + m_k - m_k|k-1`` (the single-cluster PHD
weight of Lee, Clark and Salvi 2013, with ``lambda`` and the other shared terms dropped).
``nu = birth_weight P_D / (max_range fov)`` (ours) is the intensity of a landmark not yet in
the map, so a first detection does not zero every particle's weight when ``kappa = 0``.

A particle whose log-weight is ``-inf`` (e.g. ``kappa = 0`` and a measurement nothing
explains) has weight 0; if every particle's is ``-inf`` or not finite, the weights are
reset to uniform and ``SLAMEstimate.weight_resets`` counts it (no NaN is produced).

Estimate (ours): the pose is the weighted mean (heading by circular mean); the map is the
extracted map (``GaussianMixturePHD.extract``, weight > 0.6) of the highest-weight
particle (a weighted mixture of maps would blur landmarks across particles); the count is
the weighted mean of the particles' expected counts (reduced mixture masses). All taken
after weighting and before resampling.

Example::

    run = Scenario(seed=0).run()
    slam = PHDSLAM(50, RangeBearingSensor(), OdometryModel(), seed=0)
    slam.reset(run.poses[0])
    for k in range(run.num_steps):
        est = slam.step(run.odometry[k], run.dt, run.scans[k])
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.motion import integrate_pose
from navzoo.estimators.filters import (
    cubature_points,
    ekf_measurement,
    ekf_update,
    kalman_gain,
    range_bearing,
    range_bearing_jacobians,
    solve_lower,
    tria,
)

from .cubature_step import srckf_landmark_step
from .gmphd import GaussianMixture, GaussianMixturePHD, _finite
from .innovation import detection_weights, innovations
from .models import OdometryModel, RangeBearingSensor
from .segments import gather_segments, segment_logsumexp, segment_sums

__all__ = ["PHDSLAM", "SLAMEstimate"]

_LOG_2PI = math.log(2.0 * math.pi)
_TRANSFORMS = ("srckf", "ekf")
_POSE_SPREADS = ("predictive", "none")
_WEIGHTINGS = ("single_feature", "scan")


class SLAMEstimate(NamedTuple):
    """What ``PHDSLAM.step`` returns.

    ``pose`` (3,): weighted mean (circular mean of heading); ``map`` (K, 2): the
    highest-weight particle's extracted landmarks; ``count``: the weighted expected
    landmark count; ``ess``: effective sample size ``1 / sum w^2`` before resampling;
    ``resampled``: whether this step resampled; ``weight_resets``: how many steps so far
    found every log-weight ``-inf`` and reset to uniform; ``particle_poses`` (N, 3) and
    ``weights`` (N,) (normalised) before resampling.
    """

    pose: np.ndarray
    map: np.ndarray
    count: float
    ess: float
    resampled: bool
    weight_resets: int
    particle_poses: np.ndarray
    weights: np.ndarray


class _Batch(NamedTuple):
    """The batched map update of all particles (see ``PHDSLAM._update_maps``)."""

    posterior: GaussianMixture  # every particle's updated map, back to back
    offsets: np.ndarray  # (N + 1,)
    log_weight_increment: np.ndarray
    unexplained: np.ndarray  # (M, N)


class PHDSLAM:
    """PHD-SLAM particle filter (see the module docstring).

    ``num_particles`` >= 1; ``sensor`` a ``RangeBearingSensor``; ``odometry`` an
    ``OdometryModel``; ``transform`` ``"srckf"`` or ``"ekf"``; ``pose_spread``
    ``"predictive"`` or ``"none"``; ``ess_threshold`` in (0, 1]; ``seed`` for the one
    ``np.random.Generator``. ``phd`` optionally sets the map's birth / reduction parameters
    (its sensor and transform are replaced by ours); ``weighting`` ``"single_feature"``
    (Mullane's, the default) or ``"scan"`` (the whole scan's PHD likelihood). Bad values raise ``ValueError``
    naming them. The filter starts reset at the origin; call ``reset(pose0)``.
    """

    def __init__(self, num_particles: int, sensor: RangeBearingSensor, odometry: OdometryModel,
                 transform: str = "srckf", pose_spread: str = "predictive", ess_threshold: float = 0.5,
                 seed: int | None = None, phd: GaussianMixturePHD | None = None,
                 weighting: str = "single_feature") -> None:
        if isinstance(num_particles, bool) or not isinstance(num_particles, (int, np.integer)) or num_particles < 1:
            raise ValueError(f"num_particles={num_particles!r} must be an integer >= 1")
        if not isinstance(sensor, RangeBearingSensor):
            raise ValueError(f"sensor={sensor!r} must be a RangeBearingSensor")
        if not isinstance(odometry, OdometryModel):
            raise ValueError(f"odometry={odometry!r} must be an OdometryModel")
        if transform not in _TRANSFORMS:
            raise ValueError(f"transform={transform!r} is not one of {list(_TRANSFORMS)}")
        if pose_spread not in _POSE_SPREADS:
            raise ValueError(f"pose_spread={pose_spread!r} is not one of {list(_POSE_SPREADS)}")
        if isinstance(ess_threshold, bool) or not (isinstance(ess_threshold, (int, float, np.floating))
                                                   and 0.0 < ess_threshold <= 1.0):
            raise ValueError(f"ess_threshold={ess_threshold!r} must lie in (0, 1]")
        if phd is not None and not isinstance(phd, GaussianMixturePHD):
            raise ValueError(f"phd={phd!r} must be a GaussianMixturePHD or None")
        self.num_particles = int(num_particles)
        self.sensor = sensor
        self.odometry = odometry
        self.transform = transform
        self.pose_spread = pose_spread
        self.ess_threshold = float(ess_threshold)
        if weighting not in _WEIGHTINGS:
            raise ValueError(f"weighting={weighting!r} is not one of {list(_WEIGHTINGS)}")
        self.weighting = weighting
        base = phd if phd is not None else GaussianMixturePHD()
        self.phd = dataclasses.replace(base, sensor=sensor, transform=transform)
        self._rng = np.random.default_rng(seed)
        self.reset(np.zeros(3))

    # -- state -----------------------------------------------------------------------
    def reset(self, pose0) -> None:
        """All particles at ``pose0`` (3,), empty maps, uniform weights, no pending births."""
        pose0 = _finite(pose0, "pose0")
        if pose0.shape != (3,):
            raise ValueError(f"pose0 must have shape (3,), got {pose0.shape}")
        N = self.num_particles
        self.poses = np.tile(pose0, (N, 1))
        self.poses[:, 2] = wrap_angle(self.poses[:, 2])
        self._map = GaussianMixture.empty()  # every particle's map, back to back
        self._offsets = np.zeros(N + 1, dtype=np.int64)  # particle p owns _offsets[p]:_offsets[p + 1]
        self.log_weights = np.zeros(N)
        self.weight_resets = 0
        self._birth_poses = self.poses.copy()
        self._birth_scan = np.zeros((0, 2))
        self._birth_rows = np.zeros((0, N), dtype=bool)

    @property
    def maps(self) -> list[GaussianMixture]:
        """Each particle's GM-PHD map (copies of slices of the back-to-back store)."""
        return [self._map.select(slice(self._offsets[p], self._offsets[p + 1])) for p in range(self.num_particles)]

    # -- one scan --------------------------------------------------------------------
    def step(self, odometry, dt: float, scan) -> SLAMEstimate:
        """One cycle with the odometry twist ``(v, w)`` held over ``dt`` (> 0 s) and the scan
        (M, 2) of (range, bearing) taken at the end of the move."""
        u = _finite(odometry, "odometry")
        if u.shape != (2,):
            raise ValueError(f"odometry must have shape (2,) = (v, w), got {u.shape}")
        if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)) \
                or not math.isfinite(dt) or dt <= 0.0:
            raise ValueError(f"dt={dt!r} must be a finite number > 0")
        Z = _scan(scan)
        dt = float(dt)
        N = self.num_particles

        # 1. sample poses (and, for "predictive", each particle's pose square root)
        v, w = self.odometry.sample(u[0], u[1], self._rng, n=N)
        prev = self.poses
        poses = integrate_pose(prev, v, w, dt)
        S_pose = self._pose_sqrt(prev, u, dt) if self.pose_spread == "predictive" else None

        # 2. births from the previous scan, then the batched update and reduction
        prior, prior_offsets = self._with_births()
        batch = self._update_maps(prior, prior_offsets, poses, S_pose, Z)
        reduced, offsets = self.phd.reduce_batch(batch.posterior, batch.offsets)

        # 3. weights
        log_w = self.log_weights + batch.log_weight_increment
        log_w = np.where(np.isnan(log_w), -np.inf, log_w)
        if not np.isfinite(log_w).any() or np.isposinf(log_w).any():
            # no particle explains the scan (or the weights broke): start over uniform
            log_w = np.zeros(N)
            self.weight_resets += 1
        weights = np.exp(log_w - log_w.max())
        weights /= weights.sum()
        ess = float(1.0 / np.sum(weights * weights))

        counts = segment_sums(reduced.weights, offsets)
        best = int(np.argmax(weights))
        estimate = SLAMEstimate(
            pose=_weighted_pose(poses, weights),
            map=self.phd.extract(reduced.select(slice(offsets[best], offsets[best + 1]))),
            count=float(weights @ counts),
            ess=ess,
            resampled=False,
            weight_resets=self.weight_resets,
            particle_poses=poses.copy(),
            weights=weights.copy(),
        )

        # 4. resample
        log_w = np.log(np.maximum(weights, np.finfo(float).tiny))
        keep = np.arange(N)
        if ess < self.ess_threshold * N:
            keep = _systematic(weights, self._rng)
            log_w = np.zeros(N)
            estimate = estimate._replace(resampled=True)
        self.poses = poses[keep]
        self._map, self._offsets = gather_segments(reduced, offsets, keep)
        self.log_weights = log_w
        self._birth_poses = self.poses.copy()
        self._birth_scan = Z
        self._birth_rows = batch.unexplained[:, keep]
        return estimate

    def _with_births(self) -> tuple[GaussianMixture, np.ndarray]:
        """Every particle's map followed by its births from the previous scan's unexplained
        rows (at the particle's pose then), back to back, and the offsets."""
        p_idx, m_idx = np.nonzero(self._birth_rows.T)  # particle-major, scan order within one
        if not len(p_idx):
            return self._map, self._offsets
        births = self.phd.birth_batch(self._birth_poses[p_idx], self._birth_scan[m_idx])
        N = self.num_particles
        pid = np.concatenate([np.repeat(np.arange(N), np.diff(self._offsets)), p_idx])
        order = np.argsort(pid, kind="stable")  # each particle's components, then its births
        sizes = np.bincount(pid, minlength=N)
        merged = self._map.concatenate(births).select(order)
        return merged, np.concatenate([[0], np.cumsum(sizes)])

    # -- pose cubature (eqs 16-19) ---------------------------------------------------
    def _pose_sqrt(self, prev: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """Square roots (N, 3, 3) of the predicted pose of each particle: the 2 n_c cubature
        points of ``[X_k-1; u]`` with factor ``diag(0, S_Q)`` through the motion model."""
        N = len(prev)
        S_c = np.zeros((5, 5))
        S_c[3:, 3:] = self.odometry.noise_sqrt
        c = np.concatenate([prev, np.broadcast_to(u, (N, 2))], axis=1)
        pts = cubature_points(c, np.broadcast_to(S_c, (N, 5, 5)))  # (N, 10, 5)
        X = integrate_pose(pts[..., :3], pts[..., 3], pts[..., 4], dt)
        mean = X.mean(axis=1)
        mean[:, 2] = np.arctan2(np.sin(X[..., 2]).mean(axis=1), np.cos(X[..., 2]).mean(axis=1))
        dev = X - mean[:, None, :]
        dev[..., 2] = wrap_angle(dev[..., 2])
        return tria(np.swapaxes(dev, 1, 2) / math.sqrt(pts.shape[1]))

    # -- the batched GM-PHD update and the weight ------------------------------------
    def _update_maps(self, prior: GaussianMixture, offsets: np.ndarray, poses: np.ndarray, S_pose,
                     Z: np.ndarray) -> _Batch:
        """Eqs 30-32 for every particle's map at once (``prior`` back to back, delimited by
        ``offsets``), and each particle's log-weight increment.

        The posterior holds the components a reduction keeps: since ``reduce`` prunes first
        and pruning looks at each weight alone, detected components lighter than
        ``prune_threshold`` are left out here (the reduced maps are the same); the particle
        weight uses every one of them."""
        sensor, phd = self.sensor, self.phd
        N, M = len(offsets) - 1, len(Z)
        sizes = np.diff(offsets)
        pid = np.repeat(np.arange(N), sizes)
        w, mu, S = prior
        rb = range_bearing(poses[pid], mu)
        in_view = (np.abs(rb[:, 1]) <= 0.5 * sensor.fov) & (rb[:, 0] <= sensor.max_range + sensor.range_buffer)
        band = in_view & (rb[:, 0] > sensor.max_range - sensor.range_buffer) & (w >= phd.extract_threshold)
        view = np.flatnonzero(in_view)  # sorted, so grouped by particle
        pv = pid[view]
        K = len(view)
        view_sizes = np.bincount(pv, minlength=N)
        view_offsets = np.concatenate([[0], np.cumsum(view_sizes)])
        p_d = sensor.p_d
        kappa = sensor.clutter_intensity
        log_kappa = math.log(kappa) if kappa > 0.0 else -math.inf
        # m-bar of the single-feature weight: the heaviest in-view component of each particle
        has = view_sizes > 0
        order = np.lexsort((-w[view], pv))  # by particle, heaviest first
        chosen = order[view_offsets[:-1][has]]  # index into the view list, one per particle with a view
        slot = np.full(N, -1)
        slot[has] = np.arange(len(chosen))
        m_bar = mu[view[chosen]]  # (P, 2)

        if K:
            new_means, new_S, log_q, S_zz, log_post_det = self._kalman(
                mu[view], S[view], poses[pv], None if S_pose is None else S_pose[pv], Z, m_bar[slot[pv]])
        else:
            new_means, new_S, log_q, S_zz = np.zeros((M, 0, 2)), np.zeros((0, 2, 2)), np.zeros((M, 0)), None
            log_post_det = np.zeros((M, 0))
        with np.errstate(divide="ignore"):
            log_pd_w = np.log(p_d * w[view])
        _, log_det_w, w_det, det_post = detection_weights(log_q, log_pd_w, view_offsets, log_kappa, log_post_det)
        w_miss = w.copy()
        w_miss[view] *= 1.0 - p_d
        if band.any():  # gmphd's band rule: the unclaimed part of p_d w stays on a mapped landmark
            unclaimed = p_d * w[view] - w_det.sum(axis=0)
            w_miss[view] += np.where(band[view], np.maximum(unclaimed, 0.0), 0.0)

        # the posterior of particle p: its J_p missed-detection components (prior order), then
        # for each measurement in scan order its updated in-view components heavy enough to stay
        kept = w_det >= phd.prune_threshold  # (M, K)
        kept_m, kept_k = np.nonzero(kept)
        order_det = np.lexsort((kept_k, kept_m, pv[kept_k]))  # particle, then measurement, then component
        kept_m, kept_k = kept_m[order_det], kept_k[order_det]
        det_sizes = np.bincount(pv[kept_k], minlength=N)
        post_sizes = sizes + det_sizes
        post_offsets = np.concatenate([[0], np.cumsum(post_sizes)])
        T = int(post_offsets[-1])
        post_w, post_mu, post_S = np.empty(T), np.empty((T, 2)), np.empty((T, 2, 2))
        miss_at = post_offsets[pid] + np.arange(len(w)) - offsets[pid]
        post_w[miss_at], post_mu[miss_at], post_S[miss_at] = w_miss, mu, S
        if len(kept_k):
            det_offsets = np.concatenate([[0], np.cumsum(det_sizes)])
            kp = pv[kept_k]
            det_at = post_offsets[kp] + sizes[kp] + np.arange(len(kept_k)) - det_offsets[kp]
            post_w[det_at] = w_det[kept_m, kept_k]
            post_mu[det_at] = new_means[kept_m, kept_k]
            post_S[det_at] = new_S[kept_k]
        posterior = GaussianMixture(post_w, post_mu, post_S)

        if K:  # births: measurements no in-view component of the particle gates
            log_det = 2.0 * np.log(np.diagonal(S_zz, axis1=-2, axis2=-1)).sum(axis=-1)
            gated = (-2.0 * log_q - log_det - 2.0 * _LOG_2PI) <= phd.birth_gate
            nonempty = np.flatnonzero(view_sizes > 0)
            explained = np.zeros((M, N), dtype=bool)
            if M:
                explained[:, nonempty] = np.logical_or.reduceat(gated, view_offsets[nonempty], axis=1)
        else:
            explained = np.zeros((M, N), dtype=bool)
        unexplained = ~explained & (Z[:, 0] <= sensor.max_range - sensor.range_buffer)[:, None]

        if self.weighting == "scan":
            return _Batch(posterior, post_offsets, self._scan_increment(log_q, log_pd_w, view_offsets, w, pid, w_miss,
                                                                        pv, w_det, M), unexplained)
        parts = np.flatnonzero(has)
        log_f = self._point_likelihood(m_bar, poses[parts], None if S_pose is None else S_pose[parts], Z)
        increment = self._log_weight_increment(w, mu, S, pid, w_miss, pv, view_sizes, log_f, w_det, det_post,
                                               slot, m_bar, log_kappa, M)
        return _Batch(posterior, post_offsets, increment, unexplained)

    def _scan_increment(self, log_q, log_pd_w, view_offsets, w, pid, w_miss, pv, w_det, M):
        """``weighting="scan"``: the PHD predictive likelihood of the whole scan, ``sum_z log(kappa
        + nu + sum_j P_D w_j q_j(z)) + m_k - m_k|k-1`` (module docstring)."""
        N = len(view_offsets) - 1
        nu = self.phd.birth_weight * self.sensor.p_d / (self.sensor.max_range * self.sensor.fov)
        log_den = detection_weights(log_q, log_pd_w, view_offsets, math.log(self.sensor.clutter_intensity + nu),
                                    np.zeros_like(log_q))[0]
        prior_mass = np.bincount(pid, weights=w, minlength=N)
        post_mass = np.bincount(pid, weights=w_miss, minlength=N) + np.bincount(pv, weights=w_det.sum(axis=0),
                                                                                minlength=N)
        return log_den.sum(axis=0) + post_mass - prior_mass

    def _kalman(self, mu, S, poses, S_pose, Z, points):
        """Measurement prediction of the K in-view components (each with its particle's pose)
        and the update against all M measurements: means (M, K, 2), factors (K, 2, 2),
        ``log q`` (M, K), ``S_zz`` (K, 2, 2), and the updated Gaussians' log-densities at
        ``points`` (K, 2) (M, K). The factors and gains once per component (the SRCKF by
        ``cubature_step``, the EKF by ``filters``), the M x K pairs by ``innovation``."""
        S_R = self.sensor.S_R
        if self.transform == "srckf":
            z_hat, S_zz, gain, new_S = srckf_landmark_step(poses, S_pose, mu, S, S_R)
        else:
            pred, X_dev, P_xz = self._ekf_prediction(mu, S, poses, S_pose)
            # the z-independent part once per component (the measurement is the prediction itself)
            _, new_S, _ = ekf_update(mu, S, pred.z_hat, pred.z_hat, pred.S_zz, P_xz, S_R, pred.Z_dev, X_dev=X_dev,
                                     angle_dims=(1,))
            z_hat, S_zz, gain = pred.z_hat, pred.S_zz, kalman_gain(pred.S_zz, P_xz)
        log_q, means, log_post = innovations(Z, z_hat, S_zz, gain, mu, new_S, points)
        return means, new_S, log_q, S_zz, log_post

    def _ekf_prediction(self, mu, S, poses, S_pose):
        """The linearised measurement prediction of landmarks ``N(mu, S S^T)``, over the joint
        ``[pose; landmark]`` Gaussian when ``S_pose`` is given: ``(prediction, X_dev, P_xz)``
        with the landmark rows of the deviations and of the cross covariance."""
        S_R = self.sensor.S_R
        if S_pose is None:
            pred = ekf_measurement(lambda x: range_bearing(poses, x), lambda x: range_bearing_jacobians(poses, x)[0],
                                   mu, S, S_R, angle_dims=(1,))
            return pred, None, pred.P_xz
        K = len(mu)
        x = np.concatenate([poses, mu], axis=1)
        S_j = np.zeros((K, 5, 5))
        S_j[:, :3, :3] = S_pose
        S_j[:, 3:, 3:] = S

        def jacobian(xx):
            J_l, J_p = range_bearing_jacobians(xx[..., :3], xx[..., 3:])
            return np.concatenate([J_p, J_l], axis=-1)

        pred = ekf_measurement(lambda xx: range_bearing(xx[..., :3], xx[..., 3:]), jacobian, x, S_j, S_R,
                               angle_dims=(1,))
        return pred, S_j[:, 3:, :], pred.P_xz[:, 3:, :]

    def _point_likelihood(self, m_bar, poses, S_pose, Z):
        """``log g(z | m̄, X)`` (M, P): the measurement likelihood of each scan row given the
        landmark exactly at ``m̄`` (P, 2), for each particle's pose (P, 3); with
        ``"predictive"`` integrated over the particle's pose spread (the landmark factor is
        0), by the same transform as the map update (eqs 20-24)."""
        P = len(m_bar)
        zero = np.zeros((P, 2, 2))
        if self.transform == "srckf":
            z_hat, S_zz, _, _ = srckf_landmark_step(poses, S_pose, m_bar, zero, self.sensor.S_R)
        else:
            pred = self._ekf_prediction(m_bar, zero, poses, S_pose)[0]
            z_hat, S_zz = pred.z_hat, pred.S_zz
        unit = np.broadcast_to(np.eye(2), (P, 2, 2))
        return innovations(Z, z_hat, S_zz, zero, m_bar, unit, m_bar)[0]

    def _log_weight_increment(self, w, mu, S, pid, w_miss, pv, view_sizes, log_f, w_det, det_post, slot, m_bar,
                              log_kappa, M):
        """Single-feature strategy per particle (empty-set where nothing is in view), with
        the shared factors ``kappa^(|Z|-1)`` and ``exp(-lambda)`` dropped (module docstring)."""
        N = len(view_sizes)
        p_d = self.sensor.p_d
        prior_mass = np.bincount(pid, weights=w, minlength=N)
        post_mass = np.bincount(pid, weights=w_miss, minlength=N) + np.bincount(pv, weights=w_det.sum(axis=0),
                                                                                minlength=N)
        delta_mass = post_mass - prior_mass
        empty = delta_mass + (log_kappa if M else 0.0)
        parts = np.flatnonzero(view_sizes > 0)
        if not len(parts):
            return empty
        with np.errstate(divide="ignore"):
            log_miss = math.log(1.0 - p_d) if p_d < 1.0 else -math.inf
            log_pd = math.log(p_d) if p_d > 0.0 else -math.inf
            if M:
                lq = log_f  # (M, P): log g(z | m̄, X) of each particle with a view
                top = lq.max(axis=0)
                log_sum_q = top + np.log(np.exp(lq - top).sum(axis=0))
                log_A = np.logaddexp(log_miss + log_kappa, log_pd + log_sum_q)
            else:
                log_A = np.full(len(parts), log_miss)
        # prior PHD at m̄: every prior component of those particles
        sel = slot[pid] >= 0
        lp_terms = _log_gauss(m_bar[slot[pid[sel]]], mu[sel], S[sel])
        with np.errstate(divide="ignore"):
            log_prior = segment_logsumexp(np.log(w[sel]) + lp_terms, slot[pid[sel]], len(parts))
            miss_terms = np.log(w_miss[sel]) + lp_terms
        # posterior PHD at m̄: missed-detection components (same Gaussians) and detected ones
        log_post = np.logaddexp(segment_logsumexp(miss_terms, slot[pid[sel]], len(parts)), det_post[parts])
        with np.errstate(invalid="ignore"):
            single = np.where(np.isneginf(log_A), -np.inf, log_A + log_prior - log_post)
        single = np.where(np.isnan(single), -np.inf, single)
        out = empty.copy()
        out[parts] = single + delta_mass[parts]
        return out


# -- helpers ---------------------------------------------------------------------------
def _log_gauss(x: np.ndarray, mean: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``log N(x; mean, S S^T)`` for 2-D points, batched (a singular factor gives ``-inf``)."""
    d = (x - mean)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        y = solve_lower(np.broadcast_to(S, d.shape[:-2] + (2, 2)), d)[..., 0]
        log_det = np.log(np.diagonal(S, axis1=-2, axis2=-1)).sum(axis=-1)
        out = -0.5 * np.sum(y * y, axis=-1) - log_det - _LOG_2PI
    return np.where(np.isnan(out), -np.inf, out)


def _weighted_pose(poses: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted mean pose with the circular mean of the headings."""
    xy = weights @ poses[:, :2]
    heading = math.atan2(float(weights @ np.sin(poses[:, 2])), float(weights @ np.cos(poses[:, 2])))
    return np.array([xy[0], xy[1], heading])


def _systematic(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Systematic resampling: indices (N,) of the particles kept."""
    N = len(weights)
    positions = (rng.random() + np.arange(N)) / N
    cum = np.cumsum(weights)
    cum[-1] = 1.0
    return np.searchsorted(cum, positions, side="right").clip(0, N - 1)


def _scan(scan) -> np.ndarray:
    arr = _finite(scan, "scan")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"scan must have shape (M, 2) of (range, bearing), got {arr.shape}")
    if (arr[:, 0] < 0.0).any():
        raise ValueError("scan holds a negative range")
    out = arr.copy()
    out[:, 1] = wrap_angle(out[:, 1])
    return out
