"""``SlamMetricsCallback``: the slam/* TensorBoard tags, and their values checked by hand."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import A2C
from stable_baselines3.common.logger import Logger

from navzoo.callbacks import SlamMetricsCallback
from navzoo.callbacks.slam import SLAM_TAGS


def _info(pos, head, ospa=None, count=None):
    info = {"slam_pose": np.zeros(3), "slam_position_error": pos, "slam_heading_error": head}
    if ospa is not None:
        info["slam_ospa"] = ospa
    if count is not None:
        info["slam_count"] = count
    return info


def _callback(log_freq: int) -> tuple[SlamMetricsCallback, Logger]:
    cb = SlamMetricsCallback(log_freq=log_freq)
    logger = Logger(folder=None, output_formats=[])
    cb.model = type("M", (), {"logger": logger})()  # BaseCallback.logger reads model.logger
    return cb, logger


def test_rmse_and_mean_ospa_by_hand():
    cb, logger = _callback(log_freq=2)
    # step 1: two envs, the second without the wrapper (ignored); step 2: one env whose episode ends
    cb.locals = {"dones": np.array([False, False]),
                 "infos": [_info(3.0, 0.1, ospa=1.0, count=4.0), {"is_success": False}]}
    cb.n_calls = 1
    cb._on_step()
    assert logger.name_to_value == {}  # not yet: log_freq 2
    # a heading error of 2 pi + 0.3 is 0.3 once wrapped; a NaN OSPA is left out of the mean
    cb.locals = {"dones": np.array([True]), "infos": [_info(4.0, 2 * math.pi + 0.3, ospa=float("nan"), count=6.0)]}
    cb.n_calls = 2
    cb._on_step()
    values = dict(logger.name_to_value)
    assert values["slam/pose_rmse"] == pytest.approx(math.sqrt((3.0**2 + 4.0**2) / 2))  # 3.5355
    assert values["slam/heading_rmse"] == pytest.approx(math.sqrt((0.1**2 + 0.3**2) / 2))  # 0.2236
    assert values["slam/ospa"] == pytest.approx(1.0)
    assert values["slam/final_position_error"] == pytest.approx(4.0)  # the episode that ended
    assert values["slam/count"] == pytest.approx(5.0)
    assert set(values) <= set(SLAM_TAGS)
    assert math.isnan(cb.metrics()["pose_rmse"])  # cleared after the log


def test_nothing_logged_without_slam_infos_and_bad_log_freq():
    cb, logger = _callback(log_freq=1)
    cb.locals = {"dones": np.array([True]), "infos": [{"is_success": True}]}
    cb.n_calls = 1
    cb._on_step()
    assert logger.name_to_value == {}
    assert cb.metrics()["ospa"] is None and math.isnan(cb.metrics()["heading_rmse"])
    for bad in (0, -3, 2.5):
        with pytest.raises(ValueError, match="log_freq"):
            SlamMetricsCallback(log_freq=bad)


class FakeSlamEnv(gym.Env):
    """A 1-D env whose info carries known SLAM values: position error 1, 3, 1, 3, ... (over all steps),
    heading error 0.5, OSPA 1, 2, 1, 2, ...; episodes of 6 steps."""

    observation_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self):
        self.t, self.k = 0, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.k = 0
        return np.zeros(2, np.float32), {}

    def step(self, action):
        odd = self.t % 2
        self.t, self.k = self.t + 1, self.k + 1
        info = _info(3.0 if odd else 1.0, 0.5, ospa=2.0 if odd else 1.0, count=3.0)
        return np.zeros(2, np.float32), 0.0, False, self.k >= 6, info


def test_tags_reach_tensorboard_in_a_real_sb3_run(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = A2C("MlpPolicy", FakeSlamEnv(), n_steps=4, policy_kwargs={"net_arch": [8]}, seed=0,
                tensorboard_log=str(tmp_path))
    model.learn(total_timesteps=48, callback=SlamMetricsCallback(log_freq=4), log_interval=1, tb_log_name="run")
    events = EventAccumulator(str(next(tmp_path.glob("run*")))).Reload()
    scalars = events.Tags()["scalars"]
    for tag in ("slam/pose_rmse", "slam/heading_rmse", "slam/ospa", "slam/count"):
        assert tag in scalars, (tag, scalars)
    # every window of 4 steps sees 1, 3, 1, 3: RMSE sqrt((1 + 9) / 2) = sqrt(5)
    assert all(e.value == pytest.approx(math.sqrt(5.0)) for e in events.Scalars("slam/pose_rmse"))
    assert all(e.value == pytest.approx(0.5) for e in events.Scalars("slam/heading_rmse"))
    assert all(e.value == pytest.approx(1.5) for e in events.Scalars("slam/ospa"))
