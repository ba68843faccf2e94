"""Base classes of the perception wrappers: append features of the perceived obstacles to a
flat Box observation, for a single env (``gym.Wrapper``) and for a native vector env
(``gym.vector.VectorWrapper``).

A subclass implements ``compute(view) -> (features (B, F), info {key: (B,)}, reward (B,))``
once, batched over worlds; the single-env wrapper calls it with B = 1, so the single and
batched versions give the same features by construction. When several perception wrappers
of the same mode are stacked, the innermost one owns the ``BatchPerception`` and updates it
each step; the outer ones reuse its latest view (the tracker runs once per step).

The vector wrapper needs the env's ``NextStep`` autoreset: a world that ended is reset by
the following step, which the wrapper detects (its step counter is 0) to restart that
world's tracker. ``SameStepAutoreset`` (``navzoo.wrappers.autoreset``) on top then gives SB3
its same-step semantics with terminal observations that include the features.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorWrapper
from gymnasium.vector.utils import batch_space

from navzoo.wrappers.perception import BatchPerception, engine_of

__all__ = ["PerceptionFeatureWrapper", "PerceptionFeatureVectorWrapper"]


def _extended(space, low, high):
    if not isinstance(space, spaces.Box) or len(space.shape) != 1:
        raise ValueError(f"the perception wrappers need a flat Box observation (observation_type='flat'); got {space}")
    return spaces.Box(np.concatenate([space.low, low]).astype(np.float32),
                      np.concatenate([space.high, high]).astype(np.float32), dtype=np.float32)


def _shared_perception(env, mode):
    while env is not None:
        if isinstance(env, (PerceptionFeatureWrapper, PerceptionFeatureVectorWrapper)) and env.perception.mode == mode:
            return env.perception
        env = getattr(env, "env", None)
    return None


class _Features:
    """What both wrapper kinds share: bounds and perception ownership.

    Subclasses define ``feature_low``, ``feature_high`` and ``compute(view)``.
    """

    feature_low: np.ndarray
    feature_high: np.ndarray

    def _setup(self, env, mode, perception_kwargs):
        shared = _shared_perception(env, mode)
        self.owns_perception = shared is None
        self.perception = shared or BatchPerception(engine_of(env), mode, **(perception_kwargs or {}))

    def _perceive(self, reset_worlds=None, update_worlds=None):
        if self.owns_perception:
            if reset_worlds is None or len(reset_worlds):
                self.perception.reset(reset_worlds)
            return self.perception.update(update_worlds)
        return self.perception.latest


class PerceptionFeatureWrapper(_Features, gym.Wrapper):
    """Single-env base: observation += features, reward += term, info += keys."""

    def __init__(self, env: gym.Env, mode: str = "laser", perception_kwargs: dict | None = None):
        gym.Wrapper.__init__(self, env)
        self._setup(env, mode, perception_kwargs)
        self.observation_space = _extended(env.observation_space, self.feature_low, self.feature_high)

    def _augment(self, obs, info, reset: bool):
        view = self._perceive(reset_worlds=None if reset else [])
        feats, extra, reward = self.compute(view)
        info = {**info, **{k: v[0].item() if np.ndim(v[0]) == 0 else v[0] for k, v in extra.items()}}
        return np.concatenate([obs, feats[0]]).astype(np.float32), info, float(reward[0])

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        obs, info, _ = self._augment(obs, info, reset=True)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        obs, info, extra = self._augment(obs, info, reset=False)
        return obs, reward + extra, terminated, truncated, info


class PerceptionFeatureVectorWrapper(_Features, VectorWrapper):
    """Vector-env base (native DynamicObstacleNav vector env in NextStep autoreset)."""

    def __init__(self, env, mode: str = "oracle", perception_kwargs: dict | None = None):
        VectorWrapper.__init__(self, env)
        if env.metadata.get("autoreset_mode") != AutoresetMode.NEXT_STEP:
            raise ValueError("perception vector wrappers need the env's NextStep autoreset mode")
        self._setup(env, mode, perception_kwargs)
        self.single_observation_space = _extended(env.single_observation_space, self.feature_low, self.feature_high)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)

    def _augment(self, obs, infos, view):
        feats, extra, reward = self.compute(view)
        for k, v in extra.items():
            infos = {**infos, k: v, f"_{k}": np.ones(self.num_envs, dtype=bool)}
        return np.concatenate([obs, feats], 1).astype(np.float32), infos, reward

    def reset(self, *, seed=None, options=None):
        obs, infos = self.env.reset(seed=seed, options=options)
        mask = None if not options or "reset_mask" not in options else np.flatnonzero(options["reset_mask"])
        view = self._perceive(reset_worlds=mask, update_worlds=mask)
        obs, infos, _ = self._augment(obs, infos, view)
        return obs, infos

    def step(self, actions):
        obs, reward, terminated, truncated, infos = self.env.step(actions)
        restarted = np.flatnonzero(engine_of(self.env).steps == 0)
        view = self._perceive(reset_worlds=restarted)
        obs, infos, extra = self._augment(obs, infos, view)
        return obs, reward + np.where(engine_of(self.env).steps == 0, 0.0, extra), terminated, truncated, infos
