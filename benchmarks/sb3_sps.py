"""SB3 TD3 training throughput on the native vector env vs a single env.

Runs ``navzoo train experiment=nav_td3`` with ``env.n_envs`` = 1 and 8 for the same budget
of environment steps (``--steps``, default 10,000) in fresh run folders under a temporary
directory, and reads the last ``charts/SPS`` value each run logged to TensorBoard
(environment steps per wall-clock second, gradient updates included). TD3 trains with
``train_freq=1`` and ``gradient_steps=2`` per vector step in both runs, so the batched run
performs 8x fewer updates per environment step: the figure is the throughput a user gets
from ``env.n_envs``, not an algorithm-neutral comparison.

    python benchmarks/sb3_sps.py            # writes results/performance/sb3_sps.json and .md
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def last_sps(run_dir: Path) -> float:
    """The last ``charts/SPS`` scalar of a run folder's TensorBoard events."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = sorted((run_dir / "tb").rglob("events.out.tfevents*"))
    if not events:
        raise RuntimeError(f"no TensorBoard events in {run_dir}")
    acc = EventAccumulator(str(events[-1].parent))
    acc.Reload()
    return float(acc.Scalars("charts/SPS")[-1].value)


def train(n_envs: int, steps: int, root: Path) -> float:
    cmd = [sys.executable, "-m", "navzoo.zoo.cli", "train", "experiment=nav_td3", f"env.n_envs={n_envs}",
           f"agent.total_timesteps={steps}", "agent.model.learning_starts=1000", "callbacks.eval_freq=1000000",
           "callbacks.final_eval_episodes=1", "callbacks.progress_bar=false", f"run_root={root}", f"seed={n_envs}"]
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
    return last_sps(root / "nav_td3" / str(n_envs))


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=10_000)
    p.add_argument("--sizes", default="1,8")
    p.add_argument("--out", default=str(ROOT / "results" / "performance" / "sb3_sps.json"))
    args = p.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        sps = {n: train(n, args.steps, Path(tmp)) for n in sizes}
    rows = ["| n_envs | TD3 training SPS (env steps/s) |", "|---:|---:|"]
    rows += [f"| {n} | {v:,.0f} |" for n, v in sps.items()]
    table = "\n".join(rows)
    print(table)
    result = {"steps": args.steps, "sps": {str(n): v for n, v in sps.items()}, "table": table,
              "command": "python benchmarks/sb3_sps.py " + " ".join(argv or [])}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    out.with_suffix(".md").write_text(f"# SB3 TD3 training throughput\n\n`{result['command']}`\n\n{table}\n")
    return result


if __name__ == "__main__":
    main()
