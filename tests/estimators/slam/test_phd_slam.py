"""PHD-SLAM (``navzoo.estimators.slam.phd_slam``): the batched map update against the known-pose
GM-PHD update, the particle weight against a per-particle brute force, and the filter's contract.

Seeds: 9001 is a test seed (the benchmark's evaluation seeds are not used here); the bounds
below were measured on it and are loose on purpose.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from navzoo.core.motion import integrate_pose
from navzoo.estimators.slam import OdometryModel, RangeBearingSensor, Scenario, ScenarioConfig
from navzoo.estimators.slam.gmphd import GaussianMixture, GaussianMixturePHD
from navzoo.estimators.slam.phd_slam import PHDSLAM

TEST_SEED = 9001
VARIANTS = [("ekf", "none"), ("srckf", "predictive")]


def _models(cfg: ScenarioConfig):
    sensor = RangeBearingSensor(max_range=cfg.max_range, fov=cfg.fov, sigma_r=max(cfg.sigma_range, 1e-9),
                                sigma_b=max(cfg.sigma_bearing, 1e-9), p_d=cfg.p_d, clutter_rate=cfg.clutter_rate)
    return sensor, OdometryModel(cfg.sigma_v, cfg.sigma_w)


def _run_filter(run, n, transform, pose_spread, steps, seed=0):
    sensor, odo = _models(run.config)
    slam = PHDSLAM(n, sensor, odo, transform=transform, pose_spread=pose_spread, seed=seed)
    slam.reset(run.poses[0])
    return slam, [slam.step(run.odometry[k], run.dt, run.scans[k]) for k in range(steps)]


def _update(slam, maps, poses, S_pose, Z):
    """``PHDSLAM._update_maps`` of a list of per-particle maps (stored back to back)."""
    stacked = GaussianMixture(*(np.concatenate(parts) for parts in zip(*maps)))
    offsets = np.concatenate([[0], np.cumsum([len(m) for m in maps])])
    return slam._update_maps(stacked, offsets, poses, S_pose, Z)


def _posterior(batch, p):
    return batch.posterior.select(slice(batch.offsets[p], batch.offsets[p + 1]))


def _posteriors(batch):
    return [_posterior(batch, p) for p in range(len(batch.offsets) - 1)]


@pytest.fixture(scope="module")
def default_run():
    return Scenario(seed=TEST_SEED).run()


def _random_maps(rng, n_particles, pose):
    maps = []
    for _ in range(n_particles):
        J = int(rng.integers(1, 9))
        r = rng.uniform(3.0, 28.0, J)
        b = rng.uniform(-1.4, 1.4, J)
        means = pose[:2] + r[:, None] * np.column_stack([np.cos(pose[2] + b), np.sin(pose[2] + b)])
        means[: J // 3] += 40.0  # some out of view
        A = rng.normal(size=(J, 2, 2)) * 0.3
        covs = A @ np.swapaxes(A, 1, 2) + 0.05 * np.eye(2)
        maps.append(GaussianMixture.checked(rng.uniform(0.05, 1.2, J), means, np.linalg.cholesky(covs)))
    return maps


def _scan_near(rng, maps, pose, clutter=3):
    pts = np.concatenate([m.means for m in maps])[:6]
    d = pts - pose[:2]
    z = np.column_stack([np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0]) - pose[2]])
    z = z[(z[:, 0] < 28.0) & (np.abs(z[:, 1]) < 1.5)] + rng.normal(scale=0.2, size=(1, 2)) * [1.0, 0.02]
    return np.concatenate([z, np.column_stack([rng.uniform(0, 30, clutter), rng.uniform(-1.5, 1.5, clutter)])])


# -- the map update and the weight against oracles --------------------------------------
@pytest.mark.parametrize("transform", ["srckf", "ekf"])
def test_known_pose_update_equals_gmphd_update(transform):
    rng = np.random.default_rng(1)
    pose = np.array([1.0, -2.0, 0.4])
    slam = PHDSLAM(6, RangeBearingSensor(), OdometryModel(), transform=transform, pose_spread="none", seed=0)
    maps = _random_maps(rng, 6, pose)
    Z = _scan_near(rng, maps, pose)
    poses = pose + rng.normal(scale=0.05, size=(6, 3))
    batch = _update(slam, maps, poses, None, Z)
    for p in range(6):
        ref = slam.phd.update(maps[p], poses[p], Z)
        # every missed-detection component, and the detected ones a reduction does not prune
        keep = (np.arange(len(ref.mixture)) < len(maps[p])) | (ref.mixture.weights >= slam.phd.prune_threshold)
        assert (~keep).any()  # the case drops some, so the rule is exercised
        for a, b in zip(_posterior(batch, p), ref.mixture.select(keep)):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
        np.testing.assert_array_equal(batch.unexplained[:, p], ref.unexplained)
        for a, b in zip(slam.phd.reduce(_posterior(batch, p)), slam.phd.reduce(ref.mixture)):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def _brute_force_increment(phd, sensor, mix, pose, Z):
    """Single-feature (or empty-set) log-weight increment of one particle, full covariances."""
    upd = phd.update(mix, pose, Z)
    delta = upd.posterior_count - upd.prior_count
    kappa, M = sensor.clutter_intensity, len(Z)
    if not upd.in_view.any():
        return delta + (math.log(kappa) if M else 0.0)
    view = np.flatnonzero(upd.in_view)
    j = view[np.argmax(mix.weights[view])]
    m_bar = mix.means[j]
    # the likelihood of each z given the landmark exactly at m-bar: N(z; h(m-bar, pose), R)
    R = sensor.S_R @ sensor.S_R.T
    h = np.array([np.hypot(*(m_bar - pose[:2])), np.arctan2(*(m_bar - pose[:2])[::-1]) - pose[2]])
    nu = Z - h
    nu[:, 1] = (nu[:, 1] + np.pi) % (2 * np.pi) - np.pi
    g = multivariate_normal(np.zeros(2), R).pdf(nu) if M else np.zeros(0)
    A = (1 - sensor.p_d) * (kappa if M else 1.0) + sensor.p_d * np.sum(g)

    def density(m):
        return sum(w * multivariate_normal(mu, S @ S.T).pdf(m_bar) for w, mu, S in zip(*m) if w > 0)

    return math.log(A) + math.log(density(mix)) - math.log(density(upd.mixture)) + delta


@pytest.mark.parametrize("transform", ["srckf", "ekf"])
def test_weight_increment_equals_brute_force(transform):
    rng = np.random.default_rng(2)
    pose = np.array([0.0, 0.0, -0.3])
    sensor = RangeBearingSensor()
    slam = PHDSLAM(5, sensor, OdometryModel(), transform=transform, pose_spread="none", seed=0)
    maps = _random_maps(rng, 5, pose)
    maps[0] = GaussianMixture.empty()  # the empty-set strategy
    Z = _scan_near(rng, maps, pose)
    poses = np.tile(pose, (5, 1))
    batch = _update(slam, maps, poses, None, Z)
    ref = [_brute_force_increment(slam.phd, sensor, maps[p], pose, Z) for p in range(5)]
    np.testing.assert_allclose(batch.log_weight_increment, ref, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("transform", ["srckf", "ekf"])
def test_scan_weight_is_the_phd_likelihood_of_the_whole_scan(transform):
    rng = np.random.default_rng(4)
    pose = np.array([0.5, 0.0, 0.2])
    sensor = RangeBearingSensor(clutter_rate=0.0)  # kappa = 0: nu alone keeps unexplained rows finite
    slam = PHDSLAM(4, sensor, OdometryModel(), transform=transform, pose_spread="none", seed=0, weighting="scan")
    maps = _random_maps(rng, 4, pose)
    maps[1] = GaussianMixture.empty()
    Z = np.vstack([_scan_near(rng, maps, pose), [[12.0, 1.0]]])  # a row no component explains
    batch = _update(slam, maps, np.tile(pose, (4, 1)), None, Z)
    nu = slam.phd.birth_weight * sensor.p_d / (sensor.max_range * sensor.fov)
    for p in range(4):
        upd = slam.phd.update(maps[p], pose, Z)
        w_view = maps[p].weights[upd.in_view]
        den = nu + (sensor.p_d * w_view[None, :] * np.exp(upd.log_q)).sum(axis=1)
        ref = np.log(den).sum() + upd.posterior_count - upd.prior_count
        assert batch.log_weight_increment[p] == pytest.approx(ref, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("weighting", ["single_feature", "scan"])
def test_weights_peak_at_the_true_heading_on_a_known_map(weighting):
    cfg = ScenarioConfig(num_landmarks=300, clutter_rate=0.0, p_d=1.0)
    run = Scenario(cfg, seed=TEST_SEED).run()
    sensor, odo = _models(cfg)
    slam = PHDSLAM(9, sensor, odo, transform="ekf", pose_spread="none", seed=0, weighting=weighting)
    k = 50
    L = len(run.landmarks)
    known = GaussianMixture(np.ones(L), run.landmarks.copy(), np.tile(0.05 * np.eye(2), (L, 1, 1)))
    poses = np.tile(run.poses[k + 1], (9, 1))
    poses[:, 2] += np.radians(np.linspace(-4.0, 4.0, 9))
    inc = _update(slam, [known] * 9, poses, None, run.scans[k]).log_weight_increment
    assert abs(int(np.argmax(inc)) - 4) <= 1  # within 1 deg of the truth
    assert inc[4] - max(inc[0], inc[-1]) > (50.0 if weighting == "scan" else 3.0)  # the whole scan is sharper


def test_scan_weighting_beats_dead_reckoning_over_a_lap_segment():
    cfg = ScenarioConfig(clutter_rate=5.0)
    run = Scenario(cfg, seed=TEST_SEED + 1).run()
    sensor, odo = _models(cfg)
    slam = PHDSLAM(20, sensor, odo, transform="ekf", pose_spread="none", seed=0, weighting="scan")
    slam.reset(run.poses[0])
    steps = 250
    est = np.array([slam.step(run.odometry[k], run.dt, run.scans[k]).pose for k in range(steps)])
    dr = [run.poses[0]]
    for k in range(steps):
        dr.append(integrate_pose(dr[-1][None], run.odometry[k][:1], run.odometry[k][1:], run.dt)[0])
    err = np.linalg.norm(est[:, :2] - run.poses[1:steps + 1, :2], axis=1)
    dr_err = np.linalg.norm(np.array(dr[1:])[:, :2] - run.poses[1:steps + 1, :2], axis=1)
    assert np.sqrt(np.mean(err ** 2)) < 0.5 * np.sqrt(np.mean(dr_err ** 2))


def test_predictive_ekf_with_zero_pose_spread_equals_known_pose():
    rng = np.random.default_rng(3)
    pose = np.array([2.0, 1.0, 1.0])
    slam = PHDSLAM(4, RangeBearingSensor(), OdometryModel(), transform="ekf", pose_spread="predictive", seed=0)
    maps = _random_maps(rng, 4, pose)
    Z = _scan_near(rng, maps, pose)
    poses = np.tile(pose, (4, 1))
    a = _update(slam, maps, poses, np.zeros((4, 3, 3)), Z)
    b = _update(slam, maps, poses, None, Z)
    np.testing.assert_allclose(a.log_weight_increment, b.log_weight_increment, rtol=1e-9, atol=1e-9)
    for x, y in zip(_posteriors(a), _posteriors(b)):
        for u, v in zip(x, y):
            np.testing.assert_allclose(u, v, rtol=1e-9, atol=1e-12)


def test_pose_spread_widens_the_innovation_and_is_the_odometry_cubature():
    slam = PHDSLAM(3, RangeBearingSensor(), OdometryModel(0.1, math.radians(2.0)), seed=0)
    prev = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 2.0], [5.0, 5.0, -3.1]])
    S = slam._pose_sqrt(prev, np.array([1.0, 0.0]), 0.5)
    P = S @ np.swapaxes(S, 1, 2)
    # straight motion: position along the heading spreads by sigma_v dt, the heading by sigma_w dt
    np.testing.assert_allclose(P[0, 2, 2], (math.radians(2.0) * 0.5) ** 2, rtol=1e-12)
    assert P[0, 0, 0] == pytest.approx((0.1 * 0.5) ** 2, rel=1e-2)
    assert np.all(np.linalg.eigvalsh(P) > -1e-15)
    np.testing.assert_allclose(np.linalg.eigvalsh(P[1]), np.linalg.eigvalsh(P[0]), rtol=1e-6, atol=1e-15)


# -- the filter -----------------------------------------------------------------------
def test_same_seed_same_output(default_run):
    for transform, pose_spread in VARIANTS:
        _, a = _run_filter(default_run, 5, transform, pose_spread, 15, seed=7)
        _, b = _run_filter(default_run, 5, transform, pose_spread, 15, seed=7)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x.pose, y.pose)
            np.testing.assert_array_equal(x.map, y.map)
            np.testing.assert_array_equal(x.weights, y.weights)
            assert x.count == y.count


@pytest.mark.parametrize("transform,pose_spread", VARIANTS)
def test_exact_odometry_gives_the_true_pose(transform, pose_spread):
    cfg = ScenarioConfig(sigma_v=0.0, sigma_w_deg=0.0, sigma_range=1e-4, sigma_bearing_deg=1e-4)
    run = Scenario(cfg, seed=TEST_SEED).run()
    _, est = _run_filter(run, 4, transform, pose_spread, 40)
    err = np.array([e.pose for e in est]) - run.poses[1:41]
    err[:, 2] = (err[:, 2] + np.pi) % (2 * np.pi) - np.pi
    assert np.abs(err).max() < 1e-6


@pytest.mark.parametrize("transform,pose_spread", VARIANTS)
def test_short_default_run_stays_bounded_and_maps_the_seen_landmarks(default_run, transform, pose_spread):
    steps = 60
    slam, est = _run_filter(default_run, 10, transform, pose_spread, steps)
    pos = np.array([e.pose[:2] for e in est])
    rmse = math.sqrt(np.mean(np.sum((pos - default_run.poses[1:steps + 1, :2]) ** 2, axis=1)))
    assert rmse < 4.0  # measured on the test seed: 1.7 m (ekf + none), 0.3 m (srckf + predictive)
    seen = int(default_run.seen[steps - 1].sum())
    assert abs(est[-1].count - seen) <= max(4.0, 0.4 * seen)  # measured: 14.0 / 15.1 of 13 seen
    assert len(est[-1].map) >= seen // 2
    assert all(np.isfinite(e.pose).all() and 1.0 <= e.ess <= 10.0 + 1e-9 for e in est)
    assert np.isclose(sum(e.weights.sum() for e in est), steps)


def test_all_minus_inf_weights_reset_to_uniform_without_nan():
    # kappa = 0 and a measurement no (empty) map explains: every particle's likelihood is 0
    sensor = RangeBearingSensor(clutter_rate=0.0)
    slam = PHDSLAM(8, sensor, OdometryModel(), seed=0)
    est = slam.step([1.0, 0.0], 0.5, [[5.0, 0.1]])
    assert est.weight_resets == 1
    np.testing.assert_array_equal(est.weights, np.full(8, 1 / 8))
    assert np.isfinite(est.pose).all() and est.ess == pytest.approx(8.0)
    # and directly: every stored log-weight -inf
    slam = PHDSLAM(8, RangeBearingSensor(), OdometryModel(), seed=0)
    slam.log_weights = np.full(8, -np.inf)
    est = slam.step([1.0, 0.0], 0.5, [[5.0, 0.1], [7.0, -0.2]])
    assert est.weight_resets == 1 and np.isfinite(est.pose).all() and not np.isnan(est.weights).any()
    np.testing.assert_array_equal(est.weights, np.full(8, 1 / 8))


@pytest.mark.parametrize("transform,pose_spread", VARIANTS)
def test_empty_scan_works(default_run, transform, pose_spread):
    slam, _ = _run_filter(default_run, 4, transform, pose_spread, 10)
    before = slam.maps[0].expected_count()
    est = slam.step(default_run.odometry[10], default_run.dt, np.zeros((0, 2)))
    assert np.isfinite(est.pose).all() and np.isfinite(est.weights).all() and est.weight_resets == 0
    assert est.count <= before + 1e-9  # a miss only removes mass


@pytest.mark.parametrize("kwargs,name", [
    (dict(num_particles=0), "num_particles"),
    (dict(num_particles=2.5), "num_particles"),
    (dict(transform="ukf"), "transform"),
    (dict(pose_spread="wide"), "pose_spread"),
    (dict(ess_threshold=0.0), "ess_threshold"),
    (dict(ess_threshold=1.5), "ess_threshold"),
    (dict(ess_threshold=float("nan")), "ess_threshold"),
    (dict(weighting="empty"), "weighting='empty'"),
])
def test_bad_construction_raises(kwargs, name):
    args = dict(num_particles=3, sensor=RangeBearingSensor(), odometry=OdometryModel()) | kwargs
    with pytest.raises(ValueError, match=name):
        PHDSLAM(**args)


@pytest.mark.parametrize("odometry,dt,scan,name", [
    ([1.0], 0.5, np.zeros((0, 2)), "odometry"),
    ([1.0, np.nan], 0.5, np.zeros((0, 2)), "odometry"),
    ([1.0, 0.0], 0.0, np.zeros((0, 2)), "dt"),
    ([1.0, 0.0], -1.0, np.zeros((0, 2)), "dt"),
    ([1.0, 0.0], float("inf"), np.zeros((0, 2)), "dt"),
    ([1.0, 0.0], 0.5, np.zeros((3,)), "scan"),
    ([1.0, 0.0], 0.5, [[np.nan, 0.0]], "scan"),
    ([1.0, 0.0], 0.5, [[-1.0, 0.0]], "scan"),
])
def test_bad_step_input_raises(odometry, dt, scan, name):
    slam = PHDSLAM(3, RangeBearingSensor(), OdometryModel(), seed=0)
    with pytest.raises(ValueError, match=name):
        slam.step(odometry, dt, scan)
    with pytest.raises(ValueError, match="pose0"):
        slam.reset([0.0, 0.0])


def test_phd_parameters_are_kept_with_our_sensor_and_transform():
    sensor = RangeBearingSensor(max_range=20.0)
    slam = PHDSLAM(2, sensor, OdometryModel(), transform="ekf", phd=GaussianMixturePHD(extract_threshold=0.9))
    assert slam.phd.extract_threshold == 0.9 and slam.phd.transform == "ekf" and slam.phd.sensor is sensor
    with pytest.raises(ValueError, match="phd"):
        PHDSLAM(2, sensor, OdometryModel(), phd="gmphd")
