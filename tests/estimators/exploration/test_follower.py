"""The pure-pursuit follower: its geometry on hand-made cases, and closed-loop following with
the nav2d motion model (``core.motion.integrate_pose``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.core.motion import integrate_pose
from navzoo.estimators.exploration import PurePursuit

F = PurePursuit()


def test_straight_ahead_is_full_speed_without_turning():
    t = F.command([0.0, 0.0, 0.0], [[0.5, 0.0], [1.0, 0.0], [2.0, 0.0]])
    assert (t.v, t.w, t.done) == (0.7, 0.0, False)


def test_the_arc_through_the_lookahead_point():
    t = F.command([0.0, 0.0, 0.0], [[0.2, 0.2], [0.4, 0.4]])  # first point >= 0.4 m away: (0.4, 0.4)
    L, alpha = math.hypot(0.4, 0.4), math.pi / 4
    kappa = 2 * math.sin(alpha) / L
    assert t.w / t.v == pytest.approx(kappa) and t.w > 0
    assert abs(t.w) <= F.w_max + 1e-12


def test_a_point_behind_is_turned_to_on_the_spot():
    t = F.command([0.0, 0.0, 0.0], [[-1.0, -0.1]])
    assert t.v == 0.0 and t.w < 0  # bearing -174 deg: turn right (the shorter way)
    assert abs(t.w) == pytest.approx(F.w_max)


def test_done_within_the_goal_tolerance_and_the_path_is_never_followed_backwards():
    assert F.command([1.0, 1.0, 2.0], [[0.0, 0.0], [1.1, 1.0]]).done
    # the robot is past the first points: it aims at the points ahead of the nearest one
    t = F.command([1.0, 0.0, 0.0], [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0], [3.0, 0.0]])
    assert t.v == pytest.approx(0.7) and t.w == 0.0


@pytest.mark.parametrize("start", [(0.0, 0.0, 0.0), (0.0, 0.0, math.pi), (0.2, -0.3, 1.0)])
def test_closed_loop_reaches_the_end_of_an_l_shaped_path(start):
    path = np.array([[x, 0.0] for x in np.linspace(0, 2, 41)] + [[2.0, y] for y in np.linspace(0.05, 2, 40)])
    pose = np.array(start, dtype=float)
    off_path = 0.0
    for _ in range(400):  # 40 s at 10 Hz
        t = F.command(pose, path)
        if t.done:
            break
        pose = integrate_pose(pose[None], np.array([t.v]), np.array([t.w]), 0.1)[0]
        off_path = max(off_path, float(np.hypot(*(path - pose[:2]).T).min()))
    assert t.done and np.hypot(*(pose[:2] - path[-1])) <= F.goal_tolerance
    assert off_path <= 0.4  # it followed the path (corners cut by less than the lookahead)


@pytest.mark.parametrize("kwargs, name", [
    (dict(v_max=0.0), "v_max=0.0"), (dict(lookahead=float("inf")), "lookahead=inf"),
    (dict(rotate_angle=4.0), "rotate_angle=4.0"),
])
def test_bad_settings_raise(kwargs, name):
    with pytest.raises(ValueError, match=name):
        PurePursuit(**kwargs)


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="pose"):
        F.command([0.0, float("nan"), 0.0], [[1.0, 0.0]])
    with pytest.raises(ValueError, match="path"):
        F.command([0.0, 0.0, 0.0], np.zeros((0, 2)))
