"""Multi-run sweeps with the joblib and submitit_local launchers, and rl-zoo3 compatibility."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest

from ..zoo_helpers import ROOT, navzoo, tiny


def test_joblib_sweep_runs_each_seed(tmp_path):
    out = navzoo("train", "-m", "seed=0,1", *tiny(tmp_path, steps=300))  # joblib is the default launcher
    assert "Joblib" in out.stdout + out.stderr
    for seed in (0, 1):
        assert (tmp_path / "nav_risk" / "td3" / str(seed) / "final_model.zip").is_file()


@pytest.mark.skipif(importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is None,
                    reason="hydra-submitit-launcher not installed")
def test_submitit_local_launcher_runs_a_tiny_job(tmp_path):
    navzoo("train", "-m", "seed=5", "hydra/launcher=navzoo_local", *tiny(tmp_path, steps=300), timeout=400)
    assert (tmp_path / "nav_risk" / "td3" / "5" / "eval.json").is_file()


@pytest.mark.skipif(importlib.util.find_spec("rl_zoo3") is None, reason="rl-zoo3 not installed")
def test_rl_zoo3_trains_a_few_hundred_steps(tmp_path):
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "td3", "--env", "DynamicObstacleNav-v0",
           "--gym-packages", "navzoo", "-n", "300", "--log-folder", str(tmp_path), "--seed", "0",
           "--eval-freq", "-1", "--save-freq", "-1", "-params", "learning_starts:100"]
    out = subprocess.run(cmd, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True,
                         timeout=400)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert list(tmp_path.rglob("DynamicObstacleNav-v0.zip"))
