"""Throughput of the attitude EKF (navzoo.estimators.attitude.ekf), IMU samples per second on one core.

Each sample is one ``AttitudeEKF.predict(gyro, dt)``; every ``--update-every``-th sample also runs
``update_gravity(g, R)`` with a 3x3 R (a camera/LiDAR-rate measurement). Also timed: the Gyro+Acc
baseline (``GyroAccEKF``: predict + ``update_accel`` on every sample) and ``GyroIntegrator``.
Median of ``--repeats`` runs. Target (issue): >= 10,000 samples/s for the EKF.

    python benchmarks/attitude_ekf_speed.py [--samples 100000] [--repeats 3] [--iterations 1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.ekf import AttitudeEKF, GyroAccEKF, GyroIntegrator


def _data(n, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    roll, pitch = 0.3 * np.sin(0.5 * t), 0.2 * np.cos(0.3 * t)
    gyr = rng.normal(0.0, 0.1, (n, 3)) + [0.15, -0.06, 0.0]
    grav = gravity_from_attitude(roll, pitch) + rng.normal(0.0, 0.02, (n, 3))
    acc = -9.81 * grav + rng.normal(0.0, 0.1, (n, 3))
    # per-sample calls receive numpy (3,) arrays, as a caller streaming an IMU would
    return list(gyr), list(grav), list(acc)


def time_ekf(gyr, grav, every, iterations):
    f = AttitudeEKF(gyro_noise=0.1, iterations=iterations)
    R = np.diag([4e-4, 5e-4, 6e-4])
    dt = 0.01
    t0 = time.perf_counter()
    for k, w in enumerate(gyr):
        f.predict(w, dt)
        if k % every == 0:
            f.update_gravity(grav[k], R)
    return len(gyr) / (time.perf_counter() - t0)


def time_gyro_acc(gyr, acc):
    f = GyroAccEKF()
    t0 = time.perf_counter()
    for w, a in zip(gyr, acc):
        f.predict(w, 0.01)
        f.update_accel(a)
    return len(gyr) / (time.perf_counter() - t0)


def time_integrator(gyr):
    f = GyroIntegrator()
    t0 = time.perf_counter()
    for w in gyr:
        f.predict(w, 0.01)
    return len(gyr) / (time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--update-every", type=int, default=10)
    ap.add_argument("--iterations", type=int, default=1, help="EKF update iterations (1 = EKF, >1 = iterated)")
    args = ap.parse_args(argv)
    gyr, grav, acc = _data(args.samples)
    rows = [
        (f"AttitudeEKF predict + update_gravity every {args.update_every} (iterations={args.iterations})",
         lambda: time_ekf(gyr, grav, args.update_every, args.iterations)),
        ("GyroAccEKF predict + update_accel every sample", lambda: time_gyro_acc(gyr, acc)),
        ("GyroIntegrator predict", lambda: time_integrator(gyr)),
    ]
    print(f"{args.samples} samples, median of {args.repeats}")
    for name, fn in rows:
        rates = [fn() for _ in range(args.repeats)]
        print(f"{name}: {statistics.median(rates):,.0f} samples/s")


if __name__ == "__main__":
    main()
