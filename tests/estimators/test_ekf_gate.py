"""The attitude EKF's NIS gate, pinned to chi-square quantiles computed here, not imported from the module.

The filter's innovation lives in the 2-d tangent plane (module docstring), so its gate must be the
2-dof 99 % quantile (9.21). The 3-dof value (11.34) accepts ~0.35 % instead of 1 % of consistent
measurements' rejections and lets through innovations with NIS in (9.21, 11.34]: the tests below
fail with it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude import ekf
from navzoo.estimators.attitude.ekf import AttitudeEKF, GyroAccEKF

DEG = math.pi / 180.0
GATE_2 = float(chi2.ppf(0.99, 2))  # 9.2103...
GATE_3 = float(chi2.ppf(0.99, 3))  # 11.3448...


def test_gate_constants_are_the_chi2_quantiles_of_their_dof():
    assert ekf.GATE_2DOF_99 == pytest.approx(GATE_2, rel=1e-12)
    assert ekf.GATE_3DOF_99 == pytest.approx(GATE_3, rel=1e-12)


@pytest.mark.parametrize("cls", [AttitudeEKF, GyroAccEKF])
def test_default_gate_is_the_2dof_99_percent_quantile(cls):
    assert cls().gate == pytest.approx(GATE_2, rel=1e-12)
    assert cls(gate=None).gate == math.inf


def _roll_offset_with_nis(target, r=0.1, p=-0.2, P0=(2 * DEG) ** 2, R=0.02**2):
    """Roll offset (rad) of a gravity measurement whose NIS at the prior is ``target`` (bisection)."""

    def nis(delta):
        f = AttitudeEKF(r, p, P0=P0, gate=None)
        f.update_gravity(gravity_from_attitude(r + delta, p), R)
        return f.nis

    lo, hi = 0.0, 30 * DEG
    assert nis(hi) > target
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if nis(mid) < target else (lo, mid)
    assert nis(hi) == pytest.approx(target, rel=1e-6)
    return hi


@pytest.mark.parametrize("target, accepted", [(GATE_2 - 0.5, True), (0.5 * (GATE_2 + GATE_3), False),
                                              (GATE_3 + 0.5, False)])
def test_default_filter_accepts_below_and_rejects_above_the_2dof_quantile(target, accepted):
    r, p = 0.1, -0.2
    delta = _roll_offset_with_nis(target)
    f = AttitudeEKF(r, p, P0=(2 * DEG) ** 2)
    assert f.update_gravity(gravity_from_attitude(r + delta, p), 0.02**2) is accepted
    assert f.nis == pytest.approx(target, rel=1e-6)
    assert (f.n_accepted, f.n_rejected) == ((1, 0) if accepted else (0, 1))
    if not accepted:
        assert (f.roll, f.pitch) == pytest.approx((r, p), abs=1e-12)  # gated out: state unchanged


def test_default_filter_rejects_one_percent_of_consistent_measurements():
    # a filter at the true state with the true covariance sees NIS ~ chi2(2): the default gate rejects 1 %
    rng = np.random.default_rng(11)
    r, p, sigma, prior = 0.3, -0.2, 0.02, 0.01
    h = gravity_from_attitude(r, p)
    n, rejected = 20_000, 0
    f = AttitudeEKF(r, p, P0=prior**2)
    for _ in range(n):
        # the prior's error ~ N(0, P), then a consistent unit-vector measurement of the truth
        x = np.array([r, p]) + rng.normal(0.0, prior, 2)
        f.reset(*x, P0=prior**2)
        rejected += not f.update_gravity(h + rng.normal(0.0, sigma, 3), sigma**2)
    rate = rejected / n
    # binomial sd at 1 %, n = 20000: 0.07 %; the 3-dof gate would give ~0.35 %
    assert 0.0075 < rate < 0.0125, rate
