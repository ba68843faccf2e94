"""GRU-A3C training throughput on QuadDepthAvoid-v0 with 1 and 2 worker processes.

Each configuration trains a fresh agent (defaults of ``agent=gru_a3c``, level 1) for
``--steps`` environment steps after a ``--warmup``-step start (process start-up, env
creation and the first updates are excluded: the rate is taken between the counters at
the end of the warm-up and at the end). Writes ``results/performance/a3c_sps.json``/``.md``.

    python benchmarks/a3c_sps.py                 # 1 and 2 workers, 4000 steps each
    python benchmarks/a3c_sps.py --workers 1,2,4 --steps 2000
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "results" / "performance" / "a3c_sps.json"


def measure(n_workers: int, steps: int, warmup: int) -> dict:
    from navzoo.agents.a3c import GRUA3C

    marks: dict[str, float] = {}
    agent = GRUA3C({"id": "QuadDepthAvoid-v0", "kwargs": {"level": 1}}, n_workers=n_workers)

    def callback(stats) -> bool:
        now = time.perf_counter()
        if "t0" not in marks and agent.num_timesteps >= warmup:
            marks["t0"], marks["s0"] = now, agent.num_timesteps
        if "t0" in marks and agent.num_timesteps >= marks["s0"] + steps:
            marks["t1"], marks["s1"] = now, agent.num_timesteps
            return False
        return True

    agent.learn(total_timesteps=10**9, callback=callback, progress_bar=False)
    sps = (marks["s1"] - marks["s0"]) / (marks["t1"] - marks["t0"])
    return {"workers": n_workers, "steps": int(marks["s1"] - marks["s0"]), "seconds": marks["t1"] - marks["t0"],
            "sps": sps, "episodes": agent.num_episodes}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2)")
    p.add_argument("--steps", type=int, default=4000, help="timed env steps per configuration")
    p.add_argument("--warmup", type=int, default=500, help="untimed env steps first")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = p.parse_args(argv)
    rows = [measure(int(n), args.steps, args.warmup) for n in args.workers.split(",")]
    table = "\n".join(["| workers | env steps/s | timed steps | seconds |", "|---:|---:|---:|---:|"]
                      + [f"| {r['workers']} | {r['sps']:,.0f} | {r['steps']} | {r['seconds']:.1f} |" for r in rows])
    print(table)
    result = {"benchmark": "GRU-A3C SPS on QuadDepthAvoid-v0 level 1", "cpu_count": os.cpu_count(),
              "load_average": os.getloadavg(), "rows": rows, "table": table}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    args.out.with_suffix(".md").write_text(f"# GRU-A3C training throughput\n\n`python benchmarks/a3c_sps.py` "
                                           f"({os.cpu_count()} CPUs)\n\n{table}\n")
    return result


if __name__ == "__main__":
    main()
