"""Periodic, crash-safe checkpoints of an SB3 training run that a rerun can resume from.

Every ``save_freq`` environment steps the callback writes, into ``directory``, one
checkpoint set named by its step count: ``model_<steps>.zip``, the replay buffer of
off-policy algorithms (``replay_buffer_<steps>.pkl``), the VecNormalize statistics
(``vecnormalize_<steps>.pkl``) when training normalises, and ``rng_<steps>.json`` (the
Python, numpy and torch global generator states, as plain JSON). Each file is written
atomically with a sha256 sidecar (``navzoo.core.atomic``), the model last, so a model file
that exists belongs to a complete set. The newest ``keep`` sets are kept.
``save_now`` does the same at once (on a stop signal or Ctrl-C); ``StopOnSignal`` ends
``learn`` at the next step once SIGINT/SIGTERM arrived. ``checkpoint_sets`` lists the sets
newest first, for a resume that walks back past damaged ones.

Built on SB3's ``BaseCallback`` rather than its ``CheckpointCallback``: that one writes in
place (a kill mid-write leaves a truncated zip), keeps every file, and saves replay buffer
and statistics under names a resume cannot pair with their model.
"""

from __future__ import annotations

import io
import json
import pickle
import random
import re
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from navzoo.core.atomic import atomic_save, remove_stale_temporaries, sidecar_path
from navzoo.core.signals import StopRequest

__all__ = ["RunCheckpointCallback", "StopOnSignal", "latest_checkpoint", "checkpoint_sets", "set_files",
           "rng_state", "restore_rng_state", "save_sb3_model"]

_MODEL = re.compile(r"model_(\d+)\.zip$")


def checkpoint_sets(directory: str | Path) -> list[tuple[int, Path]]:
    """(steps, model path) of every ``model_<steps>.zip`` in ``directory``, newest first."""
    found = []
    for p in Path(directory).glob("model_*.zip"):
        m = _MODEL.search(p.name)
        if m:
            found.append((int(m.group(1)), p))
    return sorted(found, reverse=True)


def latest_checkpoint(directory: str | Path) -> tuple[Path | None, int]:
    """(path, steps) of the newest ``model_<steps>.zip`` in ``directory`` (None, 0 if none)."""
    sets = checkpoint_sets(directory)
    return (sets[0][1], sets[0][0]) if sets else (None, 0)


def set_files(directory: str | Path, steps: int) -> dict[str, Path]:
    """The files of the checkpoint set at ``steps``: model, replay_buffer, vecnormalize, rng."""
    d = Path(directory)
    return {"model": d / f"model_{steps}.zip", "replay_buffer": d / f"replay_buffer_{steps}.pkl",
            "vecnormalize": d / f"vecnormalize_{steps}.pkl", "rng": d / f"rng_{steps}.json"}


def rng_state() -> dict:
    """The Python, numpy-global and torch generator states as plain JSON data."""
    version, internal, gauss = random.getstate()
    np_state = np.random.get_state(legacy=False)  # noqa: NPY002 (the global generator SB3 action noise draws from)
    return {"python": [version, list(internal), gauss],
            "numpy": {**np_state, "state": {"key": np_state["state"]["key"].tolist(),
                                            "pos": int(np_state["state"]["pos"])}},
            "torch": torch.get_rng_state().tolist()}


def restore_rng_state(state: dict) -> None:
    """Set the generators from ``rng_state()``'s dict."""
    version, internal, gauss = state["python"]
    random.setstate((version, tuple(internal), gauss))
    np_state = state["numpy"]
    key = np.asarray(np_state["state"]["key"], dtype=np.uint32)
    np.random.set_state({**np_state, "state": {"key": key, "pos": np_state["state"]["pos"]}})  # noqa: NPY002
    torch.set_rng_state(torch.tensor(state["torch"], dtype=torch.uint8))


class StopOnSignal(BaseCallback):
    """Return False from ``_on_step`` once ``request`` (a ``navzoo.core.signals.StopRequest``) holds a signal."""

    def __init__(self, request: StopRequest):
        super().__init__()
        self.request = request

    def _on_step(self) -> bool:
        return not self.request.requested


class RunCheckpointCallback(BaseCallback):
    """Save a checkpoint set (model, replay buffer, VecNormalize stats, RNG) every ``save_freq`` env steps."""

    def __init__(self, directory: str | Path, save_freq: int, keep: int = 2):
        super().__init__()
        if save_freq < 1 or keep < 1:
            raise ValueError(f"save_freq={save_freq} and keep={keep} must be >= 1")
        self.directory = Path(directory)
        self.save_freq, self.keep = save_freq, keep
        self._last = 0

    def _init_callback(self) -> None:
        self.directory.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(self.directory)  # left by a run killed in the middle of a write
        self._last = self.num_timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.save_freq:
            self.save_now()
        return True

    def save_now(self) -> Path:
        """Write a checkpoint set at the current step count; returns the model path."""
        self._last = steps = self.model.num_timesteps
        files = set_files(self.directory, steps)
        if isinstance(self.model, OffPolicyAlgorithm) and self.model.replay_buffer is not None:
            buffer = self.model.replay_buffer
            atomic_save(files["replay_buffer"], lambda f: pickle.dump(buffer, f, protocol=pickle.HIGHEST_PROTOCOL),
                        sidecar=True)
        normaliser = self.model.get_vec_normalize_env()
        if normaliser is not None:
            atomic_save(files["vecnormalize"], lambda f: pickle.dump(normaliser, f), sidecar=True)
        rng = json.dumps(rng_state()).encode()
        atomic_save(files["rng"], lambda f: f.write(rng), sidecar=True)
        save_sb3_model(self.model, files["model"])  # last: a model file means a complete set
        self._prune()
        return files["model"]

    def _prune(self) -> None:
        for steps, _ in checkpoint_sets(self.directory)[self.keep:]:
            for path in set_files(self.directory, steps).values():
                path.unlink(missing_ok=True)
                sidecar_path(path).unlink(missing_ok=True)


class _KeepOpenBytes(io.BytesIO):
    """A BytesIO that SB3's ``save`` cannot close (its ``with open_path(...)`` closes the stream it gets)."""

    def close(self) -> None:  # read after SB3 is done with it
        pass


def save_sb3_model(model, path: str | Path) -> Path:
    """``model.save`` into ``path`` atomically, with a sha256 sidecar."""
    buffer = _KeepOpenBytes()
    model.save(buffer)
    return atomic_save(path, lambda f: f.write(buffer.getvalue()), sidecar=True)
