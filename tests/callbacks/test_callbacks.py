"""Training callbacks: windowed metrics and checkpoint rotation."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import TD3

from navzoo.agents.sb3_vec import make_sb3_vec_env
from navzoo.callbacks import EpisodeMetricsCallback, RunCheckpointCallback, latest_checkpoint


def test_metrics_callback_windowed_rates():
    cb = EpisodeMetricsCallback(window=2)
    cb.locals = {"dones": np.array([True, True, False]),
                 "infos": [{"is_success": True, "collision": False, "timeout": False},
                           {"is_success": False, "collision": True, "timeout": False}, {}]}
    cb.n_calls = 1
    cb._on_step()
    assert cb.rates() == {"is_success": 0.5, "collision": 0.5, "timeout": 0.0}
    cb.locals = {"dones": np.array([True]), "infos": [{"is_success": True, "collision": False, "timeout": False}]}
    cb._on_step()
    assert cb.rates()["is_success"] == 0.5 and cb.episodes == 3  # window keeps the last 2
    with pytest.raises(ValueError):
        EpisodeMetricsCallback(window=0)


def test_checkpoints_rotate_and_latest_is_found(tmp_path):
    venv = make_sb3_vec_env("DynamicObstacleNav-v0", n_envs=2, seed=0)
    model = TD3("MlpPolicy", venv, learning_starts=50, buffer_size=1000, policy_kwargs={"net_arch": [16]})
    cb = RunCheckpointCallback(tmp_path, save_freq=100, keep=2)
    model.learn(500, callback=cb)
    models = sorted(p.name for p in tmp_path.glob("model_*.zip"))
    assert models == ["model_400.zip", "model_500.zip"]  # the newest two sets, each complete
    for steps in (400, 500):
        for name in (f"model_{steps}.zip", f"replay_buffer_{steps}.pkl", f"rng_{steps}.json"):
            assert (tmp_path / name).is_file() and (tmp_path / f"{name}.sha256").is_file(), name
    assert not list(tmp_path.glob("*_300.*")) and not list(tmp_path.glob(".*.tmp"))  # pruned, no temporaries
    path, steps = latest_checkpoint(tmp_path)
    assert steps == 500 and path.name == "model_500.zip"
    assert latest_checkpoint(tmp_path / "none") == (None, 0)
