"""Running SB3 on navzoo's native batched vector envs.

SB3 has its own ``VecEnv`` API (list-of-dict infos, ``terminal_observation`` and
``TimeLimit.truncated`` in the info of a finished env, reset without arguments), while a
native Gymnasium ``VectorEnv`` returns dict-of-array infos. ``GymnasiumVecEnvAdapter``
bridges the two for any Gymnasium vector env run in ``SAME_STEP`` autoreset mode (the
mode whose semantics match SB3's: the returned observation of a finished env is already
the next episode's first one, and the terminal observation travels in the info).
SB3 ships no such adapter, hence this module.

``make_sb3_vec_env`` picks it for ids that register a ``vector_entry_point`` and falls
back to SB3's ``make_vec_env`` (DummyVecEnv of Monitor-wrapped envs) otherwise; the
native one is wrapped in ``VecMonitor`` so SB3 logs episode returns, lengths and
``is_success`` / ``collision`` / ``timeout``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

__all__ = ["GymnasiumVecEnvAdapter", "make_sb3_vec_env", "INFO_KEYWORDS"]

#: info keys recorded by VecMonitor at episode end (and so in SB3's monitor files)
INFO_KEYWORDS = ("is_success", "collision", "timeout")


class GymnasiumVecEnvAdapter(VecEnv):
    """SB3 ``VecEnv`` view of a Gymnasium ``VectorEnv`` with ``SAME_STEP`` autoreset."""

    def __init__(self, venv: gym.vector.VectorEnv):
        mode = venv.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(f"the vector env must use autoreset_mode=SameStep for SB3; it uses {mode}")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self.render_mode = getattr(venv, "render_mode", None)
        self._actions: np.ndarray | None = None

    def reset(self):
        seeds = None if all(s is None for s in self._seeds) else [0 if s is None else s for s in self._seeds]
        obs, infos = self.venv.reset(seed=seeds)
        self._reset_seeds()
        self.reset_infos = self._split(infos)
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        dones = terminated | truncated
        out = self._split(infos)
        if dones.any():
            final = infos.get("final_info", {})
            final_obs = infos.get("final_obs")
            for i in np.flatnonzero(dones):
                episode_info = {k: v[i] for k, v in final.items() if not k.startswith("_")}
                episode_info["terminal_observation"] = final_obs[i]
                episode_info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                out[i] = episode_info
        return obs, rewards.astype(np.float32), dones, out

    def _split(self, infos: dict) -> list[dict[str, Any]]:
        keys = [k for k in infos if not k.startswith("_") and k not in ("final_obs", "final_info")]
        return [{k: infos[k][i] for k in keys} for i in range(self.num_envs)]

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        value = getattr(self.venv.unwrapped, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.venv.unwrapped, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        result = getattr(self.venv.unwrapped, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs


def make_sb3_vec_env(env_id: str, n_envs: int = 1, seed: int | None = None, env_kwargs: dict | None = None,
                     vec_normalize: bool = False, normalize_kwargs: dict | None = None,
                     wrappers: list | None = None) -> VecEnv:
    """An SB3 VecEnv of ``n_envs`` copies of ``env_id``: native batched when the id has one.

    ``wrappers`` are wrapper specs (``navzoo.wrappers.apply_wrappers``); on a native env their
    batched ``vector_class`` runs on a NextStep env under ``SameStepAutoreset``.
    """
    from navzoo.wrappers import SameStepAutoreset, apply_vector_wrappers, apply_wrappers

    if n_envs < 1:
        raise ValueError(f"n_envs={n_envs} must be >= 1")
    env_kwargs = dict(env_kwargs or {})
    spec = gym.spec(env_id)
    if spec.vector_entry_point is not None:
        if wrappers:
            native = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                                  autoreset_mode=AutoresetMode.NEXT_STEP, **env_kwargs)
            native = SameStepAutoreset(apply_vector_wrappers(native, wrappers))
        else:
            native = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                                  autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs)
        venv: VecEnv = VecMonitor(GymnasiumVecEnvAdapter(native), info_keywords=INFO_KEYWORDS)
    else:  # make_vec_env wraps each env in a Monitor already
        venv = make_vec_env(env_id, n_envs=n_envs, env_kwargs=env_kwargs,
                            wrapper_class=(lambda e: apply_wrappers(e, wrappers)) if wrappers else None)
    if seed is not None:
        venv.seed(seed)
    if vec_normalize:
        venv = VecNormalize(venv, **(normalize_kwargs or {}))
    return venv
