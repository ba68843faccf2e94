"""What a GRU-A3C / A3C training run did between its milestones, read from its TensorBoard log.

    python experiments/quad/quad_run_summary.py --runs runs/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_std/0
    python experiments/quad/quad_run_summary.py --runs runs/E/0 runs/E/1 --at 1000 3000 5000 --out /tmp/s.md

The milestone evaluations (``evaluations.json``, ``navzoo.zoo.tables.quad``) say how good a
run's policy was; this table says how the run got there, from the scalars the A3C trainer
logs (``navzoo.agents.a3c.agent``), all indexed by the shared episode counter
(``rollout/episodes``) rather than by env steps:

* the episode at which the curriculum first reached each level (``curriculum/level``);
* the noisy training policy's windowed success (``rollout/success_rate``, 100 episodes) and
  the policy's entropy per step (``train/entropy``) at the episodes of ``--at``: the gap
  between the former and a milestone's deterministic success is what exploration costs;
* the median and 95th percentile of ``train/value_loss`` over the updates made on the top
  level (4), the critic's accuracy where the table is measured.

Nothing is flown or trained; a run folder only needs its ``tb`` directory. Written to stdout
and, with ``--out``, to a markdown file.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from navzoo.core.atomic import atomic_write_text

TOP_LEVEL = 4


def read_scalars(tb_dir: str | Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every scalar tag of the event files under ``tb_dir`` as (steps, values), sorted by step."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tb_dir = Path(tb_dir)
    if not tb_dir.is_dir():
        raise FileNotFoundError(f"no TensorBoard directory {tb_dir}")
    acc = EventAccumulator(str(tb_dir), size_guidance={"scalars": 0})
    acc.Reload()
    out = {}
    for tag in acc.Tags()["scalars"]:
        events = sorted(acc.Scalars(tag), key=lambda e: e.step)
        out[tag] = (np.array([e.step for e in events], dtype=float), np.array([e.value for e in events], dtype=float))
    if "rollout/episodes" not in out:
        raise ValueError(f"{tb_dir} has no 'rollout/episodes' scalar: not an A3C training log")
    return out


def summarise(scalars: dict, at: list[int]) -> dict:
    """Level arrivals (episodes), training success and entropy at the episodes ``at``, top-level value loss."""
    steps, episodes = scalars["rollout/episodes"]

    def episodes_at(s: np.ndarray) -> np.ndarray:
        return np.interp(s, steps, episodes)

    def value_near(tag: str, episode: int) -> float | None:
        if tag not in scalars:
            return None
        s, v = scalars[tag]
        e = episodes_at(s)
        if episode > e.max() + 1:
            return None  # the run had not got that far
        return float(v[int(np.argmin(np.abs(e - episode)))])

    arrivals = {}
    if "curriculum/level" in scalars:
        s, levels = scalars["curriculum/level"]
        for level in range(2, TOP_LEVEL + 1):
            if (levels >= level).any():
                arrivals[level] = int(round(episodes_at(s[np.argmax(levels >= level)])))
    value_loss = None
    if "train/value_loss" in scalars and "curriculum/level" in scalars:
        s, v = scalars["train/value_loss"]
        ls, lv = scalars["curriculum/level"]
        on_top = v[np.interp(s, ls, lv) >= TOP_LEVEL]
        if on_top.size:
            value_loss = (float(np.median(on_top)), float(np.percentile(on_top, 95)))
    return {"episodes": int(episodes.max()), "arrivals": arrivals,
            "success": {k: value_near("rollout/success_rate", k) for k in at},
            "entropy": {k: value_near("train/entropy", k) for k in at}, "value_loss": value_loss}


def _fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def table(rows: dict[str, dict], at: list[int]) -> str:
    """Markdown: one row per run."""
    marks = " / ".join(f"{k:,}" for k in at)
    lines = [f"| run | episodes | levels 2 / 3 / {TOP_LEVEL} at | training success at {marks} | "
             f"entropy per step at {marks} | level-{TOP_LEVEL} value loss median (p95) |",
             "|---|---:|---|---|---|---|"]
    for name, r in rows.items():
        levels = " / ".join(f"{r['arrivals'][k]:,}" if k in r["arrivals"] else "-" for k in range(2, TOP_LEVEL + 1))
        vl = "-" if r["value_loss"] is None else f"{r['value_loss'][0]:.2f} ({r['value_loss'][1]:.1f})"
        lines.append(f"| {name} | {r['episodes']:,} | {levels} | "
                     + " / ".join(_fmt(r["success"][k]) for k in at) + " | "
                     + " / ".join(_fmt(r["entropy"][k]) for k in at) + f" | {vl} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", required=True, help="training run folders (each with a tb/ directory)")
    ap.add_argument("--at", nargs="+", type=int, default=[1000, 2000, 3000, 4000, 5000],
                    help="episodes at which to read the training success and the entropy")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    bad = [k for k in args.at if k < 1]
    if bad:
        raise SystemExit(f"--at values must be >= 1 episode, got {bad}")
    rows = {str(run): summarise(read_scalars(Path(run) / "tb"), args.at) for run in args.runs}
    text = table(rows, args.at)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out, text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
