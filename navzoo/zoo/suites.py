"""Fixed-seed evaluation suites.

A suite is a list of cells (env keyword overrides) with a number of episodes per cell and
a seed block per cell. Evaluation seeds start at 1,000,000 and never overlap the seeds
used in training (SB3 seeds training envs with ``seed + i`` for small run seeds, and the
evaluation during training uses 5,000,000 and up; the ranges: ``navzoo.core.seeding``), so
no agent is tuned on them.

``nav_paper``: the nav_risk paper's 8 test cells, 4 / 6 / 8 / 14 dynamic obstacles at
0.3 m/s ("low") and 1.5 m/s ("high"), 100 episodes each. ``nav_paper_small`` is the same
grid with 10 episodes per cell (for ``make demo`` and quick checks).

A cell's keywords are laid over the training run's env keywords (which carry what the
policy needs to read its observation), so a cell pins every world key a training config may
randomise: the nav cells fix ``obstacle_speed_jitter`` to 0 and ``obstacle_motion`` to
``linear``, so that an agent trained on jittered speeds meets the same test worlds as DWA.

``nav_slam``: the same 8 cells with ``NAV_SLAM_POLES`` = 12 static poles (radius 0.05 m; ours: the
paper-002 landmarks for ``navzoo.wrappers.SlamPose``), 100 episodes each; the seeds are those
of ``nav_paper`` (the same blocks from 1,000,000, so also disjoint from training), though the
poles change the worlds those seeds draw. Evaluate an agent on it with and without the SLAM
pose (``navzoo evaluate --run R --suite nav_slam --wrapper slam``); ``nav_slam_small`` has 10.

``explore_rooms``: ExploreRooms-v0 on three layouts, cells ``rooms_10m`` (a 10 m x 10 m grid of
rooms), ``rooms_15m`` (15 m x 15 m) and ``office_20m`` (a 20 m x 10 m corridor with rooms), 20
episodes each; the layout is drawn from the episode seed, so every agent meets the same maps.
``explore_rooms_small`` has 5. Explorers were tuned on seeds from 2,000,000 only.

``quad_levels``: QuadDepthAvoid-v1 at each curriculum level 1-4 (cells ``level_<k>``),
100 episodes each, with the env's movers at level 4 (``movers=True`` pinned, so a policy
trained without them still meets them); ``quad_levels_small`` has 10.
``quad_levels_static`` is the same levels and seeds with ``movers=False``: level 4 without
the three crossing obstacles (ours, not the paper's), each course otherwise the same, so its
``level_4`` cell flies ``quad_levels``' level-4 courses without the movers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from navzoo.core.seeding import SUITE_CELL_SEEDS, SUITE_SEED_BASE

__all__ = ["Cell", "Suite", "SUITES", "get_suite", "EVAL_SEED_BASE", "NAV_TEST_WORLD", "NAV_SLAM_POLES",
           "EXPLORE_MAX_STEPS"]

EVAL_SEED_BASE = SUITE_SEED_BASE  # the first reset seed of the test suites


@dataclass(frozen=True)
class Cell:
    """One test condition: a name and the env keywords that make it."""

    name: str
    env_kwargs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Suite:
    """A named grid of cells, each run for ``episodes`` seeded episodes."""

    name: str
    env_id: str
    cells: tuple
    episodes: int
    seed_base: int = EVAL_SEED_BASE

    def seeds(self, cell_index: int, episodes: int | None = None) -> list[int]:
        """The reset seeds of a cell (disjoint blocks of ``SUITE_CELL_SEEDS`` = 10,000 per cell)."""
        n = self.episodes if episodes is None else episodes
        if not 0 < n <= SUITE_CELL_SEEDS:
            raise ValueError(f"episodes={n} must lie in [1, {SUITE_CELL_SEEDS}]")
        return (self.seed_base + SUITE_CELL_SEEDS * cell_index + np.arange(n)).tolist()


# world keys every nav test cell pins (their env defaults): training-time randomisation must not leak into a test
NAV_TEST_WORLD = {"obstacle_speed_jitter": 0.0, "obstacle_motion": "linear"}


#: time limits (steps of 0.1 s) of the explore cells rooms_10m, rooms_15m, office_20m (ours: about four
#: times the frontier explorer's time to 95 % on tuning seeds >= 2,000,000)
EXPLORE_MAX_STEPS = (3000, 6000, 8000)

#: poles of the ``nav_slam`` cells (the SLAM landmarks), pinned with their radius
NAV_SLAM_POLES = {"num_poles": 12, "pole_radius": 0.05}


def _nav_cells(extra: dict | None = None) -> tuple:
    cells = []
    for speed, label in ((0.3, "low"), (1.5, "high")):
        for n in (4, 6, 8, 14):
            cells.append(Cell(f"{label}_n{n}", {"num_obstacles": n, "obstacle_speed": speed, **NAV_TEST_WORLD,
                                                **(extra or {})}))
    return tuple(cells)


def _explore_cells() -> tuple:
    return (Cell("rooms_10m", {"layout": "rooms", "size": (10.0, 10.0), "max_steps": EXPLORE_MAX_STEPS[0]}),
            Cell("rooms_15m", {"layout": "rooms", "size": (15.0, 15.0), "max_steps": EXPLORE_MAX_STEPS[1]}),
            Cell("office_20m", {"layout": "office", "size": (20.0, 10.0), "max_steps": EXPLORE_MAX_STEPS[2]}))


def _quad_cells(movers: bool = True) -> tuple:
    return tuple(Cell(f"level_{k}", {"level": k, "movers": movers}) for k in (1, 2, 3, 4))


SUITES = {
    "nav_paper": Suite("nav_paper", "DynamicObstacleNav-v0", _nav_cells(), episodes=100),
    "nav_paper_small": Suite("nav_paper_small", "DynamicObstacleNav-v0", _nav_cells(), episodes=10),
    "nav_slam": Suite("nav_slam", "DynamicObstacleNav-v0", _nav_cells(NAV_SLAM_POLES), episodes=100),
    "nav_slam_small": Suite("nav_slam_small", "DynamicObstacleNav-v0", _nav_cells(NAV_SLAM_POLES), episodes=10),
    "quad_levels": Suite("quad_levels", "QuadDepthAvoid-v1", _quad_cells(), episodes=100),
    "quad_levels_small": Suite("quad_levels_small", "QuadDepthAvoid-v1", _quad_cells(), episodes=10),
    "explore_rooms": Suite("explore_rooms", "ExploreRooms-v0", _explore_cells(), episodes=20),
    "explore_rooms_small": Suite("explore_rooms_small", "ExploreRooms-v0", _explore_cells(), episodes=5),
    "quad_levels_static": Suite("quad_levels_static", "QuadDepthAvoid-v1", _quad_cells(movers=False), episodes=100),
}


def get_suite(name: str) -> Suite:
    """The suite called ``name``; an unknown name lists the available ones."""
    if name not in SUITES:
        raise ValueError(f"unknown suite {name!r}; available suites: {', '.join(sorted(SUITES))}")
    return SUITES[name]
