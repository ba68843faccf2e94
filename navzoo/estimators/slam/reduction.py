"""GM-PHD mixture reduction (Vo and Ma 2006): prune, greedy Mahalanobis merge, cap; batched.

A PHD-SLAM scan reduces one mixture per particle, each of ~100-200 components, so the
reduction is most of a scan's work when done per particle in numpy (an all-pairs distance
matrix and a Python loop over cluster heads per particle). ``reduce_segments`` reduces
every particle's mixture in one call: the mixtures are stored back to back (``offsets``
(N + 1,) delimit particle ``p``'s components ``offsets[p]:offsets[p + 1]``), and a numba
kernel walks them. ``backend="numpy"`` runs the reference per segment (``prune_numpy``,
``merge_numpy``, ``cap_numpy``), which ``GaussianMixturePHD``'s methods of the same names
call; the tests hold the kernel to it.

The rules (those of ``gmphd``'s docstring):

* prune: keep ``w >= prune_threshold`` (no renormalisation);
* merge: from the heaviest unmerged component ``c`` (ties by index), every unmerged ``i``
  with ``(mu_i - mu_c)^T P_i^-1 (mu_i - mu_c) <= U`` (with ``P_i = S_i S_i^T``; a singular
  ``S_i`` never merges) joins ``c``'s cluster; a cluster becomes ``w = sum w_i``, ``mu =
  sum w_i mu_i / w`` and the factor ``tria([sqrt(w_i / w) [S_i, mu_i - mu]]_i)`` of ``sum
  w_i (P_i + d_i d_i^T) / w`` (members in index order; a lone member keeps its factor);
  clusters come out in the order of their heads;
* cap: at most ``max_components``, the heaviest (stable), in order of decreasing weight.

The kernel finds a head's merge candidates among the components sorted by x: ``d2 <= U``
needs ``|dx| <= sqrt(U) S_i,00``, so only those within ``sqrt(U) max_i S_i,00`` of the head
are tested (the same clusters as testing all, in ``O(J log J)`` for a spread-out map).
"""

from __future__ import annotations

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA
from navzoo.estimators.filters import solve_lower, tria

__all__ = ["reduce_segments", "prune_numpy", "merge_numpy", "cap_numpy"]


def prune_numpy(w, mu, S, threshold: float):
    """The components with ``w >= threshold``."""
    keep = w >= threshold
    return w[keep], mu[keep], S[keep]


def merge_numpy(w, mu, S, U: float):
    """Greedy Mahalanobis merge of one mixture (the reference of the kernel)."""
    J = len(w)
    if J <= 1:
        return w, mu, S
    diff = mu[None, :, :] - mu[:, None, :]  # [c, i] = mu_i - mu_c
    with np.errstate(divide="ignore", invalid="ignore"):
        y = solve_lower(np.broadcast_to(S, (J, J, 2, 2)), diff[..., None])[..., 0]
    d2 = np.nan_to_num(np.sum(y * y, axis=-1), nan=np.inf)
    np.fill_diagonal(d2, 0.0)
    close = d2 <= U
    labels = np.full(J, -1)
    n = 0
    for c in np.argsort(-w, kind="stable"):
        if labels[c] < 0:
            labels[close[c] & (labels < 0)] = n
            n += 1
    W = np.bincount(labels, weights=w, minlength=n)
    safe_W = np.where(W > 0.0, W, 1.0)
    means = np.column_stack([np.bincount(labels, weights=w * mu[:, k], minlength=n) for k in range(2)])
    sizes = np.bincount(labels, minlength=n)
    first = _first_member(labels, n)
    means = np.where((W > 0.0)[:, None], means / safe_W[:, None], mu[first])
    covs = S[first].copy()
    for k in np.flatnonzero(sizes > 1):
        members = np.flatnonzero(labels == k)
        a = np.sqrt(w[members] / safe_W[k])[:, None, None]
        d = (mu[members] - means[k])[:, :, None]
        blocks = np.concatenate([a * S[members], a * d], axis=2)  # (n_k, 2, 3)
        covs[k] = tria(np.concatenate(list(blocks), axis=1))
    return W, means, covs


def cap_numpy(w, mu, S, max_components: int):
    """At most ``max_components`` components, the heaviest, by decreasing weight (stable)."""
    if len(w) <= max_components:
        return w, mu, S
    keep = np.argsort(-w, kind="stable")[:max_components]
    return w[keep], mu[keep], S[keep]


def reduce_segments(weights, means, sqrt_covs, offsets, prune_threshold: float, merge_threshold: float,
                    max_components: int, backend: str = "numba"):
    """``cap(merge(prune(.)))`` of each mixture ``offsets[p]:offsets[p + 1]``.

    ``weights`` (T,), ``means`` (T, 2), ``sqrt_covs`` (T, 2, 2), ``offsets`` (N + 1,) non-
    decreasing from 0 to T. Returns ``(weights, means, sqrt_covs, offsets)`` of the reduced
    mixtures, back to back in particle order. ``backend`` ``"numba"`` (falls back to numpy
    without numba) or ``"numpy"``.
    """
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    w = np.ascontiguousarray(weights, dtype=np.float64)
    mu = np.ascontiguousarray(means, dtype=np.float64)
    S = np.ascontiguousarray(sqrt_covs, dtype=np.float64)
    off = np.asarray(offsets, dtype=np.int64)
    T = len(w)
    if mu.shape != (T, 2) or S.shape != (T, 2, 2):
        raise ValueError(f"weights (T,), means (T, 2), sqrt_covs (T, 2, 2) disagree: {w.shape}, {mu.shape}, {S.shape}")
    if off.ndim != 1 or len(off) < 1 or off[0] != 0 or off[-1] != T or (np.diff(off) < 0).any():
        raise ValueError(f"offsets={off.tolist()} must rise from 0 to {T}")
    if backend == "numba" and HAVE_NUMBA:
        out_w, out_mu, out_S = np.empty(T), np.empty((T, 2)), np.empty((T, 2, 2))
        counts = np.zeros(len(off) - 1, dtype=np.int64)
        total = _reduce_kernel(w, mu, S, off, float(prune_threshold), float(merge_threshold), int(max_components),
                               out_w, out_mu, out_S, counts)
        new_off = np.concatenate([[0], np.cumsum(counts)])
        return out_w[:total].copy(), out_mu[:total].copy(), out_S[:total].copy(), new_off
    parts = []
    for p in range(len(off) - 1):
        seg = (w[off[p]:off[p + 1]], mu[off[p]:off[p + 1]], S[off[p]:off[p + 1]])
        seg = prune_numpy(*seg, prune_threshold)
        seg = merge_numpy(*seg, merge_threshold)
        parts.append(cap_numpy(*seg, max_components))
    counts = np.array([len(part[0]) for part in parts], dtype=np.int64)
    new_off = np.concatenate([[0], np.cumsum(counts)])
    if not parts:
        return np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2, 2)), new_off
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]).reshape(-1, 2),
            np.concatenate([p[2] for p in parts]).reshape(-1, 2, 2), new_off)


def _first_member(labels: np.ndarray, n: int) -> np.ndarray:
    """Index of the first component of each cluster 0..n-1."""
    first = np.full(n, len(labels))
    np.minimum.at(first, labels, np.arange(len(labels)))
    return first


if HAVE_NUMBA:
    import numba

    from navzoo.estimators.filters.triangular import _tria_kernel

    @numba.njit(cache=True, error_model="numpy")
    def _reduce_kernel(w, mu, S, offsets, prune, U, cap, out_w, out_mu, out_S, counts):  # pragma: no cover
        pos = 0
        N = len(offsets) - 1
        for p in range(N):
            a, b = offsets[p], offsets[p + 1]
            n = 0
            for i in range(a, b):
                if w[i] >= prune:
                    n += 1
            idx = np.empty(n, dtype=np.int64)
            n = 0
            for i in range(a, b):
                if w[i] >= prune:
                    idx[n] = i
                    n += 1
            if n == 0:
                continue
            wk = np.empty(n)
            for t in range(n):
                wk[t] = -w[idx[t]]
            order = np.argsort(wk, kind="mergesort")
            # candidates by x: d2 <= U needs |dx| <= sqrt(U) S_i,00 <= reach (widened for rounding)
            xs = np.empty(n)
            s00 = 0.0
            for t in range(n):
                xs[t] = mu[idx[t], 0]
                s00 = max(s00, S[idx[t], 0, 0])
            by_x = np.argsort(xs, kind="mergesort")
            xs_sorted = xs[by_x]
            reach = np.sqrt(U) * s00 * (1.0 + 1e-9) + 1e-300
            labels = np.full(n, -1, dtype=np.int64)
            heads = 0
            for oc in range(n):
                c = order[oc]
                if labels[c] >= 0:
                    continue
                labels[c] = heads
                mc0, mc1 = mu[idx[c], 0], mu[idx[c], 1]
                lo = np.searchsorted(xs_sorted, mc0 - reach, side="left")
                hi = np.searchsorted(xs_sorted, mc0 + reach, side="right")
                for q in range(lo, hi):
                    t = by_x[q]
                    if labels[t] >= 0:
                        continue
                    j = idx[t]
                    y0 = (mu[j, 0] - mc0) / S[j, 0, 0]
                    y1 = ((mu[j, 1] - mc1) - S[j, 1, 0] * y0) / S[j, 1, 1]
                    d2 = y0 * y0 + y1 * y1
                    if d2 <= U:  # NaN and inf never merge
                        labels[t] = heads
                heads += 1
            W = np.zeros(heads)
            sx = np.zeros(heads)
            sy = np.zeros(heads)
            size = np.zeros(heads, dtype=np.int64)
            first = np.full(heads, -1, dtype=np.int64)
            for t in range(n):
                k = labels[t]
                j = idx[t]
                W[k] += w[j]
                sx[k] += w[j] * mu[j, 0]
                sy[k] += w[j] * mu[j, 1]
                size[k] += 1
                if first[k] < 0:
                    first[k] = j
            cw = np.empty(heads)
            cm = np.empty((heads, 2))
            cS = np.empty((heads, 2, 2))
            for k in range(heads):
                cw[k] = W[k]
                if W[k] > 0.0:
                    cm[k, 0] = sx[k] / W[k]
                    cm[k, 1] = sy[k] / W[k]
                else:
                    cm[k, 0] = mu[first[k], 0]
                    cm[k, 1] = mu[first[k], 1]
                if size[k] == 1:
                    cS[k] = S[first[k]]
                    continue
                safe = W[k] if W[k] > 0.0 else 1.0
                A = np.zeros((1, 2, 3 * size[k]))
                col = 0
                for t in range(n):
                    if labels[t] != k:
                        continue
                    j = idx[t]
                    s = np.sqrt(w[j] / safe)
                    A[0, 0, col] = s * S[j, 0, 0]
                    A[0, 0, col + 1] = s * S[j, 0, 1]
                    A[0, 1, col] = s * S[j, 1, 0]
                    A[0, 1, col + 1] = s * S[j, 1, 1]
                    A[0, 0, col + 2] = s * (mu[j, 0] - cm[k, 0])
                    A[0, 1, col + 2] = s * (mu[j, 1] - cm[k, 1])
                    col += 3
                res = np.empty((1, 2, 2))
                _tria_kernel(A, res)
                cS[k] = res[0]
            if heads > cap:
                keep = np.argsort(-cw, kind="mergesort")[:cap]
            else:
                keep = np.arange(heads)
            for k in keep:
                out_w[pos] = cw[k]
                out_mu[pos] = cm[k]
                out_S[pos] = cS[k]
                pos += 1
            counts[p] = len(keep)
        return pos

else:  # pragma: no cover - numba is a declared dependency

    def _reduce_kernel(*args):
        raise RuntimeError("numba is not installed")
