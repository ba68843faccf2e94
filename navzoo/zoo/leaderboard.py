"""``navzoo leaderboard``: rebuild every table and plot from the result files under ``results/``.

Writes, from ``results/<suite>/*.json``, ``results/attitude_*.json`` and
``results/performance/*.md``:

* ``results/LEADERBOARD.md``: every suite (success per cell over training seeds, IQM with
  rliable's stratified-bootstrap 95 % intervals, failure rates, a plot each in
  ``results/plots/``) for the canonical rows (``<paper>/<row>``) and the classical baselines;
* ``results/tables/nav_risk.md``, ``quad.md``, ``attitude.md``, ``slam.md``: one table file per paper
  (``slam.md`` and ``results/figures/slam_*.png`` from ``results/slam/jobs/*.npz``, the job files
  of ``navzoo slam-benchmark``, when there are any; ``LEADERBOARD.md`` gets its headline line;
  ``nav_slam.md`` from the three ``nav_slam`` result files of ``tables.nav_slam``, when all exist;
  ``explore_rooms.md`` and ``results/figures/explore_coverage.png`` from the three ``explore_rooms``
  result files of ``tables.explore`` (frontier, pomdp, random_walk), when all exist);
* ``results/performance.md``: the throughput tables of ``benchmarks/``;
* with ``--readme README.md``: the headline table blocks of the README, between
  ``<!-- navzoo:table NAME -->`` and ``<!-- /navzoo:table -->``.

Rows of research variants (experiment names without a ``<paper>/`` prefix that no canonical
row maps to) are left to ``experiments/<paper>/``. Nothing here is typed by hand: a test
rebuilds every file and compares it with the committed copy.

A progress bar (stderr) follows the whole rebuild: reading the files, the bootstrap
intervals of each row, the plots and the paper tables. A result file that does not parse
(truncated, zeroed, bit-flipped) or lacks what its table needs is skipped with a one-line
warning naming it, the rebuild goes on without it, and the exit code is 3
(:data:`EXIT_SKIPPED`). Seeds pool only within one env id, and rows built from a dirty git
tree are marked ``†`` (see ``navzoo.zoo.tables.suites``). Every file is written atomically.

Budget: 2,000 bootstrap resamples per interval (``--reps``), over the cores (``--workers``);
a rebuild of the landed results takes ~23 s of CPU, 14-44 s on a 2-core machine shared with
other jobs (it was ~75 s of CPU, 44-145 s, before the IQM skipped scipy's argument checks:
``tables.stats.iqm``, the same numbers bit for bit).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from navzoo.core.atomic import atomic_write_text
from navzoo.zoo.results import AVERAGED_SUFFIX, RESULTS_DIR, OnError, SkippedFiles, warn
from navzoo.zoo.tables import attitude, explore, nav_slam, quad, slam
from navzoo.zoo.tables.output import write_table
from navzoo.zoo.tables.suites import aggregate, load_results, plot_suite, row_notes, suite_section

__all__ = ["is_research_variant", "write_leaderboard", "update_readme", "HEADLINES", "EXIT_SKIPPED", "REPS", "main"]

EXIT_SKIPPED = 3  # navzoo leaderboard's exit code when it skipped a result file it could not use
REPS = 2000  # bootstrap resamples per interval (rliable); see the module docstring for the time it takes

_RESEARCH_PREFIXES = ("nav_", "quad_", "gravity_")
_BLOCK = re.compile(r"<!-- navzoo:table (?P<name>[a-z_]+) -->\n(?:(?!<!-- navzoo:table ).)*?<!-- /navzoo:table -->",
                    re.S)  # one generated block of a README, empty or not
NAV_SUITE = "nav_paper"


def is_research_variant(name: str) -> bool:
    """A row from a research preset (``quad_gru_a3c_cl_n20_beta``), not a canonical row or a classical baseline."""
    return "/" not in name and name.removesuffix(AVERAGED_SUFFIX).startswith(_RESEARCH_PREFIXES)


def _aggregate_rows(rows: dict[str, dict[str, list[dict]]], reps: int, bar, workers: int
                    ) -> dict[tuple[str, str], dict]:
    """{(suite, row): aggregate} over ``workers`` processes (each interval seeds its own bootstrap,
    so the figures do not depend on how the rows are shared out); ``bar`` advances one step a row."""
    jobs = [(suite, name, runs) for suite, experiments in rows.items() for name, runs in experiments.items()]
    bar.set_description("leaderboard: bootstrap intervals")
    out: dict[tuple[str, str], dict] = {}
    if workers <= 1 or len(jobs) <= 1:
        for suite, name, runs in jobs:
            out[suite, name] = aggregate(runs, reps)
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(aggregate, runs, reps): (suite, name) for suite, name, runs in jobs}
            for future in as_completed(futures):
                out[futures[future]] = future.result()
                bar.update()
    return out


def _nav_table(results_dir: Path, experiments: dict[str, list[dict]], aggs: dict[str, dict]) -> tuple[Path, str]:
    """``results/tables/nav_risk.md`` and the headline (the success table without failure rates)."""
    intro = ("`nav_paper` suite: every test cell fixes its world (obstacle count, speed 0.3 or 1.5 m/s with "
             "`obstacle_speed_jitter=0`, linear motion) laid over the training run's env keywords; 100 episodes "
             "per cell and seed on evaluation seeds disjoint from training. Success-rate IQM over the training "
             "seeds with 95 % stratified-bootstrap intervals (rliable); DWA is deterministic, one run. Built by "
             "`navzoo leaderboard` from `results/nav_paper/*.json`.")
    body = suite_section(NAV_SUITE, experiments, aggs, f"../plots/{NAV_SUITE}_success.png", heading="##")
    out = write_table(results_dir / "tables" / "nav_risk.md",
                      "\n".join(["# DynamicObstacleNav-v0: success per test cell", "", intro, "", *body]))
    headline = [line for line in suite_section(NAV_SUITE, experiments, aggs, None, failures=False)
                if line.startswith("|")]
    notes = row_notes(experiments)  # the table's footnotes (split and dirty rows), when it has any
    return out, "\n".join([*headline, *(["", *notes] if notes else [])])


def _performance(results_dir: Path) -> Path | None:
    tables = sorted((results_dir / "performance").glob("*.md"))
    if not tables:
        return None
    out = results_dir / "performance.md"
    parts = ["# Throughput", "",
             "Built by `navzoo leaderboard` from `results/performance/*.md` (written by "
             "`python benchmarks/throughput.py`, which names its command and the host's load).", ""]
    for table in tables:
        parts += [table.read_text().strip(), ""]
    return write_table(out, "\n".join(parts))


HEADLINES = ("nav_risk", "quad", "attitude", "slam", "nav_slam", "explore")


def _once(warn_with=warn):
    seen: set[str] = set()

    def once(message: str) -> None:  # the suite loader and the quad table's both see a split quad row
        if message not in seen:
            seen.add(message)
            warn_with(message)
    return once


def write_leaderboard(results_dir: str | Path = RESULTS_DIR, reps: int = REPS, progress: bool = True,
                      workers: int | None = None, on_error: OnError | None = None
                      ) -> tuple[list[Path], dict[str, str]]:
    """Write every generated file under ``results_dir``; returns (paths, {headline name: Markdown table}).

    ``workers``: processes for the bootstrap intervals (default: the usable cores, at most 4).
    ``on_error``: what to do with a result file that cannot be used (``SkippedFiles``: skip it
    with a warning); without it, such a file raises ``ValueError`` naming it. A headline whose
    files were all skipped is left out of the returned dict."""
    from tqdm.auto import tqdm

    results_dir = Path(results_dir)
    if workers is None:
        workers = min(4, len(os.sched_getaffinity(0)))
    warn_once = _once()
    with tqdm(total=1, desc="leaderboard: reading result files", unit="step", leave=False,
              disable=not progress) as bar:
        return _write_leaderboard(results_dir, reps, workers, on_error, warn_once, bar)


def _write_leaderboard(results_dir: Path, reps: int, workers: int, on_error: OnError | None, warn_once, bar
                       ) -> tuple[list[Path], dict[str, str]]:
    suites = load_results(results_dir, on_error=on_error, warn_with=warn_once)
    if not suites:
        raise ValueError(f"no result files under {results_dir}/<suite>/*.json; run navzoo evaluate first")
    written: list[Path] = []
    headlines: dict[str, str] = {}
    lines = ["# navzoo leaderboard", "",
             "Built by `navzoo leaderboard` from `results/<suite>/*.json`. Success rate per cell with a 95 % "
             "confidence interval: IQM over training seeds with stratified bootstrap (rliable); rows with one seed "
             "show the mean with a bootstrap interval over episodes. Evaluation seeds are disjoint from training "
             "seeds. Rows are the canonical presets (`navzoo train experiment=<paper>/<row>`) and the classical "
             "baselines; the paper tables are in [tables/](tables/).", ""]
    rows = {suite: {n: runs for n, runs in sorted(suites[suite].items()) if not is_research_variant(n)}
            for suite in sorted(suites)}
    plotted = [suite for suite, experiments in rows.items() if experiments]
    # steps: reading (done), one per row's intervals, one per plot, the quad, attitude and slam tables, the rest
    bar.total = 1 + sum(map(len, rows.values())) + len(plotted) + 4
    bar.update()
    aggregates = _aggregate_rows(rows, reps, bar, workers)
    bar.set_description("leaderboard: plots and suite tables")
    for suite in plotted:
        experiments = rows[suite]
        aggs = {name: aggregates[suite, name] for name in experiments}
        written.append(plot_suite(suite, aggs, results_dir / "plots" / f"{suite}_success.png"))
        lines += suite_section(suite, experiments, aggs, f"plots/{suite}_success.png")
        if suite == NAV_SUITE:
            path, headlines["nav_risk"] = _nav_table(results_dir, experiments, aggs)
            written.append(path)
        bar.update()
    bar.set_description("leaderboard: quad table")
    if (results_dir / quad.SUITE).is_dir():
        groups = quad.load_runs_of(results_dir, on_error=on_error, warn_with=warn_once)
        if groups or on_error is None:
            written.append(quad.write(results_dir, groups=groups))
            headlines["quad"] = quad.headline(results_dir, groups=groups)
    bar.update()
    bar.set_description("leaderboard: attitude table")
    if (results_dir / "attitude_static.json").is_file() or (results_dir / "attitude_flight.json").is_file():
        path = attitude.write(results_dir, on_error=on_error)
        if path is not None:
            written.append(path)
            headlines["attitude"] = attitude.headline(results_dir, on_error=on_error)
    bar.update()
    bar.set_description("leaderboard: slam table")
    table_notes: dict[str, str] = {}
    if (results_dir / "slam" / "jobs").is_dir():
        data = slam.load(results_dir / "slam" / "jobs", on_error=on_error)
        if data.jobs or data.off_plan:  # a folder of files outside the plan shows as "0 of the planned jobs present"
            written.append(slam.write(results_dir, data=data))
            headlines["slam"] = slam.headline(data=data)
            table_notes["slam"] = slam.headline_line(data)
    nav_runs = nav_slam.load(results_dir, on_error=on_error)
    if nav_runs is not None:
        written.append(nav_slam.write(results_dir, nav_runs))
        table_notes["nav_slam"] = nav_slam.headline_line(nav_runs)
        headlines["nav_slam"] = nav_slam.headline(nav_runs)
    explore_runs = explore.load(results_dir, on_error=on_error)
    if explore_runs is not None:
        written.append(explore.write(results_dir, explore_runs))
        table_notes["explore_rooms"] = explore.headline_line(explore_runs)
        headlines["explore"] = explore.headline(explore_runs)
    bar.update()
    bar.set_description("leaderboard: LEADERBOARD.md, performance.md")
    lines += ["## Paper tables", ""] + [f"- [{p.stem}](tables/{p.name})" + (f": {table_notes[p.stem]}" if p.stem in
                                                                             table_notes else "")
                                        for p in written if p.parent.name == "tables"]
    written.append(write_table(results_dir / "LEADERBOARD.md", "\n".join([*lines, ""])))
    perf = _performance(results_dir)
    if perf:
        written.append(perf)
    bar.update()
    return written, headlines



def update_readme(readme: str | Path, headlines: dict[str, str], leave: tuple[str, ...] | list[str] = ()) -> bool:
    """Replace each ``<!-- navzoo:table NAME -->`` block of ``readme`` with its table; True if it changed.

    A block named in ``leave`` (a headline whose result files were skipped) is kept as it is;
    any other block without a table raises ``ValueError``. Written atomically."""
    readme = Path(readme)
    text = readme.read_text()

    def fill(m: re.Match) -> str:
        if m["name"] in leave and m["name"] not in headlines:
            return m[0]
        if m["name"] not in headlines:
            raise ValueError(f"{readme}: no generated table named {m['name']!r} (known: {', '.join(headlines)})")
        return f"<!-- navzoo:table {m['name']} -->\n{headlines[m['name']]}\n<!-- /navzoo:table -->"

    new = _BLOCK.sub(fill, text)
    if new != text:
        atomic_write_text(readme, new)
    return new != text


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="navzoo leaderboard", description=__doc__.splitlines()[0],
        epilog=f"Exit status: 0 when every result file was used, {EXIT_SKIPPED} when some were skipped (each named "
               "in a warning on stderr; the tables were rebuilt without them), 1 on an error.")
    p.add_argument("--results", default=str(RESULTS_DIR), help="results folder (default: results)")
    p.add_argument("--readme", default=None, help="also refill this README's generated table blocks")
    p.add_argument("--reps", type=int, default=REPS,
                   help=f"bootstrap resamples per interval (default: {REPS})")
    p.add_argument("--workers", type=int, default=None, help="processes for the intervals (default: the cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    skipped = SkippedFiles()
    try:
        paths, headlines = write_leaderboard(args.results, args.reps, progress=not args.no_progress,
                                             workers=args.workers, on_error=skipped)
        if args.readme:
            update_readme(args.readme, headlines, leave=HEADLINES if skipped else ())
            paths.append(Path(args.readme))
    except ValueError as exc:
        raise SystemExit(f"navzoo leaderboard: {exc}") from None
    print(f"wrote {len(paths)} files: " + ", ".join(p.as_posix() for p in paths))
    if skipped:
        print(f"navzoo leaderboard: skipped {len(skipped)} result file{'s' * (len(skipped) > 1)} (named above); "
              f"exit status {EXIT_SKIPPED}", file=sys.stderr)
        return EXIT_SKIPPED
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
