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

Pooling rules (provenance, ``navzoo.zoo.provenance``): a row pools only files of one env id
(a row whose files name several is split into ``<row> [<env id>]`` rows, with a footnote
and a warning), and a row with any file made from a git tree with uncommitted changes is
marked ``†`` with a footnote naming the seeds. Files without provenance (landed before it)
count by their own ``env_id`` and as not dirty.
"""

from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path

import numpy as np

from navzoo.zoo.provenance import env_of, is_dirty
from navzoo.zoo.results import OnError, canonical_name, load_checked, warn
from navzoo.zoo.tables.output import save_figure
from navzoo.zoo.tables.stats import bootstrap_interval, fmt_interval, iqm

__all__ = ["load_results", "check_suite_result", "split_by_env", "dirty_name", "row_notes", "aggregate",
           "markdown_row", "suite_section", "plot_suite", "FAILURES", "DIRTY"]

_CELL = re.compile(r"^(?P<speed>[a-z]+)_n(?P<n>\d+)$")
FAILURES = ("collision_rate", "out_of_bounds_rate", "flipped_rate", "timeout_rate")


def check_suite_result(path: Path, data) -> dict | None:
    """``data`` if it is a whole suite result, None if it is another record (no ``suite`` key); else ``ValueError``.

    A suite result needs ``suite``, ``experiment`` (strings), an integer ``seed`` and
    non-empty ``cells``, each with a ``success_rate`` in [0, 1] and its episodes (``raw``, a
    list of records with an ``outcome``)."""
    if not isinstance(data, dict) or "suite" not in data:
        return None
    missing = [k for k in ("suite", "experiment", "seed", "cells") if k not in data]
    if missing:
        raise ValueError(f"result file {path} lacks suite/experiment/seed/cells (no {', '.join(missing)})")
    if not isinstance(data["suite"], str) or not isinstance(data["experiment"], str):
        raise ValueError(f"result file {path}: suite and experiment must be strings")
    if not isinstance(data["seed"], int) or isinstance(data["seed"], bool):
        raise ValueError(f"result file {path}: seed {data['seed']!r} is not an integer")
    cells = data["cells"]
    if not isinstance(cells, dict) or not cells:
        raise ValueError(f"result file {path}: cells must be a non-empty mapping")
    for name, cell in cells.items():
        rate = cell.get("success_rate") if isinstance(cell, dict) else None
        if not isinstance(rate, int | float) or isinstance(rate, bool) or not 0.0 <= rate <= 1.0:
            raise ValueError(f"result file {path}: cell {name!r} has no success_rate in [0, 1]")
        raw = cell.get("raw")
        if not isinstance(raw, list) or not all(isinstance(e, dict) and isinstance(e.get("outcome"), str)
                                                for e in raw):
            raise ValueError(f"result file {path}: cell {name!r} has no episode list (raw records with an outcome)")
    return data


def load_results(results_dir: str | Path, on_error: OnError | None = None,
                 warn_with=warn) -> dict[str, dict[str, list[dict]]]:
    """{suite: {experiment: [result per seed]}} from ``<results_dir>/<suite>/*.json``, rows under canonical names.

    A JSON file without a ``suite`` key is another record (a benchmark's) and is left out;
    one with it must be a whole suite result (:func:`check_suite_result`). A file that is
    not (not JSON, or lacking a field) raises ``ValueError`` naming it, or, with
    ``on_error`` (``navzoo.zoo.results.SkippedFiles``), is skipped. Two files for the same
    row and seed raise. A row whose files name different env ids (their provenance, or a
    legacy file's ``env_id``) is not pooled: :func:`split_by_env` makes one row per env id (its warning goes
    to ``warn_with``)."""
    out: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    seen: dict[tuple, Path] = {}
    for path in sorted(Path(results_dir).glob("*/*.json")):
        data = load_checked(path, check_suite_result, on_error)
        if data is None:
            continue
        name = canonical_name(data["experiment"])
        key = (data["suite"], name, int(data["seed"]))
        if key in seen:
            raise ValueError(f"result files {seen[key]} and {path} are both a seed {key[2]} of {name} on {key[0]}")
        seen[key] = path
        out[data["suite"]][name].append(data)
    return {suite: split_by_env(dict(rows), env_of, where=suite, warn_with=warn_with) for suite, rows in out.items()}


def split_by_env(rows: dict[str, list], env, where: str = "", warn_with=warn) -> dict[str, list]:
    """Rows pooled only over files of one env id: a row whose files name several becomes one row per env id,
    ``<row> [<env id>]`` (``[env unknown]`` for files that name none), with a warning naming them.

    ``env``: the env id of one item of a row (:func:`navzoo.zoo.provenance.env_of` of a result file)."""
    out: dict[str, list] = {}
    for name, items in rows.items():
        by_env: dict[str | None, list] = {}
        for item in items:
            by_env.setdefault(env(item), []).append(item)
        if len(by_env) == 1:
            out[name] = items
            continue
        envs = sorted(by_env, key=lambda e: (e is None, e or ""))
        warn_with(f"navzoo leaderboard: {where + ': ' if where else ''}row {name} not pooled: its result files name "
                  "different envs (" + "; ".join(f"{_env_label(e)}: {_seeds(by_env[e])}" for e in envs)
                  + "); one row per env id")
        for e in envs:
            out[f"{name} [{_env_label(e)}]"] = by_env[e]
    return out


def _env_label(env_id: str | None) -> str:
    return env_id or "env unknown"


def _seeds(items: list) -> str:
    """``seed 2`` or ``seeds 0, 1``."""
    seeds = sorted(int(i["seed"]) for i in items)
    return f"seed{'s' * (len(seeds) > 1)} " + ", ".join(map(str, seeds))


DIRTY = "\u2020"  # the dagger marking rows built from a dirty tree


def dirty_name(name: str, runs: list[dict]) -> str:
    """``name``, with `` †`` when any of its files was made from a git tree with uncommitted changes."""
    return f"{name} {DIRTY}" if any(is_dirty(r) for r in runs) else name


def row_notes(experiments: dict[str, list[dict]]) -> list[str]:
    """Footnotes of a table: the rows split by env id, the rows marked dirty (empty when none)."""
    notes = []
    split = [n for n, runs in experiments.items() if n.endswith("]") and " [" in n
             and n.rsplit(" [", 1)[1][:-1] == _env_label(env_of(runs[0]))]
    if split:
        notes.append("Not pooled: " + ", ".join(f"`{n}`" for n in split) + " (a row's result files name different "
                     "env ids, so each env id is a row of its own).")
    dirty = {n: runs for n, runs in experiments.items() if any(is_dirty(r) for r in runs)}
    if dirty:
        notes.append(f"{DIRTY} built from a git tree with uncommitted changes (provenance `git_dirty`): " + "; ".join(
            f"`{n}` {_seeds([r for r in runs if is_dirty(r)])}"
            + _commits([r for r in runs if is_dirty(r)]) for n, runs in dirty.items()) + ".")
    return [line for i, note in enumerate(notes) for line in ([""] if i else []) + [note]]  # paragraphs


def _commits(runs: list[dict]) -> str:
    commits = sorted({str(r["provenance"].get("git_commit"))[:10] for r in runs if r["provenance"].get("git_commit")})
    return f" (commit {', '.join(commits)})" if commits else ""


def aggregate(runs: list[dict], reps: int = 2000) -> dict:
    """Per-cell and overall success (point, low, high), rates and seed count for one experiment."""
    from rliable import metrics

    cells = list(runs[0]["cells"])
    n_seeds = len(runs)
    table: dict[str, tuple] = {}
    if n_seeds >= 2:
        per_seed = np.array([[r["cells"][c]["success_rate"] for c in cells] for r in runs])  # (seeds, cells)
        for j, c in enumerate(cells):
            table[c] = bootstrap_interval(per_seed[:, j:j + 1], iqm, reps, j)
        table["overall"] = bootstrap_interval(per_seed, iqm, reps, 99)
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
    lines += [markdown_row(dirty_name(name, experiments[name]), agg, every) for name, agg in aggs.items()]
    footnotes = row_notes({name: experiments[name] for name in aggs})
    if footnotes:
        lines += ["", *footnotes]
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
            lines.append(f"| {dirty_name(name, experiments[name])} | {cells} |")
    notes = {name: runs[0]["note"] for name, runs in experiments.items() if runs[0].get("note")}
    if notes and failures:
        lines += ["", "Notes:", ""] + [f"- `{name}`: {note}" for name, note in notes.items()]
    if image:
        lines += ["", f"![{suite} success rate]({image})"]
    return [*lines, ""]


def plot_suite(suite: str, aggs: dict[str, dict], path: Path) -> Path:
    """Success per cell with the intervals: lines over obstacle count (``<speed>_n<count>`` cells) or bars."""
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
    return save_figure(fig, path)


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
    return save_figure(fig, path)
