"""Risk wrappers: env-checker clean, consistent spaces, batched == single, SB3 on the wrapped vector env."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from navzoo.agents.sb3_vec import make_sb3_vec_env
from navzoo.wrappers import (
    CollisionProbability,
    CollisionProbabilityVector,
    Passability,
    PassabilityVector,
    SameStepAutoreset,
    apply_vector_wrappers,
    apply_wrappers,
)

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"
SPECS = [{"_target_": "navzoo.wrappers.CollisionProbability", "k": 3, "risk_penalty": 1.0},
         {"_target_": "navzoo.wrappers.Passability", "heading_reward": 0.5}]


@pytest.mark.parametrize("mode", ["laser", "oracle"])
def test_wrapped_env_passes_check_env_and_keeps_its_space(mode):
    env = apply_wrappers(gym.make(ID), [{**s, "mode": mode} for s in SPECS])
    assert env.observation_space.shape == (41 + 16 + 5,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # check_env always notes that a wrapped env is not its unwrapped self; anything else fails
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env, skip_render_check=True)
        sb3_check_env(env, warn=True)
    obs, info = env.reset(seed=0)
    for a in random_actions(300, seed=1):
        obs, _, term, trunc, info = env.step(a)
        assert env.observation_space.contains(obs)
        assert 0.0 <= info["cp_max"] <= 1.0 and info["passability"].shape == (5,)
        if term or trunc:
            obs, info = env.reset()


def test_laser_tracks_follow_the_true_obstacles():
    env = CollisionProbability(gym.make(ID, oracle_info=True, num_obstacles=4, laser_noise=0.01), mode="laser", k=4)
    oracle = CollisionProbability(gym.make(ID, oracle_info=True, num_obstacles=4, laser_noise=0.01), mode="oracle",
                                  k=4)
    env.reset(seed=11)
    oracle.reset(seed=11)
    still = np.array([-1.0, 0.0], np.float32)
    errs = []
    for _ in range(30):
        a = env.step(still)[0][41:]
        b = oracle.step(still)[0][41:]
        if a[4] > 0 and b[4] > 0:  # both see an obstacle: compare the riskiest one's position
            errs.append(np.abs(a[:2] - b[:2]).max() * 3.5)
    assert errs and np.median(errs) < 0.1  # metres


def test_oracle_batched_features_equal_single_env_features():
    b, steps = 3, 150
    terms = ({"risk_penalty": 0.5}, {"heading_reward": 0.5})  # the optional reward terms on, so they are compared
    venv = gym.make_vec(ID, num_envs=b, vectorization_mode="vector_entry_point")
    venv = PassabilityVector(CollisionProbabilityVector(venv, mode="oracle", **terms[0]), mode="oracle", **terms[1])
    acts = random_actions(steps, seed=4, batch=b)
    v_obs = [venv.reset(seed=20)[0]]
    v_out = []
    for t in range(steps):
        obs, reward, _, _, info = venv.step(acts[t])
        v_obs.append(obs)
        v_out.append((reward, info["cp_max"], info["danger"], info["passability"]))
    compared = 0
    for i in range(b):
        env = Passability(CollisionProbability(gym.make(ID), mode="oracle", **terms[0]), mode="oracle", **terms[1])
        obs, _ = env.reset(seed=20 + i)
        np.testing.assert_allclose(obs, v_obs[0][i], atol=1e-6)
        done = False
        for t in range(steps):
            if done:
                obs, done = env.reset()[0], False
            else:
                obs, reward, term, trunc, info = env.step(acts[t, i])
                done = term or trunc
                v_reward, v_cp, v_danger, v_pass = (x[i] for x in v_out[t])
                assert reward == pytest.approx(v_reward, abs=1e-9), f"world {i} step {t}"
                assert info["cp_max"] == pytest.approx(v_cp) and info["danger"] == v_danger
                np.testing.assert_allclose(info["passability"], v_pass, atol=1e-12)
                compared += 1
            np.testing.assert_allclose(obs, v_obs[t + 1][i], atol=1e-6, err_msg=f"world {i} step {t}")
    assert compared > 300


def test_same_step_autoreset_keeps_terminal_features():
    venv = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", max_steps=3)
    venv = SameStepAutoreset(CollisionProbabilityVector(venv, mode="oracle"))
    obs, _ = venv.reset(seed=0)
    still = np.tile([-1.0, 0.0], (2, 1))
    for _ in range(3):
        obs, _, term, trunc, info = venv.step(still)
    assert trunc.all() and info["_final_obs"].all()
    assert info["final_obs"][0].shape == (41 + 16,) and (info["time"] == 0).all()


def test_sb3_env_with_wrappers_and_bad_specs():
    venv = make_sb3_vec_env(ID, n_envs=2, seed=0, wrappers=[{**s, "mode": "laser"} for s in SPECS])
    obs = venv.reset()
    assert obs.shape == (2, 62)
    for _ in range(60):
        obs, _, dones, infos = venv.step(np.tile([1.0, 0.3], (2, 1)))
        for d, info in zip(dones, infos):
            if d:
                assert info["terminal_observation"].shape == (62,)
    with pytest.raises(ValueError, match="_target_"):
        apply_wrappers(gym.make(ID), [{"k": 3}])
    with pytest.raises(ValueError, match="flat Box"):
        CollisionProbability(gym.make(ID, observation_type="dict"))
    with pytest.raises(ValueError, match="mode"):
        CollisionProbability(gym.make(ID), mode="sonar")
    with pytest.raises(ValueError, match="DynamicObstacleNav"):
        CollisionProbability(gym.make("Pendulum-v1"))
    with pytest.raises(ValueError, match="NextStep"):
        apply_vector_wrappers(gym.make_vec(ID, num_envs=2, autoreset_mode="SameStep"), SPECS[:1])


def test_batch_perception_modes_and_oracle_range():
    from navzoo.wrappers.perception import BatchPerception, engine_of

    env = gym.make(ID, num_obstacles=8)
    env.reset(seed=2)
    engine = engine_of(env)
    with pytest.raises(ValueError, match="mode"):
        BatchPerception(engine, mode="radar")
    view = BatchPerception(engine, mode="oracle").update()
    gap = np.linalg.norm(view.rel_pos[0], axis=1) - view.radius[0]
    np.testing.assert_array_equal(view.valid[0], gap <= 3.5)  # what the laser could see
    assert view.scan_points.shape == (1, 180, 2)
    laser = BatchPerception(engine, mode="laser")
    assert not laser.update().valid.any()  # a track needs two hits before it is confirmed
    assert laser.update().valid.any() == view.valid.any()


def test_passability_sweeps_obstacles_along_their_own_motion():
    # static obstacles seen from a robot driving forward: their footprints must not move, so the
    # passabilities equal those of the same obstacles with zero velocity (the corridor is the robot's motion)
    env = Passability(gym.make(ID, obstacle_motion="static", num_obstacles=20), mode="oracle")
    env.reset(seed=3)
    moving = differs = 0
    for _ in range(40):
        _, _, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        view = env.perception.latest
        if term or trunc:
            break
        assert np.abs(view.own_vel[view.valid]).max(initial=0.0) < 1e-9  # static: no own motion
        still = env.grid(view.rel_pos, np.zeros_like(view.rel_vel), view.radius, view.valid, view.scan_points)
        np.testing.assert_array_equal(info["passability"], still[0])
        if env.unwrapped.engine.v[0] > 0.2 and view.valid.any():
            moving += 1
            relative = env.grid(view.rel_pos, view.rel_vel, view.radius, view.valid, view.scan_points)
            differs += not np.array_equal(relative, still)  # the relative velocity sweeps them toward the robot
    assert moving > 10 and differs > 0
