"""``navzoo train`` for the A3C family (agent configs with ``kind: a3c``).

Run folder as for SB3 runs: ``config.yaml``, ``tb/``, ``checkpoint.pt`` (every
``checkpoint_every`` episodes, at the end and on Ctrl-C), ``evaluations.json`` (the
evaluator's milestone results), ``final_model.pt`` and ``eval.json`` (final evaluation on
the training env). Rerunning resumes from ``checkpoint.pt`` unless ``resume=false``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf

from navzoo.callbacks.curriculum import LevelCurriculum
from navzoo.zoo.episodes import cell_metrics, evaluate_cells

__all__ = ["run_a3c_training", "build_a3c_agent"]


def build_a3c_agent(cfg: DictConfig):
    """The agent a run config describes (env spec, hyper-parameters, curriculum, evaluator)."""
    agent_cfg = cfg.agent
    cls = get_class(agent_cfg.model._target_)
    kwargs = {k: v for k, v in OmegaConf.to_container(agent_cfg.model, resolve=True).items() if k != "_target_"}
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    curriculum = None
    if agent_cfg.get("curriculum"):
        curriculum = LevelCurriculum(**OmegaConf.to_container(agent_cfg.curriculum, resolve=True),
                                     start=env_kwargs.get("level"))
    ev = agent_cfg.get("evaluation") or {}
    return cls({"id": cfg.env.id, "kwargs": env_kwargs}, seed=int(cfg.seed), curriculum=curriculum,
               level=env_kwargs.get("level"), eval_milestones=list(ev.get("milestones", [])),
               eval_episodes=int(ev.get("episodes", 20)), eval_level=ev.get("level"),
               eval_seed_base=int(cfg.callbacks.eval_seed), **kwargs)


def run_a3c_training(cfg: DictConfig) -> dict:
    """Train (or resume) an A3C-family run; returns the final evaluation."""
    from navzoo.zoo.train import run_dir_for

    run_dir = run_dir_for(cfg)
    final_path = run_dir / "final_model.pt"
    total = int(cfg.agent.total_episodes)
    if not cfg.resume:
        for name in ("checkpoint.pt", "final_model.pt", "eval.json", "evaluations.json"):
            (run_dir / name).unlink(missing_ok=True)
    elif (run_dir / "eval.json").exists() and final_path.exists():
        print(f"run {run_dir} is complete; nothing to do (resume=false starts it over)")
        return json.loads((run_dir / "eval.json").read_text())
    run_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, run_dir / "config.yaml", resolve=True)
    agent = build_a3c_agent(cfg)
    t0 = time.perf_counter()
    try:
        agent.learn(total_episodes=total, log_dir=run_dir, progress_bar=bool(cfg.callbacks.progress_bar),
                    resume=bool(cfg.resume))
    except KeyboardInterrupt:
        print("rerun the same command to resume", file=sys.stderr)
        raise SystemExit(130) from None
    seconds = time.perf_counter() - t0
    agent.save(final_path)
    result = _final_eval(cfg, run_dir, final_path)
    where = f"level {result['env_kwargs']['level']} of " if "level" in result["env_kwargs"] else ""
    print(f"{cfg.name} seed {cfg.seed}: {agent.num_episodes} episodes, {agent.num_timesteps} steps in {seconds:.0f} s "
          f"this session; final eval on {where}the training env over {result['episodes']} episodes: success "
          f"{result['success_rate']:.2f} (milestones on the evaluation level: evaluations.json) -> {run_dir}")
    return result


def _final_eval(cfg: DictConfig, run_dir: Path, model_path: Path) -> dict:
    n = int(cfg.callbacks.final_eval_episodes)
    base = int(cfg.callbacks.eval_seed) + 100_000
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    spec = {"kind": "a3c", "path": str(model_path)}
    records = evaluate_cells(cfg.env.id, [("train_env", env_kwargs, list(range(base, base + n)))], spec, workers=0,
                             progress=False)
    result = {"experiment": cfg.name, "seed": int(cfg.seed), "env_id": cfg.env.id, "env_kwargs": env_kwargs,
              "agent": cfg.agent.name, "model": str(model_path), **cell_metrics(records["train_env"]),
              "raw": records["train_env"]}
    (run_dir / "eval.json").write_text(json.dumps(result, indent=2) + "\n")
    return result
