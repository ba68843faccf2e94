"""Section ``estimators``: the perception and state-estimation modules, each against its design target.

* tracker: ``LaserObstacleTracker.step`` on scans recorded from DynamicObstacleNav-v0 with its
  defaults (8 obstacles; recorded once, each run replays them into a fresh tracker), scans/s;
* risk wrappers: the single env with ``CollisionProbability`` + ``Passability`` in laser mode (the
  tracker runs once per step, shared) and in oracle mode, the bare env beside them, and the
  batched oracle wrappers on the native 64-world vector env; random actions, resets counted;
* attitude EKF: ``AttitudeEKF.predict`` per IMU sample with ``update_gravity`` (3x3 R) every 10th,
  the Gyro+Acc baseline (``GyroAccEKF``: predict + ``update_accel`` every sample) and
  ``GyroIntegrator``, IMU samples/s (per-sample calls get numpy (3,) arrays, as a streaming caller);
* gravity CNN (``GravityNet``, mle head, 64 x 64, width 32) on one torch thread, batch 1: the
  forward pass in eval mode without gradients and ``predict()`` on one uint8 image (adds the
  conversion and the covariance), ms/image, and the size of its weights;
* DGSphere on one LiDAR sweep of GravityFromImage-v0's flight mode (~5,000 points), ms/sweep.

Each figure is the median of ``runs`` runs (a time per call is the mean over the run's calls).
Design targets: tracker >= 2,000 scans/s, laser-mode wrapped env >= 1,000 steps/s,
EKF >= 10,000 samples/s, gravity CNN <= 5 ms per image with < 5 MB of weights. These modules
have no packaged peer with the same inputs; the bare env is the reference of the wrapper rows.
"""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from .common import row

TITLE = "Estimator throughput"
ENV_ID = "DynamicObstacleNav-v0"
TARGETS = {"tracker": 2000.0, "laser_wrapped": 1000.0, "ekf": 10_000.0, "cnn_ms": 5.0, "cnn_mb": 5.0}
DEFAULTS = {"runs": 5, "est_steps": 3000, "ekf_samples": 100_000, "cnn_reps": 300, "dgsphere_reps": 20}
QUICK = {"runs": 2, "est_steps": 100, "ekf_samples": 2000, "cnn_reps": 20, "dgsphere_reps": 1}
EKF_UPDATE_EVERY = 10


def record_scans(n: int, seed: int):
    """``n`` laser scans and robot poses of the default env under random actions, and the env's engine."""
    env = gym.make(ENV_ID)
    env.reset(seed=seed)
    e = env.unwrapped.engine
    scans, poses = [], []
    rng = np.random.default_rng(seed)
    for _ in range(n):
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        scans.append(e.ranges[0].copy())
        poses.append(np.array([*e.robot_pos[0], e.robot_theta[0]]))
        if term or trunc:
            env.reset()
    return e, scans, poses


def time_tracker(engine, scans, poses) -> float:
    """Scans/s of a fresh ``LaserObstacleTracker`` over the recorded scans."""
    from navzoo.estimators.tracking import LaserObstacleTracker

    tracker = LaserObstacleTracker(engine.offsets, engine.cfg.laser_range, engine.cfg.dt)
    t0 = time.perf_counter()
    for r, p in zip(scans, poses):
        tracker.step(r, p)
    return len(scans) / (time.perf_counter() - t0)


def time_env(env, n: int, seed: int, warmup: int = 50) -> float:
    """Env steps/s (env-steps/s for a vector env) under pre-drawn random actions, resets counted."""
    batch = env.num_envs if hasattr(env, "num_envs") else None
    shape = (n + warmup, *env.action_space.shape)
    acts = np.random.default_rng(seed).uniform(-1, 1, shape).astype(np.float32)
    env.reset(seed=seed)
    for a in acts[:warmup]:
        env.step(a)
    t0 = time.perf_counter()
    for a in acts[warmup:]:
        _, _, term, trunc, _ = env.step(a)
        if batch is None and (term or trunc):
            env.reset()
    return n * (batch or 1) / (time.perf_counter() - t0)


def ekf_data(n: int, seed: int = 0):
    """Gyro, gravity-direction and accelerometer samples of a smooth roll/pitch motion, as (3,) arrays."""
    from navzoo.core.rotations import gravity_from_attitude

    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    roll, pitch = 0.3 * np.sin(0.5 * t), 0.2 * np.cos(0.3 * t)
    gyr = rng.normal(0.0, 0.1, (n, 3)) + [0.15, -0.06, 0.0]
    grav = gravity_from_attitude(roll, pitch) + rng.normal(0.0, 0.02, (n, 3))
    acc = -9.81 * grav + rng.normal(0.0, 0.1, (n, 3))
    return list(gyr), list(grav), list(acc)


def time_ekf(gyr, grav) -> float:
    from navzoo.estimators.attitude.ekf import AttitudeEKF

    f = AttitudeEKF(gyro_noise=0.1)
    R = np.diag([4e-4, 5e-4, 6e-4])
    t0 = time.perf_counter()
    for k, w in enumerate(gyr):
        f.predict(w, 0.01)
        if k % EKF_UPDATE_EVERY == 0:
            f.update_gravity(grav[k], R)
    return len(gyr) / (time.perf_counter() - t0)


def time_gyro_acc(gyr, acc) -> float:
    from navzoo.estimators.attitude.ekf import GyroAccEKF

    f = GyroAccEKF()
    t0 = time.perf_counter()
    for w, a in zip(gyr, acc):
        f.predict(w, 0.01)
        f.update_accel(a)
    return len(gyr) / (time.perf_counter() - t0)


def time_integrator(gyr) -> float:
    from navzoo.estimators.attitude.ekf import GyroIntegrator

    f = GyroIntegrator()
    t0 = time.perf_counter()
    for w in gyr:
        f.predict(w, 0.01)
    return len(gyr) / (time.perf_counter() - t0)


def mean_ms(fn, reps: int) -> float:
    """Mean milliseconds per call of ``fn`` over ``reps`` calls."""
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return 1e3 * (time.perf_counter() - t0) / reps


def tasks(s: dict[str, Any]) -> list[str]:
    return ["tracker", "risk wrappers", "attitude EKF", "gravity CNN", "DGSphere"]


def run(s: dict[str, Any], bar: tqdm) -> tuple[list[dict[str, Any]], dict[str, Any], list[str]]:
    """Measure the section; returns (rows, extra JSON, notes)."""
    import navzoo  # noqa: F401
    from navzoo.wrappers import CollisionProbability, CollisionProbabilityVector, Passability, PassabilityVector

    runs, seed, n = s["runs"], s["seed"], s["est_steps"]
    reps = lambda desc: tqdm(range(runs), desc=desc, unit="run", leave=False)
    rows: list[dict[str, Any]] = []

    bar.set_postfix_str("tracker")
    engine, scans, poses = record_scans(n, seed)
    time_tracker(engine, scans[: min(50, n)], poses[: min(50, n)])  # warm-up (numba)
    rows.append(row("tracker", "LaserObstacleTracker.step, recorded default-env scans", "scans/s",
                    [time_tracker(engine, scans, poses) for _ in reps("tracker")], target=(">=", TARGETS["tracker"]),
                    scans_per_run=n))
    bar.update()

    bar.set_postfix_str("risk wrappers")
    wrapped = lambda mode: Passability(CollisionProbability(gym.make(ENV_ID), mode=mode), mode=mode)
    for key, figure, make, target in (
            ("risk_laser", f"{ENV_ID} + CollisionProbability + Passability, laser mode", lambda: wrapped("laser"),
             (">=", TARGETS["laser_wrapped"])),
            ("risk_oracle", f"{ENV_ID} + CollisionProbability + Passability, oracle mode", lambda: wrapped("oracle"),
             None),
            ("risk_bare", f"{ENV_ID} bare, defaults (reference of the wrapper rows)", lambda: gym.make(ENV_ID), None)):
        env = make()
        rows.append(row(key, figure, "steps/s", [time_env(env, n, seed + k) for k in reps(key)], target=target,
                        steps_per_run=n))
        env.close()
    venv = gym.make_vec(ENV_ID, num_envs=64, vectorization_mode="vector_entry_point")
    venv = PassabilityVector(CollisionProbabilityVector(venv, mode="oracle"), mode="oracle")
    vsteps = max(n // 20, 50)
    rows.append(row("risk_vector64_oracle", f"{ENV_ID} native vector env, 64 worlds + batched oracle wrappers",
                    "env-steps/s", [time_env(venv, vsteps, seed + k) for k in reps("vector oracle")],
                    steps_per_run=vsteps))
    venv.close()
    bar.update()

    bar.set_postfix_str("attitude EKF")
    gyr, grav, acc = ekf_data(s["ekf_samples"], seed)
    rows.append(row("ekf", f"AttitudeEKF predict + update_gravity every {EKF_UPDATE_EVERY}th IMU sample",
                    "samples/s", [time_ekf(gyr, grav) for _ in reps("EKF")], target=(">=", TARGETS["ekf"]),
                    samples_per_run=len(gyr)))
    rows.append(row("ekf_gyro_acc", "GyroAccEKF predict + update_accel every sample", "samples/s",
                    [time_gyro_acc(gyr, acc) for _ in reps("GyroAcc")], samples_per_run=len(gyr)))
    rows.append(row("ekf_integrator", "GyroIntegrator predict", "samples/s",
                    [time_integrator(gyr) for _ in reps("integrator")], samples_per_run=len(gyr)))
    bar.update()

    bar.set_postfix_str("gravity CNN")
    import torch

    from navzoo.estimators.attitude.gravity_net import GravityNet, predict

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        torch.manual_seed(seed)
        net = GravityNet(image_size=64, head="mle", width=32).eval()
        x = torch.randn(1, 3, 64, 64)
        img = np.random.default_rng(seed).integers(0, 256, (64, 64, 3), dtype=np.uint8)
        k = s["cnn_reps"]
        with torch.no_grad():
            mean_ms(lambda: net(x), max(k // 10, 3))
            fwd = [mean_ms(lambda: net(x), k) for _ in reps("CNN forward")]
        pred = [mean_ms(lambda: predict(net, img), k) for _ in reps("CNN predict")]
    finally:
        torch.set_num_threads(threads)
    rows.append(row("cnn_forward", "gravity CNN forward, 64x64, batch 1, 1 torch thread", "ms/image", fwd,
                    higher_is_better=False, target=("<=", TARGETS["cnn_ms"]), calls_per_run=k))
    rows.append(row("cnn_predict", "gravity CNN predict() on one uint8 image, 1 torch thread", "ms/image", pred,
                    higher_is_better=False, calls_per_run=k))
    rows.append(row("cnn_weights", f"gravity CNN weights ({net.num_parameters():,} parameters + BatchNorm)", "MB",
                    [net.weight_bytes() / 1e6], higher_is_better=False, target=("<", TARGETS["cnn_mb"])))
    bar.update()

    bar.set_postfix_str("DGSphere")
    from navzoo.envs.gravity.env import GravityFromImageEnv
    from navzoo.estimators.attitude.dgsphere import DGSphere

    genv = GravityFromImageEnv(mode="flight", flight_duration=2.0)
    obs, info = genv.reset(seed=seed + 1)
    pts = obs["lidar"][np.linalg.norm(obs["lidar"], axis=1) > 0].astype(float)
    genv.close()
    d = DGSphere()

    def sweep():
        d.reset()
        d.estimate(pts, info["gravity"])

    sweep()  # warm-up
    rows.append(row("dgsphere", f"DGSphere, one LiDAR sweep ({len(pts):,} points)", "ms/sweep",
                    [mean_ms(sweep, s["dgsphere_reps"]) for _ in reps("DGSphere")], higher_is_better=False,
                    calls_per_run=s["dgsphere_reps"], points=len(pts)))
    bar.update()
    notes = ["in the benchmark's own process, one after the other; the CNN rows on one torch thread"]
    return rows, {}, notes
