"""``SlamMetricsCallback``: pose RMSE, heading RMSE and mean OSPA of a SLAM pose estimate during SB3 training.

Reads what ``navzoo.wrappers.SlamPose`` (and its vector twin ``SlamPoseVector``) put in every
step's info: ``slam_position_error`` (m, the distance between estimated and true position),
``slam_heading_error`` (rad) and ``slam_ospa`` (the map's OSPA against the poles, m). Every
``log_freq`` calls it logs, over every step of every env since the last log, to TensorBoard
(SB3's logger):

- ``slam/pose_rmse``: sqrt(mean(position_error^2)) (m);
- ``slam/heading_rmse``: sqrt(mean(wrap(heading_error)^2)) (rad);
- ``slam/ospa``: mean OSPA over the steps whose OSPA is finite;
- ``slam/final_position_error``: mean position error at the last step of the episodes that ended
  (only when some ended), the drift an episode accumulates;
- ``slam/count``: mean estimated number of landmarks (``slam_count``), when reported.

Steps whose info lacks ``slam_position_error`` (an env without the wrapper) are ignored, so the
callback is harmless on other envs. ``metrics()`` returns the figures since the last log.
Wired into ``navzoo train`` by ``wrappers=slam`` (``zoo_configs/wrappers/slam.yaml`` adds it to
``callbacks.extra``).
"""

from __future__ import annotations

import math

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from navzoo.core.angles import wrap_angle

__all__ = ["SlamMetricsCallback", "SLAM_TAGS"]

#: the TensorBoard tags the callback writes (``slam/`` + metric name)
SLAM_TAGS = ("slam/pose_rmse", "slam/heading_rmse", "slam/ospa", "slam/final_position_error", "slam/count")


class SlamMetricsCallback(BaseCallback):
    """Logs the pose RMSE (m), heading RMSE (rad) and mean OSPA of the SLAM estimate in the step infos."""

    def __init__(self, log_freq: int = 1000, verbose: int = 0):
        super().__init__(verbose)
        if int(log_freq) != log_freq or log_freq < 1:
            raise ValueError(f"log_freq={log_freq!r} must be a positive number of steps")
        self.log_freq = int(log_freq)
        self._pos: list[float] = []
        self._head: list[float] = []
        self._ospa: list[float] = []
        self._count: list[float] = []
        self._final: list[float] = []

    def _on_step(self) -> bool:
        dones = self.locals.get("dones")
        for i, info in enumerate(self.locals.get("infos", [])):
            if "slam_position_error" not in info:
                continue
            self.add(info, done=bool(dones[i]) if dones is not None and i < len(dones) else False)
        if self.n_calls % self.log_freq == 0 and self._pos:
            for tag, value in self.metrics().items():
                if value is not None:
                    self.logger.record(f"slam/{tag}", value)
            self.reset_metrics()
        return True

    def add(self, info: dict, done: bool = False) -> None:
        """Count one step's info (``done``: the episode ended at this step)."""
        pos = float(info["slam_position_error"])
        self._pos.append(pos)
        self._head.append(float(wrap_angle(float(info["slam_heading_error"]))))
        ospa = info.get("slam_ospa")
        if ospa is not None and math.isfinite(float(ospa)):
            self._ospa.append(float(ospa))
        if info.get("slam_count") is not None:
            self._count.append(float(info["slam_count"]))
        if done:
            self._final.append(pos)

    def metrics(self) -> dict[str, float | None]:
        """{pose_rmse, heading_rmse, ospa, final_position_error, count} since the last log.

        NaN for the RMSEs when no step was seen; None for a figure with nothing to average."""
        pos, head = np.asarray(self._pos), np.asarray(self._head)
        return {
            "pose_rmse": float(np.sqrt(np.mean(pos**2))) if pos.size else float("nan"),
            "heading_rmse": float(np.sqrt(np.mean(head**2))) if head.size else float("nan"),
            "ospa": float(np.mean(self._ospa)) if self._ospa else None,
            "final_position_error": float(np.mean(self._final)) if self._final else None,
            "count": float(np.mean(self._count)) if self._count else None,
        }

    def reset_metrics(self) -> None:
        """Forget the steps seen so far."""
        for values in (self._pos, self._head, self._ospa, self._count, self._final):
            values.clear()
