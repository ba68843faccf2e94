"""Square-root linear algebra: triangularisation and triangular solves, batched.

``tria(A)`` returns the lower-triangular ``S`` with ``S S^T = A A^T`` and a non-negative
diagonal: the "triangularisation" of the square-root cubature Kalman filter (Arasaratnam
and Haykin 2009; the seed's eqs 19, 24, 38 and 44 write it ``[q, r] = qr(A^T), S = r^T``).
With ``A = Q R`` for ``A^T`` (Householder QR, ``R`` upper-triangular), ``A A^T = R^T R``,
so ``S = R^T`` after flipping the sign of each row of ``R`` whose diagonal is negative
(``R -> D R`` with ``D = diag(+-1)`` leaves ``R^T R`` unchanged). When ``A`` has fewer
columns than rows, ``R`` is ``(m, n)`` and ``S = [R^T, 0]``. A rank-deficient ``A`` is
fine: ``S`` then has zero diagonal entries, and no jitter is added.

Two implementations: ``tria_numpy`` (``np.linalg.qr``, the reference) and a numba kernel
(Householder reflections applied from the right to lower-triangularise ``A`` itself), used
by ``tria`` by default when numba is installed. LAPACK costs about 1 us per call on the
2 x 6 and 2 x 12 blocks of a landmark update, which is most of a PHD-SLAM scan when
thousands of components are updated; the kernel is ~10x faster there. For a full-rank
``A`` the factor is unique (the Cholesky factor of ``A A^T``), so the two agree to rounding.

``solve_lower(L, B)`` solves ``L X = B`` and ``solve_lower_transposed(L, B)`` solves
``L^T X = B`` by substitution, vectorised over the broadcast batch (a loop over the few
rows of a measurement factor, not over the batch).
"""

from __future__ import annotations

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA

from ._checks import finite_array

__all__ = ["tria", "tria_numpy", "solve_lower", "solve_lower_transposed"]


def tria(A, backend: str = "numba") -> np.ndarray:
    """Lower-triangular ``S`` (..., n, n) with ``S S^T = A A^T`` and ``diag(S) >= 0``.

    ``A`` is (..., n, m), any ``m >= 0``, any rank. ``backend`` is ``"numba"`` (the default;
    falls back to numpy when numba is not installed) or ``"numpy"``.
    """
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    A = finite_array(A, "A", 2)
    return _tria(A, backend == "numba" and HAVE_NUMBA)


def tria_numpy(A) -> np.ndarray:
    """``tria`` by ``np.linalg.qr`` (the reference implementation)."""
    return tria(A, backend="numpy")


def _tria(A: np.ndarray, use_numba: bool = HAVE_NUMBA) -> np.ndarray:
    """``tria`` of a checked float64 array."""
    n, m = A.shape[-2:]
    if A.size == 0:
        return np.zeros(A.shape[:-2] + (n, n))
    if use_numba:
        flat = np.ascontiguousarray(A).reshape(-1, n, m)
        out = np.empty((flat.shape[0], n, n))
        _tria_kernel(flat, out)
        return out.reshape(A.shape[:-2] + (n, n))
    R = np.linalg.qr(np.swapaxes(A, -1, -2), mode="r")  # (..., min(m, n), n)
    k = R.shape[-2]
    diag = np.diagonal(R, axis1=-2, axis2=-1)
    R = R * np.where(diag < 0.0, -1.0, 1.0)[..., :, None]
    S = np.zeros(A.shape[:-2] + (n, n))
    S[..., :, :k] = np.swapaxes(R, -1, -2)
    return S


def solve_lower(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``X`` with ``L X = B``: ``L`` (..., m, m) lower-triangular, ``B`` (..., m, k); batches broadcast."""
    m = L.shape[-1]
    X = _broadcast_copy(B, L.shape[:-2])
    for i in range(m):
        if i:
            X[..., i, :] -= np.einsum("...j,...jk->...k", L[..., i, :i], X[..., :i, :])
        X[..., i, :] /= L[..., i, i, None]
    return X


def solve_lower_transposed(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``X`` with ``L^T X = B``: ``L`` (..., m, m) lower-triangular, ``B`` (..., m, k); batches broadcast."""
    m = L.shape[-1]
    X = _broadcast_copy(B, L.shape[:-2])
    for i in range(m - 1, -1, -1):
        if i < m - 1:
            X[..., i, :] -= np.einsum("...j,...jk->...k", L[..., i + 1:, i], X[..., i + 1:, :])
        X[..., i, :] /= L[..., i, i, None]
    return X


def _broadcast_copy(B: np.ndarray, batch: tuple[int, ...]) -> np.ndarray:
    """A float64 copy of ``B`` broadcast against a batch shape (the solution is written into it)."""
    if len(batch) <= B.ndim - 2 and B.shape[B.ndim - 2 - len(batch):-2] == batch:
        return np.array(B, dtype=np.float64)
    full = np.broadcast_shapes(batch, B.shape[:-2])
    return np.array(np.broadcast_to(B, full + B.shape[-2:]), dtype=np.float64)


if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _tria_kernel(A, out):  # pragma: no cover - compiled; tested against tria_numpy
        nb, n, m = A.shape
        k = min(n, m)
        W = np.empty((n, m))
        for b in range(nb):
            W[:, :] = A[b]
            for i in range(k):
                # reflect columns i..m-1 so that row i keeps only its entry in column i
                norm2 = 0.0
                for j in range(i, m):
                    norm2 += W[i, j] * W[i, j]
                if norm2 == 0.0:
                    continue
                v0 = W[i, i]
                alpha = -np.sqrt(norm2) if v0 >= 0.0 else np.sqrt(norm2)
                u0 = v0 - alpha
                uu = norm2 - v0 * v0 + u0 * u0  # |u|^2 with u = (u0, W[i, i+1:])
                for r in range(i + 1, n):
                    s = W[r, i] * u0
                    for j in range(i + 1, m):
                        s += W[r, j] * W[i, j]
                    f = 2.0 * s / uu
                    W[r, i] -= f * u0
                    for j in range(i + 1, m):
                        W[r, j] -= f * W[i, j]
                W[i, i] = alpha
                for j in range(i + 1, m):
                    W[i, j] = 0.0
                if alpha < 0.0:  # the sign fix: negate column i (an orthogonal flip)
                    for r in range(i, n):
                        W[r, i] = -W[r, i]
            for r in range(n):
                for c in range(n):
                    out[b, r, c] = W[r, c] + 0.0 if (c <= r and c < k) else 0.0  # + 0.0: no -0.0

else:  # pragma: no cover - numba is a declared dependency

    def _tria_kernel(A, out):
        out[...] = _tria(A, use_numba=False)
