"""GRU-A3C and A3C with an SB3-like API (``docs/papers/quad_gru_a3c.md``).

GRU-A3C is the asynchronous advantage actor-critic of Mnih et al. 2016 with a GRU(256) core
on depth images: ``model.py`` is the network, ``worker.py`` a worker's n-step rollouts and
A3C loss, ``returns.py`` the n-step / GAE returns, ``shared_adam.py`` the shared optimiser.
A3C is the paper's ablation, a dense core in place of the GRU. ``config.py`` lists and checks
every option; the research plug-ins (auxiliary heads, privileged critic) are in ``heads.py``.

Curriculum learning (the paper's CL; ``navzoo.callbacks.LevelCurriculum``): the env has
levels Env_Level 1-4 of increasing difficulty. Training starts at the first level; the
success of each episode played at the current level fills a window of ``window`` episodes,
and when the window is full and its mean reaches ``promote`` the trainer moves the level up
(the window restarts). The level is shared by all workers: a shared counter that each
worker reads at its episode starts. Ours: ``demote`` (a full window below it moves the
level down) and ``rehearse`` (an episode started below the top level is played at the top
level with probability p).

Written here rather than taken from a library because neither SB3 nor sb3-contrib has an
asynchronous (hogwild, multi-process) actor-critic, and A3C's known pitfalls (shared Adam
state, gradient hand-over since PyTorch 2.0, bootstrapping on truncation only, worker
failure handling) are the point of the reproduction.

    agent = GRUA3C("QuadDepthAvoid-v1", n_workers=2, curriculum=LevelCurriculum())
    agent.learn(total_episodes=5000, log_dir="runs/quad_gru_a3c_cl/0")
    action, state = agent.predict(obs, state, episode_start, deterministic=True)
    agent.save("model.pt"); agent = GRUA3C.load("model.pt")

The trainer (this process) starts ``n_workers`` spawned worker processes and, with
``eval_milestones``, one evaluator process; it reads their messages, keeps the shared
curriculum level, logs to TensorBoard (``rollout/ep_return``, ``rollout/success_rate``,
``curriculum/top_level_success_rate`` (a curriculum's top-level episodes, rehearsal ones included),
``curriculum/window_success_rate`` (the promotion window: episodes at the current level),
``curriculum/level``, ``time/SPS``, ``train/policy_loss``, ``train/value_loss``,
``train/entropy``, ``train/learning_rate``, ``train/<head>_loss`` for each auxiliary head
(``depth_loss``, ``mover_loss``, ``mover_columns_loss``), ``eval/success_rate``,
``eval/averaged_success_rate`` (with ``weight_averaging``)), shows a progress bar and
writes checkpoints.

``weight_averaging=beta`` > 0 keeps, in this process, an exponential moving average of the
shared weights (torch's ``AveragedModel`` with its EMA update, in shared memory), updated
once per finished episode: theta_avg <- beta theta_avg + (1 - beta) theta, a horizon of about
1 / (1 - beta) episodes. It is the weight averaging of Nikishin et al. 2018 ("Improving
stability in deep RL with weight averaging", SWA applied to A2C), here as an EMA so that
every milestone has an average. It does not touch training: the workers never see it. The
evaluator then plays each milestone with the shared weights and again with the average
(``evaluations.json``: the entry's ``averaged`` field), the checkpoint keeps the average,
and ``load(path, averaged=True)`` gives an agent that acts with it.

``snapshot_every=k`` > 0 also keeps the weights (and their average) each time the episode
count passes a multiple of k, in ``log_dir/snapshots/episodes_NNNNN.pt`` (``snapshot_path``;
``save(include_optimizer=False)``, loadable like any checkpoint). They are for choosing a
model among those training produced, on courses of its own (SB3's ``EvalCallback`` keeps its
``best_model`` the same way; ``benchmarks/quad_select.py`` does it offline on validation
seeds disjoint from the evaluation seeds), without retraining.
A worker that raises stops the run with that worker's traceback (``WorkerError``) and no
process left behind; Ctrl-C (or SIGTERM) writes a checkpoint and stops; ``learn(resume=True)`` in the
same ``log_dir`` continues from the newest checkpoint.
"""

from __future__ import annotations

import pickle
import queue as queue_mod
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import torch.multiprocessing as tmp
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn
from tqdm import tqdm

from navzoo.agents.a3c.config import build_a3c_config
from navzoo.agents.a3c.model import ActorCritic, to_tensor
from navzoo.agents.a3c.shared_adam import SharedAdam
from navzoo.agents.a3c.worker import (
    evaluate_policy,
    evaluator_main,
    make_env,
    scale_action,
    set_env_level,
    worker_main,
)
from navzoo.callbacks.curriculum import LevelCurriculum
from navzoo.core.atomic import (
    atomic_save,
    atomic_write_json,
    backup_path,
    first_loadable,
    remove_stale_temporaries,
    save_with_backup,
    verify_checksum,
)
from navzoo.core.signals import StopRequest

__all__ = ["GRUA3C", "A3C", "WorkerError", "AVERAGED_SUFFIX", "snapshot_path", "evaluate_checkpoint"]

CHECKPOINT_NAME = "checkpoint.pt"
CHECKPOINT_FORMAT = "navzoo-a3c/2"  # 2: plain data (spaces as space_summary), read with weights_only=True
AVERAGED_SUFFIX = "_averaged"  # the experiment name of a run's weight average (evaluate --averaged, quad_table)


class WorkerError(RuntimeError):
    """A worker or the evaluator raised; the message holds its traceback."""


def snapshot_path(log_dir: str | Path, episodes: int) -> Path:
    """Where ``learn`` keeps the snapshot taken when the episode count passed ``episodes``."""
    return Path(log_dir) / "snapshots" / f"episodes_{int(episodes):05d}.pt"


def _env_spec(env) -> dict:
    if isinstance(env, str):
        return {"id": env, "kwargs": {}}
    if isinstance(env, dict):
        if "id" not in env and "factory" not in env:
            raise ValueError(f"env spec {env!r} needs 'id' (with optional 'kwargs') or 'factory'")
        return dict(env)
    if callable(env):
        return {"factory": env}
    raise ValueError(f"env={env!r} must be an env id, a {{'id', 'kwargs'}} dict or a picklable factory")


class GRUA3C:
    """Asynchronous advantage actor-critic with a GRU core (``recurrent=False``: plain A3C)."""

    recurrent_default = True

    def __init__(self, env, seed: int = 0, curriculum: LevelCurriculum | None = None, **options):
        """``env``: an env id, an ``{"id", "kwargs"}`` spec or a picklable factory; ``curriculum``:
        the shared level's rule (``navzoo.callbacks.LevelCurriculum``), or None; ``seed`` and
        ``options``: the fields of :class:`~navzoo.agents.a3c.config.A3CConfig`, each checked
        there (an unknown key or a value out of its range raises ``ValueError`` naming it)."""
        self.config = cfg = build_a3c_config({**options, "seed": seed}, recurrent_default=self.recurrent_default)
        self.env_spec = _env_spec(env)
        probe = make_env(self.env_spec)
        self.observation_space, self.action_space = probe.observation_space, probe.action_space
        probe.close()
        self.model_kwargs, self.hp = cfg.model_kwargs(), cfg.hp()
        self.n_workers, self.learning_rate, self.seed = cfg.n_workers, cfg.learning_rate, cfg.seed
        self.curriculum = curriculum
        self.level = cfg.level if curriculum is None else curriculum.level
        self.eval_cfg = {"milestones": sorted(cfg.eval_milestones), "episodes": cfg.eval_episodes,
                         "level": cfg.eval_level, "seed_base": cfg.eval_seed_base}
        self.checkpoint_every, self.log_window, self.snapshot_every = \
            cfg.checkpoint_every, cfg.log_window, cfg.snapshot_every
        torch.manual_seed(self.seed)
        self.model = ActorCritic(self.observation_space, self.action_space, **self.model_kwargs)
        self.model.share_memory()
        self.optimizer = SharedAdam(self.model.parameters(), lr=self.learning_rate)
        self.averaged: AveragedModel | None = None
        if cfg.weight_averaging > 0:
            self.averaged = AveragedModel(self.model, multi_avg_fn=get_ema_multi_avg_fn(cfg.weight_averaging),
                                          use_buffers=True)
            self.averaged.share_memory()  # the evaluator process reads it
        self.num_timesteps, self.num_episodes, self.sessions = 0, 0, 0
        self.evaluations: list[dict] = []
        self.stop_signal: int | None = None  # the signal that stopped the last learn(), if one did

    # ------------------------------------------------------------------ training
    def learn(self, total_episodes: int | None = None, total_timesteps: int | None = None,
              callback: Callable[[dict], bool | None] | None = None, log_dir: str | Path | None = None,
              progress_bar: bool = True, resume: bool = False) -> GRUA3C:
        """Train until ``total_episodes`` or ``total_timesteps`` (counted over all sessions).

        ``callback(stats)`` is called with every finished episode's stats; returning False
        stops training. With ``log_dir``: TensorBoard events in ``log_dir/tb``, checkpoints
        in ``log_dir/checkpoint.pt`` every ``checkpoint_every`` episodes and at the end,
        evaluations in ``log_dir/evaluations.json``; ``resume=True`` loads the checkpoint first.
        """
        if (total_episodes is None) == (total_timesteps is None):
            raise ValueError("give exactly one of total_episodes and total_timesteps")
        log_dir = Path(log_dir) if log_dir is not None else None
        if resume and log_dir is not None:
            path = self.restore_latest(log_dir)
            if path is not None:
                print(f"resuming from {path}: {self.num_episodes} episodes, "
                      f"{self.num_timesteps} steps, level {self.level}")
        if log_dir is not None:
            remove_stale_temporaries(log_dir)
        if self._finished(total_episodes, total_timesteps):
            return self
        writer = None
        if log_dir is not None:
            from torch.utils.tensorboard import SummaryWriter

            log_dir.mkdir(parents=True, exist_ok=True)
            writer = SummaryWriter(str(log_dir / "tb"))
        ctx = tmp.get_context("spawn")
        counters = {"steps": ctx.Value("q", self.num_timesteps), "episodes": ctx.Value("q", self.num_episodes),
                    "level": ctx.Value("i", int(self.level or 0)), "final": ctx.Value("b", 0)}
        stop, messages = ctx.Event(), ctx.Queue()
        rehearsal = {"rehearse": self.curriculum.rehearse, "top_level": self.curriculum.top} if self.curriculum else {}
        hp = {**self.hp, **rehearsal, "session": self.sessions, "learning_rate": self.learning_rate,
              "budget": ("episodes", total_episodes) if total_episodes is not None else ("steps", total_timesteps)}
        self.sessions += 1
        procs = [ctx.Process(target=worker_main, name=f"a3c-worker-{rank}", daemon=True,
                             args=(rank, self.env_spec, self.model_kwargs, hp, self.model, self.optimizer,
                                   counters, stop, messages))
                 for rank in range(self.n_workers)]
        evaluator = None
        eval_cfg = {**self.eval_cfg, "done_until": max([e["milestone"] for e in self.evaluations], default=0)}
        if [m for m in eval_cfg["milestones"] if m > eval_cfg["done_until"]]:
            evaluator = ctx.Process(target=evaluator_main, name="a3c-evaluator", daemon=True,
                                    args=(self.env_spec, self.model_kwargs, eval_cfg, self.model, counters, stop,
                                          messages, None if self.averaged is None else self.averaged.module))
        window = {k: deque(maxlen=self.log_window) for k in ("return", "success", "length", "top_success")}
        target = total_episodes if total_episodes is not None else total_timesteps
        done_now = self.num_episodes if total_episodes is not None else self.num_timesteps
        bar = tqdm(total=target, initial=done_now, desc="a3c " + ("episodes" if total_episodes else "steps"),
                   disable=not progress_bar)
        t0, steps0 = time.perf_counter(), self.num_timesteps
        last_ckpt = last_snapshot = self.num_episodes
        interrupted = False
        request = StopRequest()
        in_main = threading.current_thread() is threading.main_thread()
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)} if in_main else {}
        for sig in previous:  # Ctrl-C and `kill` both stop the workers and write a checkpoint
            signal.signal(sig, request)
        try:
            for p in procs + ([evaluator] if evaluator else []):
                p.start()
            while True:
                try:
                    msg = messages.get(timeout=0.5)
                except queue_mod.Empty:
                    msg = None
                if request.signum is not None:
                    break
                if msg is None:
                    self._check_alive(procs + ([evaluator] if evaluator else []))
                    continue
                kind = msg[0]
                if kind == "error":
                    raise WorkerError(f"{msg[1]} failed:\n{msg[2]}")
                if kind == "eval":
                    self._record_eval(msg[1], writer, log_dir)
                    continue
                if kind == "eval_done":
                    evaluator = None
                    continue
                stats = msg[2]
                self.num_episodes = max(self.num_episodes, stats["episode"])
                if self.averaged is not None:  # one EMA step per finished episode (hogwild read of the weights)
                    self.averaged.update_parameters(self.model)
                self.num_timesteps = counters["steps"].value
                for k in ("return", "success", "length"):
                    window[k].append(stats[k])
                if self.curriculum is not None and stats["level"] == self.curriculum.top:
                    window["top_success"].append(stats["success"])
                if self.curriculum is not None:
                    new = self.curriculum.record(stats["success"], stats["level"])
                    if new is not None:
                        counters["level"].value = new
                        self.level = new
                        bar.write(f"curriculum: level {new} after {self.num_episodes} episodes")
                if writer is not None:
                    self._log(writer, stats, window, (self.num_timesteps - steps0) / (time.perf_counter() - t0))
                bar.update((self.num_episodes if total_episodes else self.num_timesteps) - bar.n)
                bar.set_postfix(level=counters["level"].value, success=f"{np.mean(window['success']):.2f}")
                if log_dir is not None and self.snapshot_every and \
                        self.num_episodes // self.snapshot_every > last_snapshot // self.snapshot_every:
                    self.save(snapshot_path(log_dir, self.num_episodes // self.snapshot_every * self.snapshot_every),
                              include_optimizer=False)
                    last_snapshot = self.num_episodes
                if log_dir is not None and self.num_episodes - last_ckpt >= self.checkpoint_every:
                    self.save(log_dir / CHECKPOINT_NAME, keep_previous=True)
                    last_ckpt = self.num_episodes
                if callback is not None and callback(stats) is False:
                    break
                if self._finished(total_episodes, total_timesteps):
                    break
            stop.set()
            counters["final"].value = 1
            if request.signum is None:
                self._drain_evaluator(evaluator, messages, writer, log_dir, request)
        except KeyboardInterrupt:
            interrupted = True
            raise
        finally:
            interrupted = interrupted or request.signum is not None
            stop.set()
            counters["final"].value = 1
            self.num_timesteps = counters["steps"].value
            self._shutdown(procs + ([evaluator] if evaluator else []))
            bar.close()
            if log_dir is not None and (interrupted or self.num_episodes > 0):
                self.save(log_dir / CHECKPOINT_NAME, keep_previous=True)
                if interrupted:
                    print(f"\ninterrupted: checkpoint written to {log_dir / CHECKPOINT_NAME}")
            if writer is not None:
                writer.close()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        if interrupted:
            self.stop_signal = request.signum
            raise KeyboardInterrupt(f"signal {request.signum}")
        return self

    def _finished(self, total_episodes, total_timesteps) -> bool:
        if total_episodes is not None:
            return self.num_episodes >= total_episodes
        return self.num_timesteps >= total_timesteps

    @staticmethod
    def _check_alive(procs) -> None:
        for p in procs:
            if p is not None and p.exitcode not in (None, 0):
                raise WorkerError(f"{p.name} died with exit code {p.exitcode} without a traceback")

    @staticmethod
    def _shutdown(procs) -> None:
        for p in procs:
            if p is None or p.pid is None:
                continue
            p.join(timeout=5.0)
            if p.is_alive():
                p.terminate()
                p.join(timeout=5.0)
            if p.is_alive():
                p.kill()
                p.join()

    def _drain_evaluator(self, evaluator, messages, writer, log_dir, request: StopRequest) -> None:
        """After training: let the evaluator finish the milestones already reached."""
        while evaluator is not None and evaluator.is_alive() and request.signum is None:
            try:
                msg = messages.get(timeout=0.5)
            except queue_mod.Empty:
                continue
            if msg[0] == "eval":
                self._record_eval(msg[1], writer, log_dir)
            elif msg[0] == "eval_done":
                break
            elif msg[0] == "error":
                raise WorkerError(f"{msg[1]} failed:\n{msg[2]}")

    def _record_eval(self, result: dict, writer, log_dir) -> None:
        self.evaluations.append(result)
        if writer is not None:
            writer.add_scalar("eval/success_rate", result["success_rate"], result["milestone"])
            writer.add_scalar("eval/return", result["return"], result["milestone"])
            if "averaged" in result:
                writer.add_scalar("eval/averaged_success_rate", result["averaged"]["success_rate"], result["milestone"])
        if log_dir is not None:
            atomic_write_json(Path(log_dir) / "evaluations.json", self.evaluations)

    def _log(self, writer, stats: dict, window: dict, sps: float) -> None:
        step = self.num_timesteps
        writer.add_scalar("rollout/ep_return", float(np.mean(window["return"])), step)
        writer.add_scalar("rollout/success_rate", float(np.mean(window["success"])), step)
        writer.add_scalar("rollout/ep_length", float(np.mean(window["length"])), step)
        writer.add_scalar("rollout/episodes", self.num_episodes, step)
        # the shared level (a rehearsal episode's own level is the top one)
        writer.add_scalar("curriculum/level", self.level if self.curriculum is not None else stats["level"], step)
        if window["top_success"]:
            writer.add_scalar("curriculum/top_level_success_rate", float(np.mean(window["top_success"])), step)
        if self.curriculum is not None and self.curriculum.success_rate is not None:  # the promotion window
            writer.add_scalar("curriculum/window_success_rate", self.curriculum.success_rate, step)
        writer.add_scalar("time/SPS", sps, step)
        for key in ("policy_loss", "value_loss", "entropy", "learning_rate"):
            writer.add_scalar(f"train/{key}", stats[key], step)
        for head in self.model.aux_heads:  # plug-ins (heads.py)
            writer.add_scalar(f"train/{head.stat}", stats[head.stat], step)

    # ------------------------------------------------------------------ inference
    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """Actions for one observation or a batch, SB3-style.

        ``state`` is the GRU hidden state, (B, ``model.state_size``).
        """
        layout = self.model.layout
        if layout.is_dict:
            probe = observation[layout.image_key if layout.image_key is not None else layout.vector_key]
        else:
            probe = observation
        batched = np.ndim(probe) > (3 if layout.image_key is not None else 1)
        image, vector = to_tensor(layout, observation, batched)
        batch = (image if image is not None else vector).shape[0]
        hidden = self.model.initial_state(batch) if state is None else torch.as_tensor(np.asarray(state),
                                                                                     dtype=torch.float32)
        if episode_start is not None:
            starts = torch.as_tensor(np.asarray(episode_start, dtype=bool).reshape(-1))
            hidden = torch.where(starts[:, None], torch.zeros_like(hidden), hidden)
        with torch.no_grad():
            a, b, _, hidden = self.model(image, vector, hidden)
            action = self.model.deterministic_action(a, b) if deterministic else \
                self.model.action_distribution(a, b).sample()
        action = np.stack([scale_action(self.action_space, a) for a in action])
        return (action if batched else action[0]), hidden.numpy()

    # ------------------------------------------------------------------ persistence
    def _config(self) -> dict:
        spec = {k: v for k, v in self.env_spec.items() if k != "factory"}
        return {"class": type(self).__name__, "env_spec": spec, "model_kwargs": self.model_kwargs, "hp": self.hp,
                "n_workers": self.n_workers, "learning_rate": self.learning_rate, "eval_cfg": self.eval_cfg,
                "checkpoint_every": self.checkpoint_every, "log_window": self.log_window,
                "snapshot_every": self.snapshot_every}

    def save(self, path: str | Path, include_optimizer: bool = True, keep_previous: bool = False) -> Path:
        """Weights, optimizer state, counters, curriculum and evaluations in one torch file.

        Plain data only (tensors, numbers, strings, lists, dicts; the spaces as
        ``space_summary``), so ``load`` reads it with ``torch.load(weights_only=True)``;
        written atomically with a sha256 sidecar (``navzoo.core.atomic``).
        ``include_optimizer=False`` leaves out the Adam moments (a third of the size): enough
        for ``predict`` and evaluation, and training from it restarts the moments.
        ``keep_previous=True`` first moves the file there to ``<stem>.prev.pt`` (a resume falls
        back to it when the newest one is damaged).
        """
        path = Path(path)
        payload = {
            "format": CHECKPOINT_FORMAT,
            "config": self._config(), "spaces": {"observation": space_summary(self.observation_space),
                                                 "action": space_summary(self.action_space)},
            "model": self.model.state_dict(), "optimizer": self.optimizer.state_dict() if include_optimizer else None,
            "num_timesteps": self.num_timesteps, "num_episodes": self.num_episodes, "sessions": self.sessions,
            "level": self.level, "curriculum": self.curriculum.state_dict() if self.curriculum else None,
            "curriculum_args": None if self.curriculum is None else {
                "levels": self.curriculum.levels, "promote": self.curriculum.promote,
                "demote": self.curriculum.demote, "window": self.curriculum.window,
                "rehearse": self.curriculum.rehearse},
            "evaluations": self.evaluations,
            "averaged": None if self.averaged is None else self.averaged.state_dict(),
        }
        write = (lambda f: torch.save(payload, f))
        return save_with_backup(path, write) if keep_previous else atomic_save(path, write, sidecar=True)

    def restore_latest(self, log_dir: str | Path) -> Path | None:
        """Restore ``log_dir/checkpoint.pt``, or ``checkpoint.prev.pt`` when that one is damaged; the path used.

        None when neither exists; ``CheckpointError`` naming both when neither loads.
        """
        newest = Path(log_dir) / CHECKPOINT_NAME
        path, _ = first_loadable([newest, backup_path(newest)], self._restore,
                                 log=lambda line: print(line, file=sys.stderr))
        return path

    def _restore(self, path: Path) -> None:
        payload = _read(path)
        _check_spaces(path, payload, self.observation_space, self.action_space)
        self.model.load_state_dict(payload["model"])
        if payload.get("optimizer") is not None:
            self.optimizer.load_state_dict(payload["optimizer"])
        if self.averaged is not None and payload.get("averaged") is not None:
            self.averaged.load_state_dict(payload["averaged"])
        self.num_timesteps, self.num_episodes = payload["num_timesteps"], payload["num_episodes"]
        self.sessions, self.level, self.evaluations = payload["sessions"], payload["level"], payload["evaluations"]
        if self.curriculum is not None and payload["curriculum"] is not None:
            self.curriculum.load_state_dict(payload["curriculum"])

    @classmethod
    def load(cls, path: str | Path, env=None, averaged: bool = False) -> GRUA3C:
        """An agent from ``save``; ``env`` (id, spec or factory) replaces the saved env spec.

        ``averaged=True``: the agent's model gets the checkpoint's averaged weights
        (``weight_averaging``), so ``predict`` acts with them; training it further starts
        from them.
        """
        payload = _read(Path(path))
        if averaged and payload.get("averaged") is None:
            raise ValueError(f"averaged=True, but checkpoint {path} holds no averaged weights "
                             f"(trained with weight_averaging=0)")
        cfg = payload["config"]
        klass = {"GRUA3C": GRUA3C, "A3C": A3C}.get(cfg["class"], cls)
        curriculum = LevelCurriculum(**payload["curriculum_args"]) if payload.get("curriculum_args") else None
        agent = klass(env if env is not None else cfg["env_spec"], n_workers=cfg["n_workers"],
                      learning_rate=cfg["learning_rate"], curriculum=curriculum,
                      eval_milestones=cfg["eval_cfg"]["milestones"], eval_episodes=cfg["eval_cfg"]["episodes"],
                      eval_level=cfg["eval_cfg"]["level"], eval_seed_base=cfg["eval_cfg"]["seed_base"],
                      checkpoint_every=cfg["checkpoint_every"], log_window=cfg["log_window"],
                      snapshot_every=cfg.get("snapshot_every", 0),
                      **{k: v for k, v in cfg["hp"].items() if k != "seed"}, seed=cfg["hp"]["seed"],
                      **cfg["model_kwargs"])
        agent._restore(Path(path))
        if averaged:
            agent.model.load_state_dict(agent.averaged.module.state_dict())
        return agent


def evaluate_checkpoint(path: str | Path, averaged: bool, episodes: int, seed_base: int, level: int | None,
                        env=None) -> dict:
    """Deterministic episodes of a saved agent (its weights, or with ``averaged`` their average) on
    ``level``, with reset seeds ``seed_base + i``: the milestone evaluator's code path, so on the
    evaluator's seeds a checkpoint flies the courses its milestones were scored on. ``env`` (an id,
    spec or factory) replaces the env the checkpoint was trained on. Module level, so that a
    process pool can run it."""
    agent = GRUA3C.load(path, env=env, averaged=averaged)
    env = make_env(agent.env_spec)
    if level is not None:
        set_env_level(env, level)
    try:
        result = evaluate_policy(agent.model, env, int(episodes), int(seed_base))
    finally:
        env.close()
    return {k: result[k] for k in ("success_rate", "return", "length", "successes")}


def space_summary(space) -> dict:
    """A Gymnasium space as plain data: ``{"type", "shape", "dtype"}`` (Box, Discrete), nested for Dict."""
    if isinstance(space, gym.spaces.Dict):
        return {"type": "Dict", "spaces": {k: space_summary(v) for k, v in space.spaces.items()}}
    return {"type": type(space).__name__, "shape": [int(n) for n in (space.shape or ())],
            "dtype": None if space.dtype is None else str(space.dtype)}


def _check_spaces(path: Path, payload: dict, observation_space, action_space) -> None:
    from navzoo.agents.sb3 import CheckpointError

    saved = payload.get("spaces")
    if saved is None:  # a legacy checkpoint: its spaces were unpickled
        saved = {"observation": space_summary(payload["observation_space"]),
                 "action": space_summary(payload["action_space"])}
    for name, space in (("observation", observation_space), ("action", action_space)):
        if saved[name] != space_summary(space):
            raise CheckpointError(f"checkpoint {path} was trained on the {name} space {saved[name]}, "
                                  f"but the env has {space_summary(space)}")


def _read(path: Path) -> dict:
    """The checkpoint's payload, read with ``torch.load(weights_only=True)`` after its sidecar check.

    Checkpoints of navzoo <= 0.2 hold pickled Gymnasium spaces: they load with exactly the
    five globals those need allowed (``LEGACY_GLOBALS``), still under ``weights_only=True``.
    """
    from navzoo.agents.sb3 import CheckpointError

    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    verify_checksum(path)
    try:
        with torch.serialization.safe_globals(_legacy_globals()):
            return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        refused = next((line.strip() for line in str(exc).splitlines() if "got" in line), "")
        raise CheckpointError(f"checkpoint {path} holds pickled Python objects that a safe load refuses ({refused}); "
                              f"only tensors and plain data are read") from None
    except Exception as exc:
        raise CheckpointError(f"checkpoint {path} could not be loaded: {type(exc).__name__}: "
                              f"{str(exc).splitlines()[0] if str(exc) else ''}") from exc


def _legacy_globals() -> list:
    """What a navzoo <= 0.2 A3C checkpoint needs unpickled: its two spaces (Box, Dict) and their arrays."""
    from numpy._core.multiarray import _reconstruct

    return [_reconstruct, np.ndarray, np.dtype, gym.spaces.Box, gym.spaces.Dict,
            *{type(np.dtype(t)) for t in ("bool", "uint8", "float32", "float64", "int64")}]


class A3C(GRUA3C):
    """The ablation: A3C with a dense layer in place of the GRU."""

    recurrent_default = False
