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
finished run folders into result files, then ``navzoo leaderboard`` rebuilds the tables. A
result file records the provenance of its run (the run folder's ``provenance.json``, written
when it trained; when the folder predates it, the collecting process's versions with the
git state unknown). Seeds pool only within
one env id (a row whose files name several is tabled per env id, "not pooled" in the
headline), and rows with a file from a dirty git tree are marked ``†`` (``tables.suites``).
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from navzoo.core.atomic import atomic_write_json
from navzoo.zoo.provenance import env_of, provenance
from navzoo.zoo.results import (
    AVERAGED_SUFFIX,
    LEGACY_NAMES,
    RESULTS_DIR,
    OnError,
    canonical_name,
    load_checked,
    read_json,
    result_path,
    warn,
)
from navzoo.zoo.tables.output import save_figure, write_table
from navzoo.zoo.tables.stats import fmt_interval, pooled_rate
from navzoo.zoo.tables.suites import dirty_name, row_notes, split_by_env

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


def _as_run(path: Path, data) -> dict:
    if not isinstance(data, dict) or data.get("suite") != SUITE:
        suite = data.get("suite") if isinstance(data, dict) else None
        raise ValueError(f"{path}: suite {suite!r} is not {SUITE!r}")
    try:
        evaluations = [{"milestone": int(key.removeprefix("after_")), "success_rate": float(c["success_rate"]),
                        "return": c["return"], "at_episode": c["at_episode"], "at_step": c["at_step"],
                        "successes": [o["outcome"] == "success" for o in c["raw"]]}
                       for key, c in data["cells"].items()]
        prov = data.get("provenance")
        return {"experiment": canonical_name(data["experiment"]), "seed": int(data["seed"]),
                "env_id": env_of(data), "level": data["eval_level"], "movers": bool(data.get("movers", True)),
                "provenance": prov if isinstance(prov, dict) else None,
                "evaluations": sorted(evaluations, key=lambda e: e["milestone"])}
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ValueError(f"result file {path} is not a {SUITE} result (missing or bad field: "
                         f"{type(exc).__name__} {exc})") from None


def load_result(path: Path) -> dict:
    """A result file as a run: experiment (canonical name), seed, env id, movers, provenance, evaluations per
    milestone; ``ValueError`` naming the file when it is not one."""
    return _as_run(path, read_json(path))


def load_runs_of(results_dir: str | Path = RESULTS_DIR, on_error: OnError | None = None,
                 warn_with=warn) -> dict[str, list[dict]]:
    """{experiment: [run per seed]} from ``<results_dir>/quad_top_level/*.json``.

    An unusable file raises ``ValueError`` naming it, or is handed to ``on_error`` and left
    out. A row whose files name different env ids is split, ``<row> [<env id>]``
    (``tables.suites.split_by_env``; ``warn_with`` gets its warning)."""
    groups: dict[str, list[dict]] = defaultdict(list)
    for path in sorted((Path(results_dir) / SUITE).glob("*.json")):
        run = load_checked(path, _as_run, on_error)
        if run is not None:
            groups[run["experiment"]].append(run)
    return split_by_env(dict(groups), env_of, where=SUITE, warn_with=warn_with)


def split_rows(groups: dict[str, list[dict]], name: str) -> list[tuple[str, str]]:
    """[(row, env id)] of the rows ``name`` was split into because its files name different env ids."""
    return [(row, row[len(name) + 2:-1]) for row in groups if row.startswith(name + " [") and row.endswith("]")]


def expand(groups: dict[str, list[dict]], names: list[str]) -> list[str]:
    """``names`` present in ``groups``, each split row in the place of the row it came from."""
    return [row for n in names for row in ([n] if n in groups else [r for r, _ in split_rows(groups, n)])]


def load_run_folder(run: Path) -> list[dict]:
    """A finished ``navzoo train`` run folder's milestone evaluations (and its weight average's) as runs."""
    from omegaconf import OmegaConf

    cfg = OmegaConf.load(run / "config.yaml")
    evaluations = json.loads((run / "evaluations.json").read_text())
    movers = bool(OmegaConf.select(cfg, "env.kwargs.movers", default=True))  # the env's default: level 4 has movers
    raw = {"experiment": str(cfg.name), "seed": int(cfg.seed), "env_id": str(cfg.env.id),
           "level": cfg.agent.evaluation.level, "movers": movers, "evaluations": evaluations,
           "provenance": _run_provenance(run, str(cfg.env.id))}
    averaged = [{**e["averaged"], **{k: e[k] for k in ("milestone", "at_episode", "at_step")}}
                for e in evaluations if "averaged" in e]
    if not averaged:
        return [raw]
    return [raw, {**raw, "experiment": raw["experiment"] + AVERAGED_SUFFIX, "evaluations": averaged}]


def _run_provenance(run: Path, env_id: str) -> dict:
    """The run folder's ``provenance.json`` (the code that trained and evaluated it).

    A folder without one (it predates provenance) gets this process's versions with the git
    state unknown (``None``): the collecting tree's state says nothing about the training's."""
    path = run / "provenance.json"
    if path.is_file():
        try:
            data = read_json(path)
        except ValueError:
            data = None
        if isinstance(data, dict):
            return data
    return {**provenance(env_id), "git_commit": None, "git_dirty": None,
            "note": "the run folder has no provenance.json: versions of the collecting process, git state unknown"}


def finished(run: Path) -> bool:
    """Whether the run's evaluations reached the last milestone of its config."""
    from omegaconf import OmegaConf

    ev = run / "evaluations.json"
    if not ev.is_file():
        return False
    milestones = OmegaConf.select(OmegaConf.load(run / "config.yaml"), "agent.evaluation.milestones")
    return bool(milestones) and any(e["milestone"] == milestones[-1] for e in json.loads(ev.read_text()))


def result_file(run: dict) -> dict:
    """A leaderboard-format result: one cell per milestone, raw outcomes success / failure, and the run's
    ``provenance`` when it has one."""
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
            "note": f"success on the top level{world} after N training episodes (evaluator, seeds from 5,000,000)",
            **({"provenance": run["provenance"]} if run.get("provenance") else {})}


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
    return dirty_name(text, seed_runs)


def _cell(groups: dict[str, list[dict]], name: str) -> str:
    """A headline cell: the row pooled, or, when its files name different env ids, each env id's apart."""
    if name in groups:
        return _headline_cell(groups[name])
    split = split_rows(groups, name)
    if split:
        return "not pooled: " + "; ".join(f"{_headline_cell(groups[row])} on {env}" for row, env in split)
    return "-"


def headline_table(groups: dict[str, list[dict]]) -> str:
    """GRU-A3C + CL / GRU-A3C / A3C after 5,000 episodes, one row per world (pooled over every seed),
    and the no-movers row again on the seeds all three columns share."""
    lines = [f"| world (success on level 4 after {FINAL:,} episodes) | GRU-A3C + CL | GRU-A3C | A3C |",
             "|---|---|---|---|"]
    for world, names in WORLDS.items():
        lines.append(f"| {world} | " + " | ".join(_cell(groups, n) for n in names) + " |")
        present = [groups[n] for n in names if n in groups]
        shared = set.intersection(*({r["seed"] for r in rs} for rs in present)) if present else set()
        if any(len(rs) > len(shared) for rs in present) and shared:
            seeds = sorted(shared)
            contiguous = seeds == list(range(seeds[0], seeds[-1] + 1))
            label = f"seeds {seeds[0]}-{seeds[-1]}" if contiguous else f"seeds {seeds}"
            lines.append(f"| {world.split(' (')[0]}, {label} (shared by the three columns) | " + " | ".join(
                _headline_cell([r for r in groups.get(n, []) if r["seed"] in shared]) for n in names) + " |")
    for label, name in EXTRA_ROWS.items():
        if name in groups or split_rows(groups, name):
            lines.append(f"| {label} | {_cell(groups, name)} | - | - |")
    return "\n".join(lines)


def headline_rows(groups: dict[str, list[dict]]) -> list[str]:
    """The rows the headline table shows (split rows in the place of theirs)."""
    return expand(groups, [n for names in WORLDS.values() for n in names] + list(EXTRA_ROWS.values()))


def milestone_table(groups: dict[str, list[dict]], names: list[str]) -> str:
    """One row per experiment: seeds, then the pooled success at each milestone."""
    present = [n for n in names if n in groups]
    milestones = sorted({e["milestone"] for n in present for r in groups[n] for e in r["evaluations"]})
    lines = ["| experiment | seeds | " + " | ".join(f"after {m}" for m in milestones) + " |",
             "|---|---:|" + "---|" * len(milestones)]
    for n in present:
        rs = groups[n]
        world = "" if all(r.get("movers", True) for r in rs) else " (no movers)"
        lines.append(f"| {dirty_name(n + world, rs)} | {len(rs)} | "
                     + " | ".join(fmt_interval(pooled(rs, m)) for m in milestones) + " |")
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
    return save_figure(fig, path)


def _headline_with_notes(groups: dict[str, list[dict]]) -> str:
    notes = row_notes({n: groups[n] for n in headline_rows(groups)})
    return "\n".join([headline_table(groups), *(["", *notes] if notes else [])])


def headline(results_dir: str | Path = RESULTS_DIR, groups: dict[str, list[dict]] | None = None) -> str:
    """The headline table (for the README), with its footnotes when a row is split or marked dirty.

    ``groups``: :func:`load_runs_of` already read (else read here)."""
    return _headline_with_notes(load_runs_of(results_dir) if groups is None else groups)


def write(results_dir: str | Path = RESULTS_DIR, groups: dict[str, list[dict]] | None = None) -> Path:
    """``<results_dir>/tables/quad.md`` and ``<results_dir>/plots/quad_top_level_curve.png``.

    ``groups``: :func:`load_runs_of` already read (else read here)."""
    results_dir = Path(results_dir)
    groups = load_runs_of(results_dir) if groups is None else groups
    if not groups:
        raise ValueError(f"no result files under {results_dir / SUITE}")
    rows = expand(groups, ROWS) + expand(groups, [n + AVERAGED_SUFFIX for n in ROWS])
    notes = row_notes({n: groups[n] for n in rows})
    plot = plot_curves(groups, expand(groups, ROWS), results_dir / "plots" / f"{SUITE}_curve.png")
    episodes = len(next(iter(groups.values()))[0]["evaluations"][0]["successes"])
    text = "\n".join([
        "# QuadDepthAvoid: success on level 4 after N training episodes", "",
        f"Built by `navzoo leaderboard` from `results/{SUITE}/*.json`: success pooled over training seeds with a "
        f"95 % Wilson interval, {episodes} deterministic level-4 episodes per milestone and seed (evaluation seeds "
        "from 5,000,000). The paper reports 0.72 for GRU-A3C + CL after 5,000 episodes. The files name "
        "`QuadDepthAvoid-v0`; which rows were flown on v0's images and which on v1's is on the env's docs page "
        "(Versions).", "",
        "## Headline", "", _headline_with_notes(groups), "",
        "## Every canonical row", "",
        "`<row>_averaged`: the same runs' milestones played with their weight average "
        "(`weight_averaging`); training is unchanged.", "",
        milestone_table(groups, rows), "", *([*notes, ""] if notes else []),
        f"![success on level 4 vs training episodes](../plots/{plot.name})", ""])
    return write_table(results_dir / "tables" / "quad.md", text)


def collect(folders: list[Path], results_dir: str | Path = RESULTS_DIR) -> list[Path]:
    """Write the result files of finished run folders; returns their paths."""
    paths = []
    for folder in folders:
        if not finished(folder):
            raise ValueError(f"{folder}: its evaluations stop short of its config's last milestone (not finished)")
        for run in load_run_folder(folder):
            path = result_path(results_dir, SUITE, run["experiment"], run["seed"])
            paths.append(atomic_write_json(path, result_file(run), indent=2))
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
