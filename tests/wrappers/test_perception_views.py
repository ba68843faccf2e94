"""BatchPerception's obstacle views world by world: which trackers step, reset and keep their tracks,
the nearest-first cap on tracks, the laser returns in the robot frame, the oracle's range boundary,
and what ``engine_of`` accepts.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.wrappers.perception import BatchPerception, engine_of

ID = "DynamicObstacleNav-v0"
STATIC = dict(obstacle_motion="static", num_obstacles=10, laser_noise=0.005)
STILL = np.array([-1.0, 0.0], np.float32)


def venv2(**kwargs):
    venv = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", **{**STATIC, **kwargs})
    venv.reset(seed=3)
    return venv, engine_of(venv)


def hold(venv, n=1):
    for _ in range(n):
        venv.step(np.tile(STILL, (2, 1)))


def test_engine_of_refuses_envs_without_a_nav_engine():
    class OtherEngine(gym.Env):
        observation_space = gym.spaces.Box(0, 1, (1,))
        action_space = gym.spaces.Box(0, 1, (1,))
        engine = object()  # an engine, but not a NavEngine

    env = OtherEngine()
    with pytest.raises(ValueError, match="is not a DynamicObstacleNav env; the risk wrappers read its engine$"):
        engine_of(env)
    with pytest.raises(ValueError, match="is not a DynamicObstacleNav env"):
        engine_of(gym.make("Pendulum-v1"))


def test_defaults_one_laser_tracker_per_world_and_none_in_oracle_mode():
    venv, engine = venv2()
    laser = BatchPerception(engine)
    assert laser.mode == "laser" and laser.max_tracks == 16 and laser.latest is None
    assert len(laser.trackers) == 2 and laser.trackers[0] is not laser.trackers[1]
    assert laser.update().rel_pos.shape == (2, 16, 2)
    oracle = BatchPerception(engine, "oracle")
    assert len(oracle.trackers) == 0 and oracle.latest is None
    tuned = BatchPerception(engine, "laser", gap=0.3, confirm_hits=3)
    assert all(t.gap == 0.3 and t.tracker.confirm_hits == 3 for t in tuned.trackers)
    venv.close()


@pytest.mark.parametrize("mode", ["laser", "oracle"])
def test_scan_points_are_the_laser_returns_in_the_robot_frame(mode):
    venv, engine = venv2()
    view = BatchPerception(engine, mode).update()
    dirs = np.stack([np.cos(engine.offsets), np.sin(engine.offsets)], -1)
    np.testing.assert_allclose(view.scan_points, engine.ranges[:, :, None] * dirs[None], rtol=0, atol=1e-12)
    assert (engine.ranges < engine.cfg.laser_range).any()
    venv.close()


def test_oracle_counts_an_obstacle_whose_boundary_is_exactly_at_laser_range():
    env = gym.make(ID, obstacle_motion="static", num_obstacles=3)
    env.reset(seed=0)
    e = engine_of(env)
    e.robot_pos[0], e.robot_theta[0] = (2.0, 5.0), 0.0
    e.obstacle_pos[0] = [[5.75, 5.0], [6.0, 5.0], [2.0, 8.5]]  # gaps 3.5 (exactly the range), 3.75, 3.25
    e.obstacle_radius[0] = 0.25
    view = BatchPerception(e, "oracle").update()
    np.testing.assert_array_equal(view.valid[0], [True, False, True])
    env.close()


def confirmed(venv, perception, steps=4):
    for _ in range(steps):
        hold(venv)
        view = perception.update()
    assert view.valid[0].any() and view.valid[1].any()
    return view


def test_updating_some_worlds_steps_only_their_trackers_and_keeps_the_others_views():
    venv, engine = venv2()
    perception = BatchPerception(engine, "laser")
    first = perception.update(worlds=[1])  # no earlier view to keep: every world is perceived this once
    assert first.valid.dtype == np.bool_ and first.valid.shape == (2, 16)
    assert len(perception.trackers[1].tracker.x) > 0
    before = confirmed(venv, perception)
    x0 = perception.trackers[0].tracker.x.copy()
    hold(venv)
    after = perception.update(worlds=[1])
    np.testing.assert_array_equal(perception.trackers[0].tracker.x, x0)  # tracker 0 did not step
    for a, b in ((after.rel_pos, before.rel_pos), (after.rel_vel, before.rel_vel), (after.radius, before.radius),
                 (after.valid, before.valid)):
        np.testing.assert_array_equal(a[0], b[0])  # world 0 keeps its view
    assert after.valid[1].any() and not np.array_equal(after.rel_pos[1], before.rel_pos[1])  # world 1 stepped
    venv.close()


def test_reset_forgets_the_tracks_of_the_given_worlds_only():
    venv, engine = venv2()
    perception = BatchPerception(engine, "laser")
    confirmed(venv, perception)
    perception.reset(worlds=[0])
    assert len(perception.trackers[0].tracker.x) == 0 and len(perception.trackers[1].tracker.x) > 0
    view = perception.update()
    assert not view.valid[0].any() and view.valid[1].any()  # world 0 needs two hits again
    venv.close()


def test_with_more_tracks_than_max_tracks_the_nearest_are_kept_nearest_first():
    venv, engine = venv2(num_obstacles=20)
    full, capped = BatchPerception(engine, "laser"), BatchPerception(engine, "laser", max_tracks=2)
    for _ in range(4):
        hold(venv)
        everything, view = full.update(), capped.update()
    for i in range(2):
        n = int(everything.valid[i].sum())
        assert n > 2
        dist = np.hypot(*everything.rel_pos[i, :n].T)
        assert (np.diff(dist) > 0).all()  # nearest first, each track once (static obstacles are apart)
        np.testing.assert_allclose(view.rel_pos[i], everything.rel_pos[i, :2], atol=1e-12)
        np.testing.assert_allclose(view.radius[i], everything.radius[i, :2], atol=1e-12)
    venv.close()


def test_laser_tracks_of_static_obstacles_stand_still_while_the_robot_drives():
    env = gym.make(ID, **STATIC)
    env.reset(seed=5)
    e = engine_of(env)
    e.robot_pos[0], e.robot_theta[0] = (1.5, 5.0), 0.0  # drive along +x (x changes, y does not)
    e.obstacle_pos[0, :, 1] = np.where(e.obstacle_pos[0, :, 1] > 5.0, 6.2, 3.8)  # line the corridor
    e.obstacle_pos[0, :, 0] = np.linspace(1.0, 9.0, e.obstacle_pos.shape[1])
    perception = BatchPerception(e, "laser")
    speeds = []
    for t in range(16):
        env.step(np.array([1.0, 0.0], np.float32))
        view = perception.update()
        if t >= 6:
            speeds += list(np.hypot(*view.own_vel[0][view.valid[0]].T))
    assert len(speeds) > 10 and e.v[0] > 0.4
    assert np.median(speeds) < 0.1  # m/s; the robot drives at 0.5 m/s
    env.close()
