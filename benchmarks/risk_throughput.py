"""Throughput of the risk-perception stack (median of ``--runs`` runs).

* tracker: ``LaserObstacleTracker.step`` on scans recorded from DynamicObstacleNav-v0
  with its defaults (8 obstacles), scans per second;
* single env with ``CollisionProbability`` + ``Passability`` in laser mode (the tracker runs
  once per step, shared) and in oracle mode, random actions, env steps per second;
* the batched oracle wrappers on the native vector env with 64 worlds, env-steps per second.

Targets (issue 4): tracker >= 2,000 scans/s, laser-mode wrapped env >= 1,000 steps/s.

    python benchmarks/risk_throughput.py       # writes results/performance/risk_throughput.json and .md
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import navzoo  # noqa: F401
from navzoo.estimators.tracking import LaserObstacleTracker
from navzoo.wrappers import CollisionProbability, CollisionProbabilityVector, Passability, PassabilityVector

ROOT = Path(__file__).resolve().parents[1]
ID = "DynamicObstacleNav-v0"


def record_scans(n: int):
    env = gym.make(ID)
    env.reset(seed=0)
    e = env.unwrapped.engine
    scans, poses = [], []
    rng = np.random.default_rng(0)
    for _ in range(n):
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        scans.append(e.ranges[0].copy())
        poses.append(np.array([*e.robot_pos[0], e.robot_theta[0]]))
        if term or trunc:
            env.reset()
    return env, scans, poses


def time_tracker(n: int) -> float:
    env, scans, poses = record_scans(n)
    e = env.unwrapped.engine
    tracker = LaserObstacleTracker(e.offsets, e.cfg.laser_range, e.cfg.dt)
    t0 = time.perf_counter()
    for r, p in zip(scans, poses):
        tracker.step(r, p)
    return n / (time.perf_counter() - t0)


def time_env(env, n: int) -> float:
    acts = np.random.default_rng(1).uniform(-1, 1, (n, *env.action_space.shape)).astype(np.float32)
    env.reset(seed=0)
    for a in acts[:50]:
        env.step(a)
    t0 = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if np.ndim(term) == 0 and (term or trunc):
            env.reset()
    batch = acts.shape[1] if acts.ndim == 3 else 1
    return n * batch / (time.perf_counter() - t0)


def wrapped(mode: str):
    return Passability(CollisionProbability(gym.make(ID), mode=mode), mode=mode)


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--out", default=str(ROOT / "results" / "performance" / "risk_throughput.json"))
    args = p.parse_args(argv)
    venv = gym.make_vec(ID, num_envs=64, vectorization_mode="vector_entry_point")
    venv = PassabilityVector(CollisionProbabilityVector(venv, mode="oracle"), mode="oracle")
    cases = {
        "tracker (scans/s)": lambda: time_tracker(args.steps),
        "env + CP + passability, laser mode (steps/s)": lambda: time_env(wrapped("laser"), args.steps),
        "env + CP + passability, oracle mode (steps/s)": lambda: time_env(wrapped("oracle"), args.steps),
        "bare env, defaults (steps/s)": lambda: time_env(gym.make(ID), args.steps),
        "vector env 64 + batched oracle wrappers (env-steps/s)": lambda: time_env(venv, max(args.steps // 20, 50)),
    }
    results = {}
    for name, fn in cases.items():
        rates = [fn() for _ in range(args.runs)]
        results[name] = {"median": statistics.median(rates), "runs": rates}
    table = "\n".join(["| case | median | min | max |", "|---|---:|---:|---:|"] + [
        f"| {k} | {v['median']:,.0f} | {min(v['runs']):,.0f} | {max(v['runs']):,.0f} |" for k, v in results.items()])
    print(table)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"results": results, "table": table, "runs": args.runs, "steps": args.steps,
                               "load_average": os.getloadavg()}, indent=2))
    load = os.getloadavg()
    header = f"# Risk-perception throughput\n\n`python benchmarks/risk_throughput.py`, load average {load[0]:.2f}"
    out.with_suffix(".md").write_text(f"{header}\n\n{table}\n")
    return results


if __name__ == "__main__":
    main()
