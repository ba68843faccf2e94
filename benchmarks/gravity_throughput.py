"""Throughput of GravityFromImage-v0 (labelled frames/s per process) and of the attitude estimators.

* static mode, defaults (64 x 64 RGB, a new town every 100 frames, town building
  included): frames/s of ``env.step`` in a fresh process, median of ``--runs`` runs,
  wall-clock and CPU time (the CPU figure is the one that does not depend on other
  processes sharing the machine), and the process's peak RSS;
* flight mode: IMU samples/s (camera 10 Hz and LiDAR 5 Hz included);
* the attitude EKF with a gravity update every 10th sample (IMU samples/s);
* gravity-CNN inference on one torch thread (ms per image, batch 1);
* DGSphere on one LiDAR sweep of the flight (ms per sweep).
Design targets: >= 150 frames/s, EKF >= 10 kHz, CNN <= 5 ms (DESIGN.md).
Writes ``results/performance/gravity_throughput.json`` and ``.md``.

    python benchmarks/gravity_throughput.py [--runs 5] [--frames 1000]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

TARGETS = {"static_fps": 150.0, "ekf_hz": 10_000.0, "cnn_ms": 5.0}


def _static(frames: int, seed: int) -> dict:
    from navzoo.envs.gravity.env import GravityFromImageEnv

    env = GravityFromImageEnv()
    env.reset(seed=seed)
    action = np.array([0, 0, -1], np.float32)
    for _ in range(20):
        env.step(action)
    w, c = time.perf_counter(), time.process_time()
    for _ in range(frames):
        _, _, _, truncated, _ = env.step(action)
        if truncated:
            env.reset()
    return {"wall_fps": frames / (time.perf_counter() - w), "cpu_fps": frames / (time.process_time() - c),
            "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _flight(samples: int, seed: int) -> dict:
    from navzoo.envs.gravity.env import GravityFromImageEnv

    env = GravityFromImageEnv(mode="flight", flight_duration=samples / 100.0 + 1.0)
    env.reset(seed=seed)
    action = np.array([0, 0, -1], np.float32)
    w, c = time.perf_counter(), time.process_time()
    for _ in range(samples):
        env.step(action)
    return {"wall_hz": samples / (time.perf_counter() - w), "cpu_hz": samples / (time.process_time() - c),
            "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


_CHILDREN = {"static": _static, "flight": _flight}


def in_process(kind: str, n: int, seed: int) -> dict:
    """Run one measurement in a fresh Python process (its RSS and caches are its own)."""
    out = subprocess.run([sys.executable, __file__, "--child", kind, str(n), str(seed)], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def ekf_hz(samples: int = 50_000) -> float:
    from navzoo.core.rotations import gravity_from_attitude
    from navzoo.estimators.attitude.ekf import AttitudeEKF

    rng = np.random.default_rng(0)
    gyro = rng.normal(0, 0.1, (samples, 3)).tolist()
    g = gravity_from_attitude(0.1, -0.05)
    f = AttitudeEKF()
    t = time.process_time()
    for k, w in enumerate(gyro):
        f.predict(w, 0.01)
        if k % 10 == 0:
            f.update_gravity(g, 1e-4)
    return samples / (time.process_time() - t)


def cnn_ms(n: int = 200) -> float:
    import torch

    from navzoo.estimators.attitude.gravity_net import GravityNet, predict

    torch.set_num_threads(1)
    net = GravityNet(64, "mle").eval()
    img = np.zeros((64, 64, 3), np.uint8)
    for _ in range(10):
        predict(net, img[None])
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        predict(net, img[None])
        ts.append(time.perf_counter() - t)
    return float(np.median(ts) * 1e3)


def dgsphere_ms(n: int = 20) -> float:
    from navzoo.envs.gravity.env import GravityFromImageEnv
    from navzoo.estimators.attitude.dgsphere import DGSphere

    env = GravityFromImageEnv(mode="flight", flight_duration=2.0)
    obs, info = env.reset(seed=1)
    pts = obs["lidar"][np.linalg.norm(obs["lidar"], axis=1) > 0].astype(float)
    d = DGSphere()
    ts = []
    for _ in range(n):
        d.reset()
        t = time.process_time()
        d.estimate(pts, info["gravity"])
        ts.append(time.process_time() - t)
    return float(np.median(ts) * 1e3)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--samples", type=int, default=3000)
    ap.add_argument("--out", default="results/performance")
    ap.add_argument("--child", nargs=3, metavar=("KIND", "N", "SEED"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        kind, n, seed = args.child
        print(json.dumps(_CHILDREN[kind](int(n), int(seed))))
        return 0
    static = [in_process("static", args.frames, 10 + i) for i in range(args.runs)]
    flight = [in_process("flight", args.samples, 20 + i) for i in range(max(1, args.runs // 2))]
    med = lambda rows, k: float(np.median([r[k] for r in rows]))  # noqa: E731
    result = {
        "static_wall_fps": med(static, "wall_fps"), "static_cpu_fps": med(static, "cpu_fps"),
        "static_rss_mb": max(r["rss_mb"] for r in static), "flight_wall_hz": med(flight, "wall_hz"),
        "flight_cpu_hz": med(flight, "cpu_hz"), "flight_rss_mb": max(r["rss_mb"] for r in flight),
        "ekf_hz": ekf_hz(), "cnn_ms": cnn_ms(), "dgsphere_ms": dgsphere_ms(), "runs": static, "targets": TARGETS,
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "gravity_throughput.json").write_text(json.dumps(result, indent=1))
    r = result
    text = "\n".join([
        "## GravityFromImage-v0 and attitude estimators: throughput", "",
        f"Median of {args.runs} fresh processes (`python benchmarks/gravity_throughput.py`).", "",
        "| what | figure | target |", "|---|---|---|",
        f"| static frames/s per process (64 x 64, wall / CPU) | {r['static_wall_fps']:.0f} / {r['static_cpu_fps']:.0f} "
        f"| >= {TARGETS['static_fps']:.0f} |",
        f"| static env peak RSS | {r['static_rss_mb']:.0f} MB | < 300 MB |",
        f"| flight IMU samples/s (camera 10 Hz, LiDAR 5 Hz; wall / CPU) | {r['flight_wall_hz']:.0f} / "
        f"{r['flight_cpu_hz']:.0f} | - |",
        f"| flight env peak RSS | {r['flight_rss_mb']:.0f} MB | < 300 MB |",
        f"| attitude EKF, IMU samples/s (update every 10th) | {r['ekf_hz']:.0f} | >= {TARGETS['ekf_hz']:.0f} |",
        f"| gravity CNN inference, 1 thread, batch 1 | {r['cnn_ms']:.2f} ms | <= {TARGETS['cnn_ms']:.0f} ms |",
        f"| DGSphere, one LiDAR sweep (~5,000 points) | {r['dgsphere_ms']:.1f} ms | - |", ""])
    (out / "gravity_throughput.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
