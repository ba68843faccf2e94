"""Backend dispatch of the clustering and CP features, input dtypes, gated assignment, ids and dtypes of tracks."""

from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

from navzoo.estimators.risk import RiskParams, collision_probability, risk_features
from navzoo.estimators.tracking import LaserObstacleTracker, MultiObstacleTracker
from navzoo.estimators.tracking import clustering as clustering_module
from navzoo.estimators.tracking.clustering import cluster_scan, cluster_scan_numpy

cp_module = importlib.import_module("navzoo.estimators.risk.collision_probability")
N = 90
ANGLES = np.arange(N) * 2 * np.pi / N


def exact(message):
    return "^" + re.escape(message) + "$"


def scan_with_objects():
    ranges = np.full(N, 3.5)
    ranges[5:9] = 1.0
    ranges[9:12] = 1.25  # a 0.25 m step
    ranges[30:33] = 2.0 + np.array([0.0, 0.01, 0.0])
    ranges[60:75] = 1.5  # wide: static with a small max_extent
    return ranges


def spy(monkeypatch, module, name, calls):
    real = getattr(module, name)
    monkeypatch.setattr(module, name, lambda *a, **k: (calls.append(name), real(*a, **k))[1])


def test_cluster_scan_dispatches_on_the_backend(monkeypatch):
    calls = []
    spy(monkeypatch, clustering_module, "_cluster_kernel", calls)
    spy(monkeypatch, clustering_module, "cluster_scan_numpy", calls)
    ranges = scan_with_objects()
    cluster_scan(ranges, ANGLES, 3.5)
    assert calls == ["_cluster_kernel"]
    cluster_scan(ranges, ANGLES, 3.5, backend="numpy")
    assert calls == ["_cluster_kernel", "cluster_scan_numpy"]
    with pytest.raises(ValueError, match=exact("backend='gpu' is not one of ['numba', 'numpy']")):
        cluster_scan(ranges, ANGLES, 3.5, backend="gpu")


def test_without_numba_the_clustering_falls_back_to_numpy_with_every_argument(monkeypatch):
    ranges = scan_with_objects()
    kw = {"gap": 0.3, "gap_factor": 0.5, "min_points": 3, "max_extent": 0.5}
    ref = cluster_scan_numpy(ranges, ANGLES, 3.0, **kw)
    default = cluster_scan_numpy(ranges, ANGLES, 3.0)
    assert ref.sizes.tolist() != default.sizes.tolist()
    monkeypatch.setattr(clustering_module, "HAVE_NUMBA", False)
    got = cluster_scan(ranges, ANGLES, 3.0, **kw)
    for a, b in zip((got.centres, got.radii, got.sizes, got.static), (ref.centres, ref.radii, ref.sizes, ref.static)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_scan_shape_and_value_errors(backend):
    with pytest.raises(ValueError, match=exact("ranges (90,) and angles (45,) must be equal 1-D shapes")):
        cluster_scan(np.ones(N), ANGLES[:45], 3.5, backend=backend)
    with pytest.raises(ValueError, match=exact("ranges (2, 45) and angles (2, 45) must be equal 1-D shapes")):
        cluster_scan(np.ones((2, 45)), ANGLES.reshape(2, 45), 3.5, backend=backend)
    bad = np.ones(N)
    bad[3] = np.inf
    with pytest.raises(ValueError, match=exact("ranges contain NaN or inf")):
        cluster_scan(bad, ANGLES, 3.5, backend=backend)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_float32_beam_angles_are_used_as_float64(backend):
    ranges = scan_with_objects()
    a32 = ANGLES.astype(np.float32)
    a = cluster_scan(ranges, a32, 3.5, backend=backend)
    b = cluster_scan(ranges, a32.astype(np.float64), 3.5, backend=backend)
    np.testing.assert_array_equal(a.centres, b.centres)
    np.testing.assert_array_equal(a.radii, b.radii)


def test_risk_features_dispatch_on_the_backend(monkeypatch):
    calls = []
    spy(monkeypatch, cp_module, "_risk_kernel", calls)
    spy(monkeypatch, cp_module, "_risk_features_numpy", calls)
    pos, vel = np.array([[[1.0, 0.5]]]), np.zeros((1, 1, 2))
    risk_features(pos, vel, 0.2, np.ones((1, 1), bool), 0.2, 2)
    assert calls == ["_risk_kernel"]
    risk_features(pos, vel, 0.2, np.ones((1, 1), bool), 0.2, 2, backend="numpy")
    assert calls == ["_risk_kernel", "_risk_features_numpy"]
    monkeypatch.setattr(cp_module, "HAVE_NUMBA", False)
    risk_features(pos, vel, 0.2, np.ones((1, 1), bool), 0.2, 2)
    assert calls[-1] == "_risk_features_numpy"


def test_collision_probability_of_float32_positions_is_computed_in_float64():
    rng = np.random.default_rng(0)
    pos, vel = rng.uniform(-3, 3, (20, 2)).astype(np.float32), rng.uniform(-2, 2, (20, 2)).astype(np.float32)
    a = collision_probability(pos, vel, 0.2, 0.2)
    b = collision_probability(pos.astype(np.float64), vel.astype(np.float64), 0.2, 0.2)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_exact_contact_counts_as_collision_even_when_receding(backend):
    # |p| = 0.75 = 0.5 + 0.25: boundary distance exactly 0, moving away: ttc = 0, P_t = 1
    pos, vel = np.array([[[0.75, 0.0]]]), np.array([[[1.0, 0.0]]])
    cp, p_t, _, ttc, dist = collision_probability(pos, vel, 0.5, 0.25)
    assert dist[0, 0] == 0.0 and ttc[0, 0] == 0.0 and p_t[0, 0] == 1.0
    feats, cp_max, _ = risk_features(pos, vel, 0.5, np.ones((1, 1), bool), 0.25, 1, RiskParams(), backend=backend)
    assert feats[0, 0, 4] == cp[0, 0] == cp_max[0] == 0.5 * 1.0 + 0.5 * 1.0


def test_gated_pairs_do_not_steal_an_assignment():
    # tracks at x = 0 and x = 0.7; detections at 0.3 (0.3 from A, 0.4 from B) and -0.65 (outside both gates):
    # the nearer track A takes the first detection; without the gate penalty B would (0.65 + 0.4 < 0.3 + 1.35)
    t = MultiObstacleTracker(0.1, gate=0.6, confirm_hits=1)
    t.update([[0.0, 0.0], [0.7, 0.0]])
    t.update([[0.3, 0.0], [-0.65, 0.0]])
    assert t.ids.tolist() == [0, 1, 2] and t.hits.tolist() == [2, 1, 1] and t.misses.tolist() == [0, 1, 0]


def test_ids_keep_increasing_over_many_births():
    t = MultiObstacleTracker(0.1, gate=0.1, confirm_hits=1, max_misses=0)
    seen = []
    for k in range(4):
        out = t.update([[10.0 * k, 0.0], [10.0 * k, 5.0]])  # two new tracks per frame, the old ones die
        seen += out.ids.tolist()
    assert seen == list(range(8)) and t._next_id == 8
    assert t.ids.dtype == t.hits.dtype == t.misses.dtype == np.int64
    assert MultiObstacleTracker(0.1).ids.dtype == np.int64


def test_default_noise_levels():
    t = MultiObstacleTracker(0.1)
    np.testing.assert_allclose(t.Q, MultiObstacleTracker(0.1, accel_std=2.0).Q, rtol=0)
    np.testing.assert_allclose(t.P0, np.diag([0.05**2, 0.05**2, 1.5**2, 1.5**2]), rtol=1e-15)


def test_covariances_stay_exactly_symmetric():
    rng = np.random.default_rng(1)
    t = MultiObstacleTracker(0.1)
    for k in range(40):
        t.update(np.array([[0.05 * k, 0.0], [1.0, 0.03 * k]]) + rng.normal(0, 0.05, (2, 2)))
    assert len(t.P) == 2
    for P in t.P:
        np.testing.assert_array_equal(P, P.T)


def test_radii_as_a_column_or_float32_are_smoothed_like_float64():
    a, b, c = (MultiObstacleTracker(0.1) for _ in range(3))
    for r in (0.21, 0.33, 0.27):
        a.update([[1.0, 1.0]], radii=[r])
        b.update([[1.0, 1.0]], radii=np.array([[r]]))
        c.update([[1.0, 1.0]], radii=np.array([r], dtype=np.float32).astype(np.float64))
    np.testing.assert_array_equal(a.radius, b.radius)
    d = MultiObstacleTracker(0.1)
    for r in (0.21, 0.33, 0.27):
        d.update([[1.0, 1.0]], radii=np.array([r], dtype=np.float32))
    np.testing.assert_array_equal(d.radius, c.radius)


def test_laser_tracker_uses_its_gap_factor_and_reports_cluster_radii():
    ranges = np.full(N, 3.5)
    ranges[10:16] = 1.0  # returns 1.0 * 2 pi / 90 = 0.07 m apart
    loose = LaserObstacleTracker(ANGLES, 3.5, 0.1, gap=0.01, confirm_hits=1)  # gap_factor 3: limit 0.21 m
    tight = LaserObstacleTracker(ANGLES, 3.5, 0.1, gap=0.01, gap_factor=0.5, confirm_hits=1)  # limit 0.035 m
    out = loose.step(ranges, (0.0, 0.0, 0.0))
    assert len(out.ids) == 1 and out.radii[0] > 0.1
    ref = cluster_scan(ranges, ANGLES, 3.5, gap=0.01)
    np.testing.assert_allclose(out.radii, ref.radii, rtol=1e-15)
    assert len(tight.step(ranges, (0.0, 0.0, 0.0)).ids) == 0  # every return is its own cluster: below min_points
