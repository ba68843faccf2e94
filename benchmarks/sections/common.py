"""Shared pieces of the benchmark sections: rows with their peer and target, child processes, reports.

A section measures a list of *rows*. A row is one headline or secondary figure of navzoo (the
per-run values, their median, min and max), optionally the same figure of a *peer* measured in
the same run (in this process or in a child process of it), the ratio navzoo / peer, and the
design target with PASS/FAIL. ``section_report`` turns the rows into the JSON dict and the
Markdown table that ``benchmarks/throughput.py`` writes to ``results/performance/<section>.json``
and ``.md``.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

BENCH_DIR = Path(__file__).resolve().parents[1]
ROOT = BENCH_DIR.parent
ENTRY = BENCH_DIR / "throughput.py"
CHILD_FLAG = "--child"  # internal: throughput.py re-run as a measurement child process
RESULT_MARK = "BENCH-RESULT "  # a child's result line on stdout (peers print their own chatter too)


# --------------------------------------------------------------------------- figures
def stats(values: list[float]) -> dict[str, Any]:
    """Per-run values with their median, min and max (the values must be finite and > 0)."""
    values = [float(v) for v in values]
    if not values or not all(v > 0 and v == v and v != float("inf") for v in values):
        raise RuntimeError(f"non-positive or non-finite measurement: {values}")
    return {"values": values, "median": statistics.median(values), "min": min(values), "max": max(values),
            "runs": len(values)}


def row(key: str, figure: str, unit: str, values: list[float], *, higher_is_better: bool = True,
        target: tuple[str, float] | None = None, peer: dict[str, Any] | None = None, **extra: Any) -> dict[str, Any]:
    """One row: navzoo's figure, its target (``(">=", 5000)``) and its peer (``peer_figure`` / ``peer_skipped``).

    ``ratio`` is navzoo / peer for rates (higher is better) and peer / navzoo for times, so a
    ratio above 1 always means navzoo is faster.
    """
    entry: dict[str, Any] = {"key": key, "figure": figure, "unit": unit, "higher_is_better": higher_is_better,
                             **stats(values), "target": None, "peer": peer, "ratio": None, **extra}
    if target is not None:
        op, value = target
        med = entry["median"]
        passed = {">=": med >= value, "<=": med <= value, "<": med < value}[op]
        entry["target"] = {"op": op, "value": value, "passed": bool(passed)}
    if peer is not None and peer.get("median"):
        entry["ratio"] = entry["median"] / peer["median"] if higher_is_better else peer["median"] / entry["median"]
    return entry


def peer_figure(figure: str, values: list[float], **extra: Any) -> dict[str, Any]:
    """A measured peer: its description, per-run values and summary."""
    return {"figure": figure, **stats(values), **extra}


def peer_skipped(figure: str, reason: str, **extra: Any) -> dict[str, Any]:
    """A peer that was not measured, and exactly why (shown in the table instead of a number)."""
    return {"figure": figure, "skipped": reason, **extra}


def fmt(value: float, unit: str) -> str:
    """A figure for the table: rates with thousands separators, milliseconds with two decimals."""
    if unit.startswith("ms"):
        return f"{value:,.2f}"
    if unit == "MB":
        return f"{value:,.0f}"
    return f"{value:,.0f}" if value >= 100 else f"{value:,.1f}"


def target_text(r: dict[str, Any]) -> str:
    t = r["target"]
    if t is None:
        return "-"
    return f"{'PASS' if t['passed'] else 'FAIL'} ({t['op']} {fmt(t['value'], r['unit'])})"


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The section's table: navzoo median (min - max), the peer beside it, the ratio and the target."""
    lines = ["| figure | unit | navzoo median (min - max) | runs | peer | peer median | ratio (> 1: navzoo better) "
             "| target |",
             "|---|---|---:|---:|---|---:|---:|---|"]
    for r in rows:
        nav = f"{fmt(r['median'], r['unit'])} ({fmt(r['min'], r['unit'])} - {fmt(r['max'], r['unit'])})"
        p = r["peer"]
        if p is None:
            peer, peer_med, ratio = "-", "-", "-"
        elif "skipped" in p:
            peer, peer_med, ratio = f"{p['figure']}: {p['skipped']}", "-", "-"
        else:
            peer, peer_med = p["figure"], fmt(p["median"], r["unit"])
            ratio = f"{r['ratio']:,.2f}x"
        lines.append(f"| {r['figure']} | {r['unit']} | {nav} | {r['runs']} | {peer} | {peer_med} | {ratio} | "
                     f"{target_text(r)} |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- machine
def _proc_status_mb(field: str) -> float | None:
    """A ``/proc/self/status`` memory field (``VmRSS``, ``VmHWM``) in MB; None where unavailable."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def peak_rss_mb() -> float:
    """Peak resident set size of this process in MB.

    ``VmHWM`` where Linux has it: ``ru_maxrss`` survives ``exec``, so in a child started by
    ``subprocess`` it reports the parent's size at the fork, not the child's own peak.
    """
    hwm = _proc_status_mb("VmHWM")
    if hwm is not None:
        return hwm
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0) if sys.platform == "darwin" else peak / 1024.0


def current_rss_mb() -> float | None:
    """Current resident set size in MB (``VmRSS``); None where unavailable."""
    return _proc_status_mb("VmRSS")


def load_average() -> list[float] | None:
    """The 1/5/15-minute load average (other work on the machine lowers the figures); None where unavailable."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def machine_info() -> dict[str, Any]:
    """Platform, Python, CPU count and library versions; no paths and no host name."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        affinity = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        affinity = None
    versions = {}
    for dist in ("navzoo", "numpy", "gymnasium", "numba", "pybullet", "torch", "stable_baselines3", "highway-env"):
        try:
            versions[dist] = version(dist)
        except PackageNotFoundError:
            versions[dist] = None
    return {"system": platform.system(), "release": platform.release(), "machine": platform.machine(),
            "python": platform.python_version(), "python_implementation": platform.python_implementation(),
            "cpu_count": os.cpu_count(), "cpu_affinity": affinity, "versions": versions}


def display_path(path: str | Path) -> str:
    """A path for a committed report: relative to the repository root, else only its last part."""
    p = Path(path)
    if not p.is_absolute():
        return str(p)
    try:
        return str(p.resolve().relative_to(ROOT))
    except ValueError:
        return f"DIR/{p.name}"


def display_argv(argv: list[str]) -> list[str]:
    """``argv`` with every absolute path (``--out-dir /tmp/x`` or ``--out-dir=/tmp/x``) made machine-neutral."""
    out = []
    for arg in argv:
        if arg.startswith("--") and "=" in arg:
            name, value = arg.split("=", 1)
            out.append(f"{name}={display_path(value)}" if os.path.isabs(value) else arg)
        else:
            out.append(display_path(arg) if os.path.isabs(arg) else arg)
    return out


# --------------------------------------------------------------------------- child processes
class ChildError(RuntimeError):
    """A measurement child process failed; the message carries the tail of its output."""


def run_child(kind: str, params: dict[str, Any], timeout: float | None = None,
              env: dict[str, str] | None = None) -> dict[str, Any]:
    """Run ``throughput.py --child KIND PARAMS-JSON`` in a fresh interpreter and return its JSON result.

    The child is a process of this one (the same process tree); its result is the last stdout line
    that starts with ``RESULT_MARK``, so a peer's own prints do not matter.
    """
    cmd = [sys.executable, str(ENTRY), CHILD_FLAG, kind, json.dumps(params)]
    child_env = {**os.environ, **(env or {}), "NAVZOO_BENCH_CHILD": "1"}
    proc = subprocess.run(cmd, cwd=ROOT, env=child_env, capture_output=True, text=True, timeout=timeout)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(RESULT_MARK)]
    if proc.returncode != 0 or not lines:
        tail = "\n".join((proc.stdout + "\n" + proc.stderr).strip().splitlines()[-15:])
        raise ChildError(f"child {kind} exited {proc.returncode}:\n{tail}")
    return json.loads(lines[-1][len(RESULT_MARK):])


def emit_child_result(result: dict[str, Any]) -> None:
    """Print a child's result line (see ``run_child``)."""
    sys.stdout.flush()
    print(RESULT_MARK + json.dumps(result), flush=True)


def in_child() -> bool:
    """Whether this process is a measurement child (progress bars stay off there)."""
    return os.environ.get("NAVZOO_BENCH_CHILD") == "1"
