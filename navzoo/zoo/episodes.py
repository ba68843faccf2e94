"""Running seeded evaluation episodes (in parallel processes) and reducing them to metrics.

Per episode (``run_episode``): outcome (success / collision / out_of_bounds / flipped /
timeout, from the info flags every navzoo env reports), return, steps, time (s), path
length (m), the minimum over the episode of ``info["min_obstacle_dist"]`` (nav, m) and of
``info["min_depth"]`` (quad, m) where the env reports them (None otherwise), and jerk:
the RMS of the second difference of the executed linear speed divided by dt^2 (m/s^3),
with the angular counterpart (rad/s^3), where the env reports ``robot_velocity``; and
``hit``, what a collision hit, where the env names it (``info["hit"]``, QuadDepthAvoid). The
evaluation env gets the keywords of ``EVAL_KWARGS`` for its id (DynamicObstacleNav:
``oracle_info=True``, only to read the executed twist); the agent's observation is
unchanged. Under a SLAM pose wrapper (``navzoo.wrappers.SlamPose``: ``info["slam_position_error"]``
and the rest) a record also holds ``slam_pose_rmse`` (m), ``slam_heading_rmse`` (rad) and
``slam_ospa`` over the episode's steps, and ``slam_final_position_error`` (m) at its last step.
On ExploreRooms (an env whose info has ``coverage``) a record also holds ``EXPLORE_KEYS`` from the
last info (coverage, areas, time and path to 50 / 90 / 95 %, the coverage curve, map accuracy and
coverage) and the agent's decision time per step (mean and max of the ``predict`` wall time).

Per cell (``cell_metrics``): the rate of every outcome; mean time to goal and mean path
length over successful episodes (None without any); mean minimum obstacle distance, mean
minimum depth and mean jerk over all episodes (None where not reported); ``collision_hits``:
the fraction of episodes ending in a collision with each kind of obstacle named; with SLAM
records, the means of their ``slam_*`` values.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import time
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from navzoo.core.angles import wrap_angle

__all__ = ["run_episode", "run_episodes", "cell_metrics", "evaluate_cells", "episode_outcome", "OUTCOMES",
           "EVAL_KWARGS", "SLAM_KEYS", "EXPLORE_KEYS"]

#: episode outcomes, in the order the info flags are read (success wins over none: they exclude each other)
OUTCOMES = ("success", "collision", "out_of_bounds", "flipped", "timeout")
_FLAGS = {"success": "is_success", "collision": "collision", "out_of_bounds": "out_of_bounds",
          "flipped": "flipped", "timeout": "timeout"}

#: per-episode exploration figures, copied from the last info of an env that reports ``coverage``
#: (ExploreRooms; ``map_accuracy`` / ``map_coverage`` under ``ExplorationMap``), with the agent's
#: ``decision_time_mean`` / ``decision_time_max`` (wall seconds per ``predict`` call)
EXPLORE_KEYS = ("coverage", "explored_area", "explorable_area", "time_to", "path_to", "coverage_curve",
                "map_accuracy", "map_coverage")

#: per-episode SLAM figures, recorded when the env reports ``info["slam_position_error"]``
SLAM_KEYS = ("slam_pose_rmse", "slam_heading_rmse", "slam_ospa", "slam_final_position_error")

#: extra env keywords of evaluation episodes, per env id (privileged info for metrics only)
EVAL_KWARGS = {"DynamicObstacleNav-v0": {"oracle_info": True}}


def episode_outcome(info: dict) -> str:
    """The outcome (one of ``OUTCOMES``) of an episode from its last info."""
    for name in OUTCOMES:
        if info.get(_FLAGS[name], False):
            return name
    return "timeout"  # truncated by an outer time limit that sets no flag


def _min_of(value, current):
    if value is None:
        return current
    return float(value) if current is None else min(current, float(value))


def run_episode(env, policy, seed: int) -> dict[str, Any]:
    """One episode of ``policy`` on ``env`` reset with ``seed``; returns its raw record."""
    obs, info = env.reset(seed=seed)
    state, start = None, np.ones((1,), dtype=bool)
    ret, steps, twists, slam = 0.0, 0, [], []
    min_gap, min_depth = _min_of(info.get("min_obstacle_dist"), None), _min_of(info.get("min_depth"), None)
    done = False
    explore = "coverage" in info
    predict_times = []
    while not done:
        t0 = time.perf_counter() if explore else 0.0
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        if explore:
            predict_times.append(time.perf_counter() - t0)
        start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        steps += 1
        min_gap = _min_of(info.get("min_obstacle_dist"), min_gap)
        min_depth = _min_of(info.get("min_depth"), min_depth)
        if "robot_velocity" in info:
            twists.append(np.asarray(info["robot_velocity"], dtype=float))
        if "slam_position_error" in info:
            slam.append((float(info["slam_position_error"]), float(info["slam_heading_error"]),
                         float(info.get("slam_ospa", np.nan))))
        done = terminated or truncated
    jerk = angular_jerk = None
    if len(twists) >= 3:
        dt = env.unwrapped.config.dt
        second = np.diff(np.array(twists), n=2, axis=0) / dt**2
        jerk, angular_jerk = (float(v) for v in np.sqrt((second**2).mean(axis=0)))
    record = {
        "seed": int(seed), "outcome": episode_outcome(info), "return": ret, "steps": steps, "time": float(info["time"]),
        "path_length": float(info["path_length"]) if "path_length" in info else None,
        "min_obstacle_dist": min_gap, "min_depth": min_depth, "jerk": jerk, "angular_jerk": angular_jerk,
        "hit": info.get("hit") or None,
    }
    if explore:
        record.update({k: info.get(k) for k in EXPLORE_KEYS})
        record["decision_time_mean"] = float(np.mean(predict_times)) if predict_times else None
        record["decision_time_max"] = float(np.max(predict_times)) if predict_times else None
    if slam:
        pos, head, ospa = np.array(slam).T
        head = wrap_angle(head)
        record.update(slam_pose_rmse=float(np.sqrt(np.mean(pos**2))),
                      slam_heading_rmse=float(np.sqrt(np.mean(head**2))),
                      slam_ospa=_mean([o for o in ospa if np.isfinite(o)]), slam_final_position_error=float(pos[-1]))
    return record


def run_episodes(env_id: str, env_kwargs: dict, policy_spec: dict, seeds: list[int]) -> list[dict]:
    """Episodes of one cell in this process (the unit of work of ``evaluate_cells``)."""
    import torch

    import navzoo  # noqa: F401  (registers the envs in spawned workers)
    from navzoo.zoo.policies import make_policy

    torch.set_num_threads(1)  # one process per core: intra-op threads would only contend

    from navzoo.wrappers import apply_wrappers

    # the agent's perception modules (wrappers) travel with its spec; oracle_info only feeds the jerk metric
    env = apply_wrappers(gym.make(env_id, **{**env_kwargs, **EVAL_KWARGS.get(env_id, {})}),
                         policy_spec.get("env_wrappers"))
    policy = make_policy(policy_spec, env)
    records = [run_episode(env, policy, s) for s in seeds]
    env.close()
    return records


def _mean(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if len(values) else None


def cell_metrics(records: list[dict]) -> dict[str, Any]:
    """Aggregate metrics of a cell from its episode records."""
    if not records:
        raise ValueError("no episodes to aggregate")
    outcomes = np.array([r["outcome"] for r in records])
    ok = [r for r in records if r["outcome"] == "success"]
    return {
        "episodes": len(records),
        **{f"{name}_rate": float((outcomes == name).mean()) for name in OUTCOMES},
        "time_to_goal": _mean([r["time"] for r in ok]),
        "path_length": _mean([r["path_length"] for r in ok]),
        "min_obstacle_dist": _mean([r.get("min_obstacle_dist") for r in records]),
        "min_depth": _mean([r.get("min_depth") for r in records]),
        "jerk": _mean([r.get("jerk") for r in records]),
        "angular_jerk": _mean([r.get("angular_jerk") for r in records]),
        "return": _mean([r["return"] for r in records]),
        # collisions by what they hit, as fractions of all episodes (envs that name it: QuadDepthAvoid)
        "collision_hits": {k: float(np.mean([r.get("hit") == k for r in records]))
                           for k in sorted({r["hit"] for r in records if r.get("hit")})},
        # SLAM pose wrapper: means over the episodes of their pose / heading RMSE, OSPA and final position error
        **{k: _mean([r.get(k) for r in records]) for k in SLAM_KEYS if any(k in r for r in records)},
    }


def evaluate_cells(env_id: str, cells: list[tuple[str, dict, list[int]]], policy_spec: dict, workers: int = 2,
                   chunk: int = 25, progress: bool = True) -> dict[str, list[dict]]:
    """Episode records per cell name; work is split in chunks over ``workers`` spawned processes.

    ``cells`` holds (name, env_kwargs, seeds). ``workers=0`` runs in this process.
    """
    jobs = [(name, kwargs, seeds[i:i + chunk]) for name, kwargs, seeds in cells for i in range(0, len(seeds), chunk)]
    results: dict[str, list[dict]] = {name: [] for name, _, _ in cells}
    bar = tqdm(total=sum(len(s) for _, _, s in jobs), desc="evaluation episodes", disable=not progress)
    if workers == 0:
        for name, kwargs, seeds in jobs:
            results[name].extend(run_episodes(env_id, kwargs, policy_spec, seeds))
            bar.update(len(seeds))
    else:
        with cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
            futures = {pool.submit(run_episodes, env_id, kwargs, policy_spec, seeds): (name, len(seeds))
                       for name, kwargs, seeds in jobs}
            for fut in cf.as_completed(futures):
                name, n = futures[fut]
                results[name].extend(fut.result())
                bar.update(n)
    bar.close()
    for name in results:
        results[name].sort(key=lambda r: r["seed"])
    return results
