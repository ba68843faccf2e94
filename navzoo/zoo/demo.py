"""``make demo``: DynamicObstacleNav-v0 on its defaults driven by the scripted go-to-goal controller.

Runs ``--episodes`` episodes, prints success / collision / time-out counts and the
environment's steps per second, and writes a GIF of the first episode.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium as gym
from tqdm import tqdm

import navzoo  # noqa: F401  (registers the envs)
from navzoo.agents.classical import GapFollowingGoToGoal
from navzoo.envs.video import save_gif

__all__ = ["run_demo", "main"]


def run_demo(episodes: int = 20, seed: int = 0, gif: str | Path = "runs/demo/nav2d_demo.gif",
             env_id: str = "DynamicObstacleNav-v0", progress: bool = True, **env_kwargs) -> dict:
    """Run the demo; returns counts, steps per second and the GIF path."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes} must be >= 1")
    env = gym.make(env_id, render_mode="rgb_array", **env_kwargs)
    controller = GapFollowingGoToGoal.from_env(env)
    counts = {"success": 0, "collision": 0, "timeout": 0}
    frames, steps, step_time = [], 0, 0.0
    for ep in tqdm(range(episodes), desc="demo episodes", disable=not progress):
        obs, info = env.reset(seed=seed + ep)
        if ep == 0:
            frames.append(env.render())
        done = False
        while not done:
            action, _ = controller.predict(obs)
            t0 = time.perf_counter()
            obs, _, terminated, truncated, info = env.step(action)
            step_time += time.perf_counter() - t0
            steps += 1
            done = terminated or truncated
            if ep == 0:
                frames.append(env.render())
        counts["success"] += info["is_success"]
        counts["collision"] += info["collision"]
        counts["timeout"] += info["timeout"]
    env.close()
    path = save_gif(frames, gif, fps=env.metadata["render_fps"])
    return {**counts, "episodes": episodes, "steps": steps, "steps_per_s": steps / step_time, "gif": str(path)}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--gif", default="runs/demo/nav2d_demo.gif")
    args = parser.parse_args(argv)
    r = run_demo(args.episodes, args.seed, args.gif)
    print(
        f"DynamicObstacleNav-v0 (defaults), gap-following go-to-goal controller, {r['episodes']} episodes:\n"
        f"  success {r['success']}  collision {r['collision']}  timeout {r['timeout']}\n"
        f"  env steps/s {r['steps_per_s']:.0f} (env.step only, {r['steps']} steps, rendering excluded)\n"
        f"  GIF of episode 1: {r['gif']}"
    )
    return r


if __name__ == "__main__":
    main()
