"""The attitude tables: gravity-from-image CNNs on static frames, and gyro fusion in flight.

Data (written by the experiment scripts that train / fly, see ``experiments/attitude/``):

* ``results/attitude_static.json``: MAE roll / pitch (deg) on the 1,000-frame static test
  split (dataset seed 2, disjoint from training and validation) per method and training
  seed, and the fraction of frames kept by rejection (the paper's threshold on
  sqrt(S00 S11 S22), or validation quantiles);
* ``results/attitude_flight.json``: MAE over every 100 Hz IMU sample of an attitude EKF
  fed by the gyro and one or more gravity sources (accelerometer, CNN regression or MLE,
  LiDAR wall normals by DGSphere), per evaluation flight, and the calibration.

Both tables sit beside the paper's numbers (its Tables on the synthetic test set and the
flight). Written to ``results/tables/attitude.md``. A file that does not parse or lacks what
its table needs raises ``ValueError`` naming it (or, with ``on_error``, is left out); a file
whose provenance says it was made from a git tree with uncommitted changes gets a ``†`` note.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from navzoo.zoo.provenance import is_dirty
from navzoo.zoo.results import RESULTS_DIR, OnError, load_checked
from navzoo.zoo.tables.output import write_table
from navzoo.zoo.tables.suites import DIRTY

__all__ = ["static_table", "flight_table", "headline", "write"]


def _cell(values) -> str:
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    text = f"{np.mean(v):.2f}"
    return text + (f" ({', '.join(f'{x:.2f}' for x in v)})" if len(v) > 1 else "")


def static_table(data: dict, variants: bool = True) -> str:
    """The static-frame table; ``variants=False`` keeps the rows without a ``[...]`` training variant."""
    paper = data.get("paper", {})
    lines = ["| method | seeds | MAE roll | MAE pitch | kept | paper roll / pitch |", "|---|---:|---|---|---|---|"]
    for name, row in data["rows"].items():
        if not variants and " [" in name:
            continue
        kept = _cell(row["kept"]) if "kept" in row else "1.00"
        base = name.split(" [")[0]
        ref = "{:.3f} / {:.3f}".format(*paper[base]) if base in paper and base == name else "-"
        lines.append(f"| {name} | {len(row['seeds'])} | {_cell(row['roll'])} | {_cell(row['pitch'])} | {kept} | "
                     f"{ref} |")
    return "\n".join(lines)


def _static_notes(data: dict) -> str:
    mle = data.get("mle_runs", [])
    if not mle:
        return ""
    thresholds = ", ".join(f"{r['reject_threshold']:.2e}" for r in mle)
    return (f"\"MLE with rejection\": the paper's threshold on sqrt(S00 S11 S22), {thresholds}. The \"keep x %\" rows "
            "set the threshold to the validation quantile keeping x % of the validation frames (the paper's "
            "rejection kept 79.5 % of its synthetic test set); \"kept\" is the fraction of test frames kept. "
            "Covariance scale for the EKF (validation NIS): " + ", ".join(f"{r['cov_scale']:.3g}" for r in mle) + ".")


def flight_table(data: dict) -> str:
    """The flight table, the lowest roll + pitch MAE in bold."""
    rows = data["rows"]
    best = min(rows, key=lambda n: rows[n]["mae_roll"] + rows[n]["mae_pitch"])
    lines = ["| method | MAE roll | MAE pitch | final roll | final pitch | paper roll / pitch |",
             "|---|---|---|---|---|---|"]
    for name, row in rows.items():
        fr = np.mean([v[2] for v in row["per_flight"]])
        fp = np.mean([v[3] for v in row["per_flight"]])
        ref = "{:.3f} / {:.3f}".format(*row["paper"]) if row["paper"] else "-"
        mark = "**" if name == best else ""
        lines.append(f"| {mark}{name}{mark} | {row['mae_roll']:.3f} | {row['mae_pitch']:.3f} | {fr:.2f} | {fp:.2f} | "
                     f"{ref} |")
    return "\n".join(lines)


def _flight_notes(data: dict) -> str:
    rows, meta = data["rows"], data["meta"]
    best = min(rows, key=lambda n: rows[n]["mae_roll"] + rows[n]["mae_pitch"])
    mle, reg = meta["mle_extra"], meta["regression_extra"]
    threshold = mle.get("reject_threshold", float("nan"))
    return (f"Lowest roll + pitch MAE: **{best}**. Fixed R measured on a calibration flight (seed "
            f"{meta['calibration_seed']}, not an evaluation flight): DGSphere sigma {meta['dgsphere_sigma_deg']:.3f} "
            f"deg, accelerometer as gravity sigma {meta['accelerometer_sigma_deg']:.2f} deg. MLE: R = "
            f"{mle.get('cov_scale', 1):.3g} x S, rejection above 1.2 x {threshold:.2e}; "
            f"regression: R = {reg['residual_var']:.2e} I (validation residuals).")


def _checked(render):
    def check(path: Path, data) -> dict:
        """``data`` when its tables can be made of it, else ``ValueError`` naming the file."""
        try:
            render(data)
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            raise ValueError(f"result file {path} lacks what its table needs ({type(exc).__name__} {exc})") from None
        return data
    return check


_check_static = _checked(lambda d: (static_table(d), _static_notes(d)))
_check_flight = _checked(lambda d: (flight_table(d), _flight_notes(d), d["meta"]["eval_seeds"][0],
                                    f"{d['meta']['flights']} {d['meta']['duration_s']:.0f}"))


def _load(results_dir: Path, on_error: OnError | None = None) -> tuple[dict | None, dict | None]:
    static, flight = results_dir / "attitude_static.json", results_dir / "attitude_flight.json"
    return (load_checked(static, _check_static, on_error) if static.is_file() else None,
            load_checked(flight, _check_flight, on_error) if flight.is_file() else None)


def _mark(data: dict) -> str:
    return f" {DIRTY}" if is_dirty(data) else ""


def _dirty_note(data: dict, name: str) -> list[str]:
    if not is_dirty(data):
        return []
    prov = data["provenance"]
    commit = f" (commit {str(prov['git_commit'])[:10]})" if prov.get("git_commit") else ""
    return ["", f"{DIRTY} `{name}` was made from a git tree with uncommitted changes{commit}."]


def headline(results_dir: str | Path = RESULTS_DIR, on_error: OnError | None = None) -> str | None:
    """The static rows without training variants, and the flight table (for the README); None when there is
    no usable file (with ``on_error``)."""
    static, flight = _load(Path(results_dir), on_error)
    parts = []
    if static:
        parts += [f"Static test frames, MAE in degrees (mean over training seeds, per seed in brackets)"
                  f"{_mark(static)}:", "",
                  static_table(static, variants=False), *_dirty_note(static, "attitude_static.json")]
    if flight:
        parts += ["", f"Flight: {flight['meta']['flights']} flights of {flight['meta']['duration_s']:.0f} s, "
                  f"MAE in degrees over every IMU sample{_mark(flight)}:", "",
                  flight_table(flight), *_dirty_note(flight, "attitude_flight.json")]
    return "\n".join(parts).strip() or None


def write(results_dir: str | Path = RESULTS_DIR, on_error: OnError | None = None) -> Path | None:
    """``<results_dir>/tables/attitude.md`` from the two JSON files (None when, with ``on_error``, neither is
    usable)."""
    results_dir = Path(results_dir)
    static, flight = _load(results_dir, on_error)
    if static is None and flight is None:
        if on_error is not None:
            return None
        raise ValueError(f"neither {results_dir / 'attitude_static.json'} nor attitude_flight.json exists")
    lines = ["# Attitude: gravity from images, and gyro fusion", ""]
    if static:
        lines += ["## Static test frames", "",
                  "GravityFromImage-v0 static test split (1,000 frames, dataset seed 2; training 10,000 frames seed 0, "
                  "validation 1,000 seed 1), 30 training epochs unless a row says otherwise. MAE in degrees, mean "
                  "over training seeds (per-seed values in brackets). Built by `navzoo leaderboard` from "
                  "`results/attitude_static.json` (made by `python experiments/attitude/static_table.py`).", "",
                  static_table(static), *_dirty_note(static, "attitude_static.json"), "",
                  _static_notes(data=static), "",
                  "![test frames: true horizon red, MLE estimate green](../figures/attitude_static_frames.png)", ""]
    if flight:
        meta = flight["meta"]
        lines += ["## Flight", "",
                  f"GravityFromImage-v0 flight mode: {meta['flights']} flights of {meta['duration_s']:.0f} s on "
                  f"evaluation seeds {meta['eval_seeds'][0]}+ (square street route, 6 m/s with weaving, IMU 100 Hz "
                  "with 0.1 rad/s and 0.1 m/s^2 white noise, camera 10 Hz, 32-channel LiDAR 5 Hz). MAE in degrees "
                  "over every IMU sample, mean over flights; final = error at the end of the flight. Built by "
                  "`navzoo leaderboard` from `results/attitude_flight.json` (made by "
                  "`python experiments/attitude/flight_table.py`).", "",
                  flight_table(flight), *_dirty_note(flight, "attitude_flight.json"), "", _flight_notes(flight), "",
                  "![estimated vs true attitude](../figures/attitude_flight.png)", ""]
    return write_table(results_dir / "tables" / "attitude.md", "\n".join(lines))
