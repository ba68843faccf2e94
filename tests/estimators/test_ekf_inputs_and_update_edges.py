"""Edges of the attitude EKF's inputs and update, and of the fusion / reference-filter inputs.

- The measurement covariance R (``update_gravity``): a 3x3 matrix is accepted iff it is real, symmetric
  to a *relative* tolerance and positive definite, with the same rule for each of its three
  off-diagonal pairs and each of its three pivots; a scalar must be a positive variance. Every refusal
  is a ValueError that says what is wrong.
- The iterated update (``iterations > 1``) against a numpy Gauss-Newton computed here: T fixed at the
  prior, relinearised at the last iterate, and P+ the Joseph form with that last linearisation
  (docs in navzoo.estimators.attitude.ekf).
- The gate is inclusive: accepted iff NIS <= gate.
- ``accel_gravity_cov``'s defaults are the spec's accelerometer noise (0.1 m/s^2) and the 0.5 m/s^2
  dynamic-acceleration allowance.
- ``AttitudeFusion.step`` and the ahrs reference filters read their samples as floats: a missing
  (None) component is a NaN, refused or skipped as such, and a reading in units of g is fused like
  the same reading in m/s^2.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.ekf import STANDARD_GRAVITY, AttitudeEKF, accel_gravity_cov
from navzoo.estimators.attitude.fusion import AttitudeFusion
from navzoo.estimators.attitude.reference import madgwick_roll_pitch, mahony_roll_pitch

DEG = math.pi / 180.0
VAR = 1e-4  # a typical unit-vector variance (sigma ~0.6 deg)
DOWN = np.array([0.0, 0.0, -1.0])
PAIRS = [(0, 1), (0, 2), (1, 2)]


def exact(message):
    return "^" + re.escape(message) + "$"


def _update(R, g=DOWN):
    return AttitudeEKF(0.02, -0.01, P0=(2 * DEG) ** 2, gate=None).update_gravity(g, R)


# --- R: scalar variance and shape ----------------------------------------------------------------


def test_a_zero_scalar_variance_is_refused():
    with pytest.raises(ValueError, match=exact("measurement variance R must be positive and finite, got 0.0")):
        _update(0.0)


def test_a_wrongly_shaped_R_is_refused_naming_its_shape():
    with pytest.raises(ValueError, match=exact("measurement covariance R must be 3x3 or a positive scalar, "
                                               "got shape (2, 2)")):
        _update(VAR * np.eye(2))


def test_a_complex_R_is_refused_rather_than_truncated_to_its_real_part():
    R = VAR * np.eye(3) + 1j * VAR * np.eye(3)
    with pytest.raises(ValueError, match="^measurement covariance R must be 3x3 or a positive scalar"):
        _update(R)


# --- R: symmetry ---------------------------------------------------------------------------------


@pytest.mark.parametrize("pair", PAIRS)
def test_an_asymmetry_in_any_single_off_diagonal_pair_is_refused(pair):
    i, j = pair
    R = VAR * np.eye(3)
    R[i, j] = 1e-4 * VAR  # relative asymmetry 1e-4: far above rounding
    with pytest.raises(ValueError, match="^measurement covariance R must be symmetric"):
        _update(R)


@pytest.mark.parametrize("scale", [1e-4, 1e4])
def test_the_symmetry_tolerance_is_relative_to_the_size_of_R(scale):
    """A rounding-level asymmetry (1e-12 of the diagonal) passes at any scale; 1e-6 of it does not."""
    for pair in PAIRS:
        i, j = pair
        R = scale * np.eye(3)
        R[i, j] = 1e-12 * scale
        assert _update(R)
        R[i, j] = 1e-6 * scale
        with pytest.raises(ValueError, match="^measurement covariance R must be symmetric"):
            _update(R)


# --- R: positive definiteness --------------------------------------------------------------------


def _with_correlation(pair, c):
    i, j = pair
    C = np.eye(3)
    C[i, j] = C[j, i] = c
    return VAR * C


NOT_POSITIVE_DEFINITE = {
    "zero matrix": np.zeros((3, 3)),
    "zero first pivot": VAR * np.diag([0.0, 1.0, 1.0]),
    "zero second pivot": VAR * np.diag([1.0, 0.0, 1.0]),
    "zero third pivot": VAR * np.diag([1.0, 1.0, 0.0]),
    "negative definite": -VAR * np.eye(3),
    **{f"correlation 1.2 in {pair}": _with_correlation(pair, 1.2) for pair in PAIRS},
    "(1, 2) block indefinite only through its correlation": VAR * np.array(
        [[1.0, 0.0, 0.0], [0.0, 0.25, 0.3], [0.0, 0.3, 0.25]]),
}


@pytest.mark.parametrize("R", NOT_POSITIVE_DEFINITE.values(), ids=NOT_POSITIVE_DEFINITE.keys())
def test_a_symmetric_R_that_is_not_positive_definite_is_refused_as_such(R):
    with pytest.raises(ValueError, match="^measurement covariance R must be positive definite, got "):
        _update(R)


@pytest.mark.parametrize("pair", PAIRS)
def test_a_strong_but_valid_correlation_in_any_pair_is_accepted(pair):
    assert _update(_with_correlation(pair, 0.99))


def test_a_positive_definite_R_with_a_large_1_2_correlation_is_accepted():
    R = np.array([[1.0, 0.0, 0.0], [0.0, 4.0, 3.9], [0.0, 3.9, 4.0]])  # eigenvalues 1, 0.1, 7.9
    assert np.all(np.linalg.eigvalsh(R) > 0)
    assert _update(R)


@pytest.mark.parametrize("var", [1e-8, 1e-12, 1e-4, 1e2])
def test_an_isotropic_matrix_R_is_the_same_update_as_its_scalar_variance(var):
    """A very precise sensor (sigma 1e-4 or 1e-6) passes as a matrix as well as a scalar."""
    g = gravity_from_attitude(0.05, -0.03)
    a = AttitudeEKF(0.02, -0.01, P0=(2 * DEG) ** 2, gate=None)
    b = AttitudeEKF(0.02, -0.01, P0=(2 * DEG) ** 2, gate=None)
    assert a.update_gravity(g, var * np.eye(3)) and b.update_gravity(g, var)
    assert (a.roll, a.pitch) == (b.roll, b.pitch)
    np.testing.assert_array_equal(a.P, b.P)


# --- g -------------------------------------------------------------------------------------------


def test_a_bad_gravity_vector_is_refused_naming_it():
    with pytest.raises(ValueError, match=exact("gravity vector g must have shape (3,), got (2,)")):
        _update(VAR, g=[0.0, -1.0])
    with pytest.raises(ValueError, match=exact("gravity vector g is zero: it carries no attitude")):
        _update(VAR, g=[0.0, 0.0, 0.0])


# --- gate ----------------------------------------------------------------------------------------


def test_the_gate_is_inclusive_a_nis_equal_to_it_is_accepted():
    x0, P0, R = (0.1, -0.2), (2 * DEG) ** 2, 0.02**2
    g = gravity_from_attitude(0.1 + 3 * DEG, -0.2 + 1 * DEG)
    probe = AttitudeEKF(*x0, P0=P0, gate=None)
    probe.update_gravity(g, R)
    nis = probe.nis
    assert 1.0 < nis < 20.0
    at = AttitudeEKF(*x0, P0=P0, gate=nis)
    assert at.update_gravity(g, R) and at.n_accepted == 1
    below = AttitudeEKF(*x0, P0=P0, gate=float(np.nextafter(nis, 0.0)))
    assert not below.update_gravity(g, R) and below.n_rejected == 1


# --- iterated update vs a numpy Gauss-Newton -----------------------------------------------------


def _h(x):
    r, p = x
    return np.array([math.sin(p), -math.sin(r) * math.cos(p), -math.cos(r) * math.cos(p)])


def _J(x):
    r, p = x
    sr, cr, sp, cp = math.sin(r), math.cos(r), math.sin(p), math.cos(p)
    return np.array([[0.0, cp], [-cr * cp, sr * sp], [sr * cp, cr * sp]])


def _iterated_update(x0, P, z, R, iterations):
    """Iterated EKF on m(x) = T^T h(x) with T the orthonormal tangent basis at the prior; P+ in Joseph form."""
    x0 = np.asarray(x0, dtype=float)
    J0 = _J(x0)
    T = J0 / np.linalg.norm(J0, axis=0)
    y = T.T @ (z / np.linalg.norm(z))
    Rt = T.T @ R @ T
    xi = x0.copy()
    for _ in range(iterations):
        H = T.T @ _J(xi)
        K = P @ H.T @ np.linalg.inv(H @ P @ H.T + Rt)
        xi = x0 + K @ (y - T.T @ _h(xi) + H @ (xi - x0))
    A = np.eye(2) - K @ H
    return xi, A @ P @ A.T + K @ Rt @ K.T


@pytest.mark.parametrize("iterations", [1, 2, 3])
def test_iterated_update_matches_gauss_newton_with_the_joseph_covariance_of_the_last_step(iterations):
    x0 = (0.3, 0.2)
    P = np.array([[4e-3, 1e-3], [1e-3, 3e-3]])
    R = np.array([[2.0, 0.3, -0.2], [0.3, 1.5, 0.4], [-0.2, 0.4, 1.0]]) * 1e-3
    z = gravity_from_attitude(0.45, 0.05) + np.array([0.01, -0.02, 0.005])
    f = AttitudeEKF(*x0, P0=P, gate=None, iterations=iterations)
    assert f.update_gravity(z, R)
    x_ref, P_ref = _iterated_update(x0, P, z, R, iterations)
    np.testing.assert_allclose(f.x, x_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.P, P_ref, rtol=1e-9, atol=1e-15)
    assert f.P[0, 1] == f.P[1, 0]


def test_two_iterations_differ_from_one_and_get_closer_to_the_truth():
    truth = (0.45, 0.05)
    z = gravity_from_attitude(*truth)
    one = AttitudeEKF(0.3, 0.2, P0=0.01, gate=None, iterations=1)
    two = AttitudeEKF(0.3, 0.2, P0=0.01, gate=None, iterations=2)
    one.update_gravity(z, 1e-6)
    two.update_gravity(z, 1e-6)
    assert np.linalg.norm(two.x - truth) < 0.2 * np.linalg.norm(one.x - truth)


# --- accelerometer R defaults --------------------------------------------------------------------


def test_accel_gravity_cov_defaults_are_the_spec_noise_and_dynamic_allowance():
    expected = (0.1**2 + 0.5**2) / STANDARD_GRAVITY**2 * np.eye(3)
    np.testing.assert_allclose(accel_gravity_cov(), expected, rtol=1e-14)
    np.testing.assert_allclose(accel_gravity_cov(dyn_accel=0.5), expected, rtol=1e-14)
    np.testing.assert_allclose(accel_gravity_cov(accel_noise=0.1), expected, rtol=1e-14)


# --- AttitudeFusion ------------------------------------------------------------------------------


def test_fusion_refuses_a_zero_flight_reject_factor():
    with pytest.raises(ValueError, match=exact("dgsphere_sigma_deg=1.0 and flight_reject_factor=0.0 "
                                               "must be positive")):
        AttitudeFusion(flight_reject_factor=0.0)


def test_fusion_fuses_an_accelerometer_reading_in_units_of_g_like_one_in_m_s2():
    f_g = np.array([0.05, -0.1, 0.99])  # |f| < 1: a reading in g
    in_g, in_si = AttitudeFusion(("acc",), roll0=0.01), AttitudeFusion(("acc",), roll0=0.01)
    in_g.step(np.zeros(3), 0.01, accel=f_g)
    in_si.step(np.zeros(3), 0.01, accel=STANDARD_GRAVITY * f_g)
    assert in_g.counts["acc"] == [1, 1] == in_si.counts["acc"]
    assert in_g.roll == pytest.approx(in_si.roll, abs=1e-12) and in_g.roll != 0.01
    assert in_g.pitch == pytest.approx(in_si.pitch, abs=1e-12)


def test_fusion_reads_a_missing_gyro_component_as_nan_and_refuses_it_when_integrating():
    fusion = AttitudeFusion()
    fusion.step([None, 0.0, 0.0], 0.01)
    with pytest.raises(ValueError, match="^gyro must be finite"):
        fusion.step([0.0, 0.0, 0.0], 0.01)


@pytest.mark.parametrize("missing", [None, np.nan])
def test_fusion_skips_an_accelerometer_reading_with_a_missing_component(missing):
    fusion = AttitudeFusion(("acc",), roll0=0.05)
    roll, pitch = fusion.step(np.zeros(3), 0.01, accel=[missing, 0.0, STANDARD_GRAVITY])
    assert (roll, pitch) == (0.05, 0.0)
    assert fusion.counts["acc"] == [0, 0]


# --- reference filters ---------------------------------------------------------------------------


@pytest.mark.parametrize("run", [madgwick_roll_pitch, mahony_roll_pitch])
def test_reference_filters_read_a_missing_sample_component_as_non_finite(run):
    good = np.tile([0.0, 0.0, STANDARD_GRAVITY], (4, 1)).tolist()
    holey = [row[:] for row in good]
    holey[2][1] = None
    with pytest.raises(ValueError, match=exact("gyr and acc must be finite")):
        run(holey, good, 0.01)
    with pytest.raises(ValueError, match=exact("gyr and acc must be finite")):
        run(good, holey, 0.01)
