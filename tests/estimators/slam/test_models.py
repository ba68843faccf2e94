"""The range-bearing sensor and odometry models of PHD-SLAM (``navzoo.estimators.slam.models``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.estimators.slam.models import OdometryModel, RangeBearingSensor

POSE = np.array([1.0, -2.0, 0.5])


def _at(pose, ranges, bearings):
    """Landmarks at the given ranges and bearings (relative to the heading) from ``pose``."""
    ranges, bearings = np.asarray(ranges, float), np.asarray(bearings, float)
    a = pose[2] + bearings
    return np.column_stack([pose[0] + ranges * np.cos(a), pose[1] + ranges * np.sin(a)])


def test_defaults_are_the_issue_values():
    s = RangeBearingSensor()
    assert (s.max_range, s.fov, s.sigma_r, s.p_d) == (30.0, math.pi, 0.3, 0.95)
    assert s.sigma_b == pytest.approx(math.radians(1.0))
    o = OdometryModel()
    assert o.sigma_v == 0.1 and o.sigma_w == pytest.approx(math.radians(2.0))


def test_p_detect_is_p_d_inside_fov_and_range_and_zero_outside():
    s = RangeBearingSensor()
    deg = math.radians
    lms = _at(POSE, [10, 10, 10, 29.9, 30.1, 5.0], [deg(89), deg(91), deg(-89), 0.0, 0.0, math.pi])
    np.testing.assert_allclose(s.p_detect(POSE, lms), [0.95, 0.0, 0.95, 0.95, 0.0, 0.0])
    # batched over poses: (P, L)
    assert s.p_detect(np.stack([POSE, POSE]), np.stack([lms, lms])).shape == (2, 6)


def test_buffer_band_is_the_open_closed_interval_around_the_range_limit():
    s = RangeBearingSensor(range_buffer=1.0)
    lms = _at(POSE, [28.5, 29.01, 29.5, 30.0, 30.5, 30.99, 31.5, 30.0], [0, 0, 0, 0, 0, 0, 0, math.pi])
    np.testing.assert_array_equal(s.in_buffer_band(POSE, lms), [False, True, True, True, True, True, False, False])
    assert not RangeBearingSensor(range_buffer=0.0).in_buffer_band(POSE, lms).any()


def test_clutter_intensity_and_noise_square_root():
    s = RangeBearingSensor(clutter_rate=10.0, max_range=20.0, fov=math.radians(90))
    assert s.clutter_intensity == pytest.approx(10.0 / (20.0 * math.pi / 2))
    np.testing.assert_array_equal(RangeBearingSensor(sigma_r=0.5, sigma_b=0.02).S_R, np.diag([0.5, 0.02]))
    assert RangeBearingSensor(clutter_rate=0.0).clutter_intensity == 0.0


def test_clutter_count_is_poisson_with_the_rate_and_uniform_over_the_view():
    s = RangeBearingSensor(clutter_rate=5.0)
    rng = np.random.default_rng(1)
    scans = [s.measure(POSE, np.zeros((0, 2)), rng) for _ in range(2000)]
    counts = np.array([len(z) for z in scans])
    assert abs(counts.mean() - 5.0) < 4 * math.sqrt(5.0 / 2000)
    assert abs(counts.var() - 5.0) < 0.6  # Poisson: variance = mean
    allz = np.concatenate(scans)
    assert allz[:, 0].min() >= 0.0 and allz[:, 0].max() <= 30.0
    assert np.abs(allz[:, 1]).max() <= math.pi / 2
    assert abs(allz[:, 0].mean() - 15.0) < 0.3 and abs(allz[:, 1].mean()) < 0.03


def test_detections_are_the_landmarks_in_view_with_noise():
    s = RangeBearingSensor(p_d=1.0, clutter_rate=0.0, sigma_r=1e-6, sigma_b=1e-6)
    lms = _at(POSE, [5.0, 12.0, 25.0, 35.0, 8.0], [0.3, -1.2, 1.5, 0.0, 2.5])  # 35 m and 2.5 rad are out
    z = s.measure(POSE, lms, np.random.default_rng(0))
    order = np.argsort(z[:, 0])
    np.testing.assert_allclose(z[order], [[5.0, 0.3], [12.0, -1.2], [25.0, 1.5]], atol=1e-4)
    noisy = RangeBearingSensor(p_d=1.0, clutter_rate=0.0)
    rng = np.random.default_rng(2)
    err = np.concatenate([noisy.measure(POSE, lms[:1], rng) for _ in range(3000)]) - [5.0, 0.3]
    np.testing.assert_allclose(err.std(axis=0), [0.3, math.radians(1.0)], rtol=0.06)


def test_detection_rate_is_p_d():
    s = RangeBearingSensor(p_d=0.8, clutter_rate=0.0)
    lms = _at(POSE, np.linspace(3, 25, 10), np.linspace(-1.2, 1.2, 10))
    rng = np.random.default_rng(3)
    rate = np.mean([len(s.measure(POSE, lms, rng)) for _ in range(500)]) / 10
    assert abs(rate - 0.8) < 0.03


def test_measure_is_reproducible_from_the_seed():
    s = RangeBearingSensor()
    lms = _at(POSE, [5.0, 10.0, 20.0], [0.1, -0.5, 1.0])
    a = s.measure(POSE, lms, np.random.default_rng(7))
    b = s.measure(POSE, lms, np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)
    assert a.shape[1] == 2 and (a[:, 0] >= 0).all()


@pytest.mark.parametrize("key, value", [("p_d", 1.5), ("fov", 0.0), ("fov", 7.0), ("sigma_r", -1.0),
                                        ("sigma_b", 0.0), ("clutter_rate", float("nan")), ("max_range", -3.0),
                                        ("range_buffer", -0.1), ("p_d", "high")])
def test_invalid_sensor_values_raise_naming_the_field(key, value):
    with pytest.raises(ValueError, match=key):
        RangeBearingSensor(**{key: value})


def test_bad_pose_or_landmarks_raise():
    s = RangeBearingSensor()
    with pytest.raises(ValueError, match="pose"):
        s.p_detect([0.0, 0.0], np.zeros((1, 2)))
    with pytest.raises(ValueError, match="landmarks"):
        s.measure(POSE, np.array([[np.nan, 1.0]]), np.random.default_rng(0))


def test_odometry_noise_square_root_and_samples():
    o = OdometryModel(sigma_v=0.2, sigma_w=0.05)
    np.testing.assert_array_equal(o.noise_sqrt, np.diag([0.2, 0.05]))
    v, w = o.sample(1.0, -0.3, np.random.default_rng(0), n=20000)
    assert v.shape == w.shape == (20000,)
    np.testing.assert_allclose([v.mean(), w.mean()], [1.0, -0.3], atol=0.01)
    np.testing.assert_allclose([v.std(), w.std()], [0.2, 0.05], rtol=0.03)
    v1, w1 = o.sample(np.ones(4), 0.0, np.random.default_rng(1))
    assert v1.shape == w1.shape == (4,)
    exact = OdometryModel(sigma_v=0.0, sigma_w=0.0).sample(0.7, 0.1, np.random.default_rng(0), n=3)
    np.testing.assert_array_equal(exact[0], 0.7)


@pytest.mark.parametrize("key", ["sigma_v", "sigma_w"])
def test_invalid_odometry_values_raise_naming_the_field(key):
    with pytest.raises(ValueError, match=key):
        OdometryModel(**{key: -0.1})
    with pytest.raises(ValueError, match=key):
        OdometryModel(**{key: float("inf")})


def test_measure_visible_is_measure_with_the_callers_visibility():
    sensor = RangeBearingSensor(clutter_rate=3.0)
    rng = np.random.default_rng(7)
    landmarks = rng.uniform(-40.0, 40.0, (50, 2))
    pose = np.array([1.0, -2.0, 0.5])
    in_view = sensor.in_view(pose, landmarks)
    for seed in range(5):
        a = sensor.measure(pose, landmarks, np.random.default_rng(seed))
        b, detected = sensor.measure_visible(pose, landmarks, in_view, np.random.default_rng(seed))
        np.testing.assert_array_equal(a, b)
        assert not (detected & ~in_view).any()
    hidden = np.zeros(50, dtype=bool)
    scan, detected = sensor.measure_visible(pose, landmarks, hidden, np.random.default_rng(0))
    draws = np.random.default_rng(0)
    draws.random(50)  # the detection draws come first, then the clutter count
    assert not detected.any() and len(scan) == int(draws.poisson(3.0))
    with pytest.raises(ValueError, match="visible must have shape \\(50,\\)"):
        sensor.measure_visible(pose, landmarks, hidden[:3], np.random.default_rng(0))
