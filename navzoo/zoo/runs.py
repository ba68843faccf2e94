"""Run folders of ``navzoo train``: where a run lives and the files every trainer writes there.

``<run_root>/<name>/<seed>/`` holds ``config.yaml`` (the resolved run config),
``provenance.json`` (``navzoo.zoo.provenance``: navzoo version, git commit and dirty flag,
env id and version, Python and library versions of the code that made the run) and, once the
run is finished, ``eval.json`` (its final evaluation, with the same ``provenance`` as of its
writing); the trainers in ``navzoo.zoo.trainers`` add their checkpoints and logs. Every file
here is written atomically. A rerun with ``resume=true`` of a finished run returns its
``eval.json`` and trains nothing.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from navzoo.core.atomic import atomic_write_json, atomic_write_text
from navzoo.core.seeding import final_eval_seeds
from navzoo.zoo.episodes import cell_metrics, evaluate_cells
from navzoo.zoo.provenance import provenance

__all__ = ["run_dir_for", "save_run_config", "finished_result", "write_eval", "final_evaluation"]


def run_dir_for(cfg: DictConfig) -> Path:
    """``<run_root>/<name>/<seed>``."""
    return Path(cfg.run_root) / str(cfg.name) / str(cfg.seed)


def _env_id(cfg) -> str | None:
    env_id = OmegaConf.select(cfg, "env.id", default=None) if isinstance(cfg, DictConfig) else None
    return None if env_id is None else str(env_id)


def save_run_config(cfg: DictConfig, run_dir: Path) -> None:
    """Create ``run_dir``; write the resolved config to ``config.yaml`` and the run's ``provenance.json``.

    A resumed run (``resume=true`` and the folder has a ``provenance.json``) keeps the one
    it started with and, when the code or the env changed since, gets
    ``provenance_resumed.json`` (the latest session's) beside it."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(run_dir / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    record = provenance(_env_id(cfg))
    path = run_dir / "provenance.json"
    resuming = isinstance(cfg, DictConfig) and OmegaConf.select(cfg, "resume", default=False) is True
    if resuming and path.is_file():
        try:
            first = json.loads(path.read_text())
        except (ValueError, OSError):
            first = None  # unreadable: replaced by this one
        if isinstance(first, dict):
            if first != record:
                atomic_write_json(run_dir / "provenance_resumed.json", record)
            return
    atomic_write_json(path, record)


def finished_result(cfg: DictConfig, run_dir: Path, budget_met) -> dict | None:
    """The ``eval.json`` of a complete run that ``cfg`` resumes, else None.

    Complete: ``eval.json`` exists and the trainer's budget is met (``budget_met``, truthy).
    An ``eval.json`` that does not parse (damaged after it was written) is reported and the
    run is treated as unfinished: the trainer finds its budget met and evaluates again.
    """
    path = run_dir / "eval.json"
    if cfg.resume and path.exists() and budget_met:
        try:
            result = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(result, dict):
                raise ValueError(f"holds a {type(result).__name__}, not an object")
        except (UnicodeDecodeError, ValueError) as exc:
            print(f"{path} does not parse ({exc}); evaluating the final model again", file=sys.stderr)
            return None
        print(f"run {run_dir} is complete; nothing to do (resume=false starts it over)")
        return result
    return None


def write_eval(run_dir: Path, result: dict, indent: int = 2, end: str = "\n", env_id: str | None = None) -> None:
    """Write ``result`` to ``<run_dir>/eval.json`` atomically, with a ``provenance`` field.

    ``result`` gets the field in place (unless it has one): the provenance of the code
    writing it, on ``env_id`` (default: ``result["env_id"]``)."""
    if "provenance" not in result:
        result["provenance"] = provenance(env_id or result.get("env_id"))
    atomic_write_json(Path(run_dir) / "eval.json", result, indent=indent, end=end)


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
