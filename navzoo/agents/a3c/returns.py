"""n-step returns of A3C rollouts (Mnih et al. 2016, Algorithm S3).

R_t = r_t + gamma r_{t+1} + ... + gamma^{k-1} r_{t+k-1} + gamma^k V(s_{t+k}), where the
bootstrap V(s_{t+k}) is taken when the rollout stopped at its n-step boundary or the
episode was truncated (time-out), and is 0 when the episode terminated (spec pitfall:
bootstrap only on truncation, not on termination).
"""

from __future__ import annotations

import numpy as np

__all__ = ["n_step_returns", "bootstrap_value"]


def bootstrap_value(terminated: bool, last_value: float) -> float:
    """The value the return is bootstrapped from: 0 after termination, ``last_value`` otherwise."""
    return 0.0 if terminated else float(last_value)


def n_step_returns(rewards, bootstrap: float, gamma: float) -> np.ndarray:
    """Discounted returns of a rollout's rewards, bootstrapped from ``bootstrap`` after the last."""
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma={gamma!r} must lie in [0, 1]")
    rewards = np.asarray(rewards, dtype=np.float64)
    out = np.empty_like(rewards)
    running = float(bootstrap)
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + gamma * running
        out[t] = running
    return out
