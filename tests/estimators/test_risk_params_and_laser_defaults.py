"""RiskParams' accepted limits and exact messages; LaserObstacleTracker's documented defaults."""

from __future__ import annotations

import re

import numpy as np
import pytest

from navzoo.estimators.risk import RiskParams
from navzoo.estimators.tracking import LaserObstacleTracker


def exact(message):
    return "^" + re.escape(message) + "$"


@pytest.mark.parametrize("kwargs", [{"dt_ref": 0.0}, {"dt_ref": -0.1}, {"a": 1.5}, {"a": -0.1}, {"r_max": 0.1},
                                    {"r_min": -0.1}, {"r_min": 3.0}])
def test_bad_cp_constants_raise_naming_them(kwargs):
    p = {"dt_ref": 0.15, "a": 0.5, "r_min": 0.1, "r_max": 2.5, **kwargs}
    message = (f"need dt_ref > 0, 0 <= a <= 1 and r_max > r_min >= 0; got dt_ref={p['dt_ref']}, a={p['a']}, "
               f"r_min={p['r_min']}, r_max={p['r_max']}")
    with pytest.raises(ValueError, match=exact(message)):
        RiskParams(**kwargs)


@pytest.mark.parametrize("kwargs", [{"safety_radius": -0.1}, {"position_scale": 0.0}, {"position_scale": -1.0},
                                    {"velocity_scale": 0.0}, {"velocity_scale": -2.0},
                                    {"safety_radius": -1.0, "position_scale": 2.0}])
def test_bad_safety_radius_or_scales_raise(kwargs):
    with pytest.raises(ValueError, match=exact("safety_radius must be >= 0 and the feature scales > 0")):
        RiskParams(**kwargs)


def test_limits_of_the_cp_constants_are_accepted():
    for kwargs in ({"a": 0.0}, {"a": 1.0}, {"r_min": 0.0}, {"safety_radius": 0.0}, {"position_scale": 0.5},
                   {"velocity_scale": 0.25}, {"dt_ref": 1e-6}):
        params = RiskParams(**kwargs)
        assert all(getattr(params, k) == v for k, v in kwargs.items())


def test_laser_tracker_defaults():
    lt = LaserObstacleTracker(np.linspace(0, 2 * np.pi, 90, endpoint=False, dtype=np.float32), 3.5, 0.1)
    assert (lt.max_extent, lt.gap, lt.gap_factor, lt.min_points) == (0.9, 0.15, 3.0, 2)
    assert lt.beam_angles.dtype == np.float64  # angles are stored as float64 whatever they came as
    assert (lt.tracker.gate, lt.tracker.confirm_hits, lt.tracker.max_misses) == (0.6, 2, 3)
