"""The SLAM tables of paper 002: SRCKF-PHD-SLAM vs RB-PHD-SLAM, from the Monte-Carlo job files.

Data: ``results/slam/jobs/*.npz``, one file per job, written by ``navzoo slam-benchmark``
(``navzoo.zoo.slam_benchmark``, which documents the design, the seeds and the metrics).
Written by ``navzoo leaderboard``: ``results/tables/slam.md`` and three figures in
``results/figures/`` (``slam_error_vs_time.png``, ``slam_count_vs_time.png``,
``slam_trajectory_map.png``).

Per cell and filter: the mean over seeds of the run's position RMSE (m), heading RMSE (deg),
mean OSPA and mean GOSPA (m; c = 5 m, p = 1, alpha = 2; against the landmarks seen so far),
the final count error (expected landmark count minus the landmarks seen, signed) and the
median ms per step. Below each pair of filters, the paired difference SRCKF minus RB over the
seeds both have (the same scenario and filter seed: common random numbers), mean and its 95 %
Student-t interval (``paired_interval``); for the count error the difference of the absolute
final count errors. Negative differences favour SRCKF-PHD-SLAM. The particle table, the
2 x 2 ablation ({ekf, srckf} x {none, predictive}, each variant minus RB) and the weighting
table (RB and SRCKF with the single-feature and the scan weight: SRCKF minus RB under the scan
weight, and scan minus single-feature for each filter) follow the same form.

Coverage: the tables count the files present against the planned design
(``slam_benchmark.plan_jobs()``, 480 jobs): a partial set says so at the top of the page and in
the headline, and each row gives its number of seeds. Files not in the plan (another seed
count, a ``--quick`` or ``--steps`` run) are left out and counted. A file that does not load
raises ``ValueError`` naming it, or with ``on_error`` is skipped; files made from a git tree with
uncommitted changes are counted in a ``†`` note.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from navzoo.zoo.provenance import is_dirty
from navzoo.zoo.results import RESULTS_DIR, OnError
from navzoo.zoo.slam_benchmark import (
    BLOCKS,
    CLUTTER_RATES,
    DEFAULT_CELL,
    DETECTION_PROBS,
    GRID_PARTICLES,
    LABELS,
    PARTICLE_COUNTS,
    VARIANTS,
    WEIGHTING_VARIANTS,
    Job,
    plan_jobs,
    read_job,
)
from navzoo.zoo.tables.output import save_figure, write_table
from navzoo.zoo.tables.stats import fmt_difference
from navzoo.zoo.tables.suites import DIRTY

__all__ = ["load", "paired_interval", "grid_table", "particle_table", "ablation_table", "weighting_table",
           "coverage", "headline",
           "headline_line", "focus_cell", "main",
           "write", "METRICS", "FIGURES"]

#: (summary key, column title, decimals); the paired difference of "final_count_error" uses |.|
METRICS = (("position_rmse", "pos RMSE (m)", 3), ("heading_rmse_deg", "heading RMSE (deg)", 3),
           ("mean_ospa", "OSPA (m)", 3), ("mean_gospa", "GOSPA (m)", 2),
           ("final_count_error", "count error", 2), ("median_ms", "ms/step", 1))
FIGURES = ("slam_error_vs_time.png", "slam_count_vs_time.png", "slam_trajectory_map.png")


def _job_of(settings: dict) -> Job:
    return Job(float(settings["clutter_rate"]), float(settings["p_d"]), int(settings["num_particles"]),
               str(settings["variant"]), int(settings["seed"]), settings.get("steps"))


class Data:
    """The job files of a folder against a plan: ``jobs`` {Job: file content} of the planned jobs present,
    ``planned`` the plan, ``off_plan`` how many files were not in it, ``skipped`` unreadable files."""

    def __init__(self, jobs: dict, planned: list[Job], off_plan: int, skipped: int):
        self.jobs, self.planned, self.off_plan, self.skipped = jobs, planned, off_plan, skipped

    def summaries(self, clutter: float, p_d: float, n: int, variant: str) -> dict[int, dict]:
        """{seed: summary} of one cell and variant."""
        return {j.seed: d["meta"]["summary"] for j, d in self.jobs.items()
                if (j.clutter_rate, j.p_d, j.num_particles, j.variant) == (clutter, p_d, n, variant)}

    @property
    def complete(self) -> bool:
        return len(self.jobs) == len(self.planned)


def load(runs_dir: str | Path, plan: list[Job] | None = None, on_error: OnError | None = None) -> Data:
    """The job files under ``runs_dir`` (``*.npz``) matched against ``plan`` (default: the full design)."""
    planned = plan_jobs() if plan is None else list(plan)
    wanted = set(planned)
    jobs, off_plan, skipped = {}, 0, 0
    for path in sorted(Path(runs_dir).glob("*.npz")):
        try:
            data = read_job(path)
            job = _job_of(data["meta"]["settings"])
        except (ValueError, KeyError, TypeError) as exc:
            message = str(exc) if isinstance(exc, ValueError) else f"job file {path} lacks its settings ({exc})"
            if on_error is None:
                raise ValueError(message) from None
            on_error(path, message)
            skipped += 1
            continue
        if job in wanted:
            jobs[job] = data
        else:
            off_plan += 1
    return Data(jobs, planned, off_plan, skipped)


def paired_interval(a, b, level: float = 0.95) -> tuple[float, float, float, int]:
    """(mean, low, high, n) of the paired differences ``a - b`` with the Student-t interval
    (``nan`` bounds for fewer than 2 pairs)."""
    from scipy.stats import t

    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    n = d.size
    if n == 0:
        return math.nan, math.nan, math.nan, 0
    mean = float(d.mean())
    if n < 2:
        return mean, math.nan, math.nan, n
    half = float(t.ppf(0.5 + level / 2, n - 1) * d.std(ddof=1) / math.sqrt(n))
    return mean, mean - half, mean + half, n


def _fmt(x: float, nd: int) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


_diff = fmt_difference  # stats.fmt_difference


def _means(s: dict[int, dict]) -> list[str]:
    return [_fmt(float(np.mean([v[k] for v in s.values()])), nd) if s else "-" for k, _, nd in METRICS]


def _diffs(a: dict[int, dict], b: dict[int, dict]) -> list[str]:
    seeds = sorted(set(a) & set(b))
    out = []
    for k, _, nd in METRICS:
        fa, fb = ([abs(s[i][k]) if k == "final_count_error" else s[i][k] for i in seeds] for s in (a, b))
        out.append(_diff(paired_interval(fa, fb), nd))
    return out


def _header(first: list[str]) -> list[str]:
    cols = [*first, "filter", "seeds", *[title for _, title, _ in METRICS]]
    return ["| " + " | ".join(cols) + " |", "|" + "|".join(["---"] * (len(first) + 2) + ["---:"] * len(METRICS)) + "|"]


def _pair_rows(data: Data, first: list[str], cell: tuple, variants: list[str], base: str = "rb") -> list[str]:
    rows = []
    summ = {v: data.summaries(*cell, v) for v in variants}
    for v in variants:
        rows.append("| " + " | ".join([*first, LABELS[v], str(len(summ[v])), *_means(summ[v])]) + " |")
    for v in variants:
        if v == base:
            continue
        pairs = len(set(summ[v]) & set(summ[base]))
        rows.append("| " + " | ".join([*[""] * len(first), f"{LABELS[v]} minus RB", f"{pairs} pairs",
                                       *_diffs(summ[v], summ[base])]) + " |")
    return rows


def _planned(data: Data, c: float, pd: float, n: int) -> bool:
    return any((j.clutter_rate, j.p_d, j.num_particles) == (c, pd, n) for j in data.planned)


def _grid_cells(data: Data) -> list[tuple[float, float]]:
    """(P_D, clutter) of the grid cells the plan holds, in the table's order."""
    return [(pd, c) for pd in DETECTION_PROBS for c in CLUTTER_RATES if _planned(data, c, pd, GRID_PARTICLES)]


def focus_cell(data: Data) -> tuple[float, float, int]:
    """The ablation's cell (``DEFAULT_CELL``: clutter 10, P_D 0.95, 50 particles), or, for a plan
    without it (a smoke run with another particle count), its first cell with ablation variants."""
    cells = [(j.clutter_rate, j.p_d, j.num_particles) for j in data.planned]
    if DEFAULT_CELL in cells or not cells:
        return DEFAULT_CELL
    with_ablation = [(j.clutter_rate, j.p_d, j.num_particles) for j in data.planned if j.variant == "srckf_none"]
    return (with_ablation or cells)[0]


def grid_table(data: Data) -> str:
    """Clutter rate x P_D at 50 particles: RB, SRCKF and their paired difference per cell."""
    lines = _header(["clutter / scan", "P_D"])
    for pd, c in _grid_cells(data):
        lines += _pair_rows(data, [f"{c:g}", f"{pd:g}"], (c, pd, GRID_PARTICLES), ["rb", "srckf"])
    return "\n".join(lines)


def particle_table(data: Data) -> str:
    """10, 50, 100 particles at the default cell (clutter 10, P_D 0.95; the 50 are the grid's runs)."""
    c, pd, _ = DEFAULT_CELL
    lines = _header(["particles"])
    for n in sorted({*PARTICLE_COUNTS, GRID_PARTICLES}):
        if not _planned(data, c, pd, n):
            continue
        lines += _pair_rows(data, [str(n)], (c, pd, n), ["rb", "srckf"])
    return "\n".join(lines)


def ablation_table(data: Data) -> str:
    """The 2 x 2 {ekf, srckf} x {none, predictive} at the default cell, each variant minus RB."""
    lines = _header(["transform", "pose spread"])
    summ = {v: data.summaries(*focus_cell(data), v) for v in VARIANTS}
    order = ["rb", "srckf_none", "ekf_predictive", "srckf"]
    for v in order:
        tr, ps, _ = VARIANTS[v]
        lines.append("| " + " | ".join([tr, ps, LABELS[v], str(len(summ[v])), *_means(summ[v])]) + " |")
    what = {"srckf_none": "cubature alone", "ekf_predictive": "pose spread alone", "srckf": "both changes"}
    for v in order[1:]:
        pairs = len(set(summ[v]) & set(summ["rb"]))
        lines.append("| " + " | ".join(["", "", f"{LABELS[v]} minus RB ({what[v]})", f"{pairs} pairs",
                                        *_diffs(summ[v], summ["rb"])]) + " |")
    return "\n".join(lines)


def _verdicts(data: Data, pairs_of: list[tuple[tuple, str, str]], key: str) -> tuple[int, int, int]:
    """(first better, second better, undecided) over paired comparisons ``(cell, a, b)`` of ``key``:
    "better" when the 95 % interval of ``a - b`` lies below (``a`` better) or above 0."""
    counts = [0, 0, 0]
    for cell, a, b in pairs_of:
        sa, sb = data.summaries(*cell, a), data.summaries(*cell, b)
        seeds = sorted(set(sa) & set(sb))
        _, low, high, n = paired_interval([sa[i][key] for i in seeds], [sb[i][key] for i in seeds])
        if n < 2:
            continue
        counts[0 if high < 0 else 1 if low > 0 else 2] += 1
    return tuple(counts)


def outcome(data: Data) -> str:
    """The outcome in words, generated from the same paired intervals as the tables."""
    grid = [((c, pd, GRID_PARTICLES), "srckf", "rb") for pd, c in _grid_cells(data)]
    parts = []
    for key, what in (("position_rmse", "position RMSE"), ("heading_rmse_deg", "heading RMSE"),
                      ("mean_ospa", "OSPA")):
        better, worse, undecided = _verdicts(data, grid, key)
        parts.append(f"{what}: SRCKF-PHD-SLAM lower in {better}, higher in {worse}, not distinguishable in "
                     f"{undecided}")
    text = (f"**Outcome** (generated): over the {len(grid)} clutter x P_D cells, by the 95 % interval of the paired "
            f"difference, " + "; ".join(parts) + ".")
    cell = focus_cell(data)
    for a, b, what in (("srckf_none", "rb", "the cubature alone"),
                       ("ekf_predictive", "rb", "the pose spread alone"),
                       ("rb_scan", "rb", "RB with the scan weight"),
                       ("srckf_scan", "srckf", "SRCKF with the scan weight")):
        sa, sb = data.summaries(*cell, a), data.summaries(*cell, b)
        seeds = sorted(set(sa) & set(sb))
        if len(seeds) < 2:
            continue
        mean, low, high, n = paired_interval([sa[i]["position_rmse"] for i in seeds],
                                             [sb[i]["position_rmse"] for i in seeds])
        verdict = "lower than" if high < 0 else "higher than" if low > 0 else "not distinguishable from"
        text += (f" At the default cell, {what} gives a position RMSE {verdict} {LABELS[b]}'s "
                 f"({mean:+.2f} m [{low:+.2f}, {high:+.2f}], {n} pairs).")
    return text


def weighting_table(data: Data) -> str:
    """RB and SRCKF with the single-feature and the scan weight at the default cell: SRCKF minus RB
    under the scan weight, and scan minus single-feature for each filter."""
    lines = _header(["weighting"])
    summ = {v: data.summaries(*focus_cell(data), v) for v in ("rb", "srckf", *WEIGHTING_VARIANTS)}
    for v in ("rb", "srckf", *WEIGHTING_VARIANTS):
        lines.append("| " + " | ".join([VARIANTS[v][2].replace("_", "-"), LABELS[v], str(len(summ[v])),
                                        *_means(summ[v])]) + " |")
    for a, b, what in (("srckf_scan", "rb_scan", "SRCKF minus RB (scan weight)"),
                       ("rb_scan", "rb", "RB: scan minus single-feature"),
                       ("srckf_scan", "srckf", "SRCKF: scan minus single-feature")):
        pairs = len(set(summ[a]) & set(summ[b]))
        lines.append("| " + " | ".join(["", what, f"{pairs} pairs", *_diffs(summ[a], summ[b])]) + " |")
    return "\n".join(lines)


def _block_jobs(plan: list[Job]) -> dict[str, set[Job]]:
    """The planned jobs of each block (the ablation's RB and SRCKF jobs are also the grid's)."""
    seeds = sorted({j.seed for j in plan})
    steps = next((j.steps for j in plan), None)
    return {b: set(plan_jobs(b, seeds, steps)) & set(plan) for b in BLOCKS}


def coverage(data: Data) -> str:
    """``480 of 480 planned jobs present`` (or a partial count per block, in bold), off-plan and skipped files."""
    present, total = len(data.jobs), len(data.planned)
    if data.complete:
        text = f"All {total} planned jobs present."
    else:
        per_block = ", ".join(f"{b} {len(js & set(data.jobs))}/{len(js)}"
                              for b, js in _block_jobs(data.planned).items() if js)
        text = f"**Partial: {present} of {total} planned jobs present** ({per_block}); the means below are over " \
               f"the seeds each row names."
    if data.off_plan:
        text += f" {data.off_plan} job file{'s' * (data.off_plan > 1)} not in the plan left out."
    if data.skipped:
        text += f" {data.skipped} unreadable job file{'s' * (data.skipped > 1)} skipped."
    dirty = sum(is_dirty(d["meta"]) for d in data.jobs.values())
    if dirty:
        text += f" {DIRTY} {dirty} of the files were made from a git tree with uncommitted changes."
    return text


def _series(data: Data, variant: str, key: str) -> tuple[np.ndarray, np.ndarray] | None:
    runs = [d for j, d in sorted(data.jobs.items())
            if (j.clutter_rate, j.p_d, j.num_particles, j.variant) == (*focus_cell(data), variant)]
    if not runs:
        return None
    length = min(len(d["step_index"]) for d in runs)
    dt = float(runs[0]["meta"]["scenario"]["dt"])
    t = (runs[0]["step_index"][:length].astype(float) + 1.0) * dt
    return t, np.stack([np.asarray(d[key][:length], dtype=float) for d in runs])


def _band(ax, t, values, label, color, scale=1.0, style="-"):
    values = values * scale
    mean = values.mean(axis=0)
    ax.plot(t, mean, style, color=color, label=label, lw=1.2)
    if len(values) > 1:
        half = 1.96 * values.std(axis=0, ddof=1) / math.sqrt(len(values))
        ax.fill_between(t, mean - half, mean + half, color=color, alpha=0.2, lw=0)


COLORS = {"rb": "tab:blue", "srckf": "tab:red", "rb_scan": "tab:blue", "srckf_scan": "tab:red"}
STYLES = {"rb_scan": "--", "srckf_scan": "--"}  # the weighting block's variants: dashed


def _plots(data: Data, figures: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c, pd, n = focus_cell(data)
    title = f"clutter {c:g} / scan, P_D {pd:g}, {n} particles"
    out = []
    if any(_series(data, v, "ospa") for v in ("rb", "srckf")):
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
        for ax, (key, ylabel, scale) in zip(axes, [("position_error", "position error (m)", 1.0),
                                                   ("heading_error", "|heading error| (deg)", 180 / math.pi),
                                                   ("ospa", "OSPA (m, c = 5, p = 1)", 1.0)]):
            for v in ("rb", "srckf", *WEIGHTING_VARIANTS):
                s = _series(data, v, key)
                if s:
                    _band(ax, s[0], np.abs(s[1]), f"{LABELS[v]} ({len(s[1])} seeds)", COLORS[v], scale,
                          STYLES.get(v, "-"))
            ax.set_xlabel("time (s)")
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"Mean over seeds with 95 % band: {title}", fontsize=10)
        fig.tight_layout()
        out.append(save_figure(fig, figures / FIGURES[0]))

        fig, ax = plt.subplots(figsize=(6.5, 4))
        truth = None
        for v in ("rb", "srckf"):
            s = _series(data, v, "count")
            if s:
                _band(ax, s[0], s[1], f"{LABELS[v]}: expected count", COLORS[v])
                m = _series(data, v, "map_size")
                ax.plot(m[0], m[1].mean(axis=0), ":", color=COLORS[v], lw=1, label=f"{LABELS[v]}: extracted map")
                truth = truth or _series(data, v, "true_count")
        if truth:
            ax.plot(truth[0], truth[1].mean(axis=0), "k-", lw=1, label="landmarks seen so far")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("landmarks")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        out.append(save_figure(fig, figures / FIGURES[1]))

    pair = [(j, d) for j, d in sorted(data.jobs.items()) if (j.clutter_rate, j.p_d, j.num_particles) == (c, pd, n)
            and j.variant in ("rb", "srckf")]
    seeds = sorted({j.seed for j, _ in pair if sum(k.seed == j.seed for k, _ in pair) == 2})
    if seeds:
        from navzoo.estimators.slam import Scenario, ScenarioConfig

        seed = seeds[0]
        runs = {j.variant: d for j, d in pair if j.seed == seed}
        meta = runs["rb"]["meta"]
        run = Scenario(ScenarioConfig(**meta["scenario"]), seed).run()
        steps = meta["summary"]["steps"]
        seen = run.seen[steps - 1]
        fig, ax = plt.subplots(figsize=(9.5, 7))
        ax.scatter(*run.landmarks[~seen].T, marker="x", c="0.7", s=20, label="landmarks never seen")
        ax.scatter(*run.landmarks[seen].T, marker="x", c="k", s=25, label="landmarks seen")
        ax.plot(*run.poses[:steps + 1, :2].T, "k-", lw=1.5, label="true path")
        for v, marker in (("rb", "o"), ("srckf", "s")):
            d = runs[v]
            ax.plot(d["pose"][:, 0], d["pose"][:, 1], "-", color=COLORS[v], lw=1, label=f"{LABELS[v]} path")
            if len(d["final_map"]):
                ax.scatter(*d["final_map"].T, marker=marker, facecolors="none", edgecolors=COLORS[v], s=45,
                           label=f"{LABELS[v]} final map ({len(d['final_map'])})")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"Seed {seed}, {title}", fontsize=10)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))
        fig.tight_layout()
        out.append(save_figure(fig, figures / FIGURES[2]))
    return out


def headline(results_dir: str | Path = RESULTS_DIR, on_error: OnError | None = None, data: Data | None = None
             ) -> str | None:
    """Coverage and, per grid cell, position RMSE and OSPA of both filters with the paired difference;
    None without job files."""
    data = data or load(Path(results_dir) / "slam" / "jobs", on_error=on_error)
    if not data.jobs and not data.off_plan:
        return None
    lines = [coverage(data), "", "| clutter / scan | P_D | pairs | RB pos RMSE | SRCKF pos RMSE | SRCKF minus RB | "
             "RB OSPA | SRCKF OSPA | SRCKF minus RB |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for pd, c in _grid_cells(data):
        rb, sr = (data.summaries(c, pd, GRID_PARTICLES, v) for v in ("rb", "srckf"))
        seeds = sorted(set(rb) & set(sr))
        cells = []
        for key in ("position_rmse", "mean_ospa"):
            cells += [_fmt(float(np.mean([s[key] for s in d.values()])), 3) if d else "-" for d in (rb, sr)]
            cells.append(_diff(paired_interval([sr[i][key] for i in seeds], [rb[i][key] for i in seeds]), 3))
        lines.append(f"| {c:g} | {pd:g} | {len(seeds)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def headline_line(data: Data) -> str:
    """One line for the leaderboard: the default cell's paired position-RMSE difference and the coverage."""
    c, pd, n = focus_cell(data)
    rb, sr = (data.summaries(c, pd, n, v) for v in ("rb", "srckf"))
    seeds = sorted(set(rb) & set(sr))
    diff = paired_interval([sr[i]["position_rmse"] for i in seeds], [rb[i]["position_rmse"] for i in seeds])
    return (f"SRCKF minus RB-PHD-SLAM position RMSE at clutter {c:g}, P_D {pd:g}, {n} particles: "
            f"{_diff(diff, 3)} m over {diff[3]} paired seeds ({len(data.jobs)} of {len(data.planned)} planned jobs)")


def write(results_dir: str | Path = RESULTS_DIR, on_error: OnError | None = None, runs_dir: str | Path | None = None,
          plan: list[Job] | None = None, plots: bool = True, data: Data | None = None) -> Path | None:
    """``<results_dir>/tables/slam.md`` and the figures from ``runs_dir`` (default
    ``<results_dir>/slam/jobs``; a folder holding only files outside the plan gives a page that says
    0 of the plan's jobs are present); None when there is no usable job file and ``on_error`` is given
    (without it, ``ValueError``). ``data``: the files already loaded (``load``)."""
    results_dir = Path(results_dir)
    runs_dir = Path(runs_dir) if runs_dir is not None else results_dir / "slam" / "jobs"
    data = data if data is not None else load(runs_dir, plan, on_error)
    if not data.jobs and not data.off_plan:
        if on_error is not None:
            return None
        raise ValueError(f"no job file of the planned SLAM benchmark under {runs_dir}; run navzoo slam-benchmark")
    figures = _plots(data, results_dir / "figures") if plots else []
    c, pd, n = focus_cell(data)
    from navzoo.zoo.slam_benchmark import GOSPA_ALPHA, OSPA_C, OSPA_P

    m = {"ospa_c": OSPA_C, "ospa_p": OSPA_P, "gospa_c": OSPA_C, "gospa_p": OSPA_P, "gospa_alpha": GOSPA_ALPHA}
    lines = [
        "# SLAM: SRCKF-PHD-SLAM vs RB-PHD-SLAM (paper 002)", "", coverage(data), "",
        f"Monte-Carlo runs of `navzoo slam-benchmark` (one full lap of the 120 m landmark world per run; paired "
        f"seeds {min(j.seed for j in data.planned)}-{max(j.seed for j in data.planned)}, each both the scenario's "
        "and the filter's seed for every variant). Per run: position and heading RMSE over the run, the mean over "
        f"the steps of OSPA (c = {m['ospa_c']:g} m, p = {m['ospa_p']:g}) and GOSPA (c = {m['gospa_c']:g} m, "
        f"p = {m['gospa_p']:g}, alpha = {m['gospa_alpha']:g}) of the extracted map against the landmarks seen so "
        "far, the final count error (expected count minus landmarks seen) and the median ms per step; each row "
        "the mean over its seeds. The \"minus RB\" rows: the mean paired difference over the seeds both filters "
        "have, with its 95 % Student-t interval (absolute count errors for the count column); bold when the "
        "interval excludes 0; negative favours the first-named filter. Built by `navzoo leaderboard` from "
        "`results/slam/jobs/*.npz`.", "",
        outcome(data), "",
        "## Clutter and detection probability (50 particles)", "", grid_table(data), "",
        f"## Particle count (clutter {c:g} / scan, P_D {pd:g})", "", particle_table(data), "",
        f"## Ablation: transform x pose spread (clutter {c:g} / scan, P_D {pd:g}, {n} particles)", "",
        "RB-PHD-SLAM is `ekf` + `none`, SRCKF-PHD-SLAM `srckf` + `predictive`; the two others separate the "
        "paper's two changes.", "", ablation_table(data), "",
        f"## Particle weight: single-feature vs scan (clutter {c:g} / scan, P_D {pd:g}, {n} particles)", "",
        "Everywhere else the particles are weighted by the single-feature strategy of Mullane et al. (the set "
        "likelihood of the scan evaluated at one chosen map feature, the issue's choice); the scan weight is the "
        "PHD predictive likelihood of the whole scan (the single-cluster PHD weighting of Lee, Clark and Salvi and "
        "of Swain and Clark).", "", weighting_table(data), "",
    ]
    names = {p.name for p in figures}
    if FIGURES[0] in names:
        lines += ["## Error and count over time", "",
                  f"![position, heading and OSPA error over time](../figures/{FIGURES[0]})", "",
                  f"![estimated vs true landmark count over time](../figures/{FIGURES[1]})", ""]
    if FIGURES[2] in names:
        lines += ["## One run", "", f"![true and estimated paths, landmarks and final maps](../figures/{FIGURES[2]})",
                  ""]
    return write_table(results_dir / "tables" / "slam.md", "\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    """``python -m navzoo.zoo.tables.slam [--results results]``: the SLAM table and figures alone."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m navzoo.zoo.tables.slam", description=main.__doc__)
    p.add_argument("--results", default=str(RESULTS_DIR), help="results folder (default: results)")
    p.add_argument("--runs", default=None, help="job files (default: <results>/slam/jobs)")
    args = p.parse_args(argv)
    try:
        data = load(Path(args.runs) if args.runs else Path(args.results) / "slam" / "jobs")
        path = write(args.results, runs_dir=args.runs, data=data)
    except ValueError as exc:
        raise SystemExit(f"navzoo.zoo.tables.slam: {exc}") from None
    print(f"wrote {path}; {headline_line(data)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
