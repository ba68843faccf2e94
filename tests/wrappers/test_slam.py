"""SlamPose / SlamPoseVector: spaces unchanged, the goal slots recomputed, info keys, dead
reckoning, oracle visibility, laser blobs, bad arguments, vector == single."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from navzoo.core.raycast import cast_rays
from navzoo.estimators.filters import range_bearing
from navzoo.estimators.slam import RangeBearingSensor
from navzoo.wrappers import SameStepAutoreset, SlamPose, SlamPoseVector, apply_vector_wrappers
from navzoo.wrappers.slam import INFO_KEYS, goal_slots, laser_blobs, oracle_scan, visible_poles

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"
ENV_KW = {"num_poles": 12, "num_obstacles": 4}
FAST = {"num_particles": 4}  # the filter's cost is per particle; 4 keep the file quick


def _make(obs_type="flat", **kw):
    return gym.make(ID, observation_type=obs_type, **{**ENV_KW, **kw})


def _goal(obs):
    return np.asarray(obs["goal"]) if isinstance(obs, dict) else np.asarray(obs)[..., 36:39]


@pytest.mark.parametrize("obs_type", ["flat", "dict"])
def test_spaces_unchanged_and_check_env_passes(obs_type):
    bare = _make(obs_type)
    env = SlamPose(_make(obs_type), seed=0, **FAST)
    assert env.observation_space == bare.observation_space
    assert env.action_space == bare.action_space
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env, skip_render_check=True)


@pytest.mark.parametrize("obs_type", ["flat", "dict"])
def test_true_pose_leaves_the_observation_bit_for_bit(obs_type):
    bare, env = _make(obs_type), SlamPose(_make(obs_type), pose_source="true", seed=3, **FAST)
    a0, i0 = bare.reset(seed=5)
    b0, j0 = env.reset(seed=5)
    pairs = [(a0, b0)]
    for a in random_actions(25, seed=2):
        ra, rb = bare.step(a), env.step(a)
        assert ra[1:4] == rb[1:4]
        pairs.append((ra[0], rb[0]))
        if ra[2] or ra[3]:
            break
    for x, y in pairs:
        if obs_type == "dict":
            assert x.keys() == y.keys() and all(np.array_equal(x[k], y[k]) for k in x)
            assert all(x[k].dtype == y[k].dtype for k in x)
        else:
            assert x.dtype == y.dtype and np.array_equal(x, y)


def test_goal_slots_for_a_hand_set_pose():
    # robot at (1, 1) facing +x, goal at (4, 5): distance 5, heading error atan2(4, 3)
    slots = goal_slots(np.array([[1.0, 1.0, 0.0]]), np.array([[4.0, 5.0]]), 10.0)
    np.testing.assert_allclose(slots[0], [5.0 / (math.sqrt(2.0) * 10.0), 0.8, 0.6], rtol=1e-6)
    # facing the goal: error 0; facing away: error pi
    toward = goal_slots(np.array([[1.0, 1.0, math.atan2(4, 3)], [1.0, 1.0, math.atan2(4, 3) + math.pi]]),
                        np.array([[4.0, 5.0], [4.0, 5.0]]), 10.0)
    np.testing.assert_allclose(toward[:, 1:], [[0.0, 1.0], [0.0, -1.0]], atol=1e-6)
    assert goal_slots(np.zeros((1, 3)), np.array([[100.0, 100.0]]), 10.0)[0, 0] == 1.0  # clipped like the env


@pytest.mark.parametrize("pose_source", ["slam", "odometry"])
def test_wrapper_recomputes_the_goal_slots_from_its_pose(pose_source):
    env = SlamPose(_make(), pose_source=pose_source, sigma_v=0.3, sigma_w=0.5, seed=1, **FAST)
    obs, info = env.reset(seed=2)
    engine = env.unwrapped.engine
    for a in random_actions(15, seed=4):
        obs, _, term, trunc, info = env.step(a)
        goal = engine.goal[0]
        x, y, th = info["slam_pose"]
        dist = math.hypot(goal[0] - x, goal[1] - y)
        err = math.atan2(goal[1] - y, goal[0] - x) - th
        np.testing.assert_allclose(obs[36:39], [min(dist / (math.sqrt(2) * 10.0), 1.0), math.sin(err),
                                                math.cos(err)], atol=1e-6)
        rest = engine.observation("flat")[0]
        assert np.array_equal(obs[:36], rest[:36]) and np.array_equal(obs[39:], rest[39:])
        if term or trunc:
            break
    assert info["slam_position_error"] > 1e-4  # the noise moved the pose off the truth
    assert not np.array_equal(obs[36:39], engine.observation("flat")[0, 36:39])  # so the slots differ
    # the true pose gives back the env's own slots bit for bit
    true = np.r_[engine.robot_pos[0], engine.robot_theta[0]][None]
    assert np.array_equal(goal_slots(true, engine.goal, 10.0)[0], engine.observation("flat")[0, 36:39])


@pytest.mark.parametrize("detections", ["oracle", "laser"])
@pytest.mark.parametrize("obs_type", ["flat", "dict"])
def test_info_keys_present_and_finite(detections, obs_type):
    env = SlamPose(_make(obs_type), detections=detections, seed=0, **FAST)
    obs, info = env.reset(seed=7)
    infos = [info]
    for a in random_actions(20, seed=7):
        obs, _, term, trunc, info = env.step(a)
        assert env.observation_space.contains(obs)
        infos.append(info)
        if term or trunc:
            break
    for info in infos:
        assert set(INFO_KEYS) <= info.keys()
        assert info["slam_pose"].shape == (3,) and np.isfinite(info["slam_pose"]).all()
        for k in INFO_KEYS[1:]:
            assert isinstance(info[k], float) and math.isfinite(info[k]) and info[k] >= 0.0
        assert info["slam_heading_error"] <= math.pi
        assert info["slam_ospa"] <= 5.0
    assert infos[0]["slam_ospa"] == 0.0 and infos[0]["slam_position_error"] == 0.0  # empty map, no pole seen yet


def test_zero_noise_odometry_tracks_the_truth():
    sensor = RangeBearingSensor(max_range=3.5, fov=2 * math.pi, sigma_r=0.05, sigma_b=0.01, clutter_rate=0.0)
    env = SlamPose(_make(num_obstacles=0), pose_source="odometry", sigma_v=0.0, sigma_w=0.0, sensor=sensor, seed=0,
                   **FAST)
    env.reset(seed=9)
    engine = env.unwrapped.engine
    worst_odo = worst_slam = 0.0
    for a in random_actions(40, seed=9):
        _, _, term, trunc, info = env.step(a)
        true = np.r_[engine.robot_pos[0], engine.robot_theta[0]]
        np.testing.assert_allclose(info["slam_pose"][:2], true[:2], atol=1e-9)
        worst_odo = max(worst_odo, info["slam_position_error"], info["slam_heading_error"])
        worst_slam = max(worst_slam, np.abs(env.slam_pose[0, :2] - true[:2]).max())  # exact odometry: exact particles
        if term or trunc:
            break
    assert worst_odo < 1e-6 and worst_slam < 1e-6


def test_visible_poles_excludes_out_of_range_out_of_fov_and_occluded():
    pose = np.array([[0.0, 0.0, 0.0]])
    poles = np.array([[[2.0, 1.0],    # 0 visible
                       [5.0, 0.0],    # 1 out of range (3.5 m)
                       [-2.0, 0.1],   # 2 behind: out of a 180 deg FoV
                       [3.0, 0.0],    # 3 hidden behind the disc at (1.5, 0)
                       [0.0, 2.5],    # 4 hidden behind the wall y = 1.5
                       [2.0, -1.5]]])  # 5 visible, beside the disc
    r = 0.05
    occluder = np.array([[[1.5, 0.0, 0.2]]])
    discs = np.concatenate([occluder, np.concatenate([poles, np.full((1, 6, 1), r)], -1)], 1)  # poles are discs too
    wall = np.array([[[-1.0, 1.5, 1.0, 1.5]]])
    for backend in ("numpy", "numba"):
        vis = visible_poles(pose, poles, r, discs, wall, 3.5, math.pi, backend)
        assert vis.tolist() == [[True, False, False, False, False, True]]
    # nothing in the way: only range and FoV count; a 360 deg FoV sees behind
    vis = visible_poles(pose, poles, r, np.zeros((1, 0, 3)), np.zeros((1, 0, 4)), 3.5, 2 * math.pi)
    assert vis.tolist() == [[True, False, True, True, True, True]]
    # a pole behind another pole is hidden by it
    pair = np.array([[[1.0, 0.0], [2.0, 0.0]]])
    pair_discs = np.concatenate([pair, np.full((1, 2, 1), r)], -1)
    assert visible_poles(pose, pair, r, pair_discs, np.zeros((1, 0, 4)), 3.5, math.pi).tolist() == [[True, False]]


def test_oracle_scan_reports_exactly_the_visible_poles_without_noise():
    sensor = RangeBearingSensor(max_range=3.5, fov=2 * math.pi, sigma_r=1e-9, sigma_b=1e-9, p_d=1.0, clutter_rate=0.0)
    pose = np.array([1.0, 2.0, 0.3])
    poles = np.array([[2.0, 2.0], [1.0, 4.0], [9.0, 9.0]])
    scan, detected = oracle_scan(pose, poles, np.array([True, True, False]), sensor, np.random.default_rng(0))
    assert detected.tolist() == [True, True, False]
    expected = range_bearing(pose[None], poles[:2])
    np.testing.assert_allclose(scan[np.argsort(scan[:, 0])], expected[np.argsort(expected[:, 0])], atol=1e-6)


def test_env_oracle_scan_matches_the_visible_poles():
    sensor = RangeBearingSensor(max_range=3.5, fov=2 * math.pi, sigma_r=1e-9, sigma_b=1e-9, p_d=1.0, clutter_rate=0.0)
    env = SlamPose(_make(num_poles=20, num_obstacles=8), sensor=sensor, seed=0, **FAST)
    env.reset(seed=4)
    e = env.unwrapped.engine
    total = 0
    for a in random_actions(10, seed=1):
        _, _, term, trunc, _ = env.step(a)
        pose = np.r_[e.robot_pos[0], e.robot_theta[0]]
        vis = visible_poles(pose[None], e.poles, e.cfg.pole_radius, e.discs, e.segments, 3.5, 2 * math.pi)[0]
        scan = env.last_scans[0]
        expected = range_bearing(pose[None], e.poles[0][vis])
        assert len(scan) == vis.sum()
        np.testing.assert_allclose(np.sort(scan[:, 0]), np.sort(expected[:, 0]), atol=1e-6)
        total += len(scan)
        if term or trunc:
            break
    assert total > 0


def test_laser_blobs_find_a_pole_and_ignore_walls():
    offsets = -np.pi + (np.arange(180) + 0.5) * (2 * np.pi / 180)
    walls = np.array([[[-3.0, -3.0, 3.0, -3.0], [3.0, -3.0, 3.0, 3.0], [3.0, 3.0, -3.0, 3.0], [-3.0, 3.0, -3.0, -3.0]]])
    origin, heading = np.zeros((1, 2)), np.zeros(1)
    empty = cast_rays(origin, heading, offsets, np.zeros((1, 0, 3)), walls, 3.5, "numpy")[0]
    assert laser_blobs(empty, offsets, 3.5, 0.05).shape == (0, 2)  # walls (also at grazing angles) are no blob
    pole = np.array([[[1.2, 0.9, 0.05]]])  # at range 1.5, bearing atan2(0.9, 1.2)
    ranges = cast_rays(origin, heading, offsets, pole, walls, 3.5, "numpy")[0]
    blobs = laser_blobs(ranges, offsets, 3.5, 0.05)
    assert blobs.shape == (1, 2)
    np.testing.assert_allclose(blobs[0], [1.5, math.atan2(0.9, 1.2)], atol=0.03)
    big = np.array([[[1.2, 0.9, 0.3]]])  # an obstacle-sized disc is no pole
    ranges = cast_rays(origin, heading, offsets, big, walls, 3.5, "numpy")[0]
    assert laser_blobs(ranges, offsets, 3.5, 0.05).shape == (0, 2)
    behind = np.array([[[-2.0, 0.0, 0.05]]])  # across the scan's wrap-around (bearing pi)
    ranges = cast_rays(origin, heading, offsets, behind, np.zeros((1, 0, 4)), 3.5, "numpy")[0]
    blobs = laser_blobs(ranges, offsets, 3.5, 0.05)
    assert blobs.shape == (1, 2) and abs(blobs[0, 0] - 2.0) < 0.03 and abs(abs(blobs[0, 1]) - math.pi) < 0.03


@pytest.mark.parametrize("kwargs, named", [
    ({"pose_source": "gps"}, "gps"),
    ({"detections": "radar"}, "radar"),
    ({"num_particles": 0}, "num_particles=0"),
    ({"num_particles": 2.5}, "num_particles=2.5"),
    ({"transform": "ukf"}, "ukf"),
    ({"pose_spread": "full"}, "full"),
    ({"sigma_v": -0.1}, "sigma_v=-0.1"),
    ({"sigma_w": float("nan")}, "sigma_w=nan"),
    ({"sensor": "lidar"}, "lidar"),
    ({"seed": -1}, "seed=-1"),
    ({"weighting": "empty"}, "weighting='empty'"),
])
def test_bad_arguments_raise_naming_the_value(kwargs, named):
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        SlamPose(_make(), **kwargs)


@pytest.mark.parametrize("weighting", ["scan", "single_feature"])
def test_weighting_reaches_the_filter(weighting):
    env = SlamPose(_make(), weighting=weighting, seed=0)
    env.reset(seed=1)
    assert env.filter.weighting == weighting
    assert SlamPose(_make()).weighting == "scan"  # the default


def test_bad_envs_raise():
    with pytest.raises(ValueError, match="DynamicObstacleNav"):
        SlamPose(gym.make("CartPole-v1"))
    with pytest.raises(ValueError, match="NextStep"):
        SlamPoseVector(gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point",
                                    autoreset_mode="SameStep"))


@pytest.mark.parametrize("detections", ["oracle", "laser"])
def test_vector_twin_equals_single_wrappers(detections):
    n, seed, wseed = 3, 20, 5
    kw = {**ENV_KW, "max_steps": 6}  # episodes end inside the run: the NextStep reset step restarts filters
    venv = SlamPoseVector(gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", **kw),
                          detections=detections, seed=wseed, **FAST)
    singles = [SlamPose(gym.make(ID, **kw), detections=detections, seed=wseed + i, **FAST) for i in range(n)]
    vobs, vinfo = venv.reset(seed=seed)
    sobs = [s.reset(seed=seed + i) for i, s in enumerate(singles)]
    done = np.zeros(n, dtype=bool)

    def same(i, obs, info):
        assert np.array_equal(vobs[i], obs)
        for k in INFO_KEYS:
            np.testing.assert_array_equal(vinfo[k][i], info[k])
            assert vinfo[f"_{k}"][i]

    for i in range(n):
        same(i, *sobs[i])
    for actions in random_actions(14, seed=3, batch=n):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions)
        for i, s in enumerate(singles):
            if done[i]:
                obs, info = s.reset()
                assert vrew[i] == 0.0
            else:
                obs, rew, term, trunc, info = s.step(actions[i])
                assert (vrew[i], vterm[i], vtrunc[i]) == (rew, term, trunc)
            same(i, obs, info)
        done = vterm | vtrunc
    assert vinfo["slam_pose"].shape == (n, 3)


def test_vector_twin_under_same_step_autoreset_and_from_specs():
    base = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", max_steps=3, **ENV_KW)
    venv = SameStepAutoreset(apply_vector_wrappers(base, [{"_target_": "navzoo.wrappers.SlamPose",
                                                           "pose_source": "odometry", "seed": 0, **FAST}]))
    assert isinstance(venv.env, SlamPoseVector)
    obs, info = venv.reset(seed=0)
    for actions in random_actions(7, seed=0, batch=2):
        obs, _, term, trunc, info = venv.step(actions)
        assert venv.observation_space.contains(obs)
        assert np.isfinite(info["slam_pose"]).all() and np.isfinite(info["slam_ospa"]).all()
        restarted = term | trunc
        # a world reset within the step starts at its new start pose with a fresh filter
        np.testing.assert_array_equal(info["slam_position_error"][restarted], 0.0)
