"""ExploreRooms-v0: kinematics, collisions, coverage and its bookkeeping, the depth wedges, odometry, errors.

Oracles are independent of the env's code: ``core.motion.integrate_pose`` for the arcs, hand
numbers for the acceleration limits, the analytic distance to the walls of a box along a
beam, ``core.raycast.cast_rays_numpy`` on the layout's walls, the analytic free area of a
hand-made map, and the per-step infos themselves for the milestones and the coverage curve.
The registry-wide contract (check_env, pickling, spawn vector envs, seeding) lives in
``tests/test_registry_envs.py``; the layouts in ``tests/envs/test_explore_layouts.py``.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.core.motion import integrate_pose
from navzoo.core.raycast import cast_rays_numpy
from navzoo.envs.explore.layouts import Layout, generate_layout
from navzoo.envs.explore.sensors import SeenRaster, beam_angles, seen_polygons

ENV_ID = "ExploreRooms-v0"
RES = 0.05


def box(w, h):
    return [[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]]


def make(**kwargs):
    return gym.make(ENV_ID, **kwargs)


def reset_box(env, w, h, start):
    return env.reset(seed=0, options={"walls": box(w, h), "start": start, "size": (w, h)})


def angle_diff(a, b):
    return math.remainder(float(a) - float(b), 2 * math.pi)


def box_distance(x, y, phi, w, h):
    """Distance from (x, y) inside the box [0, w] x [0, h] to its boundary along direction phi."""
    dx, dy = math.cos(phi), math.sin(phi)
    tx = (w - x) / dx if dx > 1e-12 else (-x / dx if dx < -1e-12 else math.inf)
    ty = (h - y) / dy if dy > 1e-12 else (-y / dy if dy < -1e-12 else math.inf)
    return min(tx, ty)


SPIN = np.array([-1.0, 1.0], np.float32)  # v = 0, w = w_max


# kinematics --------------------------------------------------------------------------------
@pytest.mark.parametrize("action", [(1.0, 0.0), (0.2, 0.5), (-0.4, -1.0), (1.0, 0.25), (-1.0, 0.7)])
def test_constant_action_follows_the_exact_arc(action):
    # limits far above one step's change: the commanded twist is executed from the first step
    env = make(a_max=100.0, alpha_max=1000.0, coverage_goal=1.0)
    start = (10.0, 10.0, 0.3)
    reset_box(env, 20.0, 20.0, start)
    cfg = env.unwrapped.config
    a0, a1 = (float(np.float32(a)) for a in action)  # the action the env gets is float32
    v, w = (a0 + 1.0) / 2.0 * cfg.v_max, a1 * cfg.w_max
    pose = np.array(start)
    path = 0.0
    for _ in range(12):
        obs, _, terminated, truncated, info = env.step(np.array(action, np.float32))
        nxt = integrate_pose(pose, v, w, cfg.dt)
        path += float(np.hypot(*(nxt[:2] - pose[:2])))
        pose = nxt
        assert not (terminated or truncated)
        assert info["robot_pose"][:2] == pytest.approx(pose[:2], abs=1e-9)
        assert angle_diff(info["robot_pose"][2], pose[2]) == pytest.approx(0.0, abs=1e-9)
        assert obs["velocity"] == pytest.approx([v, w], abs=1e-6)
        assert info["path_length"] == pytest.approx(path, abs=1e-9)
    if action[1] == 0.0:  # a straight line: along the start heading by v t
        assert pose[:2] == pytest.approx(np.array(start[:2]) + 12 * cfg.dt * v * np.array([math.cos(0.3),
                                                                                              math.sin(0.3)]))


def test_acceleration_limits_ramp_the_twist():
    env = make(coverage_goal=1.0)  # a_max 1 m/s^2, alpha_max 2 pi rad/s^2, dt 0.1 s
    reset_box(env, 20.0, 20.0, (10.0, 10.0, 0.0))
    dw = 0.2 * math.pi
    expected = [(0.1, dw), (0.2, 2 * dw), (0.3, 3 * dw), (0.4, 4 * dw), (0.5, math.pi), (0.6, math.pi),
                (0.7, math.pi), (0.7, math.pi)]  # full forward, full left
    # then full stop and full right: v falls by 0.1 per step, w by 0.2 pi per step down to -pi
    expected += [(0.6, 4 * dw), (0.5, 3 * dw), (0.4, 2 * dw), (0.3, dw), (0.2, 0.0), (0.1, -dw), (0.0, -2 * dw),
                 (0.0, -3 * dw), (0.0, -4 * dw), (0.0, -math.pi), (0.0, -math.pi)]
    actions = [(1.0, 1.0)] * 8 + [(-1.0, -1.0)] * 11
    pose = np.array([10.0, 10.0, 0.0])
    for (v, w), a in zip(expected, actions):
        obs, _, terminated, _, info = env.step(np.array(a, np.float32))
        assert not terminated
        assert obs["velocity"] == pytest.approx([v, w], abs=1e-6)
        pose = integrate_pose(pose, v, w, 0.1)
        assert info["robot_pose"][:2] == pytest.approx(pose[:2], abs=1e-9)
        assert angle_diff(info["robot_pose"][2], pose[2]) == pytest.approx(0.0, abs=1e-9)


def test_out_of_box_actions_are_clipped():
    env = make(a_max=100.0, alpha_max=1000.0, coverage_goal=1.0)
    reset_box(env, 20.0, 20.0, (10.0, 10.0, 0.0))
    obs, *_ = env.step(np.array([5.0, -3.0], np.float32))
    cfg = env.unwrapped.config
    assert obs["velocity"] == pytest.approx([cfg.v_max, -cfg.w_max], abs=1e-6)


# collision ---------------------------------------------------------------------------------
def test_driving_into_a_wall_terminates_with_the_penalty():
    env = make(coverage_goal=1.0, collision_penalty=7.5, time_cost=0.02, area_reward=2.0)
    _, info = reset_box(env, 6.0, 4.0, (1.0, 2.0, 0.0))
    r = env.unwrapped.config.robot_radius
    prev_area = info["explored_area"]
    for _ in range(300):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0], np.float32))
        gap = 6.0 - info["robot_pose"][0]
        expected = 2.0 * (info["explored_area"] - prev_area) - 0.02
        prev_area = info["explored_area"]
        assert info["robot_pose"][1] == pytest.approx(2.0, abs=1e-12)
        if terminated:
            break
        assert gap >= r and not info["collision"]
        assert reward == pytest.approx(expected, abs=1e-9)
    else:
        pytest.fail("the robot never hit the wall")
    assert gap < r
    assert info["collision"] and not info["is_success"] and not truncated and not info["timeout"]
    assert reward == pytest.approx(expected - 7.5, abs=1e-9)
    assert "time_to" in info and "coverage_curve" in info  # the last step's summaries


def test_collision_is_the_disc_touching_a_slanted_wall():
    # a diagonal wall y = x - 1 across the box; drive along +x from (1, 2): the wall is at distance
    # (x - 1 - 2) / sqrt(2) below-right of the centre, touching when that reaches the radius
    env = make(coverage_goal=1.0)
    walls = box(6.0, 4.0) + [[2.0, 1.0, 5.0, 4.0]]
    env.reset(seed=0, options={"walls": walls, "start": (1.0, 2.0, 0.0), "size": (6.0, 4.0)})
    r = env.unwrapped.config.robot_radius
    for _ in range(100):
        _, _, terminated, _, info = env.step(np.array([1.0, 0.0], np.float32))
        x, y = info["robot_pose"][:2]
        dist = abs(x - y - 1.0) / math.sqrt(2.0)
        if terminated:
            break
        assert dist >= r
    assert info["collision"] and dist < r


# coverage -----------------------------------------------------------------------------------
def test_spinning_in_a_small_box_reaches_the_goal():
    env = make()
    _, info = reset_box(env, 4.0, 4.0, (2.0, 2.0, 0.0))
    assert 0.0 < info["coverage"] < 0.95
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(SPIN)
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["is_success"] and not info["collision"]
    assert info["coverage"] >= 0.95
    assert info["coverage"] == pytest.approx(info["explored_area"] / info["explorable_area"])
    assert info["robot_pose"][:2] == pytest.approx([2.0, 2.0]) and info["path_length"] == 0.0
    # the box's interior, less one cell along each wall (the walls are thickened by half a cell)
    assert info["explorable_area"] == pytest.approx((4.0 - 2 * RES) ** 2, abs=1e-9)


def sealed_corner_walls():
    # a 6 x 4 box; a 1.5 x 1.5 room in the top-right corner closed by two walls
    return box(6.0, 4.0) + [[4.5, 2.5, 4.5, 4.0], [4.5, 2.5, 6.0, 2.5]]


def test_a_sealed_room_is_not_explorable_and_exploration_still_ends():
    env = make()
    _, info = env.reset(seed=0, options={"walls": sealed_corner_walls(), "start": (2.0, 2.0, 0.0),
                                         "size": (6.0, 4.0)})
    reachable = 6.0 * 4.0 - 1.5 * 1.5
    boundary = 6.0 + 4.0 + 4.5 + 2.5 + 1.5 + 1.5  # length of wall around the reachable part
    # the free raster loses half a cell's depth... rounded to whole cells: one cell row along every wall
    assert reachable - boundary * RES - 2 * RES <= info["explorable_area"] <= reachable - boundary * RES + 2 * RES
    gt = env.unwrapped.ground_truth()
    sealed = np.zeros_like(gt["free"])
    sealed[int(2.6 / RES):int(3.9 / RES), int(4.6 / RES):int(5.9 / RES)] = True
    assert gt["free"][sealed].all() and not gt["explorable"][sealed].any()
    assert np.count_nonzero(gt["explorable"]) * RES**2 == pytest.approx(info["explorable_area"])
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(SPIN)
        if terminated or truncated:
            break
    assert terminated and info["is_success"] and not info["collision"]
    assert 0.95 <= info["coverage"] <= 1.0
    assert not env.unwrapped.ground_truth()["seen"][sealed].any()  # the walls hide it


def test_reward_is_area_gain_minus_time_cost_exactly():
    env = make(area_reward=3.0, time_cost=0.05, coverage_goal=1.0, max_steps=40)
    _, info = reset_box(env, 6.0, 4.0, (1.5, 2.0, 0.0))
    prev, gains = info["explored_area"], []
    for k in range(40):
        action = SPIN if k < 15 else np.array([0.0, 0.3], np.float32)
        _, reward, terminated, truncated, info = env.step(action)
        gain = info["explored_area"] - prev
        prev = info["explored_area"]
        gains.append(gain)
        assert not info["collision"]
        assert reward == pytest.approx(3.0 * gain - 0.05, abs=1e-9)
        if terminated or truncated:
            break
    assert (truncated and info["timeout"]) or (terminated and info["is_success"])
    assert max(gains) > 0.0 and min(gains) >= 0.0


# milestones and the coverage curve -----------------------------------------------------------
def test_milestones_and_coverage_curve():
    interval = 0.5
    env = make(curve_interval=interval)
    _, info = reset_box(env, 4.0, 4.0, (2.0, 2.0, 0.0))
    steps = [info]
    assert "time_to" not in info and "coverage_curve" not in info
    for _ in range(400):
        _, _, terminated, truncated, info = env.step(np.array([-0.8, 0.3], np.float32))  # slow circles
        steps.append(info)
        if terminated or truncated:
            break
        assert "time_to" not in info
    assert terminated and info["is_success"]
    for m in ("50", "90", "95"):
        first = next(s for s in steps if s["coverage"] >= int(m) / 100)
        assert info["time_to"][m] == pytest.approx(first["time"])
        assert info["path_to"][m] == pytest.approx(first["path_length"])
    assert 0 < info["time_to"]["50"] <= info["time_to"]["90"] <= info["time_to"]["95"] == pytest.approx(info["time"])
    curve = info["coverage_curve"]
    t, p, c = (np.array(curve[k]) for k in ("time", "path", "coverage"))
    assert len(t) == len(p) == len(c)
    assert t[:-1] == pytest.approx(interval * np.arange(len(t) - 1))
    assert (np.diff(t) > 0).all() and (np.diff(p) >= 0).all() and (np.diff(c) >= 0).all()
    assert t[-1] == pytest.approx(info["time"]) and p[-1] == pytest.approx(info["path_length"], abs=1e-6)
    assert c[-1] == pytest.approx(info["coverage"], abs=1e-6)
    assert t[-1] - t[-2] <= interval + 1e-9
    by_time = {round(s["time"], 6): s for s in steps}
    for tk, pk, ck in zip(t, p, c):
        s = by_time[round(tk, 6)]
        assert pk == pytest.approx(s["path_length"], abs=1e-6) and ck == pytest.approx(s["coverage"], abs=1e-6)


def test_milestones_never_reached_are_none_on_a_timeout():
    env = make(max_steps=4, curve_interval=0.3, size=(20.0, 4.0))
    reset_box(env, 20.0, 4.0, (1.0, 2.0, 0.0))  # a long box: the first scan sees little of it
    for _ in range(4):
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0], np.float32))  # stand still
    assert truncated and not terminated and info["timeout"]
    assert info["time_to"]["95"] is None and info["path_to"]["95"] is None
    assert info["coverage_curve"]["time"] == pytest.approx([0.0, 0.3, 0.4])
    assert info["coverage"] < 0.5 and info["time_to"]["50"] is None


# depth wedges ---------------------------------------------------------------------------------
def test_ranges_and_valid_conventions_match_the_box_geometry():
    # front wedge 0.3 m from the wall (blind), rear wedge 3.7 m from it (beyond max_range: no return),
    # side wedges read true distances
    yaws, fov, n = (0.0, 90.0, 180.0, -90.0), 57.0, 9
    env = make(mount_yaws=yaws, fov=fov, n_beams=n, min_range=0.5, max_range=3.0)
    x, y, theta = 3.7, 1.6, 0.0
    obs, _ = reset_box(env, 4.0, 4.0, (x, y, theta))
    assert obs["ranges"].shape == obs["valid"].shape == (4 * n,)
    ranges, valid = obs["ranges"].reshape(4, n), obs["valid"].reshape(4, n)
    kinds = set()
    for s, psi in enumerate(yaws):
        for k in range(n):
            phi = math.radians(psi + fov * ((k + 0.5) / n - 0.5)) + theta
            d = box_distance(x, y, phi, 4.0, 4.0)
            if d < 0.5:
                kinds.add("blind")
                assert ranges[s, k] == 0.0 and valid[s, k] == 0
            elif d >= 3.0:
                kinds.add("none")
                assert ranges[s, k] == pytest.approx(3.0) and valid[s, k] == 0
            else:
                kinds.add("valid")
                assert ranges[s, k] == pytest.approx(d, abs=1e-5) and valid[s, k] == 1
    assert kinds == {"blind", "none", "valid"}
    assert (ranges[0] == 0).all() and (ranges[2] == 3.0).all()
    assert env.observation_space.contains(obs)


def test_range_noise_perturbs_only_valid_beams():
    env = make(mount_yaws=(0.0, 90.0, 180.0), n_beams=9, min_range=0.5, max_range=3.0, range_noise=0.05)
    obs, _ = reset_box(env, 4.0, 4.0, (3.7, 1.6, 0.0))
    true = env.unwrapped._true.ravel()
    ok = obs["valid"].astype(bool)
    assert ok.any() and (~ok).any()
    assert np.all(obs["ranges"][ok] >= 0.5) and np.all(obs["ranges"][ok] <= 3.0)
    assert not np.allclose(obs["ranges"][ok], true[ok], atol=1e-4)
    assert np.abs(obs["ranges"][ok] - true[ok]).max() < 0.5  # 10 sigma
    assert set(obs["ranges"][~ok].tolist()) <= {0.0, 3.0}


def test_ranges_equal_the_reference_raycast_on_a_generated_layout():
    env = make(layout="rooms", size=(8.0, 8.0), coverage_goal=1.0)
    obs, info = env.reset(seed=11)
    cfg = env.unwrapped.config
    walls = env.unwrapped.ground_truth()["layout"].walls
    offsets = beam_angles(cfg.mount_yaws, cfg.fov, cfg.n_beams).ravel()
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(30):
        pose = info["robot_pose"]
        true = cast_rays_numpy(pose[None, :2], pose[2:3], offsets, np.zeros((1, 0, 3)), walls[None], cfg.max_range)[0]
        blind, none = true < cfg.min_range, true >= cfg.max_range
        expected = np.where(blind, 0.0, true)
        assert obs["ranges"] == pytest.approx(expected, abs=1e-5)
        assert (obs["valid"] == (~blind & ~none)).all()
        checked += 1
        obs, _, terminated, truncated, info = env.step(np.array([rng.uniform(-1, 0), rng.uniform(-1, 1)], np.float32))
        if terminated or truncated:
            break
    assert checked >= 5


# odometry -----------------------------------------------------------------------------------
def _odometry_run(seed, noise, steps=40):
    env = make(layout="open", size=(12.0, 12.0), odometry_noise=noise, coverage_goal=1.0)
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(5)
    odo, true = [obs["odometry"].copy()], [info["robot_pose"].copy()]
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(np.array([rng.uniform(-1, -0.6), rng.uniform(-1, 1)],
                                                                np.float32))
        odo.append(obs["odometry"].copy())
        true.append(info["robot_pose"].copy())
        if terminated or truncated:
            break
    return np.array(odo), np.array(true)


def test_noise_free_odometry_is_the_true_pose():
    odo, true = _odometry_run(3, (0.0, 0.0))
    assert odo.dtype == np.float32 and len(odo) > 10
    assert odo[:, :2] == pytest.approx(true[:, :2], abs=1e-4)
    assert np.abs([angle_diff(a, b) for a, b in zip(odo[:, 2], true[:, 2])]).max() < 1e-5


def test_noisy_odometry_drifts_but_is_seeded():
    odo, true = _odometry_run(3, (0.1, 0.2))
    odo2, true2 = _odometry_run(3, (0.1, 0.2))
    _, clean_true = _odometry_run(3, (0.0, 0.0))
    assert np.array_equal(odo, odo2) and np.array_equal(true, true2)
    assert odo[0] == pytest.approx(true[0], abs=1e-5)  # it starts at the true start pose
    assert np.abs(odo[-1, :2] - true[-1, :2]).max() > 1e-3
    n = min(len(true), len(clean_true))
    assert np.array_equal(true[:n], clean_true[:n])  # noise touches only the measurement
    odo3, _ = _odometry_run(4, (0.1, 0.2))
    assert not np.array_equal(odo3, odo)


# errors -------------------------------------------------------------------------------------
@pytest.mark.parametrize("options, match", [
    ({"walls": box(4, 4)}, "'walls' and 'start' go together"),
    ({"start": (1.0, 1.0)}, "'walls' and 'start' go together"),
    ({"size": (4.0, 4.0)}, "'size' needs 'walls' and 'start'"),
    ({"layout": "LAYOUT", "walls": box(4, 4)}, "'layout' excludes"),
    ({"layout": "rooms"}, "must be a Layout"),
    ({"walls": [[0.0, 0.0, 1.0]], "start": (1.0, 1.0)}, r"shape \(S, 4\)"),
    ({"walls": box(4, 4), "start": (0.1, 2.0), "size": (4.0, 4.0)}, "inside a wall"),
    ({"walls": box(4, 4), "start": (5.0, 5.0), "size": (4.0, 4.0)}, "outside the size box"),
    ({"bogus": 1}, "unknown reset option 'bogus'"),
])
def test_bad_reset_options_raise(options, match):
    env = make()
    if options.get("layout") == "LAYOUT":
        options = {**options, "layout": generate_layout("rooms", (10.0, 10.0), 0)}
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize("kwargs, match", [
    ({"bogus": 1}, "bogus"),
    ({"v_max": 100.0}, r"v_max=100.0 is out of range; allowed range is \[0.01, 5.0\]"),
    ({"coverage_goal": 0.0}, "coverage_goal"),
    ({"min_range": 4.0, "max_range": 2.0}, "min_range"),
    ({"mount_yaws": ()}, "mount_yaws"),
    ({"mount_yaws": (0.0,) * 9}, "mount_yaws"),
    ({"mount_yaws": (200.0,)}, "mount_yaws"),
    ({"layout": "maze"}, "layout"),
    ({"odometry_noise": (0.1,)}, "odometry_noise"),
])
def test_bad_config_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make(**kwargs)


def test_layout_option_and_user_start_heading():
    env = make()
    layout = generate_layout("office", (12.0, 8.0), 4)
    _, info = env.reset(options={"layout": layout})
    assert env.unwrapped.layout == layout
    assert info["robot_pose"] == pytest.approx(layout.start)
    # a start without heading gets one from the env's generator, the same for the same seed
    opts = {"walls": box(4, 4), "start": (2.0, 2.0), "size": (4.0, 4.0)}
    heads = [env.reset(seed=9, options=opts)[1]["robot_pose"][2] for _ in range(2)]
    assert heads[0] == heads[1] and -math.pi <= heads[0] <= math.pi
    assert isinstance(env.unwrapped.layout, Layout)


def test_one_sensor_observation_shape():
    env = make(mount_yaws=(30.0,), n_beams=16)
    obs, _ = reset_box(env, 4.0, 4.0, (2.0, 2.0, 0.0))
    assert obs["ranges"].shape == (16,) and obs["valid"].shape == (16,)
    assert env.observation_space["ranges"].shape == (16,)
    assert env.observation_space.contains(obs)
    # beams span 30 +- 28.5 deg; a box of side 4 from its centre: every beam returns 2 / cos(angle to the wall)
    for k, r in enumerate(obs["ranges"]):
        phi = math.radians(30.0 + 57.0 * ((k + 0.5) / 16 - 0.5))
        assert r == pytest.approx(box_distance(2.0, 2.0, phi, 4.0, 4.0), abs=1e-5)
    obs, *_ = env.step(SPIN)
    assert env.observation_space.contains(obs)


# rendering and the ground truth -----------------------------------------------------------
def test_render_returns_an_rgb_frame_of_the_configured_size():
    env = make(render_mode="rgb_array", render_size=120)
    reset_box(env, 6.0, 4.0, (1.0, 2.0, 0.0))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (80, 120, 3)  # longest side 120 px, 6:4
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 3
    env.step(SPIN)
    assert env.render().shape == (80, 120, 3)
    plain = make()
    plain.reset(seed=0)
    assert plain.render() is None
    env2 = make(render_mode="rgb_array", render_size=64)
    env2.reset(seed=1)
    assert env2.render().shape == (64, 64, 3)  # the default 10 x 10 box


def test_ground_truth_returns_copies():
    env = make()
    reset_box(env, 6.0, 4.0, (1.0, 2.0, 0.0))
    _, _, _, _, info = env.step(SPIN)
    gt = env.unwrapped.ground_truth()
    keep = {k: np.array(gt[k]) for k in ("free", "explorable", "seen", "pose")}
    assert np.count_nonzero(gt["seen"] & gt["explorable"]) * RES**2 == pytest.approx(info["explored_area"])
    for k in ("free", "explorable", "seen"):
        gt[k][...] = ~gt[k]
    gt["pose"][...] = 0.0
    again = env.unwrapped.ground_truth()
    for k, v in keep.items():
        assert np.array_equal(again[k], v)
    _, _, _, _, info2 = env.step(SPIN)
    assert info2["explored_area"] >= info["explored_area"]
    assert gt["resolution"] == RES


# sensors ------------------------------------------------------------------------------------
def _square(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def test_seen_raster_counts_new_mask_cells_once():
    r = SeenRaster((20, 20), 0.1)
    mask = np.ones((20, 20), bool)
    first = r.add([_square(0.52, 0.52, 1.48, 1.48)], mask)
    assert first == 100  # centres 0.55 ... 1.45 in both axes
    assert r.add([_square(0.52, 0.52, 1.48, 1.48)], mask) == 0
    # overlapping half: only the 5 new columns count; a mask restricts what is counted, not what is marked
    half = np.zeros((20, 20), bool)
    half[:, :17] = True
    assert r.add([_square(1.02, 0.52, 1.98, 1.48)], half) == 10 * 2
    assert np.count_nonzero(r.seen) == 150
    r.reset()
    assert not r.seen.any()
    assert r.add([_square(-5.0, -5.0, -1.0, -1.0)], mask) == 0  # off the raster


def test_seen_raster_marks_only_cells_whose_centres_are_inside():
    r = SeenRaster((20, 20), 0.1)
    # centres inside [0.57, 1.43]: 0.65 ... 1.35, 8 per axis
    assert r.add([_square(0.57, 0.57, 1.43, 1.43)], np.ones((20, 20), bool)) == 64


def test_an_all_blind_wedge_marks_no_cell():
    angles = beam_angles((0.0,), 57.0, 5)
    polys = seen_polygons((2.0, 2.0, 0.3), angles, np.full((1, 5), 0.3), 0.5)
    assert SeenRaster((40, 40), 0.1).add(polys, np.ones((40, 40), bool)) == 0


def _shoelace(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_seen_polygons_geometry_and_blind_beams():
    angles = beam_angles((0.0, 90.0), 57.0, 5)
    pose = (2.0, 2.0, 0.3)
    blind = np.full((2, 5), 0.3)
    polys = seen_polygons(pose, angles, blind, 0.5)
    assert len(polys) == 2 and all(p.shape == (6, 2) for p in polys)
    assert _shoelace(polys[0]) == pytest.approx(0.0, abs=1e-12)  # blind beams see nothing
    true = np.array([[2.0, 0.3, 2.0, 2.0, 2.0], [1.0] * 5])
    polys = seen_polygons(pose, angles, true, 0.5)
    world = angles + 0.3
    reach = np.where(true < 0.5, 0.0, true)
    ends = np.stack([2.0 + reach * np.cos(world), 2.0 + reach * np.sin(world)], -1)
    for s in range(2):
        assert polys[s][0] == pytest.approx([2.0, 2.0]) and polys[s][1:] == pytest.approx(ends[s])
    assert polys[0][2] == pytest.approx([2.0, 2.0])  # the blind beam ends at the sensor
    # a fan of radius 1 from the sensor: 4 triangles between 5 beams 57 / 5 deg apart
    delta = math.radians(57.0 / 5)
    assert _shoelace(polys[1]) == pytest.approx(4 * 0.5 * math.sin(delta), rel=1e-9)

