"""Mutation testing of navzoo, one package at a time (issue 55 item 9; outside ``make test``).

    python experiments/mutation/mutate.py core run            # mutmut run on navzoo/core (resumable)
    python experiments/mutation/mutate.py core results        # survivors so far (mutmut results)
    python experiments/mutation/mutate.py core show NAME      # the diff of one mutant
    python experiments/mutation/mutate.py core summary        # writes core.json and updates SCORES.md

Run the long jobs through ``run.sh`` (``nohup nice -n 19``, one package at a time, in the background).
Each package gets its own mutmut state under ``mutants/<package>/`` (in .gitignore), so packages run
and resume independently: a killed run restarts where it stopped, because mutmut keeps the verdict
of every mutant already tried in ``mutants/<package>/**.meta`` and only runs those without one.

The ``[tool.mutmut]`` table of pyproject.toml holds the settings shared by all packages; this script
narrows ``only_mutate``, the test selection and the mutants folder to one package before handing the
command line to mutmut.
"""

from __future__ import annotations

import glob
import json
import os
import re
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent

# package -> (files mutated, tests run against them)
PACKAGES = {
    "core": (["navzoo/core/*"], ["tests/core"]),
    # nav2d leaves out the two soak tests (33 s and 11 s of the ~51 s that every engine mutant would cost):
    # 10,000 random steps without NaN, and the 4-world 400-step vector replay (test_nav2d_short_replay.py, 2
    # worlds and 90 steps, stands in for it)
    "nav2d": (["navzoo/envs/nav2d/*"], ["tests/envs/test_nav2d_*.py", "tests/envs/test_reward_terms.py",
                                        "tests/envs/test_misuse.py",
                                        "--deselect",
                                        "tests/envs/test_nav2d_env.py::test_ten_thousand_random_steps_without_nan",
                                        "--deselect",
                                        "tests/envs/test_nav2d_vector.py::test_env_i_replays_single_env_seeded_with_seed_plus_i"]),
    "estimators": (["navzoo/estimators/*"], ["tests/estimators"]),
    "wrappers": (["navzoo/wrappers/*"], ["tests/wrappers"]),
}

# mutmut's exit-code verdicts (mutmut.stats.status_by_exit_code, 3.10), folded into the table's columns
STATUS = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests", 34: "skipped", 36: "timeout",
          24: "timeout", -24: "timeout", 152: "timeout", 255: "timeout", -11: "segfault", -9: "segfault",
          37: "caught by type check", None: "not checked", 2: "interrupted"}
COLUMNS = ["killed", "survived", "no tests", "timeout", "suspicious", "segfault", "not checked", "equivalent"]


def tests_of(package: str) -> list[str]:
    out, args = [], list(PACKAGES[package][1])
    while args:
        pattern = args.pop(0)
        if pattern.startswith("-"):  # a pytest option and its value (--deselect path::test)
            out += [pattern, args.pop(0)]
        else:
            out += [t for t in (sorted(glob.glob(pattern, root_dir=ROOT)) if "*" in pattern else [pattern])
                    if (ROOT / t).exists()]
    return out


def mutants_dir(package: str) -> Path:
    return Path("mutants") / package


def configure(package: str):
    """Load pyproject's [tool.mutmut] and narrow it to ``package`` (before mutmut reads it anywhere)."""
    import mutmut.configuration as mc

    cfg = mc.config()
    cfg.only_mutate = list(PACKAGES[package][0])
    cfg.pytest_add_cli_args_test_selection = tests_of(package)
    cfg.mutants_dir = mutants_dir(package)
    cfg.resolved_mutated_source_paths = [(ROOT / cfg.mutants_dir / p).resolve() for p in cfg.source_paths]
    cfg.log_file_path = str(cfg.mutants_dir / "mutmut-debug.log")
    # tests that load a lab-notebook script (tests/estimators/test_tracking_accuracy.py) need it copied too
    cfg.also_copy = [*cfg.also_copy, Path("experiments")]
    return cfg


def equivalent_names(package: str) -> dict[str, str]:
    """Mutants judged equivalent in equivalent.md: ``- `name`: reason`` lines under ``## <package>``."""
    path = HERE / "equivalent.md"
    if not path.exists():
        return {}
    out, section = {}, None
    for line in path.read_text().splitlines():
        if line.startswith("## "):
            section = line[3:].strip()
        m = re.match(r"\s*[-*]\s+`([^`]+)`\s*[:-]?\s*(.*)", line)
        if m and section == package:
            out[m.group(1)] = m.group(2).strip()
    return out


def collect(package: str) -> dict:
    """Verdict of every mutant of ``package`` from mutmut's .meta files."""
    base = ROOT / mutants_dir(package)
    verdicts = {}
    for meta in sorted(base.rglob("*.py.meta")):
        data = json.loads(meta.read_text() or "{}")
        for name, code in data.get("exit_code_by_key", {}).items():
            verdicts[name] = STATUS.get(code, "suspicious")
    equivalent = equivalent_names(package)
    for name in equivalent:
        if verdicts.get(name) == "survived":
            verdicts[name] = "equivalent"
    counts = Counter(verdicts.values())
    row = {c: counts.get(c, 0) for c in COLUMNS}
    row.update({k: v for k, v in counts.items() if k not in row})
    tried = sum(v for k, v in row.items() if k != "not checked")
    non_equivalent = tried - row["equivalent"]
    row["total"] = len(verdicts)
    row["non_equivalent"] = non_equivalent
    # score = killed / non-equivalent; timeouts count as killed (the mutant made the tests hang)
    row["score"] = round((row["killed"] + row["timeout"]) / non_equivalent, 4) if non_equivalent else None
    row["survived_share"] = round((row["survived"] + row["no tests"]) / non_equivalent, 4) if non_equivalent else None
    return {"package": package, "mutate": PACKAGES[package][0], "tests": tests_of(package), "counts": row,
            "survivors": sorted(n for n, v in verdicts.items() if v in ("survived", "no tests")),
            "equivalent": {n: equivalent[n] for n in sorted(equivalent) if n in verdicts}}


def summary(package: str) -> dict:
    result = collect(package)
    (HERE / f"{package}.json").write_text(json.dumps(result, indent=1) + "\n")
    rows = []
    for pkg in PACKAGES:
        path = HERE / f"{pkg}.json"
        if path.exists():
            rows.append(json.loads(path.read_text()))
    lines = ["# Mutation scores (mutmut 3.10; generated by `python experiments/mutation/mutate.py <package> summary`)",
             "", "score = (killed + timeout) / non-equivalent mutants tried; 'no tests' are survivors no test reaches.",
             "", "| package | killed | survived | no tests | timeout | suspicious | equivalent | not checked | "
             "score | survivors |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c = r["counts"]
        score = "-" if c["score"] is None else f"{100 * c['score']:.1f} %"
        surv = "-" if c["survived_share"] is None else f"{100 * c['survived_share']:.1f} %"
        lines.append(f"| {r['package']} | {c['killed']} | {c['survived']} | {c['no tests']} | {c['timeout']} | "
                     f"{c['suspicious'] + c['segfault']} | {c['equivalent']} | {c['not checked']} | {score} | {surv} |")
    (HERE / "SCORES.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return result


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if len(argv) < 2 or argv[0] not in PACKAGES:
        print(__doc__)
        print(f"packages: {', '.join(PACKAGES)}")
        return 2
    package, args = argv[0], argv[1:]
    os.chdir(ROOT)
    if args[0] == "summary":
        summary(package)
        return 0
    configure(package)
    from mutmut.__main__ import cli

    return cli(args, prog_name=f"mutate.py {package}", standalone_mode=True)


if __name__ == "__main__":
    sys.exit(main())
