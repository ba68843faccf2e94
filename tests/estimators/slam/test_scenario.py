"""The landmark scenario: the loop's geometry and closure, odometry and sensor statistics, the
sensor window, determinism and common random numbers, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.core.angles import wrap_angle
from navzoo.estimators.filters import range_bearing
from navzoo.estimators.slam.scenario import Scenario, ScenarioConfig


@pytest.fixture(scope="module")
def default_run():
    return Scenario(ScenarioConfig(), seed=0).run()


def _true_rb(run, k, idx):
    d = run.landmarks[idx] - run.poses[k + 1, :2]
    return np.hypot(d[:, 0], d[:, 1]), wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - run.poses[k + 1, 2])


def test_shapes_and_defaults(default_run):
    run, cfg = default_run, default_run.config
    T = run.num_steps
    assert T == Scenario(cfg).steps_per_lap == 604
    assert run.poses.shape == (T + 1, 3) and run.twists.shape == run.odometry.shape == (T, 2)
    assert len(run.scans) == len(run.sources) == T
    assert all(s.shape == (len(src), 2) for s, src in zip(run.scans, run.sources))
    assert run.landmarks.shape == (60, 2) and run.seen.shape == run.in_view.shape == (T, 60)
    assert run.dt == 0.5
    assert (cfg.world_size, cfg.p_d, cfg.fov_deg, cfg.max_range) == (120.0, 0.95, 180.0, 30.0)


def test_the_loop_closes_after_each_lap():
    scenario = Scenario(ScenarioConfig(laps=2), seed=1)
    poses = scenario.run().poses
    lap = scenario.steps_per_lap
    for k in (lap, 2 * lap):
        np.testing.assert_allclose(poses[k, :2], poses[0, :2], rtol=0, atol=1e-9)
        assert abs(wrap_angle(poses[k, 2] - poses[0, 2])) < 1e-9


def test_the_loop_is_a_rounded_square_of_the_configured_size():
    scenario = Scenario(ScenarioConfig(), seed=0)
    run = scenario.run()
    # every pose lies at the corner radius from the inner square of the straights
    half_straight = 0.5 * scenario.straight_steps * 0.5
    outside = np.maximum(np.abs(run.poses[:, :2]) - half_straight, 0.0)
    np.testing.assert_allclose(np.hypot(outside[:, 0], outside[:, 1]), scenario.corner_radius, atol=1e-9)
    assert abs(scenario.loop_side - 80.0) <= 0.5 and abs(scenario.corner_radius - 10.5) <= 0.5
    np.testing.assert_allclose(np.abs(run.poses[:, :2]).max(axis=0), scenario.loop_side / 2, atol=1e-9)
    # the twist: 1 m/s throughout, w = 0 on the straights and v / r on the corners
    np.testing.assert_array_equal(run.twists[:, 0], 1.0)
    assert set(np.round(run.twists[:, 1], 12)) == {0.0, round(1.0 / scenario.corner_radius, 12)}
    # counter-clockwise: the signed area of the path is positive
    x, y = run.poses[:, 0], run.poses[:, 1]
    assert 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]) > 0.9 * 80.0**2


def test_odometry_noise_statistics():
    cfg = ScenarioConfig(laps=5, sigma_v=0.1, sigma_w_deg=2.0, num_landmarks=0, clutter_rate=0.0)
    run = Scenario(cfg, seed=2).run()
    err = np.asarray(run.odometry) - run.twists
    n = len(err)
    sigma = np.array([0.1, math.radians(2.0)])
    assert np.all(np.abs(err.mean(axis=0)) < 4 * sigma / math.sqrt(n))
    np.testing.assert_allclose(err.std(axis=0), sigma, rtol=0.06)
    assert abs(np.corrcoef(err.T)[0, 1]) < 4 / math.sqrt(n)


def test_detections_come_only_from_landmarks_in_range_and_field_of_view(default_run):
    run, cfg = default_run, default_run.config
    half_fov = math.radians(cfg.fov_deg) / 2
    n_det = 0
    for k, (scan, src) in enumerate(zip(run.scans, run.sources)):
        # every reported value lies inside the sensor window
        assert np.all((scan[:, 0] >= 0) & (scan[:, 0] <= cfg.max_range) & (np.abs(scan[:, 1]) <= half_fov))
        idx = src[src >= 0]
        assert len(set(idx)) == len(idx)  # a landmark gives one detection per scan at most
        r, b = _true_rb(run, k, idx)
        assert np.all(r <= cfg.max_range) and np.all(np.abs(b) <= half_fov)
        assert np.all(run.in_view[k, idx])
        # noise of the right size around the true values
        assert np.all(np.abs(scan[src >= 0, 0] - r) < 6 * cfg.sigma_range)
        assert np.all(np.abs(wrap_angle(scan[src >= 0, 1] - b)) < 6 * math.radians(cfg.sigma_bearing_deg))
        n_det += len(idx)
    # about P_D of the in-view landmarks are reported (a few more fall out of the window)
    assert 0.9 < n_det / run.in_view.sum() <= 0.95 + 0.02


def test_noise_free_scans_match_the_filters_range_bearing_model():
    cfg = ScenarioConfig(sigma_range=0.0, sigma_bearing_deg=0.0, clutter_rate=0.0, p_d=1.0)
    run = Scenario(cfg, seed=3).run()
    for k in range(0, run.num_steps, 37):
        src = run.sources[k]
        assert np.all(src >= 0)
        np.testing.assert_array_equal(np.sort(src), np.flatnonzero(run.in_view[k]))
        expected = range_bearing(np.broadcast_to(run.poses[k + 1], (len(src), 3)), run.landmarks[src])
        np.testing.assert_allclose(run.scans[k], expected, atol=1e-12)


def test_detection_probability_without_noise():
    cfg = ScenarioConfig(p_d=0.8, sigma_range=0.0, sigma_bearing_deg=0.0, clutter_rate=0.0,
                         num_landmarks=200, laps=2)
    run = Scenario(cfg, seed=4).run()
    n_view = run.in_view.sum()
    rate = sum(len(s) for s in run.scans) / n_view
    assert abs(rate - 0.8) < 4 * math.sqrt(0.8 * 0.2 / n_view)


def test_clutter_count_mean_matches_the_rate_and_is_uniform_in_range_and_bearing():
    cfg = ScenarioConfig(num_landmarks=0, clutter_rate=10.0, laps=3)
    run = Scenario(cfg, seed=5).run()
    counts = np.array([len(s) for s in run.scans])
    assert all(np.all(src == -1) for src in run.sources)
    assert abs(counts.mean() - 10.0) < 4 * math.sqrt(10.0 / len(counts))
    assert abs(counts.var() / counts.mean() - 1.0) < 0.15  # Poisson: variance = mean
    z = np.concatenate(run.scans)
    assert abs(z[:, 0].mean() - 15.0) < 4 * 30.0 / math.sqrt(12 * len(z))
    assert abs(z[:, 1].mean()) < 4 * math.pi / math.sqrt(12 * len(z))
    assert z[:, 1].min() >= -math.pi / 2 and z[:, 1].max() <= math.pi / 2
    assert z[:, 1].min() < -1.5 and z[:, 1].max() > 1.5


def test_same_seed_gives_the_identical_run_and_another_seed_another():
    cfg = ScenarioConfig()
    a, b, c = Scenario(cfg, seed=7).run(), Scenario(cfg, seed=7).run(), Scenario(cfg, seed=8).run()
    again = Scenario(cfg, seed=7)
    for x in (b, again.run(), again.run()):
        for name in ("poses", "twists", "odometry", "landmarks", "seen", "in_view"):
            np.testing.assert_array_equal(getattr(a, name), getattr(x, name))
        assert all(np.array_equal(s, t) for s, t in zip(a.scans, x.scans))
        assert all(np.array_equal(s, t) for s, t in zip(a.sources, x.sources))
    assert not np.array_equal(a.landmarks, c.landmarks)
    assert not np.array_equal(a.odometry, c.odometry)
    np.testing.assert_array_equal(a.poses, c.poses)  # the true trajectory is the loop for every seed


def test_changing_clutter_or_p_d_keeps_the_world_odometry_and_noise_of_a_seed():
    base = Scenario(ScenarioConfig(clutter_rate=0.0), seed=9).run()
    cluttered = Scenario(ScenarioConfig(clutter_rate=20.0), seed=9).run()
    low_pd = Scenario(ScenarioConfig(clutter_rate=0.0, p_d=0.8), seed=9).run()
    for run in (cluttered, low_pd):
        np.testing.assert_array_equal(run.landmarks, base.landmarks)
        np.testing.assert_array_equal(run.odometry, base.odometry)
    for k in range(0, base.num_steps, 3):
        det = {int(i): z for i, z in zip(base.sources[k], base.scans[k])}
        for src, scans in ((cluttered.sources[k], cluttered.scans[k]), (low_pd.sources[k], low_pd.scans[k])):
            for i, z in zip(src, scans):
                if i >= 0:
                    np.testing.assert_array_equal(z, det[int(i)])  # same detection, same noise
        assert set(low_pd.sources[k]) <= set(base.sources[k])
        assert set(cluttered.sources[k][cluttered.sources[k] >= 0]) == set(base.sources[k])


def test_landmarks_fill_the_120_m_square():
    run = Scenario(ScenarioConfig(num_landmarks=1000, max_range=1.0), seed=10).run()
    assert np.all(np.abs(run.landmarks) <= 60.0)
    assert np.all(np.abs(run.landmarks).max(axis=0) > 59.0)
    assert np.all(np.abs(run.landmarks.mean(axis=0)) < 4 * 120.0 / math.sqrt(12 * 1000))


def test_seen_masks_accumulate_the_detections(default_run):
    run = default_run
    seen = np.zeros(len(run.landmarks), dtype=bool)
    for k, src in enumerate(run.sources):
        seen[src[src >= 0]] = True
        np.testing.assert_array_equal(run.seen[k], seen)
        np.testing.assert_array_equal(run.seen_landmarks(k), run.landmarks[seen])
    assert 0 < run.seen[0].sum() < run.seen[-1].sum()


def test_full_circle_field_of_view_sees_all_around():
    run = Scenario(ScenarioConfig(fov_deg=360.0, num_landmarks=0, clutter_rate=20.0), seed=11).run()
    z = np.concatenate(run.scans)
    assert z[:, 1].min() < -3.0 and z[:, 1].max() > 3.0 and np.all(np.abs(z[:, 1]) <= math.pi)


def test_run_arrays_are_read_only(default_run):
    with pytest.raises(ValueError, match="read-only"):
        default_run.scans[0][...] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        default_run.odometry[0, 0] = 0.0


def test_empty_scans_are_well_shaped():
    run = Scenario(ScenarioConfig(num_landmarks=0, clutter_rate=0.0), seed=0).run()
    assert all(s.shape == (0, 2) for s in run.scans)
    assert run.landmarks.shape == (0, 2) and run.seen.shape == (run.num_steps, 0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"p_d": 1.5}, "p_d=1.5"),
        ({"num_landmarks": 2.5}, "num_landmarks=2.5"),
        ({"sigma_range": -0.1}, "sigma_range"),
        ({"fov_deg": 400.0}, "fov_deg"),
        ({"max_range": float("nan")}, "max_range"),
        ({"clutter_rate": "many"}, "clutter_rate"),
        ({"loop_side": 130.0}, "loop_side=130.0"),
        ({"corner_radius": 45.0}, "corner_radius=45.0"),
    ],
)
def test_bad_config_values_raise_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ScenarioConfig(**kwargs)


@pytest.mark.parametrize("seed", [-1, 1.5, "0", True, None])
def test_bad_seed_raises(seed):
    with pytest.raises(ValueError, match="seed"):
        Scenario(ScenarioConfig(), seed=seed)


def test_config_must_be_a_scenario_config():
    with pytest.raises(ValueError, match="ScenarioConfig"):
        Scenario({"p_d": 0.9})
