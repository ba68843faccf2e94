"""DGSphere (docs/papers/attitude.md, 'LiDAR gravity'): normals, depth-Gaussian points and the estimate,
checked against hand computations on small exact scenes.

The scenes are patches on dyadic grids (coordinates multiples of 1/8 or 1/16), so the neighbourhood
moments are exact and a plane's PCA normal is the exact axis; where a test needs full control of the
normals that enter steps 2-5, ``estimate_normals`` is replaced by a stub returning chosen normals.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

import navzoo.estimators.attitude.dgsphere as dgsphere
from navzoo.estimators.attitude.dgsphere import DGSphere, DGSphereParams, depth_gaussian_points, estimate_normals

DOWN = np.array([0.0, 0.0, -1.0])


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _patch(centre, u, v, half=8, step=0.125):
    """(2 half + 1)^2 points ``centre + a u + b v`` on a grid of spacing ``step``."""
    k = step * np.arange(-half, half + 1)
    a, b = np.meshgrid(k, k, indexing="ij")
    return np.asarray(centre, float) + a.reshape(-1, 1) * np.asarray(u, float) + b.reshape(-1, 1) * np.asarray(v, float)


def _wall(normal, distance, half=8, step=0.125):
    """Planar patch with unit ``normal`` (pointing away from the sensor) at ``distance`` from it."""
    n = _unit(normal)
    u = _unit(np.cross(n, [0.0, 0.0, 1.0]))
    return _patch(distance * n, u, np.cross(n, u), half, step)


def _stub_normals(monkeypatch, normals, centres):
    """Make DGSphere.estimate see exactly these normals and centres (step 1 replaced)."""
    normals, centres = np.asarray(normals, float), np.asarray(centres, float)
    monkeypatch.setattr(dgsphere, "estimate_normals",
                        lambda points, origin=(0.0, 0.0, 0.0), params=None: (normals, centres, np.zeros(len(normals))))


def _repeat(direction, distance, count):
    n = np.repeat(_unit(direction)[None, :], count, axis=0)
    return n, -distance * n  # normal toward the sensor, centre on the far side


# --------------------------------------------------------------------------------- estimate_normals


def test_too_few_points_give_empty_arrays_of_the_documented_shapes():
    normals, centres, errors = estimate_normals(np.zeros((5, 3)) + [4.0, 0.0, 0.0])
    assert normals.shape == (0, 3)
    assert centres.shape == (0, 3)
    assert errors.shape == (0,)


def test_a_neighbour_exactly_on_the_radius_counts():
    # centre point at range 2, radius 0.5 * 2 = 1: its four neighbours lie exactly 1 away (|p_i - p_j| <= r)
    pts = np.array([[2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [2.0, -1.0, 0.0], [2.0, 0.0, 1.0], [2.0, 0.0, -1.0]])
    normals, centres, errors = estimate_normals(pts, params=DGSphereParams(radius_factor=0.5, min_neighbors=3))
    # only the centre point has >= 3 other points within its radius; plane x = 2, normal toward the sensor
    np.testing.assert_allclose(normals, [[-1.0, 0.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(centres, [[2.0, 0.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(errors, [0.0], atol=1e-9)


@pytest.mark.parametrize("origin", [(0.0, 0.0, 0.0), (1.0, -2.0, 0.5)])
def test_normals_of_near_planes_on_both_sides_point_toward_the_sensor(origin):
    o = np.asarray(origin)
    prm = DGSphereParams(radius_factor=0.25)
    # two parallel planes 0.75 m in front of and behind the sensor: the same PCA problem, opposite orientation
    front = _patch(o + [0.75, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], half=4, step=0.0625)
    back = _patch(o + [-0.75, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], half=4, step=0.0625)
    for pts, expected in ((front, [-1.0, 0.0, 0.0]), (back, [1.0, 0.0, 0.0])):
        normals, centres, errors = estimate_normals(pts, origin=origin, params=prm)
        assert len(normals) > 0
        np.testing.assert_allclose(normals, np.tile(expected, (len(normals), 1)), atol=1e-9)
        np.testing.assert_allclose(centres[:, 0], pts[0, 0], atol=1e-12)  # centroids lie on the plane
        assert (np.einsum("ij,ij->i", normals, centres - o) < 0).all()
        np.testing.assert_allclose(errors, 0.0, atol=1e-7)


def test_an_axis_aligned_line_keeps_its_normals_when_min_spread_ratio_is_zero():
    x = 3.0 + 0.125 * np.arange(64)
    line = np.column_stack([x, np.full_like(x, 0.5), np.full_like(x, -0.25)])
    kept = estimate_normals(line, params=DGSphereParams(min_spread_ratio=0.0))[0]
    dropped = estimate_normals(line)[0]
    assert len(dropped) == 0  # the default guard removes line-like neighbourhoods
    assert len(kept) > 0  # spread exactly 0 >= 0 * radius: the guard is off
    np.testing.assert_allclose(kept[:, 0], 0.0, atol=1e-12)  # any normal of a line is orthogonal to it


def test_a_tilted_line_keeps_every_normal_with_enough_neighbours_when_min_spread_ratio_is_zero():
    d = _unit([0.3, 0.7, 0.2])
    line = np.array([3.1, 1.3, -0.7]) + np.linspace(0.0, 4.0, 80)[:, None] * d
    prm = DGSphereParams(min_spread_ratio=0.0)
    normals, _, _ = estimate_normals(line, params=prm)
    # by hand: the points with at least min_neighbors others within radius_factor * range (all on the line,
    # so every plane through the line fits with error 0 and the spread guard 0 >= 0 passes)
    dist = np.linalg.norm(line[:, None, :] - line[None, :, :], axis=2)
    radius = prm.radius_factor * np.linalg.norm(line, axis=1)
    expected = int(((dist <= radius[:, None]).sum(axis=1) - 1 >= prm.min_neighbors).sum())
    assert expected > 0
    assert len(normals) == expected
    np.testing.assert_allclose(normals @ d, 0.0, atol=1e-6)


def test_points_and_origin_given_as_exact_fractions_are_read_as_floats():
    pts = _patch([4.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], half=6)
    frac_pts = np.array([[Fraction(x) for x in row] for row in pts.tolist()], dtype=object)
    origin = np.array([Fraction(1, 2), Fraction(0), Fraction(0)], dtype=object)
    got = estimate_normals(frac_pts, origin=origin)
    ref = estimate_normals(pts, origin=(0.5, 0.0, 0.0))
    assert len(ref[0]) > 0
    for a, b in zip(got, ref):
        assert a.dtype == np.float64
        np.testing.assert_allclose(a, b, atol=1e-12)


# ----------------------------------------------------------------------------- depth_gaussian_points


def test_depth_gaussian_point_is_the_plane_distance_along_the_sensor_facing_normal():
    origin = (1.0, 2.0, 3.0)
    normals = [[1.0, 0.0, 0.0],  # points away from the sensor: flipped
               [0.0, -1.0, 0.0],  # already faces the sensor
               [0.0, 0.0, 1.0]]  # away, plane only 0.25 m off
    centres = [[1.5, 2.7, 3.1],  # plane x = 1.5: 0.5 from the origin's x = 1
               [0.4, 5.0, 2.0],  # plane y = 5: 3 from y = 2
               [9.0, -4.0, 3.25]]  # plane z = 3.25
    got = depth_gaussian_points(normals, centres, origin=origin)
    np.testing.assert_allclose(got, [[-0.5, 0.0, 0.0], [0.0, -3.0, 0.0], [0.0, 0.0, -0.25]], atol=1e-12)


def test_depth_gaussian_points_of_fraction_inputs_are_floats():
    normals = np.array([[Fraction(0), Fraction(1), Fraction(0)]], dtype=object)
    centres = np.array([[Fraction(1), Fraction(5, 2), Fraction(-3)]], dtype=object)
    got = depth_gaussian_points(normals, centres)
    assert got.dtype == np.float64
    np.testing.assert_allclose(got, [[0.0, -2.5, 0.0]], atol=1e-12)


@pytest.mark.parametrize("origin", [(0.0, 0.0), (0.0, math.nan, 0.0)])
def test_depth_gaussian_points_names_a_bad_origin(origin):
    with pytest.raises(ValueError, match=r"^origin must be a finite 3-vector"):
        depth_gaussian_points([[1.0, 0.0, 0.0]], [[2.0, 0.0, 0.0]], origin=origin)


# ---------------------------------------------------------------------------------- DGSphere.estimate


def _scene_with_ground():
    ground = _patch([3.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    return np.vstack([ground, _wall([1.0, 0.0, 0.0], 4.0), _wall([0.0, 1.0, 0.0], 4.5)])


@pytest.mark.parametrize("prior", [DOWN, DOWN * (1.0 + 9e-7)], ids=["unit", "within_unit_tolerance"])
def test_horizontal_tolerance_of_90_deg_keeps_every_normal_even_the_ground(prior):
    pts = _scene_with_ground()
    prm = DGSphereParams(horizontal_tol_deg=90.0)
    normals = estimate_normals(pts, params=prm)[0]
    assert (np.abs(normals[:, 2]) == 1.0).sum() > 0  # the ground's normals are exactly vertical
    res = DGSphere(prm).estimate(pts, prior)
    assert res.n_normals == len(normals)  # |angle(n, g_prior) - 90| <= 90 holds for every normal


def test_the_estimator_estimates_normals_with_its_own_params():
    # a sparse wall (0.5 m spacing at 6 m): the default radius 0.09 * 6 m holds no neighbour
    pts = _wall([1.0, 0.2, 0.0], 6.0, half=6, step=0.5)
    assert len(estimate_normals(pts)[0]) == 0
    prm = DGSphereParams(radius_factor=0.3, min_cluster_size=5)
    expected = len(estimate_normals(pts, params=prm)[0])
    assert expected > 0
    res = DGSphere(prm).estimate(pts, DOWN)
    assert res.n_normals == expected
    assert res.status == "one_cluster"


def test_the_estimate_is_the_normalised_sum_of_prior_aligned_cross_products(monkeypatch):
    dirs = [[1.0, 0.0, 0.08], [0.3, 1.0, -0.1], [-1.0, 0.6, 0.05], [0.7, -1.0, 0.12]]
    blocks = [_repeat(d, 5.0 + k, 30 + 5 * k) for k, d in enumerate(dirs)]
    _stub_normals(monkeypatch, np.vstack([b[0] for b in blocks]), np.vstack([b[1] for b in blocks]))
    prior = _unit([0.05, -0.03, -1.0])
    res = DGSphere().estimate(np.zeros((1, 3)), prior)
    assert res.status == "ok" and res.n_clusters == 4
    axes = res.cluster_directions
    expected = np.zeros(3)
    signs = []
    for i in range(4):
        for j in range(i + 1, 4):
            c = np.cross(axes[i], axes[j])
            signs.append(c @ prior > 0)
            expected += c if c @ prior > 0 else -c
    assert any(signs) and not all(signs)  # some pairs need the flip toward the prior, some do not
    np.testing.assert_allclose(res.gravity, _unit(expected), atol=1e-12)
    np.testing.assert_array_equal(res.cluster_sizes, [45, 40, 35, 30])
    np.testing.assert_allclose(res.candidate, res.gravity, atol=0)


def test_cluster_size_and_count_limits_come_from_the_params(monkeypatch):
    dirs = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]
    blocks = [_repeat(d, 6.0, size) for d, size in zip(dirs, (60, 50, 40))]
    _stub_normals(monkeypatch, np.vstack([b[0] for b in blocks]), np.vstack([b[1] for b in blocks]))
    res = DGSphere(DGSphereParams(min_cluster_size=30, max_clusters=2, cluster_angle_deg=3.0)).estimate(
        np.zeros((1, 3)), DOWN)
    assert res.n_clusters == 2  # max_clusters keeps the two largest
    np.testing.assert_array_equal(res.cluster_sizes, [60, 50])
    np.testing.assert_allclose(np.abs(res.cluster_directions), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], atol=1e-12)
    res = DGSphere(DGSphereParams(min_cluster_size=55, cluster_angle_deg=3.0)).estimate(np.zeros((1, 3)), DOWN)
    np.testing.assert_array_equal(res.cluster_sizes, [60])  # walls below min_cluster_size form no cluster


def test_a_plane_at_the_sensor_gives_no_direction_and_is_dropped(monkeypatch):
    n, c = _repeat([1.0, 0.0, 0.0], 5.0, 25)
    # a plane through the sensor (distance exactly _MIN_RANGE): its depth-Gaussian point has no direction
    n = np.vstack([n, [[-1.0, 0.0, 0.0]]])
    c = np.vstack([c, [[dgsphere._MIN_RANGE, 0.0, 0.0]]])
    _stub_normals(monkeypatch, n, c)
    res = DGSphere().estimate(np.zeros((1, 3)), DOWN)
    assert res.n_normals == 25
    assert res.status == "one_cluster"
    np.testing.assert_array_equal(res.cluster_sizes, [25])


def _one_wall():
    return _wall([1.0, 0.3, 0.0], 5.0, half=10)


def test_an_estimate_exactly_reject_deg_away_is_accepted():
    pts = _one_wall()
    prior1, prior2 = _unit([0.2, -0.1, -1.0]), _unit([-0.1, 0.15, -1.0])
    g1 = DGSphere().estimate(pts, prior1).gravity
    g2 = DGSphere().estimate(pts, prior2).gravity
    ang = math.degrees(math.acos(float(np.clip(g2 @ g1, -1.0, 1.0))))
    assert 1.0 < ang < 20.0
    est = DGSphere(DGSphereParams(reject_deg=ang))
    assert est.estimate(pts, prior1).status == "one_cluster"
    res = est.estimate(pts, prior2)
    assert res.status == "one_cluster"  # rejected only when more than reject_deg away
    np.testing.assert_allclose(res.gravity, g2, atol=1e-15)


def test_the_gate_tolerates_unit_vectors_whose_dot_product_rounds_past_one():
    pts = _one_wall()
    est = DGSphere()
    # find a prior whose (unit) estimate has g . g > 1 in floating point, so the gate's cos rounds past +-1
    rng = np.random.default_rng(1)
    for _ in range(200):
        prior = _unit(DOWN + 0.2 * rng.normal(size=3))
        est.reset()
        first = est.estimate(pts, prior)
        if first.gravity is not None and float(first.gravity @ first.gravity) > 1.0:
            break
    else:
        pytest.fail("no estimate with g . g > 1 in floating point")
    again = est.estimate(pts, prior)  # the same scan again: 0 deg away
    assert again.status == "one_cluster"
    np.testing.assert_array_equal(again.gravity, first.gravity)
    flipped = est.estimate(pts, -prior)  # the estimate flips with the prior: 180 deg away
    assert flipped.status == "rejected" and flipped.gravity is None
    np.testing.assert_array_equal(flipped.candidate, -first.gravity)
