"""Every quad experiment, research variants included: success on level 4 after N episodes.

Pooled over seeds with a 95 % Wilson interval, from ``results/quad_top_level/*.json``
(canonical rows under their ``quad/<row>`` names, research variants under their preset
names, ``experiments/quad/configs/experiment/``); and the ``quad_levels`` suite's research
rows with rliable intervals. Writes ``experiments/quad/results/variants.md``.

    python experiments/quad/variants_table.py
"""

from __future__ import annotations

from pathlib import Path

from navzoo.core.atomic import atomic_write_text
from navzoo.zoo.leaderboard import is_research_variant
from navzoo.zoo.tables import quad
from navzoo.zoo.tables.suites import aggregate, load_results, suite_section

OUT = Path(__file__).resolve().parent / "results" / "variants.md"


def build(results_dir: Path = Path("results")) -> str:
    groups = quad.load_runs_of(results_dir)
    levels = {n: r for n, r in load_results(results_dir).get("quad_levels", {}).items() if is_research_variant(n)}
    lines = ["# QuadDepthAvoid: every experiment", "",
             "Built by `python experiments/quad/variants_table.py` from `results/`. Level 4 has the env's three "
             "movers except in the rows marked \"(no movers)\".", "", "## quad_top_level (pooled, Wilson)", "",
             quad.milestone_table(groups, sorted(groups)), ""]
    if levels:
        aggs = {n: aggregate(r) for n, r in sorted(levels.items())}
        lines += suite_section("quad_levels (research rows)", levels, aggs, None)
    return "\n".join(lines)


if __name__ == "__main__":
    atomic_write_text(OUT, build())
    print(f"wrote {OUT}")
