"""Engine physics against analytic answers: robot arcs, collisions, obstacle motion."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from navzoo.core.config import build_config
from navzoo.core.geometry import point_box_distance
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.engine import NavEngine
from navzoo.envs.nav2d.robot import integrate_unicycle, limit_twist

STILL = np.array([[-1.0, 0.0]])  # v = 0, w = 0


def test_unicycle_arc_is_exact():
    pos, theta = np.array([[1.0, 2.0]]), np.array([0.3])
    v, w, dt = np.array([0.5]), np.array([1.2]), 0.1
    new_pos, new_theta = integrate_unicycle(pos, theta, v, w, dt)
    # closed form: x' = x + v/w (sin(th + w dt) - sin th), y' = y - v/w (cos(th + w dt) - cos th)
    expected = [1.0 + v[0] / w[0] * (np.sin(0.3 + 0.12) - np.sin(0.3)),
                2.0 - v[0] / w[0] * (np.cos(0.3 + 0.12) - np.cos(0.3))]
    np.testing.assert_allclose(new_pos[0], expected, atol=1e-14)
    assert new_theta[0] == pytest.approx(0.42)
    # w = 0 is a straight line, w != 0 over many steps closes a circle of radius v / w
    straight, _ = integrate_unicycle(pos, theta, v, np.array([0.0]), dt)
    np.testing.assert_allclose(straight[0], [1.0 + 0.05 * np.cos(0.3), 2.0 + 0.05 * np.sin(0.3)])
    p, th = pos, theta
    steps = int(round(2 * np.pi / (1.2 * dt)))  # a full turn: 2 pi / (w dt) = 52.36 -> use exact count below
    for _ in range(steps):
        p, th = integrate_unicycle(p, th, v, w, dt)
    radius = v[0] / w[0]
    centre = pos[0] + radius * np.array([-np.sin(0.3), np.cos(0.3)])
    assert np.linalg.norm(p[0] - centre) == pytest.approx(radius, abs=1e-12)


def test_acceleration_limits_ramp_speed():
    v, w = np.zeros(1), np.zeros(1)
    speeds = []
    for _ in range(4):
        v, w = limit_twist(v, w, np.array([0.5]), np.array([1.5]), a_max=2.0, alpha_max=6.0, dt=0.1)
        speeds.append((v[0], w[0]))
    np.testing.assert_allclose(speeds, [(0.2, 0.6), (0.4, 1.2), (0.5, 1.5), (0.5, 1.5)])


def make_engine(**kw):
    cfg = build_config(NavConfig, kw)
    eng = NavEngine(cfg, 1)
    rng = np.random.default_rng(0)
    eng.reset_world(0, rng)
    return eng, rng


def test_collision_flagged_at_the_step_of_contact():
    eng, rng = make_engine(num_obstacles=1, obstacle_motion="static", obstacle_radius=(0.3, 0.3), laser_noise=0.0)
    eng.robot_pos[0], eng.robot_theta[0] = (2.0, 5.0), 0.0
    eng.obstacle_pos[0, 0] = (3.0, 5.0)  # gap 1.0 - 0.2 - 0.3 = 0.5 m
    travelled, hits = 0.0, []
    for k in range(1, 12):
        _, _, collision, _ = eng.step(np.array([[1.0, 0.0]]), [rng])
        travelled += min(0.2 * k, 0.5) * 0.1  # v ramps 0.2, 0.4, 0.5, ... m/s
        hits.append((bool(collision[0]), travelled >= 0.5 - 1e-12))
    flagged = [h for h, _ in hits]
    expected = [e for _, e in hits]
    assert flagged.index(True) == expected.index(True)


def test_fast_obstacle_cannot_tunnel_through_the_robot():
    eng, rng = make_engine(num_obstacles=1, obstacle_motion="linear", obstacle_speed=5.0, obstacle_radius=(0.05, 0.05),
                           robot_radius=0.05, heading_change_interval=1000.0)
    eng.robot_pos[0], eng.robot_theta[0] = (5.0, 5.0), 0.0
    eng.obstacle_pos[0, 0] = (4.75, 5.0)
    eng.obstacle_vel[0, 0] = (5.0, 0.0)  # 0.5 m per step: from 0.25 behind to 0.25 ahead, contact at 0.1
    _, _, collision, _ = eng.step(STILL, [rng])
    assert collision[0]
    assert abs(eng.obstacle_pos[0, 0, 0] - 5.25) < 1e-9  # clear at both ends of the step


def test_wall_collision():
    eng, rng = make_engine(num_obstacles=0)
    eng.robot_pos[0], eng.robot_theta[0] = (0.22, 5.0), np.pi
    eng.v[0] = 0.5
    _, _, collision, _ = eng.step(np.array([[1.0, 0.0]]), [rng])
    assert collision[0]


def run_obstacles(steps=600, **kw):
    eng, rng = make_engine(**kw)
    eng.robot_pos[0] = (-100.0, -100.0)  # out of the way (the social force ignores it at this range)
    speeds, pos = [], []
    for _ in range(steps):
        eng.step(STILL, [rng])
        speeds.append(np.linalg.norm(eng.obstacle_vel[0], axis=-1))
        pos.append(eng.obstacle_pos[0].copy())
    return eng, np.array(speeds), np.array(pos)


@pytest.mark.parametrize("model", ["linear", "random_waypoint"])
def test_obstacle_speed_matches_config(model):
    _, speeds, _ = run_obstacles(obstacle_motion=model, obstacle_speed=0.7, num_obstacles=6)
    # reflections only flip velocity components, so speeds are exact (random_waypoint: always)
    np.testing.assert_allclose(speeds, 0.7, atol=1e-9)


def test_speed_jitter_spreads_speeds_within_band():
    _, speeds, _ = run_obstacles(obstacle_motion="linear", obstacle_speed=1.0, obstacle_speed_jitter=0.5,
                                 num_obstacles=20, steps=5)
    assert speeds.min() >= 0.5 - 1e-9 and speeds.max() <= 1.5 + 1e-9 and speeds.std() > 0.1


def test_social_force_speed_stays_near_nominal():
    _, speeds, _ = run_obstacles(obstacle_motion="social_force", obstacle_speed=0.6, num_obstacles=8)
    assert speeds.max() <= 1.3 * 0.6 + 1e-9
    assert 0.6 * 0.6 < speeds.mean() < 1.1 * 0.6


def overlap_fraction(model):
    eng, _, pos = run_obstacles(obstacle_motion=model, obstacle_speed=0.5, num_obstacles=14, steps=800)
    r = eng.obstacle_radius[0]
    d = np.linalg.norm(pos[:, :, None] - pos[:, None, :], axis=-1)
    contact = r[:, None] + r[None, :]
    iu = np.triu_indices(len(r), 1)
    return (d[:, iu[0], iu[1]] < contact[iu]).any(-1).mean()


def test_social_force_keeps_obstacles_apart():
    linear, social = overlap_fraction("linear"), overlap_fraction("social_force")
    assert linear > 0.2  # pass-through models overlap often in a crowded arena
    assert social < 0.05 and social < linear / 5


@pytest.mark.parametrize("model", ["linear", "random_waypoint", "social_force"])
def test_no_obstacle_leaves_the_arena_or_enters_a_box(model):
    eng, _, pos = run_obstacles(obstacle_motion=model, obstacle_speed=1.5, num_obstacles=10, num_static_boxes=4,
                                steps=1000)
    r = eng.obstacle_radius[0]
    assert (pos >= r[None, :, None] - 1e-9).all() and (pos <= 10.0 - r[None, :, None] + 1e-9).all()
    dist, _ = point_box_distance(pos, eng.boxes[0][None, None])
    assert (dist >= r[None, :, None] - 0.16).all()  # at most one step of penetration before the push-out


def test_spawn_keeps_clearances():
    env = gym.make("DynamicObstacleNav-v0", num_obstacles=14, num_static_boxes=3, num_poles=5)
    for seed in range(20):
        env.reset(seed=seed)
        e = env.unwrapped.engine
        start, goal = e.robot_pos[0], e.goal[0]
        assert np.linalg.norm(goal - start) >= 4.0
        gap = np.linalg.norm(e.obstacle_pos[0] - start, axis=-1) - e.obstacle_radius[0] - 0.2
        assert gap.min() >= 1.0 - 1e-9
        d = np.linalg.norm(e.obstacle_pos[0][:, None] - e.obstacle_pos[0][None], axis=-1)
        r = e.obstacle_radius[0]
        np.fill_diagonal(d, np.inf)
        assert (d >= r[:, None] + r[None] + 0.1 - 1e-9).all()
        assert point_box_distance(start, e.boxes[0])[0].min() >= 0.2
