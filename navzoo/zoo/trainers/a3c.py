"""The A3C-family trainer of ``navzoo train`` (agent configs with ``kind: a3c``).

Run folder as for SB3 runs: ``config.yaml``, ``tb/``, ``checkpoint.pt`` (every
``checkpoint_every`` episodes, at the end and on SIGINT / SIGTERM; the one before it kept as
``checkpoint.prev.pt``; each with a sha256 sidecar), ``evaluations.json`` (the evaluator's
milestone results), ``final_model.pt`` and ``eval.json`` (final evaluation on the training
env). Rerunning resumes from ``checkpoint.pt``, or from ``checkpoint.prev.pt`` when the
newest one is damaged, unless ``resume=false``. A stop signal exits with 128 + its number.
"""

from __future__ import annotations

import signal
import sys
import time

import torch
from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf

from navzoo.callbacks.curriculum import LevelCurriculum
from navzoo.core.atomic import sidecar_path
from navzoo.zoo.runs import final_evaluation, finished_result, run_dir_for, save_run_config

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
    torch.set_num_threads(int(cfg.torch_threads))
    run_dir = run_dir_for(cfg)
    final_path = run_dir / "final_model.pt"
    total = int(cfg.agent.total_episodes)
    if not cfg.resume:
        for name in ("checkpoint.pt", "checkpoint.prev.pt", "final_model.pt", "eval.json", "evaluations.json"):
            (run_dir / name).unlink(missing_ok=True)
            sidecar_path(run_dir / name).unlink(missing_ok=True)
    done = finished_result(cfg, run_dir, final_path.exists())
    if done is not None:
        return done
    save_run_config(cfg, run_dir)
    agent = build_a3c_agent(cfg)
    t0 = time.perf_counter()
    try:
        agent.learn(total_episodes=total, log_dir=run_dir, progress_bar=bool(cfg.callbacks.progress_bar),
                    resume=bool(cfg.resume))
    except KeyboardInterrupt:
        signum = agent.stop_signal or signal.SIGINT
        print(f"{signal.Signals(signum).name}: checkpoint written to {run_dir / 'checkpoint.pt'} after "
              f"{agent.num_episodes} episodes; rerun the same command to resume", file=sys.stderr)
        raise SystemExit(128 + int(signum)) from None
    seconds = time.perf_counter() - t0
    agent.save(final_path)
    result = final_evaluation(cfg, run_dir, {"kind": "a3c", "path": str(final_path)}, final_path)
    where = f"level {result['env_kwargs']['level']} of " if "level" in result["env_kwargs"] else ""
    print(f"{cfg.name} seed {cfg.seed}: {agent.num_episodes} episodes, {agent.num_timesteps} steps in {seconds:.0f} s "
          f"this session; final eval on {where}the training env over {result['episodes']} episodes: success "
          f"{result['success_rate']:.2f} (milestones on the evaluation level: evaluations.json) -> {run_dir}")
    return result
