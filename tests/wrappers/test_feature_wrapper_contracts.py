"""The risk and passability wrappers' documented contract, piece by piece: defaults (mode, no extra
reward), keywords reaching the estimators and the perception, the recorded spec, observation bounds
and dtypes, the reward terms' sign and sector, perception sharing when stacked, and the vector
wrappers' reset mask and NextStep restarts.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import navzoo  # noqa: F401  (registers the envs)
from navzoo.estimators.risk import PassabilityParams, RiskParams, risk_features
from navzoo.wrappers import (
    CollisionProbability,
    CollisionProbabilityVector,
    Passability,
    PassabilityVector,
    apply_vector_wrappers,
    apply_wrappers,
)
from navzoo.wrappers.features import PerceptionFeatureVectorWrapper, PerceptionFeatureWrapper
from navzoo.wrappers.perception import ObstacleView, engine_of

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"
BASE_DIM = 41


def make_vec(n=2, **kwargs):
    return gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def rollout_rewards(env, steps=25, seed=4):
    env.reset(seed=seed)
    out = []
    for a in random_actions(steps, seed=seed):
        _, r, term, trunc, info = env.step(a)
        out.append((r, info))
        if term or trunc:
            env.reset()
    return out


def test_defaults_read_the_laser_and_add_no_reward():
    base = [r for r, _ in rollout_rewards(gym.make(ID))]
    for wrapper in (Passability, CollisionProbability):
        env = wrapper(gym.make(ID))
        assert env.perception.mode == "laser"
        np.testing.assert_array_equal([r for r, _ in rollout_rewards(env)], base)
    venv = PassabilityVector(CollisionProbabilityVector(make_vec()))
    assert venv.perception.mode == "oracle" and venv.env.perception.mode == "oracle"
    plain = make_vec()
    venv.reset(seed=1), plain.reset(seed=1)
    for a in random_actions(20, seed=2, batch=2):
        np.testing.assert_array_equal(venv.step(a)[1], plain.step(a)[1])


def test_the_risk_penalty_subtracts_penalty_times_cp_max():
    base = rollout_rewards(gym.make(ID, num_obstacles=20), seed=7)
    got = rollout_rewards(CollisionProbability(gym.make(ID, num_obstacles=20), mode="oracle", risk_penalty=2.0), seed=7)
    cps = [info["cp_max"] for _, info in got]
    assert max(cps) > 0.05
    np.testing.assert_allclose([r for r, _ in got], [b - 2.0 * cp for (b, _), cp in zip(base, cps)], atol=1e-9)


def test_single_env_infos_are_python_scalars():
    env = CollisionProbability(Passability(gym.make(ID), mode="oracle"), mode="oracle")
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    assert type(info["cp_max"]) is float and type(info["danger"]) is bool
    assert info["passability"].shape == (5,)


def test_keywords_reach_the_estimators_the_perception_and_the_spec():
    env = gym.make(ID, v_max=0.8, robot_radius=0.3)
    wrapped = Passability(env, mode="oracle", num_sectors=7, horizon=1.5, margin=0.2, cell=0.1, fov=2.0,
                          heading_reward=0.25, perception_kwargs={"max_tracks": 4})
    assert wrapped.grid.params == PassabilityParams(num_sectors=7, fov=2.0, horizon=1.5, v_max=0.8, robot_radius=0.3,
                                                    margin=0.2, cell=0.1)
    assert wrapped.observation_space.shape == (BASE_DIM + 7,) and wrapped.heading_reward == 0.25
    np.testing.assert_array_equal(wrapped.observation_space.low[-7:], 0.0)
    np.testing.assert_array_equal(wrapped.observation_space.high[-7:], 1.0)
    assert wrapped.perception.max_tracks == 4
    spec = wrapped.spec.additional_wrappers[-1]
    assert spec.kwargs == dict(mode="oracle", num_sectors=7, horizon=1.5, margin=0.2, cell=0.1, heading_reward=0.25,
                               fov=2.0, perception_kwargs={"max_tracks": 4})
    params = {"safety_radius": 1.0, "r_max": 3.0, "a": 0.8}
    cp = CollisionProbability(env, mode="laser", k=2, risk_penalty=0.5, params=params,
                              perception_kwargs={"max_tracks": 5})
    assert cp.params == RiskParams(**params) and cp.perception.max_tracks == 5
    assert cp.spec.additional_wrappers[-1].kwargs == dict(mode="laser", k=2, risk_penalty=0.5, params=params,
                                                          perception_kwargs={"max_tracks": 5})
    rebuilt = gym.make(cp.spec)  # the recorded spec rebuilds the same wrapper
    assert isinstance(rebuilt, CollisionProbability) and rebuilt.params == cp.params and rebuilt.k == 2
    venv = make_vec()
    for vec in (PassabilityVector(venv, perception_kwargs={"max_tracks": 3}, mode="laser"),
                CollisionProbabilityVector(venv, perception_kwargs={"max_tracks": 3}, mode="laser", params=params)):
        assert vec.perception.max_tracks == 3
    assert CollisionProbabilityVector(venv, params=params).params == RiskParams(**params)


def test_cp_features_follow_the_given_risk_parameters():
    params = {"safety_radius": 3.2, "r_max": 3.0, "a": 0.8}  # the nearest obstacle stays ~3 m away
    env = CollisionProbability(gym.make(ID, num_obstacles=12), mode="oracle", k=2, params=params)
    env.reset(seed=3)
    danger = 0
    for a in random_actions(15, seed=3):
        obs, _, term, trunc, info = env.step(a)
        view = env.perception.latest
        feats, cp_max, flag = risk_features(view.rel_pos, view.rel_vel, view.radius, view.valid,
                                            env.unwrapped.config.robot_radius, 2, RiskParams(**params))
        np.testing.assert_allclose(obs[BASE_DIM:-1], feats[0].reshape(-1), atol=1e-6)
        assert obs[-1] == float(flag[0]) and info["cp_max"] == pytest.approx(float(cp_max[0]))
        danger += int(flag[0])
        if term or trunc:
            break
    assert danger > 0  # within the 3.2 m safety radius (never within the default 0.5 m)


def test_cp_bounds_and_k_limits():
    env = CollisionProbability(gym.make(ID), mode="oracle", k=1)
    assert env.observation_space.shape == (BASE_DIM + 6,)
    env = CollisionProbability(gym.make(ID), mode="oracle", k=2)
    np.testing.assert_array_equal(env.observation_space.low[BASE_DIM:], [-1, -1, -1, -1, 0] * 2 + [0])
    np.testing.assert_array_equal(env.observation_space.high[BASE_DIM:], np.ones(11))
    assert env.observation_space.dtype == np.float32
    with pytest.raises(ValueError, match=r"^k=0 must be >= 1$"):
        CollisionProbability(gym.make(ID), k=0)
    with pytest.raises(ValueError, match=r"^risk_penalty=-0.1 must be >= 0$"):
        CollisionProbability(gym.make(ID), risk_penalty=-0.1)
    with pytest.raises(ValueError, match=r"^heading_reward=-1.0 must be >= 0$"):
        Passability(gym.make(ID), heading_reward=-1.0)


def test_stacked_wrappers_share_one_perception_per_mode():
    inner = CollisionProbability(gym.make(ID), mode="oracle")
    between = gym.wrappers.RecordEpisodeStatistics(inner)  # a plain wrapper in between
    outer = Passability(between, mode="oracle")
    assert outer.perception is inner.perception and inner.owns_perception and not outer.owns_perception
    other = Passability(between, mode="laser")
    assert other.perception is not inner.perception and other.owns_perception
    vec_inner = CollisionProbabilityVector(make_vec(), mode="oracle")
    vec_outer = PassabilityVector(vec_inner, mode="oracle")
    assert vec_outer.perception is vec_inner.perception and not vec_outer.owns_perception


class Constant(PerceptionFeatureWrapper):
    feature_low, feature_high = np.zeros(1, np.float32), np.ones(1, np.float32)

    def compute(self, view):
        return np.zeros((1, 1)), {}, np.zeros(1)


class ConstantVector(PerceptionFeatureVectorWrapper):
    feature_low, feature_high = np.zeros(1, np.float32), np.ones(1, np.float32)

    def compute(self, view):
        b = view.valid.shape[0]
        return np.zeros((b, 1)), {"zero": np.zeros(b)}, np.zeros(b)


def test_base_classes_default_to_laser_and_oracle():
    assert Constant(gym.make(ID)).perception.mode == "laser"
    venv = ConstantVector(make_vec(3))
    assert venv.perception.mode == "oracle"
    assert venv.single_observation_space.shape == (BASE_DIM + 1,)
    assert venv.observation_space.shape == (3, BASE_DIM + 1)
    obs, infos = venv.reset(seed=0)
    assert obs.dtype == np.float32 and infos["_zero"].dtype == np.bool_ and infos["_zero"].all()
    with pytest.raises(ValueError, match=r"^perception vector wrappers need the env's NextStep autoreset mode$"):
        ConstantVector(gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point",
                                    autoreset_mode=AutoresetMode.SAME_STEP))


def test_specs_pass_their_keywords_and_name_what_fails():
    env = apply_wrappers(gym.make(ID), [{"_target_": "navzoo.wrappers.CollisionProbability", "k": 2,
                                         "mode": "oracle"}])
    assert env.observation_space.shape == (BASE_DIM + 11,)
    venv = apply_vector_wrappers(make_vec(), [{"_target_": "navzoo.wrappers.CollisionProbability", "k": 2}])
    assert isinstance(venv, CollisionProbabilityVector) and venv.single_observation_space.shape == (BASE_DIM + 11,)
    with pytest.raises(ValueError, match=r"^SameStepAutoreset has no batched version \(vector_class\) for the "
                                         r"native vector env$"):
        apply_vector_wrappers(make_vec(), [{"_target_": "navzoo.wrappers.SameStepAutoreset"}])
    with pytest.raises(ValueError, match=r"^wrapper _target_ 'navzoo.wrappers.Nope' cannot be imported: "):
        apply_wrappers(gym.make(ID), [{"_target_": "navzoo.wrappers.Nope"}])


def sector_view():
    """Five obstacles, one per sector of the default fan, at different distances: five different passabilities."""
    angles = np.radians([-72, -36, 0, 36, 72])
    dist = np.array([0.5, 1.6, 0.8, 1.2, 1.0])
    pos = np.stack([dist * np.cos(angles), dist * np.sin(angles)], -1)[None]
    return ObstacleView(pos, np.zeros((1, 5, 2)), np.full((1, 5), 0.25), np.ones((1, 5), bool), np.zeros((1, 0, 2)),
                        np.zeros(1))


@pytest.mark.parametrize("horizon, w, sector", [
    (2.0, np.radians(40.0), 3),  # chord angle w T / 2 = 40 deg: the sector [18, 54] deg
    (2.0, np.radians(60.0), 4),  # 60 deg: [54, 90] deg
    (2.0, -np.radians(40.0), 1),
    (2.0, 0.0, 2),
    (3.0, 1.5, 4),  # 2.25 rad, beyond the fan's left edge: the last sector
    (3.0, -1.5, 0),  # beyond the right edge: the first
])
def test_heading_reward_reads_the_sector_of_the_chord_angle(horizon, w, sector):
    env = Passability(gym.make(ID), mode="oracle", horizon=horizon, heading_reward=2.0)
    env.reset(seed=0)
    e = engine_of(env)
    view = sector_view()
    pas = env.grid(view.rel_pos, view.own_vel, view.radius, view.valid, view.scan_points)[0]
    assert len(set(np.round(pas, 9))) == 5
    e.w[:] = w
    env._prev_dtg = e.dtg + 0.1  # this step made progress
    _, _, reward = env.compute(view)
    assert reward[0] == pytest.approx(2.0 * pas[sector])
    env._prev_dtg = e.dtg.copy()  # no progress: no heading reward
    assert env.compute(view)[2][0] == 0.0


def test_vector_reset_mask_resets_only_those_worlds_and_their_trackers():
    venv = PassabilityVector(make_vec(obstacle_motion="static", num_obstacles=12, laser_noise=0.005), mode="laser")
    venv.reset(seed=2)
    still = np.tile([-1.0, 0.0], (2, 1)).astype(np.float32)
    for _ in range(4):
        venv.step(still)
    e = engine_of(venv)
    before = venv.perception.latest
    pose1, x1 = e.robot_pos[1].copy(), venv.perception.trackers[1].tracker.x.copy()
    assert before.valid[0].any() and before.valid[1].any()
    obs, _ = venv.reset(options={"reset_mask": np.array([True, False])})
    np.testing.assert_array_equal(e.robot_pos[1], pose1)  # world 1 was not reset
    np.testing.assert_array_equal(venv.perception.trackers[1].tracker.x, x1)  # nor its tracker stepped
    view = venv.perception.latest
    np.testing.assert_array_equal(view.rel_pos[1], before.rel_pos[1])
    assert not view.valid[0].any()  # world 0's tracker restarted: nothing confirmed yet
    assert obs.shape == (2, BASE_DIM + 5)


def test_a_nextstep_restart_resets_that_worlds_tracker_and_pays_no_feature_reward():
    venv = CollisionProbabilityVector(make_vec(obstacle_motion="static", num_obstacles=20, laser_noise=0.005,
                                               max_steps=5), mode="laser", risk_penalty=1.0)
    venv.reset(seed=6)
    still = np.tile([-1.0, 0.0], (2, 1)).astype(np.float32)
    restarts = 0
    for _ in range(12):
        prev = venv.perception.latest
        _, reward, _, _, info = venv.step(still)
        e = engine_of(venv)
        for i in np.flatnonzero(e.steps == 0):
            restarts += 1
            assert prev.valid[i].any()  # it had confirmed tracks when its episode ended
            assert not venv.perception.latest.valid[i].any()  # forgotten at the restart
            assert reward[i] == 0.0
        assert (reward[e.steps != 0] <= 0).all()
    assert restarts >= 2


def test_the_nextstep_reset_step_pays_nothing_even_next_to_obstacles():
    venv = CollisionProbabilityVector(make_vec(num_obstacles=20, max_steps=4), mode="oracle", risk_penalty=1.0)
    venv.reset(seed=8)
    risky = 0
    for _ in range(10):
        _, reward, _, _, info = venv.step(np.tile([-1.0, 0.0], (2, 1)).astype(np.float32))
        restarted = engine_of(venv).steps == 0
        np.testing.assert_array_equal(reward[restarted], 0.0)
        risky += int((info["cp_max"][restarted] > 0).sum())
    assert risky >= 2  # the features of the fresh world are not zero, its reward is
