"""Static gravity table (spec/attitude.md, "Reported results", static test set).

Reads ``runs/gravity_mle/<seed>/eval.json`` and ``runs/gravity_regression/<seed>/eval.json``
(written by ``navzoo train experiment=gravity_mle seed=S`` and the regression twin) and
writes ``results/attitude_static.json`` (``navzoo leaderboard`` makes the table of it): MAE roll / pitch (deg) on
the 1,000-frame test split (dataset seed 2, disjoint from training and validation) for
MLE with rejection, MLE without, regression and the statistics baseline, mean over
training seeds with the per-seed values, and the fraction of frames kept by rejection.

    python experiments/attitude/static_table.py [--runs runs] [--out results]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from navzoo.core.atomic import atomic_write_json
from navzoo.zoo.provenance import env_of, provenance

PAPER = {"MLE with rejection": (1.368, 1.121), "MLE without rejection": (1.982, 1.992),
         "Regression": (1.948, 1.902), "Statistics (mean label)": (15.3, 14.8)}


KEEPS = (0.9, 0.8, 0.7)  # kept fractions on validation; the paper's rejection kept 79.5 % of its test set


def load_runs(runs: Path, experiment: str) -> list[dict]:
    out = []
    for p in sorted((runs / experiment).glob("*/eval.json")):
        result = json.loads(p.read_text())
        result["run_dir"] = str(p.parent)
        out.append(result)
    return out


def rejection_curve(run: dict, keeps=KEEPS) -> list[dict]:
    """Test MAE when the rejection threshold is the validation quantile keeping ``keep`` of the frames."""
    from omegaconf import OmegaConf

    from navzoo.envs.gravity.dataset import load_dataset
    from navzoo.estimators.attitude.gravity_net import load_checkpoint, predict, rejection_score_cov
    from navzoo.zoo.trainers.supervised import attitude_mae

    run_dir = Path(run["run_dir"])
    cfg = OmegaConf.load(run_dir / "config.yaml")
    folder = Path(cfg.agent.data.root) / f"{int(cfg.env.kwargs.image_size)}px"
    model, _ = load_checkpoint(run_dir / "final_model.pt")
    val, test = load_dataset(str(folder / "val")), load_dataset(str(folder / "test"))
    val_score = rejection_score_cov(predict(model, val["images"])[1])
    g, cov = predict(model, test["images"])
    score = rejection_score_cov(cov)
    rows = []
    for keep in keeps:
        threshold = float(np.quantile(val_score, keep))
        kept = score <= threshold
        roll, pitch = attitude_mae(g[kept], test["gravity"][kept])
        rows.append({"keep_val": keep, "threshold": threshold, "kept_test": float(kept.mean()), "mae_roll": roll,
                     "mae_pitch": pitch})
    return rows


def build_table(mle: list[dict], regression: list[dict], label: str = "") -> dict:
    """Rows {method: {"roll": [...per seed], "pitch": [...], "kept": [...]}} from the runs' eval.json.

    ``label`` (e.g. "90 epochs") is appended to the row names of a training-budget variant.
    """
    rows: dict[str, dict[str, list]] = {}

    def add(name, runs, roll_key, pitch_key, kept=False):
        if not runs:
            return
        name = f"{name} [{label}]" if label else name
        rows[name] = {"roll": [r["test"][roll_key] for r in runs], "pitch": [r["test"][pitch_key] for r in runs],
                      "seeds": [r["seed"] for r in runs]}
        if kept:
            rows[name]["kept"] = [r["test"]["kept_fraction"] for r in runs]

    add("MLE with rejection", mle, "mae_roll_rejected", "mae_pitch_rejected", kept=True)
    for keep in KEEPS:
        if mle and all("rejection_curve" in r for r in mle):
            curve = [next(c for c in r["rejection_curve"] if c["keep_val"] == keep) for r in mle]
            name = f"MLE with rejection, keep {keep:.0%} of validation"
            rows[f"{name} [{label}]" if label else name] = {
                "roll": [c["mae_roll"] for c in curve], "pitch": [c["mae_pitch"] for c in curve],
                "kept": [c["kept_test"] for c in curve], "seeds": [r["seed"] for r in mle]}
    add("MLE without rejection", mle, "mae_roll", "mae_pitch")
    add("Regression", regression, "mae_roll", "mae_pitch")
    if not label:
        add("Statistics (mean label)", mle or regression, "statistics_mae_roll", "statistics_mae_pitch")
    return rows


def variant_label(run: dict) -> str:
    """Row label of a variant run: its epochs, and its beta-NLL weight or faithful training when it has one."""
    from omegaconf import OmegaConf

    model = OmegaConf.load(Path(run["run_dir"]) / "config.yaml").agent.model
    beta = float(model.get("nll_beta", 0.0))
    return (f"{run['epochs']} epochs" + (f", beta-NLL {beta:g}" if beta else "")
            + (", faithful" if model.get("faithful", False) else ""))


def example_frames(run: dict, path: Path, n: int = 8) -> None:
    """Test frames upscaled with the true (red) and the MLE net's (green) horizon drawn in."""
    import cv2
    from omegaconf import OmegaConf

    from navzoo.envs.gravity.dataset import load_dataset
    from navzoo.envs.gravity.render import draw_horizon
    from navzoo.estimators.attitude.gravity_net import load_checkpoint, predict

    run_dir = Path(run["run_dir"])
    cfg = OmegaConf.load(run_dir / "config.yaml")
    test = load_dataset(str(Path(cfg.agent.data.root) / f"{int(cfg.env.kwargs.image_size)}px" / "test"))
    model, extra = load_checkpoint(run_dir / "final_model.pt")
    g, _ = predict(model, test["images"][:n])
    tiles = []
    for img, true, est in zip(test["images"][:n], test["gravity"][:n], g):
        big = cv2.resize(img, (192, 192), interpolation=cv2.INTER_NEAREST)
        big = draw_horizon(big, true, extra.get("fov_deg", 70.0), color=(255, 60, 60))
        tiles.append(draw_horizon(big, est, extra.get("fov_deg", 70.0), color=(60, 255, 60)))
    rows = [np.concatenate(tiles[i:i + 4], axis=1) for i in range(0, len(tiles), 4)]
    cv2.imwrite(str(path), np.concatenate(rows, axis=0)[:, :, ::-1])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", default="runs")
    p.add_argument("--out", default="results")
    args = p.parse_args(argv)
    runs, out = Path(args.runs), Path(args.out)
    mle, regression = load_runs(runs, "gravity_mle"), load_runs(runs, "gravity_regression")
    if not mle and not regression:
        raise SystemExit(f"no gravity_mle / gravity_regression runs under {runs}; train them first")
    for run in mle:
        run["rejection_curve"] = rejection_curve(run)
    rows = build_table(mle, regression)
    # training-budget variants: runs/gravity_mle_<suffix> paired with runs/gravity_regression_<suffix>
    for folder in sorted(runs.glob("gravity_mle_*")):
        suffix = folder.name.removeprefix("gravity_mle")
        v_mle, v_reg = load_runs(runs, folder.name), load_runs(runs, f"gravity_regression{suffix}")
        if not v_mle:
            continue
        for run in v_mle:
            run["rejection_curve"] = rejection_curve(run)
        rows.update(build_table(v_mle, v_reg, label=variant_label(v_mle[0])))
    out.mkdir(parents=True, exist_ok=True)
    mle_runs = [{k: r[k] for k in ("seed", "reject_threshold", "cov_scale")} for r in mle]
    # the table pools seeds: refuse runs made on different env ids (their eval.json provenance, or env_id)
    envs = {env_of(r) for r in mle + regression} - {None}
    if len(envs) > 1:
        raise SystemExit(f"the runs under {runs} were made on different envs ({', '.join(sorted(envs))}); "
                         "their seeds are not pooled")
    data = {"rows": rows, "paper": PAPER, "mle_runs": mle_runs,
            "provenance": provenance(envs.pop() if envs else "GravityFromImage-v0"),
            "run_provenance": {r["run_dir"]: r.get("provenance") for r in mle + regression}}
    atomic_write_json(out / "attitude_static.json", data, indent=1, end="")
    if mle:
        (out / "figures").mkdir(exist_ok=True)
        example_frames(mle[0], out / "figures" / "attitude_static_frames.png")
    print(f"wrote {out / 'attitude_static.json'}; navzoo leaderboard rebuilds results/tables/attitude.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
