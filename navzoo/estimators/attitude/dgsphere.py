"""DGSphere: gravity direction from the wall normals of one LiDAR scan (docs/papers/attitude.md,
section 'LiDAR gravity ("depth-Gaussian sphere", DGSphere)').

Idea: man-made scenes are full of vertical planes (walls, facades). Their normals are
horizontal, so the cross product of two non-parallel wall normals is vertical; gravity is
recovered from the scan geometry alone, with no accelerometer. The method, per scan:

1. **Normals.** For every point, PCA of the neighbours within ``radius_factor * range``
   (range = distance of the point from the sensor origin; a LiDAR's ring and beam spacing
   grow with range, so this keeps the neighbour count about constant). A normal is kept when
   the neighbourhood has at least ``min_neighbors`` other points and the plane fit is good:
   ``sqrt(smallest eigenvalue)`` of the neighbourhood covariance, the RMS distance of the
   neighbours to the fitted plane, is at most ``max_plane_error`` metres. Guard beyond the
   spec: the neighbourhood must be two-dimensional, ``sqrt(middle eigenvalue) >=
   min_spread_ratio * radius``; far on the ground (grazing rays) the rings are further apart
   than the radius, a neighbourhood is one ring, a line, and its PCA normal is arbitrary
   about that line (it fits within the error bound, yet tilts by 10+ deg). Normals are
   oriented toward the sensor. Neighbourhoods come from ``scipy.spatial.cKDTree``; points are
   bucketed into a few geometric range shells so each shell is one fixed-radius pair query,
   and the neighbourhood moments are one sparse adjacency product (no per-point loop).
2. **Wall candidates.** Only near-horizontal normals w.r.t. the prior gravity ``g_prior`` (the
   filter's current estimate) are used: ``|angle(n, g_prior) - 90 deg| <= horizontal_tol_deg``.
   This removes the ground, ceilings and other near-level surfaces.
3. **Depth-Gaussian sphere and clustering.** Each kept normal maps to the point
   ``d * n`` (``d`` = distance of its plane from the sensor) on the depth-Gaussian sphere.
   Those points are clustered by *direction* into wall directions: greedy density
   clustering on the axis ``+-n`` with angular radius ``cluster_angle_deg`` (seed = the
   candidate direction with the most unassigned normals within the radius; the cluster axis
   is refined as the sign-aligned mean of its members; members are removed; repeat).
   **Choice: clustering is axial, so the two sides of a street / corridor (anti-parallel
   normals +n and -n) are merged into one wall direction.** Anti-parallel walls carry the same
   single constraint on gravity (g orthogonal to n), and keeping them apart would yield a
   zero cross product. Clusters need ``min_cluster_size`` members. A cluster whose axis is
   within ``min_pair_angle_deg`` of a larger one is absorbed by it (guard beyond the spec: the
   tail of one wall's normals must not count as a second, nearly parallel wall whose cross
   product with the first would be pure noise).
4. **Gravity.** With two or more wall directions, ``g`` is the normalised sum of the pairwise
   cross products of the cluster directions, each flipped toward ``g_prior`` (raw, not
   normalised, cross products: pairs at a small angle weigh little). With a single direction
   ``g_prior`` is projected onto the plane orthogonal to it. With none there is no estimate.
5. **Gate.** A new ``g`` more than ``reject_deg`` from the last accepted estimate is
   rejected; :class:`DGSphere` keeps that state, :meth:`DGSphere.reset` clears it.

Gravity convention (navzoo.core.rotations): body frame x forward, y left, z up, and the
gravity vector is the unit *down* vector in the body frame (level = (0, 0, -1)); use
:func:`navzoo.core.rotations.attitude_from_gravity` to turn the estimate into roll/pitch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

__all__ = [
    "DGSphereParams",
    "DGSphereResult",
    "DGSphere",
    "estimate_normals",
    "depth_gaussian_points",
    "cluster_directions",
]

_SHELL_RATIO = 1.2  # range-shell width (max/min range) for the fixed-radius pair queries
_MAX_SEEDS = 256  # candidate cluster seeds (most populated direction cells)
_MIN_RANGE = 1e-6


@dataclass(frozen=True)
class DGSphereParams:
    """Thresholds of the method; the defaults are the spec's (``min_pair_angle_deg``,
    ``min_spread_ratio`` and ``max_clusters`` are implementation guards the spec leaves open)."""

    radius_factor: float = 0.09  # neighbour radius = radius_factor * range
    min_neighbors: int = 10  # other points within the radius, at least
    max_plane_error: float = 0.05  # m, RMS distance of the neighbours to the fitted plane
    horizontal_tol_deg: float = 15.0  # |angle(n, g_prior) - 90| at most
    cluster_angle_deg: float = 5.0  # angular cluster radius
    min_cluster_size: int = 20
    reject_deg: float = 20.0  # gate w.r.t. the last accepted estimate
    min_pair_angle_deg: float = 10.0  # clusters closer than this merge (their cross product is noise)
    min_spread_ratio: float = 0.1  # sqrt(middle eigenvalue) / radius at least: no line-like neighbourhoods
    max_clusters: int = 16

    def __post_init__(self):
        def num(key, lo, hi, lo_open=True, hi_open=False):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"DGSphereParams.{key} must be a finite number, got {v!r}")
            if (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi):
                raise ValueError(f"DGSphereParams.{key}={v!r} is out of range {'(' if lo_open else '['}{lo}, {hi}"
                                 f"{')' if hi_open else ']'}")

        def integer(key, lo):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < lo:
                raise ValueError(f"DGSphereParams.{key} must be an integer >= {lo}, got {v!r}")

        num("radius_factor", 0.0, 1.0)
        num("max_plane_error", 0.0, math.inf, hi_open=True)
        num("horizontal_tol_deg", 0.0, 90.0, lo_open=False)
        num("cluster_angle_deg", 0.0, 90.0, hi_open=True)
        num("reject_deg", 0.0, 180.0)
        num("min_pair_angle_deg", 0.0, 90.0, lo_open=False, hi_open=True)
        num("min_spread_ratio", 0.0, 1.0, lo_open=False)
        integer("min_neighbors", 3)
        integer("min_cluster_size", 1)
        integer("max_clusters", 1)


@dataclass(frozen=True)
class DGSphereResult:
    """Outcome of one scan.

    ``gravity``: unit down vector (3,) in the body frame, or None (status "no_cluster" or
    "rejected"). ``candidate``: the estimate before the gate (None only for "no_cluster").
    ``cluster_directions`` (K, 3) unit wall axes (sign arbitrary), ``cluster_sizes`` (K,).
    ``n_normals``: planar, near-horizontal normals that entered the clustering.
    """

    gravity: np.ndarray | None
    status: str
    n_normals: int
    n_clusters: int
    cluster_directions: np.ndarray = field(repr=False)
    cluster_sizes: np.ndarray = field(repr=False)
    candidate: np.ndarray | None = None


def _as_points(points) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"points must be finite: {int(bad.sum())} bad rows, e.g. points[{i}] = {p[i].tolist()}")
    return p


def _as_vec3(v, name) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"{name} must be a finite 3-vector, got {v!r}")
    return a


def _as_unit(v, name, tol=1e-6) -> np.ndarray:
    a = _as_vec3(v, name)
    n = float(np.linalg.norm(a))
    if abs(n - 1.0) > tol:
        raise ValueError(f"{name} must be a unit vector (norm 1), got {a.tolist()} with norm {n:.6g}")
    return a / n


def _rowdot(a, b):
    """``sum(a * b, axis=-1)`` for 3-vectors, elementwise: a (M, 3) x (3,) product via BLAS gains
    nothing and its threads stall on busy machines."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _neighbour_pairs(p: np.ndarray, radius: np.ndarray, tree: cKDTree):
    """All (i, j) with ``|p_i - p_j| <= radius[i]``, self pairs included.

    Points are bucketed into geometric range shells (radius ratio ``_SHELL_RATIO``); each
    occupied shell is one fixed-radius ``sparse_distance_matrix`` query against ``tree``,
    filtered to the per-point radius.
    """
    r = np.maximum(radius, _MIN_RANGE)
    shell = np.floor(np.log(r / r.min()) / math.log(_SHELL_RATIO)).astype(int)
    ii, jj = [], []
    for k in np.unique(shell):  # a handful of occupied shells, not points
        sel = np.flatnonzero(shell == k)
        pairs = cKDTree(p[sel]).sparse_distance_matrix(tree, float(r[sel].max()), output_type="ndarray")
        i = sel[pairs["i"]]
        keep = pairs["v"] <= r[i]
        ii.append(i[keep])
        jj.append(pairs["j"][keep])
    return np.concatenate(ii), np.concatenate(jj)


def estimate_normals(points, origin=(0.0, 0.0, 0.0), params: DGSphereParams | None = None):
    """Planar normals of a scan (step 1 of the module docstring).

    Returns ``(normals (M, 3), centres (M, 3), errors (M,))`` for the points whose
    neighbourhood (radius ``radius_factor * |p - origin|``) holds at least ``min_neighbors``
    other points, fits a plane within ``max_plane_error`` and is not line-like
    (``min_spread_ratio``): unit normals oriented toward
    ``origin``, the neighbourhood centroids, and the RMS plane-fit errors (m).
    """
    params = DGSphereParams() if params is None else params
    p = _as_points(points)
    o = _as_vec3(origin, "origin")
    empty = np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    if len(p) <= params.min_neighbors:
        return empty
    q = p - o
    radius = params.radius_factor * np.linalg.norm(q, axis=1)
    tree = cKDTree(q)
    i, j = _neighbour_pairs(q, radius, tree)
    n = len(q)
    # neighbourhood sums of (1, q, q q^T) in one sparse product: adjacency (n, n) @ features (n, 10).
    # Raw moments in float64 are accurate enough here (|q|^2 eps ~ 1e-12 m^2 at 100 m, against
    # plane variances of 1e-6 m^2 and more).
    adj = csr_matrix((np.ones(i.size), (i, j)), shape=(n, n))
    upper = np.triu_indices(3)
    feats = np.column_stack([np.ones(n), q, (q[:, :, None] * q[:, None, :])[:, upper[0], upper[1]]])
    sums = adj @ feats
    ok = sums[:, 0] - 1 >= params.min_neighbors
    if not ok.any():
        return empty
    sums = sums[ok]
    mean = sums[:, 1:4] / sums[:, :1]
    second = np.empty((len(sums), 3, 3))
    second[:, upper[0], upper[1]] = second[:, upper[1], upper[0]] = sums[:, 4:] / sums[:, :1]
    cov = second - mean[:, :, None] * mean[:, None, :]
    w, v = np.linalg.eigh(cov)  # ascending eigenvalues
    err = np.sqrt(np.clip(w[:, 0], 0.0, None))
    normal = v[:, :, 0]
    centre = mean
    spread = np.sqrt(np.clip(w[:, 1], 0.0, None))
    good = (err <= params.max_plane_error) & (spread >= params.min_spread_ratio * radius[ok])
    normal, centre, err = normal[good], centre[good], err[good]
    flip = np.einsum("ij,ij->i", normal, centre) > 0  # orient toward the sensor
    normal[flip] *= -1.0
    return normal, centre + o, err


def depth_gaussian_points(normals, centres, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Depth-Gaussian sphere points ``dist * n`` (n oriented toward ``origin``, dist = distance
    of the plane through ``centre`` with normal ``n`` from ``origin``), shape (M, 3)."""
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    c = np.asarray(centres, dtype=float).reshape(-1, 3) - _as_vec3(origin, "origin")
    dist = np.abs(np.einsum("ij,ij->i", n, c))
    oriented = np.where((np.einsum("ij,ij->i", n, c) > 0)[:, None], -n, n)
    return oriented * dist[:, None]


def cluster_directions(dirs, angle_deg=5.0, min_size=20, max_clusters=16, merge_deg=0.0):
    """Greedy axial clustering of unit directions (step 3); returns (axes (K, 3), sizes (K,)),
    largest first. ``+n`` and ``-n`` belong to the same cluster. A new cluster whose axis lies
    within ``merge_deg`` of an earlier (larger) one is absorbed by it: its members count for
    the earlier cluster, whose axis is kept (the tail of a wall's normal distribution, e.g.
    normals bent by the wall/ground junction, would otherwise form a spurious neighbour)."""
    u = np.asarray(dirs, dtype=float).reshape(-1, 3)
    none = np.zeros((0, 3)), np.zeros(0, dtype=int)
    if len(u) < min_size:
        return none
    cos_t = math.cos(math.radians(angle_deg))
    # candidate seeds: one direction per occupied cell of a Cartesian grid (cell ~ half the cluster
    # radius) over the sign-canonical axes, the _MAX_SEEDS most populated cells, so that even a
    # small wall among thousands of normals gets a seed
    sign = np.where(np.take_along_axis(u, np.abs(u).argmax(axis=1)[:, None], axis=1) < 0, -1.0, 1.0)
    cells = np.floor(u * sign / math.sin(math.radians(angle_deg) / 2)).astype(np.int64)
    _, first, counts = np.unique(cells, axis=0, return_index=True, return_counts=True)
    seeds = u[first[np.argsort(-counts, kind="stable")[:_MAX_SEEDS]]]
    # (S, M) neighbour table
    near = np.abs(_rowdot(seeds[:, None, :], u[None, :, :])) >= cos_t
    free = np.ones(len(u), dtype=bool)
    used = np.zeros(len(seeds), dtype=bool)
    axes, sizes = [], []
    for _ in range(4 * max_clusters):  # bounded loop over clusters
        if len(axes) >= max_clusters:
            break
        cnt = np.count_nonzero(near & free, axis=1)  # unassigned directions within the radius of each seed
        cnt[used] = 0
        k = int(np.argmax(cnt))
        if cnt[k] < min_size:
            break
        used[k] = True
        axis = seeds[k]
        for _ in range(3):  # refine the axis: sign-aligned mean of the members
            dots = _rowdot(u, axis)
            members = free & (np.abs(dots) >= cos_t)
            if not members.any():
                break
            m = (u[members] * np.sign(dots[members])[:, None]).sum(axis=0)
            axis = m / np.linalg.norm(m)
        members = free & (np.abs(_rowdot(u, axis)) >= cos_t)
        if members.sum() < min_size:
            continue
        free &= ~members
        close = [c for c, a in enumerate(axes) if abs(float(a @ axis)) >= math.cos(math.radians(merge_deg))]
        if close:
            sizes[close[0]] += int(members.sum())
        else:
            axes.append(axis)
            sizes.append(int(members.sum()))
    if not axes:
        return none
    order = np.argsort(sizes)[::-1]
    return np.asarray(axes)[order], np.asarray(sizes)[order]


class DGSphere:
    """Stateful LiDAR gravity estimator (see the module docstring); keeps the last accepted
    estimate for the ``reject_deg`` gate."""

    def __init__(self, params: DGSphereParams | None = None):
        if params is not None and not isinstance(params, DGSphereParams):
            raise ValueError(f"params must be a DGSphereParams, got {type(params).__name__}")
        self.params = DGSphereParams() if params is None else params
        self.last: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the last accepted estimate (the next estimate is not gated)."""
        self.last = None

    def estimate(self, points, g_prior) -> DGSphereResult:
        """Gravity (unit down vector, body frame) from an (N, 3) body-frame scan, sensor at the
        origin; ``g_prior`` is the current unit down-vector estimate."""
        prm = self.params
        g0 = _as_unit(g_prior, "g_prior")
        p = _as_points(points)
        normals, centres, _ = estimate_normals(p, params=prm)
        horiz = np.abs(_rowdot(normals, g0)) <= math.sin(math.radians(prm.horizontal_tol_deg))
        dgs = depth_gaussian_points(normals[horiz], centres[horiz])
        dist = np.linalg.norm(dgs, axis=1)
        dgs, dist = dgs[dist > _MIN_RANGE], dist[dist > _MIN_RANGE]
        axes, sizes = cluster_directions(dgs / dist[:, None], prm.cluster_angle_deg, prm.min_cluster_size,
                                         prm.max_clusters, merge_deg=prm.min_pair_angle_deg)
        base = dict(n_normals=len(dgs), n_clusters=len(axes), cluster_directions=axes, cluster_sizes=sizes)
        if len(axes) == 0:
            return DGSphereResult(gravity=None, status="no_cluster", **base)

        if len(axes) >= 2:  # clusters are >= min_pair_angle_deg apart: every cross product is informative
            status = "ok"
            a, b = np.triu_indices(len(axes), k=1)
            cross = np.cross(axes[a], axes[b])
            cross *= np.where(cross @ g0 < 0, -1.0, 1.0)[:, None]
            g = cross.sum(axis=0)
        else:  # one wall direction: the prior projected onto the plane orthogonal to it
            status = "one_cluster"
            g = g0 - (g0 @ axes[0]) * axes[0]
        g = g / np.linalg.norm(g)

        if self.last is not None:
            ang = math.degrees(math.acos(float(np.clip(g @ self.last, -1.0, 1.0))))
            if ang > prm.reject_deg:
                return DGSphereResult(gravity=None, status="rejected", candidate=g, **base)
        self.last = g.copy()
        return DGSphereResult(gravity=g, status=status, candidate=g.copy(), **base)

