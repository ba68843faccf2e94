"""Edge cases of the passability raster, the scan clustering and the tracker's association.

* SectorPassability: the corridor rectangle is closed at its rear edge (a cell centre exactly on
  the line through the robot perpendicular to the sector direction belongs to it), and float32
  inputs are used as their float64 values (laser returns fall in the cell that contains them,
  capsules are exact to 1e-12), on both backends.
* cluster_scan_numpy: float32 ranges are clustered like their float64 copy (``_checked`` makes
  float64 copies); ``max_extent`` is an exclusive bound on a fitted radius.
* MultiObstacleTracker: a pair at exactly the gate distance takes part in the assignment at its
  real cost (the gate is inclusive), not as a forbidden pair.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.core.raycast import HAVE_NUMBA
from navzoo.estimators.risk.passability import PassabilityParams, SectorPassability
from navzoo.estimators.tracking.clustering import cluster_scan_numpy
from navzoo.estimators.tracking.tracker import MultiObstacleTracker

BACKENDS = ["numpy"] + (["numba"] if HAVE_NUMBA else [])


# --- SectorPassability --------------------------------------------------------------------------------

# Two sectors over this fov put sector 1 at about +71.6 deg; the cell centre (3/32, -1/32) m of a
# 1/16 m grid then lies exactly (to the last bit) on the rear edge of its corridor: along = 0.
REAR_FOV = 4.996183089593018
REAR_CELL = np.array([0.09375, -0.03125])


def grid_along(params):
    """``along`` of every grid cell for every sector, as the constructor computes it (cells @ d.T)."""
    n = int(np.ceil((params.v_max * params.horizon + params.robot_radius + params.margin) / params.cell))
    coords = (np.arange(-n, n) + 0.5) * params.cell
    gx, gy = np.meshgrid(coords, coords, indexing="ij")
    cells = np.stack([gx.ravel(), gy.ravel()], -1)
    ang = -params.fov / 2 + (np.arange(params.num_sectors) + 0.5) * params.fov / params.num_sectors
    return cells, cells @ np.stack([np.cos(ang), np.sin(ang)], -1).T


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_cell_centre_on_the_rear_edge_of_a_corridor_belongs_to_it(backend):
    params = PassabilityParams(num_sectors=2, fov=REAR_FOV, cell=0.0625)
    cells, along = grid_along(params)
    if along[np.all(cells == REAR_CELL, axis=1), 1][0] != 0.0:  # pragma: no cover - BLAS rounding
        pytest.skip("this BLAS does not put the cell exactly on the rear edge")
    sp = SectorPassability(params, backend=backend)
    a = sp.sector_angles[1]
    assert abs(-math.sin(a) * REAR_CELL[0] + math.cos(a) * REAR_CELL[1]) <= 0.3  # within the half width
    empty = np.zeros((1, 0, 2))
    pas = sp(empty, empty, np.zeros((1, 0)), np.zeros((1, 0), bool), scan_points=REAR_CELL[None, None])
    assert pas[0, 1] == pytest.approx(1.0 - 1.0 / sp.swept_area[1])  # the return blocks one cell of sector 1
    k = int(np.flatnonzero(np.all(sp.cells == REAR_CELL, axis=1))[0])
    assert sp.swept[1, k] == 1.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_float32_laser_return_occupies_the_cell_that_contains_its_value(backend):
    """float32(0.35) = 0.34999999... m lies in the cell [0.30, 0.35) (centre 0.325), though float32
    arithmetic rounds 0.35f / 0.05 up to 7."""
    sp = SectorPassability(backend=backend)
    empty = np.zeros((1, 0, 2))
    pts32 = np.array([[[0.35, 0.0]]], dtype=np.float32)
    args = (empty, empty, np.zeros((1, 0)), np.zeros((1, 0), bool))
    occ = sp.occupied(*args, scan_points=pts32)
    np.testing.assert_array_equal(occ, sp.occupied(*args, scan_points=pts32.astype(np.float64)))
    (cols,) = np.nonzero(occ[0])
    assert len(cols) == 1
    np.testing.assert_allclose(sp.cells[cols[0]], [0.325, 0.025], atol=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_float32_obstacle_velocities_give_the_float64_capsule(backend):
    """An obstacle moving +x reaches, at the end of the horizon (1.7 s), a cell centre whose distance
    to the capsule's end point is ``d`` (float64). With the reach 1e-12 (relative) above ``d`` the cell
    is occupied, 1e-12 below it is free -- also when the velocity is given as float32 (its float64
    value times the horizon, not a float32 product, is the capsule)."""
    params = PassabilityParams(horizon=1.7)
    sp = SectorPassability(params, backend=backend)
    k = int(np.argmin(np.linalg.norm(sp.cells - [0.625, 0.025], axis=1)))
    cell = sp.cells[k]
    pos = np.array([[[0.0, -0.075]]])
    vel32 = np.array([[[0.3, 0.0]]], dtype=np.float32)
    assert (vel32 * 1.7)[0, 0, 0] != vel32[0, 0, 0].astype(np.float64) * 1.7  # a float32 product would differ
    end = pos[0, 0] + vel32[0, 0].astype(np.float64) * 1.7
    d = float(np.linalg.norm(cell - end))
    valid = np.ones((1, 1), bool)
    for scale, inside in ((1 + 1e-12, True), (1 - 1e-12, False)):
        radius = np.array([[d * scale - 0.5 * params.cell]])
        for vel in (vel32, vel32.astype(np.float64)):
            assert sp.occupied(pos, vel, radius, valid)[0, k] == inside


# --- cluster_scan_numpy --------------------------------------------------------------------------------------

def disc_scan(n=720, centre=(2.0, 0.5), rho=0.25, max_range=8.0):
    """Ranges of a full scan that sees one disc (radius ``rho``) and nothing else (max range)."""
    ang = np.arange(n) * 2 * np.pi / n
    u = np.stack([np.cos(ang), np.sin(ang)], 1)
    c = np.asarray(centre)
    b = u @ c
    disc = b * b - (c @ c - rho * rho)
    r = np.where((disc > 0) & (b > 0), b - np.sqrt(np.maximum(disc, 0.0)), max_range)
    return r, ang


def test_float32_ranges_just_below_the_no_return_threshold_are_returns():
    """A float32 range equal to float32(max_range (1 - 1e-6)) is below the float64 threshold: a return."""
    max_range = 8.0
    r = np.full(360, max_range, dtype=np.float32)
    r[10:15] = np.float32(max_range * (1.0 - 1e-6))
    ang = np.arange(360) * 2 * np.pi / 360
    got = cluster_scan_numpy(r, ang, max_range)
    ref = cluster_scan_numpy(r.astype(np.float64), ang, max_range)
    assert got.sizes.tolist() == ref.sizes.tolist() == [5]
    np.testing.assert_array_equal(got.centres, ref.centres)
    np.testing.assert_array_equal(got.radii, ref.radii)


def test_max_extent_is_an_exclusive_bound_on_the_fitted_radius():
    r, ang = disc_scan()
    fit = cluster_scan_numpy(r, ang, 8.0)
    assert fit.sizes.tolist() == [int((r < 8.0).sum())]
    r_fit = float(fit.radii[0])
    assert r_fit == pytest.approx(0.25, abs=1e-6)
    np.testing.assert_allclose(fit.centres[0], [2.0, 0.5], atol=1e-6)
    just_above = cluster_scan_numpy(r, ang, 8.0, max_extent=float(np.nextafter(r_fit, np.inf)))
    assert just_above.radii[0] == r_fit
    at = cluster_scan_numpy(r, ang, 8.0, max_extent=r_fit)  # the fit is rejected: mean pushed out by the spread
    assert at.radii[0] != r_fit
    mean = np.stack([r * np.cos(ang), r * np.sin(ang)], 1)[r < 8.0].mean(0)
    spread = at.radii[0]
    np.testing.assert_allclose(at.centres[0], mean + spread * mean / np.linalg.norm(mean), atol=1e-12)


# --- MultiObstacleTracker --------------------------------------------------------------------------------------

def test_a_pair_at_exactly_the_gate_takes_part_in_the_assignment_at_its_cost():
    """Tracks T1 at 0 and T2 at 0.375; detections D1 at -0.5 (exactly the gate from T1) and D2 at 0.125.
    (T1-D1, T2-D2) costs 0.75 and is the optimum; treating T1-D1 as forbidden would instead pair
    T1-D2 (0.125) and leave T2 and D1 unmatched (D1 would start a third track)."""
    t = MultiObstacleTracker(0.1, gate=0.5, confirm_hits=2)
    t.update([[0.0, 0.0], [0.375, 0.0]])
    ts = t.update([[-0.5, 0.0], [0.125, 0.0]])
    assert len(t.ids) == 2
    assert ts.ids.tolist() == [0, 1]
    assert ts.positions[0, 0] < -0.25 and 0.125 < ts.positions[1, 0] < 0.375  # pulled toward D1 and D2
