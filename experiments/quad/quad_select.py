"""Choose a GRU-A3C run's model among its snapshots on validation courses, then fly the pick on the evaluation ones.

    python experiments/quad/quad_select.py --runs runs/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_env2_select/4

A run trained with ``snapshot_every`` keeps its weights and their average every k episodes
(``runs/E/S/snapshots/episodes_NNNNN.pt``). This is SB3's ``EvalCallback(best_model_save_path=...)``
done offline: every snapshot from ``--from`` (2,500) to ``--to`` (5,000) episodes gives two
candidates, the shared weights and the averaged ones; each flies the same ``--validation``
(40) deterministic level-4 courses with reset seeds from 8,000,000, disjoint from the
training seeds (< 100,000), the milestone evaluator's 5,000,000+, the final evaluation's
5,100,000+ and the failure table's 7,000,000+. The pick has the highest validation success,
ties broken by the higher mean return, then the later snapshot, then the shared weights.
Only the pick then flies the milestone evaluator's 50 courses (seeds 5,000,000+, the same
episodes as ``evaluations.json``, with the evaluator's own code path), so its figure is
comparable with the run's 5,000-episode milestone and is not chosen on the courses it is
scored on.

Per run, ``experiments/quad/results/select/<experiment>__seed<S>.json`` keeps every
candidate's validation result and the pick's evaluation (``--force`` recomputes it; otherwise
a run already there is read back). ``experiments/quad/results/select.md`` tabulates every run
there against its raw and averaged milestone at ``--to``, pooled over seeds with a 95 %
Wilson interval, and ``quad_select.png`` plots validation success against snapshot episode.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

import navzoo  # noqa: F401
from navzoo.agents.a3c.agent import evaluate_checkpoint as fly

ROOT = Path(__file__).resolve().parent
from navzoo.core.atomic import atomic_write_text  # noqa: E402
from navzoo.zoo.tables.quad import load_run_folder  # noqa: E402
from navzoo.zoo.tables.stats import wilson  # noqa: E402

VALIDATION_SEED_BASE = 8_000_000
EVAL_SEED_BASE = 5_000_000  # the milestone evaluator's (callbacks.eval_seed)
OUT = ROOT / "results" / "select"


def snapshots(run: Path, first: int, last: int) -> list[tuple[int, Path]]:
    """The run's snapshots (episodes, path) with ``first <= episodes <= last``, in episode order."""
    found = []
    for path in sorted((Path(run) / "snapshots").glob("episodes_*.pt")):
        episodes = int(path.stem.removeprefix("episodes_"))
        if first <= episodes <= last:
            found.append((episodes, path))
    if not found:
        raise SystemExit(f"{run}: no snapshots between {first} and {last} episodes in {Path(run) / 'snapshots'} "
                         f"(train with agent.model.snapshot_every > 0)")
    return found


def pick(candidates: list[dict]) -> dict:
    """The candidate with the highest validation success; ties: higher mean return, later snapshot, shared weights."""
    if not candidates:
        raise ValueError("pick() needs at least one candidate")
    return max(candidates, key=lambda c: (c["validation"]["success_rate"], c["validation"]["return"],
                                          c["episodes"], not c["averaged"]))


def select_run(run: Path, first: int, last: int, validation: int, level: int, progress: bool = True,
               env=None, workers: int = 1) -> dict:
    """Every candidate's validation result, the pick, and the pick on the evaluation courses
    (``workers`` > 1: the candidates fly in that many spawned processes, one torch thread each)."""
    if workers < 1:
        raise ValueError(f"workers={workers!r} must be >= 1")
    found = snapshots(run, first, last)
    meta = load_run_folder(run)[0]
    milestones = meta["evaluations"]
    episodes_eval = len(milestones[0]["successes"]) if milestones else 50
    jobs = [(episodes, path, averaged) for episodes, path in found for averaged in (False, True)]
    bar = tqdm(total=len(jobs), desc=f"validate {run}", disable=not progress)
    args = [(path, averaged, validation, VALIDATION_SEED_BASE, level, env) for _, path, averaged in jobs]
    if workers == 1:
        results = []
        for a in args:
            results.append(fly(*a))
            bar.update()
    else:
        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=torch.set_num_threads,
                                 initargs=(1,)) as pool:
            futures = [pool.submit(fly, *a) for a in args]
            for future in futures:
                future.add_done_callback(lambda _: bar.update())
            results = [f.result() for f in futures]
    candidates = [{"episodes": episodes, "averaged": averaged, "path": str(path), "validation": result}
                  for (episodes, path, averaged), result in zip(jobs, results)]
    bar.close()
    chosen = pick(candidates)
    evaluation = fly(Path(chosen["path"]), chosen["averaged"], episodes_eval, EVAL_SEED_BASE, level, env)
    at_last = next((e for e in milestones if e["milestone"] == last), None)
    return {"experiment": meta["experiment"], "seed": meta["seed"], "run": str(run), "level": level,
            "from": first, "to": last, "validation_episodes": validation,
            "validation_seed_base": VALIDATION_SEED_BASE, "eval_seed_base": EVAL_SEED_BASE,
            "candidates": candidates, "pick": {k: chosen[k] for k in ("episodes", "averaged", "validation")},
            "selected": evaluation,
            "milestone": None if at_last is None else {
                "raw": at_last["success_rate"],
                "averaged": at_last.get("averaged", {}).get("success_rate"),
                "raw_successes": at_last["successes"],
                "averaged_successes": at_last.get("averaged", {}).get("successes")}}


def pooled(results: list[dict], key) -> tuple[float, float, float] | None:
    """Pooled success over the results' episodes (``key(result)`` -> list of bools), with its Wilson interval."""
    outcomes = [key(r) for r in results]
    if any(o is None for o in outcomes):
        return None
    flat = [bool(x) for o in outcomes for x in o]
    lo, hi = wilson(sum(flat), len(flat))
    return sum(flat) / len(flat), lo, hi


def _cell(v) -> str:
    return "-" if v is None else f"{v[0]:.2f} [{v[1]:.2f}, {v[2]:.2f}]"


def table(results: list[dict]) -> str:
    """Per seed: the pick, its validation and evaluation success, the same run's milestones; then pooled rows."""
    lines = ["| experiment | seed | pick (episodes, weights) | validation success | selected | raw milestone "
             "| averaged milestone |", "|---|---:|---|---|---|---|---|"]
    by_exp: dict[str, list[dict]] = {}
    for r in sorted(results, key=lambda r: (r["experiment"], r["seed"])):
        by_exp.setdefault(r["experiment"], []).append(r)
        m = r["milestone"] or {}
        avg = m.get("averaged")
        lines.append(f"| {r['experiment']} | {r['seed']} | {r['pick']['episodes']}, "
                     f"{'averaged' if r['pick']['averaged'] else 'shared'} | "
                     f"{r['pick']['validation']['success_rate']:.3f} | {r['selected']['success_rate']:.2f} | "
                     f"{'-' if m.get('raw') is None else format(m['raw'], '.2f')} | "
                     f"{'-' if avg is None else format(avg, '.2f')} |")
    lines += ["", "| experiment | seeds | selected (pooled) | raw milestone (pooled) | averaged milestone (pooled) |",
              "|---|---:|---|---|---|"]
    for exp, rs in by_exp.items():
        lines.append(f"| {exp} | {len(rs)} | {_cell(pooled(rs, lambda r: r['selected']['successes']))} | "
                     f"{_cell(pooled(rs, lambda r: (r['milestone'] or {}).get('raw_successes')))} | "
                     f"{_cell(pooled(rs, lambda r: (r['milestone'] or {}).get('averaged_successes')))} |")
    return "\n".join(lines)


def plot(results: list[dict], path: Path) -> None:
    """Validation success of every candidate against its snapshot's episodes, the pick circled, per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.cm.tab10(np.arange(len(results)) % 10)
    for colour, r in zip(colours, sorted(results, key=lambda r: (r["experiment"], r["seed"]))):
        for averaged, style in ((False, "-"), (True, ":")):
            cs = [c for c in r["candidates"] if c["averaged"] == averaged]
            ax.plot([c["episodes"] for c in cs], [c["validation"]["success_rate"] for c in cs], style, marker=".",
                    color=colour, label=f"seed {r['seed']} {'averaged' if averaged else 'shared'}")
        ax.plot([r["pick"]["episodes"]], [r["pick"]["validation"]["success_rate"]], "o", ms=12, mfc="none",
                color=colour)
        ax.plot([r["pick"]["episodes"]], [r["selected"]["success_rate"]], "*", ms=12, color=colour)
    ax.set_xlabel("training episodes at the snapshot")
    ax.set_ylabel("success on level 4")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("validation success per snapshot (circle: the pick; star: the pick on the evaluation courses)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> str:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", nargs="+", type=Path, required=True, help="run folders with snapshots/")
    p.add_argument("--from", dest="first", type=int, default=2500, help="earliest snapshot (episodes)")
    p.add_argument("--to", dest="last", type=int, default=5000, help="latest snapshot (episodes), the budget")
    p.add_argument("--validation", type=int, default=40, help="validation courses per candidate")
    p.add_argument("--level", type=int, default=4)
    p.add_argument("--out", type=Path, default=OUT, help="folder of the per-run JSON files")
    p.add_argument("--force", action="store_true", help="recompute runs already in --out")
    p.add_argument("--workers", type=int, default=1, help="processes flying candidates side by side")
    args = p.parse_args(argv)
    if args.workers < 1:
        raise SystemExit(f"--workers={args.workers} must be >= 1")
    if args.validation < 1:
        raise SystemExit(f"--validation={args.validation} must be >= 1")
    if not 0 <= args.first <= args.last:
        raise SystemExit(f"--from={args.first} and --to={args.last} must satisfy 0 <= from <= to")
    args.out.mkdir(parents=True, exist_ok=True)
    for run in args.runs:
        meta = load_run_folder(run)[0]
        target = args.out / f"{meta['experiment']}__seed{meta['seed']}.json"
        if target.exists() and not args.force:
            print(f"{run}: already in {target} (--force recomputes)")
            continue
        result = select_run(run, args.first, args.last, args.validation, args.level, workers=args.workers)
        atomic_write_text(target, json.dumps(result, indent=2) + "\n")
    results = [json.loads(f.read_text()) for f in sorted(args.out.glob("*.json"))]
    md = table(results)
    (args.out.parent / f"{args.out.name}.md").write_text(
        "# QuadDepthAvoid-v0: a model chosen among a run's snapshots on validation courses\n\n"
        "`python experiments/quad/quad_select.py --runs R`; each pick's success on the milestones' evaluation "
        "courses (seeds 5,000,000+) against the same run's milestone; pooled over seeds, 95 % Wilson interval.\n\n"
        + md + "\n")
    plot(results, args.out.parent / f"{args.out.name}.png")
    print(md)
    return md


if __name__ == "__main__":
    main()
