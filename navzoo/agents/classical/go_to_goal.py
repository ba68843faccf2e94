"""A scripted go-to-goal controller that follows the free gap nearest to the goal bearing.

For each laser sector j (centre angle phi_j in the robot frame) the controller takes the
sector as free when it and its two neighbours read more than ``clear_range`` (normalised
range). Among free sectors within +-``max_turn`` of the front it steers to the one whose
direction is closest to the goal bearing e; when none is free it turns toward the most
open sector. Commands (normalised actions):

    w = clip(k_w * phi*, -1, 1),   v = cos(phi*)_+ * min(1, front / slow_range)

where ``front`` is the smallest normalised range in the sectors within +-30 deg of the
front. It is a demo and smoke-test baseline, not the paper's DWA (that lives beside it).
It reads only the flat observation through the layout the env publishes
(``env.unwrapped.observation_layout``), so it does not import any env.
"""

from __future__ import annotations

import numpy as np

from navzoo.agents.classical.observation import as_batch, require_layout
from navzoo.core.angles import wrap_angle

__all__ = ["GapFollowingGoToGoal"]


class GapFollowingGoToGoal:
    """Reactive gap-following controller with the SB3 ``predict`` call."""

    def __init__(self, layout: dict, clear_range: float = 0.3, slow_range: float = 0.35,
                 k_w: float = 1.5, max_turn: float = np.radians(120.0)):
        require_layout(layout, ("sectors", "heading"))
        if not 0.0 < clear_range < 1.0:
            raise ValueError(f"clear_range={clear_range} must lie in (0, 1)")
        self.layout = layout
        self.num_sectors = layout["sectors"].stop - layout["sectors"].start
        self.angles = -np.pi + (np.arange(self.num_sectors) + 0.5) * (2 * np.pi / self.num_sectors)
        self.clear_range, self.slow_range, self.k_w, self.max_turn = clear_range, slow_range, k_w, max_turn
        self._front = np.abs(self.angles) <= np.radians(30.0)
        self._forward = np.abs(self.angles) <= max_turn

    @classmethod
    def from_env(cls, env, **kwargs) -> GapFollowingGoToGoal:
        """Build from an env (or vector env) that exposes ``observation_layout``."""
        layout = getattr(env.unwrapped, "observation_layout", None)
        if layout is None:
            raise ValueError(f"{env} has no observation_layout; use a flat DynamicObstacleNav observation")
        return cls(layout, **kwargs)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """Actions (B, 2) or (2,) for flat observations (B, D) or (D,); returns (action, state)."""
        obs, single = as_batch(observation)
        sectors = obs[:, self.layout["sectors"]]
        sin_e, cos_e = obs[:, self.layout["heading"]].T
        bearing = np.arctan2(sin_e, cos_e)
        # a sector is free when it and both neighbours are clear (robot width)
        neigh = np.minimum(np.minimum(sectors, np.roll(sectors, 1, axis=1)), np.roll(sectors, -1, axis=1))
        free = (neigh > self.clear_range) & self._forward
        diff = np.abs(wrap_angle(self.angles[None] - bearing[:, None]))
        cost = np.where(free, diff, np.inf)
        best = np.argmin(cost, axis=1)
        blocked = ~free.any(axis=1)
        best = np.where(blocked, np.argmax(neigh, axis=1), best)
        target = self.angles[best]
        w = np.clip(self.k_w * target, -1.0, 1.0)
        front = sectors[:, self._front].min(axis=1)
        v = np.maximum(np.cos(target), 0.0) * np.minimum(1.0, front / self.slow_range)
        v = np.where(blocked, 0.0, v)
        action = np.stack([2.0 * v - 1.0, w], axis=1).astype(np.float32)
        return (action[0] if single else action), state
