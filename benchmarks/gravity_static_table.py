"""Static gravity table (spec/attitude.md, "Reported results", static test set).

Reads ``runs/gravity_mle/<seed>/eval.json`` and ``runs/gravity_regression/<seed>/eval.json``
(written by ``navzoo train experiment=gravity_mle seed=S`` and the regression twin) and
writes ``benchmarks/results/attitude_static.json`` and ``.md``: MAE roll / pitch (deg) on
the 1,000-frame test split (dataset seed 2, disjoint from training and validation) for
MLE with rejection, MLE without, regression and the statistics baseline, mean over
training seeds with the per-seed values, and the fraction of frames kept by rejection.

    python benchmarks/gravity_static_table.py [--runs runs] [--out benchmarks/results]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

PAPER = {"MLE with rejection": (1.368, 1.121), "MLE without rejection": (1.982, 1.992),
         "Regression": (1.948, 1.902), "Statistics (mean label)": (15.3, 14.8)}


def load_runs(runs: Path, experiment: str) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted((runs / experiment).glob("*/eval.json"))]


def build_table(mle: list[dict], regression: list[dict]) -> dict:
    """Rows {method: {"roll": [...per seed], "pitch": [...], "kept": [...]}} from the runs' eval.json."""
    rows: dict[str, dict[str, list]] = {}

    def add(name, runs, roll_key, pitch_key, kept=False):
        if not runs:
            return
        rows[name] = {"roll": [r["test"][roll_key] for r in runs], "pitch": [r["test"][pitch_key] for r in runs],
                      "seeds": [r["seed"] for r in runs]}
        if kept:
            rows[name]["kept"] = [r["test"]["kept_fraction"] for r in runs]

    add("MLE with rejection", mle, "mae_roll_rejected", "mae_pitch_rejected", kept=True)
    add("MLE without rejection", mle, "mae_roll", "mae_pitch")
    add("Regression", regression, "mae_roll", "mae_pitch")
    add("Statistics (mean label)", mle or regression, "statistics_mae_roll", "statistics_mae_pitch")
    return rows


def _cell(values) -> str:
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    text = f"{np.mean(v):.2f}"
    return text + (f" ({', '.join(f'{x:.2f}' for x in v)})" if len(v) > 1 else "")


def markdown(rows: dict, mle: list[dict]) -> str:
    lines = ["<!-- leaderboard -->", "## attitude_static", "",
             "GravityFromImage-v0 static test split (1,000 frames, dataset seed 2; training 10,000 frames seed 0, "
             "validation 1,000 seed 1). MAE in degrees, mean over training seeds (per-seed values in brackets). "
             "Built by `python benchmarks/gravity_static_table.py`.", "",
             "| method | seeds | MAE roll | MAE pitch | kept | paper roll / pitch |", "|---|---:|---|---|---|---|"]
    for name, row in rows.items():
        kept = _cell(row["kept"]) if "kept" in row else "1.00"
        paper = "{:.3f} / {:.3f}".format(*PAPER[name])
        lines.append(f"| {name} | {len(row['seeds'])} | {_cell(row['roll'])} | {_cell(row['pitch'])} | {kept} | "
                     f"{paper} |")
    if mle:
        thresholds = ", ".join(f"{r['reject_threshold']:.2e}" for r in mle)
        lines += ["", f"Rejection threshold on sqrt(S00 S11 S22): {thresholds} (per seed; see the run config: "
                  "the paper's 1e-4 or a validation quantile). Covariance scale for the EKF (validation NIS): "
                  + ", ".join(f"{r['cov_scale']:.3g}" for r in mle) + "."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", default="runs")
    p.add_argument("--out", default="benchmarks/results")
    args = p.parse_args(argv)
    runs, out = Path(args.runs), Path(args.out)
    mle, regression = load_runs(runs, "gravity_mle"), load_runs(runs, "gravity_regression")
    if not mle and not regression:
        raise SystemExit(f"no gravity_mle / gravity_regression runs under {runs}; train them first")
    rows = build_table(mle, regression)
    out.mkdir(parents=True, exist_ok=True)
    (out / "attitude_static.json").write_text(json.dumps({"rows": rows, "paper": PAPER}, indent=1))
    text = markdown(rows, mle)
    (out / "attitude_static.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
