"""DGSphere's parameter ranges (open and closed ends) and input checks, with their exact messages."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from navzoo.estimators.attitude.dgsphere import DGSphere, DGSphereParams, cluster_directions, estimate_normals


def exact(message):
    return "^" + re.escape(message) + "$"


# key -> (accepted values at the limits, rejected values, the range as printed)
RANGES = {
    "radius_factor": ([1e-9, 1.0], [0.0, -0.1, 1.0001], "(0.0, 1.0]"),
    "max_plane_error": ([1e-12, 1e6], [0.0, -1.0], "(0.0, inf)"),
    "horizontal_tol_deg": ([0.0, 90.0], [-0.1, 90.1], "[0.0, 90.0]"),
    "cluster_angle_deg": ([1e-6, 89.9], [0.0, 90.0, 91.0], "(0.0, 90.0)"),
    "reject_deg": ([1e-6, 180.0], [0.0, 180.5], "(0.0, 180.0]"),
    "min_pair_angle_deg": ([0.0, 89.9], [-1.0, 90.0], "[0.0, 90.0)"),
    "min_spread_ratio": ([0.0, 1.0], [-0.01, 1.01], "[0.0, 1.0]"),
}


@pytest.mark.parametrize("key", sorted(RANGES))
def test_number_ranges_and_their_messages(key):
    ok, bad, printed = RANGES[key]
    for v in ok:
        assert getattr(DGSphereParams(**{key: v}), key) == v
    for v in bad:
        with pytest.raises(ValueError, match=exact(f"DGSphereParams.{key}={v!r} is out of range {printed}")):
            DGSphereParams(**{key: v})
    for v in (math.nan, math.inf, "1", True, None):
        with pytest.raises(ValueError, match=exact(f"DGSphereParams.{key} must be a finite number, got {v!r}")):
            DGSphereParams(**{key: v})


@pytest.mark.parametrize(("key", "lo"), [("min_neighbors", 3), ("min_cluster_size", 1), ("max_clusters", 1)])
def test_integer_parameters_and_their_messages(key, lo):
    assert getattr(DGSphereParams(**{key: lo}), key) == lo
    assert getattr(DGSphereParams(**{key: np.int64(lo + 2)}), key) == lo + 2
    for v in (lo - 1, float(lo), True, "5", None):
        with pytest.raises(ValueError, match=exact(f"DGSphereParams.{key} must be an integer >= {lo}, got {v!r}")):
            DGSphereParams(**{key: v})


def test_params_defaults_of_the_guards():
    p = DGSphereParams()
    assert (p.min_pair_angle_deg, p.min_spread_ratio, p.max_clusters) == (10.0, 0.1, 16)


def test_input_messages_name_the_argument():
    g = np.array([0.0, 0.0, -1.0])
    with pytest.raises(ValueError, match=exact("params must be a DGSphereParams, got dict")):
        DGSphere({"radius_factor": 0.1})
    with pytest.raises(ValueError, match=exact("points must have shape (N, 3), got (10, 2)")):
        DGSphere().estimate(np.zeros((10, 2)), g)
    bad = np.zeros((20, 3))
    bad[[3, 7], 1] = [np.nan, np.inf]
    with pytest.raises(ValueError, match=exact("points must be finite: 2 bad rows, e.g. points[3] = [0.0, nan, 0.0]")):
        estimate_normals(bad)
    with pytest.raises(ValueError, match=exact("g_prior must be a finite 3-vector, got [0.0, -1.0]")):
        DGSphere().estimate(np.zeros((20, 3)), [0.0, -1.0])
    with pytest.raises(ValueError, match=exact("g_prior must be a unit vector (norm 1), got [0.0, 0.0, -2.0] with "
                                               "norm 2")):
        DGSphere().estimate(np.zeros((20, 3)), [0.0, 0.0, -2.0])
    with pytest.raises(ValueError, match=exact("origin must be a finite 3-vector, got (0.0, 0.0)")):
        estimate_normals(np.zeros((20, 3)), origin=(0.0, 0.0))


def test_a_prior_within_the_unit_tolerance_is_normalised():
    # |g| = 1 + 5e-7 is within the 1e-6 tolerance: accepted and used as a unit vector
    pts = np.random.default_rng(0).normal(size=(30, 3))
    res = DGSphere().estimate(pts, [0.0, 0.0, -(1 + 5e-7)])
    assert res.status == "no_cluster"


def test_cluster_directions_of_too_few_directions_is_empty():
    u = np.tile([1.0, 0.0, 0.0], (19, 1))
    axes, sizes = cluster_directions(u, 5.0, 20)
    assert axes.shape == (0, 3) and sizes.shape == (0,) and sizes.dtype.kind == "i"
    axes, sizes = cluster_directions(np.tile([1.0, 0.0, 0.0], (20, 1)), 5.0, 20)
    assert sizes.tolist() == [20] and np.allclose(np.abs(axes[0]), [1.0, 0.0, 0.0])
