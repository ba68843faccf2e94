"""Helpers for the zoo tests: tiny training budgets and running the navzoo command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def tiny(run_root: Path, steps: int = 600, **extra) -> list[str]:
    """Hydra overrides for a seconds-long training run under ``run_root``."""
    overrides = {
        "agent.total_timesteps": steps, "agent.model.learning_starts": 100, "env.n_envs": 2,
        "callbacks.eval_freq": 400, "callbacks.n_eval_episodes": 2, "callbacks.checkpoint_freq": 200,
        "callbacks.final_eval_episodes": 3, "callbacks.progress_bar": "false", "run_root": str(run_root),
        "agent.model.buffer_size": 5000,
    }
    overrides.update(extra)
    return [f"{k}={v}" for k, v in overrides.items()]


def navzoo(*args: str, check: bool = True, timeout: int = 300) -> subprocess.CompletedProcess:
    """Run ``python -m navzoo.zoo.cli ARGS`` from the repository root."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HYDRA_FULL_ERROR": "0"}
    out = subprocess.run([sys.executable, "-m", "navzoo.zoo.cli", *args], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=timeout)
    if check and out.returncode != 0:
        raise AssertionError(f"navzoo {' '.join(args)} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")
    return out


def load_script(relative: str):
    """Import a script of the repository (``benchmarks/throughput.py``, ``experiments/quad/quad_failures.py``)."""
    import importlib.util

    script = ROOT / relative
    if not script.is_file():
        raise FileNotFoundError(f"no script {script}")
    spec = importlib.util.spec_from_file_location(f"navzoo_script_{script.stem}", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
