"""Tiny envs for the A3C tests; a module of its own so spawned workers can import them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class RecordingOptimizer:
    """Stands in for the shared Adam: records the gradients handed to the shared parameters."""

    def __init__(self, params):
        self.params, self.grads = list(params), []

    def step(self):
        self.grads.append([p.grad.clone() for p in self.params])


class CountingEnv(gym.Env):
    """Observation = step / 10, reward 1 per step; ends by termination or truncation at fixed steps."""

    def __init__(self, terminate_at: int | None = 3, truncate_at: int | None = None, success: bool = True):
        self.observation_space = spaces.Box(-10.0, 10.0, (1,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.terminate_at, self.truncate_at, self.success = terminate_at, truncate_at, success
        self.level = 1
        self.t = 0

    def set_level(self, level: int) -> None:
        self.level = int(level)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.array([0.0], dtype=np.float32), {"level": self.level}

    def step(self, action):
        self.t += 1
        terminated = self.terminate_at is not None and self.t >= self.terminate_at
        truncated = not terminated and self.truncate_at is not None and self.t >= self.truncate_at
        info = {"level": self.level, "is_success": bool(terminated and self.success)}
        return np.array([self.t / 10.0], dtype=np.float32), 1.0, terminated, truncated, info


class FailingEnv(CountingEnv):
    """Raises inside ``step`` after ``after`` steps (crash handling)."""

    def __init__(self, after: int = 20):
        super().__init__(terminate_at=5)
        self.after, self.count = after, 0

    def step(self, action):
        self.count += 1
        if self.count > self.after:
            raise RuntimeError(f"injected failure after {self.after} steps")
        return super().step(action)


class TargetActionEnv(gym.Env):
    """One-step episodes rewarding an action near ``target``: reward = -(a - target)^2 (a bandit)."""

    def __init__(self, target: float = 0.9):
        self.observation_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.target = float(target)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action):
        reward = -float((np.asarray(action)[0] - self.target) ** 2)
        return np.zeros(1, dtype=np.float32), reward, True, False, {"is_success": reward > -0.01}


class _MoverInfo:
    """Adds ``info["movers"] = self._movers()`` to ``reset`` and ``step`` of the env it is mixed into."""

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        return obs, {**info, "movers": self._movers()}

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, {**info, "movers": self._movers()}


class CountingMoverEnv(_MoverInfo, CountingEnv):
    """:class:`CountingEnv` with ``info["movers"]``: one mover row (in range, x = t / 10, 0, 0,
    0) for the state at step t and an empty second slot, the layout of ``info_movers=2``."""

    def _movers(self) -> np.ndarray:
        return np.array([[1.0, self.t / 10.0, 0.0, 0.0, 0.0], [0.0] * 5])



def counting_mover_env(**kwargs) -> CountingMoverEnv:
    return CountingMoverEnv(**kwargs)


def counting_env(**kwargs) -> CountingEnv:
    return CountingEnv(**kwargs)


def failing_env() -> FailingEnv:
    return FailingEnv()


class MovingBarEnv(gym.Env):
    """A (1, 36, 36) depth image (the smallest the A3C conv encoder takes), far (1.0) but
    for a near bar 6 pixels wide (0.2) that moves 6 pixels right per step (wrapping) from a
    random start; episodes of 8 steps, reward 0. The next
    image is a function of the current one, so a next-depth predictor can learn it."""

    size, speed = 36, 6

    def __init__(self):
        self.observation_space = spaces.Dict({"depth": spaces.Box(0.0, 1.0, (1, self.size, self.size), np.float32),
                                              "state": spaces.Box(-1.0, 1.0, (1,), np.float32)})
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.column, self.t = 0, 0

    def _obs(self):
        depth = np.ones((1, self.size, self.size), np.float32)
        depth[0, :, (self.column + np.arange(6)) % self.size] = 0.2
        return {"depth": depth, "state": np.zeros(1, np.float32)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.column, self.t = int(self.np_random.integers(self.size)), 0
        return self._obs(), {}

    def step(self, action):
        self.column, self.t = (self.column + self.speed) % self.size, self.t + 1
        return self._obs(), 0.0, False, self.t >= 8, {}


class MovingBarMoverEnv(_MoverInfo, MovingBarEnv):
    """:class:`MovingBarEnv` whose bar is a "mover": ``info["movers"]`` holds one row (in
    range, x, y, vx, vy) with x the bar's left column / size * 2 - 1 and y, vx, vy = 0, and a
    second, empty slot (not in range), the layout of QuadDepthAvoid's ``info_movers=2``."""

    def _movers(self) -> np.ndarray:
        return np.array([[1.0, self.column / self.size * 2.0 - 1.0, 0.0, 0.0, 0.0], [0.0] * 5])



class MovingBarColumnsEnv(MovingBarEnv):
    """:class:`MovingBarEnv` whose bar is a mover seen in ``info["mover_columns"]``: per strip
    of 6 image columns, the fraction of its pixels that show the bar (the layout of
    QuadDepthAvoid's ``info_mover_columns=6``; 6 strips). The bar starts on a strip boundary,
    so the target is one whole strip, the one after the bar's current strip."""

    strip = 6

    def _obs(self):
        self.column -= self.column % self.strip  # the bar starts on a strip boundary: it fills one strip
        return super()._obs()

    def _columns(self) -> np.ndarray:
        shown = np.zeros(self.size)
        shown[(self.column + np.arange(6)) % self.size] = 1.0
        return shown.reshape(-1, self.strip).mean(1)

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        return obs, {**info, "mover_columns": self._columns()}

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, {**info, "mover_columns": self._columns()}


def train_aux_head(env, model_kwargs: dict, hp: dict, updates: int, loss_index: int):
    """Seeded ``run_update`` loop on ``env`` with Adam (lr 1e-3) on a shared model built with
    ``model_kwargs``; returns (shared model, the per-update entry ``loss_index`` of the losses)."""
    import torch

    from navzoo.agents.a3c.model import ActorCritic
    from navzoo.agents.a3c.worker import run_update

    torch.manual_seed(0)
    shared = ActorCritic(env.observation_space, env.action_space, **model_kwargs)
    local = ActorCritic(env.observation_space, env.action_space, **model_kwargs)
    optimizer = torch.optim.Adam(shared.parameters(), lr=1e-3)
    obs, _ = env.reset(seed=0)
    hidden, losses = local.initial_state(), []
    for _ in range(updates):
        obs, hidden, done, _, _, losses_t, _ = run_update(local, shared, optimizer, env, obs, hidden, hp)
        losses.append(losses_t[loss_index])
        if done is not None:
            obs, _ = env.reset()
            hidden = local.initial_state()
    return shared, losses
