"""AttitudeFusion against an AttitudeEKF driven by hand with the documented R of every gravity source.

``AttitudeFusion`` is the method of docs/papers/attitude.md assembled from its parts; each test
rebuilds the same steps from the parts (``AttitudeEKF``, ``accel_gravity_cov``, ``predict``,
``DGSphere``) following the module docstring, and asks for the same floats: the timing (predict
with the *previous* gyro sample, then fuse), the accelerometer's R, the CNN's ``cov_scale * S +
1e-6 I`` and its covariance rejection, the regression head's residual variance, DGSphere's R,
and the ``counts`` bookkeeping.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from navzoo.core.rotations import euler_to_matrix, gravity_from_attitude
from navzoo.estimators.attitude.dgsphere import DGSphere
from navzoo.estimators.attitude.ekf import AttitudeEKF, accel_gravity_cov
from navzoo.estimators.attitude.fusion import R_FLOOR, SOURCES, AttitudeFusion
from navzoo.estimators.attitude.gravity_net import GravityNet, predict, rejection_score_cov

from .test_dgsphere import GROUND, PENTAGON, scan, wall

DT = 0.01


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/estimators/conftest.py
G = np.array([0.0, 0.0, 9.81])


def imu_stream(n, roll, pitch, seed=0, accel_noise=0.3):
    rng = np.random.default_rng(seed)
    f = euler_to_matrix(roll, pitch, 0.4).T @ G
    return rng.normal(0.0, 0.2, (n, 3)), f + rng.normal(0.0, accel_noise, (n, 3))


def by_hand(roll0=0.0, pitch0=0.0, init_std_deg=2.0, gyro_noise=0.1, iterations=2):
    return AttitudeEKF(roll0, pitch0, P0=math.radians(init_std_deg) ** 2, gyro_noise=gyro_noise,
                       iterations=iterations)


def test_sources_and_defaults():
    assert SOURCES == ("acc", "cnn", "dgsphere")
    assert R_FLOOR == 1e-6
    f = AttitudeFusion()
    assert f.sources == () and f.counts == {} and f.dgsphere is None
    assert f.ekf.iterations == 2 and f.ekf.gyro_noise == 0.1
    assert f.cov_scale == 1.0 and f.reject_threshold is None
    assert f.residual_var == pytest.approx(math.radians(3.0) ** 2, rel=1e-15)
    np.testing.assert_array_equal(f.R_acc, accel_gravity_cov(0.1, 0.5))
    assert f.R_dgs == pytest.approx(math.radians(1.0) ** 2, rel=1e-15)
    assert (f.roll, f.pitch) == (0.0, 0.0)
    assert f.variance == pytest.approx((math.radians(2.0) ** 2,) * 2, rel=1e-15)
    g = AttitudeFusion(("acc", "dgsphere"), roll0=0.1, pitch0=-0.2, init_std_deg=5.0, gyro_noise=0.03,
                       iterations=3, accel_noise=0.2, dyn_accel=0.7, dgsphere_sigma_deg=2.5)
    assert g.sources == ("acc", "dgsphere") and g.counts == {"acc": [0, 0], "dgsphere": [0, 0]}
    assert isinstance(g.dgsphere, DGSphere)
    assert g.ekf.iterations == 3 and g.ekf.gyro_noise == 0.03
    assert (g.roll, g.pitch) == (0.1, -0.2)
    assert g.variance == pytest.approx((math.radians(5.0) ** 2,) * 2, rel=1e-15)
    np.testing.assert_array_equal(g.R_acc, accel_gravity_cov(0.2, 0.7))
    assert g.R_dgs == pytest.approx(math.radians(2.5) ** 2, rel=1e-15)
    assert AttitudeFusion(acc_sigma_deg=4.0).R_acc == pytest.approx(math.radians(4.0) ** 2, rel=1e-15)


def test_cnn_extra_sets_scale_threshold_and_residual_variance():
    net = GravityNet(image_size=16, head="mle", width=1, hidden=4)
    f = AttitudeFusion(("cnn",), cnn=net, cnn_extra={"cov_scale": 2.5, "reject_threshold": 1e-3,
                                                     "residual_var": 4e-4})
    assert f.cnn is net and f.cnn_head == "mle"
    assert f.cov_scale == 2.5 and f.residual_var == 4e-4
    assert f.reject_threshold == pytest.approx(1.2e-3, rel=1e-15)  # flight factor 1.2 by default
    f = AttitudeFusion(("cnn",), cnn=net, cnn_extra={"reject_threshold": 1e-3}, flight_reject_factor=3.0)
    assert f.reject_threshold == pytest.approx(3e-3, rel=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"gravity_sources": ("acc", "magnetometer")}, r"gravity_sources=\['magnetometer'\] are not among "
                                                        r"\('acc', 'cnn', 'dgsphere'\)"),
        ({"gravity_sources": ("cnn",)}, "^gravity_sources includes 'cnn' but no cnn model was given$"),
        ({"dgsphere_sigma_deg": 0.0}, "^dgsphere_sigma_deg=0.0 and flight_reject_factor=1.2 must be positive$"),
        ({"flight_reject_factor": -1.0}, "^dgsphere_sigma_deg=1.0 and flight_reject_factor=-1.0 must be positive$"),
        ({"acc_sigma_deg": 0.0}, "^acc_sigma_deg=0.0 must be positive$"),
    ],
)
def test_bad_arguments_raise_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AttitudeFusion(**kwargs)


def test_positive_limits_are_accepted():
    AttitudeFusion(dgsphere_sigma_deg=1e-9, flight_reject_factor=1e-9, acc_sigma_deg=1e-9)


def test_gyro_only_is_the_ekf_predict_with_the_previous_sample():
    gyr, acc = imu_stream(60, 0.2, -0.1)
    f = AttitudeFusion((), roll0=0.05, pitch0=0.02, gyro_noise=0.05)
    ekf = by_hand(0.05, 0.02, gyro_noise=0.05)
    prev = None
    for w, a in zip(gyr, acc):
        out = f.step(w, DT, accel=a)
        if prev is not None:
            ekf.predict(prev, DT)
        prev = w
        assert out == (ekf.roll, ekf.pitch) == (f.roll, f.pitch)
    np.testing.assert_array_equal(f.ekf.P, ekf.P)
    assert f.counts == {}


@pytest.mark.parametrize("acc_sigma_deg", [None, 3.0])
def test_accelerometer_updates_use_minus_f_and_the_documented_R(acc_sigma_deg):
    gyr, acc = imu_stream(80, 0.3, -0.2, seed=1)
    acc[10] = 0.0  # free fall: no update, not offered
    acc[[30, 50, 70]] = [9.81, 0.0, 0.0]  # outliers (90 deg off): the gate rejects them
    f = AttitudeFusion(("acc",), init_std_deg=10.0, acc_sigma_deg=acc_sigma_deg, accel_noise=0.2, dyn_accel=0.4)
    R = accel_gravity_cov(0.2, 0.4) if acc_sigma_deg is None else math.radians(acc_sigma_deg) ** 2
    ekf = by_hand(init_std_deg=10.0)
    prev, accepted = None, 0
    for k, (w, a) in enumerate(zip(gyr, acc)):
        f.step(w, DT, accel=a)
        if prev is not None:
            ekf.predict(prev, DT)
        prev = w
        if k != 10:
            accepted += ekf.update_gravity(-a, R)
        assert (f.roll, f.pitch) == (ekf.roll, ekf.pitch), k
    np.testing.assert_array_equal(f.ekf.P, ekf.P)
    assert f.counts == {"acc": [accepted, 79]}
    assert accepted == 76  # the outliers are rejected by the gate: the count follows the EKF's answer
    assert abs(f.roll - 0.3) < math.radians(3) and abs(f.pitch + 0.2) < math.radians(3)


def test_measurements_of_sources_not_chosen_are_ignored():
    gyr, acc = imu_stream(5, 0.3, -0.2)
    f = AttitudeFusion(("dgsphere",))
    g = AttitudeFusion(())
    for w, a in zip(gyr, acc):
        assert f.step(w, DT, accel=a, image=np.zeros((16, 16, 3), np.uint8)) == g.step(w, DT)
    assert f.counts == {"dgsphere": [0, 0]}


@pytest.fixture(scope="module")
def nets():
    torch.manual_seed(0)
    mle = GravityNet(image_size=16, head="mle", width=2, hidden=8).eval()
    reg = GravityNet(image_size=16, head="regression", width=2, hidden=8).eval()
    rng = np.random.default_rng(0)
    images = rng.integers(0, 256, (6, 16, 16, 3), dtype=np.uint8)
    return mle, reg, images


def test_cnn_mle_update_uses_the_scaled_covariance_plus_the_floor(nets):
    mle, _, images = nets
    g, cov = (np.concatenate(a) for a in zip(*(predict(mle, image[None]) for image in images)))
    f = AttitudeFusion(("cnn",), cnn=mle, cnn_extra={"cov_scale": 0.01}, init_std_deg=5.0)
    ekf = by_hand(init_std_deg=5.0)
    w = np.array([0.01, -0.02, 0.03])
    for k, image in enumerate(images):
        f.step(w, DT, image=image)
        if k:
            ekf.predict(w, DT)
        ekf.update_gravity(g[k], 0.01 * cov[k] + R_FLOOR * np.eye(3))
        assert (f.roll, f.pitch) == (ekf.roll, ekf.pitch)
        assert f.ekf.nis == ekf.nis
    np.testing.assert_array_equal(f.ekf.P, ekf.P)
    assert f.counts["cnn"] == [ekf.n_accepted, len(images)]


def test_cnn_predictions_above_the_flight_threshold_are_dropped(nets):
    mle, _, images = nets
    _, cov = predict(mle, images)
    score = rejection_score_cov(cov)
    cut = float(np.median(score))  # half above, half below
    f = AttitudeFusion(("cnn",), cnn=mle, cnn_extra={"cov_scale": 1.0, "reject_threshold": cut / 1.2},
                       init_std_deg=5.0)
    offered = 0
    for image, s in zip(images, score):
        before = f.ekf.n_accepted + f.ekf.n_rejected
        f.step(np.zeros(3), DT, image=image)
        reached_ekf = f.ekf.n_accepted + f.ekf.n_rejected - before
        assert reached_ekf == (s <= cut * (1 + 1e-12))
        offered += 1
        assert f.counts["cnn"][1] == offered and f.counts["cnn"][0] == f.ekf.n_accepted
    assert 0 < f.ekf.n_accepted + f.ekf.n_rejected < len(images)
    # exactly at the threshold a prediction is kept (rejected only when the score exceeds it)
    k = int(np.argmax(score))
    at = AttitudeFusion(("cnn",), cnn=mle, cnn_extra={"reject_threshold": float(score[k])}, flight_reject_factor=1.0)
    at.step(np.zeros(3), DT, image=images[k])
    assert at.ekf.n_accepted + at.ekf.n_rejected == 1


def test_cnn_regression_update_uses_the_residual_variance(nets):
    _, reg, images = nets
    g = np.concatenate([predict(reg, image[None])[0] for image in images])  # one image per call, as step
    assert predict(reg, images)[1] is None
    for extra, var in (({}, math.radians(3.0) ** 2), ({"residual_var": 2e-3}, 2e-3)):
        f = AttitudeFusion(("cnn",), cnn=reg, cnn_extra={**extra, "reject_threshold": 1e-30}, init_std_deg=5.0)
        ekf = by_hand(init_std_deg=5.0)
        for k, image in enumerate(images):
            f.step(np.zeros(3), DT, image=image)
            if k:
                ekf.predict(np.zeros(3), DT)
            ekf.update_gravity(g[k], var)
            assert (f.roll, f.pitch) == (ekf.roll, ekf.pitch)
        np.testing.assert_array_equal(f.ekf.P, ekf.P)
        assert f.counts["cnn"] == [ekf.n_accepted, len(images)] and ekf.n_accepted > 0


@pytest.fixture(scope="module")
def room_scan():
    roll, pitch = 0.08, -0.05
    return roll, pitch, scan(PENTAGON, math.degrees(roll), math.degrees(pitch), 20.0, n_az=400)


def test_dgsphere_update_uses_the_current_estimate_as_prior_and_its_R(room_scan):
    roll, pitch, pts = room_scan
    cloud = np.vstack([np.zeros((50, 3)), pts])  # zero rows are "no return" and are dropped
    f = AttitudeFusion(("dgsphere",), roll0=0.0, pitch0=0.0, init_std_deg=8.0, dgsphere_sigma_deg=0.7)
    f.step(np.zeros(3), DT, points=cloud)
    res = DGSphere().estimate(pts, gravity_from_attitude(0.0, 0.0))
    assert res.status == "ok"
    ekf = by_hand(init_std_deg=8.0)
    assert ekf.update_gravity(res.gravity, math.radians(0.7) ** 2)
    assert (f.roll, f.pitch) == pytest.approx((ekf.roll, ekf.pitch), abs=1e-12)
    np.testing.assert_allclose(f.ekf.P, ekf.P, rtol=1e-9)
    assert f.counts["dgsphere"] == [1, 1]
    np.testing.assert_allclose(f.dgsphere.last, res.gravity, atol=1e-12)
    assert abs(f.roll - roll) < math.radians(1.5) and abs(f.pitch - pitch) < math.radians(1.5)


def test_dgsphere_needs_ten_returns_and_two_walls(room_scan):
    _, _, pts = room_scan
    f = AttitudeFusion(("dgsphere",))
    few = np.vstack([np.zeros((40, 3)), pts[:9]])  # 9 returns: skipped without running DGSphere
    f.step(np.zeros(3), DT, points=few)
    assert f.counts["dgsphere"] == [0, 0] and f.dgsphere.last is None
    # one wall (one cluster): DGSphere only re-states the prior, which is not fused
    one = scan([GROUND, wall(30.0, 8.0)], 0.0, 0.0, 0.0, n_az=400)
    res = DGSphere().estimate(one, gravity_from_attitude(0.0, 0.0))
    assert res.status == "one_cluster"
    f.step(np.zeros(3), DT, points=one)
    assert f.counts["dgsphere"] == [0, 0] and f.ekf.n_accepted + f.ekf.n_rejected == 0


def test_dgsphere_uses_returns_close_to_the_sensor(room_scan):
    # the room shrunk 16x: every wall return lies within 1 m of the sensor, and only zero rows are "no return"
    roll, pitch, pts = room_scan
    small = pts / 16.0
    small = small[np.linalg.norm(small, axis=1) < 0.99]
    res = DGSphere().estimate(small, gravity_from_attitude(0.0, 0.0))
    assert res.status == "ok"
    f = AttitudeFusion(("dgsphere",), init_std_deg=8.0)
    f.step(np.zeros(3), DT, points=small)
    assert f.counts["dgsphere"] == [1, 1]
    ekf = by_hand(init_std_deg=8.0)
    ekf.update_gravity(res.gravity, math.radians(1.0) ** 2)
    assert (f.roll, f.pitch) == pytest.approx((ekf.roll, ekf.pitch), abs=1e-12)
