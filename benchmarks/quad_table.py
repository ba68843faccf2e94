"""The quadrotor results table: success rate on the top level after N training episodes.

Collects ``evaluations.json`` of GRU-A3C / A3C / SB3 runs (written by the A3C evaluator
process and by ``MilestoneEvalCallback``: deterministic episodes on level 4 with seeds
from 5,000,000, never used in training) and writes

* ``benchmarks/results/quad_top_level/<experiment>__seed<k>.json`` in the leaderboard's
  result format (one cell per milestone), so ``navzoo leaderboard`` shows them with
  rliable intervals; a run that kept a weight average (``weight_averaging``) also
  gives ``<experiment>_averaged__seed<k>.json``, its milestones played with the average;
* ``benchmarks/results/quad_top_level.md``: the table in the shape of the paper's Table 2
  (rows: training episodes; columns: the ``HEADLINE`` experiments present, all of them if
  none is), each entry the success rate pooled over seeds with a 95 % Wilson interval and
  the number of seeds; then every experiment, one row each (columns: milestones), which
  stays readable with forty variants where forty columns do not;
* ``benchmarks/results/quad_top_level_curve.png``: success vs training episodes of the
  headline experiments, and beside it every experiment's pooled success at the last
  milestone with its interval, against the paper's 0.72 (``PAPER_TOP``).

The script prints, and ``main`` returns, the Table-2-shaped table.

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

from navzoo.agents.a3c.agent import AVERAGED_SUFFIX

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
         "quad_gru_a3c_cl_n20_f4_mreg_lr3", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln",
         "quad_gru_a3c_cl_n20_f4_mreg_n5_ln", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mclear",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_f8",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_early", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_pcritic",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_std", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_noise",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_boost", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_fstd",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_lrf",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_a3cnet",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_bptt", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_h128",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_clip200", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2_select", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2_gae",
         "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static",
         "quad_a3c_n20_f4_mreg_n10_ln", "quad_gru_a3c_n20_f4_mreg_n10_ln",
         "quad_a3c_n20_f4_mreg_n10_ln_static", "quad_gru_a3c_n20_f4_mreg_n10_ln_static", "quad_a2c",
         "quad_recurrent_ppo"]
# the columns of the Table-2-shaped table and the curves: the paper's three agents at its
# parameters (n = 5) and at n = 20, the curriculum variant with the best pooled final
# success over three or more seeds (_n20_f4_mreg_n10_ln_mpred) and the chain it modifies
# (_n20_f4_mreg, _n20_f4_mreg_n10, then _n20_f4_mreg_n10_ln), A3C and GRU-A3C without the
# curriculum at _n10_ln's settings (the paper's ordering there), and the SB3 baselines; every
# other variant is in the one-row-per-experiment table and the bar chart
HEADLINE = ["quad_a3c", "quad_gru_a3c", "quad_gru_a3c_cl", "quad_a3c_n20", "quad_gru_a3c_n20", "quad_gru_a3c_cl_n20",
            "quad_gru_a3c_cl_n20_f4_mreg", "quad_gru_a3c_cl_n20_f4_mreg_n10", "quad_a3c_n20_f4_mreg_n10_ln",
            "quad_gru_a3c_n20_f4_mreg_n10_ln", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln",
            "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred", "quad_a2c", "quad_recurrent_ppo"]
PAPER_TOP = 0.72  # spec/quad_gru_a3c.md Table 2: GRU-A3C + CL after 5,000 episodes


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
    movers = bool(OmegaConf.select(cfg, "env.kwargs.movers", default=True))  # the env's default: level 4 has movers
    return {"experiment": str(cfg.name), "seed": int(cfg.seed), "env_id": str(cfg.env.id),
            "level": cfg.agent.evaluation.level, "movers": movers, "evaluations": evaluations}


def load_views(run: Path) -> list[dict]:
    """The run's evaluations of its shared weights, and, where the run kept a weight average
    (``weight_averaging``), those of the average as experiment ``<name>_averaged``."""
    raw = load_run(run)
    averaged = [{**e["averaged"], **{k: e[k] for k in ("milestone", "at_episode", "at_step")}}
                for e in raw["evaluations"] if "averaged" in e]
    if not averaged:
        return [raw]
    return [raw, {**raw, "experiment": raw["experiment"] + AVERAGED_SUFFIX, "evaluations": averaged}]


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
            "level": data["eval_level"], "movers": bool(data.get("movers", True)),
            "evaluations": sorted(evaluations, key=lambda e: e["milestone"])}


def finished(run: Path) -> bool:
    """Whether the run's evaluations reached the last milestone of its config."""
    ev = run / "evaluations.json"
    if not ev.is_file():
        return False
    milestones = OmegaConf.select(OmegaConf.load(run / "config.yaml"), "agent.evaluation.milestones")
    return bool(milestones) and any(e["milestone"] == milestones[-1] for e in json.loads(ev.read_text()))


def result_file(run: dict) -> dict:
    """A leaderboard-format result: one cell per milestone, raw outcomes success / failure."""
    movers = run.get("movers", True)
    world = "" if movers else " without the movers (movers=False)"
    cells = {}
    for e in sorted(run["evaluations"], key=lambda e: e["milestone"]):
        cells[f"after_{e['milestone']}"] = {
            "episodes": len(e["successes"]), "success_rate": e["success_rate"], "return": e["return"],
            "at_episode": e["at_episode"], "at_step": e["at_step"],
            "raw": [{"outcome": "success" if s else "failure"} for s in e["successes"]],
        }
    return {"suite": SUITE, "env_id": run["env_id"], "experiment": run["experiment"], "seed": run["seed"],
            "episodes_per_cell": len(run["evaluations"][0]["successes"]) if run["evaluations"] else 0,
            "eval_level": run["level"], "movers": movers, "cells": cells,
            "note": f"success on the top level{world} after N training episodes (evaluator, seeds from 5,000,000)"}


def by_experiment(runs: list[dict]) -> dict[str, list[dict]]:
    """Runs grouped by experiment, in ``ORDER`` (experiments not in it last); a weight average
    (``<name>_averaged``) comes right after its experiment."""
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in runs:
        groups[r["experiment"]].append(r)

    def rank(e: str) -> tuple[int, bool]:
        base = e.removesuffix(AVERAGED_SUFFIX)
        return (ORDER.index(base) if base in ORDER else len(ORDER), base != e)

    return {e: groups[e] for e in sorted(groups, key=rank)}


def pooled(seed_runs: list[dict], milestone: int) -> tuple[float, float, float] | None:
    """(success rate, Wilson low, high) of all evaluation episodes at ``milestone``, or None."""
    outcomes = [s for r in seed_runs for ev in r["evaluations"] if ev["milestone"] == milestone
                for s in ev["successes"]]
    if not outcomes:
        return None
    return (float(np.mean(outcomes)), *wilson(sum(outcomes), len(outcomes)))


def _cell(value: tuple[float, float, float] | None) -> str:
    return "-" if value is None else f"{value[0]:.2f} [{value[1]:.2f}, {value[2]:.2f}]"


def _seeds(n: int) -> str:
    return f"{n} seed{'s' * (n > 1)}"


def milestones_of(runs: list[dict]) -> list[int]:
    return sorted({e["milestone"] for r in runs for e in r["evaluations"]})


def table(runs: list[dict]) -> str:
    """Table 2's shape: a row per milestone, a column per experiment."""
    groups = by_experiment(runs)
    lines = ["| training episodes | " + " | ".join(f"{e} ({_seeds(len(rs))})" for e, rs in groups.items()) + " |",
             "|---:|" + "---|" * len(groups)]
    for m in milestones_of(runs):
        lines.append(f"| {m} | " + " | ".join(_cell(pooled(rs, m)) for rs in groups.values()) + " |")
    return "\n".join(lines)


def headline(runs: list[dict]) -> list[dict]:
    """The runs of the ``HEADLINE`` experiments, or all runs if there are none."""
    chosen = [r for r in runs if r["experiment"] in HEADLINE]
    return chosen or runs


def variants_table(runs: list[dict]) -> str:
    """Every experiment as one row: seeds, then the pooled success at each milestone."""
    milestones = milestones_of(runs)
    lines = ["| experiment | seeds | " + " | ".join(f"after {m}" for m in milestones) + " |",
             "|---|---:|" + "---|" * len(milestones)]
    for e, rs in by_experiment(runs).items():
        lines.append(f"| {e}{world_tag(rs)} | {len(rs)} | " + " | ".join(_cell(pooled(rs, m)) for m in milestones)
                     + " |")
    return "\n".join(lines)


def world_tag(seed_runs: list[dict]) -> str:
    """" (no movers)" for an experiment flown on level 4 without the movers, else ""."""
    return "" if all(r.get("movers", True) for r in seed_runs) else " (no movers)"


def plot(runs: list[dict], path: Path) -> None:
    """Left: the headline experiments' success vs episodes (mean over seeds, min-max band).
    Right: every experiment's pooled success at the last milestone, 95 % Wilson interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = by_experiment(runs)
    last = milestones_of(runs)[-1]
    finals = {e: pooled(rs, last) for e, rs in groups.items()}
    finals = {e: v for e, v in finals.items() if v is not None}
    fig, (ax, bars) = plt.subplots(1, 2, figsize=(13, max(4.5, 0.22 * len(finals) + 1.5)),
                                   gridspec_kw={"width_ratios": [1, 1.1]})
    curves = by_experiment(headline(runs))
    colours = plt.cm.tab20(np.arange(len(curves)) % 20)  # the default cycle repeats after 10
    for colour, (exp, seed_runs) in zip(colours, curves.items()):
        milestones = milestones_of(seed_runs)
        arr = np.array([[next((e["success_rate"] for e in r["evaluations"] if e["milestone"] == m), np.nan)
                         for m in milestones] for r in seed_runs], dtype=float)
        ax.plot(milestones, np.nanmean(arr, axis=0), marker="o", color=colour,
                label=f"{exp} ({_seeds(len(seed_runs))})")
        if len(seed_runs) > 1:
            ax.fill_between(milestones, np.nanmin(arr, axis=0), np.nanmax(arr, axis=0), color=colour, alpha=0.12)
    ax.axhline(PAPER_TOP, color="k", ls="--", lw=1, label=f"paper, GRU-A3C + CL at 5,000 ({PAPER_TOP})")
    ax.set_xlabel("training episodes")
    ax.set_ylabel("success rate on level 4")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("headline experiments (mean, min-max over seeds)", fontsize=10)
    names = list(finals)[::-1]
    vals = np.array([finals[e] for e in names])
    y = np.arange(len(names))
    bars.barh(y, vals[:, 0], xerr=[vals[:, 0] - vals[:, 1], vals[:, 2] - vals[:, 0]], color="tab:blue",
              alpha=0.7, ecolor="k", capsize=2)
    bars.set_yticks(y, [f"{e.removeprefix('quad_')} ({len(groups[e])})" for e in names], fontsize=7)
    bars.axvline(PAPER_TOP, color="k", ls="--", lw=1)
    bars.set_xlim(0, 1)
    bars.set_xlabel(f"success on level 4 after {last} episodes (pooled, 95 % Wilson)")
    bars.set_title("every experiment (seeds in brackets)", fontsize=10)
    bars.grid(axis="x", alpha=0.3)
    fig.suptitle("QuadDepthAvoid-v0: top-level success")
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
    fresh = [v for f in folders if (f / "evaluations.json").is_file() for v in load_views(f)]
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
    md = table(headline(runs))
    (args.results / f"{SUITE}.md").write_text(
        "# QuadDepthAvoid-v0: success on level 4 after N training episodes\n\n"
        "`python benchmarks/quad_table.py`; success pooled over seeds, 95 % Wilson interval; "
        f"{len(runs[0]['evaluations'][0]['successes'])} "
        "deterministic episodes per milestone and seed.\n\n"
        "## Headline experiments (the shape of the paper's Table 2)\n\n" + md + "\n\n"
        "## Every experiment\n\n" "Level 4 has the env's three movers except in the rows marked \"(no movers)\" "
        "(trained and evaluated with `movers=False`).\n\n" + variants_table(runs) + "\n")
    plot(runs, args.results / f"{SUITE}_curve.png")
    print(md)
    return md


if __name__ == "__main__":
    main()
