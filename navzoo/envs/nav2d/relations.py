"""Robot-obstacle relations of one control period, batched over worlds: the collision
test and the clearance read-outs in one pass.

For world b and obstacle j with contact distance R_j = r_j + r_robot:

* swept collision: the relative position moves from ``p0 = o_j - x`` (start of the
  period) to ``p1`` (end); contact happened when the closest approach of that segment to
  the origin is below R_j (``core.geometry.segment_min_distance``), so an obstacle that
  crosses the robot within one period is caught;
* ``gap_b = min_j |p1| - R_j``, the boundary-to-boundary distance (``min_obstacle_dist``);
* ``ttc_b = min_j`` time to contact at the current relative velocity
  (``core.geometry.time_to_contact``; inf when not closing in).

``relations_numpy`` composes the reference functions of ``core.geometry``;
``relations_numba`` is one compiled loop (the numpy version costs more than the laser
for a single world, where numpy's per-call overhead dominates). Tests check they agree.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.geometry import segment_min_distance, time_to_contact
from navzoo.core.raycast import HAVE_NUMBA

__all__ = ["relations", "relations_numpy", "relations_numba"]


def relations_numpy(rel_start, rel_end, rel_vel, contact):
    """(hit (B,), gap (B,), ttc (B,)) from relative positions/velocities (B, M, 2), contact (B, M)."""
    b = rel_start.shape[0]
    if rel_start.shape[1] == 0:
        return np.zeros(b, dtype=bool), np.full(b, np.inf), np.full(b, np.inf)
    hit = (segment_min_distance(rel_start, rel_end) < contact).any(-1)
    gap = (np.sqrt((rel_end * rel_end).sum(-1)) - contact).min(-1)
    ttc = time_to_contact(rel_end, rel_vel, contact).min(-1)
    return hit, gap, ttc


if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _relations_kernel(rel_start, rel_end, rel_vel, contact, hit, gap, ttc):  # pragma: no cover - compiled
        nb, m = contact.shape
        for b in range(nb):
            h = False
            g = math.inf
            t_min = math.inf
            for j in range(m):
                r = contact[b, j]
                x0, y0 = rel_start[b, j, 0], rel_start[b, j, 1]
                px, py = rel_end[b, j, 0], rel_end[b, j, 1]
                ex, ey = px - x0, py - y0
                ee = ex * ex + ey * ey
                s = 0.0
                if ee > 0.0:
                    s = min(1.0, max(0.0, -(x0 * ex + y0 * ey) / ee))
                qx, qy = x0 + s * ex, y0 + s * ey
                if math.sqrt(qx * qx + qy * qy) < r:
                    h = True
                g = min(g, math.sqrt(px * px + py * py) - r)
                ux, uy = rel_vel[b, j, 0], rel_vel[b, j, 1]
                a = ux * ux + uy * uy
                bb = px * ux + py * uy
                c = px * px + py * py - r * r
                if c <= 0.0:
                    t = 0.0
                else:
                    t = math.inf
                    disc = bb * bb - a * c
                    if disc >= 0.0 and a > 0.0:
                        root = (-bb - math.sqrt(disc)) / a
                        if root >= 0.0:
                            t = root
                t_min = min(t_min, t)
            hit[b] = h
            gap[b] = g
            ttc[b] = t_min


def relations_numba(rel_start, rel_end, rel_vel, contact):
    """Compiled version of ``relations_numpy`` (same contract)."""
    if not HAVE_NUMBA:
        raise RuntimeError("backend='numba' needs the numba package; install it or use 'numpy'")
    b = contact.shape[0]
    hit, gap, ttc = np.empty(b, dtype=np.bool_), np.empty(b), np.empty(b)
    _relations_kernel(rel_start, rel_end, rel_vel, contact, hit, gap, ttc)
    return hit, gap, ttc


def relations(rel_start, rel_end, rel_vel, contact, backend: str = "numba"):
    """Dispatch to the ``"numba"`` or ``"numpy"`` implementation."""
    if backend == "numba":
        return relations_numba(rel_start, rel_end, rel_vel, contact)
    if backend == "numpy":
        return relations_numpy(rel_start, rel_end, rel_vel, contact)
    raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
