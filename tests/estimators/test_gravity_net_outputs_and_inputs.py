"""GravityNet's output decoding and input checks, plus the flip draw of random_augment.

Covers what the other gravity tests leave open: the ``(N, 9)`` shape check and its message in
``mle_outputs_to_mu_tril``, ``image_size`` parsing (non-square pairs, floats, wrong lengths),
the row-wise normalisation of the regression head in ``decode``, the dropout in front of the
last layer being part of the penultimate features in training mode, the shape messages of
``_check_input`` / ``images_to_tensor``, the round-off tolerance of
``calibrate_covariance_scale`` and the strict ``draw < flip_p`` convention of the augmenter.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from navzoo.estimators.attitude.augment import random_augment
from navzoo.estimators.attitude.gravity_net import (
    GravityNet,
    calibrate_covariance_scale,
    images_to_tensor,
    mle_outputs_to_mu_tril,
)

pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/estimators/conftest.py


# --- mle_outputs_to_mu_tril -------------------------------------------------------------------

@pytest.mark.parametrize("shape", [(2, 10), (4, 8), (3,), (2, 9, 1)])
def test_mle_outputs_of_the_wrong_shape_raise_a_value_error_naming_the_shape(shape):
    out = torch.zeros(shape)
    with pytest.raises(ValueError, match="^" + re.escape(f"MLE outputs must have shape (N, 9), got {shape}") + "$"):
        mle_outputs_to_mu_tril(out)


def test_mle_outputs_map_row_by_row_onto_mu_and_the_cholesky_factor():
    out = torch.tensor([[0.0, 3.0, 4.0, 0.1, 0.2, -0.3, 0.4, 0.5, 0.6],
                        [0.0, 0.0, -2.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
    mu, L = mle_outputs_to_mu_tril(out)
    torch.testing.assert_close(mu, torch.tensor([[0.0, 0.6, 0.8], [0.0, 0.0, -1.0]], dtype=torch.float64))
    e = np.exp
    ref0 = torch.tensor([[e(0.1), 0.0, 0.0], [0.2, e(-0.3), 0.0], [0.4, 0.5, e(0.6)]], dtype=torch.float64)
    ref1 = torch.diag(torch.tensor([e(-1.0), 1.0, 1.0], dtype=torch.float64))
    torch.testing.assert_close(L, torch.stack([ref0, ref1]))


# --- _image_hw (through GravityNet) -------------------------------------------------------------

def test_a_non_square_image_size_keeps_height_and_width_in_order():
    net = GravityNet(image_size=(32, 48), width=1, hidden=2, pool=1)
    assert net.image_size == (32, 48)
    assert net.config["image_size"] == [32, 48]
    assert net.eval()(torch.zeros(1, 3, 32, 48)).shape == (1, 9)


@pytest.mark.parametrize("bad", [(64, 64, 64), (64,), (64.0, 64.0), (64, 64.0), np.array([64, 64]), "64",
                                 (True, True)])
def test_image_size_that_is_not_an_int_or_a_pair_of_ints_raises_a_value_error(bad):
    msg = f"image_size must be an int or a (height, width) pair of ints, got {bad!r}"
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        GravityNet(image_size=bad, width=1, hidden=2, pool=1)


# --- _check_input --------------------------------------------------------------------------------

def test_wrong_input_size_message_names_the_expected_height_then_width():
    net = GravityNet(image_size=(32, 48), width=1, hidden=2, pool=1)
    message = re.escape("expected input N x 3 x 32 x 48, got shape (1, 3, 48, 32)")
    with pytest.raises(ValueError, match="^" + message + "$"):
        net(torch.zeros(1, 3, 48, 32))


# --- decode ----------------------------------------------------------------------------------------

def test_regression_decode_normalises_each_row_to_a_unit_vector():
    net = GravityNet(image_size=16, head="regression", width=1, hidden=2, pool=1)
    out = torch.tensor([[0.3, 0.4, 0.0], [0.0, 0.0, -2.0], [1.0, 2.0, 2.0]], dtype=torch.float64)
    g, cov = net.decode(out)
    assert cov is None
    torch.testing.assert_close(g, torch.tensor([[0.6, 0.8, 0.0], [0.0, 0.0, -1.0], [1 / 3, 2 / 3, 2 / 3]],
                                               dtype=torch.float64))


def test_mle_decode_is_mle_outputs_to_mu_tril():
    net = GravityNet(image_size=16, width=1, hidden=2, pool=1)
    out = torch.tensor([[0.0, 0.3, 0.4, 0.0, 0.1, 0.0, 0.2, 0.3, 0.0]])
    for a, b in zip(net.decode(out), mle_outputs_to_mu_tril(out)):
        torch.testing.assert_close(a, b)


# --- _penultimate -----------------------------------------------------------------------------------

def test_penultimate_features_in_training_mode_include_the_dropout_before_the_last_layer():
    """``_penultimate`` = the features entering the last FC layer, so in training mode they have been
    through the last dropout: with the hidden layer forced to a constant 1 every feature is either
    dropped (0) or rescaled by 1 / (1 - p) = 2; in eval mode all are 1."""
    torch.manual_seed(0)
    net = GravityNet(image_size=16, width=1, hidden=64, pool=1, dropout=0.5)
    with torch.no_grad():
        net.fc[4].weight.zero_()
        net.fc[4].bias.fill_(1.0)
    x = torch.randn(4, 3, 16, 16)
    net.train()
    h = net._penultimate(x)
    assert h.shape == (4, 32)
    vals = set(torch.unique(h).tolist())
    assert vals == {0.0, 2.0}
    net.eval()
    assert torch.equal(net._penultimate(x), torch.ones(4, 32))


# --- images_to_tensor ----------------------------------------------------------------------------------

def test_images_to_tensor_size_mismatch_message_reports_the_input_shape():
    imgs = np.zeros((2, 32, 24, 3), dtype=np.uint8)
    msg = ("images are (32, 24) (H, W) but the model expects (64, 64); resize them first "
           "(got shape (2, 32, 24, 3))")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        images_to_tensor(imgs, (64, 64))


# --- calibrate_covariance_scale -------------------------------------------------------------------------

@pytest.mark.parametrize("method,k", [("full", 3), ("tangent", 2)])
def test_calibration_tolerates_a_negative_innovation_of_exactly_the_round_off_bound(method, k):
    """A normalised innovation of -1e-9 is round-off, not a non-positive-definite covariance: accepted."""
    mu = np.array([[0.0, 0.0, 1.0]])
    target = np.array([[1.0, 0.0, 1.0]])  # residual (1, 0, 0), in the tangent plane of mu
    cov = np.diag([-1e9, 1.0, 1.0])[None]  # r^T C^-1 r = 1 / -1e9 = -1e-9
    assert calibrate_covariance_scale(mu, cov, target, method=method) == pytest.approx(-1e-9 / k, rel=1e-12)
    with pytest.raises(ValueError, match="not positive definite"):
        calibrate_covariance_scale(mu, np.diag([-1e8, 1.0, 1.0])[None], target, method=method)


# --- random_augment's flip draw ---------------------------------------------------------------------------

def test_random_augment_flips_only_when_the_draw_is_strictly_below_flip_p():
    """The flip is Bernoulli(flip_p) drawn as ``rng.random() < flip_p``: a draw equal to flip_p does not
    flip, one just below it does (replayed from the same seed)."""
    image = np.zeros((8, 8, 3), dtype=np.uint8)
    image[:, :4] = 255  # left half white
    label = np.array([0.0, 0.6, -0.8])
    draw = np.random.default_rng(7).random()
    kw = dict(max_roll_deg=0.0, max_pitch_deg=0.0)
    out, lab = random_augment(image, label, np.random.default_rng(7), flip_p=draw, **kw)
    np.testing.assert_array_equal(out, image)
    np.testing.assert_allclose(lab, label)
    out, lab = random_augment(image, label, np.random.default_rng(7), flip_p=np.nextafter(draw, 1.0), **kw)
    np.testing.assert_array_equal(out, image[:, ::-1])
    np.testing.assert_allclose(lab, [0.0, -0.6, -0.8])
