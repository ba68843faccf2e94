"""``make demo``: train the default experiment, evaluate it, print its leaderboard row.

1. ``navzoo train experiment=demo`` (TD3 on DynamicObstacleNav-v0 with 4 obstacles, a
   budget of a few minutes on 2 cores) into ``runs/demo/``;
2. evaluation on the reduced suite ``nav_paper_small`` (8 cells x 10 episodes, seeds
   disjoint from training), result in ``runs/demo/results/``;
3. the leaderboard row of the trained agent beside the DWA baseline's, and a GIF of one
   evaluation episode.

``--scripted`` runs the old quick demo instead: the gap-following go-to-goal controller
on the env's defaults, with success / collision counts, steps per second and a GIF.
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

__all__ = ["run_demo", "run_training_demo", "main"]


def _record(env, policy, seed: int, path: Path) -> Path:
    obs, _ = env.reset(seed=seed)
    frames, done, state = [env.render()], False, None
    while not done:
        action, state = policy.predict(obs, state=state, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        frames.append(env.render())
        done = terminated or truncated
    return save_gif(frames, path, fps=env.metadata["render_fps"])


def run_demo(episodes: int = 20, seed: int = 0, gif: str | Path = "runs/demo/nav2d_demo.gif",
             env_id: str = "DynamicObstacleNav-v0", progress: bool = True, **env_kwargs) -> dict:
    """The scripted demo; returns counts, steps per second and the GIF path."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes} must be >= 1")
    env = gym.make(env_id, render_mode="rgb_array", **env_kwargs)
    controller = GapFollowingGoToGoal.from_env(env)
    counts = {"success": 0, "collision": 0, "timeout": 0}
    steps, step_time = 0, 0.0
    for ep in tqdm(range(episodes), desc="demo episodes", disable=not progress):
        obs, info = env.reset(seed=seed + ep)
        done = False
        while not done:
            action, _ = controller.predict(obs)
            t0 = time.perf_counter()
            obs, _, terminated, truncated, info = env.step(action)
            step_time += time.perf_counter() - t0
            steps += 1
            done = terminated or truncated
        counts["success"] += info["is_success"]
        counts["collision"] += info["collision"]
        counts["timeout"] += info["timeout"]
    path = _record(env, controller, seed, Path(gif))
    env.close()
    return {**counts, "episodes": episodes, "steps": steps, "steps_per_s": steps / step_time, "gif": str(path)}


def run_training_demo(run_root: str | Path = "runs", overrides: list[str] | None = None, episodes: int | None = None,
                      workers: int = 2, progress: bool = True) -> dict:
    """Train ``experiment=demo``, evaluate on ``nav_paper_small`` beside DWA; returns rows and paths."""
    from hydra import compose, initialize_config_module

    from navzoo.zoo.evaluate import evaluate, spec_from_run
    from navzoo.zoo.policies import make_policy
    from navzoo.zoo.tables.suites import aggregate, markdown_row
    from navzoo.zoo.train import run_dir_for, run_training

    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        cfg = compose("train", overrides=["experiment=demo", f"run_root={run_root}", *(overrides or [])])
    t0 = time.perf_counter()
    run_training(cfg)
    train_s = time.perf_counter() - t0
    run_dir = run_dir_for(cfg)
    spec, env_kwargs, name, seed = spec_from_run(run_dir)
    out_dir = Path(run_root) / "demo" / "results"
    results = {
        name: evaluate("nav_paper_small", spec, name, seed, env_kwargs, episodes, workers, out_dir, progress)[0],
        "dwa": evaluate("nav_paper_small", {"kind": "dwa"}, "dwa", 0, {}, episodes, workers, out_dir, progress)[0],
    }
    rows = {k: markdown_row(k, aggregate([v], reps=1000)) for k, v in results.items()}
    env = gym.make("DynamicObstacleNav-v0", render_mode="rgb_array", **env_kwargs)
    gif = _record(env, make_policy(spec, env), 1_000_001, run_dir / "episode.gif")
    cells = list(results[name]["cells"])
    header = "| agent | seeds | " + " | ".join(cells) + " | overall |"
    return {"rows": rows, "header": header, "train_seconds": train_s, "run_dir": str(run_dir), "gif": str(gif),
            "results": str(out_dir)}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(prog="navzoo demo", description=__doc__.splitlines()[0])
    parser.add_argument("--scripted", action="store_true", help="scripted controller only (no training)")
    parser.add_argument("--episodes", type=int, default=None, help="episodes (scripted: 20; training: per cell)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--gif", default="runs/demo/nav2d_demo.gif")
    parser.add_argument("--run-root", default="runs")
    args, overrides = parser.parse_known_args(argv)
    if args.scripted:
        r = run_demo(args.episodes or 20, args.seed, args.gif)
        print(
            f"DynamicObstacleNav-v0 (defaults), gap-following go-to-goal controller, {r['episodes']} episodes:\n"
            f"  success {r['success']}  collision {r['collision']}  timeout {r['timeout']}\n"
            f"  env steps/s {r['steps_per_s']:.0f} (env.step only, {r['steps']} steps, rendering excluded)\n"
            f"  GIF of episode 1: {r['gif']}"
        )
        return r
    t0 = time.perf_counter()
    r = run_training_demo(args.run_root, overrides, args.episodes)
    print(f"\ntrained {r['run_dir']} in {r['train_seconds']:.0f} s; nav_paper_small success rate "
          f"(mean, 95% bootstrap CI over episodes):\n{r['header']}\n" + "\n".join(r["rows"].values())
          + f"\nresults in {r['results']}; GIF of an evaluation episode: {r['gif']}"
          f"\ndemo took {time.perf_counter() - t0:.0f} s")
    return r


if __name__ == "__main__":
    main()
