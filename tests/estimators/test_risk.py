"""Collision probability and sector passability against hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.risk import (
    PassabilityParams,
    RiskParams,
    SectorPassability,
    box_iou,
    box_overlap,
    collision_probability,
    risk_features,
)

P = RiskParams()  # dt_ref 0.15 s, band [0.1, 2.5] m, a = 0.5, d_s = 0.5 m


def cp_of(pos, vel, radius=0.3, robot_radius=0.2):
    return collision_probability(np.array(pos, float), np.array(vel, float), radius, robot_radius, P)


def test_head_on_approach():
    # 2 m ahead, closing at 2 m/s: d = 2 - 0.5 = 1.5 m, t = 0.75 s
    cp, p_t, p_d, ttc, d = cp_of([2.0, 0.0], [-2.0, 0.0])
    assert d == pytest.approx(1.5) and ttc == pytest.approx(0.75)
    assert p_t == pytest.approx(0.15 / 0.75) and p_d == pytest.approx((2.5 - 1.5) / 2.4)
    assert cp == pytest.approx(0.5 * 0.2 + 0.5 * (1.0 / 2.4))
    # very close and fast: t below dt_ref saturates P_t at 1
    _, p_t, _, _, _ = cp_of([0.6, 0.0], [-2.0, 0.0])
    assert p_t == 1.0


def test_receding_and_passing_obstacles_have_no_time_term():
    cp, p_t, p_d, ttc, _ = cp_of([1.5, 0.0], [1.0, 0.0])
    assert ttc == np.inf and p_t == 0.0 and cp == pytest.approx(0.5 * p_d)
    _, p_t, _, ttc, _ = cp_of([0.0, 1.5], [1.0, 0.0])  # moving across, not closing
    assert ttc == np.inf and p_t == 0.0


def test_sensing_band_edges_and_contact():
    # boundary distance exactly r_max -> P_d = 0; exactly r_min -> P_d = 1
    _, _, p_d, _, _ = cp_of([2.5 + 0.5, 0.0], [0.0, 0.0])
    assert p_d == pytest.approx(0.0)
    _, _, p_d, _, _ = cp_of([0.1 + 0.5, 0.0], [0.0, 0.0])
    assert p_d == pytest.approx(1.0)
    cp, p_t, _, ttc, d = cp_of([0.4, 0.0], [0.0, 0.0])  # overlapping
    assert d < 0 and ttc == 0.0 and p_t == 1.0 and cp == 1.0
    with pytest.raises(ValueError, match="r_max"):
        RiskParams(r_min=2.0, r_max=1.0)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_risk_features_sorted_padded_and_masked(backend):
    pos = np.array([[[3.0, 0.0], [1.05, 0.0], [0.0, 2.0], [0.8, 0.0]]])
    vel = np.zeros((1, 4, 2))
    valid = np.array([[True, True, True, False]])  # the closest one is not tracked
    feats, cp_max, danger = risk_features(pos, vel, np.full((1, 4), 0.3), valid, 0.2, k=5, params=P, backend=backend)
    assert feats.shape == (1, 5, 5)
    cps = feats[0, :, 4]
    assert np.all(np.diff(cps[:3]) <= 0) and np.all(feats[0, 3:] == 0)  # sorted, then zero padded
    assert feats[0, 0, 0] == pytest.approx(1.05 / 3.5)  # the nearest tracked obstacle comes first
    assert cp_max[0] == pytest.approx(cps[0]) and not danger[0]  # d = 0.55 m is outside d_s
    _, _, danger = risk_features(pos, vel, np.full((1, 4), 0.3), np.ones((1, 4), bool), 0.2, k=2, params=P,
                                 backend=backend)
    assert danger[0]  # the 0.8 m one (d = 0.3 m) is inside the safety radius


def test_numba_risk_features_equal_the_numpy_reference():
    rng = np.random.default_rng(0)
    b, m = 32, 12
    pos = rng.uniform(-3.5, 3.5, (b, m, 2))
    pos[b // 2 :] = rng.uniform(1.5, 3.5, (b - b // 2, m, 2))  # the other half farther than d_s
    pos[: b // 2, :3] = rng.uniform(-0.4, 0.4, (b // 2, 3, 2))  # in contact (half the worlds)
    pos[:, 3:5] = [[3.4, 0.0], [0.0, -3.4]]  # beyond the band: CP 0, ties kept in obstacle order
    vel = rng.uniform(-2, 2, (b, m, 2))
    vel[:, 3:5] = 0.0
    rad, valid = rng.uniform(0.2, 0.35, (b, m)), rng.random((b, m)) > 0.25
    params = RiskParams(a=0.3, r_min=0.2, r_max=2.0, safety_radius=0.6)
    for k in (1, 3, m + 2):
        fast = risk_features(pos, vel, rad, valid, 0.2, k, params)
        ref = risk_features(pos, vel, rad, valid, 0.2, k, params, backend="numpy")
        for a, r in zip(fast, ref):
            np.testing.assert_array_equal(a, r)
    assert fast[2].any() and not fast[2].all()
    with pytest.raises(ValueError, match="backend='gpu'"):
        risk_features(pos, vel, rad, valid, 0.2, 3, params, backend="gpu")


def test_box_iou_hand_computed():
    assert box_iou([0, 0, 2, 2], [1, 1, 3, 3]) == pytest.approx(1 / 7)
    assert box_iou([0, 0, 1, 1], [2, 2, 3, 3]) == 0.0
    assert box_iou([0, 0, 2, 1], [0, 0, 2, 1]) == 1.0
    assert box_overlap([0, 0, 2, 1], [1, -1, 5, 5]) == pytest.approx(0.5)


def test_passability_raster_matches_hand_computed_overlap():
    params = PassabilityParams(num_sectors=5, horizon=2.0, v_max=0.5, robot_radius=0.2, margin=0.1, cell=0.05)
    sp = SectorPassability(params)
    none = np.zeros((1, 0, 2))
    free = sp(none, none, np.zeros((1, 0)), np.zeros((1, 0), bool))
    np.testing.assert_allclose(free, 1.0)
    # a wall of laser returns across the front corridor at x = 0.5 m: corridor [0, 1] x [-0.3, 0.3];
    # every cell beyond the wall is hidden, so fill the far half with returns (x in [0.5, 1.0])
    xs, ys = np.meshgrid(np.arange(0.5, 1.0, 0.05) + 0.025, np.arange(-0.3, 0.3, 0.05) + 0.025, indexing="ij")
    wall = np.stack([xs.ravel(), ys.ravel()], -1)[None]
    front = sp(none, none, np.zeros((1, 0)), np.zeros((1, 0), bool), scan_points=wall)[0]
    expected = 1 - box_overlap([0, -0.3, 1.0, 0.3], [0.5, -0.3, 1.0, 0.3])
    assert front[2] == pytest.approx(expected, abs=0.05)
    assert front[0] == 1.0 and front[4] == 1.0  # side corridors untouched


def test_passability_of_moving_obstacles():
    sp = SectorPassability(PassabilityParams())
    # a disc right in front blocks the front corridor partly; left/right stay free
    pos, vel, rad = np.array([[[0.6, 0.0]]]), np.zeros((1, 1, 2)), np.full((1, 1), 0.3)
    still = sp(pos, vel, rad, np.ones((1, 1), bool))[0]
    assert still[2] < 0.7 and still[0] > 0.95 and still[4] > 0.95
    # the same disc moving into the left corridor blocks it over the horizon
    moving = sp(pos, np.array([[[0.0, 0.4]]]), rad, np.ones((1, 1), bool))[0]
    assert moving[3] < still[3]
    masked = sp(pos, vel, rad, np.zeros((1, 1), bool))[0]
    np.testing.assert_allclose(masked, 1.0)  # untracked obstacles are ignored


def test_numba_occupancy_matches_numpy_reference():
    fast, ref = SectorPassability(PassabilityParams()), SectorPassability(PassabilityParams(), backend="numpy")
    rng = np.random.default_rng(0)
    pos, vel = rng.uniform(-1.5, 1.5, (16, 8, 2)), rng.uniform(-1, 1, (16, 8, 2))
    rad, valid, pts = rng.uniform(0.2, 0.35, (16, 8)), rng.random((16, 8)) > 0.2, rng.uniform(-1.5, 1.5, (16, 90, 2))
    np.testing.assert_array_equal(fast.occupied(pos, vel, rad, valid, pts), ref.occupied(pos, vel, rad, valid, pts))
    assert 0 < ref.occupied(pos, vel, rad, valid, pts).mean() < 1
    with pytest.raises(ValueError, match="backend"):
        SectorPassability(backend="gpu")
