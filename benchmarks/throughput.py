"""Throughput benchmark of the navzoo envs (steps per second): DynamicObstacleNav-v0, QuadDepthAvoid-v0.

What it measures, each configuration ``--runs`` times (median, min and max are reported):

* the single env ``gym.make("DynamicObstacleNav-v0")`` with its defaults (gym.make's wrappers
  and the default 500-step episode limit), driven by random actions drawn with numpy before the
  timed loop; it is reset whenever an episode is terminated or truncated and the reset time counts;
* the native vector env ``gym.make_vec("DynamicObstacleNav-v0", num_envs=B,
  vectorization_mode="vector_entry_point")`` for each B in ``--sizes``, which resets finished
  worlds itself; env-steps/s = B * steps / seconds;
* as a peer, when highway-env is installed, ``gym.make("highway-fast-v0")`` in the same way
  (actions pre-sampled from its action space), and the ratio navzoo-single / highway;
* peak RSS (``ru_maxrss``) after the single-env runs and after the vector runs, and the
  resident memory (``VmRSS``) added by creating and stepping a 64-env vector env;
* ``gym.make("QuadDepthAvoid-v0")`` with its defaults (84 x 84 depth, level 1) in a fresh
  spawned process, so its peak RSS is that of one env process alone; random actions are
  drawn before the timed loop, resets count (``--quad-steps`` per run, ``--no-quad`` skips).

Every configuration is warmed up first (numba compiles on the first call); warm-up is untimed.
The design thresholds (single env >= 5000 steps/s, 64-env vector >= 50000 env-steps/s, quad
>= 400 steps/s per process with < 300 MB RSS) are marked PASS/FAIL in the table; the exit
code is 0 regardless unless ``--check`` is given.

Run it from the repository root::

    python benchmarks/throughput.py                 # full run, a few minutes
    python benchmarks/throughput.py --quick         # tiny smoke run
    python benchmarks/throughput.py --check         # exit 1 when a threshold fails

A Markdown table goes to stdout; all raw numbers, machine info, the command line and a
timestamp go to ``--out`` (default ``results/performance/throughput.json``), and the table with
its summary to the same path with a ``.md`` suffix.
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib.util
import json
import math
import os
import platform
import resource
import shlex
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

ENV_ID = "DynamicObstacleNav-v0"
PEER_ID = "highway-fast-v0"
SINGLE_THRESHOLD = 5000.0  # steps/s of the single env (design target)
VECTOR_THRESHOLD = 50000.0  # env-steps/s of the 64-env vector env (design target)
VECTOR_THRESHOLD_SIZE = 64
QUAD_ID = "QuadDepthAvoid-v0"
QUAD_THRESHOLD = 400.0  # steps/s per process at 84 x 84 (design target)
QUAD_RSS_LIMIT = 300.0  # MB peak RSS of a quad env process
DEFAULTS = {"runs": 5, "steps": 20000, "vector_steps": 2000, "sizes": "8,64,256", "peer_steps": 300, "warmup": 200,
            "quad_steps": 2000}
QUICK = {"runs": 2, "steps": 300, "vector_steps": 50, "sizes": "8", "peer_steps": 20, "warmup": 50, "quad_steps": 30}
PEER_WARMUP = 10  # highway-env needs no compilation; a few steps load its modules
MIN_SCALED_VECTOR_STEPS = 200
DEFAULT_OUT = Path(__file__).resolve().parents[1] / "results" / "performance" / "throughput.json"


# --------------------------------------------------------------------------- arguments
def parse_sizes(text: str) -> list[int]:
    """Parse ``"8,64,256"`` into ``[8, 64, 256]``; every size must be a positive integer."""
    try:
        sizes = [int(s) for s in text.split(",") if s.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--sizes {text!r} is not a comma-separated list of integers") from exc
    if not sizes or any(s < 1 for s in sizes):
        raise argparse.ArgumentTypeError(f"--sizes {text!r} must list positive integers")
    return sizes


def positive_int(text: str) -> int:
    """An argparse type for integers >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be an integer >= 1")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser; options left unset fall back to ``--quick`` or the defaults."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=positive_int, help=f"timed runs per configuration (default {DEFAULTS['runs']})")
    p.add_argument("--steps", type=positive_int,
                   help=f"single-env steps per run (default {DEFAULTS['steps']})")
    p.add_argument("--vector-steps", type=positive_int,
                   help=f"vector steps per run for B <= 64 (default {DEFAULTS['vector_steps']}); larger B use "
                        f"steps*64/B, at least {MIN_SCALED_VECTOR_STEPS}")
    p.add_argument("--sizes", type=str, help=f"comma-separated vector sizes B (default {DEFAULTS['sizes']})")
    p.add_argument("--peer-steps", type=positive_int,
                   help=f"{PEER_ID} steps per run (default {DEFAULTS['peer_steps']})")
    p.add_argument("--warmup", type=int, help=f"untimed warm-up steps per configuration (default {DEFAULTS['warmup']})")
    p.add_argument("--seed", type=int, default=0, help="seed of the envs and of the random actions (default 0)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help="JSON output (default results/performance/throughput.json next to this script)")
    p.add_argument("--quick", action="store_true",
                   help="tiny smoke run: runs=2, steps=300, vector-steps=50, sizes=8 (explicit options still win)")
    p.add_argument("--no-peer", action="store_true", help=f"skip the {PEER_ID} peer measurement")
    p.add_argument("--quad-steps", type=positive_int,
                   help=f"{QUAD_ID} steps per run (default {DEFAULTS['quad_steps']})")
    p.add_argument("--no-quad", action="store_true", help=f"skip the {QUAD_ID} measurement")
    p.add_argument("--check", action="store_true", help="exit with status 1 when a threshold fails")
    return p


def resolve_args(argv: list[str] | None) -> argparse.Namespace:
    """Parse ``argv`` and fill unset options from ``QUICK`` (with ``--quick``) or ``DEFAULTS``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    base = QUICK if args.quick else DEFAULTS
    for key, value in base.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    try:
        args.sizes = parse_sizes(args.sizes)
    except argparse.ArgumentTypeError as exc:
        parser.error(str(exc))
    if args.warmup < 0:
        parser.error("--warmup must be >= 0")
    return args


def vector_steps_for(num_envs: int, vector_steps: int) -> int:
    """Steps per run for a vector env of ``num_envs`` worlds.

    B <= 64 use ``vector_steps``; larger B use ``vector_steps * 64 / B`` (so a run takes about
    as long), but at least ``MIN_SCALED_VECTOR_STEPS`` and never more than ``vector_steps``.
    """
    if num_envs <= 64:
        return vector_steps
    return min(vector_steps, max(MIN_SCALED_VECTOR_STEPS, vector_steps * 64 // num_envs))


# --------------------------------------------------------------------------- memory
def peak_rss_mb() -> float:
    """Peak resident set size of this process in MB (``ru_maxrss`` is KB on Linux, bytes on macOS)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0) if sys.platform == "darwin" else peak / 1024.0


def current_rss_mb() -> float | None:
    """Current resident set size in MB from ``/proc/self/status`` (``VmRSS``); None where unavailable."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def measure_vector_rss(num_envs: int, steps: int, seed: int) -> dict[str, Any]:
    """RSS (MB) before and after creating a ``num_envs`` vector env, resetting it and stepping it ``steps`` times."""
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, num_envs, 2)).astype(np.float32)
    before = current_rss_mb()
    env = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point")
    env.reset(seed=seed)
    for a in actions:
        env.step(a)
    after = current_rss_mb()
    env.close()
    delta = None if before is None or after is None else after - before
    return {"num_envs": num_envs, "steps": steps, "rss_before_mb": before, "rss_after_mb": after, "rss_delta_mb": delta}


# --------------------------------------------------------------------------- timing
def summarize(config: str, rates: list[float], seconds: list[float], **extra: Any) -> dict[str, Any]:
    """Per-run rates and times of one configuration with their median, min and max."""
    return {
        "config": config,
        **extra,
        "runs": len(rates),
        "steps_per_s": rates,
        "seconds": seconds,
        "median": statistics.median(rates),
        "min": min(rates),
        "max": max(rates),
    }


def time_single(env: gym.Env, actions) -> tuple[float, int]:
    """Step ``env`` once per action, resetting on termination/truncation; returns (seconds, resets).

    ``actions`` is a pre-generated sequence, so no sampling happens inside the timed loop.
    """
    resets = 0
    step, reset = env.step, env.reset
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
            resets += 1
    return time.perf_counter() - t0, resets


def bench_single(env_id: str, steps: int, runs: int, warmup: int, seed: int, *, config: str,
                 make_actions, desc: str) -> dict[str, Any]:
    """Time ``runs`` runs of ``steps`` steps of ``gym.make(env_id)``.

    ``make_actions(env, n, rng_seed)`` returns ``n`` actions; it is called outside the timed loop.
    The env is reset once, warmed up with ``warmup`` untimed steps, then each run continues the
    running episodes (resetting when one ends; the reset counts in the time).
    """
    env = gym.make(env_id)
    try:
        env.reset(seed=seed)
        if warmup:
            time_single(env, make_actions(env, warmup, seed + 10_000))
        rates, seconds, resets = [], [], []
        for run in tqdm(range(runs), desc=desc, unit="run"):
            actions = make_actions(env, steps, seed + 1 + run)
            sec, n_resets = time_single(env, actions)
            rates.append(steps / sec)
            seconds.append(sec)
            resets.append(n_resets)
    finally:
        env.close()
    return summarize(config, rates, seconds, env_id=env_id, steps_per_run=steps, resets=resets)


def navzoo_actions(env: gym.Env, n: int, seed: int) -> np.ndarray:
    """``n`` uniform random actions in [-1, 1]^2 for the navzoo env, drawn with numpy."""
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 2)).astype(np.float32)


def space_actions(env: gym.Env, n: int, seed: int) -> list:
    """``n`` actions pre-sampled from ``env.action_space`` (seeded), for envs with other action spaces."""
    env.action_space.seed(seed)
    return [env.action_space.sample() for _ in range(n)]


def bench_vector(num_envs: int, steps: int, runs: int, warmup: int, seed: int) -> dict[str, Any]:
    """Time ``runs`` runs of ``steps`` steps of the native ``num_envs`` vector env (it autoresets itself)."""
    env = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(seed + num_envs)
    try:
        env.reset(seed=seed)
        for a in rng.uniform(-1.0, 1.0, (warmup, num_envs, 2)).astype(np.float32):
            env.step(a)
        rates, seconds = [], []
        step = env.step
        for _ in tqdm(range(runs), desc=f"vector B={num_envs}", unit="run"):
            actions = rng.uniform(-1.0, 1.0, (steps, num_envs, 2)).astype(np.float32)
            t0 = time.perf_counter()
            for a in actions:
                step(a)
            sec = time.perf_counter() - t0
            rates.append(num_envs * steps / sec)
            seconds.append(sec)
    finally:
        env.close()
    return summarize(f"navzoo vector B={num_envs}", rates, seconds, env_id=ENV_ID, num_envs=num_envs,
                     steps_per_run=steps, env_steps_per_run=num_envs * steps)


def _quad_child(steps: int, runs: int, warmup: int, seed: int) -> dict[str, Any]:
    """Body of the quad measurement, run in a spawned process: timing and this process's peak RSS."""
    import navzoo  # noqa: F401

    entry = bench_single(QUAD_ID, steps, runs, warmup, seed, config="quad single 84x84", make_actions=space_actions,
                         desc="quad")
    entry["peak_rss_mb"] = peak_rss_mb()
    return entry


QUAD_CHILD_FLAG = "--quad-child"  # internal: this script re-run as the quad measurement process


def bench_quad(steps: int, runs: int, warmup: int, seed: int) -> dict[str, Any]:
    """QuadDepthAvoid-v0 steps/s and peak RSS, measured by this script re-run in a fresh process."""
    import subprocess

    cmd = [sys.executable, str(Path(__file__).resolve()), QUAD_CHILD_FLAG, str(steps), str(runs), str(warmup),
           str(seed)]
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def highway_available() -> tuple[bool, str | None]:
    """Whether highway-env can be imported (importing it registers its ids); returns (ok, version)."""
    if importlib.util.find_spec("highway_env") is None:
        return False, None
    try:
        import highway_env
    except ImportError:
        return False, None
    return True, getattr(highway_env, "__version__", None)


# --------------------------------------------------------------------------- report
def machine_info() -> dict[str, Any]:
    """Platform, Python, CPU and library versions of this machine."""
    import numba

    import navzoo

    try:
        affinity = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        affinity = None
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor(),
        "python": platform.python_version(),
        "python_implementation": platform.python_implementation(),
        "executable": sys.executable,
        "cpu_count": os.cpu_count(),
        "cpu_affinity": affinity,
        "numpy": np.__version__,
        "gymnasium": gym.__version__,
        "numba": numba.__version__,
        "navzoo": navzoo.__version__,
    }


def load_average() -> list[float] | None:
    """The 1/5/15-minute load average (other work on the machine lowers the figures); None where unavailable."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def threshold_check(entry: dict[str, Any] | None, minimum: float) -> dict[str, Any]:
    """PASS/FAIL of a configuration's median against ``minimum``; ``passed`` is None when it was not measured."""
    if entry is None:
        return {"minimum": minimum, "median": None, "passed": None}
    return {"minimum": minimum, "median": entry["median"], "passed": bool(entry["median"] >= minimum)}


def markdown_table(rows: list[tuple[dict[str, Any], str]]) -> str:
    """A Markdown table of (result, check-text) rows: config, median, min, max, runs, check."""
    lines = ["| config | median steps/s | min | max | runs | check |", "|---|---:|---:|---:|---:|---|"]
    for r, check in rows:
        nums = " | ".join(f"{r[k]:,.0f}" for k in ("median", "min", "max"))
        lines.append(f"| {r['config']} | {nums} | {r['runs']} | {check} |")
    return "\n".join(lines)


def check_text(check: dict[str, Any], unit: str) -> str:
    """``PASS (>= 5,000 steps/s)`` or ``FAIL (...)`` for a threshold check."""
    return f"{'PASS' if check['passed'] else 'FAIL'} (>= {check['minimum']:,.0f} {unit})"


# --------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the benchmark, print the Markdown table, write the JSON file and return the result dict.

    Raises ``SystemExit(1)`` after writing the results when ``--check`` is given and a threshold fails.
    """
    import navzoo  # noqa: F401  (registers DynamicObstacleNav-v0)

    argv_list = list(sys.argv[1:] if argv is None else argv)
    if argv_list[:1] == [QUAD_CHILD_FLAG]:
        print(json.dumps(_quad_child(*(int(v) for v in argv_list[1:5]))))
        return {}
    args = resolve_args(argv_list)
    started = dt.datetime.now(dt.timezone.utc)
    load_start = load_average()
    wall0 = time.perf_counter()

    # single env
    single = bench_single(ENV_ID, args.steps, args.runs, args.warmup, args.seed, config="navzoo single",
                          make_actions=navzoo_actions, desc="single")
    peak_after_single = peak_rss_mb()

    # memory of a 64-env vector env, measured before the timed vector runs allocate anything
    vector64_rss = measure_vector_rss(64, max(args.warmup, 1), args.seed)

    # vector envs
    vector: dict[str, dict[str, Any]] = {}
    for b in args.sizes:
        vector[str(b)] = bench_vector(b, vector_steps_for(b, args.vector_steps), args.runs, args.warmup, args.seed)
    peak_after_vector = peak_rss_mb()

    # peer
    peer: dict[str, Any] | None = None
    peer_note: str
    ratio: float | None = None
    highway_version = None
    if args.no_peer:
        peer_note = "peer skipped (--no-peer)"
    else:
        ok, highway_version = highway_available()
        if not ok:
            peer_note = "highway-env not installed; peer skipped"
        else:
            peer = bench_single(PEER_ID, args.peer_steps, args.runs, min(args.warmup, PEER_WARMUP), args.seed,
                                config=f"{PEER_ID} (peer)", make_actions=space_actions, desc=PEER_ID)
            ratio = single["median"] / peer["median"]
            peer_note = f"ratio navzoo-single / {PEER_ID}: {ratio:,.1f}x"
    quad = None if args.no_quad else bench_quad(args.quad_steps, args.runs, min(args.warmup, 20), args.seed)
    wall = time.perf_counter() - wall0

    checks = {
        "single": threshold_check(single, SINGLE_THRESHOLD),
        f"vector_{VECTOR_THRESHOLD_SIZE}": threshold_check(vector.get(str(VECTOR_THRESHOLD_SIZE)), VECTOR_THRESHOLD),
    }
    rows = [(single, check_text(checks["single"], "steps/s"))]
    for b, entry in vector.items():
        text = check_text(checks[f"vector_{b}"], "env-steps/s") if int(b) == VECTOR_THRESHOLD_SIZE else ""
        rows.append((entry, text))
    if peer is not None:
        rows.append((peer, ""))
    if quad is not None:
        checks["quad"] = threshold_check(quad, QUAD_THRESHOLD)
        checks["quad_rss"] = {"maximum": QUAD_RSS_LIMIT, "peak_rss_mb": quad["peak_rss_mb"],
                              "passed": bool(quad["peak_rss_mb"] < QUAD_RSS_LIMIT)}
        rss_check = f"{'PASS' if checks['quad_rss']['passed'] else 'FAIL'} (peak RSS {quad['peak_rss_mb']:.0f} MB < " \
                    f"{QUAD_RSS_LIMIT:.0f})"
        rows.append((quad, check_text(checks["quad"], "steps/s") + "; " + rss_check))
    table = markdown_table(rows)
    failed = [name for name, c in checks.items() if c["passed"] is False]

    rss = vector64_rss["rss_delta_mb"]
    rss_text = "n/a" if rss is None else f"{rss:+.1f} MB (VmRSS {vector64_rss['rss_after_mb']:.1f} MB after)"
    summary_lines = [
        peer_note,
        f"peak RSS: {peak_after_single:.1f} MB after single-env runs, {peak_after_vector:.1f} MB after vector runs; "
        f"64-env vector env: {rss_text}",
        f"thresholds: {'FAIL: ' + ', '.join(failed) if failed else 'all measured thresholds PASS'}; "
        f"wall time {wall:.1f} s; load average {load_start} at start, {load_average()} at end",
    ]
    if args.quick:
        summary_lines.append("(--quick: tiny runs, the figures are not meaningful)")
    print(table)
    print()
    print("\n".join(summary_lines))

    script = Path(__file__)
    result: dict[str, Any] = {
        "benchmark": "navzoo env throughput",
        "timestamp": started.isoformat(timespec="seconds"),
        "command": shlex.join([Path(sys.executable).name, str(script), *argv_list]),
        "argv": argv_list,
        "settings": {
            "runs": args.runs,
            "steps": args.steps,
            "vector_steps": args.vector_steps,
            "vector_steps_per_size": {str(b): vector_steps_for(b, args.vector_steps) for b in args.sizes},
            "sizes": args.sizes,
            "peer_steps": args.peer_steps,
            "warmup": args.warmup,
            "seed": args.seed,
            "quick": args.quick,
            "no_peer": args.no_peer,
            "quad_steps": args.quad_steps,
            "no_quad": args.no_quad,
        },
        "machine": {**machine_info(), "highway_env": highway_version, "load_average_start": load_start,
                    "load_average_end": load_average()},
        "single": single,
        "vector": vector,
        "peer": peer if peer is not None else {"env_id": PEER_ID, "skipped": peer_note},
        "ratio_single_over_peer": ratio,
        "quad": quad if quad is not None else {"env_id": QUAD_ID, "skipped": "--no-quad"},
        "memory": {
            "peak_rss_mb_after_single": peak_after_single,
            "peak_rss_mb_after_vector": peak_after_vector,
            "vector64": vector64_rss,
        },
        "thresholds": checks,
        "passed": not failed,
        "wall_seconds": wall,
        "table": table,
        "notes": summary_lines,
    }
    for entry in [single, *vector.values(), *([peer] if peer else []), *([quad] if quad else [])]:
        if not all(math.isfinite(x) and x > 0 for x in entry["steps_per_s"]):
            raise RuntimeError(f"non-positive or non-finite rate in {entry['config']}: {entry['steps_per_s']}")

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    md = out.with_suffix(".md")
    md.write_text(
        f"# navzoo env throughput\n\n`{result['command']}` on {started:%Y-%m-%d} "
        f"({result['machine'].get('cpu_count')} CPUs, Python {platform.python_version()})\n\n"
        + table + "\n\n" + "\n".join(f"- {line}" for line in summary_lines) + "\n",
        encoding="utf-8",
    )
    print(f"results written to {out} and {md}")
    if args.check and failed:
        raise SystemExit(1)
    return result


if __name__ == "__main__":
    main()
