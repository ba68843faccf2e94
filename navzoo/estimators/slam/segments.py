"""Reductions over particles' data stored back to back (segments), for the batched PHD-SLAM.

``PHDSLAM`` keeps every particle's map in one set of arrays; particle ``p`` owns the
segment ``offsets[p]:offsets[p + 1]`` (or, for values in no particular order, carries an
id). These helpers sum, log-sum-exp and gather by segment without a loop over particles.
``segment_logsumexp`` runs in numba: numpy's unbuffered ``np.maximum.at`` took ~1 ms per
call on the ~50,000 terms of a 50-particle scan; ``backend="numpy"`` is its reference.
"""

from __future__ import annotations

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA

__all__ = ["segment_sums", "segment_logsumexp", "segment_log_add_kappa", "gather_segments"]


def segment_sums(values: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Sum of ``values`` over each segment ``offsets[p]:offsets[p + 1]`` (0 for an empty one)."""
    return np.bincount(np.repeat(np.arange(len(offsets) - 1), np.diff(offsets)), weights=values,
                       minlength=len(offsets) - 1)


def segment_logsumexp(values: np.ndarray, ids: np.ndarray, n: int, backend: str = "numba") -> np.ndarray:
    """``log sum exp`` of ``values`` grouped by ``ids`` in [0, n); ``-inf`` for an empty or all--inf group."""
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    if backend == "numba" and HAVE_NUMBA:
        return _logsumexp_kernel(np.ascontiguousarray(values, dtype=np.float64),
                                 np.ascontiguousarray(ids, dtype=np.int64), int(n))
    top = np.full(n, -np.inf)
    np.maximum.at(top, ids, values)
    safe = np.where(np.isfinite(top), top, 0.0)
    with np.errstate(under="ignore"):
        sums = np.bincount(ids, weights=np.exp(values - safe[ids]), minlength=n)
    with np.errstate(divide="ignore"):
        return np.where(np.isfinite(top), safe + np.log(sums), -np.inf)


def segment_log_add_kappa(log_num: np.ndarray, pv: np.ndarray, sizes: np.ndarray, offsets: np.ndarray,
                          log_kappa: float) -> np.ndarray:
    """``log(kappa + sum_{j of particle p} exp(log_num[:, j]))`` (M, N) for columns grouped by
    particle (``pv`` the column's particle, ``sizes`` / ``offsets`` the groups), max-shifted per
    segment (``-inf`` where ``kappa = 0`` and every term is 0)."""
    M, N = log_num.shape[0], len(sizes)
    seg_max = np.full((M, N), -np.inf)
    nonempty = np.flatnonzero(sizes > 0)
    if len(nonempty) and M:
        seg_max[:, nonempty] = np.maximum.reduceat(log_num, offsets[nonempty], axis=1)
    top = np.maximum(seg_max, log_kappa)
    ok = np.isfinite(top)
    safe = np.where(ok, top, 0.0)
    with np.errstate(under="ignore"):
        total = np.exp(log_kappa - safe)
        if len(nonempty) and M:
            total[:, nonempty] += np.add.reduceat(np.exp(log_num - safe[:, pv]), offsets[nonempty], axis=1)
    with np.errstate(divide="ignore"):
        return np.where(ok, safe + np.log(total), -np.inf)


def gather_segments(mixture, offsets: np.ndarray, keep: np.ndarray):
    """The segments ``keep`` (N',) of a back-to-back mixture (anything with ``select``), back
    to back, with their offsets."""
    sizes = np.diff(offsets)[keep]
    new_offsets = np.concatenate([[0], np.cumsum(sizes)])
    index = np.repeat(offsets[keep] - new_offsets[:-1], sizes) + np.arange(new_offsets[-1])
    return mixture.select(index), new_offsets


if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _logsumexp_kernel(values, ids, n):  # pragma: no cover - compiled; tested against the numpy path
        top = np.full(n, -np.inf)
        for i in range(len(values)):
            if values[i] > top[ids[i]]:
                top[ids[i]] = values[i]
        sums = np.zeros(n)
        for i in range(len(values)):
            t = top[ids[i]]
            if np.isfinite(t):
                sums[ids[i]] += np.exp(values[i] - t)
        out = np.full(n, -np.inf)
        for g in range(n):
            if np.isfinite(top[g]):
                out[g] = top[g] + np.log(sums[g])
        return out

else:  # pragma: no cover - numba is a declared dependency

    def _logsumexp_kernel(values, ids, n):
        raise RuntimeError("numba is not installed")
