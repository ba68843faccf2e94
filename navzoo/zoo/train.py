"""``navzoo train``: a hydra app that trains an agent on an env and fills a run folder.

    navzoo train experiment=nav_risk/td3 seed=3 agent.total_timesteps=50000
    navzoo train -m seed=0,1,2 hydra/launcher=navzoo_joblib

``run_training`` hands the run config to the trainer of its ``agent.kind``
(``navzoo.zoo.trainers``): ``sb3`` (the default: SB3 algorithms, curriculum stages),
``a3c`` (the A3C family) or ``gravity_cnn`` (the supervised gravity CNN). Every run lives in
``<run_root>/<name>/<seed>/`` (``navzoo.zoo.runs``) with its resolved ``config.yaml`` and,
when done, ``eval.json``. Rerunning the same command resumes from the newest checkpoint
(``resume=false`` starts over); a finished run is left as it is. SIGINT (Ctrl-C) and SIGTERM
write a checkpoint before stopping (exit code 128 + the signal number).

A launch that fails (a value out of range, an env keyword it does not know, a damaged
checkpoint no resume can get past, a full disk) prints one line naming the key or the file
and exits with code 1, without a traceback (``NAVZOO_TRACEBACK=1`` shows it); a run folder
that this launch created and that holds no checkpoint yet is removed again.

The config is typed (``navzoo.zoo.schema``): a wrong type or an unknown key in an override or
a preset (``seed=abc``, ``env.n_envs=2.7``, ``callbacks.bogus=1``), or a bool override other
than ``true`` / ``false`` (``resume=off``), fails before hydra makes the run folder.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig

from navzoo.core.atomic import CheckpointError
from navzoo.zoo.runs import run_dir_for
from navzoo.zoo.trainers.sb3 import curriculum_stages, run_sb3_training

__all__ = ["run_training", "run_dir_for", "curriculum_stages", "main"]


def run_training(cfg: DictConfig) -> dict:
    """Train (or resume) the run described by ``cfg``; returns the final evaluation."""
    kind = cfg.agent.get("kind", "sb3")
    if kind == "a3c":
        from navzoo.zoo.trainers.a3c import run_a3c_training

        return run_a3c_training(cfg)
    if kind == "gravity_cnn":
        from navzoo.zoo.trainers.supervised import run_gravity_training

        return run_gravity_training(cfg)
    return run_sb3_training(cfg)


# what hydra and a launch write before any training: a folder holding only these has nothing to lose
_HYDRA_FILES = {".hydra", "train.log"}
_SETUP_FILES = _HYDRA_FILES | {"config.yaml", "provenance.json", "provenance_resumed.json", "tb"}


def _holds_more_than(run_dir: Path, names: set[str]) -> bool:
    return run_dir.is_dir() and any(p.name not in names for p in run_dir.iterdir())


def _remove_new_folder(run_dir: Path, run_root: Path) -> None:
    """Remove ``run_dir`` and the parents it leaves empty, up to (not including) ``run_root``."""
    shutil.rmtree(run_dir, ignore_errors=True)
    for parent in run_dir.parents:
        if parent == run_root or run_root not in parent.parents:
            break
        try:
            parent.rmdir()  # only when empty
        except OSError:
            break


@hydra.main(version_base="1.3", config_path="pkg://navzoo.zoo_configs", config_name="train")
def main(cfg: DictConfig) -> float:
    """Hydra entry point; returns the final success rate, or minus the MAE for the gravity CNN (for sweepers)."""
    run_dir = run_dir_for(cfg)
    earlier = _holds_more_than(run_dir, _HYDRA_FILES)
    try:
        result = run_training(cfg)
    except (CheckpointError, OSError, ValueError) as exc:
        if os.environ.get("NAVZOO_TRACEBACK") == "1":
            raise
        if not earlier and not _holds_more_than(run_dir, _SETUP_FILES):  # nothing trained: no folder left
            _remove_new_folder(run_dir, Path(cfg.run_root))
        print(f"navzoo train: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise SystemExit(1) from None
    if "success_rate" not in result:  # supervised runs (gravity CNN): minus the test roll + pitch MAE
        return -float(result["test"]["mae_roll"] + result["test"]["mae_pitch"])
    return float(result["success_rate"])


if __name__ == "__main__":
    main()
