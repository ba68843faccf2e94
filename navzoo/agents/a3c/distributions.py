"""The Beta policy of ``distribution="beta"`` (Chou, Maturana and Scherer 2017).

x = 2u - 1, u ~ Beta(alpha, beta) per action dimension, with alpha, beta = 1 + softplus of a
linear head on the core output, so both are state-dependent and >= 1 (unimodal, finite
density at the bounds). Unlike the clipped Gaussian its support is the action box, so no
sample is credited for an action the env never saw. The head starts at alpha = beta = 1.1
(std 0.56 on [-1, 1], near the Gaussian's 0.61 at log-std -0.5); the deterministic action is
the mean. torch's ``TransformedDistribution`` has no entropy, hence :class:`BoxBeta`.
"""

from __future__ import annotations

import numpy as np
import torch
from torch.distributions import Beta

__all__ = ["BoxBeta", "BETA_START"]

BETA_START = 1.1  # alpha = beta at initialisation


class BoxBeta:
    """Beta(alpha, beta) mapped affinely onto [-1, 1]: x = 2u - 1 (per action dimension).

    log p(x) = log Beta(alpha, beta).pdf((x + 1) / 2) - log 2 and H(x) = H(u) + log 2 (the
    Jacobian of the affine map); samples are kept a hair inside the box so log p stays finite.
    """

    _EPS = 1e-6

    def __init__(self, alpha: torch.Tensor, beta: torch.Tensor):
        self.base = Beta(alpha, beta)

    @property
    def mean(self) -> torch.Tensor:
        return 2.0 * self.base.mean - 1.0

    @property
    def stddev(self) -> torch.Tensor:
        return 2.0 * self.base.stddev

    def sample(self) -> torch.Tensor:
        u = self.base.sample().clamp(self._EPS, 1.0 - self._EPS)
        return 2.0 * u - 1.0

    def log_prob(self, x: torch.Tensor) -> torch.Tensor:
        u = ((x + 1.0) / 2.0).clamp(self._EPS, 1.0 - self._EPS)
        return self.base.log_prob(u) - np.log(2.0)

    def entropy(self) -> torch.Tensor:
        return self.base.entropy() + np.log(2.0)
