"""AttitudeEKF (docs/papers/attitude.md, "EKF"): construction defaults and checks, ``reset`` (state,
covariance, canonical angles), and one predict step against the hand-computed Euler-rate step
``x+ = x + E(x) w dt``, ``P+ = F P F^T + Q``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.estimators.attitude.ekf import GATE_2DOF_99, AttitudeEKF, _canonical

DEG20_SQ = math.radians(20.0) ** 2


def _assert_reset_state(f, roll, pitch, P):
    assert f.roll == pytest.approx(roll, abs=1e-12)
    assert f.pitch == pytest.approx(pitch, abs=1e-12)
    np.testing.assert_allclose(f.P, P, rtol=1e-12, atol=0)
    assert math.isnan(f.nis)
    assert f.n_accepted == 0 and f.n_rejected == 0


def test_default_construction_is_level_with_20_deg_sigma_and_the_documented_noise_and_gate():
    f = AttitudeEKF()
    _assert_reset_state(f, 0.0, 0.0, DEG20_SQ * np.eye(2))
    assert f.gyro_noise == 0.1
    assert f.gate == GATE_2DOF_99
    assert f.extra_process_var == 0.0
    assert f.iterations == 1


def test_reset_without_arguments_returns_to_the_default_state():
    f = AttitudeEKF(0.3, -0.2, P0=[[0.5, 0.1], [0.1, 0.4]])
    f.predict([0.1, -0.2, 0.3], 0.01)
    assert f.update_gravity([0.0, 0.0, -1.0], 1e-4) in (True, False)
    f.reset()
    _assert_reset_state(f, 0.0, 0.0, DEG20_SQ * np.eye(2))


def test_reset_takes_a_scalar_or_matrix_P0():
    f = AttitudeEKF()
    f.reset(0.1, 0.2, P0=0.25)
    _assert_reset_state(f, 0.1, 0.2, 0.25 * np.eye(2))
    f.reset(-0.1, 0.3, P0=np.array([[0.04, 0.01], [0.01, 0.09]]))
    _assert_reset_state(f, -0.1, 0.3, [[0.04, 0.01], [0.01, 0.09]])


@pytest.mark.parametrize("P0", [0.0, -1.0, math.inf, math.nan])
def test_a_non_positive_or_non_finite_scalar_P0_is_rejected(P0):
    with pytest.raises(ValueError, match=r"^P0 must be positive and finite, got"):
        AttitudeEKF(P0=P0)


@pytest.mark.parametrize("name", ["roll0", "pitch0"])
@pytest.mark.parametrize("bad", ["level", math.nan])
def test_bad_initial_angles_are_named(name, bad):
    with pytest.raises(ValueError, match=rf"^{name} must be (a )?finite"):
        AttitudeEKF(**{name: bad})
    f = AttitudeEKF()
    with pytest.raises(ValueError, match=rf"^{name} must be (a )?finite"):
        f.reset(**{name: bad})


@pytest.mark.parametrize("iterations", [0, -2, 1.5, 2.0])
def test_iterations_must_be_an_integer_of_at_least_one(iterations):
    with pytest.raises(ValueError, match=r"^iterations must be an integer >= 1, got"):
        AttitudeEKF(iterations=iterations)


@pytest.mark.parametrize("extra", [-1e-6, -math.inf, math.inf, math.nan])
def test_extra_process_var_must_be_non_negative_and_finite(extra):
    with pytest.raises(ValueError, match=r"^extra_process_var must be >= 0 and finite, got"):
        AttitudeEKF(extra_process_var=extra)


def test_any_positive_gate_is_accepted_and_zero_is_not():
    assert AttitudeEKF(gate=0.5).gate == 0.5
    assert AttitudeEKF(gate=None).gate == math.inf
    with pytest.raises(ValueError, match=r"^gate must be positive"):
        AttitudeEKF(gate=0.0)


# ----------------------------------------------------------------------------------- canonical angles


@pytest.mark.parametrize(
    "roll0, pitch0, roll, pitch",
    [
        (math.pi, 0.1, -math.pi, 0.1),  # roll in [-pi, pi): +pi wraps to -pi
        (-math.pi, 0.1, -math.pi, 0.1),
        (4.0, 0.0, 4.0 - 2.0 * math.pi, 0.0),
        (-4.0, 0.0, 2.0 * math.pi - 4.0, 0.0),
        (0.5, math.pi / 2, 0.5, math.pi / 2),  # pitch in [-pi/2, pi/2]: the bounds are kept
        (0.5, -math.pi / 2, 0.5, -math.pi / 2),
        (0.3, 2.0, 0.3 - math.pi, math.pi - 2.0),  # (r, p) ~ (r + pi, pi - p)
        (0.3, -2.0, 0.3 - math.pi, -math.pi + 2.0),
        (-0.3, 2.5, math.pi - 0.3, math.pi - 2.5),
    ],
)
def test_reset_puts_the_angles_in_their_canonical_ranges(roll0, pitch0, roll, pitch):
    f = AttitudeEKF(roll0, pitch0, P0=[[0.04, 0.01], [0.01, 0.09]])
    assert f.roll == pytest.approx(roll, abs=1e-12)
    assert f.pitch == pytest.approx(pitch, abs=1e-12)
    flipped = abs(pitch0) > math.pi / 2
    assert f.P[0, 1] == pytest.approx(-0.01 if flipped else 0.01, abs=1e-15)  # the flip negates P01


def test_canonical_without_a_covariance_term_returns_zero_for_it():
    assert _canonical(0.25, 0.5) == (0.25, 0.5, 0.0)
    r, p, p01 = _canonical(0.25, 2.0)
    assert (r, p, p01) == pytest.approx((0.25 - math.pi, math.pi - 2.0, 0.0), abs=1e-12)


# -------------------------------------------------------------------------------------------- predict


def test_predict_matches_the_hand_integrated_euler_rate_step():
    r, p = 0.3, -0.4
    P0 = np.array([[0.02, 0.005], [0.005, 0.03]])
    w = np.array([0.2, -0.5, 0.7])
    dt, s, extra = 0.02, 0.1, 1e-3
    f = AttitudeEKF(r, p, P0=P0, gyro_noise=s, extra_process_var=extra)
    f.predict(w, dt)
    sr, cr, tp, cp = math.sin(r), math.cos(r), math.tan(p), math.cos(p)
    E = np.array([[1.0, sr * tp, cr * tp], [0.0, cr, -sr]])
    x = np.array([r, p]) + E @ w * dt
    F = np.eye(2) + dt * np.array([[cr * tp * w[1] - sr * tp * w[2], (sr * w[1] + cr * w[2]) / cp**2],
                                   [-sr * w[1] - cr * w[2], 0.0]])
    Q = s**2 * dt**2 * E @ E.T + extra * dt * np.eye(2)
    np.testing.assert_allclose(f.x, x, rtol=0, atol=1e-14)
    np.testing.assert_allclose(f.P, F @ P0 @ F.T + Q, rtol=1e-12, atol=0)


def test_predict_names_a_gyro_that_is_not_a_3_vector():
    f = AttitudeEKF()
    for gyro in (np.zeros((3, 1)), np.zeros(2), [0.0, 0.0]):
        with pytest.raises(ValueError, match=r"^gyro must have shape \(3,\)"):
            f.predict(gyro, 0.01)
    with pytest.raises(ValueError, match=r"^gyro must"):  # complex rates are not real numbers
        f.predict(np.array([0.1 + 0.2j, 0.0, 0.0]), 0.01)
    with pytest.raises(ValueError, match=r"^gyro must be finite"):
        f.predict([0.0, math.nan, 0.0], 0.01)


@pytest.mark.parametrize("dt", ["fast", None, [0.01]])
def test_predict_names_a_dt_that_is_not_a_number(dt):
    with pytest.raises(ValueError, match=r"^dt must be a positive number, got"):
        AttitudeEKF().predict([0.0, 0.0, 0.0], dt)
