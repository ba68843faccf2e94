"""Details of ``tria`` and the triangular solves: which backend runs, the numpy reference
against ``np.linalg.qr`` itself, rank-deficient factors returned unchanged, empty blocks
keeping their batch shape, and solves that broadcast and accept integer right-hand sides."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.filters import solve_lower, solve_lower_transposed, tria, tria_numpy, triangular

RNG = np.random.default_rng(7)
A = RNG.normal(size=(40, 2, 6))


def _qr_reference(A):
    R = np.linalg.qr(np.swapaxes(A, -1, -2), mode="r")
    R = R * np.where(np.diagonal(R, axis1=-2, axis2=-1) < 0.0, -1.0, 1.0)[..., :, None]
    return np.swapaxes(R, -1, -2)


def test_the_default_backend_is_the_numba_kernel():
    out = np.empty((40, 2, 2))
    triangular._tria_kernel(A, out)
    np.testing.assert_array_equal(tria(A), out)
    np.testing.assert_array_equal(tria(A, backend="numba"), out)


def test_the_numpy_backend_is_np_linalg_qr():
    np.testing.assert_array_equal(tria(A, backend="numpy"), _qr_reference(A))
    np.testing.assert_array_equal(tria_numpy(A), _qr_reference(A))
    out = np.empty((40, 2, 2))
    triangular._tria_kernel(A, out)
    assert not np.array_equal(out, _qr_reference(A))  # the two backends are distinct computations
    np.testing.assert_allclose(out, _qr_reference(A), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
@pytest.mark.parametrize("L", [
    [[0.0, 0.0], [1.0, 2.0]],
    [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 4.0, 5.0]],
    [[2.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-3.0, 0.0, 0.0]],
])
def test_a_rank_deficient_lower_factor_is_returned_unchanged(backend, L):
    L = np.array(L)
    S = tria(L, backend=backend)
    np.testing.assert_array_equal(S, L)
    assert not np.signbit(S[S == 0.0]).any()  # no -0.0


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_empty_blocks_keep_their_batch_shape(backend):
    np.testing.assert_array_equal(tria(np.zeros((3, 2, 0)), backend=backend), np.zeros((3, 2, 2)))
    np.testing.assert_array_equal(tria(np.zeros((4, 3, 2, 0)), backend=backend), np.zeros((4, 3, 2, 2)))


def _lower(batch, m):
    L = np.tril(RNG.normal(size=batch + (m, m)))
    idx = np.arange(m)
    L[..., idx, idx] = np.abs(L[..., idx, idx]) + 1.0
    return L


@pytest.mark.parametrize("L_batch, B_batch", [
    ((3,), ()), ((3,), (1,)), ((3,), (2, 1)), ((), (3,)), ((2, 3), (2, 3)), ((2, 3), (3,)), ((1,), (4,)),
    ((4, 1), (1, 3)), ((3,), (3,)),
])
def test_solves_broadcast_like_a_dense_solve(L_batch, B_batch):
    m, k = 3, 2
    L = _lower(L_batch, m)
    B = RNG.normal(size=B_batch + (m, k))
    full = np.broadcast_shapes(L_batch, B_batch) + (m, k)
    Lb = np.broadcast_to(L, np.broadcast_shapes(L_batch, B_batch) + (m, m))
    X = solve_lower(L, B)
    assert X.shape == full
    np.testing.assert_allclose(X, np.linalg.solve(Lb, np.broadcast_to(B, full)), rtol=1e-10, atol=1e-12)
    Xt = solve_lower_transposed(L, B)
    assert Xt.shape == full
    np.testing.assert_allclose(Xt, np.linalg.solve(np.swapaxes(Lb, -1, -2), np.broadcast_to(B, full)),
                               rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("L_batch, B_batch", [((), ()), ((3,), (3,)), ((3,), ())])
def test_solves_accept_an_integer_right_hand_side(L_batch, B_batch):
    L = _lower(L_batch, 2)
    B = np.arange(4).reshape(2, 2) + np.zeros(B_batch + (1, 1), dtype=np.int64)
    for solve, LL in ((solve_lower, L), (solve_lower_transposed, np.swapaxes(L, -1, -2))):
        X = solve(L, B)
        assert X.dtype == np.float64
        np.testing.assert_allclose(X, np.linalg.solve(LL, B.astype(float)), rtol=1e-12, atol=1e-12)
