"""Windowed episode metrics and throughput logged to TensorBoard during SB3 training.

At each episode end (an env with ``done``) the callback records ``is_success``,
``collision`` and ``timeout`` from the env's info and logs, every ``log_every`` calls,

* ``rollout/success_rate``, ``rollout/collision_rate``, ``rollout/timeout_rate`` over the
  last ``window`` episodes,
* ``charts/SPS``: environment steps per wall-clock second since training started
  (CleanRL's tag; SB3's own ``time/fps`` is logged too).

Works with any VecEnv whose infos carry those keys (navzoo envs do).
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["EpisodeMetricsCallback"]

_KEYS = ("is_success", "collision", "timeout")


class EpisodeMetricsCallback(BaseCallback):
    """Log windowed success / collision / time-out rates and SPS."""

    def __init__(self, window: int = 100, log_every: int = 100):
        super().__init__()
        if window < 1 or log_every < 1:
            raise ValueError(f"window={window} and log_every={log_every} must be >= 1")
        self.window, self.log_every = window, log_every
        self.outcomes = {k: deque(maxlen=window) for k in _KEYS}
        self.episodes = 0
        self._t0 = 0.0
        self._steps0 = 0

    def _on_training_start(self) -> None:
        self._t0 = time.perf_counter()
        self._steps0 = self.num_timesteps

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.episodes += 1
                for k in _KEYS:
                    if k in info:
                        self.outcomes[k].append(float(info[k]))
        if self.n_calls % self.log_every == 0:
            self.log()
        return True

    def rates(self) -> dict[str, float]:
        """Current windowed rates (NaN before the first episode)."""
        return {k: float(np.mean(v)) if v else float("nan") for k, v in self.outcomes.items()}

    def log(self) -> None:
        for k, rate in self.rates().items():
            if not np.isnan(rate):
                name = {"is_success": "success_rate", "collision": "collision_rate", "timeout": "timeout_rate"}[k]
                self.logger.record(f"rollout/{name}", rate)
        elapsed = time.perf_counter() - self._t0
        if elapsed > 0:
            self.logger.record("charts/SPS", (self.num_timesteps - self._steps0) / elapsed)
        self.logger.record("rollout/episodes", self.episodes)
