"""Attitude EKF, its Gyro / Gyro+Acc baselines and the ahrs reference filters (spec/attitude.md, "EKF")."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from navzoo.core.rotations import (
    euler_rate_matrix,
    euler_to_matrix,
    gravity_from_attitude,
    quaternion_from_roll_pitch,
    roll_pitch_from_quaternion,
)
from navzoo.estimators.attitude.ekf import (
    GATE_2DOF_99,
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

DEG = math.pi / 180.0
G = np.array([0.0, 0.0, 9.81])  # -g_world: the specific force at rest, world frame


def _random_spd(rng, n, scale):
    a = rng.normal(size=(n, n))
    return scale * (a @ a.T + 0.1 * np.eye(n))


# --- model Jacobians ---------------------------------------------------------------------------


def test_transition_jacobian_matches_finite_differences():
    rng = np.random.default_rng(0)
    eps = 1e-6
    for _ in range(50):
        r, p = rng.uniform(-1.2, 1.2, 2)
        w, dt = rng.normal(0, 2, 3), rng.uniform(0.001, 0.1)
        F = transition_jacobian(r, p, w, dt)
        Fnum = np.empty((2, 2))
        for j, (dr, dp) in enumerate(((eps, 0), (0, eps))):
            Fnum[:, j] = (np.subtract(transition(r + dr, p + dp, w, dt), transition(r - dr, p - dp, w, dt))) / (2 * eps)
        np.testing.assert_allclose(F, Fnum, atol=1e-7)


def test_measurement_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    eps = 1e-6
    for _ in range(50):
        r, p = rng.uniform(-1.4, 1.4, 2)
        H = measurement_jacobian(r, p)
        Hnum = np.stack([(gravity_from_attitude(r + eps, p) - gravity_from_attitude(r - eps, p)) / (2 * eps),
                         (gravity_from_attitude(r, p + eps) - gravity_from_attitude(r, p - eps)) / (2 * eps)], axis=1)
        assert H.shape == (3, 2)
        np.testing.assert_allclose(H, Hnum, atol=1e-8)


def test_predict_is_euler_rate_step_with_linearised_covariance():
    rng = np.random.default_rng(2)
    for _ in range(50):
        r, p = rng.uniform(-1.0, 1.0, 2)
        P0 = _random_spd(rng, 2, 1e-2)
        w, dt = rng.normal(0, 1, 3), rng.uniform(0.001, 0.05)
        f = AttitudeEKF(r, p, P0=P0, gyro_noise=0.1)
        f.predict(w, dt)
        x = np.array([r, p]) + euler_rate_matrix(r, p) @ w * dt
        np.testing.assert_allclose(f.x, x, atol=1e-12)
        F = transition_jacobian(r, p, w, dt)
        E = euler_rate_matrix(r, p)
        Q = 0.1**2 * dt**2 * E @ E.T  # white gyro noise sampled once per step
        np.testing.assert_allclose(process_noise(p, 0.1, dt), Q, atol=1e-15)
        np.testing.assert_allclose(f.P, F @ P0 @ F.T + Q, rtol=1e-10, atol=1e-15)


# --- update ------------------------------------------------------------------------------------


def _tangent_update(x, P, z, R):
    """Reference (numpy) EKF update in the tangent basis at h(x) that the filter documents."""
    H = measurement_jacobian(*x)
    T = H / np.linalg.norm(H, axis=0)  # columns dh/dr / cos p and dh/dp
    z = z / np.linalg.norm(z)
    y, Ht, Rt = T.T @ (z - gravity_from_attitude(*x)), T.T @ H, T.T @ R @ T
    S = Ht @ P @ Ht.T + Rt
    K = P @ Ht.T @ np.linalg.inv(S)
    return x + K @ y, (np.eye(2) - K @ Ht) @ P, float(y @ np.linalg.solve(S, y))


def test_update_equals_textbook_3d_update_for_isotropic_R():
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = rng.uniform(-0.8, 0.8, 2)
        P = _random_spd(rng, 2, 1e-2)
        z = gravity_from_attitude(*(x + rng.normal(0, 0.1, 2))) * rng.uniform(0.5, 2.0)
        R = rng.uniform(1e-4, 1e-2) * np.eye(3)
        f = AttitudeEKF(*x, P0=P, gate=None)
        assert f.update_gravity(z, R)
        H = measurement_jacobian(*x)
        S = H @ P @ H.T + R
        K = P @ H.T @ np.linalg.inv(S)
        np.testing.assert_allclose(f.x, x + K @ (z / np.linalg.norm(z) - gravity_from_attitude(*x)), atol=1e-12)
        np.testing.assert_allclose(f.P, (np.eye(2) - K @ H) @ P, rtol=1e-8, atol=1e-15)


def test_update_matches_tangent_reference_for_any_R():
    rng = np.random.default_rng(4)
    for _ in range(50):
        x = rng.uniform(-0.8, 0.8, 2)
        P = _random_spd(rng, 2, 1e-2)
        z = gravity_from_attitude(*(x + rng.normal(0, 0.1, 2))) + rng.normal(0, 0.05, 3)
        R = _random_spd(rng, 3, 1e-3)
        f = AttitudeEKF(*x, P0=P, gate=None)
        assert f.update_gravity(z, R)
        xr, Pr, nis = _tangent_update(x, P, z, R)
        np.testing.assert_allclose(f.x, xr, atol=1e-12)
        np.testing.assert_allclose(f.P, Pr, rtol=1e-8, atol=1e-15)
        assert f.nis == pytest.approx(nis, rel=1e-9)


@pytest.mark.parametrize("truth_deg", [(20.0, -10.0), (-25.0, 15.0), (5.0, 28.0)])
def test_perfect_gravity_converges_from_20_deg_off(truth_deg):
    r, p = np.radians(truth_deg)
    f = AttitudeEKF(r + 20 * DEG, p - 20 * DEG)
    P0 = f.P
    g = gravity_from_attitude(r, p)
    for _ in range(300):
        f.predict(np.zeros(3), 0.01)
        f.update_gravity(g, 0.01**2)
    assert abs(f.roll - r) < 0.1 * DEG and abs(f.pitch - p) < 0.1 * DEG
    assert np.all(np.linalg.eigvalsh(f.P) < 1e-3 * np.linalg.eigvalsh(P0).min())
    assert f.n_accepted > 50


def test_iterated_update_removes_the_linearisation_error_of_a_large_correction():
    r, p = 20 * DEG, -10 * DEG
    g = gravity_from_attitude(r, p)
    ekf = AttitudeEKF(r + 20 * DEG, p - 20 * DEG)
    iekf = AttitudeEKF(r + 20 * DEG, p - 20 * DEG, iterations=5)
    assert ekf.update_gravity(g, 0.01**2) and iekf.update_gravity(g, 0.01**2)
    assert ekf.nis == iekf.nis  # the gate sees the prior
    assert abs(ekf.roll - r) > 1 * DEG  # one linearised step leaves ~2 deg
    assert abs(iekf.roll - r) < 0.1 * DEG and abs(iekf.pitch - p) < 0.1 * DEG


def _map_cost(x, x0, P_inv, T, z, Rt_inv):
    e = T.T @ (z - gravity_from_attitude(*x))
    return e @ Rt_inv @ e + (x - x0) @ P_inv @ (x - x0)


def test_iterated_update_is_the_map_estimate():
    from scipy.optimize import minimize

    rng = np.random.default_rng(11)
    for _ in range(10):
        x0 = rng.uniform(-0.6, 0.6, 2)
        P = _random_spd(rng, 2, 2e-2)
        R = _random_spd(rng, 3, 1e-3)
        z = gravity_from_attitude(*(x0 + rng.normal(0, 0.3, 2)))
        f = AttitudeEKF(*x0, P0=P, gate=None, iterations=20)
        f.update_gravity(z, R)
        H0 = measurement_jacobian(*x0)
        T = H0 / np.linalg.norm(H0, axis=0)
        Rt_inv, P_inv = np.linalg.inv(T.T @ R @ T), np.linalg.inv(P)

        best = minimize(_map_cost, x0, args=(x0, P_inv, T, z, Rt_inv), method="Nelder-Mead",
                        options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 5000})
        np.testing.assert_allclose(f.x, best.x, atol=1e-6)


def test_gyro_only_drifts_as_the_noise_predicts():
    sigma, dt, steps, seeds = 0.1, 0.01, 500, 400
    rng = np.random.default_rng(5)
    err = np.empty((seeds, 2))
    Pend = np.empty((seeds, 2, 2))
    for s in range(seeds):
        f = AttitudeEKF(0.0, 0.0, P0=1e-12, gyro_noise=sigma)
        for w in rng.normal(0.0, sigma, (steps, 3)).tolist():  # zero true motion
            f.predict(w, dt)
        err[s] = f.roll, f.pitch
        Pend[s] = f.P
    t = steps * dt
    predicted = sigma**2 * t * dt  # random walk of sigma * dt steps
    var = err.var(axis=0)
    # sample variance of 400 draws: relative standard deviation sqrt(2/400) = 7%
    np.testing.assert_allclose(var, predicted, rtol=0.25)
    np.testing.assert_allclose(var, Pend[:, [0, 1], [0, 1]].mean(axis=0), rtol=0.25)
    np.testing.assert_allclose(Pend[:, [0, 1], [0, 1]].mean(axis=0), predicted, rtol=0.02)


def test_gate_rejects_outlier_and_accepts_consistent_measurement():
    r, p = 0.1, -0.2
    R = 0.02**2 * np.eye(3)
    f = AttitudeEKF(r, p, P0=(2 * DEG) ** 2)
    x0, P0 = f.x, f.P
    assert not f.update_gravity(gravity_from_attitude(r + 60 * DEG, p), R)
    assert f.nis > GATE_2DOF_99
    np.testing.assert_array_equal(f.x, x0)
    np.testing.assert_array_equal(f.P, P0)
    assert f.n_rejected == 1 and f.n_accepted == 0
    assert f.update_gravity(gravity_from_attitude(r + 1 * DEG, p - 1 * DEG), R)
    assert f.nis < GATE_2DOF_99
    assert f.roll > r and f.pitch < p
    ungated = AttitudeEKF(r, p, P0=(2 * DEG) ** 2, gate=None)
    assert ungated.update_gravity(gravity_from_attitude(r + 60 * DEG, p), R)


def test_nis_of_consistent_unit_vector_measurements_is_chi2_2dof():
    rng = np.random.default_rng(6)
    r, p, sigma = 0.3, -0.2, 0.02
    f = AttitudeEKF(r, p, P0=1e-10, gyro_noise=0.01, gate=None)
    h = gravity_from_attitude(r, p)
    nis = []
    for _ in range(3000):
        f.predict(rng.normal(0, 0.01, 3), 0.01)
        f.update_gravity(h + rng.normal(0, sigma, 3), sigma**2)
        nis.append(f.nis)
    nis = np.array(nis[100:])
    assert nis.mean() == pytest.approx(2.0, rel=0.1)
    assert np.mean(nis <= GATE_2DOF_99) == pytest.approx(0.99, abs=0.01)


def test_covariance_stays_symmetric_positive_definite_over_1e4_steps():
    rng = np.random.default_rng(7)
    f = AttitudeEKF(0.2, -0.1, gyro_noise=0.1)
    truth = np.array([0.2, -0.1])
    for k in range(10_000):
        w, dt = rng.normal(0, 1.0, 3), rng.uniform(1e-3, 0.05)
        f.predict(w, dt)
        truth = np.array(transition(*truth, w, dt))
        if k % 500 == 0:
            truth = np.array([f.roll, f.pitch])  # keep the truth near the estimate (no gimbal lock)
        R = _random_spd(rng, 3, 10 ** rng.uniform(-6, -2))
        z = gravity_from_attitude(*(truth + rng.normal(0, 0.05, 2))) if k % 7 else rng.normal(size=3)
        f.update_gravity(z, R)
        P = f.P
        assert P[0, 1] == P[1, 0] and np.all(np.isfinite(P))
        assert np.linalg.eigvalsh(P).min() > 0.0, (k, P)
    assert f.n_accepted > 1000 and f.n_rejected > 100


def test_pitch_past_90_deg_is_mapped_to_the_equivalent_attitude():
    P0 = np.array([[1e-3, 2e-4], [2e-4, 1e-3]])
    w = [0.0, 2 * DEG / 0.01, 0.0]
    f = AttitudeEKF(0.0, 89 * DEG, P0=P0, gyro_noise=0.0)
    f.predict(w, 0.01)  # pitch 89 -> 91 deg: the same gravity as roll 180, pitch 89
    assert f.pitch == pytest.approx(89 * DEG) and abs(f.roll) == pytest.approx(math.pi)
    np.testing.assert_allclose(gravity_from_attitude(f.roll, f.pitch), gravity_from_attitude(0.0, 91 * DEG),
                               atol=1e-12)
    F = transition_jacobian(0.0, 89 * DEG, w, 0.01)
    flip = np.diag([1.0, -1.0])  # d(r + pi, pi - p)/d(r, p)
    np.testing.assert_allclose(f.P, flip @ F @ P0 @ F.T @ flip, rtol=1e-12)


# --- baselines ---------------------------------------------------------------------------------


def test_gyro_integrator_single_axis_rates_are_exact():
    roll, pitch = integrate_gyro(np.tile([0.5, 0.0, 0.0], (200, 1)), 0.01)
    assert roll[-1] == pytest.approx(1.0, abs=1e-12) and pitch[-1] == 0.0
    roll, pitch = integrate_gyro(np.tile([0.0, -0.3, 0.0], (100, 1)), 0.01)
    assert pitch[-1] == pytest.approx(-0.3, abs=1e-12) and roll[-1] == 0.0


def test_gyro_integrator_matches_analytic_constant_rate_rotation():
    r0, p0, w, dt, n = 0.2, -0.3, np.array([0.3, -0.4, 0.5]), 1e-4, 10_000
    f = GyroIntegrator(r0, p0)
    for _ in range(n):
        f.predict(w, dt)
    # R(t) = R0 exp(t [w]x) for a constant body rate
    Rt = euler_to_matrix(r0, p0, 0.0) @ Rotation.from_rotvec(w * n * dt).as_matrix()
    down = Rt.T @ [0.0, 0.0, -1.0]
    np.testing.assert_allclose(gravity_from_attitude(f.roll, f.pitch), down, atol=1e-4)
    assert not f.update_gravity(down, 1e-4) and not f.update_accel(-9.81 * down)


def test_accel_to_gravity_gives_the_down_vector_at_rest():
    rng = np.random.default_rng(8)
    for r, p, y in rng.uniform(-0.6, 0.6, (20, 3)):
        f = euler_to_matrix(r, p, 3 * y).T @ G  # specific force R^T (0 - g_world)
        np.testing.assert_allclose(accel_to_gravity(f), gravity_from_attitude(r, p), atol=1e-12)
    np.testing.assert_allclose(accel_to_gravity([0.0, 0.0, 9.81]), [0.0, 0.0, -1.0])
    np.testing.assert_allclose(accel_gravity_cov(0.1, 0.0), (0.1 / 9.81) ** 2 * np.eye(3))


def test_gyro_acc_ekf_tracks_a_static_tilt_with_noisy_imu():
    rng = np.random.default_rng(9)
    r, p, n = 15 * DEG, -25 * DEG, 2000
    f_true = euler_to_matrix(r, p, 1.0).T @ G
    gyr = rng.normal(0, 0.1, (n, 3))
    acc = f_true + rng.normal(0, 0.1, (n, 3))
    roll, pitch, accepted = run_gyro_acc(gyr, acc, 0.01)
    assert accepted.mean() > 0.95
    assert np.abs(roll[-500:] - r).max() < 1.5 * DEG and np.abs(pitch[-500:] - p).max() < 1.5 * DEG
    roll_g, pitch_g = integrate_gyro(gyr, 0.01)
    assert np.abs(roll_g[-500:] - r).mean() > 5 * np.abs(roll[-500:] - r).mean()
    f = GyroAccEKF()
    f.predict(gyr[0], 0.01)
    assert f.update_accel(euler_to_matrix(0.0, 0.0, 0.0).T @ G)


# --- ahrs reference filters --------------------------------------------------------------------


def test_quaternion_conversion_matches_our_euler_convention():
    rng = np.random.default_rng(10)
    for r, p in rng.uniform(-1.2, 1.2, (20, 2)):
        q = quaternion_from_roll_pitch(r, p)
        np.testing.assert_allclose(Rotation.from_quat(q, scalar_first=True).as_matrix(), euler_to_matrix(r, p, 0.0),
                                   atol=1e-12)
        yaw = Rotation.from_euler("z", rng.uniform(-3, 3)).as_quat(scalar_first=True)  # world yaw: no effect
        qy = Rotation.from_quat(yaw, scalar_first=True) * Rotation.from_quat(q, scalar_first=True)
        np.testing.assert_allclose(roll_pitch_from_quaternion(qy.as_quat(scalar_first=True)), (r, p), atol=1e-12)


@pytest.mark.parametrize("name", ["madgwick", "mahony"])
def test_reference_filters_converge_to_a_static_tilt_with_our_signs(name):
    pytest.importorskip("ahrs")
    from navzoo.estimators.attitude import reference

    run = getattr(reference, f"{name}_roll_pitch")
    r, p, n = 20 * DEG, -10 * DEG, 1500
    acc = np.tile(euler_to_matrix(r, p, 0.5).T @ G, (n, 1))
    roll, pitch = run(np.zeros((n, 3)), acc, 0.01)  # starts level
    assert roll.shape == pitch.shape == (n,)
    assert abs(roll[-1] - r) < 0.1 * DEG and abs(pitch[-1] - p) < 0.1 * DEG
    roll, pitch = run(np.zeros((n, 3)), acc, 0.01, roll0=None, pitch0=None)  # ahrs' acc2q start
    assert roll[0] == pytest.approx(r, abs=1e-9) and pitch[0] == pytest.approx(p, abs=1e-9)
    with pytest.raises(ValueError, match="dt"):
        run(np.zeros((n, 3)), acc, 0.0)


# --- invalid input -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda f: f.predict([np.nan, 0.0, 0.0], 0.01), "gyro"),
        (lambda f: f.predict([0.0, 0.0], 0.01), "gyro"),
        (lambda f: f.predict([0.0, 0.0, 0.0], 0.0), "dt"),
        (lambda f: f.predict([0.0, 0.0, 0.0], -0.01), "dt"),
        (lambda f: f.predict([0.0, 0.0, 0.0], np.nan), "dt"),
        (lambda f: f.update_gravity([0.0, 0.0, -1.0], np.diag([1.0, -1.0, 1.0])), "positive definite"),
        (lambda f: f.update_gravity([0.0, 0.0, -1.0], np.eye(2)), "3x3"),
        (lambda f: f.update_gravity([0.0, 0.0, -1.0], [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "symmetric"),
        (lambda f: f.update_gravity([0.0, 0.0, -1.0], np.full((3, 3), np.nan)), "finite"),
        (lambda f: f.update_gravity([0.0, 0.0, -1.0], -1e-4), "variance"),
        (lambda f: f.update_gravity([0.0, 0.0, 0.0], 1e-4), "zero"),
        (lambda f: f.update_gravity([0.0, np.inf, -1.0], 1e-4), "gravity"),
        (lambda f: f.update_accel([0.0, 0.0, 0.0]), "specific force"),
        (lambda f: f.reset(0.0, 0.0, P0=[[1.0, 2.0], [2.0, 1.0]]), "P0"),
        (lambda f: f.reset(np.nan, 0.0), "roll0"),
    ],
)
def test_invalid_inputs_raise_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call(GyroAccEKF())


def test_invalid_constructor_arguments_raise_value_error():
    with pytest.raises(ValueError, match="gyro_noise"):
        AttitudeEKF(gyro_noise=-0.1)
    with pytest.raises(ValueError, match="gate"):
        AttitudeEKF(gate=0.0)
    with pytest.raises(ValueError, match="dt"):
        GyroIntegrator().predict([0.0, 0.0, 0.0], 0.0)
    with pytest.raises(ValueError, match="specific force"):
        accel_to_gravity([np.nan, 0.0, 9.81])
    with pytest.raises(ValueError, match="acc"):
        run_gyro_acc(np.zeros((5, 3)), np.zeros((4, 3)), 0.01)
