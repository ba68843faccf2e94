"""Track life cycle by hand: confirmation, coasting, death, birth order, ids, the gate, radius smoothing, frames."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from navzoo.estimators.tracking import LaserObstacleTracker, MultiObstacleTracker, TrackSet, to_world


def exact(message):
    return "^" + re.escape(message) + "$"


def test_confirmation_after_confirm_hits_updates_and_coasting_until_max_misses():
    t = MultiObstacleTracker(0.1, confirm_hits=3, max_misses=2)
    assert len(t.update([[1.0, 0.0]]).ids) == 0  # born: 1 hit
    assert len(t.update([[1.0, 0.0]]).ids) == 0  # 2 hits
    out = t.update([[1.0, 0.0]])
    assert out.ids.tolist() == [0]  # 3 hits: confirmed
    assert t.hits.tolist() == [3] and t.misses.tolist() == [0]
    for misses in (1, 2):  # coasting: still reported
        assert t.update(np.zeros((0, 2))).ids.tolist() == [0]
        assert t.misses.tolist() == [misses]
    assert len(t.update(np.zeros((0, 2))).ids) == 0 and len(t.x) == 0  # a third miss: dead
    t = MultiObstacleTracker(0.1, confirm_hits=1, max_misses=0)
    assert t.update([[0.0, 2.0]]).ids.tolist() == [0]  # confirmed at birth
    assert len(t.update(np.zeros((0, 2))).ids) == 0 and len(t.x) == 0  # no miss allowed


def test_births_take_increasing_ids_in_detection_order_and_start_still():
    t = MultiObstacleTracker(0.1, confirm_hits=1)
    out = t.update([[3.0, 0.0], [0.0, 3.0]])
    assert out.ids.tolist() == [0, 1]
    np.testing.assert_array_equal(out.positions, [[3.0, 0.0], [0.0, 3.0]])
    np.testing.assert_array_equal(out.velocities, np.zeros((2, 2)))
    np.testing.assert_array_equal(t.P[0], t.P0)
    out = t.update([[3.0, 0.0], [-3.0, 0.0], [0.0, 3.0]])  # one new detection among the old ones
    assert out.ids.tolist() == [0, 1, 2]
    np.testing.assert_allclose(out.positions[2], [-3.0, 0.0])
    t.reset()
    assert len(t.x) == 0 and t.update([[1.0, 1.0]]).ids.tolist() == [0]  # reset restarts the ids


def test_gate_is_inclusive_and_farther_detections_start_new_tracks():
    for gate, same in ((0.5, True), (0.4999, False)):
        t = MultiObstacleTracker(0.1, gate=gate, confirm_hits=1)
        t.update([[0.0, 0.0]])
        out = t.update([[0.3, 0.4]])  # 0.5 m from the predicted (still) position
        assert (out.ids.tolist() == [0]) is same
        assert len(t.x) == (1 if same else 2)


def test_radius_is_smoothed_0_7_old_0_3_new():
    t = MultiObstacleTracker(0.1, confirm_hits=1)
    t.update([[1.0, 1.0]], radii=[0.2])
    t.update([[1.0, 1.0]], radii=[0.4])
    np.testing.assert_allclose(t.radius, [0.7 * 0.2 + 0.3 * 0.4], rtol=1e-15)
    t.update([[1.0, 1.0]])  # no radii: 0
    np.testing.assert_allclose(t.confirmed().radii, [0.7 * (0.7 * 0.2 + 0.3 * 0.4)], rtol=1e-15)


def test_process_and_measurement_noise_and_initial_covariance():
    dt, a, m, v0 = 0.2, 1.5, 0.04, 0.8
    t = MultiObstacleTracker(dt, accel_std=a, meas_std=m, init_speed_std=v0)
    eye = np.eye(2)
    np.testing.assert_allclose(t.F, np.block([[eye, dt * eye], [0 * eye, eye]]), rtol=0)
    G = np.array([[dt**2 / 2, 0], [0, dt**2 / 2], [dt, 0], [0, dt]])
    np.testing.assert_allclose(t.Q, a**2 * G @ G.T, rtol=1e-14)
    np.testing.assert_allclose(t.R, m**2 * eye, rtol=1e-15)
    np.testing.assert_allclose(t.P0, np.diag([m**2, m**2, v0**2, v0**2]), rtol=1e-15)
    assert (t.dt, t.gate, t.confirm_hits, t.max_misses) == (dt, 0.6, 2, 3)
    still = MultiObstacleTracker(dt, accel_std=0.0)
    np.testing.assert_array_equal(still.Q, np.zeros((4, 4)))


@pytest.mark.parametrize(
    "kwargs",
    [{"dt": 0.0}, {"dt": -0.1}, {"gate": 0.0}, {"meas_std": 0.0}, {"accel_std": -0.1}],
)
def test_bad_noise_parameters_raise_naming_them(kwargs):
    p = {"dt": 0.1, "gate": 0.6, "meas_std": 0.05, "accel_std": 2.0, **kwargs}
    message = (f"dt={p['dt']}, gate={p['gate']}, meas_std={p['meas_std']} must be > 0 and "
               f"accel_std={p['accel_std']} >= 0")
    with pytest.raises(ValueError, match=exact(message)):
        MultiObstacleTracker(p.pop("dt"), **p)


@pytest.mark.parametrize(("kwargs", "message"),
                         [({"confirm_hits": 0}, "confirm_hits=0 must be >= 1 and max_misses=3 >= 0"),
                          ({"max_misses": -1}, "confirm_hits=2 must be >= 1 and max_misses=-1 >= 0")])
def test_bad_life_cycle_parameters_raise_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=exact(message)):
        MultiObstacleTracker(0.1, **kwargs)


def test_detections_with_inf_raise_and_empty_tracker_reports_nothing():
    t = MultiObstacleTracker(0.1)
    with pytest.raises(ValueError, match=exact("detections contain NaN or inf")):
        t.update([[np.inf, 0.0]])
    out = t.update(np.zeros((0, 2)))
    assert isinstance(out, TrackSet) and out.positions.shape == (0, 2) and out.velocities.shape == (0, 2)
    assert out.ids.shape == (0,) and out.radii.shape == (0,)


def test_to_world_rotates_then_translates():
    pts = np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]])
    out = to_world(pts, (3.0, -1.0, math.pi / 2))
    np.testing.assert_allclose(out, [[3.0, 0.0], [1.0, -1.0], [2.0, 0.0]], atol=1e-15)
    c, s = math.cos(0.3), math.sin(0.3)
    np.testing.assert_allclose(to_world([[2.0, -1.0]], (0.5, 0.25, 0.3)),
                               [[0.5 + 2 * c + s, 0.25 + 2 * s - c]], atol=1e-15)


def test_laser_tracker_passes_its_keywords_on():
    angles = np.arange(90) * 2 * np.pi / 90
    lt = LaserObstacleTracker(angles, 4.0, 0.05, max_extent=0.5, gap=0.2, gap_factor=2.5, min_points=3, gate=0.3,
                              confirm_hits=1, max_misses=5, meas_std=0.02)
    assert (lt.max_range, lt.max_extent, lt.gap, lt.gap_factor, lt.min_points) == (4.0, 0.5, 0.2, 2.5, 3)
    assert lt.beam_angles.dtype == np.float64 and lt.beam_angles.shape == (90,)
    tr = lt.tracker
    assert (tr.dt, tr.gate, tr.confirm_hits, tr.max_misses) == (0.05, 0.3, 1, 5)
    np.testing.assert_allclose(tr.R, 0.02**2 * np.eye(2))
    ranges = np.full(90, 4.0)
    ranges[10:13] = 2.0  # 3 returns: one cluster with min_points = 3
    out = lt.step(ranges, (1.0, 2.0, 0.5))
    assert out.ids.tolist() == [0]  # confirmed at once (confirm_hits = 1), in the world frame
    bearing = angles[11] + 0.5
    assert np.linalg.norm(out.positions[0] - (np.array([1.0, 2.0]) + 2.0 * np.array([math.cos(bearing),
                                                                                     math.sin(bearing)]))) < 0.2
    ranges[12] = 4.0  # 2 returns: below min_points, nothing detected, the track coasts
    lt.step(ranges, (1.0, 2.0, 0.5))
    assert tr.misses.tolist() == [1]
    lt.reset()
    assert len(tr.x) == 0


def test_laser_tracker_uses_the_gap_and_extent_it_was_given():
    angles = np.arange(90) * 2 * np.pi / 90
    ranges = np.full(90, 4.0)
    ranges[20:24] = 1.0
    ranges[24:28] = 1.3  # a 0.3 m step between beams 23 and 24
    wide = LaserObstacleTracker(angles, 4.0, 0.1, gap=0.5, confirm_hits=1)
    narrow = LaserObstacleTracker(angles, 4.0, 0.1, gap=0.1, gap_factor=0.1, confirm_hits=1)
    assert len(wide.step(ranges, (0.0, 0.0, 0.0)).ids) == 1
    assert len(narrow.step(ranges, (0.0, 0.0, 0.0)).ids) == 2
    small = LaserObstacleTracker(angles, 4.0, 0.1, gap=0.5, max_extent=0.1, confirm_hits=1)
    assert len(small.step(ranges, (0.0, 0.0, 0.0)).ids) == 0  # wider than max_extent: static structure
