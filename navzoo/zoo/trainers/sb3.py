"""The SB3 trainer of ``navzoo train`` (agent configs without ``kind``, or ``kind: sb3``).

Run folder ``<run_root>/<name>/<seed>/``: ``config.yaml`` (resolved), ``tb/`` (TensorBoard:
SB3's losses and ``time/fps``, ``rollout/success_rate``, ``rollout/collision_rate``,
``rollout/timeout_rate``, ``charts/SPS``, ``eval/*``), ``checkpoints/`` (model, replay
buffer, VecNormalize stats), ``final_model.zip``, ``eval.json``. A ``curriculum`` in the
run config trains in stages, each on its own env keywords, with one model and replay
buffer. ``callbacks.extra`` adds SB3 callbacks built from ``_target_`` specs (``wrappers=slam``:
the SLAM metrics, ``slam/*`` in TensorBoard). Rerunning the same command resumes from the
newest checkpoint set that loads (walking back past a damaged one, saying which it skipped
and why; ``resume=false`` starts over); a finished run is left as it is. SIGINT (Ctrl-C)
and SIGTERM stop training at the next step, write a checkpoint set and exit with 128 + the
signal number; the resumed run goes on with the step count, the curriculum stage, the replay
buffer, the VecNormalize statistics and the global RNG states of that checkpoint (the training
worlds restart their seeded sequence).
"""

from __future__ import annotations

import json
import pickle
import shutil
import signal
import sys
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from stable_baselines3.common.callbacks import CallbackList, EvalCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from navzoo.agents.sb3 import algorithm_class, build_model, load_model, save_model
from navzoo.agents.sb3_vec import make_sb3_vec_env
from navzoo.callbacks import EpisodeMetricsCallback, MilestoneEvalCallback, RunCheckpointCallback, latest_checkpoint
from navzoo.callbacks.checkpoint import StopOnSignal, checkpoint_sets, restore_rng_state, set_files
from navzoo.core.atomic import CheckpointError, atomic_save, first_loadable, verify_checksum
from navzoo.core.seeding import CURRICULUM_SEED_STRIDE
from navzoo.core.signals import StopRequest, stop_on_signals
from navzoo.zoo.runs import final_evaluation, finished_result, run_dir_for, save_run_config

__all__ = ["run_sb3_training", "curriculum_stages", "extra_callbacks"]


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
    spec = {"kind": "sb3", "path": str(model_path), "algo": cfg.agent.model._target_,
            "vecnormalize": str(vecnorm) if vecnorm else None,
            "env_wrappers": OmegaConf.to_container(cfg.wrappers, resolve=True)}
    return final_evaluation(cfg, run_dir, spec, model_path)


def _read_file(path: Path, read):
    """``read(path)`` after the checksum check; any failure becomes a CheckpointError naming ``path``."""
    try:
        verify_checksum(path)
        return read(path)
    except CheckpointError:
        raise
    except Exception as exc:  # noqa: BLE001 (unpickling and JSON errors of every kind)
        raise CheckpointError(f"{path} could not be read: {type(exc).__name__}: {exc}") from exc


def _load_set(cfg: DictConfig, ckpt_dir: Path, steps: int, run_dir: Path) -> dict:
    """Load and check every file of the checkpoint set at ``steps`` (no env yet); raises on any damage."""
    files = set_files(ckpt_dir, steps)
    model = load_model(files["model"], algorithm_class(cfg.agent), env=None, tensorboard_log=str(run_dir / "tb"))
    loaded = {"model": model, "steps": steps, "vecnormalize": None, "rng": None}
    legacy_buffer = ckpt_dir / "replay_buffer.pkl"  # navzoo <= 0.2 kept one unnamed buffer
    buffer = files["replay_buffer"] if files["replay_buffer"].exists() else legacy_buffer
    if isinstance(model, OffPolicyAlgorithm) and buffer.exists():
        _read_file(buffer, model.load_replay_buffer)
    if bool(cfg.env.vec_normalize) and files["vecnormalize"].exists():
        loaded["vecnormalize"] = _read_file(files["vecnormalize"], lambda p: pickle.loads(p.read_bytes()))
    if files["rng"].exists():
        loaded["rng"] = _read_file(files["rng"], lambda p: json.loads(p.read_text()))
    return loaded


def _resume_point(cfg: DictConfig, ckpt_dir: Path, run_dir: Path) -> dict | None:
    """The newest checkpoint set that loads (walking back past damaged ones, saying which), or None."""
    sets = checkpoint_sets(ckpt_dir) if cfg.resume else []
    try:
        _, loaded = first_loadable([p for _, p in sets],
                                   lambda p: _load_set(cfg, ckpt_dir, int(p.stem.split("_")[1]), run_dir),
                                   log=lambda line: print(line, file=sys.stderr))
    except CheckpointError as exc:
        raise CheckpointError(f"cannot resume {run_dir}: {exc} (resume=false starts the run over)") from None
    return loaded


def _attach(loaded: dict, venv, run_dir: Path):
    """The loaded model on ``venv`` (with the checkpoint's VecNormalize statistics); the RNG states restored."""
    stats = loaded["vecnormalize"]
    if stats is not None and isinstance(venv, VecNormalize):
        stats.set_venv(venv.venv)
        venv = stats
    model = loaded["model"]
    model.set_env(venv)
    if loaded["rng"] is not None:
        restore_rng_state(loaded["rng"])
    print(f"resuming {run_dir} from model_{loaded['steps']}.zip ({model.num_timesteps} steps)")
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


def extra_callbacks(cfg: DictConfig) -> list:
    """The SB3 callbacks of ``callbacks.extra`` (``{_target_: dotted.class, ...keywords}`` each), built."""
    from hydra.utils import instantiate

    built = []
    extra = cfg.callbacks.get("extra")
    for spec in OmegaConf.to_container(extra, resolve=True) if extra is not None else []:
        target = spec.get("_target_") if isinstance(spec, dict) else None
        if not isinstance(target, str) or "." not in target:
            raise ValueError(f"callbacks.extra entry {spec!r} needs a dotted _target_ such as "
                             "navzoo.callbacks.SlamMetricsCallback")
        built.append(instantiate(spec))
    return built


def run_sb3_training(cfg: DictConfig) -> dict:
    """Train (or resume) an SB3 run; returns the final evaluation."""
    run_dir = run_dir_for(cfg)
    ckpt_dir = run_dir / "checkpoints"
    final_path = run_dir / "final_model.zip"
    if not cfg.resume and run_dir.exists():
        shutil.rmtree(run_dir / "checkpoints", ignore_errors=True)
        final_path.unlink(missing_ok=True)
    total = int(cfg.agent.total_timesteps)
    budget_met = latest_checkpoint(ckpt_dir)[1] >= total or (cfg.agent.get("total_episodes") and final_path.exists())
    done = finished_result(cfg, run_dir, budget_met)
    if done is not None:
        return done
    save_run_config(cfg, run_dir)
    torch.set_num_threads(int(cfg.torch_threads))

    n_envs, seed = int(cfg.env.n_envs), int(cfg.seed)
    stages = curriculum_stages(cfg)
    loaded = _resume_point(cfg, ckpt_dir, run_dir)
    done_steps = loaded["steps"] if loaded else 0
    stage = next(k for k, (end, _) in enumerate(stages) if end > done_steps or k == len(stages) - 1)
    venv = _make_env(cfg, n_envs, seed + CURRICULUM_SEED_STRIDE * stage, stage_kwargs=stages[stage][1])
    eval_env = _make_env(cfg, 1, int(cfg.callbacks.eval_seed), evaluation=True)
    if loaded is None:
        model = build_model(cfg.agent, venv, seed, tensorboard_log=str(run_dir / "tb"))
    else:
        model, venv = _attach(loaded, venv, run_dir)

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
    callbacks += extra_callbacks(cfg)
    request = StopRequest()
    callbacks = CallbackList([StopOnSignal(request), *callbacks])
    t0 = time.perf_counter()
    fresh = loaded is None
    trained = False  # did this session call learn (a rerun of a run whose budget is met does not)
    for k in range(stage, len(stages)):
        end, kwargs = stages[k]
        if k > stage:  # next curriculum stage: same model and replay buffer, new worlds
            previous = venv
            venv = _make_env(cfg, n_envs, seed + CURRICULUM_SEED_STRIDE * k, stage_kwargs=kwargs)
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
            with stop_on_signals(request):
                model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=bool(cb.progress_bar),
                            reset_num_timesteps=fresh, tb_log_name="train")
        except KeyboardInterrupt:  # a second signal, or Ctrl-C outside learn's steps
            request.signum = request.signum or signal.SIGINT
        if request.requested:
            path = checkpoints.save_now()
            print(f"\n{request.name or 'interrupted'}: checkpoint written to {path} at step {model.num_timesteps}; "
                  "rerun the same command to resume", file=sys.stderr)
            raise SystemExit(request.exit_code)
        fresh, trained = False, True
    train_seconds = time.perf_counter() - t0
    if trained:  # else the loaded checkpoint set already holds this step count
        checkpoints.save_now()
    save_model(model, final_path)
    vecnorm = None
    if isinstance(model.get_vec_normalize_env(), VecNormalize):
        vecnorm = run_dir / "vecnormalize.pkl"
        normaliser = model.get_vec_normalize_env()
        atomic_save(vecnorm, lambda f: pickle.dump(normaliser, f), sidecar=True)
    venv.close()
    eval_env.close()
    result = _final_eval(cfg, run_dir, final_path, vecnorm)
    print(f"{cfg.name} seed {seed}: {model.num_timesteps} steps in {train_seconds:.0f} s this session; "
          f"final eval over {result['episodes']} episodes: success {result['success_rate']:.2f}, "
          f"collision {result['collision_rate']:.2f}, timeout {result['timeout_rate']:.2f} -> {run_dir}")
    return result
