"""``SameStepAutoreset``: same-step autoreset on top of a vector env that resets on the next step.

Wrappers that compute features from the simulator state (the perception wrappers) need
the terminal state to still be there when they augment the terminal observation, which a
``NextStep`` env guarantees. SB3 expects same-step semantics (the returned observation of
a finished env is the next episode's first one, the terminal one travels in the info).
This wrapper converts: after a step in which worlds ended it keeps their observations and
infos as ``final_obs`` / ``final_info`` and resets just those worlds through
``reset(options={"reset_mask": ...})``, so the ignored "reset step" of ``NextStep`` never
happens. Gymnasium ships no such converter.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorWrapper

__all__ = ["SameStepAutoreset"]


class SameStepAutoreset(VectorWrapper):
    """Give a ``NextStep`` vector env (with ``reset_mask`` support) same-step autoreset."""

    def __init__(self, env):
        super().__init__(env)
        if env.metadata.get("autoreset_mode") != AutoresetMode.NEXT_STEP:
            raise ValueError("SameStepAutoreset wraps a vector env with NextStep autoreset")
        self.metadata = {**env.metadata, "autoreset_mode": AutoresetMode.SAME_STEP}

    def step(self, actions):
        obs, reward, terminated, truncated, infos = self.env.step(actions)
        done = terminated | truncated
        if done.any():
            rows = [obs[i] if d else None for i, d in enumerate(done)]
            final_obs = np.array(rows + [None], dtype=object)[:-1]
            final_info = infos
            new_obs, new_infos = self.env.reset(options={"reset_mask": done})
            obs = np.where(done[:, None], new_obs, obs)
            infos = {k: (np.where(done, new_infos[k], v) if k in new_infos and not k.startswith("_")
                         and np.ndim(v) == 1 and np.ndim(new_infos[k]) == 1 else v) for k, v in infos.items()}
            infos["final_obs"], infos["_final_obs"] = final_obs, done
            infos["final_info"], infos["_final_info"] = final_info, done
        return obs, reward, terminated, truncated, infos
