"""Gravity CNN (MLE and regression heads), NLL, rejection, prediction, calibration and checkpoints."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import torch
from torch.distributions import MultivariateNormal

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.augment import to_tensor
from navzoo.estimators.attitude.gravity_net import (
    LOG_DIAG_MAX,
    LOG_DIAG_MIN,
    GravityNet,
    calibrate_covariance_scale,
    load_checkpoint,
    mle_nll,
    mle_outputs_to_mu_tril,
    predict,
    regression_loss,
    reject,
    rejection_score,
    rejection_score_cov,
    save_checkpoint,
)
from tests.estimators.test_gravity_augment import render_horizon


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Tiny models: one thread is fastest, and avoids oversubscribing a busy machine."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def tiny(head="mle", size=32, **kw):
    torch.manual_seed(0)
    return GravityNet(image_size=size, head=head, width=8, hidden=32, **kw)


def horizon_batch(n, size=32, seed=0):
    rng = np.random.default_rng(seed)
    rp = np.radians(rng.uniform(-25, 25, (n, 2)))
    g = gravity_from_attitude(rp[:, 0], rp[:, 1])
    imgs = np.stack([render_horizon(gi, size, size) for gi in g])
    return imgs, g


def random_tril(n, gen):
    L = torch.tril(torch.randn(n, 3, 3, generator=gen, dtype=torch.float64))
    idx = torch.arange(3)
    L[:, idx, idx] = torch.exp(0.5 * torch.randn(n, 3, generator=gen, dtype=torch.float64)) * 0.3
    return L


def random_case(n, gen):
    """Unit means, Cholesky factors and unit targets for ``n`` samples, drawn in that order."""
    mu = torch.nn.functional.normalize(torch.randn(n, 3, generator=gen, dtype=torch.float64), dim=-1)
    L = random_tril(n, gen)
    target = torch.nn.functional.normalize(torch.randn(n, 3, generator=gen, dtype=torch.float64), dim=-1)
    return mu, L, target


def test_nll_equals_torch_log_prob():
    gen = torch.Generator().manual_seed(0)
    n = 64
    mu, L, target = random_case(n, gen)
    ref = -MultivariateNormal(mu, scale_tril=L).log_prob(target).mean()
    assert mle_nll(mu, L, target).item() == pytest.approx(ref.item(), rel=1e-10)
    # and through the output decoding, with gradients
    out = torch.randn(n, 9, generator=gen, dtype=torch.float64, requires_grad=True)
    mu2, L2 = mle_outputs_to_mu_tril(out)
    nll = mle_nll(mu2, L2, target)
    ref2 = -MultivariateNormal(mu2, scale_tril=L2).log_prob(target).mean()
    assert nll.item() == pytest.approx(ref2.item(), rel=1e-10)
    nll.backward()
    assert torch.isfinite(out.grad).all()


def test_beta_nll_weights_by_detached_variance():
    n = 32
    mu, L, target = random_case(n, torch.Generator().manual_seed(1))
    assert mle_nll(mu, L, target, beta=0.0).item() == pytest.approx(mle_nll(mu, L, target).item(), rel=1e-12)
    per = -MultivariateNormal(mu, scale_tril=L).log_prob(target)
    w = torch.linalg.det(L @ L.transpose(-1, -2)) ** (0.5 / 3)
    assert mle_nll(mu, L, target, beta=0.5).item() == pytest.approx((w * per).mean().item(), rel=1e-10)
    # beta = 1 with an isotropic S = s^2 I: the mean's gradient is the MSE-like -(t - mu) / n for
    # every s (plain NLL would scale it by 1 / s^2)
    for sigma in (0.01, 0.3):
        m = mu.clone().requires_grad_(True)
        iso = sigma * torch.eye(3, dtype=torch.float64).expand(n, 3, 3)
        mle_nll(m, iso, target, beta=1.0).backward()
        assert torch.allclose(m.grad, -(target - mu) / n, atol=1e-12)
    with pytest.raises(ValueError, match="1.5"):
        mle_nll(mu, L, target, beta=1.5)


def test_tril_mapping_lower_triangular_positive_diagonal():
    gen = torch.Generator().manual_seed(1)
    out = torch.randn(16, 9, generator=gen)
    mu, L = mle_outputs_to_mu_tril(out)
    assert torch.allclose(mu.norm(dim=-1), torch.ones(16))
    assert torch.allclose(mu, out[:, :3] / out[:, :3].norm(dim=-1, keepdim=True))
    assert torch.all(torch.triu(L, diagonal=1) == 0)
    assert torch.all(torch.diagonal(L, dim1=-2, dim2=-1) > 0)
    raw = out[:, 3:]
    assert torch.allclose(L[:, 0, 0], raw[:, 0].exp()) and torch.allclose(L[:, 1, 0], raw[:, 1])
    assert torch.allclose(L[:, 1, 1], raw[:, 2].exp()) and torch.allclose(L[:, 2, 0], raw[:, 3])
    assert torch.allclose(L[:, 2, 1], raw[:, 4]) and torch.allclose(L[:, 2, 2], raw[:, 5].exp())


def test_log_diagonal_is_clamped_and_nll_finite():
    out = torch.zeros(2, 9)
    out[:, 2] = -1.0
    out[0, [3, 5, 8]] = -100.0
    out[1, [3, 5, 8]] = 100.0
    _, L = mle_outputs_to_mu_tril(out)
    d = torch.diagonal(L, dim1=-2, dim2=-1)
    assert torch.allclose(d[0], torch.full((3,), math.exp(LOG_DIAG_MIN)))
    assert torch.allclose(d[1], torch.full((3,), math.exp(LOG_DIAG_MAX)))
    target = torch.tensor([[0.0, 0.1, -1.0], [0.0, 0.1, -1.0]])
    assert torch.isfinite(mle_nll(*mle_outputs_to_mu_tril(out), target))


@pytest.mark.parametrize("head", ["mle", "regression"])
def test_shapes_and_unit_outputs(head):
    m = tiny(head)
    imgs, _ = horizon_batch(5)
    assert m(to_tensor(imgs)).shape == (5, 9 if head == "mle" else 3)
    g, cov = predict(m, imgs)
    assert g.shape == (5, 3) and g.dtype == np.float64
    assert np.allclose(np.linalg.norm(g, axis=1), 1.0)
    if head == "mle":
        assert cov.shape == (5, 3, 3)
        assert np.allclose(cov, np.swapaxes(cov, 1, 2))
        assert np.all(np.linalg.eigvalsh(cov) > 0)
        g2, cov2, L = predict(m, to_tensor(imgs), return_tril=True)  # tensor input gives the same
        assert np.allclose(g2, g, atol=1e-6) and np.allclose(L @ np.swapaxes(L, 1, 2), cov)
    else:
        assert cov is None
    g1, _ = predict(m, imgs[0])  # a single H x W x 3 image
    assert g1.shape == (1, 3) and np.allclose(g1, g[:1], atol=1e-6)
    assert m.training  # predict restores the mode


def test_default_model_is_small():
    m = GravityNet()
    assert m.image_size == (64, 64)
    assert m.weight_bytes() < 5e6 and m.num_parameters() < 1.25e6
    assert GravityNet(image_size=224)(torch.zeros(1, 3, 224, 224)).shape == (1, 9)


def test_rejection_score_is_sqrt_of_diag_product():
    gen = torch.Generator().manual_seed(2)
    L = random_tril(10, gen)
    S = L @ L.transpose(-1, -2)
    expected = torch.sqrt(torch.diagonal(S, dim1=-2, dim2=-1).prod(-1))
    assert torch.allclose(rejection_score(L), expected)
    assert np.allclose(rejection_score(L.numpy()), expected.numpy())
    assert np.allclose(rejection_score_cov(S.numpy()), expected.numpy())
    thr = float(expected.median())
    mask = reject(L, thr)
    assert mask.dtype == bool and np.array_equal(mask, expected.numpy() > thr)
    assert np.array_equal(reject(cov=S, threshold=thr), mask)
    assert not reject(L * 1e-3).any()  # tiny covariance: kept at the default 1e-4 threshold
    with pytest.raises(ValueError, match="threshold"):
        reject(L, threshold=0.0)


def test_tiny_model_overfits_horizon_samples():
    torch.manual_seed(0)
    imgs, g = horizon_batch(8)
    x, y = to_tensor(imgs), torch.tensor(g, dtype=torch.float32)
    t0 = time.process_time()  # CPU time, so a busy machine (training runs beside CI) cannot fail it
    for head in ("mle", "regression"):
        m = tiny(head, dropout=0.0)
        opt = torch.optim.Adam(m.parameters(), lr=3e-3)
        losses = []
        for _ in range(60):
            opt.zero_grad()
            loss = m.loss(x, y)
            loss.backward()
            opt.step()
            losses.append(loss.item())
        assert np.isfinite(losses).all()
        first, last = np.mean(losses[:3]), np.mean(losses[-3:])
        assert last < first - (1.0 if head == "mle" else 0.5 * first), (head, first, last)
    assert time.process_time() - t0 < 5.0


def _random_cov(n, rng, scale=0.05):
    A = rng.normal(size=(n, 3, 3)) * scale
    return A @ np.swapaxes(A, 1, 2) + (0.2 * scale) ** 2 * np.eye(3)


@pytest.mark.parametrize("method", ["full", "tangent"])
@pytest.mark.parametrize("s", [0.25, 4.0])
def test_calibration_recovers_known_scale(method, s):
    rng = np.random.default_rng(3)
    n = 4000
    mu = rng.normal(size=(n, 3))
    mu /= np.linalg.norm(mu, axis=1, keepdims=True)
    C = _random_cov(n, rng)
    r = np.einsum("nij,nj->ni", np.linalg.cholesky(s * C), rng.normal(size=(n, 3)))
    est = calibrate_covariance_scale(mu, C, mu + r, method=method)
    assert est == pytest.approx(s, rel=0.06)
    assert calibrate_covariance_scale(mu, est * C, mu + r, method=method) == pytest.approx(1.0)


def test_tangent_calibration_ignores_a_collapsed_radial_variance():
    """Unit-vector residuals with a near-zero predicted radial variance: 'tangent' recovers s, 'full' does not."""
    rng = np.random.default_rng(4)
    n, s, sig = 3000, 2.0, 0.03
    rp = np.radians(rng.uniform(-30, 30, (n, 2)))
    mu = gravity_from_attitude(rp[:, 0], rp[:, 1])
    from navzoo.estimators.attitude.gravity_net import _tangent_basis

    T = _tangent_basis(mu)
    A = np.diag([sig**2, (0.5 * sig) ** 2])
    C = T @ A @ np.swapaxes(T, 1, 2) + 1e-10 * np.einsum("ni,nj->nij", mu, mu)
    tang = np.einsum("nij,nj->ni", T, rng.normal(size=(n, 2)) * np.sqrt(s * np.diag(A)))
    target = mu + tang
    target /= np.linalg.norm(target, axis=1, keepdims=True)
    assert calibrate_covariance_scale(mu, C, target) == pytest.approx(s, rel=0.08)
    assert calibrate_covariance_scale(mu, C, target, method="full") > 5 * s


def test_calibration_bad_inputs():
    mu = np.array([[0.0, 0.0, -1.0]])
    with pytest.raises(ValueError, match="method"):
        calibrate_covariance_scale(mu, np.eye(3)[None], mu, method="bogus")
    with pytest.raises(ValueError, match="shape|expected"):
        calibrate_covariance_scale(mu, np.eye(3), mu)
    with pytest.raises(ValueError, match="singular"):
        calibrate_covariance_scale(mu, np.zeros((1, 3, 3)), mu, method="full")


@pytest.mark.parametrize("head", ["mle", "regression", "faithful"])
def test_save_load_round_trip(tmp_path, head):
    m = tiny(head) if head != "faithful" else tiny("mle", faithful=True)
    imgs, _ = horizon_batch(4)
    m.train()
    m(to_tensor(imgs))  # move BatchNorm running statistics off their defaults
    path = tmp_path / "sub" / "gnet.pt"
    save_checkpoint(path, m, extra={"cov_scale": 1.7, "fov_deg": 70.0, "note": [1, 2]})
    m2, extra = load_checkpoint(path)
    assert extra == {"cov_scale": 1.7, "fov_deg": 70.0, "note": [1, 2]}
    assert m2.config == m.config and not m2.training
    a, b = predict(m, imgs), predict(m2, imgs)
    assert np.array_equal(a[0], b[0])
    assert (a[1] is None and b[1] is None) or np.array_equal(a[1], b[1])


def test_corrupt_and_foreign_checkpoints_raise(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"this is not a checkpoint" * 10)
    with pytest.raises(ValueError, match="corrupt"):
        load_checkpoint(bad)
    good = tmp_path / "good.pt"
    save_checkpoint(good, tiny())
    trunc = tmp_path / "trunc.pt"
    trunc.write_bytes(good.read_bytes()[:200])
    with pytest.raises(ValueError, match="corrupt"):
        load_checkpoint(trunc)
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(2)}, foreign)
    with pytest.raises(ValueError, match="not a navzoo gravity-net checkpoint"):
        load_checkpoint(foreign)
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "missing.pt")
    with pytest.raises(ValueError, match="ndarray"):
        save_checkpoint(tmp_path / "x.pt", tiny(), extra={"a": np.zeros(2)})


def test_faithful_loss_fits_the_mean_by_mse_and_keeps_the_covariance_off_the_trunk():
    images, target = horizon_batch(6)
    x = to_tensor(images)
    target = torch.as_tensor(target, dtype=torch.float32)
    model = tiny(faithful=True)
    model.eval()  # no dropout: the passes below see the same features
    assert model(x).shape == (6, 9)
    model.zero_grad()
    model.loss(x, target).backward()
    trunk_grad = [p.grad.clone() for p in model.features.parameters()]
    mean_grad = model.fc[-1].weight.grad.clone()
    assert model.cov_head.weight.grad.abs().sum() > 0  # the covariance head is trained
    model.zero_grad()
    regression_loss(model(x)[:, :3], target).backward()  # the mean's MSE alone
    for g_faithful, g_mse in zip(trunk_grad, [p.grad for p in model.features.parameters()]):
        torch.testing.assert_close(g_faithful, g_mse)  # the NLL adds nothing to the trunk
    torch.testing.assert_close(mean_grad, model.fc[-1].weight.grad)  # nor to the mean head
    mu, L = model.decode(model(x))
    with torch.no_grad():
        expected = regression_loss(model(x)[:, :3], target) + mle_nll(mu, L, target)
    torch.testing.assert_close(model.loss(x, target).detach(), expected)
    mean_group, cov_group = model.clip_groups()  # clipped apart; together they are every parameter
    assert {id(p) for p in cov_group} == {id(p) for p in model.cov_head.parameters()}
    assert len(mean_group) + len(cov_group) == len(list(model.parameters()))
    assert len(tiny().clip_groups()) == 1
    with pytest.raises(ValueError, match="faithful"):
        GravityNet(head="regression", faithful=True)
    with pytest.raises(ValueError, match="faithful"):
        GravityNet(faithful="yes")


def test_bad_inputs_name_the_value():
    with pytest.raises(ValueError, match="'cnn'"):
        GravityNet(head="cnn")
    with pytest.raises(ValueError, match="300"):
        GravityNet(image_size=300)
    with pytest.raises(ValueError, match="dropout"):
        GravityNet(dropout=1.5)
    with pytest.raises(ValueError, match="nll_beta"):
        GravityNet(nll_beta=-0.5)
    with pytest.raises(ValueError, match="regression"):
        GravityNet(head="regression", nll_beta=0.5)
    m = tiny()
    with pytest.raises(ValueError, match=r"\(40, 40\)"):
        predict(m, np.zeros((2, 40, 40, 3), np.uint8))
    with pytest.raises(ValueError, match="shape"):
        predict(m, np.zeros((2, 32, 32, 4), np.uint8))
    with pytest.raises(ValueError, match="float32"):
        predict(m, np.zeros((32, 32, 3), np.float32))
    with pytest.raises(ValueError, match=r"\(2, 1, 32, 32\)"):
        m(torch.zeros(2, 1, 32, 32))
    with pytest.raises(ValueError, match="shape"):
        regression_loss(torch.zeros(2, 3), torch.zeros(3, 3))
