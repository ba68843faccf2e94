"""mle_nll's shape contract and the beta passed by GravityNet.loss; tangent calibration against scipy's null space."""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch
from scipy.linalg import null_space

from navzoo.estimators.attitude.gravity_net import (
    GravityNet,
    calibrate_covariance_scale,
    mle_nll,
    mle_outputs_to_mu_tril,
)

pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/estimators/conftest.py


def exact(message):
    return "^" + re.escape(message) + "$"


@pytest.mark.parametrize(("mu", "target", "L"), [((4, 3), (4, 3), (4, 3, 2)), ((4, 3, 1), (4, 3, 1), (4, 3, 1, 3)),
                                                  ((4, 3), (5, 3), (4, 3, 3)), ((4, 2), (4, 2), (4, 2, 3))])
def test_mle_nll_shape_errors_name_the_shapes(mu, target, L):
    message = f"mle_nll expects mu, target (N, 3) and L (N, 3, 3), got {mu}, {target}, {L}"
    with pytest.raises(ValueError, match=exact(message)):
        mle_nll(torch.ones(mu), torch.ones(L), torch.ones(target))


def test_loss_uses_the_configured_beta():
    torch.manual_seed(0)
    net = GravityNet(image_size=16, head="mle", width=2, hidden=8, nll_beta=0.5).eval()
    x = torch.rand(4, 3, 16, 16) * 2 - 1
    target = torch.nn.functional.normalize(torch.randn(4, 3), dim=-1)
    with torch.no_grad():
        mu, L = mle_outputs_to_mu_tril(net(x))
        expected = mle_nll(mu, L, target, beta=0.5)
        assert expected != mle_nll(mu, L, target)
        torch.testing.assert_close(net.loss(x, target), expected)


def tangent_reference(mu, cov, target):
    """s = mean over samples of r_t^T C_t^-1 r_t / 2, with an orthonormal basis of the plane orthogonal to mu."""
    q = []
    for m, C, t in zip(mu, cov, target):
        T = null_space(m[None] / np.linalg.norm(m))  # (3, 2)
        r = T.T @ (t - m)
        q.append(r @ np.linalg.solve(T.T @ C @ T, r))
    return float(np.mean(q) / 2)


def test_tangent_calibration_equals_the_null_space_reference():
    rng = np.random.default_rng(0)
    n = 6
    mu = rng.normal(size=(n, 3))
    mu /= np.linalg.norm(mu, axis=1, keepdims=True)
    A = rng.normal(size=(n, 3, 3)) * 0.05
    cov = A @ np.swapaxes(A, 1, 2) + 1e-4 * np.eye(3)
    target = mu + rng.normal(0, 0.05, (n, 3))
    target /= np.linalg.norm(target, axis=1, keepdims=True)
    assert calibrate_covariance_scale(mu, cov, target) == pytest.approx(tangent_reference(mu, cov, target), rel=1e-9)
    # means that are not unit vectors are projected on the plane orthogonal to their direction
    scaled = mu * rng.uniform(0.5, 2.0, (n, 1))
    assert calibrate_covariance_scale(scaled, cov, target) == pytest.approx(tangent_reference(scaled, cov, target),
                                                                            rel=1e-9)
