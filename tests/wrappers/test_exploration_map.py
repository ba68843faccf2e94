"""ExplorationMap: the beam interpolation and map accuracy by hand, the map of a noise-free spin against
the ground truth, the reward modes against an entropy computed here, and bad input."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.wrappers import ExplorationMap
from navzoo.wrappers.exploration import interpolate_beams, map_accuracy

RES = 0.05
SPIN = np.array([-1.0, 1.0], np.float32)


def box(w, h):
    return [[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]]


def wrapped(w=6.0, h=4.0, env_kwargs=None, **kwargs):
    return ExplorationMap(gym.make("ExploreRooms-v0", size=(w, h), **(env_kwargs or {})), **kwargs)


def reset_box(env, w=6.0, h=4.0, start=(3.0, 2.0, 0.0)):
    return env.reset(seed=0, options={"walls": box(w, h), "start": start, "size": (w, h)})


# interpolate_beams ----------------------------------------------------------------------------
# with n = 2 env beams and n_out = 4, the dense beams sit at fractional env indices -0.25, 0.25, 0.75, 1.25
def test_same_surface_is_interpolated_linearly():
    r, ok = interpolate_beams([[2.0, 2.1]], [[1, 1]], 4, 5.0)
    assert r[0] == pytest.approx([2.0, 2.025, 2.075, 2.1])
    assert ok.tolist() == [[True] * 4]


def test_depth_jump_takes_the_nearest_beam():
    r, ok = interpolate_beams([[1.0, 3.0]], [[1, 1]], 4, 5.0)
    assert r.tolist() == [[1.0, 1.0, 3.0, 3.0]]
    assert ok.all()
    # the tolerance is max(0.1 m, 10 % of the nearer depth): 2.0 -> 2.18 is a surface, 2.0 -> 2.25 a jump
    r, _ = interpolate_beams([[2.0, 2.18]], [[1, 1]], 4, 5.0)
    assert r[0, 1] == pytest.approx(2.045)
    r, _ = interpolate_beams([[2.0, 2.25]], [[1, 1]], 4, 5.0)
    assert r[0, 1] == 2.0 and r[0, 2] == 2.25
    r, _ = interpolate_beams([[0.6, 0.69]], [[1, 1]], 4, 5.0)  # near: the 0.1 m floor applies
    assert r[0, 1] == pytest.approx(0.6225)


def test_invalid_neighbour_gives_the_nearest_beams_reading_and_validity():
    r, ok = interpolate_beams([[2.0, 5.0]], [[1, 0]], 4, 5.0)  # the second beam has no return
    assert r.tolist() == [[2.0, 2.0, 5.0, 5.0]]
    assert ok.tolist() == [[True, True, False, False]]
    r, ok = interpolate_beams([[0.0, 2.0]], [[0, 1]], 4, 5.0)  # the first beam is blind
    assert r.tolist() == [[0.0, 0.0, 2.0, 2.0]]
    assert ok.tolist() == [[False, False, True, True]]


def test_interpolation_is_per_sensor_and_capped_at_max_range():
    ranges = [[1.0, 1.0, 1.0], [3.0, 3.0, 3.0]]
    r, ok = interpolate_beams(ranges, np.ones((2, 3), bool), 6, 2.5)
    assert r.shape == ok.shape == (2, 6)
    assert r[0] == pytest.approx(1.0) and r[1] == pytest.approx(2.5)
    r, _ = interpolate_beams([[1.0, 2.0, 3.0]], [[1, 1, 1]], 3, 5.0)  # n_out = n: the beams themselves
    assert r.tolist() == [[1.0, 2.0, 3.0]]


# map_accuracy -------------------------------------------------------------------------------
def test_map_accuracy_by_hand():
    truth = np.ones((5, 7), bool)
    truth[:, 4:] = False  # a wall three cells thick on the right
    tri = np.full((5, 7), -1)
    assert map_accuracy(tri, truth) is None
    tri[1, 1] = 0  # free in free: right
    tri[2, 2] = 1  # occupied, every neighbour free: wrong
    tri[2, 3] = 1  # occupied next to the wall: right (the one-cell tolerance)
    tri[2, 4] = 0  # free in the wall's first column, next to free: right (tolerance)
    tri[2, 6] = 0  # free deep in the wall: wrong
    tri[3, 5] = 1  # occupied in the wall: right
    assert map_accuracy(tri, truth) == pytest.approx(4 / 6)
    tri[:] = -1
    tri[0, 0] = 0
    assert map_accuracy(tri, truth) == 1.0
    tri[0, 0] = 1
    assert map_accuracy(tri, truth) == 0.0


# the map ----------------------------------------------------------------------------------
def test_map_observation_shape_and_space():
    env = wrapped(6.0, 4.0, margin=1.0)
    obs, info = reset_box(env)
    # (4 m + 2 x 1 m) / 5 cm rows, (6 m + 2 x 1 m) / 5 cm columns
    assert obs["map"].shape == (120, 160) and obs["map"].dtype == np.float32
    assert env.observation_space["map"].shape == (120, 160)
    assert env.observation_space.contains(obs)
    assert set(env.observation_space.spaces) == {"ranges", "valid", "odometry", "velocity", "map"}
    assert env.map_spec["origin"] == pytest.approx((-1.0, -1.0)) and env.map_spec["shape"] == (120, 160)
    assert "map_accuracy" not in info and 0.0 < info["map_coverage"] < 1.0
    obs, *_ = env.step(SPIN)
    assert env.observation_space.contains(obs)


def test_noise_free_spin_maps_the_box():
    env = wrapped(6.0, 4.0, env_kwargs={"coverage_goal": 1.0, "max_steps": 40})
    obs, info = reset_box(env)
    coverage = [info["map_coverage"]]
    for _ in range(40):  # two full turns
        obs, _, terminated, truncated, info = env.step(SPIN)
        coverage.append(info["map_coverage"])
        if terminated or truncated:
            break
    assert (terminated and info["is_success"]) or truncated
    assert info["map_accuracy"] >= 0.98
    assert (np.diff(coverage) >= 0).all() and coverage[-1] > coverage[0] + 0.3 and coverage[-1] > 0.95
    m = env.margin_cells
    truth = np.zeros((120, 160), bool)
    truth[m:m + 80, m:m + 120] = env.unwrapped.ground_truth()["free"]
    L = obs["map"]
    free, occ = L < 0, L > 0
    near_free = np.zeros_like(truth)  # within one cell of a ground-truth free cell
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            near_free |= np.roll(np.roll(truth, di, 0), dj, 1)
    assert free.sum() > 8000
    assert near_free[free].all() and truth[free].mean() >= 0.95
    assert occ.sum() > 300 and not truth[occ].any()
    # every wall is lined with occupied cells (rows / columns 0.3 m clear of the corners)
    rows, cols = np.arange(m + 6, m + 74), np.arange(m + 6, m + 114)
    for band in (occ[rows][:, [m - 1, m]], occ[rows][:, [m + 119, m + 120]],
                 occ[[m - 1, m]][:, cols].T, occ[[m + 79, m + 80]][:, cols].T):
        assert band.any(axis=1).mean() >= 0.95
    assert info["map_accuracy"] == pytest.approx(map_accuracy(np.where(occ, 1, np.where(free, 0, -1)),
                                                              truth), abs=1e-6)


def test_accuracy_every_reports_the_metric_periodically():
    env = wrapped(6.0, 4.0, accuracy_every=3, env_kwargs={"coverage_goal": 1.0})
    reset_box(env)
    seen = []
    for _ in range(1, 8):
        *_, info = env.step(SPIN)
        seen.append("map_accuracy" in info)
    assert seen == [False, False, True, False, False, True, False]


def test_nan_odometry_raises(monkeypatch):
    env = wrapped(6.0, 4.0)
    obs, _ = reset_box(env)
    inner_step = env.env.step

    def bad_step(action):
        obs, *rest = inner_step(action)
        return ({**obs, "odometry": np.array([np.nan, 1.0, 0.0], np.float32)}, *rest)

    monkeypatch.setattr(env.env, "step", bad_step)
    with pytest.raises(ValueError, match="odometry"):
        env.step(SPIN)
    inner_reset = env.env.reset

    def bad_reset(**kwargs):
        obs, info = inner_reset(**kwargs)
        return {**obs, "odometry": np.array([1.0, np.inf, 0.0], np.float32)}, info

    monkeypatch.setattr(env.env, "reset", bad_reset)
    with pytest.raises(ValueError, match="NaN or inf"):
        reset_box(env)


def test_inf_ranges_count_as_blind(monkeypatch):
    env = wrapped(6.0, 4.0)
    obs, info = reset_box(env)
    before = obs["map"].copy()
    inner_step = env.env.step

    def inf_step(action):
        obs, *rest = inner_step(np.array([-1.0, 0.0], np.float32))  # stand still
        return ({**obs, "ranges": np.full_like(obs["ranges"], np.inf)}, *rest)

    monkeypatch.setattr(env.env, "step", inf_step)
    obs, *_, info = env.step(SPIN)
    assert np.array_equal(obs["map"], before)  # nothing usable: the map is unchanged
    assert info.get("map_scans_skipped", 1) == 1


def _entropy(L):
    p = 1.0 / (1.0 + np.exp(-np.asarray(L, dtype=np.float64)))
    with np.errstate(divide="ignore", invalid="ignore"):
        h = -(p * np.log(p) + (1 - p) * np.log(1 - p))
    return float(np.nan_to_num(h).sum())


def test_reward_modes():
    envs = {mode: wrapped(6.0, 4.0, reward=mode, env_kwargs={"coverage_goal": 1.0, "max_steps": 25})
            for mode in ("env", "entropy", "sum")}
    weighted = wrapped(6.0, 4.0, reward="entropy", entropy_weight=2.5, env_kwargs={"coverage_goal": 1.0})
    for env in (*envs.values(), weighted):
        reset_box(env, start=(1.5, 2.0, 0.0))
    prev = envs["entropy"].grid.log_odds.copy()
    rng = np.random.default_rng(1)
    for k in range(20):
        action = SPIN if k < 12 else np.array([rng.uniform(-1, -0.5), rng.uniform(-1, 1)], np.float32)
        rewards = {mode: env.step(action)[1] for mode, env in envs.items()}
        w_reward = weighted.step(action)[1]
        now = envs["entropy"].grid.log_odds.copy()
        drop = _entropy(prev) - _entropy(now)
        prev = now
        assert rewards["entropy"] == pytest.approx(drop, rel=1e-9, abs=1e-9)
        assert rewards["sum"] == pytest.approx(rewards["env"] + rewards["entropy"], rel=1e-9, abs=1e-9)
        assert w_reward == pytest.approx(2.5 * rewards["entropy"], rel=1e-9, abs=1e-9)
        if k < 5:
            assert rewards["entropy"] > 1.0  # the spin reveals new cells every step
    # the env mode passes the env's own reward through
    plain = gym.make("ExploreRooms-v0", size=(6.0, 4.0), coverage_goal=1.0)
    reset_box(plain, start=(1.5, 2.0, 0.0))
    env = wrapped(6.0, 4.0, env_kwargs={"coverage_goal": 1.0})
    reset_box(env, start=(1.5, 2.0, 0.0))
    for _ in range(5):
        assert env.step(SPIN)[1] == plain.step(SPIN)[1]


@pytest.mark.parametrize("kwargs, match", [
    ({"beams_per_sensor": 1}, "beams_per_sensor"),
    ({"beams_per_sensor": True}, "beams_per_sensor"),
    ({"beams_per_sensor": 2.5}, "beams_per_sensor"),
    ({"margin": -1.0}, "margin"),
    ({"margin": 100.0}, "margin"),
    ({"reward": "coverage"}, "reward"),
    ({"entropy_weight": math.nan}, "entropy_weight"),
    ({"accuracy_every": -1}, "accuracy_every"),
    ({"accuracy_every": True}, "accuracy_every"),
    ({"p_hit": 0.4}, "p_hit"),
    ({"p_min": 0.6}, "p_min"),
])
def test_bad_kwargs_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ExplorationMap(gym.make("ExploreRooms-v0"), **kwargs)


def test_wrapping_another_env_raises():
    with pytest.raises(ValueError, match="ExploreRooms"):
        ExplorationMap(gym.make("DynamicObstacleNav-v0"))


def test_a_scan_without_usable_beams_changes_nothing_and_is_counted():
    """A 0.7 m box around the robot: every wall is nearer than the 0.5 m minimum range, so every beam is blind."""
    env = wrapped(2.0, 2.0)  # the smallest env box; the user layout is smaller
    obs, info = env.reset(seed=0, options={"walls": box(0.7, 0.7), "start": (0.35, 0.35, 0.0), "size": (0.7, 0.7)})
    assert not obs["valid"].any() and (obs["ranges"] == 0).all()
    assert info["map_scans_skipped"] == 1 and not obs["map"].any()
    obs, _, _, _, info = env.step(np.array([-1.0, 1.0], np.float32))
    assert info["map_scans_skipped"] == 2 and not obs["map"].any()
