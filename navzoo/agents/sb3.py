"""Building, loading and checkpoint handling for stable-baselines3 / sb3-contrib agents.

An agent config (``zoo_configs/agent/*.yaml``) holds a ``model`` node with ``_target_``
(the algorithm class, e.g. ``stable_baselines3.TD3``) and its hyper-parameters; it is
built with ``hydra.utils.instantiate``, so any SB3-compatible class works.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.noise import NormalActionNoise

from navzoo.callbacks.checkpoint import save_sb3_model as save_model
from navzoo.core.atomic import CheckpointError, verify_checksum

__all__ = ["build_model", "load_model", "save_model", "algorithm_class", "CheckpointError"]


def algorithm_class(agent_cfg: DictConfig | dict) -> type[BaseAlgorithm]:
    """The SB3 class named by ``agent_cfg.model._target_``."""
    target = OmegaConf.select(OmegaConf.create(agent_cfg), "model._target_")
    if target is None:
        raise ValueError("agent config has no model._target_ (e.g. stable_baselines3.TD3)")
    return get_class(target)


def build_model(agent_cfg: DictConfig, env, seed: int, tensorboard_log: str | None = None,
                verbose: int = 0) -> BaseAlgorithm:
    """A fresh model for ``env`` from an agent config."""
    extra: dict[str, Any] = {"env": env, "seed": seed, "tensorboard_log": tensorboard_log, "verbose": verbose}
    sigma = float(agent_cfg.get("action_noise_sigma", 0.0) or 0.0)
    if sigma > 0:
        n = int(np.prod(env.action_space.shape))
        extra["action_noise"] = NormalActionNoise(mean=np.zeros(n), sigma=sigma * np.ones(n))
    return instantiate(agent_cfg.model, **extra, _convert_="all")


def load_model(path: str | Path, algo: type[BaseAlgorithm], env=None, **kwargs) -> BaseAlgorithm:
    """Load an SB3 zip; a missing, corrupt or tampered file raises ``CheckpointError`` naming it.

    A ``<path>.sha256`` sidecar (``save_model``, the shipped checkpoints) is checked first.
    When ``env`` is given its spaces must match the checkpoint's; a mismatch names the space.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    verify_checksum(path)
    if not zipfile.is_zipfile(path):
        raise CheckpointError(f"checkpoint {path} is corrupt (not an SB3 zip archive)")
    try:
        model = algo.load(path, device="cpu", **kwargs)
    except Exception as exc:  # SB3 raises many kinds on a damaged archive
        raise CheckpointError(f"checkpoint {path} could not be loaded: {type(exc).__name__}: {exc}") from exc
    if env is not None:
        for name in ("observation_space", "action_space"):
            mine, theirs = getattr(model, name), getattr(env, name)
            if mine.shape != theirs.shape or type(mine) is not type(theirs):
                raise CheckpointError(
                    f"checkpoint {path} expects {name} {mine} but the env has {theirs}"
                )
        model.set_env(env)
    return model
