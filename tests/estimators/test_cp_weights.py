"""The CP mix ``CP = a P_t + (1 - a) P_d`` at non-default weights, where swapping a and 1 - a shows.

At the default a = 0.5 the two terms weigh the same, so a swap (a on P_d, 1 - a on P_t) changes
nothing; every case here uses a != 0.5 and a geometry where P_t != P_d, on both backends.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.risk import RiskParams, collision_probability, risk_features

# head on, 2 m ahead, closing at 2 m/s, radii 0.3 + 0.2: d = 1.5 m, ttc = 0.75 s
POS, VEL, RADIUS, ROBOT = np.array([2.0, 0.0]), np.array([-2.0, 0.0]), 0.3, 0.2
P_T = 0.15 / 0.75  # 0.2
P_D = (2.5 - 1.5) / (2.5 - 0.1)  # 0.41666...


@pytest.mark.parametrize("a", [0.0, 0.2, 0.9, 1.0])
def test_collision_probability_weighs_the_time_term_by_a(a):
    params = RiskParams(a=a)
    cp, p_t, p_d, _, _ = collision_probability(POS, VEL, RADIUS, ROBOT, params)
    assert p_t == pytest.approx(P_T, rel=1e-12) and p_d == pytest.approx(P_D, rel=1e-12)
    assert cp == pytest.approx(a * P_T + (1 - a) * P_D, rel=1e-12)


def test_a_one_is_the_time_term_and_a_zero_the_distance_term():
    # a receding obstacle has P_t = 0: with a = 1 its CP is 0, with a = 0 it is P_d
    pos, vel = np.array([1.5, 0.0]), np.array([1.0, 0.0])
    cp1 = collision_probability(pos, vel, RADIUS, ROBOT, RiskParams(a=1.0))[0]
    cp0, _, p_d, _, _ = collision_probability(pos, vel, RADIUS, ROBOT, RiskParams(a=0.0))
    assert cp1 == 0.0
    assert cp0 == pytest.approx(p_d) and p_d > 0.3


@pytest.mark.parametrize("backend", ["numba", "numpy"])
@pytest.mark.parametrize("a", [0.2, 0.8])
def test_risk_features_cp_and_ranking_follow_the_weight(backend, a):
    # obstacle 0: far (P_d small) but closing fast (P_t = 1); obstacle 1: near (P_d large) and still (P_t = 0)
    pos = np.array([[[2.6, 0.0], [0.0, 0.9]]])
    vel = np.array([[[-20.0, 0.0], [0.0, 0.0]]])
    radius, valid = np.full((1, 2), 0.3), np.ones((1, 2), bool)
    params = RiskParams(a=a)
    cp, p_t, p_d, _, _ = collision_probability(pos, vel, radius, ROBOT, params)
    assert p_t[0, 0] == 1.0 and p_t[0, 1] == 0.0
    expected = a * p_t + (1 - a) * p_d
    np.testing.assert_allclose(cp, expected, rtol=1e-12)
    feats, cp_max, _ = risk_features(pos, vel, radius, valid, ROBOT, 2, params, backend=backend)
    first = 0 if a > 0.5 else 1  # the time term dominates at a = 0.8, the distance term at a = 0.2
    assert feats[0, 0, 0] == pytest.approx(np.clip(pos[0, first, 0] / 3.5, -1, 1))
    assert feats[0, 0, 1] == pytest.approx(np.clip(pos[0, first, 1] / 3.5, -1, 1))
    np.testing.assert_allclose(feats[0, :, 4], np.sort(expected[0])[::-1], rtol=1e-12)
    assert cp_max[0] == pytest.approx(expected.max(), rel=1e-12)
