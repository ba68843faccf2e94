"""What a GRU-A3C model's mover heads learned: their errors against the best constant.

    python experiments/quad/quad_mover_probe.py --runs runs/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred/1
    python experiments/quad/quad_mover_probe.py --runs R1 R2 --episodes 10 --out /tmp/probe.md

Each run (a ``navzoo train`` folder of a model built with ``mover_prediction`` > 0) flies
``--episodes`` deterministic episodes on ``--level`` (4) with reset seeds from 7,800,000,
disjoint from the training seeds, the milestone evaluator's 5,000,000+ and the failure
table's 7,000,000+. At every step the head predicts, from the core's output and the action
taken, the next step's ``info["movers"]`` rows (x, y, vx, vy of each mover in the yaw frame,
positions / 10 m, velocities / 1 m/s), exactly as in training (``model.mover_loss``). The
table gives, per entry, the mean squared error over the movers in range and the error of
the best constant prediction on the same samples (the entry's mean over them, i.e. its
variance). An entry whose error is not below the constant's has not been learned: the
probe that showed ``_mpred``'s head reads where movers are but not where they go. A model
with a ``mover_columns`` head gets a second table: its error on the next image's
``info["mover_columns"]`` (summed over the strips), over all steps and over the steps with a
mover in view, against the best constant's on the same steps.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from tqdm import tqdm

import navzoo  # noqa: F401
from navzoo.agents.a3c.model import to_tensor
from navzoo.agents.a3c.worker import scale_action
from navzoo.core.atomic import atomic_write_text
from navzoo.zoo.evaluate import spec_from_run
from navzoo.zoo.policies import make_policy

ROOT = Path(__file__).resolve().parent
SEED_BASE = 7_800_000
ENTRIES = ("x", "y", "vx", "vy")


def probe(run: str | Path, episodes: int, level: int = 4, seed_base: int = SEED_BASE, progress: bool = True) -> dict:
    """Pairs (prediction, target) over the episodes: ``{"predicted": (N, 4), "target": (N, 4),
    "steps": int}`` for every in-range mover slot of a ``mover_prediction`` head (N = 0
    without one) and, for a ``mover_columns`` head, ``"columns_predicted"`` and
    ``"columns_target"`` (steps, strips)."""
    spec, env_kwargs, _, _ = spec_from_run(run)
    env = gym.make("QuadDepthAvoid-v0", **{**env_kwargs, "level": level})
    agent = make_policy(spec, env)
    model = getattr(agent, "model", None)
    k, c = getattr(model, "mover_prediction", 0), getattr(model, "mover_columns", 0)
    if not (k or c):
        env.close()
        raise ValueError(f"run {run} has no mover head (mover_prediction=0, mover_columns=0): nothing to probe")
    cfg = env.unwrapped.config
    if cfg.info_movers < k or (c and cfg.info_mover_columns != c):  # trained without the targets: add them
        env.close()
        env = gym.make("QuadDepthAvoid-v0", **{**env_kwargs, "level": level, "info_movers": max(k, cfg.info_movers),
                                              "info_mover_columns": c})
    predicted, target, columns_predicted, columns_target, steps = [], [], [], [], 0
    for i in tqdm(range(episodes), desc=f"{run}", disable=not progress):
        obs, _ = env.reset(seed=seed_base + i)
        hidden, done = model.initial_state(1), False
        while not done:
            image, vector = to_tensor(model.layout, obs, batched=False)
            with torch.no_grad():
                a, b, _, hidden, features = model.forward_features(image, vector, hidden)
                action = model.deterministic_action(a, b)
                taken = action.clamp(-1.0, 1.0)
                guess = model.predict_movers(features, taken).view(k, 4).numpy() if k else None
                strips = model.predict_mover_columns(features, taken)[0].numpy() if c else None
            obs, _, terminated, truncated, info = env.step(scale_action(env.action_space, action[0]))
            if k:
                rows = np.asarray(info["movers"])[:k]
                seen = rows[:, 0] > 0.5
                predicted.append(guess[seen])
                target.append(rows[seen, 1:])
            if c:
                columns_predicted.append(strips)
                columns_target.append(np.asarray(info["mover_columns"]))
            steps += 1
            done = terminated or truncated
    env.close()
    out = {"predicted": np.concatenate(predicted).reshape(-1, 4) if predicted else np.zeros((0, 4)),
           "target": np.concatenate(target).reshape(-1, 4) if target else np.zeros((0, 4)), "steps": steps}
    if c:
        out["columns_predicted"], out["columns_target"] = np.array(columns_predicted), np.array(columns_target)
    return out


def column_errors(pairs: dict) -> dict:
    """The mover-column head's squared error per step (summed over the strips) and the best
    constant's (each strip's mean), over all steps (``all``) and over the steps with a mover
    in view (``in_view``): ``{"all": (head, constant), "in_view": (head, constant), "in_view_steps": n}``."""
    p, t = pairs["columns_predicted"], pairs["columns_target"]
    seen = t.sum(1) > 0
    if not seen.any():
        raise ValueError("no mover was in view in any step: fly more episodes")

    def pair(rows):
        return float(((p[rows] - t[rows]) ** 2).sum(1).mean()), float(t[rows].var(0).sum())

    return {"all": pair(np.ones(len(t), bool)), "in_view": pair(seen), "in_view_steps": int(seen.sum())}


def errors(pairs: dict) -> tuple[np.ndarray, np.ndarray]:
    """(head's mean squared error, best constant's) per entry (x, y, vx, vy) over the in-range samples."""
    p, t = pairs["predicted"], pairs["target"]
    if not len(t):
        raise ValueError("no mover was in range in any step: fly more episodes")
    return ((p - t) ** 2).mean(0), t.var(0)


def table_row(name: str, pairs: dict) -> str:
    """One markdown row: steps, samples, then head / constant per entry and in total."""
    head, constant = errors(pairs)
    cells = [f"{h:.3f} / {c:.3f}" for h, c in zip(head, constant)] + [f"{head.sum():.3f} / {constant.sum():.3f}"]
    return f"| {name} | {pairs['steps']} | {len(pairs['target'])} | " + " | ".join(cells) + " |"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", required=True, help="run folders of models with a mover head")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--level", type=int, default=4)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "mover_probe.md")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        raise SystemExit(f"--episodes={args.episodes} must be >= 1")
    results = {str(run): probe(run, args.episodes, args.level) for run in args.runs}
    lines = [f"# QuadDepthAvoid-v0: what the mover heads learned (level {args.level})", "",
             f"`python experiments/quad/quad_mover_probe.py --runs ... --episodes {args.episodes}`; deterministic "
             f"episodes, reset seeds from {SEED_BASE:,}. Each cell: the head's mean squared error on the movers "
             "in range / the best constant's (the entry's variance); x, y in units of 10 m, vx, vy of 1 m/s, "
             "yaw frame, next step.", "",
             "| run | steps | mover samples | " + " | ".join(ENTRIES) + " | sum |",
             "|---|---:|---:|" + "---:|" * (len(ENTRIES) + 1)]
    lines += [table_row(run, pairs) for run, pairs in results.items() if len(pairs["target"])]
    columns = {run: pairs for run, pairs in results.items() if "columns_target" in pairs}
    if columns:
        lines += ["", "Mover-column heads (`mover_columns`): squared error per step summed over the strips / the "
                  "best constant's (each strip's mean), next image.", "",
                  "| run | steps | steps with a mover in view | all steps | steps with a mover in view |",
                  "|---|---:|---:|---:|---:|"]
        for run, pairs in columns.items():
            e = column_errors(pairs)
            lines.append(f"| {run} | {pairs['steps']} | {e['in_view_steps']} | {e['all'][0]:.3f} / {e['all'][1]:.3f} "
                         f"| {e['in_view'][0]:.3f} / {e['in_view'][1]:.3f} |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
