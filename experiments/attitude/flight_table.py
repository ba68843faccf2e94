"""Dynamic-flight attitude table (spec/attitude.md, "Reported results", dynamic flight).

Flies GravityFromImage-v0 in ``mode="flight"`` (square street route, IMU 100 Hz, camera
10 Hz, LiDAR 5 Hz) on evaluation seeds 5,000,000 + i, records every sensor stream once,
and runs each method on the same recording:

  Gyro, Gyro+Acc, Gyro+Regression, Gyro+MLE, Gyro+DGSphere, Gyro+MLE+DGSphere
  (navzoo.estimators.attitude.fusion), Madgwick and Mahony (the ahrs library).

All filters start at the true initial attitude (hovering at the route's start). The
CNNs are the trained checkpoints of ``gravity_regression`` / ``gravity_mle_faithful``
(default: the shipped seed-0 ones in ``checkpoints/attitude``; ``--mle`` takes the plain
``gravity_mle`` one; their R and rejection threshold come from the validation split). The fixed R of DGSphere and of the
accelerometer (Gyro+Acc) are measured on a separate calibration flight (seed 4,000,000),
never on the evaluation flights.
Writes ``results/attitude_flight.json`` (``navzoo leaderboard`` makes the table of it) and
``results/figures/attitude_flight.png`` (estimated vs true roll and pitch over time, first flight).

    python experiments/attitude/flight_table.py [--flights 3] [--duration 180]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from navzoo.core.atomic import atomic_write_json
from navzoo.core.rotations import attitude_error_deg, gravity_from_attitude
from navzoo.envs.gravity.env import GravityFromImageEnv
from navzoo.estimators.attitude.dgsphere import DGSphere
from navzoo.estimators.attitude.fusion import AttitudeFusion
from navzoo.estimators.attitude.gravity_net import load_checkpoint
from navzoo.estimators.attitude.reference import madgwick_roll_pitch, mahony_roll_pitch
from navzoo.zoo.provenance import provenance

ENV_ID = "GravityFromImage-v0"  # the registered id of GravityFromImageEnv, which the flights fly

EVAL_SEED, CALIBRATION_SEED = 5_000_000, 4_000_000
PAPER = {"Gyro": (36.786, 28.473), "Gyro+Acc": (6.451, 5.387), "Gyro+Regression": (4.317, 3.071),
         "Gyro+MLE": (3.389, 2.410), "Gyro+DGSphere": (3.288, 2.407), "Gyro+MLE+DGSphere": (2.772, 2.141),
         "Madgwick": None, "Mahony": None}


def record_flight(seed: int, duration: float, image_size: int = 64, progress: bool = True) -> dict:
    """Every sensor stream and the truth of one flight (camera frames of the CNNs' size)."""
    env = GravityFromImageEnv(mode="flight", flight_duration=duration, image_size=image_size)
    obs, info = env.reset(seed=seed)
    imu, roll, pitch, images, clouds = [], [], [], {}, {}
    n = env.config.flight_steps
    for k in tqdm(range(n), desc=f"flight seed {seed}", unit="sample", disable=not progress, mininterval=2):
        imu.append(obs["imu"])
        roll.append(info["roll"])
        pitch.append(info["pitch"])
        if obs["image_new"]:
            images[k] = obs["image"]
        if obs["lidar_new"]:
            clouds[k] = obs["lidar"]
        if k == n - 1:
            break
        obs, _, _, truncated, info = env.step(info["gravity"].astype(np.float32))
    cfg = env.config
    env.close()
    return {"imu": np.asarray(imu, dtype=float), "roll": np.asarray(roll), "pitch": np.asarray(pitch),
            "images": images, "clouds": clouds, "dt": 1.0 / cfg.imu_rate, "gyro_noise": cfg.gyro_noise,
            "accel_noise": cfg.accel_noise}


def _sigma_deg(estimates: np.ndarray, truth: np.ndarray) -> float:
    """Per-axis RMS angle (deg) between unit vectors: sqrt(mean squared angle / 2) (2 dof)."""
    cos = np.clip(np.sum(estimates * truth, axis=1), -1.0, 1.0)
    return float(np.degrees(np.sqrt(np.mean(np.arccos(cos) ** 2) / 2.0)))


def calibrate(flight: dict) -> tuple[float, float]:
    """Fixed-R sigmas (deg) of DGSphere (prior = truth) and of the accelerometer on a calibration flight."""
    d, est, truth = DGSphere(), [], []
    for k, cloud in flight["clouds"].items():
        pts = cloud[np.linalg.norm(cloud, axis=1) > 0].astype(float)
        g = gravity_from_attitude(flight["roll"][k], flight["pitch"][k])
        res = d.estimate(pts, g)
        if res.status == "ok":
            est.append(res.gravity)
            truth.append(g)
    acc = -flight["imu"][:, 3:]
    acc = acc / np.linalg.norm(acc, axis=1, keepdims=True)
    g_all = gravity_from_attitude(flight["roll"], flight["pitch"])
    return _sigma_deg(np.asarray(est), np.asarray(truth)), _sigma_deg(acc, g_all)


def run_fusion(flight: dict, sources, cnn=None, extra=None, dgs_sigma: float = 1.0,
               acc_sigma: float | None = None) -> tuple[np.ndarray, ...]:
    f = AttitudeFusion(sources, cnn=cnn, cnn_extra=extra, gyro_noise=flight["gyro_noise"],
                       accel_noise=flight["accel_noise"], acc_sigma_deg=acc_sigma, dgsphere_sigma_deg=dgs_sigma,
                       roll0=flight["roll"][0], pitch0=flight["pitch"][0], init_std_deg=0.5)
    out = np.empty((len(flight["imu"]), 2))
    for k, sample in enumerate(flight["imu"]):
        out[k] = f.step(sample[:3], flight["dt"], accel=sample[3:], image=flight["images"].get(k),
                        points=flight["clouds"].get(k))
    return out[:, 0], out[:, 1], {s: tuple(c) for s, c in f.counts.items()}


def methods(flight: dict, mle, mle_extra, reg, reg_extra, dgs_sigma: float, acc_sigma: float) -> dict:
    gyr, acc, dt = flight["imu"][:, :3], flight["imu"][:, 3:], flight["dt"]
    r0, p0 = flight["roll"][0], flight["pitch"][0]
    out = {
        "Gyro": run_fusion(flight, ()),
        "Gyro+Acc": run_fusion(flight, ("acc",), acc_sigma=acc_sigma),
        "Gyro+Regression": run_fusion(flight, ("cnn",), reg, reg_extra),
        "Gyro+MLE": run_fusion(flight, ("cnn",), mle, mle_extra),
        "Gyro+DGSphere": run_fusion(flight, ("dgsphere",), dgs_sigma=dgs_sigma),
        "Gyro+MLE+DGSphere": run_fusion(flight, ("cnn", "dgsphere"), mle, mle_extra, dgs_sigma),
    }
    # ahrs: entry k is the estimate after sample k; shift by one so it is the estimate at time k
    for name, fn in (("Madgwick", madgwick_roll_pitch), ("Mahony", mahony_roll_pitch)):
        r, p = fn(gyr, acc, dt, roll0=r0, pitch0=p0)
        out[name] = (np.r_[r0, r[:-1]], np.r_[p0, p[:-1]], {})
    return out


def plot(flight: dict, estimates: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(len(flight["roll"])) * flight["dt"]
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for ax, key, idx in ((axes[0], "roll", 0), (axes[1], "pitch", 1)):
        ax.plot(t, np.degrees(flight[key]), "k", lw=1.6, label="true")
        for name in ("Gyro", "Gyro+Acc", "Gyro+MLE", "Gyro+DGSphere", "Gyro+MLE+DGSphere"):
            ax.plot(t, np.degrees(estimates[name][idx]), lw=0.8, label=name)
        ax.set_ylabel(f"{key} (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=6, fontsize=7, loc="upper right")
    axes[1].set_xlabel("time (s)")
    fig.suptitle("GravityFromImage-v0 flight: estimated vs true attitude (first evaluation flight)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def load_cnn(path: str, val_folder: str):
    model, extra = load_checkpoint(path)
    if "residual_var" not in extra:  # checkpoints written before it was stored: compute it on validation
        from navzoo.envs.gravity.dataset import load_dataset
        from navzoo.estimators.attitude.gravity_net import predict
        from navzoo.zoo.trainers.supervised import residual_variance

        val = load_dataset(val_folder)
        extra["residual_var"] = residual_variance(predict(model, val["images"])[0], val["gravity"])
    return model, extra


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flights", type=int, default=3)
    ap.add_argument("--duration", type=float, default=180.0, help="seconds per flight")
    ap.add_argument("--mle", default="checkpoints/attitude/gravity_mle_faithful/final_model.pt",
                    help="MLE checkpoint (default: the shipped faithful seed-0 one; or runs/gravity_mle/S/...)")
    ap.add_argument("--regression", default="checkpoints/attitude/gravity_regression/final_model.pt")
    ap.add_argument("--val", default="data/gravity/64px/val", help="validation split (for old checkpoints)")
    ap.add_argument("--out", default="results")
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    (Path(args.out) / "figures").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    mle, mle_extra = load_cnn(args.mle, args.val)
    reg, reg_extra = load_cnn(args.regression, args.val)
    size = int(mle.image_size[0])
    if tuple(reg.image_size) != tuple(mle.image_size):
        raise SystemExit(f"the CNNs take different image sizes: {mle.image_size} vs {reg.image_size}")
    dgs_sigma, acc_sigma = calibrate(record_flight(CALIBRATION_SEED, min(args.duration, 60.0), size))
    print(f"calibrated on flight seed {CALIBRATION_SEED}: DGSphere sigma {dgs_sigma:.3f} deg, "
          f"accelerometer sigma {acc_sigma:.3f} deg")
    per_flight: dict[str, list] = {}
    counts: dict[str, list] = {}
    first = None
    for i in range(args.flights):
        flight = record_flight(EVAL_SEED + i, args.duration, size)
        est = methods(flight, mle, mle_extra, reg, reg_extra, dgs_sigma, acc_sigma)
        for name, (r, p, c) in est.items():
            er, ep = attitude_error_deg(r, p, flight["roll"], flight["pitch"])
            per_flight.setdefault(name, []).append((float(er.mean()), float(ep.mean()), float(er[-1]), float(ep[-1])))
            counts.setdefault(name, []).append(c)
        if first is None:
            first = flight
            plot(flight, est, Path(args.out) / "figures" / "attitude_flight.png")
    rows = {name: {"mae_roll": float(np.mean([v[0] for v in vals])), "mae_pitch": float(np.mean([v[1] for v in vals])),
                   "per_flight": vals, "updates_accepted_offered": counts[name], "paper": PAPER[name]}
            for name, vals in per_flight.items()}
    meta = {"flights": args.flights, "duration_s": args.duration,
            "eval_seeds": [EVAL_SEED + i for i in range(args.flights)],
            "dgsphere_sigma_deg": dgs_sigma, "accelerometer_sigma_deg": acc_sigma, "calibration_seed": CALIBRATION_SEED,
            "mle_checkpoint": args.mle, "regression_checkpoint": args.regression,
            "mle_extra": mle_extra, "regression_extra": reg_extra, "seconds": time.perf_counter() - t0}
    out = Path(args.out)
    # atomically, with the provenance of the code that flew it (navzoo.zoo.provenance)
    atomic_write_json(out / "attitude_flight.json", {"rows": rows, "meta": meta, "provenance": provenance(ENV_ID)},
                      indent=1, end="")
    print(f"wrote {out / 'attitude_flight.json'}; navzoo leaderboard rebuilds results/tables/attitude.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
