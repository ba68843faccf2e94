"""n-step returns of A3C rollouts (Mnih et al. 2016, Algorithm S3).

R_t = r_t + gamma r_{t+1} + ... + gamma^{k-1} r_{t+k-1} + gamma^k V(s_{t+k}), where the
bootstrap V(s_{t+k}) is taken when the rollout stopped at its n-step boundary or the
episode was truncated (time-out), and is 0 when the episode terminated (spec pitfall:
bootstrap only on truncation, not on termination).

``gae_advantages`` gives generalised advantage estimates (Schulman et al. 2016, Eq. 16):
A_t = sum_l (gamma lambda)^l delta_{t+l}, delta_t = r_t + gamma V(s_{t+1}) - V(s_t), over
the same rollout and bootstrap. lambda = 1 gives R_t - V(s_t) with the n-step R_t above;
lambda = 0 the one-step TD error.
"""

from __future__ import annotations

import numpy as np

__all__ = ["n_step_returns", "bootstrap_value", "gae_advantages"]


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


def gae_advantages(rewards, values, bootstrap: float, gamma: float, lam: float) -> np.ndarray:
    """GAE(gamma, lambda) advantages of a rollout; ``values`` are V(s_t) of its states."""
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma={gamma!r} must lie in [0, 1]")
    if not 0.0 <= lam <= 1.0:
        raise ValueError(f"gae_lambda={lam!r} must lie in [0, 1]")
    rewards = np.asarray(rewards, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if values.shape != rewards.shape:
        raise ValueError(f"values has shape {values.shape}; rewards {rewards.shape}")
    next_values = np.append(values[1:], float(bootstrap))
    deltas = rewards + gamma * next_values - values
    out = np.empty_like(rewards)
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = deltas[t] + gamma * lam * running
        out[t] = running
    return out
