"""Suite tables: success per cell over training seeds with rliable intervals, failure rates, a plot.

For each suite folder ``<results>/<suite>/`` and each experiment (row), the success rate of
every cell is aggregated over training seeds with rliable: the interquartile mean (IQM) with
a stratified-bootstrap 95 % confidence interval. With a single seed the interval is the
bootstrap over that seed's episodes (the mean, labelled as such), so a one-seed row still
shows its sampling uncertainty. The ``overall`` column aggregates all cells (cells are the
bootstrap strata). A second table gives the failure rates (means over seeds).

Plots: success vs obstacle count, one line per agent with its interval, one panel per
obstacle speed, for suites whose cells are named ``<speed>_n<count>`` (``nav_paper``);
grouped bars per cell with the intervals for the others (``quad_levels``).
"""

from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path

import numpy as np

from navzoo.zoo.results import canonical_name, read_json
from navzoo.zoo.tables.stats import bootstrap_interval, fmt_interval

__all__ = ["load_results", "aggregate", "markdown_row", "suite_section", "plot_suite", "FAILURES"]

_CELL = re.compile(r"^(?P<speed>[a-z]+)_n(?P<n>\d+)$")
FAILURES = ("collision_rate", "out_of_bounds_rate", "flipped_rate", "timeout_rate")


def load_results(results_dir: str | Path) -> dict[str, dict[str, list[dict]]]:
    """{suite: {experiment: [result per seed]}} from ``<results_dir>/<suite>/*.json``, rows under canonical names.

    A JSON file without a ``suite`` key is another record (a benchmark's) and is left out;
    one with it must be a whole suite result. Two files for the same row and seed raise."""
    out: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    seen: dict[tuple, Path] = {}
    for path in sorted(Path(results_dir).glob("*/*.json")):
        data = read_json(path)
        if not isinstance(data, dict) or "suite" not in data:
            continue
        if not {"suite", "experiment", "seed", "cells"} <= data.keys():
            raise ValueError(f"result file {path} lacks suite/experiment/seed/cells")
        name = canonical_name(data["experiment"])
        key = (data["suite"], name, int(data["seed"]))
        if key in seen:
            raise ValueError(f"result files {seen[key]} and {path} are both a seed {key[2]} of {name} on {key[0]}")
        seen[key] = path
        out[data["suite"]][name].append(data)
    return {s: dict(v) for s, v in out.items()}


def aggregate(runs: list[dict], reps: int = 2000) -> dict:
    """Per-cell and overall success (point, low, high), rates and seed count for one experiment."""
    from rliable import metrics

    cells = list(runs[0]["cells"])
    n_seeds = len(runs)
    table: dict[str, tuple] = {}
    if n_seeds >= 2:
        per_seed = np.array([[r["cells"][c]["success_rate"] for c in cells] for r in runs])  # (seeds, cells)
        for j, c in enumerate(cells):
            table[c] = bootstrap_interval(per_seed[:, j:j + 1], metrics.aggregate_iqm, reps, j)
        table["overall"] = bootstrap_interval(per_seed, metrics.aggregate_iqm, reps, 99)
        label = "IQM over seeds"
    else:
        eps = [np.array([e["outcome"] == "success" for e in runs[0]["cells"][c]["raw"]], float) for c in cells]
        for j, c in enumerate(cells):
            table[c] = bootstrap_interval(eps[j][:, None], metrics.aggregate_mean, reps, j)
        n = min(len(e) for e in eps)
        table["overall"] = bootstrap_interval(np.stack([e[:n] for e in eps], 1), metrics.aggregate_mean, reps, 99)
        label = "mean, CI over episodes (1 seed)"
    rates = {c: {k: float(np.mean([r["cells"][c].get(k, 0.0) for r in runs])) for k in FAILURES
                 if any(k in r["cells"][c] for r in runs)} for c in cells}
    return {"cells": cells, "success": table, "rates": rates, "seeds": n_seeds, "label": label,
            "episodes": runs[0].get("episodes_per_cell")}


def all_cells(aggs: dict[str, dict]) -> list[str]:
    """Every cell of a suite in order of first appearance (experiments may lack some, e.g. stopped runs)."""
    return list(dict.fromkeys(c for agg in aggs.values() for c in agg["cells"]))


def markdown_row(name: str, agg: dict, cells: list[str] | None = None) -> str:
    """One row: experiment, seeds, success per cell ("-" where it has none), overall."""
    cells = " | ".join(fmt_interval(agg["success"][c]) if c in agg["success"] else "-" for c in (cells or agg["cells"]))
    return f"| {name} | {agg['seeds']} | {cells} | {fmt_interval(agg['success']['overall'])} |"


def suite_section(suite: str, experiments: dict[str, list[dict]], aggs: dict[str, dict], image: str | None,
                  heading: str = "##", failures: bool = True) -> list[str]:
    """The Markdown of one suite: success table, failure rates, notes, and ``image`` (a link) when given."""
    first = next(iter(aggs.values()))
    every = all_cells(aggs)
    lines = [f"{heading} {suite}", "", f"{first['episodes']} episodes per cell and seed.", "",
             "| agent | seeds | " + " | ".join(every) + " | overall |", "|---|---:|" + "---|" * (len(every) + 1)]
    lines += [markdown_row(name, agg, every) for name, agg in aggs.items()]
    present = [k for k in FAILURES if any(k in agg["rates"][c] for agg in aggs.values() for c in agg["cells"])]
    kinds = [k for k in present if k in ("collision_rate", "timeout_rate")
             or any(agg["rates"][c].get(k, 0.0) > 0 for agg in aggs.values() for c in agg["cells"])]
    if kinds and failures:
        label = " / ".join(k.removesuffix("_rate").replace("_", " ") for k in kinds)
        lines += ["", f"Failure rates per cell, {label} (mean over seeds):", "",
                  "| agent | " + " | ".join(every) + " |", "|---|" + "---|" * len(every)]
        for name, agg in aggs.items():
            cells = " | ".join(" / ".join(f"{agg['rates'][c].get(k, 0.0):.2f}" for k in kinds)
                               if c in agg["rates"] else "-" for c in every)
            lines.append(f"| {name} | {cells} |")
    notes = {name: runs[0]["note"] for name, runs in experiments.items() if runs[0].get("note")}
    if notes and failures:
        lines += ["", "Notes:", ""] + [f"- `{name}`: {note}" for name, note in notes.items()]
    if image:
        lines += ["", f"![{suite} success rate]({image})"]
    return [*lines, ""]


def plot_suite(suite: str, aggs: dict[str, dict], path: Path) -> Path:
    """Success per cell with the intervals: lines over obstacle count (``<speed>_n<count>`` cells) or bars."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return _plot(suite, aggs, path)


def _plot_bars(suite: str, aggs: dict[str, dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = all_cells(aggs)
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
