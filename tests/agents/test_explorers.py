"""The ExploreRooms explorers: the twist-to-action map, the start spin, frontier exploration to the goal,
stopping on a fully known map, the POMDP planner's decisions, the random walk's reflex, and their wiring
into the zoo (make_policy, run_episode, the explore suites)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.agents.explorers import (
    EXPLORER_KINDS,
    FrontierExplorer,
    PomdpExplorer,
    RandomWalkExplorer,
    make_explorer,
)
from navzoo.core.seeding import SUITE_CELL_SEEDS, SUITE_SEED_BASE, TRAINING_EVAL_SEED_BASE, TUNING_SEED_BASE
from navzoo.wrappers import ExplorationMap, apply_wrappers
from navzoo.zoo.episodes import EXPLORE_KEYS, run_episode
from navzoo.zoo.policies import POLICY_KINDS, default_spec, make_policy
from navzoo.zoo.suites import get_suite

TUNING_SEED = TUNING_SEED_BASE + 2  # a tuning map (rooms, 6 m x 6 m) the frontier explorer clears in ~200 steps


def box(w, h):
    return [[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]]


def wrapped(w=6.0, h=4.0, **env_kwargs):
    return ExplorationMap(gym.make("ExploreRooms-v0", size=(w, h), **env_kwargs))


def reset_box(env, w=6.0, h=4.0, start=(1.5, 2.0, 0.0)):
    return env.reset(seed=0, options={"walls": box(w, h), "start": start, "size": (w, h)})


def drive(env, policy, obs, steps):
    """Run ``policy`` for up to ``steps``; returns the actions, infos and observations."""
    actions, infos, observations = [], [], [obs]
    for k in range(steps):
        action, _ = policy.predict(obs, episode_start=np.array([k == 0]))
        obs, _, terminated, truncated, info = env.step(action)
        actions.append(np.asarray(action))
        infos.append(info)
        observations.append(obs)
        if terminated or truncated:
            break
    return np.array(actions), infos, observations


# the action map -----------------------------------------------------------------------------
@pytest.mark.parametrize("cls", [FrontierExplorer, PomdpExplorer, RandomWalkExplorer])
def test_twist_to_action(cls):
    env = wrapped()
    ex = cls.from_env(env)
    v_max, w_max = env.unwrapped.config.v_max, env.unwrapped.config.w_max
    for (v, w), a in [((0.0, 0.0), (-1.0, 0.0)), ((v_max, w_max), (1.0, 1.0)), ((v_max / 2, -w_max / 2), (0.0, -0.5)),
                      ((0.25 * v_max, 0.1 * w_max), (-0.5, 0.1)), ((2 * v_max, -3 * w_max), (1.0, -1.0))]:
        action = ex.action(v, w)
        assert action.dtype == np.float32 and action.shape == (2,)
        assert action == pytest.approx(a, abs=1e-6)
    # the env executes the twist back (acceleration limits out of the way)
    env = wrapped(a_max=100.0, alpha_max=1000.0)
    reset_box(env)
    obs, *_ = env.step(ex.action(0.3, -1.2))
    assert obs["velocity"] == pytest.approx([0.3, -1.2], abs=1e-6)


@pytest.mark.parametrize("cls", [FrontierExplorer, PomdpExplorer])
def test_start_spin_turns_a_full_turn_before_moving(cls):
    env = wrapped(14.0, 4.0, coverage_goal=1.0, max_steps=120)  # longer than the sensors reach
    obs, _ = reset_box(env, 14.0, 4.0, (1.5, 2.0, 0.0))
    ex = cls.from_env(env)
    actions, infos, observations = drive(env, ex, obs, 120)
    moving = np.flatnonzero(actions[:, 0] > -1.0 + 1e-6)
    assert len(moving), "the explorer never drove"
    first = int(moving[0])
    assert (actions[:first] == np.array([-1.0, 1.0], np.float32)).all()  # v = 0, w = w_max until then
    thetas = [o["odometry"][2] for o in observations[:first + 1]]
    turned = sum(abs(math.remainder(float(b) - float(a), 2 * math.pi)) for a, b in zip(thetas[:-1], thetas[1:]))
    assert turned >= 2 * math.pi - 0.05
    assert all(i["path_length"] == 0.0 for i in infos[:first])


def test_explorer_without_the_map_wrapper_raises():
    env = gym.make("ExploreRooms-v0")
    for kind in EXPLORER_KINDS:
        with pytest.raises(ValueError, match="ExplorationMap"):
            make_explorer(kind, env)
    with pytest.raises(ValueError, match="ExplorationMap"):
        FrontierExplorer.from_env(env)


def test_bad_odometry_in_the_observation_raises():
    env = wrapped()
    obs, _ = reset_box(env)
    ex = FrontierExplorer.from_env(env)
    with pytest.raises(ValueError, match="odometry"):
        ex.predict({**obs, "odometry": np.array([np.nan, 0.0, 0.0], np.float32)})


# frontier exploration ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def frontier_record():
    env = apply_wrappers(gym.make("ExploreRooms-v0", layout="rooms", size=(6.0, 6.0), max_steps=1500),
                         default_spec("frontier")["env_wrappers"])
    policy = make_policy({"kind": "frontier"}, env)
    return run_episode(env, policy, TUNING_SEED), policy


def test_frontier_explorer_covers_a_tuning_map_without_collision(frontier_record):
    record, policy = frontier_record
    assert record["outcome"] == "success"
    assert record["coverage"] >= 0.95
    assert record["steps"] < 1500
    assert record["map_accuracy"] >= 0.98
    assert policy.plans > 0 and policy.decision_times


def test_run_episode_records_the_exploration_figures(frontier_record):
    record, _ = frontier_record
    for key in (*EXPLORE_KEYS, "decision_time_mean", "decision_time_max"):
        assert key in record
    assert record["explored_area"] == pytest.approx(record["coverage"] * record["explorable_area"])
    assert set(record["time_to"]) == set(record["path_to"]) == {"50", "90", "95"}
    assert 0.0 < record["time_to"]["50"] <= record["time_to"]["90"] <= record["time_to"]["95"] <= record["time"]
    assert 0.0 <= record["path_to"]["50"] <= record["path_to"]["90"] <= record["path_to"]["95"]
    assert record["path_to"]["95"] <= record["path_length"] + 1e-9
    curve = record["coverage_curve"]
    assert curve["time"][-1] == pytest.approx(record["time"])
    assert curve["coverage"][-1] == pytest.approx(record["coverage"], abs=1e-6)
    assert 0.0 < record["map_coverage"] <= 1.0
    assert 0.0 < record["decision_time_mean"] <= record["decision_time_max"] < 5.0


def test_frontier_explorer_stops_when_the_map_is_known():
    env = wrapped(3.0, 3.0, coverage_goal=1.0, max_steps=400)
    obs, _ = reset_box(env, 3.0, 3.0, (1.5, 1.5, 0.0))
    ex = FrontierExplorer.from_env(env)
    for k in range(300):
        action, _ = ex.predict(obs, episode_start=np.array([k == 0]))
        obs, _, terminated, truncated, info = env.step(action)
        assert not truncated and not info["collision"]  # (the env may report success first: it steps on)
        if ex.done:
            break
    assert ex.done, "a 3 m box should be fully mapped"
    assert not info["collision"]
    poses = []
    for _ in range(15):
        action, _ = ex.predict(obs, episode_start=np.array([False]))
        assert action == pytest.approx([-1.0, 0.0])  # v = 0, w = 0
        obs, _, _, _, info = env.step(action)
        poses.append(info["robot_pose"])
    assert obs["velocity"] == pytest.approx([0.0, 0.0])
    assert np.allclose(poses[-5:], poses[-1])
    # a new episode starts afresh
    obs, _ = reset_box(env, 3.0, 3.0, (1.5, 1.5, 0.0))
    ex.predict(obs, episode_start=np.array([True]))
    assert not ex.done


def _two_door_room(spec):
    """The tri-state grid of the spec's frame: a free room x 0.5-5.5, y 0.5-3.5 walled, with 1 m
    openings in the middle of its left (B) and right (A) walls to small unknown pockets (all else
    is occupied, so no path leaves the room)."""
    H, W = spec["shape"]
    res, (x0, y0) = spec["resolution"], spec["origin"]
    xc, yc = x0 + (np.arange(W) + 0.5) * res, y0 + (np.arange(H) + 0.5) * res
    X, Y = np.meshgrid(xc, yc)
    tri = np.full((H, W), 1, dtype=np.int8)
    tri[(np.abs(Y - 2.0) < 0.5) & (((X > 5.4) & (X < 5.8)) | ((X > 0.2) & (X < 0.6)))] = -1
    tri[(X > 0.5) & (X < 5.5) & (Y > 0.5) & (Y < 3.5)] = 0
    wall = ((np.abs(X - 0.5) < res) | (np.abs(X - 5.5) < res)) & (Y > 0.45) & (Y < 3.55)
    wall |= ((np.abs(Y - 0.5) < res) | (np.abs(Y - 3.5) < res)) & (X > 0.45) & (X < 5.55)
    tri[wall & ~(np.abs(Y - 2.0) < 0.5)] = 1
    return tri, X, Y


def test_a_kept_goal_is_replanned_on_the_current_map_or_blacklisted_when_cut_off():
    ex = FrontierExplorer.from_env(wrapped(), hysteresis=1e6)  # always keep a goal whose frontier lives
    tri, X, Y = _two_door_room(ex.spec)
    ex.replan(tri, np.array([4.0, 2.0, 0.0]))
    a = ex.goal
    assert a.goal[0] > 5.0  # the right opening, the nearer one
    # the robot moves near the left opening (now the best frontier) and a pillar appears on the old path
    tri2 = tri.copy()
    pillar = (np.abs(X - 3.0) < 0.3) & (np.abs(Y - 2.0) < 0.6)
    tri2[pillar] = 1
    pose = np.array([1.5, 2.0, 0.0])
    assert ex.planner.plan(tri2, pose[:2]).goal[0] < 1.0  # the best is now the left opening
    ex.replan(tri2, pose)
    assert ex.goal is a  # kept (hysteresis) ...
    fresh, _ = ex.planner.path_to(tri2, pose[:2], a.cell)
    np.testing.assert_allclose(ex._path_xy, ex.planner.world_of(fresh.T).T)  # ... on a path planned now
    gap = np.hypot(ex._path_xy[:, None, 0] - X[pillar][None], ex._path_xy[:, None, 1] - Y[pillar][None]).min()
    assert gap > ex.planner.robot_radius
    # a wall across the room cuts the kept goal off while its frontier is still a frontier: blacklisted
    tri3 = tri2.copy()
    tri3[(np.abs(X - 4.5) < 0.05) & (Y > 0.5) & (Y < 3.5)] = 1
    ex.replan(tri3, pose)
    assert ex.goal.goal[0] < 1.0 and len(ex.blacklist) == 1
    assert np.hypot(*(ex.blacklist[0] - a.goal)) < 1e-9


def test_frontier_explorer_checks_its_arguments():
    env = wrapped()
    for kwargs in ({"replan_period": -1.0}, {"progress_timeout": math.nan}, {"hysteresis": True}):
        with pytest.raises(ValueError, match=next(iter(kwargs))):
            FrontierExplorer.from_env(env, **kwargs)


# POMDP ------------------------------------------------------------------------------------
def test_pomdp_explorer_runs_an_episode_and_records_decisions():
    env = apply_wrappers(gym.make("ExploreRooms-v0", layout="rooms", size=(6.0, 6.0), max_steps=400),
                         default_spec("pomdp")["env_wrappers"])
    policy = make_policy({"kind": "pomdp", "kwargs": {"seed": 3}}, env)
    assert isinstance(policy, PomdpExplorer) and policy.seed == 3
    record = run_episode(env, policy, TUNING_SEED + 1)
    assert policy.decision_times and all(t >= 0.0 for t in policy.decision_times)
    assert record["outcome"] in ("success", "timeout")
    assert record["coverage"] > 0.5 and record["decision_time_mean"] is not None
    for kwargs in ({"goal_timeout": 0.0}, {"goal_timeout": True}):
        with pytest.raises(ValueError, match="goal_timeout"):
            PomdpExplorer.from_env(env, **kwargs)


# random walk ------------------------------------------------------------------------------
def _hand_obs(env, ranges=None, valid=None):
    cfg = env.unwrapped.config
    n = cfg.n_sensors * cfg.n_beams
    return {"ranges": np.full(n, cfg.max_range, np.float32) if ranges is None else np.asarray(ranges, np.float32),
            "valid": np.zeros(n, np.int8) if valid is None else np.asarray(valid, np.int8),
            "odometry": np.array([3.0, 2.0, 0.0], np.float32), "velocity": np.zeros(2, np.float32),
            "map": np.zeros(env.map_spec["shape"], np.float32)}


def _front(env, beams, distance, blind=False):
    cfg = env.unwrapped.config
    obs = _hand_obs(env)
    for k in beams:  # sensor 0 is the front wedge (yaw 0)
        obs["ranges"][k] = 0.0 if blind else distance
        obs["valid"][k] = 0 if blind else 1
    assert cfg.mount_yaws[0] == 0.0
    return obs


def test_random_walk_turns_when_a_wall_is_close_ahead():
    env = wrapped()
    cfg = env.unwrapped.config
    centre = [cfg.n_beams // 2 - 1, cfg.n_beams // 2]
    ex = RandomWalkExplorer.from_env(env)
    assert ex.predict(_hand_obs(env), episode_start=np.array([True]))[0] == pytest.approx([1.0, 0.0])
    ex.predict(_hand_obs(env), episode_start=np.array([True]))
    assert ex.predict(_front(env, centre, 1.0), episode_start=np.array([False]))[0] == pytest.approx([1.0, 0.0])
    # the edge beam (28 deg off the axis) 0.7 m away passes 0.33 m beside the centre: outside the corridor
    assert ex.predict(_front(env, [0], 0.7), episode_start=np.array([False]))[0] == pytest.approx([1.0, 0.0])
    # a blind beam on the side wedge is not ahead
    side = _front(env, [cfg.n_beams + 5], 0.0, blind=True)
    assert ex.predict(side, episode_start=np.array([False]))[0] == pytest.approx([1.0, 0.0])
    for obs in (_front(env, centre, 0.6), _front(env, [cfg.n_beams // 2], 0.0, blind=True)):
        ex.predict(_hand_obs(env), episode_start=np.array([True]))
        assert ex.predict(obs, episode_start=np.array([False]))[0] == pytest.approx([-1.0, 1.0])
        # it goes on turning on the spot by 90 ... 270 deg, then drives again (clear view)
        turning = 1
        while ex.predict(_hand_obs(env), episode_start=np.array([False]))[0][0] < 0.0:
            turning += 1
            assert turning < 50
        step = cfg.w_max * cfg.dt
        assert 1 + math.ceil(0.5 * math.pi / step) - 1 <= turning <= 1 + math.ceil(1.5 * math.pi / step) + 1


def test_random_walk_is_deterministic_for_the_same_start_pose():
    def episode(ex, seed):
        env = wrapped(8.0, 6.0, coverage_goal=1.0, max_steps=150)
        obs, _ = env.reset(seed=seed, options={"walls": box(8.0, 6.0), "start": (2.0, 3.0, 0.4), "size": (8.0, 6.0)})
        return drive(env, ex, obs, 150)[0]

    env = wrapped(8.0, 6.0)
    a = episode(RandomWalkExplorer.from_env(env, seed=1), 0)
    ex = RandomWalkExplorer.from_env(env, seed=1)
    episode(ex, 5)  # an earlier episode in the same process does not change the next one
    b = episode(ex, 0)
    assert np.array_equal(a, b)
    assert (a[:, 0] < 0).any() and (a[:, 0] > 0).any()  # it both drove and turned
    c = episode(RandomWalkExplorer.from_env(env, seed=2), 0)
    assert not np.array_equal(a, c)
    with pytest.raises(ValueError, match="turn_distance"):
        RandomWalkExplorer.from_env(env, turn_distance=0.0)


# wiring ----------------------------------------------------------------------------------
def test_make_explorer_and_make_policy_by_kind():
    env = wrapped()
    classes = {"frontier": FrontierExplorer, "pomdp": PomdpExplorer, "random_walk": RandomWalkExplorer}
    assert set(EXPLORER_KINDS) == set(classes) and set(EXPLORER_KINDS) <= set(POLICY_KINDS)
    for kind, cls in classes.items():
        assert type(make_explorer(kind, env)) is cls
        assert type(make_policy({"kind": kind}, env)) is cls
        spec = default_spec(kind)
        assert spec["kind"] == kind
        assert [w["_target_"] for w in spec["env_wrappers"]] == ["navzoo.wrappers.ExplorationMap"]
    assert make_policy({"kind": "frontier", "kwargs": {"replan_period": 2.0}}, env).replan_period == 2.0
    assert "env_wrappers" not in default_spec("dwa")
    with pytest.raises(ValueError, match="unknown explorer kind 'spiral'"):
        make_explorer("spiral", env)
    with pytest.raises(ValueError, match="unknown agent kind"):
        make_policy({"kind": "spiral"}, env)
    built = apply_wrappers(gym.make("ExploreRooms-v0"), default_spec("random_walk")["env_wrappers"])
    assert isinstance(built, ExplorationMap)


def test_explore_suites():
    full, small = get_suite("explore_rooms"), get_suite("explore_rooms_small")
    assert full.env_id == small.env_id == "ExploreRooms-v0"
    assert full.episodes == 20 and small.episodes == 5
    names = ["rooms_10m", "rooms_15m", "office_20m"]
    assert [c.name for c in full.cells] == [c.name for c in small.cells] == names
    seeds = [full.seeds(i) for i in range(3)]
    flat = [s for block in seeds for s in block]
    assert len(set(flat)) == 60
    assert all(SUITE_SEED_BASE <= s < TUNING_SEED_BASE for s in flat)  # neither tuning nor training seeds
    assert all(s < TRAINING_EVAL_SEED_BASE for s in flat) and min(flat) >= 1_000_000
    assert all(b[-1] - b[0] < SUITE_CELL_SEEDS for b in seeds)
    assert [small.seeds(i) for i in range(3)] == [b[:5] for b in seeds]
    sizes = {"rooms_10m": ("rooms", (10.0, 10.0)), "rooms_15m": ("rooms", (15.0, 15.0)),
             "office_20m": ("office", (20.0, 10.0))}
    for cell in full.cells:
        cfg = gym.make(full.env_id, **cell.env_kwargs).unwrapped.config
        assert (cfg.layout, tuple(cfg.size)) == sizes[cell.name]
        assert cfg.max_steps >= 3000
