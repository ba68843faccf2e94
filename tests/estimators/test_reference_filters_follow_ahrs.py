"""madgwick_roll_pitch / mahony_roll_pitch against ahrs' filters stepped by hand, as the module documents.

Each sample k goes through ``updateIMU`` from the start quaternion of (roll0, pitch0) (or ahrs' own
``acc2q`` of sample 0, which is entry 0), a zero gyro sample is replaced by a 1e-100 rad/s rate, and
entry k is roll/pitch of the k-th quaternion (``roll_pitch_from_quaternion``).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from navzoo.core.rotations import euler_to_matrix, quaternion_from_roll_pitch, roll_pitch_from_quaternion

ahrs = pytest.importorskip("ahrs")
from ahrs.common.orientation import acc2q  # noqa: E402

from navzoo.estimators.attitude.reference import madgwick_roll_pitch, mahony_roll_pitch  # noqa: E402

DT = 0.02  # not ahrs' default Dt (0.01): the step must be passed on


@pytest.fixture(scope="module")
def stream():
    rng = np.random.default_rng(0)
    n = 40
    gyr = rng.normal(0.0, 0.3, (n, 3))
    gyr[[5, 6, 20]] = 0.0  # exactly still samples
    acc = euler_to_matrix(0.3, -0.2, 0.7).T @ np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 0.2, (n, 3))
    return gyr, acc


def by_hand(filt, gyr, acc, roll0, pitch0):
    out = np.empty((len(gyr), 4))
    if roll0 is None:
        q, start = acc2q(acc[0]), 1
        out[0] = q
    else:
        q, start = quaternion_from_roll_pitch(roll0, pitch0), 0
    for k in range(start, len(gyr)):
        w = gyr[k] if np.any(gyr[k] != 0.0) else np.array([1e-100, 0.0, 0.0])
        q = filt.updateIMU(q, w, acc[k])
        out[k] = q
    return roll_pitch_from_quaternion(out)


@pytest.mark.parametrize(("roll0", "pitch0"), [(0.1, -0.05), (None, None), (0.0, 0.0)])
def test_madgwick_is_ahrs_madgwick_with_the_given_gain_and_start(stream, roll0, pitch0):
    gyr, acc = stream
    roll, pitch = madgwick_roll_pitch(gyr, acc, DT, gain=0.2, roll0=roll0, pitch0=pitch0)
    ref = by_hand(ahrs.filters.Madgwick(Dt=DT, gain=0.2), gyr, acc, roll0, pitch0)
    np.testing.assert_allclose(roll, ref[0], atol=1e-12)
    np.testing.assert_allclose(pitch, ref[1], atol=1e-12)
    default = madgwick_roll_pitch(gyr, acc, DT, roll0=roll0, pitch0=pitch0)
    ref = by_hand(ahrs.filters.Madgwick(Dt=DT, gain=0.033), gyr, acc, roll0, pitch0)
    np.testing.assert_allclose(default, ref, atol=1e-12)


@pytest.mark.parametrize(("roll0", "pitch0"), [(0.1, -0.05), (None, None)])
def test_mahony_is_ahrs_mahony_with_the_given_gains_and_start(stream, roll0, pitch0):
    gyr, acc = stream
    roll, pitch = mahony_roll_pitch(gyr, acc, DT, k_P=2.0, k_I=0.5, roll0=roll0, pitch0=pitch0)
    ref = by_hand(ahrs.filters.Mahony(Dt=DT, k_P=2.0, k_I=0.5), gyr, acc, roll0, pitch0)
    np.testing.assert_allclose(roll, ref[0], atol=1e-12)
    np.testing.assert_allclose(pitch, ref[1], atol=1e-12)
    default = mahony_roll_pitch(gyr, acc, DT, roll0=roll0, pitch0=pitch0)
    ref = by_hand(ahrs.filters.Mahony(Dt=DT, k_P=1.0, k_I=0.3), gyr, acc, roll0, pitch0)
    np.testing.assert_allclose(default, ref, atol=1e-12)


def test_a_still_noise_free_imu_is_still_corrected(stream):
    # ahrs returns q unchanged for an exactly zero gyro sample; the tiny rate lets the accelerometer act
    acc = np.tile(euler_to_matrix(0.3, -0.2, 0.0).T @ np.array([0.0, 0.0, 9.81]), (300, 1))
    roll, pitch = madgwick_roll_pitch(np.zeros((300, 3)), acc, DT, gain=0.5)
    assert abs(roll[-1] - 0.3) < 0.01 and abs(pitch[-1] + 0.2) < 0.01  # from level (0, 0)


def test_empty_streams_give_empty_estimates():
    for run in (madgwick_roll_pitch, mahony_roll_pitch):
        roll, pitch = run(np.zeros((0, 3)), np.zeros((0, 3)), DT)
        assert roll.shape == pitch.shape == (0,)


@pytest.mark.parametrize("run", [madgwick_roll_pitch, mahony_roll_pitch])
@pytest.mark.parametrize(
    ("args", "kwargs", "message"),
    [((np.zeros((4, 2)), np.zeros((4, 2)), DT), {}, "gyr must have shape (N, 3), got (4, 2)"),
     ((np.zeros(3), np.zeros(3), DT), {}, "gyr must have shape (N, 3), got (3,)"),
     ((np.zeros((4, 3)), np.zeros((3, 3)), DT), {}, "acc must have the shape of gyr (4, 3), got (3, 3)"),
     ((np.full((4, 3), np.nan), np.zeros((4, 3)), DT), {}, "gyr and acc must be finite"),
     ((np.zeros((4, 3)), np.full((4, 3), np.inf), DT), {}, "gyr and acc must be finite"),
     ((np.zeros((4, 3)), np.ones((4, 3)), -0.01), {}, "dt must be positive and finite, got -0.01"),
     ((np.zeros((4, 3)), np.ones((4, 3)), np.inf), {}, "dt must be positive and finite, got inf"),
     ((np.zeros((4, 3)), np.ones((4, 3)), DT), {"roll0": None},
      "give both roll0 and pitch0, or neither (initialise from the first acc sample)"),
     ((np.zeros((4, 3)), np.ones((4, 3)), DT), {"pitch0": None},
      "give both roll0 and pitch0, or neither (initialise from the first acc sample)")],
)
def test_bad_streams_raise_naming_the_problem(run, args, kwargs, message):
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        run(*args, **kwargs)
