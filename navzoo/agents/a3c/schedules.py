"""Schedules of the A3C workers: the learning rate and the exploration noise.

All run on the run's clock, the shared episode and step counts over every session, against
the budget ``hp["budget"] = ("episodes" | "steps", total)`` of ``learn``.

- Learning rate (``lr_schedule``): constant ``learning_rate`` (paper), or ``linear``,
  annealed to ``lr_final`` (default 0, as in Mnih et al. 2016) over the budget and held there.
- ``log_std_boost``: a Gaussian policy samples with log-std log sigma + b(e), b(e) = boost
  (1 - e / ``log_std_boost_episodes``)+ after e episodes; it adds to the learned log-std.
- ``exploration_std``: the sampled actions' std is fixed instead, falling linearly from
  ``exploration_std`` to ``exploration_std_final`` over the budget; the learned log-std is
  then unused, so neither the policy gradient nor the entropy bonus can undo the schedule.

Both change the sampled actions and their log-probabilities only; the deterministic
(evaluation) action is the mean.
"""

from __future__ import annotations

import math

from navzoo.agents.a3c.config import LR_SCHEDULES

__all__ = ["learning_rate_at", "log_std_boost_at", "exploration_log_std_at", "LR_SCHEDULES"]


def learning_rate_at(hp: dict, episodes: int, steps: int) -> float:
    """The learning rate after ``episodes`` / ``steps`` of the run (all sessions counted).

    ``constant``: ``hp["learning_rate"]``. ``linear``: annealed linearly over the budget
    ``hp["budget"] = ("episodes" | "steps", total)`` to ``hp["lr_final"]`` (default 0, as in
    Mnih et al. 2016), and held there past the budget.
    """
    lr = float(hp["learning_rate"])
    schedule = hp.get("lr_schedule", "constant")
    if schedule == "constant":
        return lr
    if schedule != "linear":
        raise ValueError(f"lr_schedule={schedule!r} must be one of {list(LR_SCHEDULES)}")
    final = float(hp.get("lr_final", 0.0))
    return final + (lr - final) * _budget_left(hp, episodes, steps)


def _budget_left(hp: dict, episodes: int, steps: int) -> float:
    """The fraction of the run's budget ``hp["budget"] = ("episodes" | "steps", total)`` still
    to go after ``episodes`` / ``steps``: 1 at the start, 0 at the end and past it."""
    unit, total = hp["budget"]
    done = episodes if unit == "episodes" else steps
    return max(0.0, 1.0 - done / max(int(total), 1))


def log_std_boost_at(hp: dict, episodes: int) -> float:
    """The extra exploration log-std added to the Gaussian policy's learned one after
    ``episodes`` of the run: ``hp["log_std_boost"]`` at the start, falling linearly to 0 at
    ``hp["log_std_boost_episodes"]`` and 0 from there on (0 throughout without a boost)."""
    boost = float(hp.get("log_std_boost", 0.0))
    if not boost:
        return 0.0
    return boost * max(0.0, 1.0 - episodes / max(int(hp["log_std_boost_episodes"]), 1))


def exploration_log_std_at(hp: dict, episodes: int, steps: int) -> float | None:
    """The fixed log-std of the sampled actions after ``episodes`` / ``steps`` of the run, or
    None where the policy's learned log-std is used (``hp["exploration_std"]`` 0 or absent).

    The std (not its log) falls linearly from ``hp["exploration_std"]`` at the start to
    ``hp["exploration_std_final"]`` (default: the same, a constant std) over the run's budget
    ``hp["budget"]``, on the same clock as :func:`learning_rate_at`, and stays there past it.
    Unlike :func:`log_std_boost_at`, which adds to the learned log-std, this replaces it.
    """
    start = float(hp.get("exploration_std", 0.0) or 0.0)
    if not start:
        return None
    final = hp.get("exploration_std_final")
    final = start if final is None else float(final)
    return math.log(final + (start - final) * _budget_left(hp, episodes, steps))
