"""The numba kernels of the batched PHD-SLAM against their numpy references.

``reduction.reduce_segments`` (prune, merge, cap per particle), ``innovation.innovations``
and ``detection_weights`` (the M x K pairs of eqs 30-32), ``segments.segment_logsumexp`` and
``gather_segments``. The numpy references are themselves held to independent oracles in
``test_gmphd.py`` and ``test_phd_slam.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.filters import solve_lower
from navzoo.estimators.slam.cubature_step import srckf_landmark_step
from navzoo.estimators.slam.gmphd import GaussianMixture
from navzoo.estimators.slam.innovation import detection_weights, innovations
from navzoo.estimators.slam.reduction import reduce_segments
from navzoo.estimators.slam.segments import gather_segments, segment_logsumexp, segment_sums

SEEDS = range(30)


def _factors(rng, n, scale=0.5):
    L = rng.normal(size=(n, 2, 2)) * scale
    L[:, 0, 1] = 0.0
    L[:, 0, 0] = np.abs(L[:, 0, 0]) + 0.05
    L[:, 1, 1] = np.abs(L[:, 1, 1]) + 0.05
    return L


def _segments(rng, n_max=8, size_max=40):
    sizes = rng.integers(0, size_max, rng.integers(1, n_max))
    return np.concatenate([[0], np.cumsum(sizes)])


@pytest.mark.parametrize("seed", SEEDS)
def test_reduce_kernel_equals_the_numpy_reference(seed):
    rng = np.random.default_rng(seed)
    off = _segments(rng)
    T = off[-1]
    w = rng.choice([1e-6, 1e-3, 0.1, 0.5, 1.0], T) * rng.uniform(0.5, 1.5, T)
    if seed % 3 == 0:
        w = np.round(w, 1)  # ties, and zero weights
    mu = rng.uniform(0.0, 5.0, (T, 2))
    S = _factors(rng, T)
    if T:
        S[0] = 0.0  # a singular component never merges
    args = (w, mu, S, off, 1e-5, 4.0, 15)
    a, b = reduce_segments(*args, backend="numba"), reduce_segments(*args, backend="numpy")
    np.testing.assert_array_equal(a[3], b[3])
    for x, y in zip(a[:3], b[:3]):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)


def test_reduce_merges_only_within_u_and_caps_each_particle():
    S = np.tile(np.eye(2), (5, 1, 1))
    mu = np.array([[0.0, 0.0], [1.9, 0.0], [2.1, 0.0], [0.0, 0.0], [9.0, 9.0]])
    w = np.array([1.0, 0.5, 0.4, 0.2, 0.3])
    off = np.array([0, 3, 5])
    for backend in ("numba", "numpy"):
        rw, rmu, rS, roff = reduce_segments(w, mu, S, off, 1e-5, 4.0, 1, backend=backend)
        np.testing.assert_array_equal(roff, [0, 1, 2])  # the cap keeps one per particle
        np.testing.assert_allclose(rw, [1.5, 0.3])  # 1.9^2 <= 4 merges, 2.1^2 > 4 does not
        np.testing.assert_allclose(rmu[0], [1.9 * 0.5 / 1.5, 0.0])


def test_reduce_rejects_bad_offsets_and_backend():
    w, mu, S = np.ones(3), np.zeros((3, 2)), np.tile(np.eye(2), (3, 1, 1))
    with pytest.raises(ValueError, match="offsets"):
        reduce_segments(w, mu, S, [0, 2], 1e-5, 4.0, 10)
    with pytest.raises(ValueError, match="offsets"):
        reduce_segments(w, mu, S, [0, 2, 1, 3], 1e-5, 4.0, 10)
    with pytest.raises(ValueError, match="backend='gpu'"):
        reduce_segments(w, mu, S, [0, 3], 1e-5, 4.0, 10, backend="gpu")
    with pytest.raises(ValueError, match="disagree"):
        reduce_segments(w, mu[:2], S, [0, 3], 1e-5, 4.0, 10)


def _pairs(rng, M=7, K=11):
    Z = np.column_stack([rng.uniform(0, 30, M), rng.uniform(-np.pi, np.pi, M)])
    z_hat = np.column_stack([rng.uniform(0, 30, K), rng.uniform(-np.pi, np.pi, K)])
    z_hat[0, 1] = np.pi - 1e-3  # a bearing across the +-pi seam
    Z[0, 1] = -np.pi + 1e-3
    return Z, z_hat, _factors(rng, K), rng.normal(size=(K, 2, 2)), rng.normal(size=(K, 2)), _factors(rng, K), \
        rng.normal(size=(K, 2))


@pytest.mark.parametrize("seed", SEEDS[:10])
def test_innovations_kernel_equals_numpy_and_the_closed_form(seed):
    rng = np.random.default_rng(seed)
    Z, z_hat, S_zz, G, mu, S_post, pts = _pairs(rng)
    S_post[1] = 0.0  # singular: the posterior density is -inf
    a, b = innovations(Z, z_hat, S_zz, G, mu, S_post, pts, backend="numba"), \
        innovations(Z, z_hat, S_zz, G, mu, S_post, pts, backend="numpy")
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-11, atol=1e-11)
    assert np.isneginf(a[2][:, 1]).all()
    # the closed form for one pair, with full covariances
    m, k = 0, 0
    nu = Z[m] - z_hat[k]
    nu[1] = (nu[1] + np.pi) % (2 * np.pi) - np.pi
    assert abs(nu[1]) < 0.01  # wrapped, not ~2 pi
    P = S_zz[k] @ S_zz[k].T
    ref = -0.5 * nu @ np.linalg.solve(P, nu) - 0.5 * np.log(np.linalg.det(2 * np.pi * P))
    assert a[0][m, k] == pytest.approx(ref, rel=1e-10)
    np.testing.assert_allclose(a[1][m, k], mu[k] + G[k] @ nu, rtol=1e-12)


@pytest.mark.parametrize("log_kappa", [np.log(0.3), -np.inf])
@pytest.mark.parametrize("seed", SEEDS[:10])
def test_detection_weights_kernel_equals_numpy_and_eq_32(seed, log_kappa):
    rng = np.random.default_rng(seed)
    off = _segments(rng, 5, 6)
    K, M = off[-1], int(rng.integers(0, 6))
    log_q = rng.normal(-3.0, 3.0, (M, K))
    log_q[:, :2] = -np.inf  # components nothing explains
    log_pd_w = np.log(rng.uniform(0.01, 1.0, K))
    log_post = rng.normal(-2.0, 2.0, (M, K))
    a = detection_weights(log_q, log_pd_w, off, log_kappa, log_post, backend="numba")
    b = detection_weights(log_q, log_pd_w, off, log_kappa, log_post, backend="numpy")
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-11, atol=1e-13)
    kappa = np.exp(log_kappa)
    for p in range(len(off) - 1):
        cols = slice(off[p], off[p + 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            num = np.exp(log_pd_w[cols] + log_q[:, cols])
            den = kappa + num.sum(axis=1, keepdims=True)
            ref = np.where(den > 0, num / den, 0.0)
        np.testing.assert_allclose(a[2][:, cols], ref, rtol=1e-10, atol=1e-15)
        post = (ref * np.exp(log_post[:, cols])).sum()
        with np.errstate(divide="ignore"):
            assert a[3][p] == pytest.approx(np.log(post), rel=1e-10) if post > 0 else np.isneginf(a[3][p])


@pytest.mark.parametrize("seed", SEEDS[:10])
def test_segment_logsumexp_kernel_equals_numpy_and_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 6))
    ids = rng.integers(0, n, 40)
    values = rng.normal(0.0, 20.0, 40)
    values[:5] = -np.inf
    a = segment_logsumexp(values, ids, n + 1, backend="numba")  # group n is empty
    b = segment_logsumexp(values, ids, n + 1, backend="numpy")
    np.testing.assert_allclose(a, b, rtol=1e-13)
    assert np.isneginf(a[n])
    for g in range(n):
        v = values[ids == g]
        v = v[np.isfinite(v)]
        if len(v):
            assert a[g] == pytest.approx(np.log(np.exp(v - v.max()).sum()) + v.max(), rel=1e-12)
    with pytest.raises(ValueError, match="backend='x'"):
        segment_logsumexp(values, ids, n, backend="x")


def test_gather_and_segment_sums():
    mix = GaussianMixture(np.arange(6.0), np.arange(12.0).reshape(6, 2), np.zeros((6, 2, 2)))
    off = np.array([0, 2, 2, 6])
    np.testing.assert_allclose(segment_sums(mix.weights, off), [1.0, 0.0, 14.0])
    out, new_off = gather_segments(mix, off, np.array([2, 0, 0, 1]))
    np.testing.assert_array_equal(new_off, [0, 4, 6, 8, 8])
    np.testing.assert_array_equal(out.weights, [2, 3, 4, 5, 0, 1, 0, 1])


def test_innovations_density_matches_a_full_covariance_gaussian():
    rng = np.random.default_rng(5)
    Z, z_hat, S_zz, G, mu, S_post, pts = _pairs(rng, 3, 4)
    _, means, log_post = innovations(Z, z_hat, S_zz, G, mu, S_post, pts)
    P = S_post[2] @ S_post[2].T
    d = pts[2] - means[1, 2]
    y = solve_lower(S_post[2], d[:, None])[:, 0]
    assert y @ y == pytest.approx(d @ np.linalg.solve(P, d), rel=1e-10)
    ref = -0.5 * d @ np.linalg.solve(P, d) - 0.5 * np.log(np.linalg.det(2 * np.pi * P))
    assert log_post[1, 2] == pytest.approx(ref, rel=1e-10)


def test_pair_kernels_reject_an_unknown_backend():
    rng = np.random.default_rng(0)
    Z, z_hat, S_zz, G, mu, S_post, pts = _pairs(rng, 2, 3)
    with pytest.raises(ValueError, match="backend='cuda'"):
        innovations(Z, z_hat, S_zz, G, mu, S_post, pts, backend="cuda")
    with pytest.raises(ValueError, match="backend='cuda'"):
        detection_weights(np.zeros((2, 3)), np.zeros(3), [0, 3], 0.0, np.zeros((2, 3)), backend="cuda")


@pytest.mark.parametrize("joint", [False, True])
@pytest.mark.parametrize("seed", SEEDS[:8])
def test_srckf_landmark_step_kernel_equals_the_filters_reference(seed, joint):
    rng = np.random.default_rng(seed)
    K = 9
    poses = np.column_stack([rng.uniform(-5, 5, (K, 2)), rng.uniform(-np.pi, np.pi, K)])
    means = poses[:, :2] + rng.uniform(2.0, 20.0, (K, 1)) * np.column_stack(
        [np.cos(b := rng.uniform(-np.pi, np.pi, K)), np.sin(b)])
    means[0] = poses[0, :2] + 8.0 * np.array([np.cos(poses[0, 2] + np.pi - 1e-3), np.sin(poses[0, 2] + np.pi - 1e-3)])
    S = _factors(rng, K)
    S_pose = None
    if joint:
        S_pose = np.tril(rng.normal(scale=0.1, size=(K, 3, 3)))
        S_pose[:, [0, 1, 2], [0, 1, 2]] = np.abs(S_pose[:, [0, 1, 2], [0, 1, 2]])
        S_pose[1] = 0.0  # an exactly known pose inside the joint form
    S_R = np.array([[0.3, 0.0], [0.01, 0.02]])
    a = srckf_landmark_step(poses, S_pose, means, S, S_R, backend="numba")
    b = srckf_landmark_step(poses, S_pose, means, S, S_R, backend="numpy")
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-12)
    with pytest.raises(ValueError, match="backend='x'"):
        srckf_landmark_step(poses, S_pose, means, S, S_R, backend="x")
