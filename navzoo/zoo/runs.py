"""Run folders of ``navzoo train``: where a run lives and the files every trainer writes there.

``<run_root>/<name>/<seed>/`` holds ``config.yaml`` (the resolved run config) and, once the
run is finished, ``eval.json`` (its final evaluation); the trainers in
``navzoo.zoo.trainers`` add their checkpoints and logs. A rerun with ``resume=true`` of a
finished run returns its ``eval.json`` and trains nothing.
"""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from navzoo.core.seeding import final_eval_seeds
from navzoo.zoo.episodes import cell_metrics, evaluate_cells

__all__ = ["run_dir_for", "save_run_config", "finished_result", "write_eval", "final_evaluation"]


def run_dir_for(cfg: DictConfig) -> Path:
    """``<run_root>/<name>/<seed>``."""
    return Path(cfg.run_root) / str(cfg.name) / str(cfg.seed)


def save_run_config(cfg: DictConfig, run_dir: Path) -> None:
    """Create ``run_dir`` and write the resolved config to ``config.yaml``."""
    run_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, run_dir / "config.yaml", resolve=True)


def finished_result(cfg: DictConfig, run_dir: Path, budget_met) -> dict | None:
    """The ``eval.json`` of a complete run that ``cfg`` resumes, else None.

    Complete: ``eval.json`` exists and the trainer's budget is met (``budget_met``, truthy).
    """
    if cfg.resume and (run_dir / "eval.json").exists() and budget_met:
        print(f"run {run_dir} is complete; nothing to do (resume=false starts it over)")
        return json.loads((run_dir / "eval.json").read_text())
    return None


def write_eval(run_dir: Path, result: dict, indent: int = 2, end: str = "\n") -> None:
    """Write ``result`` to ``<run_dir>/eval.json``."""
    (run_dir / "eval.json").write_text(json.dumps(result, indent=indent) + end)


def final_evaluation(cfg: DictConfig, run_dir: Path, spec: dict, model_path: Path) -> dict:
    """Evaluate the policy ``spec`` on the training env and write the record to ``eval.json``.

    ``callbacks.final_eval_episodes`` episodes with the final-evaluation seeds
    (``navzoo.core.seeding.final_eval_seeds`` of ``callbacks.eval_seed``), in this process.
    """
    seeds = final_eval_seeds(int(cfg.callbacks.eval_seed), int(cfg.callbacks.final_eval_episodes))
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    records = evaluate_cells(cfg.env.id, [("train_env", env_kwargs, seeds)], spec, workers=0, progress=False)
    result = {"experiment": cfg.name, "seed": int(cfg.seed), "env_id": cfg.env.id, "env_kwargs": env_kwargs,
              "agent": cfg.agent.name, "model": str(model_path), **cell_metrics(records["train_env"]),
              "raw": records["train_env"]}
    write_eval(run_dir, result)
    return result
