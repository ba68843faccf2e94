"""Native batched vector env of DynamicObstacleNav-v0 (the id's ``vector_entry_point``).

All ``num_envs`` worlds live in one ``NavEngine`` and are stepped by the same array
operations, so a step of 64 worlds costs little more than a step of one. Gymnasium 1.x
autoreset semantics: ``NEXT_STEP`` (default; the step after an episode ends resets that
world, ignores its action and returns reward 0, ``terminated = truncated = False``) or
``SAME_STEP`` (reset at once; ``info["final_obs"]`` / ``info["final_info"]``).

World i is seeded with ``seed + i`` by ``reset(seed=seed)`` and draws only from its own
generator, so it follows exactly the trajectory of ``gym.make(id).reset(seed=seed + i)``
under the same actions (tested).

Misuse (the rules of ``navzoo.envs.guards``): ``step`` before every world was reset raises
``gymnasium.error.ResetNeeded``; ``step``, ``reset`` or ``render`` after ``close`` raise
``gymnasium.error.ClosedEnvironmentError``; actions must have shape ``(num_envs, 2)``
exactly (a flattened ``(2 * num_envs,)`` or, for one env, ``(2,)`` raise ``ValueError``);
the only reset option is ``reset_mask``, a bool array of shape ``(num_envs,)`` (a list of
bools is fine; other dtypes, shapes or keys raise ``ValueError`` naming them).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from navzoo.core.config import build_config
from navzoo.envs.guards import check_options, not_ready_error
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.engine import NavEngine
from navzoo.envs.nav2d.env import check_action
from navzoo.envs.nav2d.spaces import action_space, observation_layout, observation_space

__all__ = ["DynamicObstacleNavVectorEnv"]


class DynamicObstacleNavVectorEnv(VectorEnv):
    """B DynamicObstacleNav worlds in one batched engine; see ``DynamicObstacleNavEnv``."""

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        steps_ok = isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps >= 1
        if max_episode_steps is not None and not steps_ok:
            raise ValueError(f"max_episode_steps={max_episode_steps!r} must be a positive integer or None")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} is not one of ['rgb_array']")
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode='Disabled' is not supported; use NextStep or SameStep")
        if max_episode_steps is not None:  # gym.make_vec's name for the time limit
            kwargs = {**kwargs, "max_steps": max_episode_steps}
        self.config: NavConfig = build_config(NavConfig, kwargs)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.autoreset_mode = mode
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": int(round(1 / self.config.dt)),
                         "autoreset_mode": mode}
        self.single_action_space = action_space()
        self.single_observation_space = observation_space(self.config)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.observation_layout = observation_layout(self.config)
        self.engine = NavEngine(self.config, self.num_envs)
        self._rngs = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._mask = np.ones(self.num_envs, dtype=bool)
        self._mask.setflags(write=False)
        self._action_shape = self.action_space.shape
        self._was_reset = np.zeros(self.num_envs, dtype=bool)  # world i reset at least once
        self._ready = False  # every world reset and close() not called: the one test step() makes

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | list | None = None, options: dict | None = None):
        if self.closed:
            raise not_ready_error(self, "reset", True)
        options = check_options(self, options, {"reset_mask": self._check_mask})
        mask = np.ones(self.num_envs, dtype=bool)
        if "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, (int, np.integer)) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list has {len(seeds)} entries; expected {self.num_envs}")
            for i in np.flatnonzero(mask):
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        for i in np.flatnonzero(mask):
            self.engine.reset_world(int(i), self._rngs[i])
        self._needs_reset[mask] = False
        self._was_reset |= mask
        self._ready = bool(self._was_reset.all())
        zeros = np.zeros(self.num_envs, dtype=bool)
        return self._observation(), self._infos(zeros, zeros, zeros)

    def step(self, actions):
        if not self._ready:
            self._raise_not_ready()
        a = check_action(actions, self._action_shape, self)
        e = self.engine
        active = ~self._needs_reset
        reward, success, collision, _ = e.step(a, self._rngs, active)
        terminated = success | collision
        truncated = ~terminated & (e.steps >= self.config.max_steps)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            for i in np.flatnonzero(~active):
                e.reset_world(int(i), self._rngs[i])
            reward = np.where(active, reward, 0.0)
            success, collision = success & active, collision & active
            terminated, truncated = terminated & active, truncated & active
            self._needs_reset = terminated | truncated
            return self._observation(), reward, terminated, truncated, self._infos(success, collision, truncated)
        # SAME_STEP
        done = terminated | truncated
        obs = self._observation()
        infos = self._infos(success, collision, truncated)
        if done.any():
            final_obs, final_infos = obs, infos
            for i in np.flatnonzero(done):
                e.reset_world(int(i), self._rngs[i])
            zeros = np.zeros(self.num_envs, dtype=bool)
            obs, infos = self._observation(), self._infos(zeros, zeros, zeros)
            rows = [self._row(final_obs, i) if d else None for i, d in enumerate(done)]
            infos["final_obs"] = np.array(rows + [None], dtype=object)[:-1]  # keep dicts as objects
            infos["_final_obs"] = done
            infos["final_info"] = {k: v for k, v in final_infos.items()}
            infos["_final_info"] = done
        return obs, reward, terminated, truncated, infos

    def render(self):
        if self.closed:
            raise not_ready_error(self, "render", True)
        if self.render_mode != "rgb_array":
            return None
        from navzoo.envs.nav2d.render import render_world

        return tuple(render_world(self.engine, i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        """Run once by ``VectorEnv.close`` (which sets ``closed``): ``step``, ``reset``, ``render`` raise after it."""
        self._ready = False

    # -------------------------------------------------------------- helpers
    def _check_mask(self, mask) -> None:
        """``options["reset_mask"]``: bools of shape (num_envs,)."""
        arr = np.asarray(mask)
        if arr.dtype != np.bool_:
            raise ValueError(f"must be a bool array of shape ({self.num_envs},), got dtype {arr.dtype}")
        if arr.shape != (self.num_envs,):
            raise ValueError(f"must have shape ({self.num_envs},), got shape {arr.shape}")

    def _raise_not_ready(self):
        if self.closed:
            raise not_ready_error(self, "step", True)
        missing = np.flatnonzero(~self._was_reset).tolist()
        err = not_ready_error(self, "step", False)
        raise type(err)(f"{err} (worlds {missing} were never reset)")

    def _observation(self):
        return self.engine.observation(self.config.observation_type)

    @staticmethod
    def _row(obs, i):
        return {k: v[i] for k, v in obs.items()} if isinstance(obs, dict) else obs[i]

    def _infos(self, success, collision, timeout) -> dict:
        infos: dict = {}
        for k, v in self.engine.info(success, collision, timeout).items():
            infos[k] = v
            infos["_" + k] = self._mask
        return infos
