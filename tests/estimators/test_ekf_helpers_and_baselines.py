"""The EKF module's helpers and baselines: hand-computed values, pass-through of arguments, exact messages."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.ekf import (
    STANDARD_GRAVITY,
    AttitudeEKF,
    GyroAccEKF,
    GyroIntegrator,
    accel_gravity_cov,
    accel_to_gravity,
    integrate_gyro,
    measurement_jacobian,
    process_noise,
    run_gyro_acc,
    transition,
    transition_jacobian,
)


def exact(message):
    return "^" + re.escape(message) + "$"


def test_process_noise_adds_the_extra_variance_times_dt():
    # Q = diag(s^2 dt^2 / cos^2 p, s^2 dt^2) + extra * dt * I
    p, s, dt, extra = 0.5, 0.2, 0.04, 0.3
    q = s * s * dt * dt
    np.testing.assert_allclose(process_noise(p, s, dt, extra),
                               [[q / math.cos(p) ** 2 + extra * dt, 0.0], [0.0, q + extra * dt]], rtol=1e-14)
    f = AttitudeEKF(0.1, p, P0=1e-4, gyro_noise=s, extra_process_var=extra)
    f.predict([0.0, 0.0, 0.0], dt)  # F = I at zero rate: P+ = P + Q
    np.testing.assert_allclose(f.P, 1e-4 * np.eye(2) + process_noise(p, s, dt, extra), rtol=1e-14)


@pytest.mark.parametrize(
    ("call", "message"),
    [(lambda: transition(np.nan, 0.0, [0, 0, 0], 0.01), "roll must be finite, got nan"),
     (lambda: transition(0.0, np.inf, [0, 0, 0], 0.01), "pitch must be finite, got inf"),
     (lambda: transition(0.0, 0.0, [0, 0], 0.01), "gyro must have shape (3,), got (2,)"),
     (lambda: transition_jacobian("x", 0.0, [0, 0, 0], 0.01), "roll must be a finite number, got 'x'"),
     (lambda: transition_jacobian(0.0, np.nan, [0, 0, 0], 0.01), "pitch must be finite, got nan"),
     (lambda: transition_jacobian(0.0, 0.0, [0, 1], 0.01), "gyro must have shape (3,), got (2,)"),
     (lambda: transition_jacobian(0.0, 0.0, [0, 0, 0], 0.0), "dt must be positive and finite, got 0.0"),
     (lambda: process_noise(np.nan, 0.1, 0.01), "pitch must be finite, got nan"),
     (lambda: measurement_jacobian(np.nan, 0.0), "roll must be finite, got nan"),
     (lambda: accel_to_gravity([0.0, 9.8]), "specific force f must have shape (3,), got (2,)"),
     (lambda: accel_to_gravity([0.0, 0.0, 0.0]),
      "specific force f is zero (free fall): it carries no gravity direction"),
     (lambda: GyroAccEKF().update_accel([1.0, 2.0]), "specific force f must have shape (3,), got (2,)"),
     (lambda: GyroAccEKF().update_accel([0.0, 0.0, 0.0]),
      "specific force f is zero (free fall): it carries no gravity direction"),
     (lambda: accel_gravity_cov(np.inf, 0.5), "accel_noise must be >= 0 and finite, got inf"),
     (lambda: accel_gravity_cov(-0.1, 0.5), "accel_noise must be >= 0 and finite, got -0.1"),
     (lambda: accel_gravity_cov(0.1, np.inf), "dyn_accel must be >= 0 and finite, got inf"),
     (lambda: accel_gravity_cov(0.1, -0.5), "dyn_accel must be >= 0 and finite, got -0.5"),
     (lambda: accel_gravity_cov(0.1, 0.5, np.inf), "g must be positive, got inf"),
     (lambda: accel_gravity_cov(0.1, 0.5, 0.0), "g must be positive, got 0.0"),
     (lambda: accel_gravity_cov(0.0, 0.0), "accel_noise and dyn_accel cannot both be zero (R would be singular)"),
     (lambda: integrate_gyro(np.zeros((5, 4)), 0.01), "gyr must have shape (N, 3), got (5, 4)"),
     (lambda: integrate_gyro(np.zeros(3), 0.01), "gyr must have shape (N, 3), got (3,)"),
     (lambda: run_gyro_acc(np.zeros((5, 3)), np.zeros((5, 2)), 0.01),
      "acc must have the shape of gyr (5, 3), got (5, 2)")],
)
def test_bad_inputs_raise_with_the_documented_message(call, message):
    with pytest.raises(ValueError, match=exact(message)):
        call()


def test_unit_specific_force_is_a_valid_gravity_reading():
    np.testing.assert_array_equal(accel_to_gravity([0.0, 0.0, 1.0]), [0.0, 0.0, -1.0])
    np.testing.assert_allclose(accel_to_gravity([0.6, 0.0, 0.8]), [-0.6, 0.0, -0.8], atol=1e-15)


def test_accel_gravity_cov_for_a_weak_gravity():
    np.testing.assert_allclose(accel_gravity_cov(0.1, 0.2, 0.5), (0.01 + 0.04) / 0.25 * np.eye(3), rtol=1e-14)


def test_gyro_acc_ekf_passes_its_arguments_on():
    f = GyroAccEKF()
    assert f.iterations == 1 and f.gate == pytest.approx(9.210340371976184)
    np.testing.assert_allclose(f.R_acc, (0.1**2 + 0.5**2) / STANDARD_GRAVITY**2 * np.eye(3), rtol=1e-14)
    g = GyroAccEKF(0.1, -0.2, P0=0.01, iterations=3, accel_noise=0.2, dyn_accel=0.3, g=9.0)
    assert (g.roll, g.pitch, g.iterations) == (0.1, -0.2, 3)
    np.testing.assert_allclose(g.P, 0.01 * np.eye(2), rtol=1e-15)
    np.testing.assert_allclose(g.R_acc, (0.04 + 0.09) / 81.0 * np.eye(3), rtol=1e-14)


def test_update_accel_is_update_gravity_of_minus_f_with_the_fixed_R():
    f_true = -9.81 * gravity_from_attitude(0.3, -0.2) + np.array([0.2, -0.4, 0.1])
    a, b = GyroAccEKF(0.25, -0.1, P0=0.01), AttitudeEKF(0.25, -0.1, P0=0.01)
    assert a.update_accel(f_true) and b.update_gravity(-f_true, accel_gravity_cov(0.1, 0.5))
    assert (a.roll, a.pitch) == (b.roll, b.pitch)
    np.testing.assert_array_equal(a.P, b.P)


def test_sequence_helpers_start_from_the_given_attitude_and_pass_kwargs():
    n = 30
    roll, pitch = integrate_gyro(np.zeros((n, 3)), 0.01, roll0=0.3, pitch0=-0.2)
    assert roll.tolist() == [0.3] * n and pitch.tolist() == [-0.2] * n
    rng = np.random.default_rng(0)
    gyr = rng.normal(0, 0.1, (n, 3))
    acc = -9.81 * gravity_from_attitude(0.2, 0.1) + rng.normal(0, 0.3, (n, 3))
    acc[7] = [9.81, 0.0, 0.0]  # one outlier, rejected by the gate
    r, p, accepted = run_gyro_acc(gyr, acc, 0.01, roll0=0.15, pitch0=0.05, accel_noise=0.3, iterations=2,
                                  P0=0.02)
    f = GyroAccEKF(0.15, 0.05, P0=0.02, accel_noise=0.3, iterations=2)
    for k in range(n):
        f.predict(gyr[k], 0.01)
        assert accepted[k] == f.update_accel(acc[k])
        assert (r[k], p[k]) == (f.roll, f.pitch)
    assert accepted.dtype == np.bool_ and accepted.sum() == n - 1 and not accepted[7]


@pytest.mark.parametrize(
    ("P0", "message"),
    [(np.eye(3), "P0 must be a 2x2 matrix, got shape (3, 3)"),
     ([[np.nan, 0.0], [0.0, 1.0]], "P0 must be finite, got [[nan, 0.0], [0.0, 1.0]]"),
     ([[1.0, 0.5], [0.0, 1.0]], "P0 must be symmetric, got [[1.0, 0.5], [0.0, 1.0]]"),
     ([[0.5, 1e-9 + 1e-17], [0.0, 0.5]], f"P0 must be symmetric, got {[[0.5, 1e-9 + 1e-17], [0.0, 0.5]]!r}"),
     ([[1.0, 1.0], [1.0, 1.0]], "P0 must be positive definite, got [[1.0, 1.0], [1.0, 1.0]]"),
     ([[4.0, 1.1], [1.1, 0.25]], "P0 must be positive definite, got [[4.0, 1.1], [1.1, 0.25]]")],
)
def test_bad_initial_covariances_raise_naming_them(P0, message):
    with pytest.raises(ValueError, match=exact(message)):
        AttitudeEKF(P0=P0)


def test_initial_covariance_limits_accepted():
    # symmetric within 1e-9 (|a| + |d|), and positive definite though a / d < b^2
    for P0 in ([[0.5, 1e-9], [0.0, 0.5]], [[1.0, 1e-9], [0.0, 1.0]], [[1.0, 1.9], [1.9, 4.0]]):
        P = AttitudeEKF(P0=P0).P
        assert P[0, 1] == P[1, 0] == pytest.approx(0.5 * (P0[0][1] + P0[1][0]))
        assert (P[0, 0], P[1, 1]) == (P0[0][0], P0[1][1])


def test_baselines_start_level_by_default_and_name_their_inputs():
    assert (GyroIntegrator().roll, GyroIntegrator().pitch) == (0.0, 0.0)
    g = GyroIntegrator(0.3, -0.2)
    g.reset()
    assert (g.roll, g.pitch) == (0.0, 0.0)
    f = GyroAccEKF()
    assert (f.roll, f.pitch, f.gyro_noise) == (0.0, 0.0, 0.1)
    roll, pitch, accepted = run_gyro_acc(np.zeros((3, 3)), np.tile([0.0, 0.0, 9.81], (3, 1)), 0.01)
    assert roll.tolist() == [0.0] * 3 and pitch.tolist() == [0.0] * 3 and accepted.all()
    with pytest.raises(ValueError, match=exact("roll0 must be finite, got nan")):
        g.reset(np.nan, 0.0)
    with pytest.raises(ValueError, match=exact("pitch0 must be a finite number, got 'x'")):
        GyroIntegrator(0.0, "x")
    with pytest.raises(ValueError, match=exact("gyro must have shape (3,), got (2,)")):
        g.predict([0.0, 1.0], 0.01)
    with pytest.raises(ValueError, match=exact("pitch must be finite, got nan")):
        measurement_jacobian(0.0, np.nan)
