"""NavConfig's cross-field rules at their boundaries, with their messages: the passage a box must
leave (each term of its max), reversing speed, the goal distance, the crowding estimate (the last
count that fits and the first that does not, for obstacles, poles and boxes), and the fastest
obstacle speed.
"""

from __future__ import annotations

import re

import pytest

from navzoo.envs.nav2d.config import NavConfig


@pytest.mark.parametrize("kwargs, needs", [
    ({}, "1.60"),  # 2 * (2 * 0.35 + 0.1): the widest obstacle
    ({"robot_radius": 0.5}, "2.20"),  # 2 * (2 * 0.5 + 0.1): the robot
    ({"obstacle_radius": (0.1, 0.2)}, "1.20"),  # 2 * 0.6: the floor
])
def test_a_box_must_leave_a_passage_to_the_walls(kwargs, needs):
    size = (5.0, 8.9)
    message = (f"box_size={size!r} is too large for arena_size=10.0 (needs box_size[1] + {needs} <= arena_size)")
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        NavConfig(num_static_boxes=1, num_obstacles=0, box_size=size, **kwargs)
    NavConfig(num_static_boxes=0, num_obstacles=0, box_size=size, **kwargs)  # no box: no constraint


def test_reversing_goal_distance_and_sector_rules():
    assert NavConfig(v_min=-0.5).v_min == -0.5  # = -v_max is allowed
    with pytest.raises(ValueError, match=r"^v_min=-0.6 must be >= -v_max=-0.5$"):
        NavConfig(v_min=-0.6)
    assert NavConfig(min_goal_distance=10.0).min_goal_distance == 10.0
    with pytest.raises(ValueError, match=r"^min_goal_distance=10.5 must be <= arena_size=10.0$"):
        NavConfig(min_goal_distance=10.5)
    with pytest.raises(ValueError, match=r"^num_sectors=7 must divide n_beams=180$"):
        NavConfig(num_sectors=7)
    assert NavConfig(num_sectors=180).num_sectors == 180


@pytest.mark.parametrize("fits, too_many, words", [
    ({"num_obstacles": 38}, {"num_obstacles": 39}, "num_obstacles=39, num_static_boxes=0 and num_poles=0"),
    ({"num_obstacles": 0, "num_poles": 126}, {"num_obstacles": 0, "num_poles": 127},
     "num_obstacles=0, num_static_boxes=0 and num_poles=127"),
    ({"num_obstacles": 0, "num_static_boxes": 11}, {"num_obstacles": 0, "num_static_boxes": 12},
     "num_obstacles=0, num_static_boxes=12 and num_poles=0"),
])
def test_the_crowding_estimate_admits_up_to_sixty_percent_of_the_free_area(fits, too_many, words):
    NavConfig(**fits)
    message = f"{words} do not fit an arena_size=10.0; reduce them"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        NavConfig(**too_many)


def test_the_fastest_obstacle_speed_allows_jitter_and_social_force_overshoot():
    assert NavConfig(obstacle_speed=1.0, obstacle_speed_jitter=0.5).obstacle_speed_max == pytest.approx(1.95)
    assert NavConfig().obstacle_speed_max == pytest.approx(0.3 * 1.3)
