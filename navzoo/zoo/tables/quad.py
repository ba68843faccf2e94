"""The quadrotor tables: success on QuadDepthAvoid's top level after N training episodes.

Data: ``results/quad_top_level/<experiment>__seed<k>.json``, one cell per milestone
(``after_1000`` ... ``after_5000``), each the outcomes of deterministic level-4 episodes on
evaluation seeds from 5,000,000 (never used in training), played by the A3C evaluator
process or ``MilestoneEvalCallback`` while the run trained. A run that kept a weight average
also gives ``<experiment>_averaged``, its milestones played with the average.

Tables (``results/tables/quad.md``), success pooled over seeds with a 95 % Wilson interval:

* the headline: GRU-A3C + curriculum, GRU-A3C and A3C after 5,000 episodes on the two
  worlds (the paper's kind without moving obstacles, and our default level 4 with three
  movers), against the paper's 0.72 for GRU-A3C + CL (its Table 2);
* every canonical row at every milestone, and a plot of the curves.

Adding runs: ``python -m navzoo.zoo.tables.quad --runs runs/quad/gru_a3c_cl/0 ...`` turns
finished run folders into result files, then ``navzoo leaderboard`` rebuilds the tables.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from navzoo.zoo.results import AVERAGED_SUFFIX, LEGACY_NAMES, RESULTS_DIR, canonical_name, read_json, result_path
from navzoo.zoo.tables.stats import fmt_interval, pooled_rate

__all__ = ["SUITE", "PAPER_TOP", "load_result", "load_runs_of", "result_file", "pooled", "headline_table",
           "milestone_table", "plot_curves", "write", "main"]

SUITE = "quad_top_level"
PAPER_TOP = 0.72  # the paper's Table 2: GRU-A3C + CL on its top level after 5,000 episodes
FINAL = 5000
ROWS = [name for name in LEGACY_NAMES if name.startswith("quad/")]  # canonical rows, in order
WORLDS = {  # headline table: world -> (GRU-A3C + CL, GRU-A3C, A3C)
    "no movers (`movers: false`, the paper's kind of world)":
        ("quad/gru_a3c_cl_no_movers", "quad/gru_a3c_no_movers", "quad/a3c_no_movers"),
    "default level 4, three movers (ours)": ("quad/gru_a3c_cl", "quad/gru_a3c", "quad/a3c"),
}
EXTRA_ROWS = {  # headline rows with a GRU-A3C + CL variant only
    "default level 4, with the mover-prediction head (`quad/gru_a3c_cl_mpred`)": "quad/gru_a3c_cl_mpred",
}


def load_result(path: Path) -> dict:
    """A result file as a run: experiment (canonical name), seed, movers, evaluations per milestone."""
    data = read_json(path)
    if data.get("suite") != SUITE:
        raise ValueError(f"{path}: suite {data.get('suite')!r} is not {SUITE!r}")
    evaluations = [{"milestone": int(key.removeprefix("after_")), "success_rate": c["success_rate"],
                    "return": c["return"], "at_episode": c["at_episode"], "at_step": c["at_step"],
                    "successes": [o["outcome"] == "success" for o in c["raw"]]}
                   for key, c in data["cells"].items()]
    return {"experiment": canonical_name(data["experiment"]), "seed": int(data["seed"]), "env_id": data["env_id"],
            "level": data["eval_level"], "movers": bool(data.get("movers", True)),
            "evaluations": sorted(evaluations, key=lambda e: e["milestone"])}


def load_runs_of(results_dir: str | Path = RESULTS_DIR) -> dict[str, list[dict]]:
    """{experiment: [run per seed]} from ``<results_dir>/quad_top_level/*.json``."""
    groups: dict[str, list[dict]] = defaultdict(list)
    for path in sorted((Path(results_dir) / SUITE).glob("*.json")):
        run = load_result(path)
        groups[run["experiment"]].append(run)
    return dict(groups)


def load_run_folder(run: Path) -> list[dict]:
    """A finished ``navzoo train`` run folder's milestone evaluations (and its weight average's) as runs."""
    from omegaconf import OmegaConf

    cfg = OmegaConf.load(run / "config.yaml")
    evaluations = json.loads((run / "evaluations.json").read_text())
    movers = bool(OmegaConf.select(cfg, "env.kwargs.movers", default=True))  # the env's default: level 4 has movers
    raw = {"experiment": str(cfg.name), "seed": int(cfg.seed), "env_id": str(cfg.env.id),
           "level": cfg.agent.evaluation.level, "movers": movers, "evaluations": evaluations}
    averaged = [{**e["averaged"], **{k: e[k] for k in ("milestone", "at_episode", "at_step")}}
                for e in evaluations if "averaged" in e]
    if not averaged:
        return [raw]
    return [raw, {**raw, "experiment": raw["experiment"] + AVERAGED_SUFFIX, "evaluations": averaged}]


def finished(run: Path) -> bool:
    """Whether the run's evaluations reached the last milestone of its config."""
    from omegaconf import OmegaConf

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


def pooled(seed_runs: list[dict], milestone: int) -> tuple[float, float, float] | None:
    """(success rate, Wilson low, high) of all evaluation episodes at ``milestone``, or None."""
    return pooled_rate([s for r in seed_runs for ev in r["evaluations"] if ev["milestone"] == milestone
                        for s in ev["successes"]])


def _final(seed_runs: list[dict]) -> float | None:
    return next((e["success_rate"] for e in seed_runs[0]["evaluations"] if e["milestone"] == FINAL), None)


def _headline_cell(seed_runs: list[dict] | None) -> str:
    if not seed_runs:
        return "-"
    n = len(seed_runs)
    text = f"{fmt_interval(pooled(seed_runs, FINAL))}, {n} seed{'s' * (n > 1)}"
    if 1 < n <= 4:
        text += " (" + " / ".join(f"{_final([r]):.2f}" for r in sorted(seed_runs, key=lambda r: r["seed"])) + ")"
    return text


def headline_table(groups: dict[str, list[dict]]) -> str:
    """GRU-A3C + CL / GRU-A3C / A3C after 5,000 episodes, one row per world (pooled over every seed),
    and the no-movers row again on the seeds all three columns share."""
    lines = [f"| world (success on level 4 after {FINAL:,} episodes) | GRU-A3C + CL | GRU-A3C | A3C |",
             "|---|---|---|---|"]
    for world, names in WORLDS.items():
        lines.append(f"| {world} | " + " | ".join(_headline_cell(groups.get(n)) for n in names) + " |")
        present = [groups[n] for n in names if n in groups]
        shared = set.intersection(*({r["seed"] for r in rs} for rs in present)) if present else set()
        if any(len(rs) > len(shared) for rs in present) and shared:
            seeds = sorted(shared)
            contiguous = seeds == list(range(seeds[0], seeds[-1] + 1))
            label = f"seeds {seeds[0]}-{seeds[-1]}" if contiguous else f"seeds {seeds}"
            lines.append(f"| {world.split(' (')[0]}, {label} (shared by the three columns) | " + " | ".join(
                _headline_cell([r for r in groups.get(n, []) if r["seed"] in shared]) for n in names) + " |")
    for label, name in EXTRA_ROWS.items():
        if name in groups:
            lines.append(f"| {label} | {_headline_cell(groups[name])} | - | - |")
    return "\n".join(lines)


def milestone_table(groups: dict[str, list[dict]], names: list[str]) -> str:
    """One row per experiment: seeds, then the pooled success at each milestone."""
    present = [n for n in names if n in groups]
    milestones = sorted({e["milestone"] for n in present for r in groups[n] for e in r["evaluations"]})
    lines = ["| experiment | seeds | " + " | ".join(f"after {m}" for m in milestones) + " |",
             "|---|---:|" + "---|" * len(milestones)]
    for n in present:
        rs = groups[n]
        world = "" if all(r.get("movers", True) for r in rs) else " (no movers)"
        lines.append(f"| {n}{world} | {len(rs)} | " + " | ".join(fmt_interval(pooled(rs, m)) for m in milestones)
                     + " |")
    return "\n".join(lines)


def plot_curves(groups: dict[str, list[dict]], names: list[str], path: Path) -> Path:
    """Success vs training episodes of each named row (mean over seeds, min-max band), the paper's 0.72."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    present = [n for n in names if n in groups]
    colours = plt.cm.tab20(np.arange(len(present)) % 20)
    for colour, name in zip(colours, present):
        seed_runs = groups[name]
        milestones = sorted({e["milestone"] for r in seed_runs for e in r["evaluations"]})
        arr = np.array([[next((e["success_rate"] for e in r["evaluations"] if e["milestone"] == m), np.nan)
                         for m in milestones] for r in seed_runs], dtype=float)
        ax.plot(milestones, np.nanmean(arr, axis=0), marker="o", color=colour,
                label=f"{name} ({len(seed_runs)} seed{'s' * (len(seed_runs) > 1)})")
        if len(seed_runs) > 1:
            ax.fill_between(milestones, np.nanmin(arr, axis=0), np.nanmax(arr, axis=0), color=colour, alpha=0.12)
    ax.axhline(PAPER_TOP, color="k", ls="--", lw=1, label=f"paper, GRU-A3C + CL at 5,000 ({PAPER_TOP})")
    ax.set_xlabel("training episodes")
    ax.set_ylabel("success rate on level 4")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("QuadDepthAvoid: top-level success (mean, min-max over seeds)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def headline(results_dir: str | Path = RESULTS_DIR) -> str:
    """The headline table alone (for the README)."""
    return headline_table(load_runs_of(results_dir))


def write(results_dir: str | Path = RESULTS_DIR) -> Path:
    """``<results_dir>/tables/quad.md`` and ``<results_dir>/plots/quad_top_level_curve.png``."""
    results_dir = Path(results_dir)
    groups = load_runs_of(results_dir)
    if not groups:
        raise ValueError(f"no result files under {results_dir / SUITE}")
    rows = [n for n in ROWS if n in groups]
    rows += [n + AVERAGED_SUFFIX for n in ROWS if n + AVERAGED_SUFFIX in groups]
    plot = plot_curves(groups, [n for n in ROWS if n in groups], results_dir / "plots" / f"{SUITE}_curve.png")
    episodes = len(next(iter(groups.values()))[0]["evaluations"][0]["successes"])
    text = "\n".join([
        "# QuadDepthAvoid: success on level 4 after N training episodes", "",
        f"Built by `navzoo leaderboard` from `results/{SUITE}/*.json`: success pooled over training seeds with a "
        f"95 % Wilson interval, {episodes} deterministic level-4 episodes per milestone and seed (evaluation seeds "
        "from 5,000,000). The paper reports 0.72 for GRU-A3C + CL after 5,000 episodes. The files name "
        "`QuadDepthAvoid-v0`; which rows were flown on v0's images and which on v1's is on the env's docs page "
        "(Versions).", "",
        "## Headline", "", headline_table(groups), "",
        "## Every canonical row", "",
        "`<row>_averaged`: the same runs' milestones played with their weight average "
        "(`weight_averaging`); training is unchanged.", "",
        milestone_table(groups, rows), "",
        f"![success on level 4 vs training episodes](../plots/{plot.name})", ""])
    out = results_dir / "tables" / "quad.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return out


def collect(folders: list[Path], results_dir: str | Path = RESULTS_DIR) -> list[Path]:
    """Write the result files of finished run folders; returns their paths."""
    paths = []
    for folder in folders:
        if not finished(folder):
            raise ValueError(f"{folder}: its evaluations stop short of its config's last milestone (not finished)")
        for run in load_run_folder(folder):
            path = result_path(results_dir, SUITE, run["experiment"], run["seed"])
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(result_file(run), indent=2) + "\n")
            paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m navzoo.zoo.tables.quad", description=__doc__.splitlines()[0])
    p.add_argument("--runs", nargs="+", type=Path, required=True, help="finished quad run folders")
    p.add_argument("--results", type=Path, default=RESULTS_DIR)
    args = p.parse_args(argv)
    try:
        for path in collect(args.runs, args.results):
            print(f"wrote {path}")
    except ValueError as exc:
        raise SystemExit(f"navzoo.zoo.tables.quad: {exc}") from None
    print(f"rebuild the tables with: navzoo leaderboard --results {args.results}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
