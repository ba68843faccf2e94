"""GravityNet's layers are the ones its docstring documents (docs/papers/attitude.md).

Five 3x3 stride-2 conv blocks (no conv bias: BatchNorm follows) with channels width x (1, 2, 4, 4, 8),
an adaptive average pool to pool x pool, then FC -> hidden -> hidden // 2 -> 9 (mle) or 3 (regression)
with ReLU and dropout; the last layer starts small (std 0.01) with its bias at the level down vector
(0, 0, -1) and, for the mle head, the log-diagonal of the Cholesky factor at -1. The defaults come to
about 0.83 M parameters.
"""

from __future__ import annotations

import pytest
import torch
from torch import nn

from navzoo.estimators.attitude.gravity_net import GravityNet


def convs(net):
    return [m for m in net.features if isinstance(m, nn.Conv2d)]


def linears(net):
    return [m for m in net.fc if isinstance(m, nn.Linear)]


def test_the_default_network_has_the_documented_parameter_count():
    n = sum(p.numel() for p in GravityNet().parameters())
    # conv 3*3*(3*32 + 32*64 + 64*128 + 128*128 + 128*256) + BN 2*(32+64+128+128+256)
    # + FC (256*4*256 + 256) + (256*128 + 128) + (128*9 + 9)
    expected = (9 * (3 * 32 + 32 * 64 + 64 * 128 + 128 * 128 + 128 * 256) + 2 * (32 + 64 + 128 + 128 + 256)
                + (1024 * 256 + 256) + (256 * 128 + 128) + (128 * 9 + 9))
    assert n == expected
    assert 0.80e6 < n < 0.86e6


@pytest.mark.parametrize("width", [1, 3])
def test_five_conv_blocks_of_3x3_stride_2_with_batchnorm_and_relu(width):
    net = GravityNet(image_size=32, width=width)
    kinds = [type(m) for m in net.features]
    assert kinds == [nn.Conv2d, nn.BatchNorm2d, nn.ReLU] * 5
    chans = [(c.in_channels, c.out_channels) for c in convs(net)]
    w = width
    assert chans == [(3, w), (w, 2 * w), (2 * w, 4 * w), (4 * w, 4 * w), (4 * w, 8 * w)]
    for c in convs(net):
        assert c.kernel_size == (3, 3) and c.stride == (2, 2) and c.padding == (1, 1) and c.bias is None
    assert [b.num_features for b in net.features if isinstance(b, nn.BatchNorm2d)] == [w, 2 * w, 4 * w, 4 * w, 8 * w]
    assert all(m.inplace for m in net.features if isinstance(m, nn.ReLU))


@pytest.mark.parametrize("head,n_out", [("mle", 9), ("regression", 3)])
@pytest.mark.parametrize("hidden,pool", [(256, 2), (10, 3)])
def test_fc_layers_hidden_then_half_then_the_head(head, n_out, hidden, pool):
    net = GravityNet(image_size=32, width=2, head=head, hidden=hidden, pool=pool, dropout=0.25)
    assert net.pool.output_size == pool
    kinds = [type(m) for m in net.fc]
    assert kinds == [nn.Flatten, nn.Linear, nn.ReLU, nn.Dropout, nn.Linear, nn.ReLU, nn.Dropout, nn.Linear]
    shapes = [(m.in_features, m.out_features) for m in linears(net)]
    assert shapes == [(16 * pool * pool, hidden), (hidden, hidden // 2), (hidden // 2, n_out)]
    assert [m.p for m in net.fc if isinstance(m, nn.Dropout)] == [0.25, 0.25]
    assert all(m.inplace for m in net.fc if isinstance(m, nn.ReLU))
    assert net(torch.zeros(2, 3, 32, 32)).shape == (2, n_out)


@pytest.mark.parametrize("head", ["mle", "regression"])
def test_the_last_layer_starts_small_at_the_level_down_vector(head):
    torch.manual_seed(0)
    net = GravityNet(image_size=32, width=2, head=head, hidden=64)
    last = net.fc[-1]
    assert 0.007 < float(last.weight.detach().std()) < 0.013
    bias = last.bias.detach()
    expected = torch.zeros(9 if head == "mle" else 3)
    expected[2] = -1.0
    if head == "mle":
        expected[[3, 5, 8]] = -1.0  # the Cholesky factor's log-diagonal (sigma ~ 0.37)
    assert torch.equal(bias, expected)


def test_the_faithful_variant_has_a_separate_covariance_head():
    torch.manual_seed(0)
    net = GravityNet(image_size=32, width=2, hidden=64, faithful=True)
    assert net.fc[-1].out_features == 3 and not hasattr(GravityNet(image_size=32, width=2), "cov_head")
    head = net.cov_head
    assert (head.in_features, head.out_features) == (32, 6)
    assert 0.007 < float(head.weight.detach().std()) < 0.013
    assert torch.equal(head.bias.detach(), torch.tensor([-1.0, 0, -1.0, 0, 0, -1.0]))
    out = net.eval()(torch.zeros(1, 3, 32, 32))
    assert out.shape == (1, 9)


@pytest.mark.parametrize("key,bad,lo", [("width", 0, 1), ("hidden", 1, 2), ("pool", 0, 1), ("width", 2.0, 1),
                                        ("pool", True, 1)])
def test_a_size_below_its_minimum_or_not_an_int_is_refused_by_name(key, bad, lo):
    with pytest.raises(ValueError, match=rf"^{key} must be an int >= {lo}, got {bad!r}$"):
        GravityNet(image_size=32, **{key: bad})


def test_the_smallest_sizes_allowed_build_a_working_network():
    net = GravityNet(image_size=32, width=1, hidden=2, pool=1).eval()
    assert [m.out_features for m in net.fc if isinstance(m, nn.Linear)] == [2, 1, 9]
    assert net(torch.zeros(1, 3, 32, 32)).shape == (1, 9)
