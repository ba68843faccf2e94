"""DynamicObstacleNav-v0: the single-world Gymnasium environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from navzoo.core.config import build_config, check_render_mode
from navzoo.envs.guards import action_shape_error, check_options, env_name, not_ready_error, short_repr
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.engine import NavEngine
from navzoo.envs.nav2d.spaces import action_space, observation_layout, observation_space

__all__ = ["DynamicObstacleNavEnv", "check_action"]

_ORACLE_KEYS = {"obstacle_states", "robot_pose", "robot_velocity", "goal_position", "poles", "boxes"}


def check_action(action, shape: tuple, env) -> np.ndarray:
    """Actions as a (B, 2) float64 array clipped to [-1, 1], for ``env`` whose action space has ``shape``.

    The action must have exactly that shape: ``(2,)`` for the single env, ``(num_envs, 2)``
    for the vector env; anything else (an extra batch axis, a flattened batch, a scalar)
    and NaN/inf raise ``ValueError`` naming ``env`` (the rules of ``navzoo.envs.guards``).
    """
    a = np.asarray(action, dtype=np.float64)
    if a.shape != shape:
        raise action_shape_error(env, a.shape, shape)
    if not np.isfinite(a).all():
        raise ValueError(f"{env_name(env)}: action contains NaN or inf: {short_repr(action)}")
    return np.minimum(np.maximum(a.reshape(-1, 2), -1.0), 1.0)


class DynamicObstacleNavEnv(gym.Env):
    """
    ## Description
    A differential-drive robot with a 360 deg laser scanner drives to a goal in a walled
    arena (10 m x 10 m by default) among moving disc obstacles, as in "DRL navigation
    among dynamic obstacles with risk perception and path selection" (``docs/papers/nav_risk.md``).
    Obstacles move by a ``linear``, ``random_waypoint`` or ``social_force`` model; optional
    static boxes and poles add static structure (poles are point landmarks for SLAM).
    The engine is batched numpy (``NavEngine``) with a numba ray caster; the native vector
    env (``gym.make_vec``) steps many worlds in one set of array operations.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``:

    | index | action | mapping |
    |---|---|---|
    | 0 | linear speed | v = v_min + (a + 1) / 2 (v_max - v_min), default [0, 0.5] m/s |
    | 1 | angular speed | w = a w_max, default [-1.5, 1.5] rad/s |

    Actions outside the box are clipped; NaN or inf raises ``ValueError``. The action must
    have shape ``(2,)`` exactly (a list or tuple of two numbers is fine): ``(1, 2)``,
    ``(2, 1)``, a scalar or another length raise ``ValueError`` naming the shape, in every
    navzoo env (the vector env takes ``(num_envs, 2)``). The change of (v, w) per step is
    bounded by ``a_max dt`` and ``alpha_max dt``.

    ## Observation Space
    ``observation_type="flat"`` (default), ``Box((num_sectors + 5,), float32)``: laser
    sectors (36 min-pooled sectors of 180 beams, / range), distance to goal, sin and cos of
    the heading error, executed (v, w) normalised; see ``navzoo.envs.nav2d.spaces`` for the
    index table. ``observation_type="dict"``: ``scan`` (all beams), ``goal``, ``velocity``.

    ## Rewards
    Eq. 6 of the paper, every weight a config value: +200 on reaching the goal, -200 on a
    collision, +1 when the distance to goal decreased, +1 when the heading error decreased
    (or is within 10 deg), -1 when spinning in place or reversing, -0.5 |delta command|
    (smoothness), and a time cost of -2 per step.

    ## Starting State
    Start, goal (at least ``min_goal_distance`` = 4 m apart), poles and obstacles are drawn
    uniformly without overlap; obstacles keep ``spawn_clearance`` = 1 m from the start.
    The robot starts at rest with a uniform heading. ``reset`` takes no options
    (``options=None`` or ``{}``; any key raises ``ValueError`` naming it; the vector env
    takes ``reset_mask``).

    ## Episode End
    ``terminated`` when the goal is within ``goal_tolerance`` (0.3 m, ``is_success``) or the
    robot touches an obstacle, a wall, a box or a pole (``collision``; obstacle contact is
    checked along the relative motion within the step, not only at its end).
    ``truncated`` after ``max_steps`` control steps (500 by default, 50 s) with
    ``info["timeout"]``. The env owns its time limit so that ``info["timeout"]`` is
    always right: set it with ``max_steps=...``, not with ``gym.make``'s
    ``max_episode_steps`` (an extra ``TimeLimit`` on top would truncate without it).

    ``info`` at every step: ``is_success``, ``collision``, ``timeout``, ``time`` (s),
    ``min_obstacle_dist`` (gap between robot and nearest obstacle boundary, m, inf without
    obstacles), ``min_ttc`` (time to contact at current velocities, s, inf if none),
    ``path_length`` (m); with ``oracle_info=True`` also ``obstacle_states`` (M, 5) =
    (x, y, vx, vy, radius), ``robot_pose``, ``robot_velocity``, ``goal_position``,
    ``poles`` and ``boxes`` in the world frame.

    ## Arguments
    ```python
    import gymnasium as gym
    import navzoo
    env = gym.make("DynamicObstacleNav-v0", num_obstacles=14, obstacle_speed=1.5,
                   obstacle_motion="social_force", render_mode="rgb_array")
    venv = gym.make_vec("DynamicObstacleNav-v0", num_envs=64)  # native batched engine
    ```
    Every field of ``NavConfig`` is a keyword (``navzoo.core.config.describe(NavConfig)``
    lists them); unknown keys and out-of-range values raise ``ValueError``.
    ``env.unwrapped.config`` holds the effective values.

    Misuse raises (``navzoo.envs.guards``, the same in every navzoo env): ``step`` before
    the first ``reset`` raises ``gymnasium.error.ResetNeeded``, also on the raw class;
    ``step``, ``reset`` or ``render`` after ``close`` raise
    ``gymnasium.error.ClosedEnvironmentError`` (closing twice is fine).

    ## Version History
    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        check_render_mode(render_mode, self.metadata)
        self.config: NavConfig = build_config(NavConfig, kwargs)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.config.dt))}
        self.action_space = action_space()
        self.observation_space = observation_space(self.config)
        self.observation_layout = observation_layout(self.config)
        self._engine = NavEngine(self.config, 1)
        self._action_shape = self.action_space.shape
        self._closed = False
        self._ready = False  # reset() done and close() not: the one test step() makes

    @property
    def engine(self) -> NavEngine:
        """The underlying one-world engine (read-only use, e.g. for planners and tests)."""
        return self._engine

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._closed:
            raise not_ready_error(self, "reset", True)
        check_options(self, options, {})
        super().reset(seed=seed)
        self._engine.reset_world(0, self.np_random)
        self._ready = True
        return self._observation(), self._info(False, False, False)

    def step(self, action):
        if not self._ready:
            raise not_ready_error(self, "step", self._closed)
        a = check_action(action, self._action_shape, self)
        reward, success, collision, _ = self._engine.step(a, (self.np_random,))
        success, collision = bool(success[0]), bool(collision[0])
        terminated = success or collision
        timeout = not terminated and int(self._engine.steps[0]) >= self.config.max_steps
        return self._observation(), float(reward[0]), terminated, timeout, self._info(success, collision, timeout)

    def _observation(self):
        obs = self._engine.observation(self.config.observation_type)
        if isinstance(obs, dict):
            return {k: v[0] for k, v in obs.items()}
        return obs[0]

    def _info(self, success: bool, collision: bool, timeout: bool) -> dict:
        info = self._engine.info(success, collision, timeout)
        for key in ("time", "min_obstacle_dist", "min_ttc", "path_length"):
            info[key] = float(info[key][0])
        for key in _ORACLE_KEYS & info.keys():
            info[key] = info[key][0]
        return info

    def render(self):
        if self._closed:
            raise not_ready_error(self, "render", True)
        if self.render_mode == "rgb_array":
            from navzoo.envs.nav2d.render import render_world

            return render_world(self._engine, 0)
        return None

    def close(self) -> None:
        """Mark the env closed: ``step``, ``reset`` and ``render`` raise from now on; a second close is fine."""
        self._closed = True
        self._ready = False
        super().close()
