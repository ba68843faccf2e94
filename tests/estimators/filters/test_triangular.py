"""tria: S S^T = A A^T, S lower-triangular with diag >= 0, for any shape and rank; numba equals numpy."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.filters import solve_lower, solve_lower_transposed, tria, tria_numpy

BACKENDS = ["numba", "numpy"]


def _assert_valid_factor(S, A):
    n = A.shape[-2]
    assert S.shape == A.shape[:-2] + (n, n)
    assert np.all(np.isfinite(S))
    assert np.all(np.triu(S, 1) == 0.0), "not lower-triangular"
    assert np.all(np.diagonal(S, axis1=-2, axis2=-1) >= 0.0), "negative diagonal"
    AAt = A @ np.swapaxes(A, -1, -2)
    atol = 1e-12 * max(1.0, np.abs(AAt).max(initial=0.0))
    np.testing.assert_allclose(S @ np.swapaxes(S, -1, -2), AAt, rtol=0, atol=atol)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("shape", [(1, 1), (3, 5), (5, 3), (4, 4), (2, 12), (6, 0), (0, 4), (3, 2, 6), (2, 3, 5, 2)])
def test_tria_invariants_on_random_blocks(backend, shape):
    A = np.random.default_rng(sum(shape)).normal(size=shape)
    _assert_valid_factor(tria(A, backend=backend), A)


@pytest.mark.parametrize("backend", BACKENDS)
def test_tria_of_zero_and_rank_deficient_blocks(backend):
    rng = np.random.default_rng(1)
    B = rng.normal(size=(4, 3))
    cases = [
        np.zeros((3, 5)),  # all zero: S = 0
        np.hstack([B[:, :1], B[:, :1], -B[:, :1]]),  # rank 1 with repeated columns
        np.hstack([B, B]),  # rank 3 of 4 rows
        np.vstack([B[:2], np.zeros((1, 3)), B[2:]]),  # a zero row: a zero row of S
        np.vstack([B[:2], B[:1]]),  # a repeated row: a zero diagonal entry further down
        np.outer([1.0, 2.0, 3.0], [1e-8, 0.0, 2e-8]),  # rank 1, tiny
    ]
    for A in cases:
        S = tria(A, backend=backend)
        _assert_valid_factor(S, A)
    assert np.all(tria(np.zeros((3, 5)), backend=backend) == 0.0)
    assert np.linalg.matrix_rank(tria(np.hstack([B, B]), backend=backend)) == 3


@pytest.mark.parametrize("backend", BACKENDS)
def test_tria_returns_a_lower_factor_with_positive_diagonal_unchanged(backend):
    L = np.tril(np.random.default_rng(2).normal(size=(5, 4, 4)))
    L[..., range(4), range(4)] = np.abs(L[..., range(4), range(4)]) + 0.1
    np.testing.assert_allclose(tria(L, backend=backend), L, rtol=0, atol=1e-13)
    # any orthogonal mixing of the columns gives the same (unique) factor back
    Q, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(4, 4)))
    np.testing.assert_allclose(tria(L @ Q, backend=backend), L, rtol=0, atol=1e-12)


def test_numba_kernel_equals_numpy_reference_on_full_rank_batches():
    rng = np.random.default_rng(4)
    for shape in [(200, 2, 6), (50, 2, 12), (30, 5, 7), (10, 4, 3), (7, 1, 1)]:
        A = rng.normal(size=shape) * rng.uniform(1e-3, 1e3, size=shape[:-2] + (1, 1))
        a, b = tria(A, backend="numba"), tria_numpy(A)
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())


def test_tria_does_not_modify_its_input_and_rejects_bad_input():
    A = np.random.default_rng(5).normal(size=(3, 4))
    before = A.copy()
    tria(A)
    np.testing.assert_array_equal(A, before)
    with pytest.raises(ValueError, match="A holds NaN"):
        tria(np.array([[1.0, np.nan]]))
    with pytest.raises(ValueError, match="A holds NaN or inf"):
        tria(np.array([[np.inf, 0.0]]))
    with pytest.raises(ValueError, match="A must have at least 2 axes"):
        tria(np.ones(3))
    with pytest.raises(ValueError, match="backend"):
        tria(A, backend="lapack")


def test_triangular_solves_match_a_dense_solve_with_broadcasting():
    rng = np.random.default_rng(6)
    L = np.tril(rng.normal(size=(4, 3, 3)))
    L[..., range(3), range(3)] = np.abs(L[..., range(3), range(3)]) + 0.5
    B = rng.normal(size=(2, 4, 3, 5))  # an extra leading axis broadcasts against L's batch
    np.testing.assert_allclose(solve_lower(L, B), np.linalg.solve(L, B), rtol=1e-12, atol=1e-12)
    Lt = np.swapaxes(L, -1, -2)
    np.testing.assert_allclose(solve_lower_transposed(L, B), np.linalg.solve(Lt, B), rtol=1e-12, atol=1e-12)
