"""Section ``training``: training env steps per second, navzoo's TD3 beside SB3's own TD3 on Pendulum-v1.

* navzoo TD3: the ``nav_risk/td3`` preset (its DynamicObstacleNav-v0 keywords: 8 obstacles, speeds
  0.9 +- 0.6 m/s; its TD3 hyper-parameters: MLP 256-256, batch 256, ``train_freq=1``,
  ``gradient_steps=2``, action noise 0.1) built the way ``navzoo train`` builds it
  (``make_sb3_vec_env``, ``build_model``, ``EpisodeMetricsCallback``) for ``env.n_envs`` = each of
  ``train_envs``; its curriculum stages, evaluations, checkpoints and TensorBoard are left out;
* peer: stable-baselines3's ``TD3("MlpPolicy", ...)`` on ``Pendulum-v1`` (SB3's ``make_vec_env``
  with the same ``n_envs``) with the same hyper-parameters and action noise;
* both in their own child process on one torch thread (``navzoo train``'s ``torch_threads: 1``),
  the same budget: ``learning_starts`` random steps untimed, then ``train_steps`` env steps timed
  (gradient updates included), a fresh model per run. With ``n_envs`` = B, TD3 still does 2
  updates per vector step, so B worlds get B x fewer updates per env step (the figure is what a
  user gets from ``env.n_envs``, for navzoo and the peer alike);
* GRU-A3C (``GRUA3C`` with its defaults, QuadDepthAvoid-v1 level 1) with 1 and 2 worker processes:
  env steps/s between the step counters at the end of ``a3c_warmup`` steps and ``a3c_steps`` later
  (worker start-up excluded). No peer: no packaged A3C trains on a comparable env.
"""

from __future__ import annotations

import time
from typing import Any

from tqdm import tqdm

from .common import ChildError, peer_figure, peer_skipped, row, run_child

TITLE = "Training throughput"
PRESET = "nav_risk/td3"
PEER_ENV = "Pendulum-v1"
DEFAULTS = {"train_runs": 3, "train_steps": 2000, "learning_starts": 1000, "train_envs": "1,8",
            "a3c_workers": "1,2", "a3c_steps": 4000, "a3c_warmup": 500}
QUICK = {"train_runs": 1, "train_steps": 50, "learning_starts": 50, "train_envs": "1",
         "a3c_workers": "1", "a3c_steps": 20, "a3c_warmup": 5}
MODEL_KEYS = ("learning_rate", "buffer_size", "batch_size", "gamma", "tau", "train_freq", "gradient_steps",
              "policy_delay", "policy_kwargs")


def preset_config() -> dict[str, Any]:
    """The composed ``navzoo train experiment=nav_risk/td3`` config (env, wrappers, agent, callbacks)."""
    from hydra import compose, initialize_config_module
    from omegaconf import OmegaConf

    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        cfg = compose("train", overrides=[f"experiment={PRESET}"])
    out = OmegaConf.to_container(cfg, resolve=True)
    return {k: out[k] for k in ("env", "wrappers", "agent", "callbacks", "torch_threads")}


def window_callback(start: int, steps: int):
    """An SB3 callback timing ``steps`` env steps from the first step at or past ``start``; then it stops training."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Window(BaseCallback):
        def __init__(self):
            super().__init__()
            self.t0 = self.s0 = self.t1 = self.s1 = None

        def _on_step(self) -> bool:
            if self.t0 is None and self.num_timesteps >= start:
                self.t0, self.s0 = time.perf_counter(), self.num_timesteps
            elif self.t0 is not None and self.num_timesteps >= self.s0 + steps:
                self.t1, self.s1 = time.perf_counter(), self.num_timesteps
                return False
            return True

        def rate(self) -> float:
            if self.t1 is None:
                raise RuntimeError("training ended before the timed window was complete")
            return (self.s1 - self.s0) / (self.t1 - self.t0)

    return Window()


def child_td3(params: dict[str, Any]) -> dict[str, Any]:
    """One TD3 configuration in this (fresh) process: ``runs`` fresh models, env steps/s of each."""
    import numpy as np
    import torch

    torch.set_num_threads(int(params["config"]["torch_threads"]))
    cfg, n_envs, seed = params["config"], params["n_envs"], params["seed"]
    start, steps = params["learning_starts"], params["steps"]
    agent = {**cfg["agent"], "model": {**cfg["agent"]["model"], "learning_starts": start}}
    rates = []
    for run in range(params["runs"]):
        run_seed = seed + run
        if params["which"] == "navzoo":
            from omegaconf import OmegaConf

            import navzoo  # noqa: F401
            from navzoo.agents.sb3 import build_model
            from navzoo.agents.sb3_vec import make_sb3_vec_env
            from navzoo.callbacks import EpisodeMetricsCallback

            env_cfg = cfg["env"]
            venv = make_sb3_vec_env(env_cfg["id"], n_envs=n_envs, seed=run_seed, env_kwargs=env_cfg["kwargs"],
                                    vec_normalize=bool(env_cfg["vec_normalize"]),
                                    normalize_kwargs=env_cfg["normalize_kwargs"], wrappers=cfg["wrappers"])
            model = build_model(OmegaConf.create(agent), venv, run_seed)
            extra = [EpisodeMetricsCallback(window=int(cfg["callbacks"]["log_window"]))]
        else:
            from stable_baselines3 import TD3
            from stable_baselines3.common.env_util import make_vec_env
            from stable_baselines3.common.noise import NormalActionNoise

            venv = make_vec_env(PEER_ENV, n_envs=n_envs, seed=run_seed)
            m = agent["model"]
            n = int(np.prod(venv.action_space.shape))
            sigma = float(agent.get("action_noise_sigma") or 0.0)
            noise = NormalActionNoise(mean=np.zeros(n), sigma=sigma * np.ones(n)) if sigma > 0 else None
            model = TD3(m["policy"], venv, learning_starts=start, action_noise=noise, seed=run_seed,
                        **{k: m[k] for k in MODEL_KEYS if k in m})
            extra = []
        window = window_callback(start, steps)
        model.learn(total_timesteps=start + steps + 2 * n_envs, callback=[*extra, window], progress_bar=False)
        rates.append(window.rate())
        venv.close()
    return {"sps": rates}


def child_a3c(params: dict[str, Any]) -> dict[str, Any]:
    """GRU-A3C with ``workers`` processes in this (fresh) process: env steps/s after the warm-up."""
    from navzoo.agents.a3c import GRUA3C

    warmup, steps = params["warmup"], params["steps"]
    marks: dict[str, float] = {}
    agent = GRUA3C({"id": "QuadDepthAvoid-v1", "kwargs": {"level": 1}}, n_workers=params["workers"],
                   seed=params["seed"])

    def callback(stats) -> bool:
        now = time.perf_counter()
        if "t0" not in marks and agent.num_timesteps >= warmup:
            marks["t0"], marks["s0"] = now, agent.num_timesteps
        elif "t0" in marks and agent.num_timesteps >= marks["s0"] + steps:
            marks["t1"], marks["s1"] = now, agent.num_timesteps
            return False
        return True

    agent.learn(total_timesteps=10**9, callback=callback, progress_bar=False)
    return {"sps": (marks["s1"] - marks["s0"]) / (marks["t1"] - marks["t0"]), "steps": marks["s1"] - marks["s0"],
            "seconds": marks["t1"] - marks["t0"], "episodes": agent.num_episodes}


CHILDREN = {"td3": child_td3, "a3c": child_a3c}


def tasks(s: dict[str, Any]) -> list[str]:
    return [f"TD3 n_envs={b}" for b in s["train_envs"]] + [f"GRU-A3C {w} workers" for w in s["a3c_workers"]]


def run(s: dict[str, Any], bar: tqdm) -> tuple[list[dict[str, Any]], dict[str, Any], list[str]]:
    """Measure the section; returns (rows, extra JSON, notes)."""
    cfg = preset_config()
    rows: list[dict[str, Any]] = []
    budget = {"learning_starts": s["learning_starts"], "steps": s["train_steps"], "runs": s["train_runs"],
              "seed": s["seed"], "config": cfg}
    for b in s["train_envs"]:
        bar.set_postfix_str(f"navzoo TD3 n_envs={b}")
        nav = run_child("td3", {**budget, "which": "navzoo", "n_envs": b})
        peer_desc = f"SB3 TD3 on {PEER_ENV}, n_envs={b}, same hyper-parameters and budget"
        if s["no_peer"]:
            peer = peer_skipped(peer_desc, "skipped (--no-peer)")
        else:
            bar.set_postfix_str(f"SB3 TD3 {PEER_ENV} n_envs={b}")
            try:
                peer = peer_figure(peer_desc, run_child("td3", {**budget, "which": "sb3", "n_envs": b})["sps"])
            except ChildError as exc:
                peer = peer_skipped(peer_desc, "failed to run: " + str(exc).splitlines()[-1][:200])
        rows.append(row(f"td3_{b}", f"navzoo TD3 ({PRESET} preset), DynamicObstacleNav-v0, n_envs={b}",
                        "env steps/s", nav["sps"], peer=peer, n_envs=b, timed_steps=s["train_steps"],
                        learning_starts=s["learning_starts"]))
        bar.update()
    for w in s["a3c_workers"]:
        bar.set_postfix_str(f"GRU-A3C {w} workers")
        out = [run_child("a3c", {"workers": w, "warmup": s["a3c_warmup"], "steps": s["a3c_steps"],
                                 "seed": s["seed"] + k}) for k in range(s["train_runs"])]
        rows.append(row(f"a3c_{w}", f"GRU-A3C, QuadDepthAvoid-v1 level 1, {w} worker process(es)", "env steps/s",
                        [o["sps"] for o in out], workers=w, timed_steps=[o["steps"] for o in out],
                        warmup_steps=s["a3c_warmup"]))
        bar.update()
    notes = [f"TD3: {s['learning_starts']} untimed random steps, then {s['train_steps']} timed env steps "
             f"(updates included); median of {s['train_runs']} fresh models, navzoo and SB3 peer each in a child "
             "process on one torch thread",
             f"GRU-A3C: {s['a3c_steps']} env steps timed after {s['a3c_warmup']}; the rate is taken at episode ends"]
    return rows, {"td3_config": {k: cfg[k] for k in ("env", "wrappers", "agent")}}, notes
