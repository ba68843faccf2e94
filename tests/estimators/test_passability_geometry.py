"""Sector passability geometry: corridor areas, mirror symmetry, exact boundaries, backends, parameter checks.

Hand-computed rasters (binary-exact cell sizes so that boundary cells sit exactly on the corridor and
disc edges), the left/right mirror invariant, and both backends on every case.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from navzoo.estimators.risk import PassabilityParams, SectorPassability
from navzoo.estimators.risk import passability as passability_module

BACKENDS = ["numba", "numpy"]
NONE_POS = np.zeros((1, 0, 2))


def free_of(sp, scan_points=None, b=1):
    empty = np.zeros((b, 0, 2))
    return sp(empty, empty, np.zeros((b, 0)), np.zeros((b, 0), bool), scan_points=scan_points)


@pytest.mark.parametrize("backend", BACKENDS)
def test_backend_is_kept(backend):
    assert SectorPassability(backend=backend).backend == backend


@pytest.mark.parametrize("backend", BACKENDS)
def test_centre_corridor_is_the_swept_rectangle(backend):
    # default geometry: L = v_max T_h = 1 m, half width 0.2 + 0.1 = 0.3 m, 5 cm cells -> 20 x 12 cells
    sp = SectorPassability(PassabilityParams(), backend=backend)
    assert sp.swept_area[2] == 240
    assert sp.swept_area[2] * 0.05**2 == pytest.approx(1.0 * 0.6)
    np.testing.assert_allclose(sp.sector_angles, np.radians([-72.0, -36.0, 0.0, 36.0, 72.0]), atol=1e-15)
    # oblique corridors are rasterised rectangles of the same area (within a few boundary cells)
    np.testing.assert_allclose(sp.swept_area, 240, atol=3)
    # a narrower margin: half width 0.2 m -> 20 x 8 cells
    narrow = SectorPassability(PassabilityParams(margin=0.0), backend=backend)
    assert narrow.swept_area[2] == 160


@pytest.mark.parametrize("backend", BACKENDS)
def test_corridor_boundaries_are_inclusive(backend):
    # binary-exact raster: cells of 1/8 m, half width 3/16 m and length 9/16 m put cell centres exactly on the
    # corridor's side (|across| = 3/16) and far end (along = 9/16): they belong to it
    params = PassabilityParams(num_sectors=1, fov=np.pi, horizon=1.125, v_max=0.5, robot_radius=0.1875, margin=0.0,
                               cell=0.125)
    sp = SectorPassability(params, backend=backend)
    assert sp.sector_angles.tolist() == [0.0]
    # along: centres 1/16, 3/16, ..., 9/16 (5 cells); across: -3/16, -1/16, 1/16, 3/16 (4 cells)
    assert sp.swept_area.tolist() == [20.0]
    np.testing.assert_array_equal(np.sort(np.unique(sp.cells[:, 0])), np.arange(1, 10, 2) / 16)
    np.testing.assert_array_equal(np.sort(np.unique(sp.cells[:, 1])), np.array([-3, -1, 1, 3]) / 16)


@pytest.mark.parametrize("backend", BACKENDS)
def test_mirrored_obstacles_mirror_the_passabilities(backend):
    rng = np.random.default_rng(2)
    sp = SectorPassability(PassabilityParams(num_sectors=7), backend=backend)
    pos, vel = rng.uniform(-1.2, 1.2, (8, 4, 2)), rng.uniform(-0.5, 0.5, (8, 4, 2))
    rad, valid = rng.uniform(0.05, 0.25, (8, 4)), rng.random((8, 4)) > 0.2
    pts = rng.uniform(-1.2, 1.2, (8, 30, 2))
    flip = np.array([1.0, -1.0])
    a = sp(pos, vel, rad, valid, pts)
    b = sp(pos * flip, vel * flip, rad, valid, pts * flip)
    assert 0.05 < a.mean() < 0.95
    np.testing.assert_allclose(b, a[:, ::-1], atol=0.06)  # the raster is symmetric up to boundary cells
    # one return on each sector's centre line, 0.95 m out, blocks that sector and no other
    for s, angle in enumerate(sp.sector_angles):
        p = 0.95 * np.array([[[np.cos(angle), np.sin(angle)]]])
        out = free_of(sp, p)[0]
        assert out[s] < 1.0 and np.all(np.delete(out, s) == 1.0), (s, out)


@pytest.mark.parametrize("backend", BACKENDS)
def test_returns_on_every_corridor_cell_block_everything_and_returns_elsewhere_nothing(backend):
    for params in (PassabilityParams(), PassabilityParams(num_sectors=3, fov=2 * np.pi, cell=0.1)):
        sp = SectorPassability(params, backend=backend)
        np.testing.assert_array_equal(free_of(sp, sp.cells[None])[0], 0.0)
        # returns behind the robot, and beyond the grid, touch no corridor of the half-plane sectors
        if params.fov == np.pi:
            behind = np.array([[[-0.5, 0.0], [-1.0, 0.7], [-0.45, -0.9], [50.0, 0.0], [0.0, -40.0], [-30.0, 2.0]]])
            np.testing.assert_array_equal(free_of(sp, behind)[0], 1.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_returns_in_the_first_grid_row_and_column_count(backend):
    # L = 0.1, half width 0.1, 0.2 m cells: a 2 x 2 grid whose two cells at x = 0.1 form the corridor
    params = PassabilityParams(num_sectors=1, horizon=0.2, v_max=0.5, robot_radius=0.1, margin=0.0, cell=0.2)
    sp = SectorPassability(params, backend=backend)
    assert sp.swept_area.tolist() == [2.0]
    assert free_of(sp, np.array([[[0.15, -0.05]]]))[0].tolist() == [0.5]  # grid column 0, corridor cell 0
    assert free_of(sp, np.array([[[0.15, 0.05]]]))[0].tolist() == [0.5]
    assert free_of(sp, np.array([[[-0.15, 0.05]]]))[0].tolist() == [1.0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_still_obstacles_cover_the_cells_within_radius_plus_half_a_cell(backend):
    # binary-exact: a still disc centred on a cell centre with radius 3/16 reaches r + cell / 2 = 1/4 exactly,
    # so the cells two steps away along x and y (centre distance 1/4) are covered: a plus of 5 + 8 cells
    params = PassabilityParams(num_sectors=1, horizon=2.0, v_max=0.5, robot_radius=0.4375, margin=0.0, cell=0.125)
    sp = SectorPassability(params, backend=backend)
    centre = np.array([0.4375, 0.0625])
    occ = sp.occupied(centre[None, None], np.zeros((1, 1, 2)), np.full((1, 1), 0.1875), np.ones((1, 1), bool))[0]
    d2 = ((sp.cells - centre) ** 2).sum(1)
    np.testing.assert_array_equal(occ, d2 <= 0.0625)
    assert occ.sum() == 13 and np.any(d2[occ] == 0.0625)
    # a moving one covers its whole swept capsule; an invalid one nothing
    moving = sp.occupied(centre[None, None], np.array([[[0.125, 0.0]]]), np.full((1, 1), 0.1875),
                         np.ones((1, 1), bool))[0]
    assert moving.sum() > occ.sum() and np.all(moving[occ])
    masked = sp.occupied(centre[None, None], np.zeros((1, 1, 2)), np.full((1, 1), 0.1875), np.zeros((1, 1), bool))
    assert not masked.any()


def test_backends_agree_on_still_obstacles_and_scan_points():
    rng = np.random.default_rng(4)
    fast, ref = SectorPassability(), SectorPassability(backend="numpy")
    pos, vel = rng.uniform(-1.2, 1.2, (6, 5, 2)), np.zeros((6, 5, 2))
    vel[:, 0] = rng.uniform(-1, 1, (6, 2))  # one moving obstacle per world, the others still
    rad, valid, pts = rng.uniform(0.1, 0.3, (6, 5)), rng.random((6, 5)) > 0.2, rng.uniform(-1.5, 1.5, (6, 40, 2))
    a, r = fast.occupied(pos, vel, rad, valid, pts), ref.occupied(pos, vel, rad, valid, pts)
    np.testing.assert_array_equal(a, r)
    np.testing.assert_array_equal(fast.occupied(pos, vel, rad, valid), ref.occupied(pos, vel, rad, valid))
    assert 0 < r.mean() < 0.5 and a.dtype == r.dtype == np.bool_


def test_backend_numba_runs_the_compiled_kernel(monkeypatch):
    calls = []
    kernel = passability_module._occupancy_kernel
    monkeypatch.setattr(passability_module, "_occupancy_kernel", lambda *a: (calls.append(1), kernel(*a)))
    pos = np.array([[[0.6, 0.0]]])
    SectorPassability()(pos, np.zeros((1, 1, 2)), np.full((1, 1), 0.2), np.ones((1, 1), bool))
    assert calls == [1]
    SectorPassability(backend="numpy")(pos, np.zeros((1, 1, 2)), np.full((1, 1), 0.2), np.ones((1, 1), bool))
    assert calls == [1]


def test_numba_backend_without_numba_raises_and_numpy_still_works(monkeypatch):
    monkeypatch.setattr(passability_module, "HAVE_NUMBA", False)
    with pytest.raises(RuntimeError, match="^" + re.escape("backend='numba' needs the numba package; install it or "
                                                           "use 'numpy'") + "$"):
        SectorPassability()
    assert SectorPassability(backend="numpy").backend == "numpy"


@pytest.mark.parametrize(
    "kwargs",
    [{"num_sectors": 0}, {"num_sectors": -3}, {"fov": 0.0}, {"fov": -1.0}, {"fov": 2 * np.pi + 0.01},
     {"fov": 8.0}],
)
def test_bad_sector_layout_raises_naming_it(kwargs):
    p = {"num_sectors": 5, "fov": np.pi, **kwargs}
    message = f"num_sectors={p['num_sectors']} must be >= 1 and fov={p['fov']} in (0, 2 pi]"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        PassabilityParams(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [{"horizon": 0.0}, {"horizon": -1.0}, {"v_max": 0.0}, {"cell": 0.0}, {"cell": -0.05}, {"robot_radius": -0.1},
     {"margin": -0.01}, {"horizon": 0.0, "robot_radius": 0.5}],
)
def test_bad_corridor_geometry_raises(kwargs):
    message = "horizon, v_max and cell must be > 0; robot_radius and margin >= 0"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        PassabilityParams(**kwargs)


def test_limits_of_the_parameters_are_accepted():
    for kwargs in ({"num_sectors": 1}, {"fov": 2 * np.pi}, {"fov": 0.5}, {"fov": 1.0}, {"robot_radius": 0.0},
                   {"margin": 0.0}, {"robot_radius": 0.0, "margin": 0.1}):
        params = PassabilityParams(**kwargs)
        sp = SectorPassability(params)
        np.testing.assert_array_equal(free_of(sp)[0], np.ones(params.num_sectors))


@pytest.mark.parametrize("backend", BACKENDS)
def test_validity_masks_given_as_numbers_work(backend):
    sp = SectorPassability(backend=backend)
    pos, vel, rad = np.array([[[0.6, 0.0], [0.0, -0.9]]]), np.zeros((1, 2, 2)), np.full((1, 2), 0.2)
    as_bool = sp(pos, vel, rad, np.array([[True, False]]))
    np.testing.assert_array_equal(sp(pos, vel, rad, np.array([[1.0, 0.0]])), as_bool)
    np.testing.assert_array_equal(sp(pos, vel, rad, np.array([[1, 0]])), as_bool)
    assert as_bool[0, 2] < 1.0 and as_bool[0, 0] == 1.0  # the masked one (on the right) is ignored
