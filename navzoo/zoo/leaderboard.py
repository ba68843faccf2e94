"""``navzoo leaderboard``: aggregate result files into ``benchmarks/LEADERBOARD.md`` and plots.

For each suite folder ``<results>/<suite>/`` and each experiment (row), the success rate
of every cell is aggregated over training seeds with rliable: the interquartile mean (IQM)
with a stratified-bootstrap 95 % confidence interval. With a single seed the interval is
the bootstrap over that seed's episodes (the mean, labelled as such), so a one-seed row
still shows its sampling uncertainty. The ``overall`` column aggregates all cells (cells
are the bootstrap strata). A second table gives collision and time-out rates (means).

Plots (``<results>/<suite>_success.png``): success rate vs obstacle count, one line per
agent with its interval, one panel per obstacle speed (cells named ``<speed>_n<count>``);
other suites (e.g. ``quad_levels``) get grouped bars per cell with the intervals.

Tables that are not success rates (the attitude estimators' MAE tables) are written by
their benchmark scripts as ``<results>/<name>.md`` starting with ``<!-- leaderboard -->``;
the leaderboard appends each of them after the suites, unchanged.
"""

from __future__ import annotations

import argparse
import json
import re
from collections import defaultdict
from pathlib import Path

import numpy as np

__all__ = ["load_results", "aggregate", "write_leaderboard", "main"]

_CELL = re.compile(r"^(?P<speed>[a-z]+)_n(?P<n>\d+)$")
TABLE_MARK = "<!-- leaderboard -->"  # first line of a results/*.md table the leaderboard includes as it is
_FAILURES = ("collision_rate", "out_of_bounds_rate", "flipped_rate", "timeout_rate")


def load_results(results_dir: str | Path) -> dict[str, dict[str, list[dict]]]:
    """{suite: {experiment: [result per seed]}} from ``<results_dir>/<suite>/*.json``.

    A JSON file without a ``suite`` key is another benchmark's record (``quad_select``'s
    candidate lists, say) and is left out; one with it must be a whole suite result."""
    out: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted(Path(results_dir).glob("*/*.json")):
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"result file {path} is not valid JSON: {exc}") from None
        if not isinstance(data, dict) or "suite" not in data:
            continue
        if not {"suite", "experiment", "seed", "cells"} <= data.keys():
            raise ValueError(f"result file {path} lacks suite/experiment/seed/cells")
        out[data["suite"]][data["experiment"]].append(data)
    return {s: dict(v) for s, v in out.items()}


def _interval(scores: np.ndarray, aggregate, reps: int, seed: int) -> tuple[float, float, float]:
    from rliable import library as rly

    # rliable's StratifiedBootstrap draws from numpy's global generator (its random_state
    # argument only reaches arch), so seed that, and restore it afterwards
    state = np.random.get_state()  # noqa: NPY002 (the legacy global generator is what rliable uses)
    np.random.seed(seed)  # noqa: NPY002
    try:
        point, ci = rly.get_interval_estimates({"x": scores}, lambda x: np.array([aggregate(x)]), reps=reps)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    return float(point["x"][0]), float(ci["x"][0, 0]), float(ci["x"][1, 0])


def aggregate(runs: list[dict], reps: int = 2000) -> dict:
    """Per-cell and overall success (point, low, high), rates and seed count for one experiment."""
    from rliable import metrics

    cells = list(runs[0]["cells"])
    n_seeds = len(runs)
    table: dict[str, tuple] = {}
    if n_seeds >= 2:
        per_seed = np.array([[r["cells"][c]["success_rate"] for c in cells] for r in runs])  # (seeds, cells)
        for j, c in enumerate(cells):
            table[c] = _interval(per_seed[:, j:j + 1], metrics.aggregate_iqm, reps, j)
        table["overall"] = _interval(per_seed, metrics.aggregate_iqm, reps, 99)
        label = "IQM over seeds"
    else:
        eps = [np.array([e["outcome"] == "success" for e in runs[0]["cells"][c]["raw"]], float) for c in cells]
        for j, c in enumerate(cells):
            table[c] = _interval(eps[j][:, None], metrics.aggregate_mean, reps, j)
        n = min(len(e) for e in eps)
        table["overall"] = _interval(np.stack([e[:n] for e in eps], 1), metrics.aggregate_mean, reps, 99)
        label = "mean, CI over episodes (1 seed)"
    rates = {c: {k: float(np.mean([r["cells"][c].get(k, 0.0) for r in runs])) for k in _FAILURES
                 if any(k in r["cells"][c] for r in runs)} for c in cells}
    return {"cells": cells, "success": table, "rates": rates, "seeds": n_seeds, "label": label,
            "episodes": runs[0].get("episodes_per_cell")}


def _fmt(p: tuple) -> str:
    return f"{p[0]:.2f} [{p[1]:.2f}, {p[2]:.2f}]"


def _all_cells(aggs: dict[str, dict]) -> list[str]:
    """Every cell of a suite in order of first appearance (experiments may lack some, e.g. stopped runs)."""
    return list(dict.fromkeys(c for agg in aggs.values() for c in agg["cells"]))


def markdown_row(name: str, agg: dict, cells: list[str] | None = None) -> str:
    """One leaderboard row: experiment, seeds, success per cell ("-" where it has none), overall."""
    cells = " | ".join(_fmt(agg["success"][c]) if c in agg["success"] else "-" for c in (cells or agg["cells"]))
    return f"| {name} | {agg['seeds']} | {cells} | {_fmt(agg['success']['overall'])} |"


def _plot_bars(suite: str, aggs: dict[str, dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = _all_cells(aggs)
    width = 0.8 / len(aggs)
    fig, ax = plt.subplots(figsize=(max(5.0, 1.5 * len(cells) + 2), 4))
    for k, (name, agg) in enumerate(aggs.items()):
        pts = np.array([agg["success"].get(c, (np.nan, np.nan, np.nan)) for c in cells], dtype=float)
        xs = np.arange(len(cells)) + (k - (len(aggs) - 1) / 2) * width
        ax.bar(xs, pts[:, 0], width, yerr=[pts[:, 0] - pts[:, 1], pts[:, 2] - pts[:, 0]], capsize=3,
               label=f"{name} ({agg['seeds']} seed{'s' if agg['seeds'] > 1 else ''})")
    ax.set_xticks(np.arange(len(cells)), cells)
    ax.set_title(suite)
    ax.set_ylabel("success rate (95% CI)")
    ax.set_ylim(0.0, 1.02)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot(suite: str, aggs: dict[str, dict], path: Path) -> Path:
    parsed = [(_CELL.match(c), c) for c in next(iter(aggs.values()))["cells"]]
    if not all(m for m, _ in parsed):
        return _plot_bars(suite, aggs, path)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = list(dict.fromkeys(m["speed"] for m, _ in parsed))
    fig, axes = plt.subplots(1, len(speeds), figsize=(5 * len(speeds), 4), sharey=True, squeeze=False)
    for ax, speed in zip(axes[0], speeds):
        cells = [(int(m["n"]), c) for m, c in parsed if m["speed"] == speed]
        for name, agg in aggs.items():
            xs = [n for n, _ in cells]
            pts = np.array([agg["success"][c] for _, c in cells])
            ax.errorbar(xs, pts[:, 0], yerr=[pts[:, 0] - pts[:, 1], pts[:, 2] - pts[:, 0]], marker="o", capsize=3,
                        label=f"{name} ({agg['seeds']} seed{'s' if agg['seeds'] > 1 else ''})")
        ax.set_title(f"{suite}: {speed} obstacle speed")
        ax.set_xlabel("dynamic obstacles")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("success rate (95% CI)")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_leaderboard(results_dir: str | Path = "benchmarks/results",
                      out: str | Path = "benchmarks/LEADERBOARD.md", reps: int = 2000) -> Path:
    """Write the Markdown leaderboard and one plot per suite; returns the Markdown path."""
    results_dir, out = Path(results_dir), Path(out)
    suites = load_results(results_dir)
    if not suites and not any(p.read_text().startswith(TABLE_MARK) for p in results_dir.glob("*.md")):
        raise ValueError(f"no result files under {results_dir}/<suite>/*.json; run navzoo evaluate first")
    lines = ["# navzoo leaderboard", "",
             "Built by `navzoo leaderboard` from `benchmarks/results/<suite>/*.json`. Success rate per cell with a "
             "95 % confidence interval: IQM over training seeds with stratified bootstrap (rliable); rows with one "
             "seed show the mean with a bootstrap interval over episodes. Evaluation seeds are disjoint from "
             "training seeds.", ""]
    for suite, experiments in sorted(suites.items()):
        aggs = {name: aggregate(runs, reps) for name, runs in sorted(experiments.items())}
        first = next(iter(aggs.values()))
        every = _all_cells(aggs)
        lines += [f"## {suite}", "", f"{first['episodes']} episodes per cell and seed.", "",
                  "| agent | seeds | " + " | ".join(every) + " | overall |",
                  "|---|---:|" + "---|" * (len(every) + 1)]
        lines += [markdown_row(name, agg, every) for name, agg in aggs.items()]
        present = [k for k in _FAILURES if any(k in agg["rates"][c] for agg in aggs.values() for c in agg["cells"])]
        kinds = [k for k in present if k in ("collision_rate", "timeout_rate")
                 or any(agg["rates"][c].get(k, 0.0) > 0 for agg in aggs.values() for c in agg["cells"])]
        if kinds:
            label = " / ".join(k.removesuffix("_rate").replace("_", " ") for k in kinds)
            lines += ["", f"Failure rates per cell, {label} (mean over seeds):", "",
                      "| agent | " + " | ".join(every) + " |", "|---|" + "---|" * len(every)]
            for name, agg in aggs.items():
                cells = " | ".join(" / ".join(f"{agg['rates'][c].get(k, 0.0):.2f}" for k in kinds)
                                   if c in agg["rates"] else "-" for c in every)
                lines.append(f"| {name} | {cells} |")
        notes = {name: runs[0]["note"] for name, runs in sorted(experiments.items()) if runs[0].get("note")}
        if notes:
            lines += ["", "Notes:", ""] + [f"- `{name}`: {note}" for name, note in notes.items()]
        plot = _plot(suite, aggs, results_dir / f"{suite}_success.png")
        rel = plot.relative_to(out.parent) if plot.is_relative_to(out.parent) else plot
        lines += ["", f"![{suite} success rate]({rel.as_posix()})"]
        lines.append("")
    for table in sorted(results_dir.glob("*.md")):  # estimator tables written by benchmarks/ scripts
        text = table.read_text()
        if text.startswith(TABLE_MARK):
            lines += [text[len(TABLE_MARK):].strip(), ""]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="navzoo leaderboard", description=__doc__.splitlines()[0])
    p.add_argument("--results", default="benchmarks/results")
    p.add_argument("--out", default="benchmarks/LEADERBOARD.md")
    p.add_argument("--reps", type=int, default=2000, help="bootstrap repetitions")
    args = p.parse_args(argv)
    try:
        path = write_leaderboard(args.results, args.out, args.reps)
    except ValueError as exc:
        raise SystemExit(f"navzoo leaderboard: {exc}") from None
    print(f"leaderboard written to {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
