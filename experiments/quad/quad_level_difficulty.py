"""How hard each QuadDepthAvoid-v0 level is for each agent, beyond the success rate.

    python experiments/quad/quad_level_difficulty.py      # reads results/quad_levels/*.json

A success rate cannot rank two levels that an agent always flies (the depth-reactive
controller scores 1.00 on levels 1 and 2). The per-episode records that ``navzoo evaluate
--suite quad_levels`` already writes can: for every agent and level, from the same
episodes as the success rate,

* the mean over episodes of the episode's smallest depth in the central 40 x 40 window
  (``min_depth``, m: the clearance the reward's Eq. 3 term measures; obstacles outside
  that window do not count);
* the share of episodes whose smallest central-window depth fell below 1 m;
* the mean ground speed of the successful flights (path length / flight time, m/s):
  slower means more braking and turning to get through.

The first two come with 95 % bootstrap intervals over episodes (seeded, so the table is
reproducible).

Nothing is flown here; the table goes to ``experiments/quad/results/level_difficulty.md``
(or ``--out``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from navzoo.core.atomic import atomic_write_text
from navzoo.zoo.tables.suites import load_results

ROOT = Path(__file__).resolve().parents[2]
NEAR = 1.0  # m, a close approach


def bootstrap_mean(values, reps: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """Mean of ``values`` with a 95 % percentile-bootstrap interval (resampling the values)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        raise ValueError("no values to average")
    means = np.random.default_rng(seed).choice(values, size=(reps, values.size)).mean(1)
    return float(values.mean()), float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def level_measures(records: list[dict]) -> dict:
    """Success rate, mean minimum depth, close-approach share and successful-flight speed of one cell.

    ``min_depth`` and ``near`` are (mean, low, high) with a 95 % bootstrap interval, or None.
    """
    if not records:
        raise ValueError("a cell without episodes has no measures")
    depth = np.array([r["min_depth"] for r in records if r.get("min_depth") is not None], dtype=float)
    flown = [r for r in records if r["outcome"] == "success" and r["time"] > 0]
    return {
        "episodes": len(records),
        "success": float(np.mean([r["outcome"] == "success" for r in records])),
        "min_depth": bootstrap_mean(depth) if len(depth) else None,
        "near": bootstrap_mean(depth < NEAR) if len(depth) else None,
        "speed": float(np.mean([r["path_length"] / r["time"] for r in flown])) if flown else None,
    }


def load(results_dir: Path) -> dict[str, dict[str, dict]]:
    """{agent: {cell: measures}} from the quad_levels result files (one file per agent and seed, pooled)."""
    experiments = load_results(results_dir).get("quad_levels")
    if not experiments:
        raise ValueError(f"no result files under {results_dir / 'quad_levels'}; "
                         "run navzoo evaluate --suite quad_levels")
    pooled: dict[str, dict[str, list]] = {}
    for agent, results in experiments.items():
        for result in results:
            for cell, summary in result["cells"].items():
                pooled.setdefault(agent, {}).setdefault(cell, []).extend(summary["raw"])
    return {agent: {cell: level_measures(raw) for cell, raw in sorted(cells.items())}
            for agent, cells in sorted(pooled.items())}


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, tuple):
        return f"{value[0]:.2f} [{value[1]:.2f}, {value[2]:.2f}]"
    return f"{value:.2f}"


MEASURES = (("success", "success rate"), ("min_depth", "smallest central-window depth (m)"),
            ("near", f"episodes with that depth below {NEAR:g} m"), ("speed", "ground speed of the successes (m/s)"))


def markdown(measures: dict[str, dict[str, dict]]) -> str:
    cells = sorted({c for by_cell in measures.values() for c in by_cell})
    lines = ["## quad_levels: difficulty measures", "",
             "From the quad_levels episodes (`python experiments/quad/quad_level_difficulty.py`): per level the "
             "success "
             "rate, the mean over episodes of the smallest depth in the central 40 x 40 window, the share of "
             f"episodes where it fell below {NEAR:g} m (both with 95 % bootstrap intervals over episodes) and the "
             "mean ground speed of the successful flights.", "",
             "| agent | measure | " + " | ".join(cells) + " |", "|---|---|" + "---|" * len(cells)]
    for agent, by_cell in measures.items():
        for key, label in MEASURES:
            row = [_fmt(by_cell[c][key]) if c in by_cell else "-" for c in cells]
            lines.append(f"| {agent} | {label} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", type=Path, default=ROOT / "results")
    p.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results" / "level_difficulty.md")
    args = p.parse_args(argv)
    text = markdown(load(args.results))
    out = args.out
    atomic_write_text(out, text)
    print(text)
    print(f"written to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
