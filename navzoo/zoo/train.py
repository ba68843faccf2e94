"""``navzoo train``: a hydra app that trains an agent on an env and fills a run folder.

    navzoo train experiment=nav_risk/td3 seed=3 agent.total_timesteps=50000
    navzoo train -m seed=0,1,2 hydra/launcher=navzoo_joblib

``run_training`` hands the run config to the trainer of its ``agent.kind``
(``navzoo.zoo.trainers``): ``sb3`` (the default: SB3 algorithms, curriculum stages),
``a3c`` (the A3C family) or ``gravity_cnn`` (the supervised gravity CNN). Every run lives in
``<run_root>/<name>/<seed>/`` (``navzoo.zoo.runs``) with its resolved ``config.yaml`` and,
when done, ``eval.json``. Rerunning the same command resumes from the newest checkpoint
(``resume=false`` starts over); a finished run is left as it is. Ctrl-C writes a checkpoint
before stopping.

The config is typed (``navzoo.zoo.schema``): a wrong type or an unknown key in an override or
a preset (``seed=abc``, ``env.n_envs=2.7``, ``callbacks.bogus=1``), or a bool override other
than ``true`` / ``false`` (``resume=off``), fails before hydra makes the run folder.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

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


@hydra.main(version_base="1.3", config_path="pkg://navzoo.zoo_configs", config_name="train")
def main(cfg: DictConfig) -> float:
    """Hydra entry point; returns the final success rate, or minus the MAE for the gravity CNN (for sweepers)."""
    result = run_training(cfg)
    if "success_rate" not in result:  # supervised runs (gravity CNN): minus the test roll + pitch MAE
        return -float(result["test"]["mae_roll"] + result["test"]["mae_pitch"])
    return float(result["success_rate"])


if __name__ == "__main__":
    main()
