"""Does our GRU-A3C learn? Pendulum-v1 (a standard continuous-control check).

Trains ``GRUA3C("Pendulum-v1")`` with ``--workers`` processes for ``--episodes``
episodes (200 steps each) and evaluates the deterministic policy on 20 episodes with
seeds 1,000,000+ (never used in training) before and after. A random policy scores about
-1,200 to -1,400; ``--target`` (default -400) is the return the slow test requires.
Writes ``experiments/quad/results/a3c_pendulum.json``/``.md``.

    python experiments/quad/a3c_pendulum.py                     # defaults below
    python experiments/quad/a3c_pendulum.py --episodes 500 --lr 1e-3
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from navzoo.core.atomic import atomic_write_text

DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "a3c_pendulum.json"


def run(episodes: int, workers: int, lr: float, n_steps: int, seed: int, recurrent: bool,
        reward_scale: float) -> dict:
    import gymnasium as gym

    from navzoo.agents.a3c import GRUA3C
    from navzoo.agents.a3c.worker import evaluate_policy

    agent = GRUA3C("Pendulum-v1", n_workers=workers, learning_rate=lr, n_steps=n_steps, seed=seed,
                   recurrent=recurrent, hidden_size=64, entropy_coef=0.0, init_log_std=0.0,
                   reward_scale=reward_scale)
    env = gym.make("Pendulum-v1")
    before = evaluate_policy(agent.model, env, 20, 1_000_000)
    t0 = time.perf_counter()
    agent.learn(total_episodes=episodes, progress_bar=True)
    seconds = time.perf_counter() - t0
    after = evaluate_policy(agent.model, env, 20, 1_000_000)
    return {"episodes": agent.num_episodes, "steps": agent.num_timesteps, "seconds": seconds,
            "return_before": before["return"], "return_after": after["return"], "workers": workers, "lr": lr,
            "n_steps": n_steps, "seed": seed, "recurrent": recurrent, "reward_scale": reward_scale}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--n-steps", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--dense", action="store_true", help="A3C (dense core) instead of the GRU")
    p.add_argument("--reward-scale", type=float, default=0.1)
    p.add_argument("--target", type=float, default=-400.0)
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = p.parse_args(argv)
    result = run(args.episodes, args.workers, args.lr, args.n_steps, args.seed, not args.dense, args.reward_scale)
    result["target"], result["reached"] = args.target, result["return_after"] >= args.target
    result["command"] = "python experiments/quad/a3c_pendulum.py " + " ".join(argv or [])
    result["cpu_count"], result["load_average"] = os.cpu_count(), os.getloadavg()
    line = (f"GRU-A3C on Pendulum-v1: {result['episodes']} episodes ({result['steps']} steps, {result['workers']} "
            f"workers, {result['seconds']:.0f} s): deterministic return {result['return_before']:.0f} -> "
            f"{result['return_after']:.0f} (target {args.target:.0f}: {'reached' if result['reached'] else 'missed'})")
    print(line)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out, json.dumps(result, indent=2) + "\n")
    atomic_write_text(args.out.with_suffix(".md"),
                      f"# GRU-A3C on Pendulum-v1\n\n`{result['command'].strip()}`\n\n{line}\n")
    return result


if __name__ == "__main__":
    main()
