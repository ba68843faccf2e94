"""Reference attitude filters from the ``ahrs`` package (Madgwick, Mahony), as roll/pitch in our convention.

Extra baselines next to docs/papers/attitude.md "EKF" (Gyro, Gyro+Acc): the same IMU stream, a textbook
complementary/gradient filter. ``ahrs`` is a dev dependency (``pip install -c constraints.txt ahrs``);
it is imported when a function runs, so this module imports without it.

Frames. ``ahrs``' IMU update keeps a unit quaternion q (Hamilton, scalar first) that rotates sensor
vectors into its Earth frame (``q_dot = q (x) (0, w) / 2``) and drives ``R(q)^T (0, 0, 1)`` toward the
normalised accelerometer reading. Our accelerometer reads the specific force ``f = R^T (a - g_world)``
with ``g_world = (0, 0, -9.81)``: at rest ``f / |f| = R^T (0, 0, 1)``. So our body frame (FLU) and our
gyro/accelerometer samples go in unchanged, and ahrs' Earth frame is a z-up frame that differs from
our world frame only by a yaw, which roll and pitch do not see. The down vector in the body frame is
``-R(q)^T e_z = -(third row of R(q))`` and roll/pitch come from ``attitude_from_gravity``
(``roll_pitch_from_quaternion`` in navzoo.core.rotations) - no Euler conversion of ahrs (whose
``to_angles`` uses another convention).

Two ahrs quirks handled here: its ``updateIMU`` returns q unchanged when the gyro sample is exactly
zero (so a perfectly static, noise-free IMU would never be corrected); we pass a 1e-100 rad/s
rate instead, which changes nothing else. And its batch constructor initialises from the first
accelerometer sample; here ``roll0``/``pitch0`` set the start, and every sample is processed (None: as ahrs, entry 0 is
``acc2q`` of sample 0 and the filter runs from sample 1).

Indexing as navzoo.estimators.attitude.ekf.run_gyro_acc: entry k is the estimate after sample k.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.rotations import quaternion_from_roll_pitch, roll_pitch_from_quaternion

__all__ = ["madgwick_roll_pitch", "mahony_roll_pitch"]

_TINY_RATE = np.array([1e-100, 0.0, 0.0])  # its norm must not underflow to 0


def _ahrs_filters():
    try:
        import ahrs.filters as filters
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "navzoo.estimators.attitude.reference needs the 'ahrs' package (a dev dependency): "
            "pip install -c constraints.txt ahrs"
        ) from exc
    return filters


def _inputs(gyr, acc, dt, roll0, pitch0):
    gyr = np.asarray(gyr, dtype=float)
    acc = np.asarray(acc, dtype=float)
    if gyr.ndim != 2 or gyr.shape[1] != 3:
        raise ValueError(f"gyr must have shape (N, 3), got {gyr.shape}")
    if acc.shape != gyr.shape:
        raise ValueError(f"acc must have the shape of gyr {gyr.shape}, got {acc.shape}")
    if not (np.all(np.isfinite(gyr)) and np.all(np.isfinite(acc))):
        raise ValueError("gyr and acc must be finite")
    dt = float(dt)
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    if (roll0 is None) != (pitch0 is None):
        raise ValueError("give both roll0 and pitch0, or neither (initialise from the first acc sample)")
    return gyr, acc, dt


def _run(filt, gyr, acc, roll0, pitch0, acc2q):
    n = len(gyr)
    Q = np.empty((n, 4))
    if n == 0:
        return np.empty(0), np.empty(0)
    if roll0 is None:  # as ahrs' batch mode: entry 0 is acc2q of sample 0
        q, start = acc2q(acc[0]), 1
        Q[0] = q
    else:
        q, start = quaternion_from_roll_pitch(float(roll0), float(pitch0)), 0
    zero = ~np.any(gyr != 0.0, axis=1)
    for k in range(start, n):
        q = filt.updateIMU(q, _TINY_RATE if zero[k] else gyr[k], acc[k])
        Q[k] = q
    return roll_pitch_from_quaternion(Q)


def madgwick_roll_pitch(gyr, acc, dt, gain=0.033, roll0=0.0, pitch0=0.0):
    """``ahrs.filters.Madgwick`` (IMU, gradient-descent step ``gain``) over (N, 3) gyro (rad/s) and
    specific force (m/s^2) at step ``dt``; returns (roll (N,), pitch (N,)) in rad, our convention."""
    gyr, acc, dt = _inputs(gyr, acc, dt, roll0, pitch0)
    filters = _ahrs_filters()
    from ahrs.common.orientation import acc2q

    filt = filters.Madgwick(Dt=dt, gain=gain)
    return _run(filt, gyr, acc, roll0, pitch0, acc2q)


def mahony_roll_pitch(gyr, acc, dt, k_P=1.0, k_I=0.3, roll0=0.0, pitch0=0.0):
    """``ahrs.filters.Mahony`` (IMU, proportional/integral gains k_P, k_I, gyro-bias estimate) over (N, 3)
    gyro (rad/s) and specific force (m/s^2) at step ``dt``; returns (roll (N,), pitch (N,)) in rad."""
    gyr, acc, dt = _inputs(gyr, acc, dt, roll0, pitch0)
    filters = _ahrs_filters()
    from ahrs.common.orientation import acc2q

    filt = filters.Mahony(Dt=dt, k_P=k_P, k_I=k_I)
    return _run(filt, gyr, acc, roll0, pitch0, acc2q)
