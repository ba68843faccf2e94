"""The exploration benchmark of paper 003: POMDP planner vs nearest-frontier vs random walk.

Data: the result files of ``navzoo evaluate --agent K --suite explore_rooms`` for K in
:data:`AGENTS`, ``results/explore_rooms/<K>__seed<k>.json`` (``results.result_path``;
``explore_rooms_small`` with ``suite=``). Cells ``rooms_10m``, ``rooms_15m``, ``office_20m``.
Every agent sees the same maps (the suite's episode seeds), so episodes pair by (cell, seed);
the tables use the episodes every agent has.

Written by ``navzoo leaderboard``: ``results/tables/explore_rooms.md`` and the figure
``results/figures/explore_coverage.png`` (coverage against path length and time).

Per cell and pooled over the cells, per agent: episodes and outcomes; the success rate
(``success`` = coverage reached 95 %); median and interquartile range (numpy's linear
percentiles) of the time and path length to 50, 90 and 95 % coverage over the episodes that
got there, with the count that never did; final coverage (median, IQR); mean map accuracy;
decision time per step (mean over all steps, i.e. weighted by episode length, and the
maximum; ms).

Paired differences (:data:`COMPARISONS`): POMDP minus frontier on the path to 90 %, each
planner minus random walk on the path to 50 %. The statistic is the mean of the per-pair
differences with a 95 % percentile bootstrap interval over pairs (``scipy.stats.bootstrap``,
:data:`REPS` resamples, generator seeded :data:`BOOTSTRAP_SEED`, so a rebuild gives the same
numbers). **Never-reached rule**: the primary figure uses only the pairs where both agents
reached the level (complete cases), and the table says how many pairs were dropped and which
agent did not get there. Substituting the episode's total path length would be a lower bound
that favours the agent that did not get there (an early collision would look like a fast
explorer), so it is shown only as a sensitivity column ("censored"); the outcome paragraph says
when it disagrees. The verdicts (:func:`decide`) use the primary figure, except where it is
undecided and the censored one is a valid one-sided bound: when only the second agent ever failed
(random walk never reaching 50 % while the planner did), the censored difference is at least the
true one, so a censored interval below 0 still shows the first agent ahead. How often each agent
got there at all is in the summary table. "Apart" means the paired interval excludes 0.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import ndimage

from navzoo.zoo.provenance import is_dirty
from navzoo.zoo.results import RESULTS_DIR, OnError, load_checked, result_path
from navzoo.zoo.tables.output import save_figure, write_table
from navzoo.zoo.tables.stats import fmt_difference
from navzoo.zoo.tables.suites import DIRTY

__all__ = ["SUITE", "AGENTS", "LEVELS", "COMPARISONS", "REPS", "BOOTSTRAP_SEED", "TARGET_SUCCESS",
           "TARGET_MAP_ACCURACY", "FIGURE", "load", "pairs", "quartiles", "paired_bootstrap", "paired_difference",
           "decide", "resample_curve", "table", "outcome", "provenance_line", "headline", "headline_line",
           "plot_curves", "plot_maps", "write"]

SUITE = "explore_rooms"
AGENTS = ("frontier", "pomdp", "random_walk")
LABELS = {"frontier": "frontier", "pomdp": "POMDP", "random_walk": "random walk"}
COLORS = {"frontier": "tab:blue", "pomdp": "tab:red", "random_walk": "tab:gray"}
LEVELS = ("50", "90", "95")
OUTCOMES = ("success", "collision", "timeout")
#: (a, b, "path" or "time", level): the paired differences a minus b
COMPARISONS = (("pomdp", "frontier", "path", "90"), ("frontier", "random_walk", "path", "50"),
               ("pomdp", "random_walk", "path", "50"))
REPS = 10_000
BOOTSTRAP_SEED = 0
TARGET_SUCCESS = 0.90
TARGET_MAP_ACCURACY = 0.98
FIGURE = "explore_coverage.png"
REQUIRED = ("seed", "outcome", "steps", "time", "path_length", "coverage", "time_to", "path_to", "coverage_curve",
            "map_accuracy", "decision_time_mean", "decision_time_max")
_TOTAL = {"path": "path_length", "time": "time"}  # the never-reached value of the censored column
_UNIT = {"path": "m", "time": "s"}


def _number_or_none(v) -> bool:
    return v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))


def _check(path: Path, data, suite: str = SUITE) -> dict:
    if not isinstance(data, dict) or not isinstance(data.get("cells"), dict) or not data["cells"]:
        raise ValueError(f"{path}: not a result file with cells (missing key 'cells')")
    if data.get("suite", suite) != suite:
        raise ValueError(f"{path}: a result of suite {data['suite']!r}, not {suite!r}")
    for name, cell in data["cells"].items():
        raw = cell.get("raw") if isinstance(cell, dict) else None
        if not isinstance(raw, list) or not raw:
            raise ValueError(f"{path}: cell {name!r} has no per-episode records (missing key 'raw')")
        for i, r in enumerate(raw):
            where = f"{path}: cell {name!r} episode {i}"
            if not isinstance(r, dict):
                raise ValueError(f"{where} is not a record")
            missing = [k for k in REQUIRED if k not in r]
            if missing:
                raise ValueError(f"{where} lacks key {missing[0]!r}" + (f" (and {missing[1:]})" * (len(missing) > 1)))
            if r["outcome"] not in OUTCOMES:
                raise ValueError(f"{where}: key 'outcome' is {r['outcome']!r}, not one of {list(OUTCOMES)}")
            for k in ("time_to", "path_to"):
                if not isinstance(r[k], dict) or any(lv not in r[k] or not _number_or_none(r[k][lv]) for lv in LEVELS):
                    raise ValueError(f"{where}: key {k!r} must map each of {list(LEVELS)} to a number or None")
            if any((r["time_to"][lv] is None) != (r["path_to"][lv] is None) for lv in LEVELS):
                raise ValueError(f"{where}: keys 'time_to' and 'path_to' disagree on which levels were reached")
            curve = r["coverage_curve"]
            if not isinstance(curve, dict) or any(k not in curve for k in ("time", "path", "coverage")):
                raise ValueError(f"{where}: key 'coverage_curve' must hold 'time', 'path' and 'coverage'")
            if not len(curve["coverage"]) == len(curve["time"]) == len(curve["path"]) > 0:
                raise ValueError(f"{where}: 'coverage_curve' lists differ in length or are empty")
    return data


def load(results_dir: str | Path = RESULTS_DIR, suite: str = SUITE, agents: tuple[str, ...] = AGENTS, seed: int = 0,
         on_error: OnError | None = None) -> dict[str, dict] | None:
    """The result files by agent, or None when one is missing (or unusable with ``on_error``)."""
    out = {}
    for agent in agents:
        path = result_path(results_dir, suite, agent, seed)
        if not path.is_file():
            return None
        data = load_checked(path, lambda p, d: _check(p, d, suite), on_error)
        if data is None:
            return None
        out[agent] = data
    return out


def _cells(runs: dict[str, dict]) -> list[str]:
    common = set.intersection(*(set(r["cells"]) for r in runs.values()))
    return [c for c in next(iter(runs.values()))["cells"] if c in common]  # the suite's order


def pairs(runs: dict[str, dict], cell: str | None = None) -> dict[str, list[dict]]:
    """Per agent, the episode records of ``cell`` (all cells when None) every agent has, in one (cell, seed) order."""
    out = {agent: [] for agent in runs}
    for name in [cell] if cell is not None else _cells(runs):
        by_seed = {a: {r["seed"]: r for r in runs[a]["cells"][name]["raw"]} for a in runs}
        for s in sorted(set.intersection(*(set(d) for d in by_seed.values()))):
            for a in runs:
                out[a].append(by_seed[a][s])
    return out


def quartiles(values) -> tuple[float, float, float, int]:
    """(median, 25th, 75th percentile, n) of the finite values (``nan`` for none)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return math.nan, math.nan, math.nan, 0
    med, q1, q3 = np.percentile(v, [50, 25, 75])
    return float(med), float(q1), float(q3), int(v.size)


def _to(r: dict, kind: str, level: str) -> float | None:
    v = r[f"{kind}_to"][level]
    return None if v is None or not math.isfinite(v) else float(v)


def paired_bootstrap(diff, reps: int = REPS, seed: int = BOOTSTRAP_SEED) -> tuple[float, float, float, int]:
    """(mean, low, high, n) of paired differences: 95 % percentile bootstrap over the pairs (``nan`` bounds
    for fewer than 2 pairs)."""
    from scipy.stats import bootstrap

    d = np.asarray(diff, dtype=float)
    if d.size == 0:
        return math.nan, math.nan, math.nan, 0
    if d.size < 2:
        return float(d.mean()), math.nan, math.nan, 1
    ci = bootstrap((d,), np.mean, n_resamples=reps, method="percentile", vectorized=True,
                   random_state=np.random.default_rng(seed)).confidence_interval
    return float(d.mean()), float(ci.low), float(ci.high), int(d.size)


def paired_difference(a: list[dict], b: list[dict], kind: str = "path", level: str = "90",
                      reps: int = REPS) -> dict:
    """``a - b`` of the ``kind`` (path or time) to ``level`` over paired records (one order, as :func:`pairs`).

    ``both``: (mean, low, high, n) over the pairs where both got there; ``censored``: the same over all
    pairs, a never-reached value replaced by the episode's total path length (or time); ``dropped``:
    pairs where only ``a``, only ``b``, or both never got there."""
    va, vb = [_to(r, kind, level) for r in a], [_to(r, kind, level) for r in b]
    both = [x - y for x, y in zip(va, vb) if x is not None and y is not None]
    cens = [(x if x is not None else float(ra[_TOTAL[kind]])) - (y if y is not None else float(rb[_TOTAL[kind]]))
            for x, y, ra, rb in zip(va, vb, a, b)]
    dropped = (sum(x is None and y is not None for x, y in zip(va, vb)),
               sum(x is not None and y is None for x, y in zip(va, vb)),
               sum(x is None and y is None for x, y in zip(va, vb)))
    return {"both": paired_bootstrap(both, reps), "censored": paired_bootstrap(cens, reps), "dropped": dropped,
            "pairs": len(va)}


def _fmt(x: float, nd: int = 1) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


def _mq(values, nd: int = 1) -> str:
    med, q1, q3, n = quartiles(values)
    return "-" if n == 0 else f"{med:.{nd}f} ({q1:.{nd}f}–{q3:.{nd}f})"


_ci = fmt_difference  # stats.fmt_difference


def _success(records: list[dict]) -> tuple[int, int]:
    return sum(r["outcome"] == "success" for r in records), len(records)


def _decision_ms(records: list[dict]) -> tuple[float, float]:
    steps = np.array([r["steps"] for r in records], dtype=float)
    means = np.array([r["decision_time_mean"] for r in records], dtype=float)
    mean = float((means * steps).sum() / steps.sum()) if steps.sum() > 0 else math.nan
    return 1000 * mean, 1000 * float(max(r["decision_time_max"] for r in records))


def _map_accuracy(records: list[dict]) -> float:
    v = [r["map_accuracy"] for r in records if r["map_accuracy"] is not None and math.isfinite(r["map_accuracy"])]
    return float(np.mean(v)) if v else math.nan


def _summary_row(cell: str, agent: str, rec: list[dict]) -> str:
    k, n = _success(rec)
    outs = "/".join(str(sum(r["outcome"] == o for r in rec)) for o in OUTCOMES)
    never = " / ".join(str(sum(_to(r, "time", lv) is None for r in rec)) for lv in LEVELS)
    cols = [cell, LABELS.get(agent, agent), str(n), outs, f"{k / n:.2f} ({k}/{n})" if n else "-", never]
    for lv in LEVELS:
        cols += [_mq([_to(r, "time", lv) for r in rec]), _mq([_to(r, "path", lv) for r in rec])]
    mean_ms, max_ms = _decision_ms(rec) if rec else (math.nan, math.nan)
    cols += [_mq([r["coverage"] for r in rec], 3), _fmt(_map_accuracy(rec), 3), f"{_fmt(mean_ms)} / {_fmt(max_ms)}"]
    return "| " + " | ".join(cols) + " |"


def _groups(runs: dict[str, dict]) -> list[tuple[str, dict[str, list[dict]]]]:
    return [(c, pairs(runs, c)) for c in _cells(runs)] + [("**all cells**", pairs(runs))]


def _summary(runs: dict[str, dict]) -> list[str]:
    head = ["cell", "agent", "episodes", "success / collision / timeout", "reached 95 %",
            "never reached 50 / 90 / 95 %"]
    head += [f"{w} to {lv} % ({u})" for lv in LEVELS for w, u in (("time", "s"), ("path", "m"))]
    head += ["final coverage", "map accuracy (mean)", "decision ms / step (mean / max)"]
    lines = ["| " + " | ".join(head) + " |", "|---|---|" + "---:|" * (len(head) - 2)]
    for cell, p in _groups(runs):
        lines += [_summary_row(cell, a, p[a]) for a in runs]
    return lines


def _comparisons(runs: dict[str, dict]) -> list[tuple]:
    return [c for c in COMPARISONS if c[0] in runs and c[1] in runs]


def _differences(runs: dict[str, dict], groups) -> list[str]:
    lines = ["| cell | difference | pairs | dropped (never reached: first / second / both) | mean, pairs both reached "
             "[95 % CI] | censored at the episode's total [95 % CI] |", "|---|---|---:|---:|---:|---:|"]
    for cell, p in groups:
        for a, b, kind, lv in _comparisons(runs):
            d = paired_difference(p[a], p[b], kind, lv)
            what = f"{LABELS[a]} minus {LABELS[b]}, {kind} to {lv} % ({_UNIT[kind]})"
            lines.append(f"| {cell} | {what} | {d['pairs']} | {' / '.join(map(str, d['dropped']))} | "
                         f"{_ci(d['both'])} | {_ci(d['censored'])} |")
    return lines


def table(runs: dict[str, dict]) -> str:
    """The per-cell and pooled summary table and the paired-difference table (markdown)."""
    groups = _groups(runs)
    return "\n".join(_summary(runs) + [""] + _differences(runs, groups))


def _verdict(x: tuple) -> str:
    _, low, high, n = x
    if n < 2 or not math.isfinite(low):
        return "too few pairs"
    return "below 0" if high < 0 else "above 0" if low > 0 else "contains 0"


def decide(d: dict) -> tuple[str, str]:
    """(verdict, basis) of a :func:`paired_difference`: "below 0", "above 0", "contains 0" or "too few pairs".

    The pairs where both got there decide when their interval excludes 0 (basis "pairs both reached").
    Otherwise the censored interval decides where it is a one-sided bound: when only the second agent ever
    failed, its censored value is below its true one, so the censored difference is at least the true one
    and an interval below 0 shows the first agent ahead; when only the first failed, an interval above 0
    shows it behind (basis "censored bound"). Anything else leaves the complete-case verdict."""
    v = _verdict(d["both"])
    if v in ("below 0", "above 0"):
        return v, "pairs both reached"
    c = _verdict(d["censored"])
    one, two, both = d["dropped"]
    if (c == "below 0" and one == both == 0 and two) or (c == "above 0" and two == both == 0 and one):
        return c, "censored bound"
    return v, "pairs both reached"


def _pooled(runs: dict[str, dict]) -> dict[tuple, dict]:
    p = pairs(runs)
    return {(a, b, k, lv): paired_difference(p[a], p[b], k, lv) for a, b, k, lv in _comparisons(runs)}


def _said(d: dict, key: tuple) -> str:
    a, b, kind, lv = key
    mean, low, high, n = d["both"]
    one, two, both = d["dropped"]
    what = f"{LABELS[a]} minus {LABELS[b]} {kind} to {lv} %"
    bounds = f" [{low:+.2f}, {high:+.2f}]" if math.isfinite(low) else ""
    text = (f"{what} {mean:+.2f}{bounds} {_UNIT[kind]} over {n} pairs where both got there" if n
            else f"{what}: no pair where both got there")
    text += (f" ({one + two + both} of {d['pairs']} pairs dropped: {LABELS[a]} alone never got there in {one}, "
             f"{LABELS[b]} alone in {two}, both in {both})")
    if _verdict(d["censored"]) != _verdict(d["both"]):
        text += f"; censored at the total {kind}: {_ci(d['censored']).strip('*')}, {_verdict(d['censored'])}"
        if decide(d)[1] == "censored bound":
            text += f", a one-sided bound here (only {LABELS[b if two else a]} failed), so it decides"
    return text


def outcome(runs: dict[str, dict]) -> str:
    """The acceptance checks in words, computed from the same numbers as the tables."""
    p, diffs = pairs(runs), _pooled(runs)
    yes = {True: "**yes**", False: "**no**"}
    parts = []
    if "frontier" in p:
        k, n = _success(p["frontier"])
        parts.append(f"frontier reaches 95 % coverage in >= {TARGET_SUCCESS:.0%} of episodes: "
                     f"{yes[n > 0 and k / n >= TARGET_SUCCESS]} ({k}/{n} = {k / n if n else math.nan:.0%})")
    rw = [c for c in diffs if c[1] == "random_walk"]
    if rw:
        beat = all(decide(diffs[c])[0] == "below 0" for c in rw)
        parts.append("both planners beat random walk on the path to 50 % (paired interval below 0): " + yes[beat]
                     + " (" + "; ".join(_said(diffs[c], c) for c in rw) + ")")
    acc = {a: _map_accuracy(p[a]) for a in p}
    measured = {a: v for a, v in acc.items() if math.isfinite(v)}
    parts.append(f"map accuracy >= {TARGET_MAP_ACCURACY:g} for every agent (mean over episodes): "
                 + (yes[all(v >= TARGET_MAP_ACCURACY for v in measured.values()) and len(measured) == len(acc)]
                    + " (" + ", ".join(f"{LABELS.get(a, a)} {_fmt(v, 3)}" for a, v in acc.items()) + ")"
                    if measured else "not measured"))
    key = ("pomdp", "frontier", "path", "90")
    if key in diffs:
        v = decide(diffs[key])[0]
        word = {"below 0": "the POMDP planner needs less path than frontier search to reach 90 %",
                "above 0": "the POMDP planner needs more path than frontier search to reach 90 %",
                "contains 0": "no difference shown between the POMDP planner and frontier search",
                "too few pairs": "too few pairs to compare the POMDP planner with frontier search"}[v]
        parts.append(f"{_said(diffs[key], key)}: interval {v}, {word}")
    return "**Outcome** (generated, pooled over the cells): " + "; ".join(parts) + "."


def provenance_line(runs: dict[str, dict]) -> str:
    """Each file's commit and tree state, e.g. ``frontier `f4ed9cf012` (clean)``."""
    items = []
    for a, data in runs.items():
        prov = data.get("provenance") if isinstance(data.get("provenance"), dict) else {}
        state = {True: f"{DIRTY} uncommitted changes", False: "clean"}.get(prov.get("git_dirty"), "tree unknown")
        items.append(f"{LABELS.get(a, a)} `{str(prov.get('git_commit') or '?')[:10]}` ({state})")
    return "Provenance: " + ", ".join(items) + "."


def headline_line(runs: dict[str, dict]) -> str:
    """One line: frontier's 95 % success and the pooled POMDP minus frontier path to 90 %."""
    p, diffs = pairs(runs), _pooled(runs)
    parts = []
    if "frontier" in p:
        k, n = _success(p["frontier"])
        parts.append(f"frontier reaches 95 % coverage in {k}/{n} episodes")
    key = ("pomdp", "frontier", "path", "90")
    if key in diffs:
        parts.append(f"POMDP minus frontier path to 90 % {_ci(diffs[key]['both']).strip('*')} m over "
                     f"{diffs[key]['both'][3]} pairs ({decide(diffs[key])[0]})")
    return "; ".join(parts)


def headline(runs: dict[str, dict]) -> str:
    """The README block: the headline sentence and the pooled rows of the summary table."""
    rows = _summary(runs)
    return headline_line(runs) + ".\n\n" + "\n".join(rows[:2] + [r for r in rows if r.startswith("| **all cells**")])


def resample_curve(x, y, grid) -> np.ndarray:
    """``y(x)`` on ``grid`` (linear between samples); before the first sample its value, after the last the last
    value (the episode has ended, its coverage holds). Repeated ``x`` (the robot standing) keep the last ``y``."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    last = np.r_[x[1:] != x[:-1], True]
    return np.interp(np.asarray(grid, dtype=float), x[last], y[last])


def _bands(records: list[dict], axis: str, grid: np.ndarray) -> np.ndarray:
    return np.stack([resample_curve(r["coverage_curve"][axis], r["coverage_curve"]["coverage"], grid)
                     for r in records])


def plot_curves(runs: dict[str, dict], path: Path, points: int = 200) -> Path:
    """Coverage against path length (top) and time (bottom) per cell: median over episodes and IQR band per agent."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = _cells(runs)
    fig, axes = plt.subplots(2, len(cells), figsize=(4.2 * len(cells), 6.4), squeeze=False)
    for j, cell in enumerate(cells):
        p = pairs(runs, cell)
        for i, (axis, label) in enumerate((("path", "path length (m)"), ("time", "time (s)"))):
            ax = axes[i, j]
            end = max((max(r["coverage_curve"][axis]) for rec in p.values() for r in rec), default=1.0)
            grid = np.linspace(0.0, end, points)
            for a, rec in p.items():
                if rec:
                    q1, med, q3 = np.percentile(_bands(rec, axis, grid), [25, 50, 75], axis=0)
                    ax.plot(grid, med, color=COLORS.get(a), lw=1.3, label=f"{LABELS.get(a, a)} ({len(rec)})")
                    ax.fill_between(grid, q1, q3, color=COLORS.get(a), alpha=0.2, lw=0)
            ax.axhline(0.95, color="k", ls=":", lw=0.8)
            ax.set_xlabel(label)
            ax.set_ylim(0, 1.02)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel("coverage (fraction)")
        axes[0, j].set_title(cell, fontsize=10)
    axes[0, 0].legend(frameon=False, fontsize=8)
    fig.suptitle("Coverage: median over episodes with interquartile band", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_maps(maps: list[tuple[str, np.ndarray, np.ndarray]], path: Path, resolution: float | None = None) -> Path:
    """Side by side, per ``(title, ground_truth, map_tristate)``: the ground truth (occupied cells truthy) above
    the built map (-1 unknown, 0 free, > 0 occupied), in red the known map cells whose state no ground-truth cell
    within one cell shares (``wrappers.exploration.map_accuracy``'s rule, so the titles' accuracy is the table's)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    if not maps:
        raise ValueError("plot_maps: no maps given")
    fig, axes = plt.subplots(2, len(maps), figsize=(3.6 * len(maps), 7.0), squeeze=False)
    cmap = ListedColormap(["0.65", "white", "black", "tab:red"])  # unknown, free, occupied, wrong
    for j, (title, truth, tri) in enumerate(maps):
        truth, tri = np.asarray(truth).astype(bool), np.asarray(tri)
        if truth.ndim != 2 or truth.shape != tri.shape:
            raise ValueError(f"plot_maps: {title!r}: ground truth {truth.shape} and map {tri.shape} must be the same "
                             "2-D shape")
        occupied = tri > 0
        code = np.where(tri < 0, 0, np.where(occupied, 2, 1))
        near_free = ndimage.binary_dilation(~truth, structure=np.ones((3, 3), bool))
        near_wall = ndimage.binary_dilation(truth, structure=np.ones((3, 3), bool))
        right = ((tri == 0) & near_free) | (occupied & near_wall)  # the map_accuracy rule: one-cell tolerance
        known = tri >= 0
        code[known & ~right] = 3
        extent = None if resolution is None else (0, truth.shape[1] * resolution, 0, truth.shape[0] * resolution)
        axes[0, j].imshow(np.where(truth, 2, 1), cmap=cmap, vmin=0, vmax=3, origin="lower", extent=extent,
                          interpolation="nearest")
        axes[1, j].imshow(code, cmap=cmap, vmin=0, vmax=3, origin="lower", extent=extent, interpolation="nearest")
        acc = float(right[known].mean()) if known.any() else math.nan
        axes[0, j].set_title(f"{title}: ground truth", fontsize=9)
        axes[1, j].set_title(f"map (accuracy {_fmt(acc, 3)} of known cells)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def _names(suite: str) -> tuple[str, str]:
    """(table file, figure file) of a suite: ``explore_rooms.md``, ``explore_coverage.png`` for the main one."""
    return f"{suite}.md", FIGURE if suite == SUITE else f"{suite}_coverage.png"


def load_maps(results_dir: str | Path, suite: str = SUITE) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(title, ground truth occupied, map tri-state) of each ``navzoo explore-maps`` file of ``suite``,
    in agent order then cell and seed order."""
    from navzoo.zoo.suites import SUITES

    folder = Path(results_dir) / suite / "maps"
    cells = [c.name for c in SUITES[suite].cells] if suite in SUITES else []

    def order(path: Path):
        agent, cell, seed = (path.stem.split("__") + ["", "", "0"])[:3]
        return (_agent_rank(agent), cells.index(cell) if cell in cells else len(cells), cell,
                int(seed) if seed.isdigit() else 0)

    out = []
    for path in sorted(folder.glob("*.npz"), key=order):
        with np.load(path, allow_pickle=False) as z:
            title = f"{LABELS.get(str(z['agent']), str(z['agent']))}, {z['cell']} seed {int(z['seed'])}"
            out.append((title, ~z["free"].astype(bool), z["map"]))
    return out


def _agent_rank(agent: str) -> int:
    return AGENTS.index(agent) if agent in AGENTS else len(AGENTS)


def write(results_dir: str | Path = RESULTS_DIR, runs: dict[str, dict] | None = None, suite: str = SUITE,
          on_error: OnError | None = None) -> Path | None:
    """``<results_dir>/tables/<suite>.md`` and its figure, or None when the files are not all there."""
    results_dir = Path(results_dir)
    runs = runs if runs is not None else load(results_dir, suite, on_error=on_error)
    if runs is None:
        return None
    suite = next(iter(runs.values())).get("suite", suite)
    md, png = _names(suite)
    n = {c: len(pairs(runs, c)[next(iter(runs))]) for c in _cells(runs)}
    lines = [
        "# Exploration: POMDP planner vs frontier search vs random walk (paper 003)", "",
        f"The `{suite}` suite ({', '.join(f'`{c}` {k} episodes' for c, k in n.items())}), the same maps for every "
        "agent, so episodes pair by seed. Success = coverage of the explorable area reached 95 %. Times and paths "
        "to a coverage level: median (interquartile range) over the episodes that got there; how many never did "
        "is counted. Paired differences: mean over pairs with a 95 % percentile bootstrap interval "
        f"({REPS:,} resamples, seed {BOOTSTRAP_SEED}); bold where it excludes 0. A pair where either agent never "
        "reached the level is dropped from the primary figure and counted; the censored column replaces a "
        "never-reached value by the episode's total path length (a lower bound, favouring the agent that did not "
        "get there); the verdicts use the primary figure, or, where it is undecided, the censored one when it "
        "is a one-sided bound (only the second agent ever failed). Built by `navzoo leaderboard` from "
        f"`results/{suite}/*.json`.", "",
        outcome(runs), "", table(runs), "",
        f"![coverage against path length and time, median and IQR per agent](../figures/{png})", "",
        provenance_line(runs), "",
    ]
    plot_curves(runs, results_dir / "figures" / png)
    maps = load_maps(results_dir, suite)
    if maps:
        name = f"{suite.replace('explore_rooms', 'explore')}_maps.png"
        plot_maps(maps, results_dir / "figures" / name)
        lines[-2:-2] = [f"![final maps next to the ground truth (navzoo explore-maps: the first seed of each cell)]"
                        f"(../figures/{name})", ""]
    dirty = [LABELS.get(a, a) for a in runs if is_dirty(runs[a])]
    if dirty:
        lines += [f"{DIRTY} made from a git tree with uncommitted changes: {', '.join(dirty)}", ""]
    return write_table(results_dir / "tables" / md, "\n".join(lines))
