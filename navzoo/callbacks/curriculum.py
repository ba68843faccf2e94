"""Level curriculum: one shared level, promoted on the windowed success rate.

``LevelCurriculum`` is the rule (paper: "training starts at level 1 and moves up when the
recent success rate passes a threshold; the level is shared by all workers"): the success
of episodes played at the current level fills a window; when the window is full and its
mean reaches ``promote`` the level goes up (the window restarts), and with ``demote`` set,
a full window below it moves the level down. ``CurriculumCallback`` applies the rule to an
SB3 run through ``env_method("set_level", k)`` (the env applies it at its next reset);
the GRU-A3C trainer applies it to its shared level.

Rehearsal (ours, not the paper's): with ``rehearse = p > 0`` each episode started while
the level is below the top one is played at the top level with probability p
(``rehearsal_level``), so the agent meets the hardest worlds from the start instead of
only after the last promotion. Those episodes do not enter the promotion window, which
counts episodes at the current level only.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["LevelCurriculum", "CurriculumCallback", "rehearsal_level"]


def rehearsal_level(level: int, top: int, rehearse: float, rng: np.random.Generator) -> int:
    """The level of the next episode: ``top`` with probability ``rehearse`` while below it, else ``level``."""
    if rehearse > 0.0 and int(level) < int(top) and rng.random() < rehearse:
        return int(top)
    return int(level)


class LevelCurriculum:
    """Promotion/demotion rule over a window of episode successes at the current level."""

    def __init__(self, levels=(1, 2, 3, 4), promote: float = 0.8, demote: float | None = None, window: int = 50,
                 start: int | None = None, rehearse: float = 0.0):
        self.levels = [int(k) for k in levels]
        if not self.levels or sorted(set(self.levels)) != self.levels:
            raise ValueError(f"levels={levels!r} must be a non-empty increasing sequence")
        if not 0.0 < promote <= 1.0:
            raise ValueError(f"promote={promote!r} must lie in (0, 1]")
        if demote is not None and not 0.0 <= demote < promote:
            raise ValueError(f"demote={demote!r} must lie in [0, promote)")
        if window < 1:
            raise ValueError(f"window={window!r} must be >= 1")
        if not 0.0 <= rehearse < 1.0:
            raise ValueError(f"rehearse={rehearse!r} must lie in [0, 1)")
        start = self.levels[0] if start is None else int(start)
        if start not in self.levels:
            raise ValueError(f"start={start!r} is not one of levels {self.levels}")
        self.promote, self.demote, self.window = float(promote), demote, int(window)
        self.rehearse = float(rehearse)
        self.level = start
        self.history: deque[bool] = deque(maxlen=self.window)

    @property
    def success_rate(self) -> float | None:
        return sum(self.history) / len(self.history) if self.history else None

    def record(self, success: bool, level: int) -> int | None:
        """Count an episode played at ``level``; returns the new level when it changes, else None."""
        if int(level) != self.level:
            return None  # finished after a level change: it says nothing about the current level
        self.history.append(bool(success))
        if len(self.history) < self.window:
            return None
        rate = self.success_rate
        i = self.levels.index(self.level)
        if rate >= self.promote and i + 1 < len(self.levels):
            return self._move(self.levels[i + 1])
        if self.demote is not None and rate < self.demote and i > 0:
            return self._move(self.levels[i - 1])
        return None

    @property
    def top(self) -> int:
        return self.levels[-1]

    def episode_level(self, rng: np.random.Generator) -> int:
        """The level to play the next episode at (the current one, or the top one when rehearsing)."""
        return rehearsal_level(self.level, self.top, self.rehearse, rng)

    def _move(self, level: int) -> int:
        self.level = level
        self.history.clear()
        return level

    def state_dict(self) -> dict:
        return {"level": self.level, "history": list(self.history)}

    def load_state_dict(self, state: dict) -> None:
        self.level = int(state["level"])
        self.history = deque((bool(x) for x in state["history"]), maxlen=self.window)


class CurriculumCallback(BaseCallback):
    """Applies a ``LevelCurriculum`` to an SB3 run's envs (``env_method("set_level", k)``).

    With rehearsal, each env that finishes an episode is given its own next level
    (``episode_level``); SB3 vector envs reset at once on done, so that level applies
    from the episode after the one just begun.
    """

    def __init__(self, curriculum: LevelCurriculum, seed: int = 0, verbose: int = 0):
        super().__init__(verbose)
        self.curriculum = curriculum
        self.rng = np.random.default_rng(seed)

    def _on_training_start(self) -> None:
        self.training_env.env_method("set_level", self.curriculum.level)

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done and "level" in info:
                new = self.curriculum.record(bool(info.get("is_success", False)), int(info["level"]))
                if new is not None:
                    self.training_env.env_method("set_level", new)
                    if self.verbose:
                        print(f"curriculum: level {new} at step {self.num_timesteps}")
        if self.curriculum.rehearse > 0.0:
            for i, done in enumerate(self.locals["dones"]):
                if done:
                    self.training_env.env_method("set_level", self.curriculum.episode_level(self.rng), indices=[i])
        self.logger.record("curriculum/level", self.curriculum.level)
        return True
