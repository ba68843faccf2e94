"""The SRCKF measurement step of a range-bearing landmark, fused into one kernel (eqs 20-24, 33-45).

``PHDSLAM`` predicts the measurement of every in-view component of every particle (~4,000
at 50 particles), over the landmark alone (``pose_spread="none"``) or over the joint
``[pose; landmark]`` Gaussian with factor ``diag(S_pose, S_m)`` centred on the sampled pose
(``"predictive"``). The generic ``filters`` functions (``srckf_measurement``, then
``srckf_update`` and ``kalman_gain``) do this through ~40 numpy passes over (K, 10, 5)
arrays with their validation, about half of a scan's time. ``srckf_landmark_step`` does the
same arithmetic per component in numba:

    points   X_i = x + sqrt(n) [L, -L]_i,  n = 2 or 5 (L the block-diagonal factor)   eq 33
    Z_i      = range_bearing(X_i)                                                      eq 34-35
    z_hat    = mean range, circular mean bearing                                       eq 36
    Z_dev    = (Z_i - z_hat) / sqrt(2n)  (bearing wrapped)                             eq 37
    S_zz     = tria([Z_dev, S_R])                                                      eq 38
    X_dev    = landmark rows of [L, -L] / sqrt(2)                                      eq 40
    P_xz     = X_dev Z_dev^T ;  K = (P_xz / S_zz^T) / S_zz                             eqs 41-42
    S+       = tria([X_dev - K Z_dev, K S_R])                                          eqs 44-45

``backend="numpy"`` is that reference, built on ``filters``; the tests hold the kernel to it.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA
from navzoo.estimators.filters import kalman_gain, range_bearing, srckf_measurement, srckf_update

__all__ = ["srckf_landmark_step"]


def srckf_landmark_step(poses, S_pose, means, S, S_R, backend: str = "numba"):
    """``(z_hat (K, 2), S_zz (K, 2, 2), gain (K, 2, 2), S_post (K, 2, 2))`` of K landmarks.

    ``poses`` (K, 3) the sensor pose of each; ``S_pose`` (K, 3, 3) lower-triangular pose
    factors, or ``None`` for a known pose; ``means`` (K, 2), ``S`` (K, 2, 2) the landmark
    Gaussians; ``S_R`` (2, 2) the measurement-noise factor. Arrays are checked by the caller.
    """
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    K = len(means)
    if backend == "numba" and HAVE_NUMBA:
        z_hat, S_zz, gain, S_post = np.empty((K, 2)), np.empty((K, 2, 2)), np.empty((K, 2, 2)), np.empty((K, 2, 2))
        if K:
            joint = S_pose is not None
            Sp = np.ascontiguousarray(S_pose if joint else np.zeros((K, 3, 3)), dtype=np.float64)
            _kernel(np.ascontiguousarray(poses, dtype=np.float64), Sp, joint,
                    np.ascontiguousarray(means, dtype=np.float64), np.ascontiguousarray(S, dtype=np.float64),
                    np.ascontiguousarray(S_R, dtype=np.float64), z_hat, S_zz, gain, S_post)
        return z_hat, S_zz, gain, S_post
    if S_pose is None:
        pred = srckf_measurement(lambda X: range_bearing(poses[:, None, :], X), means, S, S_R, angle_dims=(1,))
        X_dev, P_xz = None, pred.P_xz
    else:
        x = np.concatenate([poses, means], axis=1)
        S_j = np.zeros((K, 5, 5))
        S_j[:, :3, :3] = S_pose
        S_j[:, 3:, 3:] = S
        pred = srckf_measurement(lambda X: range_bearing(X[..., :3], X[..., 3:]), x, S_j, S_R, angle_dims=(1,))
        rows = S_j[:, 3:, :] / math.sqrt(2.0)
        X_dev, P_xz = np.concatenate([rows, -rows], axis=-1), pred.P_xz[:, 3:, :]
    _, S_post, _ = srckf_update(means, S, pred.z_hat, pred.z_hat, pred.S_zz, P_xz, S_R, pred.Z_dev, X_dev=X_dev,
                                angle_dims=(1,))
    return pred.z_hat, pred.S_zz, kalman_gain(pred.S_zz, P_xz), S_post


if HAVE_NUMBA:
    import numba

    from navzoo.estimators.filters.triangular import _tria_kernel

    @numba.njit(cache=True, error_model="numpy")
    def _kernel(poses, S_pose, joint, mu, S, S_R, z_hat, S_zz, gain, S_post):  # pragma: no cover - compiled
        K = mu.shape[0]
        n = 5 if joint else 2
        p = 2 * n
        root = np.sqrt(n)
        two_pi = 2.0 * np.pi
        L = np.zeros((n, n))
        Zr = np.empty(p)
        Zb = np.empty(p)
        Zd = np.empty((2, p))
        Xd = np.empty((2, p))
        A = np.zeros((1, 2, p + 2))
        out = np.empty((1, 2, 2))
        for k in range(K):
            L[:, :] = 0.0
            if joint:
                for i in range(3):
                    for j in range(3):
                        L[i, j] = S_pose[k, i, j]
                off = 3
            else:
                off = 0
            L[off, off] = S[k, 0, 0]
            L[off + 1, off] = S[k, 1, 0]
            L[off + 1, off + 1] = S[k, 1, 1]
            sn = 0.0
            cs = 0.0
            rsum = 0.0
            for i in range(p):
                col = i if i < n else i - n
                sign = 1.0 if i < n else -1.0
                px = poses[k, 0]
                py = poses[k, 1]
                pt = poses[k, 2]
                lx = mu[k, 0] + sign * root * L[off, col]
                ly = mu[k, 1] + sign * root * L[off + 1, col]
                if joint:
                    px += sign * root * L[0, col]
                    py += sign * root * L[1, col]
                    pt += sign * root * L[2, col]
                dx = lx - px
                dy = ly - py
                r = np.hypot(dx, dy)
                b = (np.arctan2(dy, dx) - pt + np.pi) % two_pi - np.pi
                Zr[i] = r
                Zb[i] = b
                rsum += r
                sn += np.sin(b)
                cs += np.cos(b)
            zr = rsum / p
            zb = np.arctan2(sn / p, cs / p)
            z_hat[k, 0] = zr
            z_hat[k, 1] = zb
            scale = 1.0 / np.sqrt(2.0 * n)
            xs = 1.0 / np.sqrt(2.0)
            for i in range(p):
                col = i if i < n else i - n
                sign = 1.0 if i < n else -1.0
                Zd[0, i] = (Zr[i] - zr) * scale
                Zd[1, i] = ((Zb[i] - zb + np.pi) % two_pi - np.pi) * scale
                Xd[0, i] = sign * L[off, col] * xs
                Xd[1, i] = sign * L[off + 1, col] * xs
            # S_zz = tria([Z_dev, S_R])
            for i in range(p):
                A[0, 0, i] = Zd[0, i]
                A[0, 1, i] = Zd[1, i]
            A[0, 0, p] = S_R[0, 0]
            A[0, 0, p + 1] = S_R[0, 1]
            A[0, 1, p] = S_R[1, 0]
            A[0, 1, p + 1] = S_R[1, 1]
            _tria_kernel(A, out)
            a00, a10, a11 = out[0, 0, 0], out[0, 1, 0], out[0, 1, 1]
            S_zz[k, 0, 0] = a00
            S_zz[k, 0, 1] = 0.0
            S_zz[k, 1, 0] = a10
            S_zz[k, 1, 1] = a11
            # P_xz = X_dev Z_dev^T; K^T = S_zz^-T (S_zz^-1 P_xz^T)
            P00 = 0.0
            P01 = 0.0
            P10 = 0.0
            P11 = 0.0
            for i in range(p):
                P00 += Xd[0, i] * Zd[0, i]
                P01 += Xd[0, i] * Zd[1, i]
                P10 += Xd[1, i] * Zd[0, i]
                P11 += Xd[1, i] * Zd[1, i]
            # column c of P_xz^T is row c of P_xz: solve S_zz y = P_xz[c]^T, then S_zz^T k = y
            for c in range(2):
                q0 = P00 if c == 0 else P10
                q1 = P01 if c == 0 else P11
                y0 = q0 / a00
                y1 = (q1 - a10 * y0) / a11
                k1 = y1 / a11
                k0 = (y0 - a10 * k1) / a00
                gain[k, c, 0] = k0
                gain[k, c, 1] = k1
            g00, g01, g10, g11 = gain[k, 0, 0], gain[k, 0, 1], gain[k, 1, 0], gain[k, 1, 1]
            # S+ = tria([X_dev - K Z_dev, K S_R])
            for i in range(p):
                A[0, 0, i] = Xd[0, i] - (g00 * Zd[0, i] + g01 * Zd[1, i])
                A[0, 1, i] = Xd[1, i] - (g10 * Zd[0, i] + g11 * Zd[1, i])
            A[0, 0, p] = g00 * S_R[0, 0] + g01 * S_R[1, 0]
            A[0, 0, p + 1] = g00 * S_R[0, 1] + g01 * S_R[1, 1]
            A[0, 1, p] = g10 * S_R[0, 0] + g11 * S_R[1, 0]
            A[0, 1, p + 1] = g10 * S_R[0, 1] + g11 * S_R[1, 1]
            _tria_kernel(A, out)
            S_post[k, 0, 0] = out[0, 0, 0]
            S_post[k, 0, 1] = 0.0
            S_post[k, 1, 0] = out[0, 1, 0]
            S_post[k, 1, 1] = out[0, 1, 1]

else:  # pragma: no cover - numba is a declared dependency

    def _kernel(*args):
        raise RuntimeError("numba is not installed")
