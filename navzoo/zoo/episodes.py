"""Running seeded evaluation episodes (in parallel processes) and reducing them to metrics.

Per episode (``run_episode``): outcome (success / collision / timeout), return, steps,
time (s), path length (m), minimum obstacle distance over the episode (m) and jerk: the
RMS of the second difference of the executed linear speed divided by dt^2 (m/s^3), with
the angular counterpart (rad/s^3). The env runs with ``oracle_info=True`` only to read the
executed twist for the jerk; the agent's observation is unchanged.

Per cell (``cell_metrics``): success, collision and timeout rates; mean time to goal and
mean path length over successful episodes (None without any); mean minimum obstacle
distance and mean jerk over all episodes.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

__all__ = ["run_episode", "run_episodes", "cell_metrics", "evaluate_cells"]


def run_episode(env, policy, seed: int) -> dict[str, Any]:
    """One episode of ``policy`` on ``env`` reset with ``seed``; returns its raw record."""
    obs, info = env.reset(seed=seed)
    state, start = None, np.ones((1,), dtype=bool)
    ret, steps, min_gap, twists = 0.0, 0, float(info["min_obstacle_dist"]), []
    done = False
    while not done:
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        steps += 1
        min_gap = min(min_gap, float(info["min_obstacle_dist"]))
        if "robot_velocity" in info:
            twists.append(np.asarray(info["robot_velocity"], dtype=float))
        done = terminated or truncated
    dt = env.unwrapped.config.dt
    jerk = angular_jerk = 0.0
    if len(twists) >= 3:
        second = np.diff(np.array(twists), n=2, axis=0) / dt**2
        jerk, angular_jerk = np.sqrt((second**2).mean(axis=0))
    outcome = "success" if info["is_success"] else "collision" if info["collision"] else "timeout"
    return {
        "seed": int(seed), "outcome": outcome, "return": ret, "steps": steps, "time": float(info["time"]),
        "path_length": float(info["path_length"]), "min_obstacle_dist": min_gap,
        "jerk": float(jerk), "angular_jerk": float(angular_jerk),
    }


def run_episodes(env_id: str, env_kwargs: dict, policy_spec: dict, seeds: list[int]) -> list[dict]:
    """Episodes of one cell in this process (the unit of work of ``evaluate_cells``)."""
    import torch

    import navzoo  # noqa: F401  (registers the envs in spawned workers)
    from navzoo.zoo.policies import make_policy

    torch.set_num_threads(1)  # one process per core: intra-op threads would only contend

    from navzoo.wrappers import apply_wrappers

    # the agent's perception modules (wrappers) travel with its spec; oracle_info only feeds the jerk metric
    env = apply_wrappers(gym.make(env_id, **{**env_kwargs, "oracle_info": True}), policy_spec.get("env_wrappers"))
    policy = make_policy(policy_spec, env)
    records = [run_episode(env, policy, s) for s in seeds]
    env.close()
    return records


def _mean(values) -> float | None:
    return float(np.mean(values)) if len(values) else None


def cell_metrics(records: list[dict]) -> dict[str, Any]:
    """Aggregate metrics of a cell from its episode records."""
    if not records:
        raise ValueError("no episodes to aggregate")
    outcomes = np.array([r["outcome"] for r in records])
    ok = [r for r in records if r["outcome"] == "success"]
    return {
        "episodes": len(records),
        "success_rate": float((outcomes == "success").mean()),
        "collision_rate": float((outcomes == "collision").mean()),
        "timeout_rate": float((outcomes == "timeout").mean()),
        "time_to_goal": _mean([r["time"] for r in ok]),
        "path_length": _mean([r["path_length"] for r in ok]),
        "min_obstacle_dist": _mean([r["min_obstacle_dist"] for r in records]),
        "jerk": _mean([r["jerk"] for r in records]),
        "angular_jerk": _mean([r["angular_jerk"] for r in records]),
        "return": _mean([r["return"] for r in records]),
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
