"""The reset-seed ranges of navzoo: disjoint blocks for training, tuning, evaluation and testing.

No evaluation episode replays a training episode, and no test episode one of either:

- training: the run's ``seed`` (0, 1, 2, ...; vector env ``i`` gets ``seed + i``); curriculum
  stage ``k`` of an SB3 run builds its envs with ``seed + CURRICULUM_SEED_STRIDE * k``;
- ``SUITE_SEED_BASE`` (1,000,000) on: the test suites of ``navzoo evaluate``, a block of
  ``SUITE_CELL_SEEDS`` (10,000) per cell;
- ``TUNING_SEED_BASE`` (2,000,000) on: the courses the classical planners' defaults were tuned on;
- ``TRAINING_EVAL_SEED_BASE`` (5,000,000, the default of ``callbacks.eval_seed``) on: the
  evaluations during training (SB3's EvalCallback, the milestone evaluators);
- ``callbacks.eval_seed + FINAL_EVAL_SEED_OFFSET`` on: the final evaluation of a run (``eval.json``).
"""

from __future__ import annotations

__all__ = [
    "CURRICULUM_SEED_STRIDE",
    "FINAL_EVAL_SEED_OFFSET",
    "SUITE_CELL_SEEDS",
    "SUITE_SEED_BASE",
    "TRAINING_EVAL_SEED_BASE",
    "TUNING_SEED_BASE",
    "final_eval_seeds",
]

CURRICULUM_SEED_STRIDE = 1_000
SUITE_SEED_BASE = 1_000_000
SUITE_CELL_SEEDS = 10_000
TUNING_SEED_BASE = 2_000_000
TRAINING_EVAL_SEED_BASE = 5_000_000
FINAL_EVAL_SEED_OFFSET = 100_000


def final_eval_seeds(eval_seed: int, episodes: int) -> list[int]:
    """The reset seeds of a run's final evaluation: ``episodes`` from ``eval_seed + FINAL_EVAL_SEED_OFFSET`` on."""
    base = int(eval_seed) + FINAL_EVAL_SEED_OFFSET
    return list(range(base, base + int(episodes)))
