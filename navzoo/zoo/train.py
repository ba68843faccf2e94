"""``navzoo train``: a hydra app that trains an agent on an env and fills a run folder.

    navzoo train experiment=nav_td3 seed=3 agent.total_timesteps=50000
    navzoo train -m seed=0,1,2 hydra/launcher=navzoo_joblib

Run folder ``<run_root>/<name>/<seed>/``: ``config.yaml`` (resolved), ``tb/`` (TensorBoard:
SB3's losses and ``time/fps``, ``rollout/success_rate``, ``rollout/collision_rate``,
``rollout/timeout_rate``, ``charts/SPS``, ``eval/*``), ``checkpoints/`` (model, replay
buffer, VecNormalize stats), ``final_model.zip``, ``eval.json`` (agents with ``kind: a3c``:
``navzoo.zoo.train_a3c``). Rerunning the same command
resumes from the newest checkpoint (``resume=false`` starts over); a finished run is
left as it is. Ctrl-C writes a checkpoint before stopping.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig, OmegaConf
from stable_baselines3.common.callbacks import CallbackList, EvalCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from navzoo.agents.sb3 import algorithm_class, build_model, load_model
from navzoo.agents.sb3_vec import make_sb3_vec_env
from navzoo.callbacks import EpisodeMetricsCallback, MilestoneEvalCallback, RunCheckpointCallback, latest_checkpoint
from navzoo.zoo.episodes import cell_metrics, evaluate_cells

__all__ = ["run_training", "run_dir_for", "main"]


def run_dir_for(cfg: DictConfig) -> Path:
    """``<run_root>/<name>/<seed>``."""
    return Path(cfg.run_root) / str(cfg.name) / str(cfg.seed)


def _make_env(cfg: DictConfig, n_envs: int, seed: int, evaluation: bool = False, stage_kwargs: dict | None = None):
    import navzoo  # noqa: F401  (registers the envs)

    norm = OmegaConf.to_container(cfg.env.normalize_kwargs, resolve=True)
    if evaluation:  # EvalCallback copies the training statistics into a frozen normaliser
        norm = {**norm, "training": False, "norm_reward": False}
    env_kwargs = {**OmegaConf.to_container(cfg.env.kwargs, resolve=True), **(stage_kwargs or {})}
    return make_sb3_vec_env(cfg.env.id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
                            vec_normalize=bool(cfg.env.vec_normalize), normalize_kwargs=norm,
                            wrappers=OmegaConf.to_container(cfg.wrappers, resolve=True))


def curriculum_stages(cfg: DictConfig) -> list[tuple[int, dict]]:
    """(end step, env keyword overrides) per stage; the last stage is the experiment's env itself.

    ``curriculum`` entries are ``{until: fraction of total_timesteps, kwargs: {...}}`` in order.
    """
    total = int(cfg.agent.total_timesteps)
    stages, last = [], 0.0
    for entry in cfg.get("curriculum") or []:
        until = float(entry["until"])
        if not last < until < 1.0:
            raise ValueError(f"curriculum 'until' values must increase within (0, 1); got {until} after {last}")
        stages.append((int(round(until * total)), OmegaConf.to_container(entry.get("kwargs", {}), resolve=True)))
        last = until
    return [*stages, (total, {})]


def _final_eval(cfg: DictConfig, run_dir: Path, model_path: Path, vecnorm: Path | None) -> dict:
    n = int(cfg.callbacks.final_eval_episodes)
    seeds = list(range(int(cfg.callbacks.eval_seed) + 100_000, int(cfg.callbacks.eval_seed) + 100_000 + n))
    spec = {"kind": "sb3", "path": str(model_path), "algo": cfg.agent.model._target_,
            "vecnormalize": str(vecnorm) if vecnorm else None,
            "env_wrappers": OmegaConf.to_container(cfg.wrappers, resolve=True)}
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    records = evaluate_cells(cfg.env.id, [("train_env", env_kwargs, seeds)], spec, workers=0, progress=False)
    result = {"experiment": cfg.name, "seed": int(cfg.seed), "env_id": cfg.env.id, "env_kwargs": env_kwargs,
              "agent": cfg.agent.name, "model": str(model_path), **cell_metrics(records["train_env"]),
              "raw": records["train_env"]}
    (run_dir / "eval.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def _load_or_build(cfg: DictConfig, venv, ckpt: Path | None, done_steps: int, run_dir: Path):
    """The model to train: resumed from ``ckpt`` (with replay buffer and VecNormalize stats) or fresh."""
    if ckpt is None:
        return build_model(cfg.agent, venv, int(cfg.seed), tensorboard_log=str(run_dir / "tb")), venv
    ckpt_dir = ckpt.parent
    if isinstance(venv, VecNormalize):
        stats = ckpt_dir / f"vecnormalize_{done_steps}.pkl"
        if stats.exists():
            venv = VecNormalize.load(str(stats), venv.venv)
    model = load_model(ckpt, algorithm_class(cfg.agent), env=venv, tensorboard_log=str(run_dir / "tb"))
    buffer = ckpt_dir / "replay_buffer.pkl"
    if isinstance(model, OffPolicyAlgorithm) and buffer.exists():
        model.load_replay_buffer(buffer)
    print(f"resuming {run_dir} from {ckpt.name} ({model.num_timesteps} steps)")
    return model, venv


def _milestone_callback(cfg: DictConfig, run_dir: Path) -> MilestoneEvalCallback:
    """Episode budget (``agent.total_episodes``) and milestone evaluations (``agent.evaluation``)."""
    ev = cfg.agent.get("evaluation") or {}
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    if ev.get("level") is not None:
        env_kwargs["level"] = int(ev.level)
    total = cfg.agent.get("total_episodes")
    return MilestoneEvalCallback(cfg.env.id, env_kwargs, list(ev.get("milestones", [])),
                                 episodes=int(ev.get("episodes", 50)), seed_base=int(cfg.callbacks.eval_seed),
                                 total_episodes=int(total) if total else None,
                                 log_path=run_dir / "evaluations.json")


def run_training(cfg: DictConfig) -> dict:
    """Train (or resume) the run described by ``cfg``; returns the final evaluation."""
    kind = cfg.agent.get("kind", "sb3")
    if kind == "a3c":
        from navzoo.zoo.train_a3c import run_a3c_training

        torch.set_num_threads(int(cfg.torch_threads))
        return run_a3c_training(cfg)
    if kind == "gravity_cnn":
        from navzoo.zoo.train_gravity import run_gravity_training

        torch.set_num_threads(int(cfg.torch_threads))
        return run_gravity_training(cfg)
    run_dir = run_dir_for(cfg)
    ckpt_dir = run_dir / "checkpoints"
    final_path = run_dir / "final_model.zip"
    if not cfg.resume and run_dir.exists():
        shutil.rmtree(run_dir / "checkpoints", ignore_errors=True)
        final_path.unlink(missing_ok=True)
    total = int(cfg.agent.total_timesteps)
    budget_met = latest_checkpoint(ckpt_dir)[1] >= total or (cfg.agent.get("total_episodes") and final_path.exists())
    if cfg.resume and (run_dir / "eval.json").exists() and budget_met:
        print(f"run {run_dir} is complete; nothing to do (resume=false starts it over)")
        return json.loads((run_dir / "eval.json").read_text())
    run_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, run_dir / "config.yaml", resolve=True)
    torch.set_num_threads(int(cfg.torch_threads))

    n_envs, seed = int(cfg.env.n_envs), int(cfg.seed)
    stages = curriculum_stages(cfg)
    ckpt, done_steps = latest_checkpoint(ckpt_dir) if cfg.resume else (None, 0)
    stage = next(k for k, (end, _) in enumerate(stages) if end > done_steps or k == len(stages) - 1)
    venv = _make_env(cfg, n_envs, seed, stage_kwargs=stages[stage][1])
    eval_env = _make_env(cfg, 1, int(cfg.callbacks.eval_seed), evaluation=True)
    model, venv = _load_or_build(cfg, venv, ckpt, done_steps, run_dir)

    cb = cfg.callbacks
    checkpoints = RunCheckpointCallback(ckpt_dir, int(cb.checkpoint_freq), keep=int(cb.keep_checkpoints))
    callbacks = [
        EpisodeMetricsCallback(window=int(cb.log_window)),
        checkpoints,
        EvalCallback(eval_env, n_eval_episodes=int(cb.n_eval_episodes), eval_freq=max(int(cb.eval_freq) // n_envs, 1),
                     log_path=str(run_dir / "eval"), deterministic=True, warn=False, verbose=0),
    ]
    if cfg.agent.get("total_episodes") or cfg.agent.get("evaluation"):
        callbacks.append(_milestone_callback(cfg, run_dir))
    callbacks = CallbackList(callbacks)
    t0 = time.perf_counter()
    fresh = ckpt is None
    for k in range(stage, len(stages)):
        end, kwargs = stages[k]
        if k > stage:  # next curriculum stage: same model and replay buffer, new worlds
            previous = venv
            venv = _make_env(cfg, n_envs, seed + 1000 * k, stage_kwargs=kwargs)
            if isinstance(venv, VecNormalize) and isinstance(previous, VecNormalize):
                venv.obs_rms, venv.ret_rms = previous.obs_rms, previous.ret_rms
            model.set_env(venv)
            previous.close()
        remaining = end - int(model.num_timesteps)
        if remaining <= 0:
            continue
        if len(stages) > 1:
            print(f"curriculum stage {k + 1}/{len(stages)} until step {end}: {kwargs or 'experiment env'}")
        try:
            model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=bool(cb.progress_bar),
                        reset_num_timesteps=fresh, tb_log_name="train")
        except KeyboardInterrupt:
            path = checkpoints.save_now()
            print(f"\ninterrupted: checkpoint written to {path}; rerun the same command to resume", file=sys.stderr)
            raise SystemExit(130) from None
        fresh = False
    train_seconds = time.perf_counter() - t0
    checkpoints.save_now()
    model.save(final_path)
    vecnorm = None
    if isinstance(model.get_vec_normalize_env(), VecNormalize):
        vecnorm = run_dir / "vecnormalize.pkl"
        model.get_vec_normalize_env().save(str(vecnorm))
    venv.close()
    eval_env.close()
    result = _final_eval(cfg, run_dir, final_path, vecnorm)
    print(f"{cfg.name} seed {seed}: {model.num_timesteps} steps in {train_seconds:.0f} s this session; "
          f"final eval over {result['episodes']} episodes: success {result['success_rate']:.2f}, "
          f"collision {result['collision_rate']:.2f}, timeout {result['timeout_rate']:.2f} -> {run_dir}")
    return result


@hydra.main(version_base="1.3", config_path="pkg://navzoo.zoo_configs", config_name="train")
def main(cfg: DictConfig) -> float:
    """Hydra entry point; returns the final success rate, or minus the MAE for the gravity CNN (for sweepers)."""
    result = run_training(cfg)
    if "success_rate" not in result:  # supervised runs (gravity CNN): minus the test roll + pitch MAE
        return -float(result["test"]["mae_roll"] + result["test"]["mae_pitch"])
    return float(result["success_rate"])


if __name__ == "__main__":
    main()
