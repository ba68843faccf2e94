"""DynamicObstacleNav-v0's seeded behaviour is pinned: its worlds, trajectories and frames.

Gymnasium's rule is that an env id names one behaviour: the same seed and actions give the same
episode in every release, and a change that alters them bumps the version (v0 -> v1). The other
nav2d tests check invariants (spawn clearances, wall containment, reward terms, frame contents);
this one checks the exact values, so that a change to the seeded randomness layout, an obstacle
model's constants or a drawing detail that keeps every invariant still fails here.

The golden file ``golden/nav2d_golden.npz`` was written by the code of the env's current version:

    .venv/bin/python -m tests.envs.test_nav2d_golden    # rewrite it (only together with a version bump)

For each case below: the world right after ``reset(seed)`` (robot, goal, obstacles, boxes, poles),
then, for every step of a fixed random action sequence (episodes restart on termination), the
observation, reward, termination flags, robot pose, obstacle positions and velocities; and a
rendered frame (128 px) after the reset and after the last step.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"
GOLDEN = Path(__file__).with_name("golden") / "nav2d_golden.npz"
STEPS = 120
# fast obstacles in a small arena: they meet the walls, boxes and each other within STEPS
CASES = {
    "linear": dict(arena_size=6.0, num_obstacles=6, obstacle_speed=1.5, min_goal_distance=3.0),
    "linear_jitter_boxes": dict(arena_size=8.0, num_obstacles=5, obstacle_speed=1.0, obstacle_speed_jitter=0.5,
                                num_static_boxes=3, num_poles=2, min_goal_distance=3.0),
    "random_waypoint": dict(arena_size=6.0, num_obstacles=6, obstacle_motion="random_waypoint",
                            obstacle_speed=1.2, heading_change_interval=0.5, num_static_boxes=1,
                            min_goal_distance=3.0),
    "social_force": dict(arena_size=7.0, num_obstacles=8, obstacle_motion="social_force", obstacle_speed=1.2,
                         num_static_boxes=2, num_poles=3, min_goal_distance=3.0),
    "static_reverse": dict(arena_size=8.0, num_obstacles=4, obstacle_motion="static", num_static_boxes=4,
                           v_min=-0.3, num_poles=4, min_goal_distance=3.0, max_steps=50),
    # driven by SEEKERS' controller instead of random actions: goals are reached
    "seek_goal": dict(arena_size=8.0, num_obstacles=2, obstacle_speed=0.2, min_goal_distance=3.0, v_max=1.0),
    "dict_numpy": dict(arena_size=6.0, num_obstacles=5, obstacle_speed=0.8, observation_type="dict",
                       backend="numpy", num_sectors=12, min_goal_distance=3.0),
}
SEEDS = (0, 7)
SEEKERS = ("seek_goal",)
WORLD = ("robot_pos", "robot_theta", "goal", "obstacle_pos", "obstacle_vel", "obstacle_radius",
         "obstacle_speed", "boxes", "poles")


def flat(obs) -> np.ndarray:
    if isinstance(obs, dict):
        return np.concatenate([np.asarray(obs[k], dtype=np.float64).ravel() for k in sorted(obs)])
    return np.asarray(obs, dtype=np.float64).ravel()


def seek(e) -> np.ndarray:
    """Full speed ahead, turning towards the goal (a proportional heading controller)."""
    d = e.goal[0] - e.robot_pos[0]
    err = (np.arctan2(d[1], d[0]) - e.robot_theta[0] + np.pi) % (2 * np.pi) - np.pi
    return np.array([1.0 if abs(err) < 0.6 else -1.0, np.clip(2.0 * err, -1.0, 1.0)], dtype=np.float32)


def record(case: str, seed: int) -> dict[str, np.ndarray]:
    """Everything the golden file holds for one case and seed."""
    env = gym.make(ID, render_mode="rgb_array", render_size=128, **CASES[case])
    e = env.unwrapped.engine
    obs, _ = env.reset(seed=seed)
    out = {f"reset_{k}": np.array(getattr(e, k)[0], dtype=np.float64) for k in WORLD}
    out["frame_reset"] = env.render()
    rows = {k: [] for k in ("obs", "reward", "flags", "pose", "obstacle_pos", "obstacle_vel")}
    for a in random_actions(STEPS, seed=seed + 100):
        if case in SEEKERS:
            a = seek(e)
        obs, reward, terminated, truncated, info = env.step(a)
        rows["obs"].append(flat(obs).astype(np.float32))
        rows["reward"].append(reward)
        rows["flags"].append([terminated, truncated, info.get("collision", False), info.get("is_success", False)])
        rows["pose"].append([*e.robot_pos[0], e.robot_theta[0], e.v[0], e.w[0]])
        rows["obstacle_pos"].append(e.obstacle_pos[0].copy())
        rows["obstacle_vel"].append(e.obstacle_vel[0].copy())
        if terminated or truncated:
            env.reset()
    out["frame_last"] = env.render()
    env.close()
    out.update({k: np.asarray(v, dtype={"flags": bool, "obs": np.float32}.get(k, np.float64)) for k, v in rows.items()})
    return {f"{case}/{seed}/{k}": v for k, v in out.items()}


def golden() -> dict[str, np.ndarray]:
    if not GOLDEN.exists():
        pytest.fail(f"{GOLDEN.name} is missing: run `python -m tests.envs.test_nav2d_golden` on the released code")
    with np.load(GOLDEN) as data:
        return dict(data)


def test_the_golden_file_covers_every_case_and_episodes_end_in_each():
    data = golden()
    for case in CASES:
        for seed in SEEDS:
            flags = data[f"{case}/{seed}/flags"]
            assert flags.shape == (STEPS, 4)
    # the cases exercise what they are meant to: collisions and goals happen, obstacles move
    all_flags = np.concatenate([data[f"{c}/{s}/flags"] for c in CASES for s in SEEDS])
    assert all_flags[:, 0].sum() >= 4 and all_flags[:, 1].any() and all_flags[:, 2].any() and all_flags[:, 3].any()
    moved = data["social_force/0/obstacle_pos"][-1] - data["social_force/0/reset_obstacle_pos"]
    assert np.abs(moved).max() > 0.5


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("case", list(CASES))
def test_a_seeded_episode_reproduces_the_pinned_worlds_trajectory_and_frames(case, seed):
    data, now = golden(), record(case, seed)
    assert sorted(now) == sorted(k for k in data if k.startswith(f"{case}/{seed}/"))
    for key, value in now.items():
        expected = data[key]
        assert value.shape == expected.shape, f"{key}: shape {value.shape} != pinned {expected.shape}"
        if key.endswith(("frame_reset", "frame_last")):
            differ = np.any(value != expected, axis=-1)
            assert not differ.any(), f"{key}: {int(differ.sum())} pixels differ from the pinned frame"
        elif value.dtype == bool:
            np.testing.assert_array_equal(value, expected, err_msg=key)
        else:
            np.testing.assert_allclose(value, expected, rtol=0, atol=1e-6, err_msg=key)


def write() -> None:
    out = {}
    for case in CASES:
        for seed in SEEDS:
            out.update(record(case, seed))
    GOLDEN.parent.mkdir(exist_ok=True)
    np.savez_compressed(GOLDEN, **out)
    print(f"wrote {GOLDEN.name}: {len(out)} arrays, {GOLDEN.stat().st_size / 1024:.0f} KiB")


if __name__ == "__main__":
    sys.exit(write())
