"""Map and pose error metrics for PHD-SLAM: OSPA, GOSPA, pose RMSE, cardinality error.

OSPA (Schuhmacher, Vo, Vo 2008, "A consistent metric for performance evaluation of
multi-object filters", IEEE Trans. Signal Processing 56(8)). For point sets X (m points)
and Y (n points) with m <= n (else swap), cut-off c > 0, order 1 <= p < inf and d^(c)(x, y) = min(c, |x - y|)::

    d_p^(c)(X, Y) = ( (1/n) (min_pi sum_{i<=m} d^(c)(x_i, y_pi(i))^p + c^p (n - m)) )^(1/p)

with the components (their p-th powers add up to the total's)::

    e_loc  = ( (1/n) min_pi sum_{i<=m} d^(c)(x_i, y_pi(i))^p )^(1/p)
    e_card = ( (1/n) c^p (n - m) )^(1/p)

d = 0 when both sets are empty and d = c when exactly one is. OSPA is a metric for every p >= 1.

GOSPA (Rahmathullah, Garcia-Fernandez, Svensson 2017, "Generalized optimal sub-pattern
assignment metric", FUSION 2017: its definition, and for alpha = 2 the assignment form of
its Proposition 1). With no normalisation by the set size, for 0 < alpha <= 2::

    d_p^(c,alpha)(X, Y) = ( min_pi sum_{i<=m} d^(c)(x_i, y_pi(i))^p + (c^p / alpha) |n - m| )^(1/p)

For alpha = 2 this equals the assignment form

    d_p^(c,2)(X, Y) = ( min_gamma sum_{(i,j) in gamma} |x_i - y_j|^p + (c^p / 2) (|X| + |Y| - 2 |gamma|) )^(1/p)

over partial assignments gamma: an assigned pair at distance >= c costs as much (c^p) as
one missed plus one false object, so it is counted as those. ``gospa`` takes ``X`` as the
estimate and ``Y`` as the truth and reports the three terms of the sum *in p-th power
units* (``localisation + missed + false == total ** p``), as Stone Soup's ``GOSPAMetric``
does: ``missed`` = (c^p / alpha) x the truth points left unassigned, ``false`` = (c^p / alpha)
x the estimated points left unassigned. For alpha < 2 a capped pair stays in
``localisation`` (at c^p), since unassigning it would cost 2 c^p / alpha > c^p.

Both use ``scipy.optimize.linear_sum_assignment`` (rectangular cost matrices allowed) on the
capped costs d^(c)^p. Written here rather than taken from Stone Soup because its metrics
work on ``State`` objects and track histories, not the (n, d) arrays a filter step holds;
the tests check both against a brute force over all assignments.

Pose errors: ``pose_rmse`` takes poses (..., 3) = (x, y, theta); the heading error is
wrapped to [-pi, pi) with ``navzoo.core.angles.wrap_angle`` before squaring.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

from navzoo.core.angles import wrap_angle

__all__ = [
    "GOSPAResult",
    "OSPAResult",
    "PoseRMSE",
    "cardinality_error",
    "gospa",
    "ospa",
    "pose_errors",
    "pose_rmse",
]


class OSPAResult(NamedTuple):
    """OSPA distance and its components, all in distance units: ``total**p == localisation**p + cardinality**p``."""

    total: float
    localisation: float
    cardinality: float


class GOSPAResult(NamedTuple):
    """GOSPA distance (distance units) and its three terms in p-th power units.

    ``localisation + missed + false == total**p``; the counts say how many points each
    term covers (``num_assigned`` pairs closer than ``c`` for alpha = 2, all
    ``min(|X|, |Y|)`` pairs for alpha < 2).
    """

    total: float
    localisation: float
    missed: float
    false: float
    num_assigned: int
    num_missed: int
    num_false: int


class PoseRMSE(NamedTuple):
    """Position RMSE (m) and heading RMSE (rad, of the wrapped heading error)."""

    position: float | np.ndarray
    heading: float | np.ndarray


def _check_cutoff(c: float, p: float) -> tuple[float, float]:
    c, p = float(c), float(p)
    if not (math.isfinite(c) and c > 0.0):
        raise ValueError(f"c={c!r} must be a finite cut-off > 0")
    if not (math.isfinite(p) and p >= 1.0):
        raise ValueError(f"p={p!r} must be a finite order >= 1")
    return c, p


def _point_sets(X, Y) -> tuple[np.ndarray, np.ndarray]:
    """``X`` (n, d) and ``Y`` (m, d) as float arrays; an empty set may also be given as ``[]``."""
    out = []
    for name, value in (("X", X), ("Y", Y)):
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} must be a real-valued (n, d) array: {exc}") from None
        if arr.size == 0 and arr.ndim == 1:
            arr = arr.reshape(0, 0)  # the empty set, of any dimension
        if arr.ndim != 2:
            raise ValueError(f"{name} must have shape (n, d), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{name} holds NaN or inf")
        out.append(arr)
    X, Y = out
    if X.shape[1] != Y.shape[1] and X.shape[1] and Y.shape[1]:
        raise ValueError(f"X and Y must have the same point dimension, got {X.shape} and {Y.shape}")
    return X, Y


def _assign(X: np.ndarray, Y: np.ndarray, c: float, p: float) -> tuple[np.ndarray, np.ndarray]:
    """Distances and capped costs d^(c)^p of the optimal pairs (min(|X|, |Y|) of them)."""
    D = cdist(X, Y)
    cost = np.minimum(D, c) ** p
    rows, cols = linear_sum_assignment(cost)
    return D[rows, cols], cost[rows, cols]


def ospa(X, Y, c: float, p: float = 1.0) -> OSPAResult:
    """OSPA distance of order ``p`` with cut-off ``c`` between point sets (n, d) and (m, d)
    (Schuhmacher et al. 2008), with its localisation and cardinality components."""
    c, p = _check_cutoff(c, p)
    X, Y = _point_sets(X, Y)
    n = max(len(X), len(Y))
    if n == 0:
        return OSPAResult(0.0, 0.0, 0.0)
    loc_sum = float(_assign(X, Y, c, p)[1].sum()) if len(X) and len(Y) else 0.0
    card_sum = c**p * abs(len(X) - len(Y))
    return OSPAResult(
        total=((loc_sum + card_sum) / n) ** (1.0 / p),
        localisation=(loc_sum / n) ** (1.0 / p),
        cardinality=(card_sum / n) ** (1.0 / p),
    )


def gospa(X, Y, c: float, p: float = 1.0, alpha: float = 2.0) -> GOSPAResult:
    """GOSPA distance between the estimate ``X`` (n, d) and the truth ``Y`` (m, d)
    (Rahmathullah et al. 2017), with its localisation, missed and false terms (p-th powers).

    ``0 < alpha <= 2``; alpha = 2 (the default) is the form with the assignment meaning:
    pairs cost min(d, c)^p, each missed or false point c^p / 2.
    """
    c, p = _check_cutoff(c, p)
    alpha = float(alpha)
    if not (0.0 < alpha <= 2.0):
        raise ValueError(f"alpha={alpha!r} must be in (0, 2]")
    X, Y = _point_sets(X, Y)
    if len(X) and len(Y):
        dist, cost = _assign(X, Y, c, p)
        assigned = dist < c if alpha == 2.0 else np.ones(len(dist), dtype=bool)
        localisation = float(cost[assigned].sum())
        num_assigned = int(assigned.sum())
    else:
        localisation, num_assigned = 0.0, 0
    num_missed, num_false = len(Y) - num_assigned, len(X) - num_assigned
    missed, false = c**p / alpha * num_missed, c**p / alpha * num_false
    return GOSPAResult(
        total=(localisation + missed + false) ** (1.0 / p),
        localisation=localisation,
        missed=missed,
        false=false,
        num_assigned=num_assigned,
        num_missed=num_missed,
        num_false=num_false,
    )


def _poses(value, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real-valued (..., 3) pose array: {exc}") from None
    if arr.ndim < 1 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3) = (x, y, theta), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} holds NaN or inf")
    return arr


def pose_errors(est, true) -> tuple[np.ndarray, np.ndarray]:
    """Per-pose position error |p_est - p_true| (m) and signed heading error
    wrap(theta_est - theta_true) (rad) of poses (..., 3); shapes (...)."""
    est, true = _poses(est, "est"), _poses(true, "true")
    if est.shape != true.shape:
        raise ValueError(f"est and true must have the same shape, got {est.shape} and {true.shape}")
    position = np.hypot(est[..., 0] - true[..., 0], est[..., 1] - true[..., 1])
    return position, wrap_angle(est[..., 2] - true[..., 2])


def pose_rmse(est, true, axis: int | tuple[int, ...] | None = None) -> PoseRMSE:
    """Position and heading RMSE of poses (..., 3) against the truth, averaged over ``axis``
    of the leading axes (None: all of them, e.g. over the time steps of one run; 0 on
    (runs, T, 3): the RMSE at each time step over the runs)."""
    position, heading = pose_errors(est, true)
    if position.size == 0:
        raise ValueError("est and true hold no pose: the RMSE of nothing is undefined")
    rmse = PoseRMSE(np.sqrt(np.mean(position**2, axis=axis)), np.sqrt(np.mean(heading**2, axis=axis)))
    return PoseRMSE(*(float(v) if np.ndim(v) == 0 else v for v in rmse))


def cardinality_error(n_est, n_true):
    """Signed count error ``n_est - n_true`` (positive: too many landmarks), elementwise.

    ``n_est`` may be a real number (the PHD's expected count, the sum of its weights) or an
    integer (the extracted landmarks); both must be finite and >= 0. Scalars give a float.
    """
    values = []
    for name, value in (("n_est", n_est), ("n_true", n_true)):
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} must be a real count: {exc}") from None
        if not np.isfinite(arr).all() or (arr < 0).any():
            raise ValueError(f"{name}={value!r} must hold finite counts >= 0")
        values.append(arr)
    err = values[0] - values[1]
    return float(err) if err.ndim == 0 else err
