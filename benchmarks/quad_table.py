"""The quadrotor results table: success rate on the top level after N training episodes.

Collects ``evaluations.json`` of GRU-A3C / A3C / SB3 runs (written by the A3C evaluator
process and by ``MilestoneEvalCallback``: deterministic episodes on level 4 with seeds
from 5,000,000, never used in training) and writes

* ``benchmarks/results/quad_top_level/<experiment>__seed<k>.json`` in the leaderboard's
  result format (one cell per milestone), so ``navzoo leaderboard`` shows them with
  rliable intervals;
* ``benchmarks/results/quad_top_level.md``: the table in the shape of the paper's Table 2
  (rows: training episodes; columns: experiments), each entry the success rate pooled
  over seeds with a 95 % Wilson interval and the number of seeds;
* ``benchmarks/results/quad_top_level_curve.png``: success vs training episodes.

    python benchmarks/quad_table.py                       # committed results + finished runs/quad_*/<seed>
    python benchmarks/quad_table.py --runs runs/quad_gru_a3c_cl/0 runs/quad_a3c/0

Without ``--runs`` the table holds every committed result file under
``results/quad_top_level/`` plus every finished run under ``runs/``; a run folder replaces
the committed file of the same experiment and seed. ``runs/`` is not kept in git, so the
committed files are what lets a later checkout rebuild the whole table after adding one
run. Only finished runs are read from ``runs/``: a run whose evaluations stop short of its
config's last milestone (stopped, or still training) is listed as skipped, so a stopped
run never enters the table as if it had ended there. Named runs (``--runs``) are all
tabled, and nothing else is.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parent
SUITE = "quad_top_level"
ORDER = ["quad_a3c", "quad_gru_a3c", "quad_gru_a3c_cl", "quad_a3c_n20", "quad_gru_a3c_n20", "quad_gru_a3c_cl_n20",
         "quad_gru_a3c_cl_n20_constant", "quad_gru_a3c_n20_clip", "quad_gru_a3c_cl_n20_clip",
         "quad_a3c_n20_time", "quad_gru_a3c_n20_time", "quad_gru_a3c_cl_n20_time",
         "quad_gru_a3c_cl_n20_huber", "quad_gru_a3c_cl_n20_gae", "quad_gru_a3c_cl_n20_std",
         "quad_gru_a3c_cl_n20_p60", "quad_gru_a3c_cl_n20_w4", "quad_gru_a3c_cl_n20_critic",
         "quad_gru_a3c_cl_n20_g995", "quad_gru_a3c_cl_n20_norm", "quad_gru_a3c_cl_n20_beta",
         "quad_gru_a3c_cl_n20_beta_w4", "quad_gru_a3c_cl_n20_beta_rehearse", "quad_gru_a3c_n20_beta",
         "quad_gru_a3c_cl_n20_f4", "quad_gru_a3c_cl_n20_depth", "quad_gru_a3c_cl_n20_depth10",
         "quad_gru_a3c_cl_n20_movers", "quad_gru_a3c_cl_n20_beta_movers", "quad_gru_a3c_cl_n20_f4_w4",
         "quad_gru_a3c_cl_n20_f4_early", "quad_gru_a3c_cl_n20_f4_mreg",
         "quad_gru_a3c_cl_n20_f4_mreg_demote", "quad_gru_a3c_cl_n20_f4_mreg_ln",
         "quad_gru_a3c_cl_n20_f4_mreg_ln_demote_floor", "quad_gru_a3c_cl_n20_f4_mreg_clear",
         "quad_gru_a3c_cl_n20_f4_mreg_clear_fov120", "quad_gru_a3c_cl_n20_f4_mreg_n10",
         "quad_gru_a3c_cl_n20_f4_mreg_lr3",
         "quad_a2c", "quad_recurrent_ppo"]


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def load_run(run: Path) -> dict:
    cfg = OmegaConf.load(run / "config.yaml")
    evaluations = json.loads((run / "evaluations.json").read_text())
    return {"experiment": str(cfg.name), "seed": int(cfg.seed), "env_id": str(cfg.env.id),
            "level": cfg.agent.evaluation.level, "evaluations": evaluations}


def load_result(path: Path) -> dict:
    """A committed result file (the inverse of :func:`result_file`) as a run."""
    data = json.loads(path.read_text())
    if data.get("suite") != SUITE:
        raise ValueError(f"{path}: suite {data.get('suite')!r} is not {SUITE!r}")
    evaluations = [{"milestone": int(key.removeprefix("after_")), "success_rate": c["success_rate"],
                    "return": c["return"], "at_episode": c["at_episode"], "at_step": c["at_step"],
                    "successes": [o["outcome"] == "success" for o in c["raw"]]}
                   for key, c in data["cells"].items()]
    return {"experiment": data["experiment"], "seed": int(data["seed"]), "env_id": data["env_id"],
            "level": data["eval_level"], "evaluations": sorted(evaluations, key=lambda e: e["milestone"])}


def finished(run: Path) -> bool:
    """Whether the run's evaluations reached the last milestone of its config."""
    ev = run / "evaluations.json"
    if not ev.is_file():
        return False
    milestones = OmegaConf.select(OmegaConf.load(run / "config.yaml"), "agent.evaluation.milestones")
    return bool(milestones) and any(e["milestone"] == milestones[-1] for e in json.loads(ev.read_text()))


def result_file(run: dict) -> dict:
    """A leaderboard-format result: one cell per milestone, raw outcomes success / failure."""
    cells = {}
    for e in sorted(run["evaluations"], key=lambda e: e["milestone"]):
        cells[f"after_{e['milestone']}"] = {
            "episodes": len(e["successes"]), "success_rate": e["success_rate"], "return": e["return"],
            "at_episode": e["at_episode"], "at_step": e["at_step"],
            "raw": [{"outcome": "success" if s else "failure"} for s in e["successes"]],
        }
    return {"suite": SUITE, "env_id": run["env_id"], "experiment": run["experiment"], "seed": run["seed"],
            "episodes_per_cell": len(run["evaluations"][0]["successes"]) if run["evaluations"] else 0,
            "eval_level": run["level"], "cells": cells,
            "note": "success on the top level after N training episodes (evaluator, seeds from 5,000,000)"}


def table(runs: list[dict]) -> str:
    by_exp: dict[str, list[dict]] = defaultdict(list)
    for r in runs:
        by_exp[r["experiment"]].append(r)
    exps = sorted(by_exp, key=lambda e: ORDER.index(e) if e in ORDER else len(ORDER))
    milestones = sorted({e["milestone"] for r in runs for e in r["evaluations"]})
    lines = ["| training episodes | " + " | ".join(f"{e} ({len(by_exp[e])} seed{'s' * (len(by_exp[e]) > 1)})"
                                                 for e in exps) + " |",
             "|---:|" + "---|" * len(exps)]
    for m in milestones:
        row = []
        for e in exps:
            outcomes = [s for r in by_exp[e] for ev in r["evaluations"] if ev["milestone"] == m
                        for s in ev["successes"]]
            if not outcomes:
                row.append("-")
                continue
            lo, hi = wilson(sum(outcomes), len(outcomes))
            row.append(f"{np.mean(outcomes):.2f} [{lo:.2f}, {hi:.2f}]")
        lines.append(f"| {m} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def plot(runs: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_exp: dict[str, list[dict]] = defaultdict(list)
    for r in runs:
        by_exp[r["experiment"]].append(r)
    fig, ax = plt.subplots(figsize=(6, 4))
    for exp in sorted(by_exp, key=lambda e: ORDER.index(e) if e in ORDER else len(ORDER)):
        milestones = sorted({e["milestone"] for r in by_exp[exp] for e in r["evaluations"]})
        per_seed = [[next((e["success_rate"] for e in r["evaluations"] if e["milestone"] == m), np.nan)
                     for m in milestones] for r in by_exp[exp]]
        arr = np.array(per_seed, dtype=float)
        mean = np.nanmean(arr, axis=0)
        ax.plot(milestones, mean, marker="o", label=f"{exp} ({len(per_seed)} seed{'s' * (len(per_seed) > 1)})")
        if len(per_seed) > 1:
            ax.fill_between(milestones, np.nanmin(arr, axis=0), np.nanmax(arr, axis=0), alpha=0.2)
    ax.set_xlabel("training episodes")
    ax.set_ylabel("success rate on level 4")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("QuadDepthAvoid-v0: top-level success vs training episodes")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> str:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", nargs="*", type=Path, default=None, help="run folders (default: runs/quad_*/*)")
    p.add_argument("--results", type=Path, default=ROOT / "results")
    args = p.parse_args(argv)
    if args.runs:
        folders = args.runs
    else:
        found = sorted(f for f in Path("runs").glob("quad_*/*") if (f / "config.yaml").is_file())
        folders = [f for f in found if finished(f)]
        for f in sorted(set(found) - set(folders)):
            print(f"skipped (not finished): {f}")
    fresh = [load_run(f) for f in folders if (f / "evaluations.json").is_file()]
    out_dir = args.results / SUITE
    out_dir.mkdir(parents=True, exist_ok=True)
    for r in fresh:  # committed files of other runs are read back below, not rewritten
        (out_dir / f"{r['experiment']}__seed{r['seed']}.json").write_text(json.dumps(result_file(r), indent=2) + "\n")
    runs = list(fresh)
    if not args.runs:
        keys = {(r["experiment"], r["seed"]) for r in fresh}
        runs += [c for c in map(load_result, sorted(out_dir.glob("*.json")))
                 if (c["experiment"], c["seed"]) not in keys]
    if not runs:
        raise SystemExit("no run folder with evaluations.json and no committed result found")
    md = table(runs)
    (args.results / f"{SUITE}.md").write_text(
        "# QuadDepthAvoid-v0: success on level 4 after N training episodes\n\n"
        "`python benchmarks/quad_table.py`; success pooled over seeds, 95 % Wilson interval; "
        f"{len(runs[0]['evaluations'][0]['successes'])} "
        "deterministic episodes per milestone and seed.\n\n" + md + "\n")
    plot(runs, args.results / f"{SUITE}_curve.png")
    print(md)
    return md


if __name__ == "__main__":
    main()
