"""The measurement-dependent half of the GM-PHD update for M measurements x K components, 2-D.

In eq 30 every measurement ``z`` updates every in-view component ``j``, so a PHD-SLAM scan
forms M x K innovations (~50,000 at 50 particles). Landmarks are static, so the gain
``G_j`` and the updated factor ``S+_j`` do not depend on ``z`` (``filters.kalman_gain``
and the ``*_update`` functions give them once per component); what does, per pair, is::

    nu   = z - z_hat_j          (the bearing wrapped to [-pi, pi))
    y    = S_zz,j^-1 nu
    log q_j(z) = -|y|^2 / 2 - log det S_zz,j - log 2 pi            (the likelihood of eq 32)
    mu+  = mu_j + G_j nu                                           (eq 43)
    log N(m; mu+, S+_j S+_j^T)                                     (the updated PHD at a point m)

The last is what the single-feature particle weight needs: the posterior PHD at the chosen
landmark ``m`` of the component's particle. ``detection_weights`` then forms eq 32 for the
columns grouped by particle: ``log_den[m, p] = log(kappa + sum_{j of p} P_D w_j q_j(z_m))``,
the detection weights ``w_j(z_m) = P_D w_j q_j(z_m) / den`` (in the log domain, max-shifted)
and the detected part of each particle's posterior PHD at its point, ``log sum_{m, j of p}
w_j(z_m) N(m_p; mu+_mj, P+_j)``. ``innovations`` computes all of it in one numba
pass over the pairs (numpy broadcasting of these small products made temporaries of the
full M x K x 2 x 2 size and cost ~10 ms a scan); ``backend="numpy"`` is the reference
built on ``filters``'s batched functions, which the tests hold the kernel to. Range and
bearing are the two measurement components (bearing second); the state is 2-D.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.raycast import HAVE_NUMBA
from navzoo.estimators.filters import solve_lower

from .segments import segment_log_add_kappa, segment_logsumexp

__all__ = ["innovations", "detection_weights"]

_LOG_2PI = math.log(2.0 * math.pi)


def innovations(Z, z_hat, S_zz, gain, means, S_post, points, backend: str = "numba"):
    """``(log_q, new_means, log_post)`` of measurements ``Z`` (M, 2) against K components.

    ``z_hat`` (K, 2), ``S_zz`` (K, 2, 2) lower-triangular, ``gain`` (K, 2, 2), ``means``
    (K, 2), ``S_post`` (K, 2, 2) the updated factors, ``points`` (K, 2) the point at which
    each component's updated Gaussian is evaluated. Returns ``log_q`` (M, K), the updated
    means (M, K, 2), and ``log_post`` (M, K) ``= log N(points_j; mu+_mj, S+_j S+_j^T)``
    (``-inf`` for a singular ``S+_j``). Arrays are float64 and checked by the caller.
    """
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    M, K = len(Z), len(z_hat)
    if backend == "numba" and HAVE_NUMBA:
        log_q, new_means, log_post = np.empty((M, K)), np.empty((M, K, 2)), np.empty((M, K))
        if M and K:
            _kernel(*(np.ascontiguousarray(a, dtype=np.float64) for a in (Z, z_hat, S_zz, gain, means, S_post,
                                                                          points)), log_q, new_means, log_post)
        return log_q, new_means, log_post
    nu = Z[:, None, :] - z_hat[None, :, :]
    nu[..., 1] = wrap_angle(nu[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        y = solve_lower(S_zz, nu[..., None])[..., 0]
        log_det = np.log(np.diagonal(S_zz, axis1=-2, axis2=-1)).sum(axis=-1)
        log_q = -0.5 * np.sum(y * y, axis=-1) - log_det - _LOG_2PI
        new_means = means + np.einsum("kij,mkj->mki", gain, nu, optimize=True)
        d = (points[None, :, :] - new_means)[..., None]
        yp = solve_lower(np.broadcast_to(S_post, d.shape[:-2] + (2, 2)), d)[..., 0]
        log_det_p = np.log(np.diagonal(S_post, axis1=-2, axis2=-1)).sum(axis=-1)
        log_post = -0.5 * np.sum(yp * yp, axis=-1) - log_det_p - _LOG_2PI
    return log_q, new_means, np.where(np.isnan(log_post), -np.inf, log_post)


def detection_weights(log_q, log_pd_w, offsets, log_kappa: float, log_post, backend: str = "numba"):
    """Eq 32 for K columns grouped by particle: ``(log_den (M, N), log_w_det (M, K), w_det
    (M, K), log_det_post (N,))``.

    ``log_q`` (M, K) from ``innovations``; ``log_pd_w`` (K,) ``= log(P_D w_j)``; ``offsets``
    (N + 1,) the columns of each particle; ``log_kappa`` the clutter intensity's log
    (``-inf`` for none); ``log_post`` (M, K) the updated Gaussians at the particle's point.
    Where nothing explains ``z_m`` and ``kappa = 0`` the denominator is ``-inf`` and the
    weights are 0; ``log_det_post`` is ``-inf`` for a particle with no detected mass.
    """
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    M, K = log_q.shape
    offsets = np.asarray(offsets, dtype=np.int64)
    N = len(offsets) - 1
    if backend == "numba" and HAVE_NUMBA:
        log_den, log_w, w_det, det_post = np.empty((M, N)), np.empty((M, K)), np.empty((M, K)), np.empty(N)
        _weights_kernel(np.ascontiguousarray(log_q, dtype=np.float64),
                        np.ascontiguousarray(log_pd_w, dtype=np.float64), offsets, float(log_kappa),
                        np.ascontiguousarray(log_post, dtype=np.float64), log_den, log_w, w_det, det_post)
        return log_den, log_w, w_det, det_post
    sizes = np.diff(offsets)
    pv = np.repeat(np.arange(N), sizes)
    log_num = log_pd_w[None, :] + log_q
    log_den = segment_log_add_kappa(log_num, pv, sizes, offsets, log_kappa)
    den = log_den[:, pv]
    finite = np.isfinite(den)
    log_w = np.full((M, K), -np.inf)
    log_w[finite] = log_num[finite] - den[finite]
    det_post = segment_logsumexp((log_w + log_post).reshape(-1), np.tile(pv, M), N, backend="numpy")
    return log_den, log_w, np.exp(log_w), det_post


if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _weights_kernel(log_q, log_pdw, offsets, log_kappa, log_post, log_den, log_w, w_det,
                        det_post):  # pragma: no cover - compiled; tested against the numpy path
        M = log_q.shape[0]
        N = len(offsets) - 1
        for p in range(N):
            a, b = offsets[p], offsets[p + 1]
            for m in range(M):
                top = log_kappa
                for j in range(a, b):
                    v = log_pdw[j] + log_q[m, j]
                    if v > top:
                        top = v
                if not np.isfinite(top):
                    log_den[m, p] = -np.inf
                    for j in range(a, b):
                        log_w[m, j] = -np.inf
                        w_det[m, j] = 0.0
                    continue
                total = np.exp(log_kappa - top)
                for j in range(a, b):
                    total += np.exp(log_pdw[j] + log_q[m, j] - top)
                den = top + np.log(total)
                log_den[m, p] = den
                for j in range(a, b):
                    lw = (log_pdw[j] + log_q[m, j]) - den
                    log_w[m, j] = lw
                    w_det[m, j] = np.exp(lw)
            top = -np.inf
            for m in range(M):
                for j in range(a, b):
                    v = log_w[m, j] + log_post[m, j]
                    if v > top:
                        top = v
            if not np.isfinite(top):
                det_post[p] = -np.inf
                continue
            total = 0.0
            for m in range(M):
                for j in range(a, b):
                    total += np.exp(log_w[m, j] + log_post[m, j] - top)
            det_post[p] = top + np.log(total)

    @numba.njit(cache=True, error_model="numpy")
    def _kernel(Z, z_hat, S_zz, G, mu, Sp, pts, log_q, new_means, log_post):  # pragma: no cover - compiled
        M, K = Z.shape[0], z_hat.shape[0]
        two_pi = 2.0 * np.pi
        for k in range(K):
            a00, a10, a11 = S_zz[k, 0, 0], S_zz[k, 1, 0], S_zz[k, 1, 1]
            lq0 = -(np.log(a00) + np.log(a11)) - _LOG_2PI
            g00, g01, g10, g11 = G[k, 0, 0], G[k, 0, 1], G[k, 1, 0], G[k, 1, 1]
            b00, b10, b11 = Sp[k, 0, 0], Sp[k, 1, 0], Sp[k, 1, 1]
            lp0 = -(np.log(b00) + np.log(b11)) - _LOG_2PI
            singular = not (b00 > 0.0 and b11 > 0.0)
            for m in range(M):
                n0 = Z[m, 0] - z_hat[k, 0]
                n1 = (Z[m, 1] - z_hat[k, 1] + np.pi) % two_pi - np.pi
                y0 = n0 / a00
                y1 = (n1 - a10 * y0) / a11
                log_q[m, k] = -0.5 * (y0 * y0 + y1 * y1) + lq0
                x0 = mu[k, 0] + (g00 * n0 + g01 * n1)
                x1 = mu[k, 1] + (g10 * n0 + g11 * n1)
                new_means[m, k, 0] = x0
                new_means[m, k, 1] = x1
                if singular:
                    log_post[m, k] = -np.inf
                else:
                    e0 = (pts[k, 0] - x0) / b00
                    e1 = ((pts[k, 1] - x1) - b10 * e0) / b11
                    log_post[m, k] = -0.5 * (e0 * e0 + e1 * e1) + lp0

else:  # pragma: no cover - numba is a declared dependency

    def _kernel(*args):
        raise RuntimeError("numba is not installed")
