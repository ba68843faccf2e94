"""The GM-PHD map (``navzoo.estimators.slam.gmphd``) against plain full-covariance formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from navzoo.estimators.slam.gmphd import GaussianMixture, GaussianMixturePHD
from navzoo.estimators.slam.models import RangeBearingSensor

POSE = np.array([1.0, 2.0, 0.3])
SENSOR = RangeBearingSensor()


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _h(pose, m):
    d = m - pose[:2]
    return np.array([np.hypot(*d), _wrap(math.atan2(d[1], d[0]) - pose[2])])


def _at(pose, r, b):
    return pose[:2] + r * np.array([math.cos(pose[2] + b), math.sin(pose[2] + b)])


def _mixture(weights, means, covs):
    return GaussianMixture.checked(weights, means, np.linalg.cholesky(np.asarray(covs)))


def _oracle_ekf(pose, m, P, R):
    """Plain EKF: (z_hat, P_zz, K, P+) with full covariances."""
    d = m - pose[:2]
    r2 = d @ d
    r = math.sqrt(r2)
    H = np.array([[d[0] / r, d[1] / r], [-d[1] / r2, d[0] / r2]])
    Pzz = H @ P @ H.T + R
    K = P @ H.T @ np.linalg.inv(Pzz)
    return _h(pose, m), Pzz, K, (np.eye(2) - K @ H) @ P


def _oracle_ckf(pose, m, P, R):
    """Plain cubature KF (full covariances, Cholesky points): (z_hat, P_zz, K, P+)."""
    L = np.linalg.cholesky(P)
    xi = math.sqrt(2) * np.concatenate([np.eye(2), -np.eye(2)])
    X = m + xi @ L.T
    Z = np.array([_h(pose, x) for x in X])
    zh = np.array([Z[:, 0].mean(), math.atan2(np.sin(Z[:, 1]).mean(), np.cos(Z[:, 1]).mean())])
    dZ = Z - zh
    dZ[:, 1] = _wrap(dZ[:, 1])
    Pzz = dZ.T @ dZ / 4 + R
    Pxz = (X - m).T @ dZ / 4
    K = Pxz @ np.linalg.inv(Pzz)
    return zh, Pzz, K, P - K @ Pzz @ K.T


TWO_MEANS = np.array([_at(POSE, 8.0, 0.4), _at(POSE, 15.0, -0.7)])
TWO_COVS = np.array([[[0.5, 0.1], [0.1, 0.3]], [[0.2, -0.05], [-0.05, 0.4]]])
TWO_WEIGHTS = np.array([0.8, 0.3])


@pytest.mark.parametrize("transform, oracle", [("ekf", _oracle_ekf), ("srckf", _oracle_ckf)])
def test_update_of_two_components_by_three_measurements_matches_the_kalman_formulas(transform, oracle):
    phd = GaussianMixturePHD(sensor=SENSOR, transform=transform)
    mix = _mixture(TWO_WEIGHTS, TWO_MEANS, TWO_COVS)
    Z = np.array([_h(POSE, TWO_MEANS[0]) + [0.4, 0.03], _h(POSE, TWO_MEANS[1]) + [-0.2, -0.02], [20.0, 1.2]])
    upd = phd.update(mix, POSE, Z)
    R = np.diag([SENSOR.sigma_r, SENSOR.sigma_b]) ** 2
    kappa = SENSOR.clutter_rate / (SENSOR.max_range * SENSOR.fov)
    pd = SENSOR.p_d
    preds = [oracle(POSE, m, P, R) for m, P in zip(TWO_MEANS, TWO_COVS)]
    log_q = np.array([[multivariate_normal(np.zeros(2), Pzz).logpdf(
        np.array([z[0] - zh[0], _wrap(z[1] - zh[1])])) for zh, Pzz, _, _ in preds] for z in Z])  # (3, 2)
    q = np.exp(log_q)
    den = kappa + (pd * TWO_WEIGHTS * q).sum(axis=1)
    w_det = pd * TWO_WEIGHTS * q / den[:, None]
    out = upd.mixture
    assert len(out) == 2 + 3 * 2
    np.testing.assert_allclose(out.weights[:2], (1 - pd) * TWO_WEIGHTS, rtol=1e-12)
    np.testing.assert_allclose(out.weights[2:], w_det.ravel(), rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(upd.log_normaliser, np.log(den), rtol=1e-10)
    assert upd.detected_mass == pytest.approx(pd * TWO_WEIGHTS.sum())
    assert upd.posterior_count == pytest.approx(out.weights.sum())
    np.testing.assert_allclose(upd.log_q, log_q, rtol=1e-9)
    covs = out.sqrt_covs @ np.swapaxes(out.sqrt_covs, -1, -2)
    for i, z in enumerate(Z):
        for j, (zh, _, K, P_plus) in enumerate(preds):
            nu = np.array([z[0] - zh[0], _wrap(z[1] - zh[1])])
            np.testing.assert_allclose(out.means[2 + 2 * i + j], TWO_MEANS[j] + K @ nu, atol=1e-10)
            np.testing.assert_allclose(covs[2 + 2 * i + j], P_plus, atol=1e-10)
    np.testing.assert_allclose(covs[:2], TWO_COVS, atol=1e-12)  # missed components keep their covariance
    np.testing.assert_array_equal(upd.unexplained, [False, False, True])


def test_empty_scan_scales_in_view_weights_by_one_minus_pd_and_births_nothing():
    phd = GaussianMixturePHD(sensor=SENSOR)
    behind = _at(POSE, 10.0, math.pi)
    far = _at(POSE, 40.0, 0.0)
    mix = _mixture([0.8, 0.3, 0.9, 0.7], np.vstack([TWO_MEANS, [behind, far]]), np.concatenate([TWO_COVS] * 2))
    for scan in (np.zeros((0, 2)), np.empty((0, 2))):
        upd = phd.update(mix, POSE, scan)
        np.testing.assert_allclose(upd.mixture.weights, [0.04, 0.015, 0.9, 0.7])
        np.testing.assert_array_equal(upd.in_view, [True, True, False, False])
        assert upd.unexplained.shape == (0,) and upd.log_normaliser.shape == (0,)
        assert len(phd.birth(POSE, scan[upd.unexplained])) == 0
    reduced, upd = phd.step(mix, POSE, np.zeros((0, 2)), POSE, np.zeros((0, 2)))
    assert reduced.expected_count() == pytest.approx(0.04 + 0.015 + 0.9 + 0.7)


def test_empty_map_leaves_every_measurement_unexplained_and_births_at_the_inverse_model():
    phd = GaussianMixturePHD(sensor=SENSOR)
    Z = np.array([[10.0, 0.5], [3.0, -1.0], [29.5, 0.0]])  # the last lies in the buffer band
    upd = phd.update(GaussianMixture.empty(), POSE, Z)
    assert len(upd.mixture) == 0
    np.testing.assert_allclose(upd.log_normaliser, math.log(SENSOR.clutter_intensity))
    np.testing.assert_array_equal(upd.unexplained, [True, True, False])  # no births in the band
    born = phd.birth(POSE, Z[:2])
    np.testing.assert_allclose(born.weights, 0.1)
    np.testing.assert_allclose(born.means, [_at(POSE, 10.0, 0.5), _at(POSE, 3.0, -1.0)], atol=1e-12)
    th = POSE[2] + 0.5
    G = np.array([[math.cos(th), -10 * math.sin(th)], [math.sin(th), 10 * math.cos(th)]])
    np.testing.assert_allclose(born.sqrt_covs[0] @ born.sqrt_covs[0].T, G @ SENSOR.S_R ** 2 @ G.T, atol=1e-12)


def test_a_miss_in_the_buffer_band_costs_no_weight_and_a_detection_there_is_not_counted_twice():
    phd = GaussianMixturePHD(sensor=SENSOR)
    lms = np.array([_at(POSE, 29.6, 0.2), _at(POSE, 30.6, -0.2), _at(POSE, 31.5, 0.0)])
    mix = _mixture([1.0, 1.0, 1.0], lms, [np.eye(2) * 0.01] * 3)
    upd = phd.update(mix, POSE, np.zeros((0, 2)))
    np.testing.assert_allclose(upd.mixture.weights, 1.0)  # band: no cost; beyond the band: out of view
    np.testing.assert_array_equal(upd.in_view, [True, True, False])
    tentative = _mixture([0.3], lms[:1], [np.eye(2) * 0.01])  # below extract_threshold: pays the miss
    assert phd.update(tentative, POSE, np.zeros((0, 2))).mixture.weights[0] == pytest.approx(0.3 * (1 - SENSOR.p_d))
    upd = phd.update(mix, POSE, np.array([_h(POSE, lms[0])]))
    w_det = upd.mixture.weights[3]  # the detected copy of component 0; its missed copy keeps 1 - p_d
    assert w_det > 0.99
    assert upd.mixture.weights[0] == pytest.approx(1 - SENSOR.p_d)  # as inside the range: mass ~1.05, not ~2


def test_clutter_only_scans_extract_nothing():
    phd = GaussianMixturePHD(sensor=SENSOR)
    rng = np.random.default_rng(4)
    mix, births = GaussianMixture.empty(), None
    for _ in range(30):
        scan = SENSOR.measure(POSE, np.zeros((0, 2)), rng)
        mix, upd = phd.step(mix, POSE, scan, POSE, births)
        births = scan[upd.unexplained]
        assert len(phd.extract(mix)) == 0
    assert mix.expected_count() < 0.5


def test_static_pose_with_ten_landmarks_converges_to_a_mass_of_ten():
    rng = np.random.default_rng(5)
    ranges, bearings = rng.uniform(4.0, 26.0, 10), rng.uniform(-1.4, 1.4, 10)
    landmarks = np.array([_at(POSE, r, b) for r, b in zip(ranges, bearings)])
    phd = GaussianMixturePHD(sensor=SENSOR)
    mix, births, masses = GaussianMixture.empty(), None, []
    for _ in range(50):
        scan = SENSOR.measure(POSE, landmarks, rng)
        mix, upd = phd.step(mix, POSE, scan, POSE, births)
        births = scan[upd.unexplained]
        masses.append(phd.expected_count(mix))
    # The mass of one scan drops by ~1 per missed landmark (P_D 0.95 x 10 landmarks), so the
    # criterion is on the last 10 scans' mean (over 40 seeds: 1 fails it, 10 fail a single-scan one).
    assert abs(np.mean(masses[-10:]) - 10.0) <= 1.0
    found = phd.extract(mix)
    err = np.linalg.norm(found[:, None, :] - landmarks[None], axis=-1).min(axis=1)
    assert 7 <= len(found) <= 11 and err.max() < 1.0


def test_prune_drops_light_components_without_renormalising():
    phd = GaussianMixturePHD()
    mix = _mixture([0.5, 9e-6, 1e-5, 0.0], np.arange(8.0).reshape(4, 2), [np.eye(2)] * 4)
    out = phd.prune(mix)
    np.testing.assert_array_equal(out.weights, [0.5, 1e-5])


def test_merge_joins_components_within_u_into_the_moment_matched_gaussian():
    phd = GaussianMixturePHD()
    P = np.diag([0.25, 0.04])  # Mahalanobis along x: d^2 = dx^2 / 0.25
    means = np.array([[0.0, 0.0], [0.9, 0.0], [1.1, 0.0], [5.0, 5.0]])  # d^2 = 3.24 (merges), 4.84 (not)
    w = np.array([0.6, 0.3, 0.2, 0.9])
    out = phd.merge(_mixture(w, means, [P] * 4))
    assert len(out) == 3
    order = np.argsort(out.means[:, 0])
    W, mu, S = out.weights[order], out.means[order], out.sqrt_covs[order]
    np.testing.assert_allclose(W, [0.9, 0.2, 0.9])
    mean = (0.6 * means[0] + 0.3 * means[1]) / 0.9
    np.testing.assert_allclose(mu[0], mean)
    cov = sum(wi * (P + np.outer(m - mean, m - mean)) for wi, m in zip(w[:2], means[:2])) / 0.9
    np.testing.assert_allclose(S[0] @ S[0].T, cov, atol=1e-12)
    assert S[0][0, 1] == 0.0 and (np.diag(S[0]) > 0).all()
    np.testing.assert_allclose(mu[1:], means[2:])
    assert phd.expected_count(out) == pytest.approx(w.sum())
    assert len(GaussianMixturePHD(merge_threshold=0.0).merge(_mixture(w, means, [P] * 4))) == 4


def test_cap_keeps_the_heaviest_in_decreasing_order_and_extract_uses_weight_above_06():
    phd = GaussianMixturePHD()
    rng = np.random.default_rng(0)
    w = rng.permutation(np.linspace(0.001, 1.0, 250))
    mix = GaussianMixture(w, rng.normal(size=(250, 2)), np.broadcast_to(np.eye(2), (250, 2, 2)).copy())
    out = phd.cap(mix)
    assert len(out) == 200
    np.testing.assert_allclose(out.weights, np.sort(w)[::-1][:200])
    assert set(map(tuple, out.means)) <= set(map(tuple, mix.means))
    ext = phd.extract(_mixture([0.59, 0.61, 1.7], np.arange(6.0).reshape(3, 2), [np.eye(2)] * 3))
    np.testing.assert_array_equal(ext, [[2.0, 3.0], [4.0, 5.0]])
    assert phd.reduce(GaussianMixture.empty()).weights.shape == (0,)


def test_srckf_and_ekf_agree_for_small_covariances():
    mix = _mixture(TWO_WEIGHTS, TWO_MEANS, TWO_COVS * 1e-4)
    Z = np.array([_h(POSE, TWO_MEANS[0]) + [0.1, 0.004], _h(POSE, TWO_MEANS[1]) + [-0.2, 0.01], [20.0, 1.2]])
    a = GaussianMixturePHD(sensor=SENSOR, transform="srckf").update(mix, POSE, Z)
    b = GaussianMixturePHD(sensor=SENSOR, transform="ekf").update(mix, POSE, Z)
    np.testing.assert_allclose(a.mixture.weights, b.mixture.weights, rtol=1e-3, atol=1e-12)
    np.testing.assert_allclose(a.mixture.means, b.mixture.means, atol=1e-6)
    np.testing.assert_allclose(a.log_normaliser, b.log_normaliser, atol=1e-3)


def test_zero_clutter_and_no_component_gives_finite_weights():
    phd = GaussianMixturePHD(sensor=RangeBearingSensor(clutter_rate=0.0))
    mix = _mixture([1e-300, 0.5], TWO_MEANS, TWO_COVS)
    upd = phd.update(mix, POSE, np.array([[10.0, 0.1], [29.0, -1.5]]))
    assert np.isfinite(upd.mixture.weights).all()
    np.testing.assert_allclose(upd.mixture.weights[2:].reshape(2, 2).sum(axis=1), 1.0)  # no clutter to share z
    assert np.isneginf(phd.update(GaussianMixture.empty(), POSE, [[10.0, 0.1]]).log_normaliser).all()


@pytest.mark.parametrize("scan", [[[np.nan, 0.1]], [[5.0, np.inf]], [[-1.0, 0.0]], [5.0, 0.1], np.zeros((2, 3)),
                                  np.zeros((0,))])
def test_bad_scans_raise_naming_the_scan(scan):
    phd = GaussianMixturePHD()
    with pytest.raises(ValueError, match="scan"):
        phd.update(_mixture(TWO_WEIGHTS, TWO_MEANS, TWO_COVS), POSE, scan)


def test_bad_configuration_and_mixture_raise():
    with pytest.raises(ValueError, match="transform"):
        GaussianMixturePHD(transform="ukf")
    with pytest.raises(ValueError, match="sensor"):
        GaussianMixturePHD(sensor="lidar")
    with pytest.raises(ValueError, match="max_components"):
        GaussianMixturePHD(max_components=0)
    with pytest.raises(ValueError, match="weights"):
        GaussianMixture.checked([-0.1], [[0.0, 0.0]], [np.eye(2)])
    with pytest.raises(ValueError, match="sqrt_covs"):
        GaussianMixture.checked([0.1], [[0.0, 0.0]], [[[1.0, 0.5], [0.0, 1.0]]])
    with pytest.raises(ValueError, match="pose"):
        GaussianMixturePHD().update(GaussianMixture.empty(), [0.0, np.nan, 0.0], np.zeros((0, 2)))
