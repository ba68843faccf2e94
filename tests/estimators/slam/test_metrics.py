"""OSPA / GOSPA against hand values and a brute force over all assignments; the metric axioms;
pose RMSE with wrapped headings; the cardinality error; bad input."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from navzoo.estimators.slam.metrics import cardinality_error, gospa, ospa, pose_errors, pose_rmse


def _capped(x, y, c, p):
    return min(c, float(np.linalg.norm(np.asarray(x) - np.asarray(y)))) ** p


def _brute_ospa(X, Y, c, p):
    if len(X) > len(Y):
        X, Y = Y, X
    m, n = len(X), len(Y)
    if n == 0:
        return 0.0
    best = min(sum(_capped(X[i], Y[j], c, p) for i, j in enumerate(perm))
               for perm in itertools.permutations(range(n), m))
    return ((best + c**p * (n - m)) / n) ** (1 / p)


def _brute_gospa_permutations(X, Y, c, p, alpha):
    """The permutation form (Rahmathullah et al., the definition) for any alpha."""
    small, big = (X, Y) if len(X) <= len(Y) else (Y, X)
    best = min(sum(_capped(small[i], big[j], c, p) for i, j in enumerate(perm))
               for perm in itertools.permutations(range(len(big)), len(small)))
    return (best + c**p / alpha * (len(big) - len(small))) ** (1 / p)


def _brute_gospa_partial(X, Y, c, p):
    """The alpha = 2 assignment form: every partial injection X -> Y, uncapped distances."""
    best = math.inf
    for choice in itertools.product(range(len(Y) + 1), repeat=len(X)):  # len(Y) = unassigned
        used = [j for j in choice if j < len(Y)]
        if len(used) != len(set(used)):
            continue
        cost = sum(float(np.linalg.norm(X[i] - Y[j])) ** p for i, j in enumerate(choice) if j < len(Y))
        cost += c**p / 2 * (len(X) + len(Y) - 2 * len(used))
        best = min(best, cost)
    return best ** (1 / p)


def _random_set(rng, n, d=2, scale=6.0):
    return rng.uniform(-scale, scale, size=(n, d))


# ---------------------------------------------------------------- hand values


def test_ospa_of_one_pair_is_their_distance_below_the_cutoff_and_c_above():
    assert ospa([[0.0, 0.0]], [[3.0, 4.0]], c=10.0, p=1) == pytest.approx((5.0, 5.0, 0.0))
    assert ospa([[0.0, 0.0]], [[100.0, 0.0]], c=10.0, p=1) == pytest.approx((10.0, 10.0, 0.0))


def test_ospa_cardinality_penalty_is_averaged_over_the_larger_set():
    # one exact match, one extra point: total^2 = (0 + 2^2) / 2
    res = ospa([[0.0, 0.0]], [[0.0, 0.0], [1.0, 0.0]], c=2.0, p=2)
    assert res.total == pytest.approx(math.sqrt(2.0))
    assert res.localisation == pytest.approx(0.0)
    assert res.cardinality == pytest.approx(math.sqrt(2.0))


def test_ospa_picks_the_optimal_assignment_not_the_given_order():
    X = [[0.0, 0.0], [10.0, 0.0]]
    Y = [[10.0, 1.0], [0.0, 1.0]]  # crossed order: the identity pairing costs ~10 each
    assert ospa(X, Y, c=100.0, p=1).total == pytest.approx(1.0)


def test_gospa_terms_by_hand():
    # one estimate 1 m from the truth, one false estimate far away: loc 1, false c^2 / 2 = 4.5
    res = gospa([[0.0, 0.0], [10.0, 0.0]], [[1.0, 0.0]], c=3.0, p=2)
    assert (res.localisation, res.missed, res.false) == pytest.approx((1.0, 0.0, 4.5))
    assert (res.num_assigned, res.num_missed, res.num_false) == (1, 0, 1)
    assert res.total == pytest.approx(math.sqrt(5.5))


def test_gospa_pair_beyond_the_cutoff_counts_as_one_missed_and_one_false():
    res = gospa([[0.0, 0.0]], [[10.0, 0.0]], c=3.0, p=1)
    assert (res.localisation, res.missed, res.false) == pytest.approx((0.0, 1.5, 1.5))
    assert (res.num_assigned, res.num_missed, res.num_false) == (0, 1, 1)
    assert res.total == pytest.approx(3.0)


def test_gospa_alpha_below_two_keeps_capped_pairs_in_localisation():
    res = gospa([[0.0, 0.0], [50.0, 0.0]], [[10.0, 0.0]], c=3.0, p=1, alpha=1.0)
    assert (res.localisation, res.missed, res.false) == pytest.approx((3.0, 0.0, 3.0))
    assert res.num_assigned == 1
    assert res.total == pytest.approx(6.0)


def test_gospa_equals_unnormalised_ospa_at_equal_cardinality():
    rng = np.random.default_rng(3)
    X, Y = _random_set(rng, 4), _random_set(rng, 4)
    assert gospa(X, Y, c=4.0, p=2).total ** 2 == pytest.approx(4 * ospa(X, Y, c=4.0, p=2).total ** 2)


# ---------------------------------------------------------------- empty sets


@pytest.mark.parametrize("empty", [[], np.empty((0, 2)), np.empty((0,))])
def test_empty_sets(empty):
    assert ospa(empty, empty, c=5.0, p=2) == (0.0, 0.0, 0.0)
    assert ospa(empty, [[1.0, 2.0]], c=5.0, p=2) == pytest.approx((5.0, 0.0, 5.0))
    assert ospa([[1.0, 2.0], [3.0, 4.0]], empty, c=5.0, p=1) == pytest.approx((5.0, 0.0, 5.0))
    assert gospa(empty, empty, c=5.0, p=2).total == 0.0
    res = gospa(empty, [[0.0, 0.0]] * 3, c=2.0, p=2)  # three missed landmarks
    assert (res.localisation, res.missed, res.false, res.num_missed) == pytest.approx((0.0, 6.0, 0.0, 3))
    assert res.total == pytest.approx(math.sqrt(6.0))
    res = gospa([[0.0, 0.0]] * 2, empty, c=2.0, p=1)  # two false landmarks
    assert (res.missed, res.false, res.num_false, res.total) == pytest.approx((0.0, 2.0, 2, 2.0))


# ---------------------------------------------------------------- brute force


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_ospa_and_gospa_equal_a_brute_force_over_all_assignments(p):
    rng = np.random.default_rng(int(p))
    c = 4.0
    for n, m in itertools.product(range(6), repeat=2):
        X, Y = _random_set(rng, n), _random_set(rng, m)
        o = ospa(X, Y, c=c, p=p)
        assert o.total == pytest.approx(_brute_ospa(X, Y, c, p), abs=1e-12)
        assert o.total**p == pytest.approx(o.localisation**p + o.cardinality**p, abs=1e-12)
        if n + m == 0:
            continue
        g = gospa(X, Y, c=c, p=p)
        assert g.total == pytest.approx(_brute_gospa_permutations(X, Y, c, p, 2.0), abs=1e-12)
        assert g.localisation + g.missed + g.false == pytest.approx(g.total**p, abs=1e-12)
        assert g.missed == pytest.approx(c**p / 2 * g.num_missed)
        assert g.false == pytest.approx(c**p / 2 * g.num_false)
        assert g.num_assigned + g.num_missed == m and g.num_assigned + g.num_false == n
        g1 = gospa(X, Y, c=c, p=p, alpha=1.0)
        assert g1.total == pytest.approx(_brute_gospa_permutations(X, Y, c, p, 1.0), abs=1e-12)
        assert g1.localisation + g1.missed + g1.false == pytest.approx(g1.total**p, abs=1e-12)


def test_gospa_alpha_two_equals_the_partial_assignment_form():
    rng = np.random.default_rng(11)
    for _ in range(12):
        X, Y = _random_set(rng, int(rng.integers(0, 5))), _random_set(rng, int(rng.integers(0, 5)))
        if len(X) + len(Y) == 0:
            continue
        assert gospa(X, Y, c=3.0, p=2).total == pytest.approx(_brute_gospa_partial(X, Y, 3.0, 2.0), abs=1e-12)


# ---------------------------------------------------------------- metric axioms


def test_ospa_and_gospa_are_metrics_on_random_sets():
    rng = np.random.default_rng(5)
    sets = [np.empty((0, 2))] + [_random_set(rng, int(rng.integers(1, 7)), scale=5.0) for _ in range(13)]
    sets.append(sets[3] + 1e-3)  # nearly equal sets
    for dist in (lambda A, B: ospa(A, B, c=3.0, p=2).total, lambda A, B: gospa(A, B, c=3.0, p=2).total):
        for A in sets:
            assert dist(A, A) == pytest.approx(0.0, abs=1e-12)
            assert dist(A, A[::-1]) == pytest.approx(0.0, abs=1e-12)  # a set: order does not matter
        for A, B in itertools.combinations(sets, 2):
            assert dist(A, B) > 0.0
            assert dist(A, B) == pytest.approx(dist(B, A), abs=1e-12)
        for A, B, C in itertools.permutations(sets[:8], 3):
            assert dist(A, C) <= dist(A, B) + dist(B, C) + 1e-12


def test_ospa_is_bounded_by_the_cutoff():
    rng = np.random.default_rng(8)
    for _ in range(20):
        X, Y = _random_set(rng, int(rng.integers(0, 6)), scale=50.0), _random_set(rng, int(rng.integers(1, 6)))
        assert 0.0 <= ospa(X, Y, c=2.5, p=1).total <= 2.5 + 1e-12


def test_points_of_any_dimension():
    X, Y = np.zeros((2, 3)), np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 0.0]])
    assert ospa(X, Y, c=10.0, p=1).total == pytest.approx(1.0)


# ---------------------------------------------------------------- pose errors


def test_pose_rmse_by_hand_with_a_heading_across_pi():
    true = np.array([[0.0, 0.0, -math.pi + 0.1], [1.0, 1.0, 0.0]])
    est = np.array([[3.0, 4.0, math.pi - 0.1], [1.0, 1.0, 0.4]])  # heading errors -0.2 and 0.4
    pos, head = pose_errors(est, true)
    np.testing.assert_allclose(pos, [5.0, 0.0])
    np.testing.assert_allclose(head, [-0.2, 0.4], atol=1e-12)
    rmse = pose_rmse(est, true)
    assert rmse.position == pytest.approx(math.sqrt(12.5))
    assert rmse.heading == pytest.approx(math.sqrt((0.04 + 0.16) / 2))
    assert isinstance(rmse.position, float)


def test_pose_rmse_per_time_step_over_runs():
    rng = np.random.default_rng(0)
    true = rng.normal(size=(4, 7, 3))
    est = true + np.array([0.3, 0.4, 2 * math.pi + 0.1])  # a full turn plus 0.1 rad
    rmse = pose_rmse(est, true, axis=0)
    assert rmse.position.shape == (7,) and rmse.heading.shape == (7,)
    np.testing.assert_allclose(rmse.position, 0.5)
    np.testing.assert_allclose(rmse.heading, 0.1, atol=1e-12)


def test_cardinality_error_is_signed():
    assert cardinality_error(12.5, 10) == pytest.approx(2.5)
    assert cardinality_error(8, 10) == -2.0
    np.testing.assert_array_equal(cardinality_error([3, 5], [4, 4]), [-1.0, 1.0])


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: ospa([[0.0, 0.0]], [[1.0, 1.0]], c=0.0, p=1), "c="),
        (lambda: ospa([[0.0, 0.0]], [[1.0, 1.0]], c=1.0, p=0.5), "p="),
        (lambda: gospa([[0.0, 0.0]], [[1.0, 1.0]], c=1.0, p=1, alpha=3.0), "alpha="),
        (lambda: gospa([[0.0, 0.0]], [[1.0, 1.0]], c=1.0, p=1, alpha=0.0), "alpha="),
        (lambda: ospa([[np.nan, 0.0]], [[1.0, 1.0]], c=1.0), "X holds NaN"),
        (lambda: gospa([[0.0, 0.0]], [[1.0, np.inf]], c=1.0), "Y holds NaN or inf"),
        (lambda: ospa([0.0, 0.0], [[1.0, 1.0]], c=1.0), "X must have shape"),
        (lambda: ospa(np.zeros((2, 2)), np.zeros((2, 3)), c=1.0), "same point dimension"),
        (lambda: pose_rmse(np.zeros((3, 2)), np.zeros((3, 2))), "est must have shape"),
        (lambda: pose_rmse(np.zeros((3, 3)), np.zeros((4, 3))), "same shape"),
        (lambda: pose_rmse(np.zeros((0, 3)), np.zeros((0, 3))), "no pose"),
        (lambda: pose_errors(np.zeros(3), np.full(3, np.nan)), "true holds NaN"),
        (lambda: cardinality_error(-1, 3), "n_est"),
        (lambda: cardinality_error(1, np.nan), "n_true"),
    ],
)
def test_bad_input_raises_naming_it(call, match):
    with pytest.raises(ValueError, match=match):
        call()
