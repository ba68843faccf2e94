"""Accuracy of the laser obstacle tracker on DynamicObstacleNav-v0's own noisy scans.

    python experiments/nav_risk/tracker_accuracy.py                 # 3 episodes x 500 steps at 0.3 and 1.5 m/s
    python experiments/nav_risk/tracker_accuracy.py --obstacle-speed 0.9

The env is stepped with random actions (seeded) and, after every step, each confirmed track
of ``CollisionProbability(mode="laser")``'s tracker is compared with the true obstacles:

* a track is **true** when its position lies within ``--radius`` (0.3 m) of a true obstacle
  centre, else **false** (wall fragments cut short by an occluding obstacle, merged
  clusters): the false-track share;
* for true tracks, the position error and the velocity error against that obstacle;
* the share of true obstacles within laser range that have a true track (recall).

The table goes to stdout and ``experiments/nav_risk/results/tracker_accuracy.md`` (or ``--out``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import navzoo  # noqa: F401
from navzoo.core.atomic import atomic_write_text
from navzoo.wrappers import CollisionProbability

ROOT = Path(__file__).resolve().parent


def measure(episodes: int = 3, steps: int = 500, radius: float = 0.3, seed: int = 0, progress: bool = True,
            **env_kwargs) -> dict:
    """Pooled counts and errors over ``episodes`` runs of ``steps`` random-action steps."""
    if episodes < 1 or steps < 1 or radius <= 0:
        raise ValueError(f"episodes={episodes} and steps={steps} must be >= 1 and radius={radius} > 0")
    tracks = false = seen = found = 0
    pos_err, vel_err = [], []
    for ep in tqdm(range(episodes), desc="episodes", disable=not progress):
        env = CollisionProbability(gym.make("DynamicObstacleNav-v0", **env_kwargs), mode="laser")
        env.reset(seed=seed + ep)
        engine, tracker = env.unwrapped.engine, env.perception.trackers[0].tracker
        rng = np.random.default_rng(seed + ep)
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
            if terminated or truncated:
                env.reset()
                continue
            confirmed = tracker.confirmed()
            true_pos, true_vel = engine.obstacle_pos[0], engine.obstacle_vel[0]
            gap = np.linalg.norm(true_pos - engine.robot_pos[0], axis=1) - engine.obstacle_radius[0]
            in_range = gap <= engine.cfg.laser_range
            seen += int(in_range.sum())
            if not len(confirmed.ids) or not len(true_pos):
                tracks += len(confirmed.ids)
                false += len(confirmed.ids)
                continue
            dist = np.linalg.norm(confirmed.positions[:, None] - true_pos[None], axis=-1)  # (T, M)
            nearest = dist.argmin(1)
            ok = dist[np.arange(len(nearest)), nearest] <= radius
            tracks += len(ok)
            false += int((~ok).sum())
            pos_err.extend(dist[np.arange(len(nearest)), nearest][ok])
            vel_err.extend(np.linalg.norm(confirmed.velocities[ok] - true_vel[nearest[ok]], axis=1))
            found += int((in_range & (dist <= radius).any(0)).sum())
    return {"tracks": tracks, "false_share": false / max(tracks, 1), "recall": found / max(seen, 1),
            "position_error_median": float(np.median(pos_err)) if pos_err else None,
            "velocity_error_median": float(np.median(vel_err)) if vel_err else None,
            "velocity_error_p90": float(np.quantile(vel_err, 0.9)) if vel_err else None}


def markdown(results: dict[float, dict], args: argparse.Namespace) -> str:
    def fmt(v, pattern):
        return "-" if v is None else pattern.format(v)

    speeds = list(results)
    rows = [("confirmed track-steps", lambda m: f"{m['tracks']:,}"),
            (f"false tracks (no obstacle within {args.radius} m)", lambda m: f"{m['false_share']:.1%}"),
            ("obstacles in laser range with a true track (recall)", lambda m: f"{m['recall']:.1%}"),
            ("position error of true tracks, median (m)", lambda m: fmt(m["position_error_median"], "{:.3f}")),
            ("velocity error of true tracks, median / 90th percentile (m/s)",
             lambda m: f"{fmt(m['velocity_error_median'], '{:.3f}')} / {fmt(m['velocity_error_p90'], '{:.3f}')}")]
    return "\n".join([
        "# Laser tracker accuracy", "",
        f"`python experiments/nav_risk/tracker_accuracy.py --episodes {args.episodes} --steps {args.steps} "
        "--obstacle-speed "
        f"{' '.join(str(v) for v in speeds)}` (DynamicObstacleNav-v0 defaults otherwise, random actions; a track "
        f"within {args.radius} m of a true obstacle centre counts as true)", "",
        "| measure | " + " | ".join(f"obstacles at {v} m/s" for v in speeds) + " |",
        "|---|" + "---:|" * len(speeds)]
        + [f"| {label} | " + " | ".join(cell(results[v]) for v in speeds) + " |" for label, cell in rows] + [""])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--radius", type=float, default=0.3)
    p.add_argument("--obstacle-speed", type=float, nargs="+", default=[0.3, 1.5])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=ROOT / "results" / "tracker_accuracy.md")
    args = p.parse_args(argv)
    results = {v: measure(args.episodes, args.steps, args.radius, args.seed, obstacle_speed=v)
               for v in args.obstacle_speed}
    text = markdown(results, args)
    atomic_write_text(args.out, text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
