"""Periodic checkpoints of a training run that a rerun can resume from.

Every ``save_freq`` environment steps the callback writes, into ``directory``,
``model_<steps>.zip``, the replay buffer of off-policy algorithms
(``replay_buffer.pkl``, only the latest: it is large) and the VecNormalize statistics
(``vecnormalize_<steps>.pkl``) when training normalises; it keeps the newest
``keep`` model files. ``save_now`` does the same at once (used on Ctrl-C).
``latest_checkpoint`` finds what a resume should load.
"""

from __future__ import annotations

import re
from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

__all__ = ["RunCheckpointCallback", "latest_checkpoint"]

_MODEL = re.compile(r"model_(\d+)\.zip$")


def latest_checkpoint(directory: str | Path) -> tuple[Path | None, int]:
    """(path, steps) of the newest ``model_<steps>.zip`` in ``directory`` (None, 0 if none)."""
    found = []
    for p in Path(directory).glob("model_*.zip"):
        m = _MODEL.search(p.name)
        if m:
            found.append((int(m.group(1)), p))
    if not found:
        return None, 0
    steps, path = max(found)
    return path, steps


class RunCheckpointCallback(BaseCallback):
    """Save model (+ replay buffer, + VecNormalize stats) every ``save_freq`` env steps."""

    def __init__(self, directory: str | Path, save_freq: int, keep: int = 2):
        super().__init__()
        if save_freq < 1 or keep < 1:
            raise ValueError(f"save_freq={save_freq} and keep={keep} must be >= 1")
        self.directory = Path(directory)
        self.save_freq, self.keep = save_freq, keep
        self._last = 0

    def _init_callback(self) -> None:
        self.directory.mkdir(parents=True, exist_ok=True)
        self._last = self.num_timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.save_freq:
            self.save_now()
        return True

    def save_now(self) -> Path:
        """Write a checkpoint at the current step count; returns the model path."""
        self._last = self.num_timesteps
        path = self.directory / f"model_{self.num_timesteps}.zip"
        self.model.save(path)
        if isinstance(self.model, OffPolicyAlgorithm):
            self.model.save_replay_buffer(self.directory / "replay_buffer.pkl")
        normaliser = self.model.get_vec_normalize_env()
        if normaliser is not None:
            normaliser.save(str(self.directory / f"vecnormalize_{self.num_timesteps}.pkl"))
        self._prune()
        return path

    def _prune(self) -> None:
        models = sorted(self.directory.glob("model_*.zip"), key=lambda p: int(_MODEL.search(p.name).group(1)))
        for old in models[: -self.keep]:
            old.unlink()
            steps = _MODEL.search(old.name).group(1)
            (self.directory / f"vecnormalize_{steps}.pkl").unlink(missing_ok=True)
