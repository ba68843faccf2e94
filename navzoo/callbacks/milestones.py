"""Episode-budget training for SB3 agents with evaluations at episode milestones.

The quad results table (``docs/papers/quad_gru_a3c.md``, Table 2) reports the success rate on
the top level after 1000, 2000, ... training episodes, so SB3 baselines must be stopped
and evaluated by episode count, as the GRU-A3C trainer is. ``MilestoneEvalCallback``
counts finished training episodes over all envs; when the count passes a milestone it
plays ``episodes`` deterministic episodes of the current model on a separate env
(``env_id`` with ``env_kwargs``, e.g. ``level=4``; ``env_id`` may also be an env
factory) reset with seeds ``seed_base + i`` (recurrent policies get their state and
episode starts; a model trained under ``VecNormalize`` with ``norm_obs`` sees its
observations normalised with the training statistics), appends the result to
``evaluations`` (same fields as the A3C evaluator's) and to ``log_path`` as JSON, and
stops training at ``total_episodes``. A resumed run continues counting from the last
recorded milestone.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from navzoo.core.atomic import atomic_write_json
from navzoo.core.seeding import TRAINING_EVAL_SEED_BASE

__all__ = ["MilestoneEvalCallback", "play_episodes"]


def play_episodes(model, env, episodes: int, seed_base: int, normalize=None) -> dict:
    """Deterministic episodes of an SB3 model (recurrent or not) with fixed reset seeds.

    ``normalize(obs)``, if given, maps each observation before the model sees it.
    """
    successes, returns, lengths = [], [], []
    for i in range(episodes):
        obs, _ = env.reset(seed=seed_base + i)
        state, start = None, np.ones((1,), dtype=bool)
        done, ret, n = False, 0.0, 0
        while not done:
            seen = obs if normalize is None else normalize(obs)
            action, state = model.predict(seen, state=state, episode_start=start, deterministic=True)
            start = np.zeros((1,), dtype=bool)
            obs, reward, terminated, truncated, info = env.step(action)
            ret += float(reward)
            n += 1
            done = terminated or truncated
        successes.append(bool(info.get("is_success", False)))
        returns.append(ret)
        lengths.append(n)
    return {"success_rate": float(np.mean(successes)), "return": float(np.mean(returns)),
            "length": float(np.mean(lengths)), "successes": successes}


class MilestoneEvalCallback(BaseCallback):
    """Evaluate at training-episode milestones and stop after ``total_episodes``."""

    def __init__(self, env_id, env_kwargs: dict, milestones, episodes: int = 50,
                 seed_base: int = TRAINING_EVAL_SEED_BASE, total_episodes: int | None = None,
                 log_path: str | Path | None = None, verbose: int = 0):
        super().__init__(verbose)
        self.milestones = sorted(int(m) for m in milestones)
        if episodes < 1:
            raise ValueError(f"episodes={episodes!r} must be >= 1")
        if total_episodes is not None and total_episodes < 1:
            raise ValueError(f"total_episodes={total_episodes!r} must be >= 1")
        self.env_id, self.env_kwargs = env_id, dict(env_kwargs)
        self.episodes, self.seed_base, self.total_episodes = int(episodes), int(seed_base), total_episodes
        self.log_path = Path(log_path) if log_path is not None else None
        self.evaluations: list[dict] = []
        self.n_episodes = 0
        if self.log_path is not None and self.log_path.is_file():
            self.evaluations = json.loads(self.log_path.read_text())
            self.n_episodes = max((e["at_episode"] for e in self.evaluations), default=0)
        self._env = None

    def _pending(self) -> list[int]:
        done = {e["milestone"] for e in self.evaluations}
        return [m for m in self.milestones if m not in done]

    def _on_step(self) -> bool:
        self.n_episodes += int(np.sum(self.locals["dones"]))
        for milestone in self._pending():
            if self.n_episodes < milestone:
                break
            self._evaluate(milestone)
        self.logger.record("rollout/episodes", self.n_episodes)
        return self.total_episodes is None or self.n_episodes < self.total_episodes

    def _evaluate(self, milestone: int) -> None:
        if self._env is None:
            import navzoo  # noqa: F401  (registers the ids)

            self._env = self.env_id(**self.env_kwargs) if callable(self.env_id) else gym.make(self.env_id,
                                                                                              **self.env_kwargs)
        vec_normalize = self.model.get_vec_normalize_env()
        normalize = vec_normalize.normalize_obs if vec_normalize is not None and vec_normalize.norm_obs else None
        result = play_episodes(self.model, self._env, self.episodes, self.seed_base, normalize=normalize)
        self.evaluations.append({"milestone": milestone, "at_episode": self.n_episodes,
                                 "at_step": int(self.num_timesteps), **result})
        self.logger.record("eval/milestone_success_rate", result["success_rate"])
        if self.log_path is not None:
            atomic_write_json(self.log_path, self.evaluations)

    def _on_training_end(self) -> None:
        if self._env is not None:
            self._env.close()
            self._env = None
