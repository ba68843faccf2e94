"""Navigation on the estimated pose (paper 002 in the nav env): the shipped TD3 with true, SLAM and odometry pose.

Data: three result files of ``navzoo evaluate`` on the ``nav_slam`` suite (the ``nav_paper``
cells with 12 poles as landmarks) for one checkpoint, each with ``--wrapper
slam:pose_source=MODE`` (``navzoo.wrappers.SlamPose``), MODE in ``true``, ``slam`` and
``odometry``: ``results/nav_slam/<experiment>+slam.pose_source=<MODE>__seed<k>.json``. The
three runs see the same worlds (the suite's episode seeds) and the same noise streams (the
wrapper's generator is seeded from the episode seed), so episodes pair by (cell, seed).

Table (``results/tables/nav_slam.md``, written by ``navzoo leaderboard`` when the three files
exist): per cell and pooled over the cells, the success rate of each pose source; the paired
difference in success (SLAM minus true, odometry minus true) with its 95 % Student-t interval
over the paired episodes (``tables.slam.paired_interval``); the pose RMSE over the episode and
the final position error of the SLAM and the odometry pose. The issue's target: a success drop
from true to SLAM pose of at most 0.05.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from navzoo.zoo.provenance import is_dirty
from navzoo.zoo.results import RESULTS_DIR, OnError, load_checked
from navzoo.zoo.tables.output import save_figure, write_table
from navzoo.zoo.tables.slam import paired_interval

__all__ = ["MODES", "SUITE", "TARGET_DROP", "FIGURE", "load", "pairs", "table", "headline", "headline_line", "plot",
           "write"]

SUITE = "nav_slam"
MODES = ("true", "slam", "odometry")
EXPERIMENT = "nav_td3"
TARGET_DROP = 0.05
FIGURE = "nav_slam_success.png"


def _file(results_dir: Path, experiment: str, mode: str, seed: int = 0) -> Path:
    return results_dir / SUITE / f"{experiment}+slam.pose_source={mode}__seed{seed}.json"


def _check(path: Path, data) -> dict:
    if not isinstance(data, dict) or not isinstance(data.get("cells"), dict) or not data["cells"]:
        raise ValueError(f"{path}: not a result file with cells")
    for name, cell in data["cells"].items():
        raw = cell.get("raw") if isinstance(cell, dict) else None
        if not isinstance(raw, list) or not all(isinstance(r, dict) and "seed" in r and "outcome" in r for r in raw):
            raise ValueError(f"{path}: cell {name!r} has no per-episode records (raw) with seed and outcome")
    return data


def load(results_dir: str | Path = RESULTS_DIR, experiment: str = EXPERIMENT, seed: int = 0,
         on_error: OnError | None = None) -> dict[str, dict] | None:
    """The three result files by mode, or None when one is missing (or unusable with ``on_error``)."""
    results_dir = Path(results_dir)
    out = {}
    for mode in MODES:
        path = _file(results_dir, experiment, mode, seed)
        if not path.is_file():
            return None
        data = load_checked(path, _check, on_error)
        if data is None:
            return None
        out[mode] = data
    return out


def pairs(runs: dict[str, dict], cell: str | None = None) -> dict[str, list[dict]]:
    """Per mode, the episode records of ``cell`` (all cells when None) present in every mode, in one order."""
    cells = [cell] if cell is not None else sorted(set.intersection(*(set(r["cells"]) for r in runs.values())))
    out = {mode: [] for mode in runs}
    for name in cells:
        by_seed = {mode: {r["seed"]: r for r in runs[mode]["cells"][name]["raw"]} for mode in runs}
        for s in sorted(set.intersection(*(set(d) for d in by_seed.values()))):
            for mode in runs:
                out[mode].append(by_seed[mode][s])
    return out


def _success(records: list[dict]) -> np.ndarray:
    return np.array([r["outcome"] == "success" for r in records], dtype=float)


def _mean(records: list[dict], key: str) -> float:
    vals = [r.get(key) for r in records]
    vals = [v for v in vals if isinstance(v, (int, float)) and math.isfinite(v)]
    return float(np.mean(vals)) if vals else math.nan


def _fmt(x: float, nd: int = 3) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{nd}f}"


def _diff(d: tuple) -> str:
    mean, low, high, n = d
    if n == 0:
        return "-"
    if not math.isfinite(low):
        return f"{mean:+.3f}"
    return f"{mean:+.3f} [{low:+.3f}, {high:+.3f}]"


def _row(name: str, p: dict[str, list[dict]]) -> str:
    succ = {m: _success(p[m]) for m in MODES}
    cells = [name, str(len(succ["true"]))] + [_fmt(float(succ[m].mean())) if len(succ[m]) else "-" for m in MODES]
    cells += [_diff(paired_interval(succ[m], succ["true"])) for m in ("slam", "odometry")]
    for m in ("slam", "odometry"):
        cells += [_fmt(_mean(p[m], "slam_pose_rmse")), _fmt(_mean(p[m], "slam_final_position_error"))]
    return "| " + " | ".join(cells) + " |"


def table(runs: dict[str, dict]) -> str:
    """The per-cell and pooled table (markdown)."""
    cells = sorted(set.intersection(*(set(r["cells"]) for r in runs.values())))
    lines = ["| cell | episodes | success, true pose | SLAM pose | odometry pose | SLAM minus true | "
             "odometry minus true | SLAM pose RMSE (m) | SLAM final error (m) | odometry pose RMSE (m) | "
             "odometry final error (m) |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    lines += [_row(c, pairs(runs, c)) for c in cells]
    lines.append(_row("**all cells**", pairs(runs)))
    return "\n".join(lines)


def headline(runs: dict[str, dict]) -> str:
    """The README block: the headline sentence and the pooled row of the table."""
    rows = table(runs).splitlines()
    return headline_line(runs) + ".\n\n" + "\n".join(rows[:2] + rows[-1:])


def headline_line(runs: dict[str, dict]) -> str:
    """One line: the pooled success drop from true to SLAM pose with its interval, against the target."""
    p = pairs(runs)
    mean, low, high, n = paired_interval(_success(p["true"]), _success(p["slam"]))
    verdict = "meets" if math.isfinite(high) and high <= TARGET_DROP else "does not meet"
    return (f"success drop from true to SLAM pose {mean:+.3f} [{low:+.3f}, {high:+.3f}] over {n} paired episodes "
            f"({verdict} the target <= {TARGET_DROP:g} with its interval); odometry-only drop "
            f"{float(_success(p['true']).mean() - _success(p['odometry']).mean()):+.3f}")


def plot(runs: dict[str, dict], path: Path) -> Path:
    """Success per cell for the three pose sources (bars with 95 % Wilson intervals), as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from navzoo.zoo.tables.stats import wilson

    cells = sorted(set.intersection(*(set(r["cells"]) for r in runs.values())))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(cells) + 2), 3.6))
    width = 0.8 / len(MODES)
    for i, mode in enumerate(MODES):
        rates, lows, highs = [], [], []
        for c in cells:
            s = _success(pairs(runs, c)[mode])
            lo, hi = wilson(int(s.sum()), len(s))
            rates.append(s.mean() if len(s) else np.nan)
            lows.append(rates[-1] - lo)
            highs.append(hi - rates[-1])
        x = np.arange(len(cells)) + (i - (len(MODES) - 1) / 2) * width
        ax.bar(x, rates, width, yerr=[lows, highs], capsize=2, label=f"{mode} pose")
    ax.set_xticks(np.arange(len(cells)), cells, rotation=30, ha="right")
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1)
    ax.legend(frameon=False, fontsize=8)
    ax.set_title("TD3 on nav_slam: goal slots from the true, SLAM or odometry pose", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def write(results_dir: str | Path = RESULTS_DIR, runs: dict[str, dict] | None = None,
          on_error: OnError | None = None) -> Path | None:
    """``<results_dir>/tables/nav_slam.md``, or None when the three files are not all there."""
    results_dir = Path(results_dir)
    runs = runs if runs is not None else load(results_dir, on_error=on_error)
    if runs is None:
        return None
    some = runs["slam"]
    wrappers = some.get("extra_wrappers") or []
    spec = ", ".join(f"{k}={v}" for k, v in (wrappers[0] if wrappers else {}).items() if k != "_target_")
    dirty = [m for m in MODES if is_dirty(runs[m])]
    lines = [
        "# Navigation on the estimated pose (paper 002 in DynamicObstacleNav)", "",
        f"The shipped `{some.get('experiment', EXPERIMENT).split('+')[0]}` checkpoint "
        f"(`{some.get('agent', {}).get('path', '?')}`) on the `{SUITE}` suite, its observation's goal slots "
        "computed from the true pose, the PHD-SLAM pose (`navzoo.wrappers.SlamPose`, "
        f"{spec or 'defaults'}) or dead reckoning from the same noisy odometry. Episodes pair by seed across the "
        "three runs (the same worlds and noise streams); differences are paired, with 95 % Student-t intervals. "
        f"Target: a success drop from true to SLAM pose of at most {TARGET_DROP:g}. Built by `navzoo leaderboard` "
        f"from `results/{SUITE}/*.json`.", "",
        headline_line(runs) + ".", "", table(runs), "",
        f"![success per cell with the true, SLAM and odometry pose](../figures/{FIGURE})", "",
    ]
    plot(runs, results_dir / "figures" / FIGURE)
    if dirty:
        lines += [f"† made from a git tree with uncommitted changes: {', '.join(dirty)}", ""]
    return write_table(results_dir / "tables" / "nav_slam.md", "\n".join(lines))
