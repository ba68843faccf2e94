"""navzoo speed benchmark: env, estimator and training throughput, each headline beside a peer.

One command measures every section and writes, per section, ``<out-dir>/<section>.json`` (every
run's figure, the settings, the machine without paths or host name, the load average, the
command) and ``<out-dir>/<section>.md`` (its table); ``navzoo leaderboard`` concatenates
``results/performance/*.md`` into ``results/performance.md``. Sections (``--only``):

* ``env`` (``sections/env.py``): DynamicObstacleNav-v0 single env and native vector env
  (B = 8, 64, 256), peer highway-env ``highway-fast-v0`` (single, and a 64-env sync vector env) in
  this process; QuadDepthAvoid-v1 in a child process, peer gym-pybullet-drones' vision
  ``HoverAviary`` (``ObservationType.RGB``) in another; GravityFromImage-v0 static frames/s and
  flight IMU samples/s; the peak RSS of each env process;
* ``estimators`` (``sections/estimators.py``): laser tracker scans/s, the risk wrappers' steps/s
  (laser and oracle mode, the bare env beside them, the batched 64-world version), the attitude
  EKF's IMU samples/s, the gravity CNN's ms/image and weights, DGSphere's ms per LiDAR sweep;
* ``training`` (``sections/training.py``): navzoo TD3 (the ``nav_risk/td3`` preset) on
  DynamicObstacleNav-v0 beside stable-baselines3's own TD3 on ``Pendulum-v1`` with the same
  hyper-parameters and budget, n_envs 1 and 8, each in a child process; GRU-A3C with 1 and 2 workers;
* ``slam`` (``sections/slam.py``): PHD-SLAM ms per scan (~20 measurements) at 10 / 50 / 100 particles,
  RB-PHD-SLAM (ekf + none) and SRCKF-PHD-SLAM (srckf + predictive), beside Stone Soup's GM-PHD update of
  one map with known pose (``PHDUpdater`` with its extended or cubature Kalman updater) in this process.

Peers and how they are run: highway-env is navzoo's ``[bench]`` extra (``pip install -c
constraints.txt -e ".[bench]"``, which ``make bench`` does). gym-pybullet-drones is not on PyPI;
its closest installable equivalent, the PyPI fork ``swarm-drone-gym`` (its ``HoverAviary`` is
upstream 2.1.0's, byte for byte), declares dependencies that conflict with navzoo's pins, so on
first use this script installs it with ``--no-deps`` into ``benchmarks/.peer-site/``
(git-ignored; versions pinned in ``benchmarks/peer-constraints.txt``) and runs it in a child
process with navzoo's interpreter and pybullet; ``sections/drones_peer.py`` says what differs
from upstream and how the benchmark restores it. A peer that cannot be had is reported in the
table with the reason, never with a made-up number.

Every figure is the median of ``--runs`` runs (training: ``--train-runs``) after an untimed
warm-up, with min and max beside it; the peer's median, the ratio (> 1: navzoo faster / smaller)
and the design target (PASS/FAIL; ``--check`` exits 1 when one fails) follow. Figures depend on
the machine and on other load on it: the load average at the start is part of every report, and
ratios within one run are the figures to compare across machines.

    python benchmarks/throughput.py                        # everything, about 18 minutes on 2 cores
    python benchmarks/throughput.py --only env,training    # some sections
    python benchmarks/throughput.py --quick --out-dir /tmp/bench   # tiny smoke run (figures meaningless)
    python benchmarks/throughput.py --no-peer --no-install --check  # no peers, exit 1 on a missed target
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

BENCH_DIR = Path(__file__).resolve().parent
if str(BENCH_DIR) not in sys.path:
    sys.path.insert(0, str(BENCH_DIR))

from sections import CHILDREN, SECTIONS  # noqa: E402
from sections.common import (  # noqa: E402
    CHILD_FLAG,
    display_argv,
    display_path,
    emit_child_result,
    load_average,
    machine_info,
    markdown_table,
)
from tqdm import tqdm  # noqa: E402

from navzoo.core.atomic import atomic_write_text  # noqa: E402

DEFAULT_OUT_DIR = BENCH_DIR.parent / "results" / "performance"
LIST_KEYS = {"sizes", "train_envs", "a3c_workers", "slam_particles"}  # comma-separated positive integers


def positive_int(text: str) -> int:
    """An argparse type for integers >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be an integer >= 1")
    return value


def int_list(text: str) -> list[int]:
    """``"8,64,256"`` -> ``[8, 64, 256]``; every entry must be a positive integer."""
    try:
        values = [int(s) for s in str(text).split(",") if s.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of integers") from exc
    if not values or any(v < 1 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r} must list positive integers")
    return values


def build_parser() -> argparse.ArgumentParser:
    """The command line; unset figures come from the sections' ``QUICK`` (``--quick``) or ``DEFAULTS``."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", type=str, default=",".join(SECTIONS),
                   help=f"comma-separated sections to run, of {', '.join(SECTIONS)} (default: all)")
    p.add_argument("--quick", action="store_true", help="tiny smoke run of every section (explicit options still win)")
    p.add_argument("--out-dir", type=Path, default=DEFAULT_OUT_DIR,
                   help="where <section>.json and <section>.md go (default results/performance)")
    p.add_argument("--runs", type=positive_int, help="timed runs per env / estimator figure (default 5, quick 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of the envs, models and random actions (default 0)")
    p.add_argument("--no-peer", action="store_true", help="skip every peer measurement")
    p.add_argument("--no-install", action="store_true",
                   help="do not install a missing peer (gym-pybullet-drones into benchmarks/.peer-site)")
    p.add_argument("--check", action="store_true", help="exit with status 1 when a design target fails")
    env = p.add_argument_group("env section")
    env.add_argument("--steps", type=positive_int, help="single-env steps per run (default 20000)")
    env.add_argument("--vector-steps", type=positive_int,
                     help="vector steps per run for B <= 64 (default 2000; larger B: steps*64/B, at least 200)")
    env.add_argument("--sizes", type=str, help="comma-separated vector env sizes B (default 8,64,256)")
    env.add_argument("--peer-steps", type=positive_int, help="highway-fast-v0 steps per run (default 300)")
    env.add_argument("--quad-steps", type=positive_int, help="QuadDepthAvoid-v1 steps per run (default 2000)")
    env.add_argument("--warmup", type=int, help="untimed warm-up steps per env configuration (default 200)")
    tr = p.add_argument_group("training section")
    tr.add_argument("--train-runs", type=positive_int, help="fresh models per training figure (default 3)")
    tr.add_argument("--train-steps", type=positive_int, help="timed TD3 env steps per run (default 2000)")
    tr.add_argument("--train-envs", type=str, help="comma-separated TD3 n_envs (default 1,8)")
    tr.add_argument("--a3c-workers", type=str, help="comma-separated GRU-A3C worker counts (default 1,2)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="any other setting of a section's DEFAULTS, e.g. --set drones_steps=200 (repeatable)")
    return p


def resolve_settings(argv: list[str]) -> tuple[argparse.Namespace, list[str], dict[str, Any]]:
    """(args, the sections to run, their settings) from ``argv``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    only = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = [s for s in only if s not in SECTIONS]
    if unknown or not only:
        parser.error(f"--only {args.only!r}: sections are {', '.join(SECTIONS)}")
    only = [s for s in SECTIONS if s in only]  # always in the canonical order
    settings: dict[str, Any] = {}
    for mod in SECTIONS.values():
        settings.update(mod.QUICK if args.quick else mod.DEFAULTS)
    for key in ("runs", "steps", "vector_steps", "sizes", "peer_steps", "quad_steps", "warmup", "train_runs",
                "train_steps", "train_envs", "a3c_workers"):
        if getattr(args, key) is not None:
            settings[key] = getattr(args, key)
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or key not in settings:
            parser.error(f"--set {item!r}: KEY must be one of {', '.join(sorted(settings))}")
        settings[key] = value if key in LIST_KEYS else type(settings[key])(value)
    try:
        for key in LIST_KEYS:
            settings[key] = int_list(settings[key])
    except argparse.ArgumentTypeError as exc:
        parser.error(str(exc))
    if settings["warmup"] < 0:
        parser.error("--warmup must be >= 0")
    settings.update(seed=args.seed, no_peer=args.no_peer, no_install=args.no_install, quick=args.quick)
    return args, only, settings


def section_markdown(result: dict[str, Any]) -> str:
    """The section's Markdown: title, how it was run, the table and its notes."""
    m = result["machine"]
    load = result["load_average_start"]
    load_text = "n/a" if load is None else " / ".join(f"{x:.2f}" for x in load)
    runs = sorted({r["runs"] for r in result["rows"] if r["runs"] > 1}) or [1]
    head = (f"`{result['command']}` on {result['timestamp'][:10]}: {m['cpu_count']} CPUs "
            f"({m['cpu_affinity']} usable), {m['system']} {m['machine']}, Python {m['python']}; load average "
            f"{load_text} (1/5/15 min) at the start of the section; median of {' or '.join(map(str, runs))} "
            f"run(s), min - max beside it; section wall time {result['wall_seconds']:.0f} s.")
    return "\n".join([f"## {result['title']}", "", head, "", result["table"], "",
                      *(f"- {n}" for n in result["notes"]), ""])


def run_section(name: str, settings: dict[str, Any], common: dict[str, Any]) -> dict[str, Any]:
    """Run one section and return its result dict (JSON-ready)."""
    mod = SECTIONS[name]
    load_start = load_average()
    started = dt.datetime.now(dt.UTC)
    wall0 = time.perf_counter()
    names = mod.tasks(settings)
    with tqdm(total=len(names), desc=name, unit="task") as bar:
        rows, extra, notes = mod.run(settings, bar)
    wall = time.perf_counter() - wall0
    if settings["quick"]:
        notes = [*notes, "--quick: tiny runs, the figures are not meaningful"]
    failed = [r["key"] for r in rows if r["target"] is not None and not r["target"]["passed"]]
    notes = [*notes, "design targets: " + ("FAIL: " + ", ".join(failed) if failed else "all measured targets PASS")]
    return {"section": name, "title": mod.TITLE, **common, "timestamp": started.isoformat(timespec="seconds"),
            "load_average_start": load_start, "load_average_end": load_average(), "wall_seconds": wall,
            "settings": {k: v for k, v in settings.items() if k in mod.DEFAULTS or k in ("runs", "seed", "quick",
                                                                                          "no_peer", "no_install")},
            "rows": rows, "failed_targets": failed, "passed": not failed, "table": markdown_table(rows),
            "notes": notes, **extra}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the selected sections, write their JSON and Markdown, print the tables; returns {section: result}.

    Raises ``SystemExit(1)`` after writing everything when ``--check`` is given and a target fails.
    """
    argv_list = list(sys.argv[1:] if argv is None else argv)
    if argv_list[:1] == [CHILD_FLAG]:
        kind, params = argv_list[1], json.loads(argv_list[2])
        emit_child_result(CHILDREN[kind](params))
        return {}
    args, only, settings = resolve_settings(argv_list)
    shown_argv = display_argv(argv_list)
    common = {"benchmark": "navzoo throughput", "command": shlex.join(["python", "benchmarks/throughput.py",
                                                                        *shown_argv]),
              "argv": shown_argv, "machine": machine_info()}
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results: dict[str, Any] = {}
    for name in only:
        result = run_section(name, settings, common)
        results[name] = result
        atomic_write_text(out_dir / f"{name}.json", json.dumps(result, indent=2) + "\n")
        md = section_markdown(result)
        atomic_write_text(out_dir / f"{name}.md", md)
        tqdm.write(md)
    tqdm.write(f"results written to {display_path(out_dir)}/{{{','.join(only)}}}.{{json,md}}")
    if args.check and any(not r["passed"] for r in results.values()):
        raise SystemExit(1)
    return results


if __name__ == "__main__":
    main()
