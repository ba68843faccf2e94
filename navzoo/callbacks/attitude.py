"""``AttitudeMAECallback``: mean absolute roll/pitch error of an attitude estimate during SB3 training.

Reads ``info["attitude_estimate"]`` (written by ``navzoo.wrappers.AttitudeEstimate``) and the
env's true ``info["roll"]``, ``info["pitch"]`` at every step of every env, and logs the
running MAE in degrees (``attitude/mae_roll_deg``, ``attitude/mae_pitch_deg``) every
``log_freq`` calls; ``mae()`` returns the figures since the last log.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from navzoo.core.rotations import attitude_error_deg

__all__ = ["AttitudeMAECallback"]


class AttitudeMAECallback(BaseCallback):
    """Logs the MAE (deg) of ``info["attitude_estimate"]`` against the true roll and pitch."""

    def __init__(self, log_freq: int = 1000, verbose: int = 0):
        super().__init__(verbose)
        if log_freq < 1:
            raise ValueError(f"log_freq={log_freq!r} must be a positive number of steps")
        self.log_freq = log_freq
        self._errors: list[tuple[float, float]] = []

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            if "attitude_estimate" not in info:
                continue
            r, p = info["attitude_estimate"]
            er, ep = attitude_error_deg(r, p, info["roll"], info["pitch"])
            self._errors.append((float(er), float(ep)))
        if self.n_calls % self.log_freq == 0 and self._errors:
            roll, pitch = self.mae()
            self.logger.record("attitude/mae_roll_deg", roll)
            self.logger.record("attitude/mae_pitch_deg", pitch)
            self._errors.clear()
        return True

    def mae(self) -> tuple[float, float]:
        """MAE roll and pitch (deg) over the steps since the last log (NaN if none)."""
        if not self._errors:
            return float("nan"), float("nan")
        e = np.asarray(self._errors)
        return float(e[:, 0].mean()), float(e[:, 1].mean())
