"""``navzoo leaderboard``: rebuild every table and plot from the result files under ``results/``.

Writes, from ``results/<suite>/*.json``, ``results/attitude_*.json`` and
``results/performance/*.md``:

* ``results/LEADERBOARD.md``: every suite (success per cell over training seeds, IQM with
  rliable's stratified-bootstrap 95 % intervals, failure rates, a plot each in
  ``results/plots/``) for the canonical rows (``<paper>/<row>``) and the classical baselines;
* ``results/tables/nav_risk.md``, ``quad.md``, ``attitude.md``: one table file per paper;
* ``results/performance.md``: the throughput tables of ``benchmarks/``;
* with ``--readme README.md``: the headline table blocks of the README, between
  ``<!-- navzoo:table NAME -->`` and ``<!-- /navzoo:table -->``.

Rows of research variants (experiment names without a ``<paper>/`` prefix that no canonical
row maps to) are left to ``experiments/<paper>/``. Nothing here is typed by hand: a test
rebuilds every file and compares it with the committed copy.
"""

from __future__ import annotations

import argparse
import os
import re
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from navzoo.zoo.results import AVERAGED_SUFFIX, RESULTS_DIR
from navzoo.zoo.tables import attitude, quad
from navzoo.zoo.tables.suites import aggregate, load_results, plot_suite, suite_section

__all__ = ["is_research_variant", "write_leaderboard", "update_readme", "HEADLINES", "main"]

_RESEARCH_PREFIXES = ("nav_", "quad_", "gravity_")
_BLOCK = re.compile(r"<!-- navzoo:table (?P<name>[a-z_]+) -->\n(?:(?!<!-- navzoo:table ).)*?<!-- /navzoo:table -->",
                    re.S)  # one generated block of a README, empty or not
NAV_SUITE = "nav_paper"


def is_research_variant(name: str) -> bool:
    """A row from a research preset (``quad_gru_a3c_cl_n20_beta``), not a canonical row or a classical baseline."""
    return "/" not in name and name.removesuffix(AVERAGED_SUFFIX).startswith(_RESEARCH_PREFIXES)


def _aggregate_rows(rows: dict[str, dict[str, list[dict]]], reps: int, progress: bool, workers: int
                    ) -> dict[tuple[str, str], dict]:
    """{(suite, row): aggregate} over ``workers`` processes (each interval seeds its own bootstrap,
    so the figures do not depend on how the rows are shared out)."""
    from tqdm.auto import tqdm

    jobs = [(suite, name, runs) for suite, experiments in rows.items() for name, runs in experiments.items()]
    bar = tqdm(total=len(jobs), desc="leaderboard", unit="row", leave=False, disable=not progress)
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
    bar.close()
    return out


def _nav_table(results_dir: Path, experiments: dict[str, list[dict]], aggs: dict[str, dict]) -> tuple[Path, str]:
    """``results/tables/nav_risk.md`` and the headline (the success table without failure rates)."""
    intro = ("`nav_paper` suite: every test cell fixes its world (obstacle count, speed 0.3 or 1.5 m/s with "
             "`obstacle_speed_jitter=0`, linear motion) laid over the training run's env keywords; 100 episodes "
             "per cell and seed on evaluation seeds disjoint from training. Success-rate IQM over the training "
             "seeds with 95 % stratified-bootstrap intervals (rliable); DWA is deterministic, one run. Built by "
             "`navzoo leaderboard` from `results/nav_paper/*.json`.")
    body = suite_section(NAV_SUITE, experiments, aggs, f"../plots/{NAV_SUITE}_success.png", heading="##")
    out = results_dir / "tables" / "nav_risk.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(["# DynamicObstacleNav-v0: success per test cell", "", intro, "", *body]))
    headline = suite_section(NAV_SUITE, experiments, aggs, None, failures=False)
    return out, "\n".join(line for line in headline if line.startswith("|"))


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
    out.write_text("\n".join(parts))
    return out


HEADLINES = ("nav_risk", "quad", "attitude")


def write_leaderboard(results_dir: str | Path = RESULTS_DIR, reps: int = 2000, progress: bool = True,
                      workers: int | None = None) -> tuple[list[Path], dict[str, str]]:
    """Write every generated file under ``results_dir``; returns (paths, {headline name: Markdown table}).

    ``workers``: processes for the bootstrap intervals (default: the usable cores, at most 4)."""
    results_dir = Path(results_dir)
    if workers is None:
        workers = min(4, len(os.sched_getaffinity(0)))
    suites = load_results(results_dir)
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
    aggregates = _aggregate_rows(rows, reps, progress, workers)
    for suite, experiments in rows.items():
        if not experiments:
            continue
        aggs = {name: aggregates[suite, name] for name in experiments}
        written.append(plot_suite(suite, aggs, results_dir / "plots" / f"{suite}_success.png"))
        lines += suite_section(suite, experiments, aggs, f"plots/{suite}_success.png")
        if suite == NAV_SUITE:
            path, headlines["nav_risk"] = _nav_table(results_dir, experiments, aggs)
            written.append(path)
    if (results_dir / quad.SUITE).is_dir():
        written.append(quad.write(results_dir))
        headlines["quad"] = quad.headline(results_dir)
    if (results_dir / "attitude_static.json").is_file() or (results_dir / "attitude_flight.json").is_file():
        written.append(attitude.write(results_dir))
        headlines["attitude"] = attitude.headline(results_dir)
    lines += ["## Paper tables", ""] + [f"- [{p.stem}](tables/{p.name})" for p in written if p.parent.name == "tables"]
    out = results_dir / "LEADERBOARD.md"
    out.write_text("\n".join([*lines, ""]))
    written.append(out)
    perf = _performance(results_dir)
    if perf:
        written.append(perf)
    return written, headlines


def update_readme(readme: str | Path, headlines: dict[str, str]) -> bool:
    """Replace each ``<!-- navzoo:table NAME -->`` block of ``readme`` with its table; True if it changed."""
    readme = Path(readme)
    text = readme.read_text()

    def fill(m: re.Match) -> str:
        if m["name"] not in headlines:
            raise ValueError(f"{readme}: no generated table named {m['name']!r} (known: {', '.join(headlines)})")
        return f"<!-- navzoo:table {m['name']} -->\n{headlines[m['name']]}\n<!-- /navzoo:table -->"

    new = _BLOCK.sub(fill, text)
    if new != text:
        readme.write_text(new)
    return new != text


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="navzoo leaderboard", description=__doc__.splitlines()[0])
    p.add_argument("--results", default=str(RESULTS_DIR), help="results folder (default: results)")
    p.add_argument("--readme", default=None, help="also refill this README's generated table blocks")
    p.add_argument("--reps", type=int, default=2000, help="bootstrap repetitions")
    p.add_argument("--workers", type=int, default=None, help="processes for the intervals (default: the cores)")
    args = p.parse_args(argv)
    try:
        paths, headlines = write_leaderboard(args.results, args.reps, workers=args.workers)
        if args.readme:
            update_readme(args.readme, headlines)
            paths.append(Path(args.readme))
    except ValueError as exc:
        raise SystemExit(f"navzoo leaderboard: {exc}") from None
    print(f"wrote {len(paths)} files: " + ", ".join(p.as_posix() for p in paths))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
